//! Loads and their generalised moments Q = Σ F·h_g + T·h.

use crate::eom::MassProperties;
use crate::error::{finite, non_negative, positive, Error};
use crate::kinematics::Configuration;
use crate::linkage::{Bodies, BodyId};
use crate::math::Vec2;
use crate::Result;
use std::fmt;
use std::sync::Arc;

/// What a load sees when it is evaluated. Made by [`GeneralisedEom::context`] or
/// [`LoadContext::new`] (it is `#[non_exhaustive]`: fields may be added).
///
/// [`GeneralisedEom::context`]: crate::GeneralisedEom::context
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub struct LoadContext<'a> {
    /// Time, s.
    pub t: f64,
    /// Input coordinate θ, rad (or m).
    pub theta: f64,
    /// Input rate θ̇, rad/s (or m/s).
    pub omega: f64,
    /// The solved configuration at θ.
    pub config: &'a Configuration,
    /// Mass properties of every body, by body index.
    pub masses: &'a [MassProperties],
    /// Σ mᵢ·h_gᵢ over the bodies, kg·m per unit input (the mechanism's linear momentum
    /// per unit θ̇), when the caller has already summed it — [`GeneralisedEom::terms`]
    /// does, with I and C — else `None`, and a load that needs it sums it itself.
    ///
    /// [`GeneralisedEom::terms`]: crate::GeneralisedEom::terms
    pub momentum_h: Option<Vec2>,
}

impl<'a> LoadContext<'a> {
    /// The context at time `t` (s) and rate `omega` (rad/s or m/s) of a solved
    /// `config`, with the bodies' `masses`; θ is the configuration's, and Σ mᵢ·h_gᵢ is left
    /// to the loads that need it.
    pub fn new(
        t: f64,
        omega: f64,
        config: &'a Configuration,
        masses: &'a [MassProperties],
    ) -> Self {
        LoadContext {
            t,
            theta: config.theta(),
            omega,
            config,
            masses,
            momentum_h: None,
        }
    }

    /// Σ mᵢ·h_gᵢ, kg·m per unit input: [`Self::momentum_h`], or summed over the bodies
    /// now, in body order (the same sum as the one [`GeneralisedEom::terms`] hands over).
    ///
    /// [`GeneralisedEom::terms`]: crate::GeneralisedEom::terms
    pub fn momentum_coefficient(&self) -> Vec2 {
        self.momentum_h
            .unwrap_or_else(|| crate::eom::momentum_h(self.config, self.masses))
    }
}

/// A force and a couple on one body, as a load applies them: the force `force` (N, ground
/// frame) acts through the world point `point` (m), and `moment` (N·m, counter-clockwise)
/// is a pure couple. Its virtual power per unit input is F·h_p + M·h, with h_p the
/// coefficient of the material point of the body at `point`.
///
/// # Example
/// ```
/// use linkdyn::{Vec2, Wrench};
/// let weight = Wrench::force(1, Vec2::new(0.0, -9.81), Vec2::new(0.05, 0.0));
/// assert_eq!(weight.moment, 0.0);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench {
    /// The body it acts on (its index).
    pub body: usize,
    /// Force, N, ground frame.
    pub force: Vec2,
    /// World point the force acts through, m.
    pub point: Vec2,
    /// Couple, N·m (counter-clockwise positive).
    pub moment: f64,
}

impl Wrench {
    /// A force `force` (N) through the world point `point` (m) on `body` (a
    /// [`BodyId`](crate::BodyId) or a plain index).
    pub fn force(body: impl Into<crate::BodyId>, force: Vec2, point: Vec2) -> Self {
        Self {
            body: body.into().index(),
            force,
            point,
            moment: 0.0,
        }
    }

    /// A pure couple `moment` (N·m) on `body` (a [`BodyId`](crate::BodyId) or a plain
    /// index).
    pub fn couple(body: impl Into<crate::BodyId>, moment: f64) -> Self {
        Self {
            body: body.into().index(),
            moment,
            ..Self::default()
        }
    }
}

