//! Walking dynamics: the generalised EOM of the machine under its current support foot,
//! touch-down events located by the integrator, and an impact law at each switch.

use crate::eom::{GeneralisedEom, Gravity, Torque, TorqueLaw, TorsionSpringDamper};
use crate::error::{finite, non_negative};
use crate::integrate::{AdamsOptions, AdaptiveOptions};
use crate::kinematics::BodyPoint;
use crate::kinematics::Configuration;
use crate::linkage::{BodyId, PlanarLinkage};
use crate::math::Vec2;
use crate::quadruped::{bodies, Leg, Machine};
use crate::simulate::{InitialState, Method, Sample, SimulationOptions, WorkBooking};
use crate::walking::{self, Foot, Ground, WalkSettings, Walker, Wheel};
use crate::{Error, Result};

/// Most samples one walk stores (10⁷ ≈ 2 GB of [`WalkSample`]s), the cap of every
/// simulation ([`simulate::MAX_SAMPLES`](crate::simulate::MAX_SAMPLES)): a guard against an
/// output interval that would exhaust memory.
const MAX_SAMPLES: f64 = crate::simulate::MAX_SAMPLES as f64;
/// Where the drive torque acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Drive {
    /// On the crank shaft, reacting on the frame: M = T (T·(1 − h₁) in the paper's
    /// absolute crank angle).
    #[default]
    CrankShaft,
    /// On the wheel shaft, reacting on the frame: M = T·(h_wheel − h_frame).
    WheelShaft,
}

pub use crate::walking::ImpactLaw;

/// Settings of a walking run. Defaults per field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkOptions {
    /// Drive torque in the forward-walking sense (clockwise crank), N·m. Default 0.004.
    pub torque: f64,
    /// Where it acts. Default crank shaft.
    pub drive: Drive,
    /// Slope γ, rad, downhill positive. Default 0.
    pub slope: f64,
    /// Gravity, m/s². Default 9.81.
    pub gravity: f64,
    /// Impact law at support changes. Default plastic.
    pub impact: ImpactLaw,
    /// Duration, s. Default 5.
    pub duration: f64,
    /// Output interval, s. Default 1 ms.
    pub output_interval: f64,
    /// Initial crank angle relative to the frame, rad. Default 0.
    pub theta0: f64,
    /// Initial crank rate, rad/s (negative walks forward). Default 0.
    pub omega0: f64,
    /// Relative tolerance of the integrator. Default 1e-9.
    pub rtol: f64,
    /// The integrator. Default DOPRI5.
    pub integrator: WalkIntegrator,
    /// Viscous friction in the crank bearing c, N·m·s/rad: a torque −c·(θ̇_crank − θ̇_frame)
    /// on the crank and its reaction on the frame, finite and ≥ 0. Default 0. With c > 0
    /// the run books the work by quadrature (the friction has no closed-form work); the
    /// walk on tables takes none.
    pub bearing_friction: f64,
    /// Most integrator steps (accepted and rejected) before [`Error::TooManySteps`].
    /// Default 1 000 000, about 30 min of walking at the default rtol; raise it for longer
    /// streamed walks ([`Machine::walk_with`]).
    pub max_steps: usize,
}

impl Default for WalkOptions {
    fn default() -> Self {
        Self {
            torque: 0.004,
            drive: Drive::CrankShaft,
            slope: 0.0,
            gravity: 9.81,
            impact: ImpactLaw::Plastic,
            duration: 5.0,
            output_interval: 1e-3,
            theta0: 0.0,
            omega0: 0.0,
            rtol: 1e-9,
            integrator: WalkIntegrator::Dopri5,
            bearing_friction: 0.0,
            max_steps: 1_000_000,
        }
    }
}

/// The integrator of a walk. Both use the walk's `rtol` and `max_steps`, absolute
/// tolerances 1e-12 rad and 1e-10 rad/s, and locate touch-downs to 1e-12 s.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum WalkIntegrator {
    /// Dormand–Prince 5(4) ([`Dopri5`](crate::integrate::Dopri5)): six evaluations per step.
    #[default]
    Dopri5,
    /// Variable-order Adams–Bashforth–Moulton ([`Adams`](crate::integrate::Adams)): two evaluations per step, a
    /// restart at order 1 after every touch-down.
    Adams,
}

