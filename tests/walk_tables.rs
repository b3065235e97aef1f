//! `WalkTables` on the spoked walker of `tests/support/spokes.rs`, held against its closed-form
//! pose (the frame's pitch on a tip, written in the test support independently of the
//! crate) and against the exact EOM: what the tables report of themselves (ground,
//! intervals, the EOM per foot, the interpolation error of the touch-down heights), the
//! support rule on the tables, every field of a walk's support changes, and the landing
//! rules (three to five spokes) against the exact walk's.

use linkdyn::eom::TableOptions;
use linkdyn::simulate::{InitialState, SimulationOptions, WorkBooking};
use linkdyn::walking::{Ground, WalkSettings, WalkTables, Walker};
use linkdyn::{rotate, Configuration, Linkage, Load, Vec2};
use std::f64::consts::TAU;

#[path = "support/spokes.rs"]
mod spokes;
use spokes::*;

const SPOKES: usize = 6;

fn tables(intervals: usize, ground: Ground) -> WalkTables {
    let table = TableOptions {
        intervals,
        ..Default::default()
    };
    WalkTables::new(&Spokes::new(SPOKES), ground, &table).unwrap()
}

/// Tip k's position standing on tip s at θ, foot s at x = 0, by the closed form (m).
fn tip_on(s: usize, k: usize, theta: f64) -> Option<Vec2> {
    let tip = rotate(theta, spoke_local(SPOKES, s));
    let pitch = pitch_on(tip)?;
    Some(rotate(pitch, rotate(theta, spoke_local(SPOKES, k)) - tip))
}

/// The frame origin standing on tip s at θ, foot s at x = 0, by the closed form (m).
fn origin_on(s: usize, theta: f64) -> Option<Vec2> {
    let tip = rotate(theta, spoke_local(SPOKES, s));
    Some(-rotate(pitch_on(tip)?, tip))
}

/// d/dθ by a central difference of step 1e-5 (error ~1e-11 of these smooth functions).
fn rate(f: impl Fn(f64) -> f64, theta: f64) -> f64 {
    let d = 1e-5;
    (f(theta + d) - f(theta - d)) / (2.0 * d)
}

#[test]
fn the_tables_report_the_ground_intervals_and_eoms_they_were_built_with() {
    let ground = Ground {
        slope: 0.03,
        gravity: 9.0,
    };
    let walker = Spokes::new(SPOKES);
    let t = tables(48, ground);
    assert_eq!(t.ground(), ground);
    assert_eq!(t.intervals(), 48);
    assert_eq!(t.eoms().len(), SPOKES);
    assert_eq!(t.errors().eom.len(), SPOKES);
    for (s, eom) in t.eoms().iter().enumerate() {
        assert_eq!(eom.intervals(), 48);
        assert_eq!(eom.errors(), t.errors().eom[s]);
        assert!(std::ptr::eq(eom, t.eom(s).unwrap()));
        // I standing on foot s, from the exact EOM of the walker's stand.
        for theta in [0.4, 2.5, 5.1] {
            let linkage = walker.stand(s, theta, 0.0, None).unwrap();
            let pose = linkage.solve_new(theta).unwrap();
            let exact = walker.eom(linkage).unwrap().inertia_terms(&pose).0;
            let (tab, _) = eom.inertia(theta).unwrap();
            assert!(
                (tab - exact).abs() < 10.0 * eom.errors().inertia * exact,
                "foot {s}, θ {theta}: {tab} vs {exact}"
            );
        }
    }
}

/// The reported touch-down height error is the cubic Hermite interpolant's error at the
/// interval midpoints, p(½) − f(θ_mid) with p(½) = (f₀ + f₁)/2 + Δ(f₀′ − f₁′)/8, computed here
/// from the closed-form heights (slopes by central differences), over every support foot and
/// every other foot.
#[test]
fn the_reported_height_error_is_the_interpolants_error_at_the_midpoints() {
    let n = 24;
    let t = tables(n, Ground::default());
    let step = TAU / n as f64;
    let mut worst = 0.0f64;
    for s in 0..SPOKES {
        for j in (0..SPOKES).filter(|&j| j != s) {
            let y = |theta: f64| tip_on(s, j, theta).unwrap().y;
            for k in 0..n {
                let (a, b) = (step * k as f64, step * (k + 1) as f64);
                let p = 0.5 * (y(a) + y(b)) + step * (rate(y, a) - rate(y, b)) / 8.0;
                worst = worst.max((p - y(0.5 * (a + b))).abs());
            }
        }
    }
    let reported = t.errors().foot_height;
    assert!(worst > 1e-7, "too fine a table to tell: {worst}");
    assert!(
        (reported - worst).abs() < 1e-3 * worst,
        "{reported} vs {worst}"
    );
    assert!(t.errors().cross_inertia > 0.0 && t.errors().cross_inertia < 1e-2);
}

