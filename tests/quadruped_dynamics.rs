#![cfg(feature = "quadruped")]
//! Dynamics of the walking machine: identities the model must hold.

use linkdyn::quadruped::calibrate::{calibrate, CalibrationTargets};
use linkdyn::quadruped::*;
use linkdyn::{GeneralisedEom, Linkage};

#[path = "common/designs.rs"]
mod designs;
use designs::design_n_scaled;

fn design_n(arr: CrankArrangement) -> Machine {
    Machine::new(LegDimensions::design_n(), arr, MassAssumptions::default()).unwrap()
}

#[test]
fn c_is_half_di_dtheta_for_every_support_foot() {
    let m = design_n(CrankArrangement::A);
    for (k, leg) in Leg::ALL.into_iter().enumerate() {
        let th = -0.4 - 1.5 * k as f64;
        let sl = m.linkage(leg, th, 0.0, 0.0).unwrap();
        let eom = GeneralisedEom::new(sl.linkage.clone(), m.masses()).unwrap();
        let mut cfg = sl.linkage.configuration();
        let h = 1e-5;
        let mut i_at = |t: f64| {
            sl.linkage.solve(t, &mut cfg).unwrap();
            eom.inertia_terms(&cfg)
        };
        let (ip, _) = i_at(th + h);
        let (im, _) = i_at(th - h);
        let (i0, c0) = i_at(th);
        let fd = (ip - im) / (2.0 * h) * 0.5;
        assert!(
            (fd - c0).abs() < 1e-7 * i0,
            "{leg:?}: C = {c0}, ½dI/dθ ≈ {fd}"
        );
    }
}

#[test]
fn energy_balance_closes_over_a_five_second_walk() {
    let m = design_n(CrankArrangement::A);
    let w = m
        .walk(&WalkOptions {
            duration: 5.0,
            rtol: 1e-11,
            ..Default::default()
        })
        .unwrap();
    let input = w.samples.last().unwrap().drive_work;
    assert!(input > 0.1, "drive work {input}");
    let rel = w.energy_balance_error / input;
    assert!(
        rel < 1e-8,
        "energy balance error {} J = {rel:e} of the input work",
        w.energy_balance_error
    );
}

#[test]
fn plastic_impacts_lose_energy_and_crank_speed_continuous_keeps_omega() {
    let m = design_n(CrankArrangement::A);
    let w = m
        .walk(&WalkOptions {
            duration: 1.5,
            ..Default::default()
        })
        .unwrap();
    assert!(w.switches.len() >= 8);
    assert!(w.switches.iter().all(|s| s.energy_lost > 0.0));
    let w = m
        .walk(&WalkOptions {
            duration: 1.5,
            impact: ImpactLaw::CrankSpeedContinuous,
            ..Default::default()
        })
        .unwrap();
    assert!(w.switches.iter().all(|s| s.omega.0 == s.omega.1));
}

#[test]
fn support_order_and_switch_angles_of_the_reconstruction() {
    let m = design_n(CrankArrangement::A);
    let g = kinematic_gait(&m, 0.0, 1.0, 0.5f64.to_radians()).unwrap();
    let turns: Vec<f64> = g.switches.iter().map(|s| s.turn.to_degrees()).collect();
    let expect = [90.7, 177.5, 270.7, 357.5];
    assert_eq!(turns.len(), 4);
    for (a, e) in turns.iter().zip(expect) {
        assert!((a - e).abs() < 0.1, "switch at {a}°, design notes {e}°");
    }
    let mut seq = g.support_sequence();
    let i = seq.iter().position(|l| *l == Leg::LeftFront).unwrap();
    seq.rotate_left(i);
    assert_eq!(
        seq,
        vec![
            Leg::LeftFront,
            Leg::LeftRear,
            Leg::RightFront,
            Leg::RightRear
        ]
    );
    let g = kinematic_gait(&m, 0.0, 3.0, 0.5f64.to_radians()).unwrap();
    let within = |x: f64, r: f64| (x / r - 1.0).abs() < 0.02;
    assert!(
        within(g.advance_per_turn(), 0.1102),
        "{}",
        g.advance_per_turn()
    );
    assert!(within(g.stride_height(), 0.0146), "{}", g.stride_height());
    let (lo, hi) = g.range(|s| s.pitch.to_degrees());
    assert!(within(-lo, 0.46) && within(hi, 0.46), "{lo} {hi}");
}

#[test]
fn rerunning_the_calibration_finds_the_defaults() {
    // Start away from the defaults so the fit has work to do.
    let mut m = design_n(CrankArrangement::A);
    m.mass.carriage_mass = 0.30;
    m.mass.carriage_cg.x = -0.105;
    let c = calibrate(&m, &CalibrationTargets::default()).unwrap();
    assert!(c.iterations > 1);
    println!("{c:?}");
    assert!(
        (c.carriage_mass - DEFAULT_CARRIAGE_MASS).abs() < 1e-3,
        "{c:?}"
    );
    assert!(
        (c.carriage_cg_x - DEFAULT_CARRIAGE_CG_X).abs() < 1e-5,
        "{c:?}"
    );
}

