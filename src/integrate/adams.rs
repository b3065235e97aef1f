//! Variable-step, variable-order Adams–Bashforth–Moulton in PECE mode.
//!
//! The formulas are not taken from tables: every step integrates the polynomial that
//! interpolates the stored derivatives at the actual (unequal) past step ends, so any
//! sequence of step sizes is exact for polynomials of the order in use. The past
//! derivatives are kept as Newton divided differences anchored at the newest point,
//! updated in O(k) per step; see `docs/theory.md`, "The Adams integrator".

use super::events::{dispatch, EventScratch};
use super::{
    check_span, derivative, is_finite_state, AdaptiveOptions, Dense, EventAction, OdeSystem,
    Outcome, Report, State, Stats, StepView,
};
use crate::{Error, Result};

/// Highest order of the Adams–Bashforth predictor (the corrector is one order higher).
const MAX_ORDER: usize = Adams::MAX_ORDER;

/// Slots for divided differences and polynomial coefficients: the corrector and the
/// order-raising estimate reach index `MAX_ORDER + 1`.
const SLOTS: usize = MAX_ORDER + 2;

/// The corrector polynomial of one step as dense output: y(t0 + s·h) =
/// y0 + h Σⱼ `g[j]` ∫₀ˢ ωⱼ, ωⱼ(v) = Π_{i<j} (v − `nodes[i]`), over the first `terms`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct NewtonDense {
    nodes: [f64; MAX_ORDER],
    g: [State; MAX_ORDER + 1],
    terms: usize,
}

impl NewtonDense {
    /// No terms yet: a buffer for [`Adams::attempt`] to fill.
    const EMPTY: NewtonDense = NewtonDense {
        nodes: [0.0; MAX_ORDER],
        g: [[0.0; 2]; MAX_ORDER + 1],
        terms: 0,
    };

    /// y(t0 + s·h) − y0, for s in [0, 1]: the moments ∫₀ˢ v^q ωⱼ(v) dv by the recurrence
    /// of `Adams::attempt`, from s^(q+1)/(q + 1).
    pub(super) fn increment(&self, s: f64, h: f64) -> State {
        let n = self.terms;
        let mut moments = [0.0; MAX_ORDER + 1];
        let mut power = s;
        for (m, r) in moments[..n].iter_mut().zip(&RECIPROCALS) {
            *m = power * r;
            power *= s;
        }
        let mut sum = [self.g[0][0] * moments[0], self.g[0][1] * moments[0]];
        for j in 1..n {
            let sj = self.nodes[j - 1];
            for q in 0..n - j {
                moments[q] = moments[q + 1] - sj * moments[q];
            }
            sum[0] += self.g[j][0] * moments[0];
            sum[1] += self.g[j][1] * moments[0];
        }
        [h * sum[0], h * sum[1]]
    }

    /// The corrector's derivative polynomial Σⱼ `g[j]` ωⱼ(s) at s (nested evaluation).
    fn rate(&self, s: f64) -> State {
        let n = self.terms;
        let mut p = self.g[n - 1];
        for j in (0..n - 1).rev() {
            let d = s - self.nodes[j];
            p = [self.g[j][0] + d * p[0], self.g[j][1] + d * p[1]];
        }
        p
    }
}

/// Safety factor of the step-size controller. The error of a high-order step grows
/// steeply with h, so 0.9 (DOPRI5's) rejects one step in five on the four-bar bench and
/// 0.8 one in twenty-five, at the same evaluation count.
const SAFETY: f64 = 0.8;
/// Largest ratio h_new / h after an accepted step.
const GROW_MAX: f64 = 2.0;
/// Smallest ratio h_new / h after an accepted step.
const SHRINK_MAX_ACCEPTED: f64 = 0.5;
/// Smallest ratio h_new / h after a rejected step.
const SHRINK_MAX_REJECTED: f64 = 0.2;
/// A `Continue` event at less than this fraction of a step from the step start restarts
/// the history rather than adding a node that close to the last one.
const CONTINUE_MIN_FRACTION: f64 = 1e-3;
/// Target error norm of the first (order-1) step: a fraction of the tolerance, so the
/// start phase does not begin with a rejection.
const FIRST_STEP_ERROR: f64 = 0.01;

