//! Walking on tables: the machine's EOM, touch-down heights and impact cross inertias
//! sampled once per support foot over one crank turn, then any number of fast walks.
//!
//! With foot s pinned, the pose of the machine is a function of θ alone (the frame pose is
//! closed form from the foot and the wheel on the ground), periodic in θ with period 2π;
//! where the foot stands and the wheel angle only translate the machine and rotate the
//! wheel about its centre, which changes no kinematic coefficient h, h_g. So one periodic
//! table per support foot serves every support phase of that foot (a test checks this
//! against linkages pinned elsewhere with other wheel angles, and the periodic table
//! refuses to build if its ends disagree).

use super::walk::{others, undoes};
use crate::eom::{
    Extent, Gravity, HermiteTable, TableErrors, TableOptions, TabulatedEom, Torque, TorqueLaw,
};
use crate::error::{finite, non_negative, positive};
use crate::integrate::{Direction, Dopri5Options, State};
use crate::kinematics::Configuration;
use crate::linkage::Linkage;
use crate::quadruped::{bodies, Drive, ImpactLaw, Leg, Machine, Switch, WalkOptions};
use crate::simulate::{
    run_phases, Bookkeeping, Equations, EventStorage, InitialState, Method, Phases, Record,
    SimulationOptions, TabulatedPhase, Transition, WorkBooking,
};
use crate::walking::{landing, Landing};
use crate::{Error, Load, Result};
use std::f64::consts::TAU;

/// Most samples one walk stores, as [`Machine::walk`].
const MAX_SAMPLES: f64 = crate::simulate::MAX_SAMPLES as f64;
/// Event-table channels per other foot: height y (m), Δx from the support foot (m), h_x of
/// the foot (m/rad), cross inertia I_sj (kg·m²).
const PER_FOOT: usize = 4;
/// Event-table channel of the carriage coefficient: d(x of crank axis A)/dθ, m/rad.
const CARRIAGE: usize = 3 * PER_FOOT;
/// Event-table channel of the drive angle (its shaft relative to the frame, rad) less its
/// drift over a turn, drift·θ: periodic, so the drive's work is exact on the tables.
const DRIVE: usize = CARRIAGE + 1;
/// Event-table channels.
const CHANNELS: usize = DRIVE + 1;

/// Interpolation errors of [`WalkTables`], measured at every interval midpoint.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WalkTableErrors {
    /// Of each support foot's EOM (LF, LR, RF, RR).
    pub eom: [TableErrors; 4],
    /// Largest absolute error of a touch-down height, m.
    pub foot_height: f64,
    /// Largest error of an impact cross inertia I_sj, relative to the largest |I_sj|.
    pub cross_inertia: f64,
}

struct SupportTables {
    eom: TabulatedEom,
    events: HermiteTable,
    /// Drift of the drive angle per radian of θ over a turn.
    drift: f64,
}

/// The drive's bodies (shaft, frame).
fn drive_bodies(drive: Drive) -> (usize, usize) {
    match drive {
        Drive::CrankShaft => (bodies::CRANK, bodies::FRAME),
        Drive::WheelShaft => (bodies::WHEEL, bodies::FRAME),
    }
}

/// The drive angle in `cfg` and its coefficient, (rad, rad/rad).
fn drive_angle(drive: Drive, cfg: &Configuration) -> (f64, f64) {
    let (on, frame) = drive_bodies(drive);
    let (a, b) = (cfg.body(on), cfg.body(frame));
    (a.angle - b.angle, a.h - b.h)
}

/// The walking machine's tables for one drive, gravity and slope: per support foot a
/// periodic [`TabulatedEom`] over one crank turn and a table of the event quantities
/// (touch-down heights of the other three feet, their horizontal offset and speed
/// coefficient, the impact cross inertias I_sj, the carriage speed coefficient). Built once,
/// walked many times: a torque sweep or other initial states reuse them.
///
/// # Example
/// ```
/// use linkdyn::eom::TableOptions;
/// use linkdyn::quadruped::{CrankArrangement, LegDimensions, Machine, MassAssumptions};
/// use linkdyn::quadruped::{WalkOptions, WalkTables};
/// let m = Machine::new(LegDimensions::design_n(), CrankArrangement::A, MassAssumptions::default())?;
/// // 16 384 intervals per turn follow the exact walk to 1e-8 rad; 64 keep this example short.
/// let coarse = TableOptions { intervals: 64, ..Default::default() };
/// let tables = WalkTables::new(&m, &WalkOptions::default(), &coarse)?;
/// for torque in [0.004, 0.006] {
///     let walk = tables.walk(&WalkOptions { torque, duration: 0.5, ..Default::default() })?;
///     assert!(walk.samples.last().unwrap().theta < 0.0); // walks forward: θ decreases
/// }
/// # Ok::<(), linkdyn::Error>(())
/// ```
pub struct WalkTables {
    machine: Machine,
    drive: Drive,
    gravity: f64,
    slope: f64,
    supports: Vec<SupportTables>,
    errors: WalkTableErrors,
}

