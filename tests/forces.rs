//! Force analysis: joint reactions, inverse dynamics, shaking force and moment.
//!
//! The four-bar and the slider-crank are checked against the matrix method of Norton,
//! *Design of Machinery* (5th ed., §§11.5–11.6 and 11.8), written out here from its
//! free-body diagrams with the kinematics of the closed-form `FourBar` / `SliderCrank`
//! and the textbook's rigid-body acceleration formulas; everything else against the
//! balance and power identities every force analysis must satisfy.

use linkdyn::forces::{ForceAnalysis, Reactions};
use linkdyn::reference;
use linkdyn::walking::jansen;
use linkdyn::walking::jansen::JansenDimensions;
use linkdyn::BodyId;
use linkdyn::*;
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;

const G: f64 = 9.81;

fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// A body's mass properties with the centre of gravity off the line of its joints.
fn body(mass: f64, cg: Vec2, inertia: f64) -> MassProperties {
    MassProperties::new(mass, cg, inertia).unwrap()
}

/// Velocity coefficient (per unit input) of the material point of `body` at world `p`.
fn point_h(cfg: &Configuration, body: usize, p: Vec2) -> Vec2 {
    let b = cfg.body(body);
    b.point(b.to_local(p)).h
}

/// Every wrench on every body at a state: the loads', the joint reactions (on a, and the
/// opposite on b) and the drive's. Returned as (body, force, point, couple).
fn all_wrenches<L: Linkage>(
    eom: &GeneralisedEom<L>,
    t: f64,
    omega: f64,
    cfg: &Configuration,
    r: &Reactions,
) -> Vec<(usize, Vec2, Vec2, f64)> {
    let mut loads = Vec::new();
    let ctx = eom.context(t, omega, cfg);
    for l in eom.loads() {
        assert!(l.wrenches(&ctx, &mut loads));
    }
    let mut out: Vec<_> = loads
        .iter()
        .map(|w| (w.body, w.force, w.point, w.moment))
        .collect();
    for j in r.joints() {
        out.push((j.a, j.force, j.point, j.moment));
        out.push((j.b, -j.force, j.point, -j.moment));
    }
    let views = eom.linkage().joints();
    let d = &views[r.drive_joint().index()];
    match d.kind {
        JointKind::Prismatic { direction } => {
            let dir = rotate(cfg.body(d.a).angle, direction);
            let at = cfg.body(d.b).point(d.point_b).position;
            out.push((d.b, dir * r.drive(), at, 0.0));
            out.push((d.a, -dir * r.drive(), at, 0.0));
        }
        _ => {
            out.push((d.b, Vec2::zeros(), Vec2::zeros(), r.drive()));
            out.push((d.a, Vec2::zeros(), Vec2::zeros(), -r.drive()));
        }
    }
    out
}

/// Largest |Σ F − m a| (N) and |Σ M_G − J α| (N·m) over the moving bodies.
fn imbalance<L: Linkage>(
    eom: &GeneralisedEom<L>,
    t: f64,
    omega: f64,
    alpha: f64,
    cfg: &Configuration,
    r: &Reactions,
) -> (f64, f64) {
    let n = eom.linkage().body_count();
    let mut f = vec![Vec2::zeros(); n];
    let mut m = vec![0.0; n];
    let cg: Vec<Vec2> = (0..n)
        .map(|i| cfg.point(i, eom.masses()[i].cg).position)
        .collect();
    for (b, force, at, couple) in all_wrenches(eom, t, omega, cfg, r) {
        f[b] += force;
        m[b] += cross(at - cg[b], force) + couple;
    }
    let (mut fe, mut me) = (0.0f64, 0.0f64);
    for i in 1..n {
        let mp = eom.masses()[i];
        let k = cfg.body(i);
        let p = k.point(mp.cg);
        let a = p.h * alpha + p.h_prime * omega * omega;
        fe = fe.max((f[i] - a * mp.mass).norm());
        me = me.max((m[i] - mp.inertia * (k.h * alpha + k.h_prime * omega * omega)).abs());
    }
    (fe, me)
}

/// Σ over joints of reaction · relative velocity (W), and the scale Σ |F|·|v| it is
/// compared with.
fn joint_power<L: Linkage>(
    eom: &GeneralisedEom<L>,
    omega: f64,
    cfg: &Configuration,
    r: &Reactions,
) -> (f64, f64) {
    let (mut p, mut scale) = (0.0, 0.0);
    for j in r.joints() {
        let va = point_h(cfg, j.a, j.point) * omega;
        let vb = point_h(cfg, j.b, j.point) * omega;
        let wa = cfg.body(j.a).h * omega;
        let wb = cfg.body(j.b).h * omega;
        p += j.force.dot(&(va - vb)) + j.moment * (wa - wb);
        scale += j.force.norm() * (va.norm() + vb.norm())
            + j.moment.abs() * (wa.abs() + wb.abs())
            + eom.linkage().body_count() as f64 * f64::MIN_POSITIVE;
    }
    (p, scale)
}

