//! Branch as data (issue 14): every closed-form dyad has a named assembly mode, which the
//! builder and the model file can state; without a statement the approximate pose
//! decides, and `PlanarLinkage::branches` says which was taken and why.

use linkdyn::{
    Assembly, BodyId, BranchSource, DyadKind, Error, FourBar, JointId, Linkage, Orientation,
    PlanarBuilder, PlanarLinkage, Vec2,
};
use std::f64::consts::{PI, TAU};

/// A crank–rocker (ground 0.10, crank 0.03, coupler 0.09, rocker 0.07 m) from an
/// open-assembly guess at θ = 0, optionally with its coupler–rocker dyad's mode stated.
fn crank_rocker(mode: Option<Orientation>) -> Result<PlanarLinkage, Error> {
    let (mut b, [_, _, c, _]) = crank_rocker_builder();
    if let Some(m) = mode {
        b.assembly(c, m);
    }
    b.build()
}

/// The builder of [`crank_rocker`] and its joints: input, crank–coupler, coupler–rocker
/// (the dyad's middle joint), ground–rocker.
fn crank_rocker_builder() -> (PlanarBuilder, [JointId; 4]) {
    let mut b = PlanarBuilder::new();
    let (crank, coupler, rocker) = (
        b.body("crank", 0.0),
        b.body("coupler", 0.4),
        b.body("rocker", 1.3),
    );
    let g = BodyId::GROUND;
    let input = b.revolute(g, Vec2::zeros(), crank, Vec2::zeros());
    let bj = b.revolute(crank, Vec2::new(0.03, 0.0), coupler, Vec2::zeros());
    let c = b.revolute(coupler, Vec2::new(0.09, 0.0), rocker, Vec2::new(0.07, 0.0));
    let d = b.revolute(g, Vec2::new(0.10, 0.0), rocker, Vec2::zeros());
    b.input(input, 0.0);
    (b, [input, bj, c, d])
}

fn wrapped(a: f64) -> f64 {
    (a + PI).rem_euclid(TAU) - PI
}

#[test]
fn branches_report_the_dyad_its_joints_and_where_its_mode_came_from() {
    let pl = crank_rocker(None).unwrap();
    let br = pl.branches();
    assert_eq!(br.len(), 1);
    let d = br[0];
    assert_eq!(d.kind, DyadKind::Rrr);
    assert_eq!(d.joint, JointId::new(2));
    assert_eq!(d.pivots, [JointId::new(1), JointId::new(3)]);
    // The coupler, pinned to the crank at P, then the rocker.
    assert_eq!(d.bodies, [BodyId::new(2), BodyId::new(3)]);
    assert_eq!(d.source, BranchSource::Pose);
    // The open assembly with the rocker above the ground line: C left of P→Q.
    let cfg = pl.reference();
    let p = cfg.point(1, Vec2::new(0.03, 0.0)).position;
    let q = cfg.point(0, Vec2::new(0.10, 0.0)).position;
    let c = cfg.point(2, Vec2::new(0.09, 0.0)).position;
    let cross = (q - p).perp(&(c - p));
    assert_eq!(Orientation::from_sign(cross), Some(d.orientation));
    assert_eq!(
        cfg.branch().modes().collect::<Vec<_>>(),
        vec![d.orientation]
    );
}

/// The stated mode wins over the guess: the same open-looking angles give the crossed
/// four-bar, equal to the closed form's crossed assembly at every angle of a turn.
#[test]
fn a_stated_mode_overrides_the_guessed_pose() {
    let open = crank_rocker(None).unwrap();
    let mode = open.branches()[0].orientation;
    let crossed = crank_rocker(Some(mode.reversed())).unwrap();
    assert_eq!(crossed.branches()[0].source, BranchSource::Stated);
    assert_eq!(crossed.branches()[0].orientation, mode.reversed());
    let stated_same = crank_rocker(Some(mode)).unwrap();
    assert_eq!(stated_same.reference(), open.reference());
    let fb_open = FourBar::new(0.10, 0.03, 0.09, 0.07, Assembly::Open).unwrap();
    let fb_crossed = FourBar::new(0.10, 0.03, 0.09, 0.07, Assembly::Crossed).unwrap();
    let (mut a, mut b) = (open.configuration(), crossed.configuration());
    for k in 0..=36 {
        let th = TAU * k as f64 / 36.0;
        open.solve(th, &mut a).unwrap();
        crossed.solve(th, &mut b).unwrap();
        for (cfg, fb) in [(&a, &fb_open), (&b, &fb_crossed)] {
            let r = fb.solve_new(th).unwrap();
            for i in 1..4 {
                let e = wrapped(cfg.body(i).angle - r.body(i).angle);
                assert!(e.abs() < 1e-12, "θ = {th}, body {i}: {e}");
                assert!((cfg.body(i).h - r.body(i).h).abs() < 1e-10);
            }
        }
        assert!(crossed.residual(&b) < 1e-12);
    }
}

#[test]
fn a_mode_stated_on_a_joint_of_no_dyad_is_an_error() {
    let (mut b, [input, ..]) = crank_rocker_builder();
    b.assembly(input, Orientation::Clockwise);
    let err = b.build().unwrap_err();
    assert!(
        matches!(err, Error::UnknownIndex { index: 0, .. }),
        "{err:?}"
    );
    assert!(err.to_string().contains("not the middle joint"), "{err}");
}

#[cfg(feature = "serde")]
#[test]
fn a_model_file_states_the_mode_on_the_middle_joint() {
    let text = std::fs::read_to_string("examples/four_bar.json").unwrap();
    let open = linkdyn::model::ModelFile::from_json(&text)
        .unwrap()
        .build()
        .unwrap();
    let mode = open.eom.linkage().branches()[0].orientation;
    let name = match mode.reversed() {
        Orientation::Clockwise => "clockwise",
        Orientation::CounterClockwise => "counter_clockwise",
    };
    let stated = text.replacen(
        "\"b\": 3, \"point_b\": [0.07, 0.0] }",
        &format!("\"b\": 3, \"point_b\": [0.07, 0.0], \"assembly\": \"{name}\" }}"),
        1,
    );
    assert_ne!(stated, text);
    let crossed = linkdyn::model::ModelFile::from_json(&stated)
        .unwrap()
        .build()
        .unwrap();
    let br = crossed.eom.linkage().branches()[0];
    assert_eq!(br.orientation, mode.reversed());
    assert_eq!(br.source, BranchSource::Stated);
}

/// Found in review: a stated mode that differs from the guessed pose left the reference
/// with the guessed pose's det Φ_q sign, so the forced Newton path reported a branch jump
/// on every solve from it.
#[test]
fn a_stated_mode_works_on_the_newton_path_too() {
    let open = crank_rocker(None).unwrap();
    let crossed = crank_rocker(Some(open.branches()[0].orientation.reversed())).unwrap();
    let newton = crossed.clone().with_options(linkdyn::SolverOptions {
        method: linkdyn::SolveMethod::Newton,
        ..Default::default()
    });
    let (a, b) = (
        crossed.solve_new(0.1).unwrap(),
        newton.solve_new(0.1).unwrap(),
    );
    for i in 1..4 {
        assert!(wrapped(a.body(i).angle - b.body(i).angle).abs() < 1e-10);
    }
}
