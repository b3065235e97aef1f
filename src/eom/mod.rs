//! The generalised equation of motion I(θ)·θ̈ + C(θ)·θ̇² = M(t, θ, θ̇) of any [`Linkage`].

mod hermite;
mod impact;
mod loads;
mod mass;
mod tabulated;

pub use hermite::{Cursor, Extent, HermiteTable};
pub use impact::{cross_inertia, impact_speed};
pub use loads::{
    Gravity, Load, LoadContext, PointForce, SpringDamper, Tabulation, Torque, TorqueLaw,
    TorsionSpringDamper, Wrench,
};
pub use mass::MassProperties;
pub use tabulated::{TableErrors, TableOptions, TabulatedEom, TabulatedSystem};

use crate::error::Error;
use crate::kinematics::{BodyKinematics, Configuration};
use crate::linkage::Linkage;
use crate::math::Vec2;
use crate::Result;

/// Ratio I(θ)/scale below which the generalised inertia counts as vanished
/// ([`Error::VanishingInertia`]), the reciprocal of the dead-point limit
/// [`SolverOptions::singular_ratio`](crate::SolverOptions::singular_ratio)'s default: the
/// masses move at less than 3·10⁻⁵ of the speed of the fastest body. Near such a pose θ̈
/// grows without bound and the integrators shrink their steps until they give up.
pub const VANISHING_INERTIA: f64 = 1e-9;

/// I, C and M at one state, and the acceleration they give.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Terms {
    /// Generalised inertia I(θ), kg·m² for a crank input (kg for a slider input).
    pub inertia: f64,
    /// C(θ) = ½ dI/dθ, kg·m² per rad.
    pub centripetal: f64,
    /// Generalised moment M(t, θ, θ̇), N·m.
    pub moment: f64,
    /// θ̈ = (M − C·θ̇²)/I, rad/s².
    pub acceleration: f64,
}

impl Terms {
    /// I, C, M with θ̈ = (M − C·θ̇²)/I at the state (t, θ, θ̇); a non-finite θ̈ (a non-finite
    /// θ̇, or one whose square overflows) is [`Error::NonFinite`].
    pub(crate) fn with_acceleration(
        inertia: f64,
        centripetal: f64,
        moment: f64,
        (t, theta, omega): (f64, f64, f64),
    ) -> Result<Terms> {
        let acceleration = (moment - centripetal * omega * omega) / inertia;
        if !acceleration.is_finite() {
            return Err(Error::NonFinite {
                what: "generalised acceleration",
                t,
                theta,
                omega,
            });
        }
        Ok(Terms {
            inertia,
            centripetal,
            moment,
            acceleration,
        })
    }
}

/// The generalised (Eksergian) equation of motion of a single-DOF linkage with mass
/// properties per body and a list of loads.
///
/// I = Σ mᵢ|h_gᵢ|² + Jᵢhᵢ², C = Σ mᵢ h_gᵢ·h_gᵢ′ + Jᵢhᵢhᵢ′, M = Σ_k M_k.
///
/// # Example: a compound pendulum as a four-bar's crank
/// ```
/// use linkdyn::{FourBar, Assembly, GeneralisedEom, MassProperties, Gravity, Linkage, Vec2};
/// let fb = FourBar::new(0.1, 0.03, 0.09, 0.07, Assembly::Open)?;
/// let masses = vec![
///     MassProperties::massless(),
///     MassProperties::uniform_bar(0.1, Vec2::zeros(), Vec2::new(0.03, 0.0))?,
///     MassProperties::uniform_bar(0.3, Vec2::zeros(), Vec2::new(0.09, 0.0))?,
///     MassProperties::uniform_bar(0.2, Vec2::zeros(), Vec2::new(0.07, 0.0))?,
/// ];
/// let eom = GeneralisedEom::new(fb, masses)?.with_load(Gravity::down(9.81)?)?;
/// let mut cfg = eom.linkage().configuration();
/// let terms = eom.terms(0.0, 1.0, 0.0, &mut cfg)?;
/// assert!(terms.inertia > 0.0);
/// # Ok::<(), linkdyn::Error>(())
/// ```
#[derive(Debug)]
pub struct GeneralisedEom<L> {
    linkage: L,
    masses: Vec<MassProperties>,
    loads: Vec<Box<dyn Load>>,
    /// Σ mᵢ and Σ Jᵢ + mᵢ|cgᵢ|² over the moving bodies, for [`Self::inertia_scale`].
    inertia_weights: (f64, f64),
}