/// A load on a mechanism, reduced to its generalised moment about the input.
///
/// Implement [`Load::generalised`]; conservative loads also give [`Load::potential`], and
/// loads whose work does not depend on the path give [`Load::work`] (otherwise the
/// simulation integrates their power).
pub trait Load: fmt::Debug + Send + Sync {
    /// Generalised moment M_k (N·m per rad of input, or N per m for a slider input).
    fn generalised(&self, ctx: &LoadContext<'_>) -> f64;

    /// Potential energy V (J) of a conservative load, `None` otherwise.
    fn potential(&self, _config: &Configuration, _masses: &[MassProperties]) -> Option<f64> {
        None
    }

    /// The part of [`Load::generalised`] that does not derive from [`Load::potential`]
    /// (a damper's share of a spring-damper), whose power the simulation integrates.
    /// Default: all of it for a load without a potential, none for one with a potential.
    fn non_conservative(&self, ctx: &LoadContext<'_>, potential: bool) -> f64 {
        if potential {
            0.0
        } else {
            self.generalised(ctx)
        }
    }

    /// Exact work (J) done between two configurations when it is path-independent and
    /// the load is not conservative (a constant torque); `None` otherwise.
    fn work(&self, _from: &Configuration, _to: &Configuration) -> Option<f64> {
        None
    }

    /// A short name for reports and CSV headers.
    fn name(&self) -> String;

    /// The forces and couples the load applies to individual bodies, appended to `out`,
    /// for joint-reaction analysis (`forces`). Returns `false` when the load is known only
    /// through its generalised moment (the default, so existing loads keep compiling);
    /// [`ForceAnalysis`](crate::forces::ForceAnalysis) then reports
    /// [`Error::LoadWithoutWrenches`]. An implementation must be consistent with
    /// [`Load::generalised`]: Σ F·h_p + M·h over its wrenches equals the generalised moment.
    fn wrenches(&self, _ctx: &LoadContext<'_>, _out: &mut Vec<Wrench>) -> bool {
        false
    }

    /// How a [`TabulatedEom`](crate::eom::TabulatedEom) may sample this load; `None` (the
    /// default) means it cannot, and building a table reports [`Error::LoadNotTabulated`].
    fn tabulation(&self) -> Option<Tabulation> {
        None
    }

    /// For a [`Tabulation::Factor`] load: the position factor f(θ) and its derivative
    /// f′(θ) = df/dθ at a solved configuration (f in the load's own units, for example
    /// h_on − h_reaction of a torque). Default (0, 0).
    fn position_factor(&self, _ctx: &LoadContext<'_>) -> (f64, f64) {
        (0.0, 0.0)
    }

    /// For a [`Tabulation::Factor`] load: its non-conservative generalised moment (N·m)
    /// from the factor f = f(θ) at time t (s), input θ (rad) and rate θ̇ (rad/s), evaluated
    /// at run time. It must equal [`Load::non_conservative`] at the configuration where f
    /// was taken. Default 0.
    fn moment_from_factor(&self, _t: f64, _theta: f64, _omega: f64, _factor: f64) -> f64 {
        0.0
    }

    /// For a [`Tabulation::Factor`] load whose work is path-independent (a constant
    /// torque): the work (J) between two states from the integral ∫f dθ of its position
    /// factor between them; `None` (the default) otherwise. It must equal [`Load::work`]
    /// where the factor is exact.
    fn work_from_factor(&self, _factor_integral: f64) -> Option<f64> {
        None
    }

    /// Checks the body ids against the linkage's [`Bodies`], and the load's numbers.
    ///
    /// # Errors
    /// [`Error::UnknownIndex`] for a body that does not exist, [`Error::ForeignId`] for
    /// another builder's body, [`Error::InvalidParameter`]
    /// for a number out of its domain (non-finite, a negative stiffness).
    fn validate(&self, _bodies: &Bodies) -> Result<()> {
        Ok(())
    }
}

fn check_body(body: BodyId, bodies: &Bodies, item: &str) -> Result<()> {
    bodies.check(body, item).map(|_| ())
}

/// How a load's generalised moment splits for a tabulated equation of motion: the
/// potential V(θ) (J) is tabulated with V′ = −M_conservative, and what is left is a
/// run-time law of at most one tabulated position factor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tabulation {
    /// The whole generalised moment is −dV/dθ of [`Load::potential`] (gravity, a fixed
    /// force, an undamped spring): nothing is evaluated at run time.
    Conservative,
    /// M = −dV/dθ (when the load has a potential) + [`Load::moment_from_factor`] of the
    /// factor f(θ) of [`Load::position_factor`] (a torque: T(t, θ, θ̇)·(h_on − h_reaction);
    /// a damper: −c·f²·θ̇).
    Factor,
}

