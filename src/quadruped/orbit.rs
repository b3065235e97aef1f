//! The steady walk as a periodic orbit: the crank speed's fixed point over one support
//! cycle (one crank turn), with its multiplier and the time to reach it from rest.

use super::walk::walk_settings;
use crate::quadruped::{Machine, Walk, WalkOptions};
use crate::simulate::{
    phases_periodic_orbit, phases_settling_time, PeriodicOptions, PeriodicOrbit,
};
use crate::walking::WalkPhases;
use crate::{Error, Result};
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
    /// [`phases_periodic_orbit`] on the exact walk (each period starts on the foot the
    /// geometry gives at θ₀; the support cycle of arrangements A and B is one turn), with
    /// its multiplier λ. `guess` is the first θ̇₀ (rad/s, negative forward); `tolerance`
    /// the Newton tolerance on |P(θ̇₀) − θ̇₀|/|θ̇₀|. The multiplier is a difference
    /// quotient, as accurate as the walk's integration over h = 10⁻⁴·|θ̇₀|: use rtol ≤
    /// 1e-10 for 4–5 digits.
    ///
    /// # Errors
    /// As [`phases_periodic_orbit`] and [`Machine::walk`]; [`Error::Stalled`] when the
    /// machine stalls in double support before the turn ends (arrangement C);
    /// [`Error::InvalidParameter`] when the support at the end of the turn is not the one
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
        let theta0 = options.theta0;
        let periodic = PeriodicOptions {
            theta0,
            period: -TAU,
            omega_guess: guess,
            tolerance,
            ..Default::default()
        };
        let walker = self.walker(options);
        let settings = walk_settings(options);
        let crank = phases_periodic_orbit(
            || WalkPhases::new(&walker, &settings),
            &settings.run,
            super::walk::walk_books(options),
            periodic,
        )?;
        let walk = self.walk(&WalkOptions {
            omega0: crank.omega0,
            duration: crank.period_time,
            ..*options
        })?;
        let start = self.support_leg(theta0)?;
        let (end, foot_x) = walk
            .switches
            .last()
            .map_or((start, 0.0), |s| (s.to, s.foot_x));
        if end != start {
            return Err(Error::InvalidParameter {
                item: format!(
                    "walk orbit: support at the end of the turn ({} after {} switches; \
                     started on {})",
                    end.abbreviation(),
                    walk.switches.len(),
                    start.abbreviation()
                ),
                value: theta0,
                reason: "the support cycle is not one crank turn from this θ₀",
            });
        }
        let x0 = self.frame_pose(start, theta0, 0.0)?.origin.x;
        let x1 = self.frame_pose(end, theta0 - TAU, foot_x)?.origin.x;
        let advance = x1 - x0;
        Ok(WalkOrbit {
            advance,
            carriage_speed: advance / crank.period_time,
            impact_loss: walk.switches.iter().map(|s| s.energy_lost).sum(),
            crank,
            walk,
        })
    }

    /// The time a walk from `options.omega0` (0: from rest) at the orbit's θ₀ takes to come
    /// within `tolerance` of `orbit` (the return map iterated one crank turn at a time,
    /// [`phases_settling_time`]), s; typically `tolerance` is 1e-3.
    ///
    /// # Errors
    /// As [`phases_settling_time`], after [`MAX_SETTLING_TURNS`] turns.
    pub fn settling_time(
        &self,
        options: &WalkOptions,
        orbit: &WalkOrbit,
        tolerance: f64,
    ) -> Result<f64> {
        let walker = self.walker(options);
        let mut settings = walk_settings(options);
        settings.start.theta = orbit.crank.theta0;
        phases_settling_time(
            || WalkPhases::new(&walker, &settings),
            &settings.run,
            super::walk::walk_books(options),
            &orbit.crank,
            options.omega0,
            tolerance,
            MAX_SETTLING_TURNS,
        )
    }
}
