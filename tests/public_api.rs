//! Uses only the public API, as a crate depending on linkdyn would: three crank–rockers
//! whose couplers share the crank pin with the crank (a multiple joint of four bodies),
//! solved over a turn and checked against the closed form of each, rotated into place.

use linkdyn::{Assembly, BodyId, FourBar, Linkage, PlanarBuilder, Vec2};
use std::f64::consts::TAU;

#[test]
fn multiple_joint_of_four_bodies_solves_over_a_turn() -> Result<(), linkdyn::Error> {
    let (r2, r3, r4, r1) = (0.03, 0.09, 0.07, 0.10);
    // Rocker pivots at 0.10 m from the crank axis, in three directions ψ.
    let psi = [0.0, TAU / 3.0, 2.0 * TAU / 3.0];
    let closed = FourBar::new(r1, r2, r3, r4, Assembly::Open)?;
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", 0.0);
    let input = b.revolute(BodyId::GROUND, Vec2::zeros(), crank, Vec2::zeros());
    let mut pin = vec![(crank, Vec2::new(r2, 0.0))];
    let mut rockers = Vec::new();
    for (k, &p) in psi.iter().enumerate() {
        let c0 = closed.solve_new(-p)?;
        let coupler = b.body(&format!("coupler {k}"), c0.body(2).angle + p);
        let rocker = b.body(&format!("rocker {k}"), c0.body(3).angle + p);
        pin.push((coupler, Vec2::zeros()));
        b.revolute(coupler, Vec2::new(r3, 0.0), rocker, Vec2::new(r4, 0.0));
        let d = linkdyn::rotate(p, Vec2::new(r1, 0.0));
        b.revolute(BodyId::GROUND, d, rocker, Vec2::zeros());
        rockers.push(rocker);
    }
    let pairs = b.multiple_revolute(&pin);
    assert_eq!(pairs.len(), 3);
    b.input(input, 0.0);
    assert_eq!(b.topology().mobility(), 1);
    let linkage = b.build()?;
    assert_eq!(linkage.loop_joints().len(), 3);
    let mut cfg = linkage.configuration();
    for step in 0..=360 {
        let theta = step as f64 * TAU / 360.0;
        linkage.solve(theta, &mut cfg)?;
        assert!(linkage.residual(&cfg) < 1e-12);
        for (k, &p) in psi.iter().enumerate() {
            // In a frame turned by ψ the k-th loop is the textbook four-bar at θ − ψ.
            let cf = closed.solve_new(theta - p)?;
            let got = cfg.body(rockers[k].index());
            let d = (got.angle - (cf.body(3).angle + p)).rem_euclid(TAU);
            assert!(d.min(TAU - d) < 1e-10, "rocker {k} at θ = {theta}");
            assert!((got.h - cf.body(3).h).abs() < 1e-10);
            assert!((got.h_prime - cf.body(3).h_prime).abs() < 1e-10);
        }
    }
    Ok(())
}

/// A `PlanarLinkage` is immutable after `build`: `Send + Sync + UnwindSafe`, so one
/// linkage can be shared by reference across threads, each solving its own configuration
/// (before, a `RefCell` scratch made `&linkage` unusable in a rayon closure).
#[test]
fn planar_linkage_is_shared_across_threads() {
    fn shared<T: Send + Sync + std::panic::UnwindSafe + std::panic::RefUnwindSafe>() {}
    shared::<linkdyn::PlanarLinkage>();
    shared::<linkdyn::Configuration>();
    let (pl, fb) =
        linkdyn::reference::four_bar(0.10, 0.03, 0.09, 0.07, linkdyn::Assembly::Open, 0.5).unwrap();
    let angles: Vec<f64> = (0..64).map(|k| 0.1 * k as f64).collect();
    let pl = &pl;
    let rockers = linkdyn::sweep::sweep(&angles, |&th| pl.solve_new(th).unwrap().body(3).angle);
    for (th, phi) in angles.iter().zip(rockers) {
        let expect = fb.solve_new(*th).unwrap().body(3).angle;
        let d = (phi - expect + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
            - std::f64::consts::PI;
        assert!(d.abs() < 1e-12, "θ = {th}: {d}");
    }
    std::thread::scope(|s| {
        for t in 0..2 {
            s.spawn(move || {
                let mut cfg = pl.configuration();
                for k in 0..200 {
                    pl.solve(0.01 * (k + 100 * t) as f64, &mut cfg).unwrap();
                }
            });
        }
    });
}
