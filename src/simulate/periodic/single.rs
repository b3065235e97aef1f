//! The periodic orbit of a [`Simulation`]: the return map by the simulation's integrator,
//! its slope from the variational equation.

use super::{check_options, Pass, PeriodicOptions, PeriodicOrbit, Search};
use super::{RATE_DIFFERENCE_STEP, STALL_TIME_FACTOR};
use crate::eom::GeneralisedEom;
use crate::error::positive;
use crate::integrate::{
    Adams, Direction, Dop853, Dopri5, EventAction, EventRecord, OdeSystem, Outcome, Report, Rk4,
    State, StepView, Termination,
};
use crate::kinematics::Configuration;
use crate::linkage::Linkage;
use crate::simulate::driver::{Bookkeeping, Record};
use crate::simulate::ledger::{Ledger, GAUSS_3};
use crate::simulate::phases::Transition;
use crate::simulate::{
    EventHit, Handler, InitialState, Method, Sample, Simulation, SimulationOptions, Single,
    UserEvent,
};
use crate::{Error, Result};
use std::cell::RefCell;

/// The EOM with the user's events (indices 0 … n − 1), then the period's end (n), the
/// stall (n + 1) and, optionally, θ̈ = 0 (n + 2) as events.
struct PeriodSystem<'a, L> {
    eom: &'a GeneralisedEom<L>,
    cfg: Configuration,
    user: &'a [UserEvent],
    theta_end: f64,
    sign: f64,
    extrema: bool,
    abort: &'a RefCell<Option<Error>>,
}

impl<L: Linkage> OdeSystem for PeriodSystem<'_, L> {
    fn derivative(&mut self, t: f64, y: State) -> Result<State> {
        if let Some(e) = self.abort.borrow().as_ref() {
            return Err(e.clone());
        }
        let terms = self.eom.terms(t, y[0], y[1], &mut self.cfg)?;
        Ok([y[1], terms.acceleration])
    }
    fn event_count(&self) -> usize {
        self.user.len() + if self.extrema { 3 } else { 2 }
    }
    fn events(&mut self, t: f64, y: State, out: &mut [f64]) -> Result<()> {
        let n = self.user.len();
        for (o, e) in out.iter_mut().zip(self.user) {
            *o = e.value(t, y[0], y[1]);
        }
        out[n] = self.sign * (y[0] - self.theta_end);
        out[n + 1] = self.sign * y[1];
        if self.extrema {
            out[n + 2] = self.eom.terms(t, y[0], y[1], &mut self.cfg)?.acceleration;
        }
        Ok(())
    }
    fn event_direction(&self, i: usize) -> Direction {
        match i.checked_sub(self.user.len()) {
            None => self.user[i].direction(),
            Some(0) => Direction::Rising,
            Some(1) => Direction::Falling,
            Some(_) => Direction::Either,
        }
    }
    fn on_event(&mut self, i: usize, t: f64, y: State) -> Result<EventAction> {
        Ok(match i.checked_sub(self.user.len()) {
            None => match self.user[i].handler() {
                Handler::Map(map) => EventAction::Reset(map(t, y)),
                Handler::Stop => EventAction::Stop,
                Handler::Continue => EventAction::Continue,
            },
            Some(0 | 1) => EventAction::Stop,
            Some(_) => EventAction::Continue,
        })
    }
}

/// The observer of a pass: ∫ (∂M/∂θ̇)/I dt over the period, the factors of the mapped
/// events and the extrema of θ̇.
struct Variation<'a, L> {
    eom: &'a GeneralisedEom<L>,
    cfg: Configuration,
    user: &'a [UserEvent],
    integral: f64,
    /// Π (θ̇⁺/θ̇⁻)·∂θ̇⁺/∂θ̇⁻ over the mapped events.
    jumps: f64,
    range: (f64, f64),
}

