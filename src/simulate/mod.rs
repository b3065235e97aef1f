//! A simulation run of any [`GeneralisedEom`]: initial state, time span, output grid,
//! integrator, user events → a [`Trajectory`] with energies, the work of every load and the
//! run's own energy balance.
//!
//! **Energy bookkeeping** (see `docs/theory.md`, "The simulation driver's energy
//! bookkeeping"). Each load contributes a potential Vₖ (gravity, springs, point forces)
//! and/or a non-conservative moment Q_nc,k (drives, dampers; [`Load::non_conservative`]).
//! The driver integrates the power Q_nc,k·θ̇ of every load by 3-point Gauss–Legendre
//! quadrature on each step's dense output (exact for polynomials of degree 5, so its
//! error is of the integrator's order; one linkage solve per node). When the run has no
//! user events, the linkage reports unwrapped angles ([`Linkage::unwrapped_angles`]) and
//! every load is wholly conservative or has an exact [`Load::work`] (a constant torque),
//! the work is that exact W(start → sample) instead and the steps need no quadrature.
//! Mapped events book their change of kinetic + potential energy as impact loss. Then
//!
//! B = T + V + impact losses − W_nc
//!
//! is constant along an exact solution; the largest |B − B₀| over the samples and the final
//! state is the run's [`Trajectory::energy_balance_error`].
//!
//! A failed run returns a [`SimulationFailure`] with the error, the last time and state
//! reached and the samples up to there. [`Simulation::run_with`] streams the samples to a
//! callback and stores none (memory stays bounded for any duration).
//! [`Simulation::periodic_orbit`] finds the periodic steady state of an autonomous model
//! directly, as the fixed point of the return map over one period of the input. Same inputs give
//! bit-identical outputs: nothing depends on addresses, threads or clocks.
//!
//! # Example: a pendulum-like four-bar under gravity
//! ```
//! use linkdyn::simulate::{Simulation, SimulationOptions, InitialState};
//! use linkdyn::{reference, Assembly, GeneralisedEom, Gravity, MassProperties, Vec2};
//! let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.5)?;
//! let masses = vec![
//!     MassProperties::massless(),
//!     MassProperties::uniform_bar(0.1, Vec2::zeros(), Vec2::new(0.03, 0.0))?,
//!     MassProperties::uniform_bar(0.3, Vec2::zeros(), Vec2::new(0.09, 0.0))?,
//!     MassProperties::uniform_bar(0.2, Vec2::zeros(), Vec2::new(0.07, 0.0))?,
//! ];
//! let eom = GeneralisedEom::new(fb, masses)?.with_load(Gravity::down(9.81)?)?;
//! let options = SimulationOptions { duration: 1.0, output_interval: 0.01, ..Default::default() };
//! let run = Simulation::new(&eom, options)?.run(InitialState::at_rest(0.5))?;
//! assert_eq!(run.samples.len(), 101);
//! assert!(run.relative_balance_error() < 1e-8);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod driver;
mod events;
mod ledger;
mod periodic;
mod phases;
mod table;
mod trajectory;

pub use driver::{run_phases, Bookkeeping, EventStorage, Record, WorkBooking, Workspace};
pub use events::{EventFunction, EventHit, Handler, HitAction, StateMap, UserEvent};
pub use periodic::{
    phases_periodic_orbit, phases_settling_time, OnUnstable, PeriodicOptions, PeriodicOrbit,
    NEUTRAL_BAND, RATE_DIFFERENCE_STEP, RETURN_MAP_DIFFERENCE_STEP, STALL_TIME_FACTOR,
};
pub use phases::{
    Equations, OnEvent, Phase, PhaseEvent, PhaseSet, Phases, SwitchMap, TabulatedPhase, Transition,
};
pub use table::{write_csv_row, ColumnGroup, Columns, NamedPoint, Table};
pub use trajectory::{Sample, SimulationFailure, Trajectory};

use crate::eom::{GeneralisedEom, Load, TabulatedEom, Tabulation};
use crate::error::{finite, positive};
use crate::integrate::{
    Adams, AdamsOptions, Direction, Dop853, Dopri5, Dopri5Options, Rk4, Rk4Options, State,
};
use crate::linkage::Linkage;
use crate::{Error, Result};

/// The integrator of a simulation, with its options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Adaptive Dormand–Prince 5(4) ([`Dopri5`]).
    Dopri5(Dopri5Options),
    /// Adaptive Dormand–Prince of order 8 with 7th-order dense output ([`Dop853`]), with
    /// DOPRI5's options.
    Dop853(Dopri5Options),
    /// Fixed-step classical Runge–Kutta 4 ([`Rk4`]).
    Rk4(Rk4Options),
    /// Variable-order Adams–Bashforth–Moulton ([`Adams`]).
    Adams(AdamsOptions),
}

