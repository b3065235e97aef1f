//! What `BodyKinematics`, `Orientation` and `Configuration` promise, each checked against a
//! value computed here independently: the point formulas against finite differences of a
//! prescribed motion, the checks against configurations written by hand (issue 16, item 4:
//! mutants of `src/kinematics.rs`, and of `src/kinematics/` after its split, that no test
//! noticed).

use linkdyn::reference;
use linkdyn::{Assembly, BodyId, BodyKinematics, Configuration, Error, Linkage, Orientation, Vec2};

/// A body moving with the input as φ(θ) = φ₀ + h·θ + h′·θ²/2 and origin
/// o(θ) = o₀ + o′·θ + o″·θ²/2 (θ measured from the pose), so that its coefficients at θ = 0
/// are the ones stated.
fn moving_body() -> BodyKinematics {
    BodyKinematics {
        angle: 0.7,
        h: 1.3,
        h_prime: -0.4,
        origin: Vec2::new(0.2, -0.1),
        origin_h: Vec2::new(0.05, 0.3),
        origin_h_prime: Vec2::new(-0.2, 0.1),
    }
}

/// World position at input θ of the point `local` of [`moving_body`], from the motion.
fn position_along(b: &BodyKinematics, local: Vec2, theta: f64) -> Vec2 {
    let phi = b.angle + b.h * theta + 0.5 * b.h_prime * theta * theta;
    let o = b.origin + b.origin_h * theta + b.origin_h_prime * (0.5 * theta * theta);
    let (s, c) = phi.sin_cos();
    o + Vec2::new(c * local.x - s * local.y, s * local.x + c * local.y)
}

#[test]
fn point_coefficients_are_the_derivatives_of_its_position() {
    let b = moving_body();
    let d = 1e-4;
    for local in [
        Vec2::new(0.08, 0.0),
        Vec2::new(0.0, -0.05),
        Vec2::new(0.03, 0.04),
    ] {
        let p = b.point(local);
        let (rm, r0, rp) = (
            position_along(&b, local, -d),
            position_along(&b, local, 0.0),
            position_along(&b, local, d),
        );
        let h = (rp - rm) / (2.0 * d);
        let hp = (rp - r0 * 2.0 + rm) / (d * d);
        assert!(
            (p.position - r0).norm() < 1e-15,
            "{:?} vs {r0:?}",
            p.position
        );
        assert!((p.h - h).norm() < 1e-8, "{:?} vs {h:?}", p.h);
        assert!((p.h_prime - hp).norm() < 1e-5, "{:?} vs {hp:?}", p.h_prime);
    }
}

#[test]
fn to_local_inverts_the_body_frame() {
    let b = moving_body();
    let local = Vec2::new(0.03, -0.02);
    let world = position_along(&b, local, 0.0);
    let back = b.to_local(world);
    assert!((back - local).norm() < 1e-15, "{back:?}");
    // The origin is the local zero; a world step along the body's x axis is a local x step.
    assert!(b.to_local(b.origin).norm() < 1e-15);
    let x_axis = Vec2::new(b.angle.cos(), b.angle.sin());
    let step = b.to_local(b.origin + x_axis * 0.1);
    assert!((step - Vec2::new(0.1, 0.0)).norm() < 1e-15, "{step:?}");
}

#[test]
fn orientation_signs_and_their_inverse() {
    use Orientation::{Clockwise, CounterClockwise};
    assert_eq!(CounterClockwise.sign(), 1.0);
    assert_eq!(Clockwise.sign(), -1.0);
    assert_eq!(CounterClockwise.reversed(), Clockwise);
    assert_eq!(Clockwise.reversed(), CounterClockwise);
    assert_eq!(Orientation::from_sign(2.5), Some(CounterClockwise));
    assert_eq!(Orientation::from_sign(1e-300), Some(CounterClockwise));
    assert_eq!(Orientation::from_sign(-1e-300), Some(Clockwise));
    assert_eq!(Orientation::from_sign(-3.0), Some(Clockwise));
    assert_eq!(Orientation::from_sign(0.0), None);
    assert_eq!(Orientation::from_sign(-0.0), None);
    assert_eq!(Orientation::from_sign(f64::NAN), None);
    for o in [Clockwise, CounterClockwise] {
        assert_eq!(Orientation::from_sign(o.sign()), Some(o));
    }
}

