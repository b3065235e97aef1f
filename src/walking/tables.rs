//! Walking on tables: a walker's EOM, touch-down heights and impact cross inertias sampled
//! once per support foot over one input turn, then any number of fast walks.
//!
//! With foot s pinned, the walker's pose is a function of θ alone (its frame stands on the
//! foot and, with a wheel, on the wheel), periodic in θ with period 2π for a crank input;
//! where the foot stands and a wheel's angle only translate the machine and turn the wheel
//! about its centre, which changes no kinematic coefficient h, h_g. So one periodic table
//! per support foot serves every support phase of that foot (the periodic table refuses to
//! build if its ends disagree).

use crate::eom::{Extent, HermiteTable, MassProperties, TableErrors, TableOptions, TabulatedEom};
use crate::error::finite;
use crate::integrate::{Direction, State};
use crate::kinematics::Configuration;
use crate::linkage::Linkage;
use crate::simulate::{
    run_phases, Bookkeeping, Equations, EventStorage, Phases, Record, TabulatedPhase, Transition,
    WorkBooking,
};
use crate::walking::{landing, undoes, Ground, ImpactLaw, Landing, Switch, WalkSettings, Walker};
use crate::{Error, Load, Result};
use std::f64::consts::TAU;

/// Event-table channels per other foot: height y (m), Δx from the support foot (m), h_x of
/// the foot (m/rad), cross inertia I_sj (kg·m²).
const PER_FOOT: usize = 4;

/// Interpolation errors of [`WalkTables`], measured at every interval midpoint.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WalkTableErrors {
    /// Of each support foot's EOM, in the order of [`Walker::feet`].
    pub eom: Vec<TableErrors>,
    /// Largest absolute error of a touch-down height, m.
    pub foot_height: f64,
    /// Largest error of an impact cross inertia I_sj, relative to the largest |I_sj|.
    pub cross_inertia: f64,
}

/// One output sample of a walk on tables. The support foot is an index into
/// [`Walker::feet`], or the walker's own label (the wooden horse's legs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TabulatedWalkSample<F = usize> {
    /// Time, s.
    pub t: f64,
    /// Input θ, rad.
    pub theta: f64,
    /// Input rate, rad/s.
    pub omega: f64,
    /// Input acceleration, rad/s².
    pub alpha: f64,
    /// Support foot.
    pub support: F,
    /// Kinetic energy ½·I·θ̇² from the table, J.
    pub kinetic: f64,
}

/// A walk on tables: the input's state at the output interval and the support changes, the
/// same [`Switch`] records as [`walk`](crate::walking::walk). Poses and ground forces are
/// left to the exact walk, which solves the linkage at every sample.
#[derive(Debug, Clone, PartialEq)]
pub struct TabulatedWalk<F = usize> {
    /// Samples at the output interval.
    pub samples: Vec<TabulatedWalkSample<F>>,
    /// Support changes, in order.
    pub switches: Vec<Switch<F>>,
    /// Largest |energy-balance error| of any sample, J, of the tabulated model (kinetic +
    /// potential + impact losses − work of the loads).
    pub energy_balance_error: f64,
    /// Integrator steps accepted.
    pub steps: usize,
    /// When the walker came to rest in double support with no foot able to lift, s.
    pub stalled: Option<f64>,
}

impl TabulatedWalkSample {
    /// The same sample with the support foot labelled by `label` (a foot index → the
    /// walker's name for it).
    pub fn label<F>(&self, label: impl Fn(usize) -> F) -> TabulatedWalkSample<F> {
        TabulatedWalkSample {
            t: self.t,
            theta: self.theta,
            omega: self.omega,
            alpha: self.alpha,
            support: label(self.support),
            kinetic: self.kinetic,
        }
    }
}

impl TabulatedWalk {
    /// The same walk with the feet labelled by `label` (a foot index → the walker's name
    /// for it).
    pub fn label<F>(self, label: impl Fn(usize) -> F) -> TabulatedWalk<F> {
        TabulatedWalk {
            samples: self.samples.iter().map(|s| s.label(&label)).collect(),
            switches: self.switches.iter().map(|s| s.label(&label)).collect(),
            energy_balance_error: self.energy_balance_error,
            steps: self.steps,
            stalled: self.stalled,
        }
    }
}

