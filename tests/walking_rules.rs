//! The walking layer's rules, one at a time, on the spoked walker of
//! `tests/support/spokes.rs` (a rimless wheel pushed by a drive, with a trailing wheel)
//! with any number of spokes: the phases model's answers, the records against the
//! closed-form pose, the landing rules at a touch-down that would reverse the crank (three
//! spokes), the default support rule with refused feet, the frame's stance and the orbit's support check. The
//! references are the closed form, written in the tests independently of the crate.

use linkdyn::simulate::{
    run_phases, Bookkeeping, EventStorage, InitialState, PeriodicOptions, Phases,
    SimulationOptions, WorkBooking,
};
use linkdyn::walking::{
    periodic_orbit_with, stance, walk, walk_with, Record, Switch, WalkPhases, WalkSettings, Walker,
};
use linkdyn::{rotate, Error, Linkage, Vec2};
use std::f64::consts::{PI, TAU};

#[path = "support/spokes.rs"]
mod spokes;
use spokes::*;

/// Closed form standing on spoke s at θ with its tip at x = 0: the frame origin and the
/// ground-frame position of tip k.
fn closed(n: usize, s: usize, k: usize, theta: f64) -> (Vec2, Vec2) {
    let tip = rotate(theta, spoke_local(n, s));
    let pitch = pitch_on(tip).unwrap();
    let origin = -rotate(pitch, tip);
    (
        origin,
        origin + rotate(pitch, rotate(theta, spoke_local(n, k))),
    )
}

/// First and second θ-derivatives of `f` by central differences.
fn d12(f: impl Fn(f64) -> Vec2, theta: f64) -> (Vec2, Vec2) {
    let h = 1e-4;
    let (a, m, b) = (f(theta - h), f(theta), f(theta + h));
    ((b - a) / (2.0 * h), (b - m * 2.0 + a) / (h * h))
}

fn settings(duration: f64, start: InitialState) -> WalkSettings {
    WalkSettings {
        run: SimulationOptions {
            duration,
            ..Default::default()
        },
        work: WorkBooking::Exact,
        start,
        ..Default::default()
    }
}

/// Kinetic energy before a switch, ½·I(θ)·θ̇⁻², I on the old support at the closed-form pose.
fn kinetic_before(walker: &Spokes, sw: &Switch) -> f64 {
    let linkage = walker.stand(sw.from, sw.theta, 0.0, None).unwrap();
    let pose = linkage.solve_new(sw.theta).unwrap();
    let eom = walker.eom(linkage).unwrap();
    0.5 * eom.inertia_terms(&pose).0 * sw.omega.0 * sw.omega.0
}

#[test]
fn the_phases_model_answers_for_its_support_and_its_events() {
    let walker = Spokes::new(6);
    let s = settings(0.5, InitialState::at_rest(0.0));
    let mut model = WalkPhases::new(&walker, &s).unwrap();
    // At θ = 0 spoke 0 points straight down: it stands, the five others are events.
    assert_eq!(model.support(), 0);
    assert_eq!((model.stalled(), model.last_switch()), (None, None));
    assert_eq!(model.current(), 0);
    assert_eq!(model.event_count(), 5);
    assert!(std::ptr::eq(model.equations(model.current()), model.eom()));
    for i in 0..5 {
        assert_eq!(model.event_name(i), format!("touch-down spoke {}", i + 1));
        assert_eq!(
            model.event_direction(i),
            linkdyn::integrate::Direction::Falling
        );
    }
    let e = model.during(
        Error::InvalidParameter {
            item: "x".into(),
            value: 0.0,
            reason: "test",
        },
        0.25,
        [1.0, -2.0],
    );
    assert!(
        matches!(e, Error::During { t, theta, omega, .. } if (t, theta, omega) == (0.25, 1.0, -2.0)),
        "{e:?}"
    );
    // Run by the driver, the model's last switch and support are the walk's.
    let books = Bookkeeping {
        work: WorkBooking::Exact,
        events: EventStorage::Streamed,
    };
    run_phases(&mut model, &s.run, books, s.start, |_| {}).unwrap();
    let w = walk(&walker, &s).unwrap();
    let last = *w.switches.last().unwrap();
    assert_eq!(model.last_switch(), Some(&last));
    assert_eq!(model.support(), last.to);
    assert_eq!(model.current(), w.switches.len() % 2);
    assert_eq!(model.event_count(), 5);
    assert_eq!(w.samples.last().unwrap().support, last.to);
}

