//! Time integration of a single-DOF state (θ, θ̇) with located events.
//!
//! Four integrators share one event machinery:
//!
//! - [`Rk4`]: the classical fixed-step Runge–Kutta method of order 4, with a cubic Hermite
//!   interpolant between step ends for dense output and event location;
//! - [`Dopri5`]: the adaptive Dormand–Prince 5(4) pair with Hairer's 4th-order dense output;
//! - [`Dop853`]: the adaptive Dormand–Prince method of order 8 with its 5th/3rd-order error
//!   estimate and 7th-order dense output (Hairer's DOP853), for tight tolerances;
//! - [`Adams`]: the variable-step, variable-order (1–12) Adams–Bashforth–Moulton method in
//!   PECE mode (two evaluations per step), its corrector polynomial as dense output.
//!
//! A model implements [`OdeSystem`] (one required method, `derivative`) and optionally event
//! functions gᵢ(t, y). After every accepted step each gᵢ is evaluated at the step end; a
//! sign change in the allowed [`Direction`] is located on the dense output to the event
//! tolerance (1e-12 s by default), the step is truncated there and
//! [`OdeSystem::on_event`] decides whether to continue, stop, or restart from a mapped
//! state ([`EventAction`]). See `docs/theory.md`, "Integration and events".
//!
//! The observer passed to `integrate` sees every accepted (possibly truncated) step as a
//! [`StepView`] with dense output, and every event as an [`EventRecord`]. Integrators own
//! their scratch: once created they allocate nothing per step.
//!
//! # Example
//! ```
//! use linkdyn::integrate::{Dopri5, Dopri5Options, OdeSystem, Report, State};
//!
//! /// Harmonic oscillator θ̈ = −θ (ω = 1 rad/s).
//! struct Oscillator;
//! impl OdeSystem for Oscillator {
//!     fn derivative(&mut self, _t: f64, y: State) -> linkdyn::Result<State> {
//!         Ok([y[1], -y[0]])
//!     }
//! }
//!
//! let mut samples = Vec::new();
//! let out = Dopri5::new(Dopri5Options::default())?.integrate(
//!     &mut Oscillator,
//!     0.0,
//!     [1.0, 0.0],
//!     std::f64::consts::PI,
//!     |report| {
//!         if let Report::Step(step) = report {
//!             // sample the dense output at the middle of every step
//!             let tm = 0.5 * (step.t0() + step.t1());
//!             samples.push((tm, step.interpolate(tm)));
//!         }
//!     },
//! )?;
//! assert!((out.y[0] + 1.0).abs() < 1e-8);
//! assert!(samples.iter().all(|(t, y)| (y[0] - t.cos()).abs() < 1e-8));
//! # Ok::<(), linkdyn::Error>(())
//! ```

mod adams;
mod dop853;
mod dopri5;
mod embedded;
mod events;
mod options;
mod rk4;

pub use adams::{Adams, AdamsOptions};
pub use dop853::Dop853;
pub use dopri5::{Dopri5, Dopri5Options};
pub use options::AdaptiveOptions;
pub use rk4::{Rk4, Rk4Options};

use crate::{Error, Result};

/// State of a single-DOF mechanism: `[θ, θ̇]`, the input coordinate (rad, or m for a slider
/// input) and its rate (rad/s, or m/s).
pub type State = [f64; 2];

/// Which sign changes of an event function gᵢ(t, y) count as events.
///
/// The sign at a step start is compared with the sign at the step end. A function that
/// is exactly 0 at a step start (just after a [`EventAction::Reset`] onto its zero, or at
/// t0) takes its starting sign one event tolerance into the step instead, so it fires
/// only on a real crossing and not on the zero it starts from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Direction {
    /// g goes from < 0 at the previous step end to ≥ 0.
    Rising,
    /// g goes from > 0 at the previous step end to ≤ 0.
    Falling,
    /// Either of the two.
    #[default]
    Either,
}

impl Direction {
    /// Whether a change of g from `before` to `after` over one step is a crossing that
    /// counts. A value exactly 0 at the step start never counts: only a real crossing does.
    pub fn crosses(self, before: f64, after: f64) -> bool {
        let rising = before < 0.0 && after >= 0.0;
        let falling = before > 0.0 && after <= 0.0;
        match self {
            Direction::Rising => rising,
            Direction::Falling => falling,
            Direction::Either => rising || falling,
        }
    }
}

