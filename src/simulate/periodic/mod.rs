//! Periodic steady states: the fixed point of the return map over one period of the input,
//! found by Newton's method, with its multiplier.
//!
//! For a model whose loads depend on θ and θ̇ but not on t, the state after the input has
//! advanced by a period Θ (2π for a crank; 4π for a four-stroke engine's cycle) depends only
//! on the rate θ̇₀ it started with at θ₀: the return map P(θ̇₀) = θ̇ at θ₀ + Θ. A periodic
//! steady state is a fixed point P(θ̇₀*) = θ̇₀*, and its multiplier λ = P′(θ̇₀*) says what
//! happens to a perturbation: after one period it is λ times as large (|λ| < 1: the orbit
//! is stable and λ is its convergence factor per period). See `docs/theory.md`, "Periodic
//! orbits".

mod phases;
mod single;

pub use phases::{phases_periodic_orbit, phases_settling_time, RETURN_MAP_DIFFERENCE_STEP};

use super::{EventHit, Sample};
use crate::{Error, Result};
use std::f64::consts::TAU;

/// A period of the input that takes more than this many times Θ/θ̇₀ (the time it would
/// take at the constant rate θ̇₀) counts as a stall ([`Error::Stalled`]).
pub const STALL_TIME_FACTOR: f64 = 1000.0;

/// Relative step of the central difference that gives ∂M/∂θ̇ for the multiplier:
/// h = 10⁻⁶·max(|θ̇|, 10⁻⁶). Exact to round-off for loads linear in θ̇ (motor lines,
/// viscous dampers).
pub const RATE_DIFFERENCE_STEP: f64 = 1e-6;

/// Band below 1 in which |λ| counts as neutral rather than stable: an orbit is stable when
/// |λ| < 1 − 10⁻⁹. The multiplier is about as accurate as one period's integration, so a
/// model without dissipation (λ = 1 exactly) comes out within round-off of 1 on either side.
pub const NEUTRAL_BAND: f64 = 1e-9;

/// What [`Simulation::periodic_orbit`](crate::simulate::Simulation::periodic_orbit) does with an orbit that is not stable,
/// |λ| ≥ 1 − [`NEUTRAL_BAND`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OnUnstable {
    /// Report [`Error::UnstableOrbit`] with the multiplier (default).
    #[default]
    Fail,
    /// Return the orbit; [`PeriodicOrbit::is_stable`] tells. A neutral orbit (λ = 1, a
    /// model without dissipation) needs this.
    Accept,
}

/// Settings of a periodic-orbit search. Defaults per field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PeriodicOptions {
    /// Input coordinate θ₀ where each period starts and ends, rad (or m). Default 0.
    pub theta0: f64,
    /// Period Θ of the input, rad (or m), finite and ≠ 0; negative for a motion in which θ
    /// decreases. Default 2π.
    pub period: f64,
    /// First guess of θ̇₀, rad/s (or m/s), of the sign of Θ. Default 10 rad/s. A guess that
    /// stalls is doubled, up to 8 times.
    pub omega_guess: f64,
    /// Convergence: |P(θ̇₀) − θ̇₀| ≤ tolerance·|θ̇₀|. Default 1e-12. The error of θ̇₀ itself is
    /// about this over |1 − λ|, plus the integration error of one period.
    pub tolerance: f64,
    /// Newton iterations allowed. Default 30.
    pub max_iterations: usize,
    /// Orbits that are not stable (|λ| ≥ 1 − [`NEUTRAL_BAND`]): an error or a result.
    /// Default [`OnUnstable::Fail`].
    pub on_unstable: OnUnstable,
}

impl Default for PeriodicOptions {
    fn default() -> Self {
        Self {
            theta0: 0.0,
            period: TAU,
            omega_guess: 10.0,
            tolerance: 1e-12,
            max_iterations: 30,
            on_unstable: OnUnstable::Fail,
        }
    }
}

/// A periodic steady state: the fixed point of the return map over one period, its
/// multiplier and its motion over the period. Plain data.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PeriodicOrbit {
    /// Start of the period θ₀, rad (or m).
    pub theta0: f64,
    /// Period of the input Θ, rad (or m).
    pub period: f64,
    /// Rate at θ₀ on the orbit, θ̇₀*, rad/s (or m/s).
    pub omega0: f64,
    /// Time the period takes T, s.
    pub period_time: f64,
    /// Mean rate Θ/T, rad/s (or m/s).
    pub mean_speed: f64,
    /// Smallest θ̇ over the period (extrema located as θ̈ = 0 events), rad/s.
    pub omega_min: f64,
    /// Largest θ̇ over the period, rad/s.
    pub omega_max: f64,
    /// Coefficient of fluctuation of speed (θ̇_max − θ̇_min)/|Θ/T|.
    pub fluctuation: f64,
    /// Multiplier λ = dP/dθ̇₀ at the fixed point: a perturbation of θ̇₀ is λ times as large
    /// one period later (|λ| < 1: stable).
    pub multiplier: f64,
    /// Newton iterations done (0 when the guess already met the tolerance).
    pub iterations: usize,
    /// Return maps evaluated (one period each), backtracking included.
    pub return_maps: usize,
    /// |P(θ̇₀*) − θ̇₀*| at the returned θ̇₀*, rad/s.
    pub residual: f64,
    /// Samples over the period from t = 0 at θ₀ on the grid k·Δt, Δt the simulation's
    /// output interval or T/256 if that is shorter; the state at T is the first sample's
    /// again.
    pub samples: Vec<Sample>,
    /// The mapped events and switches over the period, in time order: where θ̇ jumps
    /// (`before` and `after` are the states on either side).
    pub events: Vec<EventHit>,
}