impl std::fmt::Debug for WalkTables {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WalkTables")
            .field("drive", &self.drive)
            .field("gravity", &self.gravity)
            .field("slope", &self.slope)
            .field("intervals", &self.intervals())
            .field("errors", &self.errors)
            .finish_non_exhaustive()
    }
}

/// One output sample of a tabulated walk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TabulatedWalkSample {
    /// Time, s.
    pub t: f64,
    /// Crank angle relative to the frame, rad.
    pub theta: f64,
    /// Crank rate, rad/s.
    pub omega: f64,
    /// Crank acceleration, rad/s².
    pub alpha: f64,
    /// The support foot.
    pub support: Leg,
    /// Kinetic energy ½·I·θ̇² from the table, J.
    pub kinetic: f64,
}

/// The result of a tabulated walk: the crank state at the output interval and the support
/// changes, with the same [`Switch`] records as [`Machine::walk`]. Poses, ground forces and
/// the energy balance are left to the exact path ([`Machine::walk`]), which solves the
/// linkage at every sample.
#[derive(Debug, Clone, PartialEq)]
pub struct TabulatedWalk {
    /// Samples at the output interval.
    pub samples: Vec<TabulatedWalkSample>,
    /// Support changes, in order.
    pub switches: Vec<Switch>,
    /// Integrator steps accepted.
    pub steps: usize,
    /// When the machine stalled, s, as [`crate::quadruped::WalkSummary::stalled`]: two feet
    /// landed together, the plastic impact brought it to rest in double support and the
    /// drive could lift neither foot; the walk ends there (`None`: it walked the whole
    /// duration).
    pub stalled: Option<f64>,
}