/// A walker's tables on one ground line: per support foot a periodic [`TabulatedEom`] over
/// one input turn (the walker's loads with the ground's gravity last) and a table of the
/// event quantities (touch-down heights of the other feet, their offset along the ground
/// and speed coefficient, the impact cross inertias I_sj, the frame's speed coefficient).
/// Built once, walked many times: other loads of the same kinds (a torque sweep) or other
/// initial states reuse them. Holds no linkage, so it is `Send + Sync`.
#[derive(Debug, Clone)]
pub struct WalkTables {
    eoms: Vec<TabulatedEom>,
    events: Vec<HermiteTable>,
    ground: Ground,
    errors: WalkTableErrors,
}

/// The other feet than `support` of `n`, in order, into `out`.
fn others_into(n: usize, support: usize, out: &mut Vec<usize>) {
    out.clear();
    out.extend((0..n).filter(|&k| k != support));
}

impl WalkTables {
    /// Samples `walker` standing on each of its feet over θ ∈ [0, 2π) on `ground`, with
    /// `table` setting the intervals per turn (or an error target). The event quantities
    /// use the intervals the EOM tables settled on (the finest).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a walker without feet; those of [`Walker::stand`]
    /// and [`Walker::eom`]; the linkage's solve errors over the turn; the table errors of [`TabulatedEom::new`] (among them a load that cannot be
    /// tabulated, or a support linkage that is not periodic in θ).
    pub fn new<W: Walker + ?Sized>(
        walker: &W,
        ground: Ground,
        table: &TableOptions,
    ) -> Result<Self> {
        let periodic = TableOptions {
            extent: Extent::Periodic,
            ..*table
        };
        let n = walker.feet().len();
        if n == 0 {
            return Err(Error::InvalidParameter {
                item: "walk tables: feet".into(),
                value: 0.0,
                reason: "a walker needs at least one foot",
            });
        }
        let mut linkages = Vec::with_capacity(n);
        let mut eoms = Vec::with_capacity(n);
        let mut masses = Vec::new();
        for s in 0..n {
            let linkage = walker.stand(s, 0.0, 0.0, None)?;
            let eom = walker.eom(linkage.clone())?.with_load(ground.load()?)?;
            eoms.push(TabulatedEom::new(&eom, 0.0, TAU, &periodic)?);
            masses = eom.masses().to_vec();
            linkages.push(linkage);
        }
        let intervals = eoms.iter().map(TabulatedEom::intervals).max().unwrap_or(1);
        let channels = PER_FOOT * n.saturating_sub(1) + 1;
        let mut events = (0..n)
            .map(|_| HermiteTable::new(0.0, TAU, intervals, channels, Extent::Periodic))
            .collect::<Result<Vec<_>>>()?;
        let mut cfgs: Vec<Configuration> = linkages.iter().map(|l| l.configuration()).collect();
        let mut errors = WalkTableErrors {
            eom: eoms.iter().map(TabulatedEom::errors).collect(),
            ..Default::default()
        };
        let mut mids = Vec::with_capacity(intervals);
        let mut cross_scale = 0.0f64;
        for j in 0..=2 * intervals {
            let theta = match &events[..] {
                [grid, ..] if j % 2 == 0 => grid.node(j / 2),
                [grid, ..] => 0.5 * (grid.node(j / 2) + grid.node(j / 2 + 1)),
                [] => 0.0,
            };
            for (l, c) in linkages.iter().zip(cfgs.iter_mut()) {
                l.solve(theta, c)?;
            }
            let rows: Vec<Vec<(f64, f64)>> = (0..n)
                .map(|s| event_row(walker, &masses, &cfgs, s))
                .collect();
            for row in &rows {
                for i in 0..n - 1 {
                    cross_scale = cross_scale.max(row[PER_FOOT * i + 3].0.abs());
                }
            }
            if j % 2 == 0 {
                for (t, row) in events.iter_mut().zip(&rows) {
                    for (ch, &(v, d)) in row.iter().enumerate() {
                        t.set(j / 2, ch, v, d);
                    }
                }
            } else {
                mids.push((theta, rows));
            }
        }
        for (theta, rows) in &mids {
            for (t, row) in events.iter().zip(rows) {
                let c = t.locate(*theta)?;
                for i in 0..n - 1 {
                    let h = PER_FOOT * i;
                    errors.foot_height = errors.foot_height.max((c.value(h) - row[h].0).abs());
                    errors.cross_inertia = errors
                        .cross_inertia
                        .max((c.value(h + 3) - row[h + 3].0).abs() / cross_scale);
                }
            }
        }
        Ok(Self {
            eoms,
            events,
            ground,
            errors,
        })
    }

