//! The reduced (Eksergian) EOM against an independent formulation: the same four-bar as a
//! constrained multibody system in full coordinates, integrated here with its own RK4.
//!
//! Formulation (index-1 DAE with Baumgarte stabilisation). Coordinates
//! q = (x₁, y₁, φ₁, x₂, y₂, φ₂, x₃, y₃, φ₃): centre of gravity (m) and angle (rad) of the
//! crank, the coupler and the rocker, each body's x axis as in [`FourBar`] (A→B, B→C, D→C).
//! A point p of body i (body frame, m) is at rᵢ + R(φᵢ)(p − gᵢ), gᵢ the body's centre of
//! gravity in its frame. Eight constraints Φ(q) = 0: crank (0, 0) at A = (0, 0); crank
//! (r₂, 0) = coupler (0, 0); coupler (r₃, 0) = rocker (r₄, 0); rocker (0, 0) at
//! D = (r₁, 0). With M = diag(m₁, m₁, J₁, …) (J centroidal) and the applied generalised
//! forces Q (gravity −mᵢg on yᵢ; the drive torque T on φ₁; the torsion spring-damper at D,
//! −k(φ₃ − φ₀) − cφ̇₃ on φ₃), Lagrange's equations with multipliers λ and the constraints
//! differentiated twice give the linear system
//!
//! ```text
//! [ M    Φ_qᵀ ] [ q̈ ]   [ Q                                ]
//! [ Φ_q  0    ] [ λ ] = [ −(Φ_q q̇)_q q̇ − 2α Φ_q q̇ − β² Φ ]
//! ```
//!
//! where, for a point term s = R(φᵢ)(p − gᵢ), ∂/∂(xᵢ, yᵢ, φᵢ) = [I₂ | k×s] and
//! (Φ_q q̇)_q q̇ = −φ̇ᵢ² s; α = β = 10 s⁻¹ (Baumgarte) damp the drift of Φ. The 18-state
//! (q, q̇) is integrated with classical RK4 at h = 1e-4 s; the crank angle φ₁ is θ. The
//! difference left (8e-8 rad over 14 turns) is that RK4's truncation: h = 5e-5 s gives
//! 5e-9 rad.

mod common;

use common::{four_bar_masses, tight, Reduced};
use linkdyn::integrate::{Dopri5, Report};
use linkdyn::BodyId;
use linkdyn::{
    Assembly, FourBar, GeneralisedEom, Gravity, Linkage, MassProperties, Torque, TorqueLaw,
    TorsionSpringDamper, Vec2,
};
use nalgebra::{SMatrix, SVector};

const G: f64 = 9.81;
const DRIVE: f64 = 0.05; // N·m
const SPRING: (f64, f64, f64) = (0.2, 1.5, 0.01); // k N·m/rad, φ₀ rad, c N·m·s/rad
const BAUMGARTE: f64 = 10.0; // α = β, 1/s

type State18 = SVector<f64, 18>;
/// One point term of a constraint pair: body (1-based), point in the body frame (m), sign.
type PointTerm = (usize, Vec2, f64);

struct FullCoordinates {
    fb: FourBar,
    masses: Vec<MassProperties>,
}

impl FullCoordinates {
    /// The world offset s = R(φᵢ)(p − gᵢ) of point `p` of body i (1-based) at `q`.
    fn arm(&self, q: &State18, i: usize, p: Vec2) -> Vec2 {
        let phi = q[3 * (i - 1) + 2];
        let d = p - self.masses[i].cg;
        let (s, c) = phi.sin_cos();
        Vec2::new(c * d.x - s * d.y, s * d.x + c * d.y)
    }

    /// Φ (8), Φ_q (8×9) and (Φ_q q̇)_q q̇ (8) at (q, q̇) in the first 9 and last 9 entries.
    fn constraints(&self, z: &State18) -> (SVector<f64, 8>, SMatrix<f64, 8, 9>, SVector<f64, 8>) {
        let fb = &self.fb;
        // Each pair of rows: Σ sign·(world point) + constant = 0.
        let terms: [(&[PointTerm], Vec2); 4] = [
            (&[(1, Vec2::zeros(), 1.0)], Vec2::zeros()),
            (
                &[(1, Vec2::new(fb.r2, 0.0), 1.0), (2, Vec2::zeros(), -1.0)],
                Vec2::zeros(),
            ),
            (
                &[
                    (2, Vec2::new(fb.r3, 0.0), 1.0),
                    (3, Vec2::new(fb.r4, 0.0), -1.0),
                ],
                Vec2::zeros(),
            ),
            (&[(3, Vec2::zeros(), 1.0)], Vec2::new(-fb.r1, 0.0)),
        ];
        let mut phi = SVector::<f64, 8>::zeros();
        let mut jac = SMatrix::<f64, 8, 9>::zeros();
        let mut quad = SVector::<f64, 8>::zeros();
        for (row, (points, constant)) in terms.iter().enumerate() {
            let mut value = *constant;
            let mut curv = Vec2::zeros();
            for &(i, p, sign) in points.iter() {
                let s = self.arm(z, i, p);
                let col = 3 * (i - 1);
                value += (Vec2::new(z[col], z[col + 1]) + s) * sign;
                jac[(2 * row, col)] += sign;
                jac[(2 * row + 1, col + 1)] += sign;
                jac[(2 * row, col + 2)] += -s.y * sign;
                jac[(2 * row + 1, col + 2)] += s.x * sign;
                let w = z[9 + col + 2];
                curv -= s * (w * w * sign);
            }
            phi[2 * row] = value.x;
            phi[2 * row + 1] = value.y;
            quad[2 * row] = curv.x;
            quad[2 * row + 1] = curv.y;
        }
        (phi, jac, quad)
    }

