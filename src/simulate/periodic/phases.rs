//! The periodic orbit of a run in phases ([`Phases`]): a walker over one support cycle, a
//! press over one stroke. The return map is a [`run_phases`] run stopped where the input
//! has advanced by the period; its slope is a difference quotient of two such runs.

use super::{check_options, Pass, PeriodicOptions, PeriodicOrbit, Search, STALL_TIME_FACTOR};
use crate::error::positive;
use crate::integrate::{Direction, State};
use crate::simulate::driver::Workspace;
use crate::simulate::{
    run_phases, Bookkeeping, Equations, EventHit, EventStorage, InitialState, Phases, Record,
    Sample, SimulationOptions, Transition,
};
use crate::{Error, Result};

/// Relative step δ of the difference quotient that gives the slope of a [`Phases`] return
/// map, P′(θ̇₀) ≈ (P(θ̇₀ + h) − P(θ̇₀ − h))/2h with h = δ·|θ̇₀| (forward, P(θ̇₀ + h), in
/// the Newton iterations). Its error is about the integration error of one period over h.
pub const RETURN_MAP_DIFFERENCE_STEP: f64 = 1e-4;

/// A [`Phases`] model with one more event, the end of the period θ = θ_end, which stops
/// the run.
struct UntilAngle<'m, M> {
    inner: &'m mut M,
    theta_end: f64,
    sign: f64,
    reached: bool,
}

impl<M: Phases> Phases for UntilAngle<'_, M> {
    type Equations = M::Equations;
    fn equations(&self, phase: usize) -> &M::Equations {
        self.inner.equations(phase)
    }
    fn current(&self) -> usize {
        self.inner.current()
    }
    fn event_count(&self) -> usize {
        self.inner.event_count() + 1
    }
    fn events(&mut self, t: f64, y: State, ws: &mut Workspace<M>, out: &mut [f64]) -> Result<()> {
        let n = self.inner.event_count();
        self.inner.events(t, y, ws, &mut out[..n])?;
        out[n] = self.sign * (y[0] - self.theta_end);
        Ok(())
    }
    fn event_direction(&self, i: usize) -> Direction {
        if i == self.inner.event_count() {
            Direction::Rising
        } else {
            self.inner.event_direction(i)
        }
    }
    fn event_name(&self, i: usize) -> String {
        if i == self.inner.event_count() {
            "end of period".into()
        } else {
            self.inner.event_name(i)
        }
    }
    fn on_event(
        &mut self,
        i: usize,
        t: f64,
        y: State,
        ws: &mut Workspace<M>,
    ) -> Result<Transition> {
        if i == self.inner.event_count() {
            self.reached = true;
            return Ok(Transition::Stop);
        }
        self.inner.on_event(i, t, y, ws)
    }
    fn during(&self, error: Error, t: f64, y: State) -> Error {
        self.inner.during(error, t, y)
    }
}

/// How the return map of a [`Phases`] model is run: a fresh model at the start of a period,
/// the driver's options (their method; duration and output interval are the search's) and
/// books.
struct PhaseMap<'o, F> {
    make: F,
    options: &'o SimulationOptions,
    books: Bookkeeping,
    theta0: f64,
    period: f64,
}

/// One period's run: θ̇ and t at θ₀ + Θ exactly, with the samples and events when asked.
struct PeriodRun {
    omega1: f64,
    time: f64,
    samples: Vec<Sample>,
    events: Vec<EventHit>,
}

