//! The driver's bookkeeping: samples on the grid, the work of every load, impact losses
//! and the energy balance, across every map and switch of a run in phases.

use super::driver::{Bookkeeping, EventStorage, Record, WorkBooking, Workspace};
use super::phases::{Equations, Phases, Transition};
use super::{EventHit, HitAction, InitialState, Sample, SimulationOptions};
use crate::integrate::{EventRecord, State, StepView};
use crate::{Error, Result};

/// Gauss–Legendre nodes (on [−1, 1]) and weights, 3 points.
pub(crate) const GAUSS_3: [(f64, f64); 3] = [
    (-0.774_596_669_241_483_4, 5.0 / 9.0),
    (0.0, 8.0 / 9.0),
    (0.774_596_669_241_483_4, 5.0 / 9.0),
];

/// The observer's bookkeeping: samples on the grid, work of every load, impact losses and
/// the energy balance. Owns its own workspace (the system's is busy with stages).
pub(crate) struct Ledger<M: Phases, F> {
    sink: F,
    booking: WorkBooking,
    store_events: bool,
    pub(crate) names: Vec<String>,
    phase: usize,
    ws: Workspace<M>,
    /// The workspace at the current phase's start ([`WorkBooking::Exact`]).
    start_ws: Workspace<M>,
    /// Non-conservative moments at one point, by load (scratch).
    moments: Vec<f64>,
    /// Non-conservative work per load up to the last step end (phase start for exact
    /// booking), J.
    work_nc: Vec<f64>,
    /// Non-conservative work per load over part of a step (of a phase), J.
    partial: Vec<f64>,
    /// Potential per load at the start (0 for loads without one), J.
    v0: Vec<f64>,
    pub(crate) lost: f64,
    reference: f64,
    pub(crate) worst: f64,
    pub(crate) scale: f64,
    sample: Sample,
    t0: f64,
    dt: f64,
    t_end: f64,
    next: u64,
    last_index: u64,
    pub(crate) last: (f64, State),
    pub(crate) hits: Vec<EventHit>,
}