impl<L: Linkage> GeneralisedEom<L> {
    /// The equation of motion of `linkage` with `masses[i]` for body i (the ground's entry
    /// is ignored).
    ///
    /// # Errors
    /// [`Error::UnknownIndex`] when `masses` does not have one entry per body.
    pub fn new(linkage: L, masses: Vec<MassProperties>) -> Result<Self> {
        if masses.len() != linkage.body_count() {
            return Err(Error::UnknownIndex {
                kind: "body",
                index: masses.len(),
                count: linkage.body_count(),
                item: "GeneralisedEom::new: one MassProperties per body".into(),
            });
        }
        for (i, m) in masses.iter().enumerate() {
            MassProperties::new(m.mass, m.cg, m.inertia).map_err(|e| match e {
                Error::InvalidParameter {
                    item,
                    value,
                    reason,
                } => Error::InvalidParameter {
                    item: format!("body {i} ({}): {item}", linkage.body_name(i)),
                    value,
                    reason,
                },
                other => other,
            })?;
        }
        let inertia_weights = masses.iter().skip(1).fold((0.0, 0.0), |(m, j), p| {
            (m + p.mass, j + p.inertia + p.mass * p.cg.norm_squared())
        });
        Ok(Self {
            linkage,
            masses,
            loads: Vec::new(),
            inertia_weights,
        })
    }

    /// Adds a load.
    ///
    /// # Errors
    /// The load's own [`Load::validate`] against the linkage's bodies.
    pub fn with_load(mut self, load: impl Load + 'static) -> Result<Self> {
        self.add_load(Box::new(load))?;
        Ok(self)
    }

    /// Adds a boxed load.
    ///
    /// # Errors
    /// As [`Self::with_load`].
    pub fn add_load(&mut self, load: Box<dyn Load>) -> Result<()> {
        load.validate(&self.linkage.bodies())?;
        self.loads.push(load);
        Ok(())
    }

    /// The linkage.
    pub fn linkage(&self) -> &L {
        &self.linkage
    }

    /// The linkage, mutably (e.g. to re-pin a support point). Loads and masses stay.
    pub fn linkage_mut(&mut self) -> &mut L {
        &mut self.linkage
    }

    /// Mass properties by body.
    pub fn masses(&self) -> &[MassProperties] {
        &self.masses
    }

    /// The loads, in the order added.
    pub fn loads(&self) -> &[Box<dyn Load>] {
        &self.loads
    }

    /// Solves the linkage at θ into `config` and evaluates I, C, M and θ̈.
    ///
    /// # Errors
    /// The linkage's solve errors; [`Error::NonPositiveInertia`] where I ≤ 0 (a massless
    /// mechanism); [`Error::VanishingInertia`] where I is below [`VANISHING_INERTIA`] of
    /// [`Self::inertia_scale`] (the masses stand still while the linkage moves);
    /// [`Error::NonFinite`] for a non-finite I, C, M or θ̈ (an overflow, a
    /// non-finite θ̇ or t).
    pub fn terms(
        &self,
        t: f64,
        theta: f64,
        omega: f64,
        config: &mut Configuration,
    ) -> Result<Terms> {
        self.linkage.solve(theta, config)?;
        self.terms_at(t, omega, config)
    }

    /// I, C, M and θ̈ at an already solved configuration.
    ///
    /// # Errors
    /// As [`Self::terms`], without the solve.
    pub fn terms_at(&self, t: f64, omega: f64, config: &Configuration) -> Result<Terms> {
        let theta = config.theta();
        let sums = inertia_sums(config, &self.masses);
        let (inertia, centripetal, momentum_h) = (sums.inertia, sums.centripetal, sums.momentum_h);
        if !(inertia > 0.0) {
            return Err(Error::NonPositiveInertia { theta, inertia });
        }
        if !(inertia.is_finite() && centripetal.is_finite()) {
            return Err(Error::NonFinite {
                what: "generalised inertia",
                t,
                theta,
                omega,
            });
        }
        // The scale from the maxima the pass above took (the same as `inertia_scale`'s).
        let scale =
            self.inertia_weights.0 * sums.max_origin_h2 + self.inertia_weights.1 * sums.max_h2;
        if inertia < VANISHING_INERTIA * scale {
            return Err(Error::VanishingInertia {
                theta,
                inertia,
                scale,
                limit: VANISHING_INERTIA,
            });
        }
        let ctx = LoadContext {
            momentum_h: Some(momentum_h),
            ..self.context(t, omega, config)
        };
        let moment: f64 = self.loads.iter().map(|l| l.generalised(&ctx)).sum();
        if !moment.is_finite() {
            return Err(Error::NonFinite {
                what: "generalised moment",
                t,
                theta,
                omega,
            });
        }
        Terms::with_acceleration(inertia, centripetal, moment, (t, theta, omega))
    }

    /// The scale of I at a solved configuration: the inertia the masses would have if
    /// each moved as fast as the fastest body, (Σ mᵢ)·max|h_oₖ|² + (Σ Jᵢ + mᵢ|cgᵢ|²)·max hₖ²
    /// over the moving bodies k (h_o the velocity coefficient of a body's origin), kg·m²
    /// (kg for a slider input). I(θ) far below it is [`Error::VanishingInertia`].
    pub fn inertia_scale(&self, config: &Configuration) -> f64 {
        let (mut v2, mut w2) = (0.0f64, 0.0f64);
        for b in config.bodies().iter().skip(1) {
            v2 = v2.max(b.origin_h.norm_squared());
            w2 = w2.max(b.h * b.h);
        }
        self.inertia_weights.0 * v2 + self.inertia_weights.1 * w2
    }