/// What the integrator does after an event has been located, returned by
/// [`OdeSystem::on_event`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EventAction {
    /// Record the event and carry on from the event point with the same state. The step is
    /// truncated at the event time and the derivative re-evaluated there (so a model that
    /// switched its internal state in `on_event` is seen at once). [`Adams`] keeps its
    /// history when that derivative is the one its polynomial predicts, and restarts at
    /// order 1 when it jumped.
    Continue,
    /// End the integration at the event time with the interpolated state.
    Stop,
    /// Truncate the step at the event time and restart from this mapped state (an impact
    /// map, for example). The derivative is re-evaluated there; the FSAL stage of
    /// [`Dopri5`] and [`Dop853`] is discarded and their step size restarts from the
    /// starting-step estimate (capped by the step they had chosen). [`Adams`] restarts at order 1 (its history belongs to the
    /// state before the map).
    ///
    /// The event that fired takes its starting sign for the next step at
    /// t_event + max(tolerance, 10⁻⁶ h), h the length of that step, so a state left a
    /// round-off on either side of gᵢ = 0 does not fire again at once (a genuine second
    /// crossing within that interval is not seen). Mapping the state exactly onto gᵢ = 0
    /// is still the clean way.
    Reset(State),
}

/// A first-order system y′ = f(t, y) for the state y = (θ, θ̇), with optional event
/// functions gᵢ(t, y).
///
/// Only [`derivative`](OdeSystem::derivative) is required; without events the provided
/// methods do nothing.
///
/// # Example
/// A ball dropped from 1 m (y = height, m; y′ = velocity, m/s) that stops when it reaches
/// the ground:
/// ```
/// use linkdyn::integrate::{Direction, Dopri5, Dopri5Options, EventAction, OdeSystem, State};
///
/// struct Ball;
/// impl OdeSystem for Ball {
///     fn derivative(&mut self, _t: f64, y: State) -> linkdyn::Result<State> {
///         Ok([y[1], -9.81])
///     }
///     fn event_count(&self) -> usize {
///         1
///     }
///     fn events(&mut self, _t: f64, y: State, out: &mut [f64]) -> linkdyn::Result<()> {
///         out[0] = y[0]; // height above ground, m
///         Ok(())
///     }
///     fn event_direction(&self, _i: usize) -> Direction {
///         Direction::Falling
///     }
///     fn on_event(&mut self, _i: usize, _t: f64, _y: State) -> linkdyn::Result<EventAction> {
///         Ok(EventAction::Stop)
///     }
/// }
///
/// let out = Dopri5::new(Dopri5Options::default())?.integrate(&mut Ball, 0.0, [1.0, 0.0], 10.0, |_| {})?;
/// let t_fall = (2.0 / 9.81_f64).sqrt();
/// assert!((out.t - t_fall).abs() < 1e-10);
/// assert_eq!(out.termination, linkdyn::integrate::Termination::Event { index: 0 });
/// # Ok::<(), linkdyn::Error>(())
/// ```
pub trait OdeSystem {
    /// dy/dt at (t, y): `[θ̇, θ̈]` (rad/s, rad/s²) for t in s. Takes `&mut self` because
    /// models cache the last linkage solution.
    ///
    /// # Errors
    /// Whatever the model reports (a linkage that does not close, for example); the
    /// integrator propagates it unchanged.
    fn derivative(&mut self, t: f64, y: State) -> Result<State>;

    /// Number of event functions. It may change after [`on_event`](OdeSystem::on_event)
    /// switched the model.
    fn event_count(&self) -> usize {
        0
    }

    /// Evaluates the event functions gᵢ(t, y) into `out`, whose length is
    /// [`event_count`](OdeSystem::event_count). An event is a sign change of gᵢ.
    ///
    /// # Errors
    /// Whatever the model reports; propagated unchanged.
    fn events(&mut self, _t: f64, _y: State, _out: &mut [f64]) -> Result<()> {
        Ok(())
    }

    /// Which crossings of gᵢ count (default [`Direction::Either`]).
    fn event_direction(&self, _i: usize) -> Direction {
        Direction::Either
    }

