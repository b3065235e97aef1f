//! Change points (issue 14): where a dyad's triangle flattens while the input goes on, two
//! assembly branches cross. A coasting mechanism must pass on the branch whose tangent
//! continues the incoming one (its energy stays constant), or, when asked, stop with
//! `Error::ChangePoint` located at the crossing. Before, the dyad kept its mode and the
//! motion took a kink there: a four-bar with s + l = p + q coasting at 2 rad/s lost 74 %
//! of its kinetic energy at the first crossing under DOPRI5 at rtol 1e-10.

mod common;

use common::four_bar_masses;
use linkdyn::integrate::{AdamsOptions, AdaptiveOptions, Dopri5Options, Rk4Options};
use linkdyn::simulate::{InitialState, Method, Simulation, SimulationOptions};
use linkdyn::{
    reference, Assembly, BodyId, ChangePoints, Error, GeneralisedEom, Linkage, MassProperties,
    PlanarBuilder, PlanarLinkage, SolverOptions, Vec2,
};
use std::f64::consts::PI;

/// Ground, crank, coupler, rocker (m), assembled open at θ = 0.5.
fn four_bar(r1: f64, r2: f64, r3: f64, r4: f64) -> PlanarLinkage {
    reference::four_bar(r1, r2, r3, r4, Assembly::Open, 0.5)
        .unwrap()
        .0
}

/// s + l = p + q: crank 0.03, coupler 0.08, rocker 0.05, ground 0.10; change point at π.
fn grashof_change_point() -> PlanarLinkage {
    four_bar(0.10, 0.03, 0.08, 0.05)
}

/// Crank 0.03, coupler 0.10, rocker 0.03, ground 0.10; change points at 0 and π.
fn parallelogram() -> PlanarLinkage {
    four_bar(0.10, 0.03, 0.10, 0.03)
}

fn stopping(pl: &PlanarLinkage) -> PlanarLinkage {
    pl.clone().with_options(SolverOptions {
        change_points: ChangePoints::Stop,
        ..Default::default()
    })
}

/// Largest |KE(t)/KE(0) − 1| over a coasting run of `duration` s from θ = 0.5 at
/// 2 rad/s, and the crank angle reached.
fn coast(
    pl: &PlanarLinkage,
    masses: Vec<MassProperties>,
    method: Method,
    duration: f64,
) -> (f64, f64) {
    let eom = GeneralisedEom::new(pl, masses).unwrap();
    let sim = Simulation::new(
        &eom,
        SimulationOptions {
            duration,
            output_interval: 1e-3,
            method,
        },
    )
    .unwrap();
    let mut ke0 = None;
    let mut worst = 0.0f64;
    let mut theta = 0.0;
    sim.run_with(InitialState::new(0.5, 2.0), |s| {
        let k0 = *ke0.get_or_insert(s.kinetic);
        worst = worst.max((s.kinetic / k0 - 1.0).abs());
        theta = s.theta;
    })
    .unwrap();
    (worst, theta)
}

fn dopri5() -> Method {
    Method::Dopri5(Dopri5Options {
        rtol: 1e-12,
        atol: [1e-14, 1e-14],
        ..Default::default()
    })
}

fn adams() -> Method {
    Method::Adams(AdamsOptions {
        adaptive: AdaptiveOptions {
            rtol: 1e-12,
            atol: [1e-14, 1e-14],
            ..Default::default()
        },
        ..Default::default()
    })
}

fn rk4(step: f64) -> Method {
    Method::Rk4(Rk4Options {
        step,
        ..Default::default()
    })
}

/// A slider-crank with crank `r` + offset `e` = rod (m): the crank pin reaches the rod's
/// length from the guide at θ = π/2, where the two slider positions meet.
fn change_point_slider_crank(r: f64, e: f64) -> PlanarLinkage {
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", 0.0);
    let rod = b.body("rod", -0.4);
    let slider = b.body("slider", 0.0);
    let g = BodyId::GROUND;
    let input = b.revolute(g, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(r, 0.0), rod, Vec2::zeros());
    b.revolute(rod, Vec2::new(r + e, 0.0), slider, Vec2::zeros());
    b.prismatic(
        g,
        Vec2::new(0.0, -e),
        Vec2::new(1.0, 0.0),
        slider,
        Vec2::zeros(),
        0.06,
    );
    b.input(input, 0.0);
    b.build().unwrap()
}

