//! The offset slider-crank in closed form.

use crate::error::{finite, positive, Error};
use crate::kinematics::{BodyKinematics, Configuration};
use crate::linkage::{Assembly, JointId, JointKind, JointView, Linkage};
use crate::math::Vec2;
use crate::Result;

/// An offset slider-crank: crank A = (0, 0) → B (radius r, angle θ), connecting rod B → C
/// (length l), slider C moving along the line y = e (offset) parallel to x.
///
/// Bodies: 0 ground, 1 crank (origin A, along A→B), 2 rod (origin B, along B→C), 3 slider
/// (origin C, angle 0). Coordinates q = (θ, φ₃, φ_slider = 0, x_C).
///
/// # Example
/// ```
/// use linkdyn::{SliderCrank, Assembly, Linkage};
/// let sc = SliderCrank::new(0.05, 0.2, 0.0, Assembly::Open)?;
/// let c = sc.solve_new(std::f64::consts::FRAC_PI_2)?;
/// // At θ = 90° the piston speed coefficient is −r.
/// assert!((c.body(3).origin_h.x + 0.05).abs() < 1e-12);
/// # Ok::<(), linkdyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SliderCrank {
    /// Crank radius, m.
    pub crank: f64,
    /// Connecting-rod length, m.
    pub rod: f64,
    /// Offset e of the slider line above the crank axis, m.
    pub offset: f64,
    /// Slider on the +x side (`Open`) or the −x side (`Crossed`).
    pub assembly: Assembly,
    /// |cos φ₃| below which the position is reported as a dead point. Default 1e-9.
    pub toggle_limit: f64,
}

const NAMES: [&str; 4] = ["ground", "crank", "rod", "slider"];

impl SliderCrank {
    /// A slider-crank with crank radius, rod length (m, > 0) and offset (m, finite).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-positive length or a non-finite offset.
    pub fn new(crank: f64, rod: f64, offset: f64, assembly: Assembly) -> Result<Self> {
        positive(|| "slider-crank crank radius".into(), crank)?;
        positive(|| "slider-crank rod length".into(), rod)?;
        finite(|| "slider-crank offset".into(), offset)?;
        Ok(Self {
            crank,
            rod,
            offset,
            assembly,
            toggle_limit: 1e-9,
        })
    }
}

impl Linkage for SliderCrank {
    fn body_count(&self) -> usize {
        4
    }

    /// A (ground–crank, the input), B (crank–rod), C (rod–slider), and the prismatic pair
    /// of the slider on the ground line y = offset (through (0, offset), direction +x; the
    /// slide is the slider's x), in the bodies' frames described on [`SliderCrank`].
    fn joints(&self) -> Vec<JointView> {
        let pin = |a, point_a, b, point_b| JointView {
            a,
            point_a,
            b,
            point_b,
            kind: JointKind::Revolute,
        };
        vec![
            pin(0, Vec2::zeros(), 1, Vec2::zeros()),
            pin(1, Vec2::new(self.crank, 0.0), 2, Vec2::zeros()),
            pin(2, Vec2::new(self.rod, 0.0), 3, Vec2::zeros()),
            JointView {
                a: 0,
                point_a: Vec2::new(0.0, self.offset),
                b: 3,
                point_b: Vec2::zeros(),
                kind: JointKind::Prismatic {
                    direction: Vec2::new(1.0, 0.0),
                },
            },
        ]
    }

    fn input_joint(&self) -> Option<JointId> {
        Some(JointId::new(0))
    }

    fn body_name(&self, index: usize) -> &str {
        NAMES[index]
    }

    fn coordinate_count(&self) -> usize {
        4
    }

    fn solve(&self, theta: f64, config: &mut Configuration) -> Result<()> {
        finite(|| "slider-crank input θ".into(), theta)?;
        config.check_shape(4, 4, "SliderCrank::solve")?;
        let (r, l, e) = (self.crank, self.rod, self.offset);
        let (st, ct) = theta.sin_cos();
        let b = Vec2::new(r * ct, r * st);
        let sin3 = (e - r * st) / l;
        let cos3_sq = 1.0 - sin3 * sin3;
        if cos3_sq.is_nan() || cos3_sq < 0.0 {
            return Err(Error::ClosureFailed {
                theta,
                loop_index: 0,
                residual: (sin3.abs() - 1.0) * l,
                iterations: 0,
                joints: Vec::new(),
            });
        }
        let cos3 = self.assembly.sign() * cos3_sq.sqrt();
        if cos3.abs() < self.toggle_limit {
            return Err(Error::Singular {
                theta,
                condition: 1.0 / cos3.abs(),
                limit: 1.0 / self.toggle_limit,
                loop_index: 0,
            });
        }
        let phi3 = sin3.atan2(cos3);
        let x = r * ct + l * cos3;
        let h3 = -r * ct / (l * cos3);
        let h3p = (r * st + l * sin3 * h3 * h3) / (l * cos3);
        let xh = -r * st - l * sin3 * h3;
        let xhh = -r * ct - l * cos3 * h3 * h3 - l * sin3 * h3p;
        let parts = config.solver_parts();
        parts.q.copy_from_slice(&[theta, phi3, 0.0, x]);
        parts.q_h.copy_from_slice(&[1.0, h3, 0.0, xh]);
        parts.q_h_prime.copy_from_slice(&[0.0, h3p, 0.0, xhh]);
        parts.bodies[0] = BodyKinematics::default();
        parts.bodies[1] = BodyKinematics {
            angle: theta,
            h: 1.0,
            ..Default::default()
        };
        parts.bodies[2] = BodyKinematics::on_crank_pin(phi3, h3, h3p, b);
        parts.bodies[3] = BodyKinematics {
            angle: 0.0,
            h: 0.0,
            h_prime: 0.0,
            origin: Vec2::new(x, e),
            origin_h: Vec2::new(xh, 0.0),
            origin_h_prime: Vec2::new(xhh, 0.0),
        };
        parts
            .rotations
            .copy_from_slice(&[(0.0, 1.0), (st, ct), (sin3, cos3), (0.0, 1.0)]);
        if let Err(e) = config.check_finite(theta) {
            config.invalidate();
            return Err(e);
        }
        config.mark_solved_as_written(theta);
        Ok(())
    }
}