/// Options of [`Adams`]: the settings every adaptive integrator shares, once, and the
/// highest order.
///
/// # Example
/// ```
/// use linkdyn::integrate::{AdamsOptions, AdaptiveOptions};
/// let options = AdamsOptions {
///     adaptive: AdaptiveOptions { rtol: 1e-11, ..Default::default() },
///     max_order: 8,
/// };
/// let tight = AdaptiveOptions { rtol: 1e-11, ..Default::default() };
/// assert_eq!(options, AdamsOptions::new(tight, 8));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdamsOptions {
    /// Tolerances and step guards, as for [`Dopri5`](super::Dopri5). Default
    /// [`AdaptiveOptions::default`] (rtol 1e-9, atol 1e-12 rad and rad/s, no step bound).
    pub adaptive: AdaptiveOptions,
    /// Highest predictor order used, dimensionless, 1 ..= [`Adams::MAX_ORDER`]. Default
    /// [`Adams::MAX_ORDER`] (12).
    pub max_order: usize,
}

impl Default for AdamsOptions {
    fn default() -> Self {
        AdamsOptions::new(AdaptiveOptions::default(), MAX_ORDER)
    }
}

impl AdamsOptions {
    /// The shared settings `adaptive` with the highest predictor order `max_order`.
    pub fn new(adaptive: AdaptiveOptions, max_order: usize) -> Self {
        AdamsOptions {
            adaptive,
            max_order,
        }
    }
}

/// Adaptive Adams–Bashforth–Moulton multistep method of variable step and order
/// (1 to [`Adams::MAX_ORDER`]) in PECE mode, with dense output and event location.
///
/// Each step of order k from tₙ with size h:
/// - **P**: the Adams–Bashforth predictor integrates, over [tₙ, tₙ + h], the polynomial
///   through the derivatives at the last k step ends (order k);
/// - **E**: one derivative evaluation at the predicted state;
/// - **C**: the Adams–Moulton corrector adds that point to the polynomial (order k + 1,
///   local extrapolation); the difference corrector − predictor is the error estimate;
/// - **E**: one derivative evaluation at the corrected state, stored for the next steps.
///
/// So an accepted step costs two evaluations and a rejected one one, whatever the order
/// (DOPRI5 spends six or seven). At tight tolerances on smooth problems the order climbs
/// to 8–12; how long the steps get then depends on how fast the solution's derivatives
/// grow with their order: on the four-bar and the walking machine they stay near 1 ms at
/// any order, as DOPRI5's do, so the gain is in evaluations per step (see
/// `docs/performance.md`). The step ends' times may be anywhere: the coefficients are
/// recomputed every step from the actual nodes (variable-coefficient form), not taken
/// from a fixed-step table.
///
/// **Error norm** as [`Dopri5`](super::Dopri5): err = √(½ Σᵢ (eᵢ / skᵢ)²),
/// skᵢ = atolᵢ + rtol · max(|yᵢ|, |yᵢ,new|), accepted when err ≤ 1. The same norm of the
/// terms the orders k − 1 and k + 1 would add chooses the next order: the one allowing the
/// longest step h · 0.8 · err^(−1/(order+1)), the ratio kept within [0.5, 2] (a rejected
/// step shrinks by at most 5 and may drop one order).
///
/// **Start and restart** (at t0, after a [`EventAction::Reset`], and after a
/// [`EventAction::Continue`] whose handler changed the derivative): order 1, a first step
/// from one probe evaluation, then a start phase that raises the order by one and at
/// most doubles the step per step until a lower order would do as well. After a
/// `Continue` where the derivative f(t_event, y) agrees with the step's derivative
/// polynomial (to within the tolerance over one step, ‖h·Δf‖ ≤ 1 in the error norm),
/// and the event is at least 10⁻³ of a step from its start, the event point simply
/// joins the history and the run goes on at its order: 1.5 evaluations per event for a
/// clock event every 5 ms, against ≈ 22 for a restart (`tests/adams.rs`). Frequent
/// resets therefore cost more than with a one-step method: on the walking machine (a
/// touch-down every 56 ms) a good share of the steps are spent climbing back.
///
/// **Dense output**: the corrector polynomial itself (degree k + 1), as accurate as the
/// step; events are located on it as for the other integrators.
#[derive(Debug, Clone)]
pub struct Adams {
    options: AdamsOptions,
    events: EventScratch,
    history: History,
}

/// The past derivatives: step-end times x₀ (newest), x₁, … and the divided differences
/// `e[j] = f[x₀, …, xⱼ]` (per component) anchored at the newest.
#[derive(Debug, Clone)]
struct History {
    len: usize,
    t: [f64; SLOTS],
    e: [State; SLOTS],
}

