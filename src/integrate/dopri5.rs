//! The adaptive Dormand–Prince 5(4) method with dense output (Hairer's DOPRI5).

use super::embedded::{self, Control, Pair, Trial};
use super::events::EventScratch;
use super::{
    derivative, is_finite_state, AdaptiveOptions, Dense, OdeSystem, Outcome, Report, State, Stats,
};
#[cfg(doc)]
use super::{Dop853, EventAction};
#[cfg(doc)]
use crate::Error;
use crate::Result;

// Dormand & Prince (1980) coefficients as in Hairer, Nørsett & Wanner, "Solving Ordinary
// Differential Equations I", 2nd ed., Table II.5.2, and their code dopri5.f.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Error estimate: 5th-order weights minus 4th-order weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Shampine 1986, as in Hairer's dopri5.f).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Exponent of the previous error in the PI controller (Hairer's β for DOPRI5).
const BETA: f64 = 0.04;

/// Options of [`Dopri5`] and of [`Dop853`]: the settings every adaptive integrator
/// shares, [`AdaptiveOptions`] (the name kept for the code that uses it).
pub type Dopri5Options = AdaptiveOptions;

/// Adaptive explicit Runge–Kutta pair of orders 5 and 4 (Dormand–Prince), local
/// extrapolation, FSAL, PI step control, Hairer's 4th-order dense output, and event
/// location on that dense output.
///
/// Error norm: err = √(½ Σᵢ (eᵢ / skᵢ)²) with skᵢ = atolᵢ + rtol · max(|yᵢ|, |yᵢ,new|),
/// eᵢ the difference of the 5th- and 4th-order solutions; a step is accepted when
/// err ≤ 1. The next step is h_new = h · 0.9 · err^−(0.2 − 0.75β) · err_prev^β (a PI
/// controller, β = 0.04, err_prev the last accepted error, at least 1e-4), limited to
/// [0.2, 10] · h and never above h right after a rejection; a rejected step shrinks by
/// 0.9 · err^−(0.2 − 0.75β), at most by 5.
///
/// The initial step, when not given, is Hairer's `hinit` (one extra derivative call).
/// After an event whose handler returned [`EventAction::Reset`] the step restarts from
/// that estimate too (one extra call), capped by the step the controller had chosen: the
/// map starts a new regime (an impact), and carrying the old step over costs rejected
/// steps (on the walking machine, 2–3 at every other touch-down).
#[derive(Debug, Clone)]
pub struct Dopri5 {
    options: Dopri5Options,
    events: EventScratch,
    stages: Stages,
}

/// The seven stages k₁ … k₇ of the last attempted step (k₇ = f(t + h, y₁)).
#[derive(Debug, Clone, Default)]
struct Stages {
    k: [State; 7],
}

