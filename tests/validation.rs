//! Issue 6 item 1, the cases `tests/errors.rs` does not cover: coincident ground pivots,
//! loads built as literals (public fields bypass their constructors), loads on missing
//! bodies, mass properties out of their domain, a mobility other than 1. Each is a typed
//! error naming the item and carrying the value.

use linkdyn::{
    reference, Assembly, BodyId, Error, GeneralisedEom, Gravity, Linkage, MassProperties,
    PlanarBuilder, PlanarLinkage, PointForce, SolverOptions, SpringDamper, Torque, TorqueLaw,
    TorsionSpringDamper, Vec2,
};

const G: BodyId = BodyId::GROUND;

/// A crank–rocker (0.10, 0.03, 0.09, 0.07) with its rocker pivot at `d` on the ground.
fn four_bar_with_ground_pivot(d: Vec2) -> linkdyn::Result<PlanarLinkage> {
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", 0.5);
    let coupler = b.body("coupler", 0.3);
    let rocker = b.body("rocker", 1.6);
    let a = b.revolute(G, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(0.03, 0.0), coupler, Vec2::zeros());
    b.revolute(coupler, Vec2::new(0.09, 0.0), rocker, Vec2::new(0.07, 0.0));
    b.revolute(G, d, rocker, Vec2::zeros());
    b.input(a, 0.5);
    b.build()
}

fn invalid<T: std::fmt::Debug>(r: linkdyn::Result<T>) -> (String, f64) {
    match r {
        Err(Error::InvalidParameter { item, value, .. }) => (item, value),
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

fn unknown_body<T: std::fmt::Debug>(r: linkdyn::Result<T>) -> (usize, usize, String) {
    match r {
        Err(Error::UnknownIndex {
            kind: "body",
            index,
            count,
            item,
        }) => (index, count, item),
        other => panic!("expected UnknownIndex of a body, got {other:?}"),
    }
}

fn eom() -> GeneralisedEom<PlanarLinkage> {
    let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.5).unwrap();
    let bar =
        |m: f64, l: f64| MassProperties::uniform_bar(m, Vec2::zeros(), Vec2::new(l, 0.0)).unwrap();
    let masses = vec![
        MassProperties::massless(),
        bar(0.1, 0.03),
        bar(0.3, 0.09),
        bar(0.2, 0.07),
    ];
    GeneralisedEom::new(fb, masses).unwrap()
}

#[test]
fn four_bar_with_both_ground_pivots_at_one_place_is_a_zero_length_ground_link() {
    let (item, value) = invalid(four_bar_with_ground_pivot(Vec2::zeros()));
    assert!(
        item.contains("ground") && item.contains("pivots coincide"),
        "{item}"
    );
    assert_eq!(value, 0.0);
    // Apart, the same parts build and close.
    let fb = four_bar_with_ground_pivot(Vec2::new(0.10, 0.0)).unwrap();
    assert!(fb.residual(&fb.solve_new(1.0).unwrap()) < 1e-12);
}

#[test]
fn coincident_ground_points_stay_legal_where_a_slide_fixes_the_geometry() {
    // A centred slider-crank: the crank pivot lies on the slide line (both at the ground
    // origin), which is an ordinary mechanism, not a degenerate one.
    let sc = reference::slider_crank(0.05, 0.2, 0.0, Assembly::Open, 0.3).unwrap();
    let linkage = &sc.0;
    assert!(linkage.residual(&linkage.solve_new(1.0).unwrap()) < 1e-12);
}

#[test]
fn a_five_bar_has_mobility_two() {
    let mut b = PlanarBuilder::new();
    let l1 = b.body("l1", 1.0);
    let l2 = b.body("l2", 0.2);
    let l3 = b.body("l3", -0.2);
    let l4 = b.body("l4", 2.0);
    let a = b.revolute(G, Vec2::zeros(), l1, Vec2::zeros());
    b.revolute(l1, Vec2::new(0.03, 0.0), l2, Vec2::zeros());
    b.revolute(l2, Vec2::new(0.06, 0.0), l3, Vec2::zeros());
    b.revolute(l3, Vec2::new(0.06, 0.0), l4, Vec2::new(0.03, 0.0));
    b.revolute(G, Vec2::new(0.10, 0.0), l4, Vec2::zeros());
    b.input(a, 1.0);
    match b.build() {
        Err(Error::Mobility {
            mobility,
            links,
            lower_pairs,
            ..
        }) => assert_eq!((mobility, links, lower_pairs), (2, 5, 5)),
        other => panic!("{other:?}"),
    }
}

#[test]
fn negative_or_non_finite_mass_properties_name_the_body() {
    let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.5).unwrap();
    for (mass, inertia, cg) in [
        (-0.1, 1e-4, 0.0),
        (0.1, -1e-4, 0.0),
        (f64::NAN, 1e-4, 0.0),
        (0.1, f64::INFINITY, 0.0),
        (0.1, 1e-4, f64::NAN),
    ] {
        // A literal: the public fields bypass MassProperties::new.
        let bad = MassProperties {
            mass,
            cg: Vec2::new(cg, 0.0),
            inertia,
        };
        let masses = vec![MassProperties::massless(), bad, bad, bad];
        let (item, value) = invalid(GeneralisedEom::new(fb.clone(), masses));
        assert!(item.starts_with("body 1 (crank)"), "{item}");
        assert!(
            value.is_nan() || value < 0.0 || value.is_infinite(),
            "{value}"
        );
        assert!(MassProperties::new(mass, Vec2::new(cg, 0.0), inertia).is_err());
    }
    // One entry per body.
    let (index, count, _) =
        unknown_body(GeneralisedEom::new(fb, vec![MassProperties::massless(); 3]));
    assert_eq!((index, count), (3, 4));
}