#[test]
fn a_switch_relabels_its_feet_and_keeps_the_rest() {
    let sw = Switch {
        t: 1.0,
        theta: 2.0,
        from: 3,
        to: 4,
        omega: (5.0, 6.0),
        frame_speed: (7.0, 8.0),
        energy_lost: 9.0,
        skid_speed: 10.0,
        foot_x: 11.0,
    };
    let l = sw.label(|k| format!("leg {k}"));
    assert_eq!((l.from.as_str(), l.to.as_str()), ("leg 3", "leg 4"));
    assert_eq!(
        (l.t, l.theta, l.omega, l.frame_speed),
        (1.0, 2.0, (5.0, 6.0), (7.0, 8.0))
    );
    assert_eq!((l.energy_lost, l.skid_speed, l.foot_x), (9.0, 10.0, 11.0));
}

/// The records against the closed form: the frame's velocity and acceleration (θ-derivatives
/// of its origin standing on the support, by central differences), where each foot lands
/// and its skid speed, the summary's counts, and the record order.
#[test]
fn the_records_follow_the_closed_form_pose() {
    let walker = Spokes::new(6);
    let s = settings(1.5, InitialState::at_rest(0.0));
    let mut order = Vec::new();
    let mut samples = Vec::new();
    let mut switches = Vec::new();
    let summary = walk_with(&walker, &s, |r| match r {
        Record::Sample { walk, run, pose } => {
            assert_eq!((walk.t, walk.theta), (run.t, pose.theta()));
            order.push((walk.t, false));
            samples.push(*walk);
        }
        Record::Switch(sw) => {
            order.push((sw.t, true));
            switches.push(*sw);
        }
        _ => unreachable!(),
    })
    .unwrap();
    assert_eq!(summary.samples, samples.len());
    assert_eq!(summary.switches, switches.len());
    assert!(switches.len() >= 3 && summary.steps > 0 && summary.stalled.is_none());
    // Time order; a switch comes before the sample at its time.
    for w in order.windows(2) {
        assert!(w[0].0 <= w[1].0, "{w:?}");
        if w[0].0 == w[1].0 && w[0].1 != w[1].1 {
            assert!(w[0].1, "{w:?}");
        }
    }
    // Where each foot lands, from the last.
    let mut foot_x = 0.0;
    for sw in &switches {
        let (_, tip) = closed(6, sw.from, sw.to, sw.theta);
        let landed = foot_x + tip.x;
        assert!((sw.foot_x - landed).abs() < 1e-9, "{sw:?} vs {landed}");
        assert!(tip.y.abs() < 1e-8, "{sw:?}: {tip:?}");
        let (dx, _) = d12(|th| closed(6, sw.from, sw.to, th).1, sw.theta);
        let skid = dx.x * sw.omega.0;
        assert!(
            (sw.skid_speed - skid).abs() < 1e-6 * sw.omega.0.abs(),
            "{sw:?} vs {skid}"
        );
        let (d_origin, _) = d12(|th| closed(6, sw.from, 0, th).0, sw.theta);
        assert!((sw.frame_speed.0 - d_origin.x * sw.omega.0).abs() < 1e-6 * sw.omega.0.abs());
        foot_x = sw.foot_x;
    }
    let mut next = switches.iter().peekable();
    let mut foot_x = 0.0;
    for w in &samples {
        while next.peek().is_some_and(|sw| sw.t <= w.t) {
            foot_x = next.next().unwrap().foot_x;
        }
        let origin = |th: f64| closed(6, w.support, 0, th).0 + Vec2::new(foot_x, 0.0);
        let (d1, d2) = d12(origin, w.theta);
        let scale = 1.0 + w.omega * w.omega + w.alpha.abs();
        assert!(
            (w.frame_origin - origin(w.theta)).norm() < 1e-9,
            "t = {}",
            w.t
        );
        assert!(
            (w.frame_velocity - d1 * w.omega).norm() < 1e-6 * scale,
            "t = {}: {:?} vs {:?}",
            w.t,
            w.frame_velocity,
            d1 * w.omega
        );
        let acc = d2 * w.omega * w.omega + d1 * w.alpha;
        assert!(
            (w.frame_acceleration - acc).norm() < 1e-5 * scale,
            "t = {}: {:?} vs {acc:?}",
            w.t,
            w.frame_acceleration
        );
    }
}