/// Ten crossings each: the Grashof change-point four-bar turns ten times past θ = π, the
/// parallelogram five times past 0 and π.
fn cases() -> Vec<(&'static str, PlanarLinkage, Vec<MassProperties>, f64)> {
    // The parallelogram coasts at 2 rad/s (its inertia is constant); the other four-bar
    // between 1.05 and 2 rad/s, about 4.8 s a turn.
    vec![
        (
            "s + l = p + q",
            grashof_change_point(),
            four_bar_masses(0.03, 0.08, 0.05),
            50.0,
        ),
        (
            "parallelogram",
            parallelogram(),
            four_bar_masses(0.03, 0.10, 0.03),
            16.5,
        ),
    ]
}

#[test]
fn coasting_through_ten_change_points_keeps_its_energy_dopri5_and_adams() {
    for (name, pl, masses, duration) in cases() {
        for (method_name, method) in [("DOPRI5", dopri5()), ("Adams", adams())] {
            let (drift, theta) = coast(&pl, masses.clone(), method, duration);
            let crossings =
                if name == "parallelogram" { 2.0 } else { 1.0 } * (theta - 0.5) / (2.0 * PI);
            assert!(
                crossings >= 9.5,
                "{name} {method_name}: only {crossings} crossings"
            );
            assert!(
                drift < 1e-9,
                "{name} {method_name}: kinetic energy off by {drift:e}"
            );
        }
    }
}

/// RK4 with steps from 1e-4 to 0.02 s. The parallelogram's inertia is constant, so RK4
/// is exact on it but for the crossings: its energy holds to 1e-9 at every step. On the
/// other four-bar RK4's own truncation error exceeds 1e-9 from 5 ms on; there its drift
/// must fall as h⁴ (a kink at each crossing would leave an error of order h).
#[test]
fn coasting_through_ten_change_points_keeps_its_energy_rk4() {
    for (name, pl, masses, duration) in cases() {
        let mut drifts = Vec::new();
        for step in [1e-4, 1e-3, 5e-3, 0.01, 0.02] {
            let (drift, _) = coast(&pl, masses.clone(), rk4(step), duration);
            println!("{name} RK4 h = {step}: {drift:e}");
            if name == "parallelogram" || step <= 1e-3 {
                assert!(
                    drift < 1e-9,
                    "{name} RK4 h = {step}: kinetic energy off by {drift:e}"
                );
            }
            drifts.push(drift);
        }
        if name != "parallelogram" {
            let order = (drifts[4] / drifts[3]).log2();
            assert!(order > 3.5, "{name}: RK4 drift falls as h^{order}");
        }
    }
}

/// One solve from just before to just after the crossing follows the smooth branch: the
/// rocker's angle continues its tangent (its rate has no jump), and the dyad's mode flips.
#[test]
fn one_solve_across_a_change_point_continues_the_tangent() {
    for pl in [grashof_change_point(), parallelogram()] {
        let mut cfg = pl.solve_new(PI - 0.05).unwrap();
        let before: Vec<_> = cfg.branch().modes().collect();
        let h_before = cfg.body(3).h;
        pl.solve(PI + 0.05, &mut cfg).unwrap();
        let after: Vec<_> = cfg.branch().modes().collect();
        assert_eq!(before.len(), 1);
        assert_eq!(
            after[0],
            before[0].reversed(),
            "the mode flips at the crossing"
        );
        // Symmetric about the crossing: the smooth branch has the same rocker rate at
        // θ* ± 0.05 to within its curvature; the kinked one has the opposite sign.
        let h_after = cfg.body(3).h;
        assert!(
            (h_after - h_before).abs() < 0.2 * h_before.abs(),
            "rocker rate {h_before} → {h_after}"
        );
        assert!(pl.residual(&cfg) < 1e-12);
    }
}

