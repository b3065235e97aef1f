//! A configuration remembers which linkage solved it: another linkage of the same shape
//! asked for the same input solves it again rather than taking the first one's pose as its
//! own (issue 16, item 4). One test in this binary on purpose: the linkage built first
//! gets the first identity, which a mutant returning a constant identity would match.

use linkdyn::reference;
use linkdyn::{Assembly, Linkage};

#[test]
fn a_pose_solved_by_another_linkage_is_not_reused() {
    let (second, _) =
        reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).expect("builds");
    let (first, _) =
        reference::four_bar(0.11, 0.03, 0.08, 0.07, Assembly::Open, 0.0).expect("builds");
    let theta = 0.8;
    let own = second.solve_new(theta).expect("solves");
    let mut cfg = first.solve_new(theta).expect("solves");
    assert!(
        (cfg.body(3).angle - own.body(3).angle).abs() > 1e-3,
        "the two four-bars differ"
    );
    second.solve(theta, &mut cfg).expect("solves");
    for k in 0..4 {
        let (a, b) = (cfg.body(k), own.body(k));
        assert!(
            (a.angle - b.angle).abs() < 1e-12 && (a.h - b.h).abs() < 1e-9,
            "body {k}: {a:?} vs {b:?}"
        );
    }
    // Solving again at the same input by the same linkage keeps its pose.
    second.solve(theta, &mut cfg).expect("solves");
    assert!((cfg.body(3).angle - own.body(3).angle).abs() < 1e-12);
}
