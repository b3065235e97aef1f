//! `GeneralisedEom`'s sums checked term by term against the definitions, computed here from
//! the bodies' coefficients: I = Σ mᵢ|h_gᵢ|² + Jᵢhᵢ², C = Σ mᵢ h_gᵢ·h_gᵢ′ + Jᵢhᵢhᵢ′,
//! M = Σ M_k, the energies, and the vanishing-inertia test with its scale (issue 16, item 4:
//! mutants of `src/eom/mod.rs` that no test noticed).

use linkdyn::eom::VANISHING_INERTIA;
use linkdyn::BodyId;
use linkdyn::{
    Assembly, BodyKinematics, Configuration, Error, FourBar, GeneralisedEom, Gravity, Linkage,
    MassProperties, Torque, TorqueLaw, TorsionSpringDamper, Vec2,
};

const G: f64 = 9.81;

/// Masses of a four-bar's bodies: two bars with offset centres of gravity and a body with
/// a moment of inertia but no mass.
fn masses() -> Vec<MassProperties> {
    vec![
        MassProperties::massless(),
        MassProperties::new(0.2, Vec2::new(0.01, 0.004), 3e-5).unwrap(),
        MassProperties::new(0.3, Vec2::new(0.04, -0.01), 2e-4).unwrap(),
        MassProperties::new(0.0, Vec2::zeros(), 5e-5).unwrap(),
    ]
}

const SPRING: TorsionSpringDamper = TorsionSpringDamper {
    a: BodyId::new(1),
    b: BodyId::new(2),
    stiffness: 0.7,
    rest_angle: 0.2,
    damping: 0.05,
};

fn eom() -> GeneralisedEom<FourBar> {
    let fb = FourBar::new(0.10, 0.03, 0.09, 0.07, Assembly::Open).unwrap();
    GeneralisedEom::new(fb, masses())
        .unwrap()
        .with_load(Gravity::down(G).unwrap())
        .unwrap()
        .with_load(Torque::new(1, 0, TorqueLaw::Constant(0.5)).unwrap())
        .unwrap()
        .with_load(SPRING)
        .unwrap()
}

/// A pose written by hand (no cached rotations): every coefficient non-zero and distinct.
fn hand_pose() -> Configuration {
    let mut cfg = Configuration::new(4, 3);
    let bodies = [
        (0.7, 1.3, -0.4, [0.2, -0.1], [0.05, 0.3], [-0.2, 0.1]),
        (-1.1, 0.6, 0.9, [0.03, 0.02], [-0.4, 0.25], [0.15, -0.35]),
        (2.3, -0.8, 0.45, [-0.05, 0.07], [0.12, -0.09], [0.3, 0.2]),
    ];
    for (k, (angle, h, h_prime, o, oh, ohp)) in bodies.into_iter().enumerate() {
        cfg.parts_mut().bodies[k + 1] = BodyKinematics {
            angle,
            h,
            h_prime,
            origin: Vec2::new(o[0], o[1]),
            origin_h: Vec2::new(oh[0], oh[1]),
            origin_h_prime: Vec2::new(ohp[0], ohp[1]),
        };
    }
    cfg.mark_solved(0.4);
    cfg
}

/// What the terms should be, from the definitions.
struct Expected {
    inertia: f64,
    centripetal: f64,
    moment: f64,
    potential: f64,
    damper: f64,
}

