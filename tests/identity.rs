//! Typed ids and the identity of a linkage (issue 14, item 6): a configuration made by
//! one linkage and passed to another's solve is an error naming both.

use linkdyn::{reference, Assembly, BodyId, Configuration, Error, Linkage};

#[test]
fn a_configuration_of_another_linkage_is_refused_naming_both() {
    let (a, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.5).unwrap();
    let (b, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.5).unwrap();
    assert_ne!(a.identity(), b.identity());
    let mut cfg = a.solve_new(0.6).unwrap();
    assert_eq!(cfg.owner(), Some(a.identity()));
    let before = cfg.clone();
    let e = b.solve(0.7, &mut cfg).unwrap_err();
    let Error::OtherLinkage { owner, linkage, .. } = &e else {
        panic!("{e}")
    };
    assert_eq!((*owner, *linkage), (a.identity(), b.identity()));
    let text = e.to_string();
    assert!(
        text.contains(&a.identity().to_string()) && text.contains(&b.identity().to_string()),
        "{text}"
    );
    // Refused before anything is written, unsolved configurations of `a` alike.
    assert_eq!(cfg, before);
    assert!(matches!(
        b.solve(0.7, &mut a.configuration()),
        Err(Error::OtherLinkage { .. })
    ));
    // The legitimate ways: b's own configuration, or a clone of a (the same mechanism).
    let own = b.solve_new(0.7).unwrap();
    assert!(
        (own.body(BodyId::new(3)).angle - a.solve_new(0.7).unwrap().body(3).angle).abs() < 1e-12
    );
    let twin = a.clone();
    assert_eq!(twin.identity(), a.identity());
    twin.solve(0.7, &mut cfg).unwrap();
    // A configuration of nobody's is taken by the first linkage that solves it.
    let mut free = Configuration::new(a.body_count(), a.coordinate_count());
    assert_eq!(free.owner(), None);
    b.solve(0.7, &mut free).unwrap();
    assert_eq!(free.owner(), Some(b.identity()));
    assert!(matches!(
        a.solve(0.7, &mut free),
        Err(Error::OtherLinkage { .. })
    ));
}

/// A crank–rocker from parts; returns the builder with its rocker's and input's ids.
fn crank_rocker() -> (linkdyn::PlanarBuilder, BodyId, linkdyn::JointId) {
    use linkdyn::{PlanarBuilder, Vec2};
    let mut b = PlanarBuilder::new();
    let (crank, coupler, rocker) = (
        b.body("crank", 0.0),
        b.body("coupler", 0.4),
        b.body("rocker", 1.3),
    );
    let input = b.revolute(BodyId::GROUND, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(0.03, 0.0), coupler, Vec2::zeros());
    b.revolute(coupler, Vec2::new(0.09, 0.0), rocker, Vec2::new(0.07, 0.0));
    b.revolute(BodyId::GROUND, Vec2::new(0.10, 0.0), rocker, Vec2::zeros());
    b.input(input, 0.0);
    (b, rocker, input)
}

#[test]
fn an_id_of_another_builder_is_refused_where_a_linkage_or_its_configuration_takes_it() {
    use linkdyn::{GeneralisedEom, MassProperties, Torque, TorqueLaw};
    let (ba, rocker_a, _) = crank_rocker();
    let (bb, rocker_b, _) = crank_rocker();
    let (a, b) = (ba.build().unwrap(), bb.build().unwrap());
    let cfg_b = b.solve_new(0.3).unwrap();
    // Its own id, and a plain index, name the rocker.
    assert_eq!(cfg_b.try_body(rocker_b).unwrap(), cfg_b.body(3));
    assert_eq!(cfg_b.try_body(BodyId::new(3)).unwrap(), cfg_b.body(3));
    // The same index from the other builder is refused, naming both builders.
    let e = cfg_b.try_body(rocker_a).unwrap_err();
    let Error::ForeignId {
        kind,
        index,
        builder,
        expected,
        ..
    } = &e
    else {
        panic!("{e}")
    };
    assert_eq!((*kind, *index), ("body", 3));
    assert_ne!(builder, expected);
    // The panicking accessors panic rather than answer with the wrong body's name.
    for probe in [
        |c: &Configuration, id: BodyId| c.body(id).angle,
        |c: &Configuration, id: BodyId| c.point(id, linkdyn::Vec2::zeros()).position.x,
        |c: &Configuration, id: BodyId| c[id].h,
    ] {
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| probe(&cfg_b, rocker_a)));
        assert!(r.is_err(), "a foreign id was answered");
        assert!(probe(&cfg_b, rocker_b).is_finite());
    }
    // A load on another builder's body is refused when it is added.
    let bar = |m: f64, l: f64| {
        MassProperties::uniform_bar(m, linkdyn::Vec2::zeros(), linkdyn::Vec2::new(l, 0.0)).unwrap()
    };
    let masses = || {
        vec![
            MassProperties::massless(),
            bar(0.2, 0.03),
            bar(0.5, 0.09),
            bar(0.4, 0.07),
        ]
    };
    let torque = |on: BodyId| Torque::new(on, BodyId::GROUND, TorqueLaw::Constant(0.1)).unwrap();
    let eom = || GeneralisedEom::new(&b, masses()).unwrap();
    assert!(matches!(
        eom().with_load(torque(rocker_a)),
        Err(Error::ForeignId { .. })
    ));
    eom().with_load(torque(rocker_b)).unwrap();
    // A drive moved to another builder's joint, in the force analysis.
    let (_, _, input_a) = crank_rocker();
    let on_b = eom();
    let forces = || linkdyn::ForceAnalysis::new(&on_b).unwrap();
    assert!(matches!(
        forces().with_drive(input_a),
        Err(Error::ForeignId { kind: "joint", .. })
    ));
    let own = b.input_joint().unwrap();
    assert_eq!(forces().with_drive(own).unwrap().drive_joint(), own);
    GeneralisedEom::new(&a, masses())
        .unwrap()
        .with_load(torque(rocker_a))
        .unwrap();
}