    /// Called at a located event i at time t (s) with the interpolated state y; the system
    /// may switch its internal model here. Default: [`EventAction::Stop`].
    ///
    /// # Errors
    /// Whatever the model reports; propagated unchanged.
    fn on_event(&mut self, _i: usize, _t: f64, _y: State) -> Result<EventAction> {
        Ok(EventAction::Stop)
    }
}

/// The interpolant of one step, on the full (untruncated) step from `t0` of length `h`.
// Boxing the Adams variant would allocate on every step; a step view is copied once or
// twice per step, so its size (≈ 330 bytes) costs less than an allocation.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
enum Dense {
    /// Cubic Hermite from the states and derivatives at both ends of the full step.
    Hermite {
        y0: State,
        y1: State,
        f0: State,
        f1: State,
    },
    /// DOPRI5's continuous extension (Hairer's `contd5` coefficients).
    Dopri([State; 5]),
    /// DOP853's continuous extension of order 7 (Hairer's `contd8` coefficients).
    Dop853([State; 8]),
    /// The Adams corrector polynomial in Newton form.
    Adams(adams::NewtonDense),
}

/// One accepted step `[t0, t1]` (s) as the observer sees it: the states at both ends and
/// the dense output in between.
///
/// If an event truncated the step, `t1` is the event time and `y1` the interpolated state
/// there (before any [`EventAction::Reset`] map).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepView {
    t0: f64,
    t1: f64,
    y0: State,
    y1: State,
    /// Length of the full step the interpolant was built on, s.
    h: f64,
    dense: Dense,
}

impl StepView {
    /// Start of the step, s.
    pub fn t0(&self) -> f64 {
        self.t0
    }

    /// End of the step, s (the event time if an event truncated it).
    pub fn t1(&self) -> f64 {
        self.t1
    }

    /// State `[θ, θ̇]` at `t0`.
    pub fn y0(&self) -> State {
        self.y0
    }

    /// State `[θ, θ̇]` at `t1`.
    pub fn y1(&self) -> State {
        self.y1
    }

    /// Dense output: the state at time `t` (s), which is clamped to `[t0, t1]`.
    ///
    /// Fourth-order accurate for [`Dopri5`] (its continuous extension) and [`Rk4`] (the
    /// cubic Hermite interpolant), seventh-order for [`Dop853`]; for [`Adams`] the corrector
    /// polynomial of the step, of the step's order. At `t0` and `t1` it returns the end
    /// states.
    ///
    /// # Example
    /// ```
    /// use linkdyn::integrate::{OdeSystem, Report, Rk4, Rk4Options, State};
    ///
    /// struct Decay; // y′ = −y for both components
    /// impl OdeSystem for Decay {
    ///     fn derivative(&mut self, _t: f64, y: State) -> linkdyn::Result<State> {
    ///         Ok([-y[0], -y[1]])
    ///     }
    /// }
    /// let mut worst = 0.0_f64;
    /// Rk4::new(Rk4Options { step: 0.01, ..Default::default() })?.integrate(
    ///     &mut Decay, 0.0, [1.0, 1.0], 1.0,
    ///     |r| if let Report::Step(s) = r {
    ///         let t = s.t0() + 0.3 * (s.t1() - s.t0());
    ///         worst = worst.max((s.interpolate(t)[0] - (-t).exp()).abs());
    ///     },
    /// )?;
    /// assert!(worst < 1e-9);
    /// # Ok::<(), linkdyn::Error>(())
    /// ```
    pub fn interpolate(&self, t: f64) -> State {
        if t <= self.t0 {
            return self.y0;
        }
        if t >= self.t1 {
            return self.y1;
        }
        let s = (t - self.t0) / self.h;
        match &self.dense {
            Dense::Hermite { y0, y1, f0, f1 } => {
                let s2 = s * s;
                let s3 = s2 * s;
                let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
                let h10 = s3 - 2.0 * s2 + s;
                let h01 = -2.0 * s3 + 3.0 * s2;
                let h11 = s3 - s2;
                std::array::from_fn(|i| {
                    h00 * y0[i] + self.h * h10 * f0[i] + h01 * y1[i] + self.h * h11 * f1[i]
                })
            }
            Dense::Dopri(r) => {
                let s1 = 1.0 - s;
                std::array::from_fn(|i| {
                    r[0][i] + s * (r[1][i] + s1 * (r[2][i] + s * (r[3][i] + s1 * r[4][i])))
                })
            }
            Dense::Dop853(r) => dop853::contd8(r, s),
            Dense::Adams(p) => {
                let dy = p.increment(s, self.h);
                [self.y0[0] + dy[0], self.y0[1] + dy[1]]
            }
        }
    }

