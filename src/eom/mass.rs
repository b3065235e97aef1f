//! Mass properties of a rigid body.

use crate::error::{finite, non_negative};
use crate::math::Vec2;
use crate::Result;

/// Mass, centre of gravity and centroidal moment of inertia of one body.
///
/// A body may be massless (all zero). Values are validated on construction.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MassProperties {
    /// Mass m, kg.
    pub mass: f64,
    /// Centre of gravity in the body's frame, m.
    pub cg: Vec2,
    /// Moment of inertia J about the centre of gravity, kg·m².
    pub inertia: f64,
}

impl MassProperties {
    /// Mass `mass` (kg) at `cg` (body frame, m) with centroidal inertia `inertia` (kg·m²).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`](crate::Error::InvalidParameter) for a negative or
    /// non-finite mass or inertia, or a non-finite centre of gravity.
    pub fn new(mass: f64, cg: Vec2, inertia: f64) -> Result<Self> {
        non_negative(|| "mass properties: mass".into(), mass)?;
        non_negative(|| "mass properties: inertia".into(), inertia)?;
        finite(|| "mass properties: cg.x".into(), cg.x)?;
        finite(|| "mass properties: cg.y".into(), cg.y)?;
        Ok(Self { mass, cg, inertia })
    }

    /// A massless body.
    pub fn massless() -> Self {
        Self::default()
    }

    /// A point mass `mass` (kg) at `at` (body frame, m).
    ///
    /// # Errors
    /// As [`MassProperties::new`].
    pub fn point(mass: f64, at: Vec2) -> Result<Self> {
        Self::new(mass, at, 0.0)
    }

    /// A uniform slender bar of mass `mass` (kg) from `from` to `to` (body frame, m):
    /// centre of gravity at the midpoint, J = m·L²/12.
    ///
    /// # Errors
    /// As [`MassProperties::new`].
    ///
    /// # Example
    /// ```
    /// use linkdyn::{MassProperties, Vec2};
    /// let bar = MassProperties::uniform_bar(1.2, Vec2::zeros(), Vec2::new(0.5, 0.0))?;
    /// assert!((bar.inertia - 1.2 * 0.25 / 12.0).abs() < 1e-15);
    /// # Ok::<(), linkdyn::Error>(())
    /// ```
    pub fn uniform_bar(mass: f64, from: Vec2, to: Vec2) -> Result<Self> {
        let l2 = (to - from).norm_squared();
        Self::new(mass, (from + to) * 0.5, mass * l2 / 12.0)
    }

    /// The body made of several parts, by the parallel-axis theorem.
    pub fn combine(parts: &[MassProperties]) -> Self {
        let mass: f64 = parts.iter().map(|p| p.mass).sum();
        if mass == 0.0 {
            return Self {
                mass: 0.0,
                cg: Vec2::zeros(),
                inertia: parts.iter().map(|p| p.inertia).sum(),
            };
        }
        let cg = parts.iter().fold(Vec2::zeros(), |s, p| s + p.cg * p.mass) / mass;
        let inertia = parts
            .iter()
            .map(|p| p.inertia + p.mass * (p.cg - cg).norm_squared())
            .sum();
        Self { mass, cg, inertia }
    }
}