#[test]
fn a_non_finite_start_is_refused() {
    let walker = Spokes::new(6);
    for theta in [f64::NAN, f64::INFINITY] {
        let s = settings(0.1, InitialState::at_rest(theta));
        assert!(matches!(
            walk(&walker, &s),
            Err(Error::InvalidParameter { value, .. }) if !value.is_finite()
        ));
    }
}

/// With three spokes the plastic map would reverse the crank at every touch-down
/// (ω⁺/ω⁻ = cos 120° < 0 for a bare rimless wheel) and drive the old foot into the ground:
/// both feet stay down, the impact takes all the kinetic energy and the drive lifts the
/// old foot from rest. From rest to rest through the same pose, what the impact takes
/// after the first step is the drive's work over a step, T·2π/3.
#[test]
fn three_spokes_stop_at_every_touch_down_and_the_drive_restarts_them() {
    let walker = Spokes::new(3);
    let w = walk(&walker, &settings(1.0, InitialState::at_rest(0.0))).unwrap();
    assert_eq!(w.summary.stalled, None);
    assert_eq!(w.summary.switches, w.switches.len());
    assert!(w.switches.len() >= 3, "{}", w.switches.len());
    assert!((w.samples.last().unwrap().t - 1.0).abs() < 1e-12);
    let step = TORQUE * TAU / 3.0;
    for (j, sw) in w.switches.iter().enumerate() {
        assert_eq!(sw.to, (sw.from + 1) % 3, "{sw:?}");
        assert!(sw.omega.0 < 0.0 && sw.omega.1 == 0.0, "{sw:?}");
        assert_eq!(sw.frame_speed.1, 0.0, "{sw:?}");
        let before = kinetic_before(&walker, sw);
        assert!(
            (sw.energy_lost - before).abs() < 1e-9 * before,
            "{sw:?} vs {before}"
        );
        if j > 0 {
            assert!(
                (sw.energy_lost - step).abs() < 1e-6 * step,
                "{sw:?} vs {step}"
            );
        }
        assert!(
            closed(3, sw.from, sw.to, sw.theta).1.y.abs() < 1e-8,
            "{sw:?}"
        );
    }
    // The new support carries the samples after each switch.
    for s in &w.samples {
        let on = w
            .switches
            .iter()
            .rev()
            .find(|sw| sw.t <= s.t)
            .map_or(0, |sw| sw.to);
        assert_eq!(s.support, on, "t = {}", s.t);
    }
    // Keeping the crank's speed instead, the landing rule does not apply: θ̇ carries over
    // and reverses nothing.
    let mut kept = settings(0.3, InitialState::at_rest(0.0));
    kept.impact = linkdyn::walking::ImpactLaw::CrankSpeedContinuous;
    let c = walk(&walker, &kept).unwrap();
    assert!(!c.switches.is_empty());
    for sw in &c.switches {
        assert_eq!(sw.omega.1, sw.omega.0, "{sw:?}");
    }
}

