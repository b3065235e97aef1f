//! The steady walk as a periodic orbit: the crank speed's fixed point over one support
//! cycle (one crank turn), with its multiplier and the time to reach it from rest.

use super::walk::walk_settings;
use crate::quadruped::{Leg, Machine, Walk, WalkOptions};
use crate::simulate::{PeriodicOptions, PeriodicOrbit};
use crate::walking;
use crate::Result;
use std::f64::consts::TAU;

/// Most crank turns [`Machine::settling_time`] iterates before giving up.
pub const MAX_SETTLING_TURNS: usize = 10_000;

/// The steady walk of a machine: the periodic orbit of the crank over one support cycle
/// and the walk along it. Plain data.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkOrbit {
    /// The crank's periodic orbit: θ relative to the frame, rad; its period Θ = −2π (one
    /// forward crank turn); the rate θ̇₀* at θ₀ (rad/s, negative forward), the mean speed,
    /// the fluctuation and the multiplier λ per turn.
    pub crank: PeriodicOrbit,
    /// Advance of the carriage (crank axis, along x) over the turn, m.
    pub advance: f64,
    /// Mean carriage speed over the turn, advance / T, m/s.
    pub carriage_speed: f64,
    /// Kinetic energy lost at the turn's support changes, J: on the orbit it equals the
    /// work of the drive and gravity over the turn less the bearing friction's loss.
    pub impact_loss: f64,
    /// The walk over the turn from (θ₀, θ̇₀*), sampled every `output_interval` of the walk
    /// options, with its support changes.
    pub walk: Walk,
}

impl Machine {
    /// The steady walk under `options` (drive, slope, impact law, integrator and rtol) as
    /// the periodic orbit of the crank through θ₀ = `options.theta0` over one forward turn,
    /// Θ = −2π: the fixed point of the return map θ̇₀ ↦ θ̇ one turn later, by
    /// [`walking::periodic_orbit_with`] on the exact walk (each period starts on the foot the
    /// geometry gives at θ₀; the support cycle of arrangements A and B is one turn), with
    /// its multiplier λ. `guess` is the first θ̇₀ (rad/s, negative forward); `tolerance`
    /// the Newton tolerance on |P(θ̇₀) − θ̇₀|/|θ̇₀|. The multiplier is a difference
    /// quotient, as accurate as the walk's integration over h = 10⁻⁴·|θ̇₀|: use rtol ≤
    /// 1e-10 for 4–5 digits.
    ///
    /// # Errors
    /// As [`walking::periodic_orbit_with`] and [`Machine::walk`]; [`Error::Stalled`](crate::Error::Stalled) when the
    /// machine stalls in double support before the turn ends (arrangement C);
    /// [`Error::InvalidParameter`](crate::Error::InvalidParameter) when the support at the end of the turn is not the one
    /// it started on (a support cycle longer than a turn).
    ///
    /// # Example
    /// ```
    /// use linkdyn::quadruped::{CrankArrangement, LegDimensions, Machine, MassAssumptions, WalkOptions};
    /// let m = Machine::new(LegDimensions::design_n(), CrankArrangement::A, MassAssumptions::default())?;
    /// let steady = m.periodic_orbit(&WalkOptions::default(), -30.0, 1e-10)?;
    /// assert!(steady.crank.is_stable());
    /// assert!(steady.advance > 0.0 && steady.walk.switches.len() == 4);
    /// # Ok::<(), linkdyn::Error>(())
    /// ```
    pub fn periodic_orbit(
        &self,
        options: &WalkOptions,
        guess: f64,
        tolerance: f64,
    ) -> Result<WalkOrbit> {
        let walker = self.walker(options);
        let periodic = PeriodicOptions {
            theta0: options.theta0,
            period: -TAU,
            omega_guess: guess,
            tolerance,
            ..Default::default()
        };
        let mut samples = Vec::new();
        let steady =
            walking::periodic_orbit_with(&walker, &walk_settings(options), periodic, |r| {
                if let walking::Record::Sample { walk, run, pose } = r {
                    samples.push(walker.sample(walk, run, pose));
                }
            })?;
        let summary = steady.summary;
        Ok(WalkOrbit {
            advance: steady.advance,
            carriage_speed: steady.frame_speed,
            impact_loss: steady.impact_loss,
            walk: Walk {
                samples,
                switches: steady
                    .switches
                    .iter()
                    .map(|s| s.label(|k| Leg::ALL[k]))
                    .collect(),
                energy_balance_error: summary.energy_balance_error,
                loop_residual: summary.loop_residual,
                steps: summary.steps,
                stalled: summary.stalled,
            },
            crank: steady.orbit,
        })
    }

    /// The time a walk from `options.omega0` (0: from rest) at the orbit's θ₀ takes to come
    /// within `tolerance` of `orbit` (the return map iterated one crank turn at a time,
    /// [`walking::settling_time`]), s; typically `tolerance` is 1e-3.
    ///
    /// # Errors
    /// As [`walking::settling_time`], after [`MAX_SETTLING_TURNS`] turns.
    pub fn settling_time(
        &self,
        options: &WalkOptions,
        orbit: &WalkOrbit,
        tolerance: f64,
    ) -> Result<f64> {
        walking::settling_time(
            &self.walker(options),
            &walk_settings(options),
            &orbit.crank,
            tolerance,
            MAX_SETTLING_TURNS,
        )
    }
}