/// A torque as a function of time and state.
#[derive(Clone)]
pub enum TorqueLaw {
    /// T (N·m), constant.
    Constant(f64),
    /// A DC-motor line T = T₀(1 − ω/ω₀), with ω the relative angular speed of the two
    /// bodies (rad/s).
    MotorLine {
        /// Stall torque T₀, N·m.
        stall_torque: f64,
        /// No-load speed ω₀, rad/s.
        no_load_speed: f64,
    },
    /// Any law T(t, θ, θ̇) (s, rad, rad/s → N·m).
    Custom(Arc<dyn Fn(f64, f64, f64) -> f64 + Send + Sync>),
}

impl fmt::Debug for TorqueLaw {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TorqueLaw::Constant(t) => write!(f, "Constant({t})"),
            TorqueLaw::MotorLine {
                stall_torque,
                no_load_speed,
            } => write!(f, "MotorLine({stall_torque}, {no_load_speed})"),
            TorqueLaw::Custom(_) => write!(f, "Custom(..)"),
        }
    }
}

/// A torque T on body `on` with its reaction −T on body `reaction` (a drive between a
/// shaft and its housing): M = T·(h_on − h_reaction).
///
/// # Example
/// ```
/// use linkdyn::{Torque, TorqueLaw};
/// let drive = Torque::new(1, 0, TorqueLaw::Constant(0.004))?; // crank 1 against ground 0
/// # Ok::<(), linkdyn::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Torque {
    on: BodyId,
    reaction: BodyId,
    law: TorqueLaw,
}

impl Torque {
    /// A torque on body `on` reacting on body `reaction` (each a
    /// [`BodyId`](crate::BodyId) or a plain index).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite constant or motor parameter, or
    /// `on == reaction`.
    pub fn new(
        on: impl Into<crate::BodyId>,
        reaction: impl Into<crate::BodyId>,
        law: TorqueLaw,
    ) -> Result<Self> {
        let (on, reaction) = (on.into(), reaction.into());
        match &law {
            TorqueLaw::Constant(t) => {
                finite(|| "torque: constant value".into(), *t)?;
            }
            TorqueLaw::MotorLine {
                stall_torque,
                no_load_speed,
            } => {
                finite(|| "torque: stall torque".into(), *stall_torque)?;
                positive(|| "torque: no-load speed".into(), *no_load_speed)?;
            }
            TorqueLaw::Custom(_) => {}
        }
        if on == reaction {
            return Err(Error::InvalidParameter {
                item: format!("torque on body {on} with reaction on body {reaction}"),
                value: on.index() as f64,
                reason: "the two bodies must differ",
            });
        }
        Ok(Self { on, reaction, law })
    }

    /// The torque (N·m) at a state.
    pub fn torque(&self, ctx: &LoadContext<'_>) -> f64 {
        let rel = ctx.config.body(self.on).h - ctx.config.body(self.reaction).h;
        self.law_at(ctx.t, ctx.theta, ctx.omega, rel)
    }