/// With `ChangePoints::Stop` the first crossing is reported where it is (θ = π), to
/// 1e-10 rad, naming the dyad's joints, from a single solve and from a run.
#[test]
fn stop_option_reports_the_first_crossing_located() {
    for (pl, at) in [(grashof_change_point(), PI), (parallelogram(), PI)] {
        let st = stopping(&pl);
        let mut cfg = st.solve_new(PI - 0.15).unwrap();
        let err = st.solve(PI + 0.1, &mut cfg).unwrap_err();
        let Error::ChangePoint {
            theta,
            joint,
            pivots,
            ..
        } = err
        else {
            panic!("expected a change point, got {err:?}");
        };
        assert!(
            (theta - at).abs() < 1e-10,
            "located at {theta}, expected {at}"
        );
        assert_eq!(joint, 2, "the coupler–rocker joint");
        assert_eq!(pivots, [1, 3]);
        assert!(err.to_string().contains("change point"));
    }
    let st = stopping(&parallelogram());
    let eom = GeneralisedEom::new(&st, four_bar_masses(0.03, 0.10, 0.03)).unwrap();
    let sim = Simulation::new(
        &eom,
        SimulationOptions {
            duration: 10.0,
            ..Default::default()
        },
    )
    .unwrap();
    let failure = sim.run(InitialState::new(0.5, 2.0)).unwrap_err();
    let Error::ChangePoint { theta, .. } = failure.error.root() else {
        panic!("expected a change point, got {:?}", failure.error);
    };
    assert!((theta - PI).abs() < 1e-10, "first crossing at {theta}");
}

/// A dead point is not a change point: driving a non-Grashof four-bar past its limit is
/// still an error, and a near miss (s + l = p + q + 1e-7) keeps its mode.
#[test]
fn dead_points_and_near_misses_are_not_crossings() {
    let near_miss = four_bar(0.10, 0.03, 0.08, 0.05 + 1e-7);
    let mut cfg = near_miss.solve_new(PI - 0.05).unwrap();
    let before: Vec<_> = cfg.branch().modes().collect();
    near_miss.solve(PI + 0.05, &mut cfg).unwrap();
    assert_eq!(cfg.branch().modes().collect::<Vec<_>>(), before);
    // 1e-7 short of s + l = p + q: no assembly in a small interval about π. One solve
    // across it must not jump it.
    let gap = four_bar(0.10, 0.03, 0.08, 0.05 - 1e-7);
    let mut cfg = gap.solve_new(PI - 0.05).unwrap();
    let err = gap.solve(PI + 0.05, &mut cfg).unwrap_err();
    match err {
        Error::DeadPoint { theta, .. } => assert!(theta < PI && theta > PI - 0.05, "{theta}"),
        Error::ClosureFailed { .. } | Error::Singular { .. } => {}
        e => panic!("expected a dead point, got {e:?}"),
    }
}

/// A slider-crank with crank + offset = rod: the crank pin reaches the guide's distance
/// of the rod at θ = π/2, where the two slider positions meet (an RRP change point).
#[test]
fn slider_crank_change_point_is_crossed_smoothly_or_reported() {
    let (r, e) = (0.03, 0.02);
    let l = r + e;
    let pl = change_point_slider_crank(r, e);
    let mut cfg = pl.solve_new(PI / 2.0 - 0.05).unwrap();
    let before: Vec<_> = cfg.branch().modes().collect();
    pl.solve(PI / 2.0 + 0.05, &mut cfg).unwrap();
    let after: Vec<_> = cfg.branch().modes().collect();
    assert_eq!(after[0], before[0].reversed());
    let st = stopping(&pl);
    let mut cfg = st.solve_new(PI / 2.0 - 0.05).unwrap();
    let err = st.solve(PI / 2.0 + 0.05, &mut cfg).unwrap_err();
    let Error::ChangePoint { theta, .. } = err else {
        panic!("expected a change point, got {err:?}");
    };
    assert!((theta - PI / 2.0).abs() < 1e-10, "{theta}");
    // Coasting through ten crossings keeps the energy.
    let masses = vec![
        MassProperties::massless(),
        MassProperties::uniform_bar(0.1, Vec2::zeros(), Vec2::new(r, 0.0)).unwrap(),
        MassProperties::uniform_bar(0.2, Vec2::zeros(), Vec2::new(l, 0.0)).unwrap(),
        MassProperties::point(0.3, Vec2::zeros()).unwrap(),
    ];
    let (drift, _) = coast(&pl, masses, dopri5(), 2.0 * PI * 10.0 / 2.0 + 0.5);
    assert!(drift < 1e-9, "kinetic energy off by {drift:e}");
}

