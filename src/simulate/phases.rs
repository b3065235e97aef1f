//! Phases of a run: constraint sets that switch at events, each with its own equations
//! and events, and a state map at every switch (see `docs/theory.md`, "Phases").
//!
//! A run is driven by a [`Phases`] model: it names the phase the run is in, its events,
//! and at an event the [`Transition`] (stop, go on, map the state, or switch to another
//! phase with a mapped state). The driver ([`run_phases`](super::run_phases)) integrates
//! the current phase's [`Equations`], books the energy at every map and switch, and makes
//! the samples; [`Simulation`](super::Simulation) is the one-phase case. [`PhaseSet`] is a
//! ready model of fixed phases whose events name the next phase and the map
//! ([`SwitchMap`]: the plastic impact map by default).

use super::driver::Workspace;
use super::events::EventFunction;
use super::DIAGNOSED_INERTIA;
use crate::eom::{cross_inertia, GeneralisedEom, TabulatedEom, Tabulation, Terms};
use crate::integrate::{Direction, State};
use crate::kinematics::Configuration;
use crate::linkage::Linkage;
use crate::{Error, Load, Result};
use std::fmt;

/// The equations of one phase, exact ([`GeneralisedEom`]) or tabulated
/// ([`TabulatedPhase`]): θ̈ from I, C, M at a state, and the energies the driver books.
///
/// A workspace holds what a solve at θ leaves behind (a [`Configuration`] for the exact
/// equations, θ itself for a table); the driver owns one per use, so the equations stay
/// immutable.
pub trait Equations {
    /// Solver scratch and the solved state at one θ.
    type Workspace: Clone;
    /// A fresh workspace.
    fn workspace(&self) -> Self::Workspace;
    /// Solves the constraint set at θ (rad or m) into `ws`.
    ///
    /// # Errors
    /// The linkage's solve errors, or θ outside a table.
    fn solve(&self, theta: f64, ws: &mut Self::Workspace) -> Result<()>;
    /// I, C, M and θ̈ at time t (s) and rate θ̇ at the θ solved in `ws`.
    ///
    /// # Errors
    /// A non-positive, vanishing or non-finite inertia; a non-finite moment.
    fn terms_at(&self, t: f64, omega: f64, ws: &Self::Workspace) -> Result<Terms>;
    /// The loads, in the order of [`Sample::work`](super::Sample::work).
    fn loads(&self) -> &[Box<dyn Load>];
    /// Potential energy (J) of load `k` at the solved θ, `None` for a load without one.
    fn potential(&self, k: usize, ws: &Self::Workspace) -> Option<f64>;
    /// Non-conservative generalised moment of every load at the solved θ into `out`, N·m.
    fn non_conservative_into(&self, t: f64, omega: f64, ws: &Self::Workspace, out: &mut [f64]);
    /// Kinetic energy ½·I·θ̇² at the solved θ, J.
    fn kinetic_energy(&self, omega: f64, ws: &Self::Workspace) -> f64;
    /// Exact work (J) of load `k` between two solved states of this phase, when the load
    /// gives it ([`Load::work`]); default `None`.
    fn work(&self, _k: usize, _from: &Self::Workspace, _to: &Self::Workspace) -> Option<f64> {
        None
    }
    /// Cross inertia I_ab (kg·m²) between this set solved in `ws` and `other` solved in
    /// `other_ws` at the same pose, for the plastic map θ̇⁺ = θ̇⁻·I_ab/I_b.
    ///
    /// # Errors
    /// Default: [`Error::InvalidParameter`], the equations hold no velocity coefficients.
    fn cross_inertia(
        &self,
        ws: &Self::Workspace,
        other: &Self,
        other_ws: &Self::Workspace,
    ) -> Result<f64> {
        let _ = (ws, other, other_ws);
        Err(Error::InvalidParameter {
            item: "plastic switch map".into(),
            value: f64::NAN,
            reason: "these equations have no velocity coefficients; give another map",
        })
    }
    /// Rewrites a step-size underflow or step limit where the inertia vanishes at the θ
    /// solved in `ws` as the [`Error::VanishingInertia`] that caused it. Default: `error`.
    fn diagnose(&self, error: Error, ws: &Self::Workspace) -> Error {
        let _ = ws;
        error
    }
}