impl<M: Phases, F: FnMut() -> Result<M>> PhaseMap<'_, F> {
    /// The run over one period from θ̇₀, given up as a stall after `limit` s; samples every
    /// `interval` s when `keep`.
    fn run(&mut self, omega0: f64, limit: f64, interval: Option<f64>) -> Result<PeriodRun> {
        let theta_end = self.theta0 + self.period;
        let mut model = (self.make)()?;
        let mut until = UntilAngle {
            inner: &mut model,
            theta_end,
            sign: self.period.signum(),
            reached: false,
        };
        let options = SimulationOptions {
            duration: limit,
            output_interval: interval.unwrap_or(limit),
            method: self.options.method,
        };
        let books = Bookkeeping {
            events: EventStorage::Streamed,
            ..self.books
        };
        let (mut samples, mut events) = (Vec::new(), Vec::new());
        let sink = |r: Record<'_, UntilAngle<'_, M>>| {
            if interval.is_none() {
                return;
            }
            match r {
                Record::Sample { sample, .. } => samples.push(sample.clone()),
                Record::Event { hit, model } if hit.index < model.inner.event_count() => {
                    events.push(hit.clone())
                }
                Record::Event { .. } => {}
            }
        };
        let initial = InitialState::new(self.theta0, omega0);
        let run = run_phases(&mut until, &options, books, initial, sink).map_err(|f| f.error)?;
        let [theta, omega] = run.final_state;
        if !until.reached {
            return Err(Error::Stalled {
                theta0: self.theta0,
                omega0,
                theta_end,
                theta,
                omega,
                t: run.final_time,
            });
        }
        // The event lies within its tolerance of θ₀ + Θ: one Taylor term in θ moves θ̇ and t
        // there exactly.
        let eq = until.equations(until.current());
        let mut ws = eq.workspace();
        eq.solve(theta, &mut ws)?;
        let alpha = eq.terms_at(run.final_time, omega, &ws)?.acceleration;
        let dtheta = theta_end - theta;
        let s = self.period.signum();
        samples.retain(|p: &Sample| s * (p.theta - theta_end) < 0.0);
        Ok(PeriodRun {
            omega1: omega + alpha / omega * dtheta,
            time: run.final_time + dtheta / omega,
            samples,
            events,
        })
    }

    /// P(θ̇₀), with P′(θ̇₀) by the forward difference of [`RETURN_MAP_DIFFERENCE_STEP`].
    fn pass(&mut self, omega0: f64) -> Result<Pass> {
        let limit = STALL_TIME_FACTOR * (self.period / omega0).abs();
        let p = self.run(omega0, limit, None)?;
        let h = RETURN_MAP_DIFFERENCE_STEP * omega0;
        let q = self.run(omega0 + h, limit, None)?;
        Ok(Pass {
            omega1: p.omega1,
            time: p.time,
            slope: (q.omega1 - p.omega1) / h,
            range: (omega0, omega0),
        })
    }
}