impl PeriodicOrbit {
    /// Whether the orbit is asymptotically stable, |λ| < 1 − [`NEUTRAL_BAND`].
    pub fn is_stable(&self) -> bool {
        self.multiplier.abs() < 1.0 - NEUTRAL_BAND
    }

    /// θ̇*(θ) on the orbit at any θ (rad; the orbit is periodic in θ with period Θ), by
    /// cubic Hermite interpolation in θ between the samples, with slopes dθ̇/dθ = θ̈/θ̇.
    /// Between two samples with a jump of θ̇ between them (one of [`Self::events`]), it
    /// extrapolates linearly from the sample on θ's side of the jump (an error of
    /// second order in the distance from it).
    pub fn omega_at(&self, theta: f64) -> f64 {
        let (Some(first), s) = (self.samples.first(), self.period.signum()) else {
            return self.omega0;
        };
        let u = (s * (theta - self.theta0)).rem_euclid(self.period.abs());
        let k = self
            .samples
            .partition_point(|p| s * (p.theta - self.theta0) <= u)
            .max(1);
        let a = &self.samples[k - 1];
        let (x1, w1, a1) = match self.samples.get(k) {
            Some(b) => (s * (b.theta - self.theta0), b.omega, b.alpha),
            None => (self.period.abs(), first.omega, first.alpha),
        };
        let x0 = s * (a.theta - self.theta0);
        let h = x1 - x0;
        if !(h > 0.0) {
            return a.omega;
        }
        // Slopes dθ̇/du with u = s·(θ − θ₀).
        let (d0, d1) = (s * a.alpha / a.omega, s * a1 / w1);
        let jump = self
            .events
            .iter()
            .map(|e| s * (e.before[0] - self.theta0))
            .find(|&x| x > x0 && x <= x1);
        if let Some(x) = jump {
            return if u < x {
                a.omega + d0 * (u - x0)
            } else {
                w1 - d1 * (x1 - u)
            };
        }
        let t = (u - x0) / h;
        let (t2, t3) = (t * t, t * t * t);
        (2.0 * t3 - 3.0 * t2 + 1.0) * a.omega
            + (t3 - 2.0 * t2 + t) * h * d0
            + (-2.0 * t3 + 3.0 * t2) * w1
            + (t3 - t2) * h * d1
    }
}

/// One evaluation of the return map.
#[derive(Debug, Clone, Copy)]
pub(super) struct Pass {
    /// θ̇ at exactly θ₀ + Θ, rad/s.
    pub(super) omega1: f64,
    /// Time of the period, s.
    pub(super) time: f64,
    /// dP/dθ̇₀ at this θ̇₀.
    pub(super) slope: f64,
    /// Extrema of θ̇ (when located), rad/s.
    pub(super) range: (f64, f64),
}

/// One periodic-orbit search: its period, the return map (θ̇₀, whether to locate the
/// extrema of θ̇) ↦ [`Pass`], and the return maps evaluated so far.
pub(super) struct Search<F> {
    pub(super) period: f64,
    pub(super) maps: usize,
    pub(super) map: F,
}

impl<F: FnMut(f64, bool) -> Result<Pass>> Search<F> {
    pub(super) fn eval(&mut self, omega0: f64, extrema: bool) -> Result<Pass> {
        self.maps += 1;
        (self.map)(omega0, extrema)
    }

    /// The first pass, from the guess or, while that stalls, from up to 8 doublings of it.
    fn start(&mut self, guess: f64) -> Result<(f64, Pass)> {
        let mut omega = guess;
        let mut pass = self.eval(omega, false);
        for _ in 0..8 {
            if !matches!(pass, Err(Error::Stalled { .. })) {
                break;
            }
            omega *= 2.0;
            pass = self.eval(omega, false);
        }
        Ok((omega, pass?))
    }