#[test]
fn a_load_on_a_body_that_does_not_exist_is_an_unknown_index() {
    let torque = Torque::new(7, 0, TorqueLaw::Constant(1.0)).unwrap();
    assert_eq!(unknown_body(eom().with_load(torque)).0, 7);
    let reaction = Torque::new(1, 4, TorqueLaw::Constant(1.0)).unwrap();
    assert_eq!(unknown_body(eom().with_load(reaction)).0, 4);
    let force = PointForce {
        body: BodyId::new(5),
        point: Vec2::zeros(),
        force: Vec2::new(0.0, -1.0),
    };
    assert_eq!(unknown_body(eom().with_load(force)).0, 5);
    let spring = SpringDamper::new((0, Vec2::zeros()), (9, Vec2::zeros()), 10.0, 0.1, 0.0).unwrap();
    let (index, count, item) = unknown_body(eom().with_load(spring));
    assert_eq!((index, count), (9, 4));
    assert!(item.contains("spring"), "{item}");
    let torsion = TorsionSpringDamper {
        a: BodyId::GROUND,
        b: BodyId::new(6),
        stiffness: 1.0,
        rest_angle: 0.0,
        damping: 0.0,
    };
    assert_eq!(unknown_body(eom().with_load(torsion)).0, 6);
}