impl<L: Linkage> Variation<'_, L> {
    /// ∂M/∂θ̇ / I at (t, y), by the central difference of [`RATE_DIFFERENCE_STEP`].
    fn rate(&mut self, t: f64, y: State) -> Result<f64> {
        self.eom.linkage().solve(y[0], &mut self.cfg)?;
        let h = RATE_DIFFERENCE_STEP * y[1].abs().max(1e-6);
        let dm = self.eom.moment(t, y[1] + h, &self.cfg) - self.eom.moment(t, y[1] - h, &self.cfg);
        Ok(dm / (2.0 * h) / self.eom.inertia_terms(&self.cfg).0)
    }

    fn step(&mut self, step: &StepView) -> Result<()> {
        let (a, half) = (step.t0(), 0.5 * (step.t1() - step.t0()));
        for (x, w) in GAUSS_3 {
            let t = a + half * (1.0 + x);
            self.integral += half * w * self.rate(t, step.interpolate(t))?;
        }
        self.widen(step.y1()[1]);
        Ok(())
    }

    /// A located event: a user's map multiplies the variation by (θ̇⁺/θ̇⁻)·∂θ̇⁺/∂θ̇⁻ (the
    /// derivative a central difference of step [`RATE_DIFFERENCE_STEP`]), which holds
    /// for an event at a fixed θ and a map that keeps θ; θ̈ = 0 widens the range of θ̇.
    fn event(&mut self, e: &EventRecord) -> Result<()> {
        let n = self.user.len();
        if e.index == n + 2 {
            self.widen(e.before[1]);
        }
        let Some(Handler::Map(map)) = self.user.get(e.index).map(|u| u.handler()) else {
            return Ok(());
        };
        let [theta, omega] = e.before;
        let event = &self.user[e.index];
        let g = event.value(e.t, theta, omega);
        let of_theta_only = event.value(e.t + 1.0, theta, omega) == g
            && event.value(e.t, theta, 2.0 * omega + 1.0) == g;
        if !of_theta_only || e.after[0] != theta {
            return Err(Error::InvalidParameter {
                item: format!("periodic orbit: user event {} ({})", e.index, event.name()),
                value: e.t,
                reason: "a mapped event must be a function of θ alone and keep θ",
            });
        }
        let h = RATE_DIFFERENCE_STEP * omega.abs().max(1e-6);
        let d = (map(e.t, [theta, omega + h])[1] - map(e.t, [theta, omega - h])[1]) / (2.0 * h);
        self.jumps *= e.after[1] / omega * d;
        self.widen(e.after[1]);
        Ok(())
    }

    fn widen(&mut self, omega: f64) {
        self.range = (self.range.0.min(omega), self.range.1.max(omega));
    }
}

/// Integrates `sys` with the simulation's method.
fn integrate<S: OdeSystem, F: FnMut(Report<'_>)>(
    method: Method,
    sys: &mut S,
    y0: State,
    t_end: f64,
    observer: F,
) -> Result<Outcome> {
    match method {
        Method::Dopri5(o) => Dopri5::new(o)?.integrate(sys, 0.0, y0, t_end, observer),
        Method::Dop853(o) => Dop853::new(o)?.integrate(sys, 0.0, y0, t_end, observer),
        Method::Rk4(o) => Rk4::new(o)?.integrate(sys, 0.0, y0, t_end, observer),
        Method::Adams(o) => Adams::new(o)?.integrate(sys, 0.0, y0, t_end, observer),
    }
}