impl History {
    fn new() -> Self {
        History {
            len: 0,
            t: [0.0; SLOTS],
            e: [[0.0; 2]; SLOTS],
        }
    }

    /// Forgets everything but the point (t, f).
    fn restart(&mut self, t: f64, f: State) {
        self.len = 1;
        self.t[0] = t;
        self.e[0] = f;
    }

    /// 1/(t_new − xⱼ) for the `n` newest points (n ≤ len), the divided differences'
    /// denominators for a new point at t_new.
    fn inverse_gaps(&self, t_new: f64, n: usize) -> [f64; SLOTS] {
        let mut inv_d = [0.0; SLOTS];
        for (inv, &x) in inv_d[..n].iter_mut().zip(&self.t) {
            *inv = 1.0 / (t_new - x);
        }
        inv_d
    }

    /// Makes (t_new, f) the newest point: `e[j]` ← f[t_new, x₀, …, x_{j−1}] for
    /// j ≤ `upto` (≤ len), with `inv_d[j]` = 1/(t_new − xⱼ); keeps `upto` + 1 points.
    fn push(&mut self, t_new: f64, f: State, inv_d: &[f64; SLOTS], upto: usize) {
        let mut carry = f;
        for (e, inv) in self.e[..upto].iter_mut().zip(inv_d) {
            let old = *e;
            *e = carry;
            carry = [(carry[0] - old[0]) * inv, (carry[1] - old[1]) * inv];
        }
        self.e[upto] = carry;
        self.t.copy_within(0..upto, 1);
        self.t[0] = t_new;
        self.len = upto + 1;
    }
}

/// The nodes sⱼ = (xⱼ − x₀)/h of the first `top` history times `t` (newest first, so
/// s₀ = 0 and the others are negative), into `nodes` (zero beyond), and the integrated
/// Newton basis wⱼ = ∫₀¹ ωⱼ(s) ds, ωⱼ(s) = Π_{i<j} (s − sᵢ), for j ≤ `top`
/// (≤ [`MAX_ORDER`] + 1).
///
/// With the moments Mⱼ(q) = ∫₀¹ s^q ωⱼ(s) ds: M₀(q) = 1/(q + 1) and, since
/// ω_{j+1}(s) = (s − sⱼ) ωⱼ(s), M_{j+1}(q) = Mⱼ(q + 1) − sⱼ Mⱼ(q); wⱼ = Mⱼ(0). With the
/// past nodes at or behind 0 every term is ≥ 0, so the recurrence only adds.
fn integrated_basis(
    t: &[f64; SLOTS],
    h: f64,
    top: usize,
    nodes: &mut [f64; MAX_ORDER],
) -> [f64; SLOTS] {
    // One straight-line body per `top`, so that each pass updates exactly the moments the
    // later passes read, in registers.
    match top {
        0 => basis_of::<0>(t, h, nodes),
        1 => basis_of::<1>(t, h, nodes),
        2 => basis_of::<2>(t, h, nodes),
        3 => basis_of::<3>(t, h, nodes),
        4 => basis_of::<4>(t, h, nodes),
        5 => basis_of::<5>(t, h, nodes),
        6 => basis_of::<6>(t, h, nodes),
        7 => basis_of::<7>(t, h, nodes),
        8 => basis_of::<8>(t, h, nodes),
        9 => basis_of::<9>(t, h, nodes),
        10 => basis_of::<10>(t, h, nodes),
        11 => basis_of::<11>(t, h, nodes),
        12 => basis_of::<12>(t, h, nodes),
        _ => basis_of::<{ MAX_ORDER + 1 }>(t, h, nodes),
    }
}

/// [`integrated_basis`] for `TOP` (≤ `MAX_ORDER` + 1) known when compiled.
#[inline(always)]
fn basis_of<const TOP: usize>(
    t: &[f64; SLOTS],
    h: f64,
    nodes: &mut [f64; MAX_ORDER],
) -> [f64; SLOTS] {
    *nodes = [0.0; MAX_ORDER];
    let mut w = [0.0; SLOTS];
    let mut moments = RECIPROCALS;
    w[0] = 1.0;
    for j in 0..TOP {
        let sj = (t[j] - t[0]) / h;
        if j < MAX_ORDER {
            nodes[j] = sj;
        }
        for q in 0..TOP - j {
            moments[q] = moments[q + 1] - sj * moments[q];
        }
        w[j + 1] = moments[0];
    }
    w
}