    /// ż = (q̇, q̈) from the 17×17 augmented system.
    fn derivative(&self, z: &State18) -> State18 {
        let (phi, jac, quad) = self.constraints(z);
        let qd = z.fixed_rows::<9>(9).into_owned();
        let mut a = SMatrix::<f64, 17, 17>::zeros();
        let mut rhs = SVector::<f64, 17>::zeros();
        for i in 1..4 {
            let m = &self.masses[i];
            let c = 3 * (i - 1);
            a[(c, c)] = m.mass;
            a[(c + 1, c + 1)] = m.mass;
            a[(c + 2, c + 2)] = m.inertia;
            rhs[c + 1] = -m.mass * G;
        }
        rhs[2] += DRIVE;
        let (k, phi0, damping) = SPRING;
        rhs[8] += -k * (z[8] - phi0) - damping * z[17];
        a.fixed_view_mut::<9, 8>(0, 9).copy_from(&jac.transpose());
        a.fixed_view_mut::<8, 9>(9, 0).copy_from(&jac);
        let phid = jac * qd;
        let acc_rhs = -quad - phid * (2.0 * BAUMGARTE) - phi * (BAUMGARTE * BAUMGARTE);
        rhs.fixed_rows_mut::<8>(9).copy_from(&acc_rhs);
        let x = a.lu().solve(&rhs).expect("the augmented matrix is regular");
        let mut dz = State18::zeros();
        dz.fixed_rows_mut::<9>(0).copy_from(&qd);
        dz.fixed_rows_mut::<9>(9).copy_from(&x.fixed_rows::<9>(0));
        dz
    }
}

#[test]
fn reduced_eom_matches_the_lagrange_multiplier_dae_to_a_microradian_over_two_seconds() {
    let (r2, r3, r4) = (0.03, 0.09, 0.07);
    let fb = FourBar::new(0.10, r2, r3, r4, Assembly::Open).unwrap();
    let masses = four_bar_masses(r2, r3, r4);
    let (k, phi0, damping) = SPRING;
    let eom = GeneralisedEom::new(fb, masses.clone())
        .unwrap()
        .with_load(Gravity::down(G).unwrap())
        .unwrap()
        .with_load(Torque::new(1, 0, TorqueLaw::Constant(DRIVE)).unwrap())
        .unwrap()
        .with_load(TorsionSpringDamper {
            a: BodyId::GROUND,
            b: BodyId::new(3),
            stiffness: k,
            rest_angle: phi0,
            damping,
        })
        .unwrap();
    let y0 = [0.4, 10.0];
    let (t_end, h, every) = (2.0, 1e-4, 100);
    let samples = (t_end / (h * every as f64)).round() as usize;

    // Reduced EOM, sampled on its dense output every 10 ms.
    let mut sys = Reduced::new(eom, y0[0]);
    let sample_t: Vec<f64> = (0..=samples).map(|j| j as f64 * h * every as f64).collect();
    let mut reduced = vec![f64::NAN; sample_t.len()];
    Dopri5::new(tight())
        .unwrap()
        .integrate(&mut sys, 0.0, y0, t_end, |r| {
            if let Report::Step(s) = r {
                for (t, out) in sample_t.iter().zip(reduced.iter_mut()) {
                    if *t >= s.t0() && *t <= s.t1() {
                        *out = s.interpolate(*t)[0];
                    }
                }
            }
        })
        .unwrap();

    // Consistent initial state of the DAE from the closed-form kinematics at θ₀.
    let cfg = fb.solve_new(y0[0]).unwrap();
    let mut z = State18::zeros();
    for (i, m) in masses.iter().enumerate().skip(1) {
        let p = cfg.body(i).point(m.cg);
        let c = 3 * (i - 1);
        z[c] = p.position.x;
        z[c + 1] = p.position.y;
        z[c + 2] = cfg.body(i).angle;
        z[9 + c] = p.h.x * y0[1];
        z[9 + c + 1] = p.h.y * y0[1];
        z[9 + c + 2] = cfg.body(i).h * y0[1];
    }
    let dae = FullCoordinates { fb, masses };
    let (mut worst, mut worst_residual) = (0.0_f64, 0.0_f64);
    for step in 0..=samples * every {
        if step % every == 0 {
            let j = step / every;
            worst = worst.max((z[2] - reduced[j]).abs());
            worst_residual = worst_residual.max(dae.constraints(&z).0.amax());
        }
        if step == samples * every {
            break;
        }
        let k1 = dae.derivative(&z);
        let k2 = dae.derivative(&(z + k1 * (0.5 * h)));
        let k3 = dae.derivative(&(z + k2 * (0.5 * h)));
        let k4 = dae.derivative(&(z + k3 * h));
        z += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
    }
    let turns = (z[2] - y0[0]) / std::f64::consts::TAU;
    eprintln!(
        "θ(2 s) = {} rad ({turns:.2} turns), θ̇(2 s) = {} rad/s; max |θ_DAE − θ_reduced| = {worst:e} rad; \
         max |Φ| = {worst_residual:e} m",
        z[2], z[11]
    );
    assert!(turns.abs() > 1.0, "the crank must turn ({turns} turns)");
    assert!(worst < 1e-6, "DAE and reduced EOM differ by {worst:e} rad");
}
