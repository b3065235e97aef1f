//! The walking layer on a walker of its own, built from the public API
//! (`tests/support/spokes.rs`): a frame with a trailing wheel and a six-spoke crank whose
//! spoke tips are the feet (a rimless wheel pushed along by a drive). Its frame pose on a
//! foot is closed form, written independently of the crate: the support rule, the walk's books and the walk on tables
//! are held against it and against each other.

use linkdyn::eom::TableOptions;
use linkdyn::linkage::{BodyId, PlanarLinkage};
use linkdyn::simulate::{InitialState, SimulationOptions, WorkBooking};
use linkdyn::walking::{walk, Foot, Ground, WalkSettings, WalkTables, Walker};
use linkdyn::{rotate, Configuration, Error, GeneralisedEom, Linkage, Load};
use std::f64::consts::TAU;

#[path = "support/spokes.rs"]
mod spokes;
use spokes::*;

/// The number of spokes (six: with three, the plastic impact of a rimless wheel,
/// ω⁺/ω⁻ = cos 120° < 0, would stop it at every touch-down).
const SPOKES: usize = 6;

fn settings(duration: f64) -> WalkSettings {
    WalkSettings {
        run: SimulationOptions {
            duration,
            ..Default::default()
        },
        work: WorkBooking::Exact,
        start: InitialState::at_rest(0.0),
        ..Default::default()
    }
}

/// Heights of the other tips standing on tip s at θ, by the closed form.
fn other_heights(s: usize, theta: f64) -> Option<Vec<f64>> {
    let tip = rotate(theta, spoke_local(SPOKES, s));
    let pitch = pitch_on(tip)?;
    Some(
        (0..SPOKES)
            .filter(|&k| k != s)
            .map(|k| rotate(pitch, rotate(theta, spoke_local(SPOKES, k)) - tip).y)
            .collect(),
    )
}

#[test]
fn the_default_support_rule_picks_the_foot_the_closed_form_picks() {
    let walker = Spokes::new(SPOKES);
    let mut checked = 0;
    for j in 0..360 {
        let theta = TAU * j as f64 / 360.0 + 1e-3;
        let lowest: Vec<(usize, f64)> = (0..SPOKES)
            .filter_map(|s| {
                Some((
                    s,
                    other_heights(s, theta)?
                        .into_iter()
                        .fold(f64::INFINITY, f64::min),
                ))
            })
            .collect();
        let best = lowest.iter().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
        let second = lowest
            .iter()
            .filter(|l| l.0 != best.0)
            .map(|l| l.1)
            .fold(f64::NEG_INFINITY, f64::max);
        if best.1 - second < 1e-9 {
            continue; // a tie: two tips on the ground
        }
        assert_eq!(walker.first_support(theta).unwrap(), best.0, "θ = {theta}");
        // The support foot leaves the others on or above the ground.
        assert!(best.1 >= -1e-12, "θ = {theta}: {}", best.1);
        checked += 1;
    }
    assert!(checked > 300, "{checked}");
}