/// The support rule on the tables picks the foot the closed form picks: the one whose
/// other tips stand highest (their lowest is the largest).
#[test]
fn the_tables_support_rule_picks_the_foot_the_closed_form_picks() {
    let t = tables(256, Ground::default());
    let mut checked = 0;
    for j in 0..120 {
        let theta = TAU * j as f64 / 120.0 + 0.0123;
        let mut lowest: Vec<(usize, f64)> = (0..SPOKES)
            .map(|s| {
                let low = (0..SPOKES)
                    .filter(|&k| k != s)
                    .map(|k| tip_on(s, k, theta).unwrap().y)
                    .fold(f64::INFINITY, f64::min);
                (s, low)
            })
            .collect();
        lowest.sort_by(|a, b| b.1.total_cmp(&a.1));
        if lowest[0].1 - lowest[1].1 < 1e-6 {
            continue; // a near tie: within the tables' error
        }
        assert_eq!(t.first_support(theta).unwrap(), lowest[0].0, "θ = {theta}");
        checked += 1;
    }
    assert!(checked > 100, "{checked}");
}

/// I_ab = Σ mᵢ h_gᵢ⁽ᵃ⁾·h_gᵢ⁽ᵇ⁾ + Jᵢ hᵢ⁽ᵃ⁾hᵢ⁽ᵇ⁾ of two solved stands (the moving bodies).
fn cross_inertia(walker: &Spokes, a: &Configuration, b: &Configuration, s: usize) -> f64 {
    let eom = walker
        .eom(walker.stand(s, a.theta(), 0.0, None).unwrap())
        .unwrap();
    eom.masses()
        .iter()
        .enumerate()
        .skip(1)
        .map(|(i, m)| {
            let (ka, kb) = (a.point(i, m.cg), b.point(i, m.cg));
            m.mass * (ka.h.x * kb.h.x + ka.h.y * kb.h.y)
                + m.inertia * a.bodies()[i].h * b.bodies()[i].h
        })
        .sum()
}

/// Every field of the tabulated walk's support changes against the closed form: where the
/// landing tip touches down (accumulated from the chords), its skid speed and the frame's
/// speed before and after (rates of the closed-form positions), the rate after the plastic
/// impact θ̇⁺ = θ̇⁻·I_js/I_j and the kinetic energy it takes, from the exact stands.
#[test]
fn the_tabulated_walks_switches_match_the_closed_form() {
    let walker = Spokes::new(SPOKES);
    let t = tables(512, Ground::default());
    let settings = WalkSettings {
        run: SimulationOptions {
            duration: 1.5,
            ..Default::default()
        },
        work: WorkBooking::Exact,
        start: InitialState::at_rest(0.0),
        ..Default::default()
    };
    let support = t.first_support(0.0).unwrap();
    let loads: Vec<Box<dyn Load>> = vec![Box::new(drive(TORQUE).unwrap())];
    let w = t.walk(support, loads, &settings).unwrap();
    assert!(w.switches.len() >= 3, "{} switches", w.switches.len());
    assert_eq!(w.stalled, None);
    let mut foot_x = 0.0;
    let mut on = support;
    for sw in &w.switches {
        let (s, j, theta) = (sw.from, sw.to, sw.theta);
        assert_eq!(s, on);
        assert_ne!(s, j, "{sw:?}");
        // It lands on the ground.
        assert!(tip_on(s, j, theta).unwrap().y.abs() < 1e-9, "{sw:?}");
        let offset = tip_on(s, j, theta).unwrap().x;
        foot_x += offset;
        assert!(
            (sw.foot_x - foot_x).abs() < 1e-9,
            "{} vs {foot_x}",
            sw.foot_x
        );
        let skid = rate(|a| tip_on(s, j, a).unwrap().x, theta) * sw.omega.0;
        assert!(
            (sw.skid_speed - skid).abs() < 1e-7,
            "{} vs {skid}",
            sw.skid_speed
        );
        let before = rate(|a| origin_on(s, a).unwrap().x, theta) * sw.omega.0;
        let after = rate(|a| origin_on(j, a).unwrap().x, theta) * sw.omega.1;
        assert!(
            (sw.frame_speed.0 - before).abs() < 1e-7,
            "{sw:?} vs {before}"
        );
        assert!((sw.frame_speed.1 - after).abs() < 1e-7, "{sw:?} vs {after}");
        let pose = |f: usize| {
            walker
                .stand(f, theta, 0.0, None)
                .unwrap()
                .solve_new(theta)
                .unwrap()
        };
        let (ps, pj) = (pose(s), pose(j));
        let (i_s, i_j) = (
            cross_inertia(&walker, &ps, &ps, s),
            cross_inertia(&walker, &pj, &pj, j),
        );
        let i_js = cross_inertia(&walker, &pj, &ps, s);
        let omega_after = sw.omega.0 * i_js / i_j;
        assert!(
            (sw.omega.1 - omega_after).abs() < 1e-7 * omega_after.abs(),
            "{sw:?} vs {omega_after}"
        );
        let lost = 0.5 * i_s * sw.omega.0.powi(2) - 0.5 * i_j * omega_after.powi(2);
        assert!(lost > 0.0);
        assert!(
            (sw.energy_lost - lost).abs() < 1e-6 * lost,
            "{} vs {lost}",
            sw.energy_lost
        );
        on = j;
    }
    // Each sample names the support of its phase.
    let mut k = 0;
    for s in &w.samples {
        while k < w.switches.len() && w.switches[k].t <= s.t {
            k += 1;
        }
        let expected = if k == 0 {
            support
        } else {
            w.switches[k - 1].to
        };
        if k < w.switches.len() && (w.switches[k].t - s.t).abs() < 1e-9 {
            continue;
        }
        assert_eq!(s.support, expected, "t = {}", s.t);
    }
}