    /// The same step cut at `t_end` (s), `t0 < t_end ≤ t1`.
    fn truncated(&self, t_end: f64, y_end: State) -> StepView {
        StepView {
            t1: t_end,
            y1: y_end,
            ..*self
        }
    }
}

/// A located event as the observer sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventRecord {
    /// Index i of the event function gᵢ that crossed zero.
    pub index: usize,
    /// Event time, s (located to the event tolerance; gᵢ has its new sign here).
    pub t: f64,
    /// State `[θ, θ̇]` at `t` from the dense output.
    pub before: State,
    /// State the integration continues from: `before` for [`EventAction::Continue`] and
    /// [`EventAction::Stop`], the mapped state for [`EventAction::Reset`].
    pub after: State,
    /// What [`OdeSystem::on_event`] returned.
    pub action: EventAction,
}

/// What the observer of an integration is shown, in time order: every accepted step, and
/// after a step truncated by an event, the event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Report<'a> {
    /// An accepted (possibly truncated) step with its dense output.
    Step(&'a StepView),
    /// A located event, reported after the step it truncated.
    Event(&'a EventRecord),
}

/// Why an integration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// The requested end time was reached.
    EndTime,
    /// An event returned [`EventAction::Stop`].
    Event {
        /// Index of that event function.
        index: usize,
    },
}

/// Work counters of one integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stats {
    /// Accepted steps, truncated ones included.
    pub accepted: usize,
    /// Rejected steps (error estimate above tolerance; always 0 for RK4).
    pub rejected: usize,
    /// Calls of [`OdeSystem::derivative`].
    pub derivative_evaluations: usize,
    /// Calls of [`OdeSystem::events`].
    pub event_evaluations: usize,
    /// Located events.
    pub events: usize,
}

/// The result of a successful integration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// Final time, s: the end time, or the time of the event that stopped the run.
    pub t: f64,
    /// Final state `[θ, θ̇]` (finite).
    pub y: State,
    /// Why the integration ended.
    pub termination: Termination,
    /// Work counters.
    pub stats: Stats,
}

impl Outcome {
    /// A run that reached its end time t (s) in state y.
    fn end_time(t: f64, y: State, stats: Stats) -> Outcome {
        Outcome {
            t,
            y,
            termination: Termination::EndTime,
            stats,
        }
    }

    /// A run that an event's [`EventAction::Stop`] ended.
    fn stopped(record: &EventRecord, stats: Stats) -> Outcome {
        Outcome {
            t: record.t,
            y: record.after,
            termination: Termination::Event {
                index: record.index,
            },
            stats,
        }
    }
}

/// An integrator of [`OdeSystem`]s, so a simulation driver can be generic over the method.
pub trait Integrator {
    /// Integrates `sys` from `(t0, y0)` to `t_end` (s, `t_end ≥ t0`), reporting every
    /// accepted step and every event to `observer`.
    ///
    /// # Errors
    /// See [`Dopri5::integrate`], [`Dop853::integrate`], [`Adams::integrate`] and
    /// [`Rk4::integrate`].
    fn integrate<S, F>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: State,
        t_end: f64,
        observer: F,
    ) -> Result<Outcome>
    where
        S: OdeSystem + ?Sized,
        F: FnMut(Report<'_>);
}

impl Integrator for Dopri5 {
    fn integrate<S, F>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: State,
        t_end: f64,
        observer: F,
    ) -> Result<Outcome>
    where
        S: OdeSystem + ?Sized,
        F: FnMut(Report<'_>),
    {
        Dopri5::integrate(self, sys, t0, y0, t_end, observer)
    }
}