impl WalkTables {
    /// Builds the tables of `machine` for the drive, gravity and slope of `options` (the
    /// torque, initial state and duration are free per walk), with `table` setting the
    /// intervals per crank turn (or an error target). The event quantities use the
    /// intervals the EOM tables settled on (the finest of the four).
    ///
    /// # Errors
    /// Invalid options (among them a bearing friction: the tables take none); the
    /// linkage's solve errors over the turn; the table errors of [`TabulatedEom::new`]
    /// (among them a support linkage that is not periodic in θ).
    pub fn new(machine: &Machine, options: &WalkOptions, table: &TableOptions) -> Result<Self> {
        without_friction(options)?;
        let periodic = TableOptions {
            extent: Extent::Periodic,
            ..*table
        };
        let mut linkages = Vec::with_capacity(4);
        let mut eoms = Vec::with_capacity(4);
        for s in Leg::ALL {
            let linkage = machine.linkage(s, 0.0, 0.0, 0.0)?.linkage;
            let eom = machine.eom(linkage.clone(), options)?;
            eoms.push(TabulatedEom::new(&eom, 0.0, TAU, &periodic)?);
            linkages.push(linkage);
        }
        let intervals = eoms.iter().map(TabulatedEom::intervals).max().unwrap_or(1);
        let mut drifts = Vec::with_capacity(4);
        for l in &linkages {
            let turn = drive_angle(options.drive, &l.solve_new(TAU)?).0;
            drifts.push((turn - drive_angle(options.drive, &l.solve_new(0.0)?).0) / TAU);
        }
        let masses = machine.masses();
        let mut events = Vec::with_capacity(4);
        for _ in Leg::ALL {
            events.push(HermiteTable::new(
                0.0,
                TAU,
                intervals,
                CHANNELS,
                Extent::Periodic,
            )?);
        }
        let mut cfgs: Vec<Configuration> = linkages.iter().map(|l| l.configuration()).collect();
        let mut mids = Vec::with_capacity(intervals);
        let mut cross_scale = 0.0f64;
        for j in 0..=2 * intervals {
            let grid = &events[0];
            let theta = if j % 2 == 0 {
                grid.node(j / 2)
            } else {
                0.5 * (grid.node(j / 2) + grid.node(j / 2 + 1))
            };
            for (l, c) in linkages.iter().zip(cfgs.iter_mut()) {
                l.solve(theta, c)?;
            }
            let rows: Vec<[(f64, f64); CHANNELS]> = Leg::ALL
                .iter()
                .map(|&s| {
                    event_row(
                        machine,
                        &masses,
                        &cfgs,
                        s,
                        (options.drive, drifts[s.index()]),
                    )
                })
                .collect();
            for row in &rows {
                for i in 0..3 {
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
        let mut errors = WalkTableErrors::default();
        for (k, e) in eoms.iter().enumerate() {
            errors.eom[k] = e.errors();
        }
        for (theta, rows) in &mids {
            for (t, row) in events.iter().zip(rows) {
                let c = t.locate(*theta)?;
                for i in 0..3 {
                    let h = PER_FOOT * i;
                    errors.foot_height = errors.foot_height.max((c.value(h) - row[h].0).abs());
                    errors.cross_inertia = errors
                        .cross_inertia
                        .max((c.value(h + 3) - row[h + 3].0).abs() / cross_scale);
                }
            }
        }
        let supports = eoms
            .into_iter()
            .zip(events)
            .zip(drifts)
            .map(|((eom, events), drift)| SupportTables { eom, events, drift })
            .collect();
        Ok(Self {
            machine: machine.clone(),
            drive: options.drive,
            gravity: options.gravity,
            slope: options.slope,
            supports,
            errors,
        })
    }

    /// Interpolation errors measured at the interval midpoints when the tables were built.
    pub fn errors(&self) -> WalkTableErrors {
        self.errors
    }

    /// Intervals per crank turn of the event tables (the finest EOM table's).
    pub fn intervals(&self) -> usize {
        self.supports.first().map_or(0, |s| s.events.intervals())
    }

    /// The tabulated EOM with foot `support` on the ground (periodic over θ ∈ [0, 2π)).
    pub fn eom(&self, support: Leg) -> &TabulatedEom {
        &self.supports[support.index()].eom
    }

    /// Walks the machine on the tables: the same initial support foot, touch-down events
    /// (a falling crossing of a foot's height, located by the integrator), impact law and
    /// integrator settings as [`Machine::walk`], with I, C, M, the heights and the impact
    /// cross inertias interpolated.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for invalid options or a drive, gravity or slope other
    /// than the tables were built for; the integrator's errors.
    pub fn walk(&self, options: &WalkOptions) -> Result<TabulatedWalk> {
        non_negative(|| "walk: duration".into(), options.duration)?;
        positive(|| "walk: output interval".into(), options.output_interval)?;
        if options.duration / options.output_interval > MAX_SAMPLES {
            return Err(Error::InvalidParameter {
                item: "walk: output interval".into(),
                value: options.output_interval,
                reason: "stores more than 10⁷ samples over the duration; raise the interval",
            });
        }
        finite(|| "walk: theta0".into(), options.theta0)?;
        finite(|| "walk: omega0".into(), options.omega0)?;
        for (what, given, built) in [
            ("walk on tables: gravity", options.gravity, self.gravity),
            ("walk on tables: slope", options.slope, self.slope),
        ] {
            if given != built {
                return Err(Error::InvalidParameter {
                    item: format!("{what} (tables built for {built})"),
                    value: given,
                    reason: "differs from the tables; build tables for it",
                });
            }
        }
        if options.drive != self.drive {
            return Err(Error::InvalidParameter {
                item: format!(
                    "walk on tables: drive {:?} (tables built for {:?})",
                    options.drive, self.drive
                ),
                value: f64::NAN,
                reason: "differs from the tables; build tables for it",
            });
        }
        let loads = run_loads(options)?;
        for s in &self.supports {
            s.eom.check_loads(&loads)?;
        }
        let support = self.machine.support_leg(options.theta0)?;
        let phases = self
            .supports
            .iter()
            .map(|s| {
                Ok(SupportPhase {
                    phase: TabulatedPhase::new(&s.eom, &loads)?,
                    tables: s,
                    torque: -options.torque,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let mut model = TableWalk {
            tables: self,
            phases,
            support,
            others: others(support),
            impact: options.impact,
            foot_x: 0.0,
            switches: Vec::new(),
            stalled: None,
        };
        let run_options = SimulationOptions {
            duration: options.duration,
            output_interval: options.output_interval,
            method: Method::Dopri5(Dopri5Options {
                rtol: options.rtol,
                atol: [1e-12, 1e-10],
                ..Default::default()
            }),
        };
        let mut samples = Vec::with_capacity(run_options.sample_count() as usize);
        let run = run_phases(
            &mut model,
            &run_options,
            Bookkeeping {
                work: WorkBooking::Exact,
                events: EventStorage::Streamed,
            },
            InitialState::new(options.theta0, options.omega0),
            |r| {
                if let Record::Sample { sample, model, .. } = r {
                    samples.push(TabulatedWalkSample {
                        t: sample.t,
                        theta: sample.theta,
                        omega: sample.omega,
                        alpha: sample.alpha,
                        support: model.support,
                        kinetic: sample.kinetic,
                    });
                }
            },
        )
        .map_err(|f| f.error)?;
        Ok(TabulatedWalk {
            samples,
            switches: model.switches,
            steps: run.stats.accepted,
            stalled: model.stalled,
        })
    }
}

/// Refuses a bearing friction: the walk on tables has no speed-dependent loads.
fn without_friction(options: &WalkOptions) -> Result<()> {
    if options.bearing_friction == 0.0 {
        return Ok(());
    }
    Err(Error::InvalidParameter {
        item: "walk on tables: bearing friction (N·m·s/rad)".into(),
        value: options.bearing_friction,
        reason: "the tables take no bearing friction; walk with Machine::walk",
    })
}

/// The loads of [`Machine::eom`] for `options` (the drive torque in the forward sense on
/// its shaft against the frame, then gravity), without a linkage: the tables hold none, so
/// they are `Sync` and one build can serve walks on every core. [`TabulatedEom::check_loads`]
/// holds them to the loads the tables were built with.
fn run_loads(options: &WalkOptions) -> Result<Vec<Box<dyn Load>>> {
    without_friction(options)?;
    let (on, reaction) = match options.drive {
        Drive::CrankShaft => (bodies::CRANK, bodies::FRAME),
        Drive::WheelShaft => (bodies::WHEEL, bodies::FRAME),
    };
    Ok(vec![
        Box::new(Torque::new(
            on,
            reaction,
            TorqueLaw::Constant(-options.torque),
        )?),
        Box::new(Gravity::on_slope(options.gravity, options.slope)?),
    ])
}

/// Event quantities with foot `s` on the ground, (value, d/dθ) per channel.
fn event_row(
    machine: &Machine,
    masses: &[crate::eom::MassProperties],
    cfgs: &[Configuration],
    s: Leg,
    (drive, drift): (Drive, f64),
) -> [(f64, f64); CHANNELS] {
    let cs = &cfgs[s.index()];
    let foot = |c: &Configuration, leg: Leg| {
        c.body(bodies::leg_link(leg.index(), 8))
            .point(machine.foot_local(leg))
    };
    let pinned = foot(cs, s);
    let mut row = [(0.0, 0.0); CHANNELS];
    for (i, j) in others(s).into_iter().enumerate() {
        let p = foot(cs, j);
        let h = PER_FOOT * i;
        row[h] = (p.position.y, p.h.y);
        row[h + 1] = (p.position.x - pinned.position.x, p.h.x - pinned.h.x);
        row[h + 2] = (p.h.x, p.h_prime.x);
        row[h + 3] = cross_inertia_and_slope(masses, cs, &cfgs[j.index()]);
    }
    let frame = cs.body(bodies::FRAME);
    row[CARRIAGE] = (frame.origin_h.x, frame.origin_h_prime.x);
    let (angle, h) = drive_angle(drive, cs);
    row[DRIVE] = (angle - drift * cs.theta(), h - drift);
    row
}

/// I_ab = Σ mᵢ h_gᵢ⁽ᵃ⁾·h_gᵢ⁽ᵇ⁾ + Jᵢ hᵢ⁽ᵃ⁾hᵢ⁽ᵇ⁾ and its exact derivative from h′.
fn cross_inertia_and_slope(
    masses: &[crate::eom::MassProperties],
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
    /// The tabulated EOM per support foot (LF, LR, RF, RR), the phases of the run.
    phases: Vec<SupportPhase<'a>>,
    support: Leg,
    others: [Leg; 3],
    impact: ImpactLaw,
    /// Where the support foot stands, m.
    foot_x: f64,
    switches: Vec<Switch>,
    /// When the machine came to rest in double support with no foot able to lift, s.
    stalled: Option<f64>,
}

impl<'a> Phases for TableWalk<'a> {
    type Equations = SupportPhase<'a>;
    fn equations(&self, phase: usize) -> &SupportPhase<'a> {
        &self.phases[phase]
    }
    fn current(&self) -> usize {
        self.support.index()
    }
    fn event_count(&self) -> usize {
        3
    }
    fn events(&mut self, _t: f64, y: State, _ws: &mut f64, out: &mut [f64]) -> Result<()> {
        let c = self.tables.supports[self.support.index()]
            .events
            .locate(y[0])?;
        for (i, o) in out.iter_mut().enumerate() {
            *o = c.value(PER_FOOT * i);
        }
        Ok(())
    }
    fn event_direction(&self, _i: usize) -> Direction {
        Direction::Falling
    }
    fn on_event(&mut self, i: usize, t: f64, y: State, _ws: &mut f64) -> Result<Transition> {
        let from = self.support;
        let (s, j) = (
            &self.tables.supports[from.index()],
            &self.tables.supports[self.others[i].index()],
        );
        let c = s.events.locate(y[0])?;
        let (i_s, _) = s.eom.inertia(y[0])?;
        let (i_j, _) = j.eom.inertia(y[0])?;
        let i_js = c.value(PER_FOOT * i + 3);
        let mut to = self.others[i];
        let mut omega_after = match self.impact {
            ImpactLaw::Plastic => y[1] * i_js / i_j,
            ImpactLaw::CrankSpeedContinuous => y[1],
        };
        let mut after = j.events.locate(y[0])?;
        // The unilateral-contact rules, as in `Machine::walk` (crate::walking::landing).
        let old_slot = others(to).iter().position(|&l| l == from).unwrap_or(0);
        let old_height_slope = after.slope(PER_FOOT * old_slot);
        let chatter = undoes(self.switches.last(), t, from, to);
        let loads = self.phases[0].phase.loads();
        let (outcome, rest) =
            landing(self.impact, chatter, old_height_slope * omega_after, || {
                let a_from = s.eom.terms(loads, t, y[0], 0.0)?.acceleration;
                let a_to = j.eom.terms(loads, t, y[0], 0.0)?.acceleration;
                Ok((
                    old_height_slope * a_to > 0.0,
                    c.slope(PER_FOOT * i) * a_from > 0.0,
                ))
            })?;
        if rest {
            omega_after = 0.0;
        }
        let stalled = outcome == Landing::Stalled;
        if outcome == Landing::Kept {
            // The old support keeps the load: recorded as a "switch" from → from.
            to = from;
            after = c;
        }
        let i_after = if to == from { i_s } else { i_j };
        let landing_x = self.foot_x + c.value(PER_FOOT * i + 1);
        self.switches.push(Switch {
            t,
            theta: y[0],
            from,
            to,
            omega: (y[1], omega_after),
            carriage_speed: (
                c.value(CARRIAGE) * y[1],
                after.value(CARRIAGE) * omega_after,
            ),
            energy_lost: 0.5 * i_s * y[1] * y[1] - 0.5 * i_after * omega_after * omega_after,
            skid_speed: c.value(PER_FOOT * i + 2) * y[1],
            foot_x: landing_x,
        });
        if to != from {
            self.foot_x = landing_x;
        }
        self.support = to;
        self.others = others(to);
        if stalled {
            self.stalled = Some(t);
            return Ok(Transition::Stop);
        }
        Ok(Transition::Switch {
            to: to.index(),
            state: [y[0], omega_after],
        })
    }
}

/// A support foot's tabulated EOM whose drive (a constant torque T, the first load) books
/// its work exactly: W = T·(angle(θ₂) − angle(θ₁)) from the event table's drive channel.
struct SupportPhase<'a> {
    phase: TabulatedPhase<'a>,
    tables: &'a SupportTables,
    /// The drive torque in the crate's sign (clockwise forward), N·m.
    torque: f64,
}

impl SupportPhase<'_> {
    fn drive_angle(&self, theta: f64) -> Option<f64> {
        let c = self.tables.events.locate(theta).ok()?;
        Some(self.tables.drift * theta + c.value(DRIVE))
    }
}

impl Equations for SupportPhase<'_> {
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
    fn terms_at(&self, t: f64, omega: f64, ws: &f64) -> Result<crate::eom::Terms> {
        self.phase.terms_at(t, omega, ws)
    }
    fn loads(&self) -> &[Box<dyn Load>] {
        self.phase.loads()
    }
    fn potential(&self, k: usize, ws: &f64) -> Option<f64> {
        self.phase.potential(k, ws)
    }
    fn non_conservative_into(&self, t: f64, omega: f64, ws: &f64, out: &mut [f64]) {
        self.phase.non_conservative_into(t, omega, ws, out)
    }
    fn kinetic_energy(&self, omega: f64, ws: &f64) -> f64 {
        self.phase.kinetic_energy(omega, ws)
    }
    fn work(&self, k: usize, from: &f64, to: &f64) -> Option<f64> {
        if k != 0 {
            return None;
        }
        Some(self.torque * (self.drive_angle(*to)? - self.drive_angle(*from)?))
    }
}