/// A support change during a walk, the feet named by their legs: the walking layer's
/// [`walking::Switch`] (the frame's speed is the carriage's, of the crank axis A, m/s).
pub type Switch = walking::Switch<Leg>;

/// One output sample of a walk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkSample {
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
    /// Crank axis A in the ground frame, m (its x is the carriage position).
    pub crank_axis: Vec2,
    /// Carriage velocity (of A), m/s.
    pub carriage_velocity: Vec2,
    /// Carriage acceleration (of A), m/s².
    pub carriage_acceleration: Vec2,
    /// Pitch of the frame, rad.
    pub pitch: f64,
    /// Feet in the ground frame (LF, LR, RF, RR), m.
    pub feet: [Vec2; 4],
    /// Ground force on the support foot (tangential x, normal y), N.
    pub foot_force: Vec2,
    /// Ground force on the wheel (tangential x, normal y), N.
    pub wheel_force: Vec2,
    /// Kinetic energy, J.
    pub kinetic: f64,
    /// Potential energy of gravity, J.
    pub potential: f64,
    /// Work done by the drive since the start, J.
    pub drive_work: f64,
}

/// The result of a walk.
#[derive(Debug, Clone, PartialEq)]
pub struct Walk {
    /// Samples at the output interval.
    pub samples: Vec<WalkSample>,
    /// Support changes, in order.
    pub switches: Vec<Switch>,
    /// Largest |E_kin + V + impact losses − drive work − E₀| over the samples, J.
    pub energy_balance_error: f64,
    /// Largest loop-closure residual of the support linkage over the samples, m
    /// ([`PlanarLinkage::residual`]).
    pub loop_residual: f64,
    /// Integrator steps accepted.
    pub steps: usize,
    /// When the machine stalled in double support, s (see [`WalkSummary::stalled`]).
    pub stalled: Option<f64>,
}

/// What a streamed walk ([`Machine::walk_with`]) hands over, in time order.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum WalkRecord<'a> {
    /// An output sample.
    Sample(&'a WalkSample),
    /// A support change.
    Switch(&'a Switch),
}

/// The totals of a walk, without its samples ([`Machine::walk_with`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkSummary {
    /// Samples handed over.
    pub samples: usize,
    /// Support changes handed over.
    pub switches: usize,
    /// Largest |E_kin + V + impact losses − drive work − E₀| over the samples, J.
    pub energy_balance_error: f64,
    /// Work done by the drive from the start to the last sample, J.
    pub drive_work: f64,
    /// Largest loop-closure residual of the support linkage over the samples, m
    /// ([`PlanarLinkage::residual`]).
    pub loop_residual: f64,
    /// Integrator steps accepted.
    pub steps: usize,
    /// When the machine stalled, s: two feet landed together (at once or in a cascade,
    /// see [`Machine::walk`]), the plastic impact brought it to rest in double support and
    /// the drive could lift neither foot; the walk ends there (`None`: it walked the whole
    /// duration).
    pub stalled: Option<f64>,
}

impl WalkSummary {
    /// The energy balance error relative to the drive work done, |ΔE|/|W| (dimensionless;
    /// infinite when no work was done and the balance is not exact).
    pub fn relative_balance_error(&self) -> f64 {
        if self.energy_balance_error == 0.0 {
            0.0
        } else {
            self.energy_balance_error / self.drive_work.abs()
        }
    }
}

/// The machine under one set of walk options as the walking layer's [`Walker`]: the four
/// feet (LF, LR, RF, RR, points of the legs' link 8), the frame, the wheel with the drive's
/// torque on its shaft, the support linkages of [`Machine::linkage`] and the EOM of
/// [`Machine::eom`] without gravity, which the layer adds on its ground line.
pub(super) struct HorseWalker<'m> {
    machine: &'m Machine,
    options: WalkOptions,
    feet: Vec<Foot>,
}

