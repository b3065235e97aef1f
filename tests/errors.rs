//! Each error variant the kinematic core can produce, from a case that would otherwise
//! panic or give NaN.

use linkdyn::walking::jansen;
use linkdyn::{
    reference, Assembly, BodyId, Error, FourBar, InputRange, Linkage, PlanarBuilder, SliderCrank,
    Vec2,
};
use std::f64::consts::PI;

const G: BodyId = BodyId::GROUND;

/// The parts of the textbook crank–rocker (0.10, 0.03, 0.09, 0.07), without an input.
fn four_bar_parts(coupler_end: Vec2) -> (PlanarBuilder, linkdyn::JointId) {
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", 0.0);
    let coupler = b.body("coupler", 1.0);
    let rocker = b.body("rocker", 1.8);
    let a = b.revolute(G, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(0.03, 0.0), coupler, Vec2::zeros());
    b.revolute(coupler, coupler_end, rocker, Vec2::new(0.07, 0.0));
    b.revolute(G, Vec2::new(0.10, 0.0), rocker, Vec2::zeros());
    (b, a)
}

fn invalid(r: linkdyn::Result<impl std::fmt::Debug>) -> String {
    match r {
        Err(Error::InvalidParameter { item, .. }) => item,
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

#[test]
fn nan_point_is_an_invalid_parameter() {
    let (mut b, a) = four_bar_parts(Vec2::new(f64::NAN, 0.0));
    b.input(a, 0.0);
    let item = invalid(b.build());
    assert!(
        item.contains("coupler") && item.contains("rocker"),
        "{item}"
    );
}

#[test]
fn zero_prismatic_direction_is_an_invalid_parameter() {
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", 0.0);
    let rod = b.body("rod", 0.0);
    let slider = b.body("slider", 0.0);
    let a = b.revolute(G, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(0.05, 0.0), rod, Vec2::zeros());
    b.revolute(rod, Vec2::new(0.2, 0.0), slider, Vec2::zeros());
    b.prismatic(G, Vec2::zeros(), Vec2::zeros(), slider, Vec2::zeros(), 0.25);
    b.input(a, 0.0);
    assert!(invalid(b.build()).contains("direction"));
}

#[test]
fn zero_length_link_is_an_invalid_parameter() {
    // The coupler's two joint points coincide: its angle would be undefined (singular Φ_q).
    let (mut b, a) = four_bar_parts(Vec2::zeros());
    b.input(a, 0.0);
    let item = invalid(b.build());
    assert!(item.contains("coincide"), "{item}");
}

#[test]
fn negative_rolling_radius_is_an_invalid_parameter() {
    let mut b = PlanarBuilder::new();
    let arm = b.body("arm", 0.0);
    let rod = b.body("rod", -0.3);
    let wheel = b.body("wheel", 0.0);
    let a = b.revolute(G, Vec2::new(0.0, 0.1), arm, Vec2::zeros());
    b.revolute(arm, Vec2::new(0.05, 0.0), rod, Vec2::zeros());
    b.revolute(rod, Vec2::new(0.3, 0.0), wheel, Vec2::zeros());
    b.rolling(
        G,
        Vec2::zeros(),
        Vec2::new(1.0, 0.0),
        wheel,
        Vec2::zeros(),
        -0.1,
        0.0,
    );
    b.input(a, 0.0);
    assert!(invalid(b.build()).contains("radius"));
}

#[test]
fn non_positive_closed_form_lengths_are_invalid_parameters() {
    for r in [0.0, -0.03, f64::NAN, f64::INFINITY] {
        invalid(FourBar::new(0.1, r, 0.09, 0.07, Assembly::Open));
        invalid(FourBar::new(r, 0.03, 0.09, 0.07, Assembly::Open));
        invalid(SliderCrank::new(r, 0.2, 0.0, Assembly::Open));
    }
    invalid(SliderCrank::new(0.05, 0.2, f64::NAN, Assembly::Open));
}

#[test]
fn non_finite_input_is_an_invalid_parameter() {
    let (pl, fb) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).unwrap();
    invalid(pl.solve_new(f64::NAN));
    invalid(fb.solve_new(f64::INFINITY));
}

#[test]
fn unknown_body_is_an_unknown_index() {
    let (mut b, a) = four_bar_parts(Vec2::new(0.09, 0.0));
    b.revolute(BodyId::new(17), Vec2::zeros(), G, Vec2::new(0.3, 0.0));
    b.input(a, 0.0);
    // 17 bodies do not exist; the count (5 links, 5 pairs → F = −1) is checked first, so
    // replace a pair to keep F = 1.
    let mut b2 = PlanarBuilder::new();
    let crank = b2.body("crank", 0.0);
    let coupler = b2.body("coupler", 1.0);
    let rocker = b2.body("rocker", 1.8);
    let a2 = b2.revolute(G, Vec2::zeros(), crank, Vec2::zeros());
    b2.revolute(crank, Vec2::new(0.03, 0.0), coupler, Vec2::zeros());
    b2.revolute(coupler, Vec2::new(0.09, 0.0), rocker, Vec2::new(0.07, 0.0));
    b2.revolute(BodyId::new(17), Vec2::new(0.10, 0.0), rocker, Vec2::zeros());
    b2.input(a2, 0.0);
    match b2.build() {
        Err(Error::UnknownIndex {
            kind, index, count, ..
        }) => {
            assert_eq!((kind, index, count), ("body", 17, 4));
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(b.build(), Err(Error::Mobility { .. })));
}

/// A configuration made for another linkage is refused by every solver, closed form or
/// generic, with the sizes found: it used to panic in the closed forms' slice copies.
#[test]
fn a_configuration_of_another_linkage_is_an_unknown_index() {
    let fb = FourBar::new(0.10, 0.03, 0.09, 0.07, Assembly::Open).unwrap();
    let sc = SliderCrank::new(0.03, 0.09, 0.01, Assembly::Open).unwrap();
    let six = reference::watt_six_bar(0.0).unwrap().linkage;
    let (generic, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).unwrap();
    let configs = [
        fb.configuration(),
        sc.configuration(),
        six.configuration(),
        linkdyn::Configuration::new(0, 0),
    ];
    let solvers: [&dyn Linkage; 4] = [&fb, &sc, &six, &generic];
    for (i, l) in solvers.iter().enumerate() {
        for (j, c) in configs.iter().enumerate() {
            let mut c = c.clone();
            let fits =
                c.bodies().len() == l.body_count() && c.coordinates().len() == l.coordinate_count();
            match l.solve(0.3, &mut c) {
                Ok(()) => assert!(fits, "solver {i} accepted configuration {j}"),
                Err(Error::UnknownIndex { kind, index, .. }) => {
                    assert!(!fits, "solver {i} refused its own configuration {j}");
                    assert_eq!((kind, index), ("body", c.bodies().len()));
                }
                Err(e) => panic!("solver {i}, configuration {j}: {e}"),
            }
        }
    }
}

#[test]
fn missing_or_unknown_input_is_an_unknown_index() {
    let (b, _) = four_bar_parts(Vec2::new(0.09, 0.0));
    match b.build() {
        Err(Error::UnknownIndex {
            kind: "joint",
            item,
            ..
        }) => assert!(item.contains("input")),
        other => panic!("{other:?}"),
    }
    let (mut b, _) = four_bar_parts(Vec2::new(0.09, 0.0));
    b.input(linkdyn::JointId::new(9), 0.0);
    assert!(matches!(
        b.build(),
        Err(Error::UnknownIndex {
            kind: "joint",
            index: 9,
            ..
        })
    ));
    // A configuration of another linkage.
    let (pl, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).unwrap();
    let leg = jansen::jansen_leg(&Default::default(), 0.0).unwrap();
    let mut wrong = leg.linkage.configuration();
    assert!(matches!(
        pl.solve(0.1, &mut wrong),
        Err(Error::UnknownIndex { .. })
    ));
    assert!(matches!(
        pl.solve_new(0.1).unwrap().try_body(4),
        Err(Error::UnknownIndex {
            index: 4,
            count: 4,
            ..
        })
    ));
}

#[test]
fn disconnected_body_is_reported() {
    // A four-bar (F = 1) plus two bodies joined only to each other by three pairs:
    // the count is still F = 1, but they hang from nothing.
    let (mut b, a) = four_bar_parts(Vec2::new(0.09, 0.0));
    let x = b.body("x", 0.0);
    let y = b.body("y", 0.0);
    b.revolute(x, Vec2::zeros(), y, Vec2::zeros());
    b.revolute(x, Vec2::new(0.1, 0.0), y, Vec2::new(0.1, 0.0));
    b.revolute(x, Vec2::new(0.0, 0.1), y, Vec2::new(0.0, 0.1));
    b.input(a, 0.0);
    match b.build() {
        Err(Error::Disconnected { body, name }) => assert_eq!((body, name.as_str()), (4, "x")),
        other => panic!("{other:?}"),
    }
}

#[test]
fn closed_form_four_bar_outside_its_range_fails_to_close() {
    // Double rocker (4, 4.5, 2, 5) cannot reach θ = 0 or θ = π.
    let m = FourBar::new(4.0, 4.5, 2.0, 5.0, Assembly::Open).unwrap();
    for t in [0.0, PI] {
        match m.solve_new(t) {
            Err(Error::ClosureFailed {
                theta, residual, ..
            }) => {
                assert_eq!(theta, t);
                assert!(residual > 0.0 && residual.is_finite());
            }
            other => panic!("{other:?}"),
        }
        assert!(matches!(
            m.transmission_angle(t),
            Err(Error::ClosureFailed { .. })
        ));
    }
}

#[test]
fn generic_four_bar_that_cannot_close_fails_to_close() {
    // Coupler 0.01 + rocker 0.01 cannot bridge |BD| ≥ 0.07.
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", 0.0);
    let coupler = b.body("coupler", 1.0);
    let rocker = b.body("rocker", 1.8);
    let a = b.revolute(G, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(0.03, 0.0), coupler, Vec2::zeros());
    b.revolute(coupler, Vec2::new(0.01, 0.0), rocker, Vec2::new(0.01, 0.0));
    b.revolute(G, Vec2::new(0.10, 0.0), rocker, Vec2::zeros());
    b.input(a, 0.0);
    match b.build() {
        Err(Error::ClosureFailed { residual, .. }) => assert!(residual > 1e-3, "{residual}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn generic_four_bar_driven_past_its_range_fails_to_close_or_reports_the_dead_point() {
    // Non-Grashof (2, 3, 4, 6) driven from θ = 1.5 towards θ = 0, below its lower limit.
    let (pl, fb) = reference::four_bar(2.0, 3.0, 4.0, 6.0, Assembly::Open, 1.5).unwrap();
    let r = pl.solve_new(0.0);
    let InputRange::Limited { min_abs, .. } = fb.input_range() else {
        panic!("limited")
    };
    // A closure failure beyond the limit names it (issue 14, item 5).
    let named = match &r {
        Err(Error::OutOfRange { limit, source, .. }) => {
            matches!(**source, Error::ClosureFailed { .. }) && (limit - min_abs).abs() < 1e-12
        }
        Err(Error::Singular { .. }) => true,
        _ => false,
    };
    assert!(named, "{r:?} (range {:?})", fb.input_range());
}

#[test]
fn toggle_of_a_change_point_four_bar_is_singular_not_nan() {
    // Parallelogram (2, 1, 2, 1): at θ = 0 all four links lie on one line.
    let m = FourBar::new(2.0, 1.0, 2.0, 1.0, Assembly::Open).unwrap();
    assert!(matches!(m.solve_new(0.0), Err(Error::Singular { .. })));
    // The generic parallelogram, solved exactly at the crossing: since issue 14 the
    // change point is bridged on the smooth branch (the parallelogram's), whose
    // coefficients there are exact: the coupler translates (h = 0), the rocker turns
    // with the crank (h = 1). Before, this was `Singular` (and earlier NaN).
    let (pl, _) = reference::four_bar(2.0, 1.0, 2.0, 1.0, Assembly::Open, 0.5).unwrap();
    let cfg = pl.solve_new(0.0).unwrap();
    assert!(cfg.body(2).h.abs() < 1e-10, "coupler h = {}", cfg.body(2).h);
    assert!(
        (cfg.body(3).h - 1.0).abs() < 1e-10,
        "rocker h = {}",
        cfg.body(3).h
    );
    assert!(pl.residual(&cfg) < 1e-12);
}

#[test]
fn rocker_driven_crank_rocker_dead_point_is_singular_not_branch_jump() {
    // Textbook crank–rocker, driven at the rocker pivot D. The rocker's extreme angle is
    // where crank and coupler are stretched out: |AC| = r2 + r3.
    let (r1, r2, r3, r4) = (0.10, 0.03, 0.09, 0.07);
    let ac: f64 = r2 + r3;
    // Angle of D→C with |AC| = ac: law of cosines in triangle A-D-C (angle at D).
    let cos_d = (r1 * r1 + r4 * r4 - ac * ac) / (2.0 * r1 * r4);
    let limit = PI - cos_d.acos(); // rocker angle from +x
    let fb = FourBar::new(r1, r2, r3, r4, Assembly::Open).unwrap();
    let c0 = fb.solve_new(1.0).unwrap();
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", 1.0);
    let coupler = b.body("coupler", c0.body(2).angle);
    let rocker = b.body("rocker", c0.body(3).angle);
    b.revolute(G, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(r2, 0.0), coupler, Vec2::zeros());
    b.revolute(coupler, Vec2::new(r3, 0.0), rocker, Vec2::new(r4, 0.0));
    let d = b.revolute(G, Vec2::new(r1, 0.0), rocker, Vec2::zeros());
    b.input(d, c0.body(3).angle);
    let pl = b.build().unwrap();
    let r = pl.solve_new(limit);
    assert!(
        matches!(r, Err(Error::Singular { .. })),
        "limit {limit}: {r:?}"
    );
}

/// Issue 14: a failure to assemble names the loop's joints with their bodies and gives
/// the residual in m (before: "loop 0 does not close … residual 1.358e-1 after 50
/// iterations").
#[test]
fn closure_failure_names_the_joints_of_its_loop() {
    use linkdyn::{BodyId, PlanarBuilder, Vec2};
    let build = |ground: f64| {
        let mut b = PlanarBuilder::new();
        let (crank, coupler, rocker) = (
            b.body("crank", 0.0),
            b.body("coupler", 0.4),
            b.body("rocker", 1.3),
        );
        let g = BodyId::GROUND;
        let input = b.revolute(g, Vec2::zeros(), crank, Vec2::zeros());
        b.revolute(crank, Vec2::new(0.03, 0.0), coupler, Vec2::zeros());
        b.revolute(coupler, Vec2::new(0.09, 0.0), rocker, Vec2::new(0.07, 0.0));
        b.revolute(g, Vec2::new(ground, 0.0), rocker, Vec2::zeros());
        b.input(input, 0.0);
        b.build()
    };
    // A ground pivot 0.5 m away: the approximate pose cannot close.
    let err = build(0.5).unwrap_err();
    let Error::ClosureFailed {
        joints, residual, ..
    } = &err
    else {
        panic!("expected a closure failure, got {err:?}");
    };
    assert_eq!(
        joints.iter().map(|j| j.index).collect::<Vec<_>>(),
        vec![0, 1, 2, 3]
    );
    assert_eq!(
        joints[2].bodies,
        ["coupler".to_string(), "rocker".to_string()]
    );
    assert!(*residual > 0.1, "{residual} m");
    let text = err.to_string();
    assert!(
        text.contains("2 (coupler–rocker)") && text.contains(" m after"),
        "{text}"
    );
    // A double rocker driven past its limit on the dyad path names the dyad's joints.
    let pl = build(0.14).unwrap();
    let err = pl.solve_new(std::f64::consts::PI).unwrap_err();
    let cause = match &err {
        Error::OutOfRange { source, .. } => &**source,
        e => e,
    };
    match cause {
        Error::ClosureFailed { joints, .. } => {
            let mut idx: Vec<usize> = joints.iter().map(|j| j.index).collect();
            idx.sort_unstable();
            assert_eq!(idx, vec![1, 2, 3], "{err}");
            assert!(joints.iter().all(|j| !j.bodies[0].is_empty()), "{err}");
        }
        Error::Singular { .. } | Error::DeadPoint { .. } => {}
        e => panic!("expected an assembly failure, got {e:?}"),
    }
}