#[test]
fn loads_built_as_literals_are_checked_when_added() {
    let force = |point: Vec2, force: Vec2| PointForce {
        body: BodyId::new(2),
        point,
        force,
    };
    let (item, value) = invalid(eom().with_load(force(Vec2::zeros(), Vec2::new(f64::NAN, 0.0))));
    assert!(item.contains("point force: force"), "{item}");
    assert!(value.is_nan());
    let (item, _) = invalid(eom().with_load(force(Vec2::new(0.0, f64::INFINITY), Vec2::zeros())));
    assert!(item.contains("point force: point"), "{item}");
    let spring = |stiffness: f64, free_length: f64, damping: f64| SpringDamper {
        a: (BodyId::GROUND, Vec2::new(0.05, 0.05)),
        b: (BodyId::new(3), Vec2::new(0.07, 0.0)),
        stiffness,
        free_length,
        damping,
    };
    for (k, l0, c, what) in [
        (-10.0, 0.05, 0.0, "stiffness"),
        (10.0, -0.05, 0.0, "free length"),
        (10.0, 0.05, f64::NAN, "damper"),
    ] {
        let (item, value) = invalid(eom().with_load(spring(k, l0, c)));
        assert!(item.contains(what), "{item}");
        assert!(value.is_nan() || value < 0.0);
    }
    let gravity = Gravity {
        g: Vec2::new(0.0, f64::NEG_INFINITY),
    };
    let (item, value) = invalid(eom().with_load(gravity));
    assert!(item.contains("gravity"), "{item}");
    assert_eq!(value, f64::NEG_INFINITY);
    // Valid literals still go in.
    assert!(eom()
        .with_load(force(Vec2::zeros(), Vec2::new(0.0, -1.0)))
        .unwrap()
        .with_load(spring(10.0, 0.05, 0.1))
        .unwrap()
        .with_load(Gravity {
            g: Vec2::new(0.0, -9.81)
        })
        .is_ok());
}

#[test]
fn solver_options_out_of_their_domain_are_invalid_parameters() {
    let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.5).unwrap();
    let d = SolverOptions::default();
    for (options, what) in [
        (
            SolverOptions {
                tolerance: f64::NAN,
                ..d
            },
            "tolerance",
        ),
        (
            SolverOptions {
                tolerance: -1e-13,
                ..d
            },
            "tolerance",
        ),
        (
            SolverOptions {
                singular_ratio: f64::NAN,
                ..d
            },
            "singular_ratio",
        ),
        (
            SolverOptions {
                singular_ratio: 0.0,
                ..d
            },
            "singular_ratio",
        ),
        (SolverOptions { max_step: 0.0, ..d }, "max_step"),
        (
            SolverOptions {
                max_step: f64::INFINITY,
                ..d
            },
            "max_step",
        ),
        (
            SolverOptions {
                branch_tolerance: -0.5,
                ..d
            },
            "branch_tolerance",
        ),
        // Zero is outside every domain (each must be > 0), not only the negatives.
        (
            SolverOptions {
                tolerance: 0.0,
                ..d
            },
            "tolerance",
        ),
        (
            SolverOptions {
                branch_tolerance: 0.0,
                ..d
            },
            "branch_tolerance",
        ),
        (
            SolverOptions {
                max_iterations: 0,
                ..d
            },
            "max_iterations",
        ),
    ] {
        // Set on a built linkage: the solve refuses them.
        let set = fb.clone().with_options(options);
        let (item, _) = invalid(set.solve_new(1.0));
        assert!(item.contains(what), "{item}");
        // Given to the builder: the build refuses them.
        let mut b = PlanarBuilder::new();
        let crank = b.body("crank", 0.5);
        let coupler = b.body("coupler", 0.3);
        let rocker = b.body("rocker", 1.6);
        let a = b.revolute(G, Vec2::zeros(), crank, Vec2::zeros());
        b.revolute(crank, Vec2::new(0.03, 0.0), coupler, Vec2::zeros());
        b.revolute(coupler, Vec2::new(0.09, 0.0), rocker, Vec2::new(0.07, 0.0));
        b.revolute(G, Vec2::new(0.10, 0.0), rocker, Vec2::zeros());
        b.input(a, 0.5).options(options);
        let (item, _) = invalid(b.build());
        assert!(item.contains(what), "{item}");
    }
}

