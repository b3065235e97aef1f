//! Impacts at a change of constraints: the generalised-momentum map.

use crate::eom::MassProperties;
use crate::kinematics::Configuration;
use crate::{Error, Result};

/// Cross inertia I_ab = Σ mᵢ h_gᵢ⁽ᵃ⁾·h_gᵢ⁽ᵇ⁾ + Jᵢ hᵢ⁽ᵃ⁾hᵢ⁽ᵇ⁾ between two constraint sets of the
/// same bodies at the same pose (kg·m²); I_aa is the generalised inertia of set a.
///
/// # Panics
/// If the configurations or `masses` have different body counts (a caller's bug).
pub fn cross_inertia(masses: &[MassProperties], a: &Configuration, b: &Configuration) -> f64 {
    assert_eq!(
        a.bodies().len(),
        b.bodies().len(),
        "configurations of different bodies"
    );
    assert_eq!(
        masses.len(),
        a.bodies().len(),
        "one MassProperties per body"
    );
    masses
        .iter()
        .zip(a.bodies().iter().zip(b.bodies()))
        .enumerate()
        .skip(1)
        .map(|(k, (m, (ka, kb)))| {
            let (pa, pb) = (a.point(k, m.cg), b.point(k, m.cg));
            m.mass * pa.h.dot(&pb.h) + m.inertia * ka.h * kb.h
        })
        .sum()
}

/// Input rate after a plastic impact that switches the constraints from set `before` to
/// set `after` at one pose: θ̇⁺ = θ̇⁻·I_ab / I_b (generalised momentum projected on the
/// motions the new constraints allow). Returns (θ̇⁺, kinetic-energy ratio E⁺/E⁻ =
/// I_ab²/(I_a·I_b) ≤ 1).
///
/// # Errors
/// [`Error::NonPositiveInertia`] when I_a or I_b is not positive (a set in which the
/// massive bodies cannot move): the map and the ratio are undefined there.
///
/// # Panics
/// As [`cross_inertia`].
///
/// # Example
/// ```
/// use linkdyn::{impact_speed, FourBar, Assembly, Linkage, MassProperties, Vec2};
/// let fb = FourBar::new(0.1, 0.03, 0.09, 0.07, Assembly::Open)?;
/// let c = fb.solve_new(0.4)?;
/// let m = vec![MassProperties::point(0.1, Vec2::new(0.01, 0.0))?; 4];
/// let (w, ratio) = impact_speed(&m, &c, &c, 3.0)?;
/// assert!((w - 3.0).abs() < 1e-12 && (ratio - 1.0).abs() < 1e-12);
/// # Ok::<(), linkdyn::Error>(())
/// ```
pub fn impact_speed(
    masses: &[MassProperties],
    before: &Configuration,
    after: &Configuration,
    omega_before: f64,
) -> Result<(f64, f64)> {
    let i_ab = cross_inertia(masses, before, after);
    let i_a = cross_inertia(masses, before, before);
    let i_b = cross_inertia(masses, after, after);
    for (inertia, c) in [(i_a, before), (i_b, after)] {
        if !(inertia > 0.0) {
            return Err(Error::NonPositiveInertia {
                theta: c.theta(),
                inertia,
            });
        }
    }
    Ok((omega_before * i_ab / i_b, i_ab * i_ab / (i_a * i_b)))
}