fn expected(cfg: &Configuration, omega: f64) -> Expected {
    let mut e = Expected {
        inertia: 0.0,
        centripetal: 0.0,
        moment: 0.0,
        potential: 0.0,
        damper: 0.0,
    };
    for (k, m) in masses().iter().enumerate().skip(1) {
        let b = cfg.body(k);
        let (s, c) = b.angle.sin_cos();
        let arm = Vec2::new(c * m.cg.x - s * m.cg.y, s * m.cg.x + c * m.cg.y);
        let arm_perp = Vec2::new(-arm.y, arm.x);
        let hg = b.origin_h + arm_perp * b.h;
        let hgp = b.origin_h_prime + arm_perp * b.h_prime - arm * (b.h * b.h);
        e.inertia += m.mass * hg.norm_squared() + m.inertia * b.h * b.h;
        e.centripetal += m.mass * hg.dot(&hgp) + m.inertia * b.h * b.h_prime;
        // Gravity along −y: M = −g Σ m h_gy, V = g Σ m y_g.
        e.moment -= G * m.mass * hg.y;
        e.potential += G * m.mass * (b.origin + arm).y;
    }
    // The drive: 0.5 N·m on the crank against the ground.
    e.moment += 0.5 * (cfg.body(1).h - cfg.body(0).h);
    // The torsion spring-damper between bodies 1 and 2.
    let (b1, b2) = (cfg.body(1), cfg.body(2));
    let (d, rel) = (b2.angle - b1.angle - SPRING.rest_angle, b2.h - b1.h);
    e.moment += (-SPRING.stiffness * d - SPRING.damping * rel * omega) * rel;
    e.potential += 0.5 * SPRING.stiffness * d * d;
    e.damper = -SPRING.damping * rel * rel * omega;
    e
}

fn close(a: f64, b: f64, what: &str) {
    assert!(
        (a - b).abs() <= 1e-12 * b.abs().max(1e-12),
        "{what}: {a:e} vs {b:e}"
    );
}

fn check_terms_against_definitions(cfg: &Configuration) {
    let eom = eom();
    let omega = 1.7;
    let e = expected(cfg, omega);
    let terms = eom.terms_at(0.3, omega, cfg).expect("terms");
    close(terms.inertia, e.inertia, "I");
    close(terms.centripetal, e.centripetal, "C");
    close(terms.moment, e.moment, "M");
    let accel = (e.moment - e.centripetal * omega * omega) / e.inertia;
    close(terms.acceleration, accel, "θ̈");
    let (i, c) = eom.inertia_terms(cfg);
    close(i, e.inertia, "inertia_terms I");
    close(c, e.centripetal, "inertia_terms C");
    close(eom.moment(0.3, omega, cfg), e.moment, "moment");
    close(
        eom.kinetic_energy(omega, cfg),
        0.5 * e.inertia * omega * omega,
        "T",
    );
    close(eom.potential_energy(cfg), e.potential, "V");
    let mut out = [f64::NAN; 3];
    eom.non_conservative_into(0.3, omega, cfg, &mut out);
    close(out[0], 0.0, "gravity's non-conservative part");
    close(out[1], 0.5 * (cfg.body(1).h - cfg.body(0).h), "the drive");
    close(out[2], e.damper, "the damper");
}

#[test]
fn terms_of_a_hand_written_pose_follow_the_definitions() {
    check_terms_against_definitions(&hand_pose());
}

#[test]
fn terms_of_a_solved_pose_follow_the_definitions() {
    let eom = eom();
    let mut cfg = eom.linkage().configuration();
    for theta in [0.3, 2.0, -2.5] {
        let terms = eom.terms(0.3, theta, 1.7, &mut cfg).expect("terms");
        assert_eq!(cfg.theta(), theta);
        check_terms_against_definitions(&cfg);
        assert_eq!(terms, eom.terms_at(0.3, 1.7, &cfg).unwrap());
    }
}

#[test]
fn accessors_return_what_was_given() {
    let eom = eom();
    assert_eq!(eom.masses(), &masses()[..]);
    let names: Vec<String> = eom.loads().iter().map(|l| l.name()).collect();
    assert_eq!(names, ["gravity", "torque_1_0", "torsion_1_2"]);
    // A load on a body the linkage does not have is refused, and not added.
    let mut eom = eom;
    assert!(eom
        .add_load(Box::new(
            Torque::new(9, 0, TorqueLaw::Constant(1.0)).unwrap()
        ))
        .is_err());
    assert_eq!(eom.loads().len(), 3);
}