fn crank_rocker_eom(
    cg: [Vec2; 3],
    mass: [f64; 3],
    inertia: [f64; 3],
) -> GeneralisedEom<PlanarLinkage> {
    let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).unwrap();
    let mut m = vec![MassProperties::massless()];
    for k in 0..3 {
        m.push(body(mass[k], cg[k], inertia[k]));
    }
    GeneralisedEom::new(fb, m).unwrap()
}

#[test]
fn four_bar_matches_nortons_matrix_method() {
    let (r1, r2, r3, r4) = (0.10, 0.03, 0.09, 0.07);
    let cg = [
        Vec2::new(0.012, 0.004),
        Vec2::new(0.05, -0.01),
        Vec2::new(0.03, 0.008),
    ];
    let (mass, inertia) = ([0.1, 0.3, 0.2], [2e-5, 3e-4, 1e-4]);
    let p_local = Vec2::new(0.06, 0.02); // coupler point P
    let f_p = Vec2::new(3.0, -2.0);
    let t4 = -0.4; // external torque on the rocker (N·m), reacting on the frame
    let eom = crank_rocker_eom(cg, mass, inertia)
        .with_load(Gravity::down(G).unwrap())
        .unwrap()
        .with_load(PointForce {
            body: BodyId::new(2),
            point: p_local,
            force: f_p,
        })
        .unwrap()
        .with_load(Torque::new(3, 0, TorqueLaw::Constant(t4)).unwrap())
        .unwrap();
    let fa = ForceAnalysis::new(&eom).unwrap();
    let closed = FourBar::new(r1, r2, r3, r4, Assembly::Open).unwrap();
    let mut cfg = eom.linkage().configuration();
    let g = Vec2::new(0.0, -G);
    for k in 0..24 {
        let theta = k as f64 * std::f64::consts::TAU / 24.0;
        let (w2, a2) = (25.0 + k as f64, -40.0 + 7.0 * k as f64);
        let r = fa.solve(0.0, theta, w2, a2, &mut cfg).unwrap();
        // Textbook kinematics: angles and rates from the closed form, accelerations of the
        // centres of gravity by a = a_pivot + α k×R − ω² R.
        let c = closed.solve_new(theta).unwrap();
        let ang = |i: usize| c.body(i).angle;
        let om = |i: usize| c.body(i).h * w2;
        let al = |i: usize| c.body(i).h * a2 + c.body(i).h_prime * w2 * w2;
        let acc = |i: usize, rr: Vec2| perp(rr) * al(i) - rr * om(i).powi(2);
        let (pa, pd) = (Vec2::zeros(), Vec2::new(r1, 0.0));
        let pb = rotate(ang(1), Vec2::new(r2, 0.0));
        let pc = pd + rotate(ang(3), Vec2::new(r4, 0.0));
        let g2 = rotate(ang(1), cg[0]);
        let g3 = pb + rotate(ang(2), cg[1]);
        let g4 = pd + rotate(ang(3), cg[2]);
        let pp = pb + rotate(ang(2), p_local);
        let a_g2 = acc(1, g2);
        let a_b = acc(1, pb);
        let a_g3 = a_b + acc(2, g3 - pb);
        let a_g4 = acc(3, g4 - pd);
        // Unknowns: F12x F12y F32x F32y F43x F43y F14x F14y T12 (Fij: on j from i).
        let mut m = DMatrix::<f64>::zeros(9, 9);
        let mut rhs = DVector::<f64>::zeros(9);
        let (r12, r32) = (pa - g2, pb - g2);
        let (r23, r43, rp) = (pb - g3, pc - g3, pp - g3);
        let (r34, r14) = (pc - g4, pd - g4);
        // Link 2: F12 + F32 + m2 g = m2 aG2; R12×F12 + R32×F32 + T12 = I2 α2.
        m[(0, 0)] = 1.0;
        m[(0, 2)] = 1.0;
        m[(1, 1)] = 1.0;
        m[(1, 3)] = 1.0;
        m[(2, 0)] = -r12.y;
        m[(2, 1)] = r12.x;
        m[(2, 2)] = -r32.y;
        m[(2, 3)] = r32.x;
        m[(2, 8)] = 1.0;
        let f2 = (a_g2 - g) * mass[0];
        rhs[0] = f2.x;
        rhs[1] = f2.y;
        rhs[2] = inertia[0] * al(1);
        // Link 3: F43 − F32 + F_P + m3 g = m3 aG3; R43×F43 − R23×F32 + R_P×F_P = I3 α3.
        m[(3, 4)] = 1.0;
        m[(3, 2)] = -1.0;
        m[(4, 5)] = 1.0;
        m[(4, 3)] = -1.0;
        m[(5, 4)] = -r43.y;
        m[(5, 5)] = r43.x;
        m[(5, 2)] = r23.y;
        m[(5, 3)] = -r23.x;
        let f3 = (a_g3 - g) * mass[1] - f_p;
        rhs[3] = f3.x;
        rhs[4] = f3.y;
        rhs[5] = inertia[1] * al(2) - cross(rp, f_p);
        // Link 4: F14 − F43 + m4 g = m4 aG4; R14×F14 − R34×F43 + T4 = I4 α4.
        m[(6, 6)] = 1.0;
        m[(6, 4)] = -1.0;
        m[(7, 7)] = 1.0;
        m[(7, 5)] = -1.0;
        m[(8, 6)] = -r14.y;
        m[(8, 7)] = r14.x;
        m[(8, 4)] = r34.y;
        m[(8, 5)] = -r34.x;
        let f4 = (a_g4 - g) * mass[2];
        rhs[6] = f4.x;
        rhs[7] = f4.y;
        rhs[8] = inertia[2] * al(3) - t4;
        let x = m.lu().solve(&rhs).expect("Norton's matrix is regular");
        let v = |i: usize| Vec2::new(x[i], x[i + 1]);
        let (f12, f32_, f43, f14, t12) = (v(0), v(2), v(4), v(6), x[8]);
        let j = r.joints();
        let scale = 1.0 + f12.norm().max(f14.norm());
        let tol = 1e-9 * scale;
        assert!(
            (j[0].force + f12).norm() < tol,
            "θ {theta}: A {} vs {}",
            j[0].force,
            -f12
        );
        assert!((j[1].force - f32_).norm() < tol, "θ {theta}: B");
        assert!((j[2].force - f43).norm() < tol, "θ {theta}: C");
        assert!((j[3].force + f14).norm() < tol, "θ {theta}: D");
        assert!(
            (r.drive() - t12).abs() < 1e-9 * (1.0 + t12.abs()),
            "θ {theta}: T12"
        );
        // Ground reactions are the frame's forces on the crank and the rocker.
        let ground: Vec<_> = r.ground_reactions().collect();
        assert_eq!(ground.len(), 2);
        assert!((ground[0].force - f12).norm() < tol && ground[0].body == 1);
        assert!((ground[1].force - f14).norm() < tol && ground[1].body == 3);
        // Joint frame of the crank pin: body a (the crank) axes.
        let local = rotate(-ang(1), f32_);
        assert!((j[1].local - local).norm() < tol);
        assert!((j[1].frame_angle - ang(1)).abs() < 1e-12);
    }
}

