#![cfg(feature = "quadruped")]
//! Walks of random variations of design N (every link within ±15 %, any crank
//! arrangement, plastic impacts, a slope, a torque, a start angle): a walk that runs keeps
//! its energy books, its feet above the ground and its carriage on a continuous path.
//! This is the property that found a teleporting touch-down (the closed-form leg pose
//! once picked g's root per angle) and a support choice that failed on one foot.

use linkdyn::quadruped::*;
use proptest::prelude::*;

#[path = "common/designs.rs"]
mod designs;
use designs::design_n_scaled;

fn arrangement(k: u8) -> CrankArrangement {
    match k % 3 {
        0 => CrankArrangement::A,
        1 => CrankArrangement::B,
        _ => CrankArrangement::C,
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn walks_of_random_designs_keep_their_books_and_their_feet_above_ground(
        scale in prop::array::uniform9(0.85..1.15f64),
        k in 0u8..3,
        slope in -0.2..0.2f64,
        torque in 0.002..0.02f64,
        theta0 in 0.0..std::f64::consts::TAU,
        wheel in any::<bool>(),
    ) {
        let d = design_n_scaled(scale);
        // Designs that cannot assemble over a turn (about half of these) are refused up
        // front, with a typed error.
        let Ok(m) = Machine::new(d, arrangement(k), MassAssumptions::default()) else {
            return Ok(());
        };
        let options = WalkOptions {
            duration: 0.5,
            slope,
            torque,
            theta0,
            drive: if wheel { Drive::WheelShaft } else { Drive::CrankShaft },
            // Design N takes ≈ 250 steps for this; a support that chatters (two feet
            // landing together) would take a million before `TooManySteps`.
            max_steps: 20_000,
            ..Default::default()
        };
        // A walk may end in a typed error (a dead point, a leg that cannot land); one that
        // runs must be physical.
        let Ok(w) = m.walk(&options) else { return Ok(()); };
        // The books close to the integrator's accuracy, which scales with the energy that
        // goes through the machine (a fast design does 9 J of drive work in 2 s and closes
        // to 8.5e-6 J at rtol 1e-9); the old leg pose's teleport was 1.7e-4 J out of 0.5 s.
        let bound = 1e-7 + 1e-6 * w.samples.last().map_or(0.0, |s| s.drive_work.abs());
        prop_assert!(w.energy_balance_error < bound, "books {:e} J (bound {bound:e})", w.energy_balance_error);
        prop_assert!(w.switches.iter().all(|s| s.energy_lost >= -1e-12), "{:?}", w.switches);
        for pair in w.samples.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            let moved = (b.crank_axis - a.crank_axis).norm();
            // The fastest the carriage went between the two samples, as far as the records
            // tell: at both samples and on both sides of any impact in between.
            let impacts = w.switches.iter().filter(|s| s.t > a.t && s.t <= b.t);
            let speed = impacts
                .flat_map(|s| [s.frame_speed.0.abs(), s.frame_speed.1.abs()])
                .fold(a.carriage_velocity.norm().max(b.carriage_velocity.norm()), f64::max);
            // 1 ms apart: no further than that speed allows, with margin.
            prop_assert!(
                moved <= 2e-3 * speed + 1e-5,
                "t = {}: axis moved {moved} m at ≤ {speed} m/s",
                b.t
            );
            prop_assert!(b.feet.iter().all(|f| f.y > -1e-6), "t = {}: feet {:?}", b.t, b.feet);
        }
    }
}