impl<M: Phases, F: FnMut(Record<'_, M>)> Ledger<M, F> {
    pub(crate) fn new(
        m: &M,
        initial: InitialState,
        options: &SimulationOptions,
        books: Bookkeeping,
        sink: F,
    ) -> Self {
        let phase = m.current();
        let eq = m.equations(phase);
        let n = eq.loads().len();
        // At most MAX_SAMPLES (check_options), so the index is exact.
        let last_index = (options.sample_count() - 1.0) as u64;
        Self {
            sink,
            booking: books.work,
            store_events: books.events == EventStorage::Stored,
            names: eq.loads().iter().map(|l| l.name()).collect(),
            phase,
            ws: eq.workspace(),
            start_ws: eq.workspace(),
            moments: vec![0.0; n],
            work_nc: vec![0.0; n],
            partial: vec![0.0; n],
            v0: vec![0.0; n],
            lost: 0.0,
            reference: 0.0,
            worst: 0.0,
            scale: 0.0,
            sample: Sample {
                work: vec![0.0; n],
                ..Default::default()
            },
            t0: initial.t,
            dt: options.output_interval,
            t_end: initial.t + options.duration,
            next: 0,
            last_index,
            last: (initial.t, [initial.theta, initial.omega]),
            hits: Vec::new(),
        }
    }

    /// Solves the start, records the reference energy, checks the loads of exact booking.
    pub(crate) fn start(&mut self, m: &M, y: State) -> Result<()> {
        let eq = m.equations(self.phase);
        eq.solve(y[0], &mut self.ws)?;
        for (k, v) in self.v0.iter_mut().enumerate() {
            *v = eq.potential(k, &self.ws).unwrap_or(0.0);
        }
        self.reference = energy(eq, y[1], &self.ws);
        if self.booking == WorkBooking::Exact {
            eq.non_conservative_into(self.t0, 1.0, &self.ws, &mut self.moments);
            for (k, l) in eq.loads().iter().enumerate() {
                let exact = eq.work(k, &self.ws, &self.ws).is_some();
                if !exact && (eq.potential(k, &self.ws).is_none() || self.moments[k] != 0.0) {
                    return Err(Error::InvalidParameter {
                        item: format!("exact work booking: load {k} ({})", l.name()),
                        value: k as f64,
                        reason:
                            "has a non-conservative part without an exact work; book by quadrature",
                    });
                }
            }
            self.start_ws = self.ws.clone();
        }
        Ok(())
    }

    /// The t₀ sample of a run that ended at t₀ without a step (duration 0): no step
    /// report brought it.
    pub(crate) fn start_sample(&mut self, m: &M, t: f64, y0: State) -> Result<()> {
        if self.next == 0 && t == self.t0 {
            self.emit(m, self.t0, y0)?;
            self.next = 1;
        }
        Ok(())
    }

    fn grid_time(&self, k: u64) -> f64 {
        (self.t0 + k as f64 * self.dt).min(self.t_end)
    }

    /// Non-conservative work per load over [step.t0, t] into `self.partial`, J.
    fn quadrature(&mut self, m: &M, step: &StepView, t: f64) -> Result<()> {
        self.partial.iter_mut().for_each(|w| *w = 0.0);
        let (a, half) = (step.t0(), 0.5 * (t - step.t0()));
        if !(half > 0.0) {
            return Ok(());
        }
        let eq = m.equations(self.phase);
        for (x, w) in GAUSS_3 {
            let tn = a + half * (1.0 + x);
            let y = step.interpolate(tn);
            eq.solve(y[0], &mut self.ws)?;
            eq.non_conservative_into(tn, y[1], &self.ws, &mut self.moments);
            for (p, m) in self.partial.iter_mut().zip(&self.moments) {
                *p += half * w * m * y[1];
            }
        }
        Ok(())
    }

    /// Exact work per load from the phase start to the θ solved in `self.ws`.
    fn exact_partial(&mut self, m: &M) {
        let eq = m.equations(self.phase);
        for (k, p) in self.partial.iter_mut().enumerate() {
            *p = eq.work(k, &self.start_ws, &self.ws).unwrap_or(0.0);
        }
    }

    pub(crate) fn step(&mut self, m: &M, step: &StepView) -> Result<()> {
        let quadrature = self.booking == WorkBooking::Quadrature;
        while self.next <= self.last_index {
            let t = self.grid_time(self.next);
            if t > step.t1() {
                break;
            }
            if t >= step.t0() {
                if quadrature {
                    self.quadrature(m, step, t)?;
                }
                let y = step.interpolate(t);
                self.emit(m, t, y)?;
            }
            self.next += 1;
        }
        if quadrature {
            self.quadrature(m, step, step.t1())?;
            for (w, p) in self.work_nc.iter_mut().zip(&self.partial) {
                *w += p;
            }
        }
        self.last = (step.t1(), step.y1());
        Ok(())
    }

    /// Fills the reusable sample at (t, y) with the work up to the step start plus
    /// `self.partial`, updates the balance, and hands it to the sink.
    fn emit(&mut self, m: &M, t: f64, y: State) -> Result<()> {
        let eq = m.equations(self.phase);
        eq.solve(y[0], &mut self.ws)?;
        let terms = eq.terms_at(t, y[1], &self.ws)?;
        if self.booking == WorkBooking::Exact {
            self.exact_partial(m);
        }
        let s = &mut self.sample;
        s.t = t;
        s.theta = y[0];
        s.omega = y[1];
        s.alpha = terms.acceleration;
        s.kinetic = 0.5 * terms.inertia * y[1] * y[1];
        s.potential = 0.0;
        s.non_conservative_work = 0.0;
        let mut moved_v = 0.0;
        let mut total_work = 0.0;
        for k in 0..self.v0.len() {
            let w_nc = self.work_nc[k] + self.partial[k];
            let v = eq.potential(k, &self.ws);
            let dv = v.map_or(0.0, |v| v - self.v0[k]);
            s.potential += v.unwrap_or(0.0);
            moved_v += dv;
            s.non_conservative_work += w_nc;
            s.work[k] = w_nc - dv;
            total_work += s.work[k].abs();
        }
        s.impact_loss = self.lost;
        let balance = s.kinetic + s.potential + self.lost - s.non_conservative_work;
        s.balance_error = balance - self.reference;
        self.worst = self.worst.max(s.balance_error.abs());
        self.scale = self
            .scale
            .max(s.kinetic)
            .max(moved_v.abs())
            .max(total_work)
            .max(self.lost.abs());
        (self.sink)(Record::Sample {
            sample: &self.sample,
            model: m,
            workspace: &self.ws,
        });
        Ok(())
    }

    pub(crate) fn event(
        &mut self,
        m: &M,
        e: &EventRecord,
        name: String,
        tr: Transition,
    ) -> Result<()> {
        let (action, lost) = match tr {
            Transition::Stop => (HitAction::Stopped, 0.0),
            Transition::Continue => (HitAction::Continued, 0.0),
            Transition::Map(_) => (HitAction::Mapped, self.map_loss(m, e)?),
            Transition::Switch { to, .. } => (HitAction::Switched(to), self.switch_loss(m, e, to)?),
        };
        self.lost += lost;
        self.last = (e.t, e.after);
        let hit = EventHit {
            index: e.index,
            name,
            t: e.t,
            before: e.before,
            after: e.after,
            action,
            energy_lost: lost,
        };
        (self.sink)(Record::Event {
            hit: &hit,
            model: m,
        });
        if self.store_events {
            self.hits.push(hit);
        }
        Ok(())
    }

    /// Kinetic + potential energy lost at a map within the phase, J; a map that moves θ
    /// closes the phase's exact work at θ⁻ and starts it again at θ⁺.
    fn map_loss(&mut self, m: &M, e: &EventRecord) -> Result<f64> {
        let eq = m.equations(self.phase);
        eq.solve(e.before[0], &mut self.ws)?;
        let (mut lost, v) = (
            eq.kinetic_energy(e.before[1], &self.ws),
            potential(eq, &self.ws),
        );
        // A map that keeps θ keeps V exactly: book only the kinetic change.
        if e.after[0] != e.before[0] {
            // The jump is no path of the loads: exact work up to θ⁻, then from θ⁺.
            if self.booking == WorkBooking::Exact {
                self.exact_partial(m);
                for (w, p) in self.work_nc.iter_mut().zip(&self.partial) {
                    *w += p;
                }
            }
            lost += v;
            eq.solve(e.after[0], &mut self.ws)?;
            lost -= potential(eq, &self.ws);
            if self.booking == WorkBooking::Exact {
                self.start_ws = self.ws.clone();
            }
        }
        Ok(lost - eq.kinetic_energy(e.after[1], &self.ws))
    }

    /// Energy lost at a switch to phase `to`, J; closes the phase's exact work and starts
    /// the new phase's.
    fn switch_loss(&mut self, m: &M, e: &EventRecord, to: usize) -> Result<f64> {
        let old = m.equations(self.phase);
        old.solve(e.before[0], &mut self.ws)?;
        if self.booking == WorkBooking::Exact {
            self.exact_partial(m);
            for (w, p) in self.work_nc.iter_mut().zip(&self.partial) {
                *w += p;
            }
        }
        let mut lost = old.kinetic_energy(e.before[1], &self.ws);
        let v_before = potential(old, &self.ws);
        let new = m.equations(to);
        self.ws = new.workspace();
        new.solve(e.after[0], &mut self.ws)?;
        // The same pose in both sets has the same V: book only the kinetic change.
        if e.after[0] != e.before[0] {
            lost += v_before - potential(new, &self.ws);
        }
        lost -= new.kinetic_energy(e.after[1], &self.ws);
        self.phase = to;
        if self.booking == WorkBooking::Exact {
            self.start_ws = self.ws.clone();
        }
        // The phase's samples are solved from its own reference, whatever the switch's
        // solves left (a Newton cluster's round-off then does not depend on the booking).
        self.ws = new.workspace();
        Ok(lost)
    }

    /// The balance at the final state.
    pub(crate) fn finish(&mut self, m: &M, t: f64, y: State) -> Result<()> {
        let eq = m.equations(self.phase);
        eq.solve(y[0], &mut self.ws)?;
        if self.booking == WorkBooking::Exact {
            self.exact_partial(m);
        } else {
            self.partial.iter_mut().for_each(|p| *p = 0.0);
        }
        let mut w_nc = 0.0;
        let mut moved = 0.0;
        let mut total = 0.0;
        for k in 0..self.v0.len() {
            let dv = eq.potential(k, &self.ws).map_or(0.0, |v| v - self.v0[k]);
            let w = self.work_nc[k] + self.partial[k];
            moved += dv;
            w_nc += w;
            total += (w - dv).abs();
        }
        let kinetic = eq.kinetic_energy(y[1], &self.ws);
        let balance = energy(eq, y[1], &self.ws) + self.lost - w_nc;
        self.worst = self.worst.max((balance - self.reference).abs());
        self.scale = self
            .scale
            .max(kinetic)
            .max(moved.abs())
            .max(total)
            .max(self.lost.abs());
        self.last = (t, y);
        Ok(())
    }
}

/// Potential energy of all loads at the θ solved in `ws`, J.
fn potential<E: Equations>(eq: &E, ws: &E::Workspace) -> f64 {
    (0..eq.loads().len())
        .filter_map(|k| eq.potential(k, ws))
        .sum()
}

/// Kinetic + potential energy at the θ solved in `ws`, J.
fn energy<E: Equations>(eq: &E, omega: f64, ws: &E::Workspace) -> f64 {
    eq.kinetic_energy(omega, ws) + potential(eq, ws)
}