impl<L: Linkage> Equations for GeneralisedEom<L> {
    type Workspace = Configuration;
    fn workspace(&self) -> Configuration {
        self.linkage().configuration()
    }
    #[inline]
    fn solve(&self, theta: f64, ws: &mut Configuration) -> Result<()> {
        self.linkage().solve(theta, ws)
    }
    #[inline]
    fn terms_at(&self, t: f64, omega: f64, ws: &Configuration) -> Result<Terms> {
        GeneralisedEom::terms_at(self, t, omega, ws)
    }
    fn loads(&self) -> &[Box<dyn Load>] {
        GeneralisedEom::loads(self)
    }
    fn potential(&self, k: usize, ws: &Configuration) -> Option<f64> {
        GeneralisedEom::loads(self)[k].potential(ws, self.masses())
    }
    fn non_conservative_into(&self, t: f64, omega: f64, ws: &Configuration, out: &mut [f64]) {
        GeneralisedEom::non_conservative_into(self, t, omega, ws, out)
    }
    fn kinetic_energy(&self, omega: f64, ws: &Configuration) -> f64 {
        GeneralisedEom::kinetic_energy(self, omega, ws)
    }
    fn work(&self, k: usize, from: &Configuration, to: &Configuration) -> Option<f64> {
        GeneralisedEom::loads(self)[k].work(from, to)
    }
    fn cross_inertia(
        &self,
        ws: &Configuration,
        other: &Self,
        other_ws: &Configuration,
    ) -> Result<f64> {
        let _ = other;
        Ok(cross_inertia(self.masses(), ws, other_ws))
    }
    fn diagnose(&self, e: Error, ws: &Configuration) -> Error {
        let theta = match e {
            Error::StepSizeUnderflow { theta, .. } | Error::TooManySteps { theta, .. } => theta,
            other => return other,
        };
        let mut cfg = ws.clone();
        if self.linkage().solve(theta, &mut cfg).is_err() {
            return e;
        }
        let inertia = self.inertia_terms(&cfg).0;
        let scale = self.inertia_scale(&cfg);
        if inertia < DIAGNOSED_INERTIA * scale {
            Error::VanishingInertia {
                theta,
                inertia,
                scale,
                limit: DIAGNOSED_INERTIA,
            }
        } else {
            e
        }
    }
}

/// A [`TabulatedEom`] with the run-time loads it was built with, as the equations of a
/// phase. Its workspace is θ. The table holds the potentials' sum: it is booked on the
/// first load with [`Tabulation::Conservative`](crate::eom::Tabulation::Conservative)
/// (the first load when none is), so per-load work lumps the conservative loads.
///
/// # Example
/// ```
/// use linkdyn::eom::{TableOptions, TabulatedEom};
/// use linkdyn::simulate::{Equations, TabulatedPhase};
/// use linkdyn::{reference, Assembly, GeneralisedEom, Gravity, MassProperties, Vec2};
/// let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0)?;
/// let bar = MassProperties::uniform_bar(0.1, Vec2::zeros(), Vec2::new(0.03, 0.0))?;
/// let eom = GeneralisedEom::new(fb, vec![bar; 4])?.with_load(Gravity::down(9.81)?)?;
/// let opts = TableOptions { intervals: 256, extent: linkdyn::eom::Extent::Periodic, ..Default::default() };
/// let table = TabulatedEom::new(&eom, 0.0, std::f64::consts::TAU, &opts)?;
/// let phase = TabulatedPhase::new(&table, eom.loads())?;
/// let mut ws = phase.workspace();
/// phase.solve(0.5, &mut ws)?;
/// assert!(phase.terms_at(0.0, 1.0, &ws)?.inertia > 0.0);
/// # Ok::<(), linkdyn::Error>(())
/// ```
pub struct TabulatedPhase<'a> {
    table: &'a TabulatedEom,
    loads: &'a [Box<dyn Load>],
    potential_load: usize,
}

impl fmt::Debug for TabulatedPhase<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("TabulatedPhase")
            .field("loads", &self.loads.len())
            .field("potential_load", &self.potential_load)
            .finish_non_exhaustive()
    }
}

impl<'a> TabulatedPhase<'a> {
    /// The table with its loads.
    ///
    /// # Errors
    /// As [`TabulatedEom::check_loads`].
    pub fn new(table: &'a TabulatedEom, loads: &'a [Box<dyn Load>]) -> Result<Self> {
        table.check_loads(loads)?;
        let potential_load = loads
            .iter()
            .position(|l| l.tabulation() == Some(Tabulation::Conservative))
            .unwrap_or(0);
        Ok(Self {
            table,
            loads,
            potential_load,
        })
    }