/// 1/(m + 1) for m = 0, 1, …: the integrals ∫₀¹ sᵐ ds.
const RECIPROCALS: [f64; SLOTS] = {
    let mut r = [0.0; SLOTS];
    let mut m = 0;
    while m < SLOTS {
        r[m] = 1.0 / (m as f64 + 1.0);
        m += 1;
    }
    r
};

impl Adams {
    /// Highest order of the Adams–Bashforth predictor; the corrector is one order higher.
    pub const MAX_ORDER: usize = 12;

    /// An Adams integrator with these options.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if, of the shared settings `options.adaptive`, `rtol` is
    /// negative or not finite, an `atol` component is not finite and > 0, `initial_step` is
    /// given but not finite and > 0, `max_step` is not > 0 (∞ allowed), `min_step_relative`
    /// is negative or not finite, or `event_tolerance` is not finite and > 0; or if
    /// `max_order` is not in 1 ..= 12.
    ///
    /// # Example
    /// ```
    /// use linkdyn::integrate::{Adams, AdamsOptions};
    /// assert!(Adams::new(AdamsOptions { max_order: 13, ..Default::default() }).is_err());
    /// assert!(Adams::new(AdamsOptions::default()).is_ok());
    /// ```
    pub fn new(options: AdamsOptions) -> Result<Adams> {
        options.adaptive.check("Adams")?;
        if !(1..=MAX_ORDER).contains(&options.max_order) {
            return Err(Error::InvalidParameter {
                item: "Adams max order".into(),
                value: options.max_order as f64,
                reason: "must be in 1 ..= 12",
            });
        }
        Ok(Adams {
            options,
            events: EventScratch::default(),
            history: History::new(),
        })
    }

    /// The options this integrator was built with.
    pub fn options(&self) -> &AdamsOptions {
        &self.options
    }

