//! A configuration written through `parts_mut` is never read with the solver's cached
//! rotations of the earlier pose (issue 16, item 4: a mutant keeping them passed every test).

use linkdyn::reference;
use linkdyn::{Assembly, Linkage, Vec2};

#[test]
fn points_follow_a_pose_written_through_parts_mut() {
    let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).expect("builds");
    let mut cfg = fb.configuration();
    fb.solve(0.4, &mut cfg).expect("solves");
    let local = Vec2::new(0.05, 0.01);
    let before = cfg.point(2, local).position;
    // Turn the coupler by 0.3 rad about its origin, as an implementor of `Linkage` would.
    let angle = {
        let parts = cfg.parts_mut();
        parts.bodies[2].angle += 0.3;
        parts.bodies[2].angle
    };
    let origin = cfg.body(2).origin;
    let (s, c) = angle.sin_cos();
    let expected = origin + Vec2::new(c * local.x - s * local.y, s * local.x + c * local.y);
    let after = cfg.point(2, local).position;
    assert!(
        (after - expected).norm() < 1e-15,
        "{after:?} vs {expected:?}"
    );
    assert!((after - before).norm() > 1e-3, "the point did not move");
}

/// The next solve does not take a pose written through `parts_mut` as the base of its
/// increments with the solver's cached rotations of the earlier pose: it gives the pose a
/// fresh solve gives.
#[test]
fn a_solve_after_a_write_through_parts_mut_starts_afresh() {
    let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).expect("builds");
    let mut cfg = fb.configuration();
    fb.solve(0.4, &mut cfg).expect("solves");
    {
        let parts = cfg.parts_mut();
        for b in &mut parts.bodies[1..] {
            b.angle += 0.3;
        }
    }
    let theta = 0.45;
    fb.solve(theta, &mut cfg).expect("solves");
    let fresh = fb.solve_new(theta).expect("solves");
    for k in 1..4 {
        let (a, b) = (cfg.body(k).angle, fresh.body(k).angle);
        assert!((a - b).abs() < 1e-12, "body {k}: {a} vs {b}");
    }
}
