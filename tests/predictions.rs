#![cfg(feature = "quadruped")]
//! The wooden horse's figures, locked: each against a band around the value the model gives
//! today (docs/results.md), and, where we agree with the paper, against the paper's.
//!
//! A change of the model, the masses or the steady-state definition that moves one of these
//! must come with a change of results.md and of the band here, argued in its commit.
//! The steady figures are those of the walk's periodic orbit over one crank turn
//! (`Machine::periodic_orbit`), as `examples/wooden_horse` reports them.

use linkdyn::quadruped::calibrate::{critical_slope, CYCLE_SAMPLES};
use linkdyn::quadruped::*;
use std::sync::OnceLock;

fn machine(arrangement: CrankArrangement) -> Machine {
    Machine::new(
        LegDimensions::design_n(),
        arrangement,
        MassAssumptions::default(),
    )
    .expect("design N builds")
}

fn options() -> WalkOptions {
    WalkOptions {
        rtol: 1e-10,
        ..Default::default()
    }
}

/// The steady walk of `arrangement` under `options`, from a first guess of θ̇ (rad/s).
fn orbit(arrangement: CrankArrangement, options: WalkOptions, guess: f64) -> WalkOrbit {
    machine(arrangement)
        .periodic_orbit(&options, guess, 1e-12)
        .expect("a steady walk")
}

/// The crank-drive orbit of arrangement A, shared by the tests that read it.
fn orbit_a() -> &'static WalkOrbit {
    static ORBIT: OnceLock<WalkOrbit> = OnceLock::new();
    ORBIT.get_or_init(|| orbit(CrankArrangement::A, options(), -30.0))
}

/// `value` within `rel` (relative) of `centre`.
#[track_caller]
fn within(what: &str, value: f64, centre: f64, rel: f64) {
    assert!(
        (value - centre).abs() <= rel * centre.abs(),
        "{what}: {value} is not within {:.1} % of {centre}",
        100.0 * rel
    );
}

#[test]
fn kinematic_figures_match_the_paper_and_today() {
    let gait = kinematic_gait(
        &machine(CrankArrangement::A),
        0.0,
        3.0,
        0.25f64.to_radians(),
    )
    .expect("gait");
    let (stroke, stride) = (gait.advance_per_turn(), gait.stride_height());
    let (pmin, pmax) = gait.range(|s| s.pitch.to_degrees());
    within("stroke (m), today", stroke, 0.1102, 0.002);
    within("stroke (m), paper ≈ 0.11", stroke, 0.11, 0.02);
    within("stride height (m), today", stride, 0.0146, 0.01);
    within("stride height (m), paper ≈ 0.015", stride, 0.015, 0.05);
    within("pitch min (deg), today", pmin, -0.457, 0.01);
    within("pitch max (deg), today", pmax, 0.463, 0.01);
    within("pitch min (deg), paper ≈ −0.5", pmin, -0.5, 0.10);
    within("pitch max (deg), paper ≈ +0.5", pmax, 0.5, 0.10);
    let mut seq = gait.support_sequence();
    let lf = seq
        .iter()
        .position(|l| *l == Leg::LeftFront)
        .expect("LF supports");
    seq.rotate_left(lf);
    assert_eq!(
        seq,
        [
            Leg::LeftFront,
            Leg::LeftRear,
            Leg::RightFront,
            Leg::RightRear
        ],
        "the paper's support sequence"
    );
}

#[test]
fn critical_slope_is_the_fitted_three_degrees() {
    let gamma = critical_slope(&machine(CrankArrangement::A), CYCLE_SAMPLES)
        .expect("critical slope")
        .to_degrees();
    within(
        "critical slope (deg), paper ≈ 3 (fitted)",
        gamma,
        3.0,
        0.002,
    );
}

#[test]
fn crank_drive_speeds_are_the_fitted_thirty_rad_s_and_our_carriage_speed() {
    let o = orbit_a();
    let crank = -o.crank.mean_speed;
    within("crank speed (rad/s), paper 30 (fitted)", crank, 30.0, 0.002);
    // The paper's 0.70 m/s does not follow from its 30 rad/s and 0.11 m stroke (0.53 m/s):
    // we lock ours and that the disagreement stays.
    let v = o.carriage_speed;
    within("carriage speed, crank drive (m/s), today", v, 0.526, 0.01);
    assert!(
        v < 0.8 * 0.70,
        "crank-drive speed {v} m/s now near the paper's 0.70"
    );
    // The paper's runs are steady after 1.5 s; ours come within 1e-3 of the orbit later,
    // at λ ≈ 0.67 per turn.
    within(
        "multiplier per turn, today",
        o.crank.multiplier,
        0.6718,
        0.002,
    );
    let settle = machine(CrankArrangement::A)
        .settling_time(&options(), o, 1e-3)
        .expect("settles");
    within(
        "time from rest to 1e-3 of the orbit (s), today",
        settle,
        4.10,
        0.02,
    );
    assert!(settle > 1.5, "now as fast as the paper's 1.5 s: {settle} s");
}

