//! Leg dimensions (Table 1 of the paper) and the leg's closed-form positions in the frame.

use crate::error::{finite, positive, Error};
use crate::math::{perp, rotate, Vec2};
use crate::Result;

/// Dimensions of the eight-bar leg and the wheel, by the symbols of the paper's Table 1
/// (lengths in m, angles in rad). Body frame: x forward, y up, origin at the crank axis A.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegDimensions {
    /// A→D, the rocker pivot on the frame at (r1, 0) for a front leg, m.
    pub r1: f64,
    /// Crank A→b, m.
    pub r2: f64,
    /// Coupler b→c, m.
    pub r3: f64,
    /// Rocker D→c (c above AD), m.
    pub r4: f64,
    /// Coupler b→e, m.
    pub r5: f64,
    /// Rocker D→e (e below AD), m.
    pub r6: f64,
    /// D→f on link 4, m.
    pub r7: f64,
    /// Link 7, f→g, m.
    pub r8: f64,
    /// Link 8, e→g, m.
    pub r9: f64,
    /// e→foot on link 8, m.
    pub r10: f64,
    /// Wheel radius, m.
    pub r11: f64,
    /// Wheel axle behind A, m: W = (−r12, −r13).
    pub r12: f64,
    /// Wheel axle below A, m.
    pub r13: f64,
    /// Angle of D→f clockwise from D→c, rad.
    pub alpha: f64,
    /// Angle of e→foot clockwise from e→g, rad.
    pub beta: f64,
}

impl LegDimensions {
    /// Design N of the paper (Table 1), as reconstructed in the project's design notes.
    pub fn design_n() -> Self {
        let mm = 1e-3;
        Self {
            r1: 27.5 * mm,
            r2: 9.0 * mm,
            r3: 40.0 * mm,
            r4: 25.0 * mm,
            r5: 40.0 * mm,
            r6: 25.0 * mm,
            r7: 25.0 * mm,
            r8: 25.0 * mm,
            r9: 25.0 * mm,
            r10: 45.0 * mm,
            r11: 34.0 * mm,
            r12: 120.0 * mm,
            r13: 34.0 * mm,
            alpha: 85f64.to_radians(),
            beta: 90f64.to_radians(),
        }
    }

    /// Checks every length is finite and positive and the angles finite.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the symbol.
    pub fn validate(&self) -> Result<()> {
        let l = [
            ("r1", self.r1),
            ("r2", self.r2),
            ("r3", self.r3),
            ("r4", self.r4),
            ("r5", self.r5),
            ("r6", self.r6),
            ("r7", self.r7),
            ("r8", self.r8),
            ("r9", self.r9),
            ("r10", self.r10),
            ("r11", self.r11),
            ("r12", self.r12),
            ("r13", self.r13),
        ];
        for (name, v) in l {
            positive(|| format!("leg dimension {name}"), v)?;
        }
        finite(|| "leg dimension alpha".into(), self.alpha)?;
        finite(|| "leg dimension beta".into(), self.beta)?;
        Ok(())
    }

    /// Wheel axle W in the frame, m.
    pub fn wheel_axle(&self) -> Vec2 {
        Vec2::new(-self.r12, -self.r13)
    }
}

/// Front leg or mirrored rear leg.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegSide {
    /// Front leg, rocker pivot D ahead of the crank.
    Front,
    /// Rear leg, the mirror image x → −x.
    Rear,
}

impl LegSide {
    /// +1 for front, −1 for rear (the x mirror).
    pub fn mirror(self) -> f64 {
        match self {
            LegSide::Front => 1.0,
            LegSide::Rear => -1.0,
        }
    }
}

/// Joint positions of one leg in the frame (m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegPose {
    /// Crank pin.
    pub b: Vec2,
    /// Joint c (link 3–4).
    pub c: Vec2,
    /// Rocker pivot D on the frame.
    pub d: Vec2,
    /// Joint e (links 5–6–8).
    pub e: Vec2,
    /// Joint f (link 4–7).
    pub f: Vec2,
    /// Joint g (link 7–8).
    pub g: Vec2,
    /// Foot (vertex of link 8).
    pub foot: Vec2,
}

fn circles(p: Vec2, rp: f64, q: Vec2, rq: f64, left: bool, crank_angle: f64) -> Result<Vec2> {
    let e = q - p;
    let d = e.norm();
    let a = (rp * rp - rq * rq + d * d) / (2.0 * d);
    let h2 = rp * rp - a * a;
    if !(h2 >= 0.0) || d == 0.0 {
        return Err(Error::ClosureFailed {
            theta: crank_angle,
            loop_index: 0,
            residual: if h2.is_finite() {
                (-h2).max(0.0).sqrt()
            } else {
                f64::INFINITY
            },
            iterations: 0,
        });
    }
    let u = e / d;
    let s = if left { 1.0 } else { -1.0 };
    Ok(p + u * a + perp(u) * (s * h2.sqrt()))
}

impl LegDimensions {
    /// Closed-form joint positions of a leg (frame coordinates, m) with its crank pin at
    /// absolute crank angle `pin_angle` (rad, relative to the frame): c above AD, e below,
    /// the rhombus D-f-g-e on its parallelogram branch g = f + e − D.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite pin angle; [`Error::ClosureFailed`]
    /// where a crank-rocker cannot assemble.
    pub fn leg_pose(&self, side: LegSide, pin_angle: f64) -> Result<LegPose> {
        finite(|| format!("{side:?} leg pose: crank pin angle"), pin_angle)?;
        let m = side.mirror();
        // Solve the front leg at the mirrored pin angle, then mirror back.
        let th = if m > 0.0 {
            pin_angle
        } else {
            std::f64::consts::PI - pin_angle
        };
        let b = Vec2::new(th.cos(), th.sin()) * self.r2;
        let d = Vec2::new(self.r1, 0.0);
        // c: left of b→D (above AD); e: right of b→D (below).
        let c = circles(b, self.r3, d, self.r4, true, pin_angle)?;
        let e = circles(b, self.r5, d, self.r6, false, pin_angle)?;
        let f = d + rotate(-self.alpha, (c - d) / self.r4) * self.r7;
        // The rhombus D-f-g-e: of the two roots of |g − f| = r8, |g − e| = r9 take the one
        // away from D (for a rhombus, the parallelogram root g = f + e − D).
        let g1 = circles(f, self.r8, e, self.r9, true, pin_angle)?;
        let g2 = circles(f, self.r8, e, self.r9, false, pin_angle)?;
        let g = if (g1 - d).norm() >= (g2 - d).norm() {
            g1
        } else {
            g2
        };
        let foot = e + rotate(-self.beta, (g - e) / (g - e).norm()) * self.r10;
        let mir = |v: Vec2| Vec2::new(m * v.x, v.y);
        Ok(LegPose {
            b: mir(b),
            c: mir(c),
            d: mir(d),
            e: mir(e),
            f: mir(f),
            g: mir(g),
            foot: mir(foot),
        })
    }
}
