//! The run driver: integrates a [`Phases`] model with one output grid, one energy
//! balance, one sample cap and one integrator choice; [`Simulation`](super::Simulation) is
//! its one-phase case.

use super::ledger::Ledger;
use super::phases::{Equations, Phases, Transition};
use super::{check_options, EventHit, InitialState, Method, Sample, SimulationFailure};
use super::{SimulationOptions, Trajectory};
use crate::error::finite;
use crate::integrate::{
    Adams, Direction, Dop853, Dopri5, EventAction, OdeSystem, Report, Rk4, State,
};
use crate::{Error, Result};
use std::cell::RefCell;

/// The workspace of a model's equations.
pub type Workspace<M> = <<M as Phases>::Equations as Equations>::Workspace;

/// How the driver books the work of the loads' non-conservative parts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WorkBooking {
    /// 3-point Gauss–Legendre quadrature of Q_nc,k·θ̇ on every step's dense output (one
    /// solve per node), for every load alike. The default.
    #[default]
    Quadrature,
    /// The exact work of every load that gives one ([`Load::work`](crate::Load::work): a
    /// constant torque), from the start of each phase and from each map that moves θ (the
    /// jump itself books no work); a load with a potential and no non-conservative part
    /// books nothing more. No solve beyond the samples; a load with a non-conservative
    /// part and no exact work is refused at the start ([`Error::InvalidParameter`]). Exact
    /// only where the linkage reports its body angles unwrapped within a phase.
    Exact,
}

impl WorkBooking {
    /// The booking of a run on tables under `loads`: exact where every load is wholly
    /// conservative or has an exact work from its factor's integral
    /// ([`Load::work_from_factor`](crate::Load::work_from_factor), a constant torque), else
    /// quadrature.
    pub fn for_table(loads: &[Box<dyn crate::Load>]) -> Self {
        let exact = |l: &dyn crate::Load| {
            l.tabulation() == Some(crate::eom::Tabulation::Conservative)
                || l.work_from_factor(0.0).is_some()
        };
        if loads.iter().all(|l| exact(l.as_ref())) {
            Self::Exact
        } else {
            Self::Quadrature
        }
    }
}

/// Whether a run keeps its events in [`Trajectory::events`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum EventStorage {
    /// Kept (and handed to the sink). The default.
    #[default]
    Stored,
    /// Handed to the sink only: memory stays bounded for a streamed run with events
    /// without end (a walk).
    Streamed,
}

/// How a run in phases keeps its books. Defaults per field.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Bookkeeping {
    /// How the work of the loads is booked. Default [`WorkBooking::Quadrature`].
    pub work: WorkBooking,
    /// Whether the events are kept. Default [`EventStorage::Stored`].
    pub events: EventStorage,
}

/// What a run hands its sink, in time order.
#[non_exhaustive]
pub enum Record<'a, M: Phases> {
    /// A sample on the grid, with the model (in the sample's phase) and the workspace
    /// solved at the sample's θ.
    Sample {
        /// The sample.
        sample: &'a Sample,
        /// The model.
        model: &'a M,
        /// Solved at `sample.theta` by the phase's equations.
        workspace: &'a Workspace<M>,
    },
    /// An event, after the model handled it.
    Event {
        /// The event.
        hit: &'a EventHit,
        /// The model, in the phase after the event.
        model: &'a M,
    },
}