#[cfg(feature = "quadruped")]
#[test]
fn walking_machine_poses_refuse_non_finite_angles_and_positions() {
    use linkdyn::quadruped::*;
    let m = Machine::new(
        LegDimensions::design_n(),
        CrankArrangement::A,
        MassAssumptions::default(),
    )
    .unwrap();
    for bad in [f64::NAN, f64::INFINITY] {
        let (item, value) = invalid(m.leg_pose(Leg::LeftFront, bad));
        assert!(item.contains("leg pose"), "{item}");
        assert!(!value.is_finite());
        invalid(m.foot_heights(Leg::RightRear, bad));
        invalid(m.support_leg(bad));
        // Before, a NaN foot position gave a frame pose at x = NaN.
        let (item, _) = invalid(m.frame_pose(Leg::LeftFront, 0.1, bad));
        assert!(item.contains("foot x"), "{item}");
    }
    let walk = m
        .walk(&WalkOptions {
            duration: 0.05,
            ..Default::default()
        })
        .unwrap();
    let sample = walk.samples[10];
    assert!(m.body_poses(&sample, 0.0).is_ok());
    let (item, _) = invalid(m.body_poses(&sample, f64::NAN));
    assert!(item.contains("wheel angle"), "{item}");
    let mut off = sample;
    off.pitch = f64::INFINITY;
    invalid(m.body_poses(&off, 0.0));
}

#[test]
fn equation_of_motion_at_a_non_finite_rate_is_non_finite_not_nan() {
    let eom = eom()
        .with_load(Torque::new(1, 0, TorqueLaw::Constant(0.1)).unwrap())
        .unwrap();
    let mut cfg = eom.linkage().configuration();
    assert!(eom.terms(0.0, 1.0, 2.0, &mut cfg).is_ok());
    // θ̈ = (M − Cθ̇²)/I: a constant torque's M is finite whatever θ̇, so only θ̈ shows it.
    for omega in [f64::NAN, f64::INFINITY, 1e200] {
        match eom.terms(0.0, 1.0, omega, &mut cfg) {
            Err(Error::NonFinite { what, omega: w, .. }) => {
                assert_eq!(what, "generalised acceleration");
                assert!(w.is_nan() || w == omega);
            }
            other => panic!("θ̇ = {omega}: {other:?}"),
        }
    }
}

/// The crank–rocker (0.10, 0.03, 0.09, 0.07) with every length times `s`.
fn scaled_four_bar(s: f64) -> linkdyn::Result<PlanarLinkage> {
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", 0.5);
    let coupler = b.body("coupler", 0.3);
    let rocker = b.body("rocker", 1.6);
    let a = b.revolute(G, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(0.03 * s, 0.0), coupler, Vec2::zeros());
    b.revolute(
        coupler,
        Vec2::new(0.09 * s, 0.0),
        rocker,
        Vec2::new(0.07 * s, 0.0),
    );
    b.revolute(G, Vec2::new(0.10 * s, 0.0), rocker, Vec2::zeros());
    b.input(a, 0.5);
    b.build()
}

#[test]
fn a_linkage_too_small_or_too_large_for_f64_squares_names_its_length_scale() {
    // 1e-160 was a dead point with condition measure NaN, 1e-170 "all 2 pivots coincide".
    for s in [1e-160, 1e-170, 1e160] {
        let (item, value) = invalid(scaled_four_bar(s));
        assert!(item.contains("length scale"), "{s:e}: {item}");
        assert!(
            (value / (0.0725 * s) - 1.0).abs() < 0.01,
            "{s:e}: {value:e}"
        );
    }
    // Inside the range the same linkage solves, to the same angles.
    let unit = scaled_four_bar(1.0).unwrap().solve_new(1.0).unwrap();
    for s in [1e-148, 1e148] {
        let cfg = scaled_four_bar(s).unwrap().solve_new(1.0).unwrap();
        for k in 1..4 {
            let (a, b) = (cfg.body(k).angle, unit.body(k).angle);
            assert!((a - b).abs() < 1e-12, "{s:e}: body {k}: {a} vs {b}");
        }
    }
}
