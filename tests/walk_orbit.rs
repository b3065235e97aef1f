#![cfg(feature = "quadruped")]
//! The steady walk as a periodic orbit (`Machine::periodic_orbit`), checked against walks
//! from rest and from a perturbed orbit: the support changes of a long walk approach the
//! orbit's, a perturbation decays by the multiplier per turn, and the settling time is where
//! a walk from rest comes within the tolerance.

use linkdyn::quadruped::{
    CrankArrangement, Drive, LegDimensions, Machine, MassAssumptions, Switch, WalkOptions,
    WalkOrbit,
};
use linkdyn::Linkage;
use std::f64::consts::TAU;

fn machine(arrangement: CrankArrangement) -> Machine {
    Machine::new(
        LegDimensions::design_n(),
        arrangement,
        MassAssumptions::default(),
    )
    .expect("design N assembles")
}

fn options() -> WalkOptions {
    WalkOptions {
        rtol: 1e-11,
        ..Default::default()
    }
}

/// The orbit's switch from `s.from` to `s.to` (the support cycle has each pair once).
fn matching<'a>(orbit: &'a WalkOrbit, s: &Switch) -> &'a Switch {
    orbit
        .walk
        .switches
        .iter()
        .find(|o| o.from == s.from && o.to == s.to)
        .expect("the orbit has the same support changes")
}

#[test]
fn a_long_walk_from_rest_ends_on_the_orbit() {
    let m = machine(CrankArrangement::A);
    let orbit = m.periodic_orbit(&options(), -30.0, 1e-12).unwrap();
    assert!(orbit.crank.is_stable(), "λ = {}", orbit.crank.multiplier);
    assert_eq!(orbit.walk.switches.len(), 4);
    let walk = m
        .walk(&WalkOptions {
            duration: 12.0,
            ..options()
        })
        .unwrap();
    // The last turn's support changes: θ̇ before and after each, against the orbit's.
    for s in walk.switches.iter().rev().take(4) {
        let o = matching(&orbit, s);
        let scale = orbit.crank.mean_speed.abs();
        assert!(
            (s.omega.0 - o.omega.0).abs() < 1e-7 * scale,
            "{s:?} vs {o:?}"
        );
        assert!(
            (s.omega.1 - o.omega.1).abs() < 1e-7 * scale,
            "{s:?} vs {o:?}"
        );
        assert!((s.energy_lost - o.energy_lost).abs() < 1e-7 * o.energy_lost);
        // The same crank angle, modulo turns.
        let d = (s.theta - o.theta) / TAU;
        assert!((d - d.round()).abs() < 1e-9, "{} vs {}", s.theta, o.theta);
    }
    // On the orbit the drive's work over the turn (constant crank torque T through 2π)
    // is what the impacts take.
    let work = options().torque * TAU;
    assert!((orbit.impact_loss - work).abs() < 1e-8 * work);
    let (c, mean) = (&orbit.crank, orbit.crank.mean_speed);
    assert!(c.omega_min < mean && mean < c.omega_max, "{c:?}");
}

#[test]
fn a_perturbation_decays_by_the_multiplier_per_turn() {
    let m = machine(CrankArrangement::A);
    let orbit = m.periodic_orbit(&options(), -30.0, 1e-12).unwrap();
    let lambda = orbit.crank.multiplier;
    let eps = 1e-4 * orbit.crank.omega0;
    let walk = m
        .walk(&WalkOptions {
            omega0: orbit.crank.omega0 + eps,
            duration: 3.5 * orbit.crank.period_time,
            ..options()
        })
        .unwrap();
    // The deviation at the same support change one turn apart.
    let dev: Vec<f64> = walk
        .switches
        .iter()
        .filter(|s| s.from == orbit.walk.switches[0].from)
        .map(|s| s.omega.0 - matching(&orbit, s).omega.0)
        .collect();
    assert!(dev.len() >= 3, "{dev:?}");
    for w in dev.windows(2) {
        let ratio = w[1] / w[0];
        assert!(
            (ratio - lambda).abs() < 2e-3 * lambda.abs().max(0.1),
            "{ratio} vs λ = {lambda}"
        );
    }
}

#[test]
fn from_rest_the_walk_settles_when_the_section_says() {
    let m = machine(CrankArrangement::A);
    let orbit = m.periodic_orbit(&options(), -30.0, 1e-12).unwrap();
    let settle = m.settling_time(&options(), &orbit, 1e-3).unwrap();
    let walk = m
        .walk(&WalkOptions {
            duration: settle + 2.0,
            ..options()
        })
        .unwrap();
    let scale = orbit.crank.mean_speed.abs();
    let off = |s: &Switch| (s.omega.0 - matching(&orbit, s).omega.0).abs() / scale;
    let (before, after): (Vec<&Switch>, Vec<&Switch>) =
        walk.switches.iter().partition(|s| s.t < settle);
    // Within about the tolerance after it (the section θ₀ lies between switches) ...
    assert!(
        after.iter().all(|s| off(s) < 2e-3),
        "{:?}",
        after.iter().map(|s| off(s)).collect::<Vec<_>>()
    );
    // ... and not a turn before it.
    let early = before
        .iter()
        .filter(|s| s.t < settle - 1.5 * orbit.crank.period_time)
        .map(|s| off(s))
        .fold(0.0, f64::max);
    assert!(early > 1e-3, "{early}");
}