#[test]
fn wheel_drive_speed_and_its_ratio_to_the_crank_drive() {
    let wheel = orbit(
        CrankArrangement::A,
        WalkOptions {
            drive: Drive::WheelShaft,
            ..options()
        },
        -20.0,
    );
    let (vw, va) = (wheel.carriage_speed, orbit_a().carriage_speed);
    within("carriage speed, wheel drive (m/s), today", vw, 0.376, 0.01);
    // At the orbit the wheel drive is 4.5 % faster than the paper's 0.36 m/s (the 5 s
    // window of the first edition gave 0.366, +1.5 %).
    within(
        "carriage speed, wheel drive (m/s), paper 0.36",
        vw,
        0.36,
        0.05,
    );
    within("wheel/crank speed ratio, today", vw / va, 0.715, 0.01);
    assert!(vw < va, "the paper's ordering: the wheel drive is slower");
}

#[test]
fn downhill_speed_at_four_degrees_without_torque() {
    let down = |deg: f64| {
        let o = WalkOptions {
            torque: 0.0,
            slope: deg.to_radians(),
            ..options()
        };
        orbit(CrankArrangement::A, o, -30.0).carriage_speed
    };
    let v = down(4.0);
    within("downhill speed at 4° (m/s), today", v, 0.599, 0.01);
    // The paper's 0.60 m/s comes without a slope; the slope that gives it is ours to lock.
    let v2 = down(4.25);
    let slope = 4.0 + (0.60 - v) / (v2 - v) * 0.25;
    within(
        "slope (deg) giving 0.60 m/s downhill, today",
        slope,
        4.01,
        0.0125,
    );
}

#[test]
fn rear_foot_landings_cost_twelve_times_front_foot_landings_and_the_foot_pulls() {
    let o = orbit_a();
    let mean = |side: LegSide| {
        let lost: Vec<f64> = o
            .walk
            .switches
            .iter()
            .filter(|s| s.to.side() == side)
            .map(|s| s.energy_lost)
            .collect();
        lost.iter().sum::<f64>() / lost.len() as f64
    };
    let ratio = mean(LegSide::Rear) / mean(LegSide::Front);
    within("rear / front landing loss, today", ratio, 11.8, 0.03);
    let turn = &o.walk.samples;
    let pulls = turn.iter().filter(|s| s.foot_force.y < 0.0).count();
    let pull = pulls as f64 / turn.len() as f64;
    within(
        "share of the steady turn the foot pulls, today",
        pull,
        0.657,
        0.03,
    );
}

#[test]
fn arrangements_a_and_b_walk_b_faster_and_c_stalls() {
    let b = orbit(CrankArrangement::B, options(), -60.0);
    let (va, vb) = (orbit_a().carriage_speed, b.carriage_speed);
    within("arrangement B speed (m/s), today", vb, 0.924, 0.01);
    assert!(
        vb > 1.5 * va,
        "B ({vb} m/s) is no longer much faster than A ({va} m/s)"
    );
    let c = machine(CrankArrangement::C)
        .walk(&WalkOptions {
            duration: 1.0,
            ..options()
        })
        .expect("C's walk ends in a stall, not an error");
    let t = c.stalled.expect("arrangement C stalls in double support");
    within("arrangement C stall time (s), today", t, 0.122, 0.01);
    let steady = machine(CrankArrangement::C).periodic_orbit(&options(), -30.0, 1e-12);
    assert!(
        matches!(steady, Err(linkdyn::Error::Stalled { .. })),
        "C has no steady walk: {steady:?}"
    );
}

/// The documented alternative (issue 18, item 6): with `MassAssumptions::pushing_feet` and
/// its bearing friction the support foot pushes over the whole steady turn — sampled every
/// 0.2 ms here, five times as densely as the scan that found it — with |Fₜ/Fₙ| ≤ 0.8, and
/// the figures are locked to what docs/results.md reports for it.
#[test]
fn the_pushing_feet_alternative_keeps_the_foot_on_the_ground() {
    let m = Machine::new(
        LegDimensions::design_n(),
        CrankArrangement::A,
        MassAssumptions::pushing_feet(),
    )
    .expect("design N builds");
    let options = WalkOptions {
        bearing_friction: PUSHING_FEET_BEARING_FRICTION,
        output_interval: 2e-4,
        ..options()
    };
    let o = m
        .periodic_orbit(&options, -14.0, 1e-12)
        .expect("a steady walk");
    let worst_ratio = o
        .walk
        .samples
        .iter()
        .map(|s| {
            assert!(
                s.foot_force.y > 0.0,
                "the foot pulls at t = {}: {:?}",
                s.t,
                s.foot_force
            );
            (s.foot_force.x / s.foot_force.y).abs()
        })
        .fold(0.0, f64::max);
    assert!(worst_ratio <= 0.8, "needs |Ft/Fn| = {worst_ratio}");
    within(
        "crank speed (rad/s), pushing feet",
        -o.crank.mean_speed,
        14.14,
        0.01,
    );
    within(
        "carriage speed (m/s), pushing feet",
        o.carriage_speed,
        0.248,
        0.01,
    );
    let gamma = critical_slope(&m, CYCLE_SAMPLES)
        .expect("critical slope")
        .to_degrees();
    within("critical slope (deg), pushing feet", gamma, 6.87, 0.005);
    // From rest the drive starts it (friction is nil at rest), slowly: it creeps through
    // the first stance for about 1.5 s.
    let start = m
        .walk(&WalkOptions {
            duration: 4.0,
            output_interval: 1e-3,
            ..options
        })
        .expect("walks");
    let end = start.samples.last().expect("samples");
    assert!(
        start.stalled.is_none() && end.theta < -2.0 * std::f64::consts::TAU,
        "from rest: {:?}, θ = {} rad after 4 s",
        start.stalled,
        end.theta
    );
}