    /// The table.
    pub fn table(&self) -> &'a TabulatedEom {
        self.table
    }
}

impl Equations for TabulatedPhase<'_> {
    type Workspace = f64;
    fn workspace(&self) -> f64 {
        0.0
    }
    #[inline]
    fn solve(&self, theta: f64, ws: &mut f64) -> Result<()> {
        *ws = theta;
        Ok(())
    }
    #[inline]
    fn terms_at(&self, t: f64, omega: f64, ws: &f64) -> Result<Terms> {
        self.table.terms(self.loads, t, *ws, omega)
    }
    fn loads(&self) -> &[Box<dyn Load>] {
        self.loads
    }
    /// The table's potential of all conservative loads, booked on the first of them; the
    /// others' 0 (their share is in it).
    fn potential(&self, k: usize, ws: &f64) -> Option<f64> {
        if k == self.potential_load {
            return self.table.potential_energy(*ws).ok();
        }
        let conservative = self.loads.get(k)?.tabulation() == Some(Tabulation::Conservative);
        conservative.then_some(0.0)
    }
    fn non_conservative_into(&self, t: f64, omega: f64, ws: &f64, out: &mut [f64]) {
        // θ was checked by the solve's terms; outside a table every moment reads 0.
        if self
            .table
            .non_conservative_into(self.loads, (t, *ws, omega), out)
            .is_err()
        {
            out.iter_mut().for_each(|o| *o = 0.0);
        }
    }
    fn kinetic_energy(&self, omega: f64, ws: &f64) -> f64 {
        self.table
            .inertia(*ws)
            .map_or(f64::NAN, |(i, _)| 0.5 * i * omega * omega)
    }
    /// A factor load's [`Load::work_from_factor`] on the table's exact integral of its
    /// factor ([`TabulatedEom::factor_integral`]).
    fn work(&self, k: usize, from: &f64, to: &f64) -> Option<f64> {
        let integral = self.table.factor_integral(k, *from, *to).ok()??;
        self.loads.get(k)?.work_from_factor(integral)
    }
}

/// What the run does at an event of a [`Phases`] model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Transition {
    /// End the run here.
    Stop,
    /// Go on in the same phase with the same state.
    Continue,
    /// Go on in the same phase from this state; the driver books the change of kinetic
    /// plus potential energy as impact loss.
    Map(State),
    /// The model has switched to phase `to` ([`Phases::current`] returns it); go on from
    /// `state`. The driver books the kinetic energy before (old phase) minus after (new
    /// phase), plus the change of potential energy when θ changed.
    Switch {
        /// The new phase.
        to: usize,
        /// The state after the switch map.
        state: State,
    },
}

/// A model of a run in phases: the current phase's equations and events, and what happens
/// at an event. Phases are numbered by the model; a model that builds its phases as it
/// goes (a walker pinned where its foot lands) may reuse numbers, as long as
/// [`Phases::equations`] of the phase left at a switch still answers until the next one.
pub trait Phases {
    /// The equations of every phase.
    type Equations: Equations;
    /// The equations of phase `phase`.
    fn equations(&self, phase: usize) -> &Self::Equations;
    /// The phase the run is in.
    fn current(&self) -> usize;
    /// Number of event functions of the current phase.
    fn event_count(&self) -> usize;
    /// The values of the current phase's event functions at (t, θ, θ̇) into `out`. `ws` is
    /// the integrator's workspace of the current equations (solved at some earlier state);
    /// a model may solve into it.
    ///
    /// # Errors
    /// The model's (a solve at θ).
    fn events(&mut self, t: f64, y: State, ws: &mut Workspace<Self>, out: &mut [f64])
        -> Result<()>;
    /// Direction of event `i`'s crossings that count. Default: either.
    fn event_direction(&self, _i: usize) -> Direction {
        Direction::Either
    }
    /// The name of event `i` for [`EventHit`](super::EventHit). Default `event <i>`.
    fn event_name(&self, i: usize) -> String {
        format!("event {i}")
    }
    /// What happens at event `i`, located at (t, y). `ws` is the integrator's workspace, as
    /// for [`Self::events`]; at a [`Transition::Switch`] it goes on to the new phase as the
    /// model leaves it, so a model must leave there a workspace of the new phase's
    /// equations (a fresh one, or one solved at the state after the switch).
    ///
    /// # Errors
    /// The model's.
    fn on_event(
        &mut self,
        i: usize,
        t: f64,
        y: State,
        ws: &mut Workspace<Self>,
    ) -> Result<Transition>;
    /// Adds the model's context to an error at (t, y). Default: the error itself.
    fn during(&self, error: Error, _t: f64, _y: State) -> Error {
        error
    }
}