impl Default for Method {
    /// DOPRI5 with its default options (rtol 1e-9, atol 1e-12).
    fn default() -> Self {
        Method::Dopri5(Dopri5Options::default())
    }
}

/// Most samples one run makes, t₀ sample included: 10⁷ (about 1 GB stored by
/// [`Simulation::run`], with one load). [`Simulation::new`] refuses options whose output
/// grid holds more ([`Error::TooManySamples`]), for streamed runs too: at 10⁷ a run
/// already streams gigabytes of CSV, and a mistyped interval (1e-12 s over 10 s) would
/// otherwise run without end.
pub const MAX_SAMPLES: u64 = 10_000_000;

/// Settings of a run. Defaults per field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulationOptions {
    /// Length of the run, s, ≥ 0. Default 1 s.
    pub duration: f64,
    /// Output interval Δt, s, > 0: samples at t₀ + k·Δt up to t₀ + duration. Default 1 ms.
    pub output_interval: f64,
    /// Integrator. Default DOPRI5 with default options.
    pub method: Method,
}

impl Default for SimulationOptions {
    fn default() -> Self {
        Self {
            duration: 1.0,
            output_interval: 1e-3,
            method: Method::default(),
        }
    }
}

impl SimulationOptions {
    /// Samples on the output grid t₀ + k·Δt ≤ t₀ + duration, t₀ included:
    /// ⌊duration/Δt⌋ + 1, a grid point within 1e-9·Δt of the end counting as the end (∞
    /// when the ratio overflows). At most [`MAX_SAMPLES`] for a [`Simulation`].
    ///
    /// # Example
    /// ```
    /// use linkdyn::simulate::SimulationOptions;
    /// let o = SimulationOptions { duration: 1.0, output_interval: 0.1, ..Default::default() };
    /// assert_eq!(o.sample_count(), 11.0);
    /// ```
    pub fn sample_count(&self) -> f64 {
        (self.duration / self.output_interval + 1e-9).floor() + 1.0
    }
}

/// Initial time and state of a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct InitialState {
    /// Start time t₀, s. Default 0.
    pub t: f64,
    /// Input coordinate θ₀, rad (or m).
    pub theta: f64,
    /// Input rate θ̇₀, rad/s (or m/s).
    pub omega: f64,
}

impl InitialState {
    /// At rest at θ₀ (rad or m), t₀ = 0.
    pub fn at_rest(theta: f64) -> Self {
        Self {
            t: 0.0,
            theta,
            omega: 0.0,
        }
    }

    /// At θ₀ with rate θ̇₀, t₀ = 0.
    pub fn new(theta: f64, omega: f64) -> Self {
        Self {
            t: 0.0,
            theta,
            omega,
        }
    }
}

/// A simulation of a [`GeneralisedEom`] with options and user events.
#[derive(Debug)]
pub struct Simulation<'e, L> {
    eom: &'e GeneralisedEom<L>,
    options: SimulationOptions,
    events: Vec<UserEvent>,
    /// I, C and the position-dependent moment from tables instead of a linkage solve per
    /// evaluation ([`Self::with_table`]).
    table: Option<&'e TabulatedEom>,
}

impl<'e, L: Linkage> Simulation<'e, L> {
    /// A simulation of `eom` with `options`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite duration, an output
    /// interval that is not finite and > 0, or invalid integrator options;
    /// [`Error::TooManySamples`] for more than [`MAX_SAMPLES`] samples.
    pub fn new(eom: &'e GeneralisedEom<L>, options: SimulationOptions) -> Result<Self> {
        check_options(&options)?;
        Ok(Self {
            eom,
            options,
            events: Vec::new(),
            table: None,
        })
    }