/// A four-bar's bodies: a point mass of 1 kg on body 1 (origin speed ε), a disc of 2 kg·m²
/// without mass on body 2 (rate ε), and a massless body 3 moving fast (origin speed 5, rate
/// 3). I = 3ε²; the scale is (Σm)·max|h_o|² + (ΣJ + m|cg|²)·max h² = 1·25 + 2·9 = 43.
fn still_masses_eom() -> GeneralisedEom<FourBar> {
    let fb = FourBar::new(0.10, 0.03, 0.09, 0.07, Assembly::Open).unwrap();
    let masses = vec![
        MassProperties::massless(),
        MassProperties::point(1.0, Vec2::zeros()).unwrap(),
        MassProperties::new(0.0, Vec2::zeros(), 2.0).unwrap(),
        MassProperties::massless(),
    ];
    GeneralisedEom::new(fb, masses).unwrap()
}

fn still_masses_pose(eps: f64) -> Configuration {
    let mut cfg = Configuration::new(4, 3);
    {
        let parts = cfg.parts_mut();
        parts.bodies[1].origin_h = Vec2::new(eps, 0.0);
        parts.bodies[2].h = eps;
        parts.bodies[3].origin_h = Vec2::new(3.0, 4.0);
        parts.bodies[3].h = 3.0;
    }
    cfg.mark_solved(0.1);
    cfg
}

#[test]
fn inertia_below_its_scale_is_vanishing() {
    let eom = still_masses_eom();
    let scale = 1.0 * 25.0 + 2.0 * 9.0;
    assert_eq!(eom.inertia_scale(&still_masses_pose(1e-5)), scale);
    // I = 3e-10 < 1e-9 · 43.
    match eom.terms_at(0.0, 1.0, &still_masses_pose(1e-5)) {
        Err(Error::VanishingInertia {
            theta,
            inertia,
            scale: s,
            limit,
        }) => {
            assert_eq!(theta, 0.1);
            close(inertia, 3e-10, "I");
            assert_eq!(s, scale);
            assert_eq!(limit, VANISHING_INERTIA);
        }
        other => panic!("{other:?}"),
    }
    // I = 3e-6 is far above the limit: θ̈ = −C θ̇²/I = 0 (nothing accelerates the pose).
    let terms = eom
        .terms_at(0.0, 1.0, &still_masses_pose(1e-3))
        .expect("terms");
    close(terms.inertia, 3e-6, "I");
    // I = 0 is not a vanishing inertia but none.
    match eom.terms_at(0.0, 1.0, &still_masses_pose(0.0)) {
        Err(Error::NonPositiveInertia { theta, inertia }) => {
            assert_eq!((theta, inertia), (0.1, 0.0));
        }
        other => panic!("{other:?}"),
    }
}

/// I exactly at the limit, VANISHING_INERTIA·scale, is not below it: a still point mass of
/// 999 999 999 kg and a disc of 1 kg·m² at rate 1 beside a massless body whose origin moves
/// at 1 m/rad give I = 1 and a scale of exactly 1e9.
#[test]
fn inertia_at_the_limit_is_not_vanishing() {
    assert_eq!(VANISHING_INERTIA * 1e9, 1.0);
    let fb = FourBar::new(0.10, 0.03, 0.09, 0.07, Assembly::Open).unwrap();
    let masses = vec![
        MassProperties::massless(),
        MassProperties::point(999_999_999.0, Vec2::zeros()).unwrap(),
        MassProperties::new(0.0, Vec2::zeros(), 1.0).unwrap(),
        MassProperties::massless(),
    ];
    let eom = GeneralisedEom::new(fb, masses).unwrap();
    let mut cfg = Configuration::new(4, 3);
    {
        let parts = cfg.parts_mut();
        parts.bodies[2].h = 1.0;
        parts.bodies[3].origin_h = Vec2::new(1.0, 0.0);
    }
    cfg.mark_solved(0.0);
    assert_eq!(eom.inertia_scale(&cfg), 1e9);
    let terms = eom
        .terms_at(0.0, 1.0, &cfg)
        .expect("I at the limit is kept");
    assert_eq!(terms.inertia, 1.0);
}

#[test]
fn a_non_finite_rate_is_a_non_finite_acceleration() {
    // No velocity-dependent load: the moment stays finite, θ̈ does not.
    let eom = still_masses_eom();
    match eom.terms_at(0.0, f64::INFINITY, &still_masses_pose(1e-3)) {
        Err(Error::NonFinite { what, .. }) => assert_eq!(what, "generalised acceleration"),
        other => panic!("{other:?}"),
    }
}