#[test]
fn a_builder_refuses_the_ids_of_another_and_its_ids_name_every_linkage_it_builds() {
    use linkdyn::{Orientation, Vec2};
    let (mut b, rocker, input) = crank_rocker();
    let (other, other_rocker, other_input) = crank_rocker();
    // The ids of one builder name the parts of every linkage it builds.
    let open = b.build().unwrap();
    let mode = open.branches()[0].orientation;
    let middle = open.branches()[0].joint;
    b.assembly(middle, mode.reversed());
    let crossed = b.build().unwrap();
    for l in [&open, &crossed] {
        let cfg = l.solve_new(0.2).unwrap();
        assert_eq!(cfg.try_body(rocker).unwrap().angle, cfg.body(3).angle);
    }
    assert_ne!(
        open.solve_new(0.2).unwrap().body(rocker).angle,
        crossed.solve_new(0.2).unwrap().body(rocker).angle
    );
    // Another builder's body in a joint, its input joint, its joint in a stated mode.
    let mut joined = other.clone();
    joined.revolute(other_rocker, Vec2::new(0.07, 0.0), rocker, Vec2::zeros());
    let e = joined.build().unwrap_err();
    assert!(
        matches!(&e, Error::ForeignId { kind: "body", index: 3, item, .. } if item.contains("joint 4")),
        "{e}"
    );
    let mut driven = other.clone();
    driven.input(input, 0.0);
    assert!(matches!(
        driven.build(),
        Err(Error::ForeignId { kind: "joint", .. })
    ));
    let mut stated = other.clone();
    stated.assembly(middle, Orientation::Clockwise);
    assert!(matches!(
        stated.build(),
        Err(Error::ForeignId { kind: "joint", .. })
    ));
    // Plain indices are taken by any builder.
    let mut plain = other;
    plain.input(linkdyn::JointId::new(other_input.index()), 0.0);
    plain.build().unwrap();
}

#[test]
fn a_pose_builder_refuses_another_builders_body_and_its_ids_name_its_linkage() {
    use linkdyn::{PoseBuilder, Vec2};
    let (_, planar_rocker, _) = crank_rocker();
    let mut b = PoseBuilder::new();
    let (crank, coupler, rocker) = (b.body("crank"), b.body("coupler"), b.body("rocker"));
    let g = BodyId::GROUND;
    let input = b.revolute(g, crank, Vec2::new(0.0, 0.0));
    b.revolute(crank, coupler, Vec2::new(0.03, 0.0));
    let x = 0.0081 / 0.14 + 0.03;
    let c = Vec2::new(x, (0.0081 - (x - 0.03) * (x - 0.03)).sqrt());
    b.revolute(coupler, rocker, c);
    let mut foreign = b.clone();
    b.revolute(g, rocker, Vec2::new(0.10, 0.0));
    b.input(input, 0.0);
    let linkage = b.build().unwrap();
    let cfg = linkage.solve_new(0.0).unwrap();
    assert!((cfg.try_body(rocker).unwrap().origin - c).norm() < 1e-12);
    assert!(matches!(
        cfg.try_body(planar_rocker),
        Err(Error::ForeignId { .. })
    ));
    foreign.revolute(g, planar_rocker, Vec2::new(0.10, 0.0));
    foreign.input(input, 0.0);
    let e = foreign.build().unwrap_err();
    assert!(matches!(&e, Error::ForeignId { kind: "body", .. }), "{e}");
}