/// The state map of a [`PhaseSet`] switch.
pub enum SwitchMap {
    /// The plastic impact map between the two constraint sets at the same pose,
    /// θ̇⁺ = θ̇⁻·I_ab/I_b (DESIGN §2): never gains energy. The default.
    Plastic,
    /// θ̇⁺ = −e·θ̇⁻ (a rebound at a stop with restitution 0 ≤ e ≤ 1), θ kept.
    Restitution(f64),
    /// State kept (a switch of equations that does not change the velocities: a clutch
    /// that releases).
    Keep,
    /// Any map (t, \[θ⁻, θ̇⁻\]) → \[θ⁺, θ̇⁺\].
    Custom(super::StateMap),
}

impl fmt::Debug for SwitchMap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SwitchMap::Plastic => write!(f, "Plastic"),
            SwitchMap::Restitution(e) => write!(f, "Restitution({e})"),
            SwitchMap::Keep => write!(f, "Keep"),
            SwitchMap::Custom(_) => write!(f, "Custom(..)"),
        }
    }
}

/// What a [`PhaseEvent`] does.
#[derive(Debug)]
pub enum OnEvent {
    /// End the run.
    Stop,
    /// Record it and go on.
    Continue,
    /// Switch to phase `to` (it may be the same phase) through `map`.
    Switch {
        /// The next phase (index into the [`PhaseSet`]).
        to: usize,
        /// The state map.
        map: SwitchMap,
    },
}

/// An event of one phase of a [`PhaseSet`]: g(t, θ, θ̇) crossing zero in `direction`.
pub struct PhaseEvent {
    /// Name, for reports.
    pub name: String,
    /// The crossings that count.
    pub direction: Direction,
    /// g(t, θ, θ̇).
    pub function: EventFunction,
    /// What happens.
    pub action: OnEvent,
}

impl PhaseEvent {
    /// An event named `name` with function `g`, crossings in `direction`, action `action`.
    pub fn new(
        name: &str,
        direction: Direction,
        g: impl Fn(f64, f64, f64) -> f64 + Send + Sync + 'static,
        action: OnEvent,
    ) -> Self {
        Self {
            name: name.to_string(),
            direction,
            function: Box::new(g),
            action,
        }
    }
}

impl fmt::Debug for PhaseEvent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("PhaseEvent")
            .field("name", &self.name)
            .field("direction", &self.direction)
            .field("action", &self.action)
            .finish_non_exhaustive()
    }
}

/// A phase of a [`PhaseSet`]: equations and events.
#[derive(Debug)]
pub struct Phase<E> {
    /// The equations.
    pub equations: E,
    /// The events.
    pub events: Vec<PhaseEvent>,
}

/// A fixed set of phases whose events name the next phase and the state map: a press that
/// strikes its stop, a clutch that engages at a speed, a ratchet.
///
/// # Example: a pendulum-like four-bar that rebounds from a stop at θ = 0.2 rad
/// ```
/// use linkdyn::integrate::Direction;
/// use linkdyn::simulate::{run_phases, InitialState, OnEvent, Phase, PhaseEvent, PhaseSet};
/// use linkdyn::simulate::{SimulationOptions, SwitchMap, Bookkeeping};
/// use linkdyn::{reference, Assembly, GeneralisedEom, Gravity, MassProperties, Vec2};
/// let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.5)?;
/// let bar = MassProperties::uniform_bar(0.1, Vec2::zeros(), Vec2::new(0.03, 0.0))?;
/// let eom = GeneralisedEom::new(fb, vec![bar; 4])?.with_load(Gravity::down(9.81)?)?;
/// let stop = PhaseEvent::new("stop", Direction::Either, |_, theta, _| theta - 0.2,
///     OnEvent::Switch { to: 0, map: SwitchMap::Restitution(0.5) });
/// let mut set = PhaseSet::new(vec![Phase { equations: eom, events: vec![stop] }], 0)?;
/// let options = SimulationOptions { duration: 0.5, output_interval: 0.01, ..Default::default() };
/// let run = run_phases(&mut set, &options, Bookkeeping::default(), InitialState::at_rest(0.5), |_| {})?;
/// assert!(run.events.iter().all(|e| e.energy_lost >= 0.0));
/// assert!(run.relative_balance_error() < 1e-8);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug)]
pub struct PhaseSet<E: Equations> {
    phases: Vec<Phase<E>>,
    current: usize,
    scratch: Vec<E::Workspace>,
}