#[test]
fn check_shape_compares_both_counts() {
    let cfg = Configuration::new(4, 3);
    assert!(cfg.check_shape(4, 3, "test").is_ok());
    for (bodies, coordinates) in [(4, 2), (5, 3), (3, 4)] {
        match cfg.check_shape(bodies, coordinates, "test") {
            Err(Error::UnknownIndex {
                kind: "body",
                index: 4,
                count,
                item,
            }) => {
                assert_eq!(count, bodies);
                assert!(item.contains("test") && item.contains("4 bodies and 3 coordinates"));
            }
            other => panic!("({bodies}, {coordinates}): {other:?}"),
        }
    }
}

#[test]
fn check_finite_finds_any_non_finite_component() {
    let finite = BodyKinematics {
        angle: 0.1,
        h: 0.2,
        h_prime: 0.3,
        origin: Vec2::new(0.4, 0.5),
        origin_h: Vec2::new(0.6, 0.7),
        origin_h_prime: Vec2::new(0.8, 0.9),
    };
    let mut cfg = Configuration::new(3, 2);
    cfg.parts_mut().bodies.fill(finite);
    assert!(cfg.check_finite(0.25).is_ok());
    let breaks: [fn(&mut BodyKinematics); 6] = [
        |b| b.angle = f64::NAN,
        |b| b.h_prime = f64::INFINITY,
        |b| b.origin.x = f64::NAN,
        |b| b.origin_h.y = f64::NEG_INFINITY,
        |b| b.origin_h_prime.x = f64::INFINITY,
        |b| b.origin_h_prime.y = f64::NAN,
    ];
    for (k, spoil) in breaks.iter().enumerate() {
        let mut bad = finite;
        spoil(&mut bad);
        cfg.parts_mut().bodies[2] = bad;
        match cfg.check_finite(0.25) {
            Err(Error::NonFinite { what, theta, .. }) => {
                assert_eq!(what, "kinematic coefficients");
                assert_eq!(theta, 0.25);
            }
            other => panic!("break {k}: {other:?}"),
        }
        cfg.parts_mut().bodies[2] = finite;
    }
}

#[test]
fn a_solve_fills_the_configuration_and_invalidate_forgets_it() {
    let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).expect("builds");
    let mut cfg = fb.configuration();
    assert!(!cfg.is_solved());
    assert!(cfg.theta().is_nan());
    fb.solve(0.3, &mut cfg).expect("solves");
    assert!(cfg.is_solved());
    assert_eq!(cfg.theta(), 0.3);
    cfg.invalidate();
    assert!(!cfg.is_solved());
    cfg.mark_solved(-0.7);
    assert!(cfg.is_solved());
    assert_eq!(cfg.theta(), -0.7);
}

#[test]
fn bodies_by_index_id_and_try_body_agree() {
    let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).expect("builds");
    let cfg = fb.solve_new(0.3).expect("solves");
    assert_eq!(cfg.bodies().len(), 4);
    // The crank turns with the input; the others have moved off the zero pose.
    assert!((cfg.body(1).angle - 0.3).abs() < 1e-12);
    for k in 0..4 {
        assert_eq!(cfg[BodyId::new(k)], cfg.bodies()[k]);
        assert_eq!(*cfg.try_body(k).expect("a body"), cfg.bodies()[k]);
        assert_eq!(*cfg.body(k), cfg.bodies()[k]);
        if k > 0 {
            assert_ne!(cfg.bodies()[k], BodyKinematics::default(), "body {k}");
        }
    }
    // A point of the rocker through the configuration (cached rotations) and the body.
    let local = Vec2::new(0.07, 0.0);
    let (a, b) = (cfg.point(3, local), cfg.body(3).point(local));
    assert!((a.position - b.position).norm() < 1e-15);
    assert!((a.h - b.h).norm() < 1e-14 && (a.h_prime - b.h_prime).norm() < 1e-13);
}