#[test]
fn the_wheel_drive_and_arrangement_b_have_orbits_and_c_stalls() {
    let wheel = WalkOptions {
        drive: Drive::WheelShaft,
        ..options()
    };
    let a = machine(CrankArrangement::A);
    let w = a.periodic_orbit(&wheel, -20.0, 1e-10).unwrap();
    assert!(w.crank.is_stable() && w.carriage_speed > 0.0);
    let b = machine(CrankArrangement::B)
        .periodic_orbit(&options(), -60.0, 1e-10)
        .unwrap();
    assert!(b.crank.is_stable() && b.carriage_speed > 0.0);
    let c = machine(CrankArrangement::C).periodic_orbit(&options(), -30.0, 1e-10);
    assert!(matches!(c, Err(linkdyn::Error::Stalled { .. })), "{c:?}");
}

/// With loads that depend on θ alone, the kinetic energy after one turn is an affine map of
/// the kinetic energy before, of slope Π κᵢ, κᵢ the share of kinetic energy each plastic
/// impact keeps; at the same θ₀, λ = dθ̇₁/dθ̇₀ = (θ̇₀/θ̇₁)·Π κᵢ = Π κᵢ on the orbit. The
/// multiplier (a difference quotient of two walks) must equal that product, each κ from
/// the switch's loss and the kinetic energy before it, ½·I·θ̇⁻², I computed here from the
/// old support's linkage at the switch's crank angle.
#[test]
fn the_multiplier_is_the_product_of_the_impacts_energy_ratios() {
    for (arrangement, guess) in [(CrankArrangement::A, -30.0), (CrankArrangement::B, -60.0)] {
        let m = machine(arrangement);
        let orbit = m.periodic_orbit(&options(), guess, 1e-12).unwrap();
        let kept: f64 = orbit
            .walk
            .switches
            .iter()
            .map(|s| {
                let sl = m.linkage(s.from, s.theta, 0.0, 0.0).unwrap().linkage;
                let cfg = sl.solve_new(s.theta).unwrap();
                let eom = m.eom(sl, &options()).unwrap();
                let before = eom.kinetic_energy(s.omega.0, &cfg);
                1.0 - s.energy_lost / before
            })
            .product();
        let lambda = orbit.crank.multiplier;
        assert!(
            (lambda - kept).abs() < 1e-5,
            "{arrangement:?}: λ = {lambda}, Π κ = {kept}"
        );
    }
}

/// Bearing friction: the walk books its work by quadrature and still closes its energy
/// books; on the orbit the drive's work per turn is the impact loss plus the friction's
/// ∫ c·θ̇² dt (θ̇ is the crank's rate relative to the frame), that integral taken here by
/// the trapezoidal rule over the turn's samples; the walk on tables refuses friction; a
/// negative coefficient is an error naming it.
#[test]
fn bearing_friction_slows_the_walk_and_its_books_close() {
    let m = machine(CrankArrangement::A);
    let c = 5e-5;
    let with = WalkOptions {
        bearing_friction: c,
        output_interval: 1e-4,
        ..options()
    };
    let free = m.periodic_orbit(&options(), -30.0, 1e-12).unwrap();
    let orbit = m.periodic_orbit(&with, -30.0, 1e-12).unwrap();
    assert!(orbit.crank.mean_speed > 0.9 * free.crank.mean_speed); // slower (θ̇ < 0)
    assert!(orbit.crank.mean_speed < 0.0 && orbit.crank.is_stable());
    let s = &orbit.walk.samples;
    let mut friction = 0.0;
    for w in s.windows(2) {
        friction += 0.5 * c * (w[0].omega.powi(2) + w[1].omega.powi(2)) * (w[1].t - w[0].t);
    }
    // The last sample lies within 1e-4 s of the turn's end.
    let tail =
        c * s.last().unwrap().omega.powi(2) * (orbit.crank.period_time - s.last().unwrap().t);
    let work = options().torque * TAU;
    let booked = orbit.impact_loss + friction + tail;
    assert!((booked - work).abs() < 2e-4 * work, "{booked} vs {work}");
    let walk = m
        .walk(&WalkOptions {
            duration: 2.0,
            ..with
        })
        .unwrap();
    assert!(
        walk.energy_balance_error < 1e-8,
        "{}",
        walk.energy_balance_error
    );
    let tables = linkdyn::quadruped::WalkTables::new(&m, &with, &Default::default());
    assert!(matches!(
        tables,
        Err(linkdyn::Error::InvalidParameter { .. })
    ));
    let negative = m.walk(&WalkOptions {
        bearing_friction: -1e-5,
        ..options()
    });
    match negative {
        Err(e) => assert!(e.to_string().contains("bearing friction"), "{e}"),
        Ok(_) => panic!("a negative friction walks"),
    }
}
