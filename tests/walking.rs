//! The walking layer on a walker of its own, built here from the public API: a frame with
//! a trailing wheel and a six-spoke crank whose spoke tips are the feet (a rimless wheel
//! pushed along by a drive). Its frame pose on a foot is closed form, written here
//! independently of the crate: the support rule, the walk's books and the walk on tables
//! are held against it and against each other.

use linkdyn::eom::TableOptions;
use linkdyn::linkage::{BodyId, PlanarBuilder, PlanarLinkage};
use linkdyn::simulate::{InitialState, SimulationOptions, WorkBooking};
use linkdyn::walking::{walk, Foot, Ground, WalkSettings, WalkTables, Walker, Wheel};
use linkdyn::{
    rotate, BodyPoint, Configuration, Error, GeneralisedEom, Linkage, Load, MassProperties, Torque,
    TorqueLaw, Vec2,
};
use std::f64::consts::{PI, TAU};

/// Spoke length, m, and the number of spokes (six: with three, the plastic impact of a
/// rimless wheel, ω⁺/ω⁻ = cos 120° < 0, would stop it at every touch-down).
const SPOKE: f64 = 0.1;
const SPOKES: usize = 6;
/// Wheel axle in the frame (crank axis at the origin), m, and wheel radius, m: the wheel's
/// bottom is at the height of a spoke pointing straight down.
const AXLE: Vec2 = Vec2::new(-0.3, -0.05);
const RADIUS: f64 = 0.05;
/// Drive torque, N·m, forward (clockwise crank).
const TORQUE: f64 = 1.0;
const FRAME: BodyId = BodyId(1);
const CRANK: BodyId = BodyId(2);
const WHEEL: BodyId = BodyId(3);

struct Spokes {
    feet: Vec<Foot>,
}

impl Spokes {
    fn new() -> Self {
        let feet = (0..SPOKES)
            .map(|k| Foot {
                name: format!("spoke {k}"),
                point: BodyPoint {
                    body: CRANK,
                    local: spoke_local(k),
                },
            })
            .collect();
        Self { feet }
    }
}

/// Spoke k's tip on the crank, m.
fn spoke_local(k: usize) -> Vec2 {
    let a = -PI / 2.0 + TAU * k as f64 / SPOKES as f64;
    Vec2::new(a.cos(), a.sin()) * SPOKE
}

/// The frame's pitch (rad) standing on a tip at `tip` (frame coordinates) with the wheel
/// on the ground: R(ψ)(axle − tip) has height r, the root near ψ = 0. `None` when the tip
/// is within a wheel radius of the axle.
fn pitch_on(tip: Vec2) -> Option<f64> {
    let d = AXLE - tip;
    let s = RADIUS / d.norm();
    if s > 1.0 {
        return None;
    }
    // |d| sin(ψ + atan2(d_y, d_x)) = r.
    let phase = d.y.atan2(d.x);
    let wrap = |a: f64| (a + PI).rem_euclid(TAU) - PI;
    let (a, b) = (wrap(s.asin() - phase), wrap(PI - s.asin() - phase));
    Some(if a.abs() <= b.abs() { a } else { b })
}

impl Walker for Spokes {
    fn feet(&self) -> &[Foot] {
        &self.feet
    }
    fn frame(&self) -> BodyId {
        FRAME
    }
    fn wheel(&self) -> Option<Wheel> {
        Some(Wheel {
            body: WHEEL.0,
            radius: RADIUS,
            shaft_torque: 0.0,
        })
    }
    fn stand(
        &self,
        support: usize,
        theta: f64,
        foot_x: f64,
        from: Option<&Configuration>,
    ) -> linkdyn::Result<PlanarLinkage> {
        let tip = rotate(theta, spoke_local(support));
        // A tip within a wheel radius of the axle cannot stand: the trait's ClosureFailed.
        let pitch = pitch_on(tip).ok_or(Error::ClosureFailed {
            theta,
            loop_index: 0,
            residual: RADIUS - (AXLE - tip).norm(),
            iterations: 0,
            joints: Vec::new(),
        })?;
        let origin = Vec2::new(foot_x, 0.0) - rotate(pitch, tip);
        let wheel_angle = from.map_or(0.0, |c| c.body(WHEEL).angle);
        let mut b = PlanarBuilder::new();
        let frame = b.body("frame", pitch);
        let crank = b.body("crank", pitch + theta);
        let wheel = b.body("wheel", wheel_angle);
        let input = b.revolute(frame, Vec2::zeros(), crank, Vec2::zeros());
        b.revolute(frame, AXLE, wheel, Vec2::zeros());
        let centre = origin + rotate(pitch, AXLE);
        b.rolling(
            BodyId::GROUND,
            Vec2::zeros(),
            Vec2::new(1.0, 0.0),
            wheel,
            Vec2::zeros(),
            RADIUS,
            centre.x + RADIUS * wheel_angle,
        );
        b.revolute(
            BodyId::GROUND,
            Vec2::new(foot_x, 0.0),
            crank,
            spoke_local(support),
        );
        b.input(input, theta);
        b.build()
    }
    fn eom(&self, linkage: PlanarLinkage) -> linkdyn::Result<GeneralisedEom<PlanarLinkage>> {
        let spokes: Vec<MassProperties> = (0..SPOKES)
            .map(|k| MassProperties::uniform_bar(0.05, Vec2::zeros(), spoke_local(k)))
            .collect::<linkdyn::Result<_>>()?;
        let masses = vec![
            MassProperties::massless(),
            MassProperties {
                mass: 1.0,
                cg: Vec2::new(-0.12, 0.02),
                inertia: 0.012,
            },
            MassProperties::combine(&spokes),
            MassProperties {
                mass: 0.1,
                cg: Vec2::zeros(),
                inertia: 0.5 * 0.1 * RADIUS * RADIUS,
            },
        ];
        GeneralisedEom::new(linkage, masses)?.with_load(drive()?)
    }
}

fn drive() -> linkdyn::Result<Torque> {
    Torque::new(CRANK, FRAME, TorqueLaw::Constant(-TORQUE))
}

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
    let tip = rotate(theta, spoke_local(s));
    let pitch = pitch_on(tip)?;
    Some(
        (0..SPOKES)
            .filter(|&k| k != s)
            .map(|k| rotate(pitch, rotate(theta, spoke_local(k)) - tip).y)
            .collect(),
    )
}

#[test]
fn the_default_support_rule_picks_the_foot_the_closed_form_picks() {
    let walker = Spokes::new();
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
    let walker = Spokes::new();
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
        let tip = rotate(s.theta, spoke_local(s.support));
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
    let walker = Spokes::new();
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
    let loads: Vec<Box<dyn Load>> = vec![Box::new(drive().unwrap())];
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
    let loads: Vec<Box<dyn Load>> = vec![Box::new(drive().unwrap())];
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
    let walker = Spokes::new();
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
    struct Wrong(Spokes, bool);
    impl Walker for Wrong {
        fn feet(&self) -> &[Foot] {
            if self.1 {
                &[]
            } else {
                self.0.feet()
            }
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
    let beyond = Wrong(Spokes::new(), false);
    assert!(matches!(
        walk(&beyond, &settings(0.1)),
        Err(Error::UnknownIndex {
            index: SPOKES,
            count: SPOKES,
            ..
        })
    ));
    let none = Wrong(Spokes::new(), true);
    assert!(matches!(
        WalkTables::new(&none, Ground::default(), &TableOptions::default()),
        Err(Error::InvalidParameter { .. })
    ));
}