    /// The law at (t, θ, θ̇) with the relative coefficient `rel` = h_on − h_reaction.
    #[inline]
    fn law_at(&self, t: f64, theta: f64, omega: f64, rel: f64) -> f64 {
        match &self.law {
            TorqueLaw::Constant(t) => *t,
            TorqueLaw::MotorLine {
                stall_torque,
                no_load_speed,
            } => stall_torque * (1.0 - rel * omega / no_load_speed),
            TorqueLaw::Custom(f) => f(t, theta, omega),
        }
    }
}

impl Load for Torque {
    fn generalised(&self, ctx: &LoadContext<'_>) -> f64 {
        let rel = ctx.config.body(self.on).h - ctx.config.body(self.reaction).h;
        self.law_at(ctx.t, ctx.theta, ctx.omega, rel) * rel
    }
    fn work(&self, from: &Configuration, to: &Configuration) -> Option<f64> {
        match self.law {
            TorqueLaw::Constant(t) => {
                let rel = |c: &Configuration| c.body(self.on).angle - c.body(self.reaction).angle;
                Some(t * (rel(to) - rel(from)))
            }
            _ => None,
        }
    }
    fn tabulation(&self) -> Option<Tabulation> {
        Some(Tabulation::Factor)
    }
    /// T·∫(h_on − h_reaction) dθ = T·Δ(φ_on − φ_reaction) for a constant law.
    fn work_from_factor(&self, factor_integral: f64) -> Option<f64> {
        match self.law {
            TorqueLaw::Constant(t) => Some(t * factor_integral),
            _ => None,
        }
    }
    /// f = h_on − h_reaction, f′ = h′_on − h′_reaction.
    fn position_factor(&self, ctx: &LoadContext<'_>) -> (f64, f64) {
        let (a, b) = (ctx.config.body(self.on), ctx.config.body(self.reaction));
        (a.h - b.h, a.h_prime - b.h_prime)
    }
    fn moment_from_factor(&self, t: f64, theta: f64, omega: f64, factor: f64) -> f64 {
        self.law_at(t, theta, omega, factor) * factor
    }
    fn name(&self) -> String {
        format!("torque_{}_{}", self.on, self.reaction)
    }
    fn wrenches(&self, ctx: &LoadContext<'_>, out: &mut Vec<Wrench>) -> bool {
        let t = self.torque(ctx);
        out.push(Wrench::couple(self.on, t));
        out.push(Wrench::couple(self.reaction, -t));
        true
    }
    fn validate(&self, n: &Bodies) -> Result<()> {
        check_body(self.on, n, "torque: body")?;
        check_body(self.reaction, n, "torque: reaction body")
    }
}

/// Uniform gravity g⃗ (m/s²) on every body's centre of gravity: M = Σ mᵢ g⃗·h_gᵢ,
/// V = −Σ mᵢ g⃗·r_gᵢ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gravity {
    /// Acceleration of gravity in the ground frame, m/s².
    pub g: Vec2,
}

impl Gravity {
    /// Gravity of magnitude `g` (m/s²) along −y.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite g.
    pub fn down(g: f64) -> Result<Self> {
        Self::on_slope(g, 0.0)
    }

    /// Gravity on a slope: the ground frame's x axis runs along the slope, downhill for
    /// γ > 0 (rad), so g⃗ = g·(sin γ, −cos γ).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite g or a non-finite γ.
    pub fn on_slope(g: f64, gamma: f64) -> Result<Self> {
        non_negative(|| "gravity: g".into(), g)?;
        finite(|| "gravity: slope angle".into(), gamma)?;
        Ok(Self {
            g: Vec2::new(gamma.sin(), -gamma.cos()) * g,
        })
    }
}