#[test]
fn coordinates_and_their_derivatives_agree_with_finite_differences() {
    let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).expect("builds");
    let (theta, d) = (0.6, 1e-4);
    let at = |t: f64| fb.solve_new(t).expect("solves");
    let (m, c, p) = (at(theta - d), at(theta), at(theta + d));
    let n = c.coordinates().len();
    assert!(n >= 3, "{n} coordinates");
    assert_eq!(c.coordinates_h().len(), n);
    assert_eq!(c.coordinates_h_prime().len(), n);
    for i in 0..n {
        let (qm, q0, qp) = (m.coordinates()[i], c.coordinates()[i], p.coordinates()[i]);
        let h = (qp - qm) / (2.0 * d);
        let hp = (qp - 2.0 * q0 + qm) / (d * d);
        assert!((c.coordinates_h()[i] - h).abs() < 1e-6, "q′[{i}]");
        assert!((c.coordinates_h_prime()[i] - hp).abs() < 1e-4, "q″[{i}]");
    }
    // At least one coordinate moves, and not uniformly.
    assert!(c.coordinates_h().iter().any(|x| x.abs() > 0.1));
    assert!(c.coordinates_h_prime().iter().any(|x| x.abs() > 0.01));
}

#[test]
fn a_clone_and_clone_from_copy_everything() {
    let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).expect("builds");
    let solved = fb.solve_new(1.1).expect("solves");
    assert_eq!(solved.clone(), solved);
    let mut into = fb.configuration();
    into.clone_from(&solved);
    assert_eq!(into, solved);
    assert!(into.is_solved() && into.theta() == 1.1);
}

/// The four-bar of the tests above as a `PlanarLinkage` solved by Newton's method on its
/// loop equations, in assembly `assembly`.
fn newton_four_bar(assembly: Assembly) -> linkdyn::PlanarLinkage {
    let (pl, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, assembly, 0.4).expect("builds");
    pl.with_options(linkdyn::SolverOptions {
        method: linkdyn::SolveMethod::Newton,
        ..Default::default()
    })
}

#[test]
fn a_newton_solve_records_the_jacobian_orientation_and_a_written_pose_forgets_it() {
    let open = newton_four_bar(Assembly::Open)
        .solve_new(0.4)
        .expect("solves");
    let crossed = newton_four_bar(Assembly::Crossed)
        .solve_new(0.4)
        .expect("solves");
    // The two assemblies at one θ are the two roots of the loop equations, on either
    // side of the singular positions (det Φ_q = 0): opposite orientations.
    let (a, b) = (
        open.branch()
            .jacobian_orientation()
            .expect("a Newton solve"),
        crossed
            .branch()
            .jacobian_orientation()
            .expect("a Newton solve"),
    );
    assert_eq!(a, b.reversed());
    // The structural (closed-form) solve of the same linkage makes no Newton solve.
    let (pl, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.4).expect("builds");
    assert_eq!(
        pl.solve_new(0.4)
            .expect("solves")
            .branch()
            .jacobian_orientation(),
        None
    );
    // A pose written by hand, or forgotten, has no known branch.
    let mut written = open.clone();
    written.parts_mut();
    assert_eq!(written.branch().jacobian_orientation(), None);
    assert_eq!(written.branch().modes().len(), 0);
    let mut forgotten = open.clone();
    forgotten.invalidate();
    assert_eq!(forgotten.branch().jacobian_orientation(), None);
}

