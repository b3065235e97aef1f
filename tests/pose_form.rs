//! A linkage described where it stands (issue 14, item 3): joint positions in the ground
//! frame at the reference input, as pylinkage and Pyslvs users give them. The body
//! frames and the assembly follow from the pose, and a linkage converts back.

use linkdyn::{
    reference, Assembly, BodyId, Configuration, FourBar, Linkage, PlanarBuilder, PlanarLinkage,
    PoseBuilder, Vec2,
};
use std::f64::consts::TAU;

/// World positions of every joint of `pl` at its current solution `cfg` (b's point).
fn joint_positions(pl: &PlanarLinkage, cfg: &Configuration) -> Vec<Vec2> {
    pl.joints()
        .iter()
        .map(|j| cfg.point(j.b, j.point_b).position)
        .collect()
}

/// The four-bar drawn at θ0 from the closed form's pose, in either assembly, moves as
/// the closed form does in that assembly: C's position agrees over a turn.
#[test]
fn a_four_bar_drawn_in_either_assembly_moves_in_that_assembly() {
    let (r1, r2, r3, r4) = (0.10, 0.03, 0.09, 0.07);
    for assembly in [Assembly::Open, Assembly::Crossed] {
        let fb = FourBar::new(r1, r2, r3, r4, assembly).unwrap();
        let theta0 = 0.7;
        let c0 = fb.solve_new(theta0).unwrap();
        let b_pos = c0.point(1, Vec2::new(r2, 0.0)).position;
        let c_pos = c0.point(2, Vec2::new(r3, 0.0)).position;
        let mut pb = PoseBuilder::new();
        let (crank, coupler, rocker) = (pb.body("crank"), pb.body("coupler"), pb.body("rocker"));
        let g = BodyId::GROUND;
        let input = pb.revolute(g, crank, Vec2::zeros());
        pb.revolute(crank, coupler, b_pos);
        pb.revolute(coupler, rocker, c_pos);
        pb.revolute(g, rocker, Vec2::new(r1, 0.0));
        pb.input(input, theta0);
        let pl = pb.build().unwrap();
        // The coupler's frame: origin at B, x towards C.
        assert!((pl.reference().body(2).angle - c0.body(2).angle).abs() < 1e-12);
        let mut cfg = pl.configuration();
        for k in 0..=36 {
            let th = theta0 + TAU * k as f64 / 36.0;
            pl.solve(th, &mut cfg).unwrap();
            let r = fb.solve_new(th).unwrap();
            let c_ref = r.point(2, Vec2::new(r3, 0.0)).position;
            let c = joint_positions(&pl, &cfg)[2];
            assert!(
                (c - c_ref).norm() < 1e-12,
                "{assembly:?} θ = {th}: {}",
                (c - c_ref).norm()
            );
        }
    }
}

/// Body form → pose form → body form: the same motion (every joint's position over a
/// turn), for a four-bar, a slider-crank (a prismatic pair), a Watt six-bar and a wheel
/// rolling on the ground.
#[test]
fn a_linkage_round_trips_through_its_pose_form() {
    let rolling = {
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
        b.build().unwrap()
    };
    let cases = [
        reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Crossed, 0.4)
            .unwrap()
            .0,
        reference::slider_crank(0.03, 0.09, 0.01, Assembly::Open, 0.3)
            .unwrap()
            .0,
        reference::watt_six_bar(0.2).unwrap().linkage,
        rolling,
    ];
    for pl in cases {
        let again = PoseBuilder::from_linkage(&pl).build().unwrap();
        assert_eq!(again.branches().len(), pl.branches().len());
        let (mut a, mut b) = (pl.configuration(), again.configuration());
        for k in 0..=24 {
            let th = pl.reference_theta() + TAU * k as f64 / 24.0;
            pl.solve(th, &mut a).unwrap();
            again.solve(th, &mut b).unwrap();
            for (p, q) in joint_positions(&pl, &a)
                .iter()
                .zip(joint_positions(&again, &b))
            {
                assert!((p - q).norm() < 1e-12, "θ = {th}: {}", (p - q).norm());
            }
        }
    }
}

/// A slider driven by its prismatic pair: the pose is at the given input.
#[test]
fn a_slide_input_is_at_its_value_in_the_pose() {
    let mut pb = PoseBuilder::new();
    let (crank, rod, slider) = (pb.body("crank"), pb.body("rod"), pb.body("slider"));
    let g = BodyId::GROUND;
    let b_pos = Vec2::new(0.03 * 0.5f64.cos(), 0.03 * 0.5f64.sin());
    let x = b_pos.x + (0.09f64 * 0.09 - b_pos.y * b_pos.y).sqrt();
    pb.revolute(g, crank, Vec2::zeros());
    pb.revolute(crank, rod, b_pos);
    pb.revolute(rod, slider, Vec2::new(x, 0.0));
    let input = pb.prismatic(g, slider, Vec2::new(x, 0.0), Vec2::new(1.0, 0.0));
    pb.input(input, x);
    let pl = pb.build().unwrap();
    let cfg = pl.solve_new(x).unwrap();
    assert!(
        (cfg.body(1).angle - 0.5).abs() < 1e-12,
        "crank {}",
        cfg.body(1).angle
    );
    let cfg = pl.solve_new(x - 0.01).unwrap();
    let expect = {
        // Slider at x − 0.01: the crank angle from the triangle A, B, C.
        let c = x - 0.01;
        ((c * c + 0.03f64 * 0.03 - 0.09 * 0.09) / (2.0 * c * 0.03)).acos()
    };
    assert!(
        (cfg.body(1).angle - expect).abs() < 1e-10,
        "{} vs {expect}",
        cfg.body(1).angle
    );
}

#[test]
fn a_bad_pose_is_a_typed_error() {
    let mut pb = PoseBuilder::new();
    let crank = pb.body("crank");
    pb.revolute(BodyId::GROUND, crank, Vec2::new(f64::NAN, 0.0));
    assert!(matches!(
        pb.to_builder(),
        Err(linkdyn::Error::InvalidParameter { .. })
    ));
    let mut pb = PoseBuilder::new();
    let crank = pb.body("crank");
    pb.revolute(BodyId::new(5), crank, Vec2::zeros());
    assert!(matches!(
        pb.to_builder(),
        Err(linkdyn::Error::UnknownIndex { index: 5, .. })
    ));
    let mut pb = PoseBuilder::new();
    let (arm, wheel) = (pb.body("arm"), pb.body("wheel"));
    pb.revolute(BodyId::GROUND, arm, Vec2::zeros());
    pb.rolling(
        BodyId::GROUND,
        wheel,
        Vec2::new(0.0, 0.1),
        Vec2::zeros(),
        0.1,
    );
    assert!(matches!(
        pb.to_builder(),
        Err(linkdyn::Error::InvalidParameter { .. })
    ));
}
