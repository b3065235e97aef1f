//! The adaptive driver of the embedded explicit Runge–Kutta pairs ([`Dopri5`](super::Dopri5)
//! and [`Dop853`](super::Dop853)): step-size control, the first-same-as-last stage, the
//! starting step, and the event handling around one pair's steps. A pair supplies its
//! stages, its error norm and its dense output ([`Pair`]).

use super::events::{dispatch, EventScratch};
use super::{
    check_span, derivative, Dense, Dopri5Options, EventAction, OdeSystem, Outcome, Report, State,
    Stats, StepView,
};
use crate::Result;

/// An attempted step whose stage states were all finite.
pub(super) struct Trial {
    /// The propagated solution at t + h.
    pub y1: State,
    /// Error norm of the step, accepted when ≤ 1; +∞ when it cannot be formed.
    pub err: f64,
}

/// The constants of a pair's step-size controller (the names of Hairer's codes in
/// brackets).
pub(super) struct Control {
    /// Order of the propagated solution, for the starting step (`iord`).
    pub order: i32,
    /// Exponent of the error in the step ratio (`expo1`).
    pub exponent: f64,
    /// Exponent of the previous accepted error (`beta`; 0 for a plain I controller).
    pub beta: f64,
    /// Safety factor (`safe`).
    pub safety: f64,
    /// Smallest ratio h_new / h (`fac1`).
    pub fac_min: f64,
    /// Largest ratio h_new / h (`fac2`).
    pub fac_max: f64,
}

impl Control {
    /// The step after an accepted step h with error norm `err` (≤ 1), `err_old` the previous
    /// accepted one: h · safety · err^−exponent · err_old^beta, within [fac_min, fac_max] · h.
    pub(super) fn accepted(&self, h: f64, err: f64, err_old: f64) -> f64 {
        let fac = err.powf(self.exponent) / err_old.powf(self.beta) / self.safety;
        h / fac.clamp(1.0 / self.fac_max, 1.0 / self.fac_min)
    }

    /// The step after a rejected step h with error norm `err` (> 1): h · safety ·
    /// err^−exponent, never below fac_min · h.
    pub(super) fn rejected(&self, h: f64, err: f64) -> f64 {
        // err > 1, so the divisor is at least 1/safety > 1: h always shrinks.
        h / (err.powf(self.exponent) / self.safety).min(1.0 / self.fac_min)
    }
}

/// An embedded explicit Runge–Kutta pair with first-same-as-last use of f(t + h, y₁): what
/// the driver needs of it. The pair keeps the stages of its last attempt.
pub(super) trait Pair {
    /// The method's name in error messages ("DOPRI5").
    const NAME: &'static str;
    /// Its step-size controller.
    const CONTROL: Control;

    /// One attempted step of size h (s) from (t, y), k1 = f(t, y). `None` if a stage
    /// state is not finite.
    #[allow(clippy::too_many_arguments)]
    fn attempt<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: State,
        k1: State,
        h: f64,
        options: &Dopri5Options,
        stats: &mut Stats,
    ) -> Result<Option<Trial>>;

    /// After the last attempt (from (t, y), size h, solution y1) was accepted:
    /// f(t + h, y1), the next step's first stage, and the step's dense output. `None` if a
    /// stage state of the dense output is not finite (the step is then rejected).
    fn accept<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: State,
        y1: State,
        h: f64,
        stats: &mut Stats,
    ) -> Result<Option<(State, Dense)>>;
}

/// Integrates `sys` from `(t0, y0)` to `t_end` (s) with the pair `P`, reporting every
/// accepted (possibly event-truncated) step and every event to `observer`. The errors are
/// those documented at [`Dopri5::integrate`](super::Dopri5::integrate).
#[allow(clippy::too_many_arguments)]
pub(super) fn integrate<P, S, F>(
    pair: &mut P,
    events: &mut EventScratch,
    o: &Dopri5Options,
    sys: &mut S,
    t0: f64,
    y0: State,
    t_end: f64,
    mut observer: F,
) -> Result<Outcome>
where
    P: Pair,
    S: OdeSystem + ?Sized,
    F: FnMut(Report<'_>),
{
    check_span(t0, y0, t_end)?;
    let control = &P::CONTROL;
    let mut stats = Stats::default();
    let (mut t, mut y) = (t0, y0);
    events.start(sys, t, y, None, &mut stats)?;
    let mut k1 = derivative(sys, t, y, &mut stats)?;
    if t_end == t0 {
        return Ok(Outcome::end_time(t, y, stats));
    }
    let mut h = match o.initial_step {
        Some(h) => h,
        None => o.hairer_initial_step(sys, t, y, k1, t_end, control.order, &mut stats)?,
    };
    let mut err_old: f64 = 1e-4;
    let mut rejected_last = false;
    while t < t_end {
        let t1;
        (h, t1) = o.next_step(t, y, t_end, h, &stats)?;
        let trial = match pair.attempt(sys, t, y, k1, h, o, &mut stats)? {
            Some(Trial { err, .. }) if err > 1.0 => {
                stats.rejected += 1;
                rejected_last = true;
                h = control.rejected(h, err);
                continue;
            }
            trial => trial,
        };
        let accepted = match trial {
            Some(trial) => pair
                .accept(sys, t, y, trial.y1, h, &mut stats)?
                .map(|(f1, dense)| (trial, f1, dense)),
            None => None,
        };
        let Some((Trial { y1, err }, f1, dense)) = accepted else {
            // A stage state overflowed: shrink as hard as the controller allows.
            stats.rejected += 1;
            rejected_last = true;
            h *= control.fac_min;
            continue;
        };
        let mut h_new = control.accepted(h, err, err_old);
        if rejected_last {
            h_new = h_new.min(h);
        }
        err_old = err.max(1e-4);
        rejected_last = false;
        let view = StepView {
            t0: t,
            t1,
            y0: y,
            y1,
            h,
            dense,
        };
        match events.check(sys, &view, o.event_tolerance, &mut stats)? {
            None => {
                stats.accepted += 1;
                observer(Report::Step(&view));
                (t, y, k1) = (t1, y1, f1);
            }
            Some(located) => {
                let record = dispatch(sys, located, &view, &mut observer, &mut stats)?;
                if record.action == EventAction::Stop {
                    return Ok(Outcome::stopped(&record, stats));
                }
                (t, y) = (record.t, record.after);
                k1 = derivative(sys, t, y, &mut stats)?;
                if let EventAction::Reset(_) = record.action {
                    // A mapped state (an impact) starts a new regime whose derivatives
                    // the step size settled on before says nothing about: restart from
                    // the starting-step estimate, as at t0, never above the step the
                    // controller had chosen.
                    let fresh =
                        o.hairer_initial_step(sys, t, y, k1, t_end, control.order, &mut stats)?;
                    h_new = h_new.min(fresh);
                }
                events.start(sys, t, y, Some(record.index), &mut stats)?;
            }
        }
        h = h_new;
    }
    Ok(Outcome::end_time(t, y, stats))
}