#[test]
fn slider_crank_matches_nortons_matrix_method() {
    let (rc, rl, off) = (0.04, 0.15, 0.01);
    let (sc, closed) = reference::slider_crank(rc, rl, off, Assembly::Open, 0.3).unwrap();
    let cg2 = Vec2::new(0.015, 0.003);
    let cg3 = Vec2::new(0.05, -0.004);
    let (m2, m3, m4) = (0.2, 0.4, 0.3);
    let (i2, i3) = (5e-5, 8e-4);
    let gas = Vec2::new(-50.0, 0.0); // on the piston, along the guide
    let masses = vec![
        MassProperties::massless(),
        body(m2, cg2, i2),
        body(m3, cg3, i3),
        body(m4, Vec2::zeros(), 1e-4),
    ];
    let eom = GeneralisedEom::new(sc, masses)
        .unwrap()
        .with_load(Gravity::down(G).unwrap())
        .unwrap()
        .with_load(PointForce {
            body: BodyId::new(3),
            point: Vec2::zeros(),
            force: gas,
        })
        .unwrap();
    let fa = ForceAnalysis::new(&eom).unwrap();
    let mut cfg = eom.linkage().configuration();
    let g = Vec2::new(0.0, -G);
    for k in 0..24 {
        let theta = 0.3 + k as f64 * std::f64::consts::TAU / 24.0;
        let (w2, a2) = (60.0, 15.0 * k as f64 - 100.0);
        let r = fa.solve(0.0, theta, w2, a2, &mut cfg).unwrap();
        let c = closed.solve_new(theta).unwrap();
        let ang = |i: usize| c.body(i).angle;
        let om = |i: usize| c.body(i).h * w2;
        let al = |i: usize| c.body(i).h * a2 + c.body(i).h_prime * w2 * w2;
        let acc = |i: usize, rr: Vec2| perp(rr) * al(i) - rr * om(i).powi(2);
        let pb = rotate(ang(1), Vec2::new(rc, 0.0));
        let pc = pb + rotate(ang(2), Vec2::new(rl, 0.0));
        let g2 = rotate(ang(1), cg2);
        let g3 = pb + rotate(ang(2), cg3);
        let a_b = acc(1, pb);
        let (a_g2, a_g3, a_c) = (acc(1, g2), a_b + acc(2, g3 - pb), a_b + acc(2, pc - pb));
        // Unknowns: F12x F12y F32x F32y F43x F43y F14y T12; the frictionless guide's
        // force F14 = (0, F14y) passes through the piston pin (Norton's eq. 11.10).
        let mut m = DMatrix::<f64>::zeros(8, 8);
        let mut rhs = DVector::<f64>::zeros(8);
        let (r12, r32, r23, r43) = (-g2, pb - g2, pb - g3, pc - g3);
        m[(0, 0)] = 1.0;
        m[(0, 2)] = 1.0;
        m[(1, 1)] = 1.0;
        m[(1, 3)] = 1.0;
        m[(2, 0)] = -r12.y;
        m[(2, 1)] = r12.x;
        m[(2, 2)] = -r32.y;
        m[(2, 3)] = r32.x;
        m[(2, 7)] = 1.0;
        let f2 = (a_g2 - g) * m2;
        rhs[0] = f2.x;
        rhs[1] = f2.y;
        rhs[2] = i2 * al(1);
        m[(3, 4)] = 1.0;
        m[(3, 2)] = -1.0;
        m[(4, 5)] = 1.0;
        m[(4, 3)] = -1.0;
        m[(5, 4)] = -r43.y;
        m[(5, 5)] = r43.x;
        m[(5, 2)] = r23.y;
        m[(5, 3)] = -r23.x;
        let f3 = (a_g3 - g) * m3;
        rhs[3] = f3.x;
        rhs[4] = f3.y;
        rhs[5] = i3 * al(2);
        // Slider: F14 − F43 + F_gas + m4 g = m4 aC.
        m[(6, 4)] = -1.0;
        m[(7, 6)] = 1.0;
        m[(7, 5)] = -1.0;
        let f4 = (a_c - g) * m4 - gas;
        rhs[6] = f4.x;
        rhs[7] = f4.y;
        let x = m.lu().solve(&rhs).expect("regular");
        let v = |i: usize| Vec2::new(x[i], x[i + 1]);
        let (f12, f32_, f43, f14y, t12) = (v(0), v(2), v(4), x[6], x[7]);
        let j = r.joints();
        let tol = 1e-9 * (1.0 + f12.norm());
        assert!((j[0].force + f12).norm() < tol, "θ {theta}: A");
        assert!((j[1].force - f32_).norm() < tol, "θ {theta}: B");
        assert!((j[2].force - f43).norm() < tol, "θ {theta}: C");
        // Guide: force on the frame from the slider, normal only, no couple.
        assert!(
            (j[3].force - Vec2::new(0.0, -f14y)).norm() < tol,
            "θ {theta}: guide"
        );
        assert!((j[3].local - Vec2::new(0.0, -f14y)).norm() < tol);
        assert_eq!(j[3].frame_angle, 0.0);
        assert!(
            j[3].moment.abs() < tol * 0.01,
            "guide couple {}",
            j[3].moment
        );
        assert!(
            (r.drive() - t12).abs() < 1e-9 * (1.0 + t12.abs()),
            "θ {theta}: T12"
        );
    }
}