/// Runs `model` from `initial` with `options`, keeping its books by `books`, handing each
/// sample and event to `sink` and storing no samples (the trajectory's `samples` is empty).
///
/// Grid, cap and energy balance are [`Simulation`](super::Simulation)'s: samples at
/// t₀ + k·Δt, at most [`MAX_SAMPLES`](super::MAX_SAMPLES); B = T + V + impact losses −
/// W_nc booked across every map and switch ([`Transition`]).
///
/// # Errors
/// As [`Simulation::run`](super::Simulation::run), with the model's own errors.
pub fn run_phases<M: Phases, F: FnMut(Record<'_, M>)>(
    model: &mut M,
    options: &SimulationOptions,
    books: Bookkeeping,
    initial: InitialState,
    sink: F,
) -> Result<Trajectory, Box<SimulationFailure>> {
    let y0 = [initial.theta, initial.omega];
    let fail_early = |error: Error| {
        Box::new(SimulationFailure {
            error,
            t: initial.t,
            state: y0,
            samples: Vec::new(),
            events: Vec::new(),
        })
    };
    check_options(options).map_err(fail_early)?;
    check_initial(initial, options.duration).map_err(fail_early)?;
    let cell = RefCell::new(model);
    let abort = RefCell::new(None);
    let fired = RefCell::new(None);
    let mut ledger = {
        let m = cell.borrow();
        Ledger::new(&**m, initial, options, books, sink)
    };
    let started = ledger.start(&**cell.borrow(), y0);
    let mut sys = System {
        ws: {
            let m = cell.borrow();
            m.equations(m.current()).workspace()
        },
        model: &cell,
        abort: &abort,
        fired: &fired,
    };
    let t_end = initial.t + options.duration;
    let observer = |r: Report<'_>| {
        if abort.borrow().is_some() {
            return;
        }
        let m = cell.borrow();
        let done = match r {
            Report::Step(s) => ledger.step(&**m, s),
            Report::Event(e) => match fired.borrow_mut().take() {
                Some((name, tr)) => ledger.event(&**m, e, name, tr),
                None => Ok(()),
            },
        };
        if let Err(e) = done {
            *abort.borrow_mut() = Some(m.during(e, ledger.last.0, ledger.last.1));
        }
    };
    let outcome = started.and_then(|()| match options.method {
        Method::Dopri5(o) => Dopri5::new(o)?.integrate(&mut sys, initial.t, y0, t_end, observer),
        Method::Dop853(o) => Dop853::new(o)?.integrate(&mut sys, initial.t, y0, t_end, observer),
        Method::Rk4(o) => Rk4::new(o)?.integrate(&mut sys, initial.t, y0, t_end, observer),
        Method::Adams(o) => Adams::new(o)?.integrate(&mut sys, initial.t, y0, t_end, observer),
    });
    let outcome = outcome.and_then(|o| abort.borrow_mut().take().map_or(Ok(o), Err));
    let m = cell.borrow();
    let outcome = outcome.and_then(|o| ledger.start_sample(&**m, o.t, y0).map(|()| o));
    let outcome = outcome.and_then(|o| ledger.finish(&**m, o.t, o.y).map(|()| o));
    match outcome {
        Ok(o) => Ok(Trajectory {
            load_names: ledger.names,
            samples: Vec::new(),
            events: ledger.hits,
            impact_loss: ledger.lost,
            energy_balance_error: ledger.worst,
            energy_scale: ledger.scale,
            final_time: o.t,
            final_state: o.y,
            termination: o.termination,
            stats: o.stats,
        }),
        Err(e) => {
            let e = abort.borrow_mut().take().unwrap_or(e);
            Err(Box::new(SimulationFailure {
                error: m.equations(m.current()).diagnose(e, &sys.ws),
                t: ledger.last.0,
                state: ledger.last.1,
                samples: Vec::new(),
                events: ledger.hits,
            }))
        }
    }
}

fn check_initial(initial: InitialState, duration: f64) -> Result<()> {
    finite(|| "initial time t0 (s)".into(), initial.t)?;
    finite(|| "initial state θ".into(), initial.theta)?;
    finite(|| "initial state θ̇".into(), initial.omega)?;
    if duration > 0.0 && initial.t + duration == initial.t {
        // It would end at t₀ having made only the t₀ sample of a run asked to last.
        return Err(Error::InvalidParameter {
            item: format!("simulation duration (s) from t0 = {} s", initial.t),
            value: duration,
            reason: "is lost in rounding: t0 + duration = t0",
        });
    }
    Ok(())
}

/// The ODE the integrator sees: θ̈ of the current phase, its events.
struct System<'a, 'm, M: Phases> {
    model: &'a RefCell<&'m mut M>,
    ws: Workspace<M>,
    /// Set by the observer when its bookkeeping fails, so the integration stops there.
    abort: &'a RefCell<Option<Error>>,
    /// The name and transition of the event just handled, for the observer.
    fired: &'a RefCell<Option<(String, Transition)>>,
}

impl<M: Phases> OdeSystem for System<'_, '_, M> {
    fn derivative(&mut self, t: f64, y: State) -> Result<State> {
        if let Some(e) = self.abort.borrow().as_ref() {
            return Err(e.clone());
        }
        let m = self.model.borrow();
        let eq = m.equations(m.current());
        let terms = eq
            .solve(y[0], &mut self.ws)
            .and_then(|()| eq.terms_at(t, y[1], &self.ws))
            .map_err(|e| m.during(e, t, y))?;
        Ok([y[1], terms.acceleration])
    }
    fn event_count(&self) -> usize {
        self.model.borrow().event_count()
    }
    fn events(&mut self, t: f64, y: State, out: &mut [f64]) -> Result<()> {
        let mut m = self.model.borrow_mut();
        m.events(t, y, &mut self.ws, out)
            .map_err(|e| m.during(e, t, y))
    }
    fn event_direction(&self, i: usize) -> Direction {
        self.model.borrow().event_direction(i)
    }
    fn on_event(&mut self, i: usize, t: f64, y: State) -> Result<EventAction> {
        let mut m = self.model.borrow_mut();
        let name = m.event_name(i);
        let tr = m
            .on_event(i, t, y, &mut self.ws)
            .map_err(|e| m.during(e, t, y))?;
        *self.fired.borrow_mut() = Some((name, tr));
        Ok(match tr {
            Transition::Stop => EventAction::Stop,
            Transition::Continue => EventAction::Continue,
            Transition::Map(s) => EventAction::Reset(s),
            Transition::Switch { state, .. } => EventAction::Reset(state),
        })
    }
}