impl Load for Gravity {
    fn generalised(&self, ctx: &LoadContext<'_>) -> f64 {
        // Σ mᵢ g·h_gᵢ = g·Σ mᵢ h_gᵢ: the sum comes with I and C from the EOM.
        self.g.dot(&ctx.momentum_coefficient())
    }
    fn potential(&self, config: &Configuration, masses: &[MassProperties]) -> Option<f64> {
        Some(
            -masses
                .iter()
                .enumerate()
                .skip(1)
                .map(|(k, m)| m.mass * self.g.dot(&config.point(k, m.cg).position))
                .sum::<f64>(),
        )
    }
    fn tabulation(&self) -> Option<Tabulation> {
        Some(Tabulation::Conservative)
    }
    fn name(&self) -> String {
        "gravity".into()
    }
    fn validate(&self, _n: &Bodies) -> Result<()> {
        finite(|| "gravity: g.x".into(), self.g.x)?;
        finite(|| "gravity: g.y".into(), self.g.y).map(|_| ())
    }
    fn wrenches(&self, ctx: &LoadContext<'_>, out: &mut Vec<Wrench>) -> bool {
        for (i, (m, b)) in ctx
            .masses
            .iter()
            .zip(ctx.config.bodies())
            .enumerate()
            .skip(1)
        {
            if m.mass != 0.0 {
                out.push(Wrench::force(i, self.g * m.mass, b.point(m.cg).position));
            }
        }
        true
    }
}

/// A force F (N, ground frame, fixed direction) at a point of a body: M = F·h_g.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointForce {
    /// The body.
    pub body: BodyId,
    /// Point in the body frame, m.
    pub point: Vec2,
    /// Force in the ground frame, N.
    pub force: Vec2,
}

impl Load for PointForce {
    fn generalised(&self, ctx: &LoadContext<'_>) -> f64 {
        self.force
            .dot(&ctx.config.body(self.body).point(self.point).h)
    }
    fn potential(&self, config: &Configuration, _: &[MassProperties]) -> Option<f64> {
        Some(
            -self
                .force
                .dot(&config.body(self.body).point(self.point).position),
        )
    }
    fn tabulation(&self) -> Option<Tabulation> {
        Some(Tabulation::Conservative)
    }
    fn name(&self) -> String {
        format!("force_{}", self.body)
    }
    fn wrenches(&self, ctx: &LoadContext<'_>, out: &mut Vec<Wrench>) -> bool {
        let at = ctx.config.body(self.body).point(self.point).position;
        out.push(Wrench::force(self.body, self.force, at));
        true
    }
    fn validate(&self, n: &Bodies) -> Result<()> {
        check_body(self.body, n, "point force: body")?;
        finite(|| "point force: point.x".into(), self.point.x)?;
        finite(|| "point force: point.y".into(), self.point.y)?;
        finite(|| "point force: force.x".into(), self.force.x)?;
        finite(|| "point force: force.y".into(), self.force.y).map(|_| ())
    }
}

/// A linear spring and viscous damper in parallel between two body points:
/// tension = k(L − L₀) + c·L̇, M = −tension·dL/dθ, V = ½k(L − L₀)².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpringDamper {
    /// First end: body index and point (body frame, m).
    pub a: (BodyId, Vec2),
    /// Second end.
    pub b: (BodyId, Vec2),
    /// Stiffness k, N/m.
    pub stiffness: f64,
    /// Free length L₀, m.
    pub free_length: f64,
    /// Viscous coefficient c, N·s/m.
    pub damping: f64,
}