impl Integrator for Dop853 {
    fn integrate<S, F>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: State,
        t_end: f64,
        observer: F,
    ) -> Result<Outcome>
    where
        S: OdeSystem + ?Sized,
        F: FnMut(Report<'_>),
    {
        Dop853::integrate(self, sys, t0, y0, t_end, observer)
    }
}

impl Integrator for Adams {
    fn integrate<S, F>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: State,
        t_end: f64,
        observer: F,
    ) -> Result<Outcome>
    where
        S: OdeSystem + ?Sized,
        F: FnMut(Report<'_>),
    {
        Adams::integrate(self, sys, t0, y0, t_end, observer)
    }
}

impl Integrator for Rk4 {
    fn integrate<S, F>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: State,
        t_end: f64,
        observer: F,
    ) -> Result<Outcome>
    where
        S: OdeSystem + ?Sized,
        F: FnMut(Report<'_>),
    {
        Rk4::integrate(self, sys, t0, y0, t_end, observer)
    }
}

/// Evaluates the derivative and checks it is finite.
fn derivative<S: OdeSystem + ?Sized>(
    sys: &mut S,
    t: f64,
    y: State,
    stats: &mut Stats,
) -> Result<State> {
    stats.derivative_evaluations += 1;
    let f = sys.derivative(t, y)?;
    if f.iter().all(|v| v.is_finite()) {
        Ok(f)
    } else {
        Err(Error::NonFinite {
            what: "derivative",
            t,
            theta: y[0],
            omega: y[1],
        })
    }
}

/// The shared settings as the adaptive integrators check them and bound each step.
impl AdaptiveOptions {
    /// [`Error::InvalidParameter`] for a negative or non-finite `rtol`, an `atol` component
    /// that is not finite and > 0, an `initial_step` given but not finite and > 0, a
    /// `max_step` not > 0 (∞ allowed), a negative or non-finite `min_step_relative`, an
    /// `event_tolerance` not finite and > 0; `name` ("DOPRI5", "DOP853" or "Adams") heads
    /// the errors' item names.
    fn check(&self, name: &str) -> Result<()> {
        use crate::error::{non_negative, positive};
        non_negative(|| format!("{name} rtol"), self.rtol)?;
        positive(|| format!("{name} atol[θ]"), self.atol[0])?;
        positive(|| format!("{name} atol[θ̇]"), self.atol[1])?;
        if let Some(h) = self.initial_step {
            positive(|| format!("{name} initial step (s)"), h)?;
        }
        if self.max_step.is_nan() || self.max_step <= 0.0 {
            return Err(Error::InvalidParameter {
                item: format!("{name} max step (s)"),
                value: self.max_step,
                reason: "must be > 0 (∞ allowed)",
            });
        }
        non_negative(
            || format!("{name} relative min step"),
            self.min_step_relative,
        )?;
        positive(|| "event tolerance (s)".into(), self.event_tolerance)?;
        Ok(())
    }

    /// The step to attempt from (t, y) towards `t_end` when the controller asks for `h`:
    /// `(h, t1)`, bounded by `max_step` and shortened to end at `t_end` when it would end
    /// within 1 % of it. Less than the step floor (`min_step_relative` · max(|t|, 1 s))
    /// left to `t_end` is the last step.
    ///
    /// # Errors
    /// [`Error::TooManySteps`] after `max_steps` attempted steps;
    /// [`Error::StepSizeUnderflow`] for a step below the floor (or one that does not move
    /// t) while more than the floor is left.
    fn next_step(&self, t: f64, y: State, t_end: f64, h: f64, stats: &Stats) -> Result<(f64, f64)> {
        let steps = stats.accepted + stats.rejected;
        if steps >= self.max_steps {
            return Err(Error::TooManySteps {
                t,
                steps,
                theta: y[0],
                omega: y[1],
            });
        }
        let mut h = h.min(self.max_step);
        let floor = self.min_step_relative * t.abs().max(1.0);
        if t_end - t <= floor {
            // Less than the floor is left (an event located just short of t_end, or a
            // span that short): that is the last step, not an underflow.
            h = t_end - t;
        } else if h < floor || t + h == t {
            return Err(Error::StepSizeUnderflow {
                t,
                step: h,
                theta: y[0],
                omega: y[1],
            });
        }
        if t + 1.01 * h >= t_end {
            Ok((t_end - t, t_end))
        } else {
            Ok((h, t + h))
        }
    }
}