/// A fit that cannot measure its steady speed, or cannot meet its targets, says so with
/// the setting or the residual, not a loop-closure error with a NaN residual.
#[test]
fn calibration_failures_name_the_setting_or_the_residual() {
    let m = design_n(CrankArrangement::A);
    // With no drive torque on level ground the machine cannot walk a turn: the orbit search
    // says it stalled, with the turn it tried.
    let idle = CalibrationTargets {
        torque: 0.0,
        ..Default::default()
    };
    match calibrate(&m, &idle) {
        Err(linkdyn::Error::Stalled {
            theta0, theta_end, ..
        }) => assert!((theta0 - theta_end - std::f64::consts::TAU).abs() < 1e-12),
        other => panic!("{other:?}"),
    }
    // Type C has crank angles where gravity holds the machine back on every slope up to
    // 45° downhill: there is no critical slope, and the error gives the bracket tried.
    let c = design_n(CrankArrangement::C);
    match calibrate(&c, &CalibrationTargets::default()) {
        Err(linkdyn::Error::RootNotBracketed {
            lo, hi, f_lo, f_hi, ..
        }) => {
            assert!(lo < 0.0 && hi > 0.0);
            assert!(
                f_lo.is_finite() && f_hi.is_finite() && f_hi <= 0.0,
                "{f_lo} {f_hi}"
            );
        }
        other => panic!("{other:?}"),
    }
}

/// Type C lands both front feet together: the plastic impact would drive the old support
/// foot into the ground, so both stay down, double support locks the machine and the impact
/// takes all the kinetic energy; the drive can lift neither foot from there, and the walk
/// ends with the stall time recorded (not a chatter of ever smaller impacts).
#[test]
fn type_c_stalls_in_double_support() {
    let m = Machine::new(
        LegDimensions::design_n(),
        CrankArrangement::C,
        MassAssumptions::default(),
    )
    .unwrap();
    let w = m.walk(&WalkOptions::default()).unwrap();
    let t = w.stalled.expect("type C stalls");
    assert!(t > 0.0 && t < 1.0, "stalled at {t}");
    let last = w.switches.last().unwrap();
    assert_eq!(last.t, t);
    assert_eq!(last.omega.1, 0.0);
    // All the kinetic energy before the impact, ½ I_s θ̇⁻², is lost.
    let from = m.linkage(last.from, last.theta, 0.0, 0.0).unwrap();
    let eom = m
        .eom(from.linkage.clone(), &WalkOptions::default())
        .unwrap();
    let i_s = eom
        .inertia_terms(&from.linkage.solve_new(last.theta).unwrap())
        .0;
    let kinetic = 0.5 * i_s * last.omega.0 * last.omega.0;
    assert!(kinetic > 0.0);
    assert!(
        (last.energy_lost - kinetic).abs() <= 1e-12 * kinetic,
        "{} vs {kinetic}",
        last.energy_lost
    );
    // Both feet of the switch are on the ground at the stall.
    let sl = m.linkage(last.to, last.theta, last.foot_x, 0.0).unwrap();
    let cfg = sl.linkage.solve_new(last.theta).unwrap();
    for leg in [last.from, last.to] {
        let foot = cfg
            .body(linkdyn::quadruped::bodies::leg_link(leg.index(), 8))
            .point(m.foot_local(leg));
        assert!(
            foot.position.y.abs() < 1e-9,
            "{leg:?} at {}",
            foot.position.y
        );
    }
    // The walk stops there, and types A and B never stall.
    assert!(w.samples.last().unwrap().t <= t + 1e-12);
    for arr in [CrankArrangement::A, CrankArrangement::B] {
        let m = Machine::new(LegDimensions::design_n(), arr, MassAssumptions::default()).unwrap();
        let w = m
            .walk(&WalkOptions {
                duration: 2.0,
                ..Default::default()
            })
            .unwrap();
        assert_eq!(w.stalled, None);
    }
}

