//! The steady walk as a periodic orbit: the input rate's fixed point over one support
//! cycle, with its multiplier, the advance and the impact losses along it, and the time to
//! reach it from another start.

use crate::linkage::Linkage;
use crate::simulate::{
    phases_periodic_orbit, phases_settling_time, Bookkeeping, EventStorage, InitialState,
    PeriodicOptions, PeriodicOrbit, SimulationOptions,
};
use crate::walking::{walk_with, Record, Switch, WalkPhases, WalkSettings, WalkSummary, Walker};
use crate::{Error, Result};

/// The steady walk of a walker over one support cycle. Plain data.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkOrbit {
    /// The input's periodic orbit: θ₀ (rad), the period Θ (rad, negative when θ decreases
    /// forward), the rate θ̇₀* at θ₀ (rad/s), the mean speed, the fluctuation and the
    /// multiplier λ per period.
    pub orbit: PeriodicOrbit,
    /// Advance of the frame origin along the ground line over the period, m.
    pub advance: f64,
    /// Mean speed of the frame along the ground line, advance / period time, m/s.
    pub frame_speed: f64,
    /// Kinetic energy lost at the period's support changes, J: on the orbit it equals the
    /// work of the loads and gravity over the period less any friction's loss.
    pub impact_loss: f64,
    /// The period's support changes.
    pub switches: Vec<Switch>,
    /// The totals of the walk over the period.
    pub summary: WalkSummary,
}

/// The steady walk of `walker` under `settings` (ground, impact law, integrator, work
/// booking; its `start` is not used) as the periodic orbit of the input through θ₀ =
/// `periodic.theta0` over `periodic.period` (one support cycle: the support at its end must
/// be the one at its start), by [`phases_periodic_orbit`] on [`WalkPhases`], each period
/// standing first on [`Walker::first_support`] at θ₀. The walk over the period from the
/// orbit's state is handed to `sink` record by record. The multiplier is a difference
/// quotient, as accurate as the integration of a period: an rtol ≤ 1e-10 gives it to 4–5
/// digits.
///
/// # Errors
/// As [`phases_periodic_orbit`] and [`walk_with`]; [`Error::Stalled`] when the walker
/// stalls in double support before the period ends; [`Error::InvalidParameter`] when the
/// support at the end of the period is not the one it started on (the support cycle is not
/// this period from this θ₀).
pub fn periodic_orbit_with<W, F>(
    walker: &W,
    settings: &WalkSettings,
    periodic: PeriodicOptions,
    sink: F,
) -> Result<WalkOrbit>
where
    W: Walker + ?Sized,
    F: FnMut(Record<'_>),
{
    let theta0 = periodic.theta0;
    let mut at_theta0 = *settings;
    at_theta0.start = InitialState::new(theta0, periodic.omega_guess);
    let orbit = phases_periodic_orbit(
        || WalkPhases::new(walker, &at_theta0),
        &settings.run,
        books(settings),
        periodic,
    )?;
    let mut over = at_theta0;
    over.start = InitialState::new(theta0, orbit.omega0);
    over.run = SimulationOptions {
        duration: orbit.period_time,
        ..settings.run
    };
    let mut switches = Vec::new();
    let mut sink = sink;
    let summary = walk_with(walker, &over, |r| {
        if let Record::Switch(s) = r {
            switches.push(*s);
        }
        sink(r)
    })?;
    let start = walker.first_support(theta0)?;
    let (end, foot_x) = switches.last().map_or((start, 0.0), |s| (s.to, s.foot_x));
    let names = walker.feet();
    if end != start {
        return Err(Error::InvalidParameter {
            item: format!(
                "walk orbit: support at the end of the period ({} after {} switches; \
                 started on {})",
                names[end].name,
                switches.len(),
                names[start].name
            ),
            value: theta0,
            reason: "the support cycle is not this period from this θ₀",
        });
    }
    let frame_x = |support: usize, theta: f64, x: f64| -> Result<f64> {
        let pose = walker.stand(support, theta, x, None)?.solve_new(theta)?;
        Ok(pose.body(walker.frame()).origin.x)
    };
    let advance = frame_x(end, theta0 + orbit.period, foot_x)? - frame_x(start, theta0, 0.0)?;
    Ok(WalkOrbit {
        advance,
        frame_speed: advance / orbit.period_time,
        impact_loss: switches.iter().map(|s| s.energy_lost).sum(),
        orbit,
        switches,
        summary,
    })
}

/// The time (s) a walk under `settings` from the rate `settings.start.omega` (0: from
/// rest) at the orbit's θ₀ takes to come within `tolerance` of `orbit` (the return map
/// iterated one period at a time, [`phases_settling_time`]); typically `tolerance` is 1e-3.
///
/// # Errors
/// As [`phases_settling_time`], after `max_periods` periods.
pub fn settling_time<W: Walker + ?Sized>(
    walker: &W,
    settings: &WalkSettings,
    orbit: &PeriodicOrbit,
    tolerance: f64,
    max_periods: usize,
) -> Result<f64> {
    let mut at_theta0 = *settings;
    at_theta0.start.theta = orbit.theta0;
    phases_settling_time(
        || WalkPhases::new(walker, &at_theta0),
        &settings.run,
        books(settings),
        orbit,
        settings.start.omega,
        tolerance,
        max_periods,
    )
}

fn books(settings: &WalkSettings) -> Bookkeeping {
    Bookkeeping {
        work: settings.work,
        events: EventStorage::Streamed,
    }
}