impl Walker for HorseWalker<'_> {
    fn feet(&self) -> &[Foot] {
        &self.feet
    }
    fn frame(&self) -> BodyId {
        BodyId::new(bodies::FRAME)
    }
    fn wheel(&self) -> Option<Wheel> {
        Some(Wheel {
            body: bodies::WHEEL.into(),
            radius: self.machine.dims.r11,
            shaft_torque: match self.options.drive {
                Drive::WheelShaft => -self.options.torque,
                Drive::CrankShaft => 0.0,
            },
        })
    }
    fn stand(
        &self,
        support: usize,
        theta: f64,
        foot_x: f64,
        from: Option<&Configuration>,
    ) -> Result<PlanarLinkage> {
        let leg = Leg::ALL[support];
        match from {
            Some(pose) => {
                let wheel_angle = pose.body(bodies::WHEEL).angle;
                self.machine.linkage_from(pose, leg, foot_x, wheel_angle)
            }
            None => Ok(self.machine.linkage(leg, theta, foot_x, 0.0)?.linkage),
        }
    }
    fn eom(&self, linkage: PlanarLinkage) -> Result<GeneralisedEom<PlanarLinkage>> {
        self.machine.own_loads(linkage, &self.options)
    }
    fn first_support(&self, theta: f64) -> Result<usize> {
        Ok(self.machine.support_leg(theta)?.index())
    }
}

impl HorseWalker<'_> {
    /// The wooden horse's sample from the walking layer's `walk`, the driver's `run` (the
    /// drive's work is its load 0) and the pose solved at it.
    pub(super) fn sample(
        &self,
        walk: &walking::WalkSample,
        run: &Sample,
        pose: &Configuration,
    ) -> WalkSample {
        WalkSample {
            t: walk.t,
            theta: walk.theta,
            omega: walk.omega,
            alpha: walk.alpha,
            support: Leg::ALL[walk.support],
            crank_axis: walk.frame_origin,
            carriage_velocity: walk.frame_velocity,
            carriage_acceleration: walk.frame_acceleration,
            pitch: walk.pitch,
            feet: Leg::ALL.map(|leg| self.feet[leg.index()].point.kinematics(pose).position),
            foot_force: walk.foot_force,
            wheel_force: walk.wheel_force,
            kinetic: walk.kinetic,
            potential: walk.potential,
            drive_work: run.work[0],
        }
    }
}