impl<E: Equations> PhaseSet<E> {
    /// The phases, starting in phase `start`.
    ///
    /// # Errors
    /// [`Error::UnknownIndex`] for a start phase or a switch target that does not exist;
    /// [`Error::InvalidParameter`] for a restitution outside [0, 1].
    pub fn new(phases: Vec<Phase<E>>, start: usize) -> Result<Self> {
        let count = phases.len();
        let unknown = |index: usize, item: &str| Error::UnknownIndex {
            kind: "phase",
            index,
            count,
            item: item.into(),
        };
        if start >= count {
            return Err(unknown(start, "phase set: start phase"));
        }
        for p in &phases {
            for e in &p.events {
                if let OnEvent::Switch { to, map } = &e.action {
                    if *to >= count {
                        return Err(unknown(*to, &format!("phase set: event {}", e.name)));
                    }
                    if let SwitchMap::Restitution(r) = map {
                        if !(0.0..=1.0).contains(r) {
                            return Err(Error::InvalidParameter {
                                item: format!("phase set: restitution of event {}", e.name),
                                value: *r,
                                reason: "must lie in [0, 1]",
                            });
                        }
                    }
                }
            }
        }
        let scratch = phases.iter().map(|p| p.equations.workspace()).collect();
        Ok(Self {
            phases,
            current: start,
            scratch,
        })
    }

    /// The phases.
    pub fn phases(&self) -> &[Phase<E>] {
        &self.phases
    }

    /// θ̇⁺ of the plastic map from phase `from` to `to` at θ with θ̇⁻ = `omega`.
    fn plastic(&mut self, from: usize, to: usize, theta: f64, omega: f64) -> Result<f64> {
        self.phases[from]
            .equations
            .solve(theta, &mut self.scratch[from])?;
        self.phases[to]
            .equations
            .solve(theta, &mut self.scratch[to])?;
        let (a, b) = (&self.phases[from].equations, &self.phases[to].equations);
        let i_ab = a.cross_inertia(&self.scratch[from], b, &self.scratch[to])?;
        let i_b = b.cross_inertia(&self.scratch[to], b, &self.scratch[to])?;
        if !(i_b > 0.0) {
            return Err(Error::NonPositiveInertia {
                theta,
                inertia: i_b,
            });
        }
        Ok(omega * i_ab / i_b)
    }
}

impl<E: Equations> Phases for PhaseSet<E> {
    type Equations = E;
    fn equations(&self, phase: usize) -> &E {
        &self.phases[phase].equations
    }
    fn current(&self) -> usize {
        self.current
    }
    fn event_count(&self) -> usize {
        self.phases[self.current].events.len()
    }
    fn events(&mut self, t: f64, y: State, _ws: &mut E::Workspace, out: &mut [f64]) -> Result<()> {
        for (o, e) in out.iter_mut().zip(&self.phases[self.current].events) {
            *o = (e.function)(t, y[0], y[1]);
        }
        Ok(())
    }
    fn event_direction(&self, i: usize) -> Direction {
        self.phases[self.current].events[i].direction
    }
    fn event_name(&self, i: usize) -> String {
        self.phases[self.current].events[i].name.clone()
    }
    fn on_event(
        &mut self,
        i: usize,
        t: f64,
        y: State,
        ws: &mut E::Workspace,
    ) -> Result<Transition> {
        let from = self.current;
        let (to, state) = match &self.phases[from].events[i].action {
            OnEvent::Stop => return Ok(Transition::Stop),
            OnEvent::Continue => return Ok(Transition::Continue),
            OnEvent::Switch { to, map } => match map {
                SwitchMap::Keep => (*to, y),
                SwitchMap::Restitution(e) => (*to, [y[0], -e * y[1]]),
                SwitchMap::Custom(f) => (*to, f(t, y)),
                SwitchMap::Plastic => {
                    let to = *to;
                    (to, [y[0], self.plastic(from, to, y[0], y[1])?])
                }
            },
        };
        self.current = to;
        *ws = self.phases[to].equations.workspace();
        Ok(Transition::Switch { to, state })
    }
}