    /// Interpolation errors measured at the interval midpoints when the tables were built.
    pub fn errors(&self) -> &WalkTableErrors {
        &self.errors
    }

    /// Intervals per turn of the event tables (the finest EOM table's).
    pub fn intervals(&self) -> usize {
        self.events.first().map_or(0, HermiteTable::intervals)
    }

    /// The ground line the tables were built on.
    pub fn ground(&self) -> Ground {
        self.ground
    }

    /// The tabulated EOM standing on each foot, in the order of [`Walker::feet`].
    pub fn eoms(&self) -> &[TabulatedEom] {
        &self.eoms
    }

    /// The tabulated EOM standing on foot `support` (periodic over θ ∈ [0, 2π)).
    ///
    /// # Errors
    /// [`Error::UnknownIndex`] for a foot the walker does not have.
    pub fn eom(&self, support: usize) -> Result<&TabulatedEom> {
        self.eoms.get(support).ok_or_else(|| Error::UnknownIndex {
            kind: "foot",
            index: support,
            count: self.eoms.len(),
            item: "walk tables: support foot".into(),
        })
    }

    /// The support foot at θ (rad) by the rule of [`Walker::first_support`] on the tables:
    /// the one whose tabulated other feet stand highest (the largest lowest clearance).
    ///
    /// # Errors
    /// [`Error::OutsideTable`] for a non-finite θ.
    pub fn first_support(&self, theta: f64) -> Result<usize> {
        let mut best = (0, f64::NEG_INFINITY);
        for (s, t) in self.events.iter().enumerate() {
            let c = t.locate(theta)?;
            let lowest = (0..self.events.len() - 1)
                .map(|i| c.value(PER_FOOT * i))
                .fold(f64::INFINITY, f64::min);
            if lowest > best.1 {
                best = (s, lowest);
            }
        }
        Ok(best.0)
    }

    /// Walks on the tables from foot `support` under the walker's run-time `loads` (the
    /// kinds the tables were built with, without gravity: the tables' ground adds it) and
    /// `settings` (its ground must be the tables'), handing each sample to `sink`. The
    /// touch-downs, impact law, landing rules and integrator are those of
    /// [`walk_with`](crate::walking::walk_with), with I, C, M, the heights and the impact
    /// cross inertias interpolated. The work is booked exactly where every load allows
    /// ([`Load::work_from_factor`]), else by quadrature.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for another ground than the tables'; the loads'
    /// mismatch ([`TabulatedEom::check_loads`]); [`Error::UnknownIndex`] for an unknown
    /// support foot; the driver's and integrator's errors.
    pub fn walk_with<F: FnMut(&TabulatedWalkSample)>(
        &self,
        support: usize,
        mut loads: Vec<Box<dyn Load>>,
        settings: &WalkSettings,
        mut sink: F,
    ) -> Result<TabulatedWalk> {
        self.check_ground(settings.ground)?;
        self.eom(support)?;
        finite(|| "walk: theta0".into(), settings.start.theta)?;
        loads.push(Box::new(self.ground.load()?));
        let phases = self
            .eoms
            .iter()
            .map(|e| TabulatedPhase::new(e, &loads))
            .collect::<Result<Vec<_>>>()?;
        let mut model = TableWalk {
            tables: self,
            phases,
            support,
            others: Vec::with_capacity(self.eoms.len()),
            impact: settings.impact,
            foot_x: 0.0,
            switches: Vec::new(),
            stalled: None,
        };
        others_into(self.eoms.len(), support, &mut model.others);
        let books = Bookkeeping {
            work: WorkBooking::for_table(&loads),
            events: EventStorage::Streamed,
        };
        let run = run_phases(&mut model, &settings.run, books, settings.start, |r| {
            if let Record::Sample { sample, model, .. } = r {
                sink(&TabulatedWalkSample {
                    t: sample.t,
                    theta: sample.theta,
                    omega: sample.omega,
                    alpha: sample.alpha,
                    support: model.support,
                    kinetic: sample.kinetic,
                });
            }
        })
        .map_err(|f| f.error)?;
        Ok(TabulatedWalk {
            samples: Vec::new(),
            switches: model.switches,
            energy_balance_error: run.energy_balance_error,
            steps: run.stats.accepted,
            stalled: model.stalled,
        })
    }