impl Machine {
    /// The machine under `options` as a [`Walker`].
    pub(super) fn walker(&self, options: &WalkOptions) -> HorseWalker<'_> {
        let feet = Leg::ALL
            .map(|leg| Foot {
                name: leg.abbreviation().into(),
                point: BodyPoint {
                    body: BodyId::new(bodies::leg_link(leg.index(), 8)),
                    local: self.foot_local(leg),
                },
            })
            .to_vec();
        HorseWalker {
            machine: self,
            options: *options,
            feet,
        }
    }

    /// The support linkage for foot `support` at x = `foot_x`, assembled at the pose of
    /// `from` (any solved configuration of this machine).
    ///
    /// # Errors
    /// The builder's and solver's errors.
    pub fn linkage_from(
        &self,
        from: &Configuration,
        support: Leg,
        foot_x: f64,
        wheel_angle: f64,
    ) -> Result<PlanarLinkage> {
        let theta = from.body(bodies::CRANK).angle - from.body(bodies::FRAME).angle;
        Ok(self.linkage(support, theta, foot_x, wheel_angle)?.linkage)
    }

    /// The generalised EOM of the machine on support linkage `linkage` with the drive of
    /// `options` (load 0), the bearing friction when there is one (load 1, a
    /// [`TorsionSpringDamper`] of stiffness 0 between frame and crank) and gravity on the
    /// slope of `options` (the last load).
    ///
    /// # Errors
    /// Invalid options (non-finite torque or slope, negative gravity, bearing friction not
    /// finite and ≥ 0).
    pub fn eom(
        &self,
        linkage: PlanarLinkage,
        options: &WalkOptions,
    ) -> Result<GeneralisedEom<PlanarLinkage>> {
        self.own_loads(linkage, options)?
            .with_load(Gravity::on_slope(options.gravity, options.slope)?)
    }

    /// [`Machine::eom`] without gravity.
    fn own_loads(
        &self,
        linkage: PlanarLinkage,
        options: &WalkOptions,
    ) -> Result<GeneralisedEom<PlanarLinkage>> {
        finite(|| "walk: torque".into(), options.torque)?;
        let (on, reaction) = match options.drive {
            Drive::CrankShaft => (bodies::CRANK, bodies::FRAME),
            Drive::WheelShaft => (bodies::WHEEL, bodies::FRAME),
        };
        non_negative(
            || "walk: bearing friction (N·m·s/rad)".into(),
            options.bearing_friction,
        )?;
        let eom = GeneralisedEom::new(linkage, self.masses())?.with_load(Torque::new(
            on,
            reaction,
            TorqueLaw::Constant(-options.torque),
        )?)?;
        if options.bearing_friction == 0.0 {
            return Ok(eom);
        }
        eom.with_load(TorsionSpringDamper {
            a: bodies::FRAME.into(),
            b: bodies::CRANK.into(),
            stiffness: 0.0,
            rest_angle: 0.0,
            damping: options.bearing_friction,
        })
    }

    /// Walks the machine from rest (or the given initial rate) and returns the samples,
    /// support changes, the energy balance and the loop-closure residual.
    ///
    /// Built on [`Machine::walk_with`]: the same numbers, stored.
    ///
    /// # Errors
    /// Invalid options (among them an output interval that would store more than 10⁷
    /// samples); the integrator's errors (a step-size underflow) with the time and state
    /// where they happened; the model's (a dead point, a leg that cannot assemble at a
    /// touch-down) as [`crate::Error::During`] with the time and state of the evaluation
    /// that failed ([`crate::Error::root`] unwraps them).
    ///
    /// Where two feet land together — at once, where the plastic impact would drive the
    /// old support foot back into the ground, or in a cascade of impacts alternating
    /// between them, taken at its limit once a support change undoes the last one within
    /// 1 ms — both stay down at rest (double support leaves no motion) and the drive
    /// restarts the support under which the other foot lifts; if neither lifts, the walk
    /// ends there ([`Walk::stalled`]; arrangement C of design N at t ≈ 0.122 s).
    ///
    /// # Example
    /// ```
    /// use linkdyn::quadruped::{CrankArrangement, LegDimensions, Machine, MassAssumptions, WalkOptions};
    /// let m = Machine::new(LegDimensions::design_n(), CrankArrangement::A, MassAssumptions::default())?;
    /// let walk = m.walk(&WalkOptions { duration: 0.5, ..Default::default() })?;
    /// assert!(!walk.switches.is_empty() && walk.switches.iter().all(|s| s.energy_lost >= 0.0));
    /// assert!(walk.energy_balance_error < 1e-6); // J
    /// # Ok::<(), linkdyn::Error>(())
    /// ```
    pub fn walk(&self, options: &WalkOptions) -> Result<Walk> {
        non_negative(|| "walk: duration".into(), options.duration)?;
        crate::error::positive(|| "walk: output interval".into(), options.output_interval)?;
        if options.duration / options.output_interval > MAX_SAMPLES {
            return Err(Error::InvalidParameter {
                item: "walk: output interval".into(),
                value: options.output_interval,
                reason: "stores more than 10⁷ samples over the duration; raise the interval",
            });
        }
        let mut samples = Vec::new();
        let mut switches = Vec::new();
        let summary = self.walk_with(options, |record| match record {
            WalkRecord::Sample(s) => samples.push(*s),
            WalkRecord::Switch(s) => switches.push(*s),
        })?;
        Ok(Walk {
            samples,
            switches,
            energy_balance_error: summary.energy_balance_error,
            loop_residual: summary.loop_residual,
            steps: summary.steps,
            stalled: summary.stalled,
        })
    }

    /// Walks the machine as [`Machine::walk`] does, handing each sample and support change
    /// to `sink` as it is made and storing none: memory stays bounded however long the
    /// walk (no 10⁷-sample guard applies). The walking layer's [`walking::walk_with`] on
    /// the machine as a walker, in the wooden horse's terms.
    ///
    /// Records come in time order; a support change at time t comes after the samples
    /// before t and before a sample at t (which belongs to the new support).
    ///
    /// # Errors
    /// As [`Machine::walk`]; the records made before the error have been handed over.
    ///
    /// # Example
    /// ```
    /// use linkdyn::quadruped::*;
    /// let m = Machine::new(LegDimensions::design_n(), CrankArrangement::A, MassAssumptions::default())?;
    /// let options = WalkOptions { duration: 0.5, ..Default::default() };
    /// let mut furthest = 0.0f64;
    /// let summary = m.walk_with(&options, |r| {
    ///     if let WalkRecord::Sample(s) = r {
    ///         furthest = furthest.max(s.crank_axis.x.abs());
    ///     }
    /// })?;
    /// assert_eq!(summary.samples, 501);
    /// assert!(summary.loop_residual <= 1e-12 && furthest > 0.0);
    /// # Ok::<(), linkdyn::Error>(())
    /// ```
    pub fn walk_with<F>(&self, options: &WalkOptions, mut sink: F) -> Result<WalkSummary>
    where
        F: FnMut(WalkRecord<'_>),
    {
        non_negative(|| "walk: duration".into(), options.duration)?;
        crate::error::positive(|| "walk: output interval".into(), options.output_interval)?;
        finite(|| "walk: omega0".into(), options.omega0)?;
        let walker = self.walker(options);
        let mut drive_work = 0.0;
        let walked = walking::walk_with(&walker, &walk_settings(options), |r| match r {
            walking::Record::Sample { walk, run, pose } => {
                let s = walker.sample(walk, run, pose);
                drive_work = s.drive_work;
                sink(WalkRecord::Sample(&s));
            }
            walking::Record::Switch(s) => sink(WalkRecord::Switch(&s.label(|k| Leg::ALL[k]))),
        })?;
        Ok(WalkSummary {
            samples: walked.samples,
            switches: walked.switches,
            energy_balance_error: walked.energy_balance_error,
            drive_work,
            loop_residual: walked.loop_residual,
            steps: walked.steps,
            stalled: walked.stalled,
        })
    }
}