    /// (I, C) at a solved configuration.
    pub fn inertia_terms(&self, config: &Configuration) -> (f64, f64) {
        let sums = inertia_sums(config, &self.masses);
        (sums.inertia, sums.centripetal)
    }

    /// M(t, θ, θ̇) at a solved configuration, N·m.
    pub fn moment(&self, t: f64, omega: f64, config: &Configuration) -> f64 {
        let ctx = self.context(t, omega, config);
        self.loads.iter().map(|l| l.generalised(&ctx)).sum()
    }

    /// The context loads are evaluated in.
    pub fn context<'a>(&'a self, t: f64, omega: f64, config: &'a Configuration) -> LoadContext<'a> {
        LoadContext::new(t, omega, config, &self.masses)
    }

    /// Kinetic energy ½·I·θ̇², J.
    pub fn kinetic_energy(&self, omega: f64, config: &Configuration) -> f64 {
        0.5 * self.inertia_terms(config).0 * omega * omega
    }

    /// Potential energy of the conservative loads (gravity, springs), J.
    pub fn potential_energy(&self, config: &Configuration) -> f64 {
        self.loads
            .iter()
            .filter_map(|l| l.potential(config, &self.masses))
            .sum()
    }

    /// Generalised moment of the non-conservative part of each load, into `out`
    /// (length = number of loads), N·m.
    pub fn non_conservative_into(
        &self,
        t: f64,
        omega: f64,
        config: &Configuration,
        out: &mut [f64],
    ) {
        let ctx = self.context(t, omega, config);
        for (o, l) in out.iter_mut().zip(&self.loads) {
            let has_v = l.potential(config, &self.masses).is_some();
            *o = l.non_conservative(&ctx, has_v);
        }
    }
}

/// What one pass over the moving bodies sums: I, C, Σ mᵢh_gᵢ and the maxima that make
/// [`GeneralisedEom::inertia_scale`].
struct InertiaSums {
    inertia: f64,
    centripetal: f64,
    momentum_h: Vec2,
    /// max |h_oₖ|² over the moving bodies.
    max_origin_h2: f64,
    /// max hₖ² over the moving bodies.
    max_h2: f64,
}

/// I = Σ mᵢ|h_gᵢ|² + Jᵢhᵢ², C = Σ mᵢ h_gᵢ·h_gᵢ′ + Jᵢhᵢhᵢ′, Σ mᵢh_gᵢ and the inertia
/// scale's maxima in one pass over the bodies (the ground, entry 0, skipped), with the
/// solver's rotations when it kept them.
#[inline(always)]
fn inertia_sums(config: &Configuration, masses: &[MassProperties]) -> InertiaSums {
    let mut sums = InertiaSums {
        inertia: 0.0,
        centripetal: 0.0,
        momentum_h: Vec2::zeros(),
        max_origin_h2: 0.0,
        max_h2: 0.0,
    };
    // Index loops over the bodies after the ground: an iterator chain with `skip(1)` left
    // an out-of-line `nth` per call.
    let bodies = config.bodies();
    let n = masses.len().min(bodies.len());
    if config.is_solved() {
        let rotations = config.rotations();
        for k in 1..n.min(rotations.len()) {
            sums.add(&masses[k], &bodies[k], rotations[k]);
        }
    } else {
        for k in 1..n {
            sums.add(&masses[k], &bodies[k], bodies[k].angle.sin_cos());
        }
    }
    sums
}

impl InertiaSums {
    /// Adds body `b` of mass properties `m` whose rotation is (sin φ, cos φ): h_g and h_g′
    /// of its centre of gravity as `BodyKinematics::point_rotated` has them (the same
    /// operations in the same order), written out in scalars.
    #[inline(always)]
    fn add(&mut self, m: &MassProperties, b: &BodyKinematics, (sn, cs): (f64, f64)) {
        if m.mass != 0.0 {
            let (ax, ay) = (cs * m.cg.x - sn * m.cg.y, sn * m.cg.x + cs * m.cg.y);
            let hh = b.h * b.h;
            let hx = b.origin_h.x + -ay * b.h;
            let hy = b.origin_h.y + ax * b.h;
            let hpx = b.origin_h_prime.x + -ay * b.h_prime - ax * hh;
            let hpy = b.origin_h_prime.y + ax * b.h_prime - ay * hh;
            self.inertia += m.mass * (hx * hx + hy * hy);
            self.centripetal += m.mass * (hx * hpx + hy * hpy);
            self.momentum_h.x += hx * m.mass;
            self.momentum_h.y += hy * m.mass;
        }
        self.inertia += m.inertia * b.h * b.h;
        self.centripetal += m.inertia * b.h * b.h_prime;
        self.max_origin_h2 = self.max_origin_h2.max(b.origin_h.norm_squared());
        self.max_h2 = self.max_h2.max(b.h * b.h);
    }
}

/// Σ mᵢ·h_gᵢ over the bodies, kg·m per unit input, in the order of [`inertia_sums`].
pub(crate) fn momentum_h(config: &Configuration, masses: &[MassProperties]) -> Vec2 {
    inertia_sums(config, masses).momentum_h
}