impl<L: Linkage> Simulation<'_, L> {
    /// The periodic steady state through θ₀: the fixed point θ̇₀* of the return map
    /// P(θ̇₀) = θ̇ at θ₀ + Θ, by a safeguarded Newton method on P(θ̇₀) − θ̇₀ = 0, with its
    /// multiplier λ = P′(θ̇₀*).
    ///
    /// Each evaluation of P is an integration with the simulation's method from (t = 0,
    /// θ₀, θ̇₀) stopped by a located event at θ = θ₀ + Θ, θ̇ there corrected to exactly
    /// θ₀ + Θ by one Taylor term. P′ comes with it from the variational equation of θ̇(θ):
    /// P′(θ̇₀) = I(θ₀)θ̇₀ / (I(θ₀ + Θ)θ̇₁) · exp ∫₀ᵀ (∂M/∂θ̇)/I dt, the integral by 3-point
    /// Gauss–Legendre quadrature on every step's dense output, ∂M/∂θ̇ by a central
    /// difference ([`RATE_DIFFERENCE_STEP`]). Newton steps are limited to a change of θ̇₀ in
    /// [−½, 1]·|θ̇₀| and halved while they stall or do not reduce the residual (4 times at
    /// most for the residual). Then one more period gives the samples and the extrema of θ̇.
    /// Cost: two or three periods per iteration's worth of integration. The simulation's
    /// duration does not matter here; its output interval sets the samples.
    ///
    /// The model must be autonomous: loads that depend on θ and θ̇ only (each period
    /// starts at t = 0). The simulation's user events take part: [`Handler::Continue`]
    /// events change nothing, a [`Handler::Map`] (an impact, a support change) must fire
    /// on a function of θ alone and keep θ, and multiplies P′ by (θ̇⁺/θ̇⁻)·∂θ̇⁺/∂θ̇⁻ (a
    /// central difference of the map); a [`Handler::Stop`] event is refused.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite θ₀, a zero or non-finite Θ, a guess not
    /// of the sign of Θ, a tolerance not > 0, a Stop user event, or a mapped user event
    /// that fires on a function of t or θ̇ (its value changes with them at the event) or
    /// moves θ;
    /// [`Error::Stalled`] when the motion does not complete the period from the guess (and
    /// from 8 doublings of it) or from every backtracked Newton step;
    /// [`Error::NotConverged`] after `max_iterations` (residual in rad/s);
    /// [`Error::UnstableOrbit`] with λ when |λ| ≥ 1 − [`NEUTRAL_BAND`](super::NEUTRAL_BAND) and
    /// [`OnUnstable::Fail`](super::OnUnstable::Fail); the model's
    /// and the integrator's errors.
    ///
    /// # Example: a crank with a flywheel under a motor line and gravity
    /// ```
    /// use linkdyn::simulate::{PeriodicOptions, Simulation, SimulationOptions};
    /// use linkdyn::{reference, Assembly, GeneralisedEom, Gravity, MassProperties, Torque, TorqueLaw, Vec2};
    /// let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0)?;
    /// let bar = |m, l| MassProperties::uniform_bar(m, Vec2::zeros(), Vec2::new(l, 0.0));
    /// let flywheel = MassProperties::new(0.0, Vec2::zeros(), 2e-3)?;
    /// let masses = vec![
    ///     MassProperties::massless(),
    ///     MassProperties::combine(&[bar(0.1, 0.03)?, flywheel]),
    ///     bar(0.3, 0.09)?,
    ///     bar(0.2, 0.07)?,
    /// ];
    /// let motor = TorqueLaw::MotorLine { stall_torque: 0.5, no_load_speed: 40.0 };
    /// let eom = GeneralisedEom::new(fb, masses)?
    ///     .with_load(Gravity::down(9.81)?)?
    ///     .with_load(Torque::new(1, 0, motor)?)?;
    /// let orbit = Simulation::new(&eom, SimulationOptions::default())?
    ///     .periodic_orbit(PeriodicOptions { omega_guess: 30.0, ..Default::default() })?;
    /// assert!(orbit.is_stable() && orbit.residual <= 1e-12 * orbit.omega0);
    /// assert!(orbit.omega_min < orbit.mean_speed && orbit.mean_speed < orbit.omega_max);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn periodic_orbit(&self, options: PeriodicOptions) -> Result<PeriodicOrbit> {
        self.check_periodic(&options)?;
        let (theta0, period) = (options.theta0, options.period);
        let mut search = Search {
            period,
            maps: 0,
            map: |omega0, extrema| self.return_map(theta0, period, omega0, extrema),
        };
        let mut found = search.fixed_point(&options)?;
        found.range = search.eval(found.omega, true)?.range;
        let (samples, events) = self.orbit_samples(theta0, period, found.omega, found.pass.time)?;
        Ok(found.into_orbit(theta0, period, search.maps, samples, events))
    }

    /// The time a run from `initial` takes to come, and stay, within `tolerance` of the
    /// orbit: the first sample time after which every sample of the run has
    /// |θ̇ − θ̇*(θ)| ≤ tolerance·|Θ/T| ([`PeriodicOrbit::omega_at`]), s. The run is this
    /// simulation's (its duration and output interval); typically `initial` is at rest at
    /// the orbit's θ₀ and the tolerance 1e-3.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a tolerance not finite and > 0; the run's errors;
    /// [`Error::NotConverged`] when the run's last sample is still outside the tolerance
    /// (its relative deviation as the residual).
    pub fn settling_time(
        &self,
        orbit: &PeriodicOrbit,
        initial: InitialState,
        tolerance: f64,
    ) -> Result<f64> {
        positive(|| "settling tolerance (relative)".into(), tolerance)?;
        let scale = orbit.mean_speed.abs();
        let (mut settled, mut last, mut count) = (None, f64::INFINITY, 0usize);
        self.run_with(initial, |s| {
            count += 1;
            last = (s.omega - orbit.omega_at(s.theta)).abs() / scale;
            if !(last <= tolerance) {
                settled = None;
            } else if settled.is_none() {
                settled = Some(s.t);
            }
        })?;
        settled.ok_or_else(|| Error::NotConverged {
            item: format!(
                "settling onto the periodic orbit within {} s: |θ̇ − θ̇*(θ)|/|Θ/T| at the last sample",
                self.options.duration
            ),
            iterations: count,
            residual: last,
        })
    }

    fn check_periodic(&self, o: &PeriodicOptions) -> Result<()> {
        check_options(o)?;
        if let Some((i, e)) = self
            .events
            .iter()
            .enumerate()
            .find(|(_, e)| matches!(e.handler(), Handler::Stop))
        {
            return Err(Error::InvalidParameter {
                item: format!("periodic orbit: user event {i} ({})", e.name()),
                value: i as f64,
                reason: "a Stop event would end the period early",
            });
        }
        Ok(())
    }

    /// P(θ̇₀) and P′(θ̇₀) over the period from θ₀; the extrema of θ̇ too when `extrema`.
    fn return_map(&self, theta0: f64, period: f64, omega0: f64, extrema: bool) -> Result<Pass> {
        let theta_end = theta0 + period;
        let abort = RefCell::new(None);
        let mut sys = PeriodSystem {
            eom: self.eom,
            cfg: self.eom.linkage().configuration(),
            user: &self.events,
            theta_end,
            sign: period.signum(),
            extrema,
            abort: &abort,
        };
        let mut var = Variation {
            eom: self.eom,
            cfg: self.eom.linkage().configuration(),
            user: &self.events,
            integral: 0.0,
            jumps: 1.0,
            range: (omega0, omega0),
        };
        var.eom.linkage().solve(theta0, &mut var.cfg)?;
        let i0 = self.eom.inertia_terms(&var.cfg).0;
        let limit = STALL_TIME_FACTOR * (period / omega0).abs();
        let observer = |r: Report<'_>| {
            if abort.borrow().is_some() {
                return;
            }
            let done = match r {
                Report::Step(s) => var.step(s),
                Report::Event(e) => var.event(e),
            };
            if let Err(e) = done {
                *abort.borrow_mut() = Some(e);
            }
        };
        let out = integrate(
            self.options.method,
            &mut sys,
            [theta0, omega0],
            limit,
            observer,
        );
        let out = out
            .and_then(|o| abort.borrow_mut().take().map_or(Ok(o), Err))
            .map_err(|e| self.diagnose(e))?;
        if out.termination
            != (Termination::Event {
                index: self.events.len(),
            })
        {
            return Err(Error::Stalled {
                theta0,
                omega0,
                theta_end,
                theta: out.y[0],
                omega: out.y[1],
                t: out.t,
            });
        }
        // The event lies within its tolerance past θ₀ + Θ: one Taylor term in θ moves θ̇ and
        // t there exactly.
        let [theta, omega] = out.y;
        let alpha = self
            .eom
            .terms(out.t, theta, omega, &mut var.cfg)?
            .acceleration;
        let dtheta = theta_end - theta;
        let omega1 = omega + alpha / omega * dtheta;
        var.eom.linkage().solve(theta_end, &mut var.cfg)?;
        let i1 = self.eom.inertia_terms(&var.cfg).0;
        Ok(Pass {
            omega1,
            time: out.t + dtheta / omega,
            slope: (i0 * omega0) / (i1 * omega1) * var.integral.exp() * var.jumps,
            range: var.range,
        })
    }

    /// The samples of one period from θ₀ at θ̇₀ that takes `time` s, with the energy
    /// bookkeeping of [`Simulation::run`] (the user's maps booked as impact losses).
    fn orbit_samples(
        &self,
        theta0: f64,
        period: f64,
        omega0: f64,
        time: f64,
    ) -> Result<(Vec<Sample>, Vec<EventHit>)> {
        let options = SimulationOptions {
            duration: 2.0 * time,
            output_interval: self.options.output_interval.min(time / 256.0),
            method: self.options.method,
        };
        let initial = InitialState::new(theta0, omega0);
        let abort = RefCell::new(None);
        let mut sys = PeriodSystem {
            eom: self.eom,
            cfg: self.eom.linkage().configuration(),
            user: &self.events,
            theta_end: theta0 + period,
            sign: period.signum(),
            extrema: false,
            abort: &abort,
        };
        let (mut samples, mut events) = (Vec::new(), Vec::new());
        let model = Single {
            eom: self.eom,
            events: &self.events,
        };
        let sink = |r: Record<'_, Single<'_, GeneralisedEom<L>>>| match r {
            Record::Sample { sample, .. } => samples.push(sample.clone()),
            Record::Event { hit, .. } => events.push(hit.clone()),
        };
        let mut ledger = Ledger::new(&model, initial, &options, Bookkeeping::default(), sink);
        ledger.start(&model, [theta0, omega0])?;
        let n = self.events.len();
        let observer = |r: Report<'_>| {
            if abort.borrow().is_some() {
                return;
            }
            let done = match r {
                Report::Step(s) => ledger.step(&model, s),
                Report::Event(e) if e.index < n => {
                    let tr = match e.action {
                        EventAction::Stop => Transition::Stop,
                        EventAction::Continue => Transition::Continue,
                        EventAction::Reset(y) => Transition::Map(y),
                    };
                    let name = self.events[e.index].name().to_string();
                    ledger.event(&model, e, name, tr)
                }
                Report::Event(_) => Ok(()),
            };
            if let Err(e) = done {
                *abort.borrow_mut() = Some(e);
            }
        };
        let y0 = [theta0, omega0];
        integrate(options.method, &mut sys, y0, options.duration, observer)
            .and_then(|o| abort.borrow_mut().take().map_or(Ok(o), Err))
            .map_err(|e| self.diagnose(e))?;
        drop(ledger);
        let s = period.signum();
        samples.retain(|p| s * (p.theta - (theta0 + period)) < 0.0);
        events.retain(|e| s * (e.before[0] - (theta0 + period)) < 0.0);
        Ok((samples, events))
    }
}