#[test]
fn the_spoked_walker_walks_forward_and_keeps_its_books() {
    let walker = Spokes::new(SPOKES);
    let w = walk(&walker, &settings(3.0)).unwrap();
    let (first, last) = (&w.samples[0], w.samples.last().unwrap());
    assert!(
        last.frame_origin.x > first.frame_origin.x + 0.2,
        "{:?}",
        last.frame_origin
    );
    assert!(
        last.theta < first.theta - TAU,
        "the crank turns forward: {}",
        last.theta
    );
    assert!(w.switches.len() >= 6, "{} switches", w.switches.len());
    // Plastic impacts never gain energy; each spoke takes its turn, in one cyclic order.
    let step = (w.switches[0].to + SPOKES - w.switches[0].from) % SPOKES;
    assert!(step != 0);
    for s in &w.switches {
        assert!(s.energy_lost >= 0.0, "{s:?}");
        assert_eq!((s.to + SPOKES - s.from) % SPOKES, step, "{s:?}");
        // Not stopped by the landing rule: ω keeps its sign (its size may grow: the frame's
        // pitch rate changes with the support; the energy drops).
        assert!(s.omega.1 * s.omega.0 > 0.0, "{s:?}");
    }
    // The books: kinetic + potential + impact losses − drive work stays at its start.
    assert!(last.work > 0.1 * TORQUE, "drive work {}", last.work);
    assert!(
        w.summary.energy_balance_error < 1e-7 * last.work,
        "{} J of {} J",
        w.summary.energy_balance_error,
        last.work
    );
    let relative = w.summary.energy_balance_error / last.work;
    assert!(
        w.summary.relative_balance_error > 0.0 && w.summary.relative_balance_error <= relative,
        "{} against the drive work's {relative}",
        w.summary.relative_balance_error
    );
    let lost: f64 = w.switches.iter().map(|s| s.energy_lost).sum();
    let closes = last.kinetic + (last.potential - first.potential) + lost - last.work;
    assert!(closes.abs() < 1e-7 * last.work, "{closes}");
    assert!(
        w.summary.loop_residual < 1e-12,
        "{}",
        w.summary.loop_residual
    );
    // The drive's work is T·Δθ of the crank against the frame.
    let exact = TORQUE * (first.theta - last.theta);
    assert!(
        (last.work - exact).abs() < 1e-9 * exact,
        "{} vs {exact}",
        last.work
    );
    // The support foot stands at the ground, the frame's pitch is the closed form's.
    for s in w.samples.iter().step_by(97) {
        let tip = rotate(s.theta, spoke_local(SPOKES, s.support));
        let pitch = pitch_on(tip).unwrap();
        assert!(
            (s.pitch - pitch).abs() < 1e-9,
            "t = {}: {} vs {pitch}",
            s.t,
            s.pitch
        );
    }
}

#[test]
fn the_walk_on_tables_follows_the_exact_walk() {
    let walker = Spokes::new(SPOKES);
    let settings = settings(2.0);
    let exact = walk(&walker, &settings).unwrap();
    let table = TableOptions {
        intervals: 4096,
        ..Default::default()
    };
    let tables = WalkTables::new(&walker, Ground::default(), &table).unwrap();
    assert!(tables.errors().foot_height < 1e-10, "{:?}", tables.errors());
    let support = tables.first_support(settings.start.theta).unwrap();
    assert_eq!(support, walker.first_support(settings.start.theta).unwrap());
    let loads: Vec<Box<dyn Load>> = vec![Box::new(drive(TORQUE).unwrap())];
    let tab = tables.walk(support, loads, &settings).unwrap();
    assert_eq!(tab.samples.len(), exact.samples.len());
    assert_eq!(tab.switches.len(), exact.switches.len());
    for (a, b) in exact.switches.iter().zip(&tab.switches) {
        assert_eq!((a.from, a.to), (b.from, b.to));
        assert!((a.t - b.t).abs() < 1e-6, "{} vs {}", a.t, b.t);
        assert!(
            (a.frame_speed.1 - b.frame_speed.1).abs() < 1e-5,
            "{a:?} {b:?}"
        );
    }
    let worst = exact
        .samples
        .iter()
        .zip(&tab.samples)
        .map(|(a, b)| (a.theta - b.theta).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-6, "max |Δθ| {worst}");
    // The tabulated model's own books close, against the drive's work.
    let work = exact.samples.last().unwrap().work;
    assert!(
        tab.energy_balance_error < 1e-8 * work,
        "{} J of {work} J",
        tab.energy_balance_error
    );
    // Another ground than the tables' is refused.
    let steep = WalkSettings {
        ground: Ground {
            slope: 0.1,
            ..Default::default()
        },
        ..settings
    };
    let loads: Vec<Box<dyn Load>> = vec![Box::new(drive(TORQUE).unwrap())];
    assert!(matches!(
        tables.walk(support, loads, &steep),
        Err(Error::InvalidParameter { .. })
    ));
}