/// Rolling backward into the rear spoke's touch-down with the drive pushing forward: the
/// old (front) foot keeps the load, recorded as a switch from it to itself at rest, and
/// the walk goes on forward on it.
#[test]
fn a_backward_landing_keeps_the_old_foot_and_the_drive_walks_on() {
    let walker = Spokes::new(3);
    let w = walk(&walker, &settings(1.0, InitialState::new(0.0, 20.0))).unwrap();
    assert_eq!(w.summary.stalled, None);
    let (first, second) = (w.switches[0], w.switches[1]);
    assert_eq!((first.from, first.to), (0, 0), "{first:?}");
    assert!(first.omega.0 > 0.0 && first.omega.1 == 0.0, "{first:?}");
    let before = kinetic_before(&walker, &first);
    assert!((first.energy_lost - before).abs() < 1e-9 * before);
    // The landing tip touched the ground behind the support (spoke 2 behind spoke 0).
    let (_, tip) = closed(3, 0, 2, first.theta);
    assert!(
        tip.y.abs() < 1e-8 && (first.foot_x - tip.x).abs() < 1e-9,
        "{first:?}"
    );
    assert!(first.foot_x < 0.0);
    assert_eq!((second.from, second.to), (0, 1), "{second:?}");
    assert!(second.omega.0 < 0.0);
    for s in w.samples.iter().filter(|s| s.t < second.t) {
        assert_eq!(s.support, 0, "t = {}", s.t);
    }
}

/// Without a drive, a landing that would reverse the crank leaves both feet down with
/// gravity lifting neither: the walk stalls there, and stops.
#[test]
fn without_a_drive_the_reversing_landing_stalls() {
    let mut walker = Spokes::new(3);
    walker.torque = 0.0;
    let s = settings(1.0, InitialState::new(0.0, -5.0));
    let w = walk(&walker, &s).unwrap();
    assert_eq!(w.switches.len(), 1, "{:?}", w.switches);
    let sw = w.switches[0];
    assert_eq!(w.summary.stalled, Some(sw.t));
    assert_eq!((sw.from, sw.to, sw.omega.1), (0, 1, 0.0), "{sw:?}");
    assert!(w.samples.last().unwrap().t <= sw.t + 1e-12);
    let mut model = WalkPhases::new(&walker, &s).unwrap();
    let books = Bookkeeping {
        work: WorkBooking::Exact,
        events: EventStorage::Streamed,
    };
    run_phases(&mut model, &s.run, books, s.start, |_| {}).unwrap();
    assert_eq!(model.stalled(), Some(sw.t));
}

/// The default support rule skips a foot the walker refuses (ClosureFailed) and takes the
/// best of the others by the closed form; with every foot refused it is the refusal, with
/// no feet a typed error, and a foot that fails otherwise fails the rule.
#[test]
fn the_default_support_rule_skips_refused_feet() {
    let lowest = |s: usize, theta: f64| {
        (0..6)
            .filter(|&k| k != s)
            .map(|k| closed(6, s, k, theta).1.y)
            .fold(f64::INFINITY, f64::min)
    };
    let mut checked = 0;
    for j in 0..72 {
        let theta = TAU * j as f64 / 72.0 + 1e-3;
        let mut rank: Vec<(usize, f64)> = (0..6).map(|s| (s, lowest(s, theta))).collect();
        rank.sort_by(|a, b| b.1.total_cmp(&a.1));
        let mut walker = Spokes::new(6);
        walker.refuse = vec![rank[0].0];
        if rank[1].1 - rank[2].1 < 1e-9 {
            continue; // a tie among the rest
        }
        assert_eq!(
            walker.first_support(theta).unwrap(),
            rank[1].0,
            "θ = {theta}"
        );
        checked += 1;
    }
    assert!(checked > 50, "{checked}");
    let mut walker = Spokes::new(6);
    walker.refuse = (0..6).collect();
    assert!(matches!(
        walker.first_support(0.0),
        Err(Error::ClosureFailed { .. })
    ));
    assert!(matches!(
        Spokes::new(0).first_support(0.0),
        Err(Error::InvalidParameter { .. })
    ));
    let mut walker = Spokes::new(6);
    walker.broken = Some(4);
    assert!(matches!(
        walker.first_support(0.0),
        Err(Error::InvalidParameter { item, .. }) if item == "broken foot"
    ));
    // Refusing the foot the rule would pick, the walk starts on the next best.
    let mut walker = Spokes::new(6);
    walker.refuse = vec![0];
    let w = walk(&walker, &settings(0.05, InitialState::at_rest(0.0))).unwrap();
    let next = (1..6)
        .max_by(|&a, &b| lowest(a, 0.0).total_cmp(&lowest(b, 0.0)))
        .unwrap();
    assert_eq!(w.samples[0].support, next);
}