#[test]
fn configurations_are_equal_only_when_every_part_but_the_owner_is() {
    let nw = newton_four_bar(Assembly::Open);
    let solved = nw.solve_new(0.4).expect("solves");
    // The same pose solved by another build of the mechanism: another owner, equal.
    let other_build = newton_four_bar(Assembly::Open);
    let again = other_build.solve_new(0.4).expect("solves");
    assert_ne!(again.owner(), solved.owner());
    assert_eq!(again, solved);
    // The solved pose copied by hand: everything but the branch is the same (Newton's
    // rotations are (sin φ, cos φ) of its angles, as `mark_solved` takes them).
    let copy = |from: &Configuration, theta: f64| {
        let mut c = Configuration::new(from.bodies().len(), from.coordinates().len());
        let parts = c.parts_mut();
        parts.bodies.copy_from_slice(from.bodies());
        parts.q.copy_from_slice(from.coordinates());
        parts.q_h.copy_from_slice(from.coordinates_h());
        parts.q_h_prime.copy_from_slice(from.coordinates_h_prime());
        c.mark_solved(theta);
        c
    };
    let by_hand = copy(&solved, 0.4);
    assert!(by_hand.is_solved() && by_hand.theta() == solved.theta());
    assert_eq!(by_hand.bodies(), solved.bodies());
    assert_eq!(by_hand.coordinates(), solved.coordinates());
    assert_eq!(by_hand.coordinates_h(), solved.coordinates_h());
    assert_eq!(by_hand.coordinates_h_prime(), solved.coordinates_h_prime());
    for k in 0..4 {
        assert_eq!(by_hand.rotation(k), solved.rotation(k), "body {k}");
    }
    assert_ne!(by_hand.branch(), solved.branch());
    assert_ne!(by_hand, solved, "they differ in the branch alone");
    assert_eq!(by_hand, copy(&solved, 0.4));
    // Each other part alone.
    assert_ne!(copy(&solved, 0.5), by_hand, "θ");
    let mut unsolved = by_hand.clone();
    unsolved.parts_mut(); // writes nothing but marks it unsolved
    assert_ne!(unsolved, by_hand, "solved");
    type Edit = fn(&mut Configuration);
    let edits: [(&str, Edit); 4] = [
        ("bodies", |c| c.parts_mut().bodies[2].h += 1e-3),
        ("q", |c| c.parts_mut().q[1] += 1e-3),
        ("q′", |c| c.parts_mut().q_h[1] += 1e-3),
        ("q″", |c| c.parts_mut().q_h_prime[1] += 1e-3),
    ];
    for (what, edit) in edits {
        let mut c = by_hand.clone();
        edit(&mut c);
        c.mark_solved(0.4);
        assert_ne!(c, by_hand, "{what}");
    }
    // The rotations alone: solved at another angle, then the angle written back without
    // marking it solved again (the rotations stay those of the other angle).
    let rotated = |angle: f64| {
        let mut c = Configuration::new(2, 1);
        c.parts_mut().bodies[1].angle = angle;
        c.mark_solved(0.4);
        c.parts_mut().bodies[1].angle = 0.0;
        c
    };
    let (zero, turned) = (rotated(0.0), rotated(0.5));
    assert_eq!(zero.bodies(), turned.bodies());
    assert_eq!(zero.theta(), turned.theta());
    assert_eq!(zero, rotated(0.0));
    assert_ne!(turned, zero, "rotations");
}

#[test]
fn a_body_point_is_its_body_frame_carried_into_the_world() {
    let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).expect("builds");
    let theta = 0.9;
    let cfg = fb.solve_new(theta).expect("solves");
    // The crank pin, 0.03 m out along the crank, which turns with the input about the
    // ground origin: r = 0.03·(cos θ, sin θ), h_g = k × r, h_g′ = −r.
    let pin = linkdyn::BodyPoint {
        body: BodyId::new(1),
        local: Vec2::new(0.03, 0.0),
    };
    let k = pin.kinematics(&cfg);
    let r = Vec2::new(theta.cos(), theta.sin()) * 0.03;
    assert!((k.position - r).norm() < 1e-15);
    assert!((k.h - Vec2::new(-r.y, r.x)).norm() < 1e-15);
    assert!((k.h_prime + r).norm() < 1e-15);
}