    /// [`Self::walk_with`], the samples stored.
    ///
    /// # Errors
    /// As [`Self::walk_with`].
    pub fn walk(
        &self,
        support: usize,
        loads: Vec<Box<dyn Load>>,
        settings: &WalkSettings,
    ) -> Result<TabulatedWalk> {
        let mut samples = Vec::with_capacity(settings.run.sample_count() as usize);
        let mut walk = self.walk_with(support, loads, settings, |s| samples.push(*s))?;
        walk.samples = samples;
        Ok(walk)
    }

    fn check_ground(&self, ground: Ground) -> Result<()> {
        for (what, given, built) in [
            (
                "walk on tables: gravity",
                ground.gravity,
                self.ground.gravity,
            ),
            ("walk on tables: slope", ground.slope, self.ground.slope),
        ] {
            if given != built {
                return Err(Error::InvalidParameter {
                    item: format!("{what} (tables built for {built})"),
                    value: given,
                    reason: "differs from the tables; build tables for it",
                });
            }
        }
        Ok(())
    }
}

/// Event quantities standing on foot `s`, (value, d/dθ) per channel.
fn event_row<W: Walker + ?Sized>(
    walker: &W,
    masses: &[MassProperties],
    cfgs: &[Configuration],
    s: usize,
) -> Vec<(f64, f64)> {
    let feet = walker.feet();
    let cs = &cfgs[s];
    let pinned = feet[s].point.kinematics(cs);
    let mut row = Vec::with_capacity(PER_FOOT * feet.len());
    for (j, foot) in feet.iter().enumerate().filter(|&(j, _)| j != s) {
        let p = foot.point.kinematics(cs);
        row.push((p.position.y, p.h.y));
        row.push((p.position.x - pinned.position.x, p.h.x - pinned.h.x));
        row.push((p.h.x, p.h_prime.x));
        row.push(cross_inertia_and_slope(masses, cs, &cfgs[j]));
    }
    let frame = cs.body(walker.frame());
    row.push((frame.origin_h.x, frame.origin_h_prime.x));
    row
}

/// I_ab = Σ mᵢ h_gᵢ⁽ᵃ⁾·h_gᵢ⁽ᵇ⁾ + Jᵢ hᵢ⁽ᵃ⁾hᵢ⁽ᵇ⁾ and its exact derivative from h′.
fn cross_inertia_and_slope(
    masses: &[MassProperties],
    a: &Configuration,
    b: &Configuration,
) -> (f64, f64) {
    let mut v = 0.0;
    let mut d = 0.0;
    for (m, (ka, kb)) in masses.iter().zip(a.bodies().iter().zip(b.bodies())).skip(1) {
        let (pa, pb) = (ka.point(m.cg), kb.point(m.cg));
        v += m.mass * pa.h.dot(&pb.h) + m.inertia * ka.h * kb.h;
        d += m.mass * (pa.h_prime.dot(&pb.h) + pa.h.dot(&pb.h_prime))
            + m.inertia * (ka.h_prime * kb.h + ka.h * kb.h_prime);
    }
    (v, d)
}

