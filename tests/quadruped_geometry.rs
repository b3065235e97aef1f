#![cfg(feature = "quadruped")]
use linkdyn::quadruped::*;
use linkdyn::{Linkage, Vec2};

fn mm(x: f64, y: f64) -> Vec2 {
    Vec2::new(x, y) * 1e-3
}

#[test]
fn reference_pose_table_of_design_notes() {
    let d = LegDimensions::design_n();
    let f = d.leg_pose(LegSide::Front, 0.0).unwrap();
    let r = d.leg_pose(LegSide::Rear, 0.0).unwrap();
    let table = [
        (f.b, mm(9.0, 0.0), r.b, mm(9.0, 0.0)),
        (f.c, mm(44.601, 18.236), r.c, mm(-22.606, 24.516)),
        (f.e, mm(44.601, -18.236), r.e, mm(-22.606, -24.516)),
        (f.f, mm(47.157, -15.447), r.f, mm(-51.497, 7.012)),
        (f.g, mm(64.258, -33.683), r.g, mm(-46.603, -17.504)),
        (f.foot, mm(16.797, -53.618), r.foot, mm(-35.228, -67.710)),
    ];
    for (i, (a, ea, b, eb)) in table.iter().enumerate() {
        // The table is printed to 1e-3 mm: agreement within half a unit of its last digit.
        assert!((a - ea).norm() < 0.8e-6, "front row {i}: {a} vs {ea}");
        assert!((b - eb).norm() < 0.8e-6, "rear row {i}: {b} vs {eb}");
    }
}

#[test]
fn whole_machine_matches_closed_form_and_has_mobility_one() {
    let m = Machine::new(
        LegDimensions::design_n(),
        CrankArrangement::A,
        MassAssumptions::default(),
    )
    .unwrap();
    assert_eq!(m.topology().mobility(), 1);
    assert_eq!(m.topology().links, 28);
    assert_eq!(m.topology().lower_pairs, 40);
    let theta0 = -0.3;
    let support = m.support_leg(theta0).unwrap();
    let sl = m.linkage(support, theta0, 0.05, 0.0).unwrap();
    assert_eq!(sl.linkage.topology().mobility(), 1);
    assert_eq!(sl.linkage.body_count(), 28);
    let mut cfg = sl.linkage.configuration();
    for k in 0..40 {
        let th = theta0 - 0.01 * k as f64;
        sl.linkage.solve(th, &mut cfg).unwrap();
        let pose = m.frame_pose(support, th, 0.05).unwrap();
        assert!((cfg.body(bodies::FRAME).angle - pose.pitch).abs() < 1e-12);
        assert!((cfg.body(bodies::FRAME).origin - pose.origin).norm() < 1e-12);
        for leg in Leg::ALL {
            let lp = m.leg_pose(leg, th).unwrap();
            let foot = cfg
                .body(bodies::leg_link(leg.index(), 8))
                .point(m.foot_local(leg))
                .position;
            assert!((foot - pose.world(lp.foot)).norm() < 1e-12);
        }
        assert!(sl.linkage.residual(&cfg) < 1e-12);
    }
}

/// A leg design (design N with its links varied by up to 25 %) whose left-front foot at
/// θ = 0 is closer to the wheel axle than the wheel radius: that foot cannot stand with
/// the wheel on the ground, so it is no support candidate, and another foot carries the
/// machine. (`support_leg` used to fail outright on the first foot that could not stand.)
#[test]
fn a_foot_that_cannot_stand_is_no_support_candidate() {
    let d = LegDimensions {
        r2: 0.00992997,
        r3: 0.03466356,
        r4: 0.0271833625,
        r5: 0.04671086,
        r6: 0.029429525,
        r7: 0.030082975,
        r8: 0.0251221875,
        r9: 0.0291686,
        r10: 0.0491536125,
        ..LegDimensions::design_n()
    };
    let m = Machine::new(d, CrankArrangement::A, MassAssumptions::default()).unwrap();
    let refused: Vec<Leg> = Leg::ALL
        .into_iter()
        .filter(|&l| {
            matches!(
                m.frame_pose(l, 0.0, 0.0),
                Err(linkdyn::Error::ClosureFailed { .. })
            )
        })
        .collect();
    assert!(!refused.is_empty(), "some foot cannot stand at θ = 0");
    let support = m.support_leg(0.0).unwrap();
    assert!(!refused.contains(&support), "{support:?} in {refused:?}");
    let pose = m.frame_pose(support, 0.0, 0.0).unwrap();
    let heights = m.foot_heights(support, 0.0).unwrap();
    assert!(pose.pitch.is_finite() && heights.iter().all(|h| h.is_finite()));
    let walk = m
        .walk(&WalkOptions {
            duration: 0.5,
            ..Default::default()
        })
        .unwrap();
    // This design stalls on a double landing at t ≈ 0.20 s (both feet down, neither
    // lifts under the default torque): the walk ends there, its books closed.
    let last = walk.samples.last().unwrap().t;
    let end = walk.stalled.unwrap_or(0.5);
    assert!(
        last <= end && end - last < 1e-3,
        "last sample {last} s, end {end} s"
    );
    assert!(
        walk.energy_balance_error < 1e-9,
        "{:e}",
        walk.energy_balance_error
    );
}