/// The rolling wheel of `tests/rolling.rs`: an arm drives a rod whose end is the centre of
/// a disc rolling on the ground.
fn rolling_wheel() -> PlanarLinkage {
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
}

/// Every mechanism the identities are checked on, with masses off the joint lines.
fn mechanisms() -> Vec<(&'static str, PlanarLinkage)> {
    let leg = jansen::jansen_leg(&JansenDimensions::default(), 0.0).unwrap();
    vec![
        (
            "four-bar",
            reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0)
                .unwrap()
                .0,
        ),
        (
            "slider-crank",
            reference::slider_crank(0.04, 0.15, 0.01, Assembly::Open, 0.0)
                .unwrap()
                .0,
        ),
        (
            "Watt six-bar",
            reference::watt_six_bar(0.0).unwrap().linkage,
        ),
        (
            "Stephenson six-bar",
            reference::stephenson_six_bar(0.0).unwrap().linkage,
        ),
        ("Jansen eight-bar", leg.linkage),
        ("rolling wheel", rolling_wheel()),
    ]
}

fn masses_for(n: usize, seed: f64) -> Vec<MassProperties> {
    let mut m = vec![MassProperties::massless()];
    for i in 1..n {
        let s = (seed + i as f64 * 0.37).sin();
        m.push(body(
            0.05 + 0.1 * (1.0 + s),
            Vec2::new(0.01 + 0.005 * s, -0.004 + 0.003 * (i as f64 * seed).cos()),
            1e-5 * (2.0 + s),
        ));
    }
    m
}

/// The mechanism with gravity, a spring from the frame to the last body, a torsion
/// damper between bodies 1 and 2 and a point force on body 2.
fn loaded(linkage: PlanarLinkage, seed: f64) -> GeneralisedEom<PlanarLinkage> {
    let n = linkage.body_count();
    GeneralisedEom::new(linkage, masses_for(n, seed))
        .unwrap()
        .with_load(Gravity::on_slope(G, 0.1).unwrap())
        .unwrap()
        .with_load(
            SpringDamper::new(
                (0, Vec2::new(-0.05, 0.08)),
                (n - 1, Vec2::new(0.01, 0.0)),
                40.0,
                0.05,
                0.3,
            )
            .unwrap(),
        )
        .unwrap()
        .with_load(TorsionSpringDamper {
            a: BodyId::new(1),
            b: BodyId::new(2),
            stiffness: 0.2,
            rest_angle: 0.3,
            damping: 0.01,
        })
        .unwrap()
        .with_load(PointForce {
            body: BodyId::new(2),
            point: Vec2::new(0.02, 0.01),
            force: Vec2::new(-1.5, 0.7),
        })
        .unwrap()
}