impl SpringDamper {
    /// A spring-damper between the ends `a` and `b` (each a body, as a
    /// [`BodyId`](crate::BodyId) or a plain index, and a point in its frame, m), validated
    /// (k, L₀, c finite and ≥ 0).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite parameter.
    pub fn new(
        a: (impl Into<crate::BodyId>, Vec2),
        b: (impl Into<crate::BodyId>, Vec2),
        stiffness: f64,
        free_length: f64,
        damping: f64,
    ) -> Result<Self> {
        let (a, b) = ((a.0.into(), a.1), (b.0.into(), b.1));
        non_negative(|| "spring: stiffness".into(), stiffness)?;
        non_negative(|| "spring: free length".into(), free_length)?;
        non_negative(|| "damper: coefficient".into(), damping)?;
        for p in [a.1, b.1] {
            finite(|| "spring: end point".into(), p.x)?;
            finite(|| "spring: end point".into(), p.y)?;
        }
        Ok(Self {
            a,
            b,
            stiffness,
            free_length,
            damping,
        })
    }

    /// Length L (m) and dL/dθ (m per unit input).
    fn length(&self, config: &Configuration) -> (f64, f64) {
        let pa = config.body(self.a.0).point(self.a.1);
        let pb = config.body(self.b.0).point(self.b.1);
        let d = pb.position - pa.position;
        let l = d.norm();
        if l == 0.0 {
            return (0.0, 0.0);
        }
        (l, d.dot(&(pb.h - pa.h)) / l)
    }
}

impl SpringDamper {
    /// Tension k(L − L₀) + c·L̇ (N, positive pulling the ends together) at a state.
    pub fn tension(&self, ctx: &LoadContext<'_>) -> f64 {
        let (l, dl) = self.length(ctx.config);
        self.stiffness * (l - self.free_length) + self.damping * dl * ctx.omega
    }
}

impl Load for SpringDamper {
    fn generalised(&self, ctx: &LoadContext<'_>) -> f64 {
        let (_, dl) = self.length(ctx.config);
        -self.tension(ctx) * dl
    }
    /// Tension·u on end a and −tension·u on end b, u the unit vector from a to b; nothing
    /// when the ends coincide (the direction is undefined and the generalised moment is 0).
    fn wrenches(&self, ctx: &LoadContext<'_>, out: &mut Vec<Wrench>) -> bool {
        let pa = ctx.config.body(self.a.0).point(self.a.1).position;
        let pb = ctx.config.body(self.b.0).point(self.b.1).position;
        let d = pb - pa;
        let l = d.norm();
        if l > 0.0 {
            let f = d * (self.tension(ctx) / l);
            out.push(Wrench::force(self.a.0, f, pa));
            out.push(Wrench::force(self.b.0, -f, pb));
        }
        true
    }
    fn non_conservative(&self, ctx: &LoadContext<'_>, _potential: bool) -> f64 {
        let (_, dl) = self.length(ctx.config);
        -self.damping * dl * dl * ctx.omega
    }
    fn potential(&self, config: &Configuration, _: &[MassProperties]) -> Option<f64> {
        let (l, _) = self.length(config);
        Some(0.5 * self.stiffness * (l - self.free_length).powi(2))
    }
    fn tabulation(&self) -> Option<Tabulation> {
        Some(if self.damping == 0.0 {
            Tabulation::Conservative
        } else {
            Tabulation::Factor
        })
    }
    /// f = dL/dθ, f′ = d²L/dθ² = (|ḋ|² + d·d̈ − f²)/L with d the vector from end a to b.
    fn position_factor(&self, ctx: &LoadContext<'_>) -> (f64, f64) {
        let pa = ctx.config.body(self.a.0).point(self.a.1);
        let pb = ctx.config.body(self.b.0).point(self.b.1);
        let d = pb.position - pa.position;
        let l = d.norm();
        if l == 0.0 {
            return (0.0, 0.0);
        }
        let (dh, dhp) = (pb.h - pa.h, pb.h_prime - pa.h_prime);
        let f = d.dot(&dh) / l;
        (f, (dh.norm_squared() + d.dot(&dhp) - f * f) / l)
    }
    fn moment_from_factor(&self, _t: f64, _theta: f64, omega: f64, factor: f64) -> f64 {
        -self.damping * factor * factor * omega
    }
    fn name(&self) -> String {
        format!("spring_{}_{}", self.a.0, self.b.0)
    }
    /// The bodies exist, and the numbers pass [`SpringDamper::new`]'s checks (the fields
    /// are public, so a literal may bypass it).
    fn validate(&self, n: &Bodies) -> Result<()> {
        check_body(self.a.0, n, "spring: body a")?;
        check_body(self.b.0, n, "spring: body b")?;
        Self::new(
            self.a,
            self.b,
            self.stiffness,
            self.free_length,
            self.damping,
        )
        .map(|_| ())
    }
}

