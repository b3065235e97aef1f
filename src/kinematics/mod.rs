//! Kinematic coefficients: the pose of every body and point as a function of the input θ,
//! with its first and second derivatives with respect to θ.
//!
//! For a body i: angle φᵢ (rad), hᵢ = dφᵢ/dθ, hᵢ′ = d²φᵢ/dθ². For a point with local
//! coordinates p on body i, r = oᵢ + R(φᵢ)p (m), h_g = dr/dθ and h_g′ = d²r/dθ², where oᵢ
//! is the origin of the body's local frame. Units of h and h_g are per unit of input: per
//! radian for a crank input, per metre for a slider input.

mod branch;
mod configuration;

pub(crate) use branch::DyadState;
pub use branch::{Branch, Orientation};
pub use configuration::{Configuration, ConfigurationParts};

use crate::math::{perp, rotate, Vec2};

/// Pose of one body and its kinematic coefficients at a solved configuration.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C)]
pub struct BodyKinematics {
    /// Angle φ of the body's local x axis from the ground x axis, rad.
    pub angle: f64,
    /// h = dφ/dθ, rad per unit input.
    pub h: f64,
    /// h′ = d²φ/dθ², rad per unit input².
    pub h_prime: f64,
    /// World position of the body frame's origin, m.
    pub origin: Vec2,
    /// d(origin)/dθ, m per unit input.
    pub origin_h: Vec2,
    /// d²(origin)/dθ², m per unit input².
    pub origin_h_prime: Vec2,
}

/// Position and kinematic coefficients of a point fixed in a body.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PointKinematics {
    /// World position r, m.
    pub position: Vec2,
    /// h_g = dr/dθ (components h_gx, h_gy), m per unit input.
    pub h: Vec2,
    /// h_g′ = d²r/dθ², m per unit input².
    pub h_prime: Vec2,
}

impl BodyKinematics {
    /// A body at angle φ with coefficients h, h′ whose origin is the pin `pin` (m) of a
    /// crank turning about the ground origin with the input (h = 1): origin b, b′ = k×b,
    /// b″ = −b. The coupler of the closed-form four-bar and slider-crank.
    pub(crate) fn on_crank_pin(angle: f64, h: f64, h_prime: f64, pin: Vec2) -> Self {
        BodyKinematics {
            angle,
            h,
            h_prime,
            origin: pin,
            origin_h: perp(pin),
            origin_h_prime: -pin,
        }
    }

    /// Kinematics of the point with local coordinates `local` (m) on this body.
    ///
    /// r = o + R(φ)p, h_g = o′ + h·k×R(φ)p, h_g′ = o″ + h′·k×R(φ)p − h²·R(φ)p.
    ///
    /// # Example
    /// ```
    /// use linkdyn::{BodyKinematics, Vec2};
    /// let crank = BodyKinematics { angle: 0.0, h: 1.0, ..Default::default() };
    /// let pin = crank.point(Vec2::new(0.1, 0.0));
    /// assert!((pin.h.y - 0.1).abs() < 1e-15); // moves up at 0.1 m/rad
    /// ```
    #[inline]
    pub fn point(&self, local: Vec2) -> PointKinematics {
        self.point_rotated(self.angle.sin_cos(), local)
    }

    /// As [`Self::point`] with (sin φ, cos φ) given.
    #[inline]
    pub(crate) fn point_rotated(&self, (s, c): (f64, f64), local: Vec2) -> PointKinematics {
        let arm = Vec2::new(c * local.x - s * local.y, s * local.x + c * local.y);
        let arm_perp = perp(arm);
        PointKinematics {
            position: self.origin + arm,
            h: self.origin_h + arm_perp * self.h,
            h_prime: self.origin_h_prime + arm_perp * self.h_prime - arm * (self.h * self.h),
        }
    }

    /// Local coordinates (m) of the world point `world` (m) in this body's frame.
    pub fn to_local(&self, world: Vec2) -> Vec2 {
        rotate(-self.angle, world - self.origin)
    }
}

/// A point fixed in a body: the body's id and the point's local coordinates, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyPoint {
    /// The body.
    pub body: crate::BodyId,
    /// Local coordinates in the body's frame, m.
    pub local: Vec2,
}

impl BodyPoint {
    /// Position (m), h_g (m/rad) and h_g′ (m/rad²) of the point in a solved configuration.
    ///
    /// # Panics
    /// If the configuration belongs to a linkage without this body (a caller's bug).
    pub fn kinematics(&self, cfg: &Configuration) -> PointKinematics {
        cfg.point(self.body, self.local)
    }
}