#[test]
fn static_equilibrium_balances_every_body_under_gravity() {
    for (name, linkage) in mechanisms() {
        let n = linkage.body_count();
        let eom = GeneralisedEom::new(linkage, masses_for(n, 0.7))
            .unwrap()
            .with_load(Gravity::down(G).unwrap())
            .unwrap();
        let fa = ForceAnalysis::new(&eom).unwrap();
        let mut cfg = eom.linkage().configuration();
        let mut r = fa.workspace();
        for k in 0..36 {
            let theta = k as f64 * 0.17;
            eom.linkage().solve(theta, &mut cfg).unwrap();
            fa.reactions_into(0.0, 0.0, 0.0, &cfg, &mut r).unwrap();
            let (fe, me) = imbalance(&eom, 0.0, 0.0, 0.0, &cfg, &r);
            assert!(
                fe < 1e-12 && me < 1e-12,
                "{name} θ {theta}: {fe:e} N, {me:e} N·m"
            );
            // The holding torque is minus the gravity moment, the frame carries the weight.
            let m_g = eom.moment(0.0, 0.0, &cfg);
            assert!(
                (r.drive() + m_g).abs() < 1e-12,
                "{name}: {} vs {}",
                r.drive(),
                -m_g
            );
            let weight: f64 = eom.masses().iter().map(|m| m.mass * G).sum();
            assert!((r.shaking_force() - Vec2::new(0.0, -weight)).norm() < 1e-12);
            assert!(r.joints().iter().any(|j| j.force.norm() > 1e-3));
        }
    }
}

#[test]
fn dynamic_balance_and_momentum_hold_with_every_load() {
    for (name, linkage) in mechanisms() {
        let eom = loaded(linkage, 1.3);
        let fa = ForceAnalysis::new(&eom).unwrap();
        let mut cfg = eom.linkage().configuration();
        for k in 0..20 {
            let (theta, omega, alpha) = (k as f64 * 0.31, 12.0 - k as f64, 30.0 * (k as f64).cos());
            let r = fa.solve(0.3, theta, omega, alpha, &mut cfg).unwrap();
            let (fe, me) = imbalance(&eom, 0.3, omega, alpha, &cfg, &r);
            assert!(
                fe < 1e-11 && me < 1e-12,
                "{name} θ {theta}: {fe:e} N, {me:e} N·m"
            );
            // Shaking force and moment: Σ F_loads − Σ m a (all bodies), Σ M_loads − Σ (r×ma + Jα).
            let (mut f, mut m) = (Vec2::zeros(), 0.0);
            let mut loads = Vec::new();
            let ctx = eom.context(0.3, omega, &cfg);
            for l in eom.loads() {
                l.wrenches(&ctx, &mut loads);
            }
            for w in &loads {
                f += w.force;
                m += cross(w.point, w.force) + w.moment;
            }
            for i in 1..eom.linkage().body_count() {
                let mp = eom.masses()[i];
                let b = cfg.body(i);
                let p = b.point(mp.cg);
                let a = p.h * alpha + p.h_prime * omega * omega;
                f -= a * mp.mass;
                m -= cross(p.position, a * mp.mass)
                    + mp.inertia * (b.h * alpha + b.h_prime * omega * omega);
            }
            assert!(
                (r.shaking_force() - f).norm() < 1e-11,
                "{name}: shaking force"
            );
            assert!(
                (r.shaking_moment() - m).abs() < 1e-12,
                "{name}: shaking moment"
            );
            let p = Vec2::new(0.3, -0.2);
            assert!(
                (r.shaking_moment_about(p) - (m - cross(p, f))).abs() < 1e-12,
                "{name}: moment about P"
            );
        }
    }
}

#[test]
fn every_load_wrench_has_the_loads_generalised_moment() {
    for (name, linkage) in mechanisms() {
        let eom = loaded(linkage, 0.4);
        let mut cfg = eom.linkage().configuration();
        for k in 0..10 {
            eom.linkage().solve(k as f64 * 0.6, &mut cfg).unwrap();
            let ctx = eom.context(0.0, 7.0, &cfg);
            for l in eom.loads() {
                let mut w = Vec::new();
                assert!(l.wrenches(&ctx, &mut w), "{}", l.name());
                assert!(!w.is_empty());
                let q: f64 = w
                    .iter()
                    .map(|w| {
                        w.force.dot(&point_h(&cfg, w.body, w.point)) + w.moment * cfg.body(w.body).h
                    })
                    .sum();
                let m = l.generalised(&ctx);
                assert!(
                    (q - m).abs() < 1e-12 * (1.0 + m.abs()),
                    "{name} {}: {q} vs {m}",
                    l.name()
                );
            }
        }
    }
}

/// Kinetic energy ½ I θ̇² along θ(t) = θ₀ + ω t + ½ α t², at time `t`.
fn kinetic<L: Linkage>(
    eom: &GeneralisedEom<L>,
    cfg: &mut Configuration,
    theta: f64,
    omega: f64,
    alpha: f64,
    t: f64,
) -> f64 {
    eom.linkage()
        .solve(theta + omega * t + 0.5 * alpha * t * t, cfg)
        .unwrap();
    eom.kinetic_energy(omega + alpha * t, cfg)
}

