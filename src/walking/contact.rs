//! Touch-down and contact: the impact law, the landing rules of a unilateral contact, and
//! the ground forces on the support foot and a wheel.

use crate::eom::MassProperties;
use crate::kinematics::Configuration;
use crate::math::Vec2;
use crate::{Error, Result};

/// What happens to the velocities when a new foot touches down.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ImpactLaw {
    /// Perfectly plastic contact: generalised momentum projected on the new constraints,
    /// θ̇⁺ = θ̇⁻·I_js/I_j. Never gains energy (Cauchy–Schwarz).
    #[default]
    Plastic,
    /// The crank speed is kept: θ̇⁺ = θ̇⁻. What a reader might assume; it is not a
    /// momentum balance and can *create* energy when I_j > I_s. On some leg designs the
    /// energy it creates grows from switch to switch without bound (a design-N variation
    /// of the wooden horse's arrangement C went from 7 J to 3 200 J created per switch in
    /// 10 ms) and the walk ends in [`Error::StepSizeUnderflow`] at a crank rate of 10¹¹ rad/s.
    CrankSpeedContinuous,
}

/// Two support changes between the same two feet, back and forth, closer together than
/// this (s) are taken as the two feet landing together (see [`landing`]). The wooden
/// horse's switches are ≈ 56 ms apart; at 30 rad/s the crank turns 0.03 rad in 1 ms.
pub const CHATTER_WINDOW: f64 = 1e-3;

/// Whether a support change `from` → `to` at time t (s) undoes the `last` one, given as
/// (time s, from, to), within [`CHATTER_WINDOW`]: two feet landing together in a cascade.
///
/// # Example
/// ```
/// use linkdyn::walking::undoes;
/// assert!(undoes(Some((1.0, 'a', 'b')), 1.0005, 'b', 'a'));
/// assert!(!undoes(Some((1.0, 'a', 'b')), 1.01, 'b', 'a'));
/// ```
pub fn undoes<F: PartialEq>(last: Option<(f64, F, F)>, t: f64, from: F, to: F) -> bool {
    last.is_some_and(|(at, f, s)| f == to && s == from && t - at < CHATTER_WINDOW)
}

/// What a touch-down does under the rules of a unilateral contact ([`landing`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Landing {
    /// The new foot takes the support.
    Switch,
    /// Both feet came down at rest and the old foot keeps the load (the drive lifts the new one).
    Kept,
    /// Both feet came down at rest and the drive can lift neither: the machine stalls.
    Stalled,
}

/// The landing rule. Contact is unilateral: after a switch the old support foot must lift.
/// When the plastic map would drive it into the ground instead (`old_foot_rate_after`, its
/// height rate under the new support at θ̇⁺, m/s, is negative), or the change undoes the
/// last one (`chatter`, [`undoes`]: the limit of a landing cascade, each impact lifting the
/// old foot a little with θ̇ and the intervals shrinking by a constant factor, Zeno), both
/// feet stay down, double support leaves no motion and the impact takes all the kinetic
/// energy. From that rest the drive restarts the support under which the other foot lifts:
/// `lifts` gives (old foot lifts under the new support, new foot lifts under the old one)
/// from the accelerations at rest. Returns the outcome and whether the machine is at rest.
///
/// # Errors
/// Those of `lifts`.
///
/// # Example
/// ```
/// use linkdyn::walking::{landing, ImpactLaw, Landing};
/// let (l, rest) = landing(ImpactLaw::Plastic, false, -0.1, || Ok((false, true)))?;
/// assert_eq!((l, rest), (Landing::Kept, true));
/// # Ok::<(), linkdyn::Error>(())
/// ```
pub fn landing(
    impact: ImpactLaw,
    chatter: bool,
    old_foot_rate_after: f64,
    lifts: impl FnOnce() -> Result<(bool, bool)>,
) -> Result<(Landing, bool)> {
    if !(impact == ImpactLaw::Plastic && (chatter || old_foot_rate_after < 0.0)) {
        return Ok((Landing::Switch, false));
    }
    let (old_lifts, new_lifts) = lifts()?;
    Ok(match (old_lifts, new_lifts) {
        (true, _) => (Landing::Switch, true),
        (false, true) => (Landing::Kept, true),
        (false, false) => (Landing::Stalled, true),
    })
}

/// A wheel of a walker: the origin of `body` is its centre, on the frame; it rolls on the
/// ground line below it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wheel {
    /// The wheel's body.
    pub body: crate::BodyId,
    /// Radius, m.
    pub radius: f64,
    /// Torque a drive applies on its shaft, N·m (0 without one).
    pub shaft_torque: f64,
}

/// Ground forces on a walker (N, ground frame: x tangential, y normal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundForces {
    /// On the support foot.
    pub foot: Vec2,
    /// On the wheel (zero without one).
    pub wheel: Vec2,
}

/// Ground forces on the support foot (at `foot`, m) and on the `wheel` from the momentum
/// balance of the whole walker at (θ̇, θ̈) = `(omega, alpha)` under gravity `g` (m/s²),
/// the wheel's own moment balance J φ̈ = r f_t + T giving its tangential force:
/// Σ m a_g − Σ m g = F_foot + F_wheel, Σ[(r − P) × m(a_g − g) + J φ̈] = (r_c − P) × F_wheel.
///
/// # Errors
/// [`Error::ReactionsUndetermined`] when the foot and the wheel contact share one vertical
/// line (no lever arm to split the normal forces).
pub fn ground_forces(
    masses: &[MassProperties],
    cfg: &Configuration,
    foot: Vec2,
    wheel: Option<Wheel>,
    (omega, alpha): (f64, f64),
    g: Vec2,
) -> Result<GroundForces> {
    let cross = |a: Vec2, b: Vec2| a.x * b.y - a.y * b.x;
    let mut lin = Vec2::zeros();
    let mut ang = 0.0;
    let n = masses.len().min(cfg.bodies().len());
    for (k, m) in masses.iter().enumerate().take(n).skip(1) {
        let b = cfg.body(k);
        let p = cfg.point(k, m.cg);
        let acc = p.h * alpha + p.h_prime * omega * omega;
        let f = (acc - g) * m.mass;
        lin += f;
        ang += cross(p.position - foot, f) + m.inertia * (b.h * alpha + b.h_prime * omega * omega);
    }
    let Some(w) = wheel else {
        return Ok(GroundForces {
            foot: lin,
            wheel: Vec2::zeros(),
        });
    };
    let body = cfg.body(w.body);
    let wheel_alpha = body.h * alpha + body.h_prime * omega * omega;
    // Wheel about its centre: J φ̈ = r·f_t + T_drive (contact force (f_t, N) at (0, −r)).
    let f_t = (masses[w.body.index()].inertia * wheel_alpha - w.shaft_torque) / w.radius;
    let contact = body.origin - Vec2::new(0.0, w.radius);
    // (r_c − P) × (f_t, N) = dx·N − dy·f_t.
    let d = contact - foot;
    if d.x == 0.0 {
        return Err(Error::ReactionsUndetermined {
            theta: cfg.theta(),
            condition: f64::INFINITY,
            limit: f64::MAX,
            body: w.body.index(),
        });
    }
    let wheel_force = Vec2::new(f_t, (ang + d.y * f_t) / d.x);
    Ok(GroundForces {
        foot: lin - wheel_force,
        wheel: wheel_force,
    })
}