/// A torsional spring and damper at a joint between bodies a and b:
/// torque on b = −k(φ_b − φ_a − φ₀) − c(φ̇_b − φ̇_a), V = ½k(φ_b − φ_a − φ₀)².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorsionSpringDamper {
    /// Body a.
    pub a: BodyId,
    /// Body b.
    pub b: BodyId,
    /// Stiffness k, N·m/rad.
    pub stiffness: f64,
    /// Relative angle at rest φ₀, rad.
    pub rest_angle: f64,
    /// Viscous coefficient c, N·m·s/rad.
    pub damping: f64,
}

impl TorsionSpringDamper {
    /// Torque on body b (N·m; −torque on body a) at a state.
    pub fn torque(&self, ctx: &LoadContext<'_>) -> f64 {
        let (ba, bb) = (ctx.config.body(self.a), ctx.config.body(self.b));
        let rel_h = bb.h - ba.h;
        -self.stiffness * (bb.angle - ba.angle - self.rest_angle) - self.damping * rel_h * ctx.omega
    }
}

impl Load for TorsionSpringDamper {
    fn generalised(&self, ctx: &LoadContext<'_>) -> f64 {
        let rel_h = ctx.config.body(self.b).h - ctx.config.body(self.a).h;
        self.torque(ctx) * rel_h
    }
    fn wrenches(&self, ctx: &LoadContext<'_>, out: &mut Vec<Wrench>) -> bool {
        let t = self.torque(ctx);
        out.push(Wrench::couple(self.b, t));
        out.push(Wrench::couple(self.a, -t));
        true
    }
    fn non_conservative(&self, ctx: &LoadContext<'_>, _potential: bool) -> f64 {
        let rel_h = ctx.config.body(self.b).h - ctx.config.body(self.a).h;
        -self.damping * rel_h * rel_h * ctx.omega
    }
    fn potential(&self, config: &Configuration, _: &[MassProperties]) -> Option<f64> {
        let d = config.body(self.b).angle - config.body(self.a).angle - self.rest_angle;
        Some(0.5 * self.stiffness * d * d)
    }
    fn tabulation(&self) -> Option<Tabulation> {
        Some(if self.damping == 0.0 {
            Tabulation::Conservative
        } else {
            Tabulation::Factor
        })
    }
    /// f = h_b − h_a, f′ = h′_b − h′_a.
    fn position_factor(&self, ctx: &LoadContext<'_>) -> (f64, f64) {
        let (a, b) = (ctx.config.body(self.a), ctx.config.body(self.b));
        (b.h - a.h, b.h_prime - a.h_prime)
    }
    fn moment_from_factor(&self, _t: f64, _theta: f64, omega: f64, factor: f64) -> f64 {
        -self.damping * factor * factor * omega
    }
    fn name(&self) -> String {
        format!("torsion_{}_{}", self.a, self.b)
    }
    fn validate(&self, n: &Bodies) -> Result<()> {
        check_body(self.a, n, "torsion spring: body a")?;
        check_body(self.b, n, "torsion spring: body b")?;
        non_negative(|| "torsion spring: stiffness".into(), self.stiffness)?;
        non_negative(|| "torsion damper: coefficient".into(), self.damping)?;
        finite(|| "torsion spring: rest angle".into(), self.rest_angle).map(|_| ())
    }
}