impl Dopri5 {
    /// A DOPRI5 integrator with these options.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if `rtol` is negative or not finite, an `atol` component
    /// is not finite and > 0, `initial_step` is given but not finite and > 0, `max_step` is
    /// not > 0 (∞ allowed), `min_step_relative` is negative or not finite, or
    /// `event_tolerance` is not finite and > 0.
    pub fn new(options: Dopri5Options) -> Result<Dopri5> {
        options.check(Stages::NAME)?;
        Ok(Dopri5 {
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
    /// - [`Error::InvalidParameter`] if a time or the initial state is not finite, or
    ///   `t_end < t0`;
    /// - [`Error::StepSizeUnderflow`] when the controller asks for a step below
    ///   `min_step_relative` · max(|t|, 1 s) (a singularity or a finite-time blow-up)
    ///   while more than that is left to `t_end`;
    /// - [`Error::TooManySteps`] when `max_steps` steps did not reach `t_end`;
    /// - [`Error::NonFinite`] if a derivative, an event function or a reset state is NaN
    ///   or infinite (a non-finite *stage state* only rejects the step);
    /// - any error of the system, unchanged.
    ///
    /// # Example
    /// Exponential decay y′ = −2y against the exact solution:
    /// ```
    /// use linkdyn::integrate::{Dopri5, Dopri5Options, OdeSystem, State};
    ///
    /// struct Decay;
    /// impl OdeSystem for Decay {
    ///     fn derivative(&mut self, _t: f64, y: State) -> linkdyn::Result<State> {
    ///         Ok([-2.0 * y[0], -2.0 * y[1]])
    ///     }
    /// }
    /// let options = Dopri5Options { rtol: 1e-10, ..Default::default() };
    /// let out = Dopri5::new(options)?.integrate(&mut Decay, 0.0, [1.0, 2.0], 3.0, |_| {})?;
    /// assert_eq!(out.t, 3.0);
    /// assert!((out.y[0] / (-6.0_f64).exp() - 1.0).abs() < 1e-8);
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

impl Pair for Stages {
    const NAME: &'static str = "DOPRI5";
    const CONTROL: Control = Control {
        order: 5,
        exponent: 0.2 - BETA * 0.75,
        beta: BETA,
        safety: 0.9,
        fac_min: 0.2,
        fac_max: 10.0,
    };

    /// One DOPRI5 step of size h from (t, y) with first stage k1; the error norm is +∞
    /// when it cannot be formed.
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
        let comb = |w: &[(f64, &State)]| -> State {
            std::array::from_fn(|i| y[i] + h * w.iter().map(|(a, k)| a * k[i]).sum::<f64>())
        };
        let mut stage = |tc: f64, yc: State, stats: &mut Stats| -> Result<Option<State>> {
            if is_finite_state(&yc) {
                derivative(sys, tc, yc, stats).map(Some)
            } else {
                Ok(None)
            }
        };
        macro_rules! try_stage {
            ($tc:expr, $yc:expr) => {
                match stage($tc, $yc, stats)? {
                    Some(k) => k,
                    None => return Ok(None),
                }
            };
        }
        let k2 = try_stage!(t + C2 * h, comb(&[(A21, &k1)]));
        let k3 = try_stage!(t + C3 * h, comb(&[(A31, &k1), (A32, &k2)]));
        let k4 = try_stage!(t + C4 * h, comb(&[(A41, &k1), (A42, &k2), (A43, &k3)]));
        let k5 = try_stage!(
            t + C5 * h,
            comb(&[(A51, &k1), (A52, &k2), (A53, &k3), (A54, &k4)])
        );
        let k6 = try_stage!(
            t + h,
            comb(&[(A61, &k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)])
        );
        let y1 = comb(&[(A71, &k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)]);
        let k7 = try_stage!(t + h, y1);
        let mut sum = 0.0;
        for i in 0..2 {
            let e =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let sk = options.atol[i] + options.rtol * y[i].abs().max(y1[i].abs());
            sum += (e / sk).powi(2);
        }
        let err = (0.5 * sum).sqrt();
        let err = if err.is_finite() { err } else { f64::INFINITY };
        self.k = [k1, k2, k3, k4, k5, k6, k7];
        Ok(Some(Trial { y1, err }))
    }

    /// k₇ = f(t + h, y₁) was the last stage; the dense output is Hairer's `contd5`.
    fn accept<S: OdeSystem + ?Sized>(
        &mut self,
        _sys: &mut S,
        _t: f64,
        y: State,
        y1: State,
        h: f64,
        _stats: &mut Stats,
    ) -> Result<Option<(State, Dense)>> {
        let [k1, _, k3, k4, k5, k6, k7] = self.k;
        let dense = std::array::from_fn(|c| {
            std::array::from_fn(|i| {
                let dy = y1[i] - y[i];
                let bspl = h * k1[i] - dy;
                match c {
                    0 => y[i],
                    1 => dy,
                    2 => bspl,
                    3 => dy - h * k7[i] - bspl,
                    _ => {
                        h * (D1 * k1[i]
                            + D3 * k3[i]
                            + D4 * k4[i]
                            + D5 * k5[i]
                            + D6 * k6[i]
                            + D7 * k7[i])
                    }
                }
            })
        });
        Ok(Some((k7, Dense::Dopri(dense))))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::StepView;

    #[test]
    fn tableau_rows_sum_to_nodes_and_weights_are_consistent() {
        let rows: [(f64, &[f64]); 6] = [
            (C2, &[A21]),
            (C3, &[A31, A32]),
            (C4, &[A41, A42, A43]),
            (C5, &[A51, A52, A53, A54]),
            (1.0, &[A61, A62, A63, A64, A65]),
            (1.0, &[A71, 0.0, A73, A74, A75, A76]),
        ];
        for (c, a) in rows {
            assert!((a.iter().sum::<f64>() - c).abs() < 1e-14, "row for c = {c}");
        }
        // The error weights are b − b̂, so they sum to 0; the dense weights d likewise.
        let e = E1 + E3 + E4 + E5 + E6 + E7;
        assert!(e.abs() < 1e-15, "{e}");
        let d = D1 + D3 + D4 + D5 + D6 + D7;
        assert!(d.abs() < 1e-12, "{d}");
        // Fifth-order condition Σ bᵢ cᵢ⁴ = 1/5.
        let b_c4 = A73 * C3.powi(4) + A74 * C4.powi(4) + A75 * C5.powi(4) + A76;
        assert!((b_c4 - 0.2).abs() < 1e-14, "{b_c4}");
    }

    /// y′ = 5t⁴ and y′ = 4t³: DOPRI5 (order 5) integrates the quintic exactly in one
    /// step, and its 4th-order dense output reproduces the quartic exactly.
    struct Polynomial;
    impl OdeSystem for Polynomial {
        fn derivative(&mut self, t: f64, _y: State) -> Result<State> {
            Ok([5.0 * t.powi(4), 4.0 * t.powi(3)])
        }
    }

    #[test]
    fn one_step_is_exact_for_polynomials_of_its_orders() {
        let mut d = Stages::default();
        let mut stats = Stats::default();
        let (o, k1) = (Dopri5Options::default(), [0.0, 0.0]);
        let a = d
            .attempt(&mut Polynomial, 0.0, [0.0, 0.0], k1, 1.0, &o, &mut stats)
            .unwrap()
            .unwrap();
        assert!((a.y1[0] - 1.0).abs() < 1e-14, "{}", a.y1[0]);
        assert!((a.y1[1] - 1.0).abs() < 1e-14, "{}", a.y1[1]);
        let (_, dense) = d
            .accept(&mut Polynomial, 0.0, [0.0, 0.0], a.y1, 1.0, &mut stats)
            .unwrap()
            .unwrap();
        let view = StepView {
            t0: 0.0,
            t1: 1.0,
            y0: [0.0, 0.0],
            y1: a.y1,
            h: 1.0,
            dense,
        };
        for t in [0.25, 0.5, 0.75] {
            let y = view.interpolate(t);
            assert!((y[1] - t.powi(4)).abs() < 1e-14, "t = {t}: {y:?}");
            // the quintic is not reproduced: the extension is of order 4, not 5
            assert!((y[0] - t.powi(5)).abs() > 1e-6, "t = {t}: {y:?}");
        }
        assert_eq!(stats.derivative_evaluations, 6);
    }
}
