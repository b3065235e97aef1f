#![cfg(feature = "quadruped")]
//! The walking machine's ground forces from the whole-machine momentum balance
//! (`WalkSample::foot_force`, `wheel_force`) against the joint reactions of the same
//! support linkage from `forces` (the ground reactions at the foot pin and the wheel's
//! rolling contact), over the first support phase of a walk.

use linkdyn::forces::ForceAnalysis;
use linkdyn::quadruped::*;
use linkdyn::{JointKind, Linkage};

#[test]
fn ground_reactions_match_the_momentum_balance_over_a_support_phase() {
    let m = Machine::new(
        LegDimensions::design_n(),
        CrankArrangement::A,
        MassAssumptions::default(),
    )
    .unwrap();
    let options = WalkOptions {
        duration: 0.4,
        output_interval: 2e-3,
        ..Default::default()
    };
    let walk = m.walk(&options).unwrap();
    let t_switch = walk.switches.first().map_or(f64::INFINITY, |s| s.t);
    let support = m.support_leg(options.theta0).unwrap();
    let sl = m.linkage(support, options.theta0, 0.0, 0.0).unwrap();
    let eom = m.eom(sl.linkage.clone(), &options).unwrap();
    let fa = ForceAnalysis::new(&eom).unwrap();
    let rolling = eom
        .linkage()
        .joints()
        .iter()
        .position(|j| matches!(j.kind, JointKind::Rolling { .. }))
        .unwrap();
    let mut cfg = eom.linkage().configuration();
    let mut r = fa.workspace();
    let (mut worst, mut scale, mut n) = (0.0f64, 0.0f64, 0usize);
    for s in walk
        .samples
        .iter()
        .filter(|s| s.t < t_switch && s.support == support)
    {
        eom.linkage().solve(s.theta, &mut cfg).unwrap();
        fa.reactions_into(s.t, s.omega, s.alpha, &cfg, &mut r)
            .unwrap();
        let ground: Vec<_> = r.ground_reactions().collect();
        assert_eq!(ground.len(), 2, "foot pin and wheel contact");
        let foot = ground.iter().find(|g| g.joint == sl.foot_joint).unwrap();
        let wheel = ground.iter().find(|g| g.joint.index() == rolling).unwrap();
        worst = worst
            .max((foot.force - s.foot_force).norm())
            .max((wheel.force - s.wheel_force).norm());
        scale = scale.max(s.foot_force.norm()).max(s.wheel_force.norm());
        // θ̈ is the free acceleration under the walk's own drive torque: no extra effort.
        assert!(r.drive().abs() < 1e-9, "drive effort {}", r.drive());
        n += 1;
    }
    assert!(n > 20, "{n} samples in the first support phase");
    assert!(
        worst < 1e-9 * scale,
        "ground forces differ by {worst:e} N (forces up to {scale} N) over {n} samples"
    );
}