fn mechanism_strategy() -> impl Strategy<Value = usize> {
    0usize..6
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Reactions do no work (Σ F·(v_a − v_b) + M(ω_a − ω_b) = 0 over all joints), and the
    /// inverse-dynamics torque times θ̇ is dE/dt (central difference in t) minus the power
    /// of the other loads (from their body wrenches).
    #[test]
    fn reactions_are_workless_and_the_drive_supplies_de_dt(
        which in mechanism_strategy(),
        seed in 0.0f64..6.0,
        theta in 0.0f64..std::f64::consts::TAU,
        omega in -20.0f64..20.0,
        alpha in -200.0f64..200.0,
    ) {
        let (name, linkage) = mechanisms().swap_remove(which);
        let eom = loaded(linkage, seed);
        let fa = ForceAnalysis::new(&eom).unwrap();
        let mut cfg = eom.linkage().configuration();
        let r = fa.solve(0.0, theta, omega, alpha, &mut cfg).unwrap();
        let (p, scale) = joint_power(&eom, omega, &cfg, &r);
        prop_assert!(p.abs() <= 1e-12 * scale + 1e-15, "{name}: joint power {p:e} of {scale:e}");
        let drive = fa.inverse_dynamics(0.0, omega, alpha, &cfg).unwrap();
        prop_assert!((drive - r.drive()).abs() < 1e-9 * (1.0 + drive.abs()),
            "{name}: Newton–Euler {} vs generalised {drive}", r.drive());
        let mut loads = Vec::new();
        let ctx = eom.context(0.0, omega, &cfg);
        for l in eom.loads() {
            l.wrenches(&ctx, &mut loads);
        }
        let p_loads: f64 = loads
            .iter()
            .map(|w| (w.force.dot(&point_h(&cfg, w.body, w.point)) + w.moment * cfg.body(w.body).h) * omega)
            .sum();
        let dt = 1e-5;
        let mut c2 = cfg.clone();
        let de = (kinetic(&eom, &mut c2, theta, omega, alpha, dt)
            - kinetic(&eom, &mut c2, theta, omega, alpha, -dt)) / (2.0 * dt);
        let lhs = drive * omega;
        let size = de.abs().max(p_loads.abs()).max(1e-6);
        prop_assert!((lhs - (de - p_loads)).abs() < 1e-6 * size,
            "{name}: T θ̇ = {lhs}, dE/dt − P = {}", de - p_loads);
    }
}

#[test]
fn inverse_dynamics_equals_the_generalised_equation() {
    for (name, linkage) in mechanisms() {
        let eom = loaded(linkage, 2.1);
        let fa = ForceAnalysis::new(&eom).unwrap();
        let mut cfg = eom.linkage().configuration();
        for k in 0..12 {
            let (theta, omega, alpha) = (0.5 * k as f64, 9.0, -5.0 + k as f64);
            let terms = eom.terms(0.0, theta, omega, &mut cfg).unwrap();
            let drive = fa.inverse_dynamics(0.0, omega, alpha, &cfg).unwrap();
            let expect = terms.inertia * alpha + terms.centripetal * omega * omega - terms.moment;
            assert!(
                (drive - expect).abs() <= 1e-12 * (1.0 + expect.abs()),
                "{name}"
            );
            // The free motion (θ̈ from the EOM) needs no drive.
            let free = fa
                .inverse_dynamics(0.0, omega, terms.acceleration, &cfg)
                .unwrap();
            assert!(
                free.abs() < 1e-12 * (1.0 + terms.moment.abs()),
                "{name}: {free}"
            );
        }
    }
}

