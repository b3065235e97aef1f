//! A configuration remembers which linkage solved it: another linkage of the same shape
//! asked for the same input refuses it (`Error::OtherLinkage`) rather than taking the first
//! one's pose as its own, and leaves it as it was; the linkage that made it solves it on
//! (issue 16, item 4; issue 14, item 6). One test in this binary on purpose: the linkage
//! built first gets the first identity, which a mutant returning a constant identity
//! would match.

use linkdyn::reference;
use linkdyn::{Assembly, Error, Linkage};

#[test]
fn a_pose_solved_by_another_linkage_is_not_reused() {
    let (second, _) =
        reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).expect("builds");
    let (first, _) =
        reference::four_bar(0.11, 0.03, 0.08, 0.07, Assembly::Open, 0.0).expect("builds");
    let theta = 0.8;
    let own = second.solve_new(theta).expect("solves");
    let mut cfg = first.solve_new(theta).expect("solves");
    let before = cfg.clone();
    assert!(
        (cfg.body(3).angle - own.body(3).angle).abs() > 1e-3,
        "the two four-bars differ"
    );
    match second.solve(theta, &mut cfg) {
        Err(Error::OtherLinkage { .. }) => {}
        other => panic!("another linkage's pose was taken: {other:?}"),
    }
    for k in 0..4 {
        assert_eq!(cfg.body(k), before.body(k), "body {k} was written");
    }
    // The linkage that made it solves it on, to its own pose.
    let mut mine = second.solve_new(0.7).expect("solves");
    second.solve(theta, &mut mine).expect("solves");
    for k in 0..4 {
        let (a, b) = (mine.body(k), own.body(k));
        assert!(
            (a.angle - b.angle).abs() < 1e-12 && (a.h - b.h).abs() < 1e-9,
            "body {k}: {a:?} vs {b:?}"
        );
    }
}