    /// The same simulation on `table` (built from this EOM, [`TabulatedEom::new`]): the
    /// run's one phase is the [`TabulatedPhase`] of the table and the EOM's loads, so θ̈,
    /// the samples' energies and the work come from the table instead of a linkage solve
    /// per evaluation. The table's interpolation error shows against the exact run, not in
    /// the balance.
    ///
    /// # Errors
    /// As [`TabulatedEom::check_loads`]: the EOM's loads are not those the table was built
    /// with.
    ///
    /// # Example
    /// ```
    /// # use linkdyn::simulate::{Simulation, SimulationOptions, InitialState};
    /// # use linkdyn::eom::{TableOptions, TabulatedEom, Extent};
    /// # use linkdyn::{reference, Assembly, GeneralisedEom, Gravity, MassProperties, Vec2};
    /// # let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.5)?;
    /// # let m = MassProperties::uniform_bar(0.1, Vec2::zeros(), Vec2::new(0.03, 0.0))?;
    /// # let eom = GeneralisedEom::new(fb, vec![m; 4])?.with_load(Gravity::down(9.81)?)?;
    /// let turn = TableOptions { extent: Extent::Periodic, ..Default::default() };
    /// let table = TabulatedEom::new(&eom, 0.5, 0.5 + std::f64::consts::TAU, &turn)?;
    /// let run = Simulation::new(&eom, SimulationOptions::default())?
    ///     .with_table(&table)?
    ///     .run(InitialState::at_rest(0.5))?;
    /// assert!(run.relative_balance_error() < 1e-6);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn with_table(mut self, table: &'e TabulatedEom) -> Result<Self> {
        table.check_loads(self.eom.loads())?;
        self.table = Some(table);
        Ok(self)
    }

    /// Adds a user event.
    pub fn with_event(mut self, event: UserEvent) -> Self {
        self.events.push(event);
        self
    }

    /// Adds a user event.
    pub fn add_event(&mut self, event: UserEvent) {
        self.events.push(event);
    }

    /// The options.
    pub fn options(&self) -> &SimulationOptions {
        &self.options
    }

    /// Runs from `initial` and stores every sample: at least the t₀ sample, at most
    /// [`MAX_SAMPLES`].
    ///
    /// # Errors
    /// A boxed [`SimulationFailure`] carrying the error (invalid initial state, a duration
    /// lost in rounding against t₀ (t₀ + duration = t₀), a dead point or
    /// closure failure of the linkage, a non-finite state, step-size underflow, too many
    /// steps, a non-positive or vanishing inertia), the last time and state reached, and
    /// the samples and events up to there.
    pub fn run(&self, initial: InitialState) -> Result<Trajectory, Box<SimulationFailure>> {
        let mut samples = Vec::new();
        match self.run_with(initial, |s| samples.push(s.clone())) {
            Ok(mut tr) => {
                tr.samples = samples;
                Ok(tr)
            }
            Err(mut f) => {
                f.samples = samples;
                Err(f)
            }
        }
    }

    /// Runs from `initial`, handing each sample to `sink` as it is made and storing none:
    /// the returned trajectory's `samples` is empty. The sample passed is reused between
    /// calls (nothing is allocated per sample).
    ///
    /// # Errors
    /// As [`Self::run`], with no samples in the failure (the sink has seen them).
    ///
    /// # Example
    /// ```
    /// # use linkdyn::simulate::{Simulation, SimulationOptions, InitialState};
    /// # use linkdyn::{reference, Assembly, GeneralisedEom, Gravity, MassProperties, Vec2};
    /// # let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.5)?;
    /// # let m = MassProperties::uniform_bar(0.1, Vec2::zeros(), Vec2::new(0.03, 0.0))?;
    /// # let eom = GeneralisedEom::new(fb, vec![m; 4])?.with_load(Gravity::down(9.81)?)?;
    /// let mut peak = 0.0_f64;
    /// let run = Simulation::new(&eom, SimulationOptions::default())?
    ///     .run_with(InitialState::at_rest(0.5), |s| peak = peak.max(s.kinetic))?;
    /// assert!(run.samples.is_empty() && peak > 0.0);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn run_with<F: FnMut(&Sample)>(
        &self,
        initial: InitialState,
        sink: F,
    ) -> Result<Trajectory, Box<SimulationFailure>> {
        let mut sink = sink;
        if let Some(table) = self.table {
            let phase = TabulatedPhase::new(table, self.eom.loads()).map_err(|error| {
                Box::new(SimulationFailure {
                    error,
                    t: initial.t,
                    state: [initial.theta, initial.omega],
                    samples: Vec::new(),
                    events: Vec::new(),
                })
            })?;
            let mut model = Single {
                eom: &phase,
                events: &self.events,
            };
            let books = Bookkeeping {
                work: self.table_booking(),
                ..Default::default()
            };
            return run_phases(
                &mut model,
                &self.options,
                books,
                initial,
                samples_to(&mut sink),
            );
        }
        let books = Bookkeeping {
            work: self.work_booking(initial.theta),
            ..Default::default()
        };
        let mut model = Single {
            eom: self.eom,
            events: &self.events,
        };
        run_phases(
            &mut model,
            &self.options,
            books,
            initial,
            samples_to(&mut sink),
        )
    }
}

