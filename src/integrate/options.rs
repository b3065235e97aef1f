//! The settings the adaptive integrators share.

use super::State;
#[cfg(doc)]
use super::{Adams, AdamsOptions, Dop853, Dopri5, Dopri5Options};
#[cfg(doc)]
use crate::Error;

/// The settings every adaptive integrator shares — the tolerances and step guards of
/// [`Dopri5`], [`Dop853`] and [`Adams`] — with their defaults. [`Dopri5Options`] is this
/// type; [`AdamsOptions`] holds it as its [`adaptive`](AdamsOptions::adaptive) field
/// beside its `max_order`.
///
/// # Example
/// ```
/// use linkdyn::integrate::{AdamsOptions, AdaptiveOptions, Dopri5Options};
/// let tight = AdaptiveOptions { rtol: 1e-11, ..Default::default() };
/// let pair: Dopri5Options = tight;
/// let adams = AdamsOptions { adaptive: tight, ..Default::default() };
/// assert_eq!(adams.adaptive, pair);
/// assert_eq!(adams.max_order, 12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveOptions {
    /// Relative tolerance, dimensionless, ≥ 0. Default 1e-9.
    pub rtol: f64,
    /// Absolute tolerance per component `[θ, θ̇]` (rad and rad/s, or m and m/s), each > 0.
    /// Default `[1e-12, 1e-12]`.
    pub atol: State,
    /// First step size, s; `None` (the default) chooses it automatically from one probe
    /// evaluation (Hairer's `hinit` for DOPRI5 and DOP853, an Euler-error estimate for
    /// Adams).
    pub initial_step: Option<f64>,
    /// Largest step size, s. Default ∞. Also bounds how far apart two crossings of one
    /// event function may be without being missed.
    pub max_step: f64,
    /// Smallest step size relative to the time reached, dimensionless: the integration
    /// fails with [`Error::StepSizeUnderflow`] when the controller asks for
    /// h < `min_step_relative` · max(|t|, 1 s). Default 1e-14.
    pub min_step_relative: f64,
    /// Most steps (accepted and rejected) one integration may take. Default 1 000 000.
    pub max_steps: usize,
    /// Width in t to which an event is located, s. Default 1e-12 s.
    pub event_tolerance: f64,
}

impl Default for AdaptiveOptions {
    fn default() -> Self {
        AdaptiveOptions {
            rtol: 1e-9,
            atol: [1e-12; 2],
            initial_step: None,
            max_step: f64::INFINITY,
            min_step_relative: 1e-14,
            max_steps: 1_000_000,
            event_tolerance: 1e-12,
        }
    }
}