/// The periodic steady state of a run in phases through θ₀: the fixed point θ̇₀* of the
/// return map P(θ̇₀) = θ̇ at θ₀ + Θ, by the safeguarded Newton method of
/// [`Simulation::periodic_orbit`](super::super::Simulation::periodic_orbit), with its
/// multiplier λ = P′(θ̇₀*).
///
/// `make` returns the model as it is at the start of every period, at θ₀ (a walker: the
/// support foot it stands on there). Each evaluation of P runs a fresh model with
/// [`run_phases`] from (t = 0, θ₀, θ̇₀), `options`' method and `books`, to the located
/// event θ = θ₀ + Θ; θ̇ there is corrected to exactly θ₀ + Θ by one Taylor term. The model's
/// own events, maps and switches happen on the way. P′ is a difference quotient of two
/// such runs ([`RETURN_MAP_DIFFERENCE_STEP`]; central at the fixed point), so λ is as
/// accurate as the integration error of one period over h: set the method's tolerances
/// tight (rtol ≤ 1e-10) for a multiplier to 4–5 digits. Then one more period gives the
/// samples (every `options.output_interval` or T/256 if that is shorter) and the events.
///
/// The model must be autonomous (loads that depend on θ and θ̇ only; each period starts
/// at t = 0), its events functions of the pose, and its sequence of phases periodic with
/// Θ: the run from θ₀ must end the period in the phase `make` starts it in (a walker whose
/// support cycle is one crank turn, with Θ = one turn). The search does not check that;
/// check the orbit's `events` (or the model after a period) where it can differ.
///
/// # Errors
/// As [`Simulation::periodic_orbit`](super::super::Simulation::periodic_orbit): invalid
/// settings, [`Error::Stalled`] (also when the model stops the run before the period
/// ends), [`Error::NotConverged`], [`Error::UnstableOrbit`]; the model's and the run's.
pub fn phases_periodic_orbit<M, F>(
    make: F,
    options: &SimulationOptions,
    books: Bookkeeping,
    periodic: PeriodicOptions,
) -> Result<PeriodicOrbit>
where
    M: Phases,
    F: FnMut() -> Result<M>,
{
    check_options(&periodic)?;
    let (theta0, period) = (periodic.theta0, periodic.period);
    let mut map = PhaseMap {
        make,
        options,
        books,
        theta0,
        period,
    };
    let mut search = Search {
        period,
        maps: 0,
        map: |omega0, _| map.pass(omega0),
    };
    let mut found = search.fixed_point(&periodic)?;
    let maps = search.maps * 2 + 3;
    let (omega, time) = (found.omega, found.pass.time);
    let limit = STALL_TIME_FACTOR * time;
    let h = RETURN_MAP_DIFFERENCE_STEP * omega;
    let up = map.run(omega + h, limit, None)?.omega1;
    let down = map.run(omega - h, limit, None)?.omega1;
    found.multiplier = (up - down) / (2.0 * h);
    found.range = (omega, omega);
    let interval = options.output_interval.min(time / 256.0);
    let orbit = map.run(omega, 2.0 * time, Some(interval))?;
    Ok(found.into_orbit(theta0, period, maps, orbit.samples, orbit.events))
}

/// The time a run in phases from θ₀ at rate `omega_start` (0: from rest) takes to come
/// within `tolerance` of the periodic `orbit` found by [`phases_periodic_orbit`] with the
/// same `make`, `options` and `books`: the return map iterated, θ̇ₖ₊₁ = P(θ̇ₖ), until
/// |θ̇ₖ − θ̇₀*| ≤ tolerance·|Θ/T|, then the time of the k periods, s. Measured at the
/// section θ₀ + kΘ: for a return map of one variable with |λ| < 1 a run within the
/// tolerance there stays within it. Typically `omega_start` is 0 and the tolerance 1e-3.
///
/// # Errors
/// [`Error::InvalidParameter`] for a tolerance not finite and > 0 or a start rate not
/// finite; [`Error::NotConverged`] after `max_periods` periods (the relative deviation
/// as the residual); [`Error::Stalled`] when a period is not completed within
/// [`STALL_TIME_FACTOR`] times the orbit's period; the model's and the run's.
pub fn phases_settling_time<M, F>(
    make: F,
    options: &SimulationOptions,
    books: Bookkeeping,
    orbit: &PeriodicOrbit,
    omega_start: f64,
    tolerance: f64,
    max_periods: usize,
) -> Result<f64>
where
    M: Phases,
    F: FnMut() -> Result<M>,
{
    positive(|| "settling tolerance (relative)".into(), tolerance)?;
    crate::error::finite(|| "settling: start rate θ̇ (rad/s)".into(), omega_start)?;
    let mut map = PhaseMap {
        make,
        options,
        books,
        theta0: orbit.theta0,
        period: orbit.period,
    };
    let scale = orbit.mean_speed.abs();
    let limit = STALL_TIME_FACTOR * orbit.period_time;
    let (mut omega, mut t) = (omega_start, 0.0);
    for _ in 0..max_periods {
        if (omega - orbit.omega0).abs() <= tolerance * scale {
            return Ok(t);
        }
        let run = map.run(omega, limit, None)?;
        (omega, t) = (run.omega1, t + run.time);
    }
    Err(Error::NotConverged {
        item: format!(
            "settling onto the periodic orbit within {max_periods} periods: |θ̇ − θ̇₀*|/|Θ/T| \
             at θ₀ + kΘ"
        ),
        iterations: max_periods,
        residual: (omega - orbit.omega0).abs() / scale,
    })
}
