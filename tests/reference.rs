//! The reference mechanisms of `linkdyn::reference` assemble where and as documented.

use linkdyn::reference;
use linkdyn::walking::jansen;
use linkdyn::walking::jansen::JansenDimensions;
use linkdyn::{Linkage, Vec2};

/// DESIGN §4, reference pose at θ = 0, mm.
const FRONT: [(&str, f64, f64); 7] = [
    ("b", 9.000, 0.000),
    ("c", 44.601, 18.236),
    ("d", 27.500, 0.000),
    ("e", 44.601, -18.236),
    ("f", 47.157, -15.447),
    ("g", 64.258, -33.683),
    ("foot", 16.797, -53.618),
];

/// DESIGN §4, rear leg at θ = 0 (mm): P_rear(θ) = diag(−1, 1)·P_front(π − θ).
const REAR: [(&str, f64, f64); 6] = [
    ("b", 9.000, 0.000),
    ("c", -22.606, 24.516),
    ("e", -22.606, -24.516),
    ("f", -51.497, 7.012),
    ("g", -46.603, -17.504),
    ("foot", -35.228, -67.710),
];

fn leg_points(leg: &jansen::JansenLeg) -> [(&'static str, reference::BodyPoint); 7] {
    [
        ("b", leg.b),
        ("c", leg.c),
        ("d", leg.d),
        ("e", leg.e),
        ("f", leg.f),
        ("g", leg.g),
        ("foot", leg.foot),
    ]
}

#[test]
fn jansen_front_leg_reference_pose_matches_design_table() {
    let leg = jansen::jansen_leg(&JansenDimensions::default(), 0.0).unwrap();
    let cfg = leg.linkage.solve_new(0.0).unwrap();
    for ((name, p), (tname, x, y)) in leg_points(&leg).iter().zip(FRONT) {
        assert_eq!(*name, tname);
        let got = p.kinematics(&cfg).position;
        let want = Vec2::new(x, y) * 1e-3;
        assert!((got - want).norm() < 1e-6, "{name}: {got} vs {want} (m)");
    }
    // The parallelogram branch: g = f + e − D exactly.
    let pos = |p: reference::BodyPoint| p.kinematics(&cfg).position;
    assert!((pos(leg.g) - (pos(leg.f) + pos(leg.e) - pos(leg.d))).norm() < 1e-12);
}

#[test]
fn jansen_rear_leg_is_the_front_leg_mirrored_half_a_turn_on() {
    // Reach θ = π by marching from the reference pose (the branch must survive the march).
    let leg = jansen::jansen_leg(&JansenDimensions::default(), 0.0).unwrap();
    let cfg = leg.linkage.solve_new(std::f64::consts::PI).unwrap();
    let pts = leg_points(&leg);
    for (tname, x, y) in REAR {
        let (_, p) = pts.iter().find(|(n, _)| *n == tname).unwrap();
        let front = p.kinematics(&cfg).position;
        let got = Vec2::new(-front.x, front.y);
        let want = Vec2::new(x, y) * 1e-3;
        assert!((got - want).norm() < 1e-6, "{tname}: {got} vs {want} (m)");
    }
}

#[test]
fn jansen_leg_keeps_the_parallelogram_over_a_turn_and_reports_its_ids() {
    let leg = jansen::jansen_leg(&JansenDimensions::default(), 0.0).unwrap();
    assert_eq!(leg.linkage.body_count(), 8);
    assert_eq!(leg.linkage.loop_joints().len(), 3);
    assert_eq!(leg.foot.body, leg.links[6]);
    let mut cfg = leg.linkage.configuration();
    for k in 0..=720 {
        let th = -(k as f64) * std::f64::consts::TAU / 720.0;
        leg.linkage.solve(th, &mut cfg).unwrap();
        let pos = |p: reference::BodyPoint| p.kinematics(&cfg).position;
        let para = pos(leg.f) + pos(leg.e) - pos(leg.d);
        assert!((pos(leg.g) - para).norm() < 1e-12, "θ = {th}");
    }
}

#[test]
fn six_bars_assemble_over_full_turns_in_both_directions() {
    for sb in [
        reference::watt_six_bar(0.3).unwrap(),
        reference::stephenson_six_bar(-1.0).unwrap(),
    ] {
        assert_eq!(sb.linkage.body_count(), 6);
        assert_eq!(sb.linkage.loop_joints().len(), 2);
        let th0 = sb.linkage.reference_theta();
        for dir in [1.0, -1.0] {
            let mut cfg = sb.linkage.configuration();
            for k in 0..=360 {
                let th = th0 + dir * k as f64 * std::f64::consts::TAU / 360.0;
                sb.linkage.solve(th, &mut cfg).unwrap();
                assert!(sb.linkage.residual(&cfg) < 1e-12);
            }
            // Back where it started after a full turn: the same branch.
            let start = sb.linkage.reference();
            let out = sb.output.index();
            let d = (cfg.body(out).angle - start.body(out).angle).rem_euclid(std::f64::consts::TAU);
            assert!(d.min(std::f64::consts::TAU - d) < 1e-9);
            let e = sb.coupler_point.kinematics(&cfg).position;
            assert!((e - sb.coupler_point.kinematics(start).position).norm() < 1e-12);
        }
    }
}

#[test]
fn reference_four_bar_and_slider_crank_reject_what_cannot_assemble() {
    use linkdyn::{Assembly, Error};
    // Non-Grashof triple rocker that cannot reach θ = π.
    let r = reference::four_bar(0.1, 0.08, 0.05, 0.06, Assembly::Open, std::f64::consts::PI);
    assert!(matches!(r, Err(Error::ClosureFailed { .. })), "{r:?}");
    let r = reference::slider_crank(0.05, 0.02, 0.0, Assembly::Open, 1.0);
    assert!(matches!(r, Err(Error::ClosureFailed { .. })), "{r:?}");
    let r = reference::four_bar(0.1, -0.03, 0.09, 0.07, Assembly::Open, 0.0);
    assert!(matches!(r, Err(Error::InvalidParameter { .. })), "{r:?}");
    let dims = JansenDimensions {
        r8: f64::NAN,
        ..Default::default()
    };
    let r = jansen::jansen_leg(&dims, 0.0);
    assert!(matches!(r, Err(Error::InvalidParameter { .. })), "{r:?}");
}

/// The closed-form pose keeps each dyad's assembly mode: over a full turn it follows the
/// linkage's continuous solution. For a leg whose quadrilateral D-f-g-e is no rhombus
/// (`leg_sweep`'s r2 = 7, r3 = r5 = 39, r4 = r6 = 21 mm) the two roots of g come equally
/// far from D during the turn; picking the root farther from D at each angle, as the pose
/// once did, jumped the foot by centimetres there.
#[test]
fn jansen_pose_follows_the_continuous_linkage_over_a_turn() {
    let mm = 1e-3;
    for dims in [
        JansenDimensions::default(),
        JansenDimensions {
            r2: 7.0 * mm,
            r3: 39.0 * mm,
            r5: 39.0 * mm,
            r4: 21.0 * mm,
            r6: 21.0 * mm,
            ..JansenDimensions::default()
        },
    ] {
        let leg = jansen::jansen_leg(&dims, 0.0).unwrap();
        let mut cfg = leg.linkage.configuration();
        let mut worst: f64 = 0.0;
        for k in 0..=1440 {
            let th = k as f64 * std::f64::consts::TAU / 1440.0;
            leg.linkage.solve(th, &mut cfg).unwrap();
            let pose = dims.pose(jansen::LegMirror::AsGiven, th).unwrap();
            let pos = |p: reference::BodyPoint| p.kinematics(&cfg).position;
            for (closed, linkage) in [(pose.g, pos(leg.g)), (pose.foot, pos(leg.foot))] {
                worst = worst.max((closed - linkage).norm());
            }
        }
        assert!(worst < 1e-12, "{dims:?}: {worst:e} m");
    }
}
