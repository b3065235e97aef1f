//! The classical fixed-step Runge–Kutta method of order 4.

use super::events::{dispatch, EventScratch};
use super::{
    check_span, derivative, is_finite_state, Dense, EventAction, OdeSystem, Outcome, Report, State,
    Stats, StepView,
};
use crate::{Error, Result};

/// Options of [`Rk4`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4Options {
    /// Step size h, s. Default 1e-3 s. The last step is shortened to end exactly at
    /// `t_end`; after an event the grid restarts at the event time.
    pub step: f64,
    /// Most steps one integration may take. Default 1 000 000.
    pub max_steps: usize,
    /// Width in t to which an event is located, s. Default 1e-12 s.
    pub event_tolerance: f64,
}

impl Default for Rk4Options {
    fn default() -> Self {
        Rk4Options {
            step: 1e-3,
            max_steps: 1_000_000,
            event_tolerance: 1e-12,
        }
    }
}

/// Fixed-step classical RK4 (global error O(h⁴)) with events located on the cubic Hermite
/// interpolant built from y and f at both ends of each step.
///
/// Four derivative evaluations per step; the derivative at the step end, needed by the
/// interpolant, is the next step's first stage.
#[derive(Debug, Clone)]
pub struct Rk4 {
    options: Rk4Options,
    events: EventScratch,
}

impl Rk4 {
    /// An RK4 integrator with these options.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if `step` or `event_tolerance` is not finite and > 0.
    pub fn new(options: Rk4Options) -> Result<Rk4> {
        crate::error::positive(|| "RK4 step (s)".into(), options.step)?;
        crate::error::positive(|| "event tolerance (s)".into(), options.event_tolerance)?;
        Ok(Rk4 {
            options,
            events: EventScratch::default(),
        })
    }

    /// The options this integrator was built with.
    pub fn options(&self) -> &Rk4Options {
        &self.options
    }

    /// Integrates `sys` from `(t0, y0)` to `t_end` (s) with fixed steps, reporting every
    /// accepted (possibly event-truncated) step and every event to `observer`.
    ///
    /// # Errors
    /// - [`Error::InvalidParameter`] if a time or the initial state is not finite, or
    ///   `t_end < t0`;
    /// - [`Error::TooManySteps`] when `max_steps` steps did not reach `t_end`;
    /// - [`Error::NonFinite`] if a derivative, an event function, a state or a reset state
    ///   is NaN or infinite;
    /// - any error of the system, unchanged.
    ///
    /// # Example
    /// ```
    /// use linkdyn::integrate::{OdeSystem, Rk4, Rk4Options, State};
    ///
    /// struct Oscillator; // θ̈ = −4θ, ω = 2 rad/s
    /// impl OdeSystem for Oscillator {
    ///     fn derivative(&mut self, _t: f64, y: State) -> linkdyn::Result<State> {
    ///         Ok([y[1], -4.0 * y[0]])
    ///     }
    /// }
    /// let mut rk4 = Rk4::new(Rk4Options { step: 1e-3, ..Default::default() })?;
    /// let out = rk4.integrate(&mut Oscillator, 0.0, [1.0, 0.0], 1.0, |_| {})?;
    /// assert!((out.y[0] - 2.0_f64.cos()).abs() < 1e-11);
    /// assert_eq!(out.stats.accepted, 1000);
    /// # Ok::<(), linkdyn::Error>(())
    /// ```
    pub fn integrate<S, F>(
        &mut self,
        sys: &mut S,
        t0: f64,
        y0: State,
        t_end: f64,
        mut observer: F,
    ) -> Result<Outcome>
    where
        S: OdeSystem + ?Sized,
        F: FnMut(Report<'_>),
    {
        check_span(t0, y0, t_end)?;
        let h = self.options.step;
        let tol = self.options.event_tolerance;
        let mut stats = Stats::default();
        let (mut t, mut y) = (t0, y0);
        self.events.start(sys, t, y, None, &mut stats)?;
        let mut f0 = derivative(sys, t, y, &mut stats)?;
        while t < t_end {
            if stats.accepted >= self.options.max_steps {
                return Err(Error::TooManySteps {
                    t,
                    steps: stats.accepted,
                    theta: y[0],
                    omega: y[1],
                });
            }
            // Avoid a sliver of a last step: within 1e-9 h of the end, go to the end.
            let t1 = if t_end - t <= h * (1.0 + 1e-9) {
                t_end
            } else {
                t + h
            };
            let hs = t1 - t;
            let stage = |k: &State, c: f64| -> State { [y[0] + c * k[0], y[1] + c * k[1]] };
            let k1 = f0;
            let k2 = self.eval(sys, t + 0.5 * hs, stage(&k1, 0.5 * hs), &mut stats)?;
            let k3 = self.eval(sys, t + 0.5 * hs, stage(&k2, 0.5 * hs), &mut stats)?;
            let k4 = self.eval(sys, t1, stage(&k3, hs), &mut stats)?;
            let y1: State =
                std::array::from_fn(|i| y[i] + hs / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]));
            if !is_finite_state(&y1) {
                return Err(Error::NonFinite {
                    what: "state",
                    t: t1,
                    theta: y1[0],
                    omega: y1[1],
                });
            }
            let f1 = derivative(sys, t1, y1, &mut stats)?;
            let view = StepView {
                t0: t,
                t1,
                y0: y,
                y1,
                h: hs,
                dense: Dense::Hermite {
                    y0: y,
                    y1,
                    f0: k1,
                    f1,
                },
            };
            match self.events.check(sys, &view, tol, &mut stats)? {
                None => {
                    stats.accepted += 1;
                    observer(Report::Step(&view));
                    (t, y, f0) = (t1, y1, f1);
                }
                Some(located) => {
                    let record = dispatch(sys, located, &view, &mut observer, &mut stats)?;
                    if record.action == EventAction::Stop {
                        return Ok(Outcome::stopped(&record, stats));
                    }
                    (t, y) = (record.t, record.after);
                    f0 = derivative(sys, t, y, &mut stats)?;
                    self.events
                        .start(sys, t, y, Some(record.index), &mut stats)?;
                }
            }
        }
        Ok(Outcome::end_time(t, y, stats))
    }

    /// A stage derivative; a non-finite stage state is reported as such.
    fn eval<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t: f64,
        y: State,
        stats: &mut Stats,
    ) -> Result<State> {
        if !is_finite_state(&y) {
            return Err(Error::NonFinite {
                what: "stage state",
                t,
                theta: y[0],
                omega: y[1],
            });
        }
        derivative(sys, t, y, stats)
    }
}