/// A run's sink that hands its samples to `sink` (a [`Simulation`] reports no events).
fn samples_to<M: Phases>(sink: &mut impl FnMut(&Sample)) -> impl FnMut(Record<'_, M>) + '_ {
    move |r| {
        if let Record::Sample { sample, .. } = r {
            sink(sample)
        }
    }
}

impl<L: Linkage> Simulation<'_, L> {
    /// The exact work booking on a table where it holds for every load: no user events and
    /// every load wholly conservative or with an exact work from its factor's integral
    /// ([`Load::work_from_factor`], a constant torque); else quadrature.
    fn table_booking(&self) -> WorkBooking {
        if self.events.is_empty() {
            WorkBooking::for_table(self.eom.loads())
        } else {
            WorkBooking::Quadrature
        }
    }

    /// The exact work booking where it holds for every load and costs no quadrature: no
    /// user events (a map's work would need the quadrature's bookkeeping), a linkage that
    /// reports unwrapped angles, and every load wholly conservative or with an exact
    /// [`Load::work`] (a constant torque); else quadrature.
    fn work_booking(&self, theta: f64) -> WorkBooking {
        let mut cfg = self.eom.linkage().configuration();
        if !self.events.is_empty()
            || !self.eom.linkage().unwrapped_angles()
            || self.eom.linkage().solve(theta, &mut cfg).is_err()
        {
            return WorkBooking::Quadrature;
        }
        let exact = |l: &dyn Load| {
            l.tabulation() == Some(Tabulation::Conservative) || l.work(&cfg, &cfg).is_some()
        };
        if self.eom.loads().iter().all(|l| exact(l.as_ref())) {
            WorkBooking::Exact
        } else {
            WorkBooking::Quadrature
        }
    }
}

impl<L: Linkage> Simulation<'_, L> {
    /// A step-size underflow or step limit where I(θ) is below [`DIAGNOSED_INERTIA`] of its
    /// scale, reported as the [`Error::VanishingInertia`] that caused it: late in a run
    /// (t = 10⁴ s) the smallest step, 10⁻¹⁴·t, gives out before I reaches
    /// [`VANISHING_INERTIA`](crate::eom::VANISHING_INERTIA) of its scale.
    fn diagnose(&self, e: Error) -> Error {
        Equations::diagnose(self.eom, e, &self.eom.linkage().configuration())
    }
}

/// Checks the options of a run: duration, output interval, the sample cap, the
/// integrator's options.
pub(crate) fn check_options(options: &SimulationOptions) -> Result<()> {
    finite(|| "simulation duration (s)".into(), options.duration)?;
    crate::error::non_negative(|| "simulation duration (s)".into(), options.duration)?;
    positive(
        || "simulation output interval (s)".into(),
        options.output_interval,
    )?;
    let samples = options.sample_count();
    if !(samples <= MAX_SAMPLES as f64) {
        return Err(Error::TooManySamples {
            duration: options.duration,
            output_interval: options.output_interval,
            samples,
            limit: MAX_SAMPLES,
        });
    }
    match options.method {
        Method::Dopri5(o) => drop(Dopri5::new(o)?),
        Method::Dop853(o) => drop(Dop853::new(o)?),
        Method::Rk4(o) => drop(Rk4::new(o)?),
        Method::Adams(o) => drop(Adams::new(o)?),
    }
    Ok(())
}

/// Ratio I(θ)/scale below which a run that ran out of steps or step size is reported as
/// a vanishing inertia (the masses at less than 10⁻³ of the speed of the fastest body).
const DIAGNOSED_INERTIA: f64 = 1e-6;

/// A [`Simulation`] as the one-phase [`Phases`] model: its equations (the EOM, or its
/// table), its user events.
pub(crate) struct Single<'a, E> {
    /// The equations.
    pub(crate) eom: &'a E,
    /// The user events.
    pub(crate) events: &'a [UserEvent],
}

impl<E: Equations> Phases for Single<'_, E> {
    type Equations = E;
    fn equations(&self, _phase: usize) -> &E {
        self.eom
    }
    fn current(&self) -> usize {
        0
    }
    fn event_count(&self) -> usize {
        self.events.len()
    }
    fn events(&mut self, t: f64, y: State, _ws: &mut E::Workspace, out: &mut [f64]) -> Result<()> {
        for (o, e) in out.iter_mut().zip(self.events) {
            *o = e.value(t, y[0], y[1]);
        }
        Ok(())
    }
    fn event_direction(&self, i: usize) -> Direction {
        self.events[i].direction()
    }
    fn event_name(&self, i: usize) -> String {
        self.events[i].name().to_string()
    }
    fn on_event(
        &mut self,
        i: usize,
        t: f64,
        y: State,
        _ws: &mut E::Workspace,
    ) -> Result<Transition> {
        Ok(match self.events[i].handler() {
            Handler::Stop => Transition::Stop,
            Handler::Continue => Transition::Continue,
            Handler::Map(map) => Transition::Map(map(t, y)),
        })
    }
}
