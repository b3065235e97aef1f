//! The adaptive Dormand–Prince 8(5,3) method with 7th-order dense output (Hairer's DOP853).

use super::embedded::{self, Control, Pair, Trial};
use super::events::EventScratch;
use super::{
    derivative, is_finite_state, Dense, Dopri5Options, OdeSystem, Outcome, Report, State, Stats,
};
#[cfg(doc)]
use super::{Dopri5, EventAction};
#[cfg(doc)]
use crate::Error;
use crate::Result;

mod tableau;

use tableau::{B, BHH, C14, C15, C16, DENSE, ER, ROWS, ROWS_DENSE};

/// Stages kept per step: the twelve of the step, f(t + h, y₁), and the three of the dense
/// output.
const STAGES: usize = 16;

/// Adaptive explicit Runge–Kutta method of order 8 (Dormand & Prince 1980, as in Hairer,
/// Nørsett & Wanner, *Solving ODEs I*, 2nd ed., §II.10, and their code `dop853.f`):
/// twelve stages, the 8th-order solution propagated, an error estimate combining an
/// embedded 5th- and 3rd-order solution, FSAL, and a 7th-order continuous extension from
/// three more stages; events are located on that dense output.
///
/// Costs: an accepted step takes 15 derivative evaluations (11 stages, f at the new point,
/// which is the next step's first stage, and 3 for the dense output), a rejected one 11.
/// It pays at tight tolerances on smooth solutions, where its steps grow long enough; at
/// looser ones [`Dopri5`]'s cheaper steps win (`docs/performance.md`, "DOP853").
///
/// **Error norm** (Hairer's): with e₅ and e₃ the differences between the 8th-order
/// solution and the embedded 5th- and 3rd-order ones (per unit step) and
/// skᵢ = atolᵢ + rtol · max(|yᵢ|, |yᵢ,new|),
///
/// err = |h| · E₅² / √(n (E₅² + 0.01 E₃²)),   Eₖ² = Σᵢ (eₖ,ᵢ / skᵢ)²,  n = 2,
///
/// which is O(h⁸) as h → 0 (the 5th-order estimate, scaled by its ratio to the 3rd-order
/// one); a step is accepted when err ≤ 1.
///
/// **Step control**: h_new = h · 0.9 · err^(−1/8), limited to [1/3, 6] · h and never above h
/// right after a rejection; a rejected step shrinks by 0.9 · err^(−1/8), at most by 3.
/// The starting step is Hairer's `hinit` for order 8 when not given; after an
/// [`EventAction::Reset`] the step restarts from that estimate, as for [`Dopri5`].
///
/// The options are [`Dopri5Options`] (the same seven settings with the same defaults).
///
/// # Example
/// ```
/// use linkdyn::integrate::{Dop853, Dopri5Options, OdeSystem, State};
///
/// /// Harmonic oscillator θ̈ = −θ (ω = 1 rad/s).
/// struct Oscillator;
/// impl OdeSystem for Oscillator {
///     fn derivative(&mut self, _t: f64, y: State) -> linkdyn::Result<State> {
///         Ok([y[1], -y[0]])
///     }
/// }
/// let options = Dopri5Options { rtol: 1e-12, atol: [1e-14; 2], ..Default::default() };
/// let out = Dop853::new(options)?.integrate(&mut Oscillator, 0.0, [1.0, 0.0], 10.0, |_| {})?;
/// assert!((out.y[0] - 10.0_f64.cos()).abs() < 1e-11);
/// # Ok::<(), linkdyn::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct Dop853 {
    options: Dopri5Options,
    events: EventScratch,
    stages: Stages<2>,
}

/// The stages of the last attempted step: k₁ … k₁₂, then (after acceptance) k₁₃ =
/// f(t + h, y₁) and the dense output's k₁₄ … k₁₆. Generic over the dimension so the unit
/// tests can run the method on Hairer's four-dimensional test problems.
#[derive(Debug, Clone)]
struct Stages<const N: usize> {
    k: [[f64; N]; STAGES],
}

impl<const N: usize> Default for Stages<N> {
    fn default() -> Self {
        Stages {
            k: [[0.0; N]; STAGES],
        }
    }
}