fn walk_settings(duration: f64, start: InitialState) -> WalkSettings {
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

/// Kinetic energy before a switch, ½·I(θ)·θ̇⁻², I from the exact stand on the old support.
fn kinetic_before(walker: &Spokes, sw: &linkdyn::walking::Switch) -> f64 {
    let linkage = walker.stand(sw.from, sw.theta, 0.0, None).unwrap();
    let pose = linkage.solve_new(sw.theta).unwrap();
    0.5 * walker.eom(linkage).unwrap().inertia_terms(&pose).0 * sw.omega.0 * sw.omega.0
}

/// Tip k standing on tip s of the three-spoke walker at θ, foot s at x = 0 (m).
fn tip3(s: usize, k: usize, theta: f64) -> Vec2 {
    let tip = rotate(theta, spoke_local(3, s));
    rotate(
        pitch_on(tip).unwrap(),
        rotate(theta, spoke_local(3, k)) - tip,
    )
}

/// The landing rules on the tables, as on the exact walk (`tests/walking_rules.rs`): three
/// spokes, whose plastic map would reverse the crank (ω⁺/ω⁻ = I_js/I_j < 0), stop at each
/// touch-down, the impact taking all of ½I_sθ̇⁻², and the drive restarts them on the new
/// foot; keeping the crank's speed instead carries θ̇ over.
#[test]
fn three_spokes_on_tables_stop_at_every_touch_down() {
    let walker = Spokes::new(3);
    let t = WalkTables::new(&walker, Ground::default(), &TableOptions::default()).unwrap();
    let drive = || -> Vec<Box<dyn Load>> { vec![Box::new(spokes::drive(TORQUE).unwrap())] };
    let s = walk_settings(1.0, InitialState::at_rest(0.0));
    let w = t.walk(0, drive(), &s).unwrap();
    assert_eq!(w.stalled, None);
    assert!(w.switches.len() >= 3, "{}", w.switches.len());
    let mut foot_x = 0.0;
    for sw in &w.switches {
        assert_eq!(sw.to, (sw.from + 1) % 3, "{sw:?}");
        assert!(sw.omega.0 < 0.0 && sw.omega.1 == 0.0, "{sw:?}");
        assert_eq!(sw.frame_speed.1, 0.0, "{sw:?}");
        let before = kinetic_before(&walker, sw);
        assert!(
            (sw.energy_lost - before).abs() < 1e-7 * before,
            "{sw:?} vs {before}"
        );
        let tip = tip3(sw.from, sw.to, sw.theta);
        assert!(tip.y.abs() < 1e-8, "{sw:?}");
        foot_x += tip.x;
        assert!((sw.foot_x - foot_x).abs() < 1e-8, "{sw:?} vs {foot_x}");
    }
    let mut kept = walk_settings(0.3, InitialState::at_rest(0.0));
    kept.impact = linkdyn::walking::ImpactLaw::CrankSpeedContinuous;
    let c = t.walk(0, drive(), &kept).unwrap();
    assert!(!c.switches.is_empty());
    for sw in &c.switches {
        assert_eq!(sw.omega.1, sw.omega.0, "{sw:?}");
        assert_eq!(sw.to, (sw.from + 1) % 3, "{sw:?}");
    }
}

/// Rolling backward into the rear spoke's touch-down with the drive pushing forward: the
/// old foot keeps the load (a switch 0 → 0 at rest, the landing tip behind it), and the
/// walk goes on forward on it to land on spoke 1.
#[test]
fn on_tables_a_backward_landing_keeps_the_old_foot() {
    let walker = Spokes::new(3);
    let t = WalkTables::new(&walker, Ground::default(), &TableOptions::default()).unwrap();
    let loads: Vec<Box<dyn Load>> = vec![Box::new(drive(TORQUE).unwrap())];
    let s = walk_settings(1.0, InitialState::new(0.0, 20.0));
    let w = t.walk(0, loads, &s).unwrap();
    assert_eq!(w.stalled, None);
    let (first, second) = (w.switches[0], w.switches[1]);
    assert_eq!((first.from, first.to), (0, 0), "{first:?}");
    assert!(first.omega.0 > 0.0 && first.omega.1 == 0.0, "{first:?}");
    let before = kinetic_before(&walker, &first);
    assert!(
        (first.energy_lost - before).abs() < 1e-7 * before,
        "{first:?}"
    );
    let tip = tip3(0, 2, first.theta);
    assert!(
        tip.y.abs() < 1e-8 && (first.foot_x - tip.x).abs() < 1e-8,
        "{first:?}"
    );
    assert!(first.foot_x < 0.0);
    assert_eq!((second.from, second.to), (0, 1), "{second:?}");
    assert!(second.omega.0 < 0.0);
    // Still standing at x = 0: the kept foot did not move.
    let tip = tip3(0, 1, second.theta);
    assert!((second.foot_x - tip.x).abs() < 1e-8, "{second:?}");
    for s in w.samples.iter().filter(|s| s.t < second.t) {
        assert_eq!(s.support, 0, "t = {}", s.t);
    }
}

/// Without a drive, the reversing landing leaves both feet down with gravity lifting
/// neither: the walk on tables stalls there and stops.
#[test]
fn on_tables_without_a_drive_the_reversing_landing_stalls() {
    let mut walker = Spokes::new(3);
    walker.torque = 0.0;
    let t = WalkTables::new(&walker, Ground::default(), &TableOptions::default()).unwrap();
    let loads: Vec<Box<dyn Load>> = vec![Box::new(drive(0.0).unwrap())];
    let s = walk_settings(1.0, InitialState::new(0.0, -5.0));
    let w = t.walk(0, loads, &s).unwrap();
    assert_eq!(w.switches.len(), 1, "{:?}", w.switches);
    let sw = w.switches[0];
    assert_eq!(w.stalled, Some(sw.t));
    assert_eq!((sw.from, sw.to, sw.omega.1), (0, 1, 0.0), "{sw:?}");
    assert!(w.samples.last().unwrap().t <= sw.t + 1e-12);
}

/// The landing decisions on tables are the exact walk's: walkers of three to five spokes
/// (whose plastic impacts can reverse the crank) from rest and rolling either way, driven
/// either way or not at all: the same support changes, the same rests.
#[test]
fn landing_decisions_on_tables_are_the_exact_walks() {
    let mut compared = 0;
    let mut rests = 0;
    for n in 3..=5 {
        for torque in [1.0, 0.0, -1.0] {
            let mut walker = Spokes::new(n);
            walker.torque = torque;
            let t = WalkTables::new(&walker, Ground::default(), &TableOptions::default()).unwrap();
            for omega in [-20.0, -5.0, 0.0, 5.0, 20.0] {
                let s = walk_settings(0.6, InitialState::new(0.0, omega));
                let Ok(exact) = linkdyn::walking::walk(&walker, &s) else {
                    continue;
                };
                let support = walker.first_support(0.0).unwrap();
                let loads: Vec<Box<dyn Load>> = vec![Box::new(drive(torque).unwrap())];
                let tab = t.walk(support, loads, &s).unwrap();
                assert_eq!(exact.summary.stalled.is_some(), tab.stalled.is_some());
                assert_eq!(
                    exact.switches.len(),
                    tab.switches.len(),
                    "{n} {torque} {omega}"
                );
                for (a, b) in exact.switches.iter().zip(&tab.switches) {
                    assert_eq!((a.from, a.to), (b.from, b.to), "{n} {torque} {omega}");
                    assert_eq!(a.omega.1 == 0.0, b.omega.1 == 0.0, "{a:?} {b:?}");
                    rests += usize::from(a.omega.1 == 0.0 && a.from == a.to);
                    compared += 1;
                }
            }
        }
    }
    eprintln!("{compared} switches compared, {rests} kept");
    assert!(compared > 20 && rests > 0, "{compared} {rests}");
}
