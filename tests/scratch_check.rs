use linkdyn::*;

fn planar_four_bar(fb: &FourBar, theta0: f64) -> PlanarLinkage {
    let c0 = fb.solve_new(theta0).unwrap();
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", theta0 + 0.01);
    let coupler = b.body("coupler", c0.body(2).angle + 0.05);
    let rocker = b.body("rocker", c0.body(3).angle - 0.05);
    let g = BodyId::GROUND;
    let a = b.revolute(g, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(fb.r2, 0.0), coupler, Vec2::zeros());
    b.revolute(
        coupler,
        Vec2::new(fb.r3, 0.0),
        rocker,
        Vec2::new(fb.r4, 0.0),
    );
    b.revolute(g, Vec2::new(fb.r1, 0.0), rocker, Vec2::zeros());
    b.input(a, theta0);
    b.build().unwrap()
}

#[test]
fn generic_matches_closed_form() {
    let fb = FourBar::new(0.1, 0.03, 0.09, 0.07, Assembly::Open).unwrap();
    let pl = planar_four_bar(&fb, 0.3);
    let mut cfg = pl.configuration();
    for k in 0..=720 {
        let th = 0.3 + k as f64 * 0.05;
        pl.solve(th, &mut cfg).unwrap();
        let cf = fb.solve_new(th).unwrap();
        for i in 1..4 {
            let (x, y) = (cfg.body(i), cf.body(i));
            let da = (x.angle - y.angle + std::f64::consts::PI)
                .rem_euclid(2.0 * std::f64::consts::PI)
                - std::f64::consts::PI;
            assert!(
                da.abs() < 1e-10,
                "angle {i} at {th}: {} vs {}",
                x.angle,
                y.angle
            );
            assert!(
                (x.h - y.h).abs() < 1e-10,
                "h {i} at {th}: {} vs {}",
                x.h,
                y.h
            );
            assert!(
                (x.h_prime - y.h_prime).abs() < 1e-10,
                "h' {i} at {th}: {} vs {}",
                x.h_prime,
                y.h_prime
            );
            let p = Vec2::new(0.02, 0.01);
            let (px, py) = (x.point(p), y.point(p));
            assert!((px.position - py.position).norm() < 1e-12);
            assert!((px.h - py.h).norm() < 1e-10);
            assert!(
                (px.h_prime - py.h_prime).norm() < 1e-10,
                "{} {}",
                px.h_prime,
                py.h_prime
            );
        }
        assert!(pl.residual(&cfg) < 1e-12);
    }
}

#[test]
fn generic_slider_crank_matches() {
    let sc = SliderCrank::new(0.05, 0.2, 0.02, Assembly::Open).unwrap();
    let c0 = sc.solve_new(0.4).unwrap();
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", 0.41);
    let rod = b.body("rod", c0.body(2).angle + 0.03);
    let slider = b.body("slider", 0.0);
    let g = BodyId::GROUND;
    let a = b.revolute(g, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(0.05, 0.0), rod, Vec2::zeros());
    b.revolute(rod, Vec2::new(0.2, 0.0), slider, Vec2::zeros());
    b.prismatic(
        g,
        Vec2::new(0.0, 0.02),
        Vec2::new(1.0, 0.0),
        slider,
        Vec2::zeros(),
        c0.body(3).origin.x + 0.01,
    );
    b.input(a, 0.4);
    let pl = b.build().unwrap();
    let mut cfg = pl.configuration();
    for k in 0..=400 {
        let th = 0.4 - k as f64 * 0.07;
        pl.solve(th, &mut cfg).unwrap();
        let cf = sc.solve_new(th).unwrap();
        for i in 1..4 {
            let p = Vec2::new(0.01, -0.02);
            let (px, py) = (cfg.body(i).point(p), cf.body(i).point(p));
            assert!((px.position - py.position).norm() < 1e-12, "{i} {th}");
            assert!((px.h - py.h).norm() < 1e-10);
            assert!(
                (px.h_prime - py.h_prime).norm() < 1e-10,
                "{i} {th} {} {}",
                px.h_prime,
                py.h_prime
            );
            assert!((cfg.body(i).h - cf.body(i).h).abs() < 1e-10);
            assert!((cfg.body(i).h_prime - cf.body(i).h_prime).abs() < 1e-10);
        }
    }
}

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
