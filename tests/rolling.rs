//! A disc rolling without slip on the ground, pushed by a crank and rod.

use linkdyn::*;

#[test]
fn rolling_wheel_pushed_by_an_arm() {
    // A wheel (r = 0.1) rolling on the ground, its centre pinned to an arm pivoted at
    // (0, 0.1): the contact has zero velocity and φ_wheel = −(x − x0)/r.
    let mut b = PlanarBuilder::new();
    let arm = b.body("arm", 0.0);
    let wheel = b.body("wheel", 0.0);
    let rod = b.body("rod", -0.3);
    let g = BodyId::GROUND;
    let a = b.revolute(g, Vec2::new(0.0, 0.1), arm, Vec2::zeros());
    b.revolute(arm, Vec2::new(0.05, 0.0), rod, Vec2::zeros());
    b.revolute(rod, Vec2::new(0.3, 0.0), wheel, Vec2::zeros());
    b.rolling(
        g,
        Vec2::zeros(),
        Vec2::new(1.0, 0.0),
        wheel,
        Vec2::zeros(),
        0.1,
        0.0,
    );
    b.input(a, 0.0);
    let pl = b.build().unwrap();
    let mut cfg = pl.configuration();
    for k in 0..50 {
        let th = k as f64 * 0.13;
        pl.solve(th, &mut cfg).unwrap();
        let w = cfg.body(2);
        let _ = rod;
        assert!((w.origin.y - 0.1).abs() < 1e-12);
        assert!(
            (w.angle + w.origin.x / 0.1).abs() < 1e-12,
            "{} {}",
            w.angle,
            w.origin.x
        );
        let local = linkdyn::rotate(-w.angle, Vec2::new(0.0, -0.1));
        let c = w.point(local);
        assert!(c.h.norm() < 1e-12, "{}", c.h);
        assert!(pl.residual(&cfg) < 1e-12);
    }
}