    /// Integrates `sys` from `(t0, y0)` to `t_end` (s) with adaptive steps and orders,
    /// reporting every accepted (possibly event-truncated) step and every event to
    /// `observer`.
    ///
    /// # Errors
    /// - [`Error::InvalidParameter`] if a time or the initial state is not finite, or
    ///   `t_end < t0`;
    /// - [`Error::StepSizeUnderflow`] when the controller asks for a step below
    ///   `min_step_relative` · max(|t|, 1 s) (a singularity or a finite-time blow-up)
    ///   while more than that is left to `t_end`;
    /// - [`Error::TooManySteps`] when `max_steps` steps did not reach `t_end`;
    /// - [`Error::NonFinite`] if a derivative, an event function or a reset state is NaN
    ///   or infinite (a non-finite *predicted state* only rejects the step);
    /// - any error of the system, unchanged.
    ///
    /// # Example
    /// The harmonic oscillator over ten periods, against cos t:
    /// ```
    /// use linkdyn::integrate::{Adams, AdamsOptions, AdaptiveOptions, OdeSystem, State};
    ///
    /// struct Oscillator;
    /// impl OdeSystem for Oscillator {
    ///     fn derivative(&mut self, _t: f64, y: State) -> linkdyn::Result<State> {
    ///         Ok([y[1], -y[0]])
    ///     }
    /// }
    /// let t_end = 20.0 * std::f64::consts::PI;
    /// let options = AdamsOptions {
    ///     adaptive: AdaptiveOptions { rtol: 1e-10, ..Default::default() },
    ///     ..Default::default()
    /// };
    /// let out = Adams::new(options)?.integrate(&mut Oscillator, 0.0, [1.0, 0.0], t_end, |_| {})?;
    /// assert!((out.y[0] - 1.0).abs() < 1e-8 && out.y[1].abs() < 1e-8);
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
        let (o, max_order) = (self.options.adaptive, self.options.max_order);
        let mut stats = Stats::default();
        let (mut t, mut y) = (t0, y0);
        self.events.start(sys, t, y, None, &mut stats)?;
        let f0 = derivative(sys, t, y, &mut stats)?;
        if t_end == t0 {
            return Ok(Outcome::end_time(t, y, stats));
        }
        self.history.restart(t, f0);
        let mut h = match o.initial_step {
            Some(h) => h,
            None => self.initial_step(sys, t, y, f0, t_end, &mut stats)?,
        };
        let mut order = 1;
        let mut starting = true;
        let mut dense = NewtonDense::EMPTY;
        let mut inv_d = [0.0; SLOTS];
        while t < t_end {
            let t1;
            (h, t1) = o.next_step(t, y, t_end, h, &stats)?;
            let step = self.attempt(sys, (y, t1, h, order), &mut dense, &mut inv_d, &mut stats)?;
            let step = match step {
                Some(s) if s.err[1] <= 1.0 => s,
                rejected => {
                    // Rejected, or a state overflowed: shrink, perhaps lower the order.
                    stats.rejected += 1;
                    starting = false;
                    let shrink = match rejected {
                        None => SHRINK_MAX_REJECTED,
                        Some(s) => {
                            let (k, r) = s.best_order(order, false);
                            order = k;
                            r.clamp(SHRINK_MAX_REJECTED, SAFETY)
                        }
                    };
                    h *= shrink;
                    continue;
                }
            };
            let view = StepView {
                t0: t,
                t1,
                y0: y,
                y1: step.y1,
                h,
                dense: Dense::Adams(dense),
            };
            match self
                .events
                .check(sys, &view, o.event_tolerance, &mut stats)?
            {
                None => {
                    let can_raise = order < max_order;
                    let (k, ratio) =
                        if starting && can_raise && (order == 1 || step.err[0] > step.err[1]) {
                            // Start phase: a lower order would not do as well, so go up.
                            (order + 1, step.ratio(order))
                        } else {
                            starting = false;
                            step.best_order(order, can_raise)
                        };
                    order = k;
                    h *= ratio.clamp(SHRINK_MAX_ACCEPTED, GROW_MAX);
                    // Keep what the next step (and its order-raising estimate) can use.
                    let f1 = derivative(sys, t1, step.y1, &mut stats)?;
                    let upto = self.history.len.min(order + 1).min(step.n_inv);
                    self.history.push(t1, f1, &inv_d, upto);
                    stats.accepted += 1;
                    observer(Report::Step(&view));
                    (t, y) = (t1, step.y1);
                }
                Some(located) => {
                    let record = dispatch(sys, located, &view, &mut observer, &mut stats)?;
                    if record.action == EventAction::Stop {
                        return Ok(Outcome::stopped(&record, stats));
                    }
                    let t_step = t;
                    (t, y) = (record.t, record.after);
                    let f = derivative(sys, t, y, &mut stats)?;
                    if record.action == EventAction::Continue
                        && self.continues(t_step, h, &dense, t, y, f)
                    {
                        // The same model on: the truncated step is a shorter step, and the
                        // event time a new history point.
                        let upto = self.history.len.min(order + 1).min(MAX_ORDER);
                        let inv_d = self.history.inverse_gaps(t, upto);
                        self.history.push(t, f, &inv_d, upto);
                    } else {
                        // A reset state, or a handler that switched the model: the stored
                        // derivatives belong to the old regime, so start afresh at order 1.
                        self.history.restart(t, f);
                        let fresh = match o.initial_step {
                            Some(h0) => h0,
                            None => self.initial_step(sys, t, y, f, t_end, &mut stats)?,
                        };
                        h = fresh.min(h);
                        order = 1;
                        starting = true;
                    }
                    self.events
                        .start(sys, t, y, Some(record.index), &mut stats)?;
                }
            }
        }
        Ok(Outcome::end_time(t, y, stats))
    }

    /// One PEC step of order `order` and size h from the newest history point (state y) to
    /// t1, its dense output into `dense` and 1/(t1 − xⱼ) into `inv_d` (the caller's, so
    /// that neither is copied on the way out). `None` if the predicted or corrected state
    /// is not finite.
    ///
    /// With s = (t − tₙ)/h and the past nodes sⱼ = (xⱼ − tₙ)/h, the Newton basis
    /// ωⱼ(s) = Π_{i<j} (s − sᵢ) integrates to wⱼ = ∫₀¹ ωⱼ; with Gⱼ = hʲ f[x₀, …, xⱼ] the
    /// predictor is y + h Σ_{j<k} Gⱼ wⱼ, and the corrector adds h Ĝₖ wₖ, Ĝₖ the same
    /// coefficient with the new point (t1, f(t1, y_pred)) in place of xₖ.
    fn attempt<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        (y, t1, h, order): (State, f64, f64, usize),
        dense: &mut NewtonDense,
        inv_d: &mut [f64; SLOTS],
        stats: &mut Stats,
    ) -> Result<Option<Attempt>> {
        let hist = &self.history;
        let k = order;
        // The order-raising estimate needs one past point more than the step uses.
        let top = if hist.len > k && k < self.options.max_order {
            k + 1
        } else {
            k
        };
        let w = integrated_basis(&hist.t, h, top, &mut dense.nodes);
        // Predictor, its terms Gⱼ = hʲ f[x₀, …, xⱼ] kept as the dense output's first k.
        let g = &mut dense.g;
        *g = [[0.0; 2]; MAX_ORDER + 1];
        let mut sum = [0.0; 2];
        let mut hk = 1.0;
        for j in 0..k {
            g[j] = [hist.e[j][0] * hk, hist.e[j][1] * hk];
            sum[0] += g[j][0] * w[j];
            sum[1] += g[j][1] * w[j];
            hk *= h;
        }
        let predicted = [y[0] + h * sum[0], y[1] + h * sum[1]];
        if !is_finite_state(&predicted) {
            return Ok(None);
        }
        let fp = derivative(sys, t1, predicted, stats)?;
        // Divided differences with the new point: ĝⱼ = f[t1, x₀, …, x_{j−1}].
        let n_inv = hist.len.min(k + 2).min(MAX_ORDER);
        *inv_d = hist.inverse_gaps(t1, n_inv);
        let mut ext = [fp; 3]; // ĝ_{k−1}, ĝₖ, ĝ_{k+1}
        let mut carry = fp;
        let next = |j: usize, carry: State| -> State {
            let (inv, e) = (inv_d[j - 1], hist.e[j - 1]);
            [(carry[0] - e[0]) * inv, (carry[1] - e[1]) * inv]
        };
        // ĝ₁ … ĝ_{k−2} are only on the way; from ĝ_{k−1} (ĝ₀ = fp when k = 1) they are
        // kept, up to ĝ_top (top ≤ k + 1).
        let kept = k.saturating_sub(1).max(1);
        for j in 1..kept {
            carry = next(j, carry);
        }
        for j in kept..=top {
            carry = next(j, carry);
            ext[j + 1 - k] = carry;
        }
        let term = |which: usize| -> State {
            // hʲ⁺¹ ĝⱼ wⱼ for j = k − 1 + which
            let scale = match which {
                0 => hk, // h · h^(k−1)
                1 => hk * h,
                _ => hk * h * h,
            } * w[k + which - 1];
            [ext[which][0] * scale, ext[which][1] * scale]
        };
        let correction = term(1);
        let y1 = [predicted[0] + correction[0], predicted[1] + correction[1]];
        if !is_finite_state(&y1) {
            return Ok(None);
        }
        let o = &self.options.adaptive;
        let sk = [
            o.atol[0] + o.rtol * y[0].abs().max(y1[0].abs()),
            o.atol[1] + o.rtol * y[1].abs().max(y1[1].abs()),
        ];
        let norm = |e: State| -> f64 {
            let n = (0.5 * ((e[0] / sk[0]).powi(2) + (e[1] / sk[1]).powi(2))).sqrt();
            if n.is_finite() {
                n
            } else {
                f64::INFINITY
            }
        };
        let err = [
            if k >= 2 { norm(term(0)) } else { f64::NAN },
            norm(correction),
            if top > k { norm(term(2)) } else { f64::NAN },
        ];
        // Dense output: the corrector polynomial in Newton form, Ĝₖ last.
        g[k] = [ext[1][0] * hk, ext[1][1] * hk];
        dense.terms = k + 1;
        Ok(Some(Attempt { y1, err, n_inv }))
    }

    /// Whether the integration may go on with its history after a `Continue` event at
    /// (t_event, y) with the derivative f there, in the step of size h from t_step with
    /// dense output `dense`: the event is not too close to the step start (the new
    /// node would amplify round-off), and f is what the step's derivative polynomial
    /// predicts there, to within the tolerance over one step (‖h·Δf‖ ≤ 1 in the error
    /// norm). A handler that switched the model makes the derivative jump and fails it.
    fn continues(
        &self,
        t_step: f64,
        h: f64,
        dense: &NewtonDense,
        t_event: f64,
        y: State,
        f: State,
    ) -> bool {
        let s = (t_event - t_step) / h;
        if !(s >= CONTINUE_MIN_FRACTION) {
            return false;
        }
        let o = &self.options.adaptive;
        let p = dense.rate(s);
        let norm2: f64 = (0..2)
            .map(|i| {
                let sk = o.atol[i] + o.rtol * y[i].abs();
                (h * (f[i] - p[i]) / sk).powi(2)
            })
            .sum();
        0.5 * norm2 <= 1.0
    }

    /// A first step for order 1: one explicit Euler probe estimates ‖y″‖ in the error
    /// norm, and h makes the Euler error ½ h² ‖y″‖ a small fraction of the tolerance.
    fn initial_step<S: OdeSystem + ?Sized>(
        &self,
        sys: &mut S,
        t: f64,
        y: State,
        f0: State,
        t_end: f64,
        stats: &mut Stats,
    ) -> Result<f64> {
        self.options
            .adaptive
            .euler_start(sys, t, y, f0, t_end, stats, |h0, _, diff| {
                let der2 = (0.5 * diff).sqrt() / h0;
                if der2.is_finite() && der2 > 1e-15 {
                    (2.0 * FIRST_STEP_ERROR / der2).sqrt()
                } else {
                    (h0 * 1e-3).max(1e-6)
                }
            })
    }
}