struct TableWalk<'a> {
    tables: &'a WalkTables,
    /// The tabulated EOM per support foot, the phases of the run.
    phases: Vec<TabulatedPhase<'a>>,
    support: usize,
    /// The feet other than the support, one per event, in order.
    others: Vec<usize>,
    impact: ImpactLaw,
    /// Where the support foot stands, m.
    foot_x: f64,
    switches: Vec<Switch>,
    stalled: Option<f64>,
}

impl<'a> Phases for TableWalk<'a> {
    type Equations = TabulatedPhase<'a>;
    fn equations(&self, phase: usize) -> &TabulatedPhase<'a> {
        &self.phases[phase]
    }
    fn current(&self) -> usize {
        self.support
    }
    fn event_count(&self) -> usize {
        self.others.len()
    }
    fn events(&mut self, _t: f64, y: State, _ws: &mut f64, out: &mut [f64]) -> Result<()> {
        let c = self.tables.events[self.support].locate(y[0])?;
        for (i, o) in out.iter_mut().enumerate() {
            *o = c.value(PER_FOOT * i);
        }
        Ok(())
    }
    fn event_direction(&self, _i: usize) -> Direction {
        Direction::Falling
    }
    fn on_event(&mut self, i: usize, t: f64, y: State, _ws: &mut f64) -> Result<Transition> {
        let (from, mut to) = (self.support, self.others[i]);
        let (eom_s, eom_j) = (&self.tables.eoms[from], &self.tables.eoms[to]);
        let c = self.tables.events[from].locate(y[0])?;
        let (i_s, _) = eom_s.inertia(y[0])?;
        let (i_j, _) = eom_j.inertia(y[0])?;
        let i_js = c.value(PER_FOOT * i + 3);
        let mut omega_after = match self.impact {
            ImpactLaw::Plastic => y[1] * i_js / i_j,
            ImpactLaw::CrankSpeedContinuous => y[1],
        };
        let mut after = self.tables.events[to].locate(y[0])?;
        // The unilateral-contact rules, as in the exact walk (crate::walking::landing).
        let old_slot = if from < to { from } else { from - 1 };
        let old_height_slope = after.slope(PER_FOOT * old_slot);
        let last = self.switches.last().map(|s| (s.t, s.from, s.to));
        let chatter = undoes(last, t, from, to);
        let loads = self.phases[0].loads();
        let (outcome, rest) =
            landing(self.impact, chatter, old_height_slope * omega_after, || {
                let a_from = eom_s.terms(loads, t, y[0], 0.0)?.acceleration;
                let a_to = eom_j.terms(loads, t, y[0], 0.0)?.acceleration;
                Ok((
                    old_height_slope * a_to > 0.0,
                    c.slope(PER_FOOT * i) * a_from > 0.0,
                ))
            })?;
        if rest {
            omega_after = 0.0;
        }
        if outcome == Landing::Kept {
            // The old support keeps the load: recorded as a "switch" from → from.
            to = from;
            after = c;
        }
        let i_after = if to == from { i_s } else { i_j };
        let landing_x = self.foot_x + c.value(PER_FOOT * i + 1);
        let frame = PER_FOOT * self.others.len();
        self.switches.push(Switch {
            t,
            theta: y[0],
            from,
            to,
            omega: (y[1], omega_after),
            frame_speed: (c.value(frame) * y[1], after.value(frame) * omega_after),
            energy_lost: 0.5 * i_s * y[1] * y[1] - 0.5 * i_after * omega_after * omega_after,
            skid_speed: c.value(PER_FOOT * i + 2) * y[1],
            foot_x: landing_x,
        });
        if to != from {
            self.foot_x = landing_x;
        }
        self.support = to;
        others_into(self.phases.len(), to, &mut self.others);
        if outcome == Landing::Stalled {
            self.stalled = Some(t);
            return Ok(Transition::Stop);
        }
        Ok(Transition::Switch {
            to,
            state: [y[0], omega_after],
        })
    }
}
