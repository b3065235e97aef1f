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

use super::walk::walk_run_options;
use crate::eom::{TableOptions, TabulatedEom, Torque, TorqueLaw};
use crate::error::{finite, non_negative, positive};
use crate::quadruped::{bodies, Drive, Leg, Machine, WalkIntegrator, WalkOptions};
use crate::simulate::InitialState;
use crate::walking::{self, Ground, WalkSettings};
use crate::{Error, Load, Result};

pub use crate::walking::WalkTableErrors;

/// Most samples one walk stores, as [`Machine::walk`].
const MAX_SAMPLES: f64 = crate::simulate::MAX_SAMPLES as f64;

/// The walking machine's tables for one drive, gravity and slope: the walking layer's
/// [`walking::WalkTables`] of the machine as a walker — per support foot a periodic
/// [`TabulatedEom`] over one crank turn and a table of the event quantities (touch-down
/// heights of the other three feet, their horizontal offset and speed coefficient, the
/// impact cross inertias I_sj, the carriage speed coefficient). Built once, walked many
/// times: a torque sweep or other initial states reuse them.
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
#[derive(Debug)]
pub struct WalkTables {
    machine: Machine,
    drive: Drive,
    tables: walking::WalkTables,
}

/// One output sample of a tabulated walk, the support foot named by its leg: the walking
/// layer's [`walking::TabulatedWalkSample`].
pub type TabulatedWalkSample = walking::TabulatedWalkSample<Leg>;

/// The result of a tabulated walk, the feet named by their legs: the walking layer's
/// [`walking::TabulatedWalk`], the crank state at the output interval and the support
/// changes, with the same [`Switch`](crate::quadruped::Switch) records as
/// [`Machine::walk`]. Poses and ground forces are left to the exact path, which solves the
/// linkage at every sample.
pub type TabulatedWalk = walking::TabulatedWalk<Leg>;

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
        let ground = Ground {
            slope: options.slope,
            gravity: options.gravity,
        };
        Ok(Self {
            machine: machine.clone(),
            drive: options.drive,
            tables: walking::WalkTables::new(&machine.walker(options), ground, table)?,
        })
    }

    /// Interpolation errors measured at the interval midpoints when the tables were built
    /// (`eom` per support foot, LF, LR, RF, RR).
    pub fn errors(&self) -> WalkTableErrors {
        self.tables.errors().clone()
    }

    /// Intervals per crank turn of the event tables (the finest EOM table's).
    pub fn intervals(&self) -> usize {
        self.tables.intervals()
    }

    /// The tabulated EOM with foot `support` on the ground (periodic over θ ∈ [0, 2π)).
    pub fn eom(&self, support: Leg) -> &TabulatedEom {
        &self.tables.eoms()[support.index()]
    }

    /// Walks the machine on the tables: the same initial support foot, touch-down events
    /// (a falling crossing of a foot's height, located by the integrator), impact law and
    /// integrator settings as [`Machine::walk`], with I, C, M, the heights and the impact
    /// cross inertias interpolated ([`walking::WalkTables::walk`]).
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
        let support = self.machine.support_leg(options.theta0)?;
        let settings = WalkSettings {
            ground: Ground {
                slope: options.slope,
                gravity: options.gravity,
            },
            impact: options.impact,
            run: walk_run_options(&WalkOptions {
                integrator: WalkIntegrator::Dopri5,
                ..*options
            }),
            work: Default::default(),
            start: InitialState::new(options.theta0, options.omega0),
        };
        // Streamed and labelled as they come: the samples are stored once.
        let leg = |k: usize| Leg::ALL[k];
        let mut samples = Vec::with_capacity(settings.run.sample_count() as usize);
        let walk =
            self.tables
                .walk_with(support.index(), drive_load(options)?, &settings, |s| {
                    samples.push(s.label(leg))
                })?;
        let mut walk = walk.label(leg);
        walk.samples = samples;
        Ok(walk)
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

/// The machine's own load of [`Machine::eom`] for `options` (the drive torque in the
/// forward sense on its shaft against the frame) without a linkage: the tables hold none,
/// so they are `Sync` and one build can serve walks on every core.
/// [`TabulatedEom::check_loads`] holds it to the load the tables were built with.
fn drive_load(options: &WalkOptions) -> Result<Vec<Box<dyn Load>>> {
    without_friction(options)?;
    let (on, reaction) = match options.drive {
        Drive::CrankShaft => (bodies::CRANK, bodies::FRAME),
        Drive::WheelShaft => (bodies::WHEEL, bodies::FRAME),
    };
    Ok(vec![Box::new(Torque::new(
        on,
        reaction,
        TorqueLaw::Constant(-options.torque),
    )?)])
}