/// Outcome of one attempted step.
struct Attempt {
    y1: State,
    /// Error norms of the terms of orders k − 1, k (the step's estimate) and k + 1; NaN
    /// where not available.
    err: [f64; 3],
    /// How many of the history points the step's 1/(t1 − xⱼ) were taken for (the history
    /// update's denominators).
    n_inv: usize,
}

impl Attempt {
    /// Step ratio h_new / h that order k − 1 + `which` would allow, as its logarithm.
    fn log_ratio_of(&self, which: usize, order: usize) -> f64 {
        let err = self.err[which];
        let p = (order + which) as f64; // error ∝ h^(order − 1 + which + 1)
        if err > 0.0 {
            SAFETY.ln() - err.ln() / p
        } else {
            GROW_MAX.ln()
        }
    }

    /// Step ratio at the current order.
    fn ratio(&self, order: usize) -> f64 {
        self.log_ratio_of(1, order).exp()
    }

    /// The order among k − 1, k and (if allowed and estimated) k + 1 that allows the
    /// longest next step, with that step ratio.
    fn best_order(&self, order: usize, can_raise: bool) -> (usize, f64) {
        let mut best = (order, self.log_ratio_of(1, order));
        if order >= 2 && !self.err[0].is_nan() {
            let r = self.log_ratio_of(0, order);
            if r > best.1 {
                best = (order - 1, r);
            }
        }
        if can_raise && !self.err[2].is_nan() {
            let r = self.log_ratio_of(2, order);
            if r > best.1 {
                best = (order + 1, r);
            }
        }
        (best.0, best.1.exp())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Adams–Bashforth coefficients γⱼ of the backward-difference form, from their
    /// generating function: Σᵢ γᵢ / (j − i + 1) = 1 for every j (Hairer, Nørsett & Wanner
    /// I, §III.1).
    fn adams_bashforth_gammas() -> [f64; MAX_ORDER + 1] {
        let mut g = [0.0; MAX_ORDER + 1];
        for j in 0..=MAX_ORDER {
            g[j] = 1.0 - (0..j).map(|i| g[i] / (j - i + 1) as f64).sum::<f64>();
        }
        g
    }

    /// At equal spacing f[x₀, …, xⱼ] = ∇ʲfₙ / (j! hʲ), so wⱼ / j! must be the classical γⱼ,
    /// at any step size.
    #[test]
    fn integrated_basis_at_unit_spacing_gives_the_adams_bashforth_coefficients() {
        let gammas = adams_bashforth_gammas();
        let table = [1.0, 0.5, 5.0 / 12.0, 3.0 / 8.0, 251.0 / 720.0, 95.0 / 288.0];
        for (g, t) in gammas.iter().zip(table) {
            assert!((g - t).abs() < 1e-15, "{g} vs {t}");
        }
        for h in [1.0, 0.5, 3e-4] {
            let mut t = [0.0; SLOTS];
            for (j, tj) in t.iter_mut().enumerate() {
                *tj = 7.0 - j as f64 * h;
            }
            let mut nodes = [f64::NAN; MAX_ORDER];
            let w = integrated_basis(&t, h, MAX_ORDER, &mut nodes);
            let mut factorial = 1.0;
            for j in 0..=MAX_ORDER {
                if j > 0 {
                    factorial *= j as f64;
                }
                let rel = (w[j] / factorial / gammas[j] - 1.0).abs();
                assert!(
                    rel < 1e-12,
                    "h {h}, j {j}: {} vs {}",
                    w[j] / factorial,
                    gammas[j]
                );
            }
            for (j, s) in nodes.iter().enumerate() {
                assert!((s + j as f64).abs() < 1e-9, "{nodes:?}");
            }
        }
    }

    /// Divided differences f[x₀, …, xⱼ] from scratch (the classical table).
    fn divided_differences(x: &[f64], f: &[f64]) -> Vec<f64> {
        let mut table = f.to_vec();
        let mut out = vec![table[0]];
        for level in 1..x.len() {
            for i in 0..x.len() - level {
                table[i] = (table[i] - table[i + 1]) / (x[i] - x[i + level]);
            }
            out.push(table[0]);
        }
        out
    }

    /// After every push the stored differences are those of the newest points, on unequal
    /// steps; for a cubic the fourth and higher vanish and the third is its leading
    /// coefficient.
    #[test]
    fn history_push_keeps_the_divided_differences_of_the_newest_points() {
        let f = |t: f64| [(0.7 * t).sin() + t, 2.0 * t * t * t - t + 0.5];
        let mut hist = History::new();
        hist.restart(0.0, f(0.0));
        let mut times = vec![0.0];
        let mut t = 0.0;
        for n in 0..30usize {
            t += 0.05 + 0.04 * ((n * 7) % 5) as f64; // uneven steps
            let inv_d = hist.inverse_gaps(t, hist.len);
            let upto = hist.len.min(MAX_ORDER);
            hist.push(t, f(t), &inv_d, upto);
            times.insert(0, t);
            times.truncate(hist.len);
            assert_eq!(&hist.t[..hist.len], &times[..], "n {n}");
            for c in 0..2 {
                let values: Vec<f64> = times.iter().map(|&x| f(x)[c]).collect();
                let dd = divided_differences(&times, &values);
                for (j, d) in dd.iter().enumerate() {
                    let e = hist.e[j][c];
                    assert!(
                        (e - d).abs() <= 1e-9 * d.abs().max(1.0),
                        "n {n} c {c} j {j}: {e} vs {d}"
                    );
                }
                if c == 1 && hist.len > 4 {
                    assert!((hist.e[3][1] - 2.0).abs() < 1e-10, "{}", hist.e[3][1]);
                    assert!(hist.e[4][1].abs() < 1e-9, "{}", hist.e[4][1]);
                }
            }
        }
        assert_eq!(hist.len, MAX_ORDER + 1);
    }

    struct Oscillator;
    impl OdeSystem for Oscillator {
        fn derivative(&mut self, _t: f64, y: State) -> Result<State> {
            Ok([y[1], -y[0]])
        }
    }

    /// One step of every order from an exact history of cos t: the dense output at s = 1 is
    /// the corrected state, its slope at s = 0 the newest derivative, and the step is as
    /// accurate as its order promises.
    #[test]
    fn attempt_dense_output_meets_the_step_ends() {
        let h = 0.05;
        let exact = |t: f64| [t.cos(), -t.sin()];
        for k in 1..=MAX_ORDER {
            let mut a = Adams::new(AdamsOptions::default()).unwrap();
            let t0 = -(k as f64) * h;
            a.history
                .restart(t0, Oscillator.derivative(t0, exact(t0)).unwrap());
            for j in (0..k).rev() {
                let t = -(j as f64) * h;
                let inv_d = a.history.inverse_gaps(t, a.history.len);
                let upto = a.history.len.min(MAX_ORDER);
                a.history
                    .push(t, Oscillator.derivative(t, exact(t)).unwrap(), &inv_d, upto);
            }
            let mut stats = Stats::default();
            let (mut dense, mut inv_d) = (NewtonDense::EMPTY, [0.0; SLOTS]);
            let step = a
                .attempt(
                    &mut Oscillator,
                    (exact(0.0), h, h, k),
                    &mut dense,
                    &mut inv_d,
                    &mut stats,
                )
                .unwrap()
                .unwrap();
            assert_eq!(stats.derivative_evaluations, 1);
            let y0 = exact(0.0);
            let end = dense.increment(1.0, h);
            for i in 0..2 {
                let dy = step.y1[i] - y0[i];
                assert!(
                    (end[i] - dy).abs() < 1e-16,
                    "k {k}: {end:?} vs {:?}",
                    step.y1
                );
            }
            let eps = 1e-7;
            let slope = dense.increment(eps, h);
            let f0 = [y0[1], -y0[0]];
            for i in 0..2 {
                assert!(
                    (slope[i] / (eps * h) - f0[i]).abs() < 1e-6,
                    "k {k}: {slope:?}"
                );
            }
            // local error of the order-(k + 1) corrector: ≈ hᵏ⁺² (plus round-off)
            let ex = exact(h);
            let err = (step.y1[0] - ex[0]).abs().max((step.y1[1] - ex[1]).abs());
            assert!(err < h.powi(k as i32 + 2).max(1e-15), "k {k}: {err:e}");
        }
    }
}