/// A design-N variation (links within 20 %, arrangement C, 16° uphill) whose right legs'
/// g joint once took the other root in the closed-form pose than in the integrated
/// linkage: at the touch-down at t = 0.322 s the new support linkage, assembled from the
/// closed form, put the machine in another pose (pitch 0.018 → −0.31 rad, three feet
/// 5 cm under the ground) and the energy books were 5.5e-2 J out. With one assembly mode
/// per dyad the pose carries over and the books close.
#[test]
fn a_touch_down_keeps_the_pose_when_the_leg_is_no_rhombus() {
    let d = LegDimensions {
        r2: 0.010772841600000001,
        r3: 0.04221969600000001,
        r4: 0.02638676,
        r5: 0.040002079999999995,
        r6: 0.025780110000000002,
        r7: 0.0236666,
        r8: 0.029743850000000002,
        r9: 0.0279838,
        r10: 0.04714839,
        ..LegDimensions::design_n()
    };
    let m = Machine::new(d, CrankArrangement::C, MassAssumptions::default()).unwrap();
    let w = m
        .walk(&WalkOptions {
            torque: 0.01211972,
            slope: -0.2720514,
            duration: 0.4,
            theta0: 1.38146184,
            ..Default::default()
        })
        .unwrap();
    assert!(w.switches.len() >= 3, "{} switches", w.switches.len());
    assert!(
        w.energy_balance_error < 1e-8,
        "{:e} J",
        w.energy_balance_error
    );
    // No jump of the carriage: the crank axis moves less than 1 mm per 1 ms sample.
    for pair in w.samples.windows(2) {
        let jump = (pair[1].crank_axis - pair[0].crank_axis).norm();
        assert!(jump < 1e-3, "t = {}: crank axis moved {jump} m", pair[1].t);
        assert!(
            pair[1].feet.iter().all(|f| f.y > -1e-6),
            "t = {}: {:?}",
            pair[1].t,
            pair[1].feet
        );
    }
}

/// A design-N variation (arrangement B, links within 20 %) whose leg reaches a dead point
/// 0.05–0.1 s into the walk: the error says when, with the state there, around the
/// linkage's own `Singular`.
#[test]
fn a_dead_point_during_a_walk_comes_with_its_time() {
    let d = LegDimensions {
        r2: 0.009594709200000003,
        r3: 0.039836432,
        r4: 0.02753509,
        r5: 0.045014496,
        r6: 0.027257920000000005,
        r7: 0.028385840000000002,
        r8: 0.027544790000000003,
        r9: 0.028727130000000003,
        r10: 0.049649903999999995,
        ..LegDimensions::design_n()
    };
    let m = Machine::new(d, CrankArrangement::B, MassAssumptions::default()).unwrap();
    let e = m
        .walk(&WalkOptions {
            torque: 0.00776704,
            slope: 0.0230766,
            impact: ImpactLaw::CrankSpeedContinuous,
            duration: 0.2,
            theta0: 2.09132164,
            ..Default::default()
        })
        .unwrap_err();
    let linkdyn::Error::During {
        t, theta, omega, ..
    } = e
    else {
        panic!("{e:?}")
    };
    assert!(t > 0.05 && t < 0.1, "{e}");
    let linkdyn::Error::Singular { theta: at, .. } = *e.root() else {
        panic!("{e:?}")
    };
    assert_eq!(theta, at, "{e}");
    assert!(omega.is_finite() && omega < 0.0, "{e}");
    assert!(e.to_string().starts_with("at t = "), "{e}");
}

/// Two feet landing together in a cascade (a design-N variation of arrangement A, 11°
/// uphill, a weak drive): the support alternates between the front feet with θ̇ falling by
/// 2–4× per impact and the intervals with it (31, 17, 4.1, 2.4, 0.57 ms, …). Followed
/// impact by impact it fell below what the events resolve and a foot sank 0.1 mm into the
/// ground unseen; now the change that undoes the last one within 1 ms is taken as the
/// cascade's limit, both feet down at rest, and here the drive cannot lift either: the
/// machine stalls there, feet on or above the ground, its books closed.
#[test]
fn a_landing_cascade_ends_in_double_support_not_under_the_ground() {
    let d = design_n_scaled([
        1.0819021214350988,
        0.9170840984332717,
        1.0588654109143973,
        0.9983384058696845,
        0.9272478562587375,
        1.0638076384045136,
        0.9448497186630624,
        0.904652708233481,
        0.85,
    ]);
    let m = Machine::new(d, CrankArrangement::A, MassAssumptions::default()).unwrap();
    let w = m
        .walk(&WalkOptions {
            duration: 0.5,
            slope: -0.19795790784047634,
            torque: 0.002,
            theta0: 0.5815870345344053,
            ..Default::default()
        })
        .unwrap();
    let stalled = w
        .stalled
        .expect("the cascade ends at rest with no foot able to lift");
    assert!((stalled - 0.1138).abs() < 1e-3, "stalled at {stalled} s");
    let last = w.switches.last().unwrap();
    assert_eq!(last.omega.1, 0.0, "{last:?}");
    assert!(w.switches.len() <= 8, "{} switches", w.switches.len());
    for s in &w.samples {
        assert!(
            s.feet.iter().all(|f| f.y > -1e-9),
            "t = {}: {:?}",
            s.t,
            s.feet
        );
    }
    assert!(
        w.energy_balance_error < 1e-9,
        "{:e} J",
        w.energy_balance_error
    );
}