/// The frame's stance against the closed form over tips around the crank, at the tangent
/// limit (the foot one radius from the axle: the wheel's contact straight behind), and
/// its errors.
#[test]
fn the_stance_is_the_closed_form_and_refuses_a_foot_the_wheel_cannot_reach() {
    let (mut n, mut refused) = (0, 0);
    for j in 0..200 {
        let a = TAU * j as f64 / 200.0;
        // Feet around the crank axis, and around the axle: behind it, in front of it
        // and within a wheel radius of it.
        let around = |c: Vec2, r: f64| c + Vec2::new(a.cos(), a.sin()) * r;
        for foot in [
            around(Vec2::zeros(), 0.04),
            around(Vec2::zeros(), 0.1),
            around(Vec2::zeros(), 0.2),
            around(AXLE, 0.02),
            around(AXLE, 0.049),
            around(AXLE, 0.06),
            around(AXLE, 0.15),
        ] {
            let x = 0.3 * j as f64;
            match (pitch_on(foot), stance(foot, AXLE, RADIUS, x, 1.5)) {
                (Some(p), Ok(pose)) => {
                    assert!(
                        (pose.pitch - p).abs() < 1e-12,
                        "{foot:?}: {} vs {p}",
                        pose.pitch
                    );
                    // The foot stands at (x, 0), the wheel's centre one radius up.
                    assert!((pose.world(foot) - Vec2::new(x, 0.0)).norm() < 1e-12);
                    assert!((pose.world(AXLE).y - RADIUS).abs() < 1e-12);
                    n += 1;
                }
                (
                    None,
                    Err(Error::ClosureFailed {
                        theta, residual, ..
                    }),
                ) => {
                    assert_eq!(theta, 1.5);
                    let d = (AXLE - foot).norm();
                    assert!((residual - (d - RADIUS)).abs() < 1e-15 && residual < 0.0);
                    refused += 1;
                }
                (p, s) => panic!("{foot:?}: {p:?} vs {s:?}"),
            }
        }
    }
    assert!(n > 800 && refused > 300, "{n} {refused}");
    // Exact in binary: |axle − foot| = r, the contact straight behind the foot.
    let pose = stance(Vec2::new(-0.5, 0.0), Vec2::zeros(), 0.5, 0.0, 0.0).unwrap();
    assert!((pose.pitch - PI / 2.0).abs() < 1e-12, "{}", pose.pitch);
    assert!(matches!(
        stance(AXLE, AXLE, RADIUS, 0.0, 0.0),
        Err(Error::ClosureFailed { .. })
    ));
    assert!(matches!(
        stance(Vec2::new(0.0, -0.1), AXLE, RADIUS, f64::NAN, 0.0),
        Err(Error::InvalidParameter { .. })
    ));
}

fn orbit_settings() -> WalkSettings {
    let mut s = settings(1.0, InitialState::at_rest(0.0));
    s.run.method = linkdyn::simulate::Method::Dopri5(linkdyn::integrate::Dopri5Options {
        rtol: 1e-11,
        atol: [1e-13, 1e-11],
        ..Default::default()
    });
    s
}

fn one_turn() -> PeriodicOptions {
    PeriodicOptions {
        theta0: 0.0,
        period: -TAU,
        omega_guess: -14.0,
        tolerance: 1e-11,
        ..Default::default()
    }
}