impl Dop853 {
    /// A DOP853 integrator with these options.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] as [`Dopri5::new`]: `rtol` negative or not finite, an
    /// `atol` component not finite and > 0, `initial_step` given but not finite and > 0,
    /// `max_step` not > 0 (∞ allowed), `min_step_relative` negative or not finite, or
    /// `event_tolerance` not finite and > 0.
    pub fn new(options: Dopri5Options) -> Result<Dop853> {
        options.check(Stages::<2>::NAME)?;
        Ok(Dop853 {
            options,
            events: EventScratch::default(),
            stages: Stages::default(),
        })
    }

    /// The options this integrator was built with.
    pub fn options(&self) -> &Dopri5Options {
        &self.options
    }

    /// Integrates `sys` from `(t0, y0)` to `t_end` (s) with adaptive steps, reporting every
    /// accepted (possibly event-truncated) step and every event to `observer`.
    ///
    /// # Errors
    /// As [`Dopri5::integrate`]:
    /// - [`Error::InvalidParameter`] if a time or the initial state is not finite, or
    ///   `t_end < t0`;
    /// - [`Error::StepSizeUnderflow`] when the controller asks for a step below
    ///   `min_step_relative` · max(|t|, 1 s) while more than that is left to `t_end`;
    /// - [`Error::TooManySteps`] when `max_steps` steps did not reach `t_end`;
    /// - [`Error::NonFinite`] if a derivative, an event function or a reset state is NaN
    ///   or infinite (a non-finite *stage state* only rejects the step);
    /// - any error of the system, unchanged.
    ///
    /// # Example
    /// Exponential decay y′ = −2y against the exact solution:
    /// ```
    /// use linkdyn::integrate::{Dop853, Dopri5Options, OdeSystem, State};
    ///
    /// struct Decay;
    /// impl OdeSystem for Decay {
    ///     fn derivative(&mut self, _t: f64, y: State) -> linkdyn::Result<State> {
    ///         Ok([-2.0 * y[0], -2.0 * y[1]])
    ///     }
    /// }
    /// let options = Dopri5Options { rtol: 1e-10, ..Default::default() };
    /// let out = Dop853::new(options)?.integrate(&mut Decay, 0.0, [1.0, 2.0], 3.0, |_| {})?;
    /// assert_eq!(out.t, 3.0);
    /// assert!((out.y[0] / (-6.0_f64).exp() - 1.0).abs() < 1e-9);
    /// # Ok::<(), linkdyn::Error>(())
    /// ```
    pub fn integrate<S, F>(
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
        embedded::integrate(
            &mut self.stages,
            &mut self.events,
            &self.options,
            sys,
            t0,
            y0,
            t_end,
            observer,
        )
    }
}

/// y + h Σⱼ aⱼ kⱼ over the (index, weight) pairs `row`.
fn combine<const N: usize>(
    y: &[f64; N],
    h: f64,
    row: &[(usize, f64)],
    k: &[[f64; N]; STAGES],
) -> [f64; N] {
    std::array::from_fn(|i| y[i] + h * weighted(row, k, i))
}

/// Σⱼ wⱼ kⱼ,ᵢ over the (index, weight) pairs `w`.
fn weighted<const N: usize>(w: &[(usize, f64)], k: &[[f64; N]; STAGES], i: usize) -> f64 {
    w.iter().map(|&(j, a)| a * k[j][i]).sum()
}

impl<const N: usize> Stages<N> {
    /// Stages k₂ … k₁₂ of a step of size h from (t, y) (k₁ already in place) and the
    /// 8th-order solution; `None` as soon as `f` returns `None` (a stage state that is not
    /// finite).
    fn step<F>(&mut self, f: &mut F, t: f64, y: &[f64; N], h: f64) -> Result<Option<[f64; N]>>
    where
        F: FnMut(f64, [f64; N]) -> Result<Option<[f64; N]>>,
    {
        for (s, &(c, row)) in ROWS.iter().enumerate() {
            let yc = combine(y, h, row, &self.k);
            match f(t + c * h, yc)? {
                Some(k) => self.k[s + 1] = k,
                None => return Ok(None),
            }
        }
        Ok(Some(combine(y, h, &B, &self.k)))
    }