impl AdaptiveOptions {
    /// Hairer's starting step (`hinit` of dopri5.f and dop853.f) for a method of order
    /// `order`: h₀ from ‖y‖/‖f‖, one explicit Euler step to estimate the second derivative,
    /// then h = min(100 h₀, (0.01 / max(‖f′‖, ‖f‖))^(1/order), h_max, span). One derivative
    /// call.
    ///
    /// # Errors
    /// Whatever the system reports for the probe.
    #[allow(clippy::too_many_arguments)]
    fn hairer_initial_step<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t: f64,
        y: State,
        f0: State,
        t_end: f64,
        order: i32,
        stats: &mut Stats,
    ) -> Result<f64> {
        self.euler_start(sys, t, y, f0, t_end, stats, |h0, dnf, diff| {
            let der2 = diff.sqrt() / h0;
            let der12 = if der2.is_finite() {
                der2.max(dnf.sqrt())
            } else {
                f64::INFINITY
            };
            if der12 <= 1e-15 {
                (h0 * 1e-3).max(1e-6)
            } else {
                (0.01 / der12).powf(1.0 / f64::from(order))
            }
        })
    }

    /// A starting step from one explicit Euler probe: h₀ from ‖y‖/‖f‖ in the error norm
    /// (1e-6 s where either is negligible or both overflow), capped by `max_step` and the
    /// span; then `from_probe(h₀, ‖f‖², ‖f(t + h₀, y + h₀f) − f‖²)`, the method's own step,
    /// becomes min(100 h₀, it, h_max, span), or h₀ where that is not finite or falls below
    /// the minimum step. One derivative call (none when the probe state is not finite).
    ///
    /// # Errors
    /// Whatever the system reports for the probe.
    #[allow(clippy::too_many_arguments)]
    fn euler_start<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t: f64,
        y: State,
        f0: State,
        t_end: f64,
        stats: &mut Stats,
        from_probe: impl FnOnce(f64, f64, f64) -> f64,
    ) -> Result<f64> {
        let sk: State = std::array::from_fn(|i| self.atol[i] + self.rtol * y[i].abs());
        let norm2 = |v: &State| (0..2).map(|i| (v[i] / sk[i]).powi(2)).sum::<f64>();
        let (dnf, dny) = (norm2(&f0), norm2(&y));
        let span = t_end - t;
        // Tolerances so fine that both scaled norms overflow give ∞/∞: no guess at all.
        let ratio = dny / dnf;
        let mut h0 = if dnf <= 1e-10 || dny <= 1e-10 || ratio.is_nan() {
            1e-6
        } else {
            ratio.sqrt() * 0.01
        };
        h0 = h0.min(self.max_step).min(span);
        let y1: State = std::array::from_fn(|i| y[i] + h0 * f0[i]);
        // A probe that leaves the finite numbers says nothing: fall back to the small guess.
        let f1 = if is_finite_state(&y1) {
            stats.derivative_evaluations += 1;
            sys.derivative(t + h0, y1)?
        } else {
            f0
        };
        let diff: State = std::array::from_fn(|i| f1[i] - f0[i]);
        let h1 = from_probe(h0, dnf, norm2(&diff));
        let h = (100.0 * h0).min(h1).min(self.max_step).min(span);
        let floor = self.min_step_relative * t.abs().max(1.0);
        Ok(if h.is_finite() && h > floor { h } else { h0 })
    }
}

/// Checks the arguments common to every integrator.
fn check_span(t0: f64, y0: State, t_end: f64) -> Result<()> {
    crate::error::finite(|| "integration start time t0 (s)".into(), t0)?;
    crate::error::finite(|| "initial state θ".into(), y0[0])?;
    crate::error::finite(|| "initial state θ̇".into(), y0[1])?;
    crate::error::finite(|| "integration end time t_end (s)".into(), t_end)?;
    if t_end < t0 {
        return Err(Error::InvalidParameter {
            item: "integration end time t_end (s)".into(),
            value: t_end,
            reason: "must be ≥ t0 (only forward integration is supported)",
        });
    }
    Ok(())
}

fn is_finite_state(y: &State) -> bool {
    y.iter().all(|v| v.is_finite())
}