/// A period that is not a support cycle (one step of six, from spoke 0 to spoke 1) is
/// refused; over a turn the orbit's mean speed is six chords over the time between a
/// switch and the sixth after it in a walk from the orbit's state, and the settling time
/// from rest is when that walk's rate at θ₀ + kΘ comes within the tolerance.
#[test]
fn the_orbit_checks_its_support_cycle_and_its_speed_and_settling() {
    let walker = Spokes::new(6);
    let s = orbit_settings();
    for period in [-TAU / 6.0, -TAU / 3.0] {
        let step = PeriodicOptions {
            period,
            ..one_turn()
        };
        assert!(matches!(
            periodic_orbit_with(&walker, &s, step, |_| {}),
            Err(Error::InvalidParameter { value, .. }) if value == 0.0
        ));
    }
    let o = periodic_orbit_with(&walker, &s, one_turn(), |_| {}).unwrap();
    let mut on = s;
    on.start = InitialState::new(0.0, o.orbit.omega0);
    on.run.duration = 2.5 * o.orbit.period_time;
    let w = walk(&walker, &on).unwrap();
    let time = w.switches[6].t - w.switches[0].t;
    assert!(
        (time - o.orbit.period_time).abs() < 1e-8,
        "{time} vs {}",
        o.orbit.period_time
    );
    let speed = 6.0 * SPOKE / time;
    assert!(
        (o.frame_speed - speed).abs() < 1e-7 * speed,
        "{} vs {speed}",
        o.frame_speed
    );
    assert_eq!(o.summary.switches, 6);
    // From another θ₀ (the frame origin not above the foot there) the turn advances the
    // same six chords.
    let shifted = PeriodicOptions {
        theta0: 0.3,
        ..one_turn()
    };
    let o3 = periodic_orbit_with(&walker, &s, shifted, |_| {}).unwrap();
    assert!(
        closed(6, walker.first_support(0.3).unwrap(), 0, 0.3)
            .0
            .x
            .abs()
            > 1e-3
    );
    assert!((o3.advance - 6.0 * SPOKE).abs() < 1e-9, "{}", o3.advance);
    // Settling from rest: the walk's rate where θ passes −2πk (linear between samples).
    let tolerance = 1e-3;
    let settle = linkdyn::walking::settling_time(&walker, &s, &o.orbit, tolerance, 50).unwrap();
    let mut from_rest = s;
    from_rest.run.duration = settle + 2.0 * o.orbit.period_time;
    let w = walk(&walker, &from_rest).unwrap();
    let limit = tolerance * (o.orbit.period / o.orbit.period_time).abs();
    let mut crossings = Vec::new();
    for p in w.samples.windows(2) {
        let k = (-p[1].theta / TAU).floor();
        if k >= 1.0 && -p[0].theta / TAU < k {
            let f = (-k * TAU - p[0].theta) / (p[1].theta - p[0].theta);
            let t = p[0].t + f * (p[1].t - p[0].t);
            let omega = p[0].omega + f * (p[1].omega - p[0].omega);
            crossings.push((t, (omega - o.orbit.omega0).abs() / limit));
        }
    }
    let first = crossings.iter().position(|c| c.1 <= 1.0).unwrap();
    assert!(
        crossings[first].1 < 0.9 && crossings[first - 1].1 > 1.1,
        "{crossings:?}"
    );
    assert!(
        (settle - crossings[first].0).abs() < 1e-6,
        "{settle} vs {crossings:?}"
    );
}

/// With `WorkBooking::Exact` the orbit search books the drive from the configurations: the
/// work in the orbit's samples is T·(θ₀ − θ) to rounding (quadrature would be within the
/// integration's tolerance, about 1e-11 J here).
#[test]
fn the_orbits_samples_book_the_drive_exactly() {
    let walker = Spokes::new(6);
    let o = periodic_orbit_with(&walker, &orbit_settings(), one_turn(), |_| {}).unwrap();
    assert!(o.orbit.samples.len() > 100, "{}", o.orbit.samples.len());
    let worst = o
        .orbit
        .samples
        .iter()
        .map(|s| (s.work[0] - TORQUE * (o.orbit.theta0 - s.theta)).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-13, "{worst:e} J");
}