    /// One Newton step on P(θ̇₀) − θ̇₀ from `omega` with the slope of its pass, limited to
    /// [−½, 1]·|θ̇₀| and halved while the trial stalls (30 times at most) or does not
    /// reduce the residual (4 times at most).
    fn newton_step(&mut self, omega: f64, pass: &Pass) -> Result<(f64, Pass)> {
        let f = pass.omega1 - omega;
        let mut step = -f / (pass.slope - 1.0);
        if !step.is_finite() {
            step = f;
        }
        let s = self.period.signum();
        step = s * (s * step).clamp(-0.5 * omega.abs(), omega.abs());
        let mut halvings = 0;
        loop {
            let trial = omega + step;
            match self.eval(trial, false) {
                Ok(p) if (p.omega1 - trial).abs() < f.abs() || halvings >= 4 => {
                    return Ok((trial, p))
                }
                Ok(_) => {}
                Err(e @ Error::Stalled { .. }) if halvings >= 30 => return Err(e),
                Err(Error::Stalled { .. }) => {}
                Err(e) => return Err(e),
            }
            step *= 0.5;
            halvings += 1;
        }
    }

    /// The fixed point θ̇₀* from the options' guess, its pass and the Newton iterations
    /// taken; an unstable orbit is refused as `options.on_unstable` says.
    pub(super) fn fixed_point(&mut self, options: &PeriodicOptions) -> Result<FixedPoint> {
        let (mut omega, mut pass) = self.start(options.omega_guess)?;
        let mut iterations = 0;
        loop {
            let residual = (pass.omega1 - omega).abs();
            if residual <= options.tolerance * omega.abs() {
                break;
            }
            if iterations == options.max_iterations {
                return Err(Error::NotConverged {
                    item: format!(
                        "periodic orbit through θ₀ = {} (period {}): |P(θ̇₀) − θ̇₀| at \
                         θ̇₀ = {omega} (rad/s)",
                        options.theta0, options.period
                    ),
                    iterations,
                    residual,
                });
            }
            iterations += 1;
            (omega, pass) = self.newton_step(omega, &pass)?;
        }
        if !(pass.slope.abs() < 1.0 - NEUTRAL_BAND) && options.on_unstable == OnUnstable::Fail {
            return Err(Error::UnstableOrbit {
                theta0: options.theta0,
                omega0: omega,
                multiplier: pass.slope,
            });
        }
        Ok(FixedPoint {
            omega,
            pass,
            iterations,
            multiplier: pass.slope,
            range: pass.range,
        })
    }
}

/// What a search found: θ̇₀*, its pass, the iterations; the multiplier and the range of θ̇
/// so far (the pass's, until the caller knows better).
pub(super) struct FixedPoint {
    pub(super) omega: f64,
    pub(super) pass: Pass,
    pub(super) iterations: usize,
    pub(super) multiplier: f64,
    pub(super) range: (f64, f64),
}

impl FixedPoint {
    /// The orbit through θ₀ over `period` with the period's samples and events (their
    /// rates widen the range of θ̇), after `maps` return maps.
    pub(super) fn into_orbit(
        self,
        theta0: f64,
        period: f64,
        maps: usize,
        samples: Vec<Sample>,
        events: Vec<EventHit>,
    ) -> PeriodicOrbit {
        let (lo, hi) = samples
            .iter()
            .map(|s| s.omega)
            .chain(events.iter().flat_map(|e| [e.before[1], e.after[1]]))
            .fold(self.range, |(lo, hi), w| (lo.min(w), hi.max(w)));
        let mean_speed = period / self.pass.time;
        PeriodicOrbit {
            theta0,
            period,
            omega0: self.omega,
            period_time: self.pass.time,
            mean_speed,
            omega_min: lo,
            omega_max: hi,
            fluctuation: (hi - lo) / mean_speed.abs(),
            multiplier: self.multiplier,
            iterations: self.iterations,
            return_maps: maps,
            residual: (self.pass.omega1 - self.omega).abs(),
            samples,
            events,
        }
    }
}

/// Checks the settings of a search: a finite θ₀, a finite non-zero Θ, a guess of the sign of
/// Θ, a tolerance > 0.
pub(super) fn check_options(o: &PeriodicOptions) -> Result<()> {
    crate::error::finite(|| "periodic orbit: θ₀".into(), o.theta0)?;
    crate::error::finite(|| "periodic orbit: period Θ".into(), o.period)?;
    if o.period == 0.0 {
        return Err(Error::InvalidParameter {
            item: "periodic orbit: period Θ".into(),
            value: o.period,
            reason: "must not be 0",
        });
    }
    crate::error::finite(|| "periodic orbit: θ̇₀ guess".into(), o.omega_guess)?;
    if !(o.omega_guess * o.period > 0.0) {
        return Err(Error::InvalidParameter {
            item: "periodic orbit: θ̇₀ guess".into(),
            value: o.omega_guess,
            reason: "must be non-zero and of the sign of the period",
        });
    }
    crate::error::positive(|| "periodic orbit: tolerance".into(), o.tolerance)?;
    Ok(())
}