    /// Hairer's error norm of the last step (see [`Dop853`]); +∞ when it cannot be formed.
    fn error_norm(&self, y: &[f64; N], y1: &[f64; N], h: f64, atol: &[f64; N], rtol: f64) -> f64 {
        let (mut err5, mut err3) = (0.0, 0.0);
        for i in 0..N {
            let sk = atol[i] + rtol * y[i].abs().max(y1[i].abs());
            let e3 = weighted(&B, &self.k, i) - weighted(&BHH, &self.k, i);
            err3 += (e3 / sk).powi(2);
            err5 += (weighted(&ER, &self.k, i) / sk).powi(2);
        }
        let deno = err5 + 0.01 * err3;
        let deno = if deno > 0.0 { deno } else { 1.0 };
        let err = h.abs() * err5 * (1.0 / (N as f64 * deno)).sqrt();
        if err.is_finite() {
            err
        } else {
            f64::INFINITY
        }
    }

    /// The three extra stages k₁₄ … k₁₆ (k₁₃ = f(t + h, y₁) already in place); `None` as
    /// `step`.
    fn dense_stages<F>(&mut self, f: &mut F, t: f64, y: &[f64; N], h: f64) -> Result<Option<()>>
    where
        F: FnMut(f64, [f64; N]) -> Result<Option<[f64; N]>>,
    {
        for (s, (c, row)) in [C14, C15, C16].into_iter().zip(ROWS_DENSE).enumerate() {
            let yc = combine(y, h, row, &self.k);
            match f(t + c * h, yc)? {
                Some(k) => self.k[13 + s] = k,
                None => return Ok(None),
            }
        }
        Ok(Some(()))
    }

    /// The coefficients r₁ … r₈ of the continuous extension (Hairer's `cont`), evaluated
    /// by [`contd8`].
    fn dense(&self, y: &[f64; N], y1: &[f64; N], h: f64) -> [[f64; N]; 8] {
        let mut r = [[0.0; N]; 8];
        for i in 0..N {
            let dy = y1[i] - y[i];
            let bspl = h * self.k[0][i] - dy;
            r[0][i] = y[i];
            r[1][i] = dy;
            r[2][i] = bspl;
            r[3][i] = dy - h * self.k[12][i] - bspl;
            for (rj, d) in r[4..].iter_mut().zip(&DENSE) {
                rj[i] = h * weighted(d, &self.k, i);
            }
        }
        r
    }
}

/// Hairer's `contd8`: the dense output at s = (t − t₀)/h from the coefficients r.
pub(super) fn contd8<const N: usize>(r: &[[f64; N]; 8], s: f64) -> [f64; N] {
    let s1 = 1.0 - s;
    std::array::from_fn(|i| {
        let tail = r[4][i] + s * (r[5][i] + s1 * (r[6][i] + s * r[7][i]));
        r[0][i] + s * (r[1][i] + s1 * (r[2][i] + s * (r[3][i] + s1 * tail)))
    })
}

/// The derivative of `sys` as a stage function: `None` for a stage state that is not
/// finite, an error for a derivative that is not.
fn stage<'a, S: OdeSystem + ?Sized>(
    sys: &'a mut S,
    stats: &'a mut Stats,
) -> impl FnMut(f64, State) -> Result<Option<State>> + 'a {
    move |t, y| {
        if is_finite_state(&y) {
            derivative(sys, t, y, stats).map(Some)
        } else {
            Ok(None)
        }
    }
}

impl Pair for Stages<2> {
    const NAME: &'static str = "DOP853";
    const CONTROL: Control = Control {
        order: 8,
        exponent: 1.0 / 8.0,
        beta: 0.0,
        safety: 0.9,
        fac_min: 0.333,
        fac_max: 6.0,
    };

    fn attempt<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: State,
        k1: State,
        h: f64,
        options: &Dopri5Options,
        stats: &mut Stats,
    ) -> Result<Option<Trial>> {
        self.k[0] = k1;
        let Some(y1) = self.step(&mut stage(sys, stats), t, &y, h)? else {
            return Ok(None);
        };
        let err = self.error_norm(&y, &y1, h, &options.atol, options.rtol);
        Ok(Some(Trial { y1, err }))
    }

    fn accept<S: OdeSystem + ?Sized>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: State,
        y1: State,
        h: f64,
        stats: &mut Stats,
    ) -> Result<Option<(State, Dense)>> {
        self.k[12] = derivative(sys, t + h, y1, stats)?;
        if self
            .dense_stages(&mut stage(sys, stats), t, &y, h)?
            .is_none()
        {
            return Ok(None);
        }
        Ok(Some((self.k[12], Dense::Dop853(self.dense(&y, &y1, h)))))
    }
}

#[cfg(test)]
mod tests;