/// The steady walk over one crank turn (six support phases): a stable orbit whose
/// multiplier is the product of the shares of kinetic energy its six impacts keep (the
/// loads depend on the pose alone), and whose advance is six chords between neighbouring
/// tips, 2·r·sin(30°) = r each.
#[test]
fn the_spoked_walkers_orbit_advances_six_chords_and_its_multiplier_is_the_impacts() {
    use linkdyn::simulate::{Method, PeriodicOptions};
    use linkdyn::walking::periodic_orbit_with;
    let walker = Spokes::new(SPOKES);
    let mut s = settings(1.0);
    s.run.method = Method::Dopri5(linkdyn::integrate::Dopri5Options {
        rtol: 1e-11,
        atol: [1e-13, 1e-11],
        ..Default::default()
    });
    let periodic = PeriodicOptions {
        theta0: 0.0,
        period: -TAU,
        omega_guess: -14.0,
        tolerance: 1e-11,
        ..Default::default()
    };
    let mut samples = 0;
    let steady = periodic_orbit_with(&walker, &s, periodic, |_| samples += 1).unwrap();
    assert!(samples > 10);
    assert!(steady.orbit.is_stable(), "λ = {}", steady.orbit.multiplier);
    assert_eq!(steady.switches.len(), SPOKES);
    assert!(
        (steady.advance - SPOKES as f64 * SPOKE).abs() < 1e-9,
        "{}",
        steady.advance
    );
    assert!(steady.frame_speed > 0.0);
    let kept: f64 = steady
        .switches
        .iter()
        .map(|sw| {
            let pose = walker
                .stand(sw.from, sw.theta, 0.0, None)
                .unwrap()
                .solve_new(sw.theta)
                .unwrap();
            let eom = walker
                .eom(walker.stand(sw.from, sw.theta, 0.0, None).unwrap())
                .unwrap();
            let before = 0.5 * eom.inertia_terms(&pose).0 * sw.omega.0 * sw.omega.0;
            1.0 - sw.energy_lost / before
        })
        .product();
    let lambda = steady.orbit.multiplier;
    assert!((lambda - kept).abs() < 1e-5, "λ {lambda} vs Π κ {kept}");
    // On the orbit the drive's work over the turn is what the impacts take.
    let work = TORQUE * TAU;
    assert!(
        (steady.impact_loss - work).abs() < 1e-7 * work,
        "{} vs {work}",
        steady.impact_loss
    );
}

/// A walker whose own support rule names a foot it does not have, and one without feet,
/// are refused with typed errors, not an index panic.
#[test]
fn a_first_support_beyond_the_feet_and_a_walker_without_feet_are_errors() {
    struct Wrong(Spokes);
    impl Walker for Wrong {
        fn feet(&self) -> &[Foot] {
            self.0.feet()
        }
        fn frame(&self) -> BodyId {
            FRAME
        }
        fn stand(
            &self,
            support: usize,
            theta: f64,
            foot_x: f64,
            from: Option<&Configuration>,
        ) -> linkdyn::Result<PlanarLinkage> {
            self.0.stand(support, theta, foot_x, from)
        }
        fn eom(&self, linkage: PlanarLinkage) -> linkdyn::Result<GeneralisedEom<PlanarLinkage>> {
            self.0.eom(linkage)
        }
        fn first_support(&self, _theta: f64) -> linkdyn::Result<usize> {
            Ok(SPOKES)
        }
    }
    let beyond = Wrong(Spokes::new(SPOKES));
    assert!(matches!(
        walk(&beyond, &settings(0.1)),
        Err(Error::UnknownIndex {
            index: SPOKES,
            count: SPOKES,
            ..
        })
    ));
    assert!(matches!(
        WalkTables::new(&Spokes::new(0), Ground::default(), &TableOptions::default()),
        Err(Error::InvalidParameter { .. })
    ));
}