#[test]
fn drive_on_the_rocker_is_undetermined_where_the_rocker_reverses() {
    let eom = crank_rocker_eom(
        [
            Vec2::new(0.015, 0.0),
            Vec2::new(0.045, 0.0),
            Vec2::new(0.035, 0.0),
        ],
        [0.1, 0.3, 0.2],
        [1e-5, 2e-4, 1e-4],
    );
    let fa = ForceAnalysis::new(&eom)
        .unwrap()
        .with_drive(JointId::new(3))
        .unwrap();
    assert_eq!(fa.drive_joint(), JointId::new(3));
    // Find a crank angle where the rocker's h changes sign (a limit position of the rocker:
    // crank and coupler aligned), by bisection.
    let mut cfg = eom.linkage().configuration();
    let mut h = |th: f64| {
        eom.linkage().solve(th, &mut cfg).unwrap();
        cfg.body(3).h
    };
    let (mut lo, mut hi) = (0.0, 0.1);
    while h(hi).signum() == h(lo).signum() {
        lo = hi;
        hi += 0.1;
        assert!(hi < 7.0);
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if h(mid).signum() == h(lo).signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let mut cfg = eom.linkage().configuration();
    eom.linkage().solve(lo, &mut cfg).unwrap();
    let e = fa.reactions(0.0, 0.0, 1.0, &cfg).unwrap_err();
    assert!(
        matches!(e, Error::ReactionsUndetermined { condition, .. } if condition > 1e9),
        "{e}"
    );
    assert!(matches!(
        fa.inverse_dynamics(0.0, 0.0, 1.0, &cfg),
        Err(Error::ReactionsUndetermined { .. })
    ));
    // Away from it the rocker drive works, and its rate is the rocker's h.
    eom.linkage().solve(lo + 0.5, &mut cfg).unwrap();
    let r = fa.reactions(0.0, 3.0, 1.0, &cfg).unwrap();
    let t = fa.inverse_dynamics(0.0, 3.0, 1.0, &cfg).unwrap();
    assert!((r.drive() - t).abs() < 1e-9 * (1.0 + t.abs()));
    assert!((fa.drive_rate(&cfg) - cfg.body(3).h).abs() < 1e-15);
}

#[test]
fn bad_state_and_unknown_loads_are_typed_errors() {
    #[derive(Debug)]
    struct Opaque;
    impl Load for Opaque {
        fn generalised(&self, _: &LoadContext<'_>) -> f64 {
            1.0
        }
        fn name(&self) -> String {
            "opaque".into()
        }
    }
    #[derive(Debug)]
    struct Stray;
    impl Load for Stray {
        fn generalised(&self, _: &LoadContext<'_>) -> f64 {
            0.0
        }
        fn name(&self) -> String {
            "stray".into()
        }
        fn wrenches(&self, _: &LoadContext<'_>, out: &mut Vec<Wrench>) -> bool {
            out.push(Wrench::couple(7, 1.0));
            true
        }
    }
    let eom = crank_rocker_eom([Vec2::zeros(); 3], [0.1, 0.3, 0.2], [1e-5, 2e-4, 1e-4]);
    let fa = ForceAnalysis::new(&eom).unwrap();
    let stray = crank_rocker_eom([Vec2::zeros(); 3], [0.1, 0.3, 0.2], [1e-5, 2e-4, 1e-4])
        .with_load(Stray)
        .unwrap();
    let cfg_s = stray.linkage().solve_new(0.2).unwrap();
    assert!(matches!(
        ForceAnalysis::new(&stray)
            .unwrap()
            .reactions(0.0, 1.0, 0.0, &cfg_s),
        Err(Error::UnknownIndex {
            index: 7,
            count: 4,
            ..
        })
    ));
    let unsolved = eom.linkage().configuration();
    assert!(matches!(
        fa.reactions(0.0, 1.0, 0.0, &unsolved),
        Err(Error::InvalidParameter { .. })
    ));
    let mut cfg = eom.linkage().configuration();
    eom.linkage().solve(0.4, &mut cfg).unwrap();
    for (w, a, t) in [
        (f64::NAN, 0.0, 0.0),
        (0.0, f64::INFINITY, 0.0),
        (0.0, 0.0, f64::NAN),
    ] {
        let e = fa.reactions(t, w, a, &cfg).unwrap_err();
        assert!(
            matches!(e, Error::InvalidParameter { value, .. } if !value.is_finite()),
            "{e}"
        );
        assert!(fa.inverse_dynamics(t, w, a, &cfg).is_err());
    }
    let other = reference::watt_six_bar(0.0)
        .unwrap()
        .linkage
        .solve_new(0.0)
        .unwrap();
    assert!(matches!(
        fa.reactions(0.0, 1.0, 0.0, &other),
        Err(Error::UnknownIndex { .. })
    ));
    assert!(matches!(
        fa.clone().with_drive(JointId::new(9)),
        Err(Error::UnknownIndex { index: 9, .. })
    ));
    let wheel_eom = GeneralisedEom::new(rolling_wheel(), masses_for(4, 0.0)).unwrap();
    let wheel = ForceAnalysis::new(&wheel_eom).unwrap();
    assert!(matches!(
        wheel.with_drive(JointId::new(3)),
        Err(Error::UnknownIndex { .. })
    ));
    let opaque = crank_rocker_eom([Vec2::zeros(); 3], [0.1, 0.3, 0.2], [1e-5, 2e-4, 1e-4])
        .with_load(Gravity::down(G).unwrap())
        .unwrap()
        .with_load(Opaque)
        .unwrap();
    let fo = ForceAnalysis::new(&opaque).unwrap();
    let e = fo.reactions(0.0, 1.0, 0.0, &cfg).unwrap_err();
    assert_eq!(
        e,
        Error::LoadWithoutWrenches {
            index: 1,
            name: "opaque".into()
        }
    );
    // A load that turns NaN is reported, not passed on.
    let nan = crank_rocker_eom([Vec2::zeros(); 3], [0.1, 0.3, 0.2], [1e-5, 2e-4, 1e-4])
        .with_load(
            Torque::new(
                1,
                0,
                TorqueLaw::Custom(std::sync::Arc::new(|_, _, _| f64::NAN)),
            )
            .unwrap(),
        )
        .unwrap();
    let fnan = ForceAnalysis::new(&nan).unwrap();
    assert!(matches!(
        fnan.reactions(0.0, 1.0, 0.0, &cfg),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        fnan.inverse_dynamics(0.0, 1.0, 0.0, &cfg),
        Err(Error::NonFinite { .. })
    ));
    // Inverse dynamics needs only the generalised moment, so it still works.
    assert!(fo
        .inverse_dynamics(0.0, 1.0, 0.0, &cfg)
        .unwrap()
        .is_finite());
    // A linkage that shows no joints: no force analysis, but no panic either.
    let fb = Hidden(FourBar::new(0.1, 0.03, 0.09, 0.07, Assembly::Open).unwrap());
    let closed = GeneralisedEom::new(fb, masses_for(4, 0.0)).unwrap();
    assert!(matches!(
        ForceAnalysis::new(&closed),
        Err(Error::UnknownIndex { kind: "joint", .. })
    ));
}

#[test]
fn reactions_into_reuses_its_workspace() {
    let leg = jansen::jansen_leg(&JansenDimensions::default(), 0.0).unwrap();
    let eom = loaded(leg.linkage, 0.2);
    let fa = ForceAnalysis::new(&eom).unwrap();
    let mut cfg = eom.linkage().configuration();
    let mut r = fa.workspace();
    eom.linkage().solve(1.0, &mut cfg).unwrap();
    fa.reactions_into(0.0, -30.0, 0.0, &cfg, &mut r).unwrap();
    eom.linkage().solve(2.0, &mut cfg).unwrap();
    fa.reactions_into(0.0, -30.0, 0.0, &cfg, &mut r).unwrap();
    // A workspace used at another pose gives what a fresh one gives.
    let fresh = fa.reactions(0.0, -30.0, 0.0, &cfg).unwrap();
    assert_eq!(fresh.joints(), r.joints());
    assert_eq!(fresh.drive(), r.drive());
    assert_eq!(r.joints().len(), 10);
    assert_eq!(r.ground_reactions().count(), 3); // crank bearing a and hip pivot d (two pairs)
}

#[test]
fn slider_input_gets_a_driving_force_along_its_guide() {
    // The slider-crank driven from its slider (a compressor run backwards): input = the
    // slide x of the piston pin along the guide, m; the effort is a force, N.
    let (rc, rl, off) = (0.04, 0.15, 0.01);
    let closed = SliderCrank::new(rc, rl, off, Assembly::Open).unwrap();
    let c0 = closed.solve_new(1.0).unwrap();
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", 1.0);
    let rod = b.body("rod", c0.body(2).angle);
    let slider = b.body("slider", 0.0);
    let g = BodyId::GROUND;
    b.revolute(g, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(rc, 0.0), rod, Vec2::zeros());
    b.revolute(rod, Vec2::new(rl, 0.0), slider, Vec2::zeros());
    let x0 = c0.body(3).origin.x;
    let guide = b.prismatic(
        g,
        Vec2::new(0.0, off),
        Vec2::new(1.0, 0.0),
        slider,
        Vec2::zeros(),
        x0,
    );
    b.input(guide, x0);
    let linkage = b.build().unwrap();
    assert_eq!(linkage.input_joint(), Some(guide));
    let eom = loaded(linkage, 0.9);
    let fa = ForceAnalysis::new(&eom).unwrap();
    assert_eq!(fa.drive_joint(), guide);
    let mut cfg = eom.linkage().configuration();
    for k in 0..15 {
        let (x, v, a) = (
            x0 - 0.002 * k as f64,
            0.5 - 0.1 * k as f64,
            3.0 * k as f64 - 20.0,
        );
        let r = fa.solve(0.0, x, v, a, &mut cfg).unwrap();
        assert!((fa.drive_rate(&cfg) - 1.0).abs() < 1e-12);
        let force = fa.inverse_dynamics(0.0, v, a, &cfg).unwrap();
        assert!(
            (r.drive() - force).abs() < 1e-9 * (1.0 + force.abs()),
            "x {x}"
        );
        let (fe, me) = imbalance(&eom, 0.0, v, a, &cfg, &r);
        assert!(fe < 1e-11 && me < 1e-12, "x {x}: {fe:e} N, {me:e} N·m");
        let (p, scale) = joint_power(&eom, v, &cfg, &r);
        assert!(p.abs() <= 1e-12 * scale + 1e-15, "x {x}: joint power {p:e}");
        let dt = 1e-5;
        let mut c2 = cfg.clone();
        let de = (kinetic(&eom, &mut c2, x, v, a, dt) - kinetic(&eom, &mut c2, x, v, a, -dt))
            / (2.0 * dt);
        let mut loads = Vec::new();
        let ctx = eom.context(0.0, v, &cfg);
        for l in eom.loads() {
            l.wrenches(&ctx, &mut loads);
        }
        let p_loads: f64 = loads
            .iter()
            .map(|w| {
                (w.force.dot(&point_h(&cfg, w.body, w.point)) + w.moment * cfg.body(w.body).h) * v
            })
            .sum();
        let size = de.abs().max(p_loads.abs()).max(1e-6);
        assert!(
            (force * v - (de - p_loads)).abs() < 1e-6 * size,
            "x {x}: F ẋ = {}, dE/dt − P = {}",
            force * v,
            de - p_loads
        );
    }
}

/// A linkage that shows no joints (as a user's own closed form might not).
struct Hidden(linkdyn::FourBar);

impl linkdyn::Linkage for Hidden {
    fn body_count(&self) -> usize {
        self.0.body_count()
    }
    fn body_name(&self, index: usize) -> &str {
        self.0.body_name(index)
    }
    fn coordinate_count(&self) -> usize {
        self.0.coordinate_count()
    }
    fn solve(&self, theta: f64, config: &mut linkdyn::Configuration) -> linkdyn::Result<()> {
        self.0.solve(theta, config)
    }
}