/// The walking layer's settings of a walk under `options`.
pub(super) fn walk_settings(options: &WalkOptions) -> WalkSettings {
    WalkSettings {
        ground: Ground {
            slope: options.slope,
            gravity: options.gravity,
        },
        impact: options.impact,
        run: walk_run_options(options),
        // Drive and gravity have a closed-form work; the bearing friction has none.
        work: if options.bearing_friction == 0.0 {
            WorkBooking::Exact
        } else {
            WorkBooking::Quadrature
        },
        start: InitialState::new(options.theta0, options.omega0),
    }
}

/// The driver's options of a walk: its duration and output interval, its integrator with
/// the walk's rtol and step limit, absolute tolerances 1e-12 rad and 1e-10 rad/s, events
/// located to 1e-12 s.
pub(super) fn walk_run_options(options: &WalkOptions) -> SimulationOptions {
    let adaptive = AdaptiveOptions {
        rtol: options.rtol,
        atol: [1e-12, 1e-10],
        max_steps: options.max_steps,
        event_tolerance: 1e-12,
        ..Default::default()
    };
    let method = match options.integrator {
        WalkIntegrator::Dopri5 => Method::Dopri5(adaptive),
        WalkIntegrator::Adams => Method::Adams(AdamsOptions {
            adaptive,
            ..Default::default()
        }),
    };
    SimulationOptions {
        duration: options.duration,
        output_interval: options.output_interval,
        method,
    }
}