/// A change point does not end the input range. The parallelogram turns fully; the
/// s + l = p + q four-bar passes one crossing a turn, so it comes back mirrored after
/// one turn and to its pose after two (period 4π): every input is reached, but no
/// single turn repeats. With `ChangePoints::Stop` the range ends at the crossings.
#[test]
fn change_points_do_not_end_the_input_range() {
    assert_eq!(
        parallelogram().input_range(0.5).unwrap(),
        linkdyn::InputInterval::FullTurn
    );
    assert_eq!(
        grashof_change_point().input_range(0.5).unwrap(),
        linkdyn::InputInterval::Unbounded {
            min: None,
            max: None
        }
    );
    let pl = grashof_change_point();
    let (a, mut b) = (pl.solve_new(0.5).unwrap(), pl.solve_new(0.5).unwrap());
    pl.solve(0.5 + 4.0 * PI, &mut b).unwrap();
    for i in 1..4 {
        let e = (a.body(i).angle - b.body(i).angle).rem_euclid(2.0 * PI);
        assert!(e.min(2.0 * PI - e) < 1e-9, "body {i} after two turns: {e}");
    }
    let st = stopping(&grashof_change_point());
    match st.input_range(0.5).unwrap() {
        linkdyn::InputInterval::Limited { min, max } => {
            assert!((max - PI).abs() < 1e-9, "ends at {max}");
            assert!((min + PI).abs() < 1e-9, "starts at {min}");
        }
        other => panic!("expected a limited range, got {other:?}"),
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]

    /// Four-bars within 1e-6 m of s + l = p + q (a crank–rocker whose rocker is
    /// p + q − s − l + δ short of the change point), coasting at 2 rad/s across θ = π:
    /// each either keeps its kinetic energy to 1e-8 relative (a crossing, a near miss
    /// turned sharply) or stops with a typed error (the gap between two dead points).
    #[test]
    fn near_change_point_four_bars_conserve_energy_or_stop_typed(
        crank in 0.02f64..0.04,
        coupler in 0.07f64..0.09,
        ground in 0.09f64..0.11,
        delta in -1e-6f64..1e-6,
    ) {
        let rocker = crank + ground - coupler + delta;
        proptest::prop_assume!(rocker > 0.02);
        let pl = four_bar(ground, crank, coupler, rocker);
        let eom = GeneralisedEom::new(&pl, four_bar_masses(crank, coupler, rocker)).unwrap();
        let sim = Simulation::new(
            &eom,
            SimulationOptions {
                duration: 3.0,
                output_interval: 1e-2,
                // Coasting into a dead point, I(θ) grows without bound and θ̇ falls to 0:
                // the run creeps towards it until the step budget is spent.
                method: Method::Dopri5(Dopri5Options {
                    rtol: 1e-12,
                    atol: [1e-14, 1e-14],
                    max_steps: 20_000,
                    ..Default::default()
                }),
            },
        )
        .unwrap();
        let mut ke0 = None;
        let mut worst = 0.0f64;
        let mut theta = 0.0;
        let run = sim.run_with(InitialState::new(0.5, 2.0), |s| {
            let k0 = *ke0.get_or_insert(s.kinetic);
            worst = worst.max((s.kinetic / k0 - 1.0).abs());
            theta = s.theta;
        });
        match run {
            Ok(_) => {
                proptest::prop_assert!(theta > std::f64::consts::PI + 0.5, "θ reached {theta}");
                proptest::prop_assert!(worst < 1e-8, "δ = {delta:e}: energy off by {worst:e}");
            }
            Err(f) => {
                let e = f.error.root();
                proptest::prop_assert!(
                    matches!(
                        e,
                        Error::DeadPoint { .. }
                            | Error::Singular { .. }
                            | Error::ClosureFailed { .. }
                            | Error::StepSizeUnderflow { .. }
                            | Error::TooManySteps { .. }
                    ),
                    "δ = {delta:e}: {e:?}"
                );
                // Only a rocker too short to pass (a gap between two dead points) may stop.
                proptest::prop_assert!(delta < 0.0, "δ = {delta:e}: {e:?}");
            }
        }
    }
}

/// Found in review: a solve that lands exactly on the crossing (θ = `PI`, where the
/// s + l = p + q four-bar's margin is zero to round-off) must leave the next solve on the
/// smooth branch, forwards and back; before, the next solve took the kink.
#[test]
fn a_solve_exactly_on_the_crossing_keeps_the_smooth_branch() {
    let pl = grashof_change_point();
    let through = |path: &[f64]| {
        let mut cfg = pl.solve_new(path[0]).unwrap();
        for &th in &path[1..] {
            pl.solve(th, &mut cfg).unwrap();
        }
        cfg
    };
    let direct = through(&[PI - 0.05, PI + 0.05]);
    let via = through(&[PI - 0.05, PI, PI + 0.05]);
    let back = through(&[PI - 0.05, PI, PI - 0.05]);
    let start = through(&[PI - 0.05]);
    let from_on = through(&[PI, PI + 0.05]);
    for (name, cfg, reference) in [
        ("via θ*", &via, &direct),
        ("back from θ*", &back, &start),
        ("from θ*", &from_on, &direct),
    ] {
        for i in 1..4 {
            let e = (cfg.body(i).angle - reference.body(i).angle).abs();
            assert!(e < 1e-9, "{name}: body {i} off by {e}");
            assert!(
                (cfg.body(i).h - reference.body(i).h).abs() < 1e-6,
                "{name}: h of {i}"
            );
        }
    }
}

/// Found in review: where the margin is exactly zero (the parallelogram at θ = π, the
/// slider-crank with crank + offset = rod at π/2) the bridge must still be taken instead
/// of a dead-point error at the crossing itself.
#[test]
fn a_margin_of_exactly_zero_is_bridged() {
    let pl = parallelogram();
    let mut cfg = pl.solve_new(PI - 0.05).unwrap();
    pl.solve(PI, &mut cfg).unwrap();
    assert!(pl.residual(&cfg) < 1e-12);
    let sc = change_point_slider_crank(0.03, 0.02);
    let mut cfg = sc.solve_new(PI / 2.0 - 0.05).unwrap();
    sc.solve(PI / 2.0, &mut cfg).unwrap();
    assert!(sc.residual(&cfg) < 1e-12);
}

/// Found in review: two dyads whose change points coincide — a crank driving a
/// parallelogram whose rocker drives a second one in phase — failed with `Singular` near
/// the common crossing (the probes locating the second dyad's crossing placed the first
/// with the checked closed form). Both rockers now turn with the crank through π, in one
/// solve and in small steps, and the motion coasts with its energy.
#[test]
fn two_coincident_change_points_are_crossed() {
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", 0.5);
    let coupler = b.body("coupler", 0.0);
    let rocker = b.body("rocker", 0.5);
    let coupler2 = b.body("coupler 2", 0.0);
    let rocker2 = b.body("rocker 2", 0.5);
    let g = BodyId::GROUND;
    let input = b.revolute(g, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(0.03, 0.0), coupler, Vec2::zeros());
    b.revolute(coupler, Vec2::new(0.10, 0.0), rocker, Vec2::new(0.03, 0.0));
    b.revolute(g, Vec2::new(0.10, 0.0), rocker, Vec2::zeros());
    b.revolute(rocker, Vec2::new(0.03, 0.0), coupler2, Vec2::zeros());
    b.revolute(
        coupler2,
        Vec2::new(0.10, 0.0),
        rocker2,
        Vec2::new(0.03, 0.0),
    );
    b.revolute(g, Vec2::new(0.20, 0.0), rocker2, Vec2::zeros());
    b.input(input, 0.5);
    let pl = b.build().unwrap();
    assert_eq!(pl.branches().len(), 2);
    let check = |cfg: &linkdyn::Configuration, th: f64| {
        for body in [3, 5] {
            let e = (cfg.body(body).angle - th + PI).rem_euclid(2.0 * PI) - PI;
            assert!(e.abs() < 1e-9, "θ = {th}: body {body} off by {e}");
        }
        assert!(pl.residual(cfg) < 1e-12);
    };
    for th in [3.09, PI, 3.2, 2.0 * PI, 7.0] {
        check(&pl.solve_new(th).unwrap(), th);
    }
    let mut cfg = pl.solve_new(PI - 0.01).unwrap();
    for k in 0..=40 {
        let th = PI - 0.01 + 5e-4 * k as f64;
        pl.solve(th, &mut cfg).unwrap();
        check(&cfg, th);
    }
    let masses = vec![
        MassProperties::massless(),
        MassProperties::uniform_bar(0.1, Vec2::zeros(), Vec2::new(0.03, 0.0)).unwrap(),
        MassProperties::uniform_bar(0.3, Vec2::zeros(), Vec2::new(0.10, 0.0)).unwrap(),
        MassProperties::uniform_bar(0.1, Vec2::zeros(), Vec2::new(0.03, 0.0)).unwrap(),
        MassProperties::uniform_bar(0.3, Vec2::zeros(), Vec2::new(0.10, 0.0)).unwrap(),
        MassProperties::uniform_bar(0.1, Vec2::zeros(), Vec2::new(0.03, 0.0)).unwrap(),
    ];
    let (drift, theta) = coast(&pl, masses, dopri5(), 8.0);
    assert!(theta > 0.5 + 4.0 * PI, "θ reached {theta}");
    assert!(drift < 1e-9, "kinetic energy off by {drift:e}");
}
