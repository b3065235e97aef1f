//! A walk as a run in phases: the walker's equation of motion standing on its support foot,
//! touch-down events of the other feet, the impact law and the landing rules at a switch.

use crate::eom::{cross_inertia, GeneralisedEom};
use crate::error::finite;
use crate::integrate::{Direction, State};
use crate::kinematics::Configuration;
use crate::linkage::{Linkage, PlanarLinkage};
use crate::math::Vec2;
use crate::simulate::{
    run_phases, Bookkeeping, EventStorage, InitialState, Phases, Record as RunRecord, Sample,
    SimulationOptions, Transition, WorkBooking,
};
use crate::walking::{ground_forces, landing, undoes, Ground, ImpactLaw, Landing, Walker};
use crate::{Error, Result};

/// Settings of a walk. Defaults per field.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct WalkSettings {
    /// The ground line and gravity. Default level, 9.81 m/s².
    pub ground: Ground,
    /// Impact law at a touch-down. Default plastic.
    pub impact: ImpactLaw,
    /// Duration, output interval and integrator. Default [`SimulationOptions::default`].
    pub run: SimulationOptions,
    /// How the work of the loads is booked. Default quadrature; exact only where every load
    /// of the walker has a closed-form work ([`WorkBooking::Exact`]).
    pub work: WorkBooking,
    /// Initial time, input θ₀ (rad) and rate θ̇₀ (rad/s). Default at rest at θ = 0, t = 0.
    pub start: InitialState,
}

/// A support change during a walk. The feet are indices into [`Walker::feet`], or the
/// walker's own labels after [`Switch::label`] (the wooden horse's legs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Switch<F = usize> {
    /// Time of touch-down, s.
    pub t: f64,
    /// Input θ, rad.
    pub theta: f64,
    /// Old support foot.
    pub from: F,
    /// New support foot; `from` again when the old foot keeps the load
    /// ([`Landing::Kept`]).
    pub to: F,
    /// Input rate before and after, rad/s.
    pub omega: (f64, f64),
    /// Frame origin's speed along the ground line before and after, m/s.
    pub frame_speed: (f64, f64),
    /// Kinetic energy lost, J (negative: gained).
    pub energy_lost: f64,
    /// The landing foot's speed along the ground line just before touch-down (skid), m/s.
    pub skid_speed: f64,
    /// Where the landing foot touched down, m along the ground line.
    pub foot_x: f64,
}

impl Switch {
    /// The same support change with the feet labelled by `label` (a foot index → the
    /// walker's name for it).
    pub fn label<F>(&self, label: impl Fn(usize) -> F) -> Switch<F> {
        Switch {
            t: self.t,
            theta: self.theta,
            from: label(self.from),
            to: label(self.to),
            omega: self.omega,
            frame_speed: self.frame_speed,
            energy_lost: self.energy_lost,
            skid_speed: self.skid_speed,
            foot_x: self.foot_x,
        }
    }
}

/// One output sample of a walk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkSample {
    /// Time, s.
    pub t: f64,
    /// Input θ, rad.
    pub theta: f64,
    /// Input rate θ̇, rad/s.
    pub omega: f64,
    /// Input acceleration θ̈, rad/s².
    pub alpha: f64,
    /// Support foot (index into [`Walker::feet`]).
    pub support: usize,
    /// Frame origin in the ground frame, m.
    pub frame_origin: Vec2,
    /// Its velocity, m/s.
    pub frame_velocity: Vec2,
    /// Its acceleration, m/s².
    pub frame_acceleration: Vec2,
    /// Frame angle to the ground line (pitch), rad.
    pub pitch: f64,
    /// Ground force on the support foot, N (x along the line, y normal to it).
    pub foot_force: Vec2,
    /// Ground force on the wheel, N (zero without one).
    pub wheel_force: Vec2,
    /// Kinetic energy, J.
    pub kinetic: f64,
    /// Potential energy of gravity and the conservative loads, J.
    pub potential: f64,
    /// Work of the walker's own loads (all but the ground's gravity) since the start, J.
    pub work: f64,
}

/// What [`walk_with`] hands its sink, in time order. A support change at time t comes after
/// the samples before t and before a sample at t (which belongs to the new support).
#[derive(Debug, Clone, Copy)]
#[non_exhaustive]
pub enum Record<'a> {
    /// A sample, with the driver's sample (energies, work per load in the order of the
    /// walker's loads, gravity last) and the pose solved at it.
    Sample {
        /// The walk's sample.
        walk: &'a WalkSample,
        /// The driver's sample.
        run: &'a Sample,
        /// The support linkage's pose at the sample.
        pose: &'a Configuration,
    },
    /// A support change.
    Switch(&'a Switch),
}

/// Totals of a walk.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkSummary {
    /// Samples handed over.
    pub samples: usize,
    /// Support changes handed over.
    pub switches: usize,
    /// Largest |energy-balance error| of any sample, J: kinetic + potential + impact losses
    /// − work of the walker's loads, against its start.
    pub energy_balance_error: f64,
    /// That error over the energy that moved (the largest of the kinetic energy, |ΔV|,
    /// the summed |work| and the losses; [`Trajectory::relative_balance_error`]).
    ///
    /// [`Trajectory::relative_balance_error`]: crate::simulate::Trajectory::relative_balance_error
    pub relative_balance_error: f64,
    /// Largest loop-closure residual of any sample (m, or rad).
    pub loop_residual: f64,
    /// Accepted integrator steps.
    pub steps: usize,
    /// When the walker came to rest in double support with no foot able to lift, s.
    pub stalled: Option<f64>,
}

/// A stored walk.
#[derive(Debug, Clone, PartialEq)]
pub struct Walk {
    /// The samples.
    pub samples: Vec<WalkSample>,
    /// The support changes.
    pub switches: Vec<Switch>,
    /// Totals.
    pub summary: WalkSummary,
}

/// A walk as a model in phases ([`Phases`]) for [`run_phases`] and the periodic-orbit
/// searches: the walker's EOM standing on the support foot in two slots (the phase run now
/// and the one it left, whose equations the driver books the switch with), a falling
/// touch-down event per other foot, the impact law and the landing rules at a switch.
pub struct WalkPhases<'w, W: Walker + ?Sized> {
    walker: &'w W,
    eoms: [GeneralisedEom<PlanarLinkage>; 2],
    slot: usize,
    support: usize,
    impact: ImpactLaw,
    /// The feet other than the support, one per event.
    others: Vec<usize>,
    stalled: Option<f64>,
    last_switch: Option<Switch>,
}

impl<'w, W: Walker + ?Sized> WalkPhases<'w, W> {
    /// The walk standing at θ₀ = `settings.start.theta` on [`Walker::first_support`] at
    /// x = 0.
    ///
    /// # Errors
    /// A non-finite θ₀; those of [`Walker::first_support`], [`Walker::stand`],
    /// [`Walker::eom`] and the ground's gravity; [`Error::UnknownIndex`] for a first
    /// support that is not one of the walker's feet.
    pub fn new(walker: &'w W, settings: &WalkSettings) -> Result<Self> {
        let theta0 = finite(|| "walk: theta0".into(), settings.start.theta)?;
        let support = walker.first_support(theta0)?;
        let feet = walker.feet().len();
        if support >= feet {
            return Err(Error::UnknownIndex {
                kind: "foot",
                index: support,
                count: feet,
                item: "walk: the walker's first support".into(),
            });
        }
        let linkage = walker.stand(support, theta0, 0.0, None)?;
        let eom = || -> Result<_> {
            walker
                .eom(linkage.clone())?
                .with_load(settings.ground.load()?)
        };
        Ok(Self {
            walker,
            eoms: [eom()?, eom()?],
            slot: 0,
            support,
            impact: settings.impact,
            others: (0..walker.feet().len()).filter(|&k| k != support).collect(),
            stalled: None,
            last_switch: None,
        })
    }

    /// The support foot now.
    pub fn support(&self) -> usize {
        self.support
    }

    /// When the walker came to rest in double support with no foot able to lift, s.
    pub fn stalled(&self) -> Option<f64> {
        self.stalled
    }

    /// The last support change.
    pub fn last_switch(&self) -> Option<&Switch> {
        self.last_switch.as_ref()
    }

    /// The equation of motion on the support foot now.
    pub fn eom(&self) -> &GeneralisedEom<PlanarLinkage> {
        &self.eoms[self.slot]
    }

    fn foot_at(&self, pose: &Configuration, foot: usize) -> crate::kinematics::PointKinematics {
        self.walker.feet()[foot].point.kinematics(pose)
    }

    /// The support change at event i (time t, state y).
    fn touch_down(
        &mut self,
        i: usize,
        t: f64,
        y: State,
        cfg: &mut Configuration,
    ) -> Result<Transition> {
        let (to, from, next) = (self.others[i], self.support, 1 - self.slot);
        self.eoms[self.slot].linkage().solve(y[0], cfg)?;
        let before = cfg.clone();
        let foot = self.foot_at(&before, to);
        let stood = self
            .walker
            .stand(to, y[0], foot.position.x, Some(&before))?;
        let after = stood.solve_new(y[0])?;
        *self.eoms[next].linkage_mut() = stood;
        let masses = self.eoms[self.slot].masses();
        let i_s = cross_inertia(masses, &before, &before);
        let i_j = cross_inertia(masses, &after, &after);
        let i_js = cross_inertia(masses, &before, &after);
        let mut omega_after = match self.impact {
            ImpactLaw::Plastic => y[1] * i_js / i_j,
            ImpactLaw::CrankSpeedContinuous => y[1],
        };
        let chatter = undoes(self.last_switch.map(|s| (s.t, s.from, s.to)), t, from, to);
        let old_foot = |c: &Configuration| self.foot_at(c, from);
        let (eoms, slot) = (&self.eoms, self.slot);
        let (outcome, rest) = landing(
            self.impact,
            chatter,
            old_foot(&after).h.y * omega_after,
            || {
                let a_from = eoms[slot].terms_at(t, 0.0, &before)?.acceleration;
                let a_to = eoms[next].terms_at(t, 0.0, &after)?.acceleration;
                Ok((old_foot(&after).h.y * a_to > 0.0, foot.h.y * a_from > 0.0))
            },
        )?;
        let (mut to, mut after) = (to, after);
        if rest {
            omega_after = 0.0;
        }
        match outcome {
            Landing::Switch => {}
            // The old support keeps the load: recorded as a "switch" from → from.
            Landing::Kept => {
                to = from;
                after = before.clone();
                let kept = self.eoms[self.slot].linkage().clone();
                *self.eoms[next].linkage_mut() = kept;
            }
            Landing::Stalled => self.stalled = Some(t),
        }
        let i_j = if to == from { i_s } else { i_j };
        let frame = self.walker.frame();
        let speed = |c: &Configuration, w: f64| c.body(frame).origin_h.x * w;
        self.last_switch = Some(Switch {
            t,
            theta: y[0],
            from,
            to,
            omega: (y[1], omega_after),
            frame_speed: (speed(&before, y[1]), speed(&after, omega_after)),
            energy_lost: 0.5 * i_s * y[1] * y[1] - 0.5 * i_j * omega_after * omega_after,
            skid_speed: foot.h.x * y[1],
            foot_x: foot.position.x,
        });
        self.support = to;
        if to != from {
            // The old support foot takes the event slot of the foot that landed, so the
            // integrator's "just fired" rule applies to it: it starts a round-off from the
            // ground, and its starting side is taken from where it goes (it lifts), not
            // from the sign of that round-off. A foot that lifts at µm/s and comes back
            // down is then seen to land again.
            self.others[i] = from;
        }
        if self.stalled.is_some() {
            return Ok(Transition::Stop);
        }
        self.slot = next;
        *cfg = after;
        Ok(Transition::Switch {
            to: next,
            state: [y[0], omega_after],
        })
    }

    /// The walk's sample at the driver's `sample`, the support linkage solved in `pose`.
    fn sample(&self, s: &Sample, pose: &Configuration, gravity: Vec2) -> Result<WalkSample> {
        let eom = &self.eoms[self.slot];
        let frame = self.walker.frame();
        let origin = pose.point(frame, Vec2::zeros());
        let ground = ground_forces(
            eom.masses(),
            pose,
            self.foot_at(pose, self.support).position,
            self.walker.wheel(),
            (s.omega, s.alpha),
            gravity,
        )?;
        let own = s.work.len().saturating_sub(1);
        Ok(WalkSample {
            t: s.t,
            theta: s.theta,
            omega: s.omega,
            alpha: s.alpha,
            support: self.support,
            frame_origin: origin.position,
            frame_velocity: origin.h * s.omega,
            frame_acceleration: origin.h * s.alpha + origin.h_prime * s.omega * s.omega,
            pitch: pose.body(frame).angle,
            foot_force: ground.foot,
            wheel_force: ground.wheel,
            kinetic: s.kinetic,
            potential: s.potential,
            work: s.work[..own].iter().sum(),
        })
    }
}

impl<W: Walker + ?Sized> Phases for WalkPhases<'_, W> {
    type Equations = GeneralisedEom<PlanarLinkage>;
    fn equations(&self, phase: usize) -> &Self::Equations {
        &self.eoms[phase]
    }
    fn current(&self) -> usize {
        self.slot
    }
    fn event_count(&self) -> usize {
        self.others.len()
    }
    fn events(
        &mut self,
        _t: f64,
        y: State,
        cfg: &mut Configuration,
        out: &mut [f64],
    ) -> Result<()> {
        self.eoms[self.slot].linkage().solve(y[0], cfg)?;
        // Only the heights: the feet's h and h′ are never computed here.
        let feet = self.walker.feet();
        for (o, &k) in out.iter_mut().zip(&self.others) {
            *o = feet[k].point.kinematics(cfg).position.y;
        }
        Ok(())
    }
    fn event_direction(&self, _i: usize) -> Direction {
        Direction::Falling
    }
    fn event_name(&self, i: usize) -> String {
        format!("touch-down {}", self.walker.feet()[self.others[i]].name)
    }
    fn on_event(
        &mut self,
        i: usize,
        t: f64,
        y: State,
        cfg: &mut Configuration,
    ) -> Result<Transition> {
        self.touch_down(i, t, y, cfg)
    }
    fn during(&self, error: Error, t: f64, y: State) -> Error {
        error.during(t, y)
    }
}

/// Walks `walker` under `settings`, handing each sample and support change to `sink` as
/// it is made and storing none: memory stays bounded however long the walk.
///
/// # Errors
/// Those of [`WalkPhases::new`] and of [`run_phases`] (invalid run options, the
/// integrator's errors); the walker's (a dead point, a foot it cannot stand on at a
/// touch-down) as [`Error::During`] with the time and state of the evaluation that failed.
/// The records made before the error have been handed over.
///
/// # Example
/// ```
/// # use linkdyn::walking::*;
/// # fn f<W: Walker>(walker: &W) -> linkdyn::Result<()> {
/// let summary = walk_with(walker, &WalkSettings::default(), |r| {
///     if let Record::Switch(s) = r {
///         assert!(s.energy_lost >= 0.0);
///     }
/// })?;
/// # Ok(()) }
/// ```
pub fn walk_with<W, F>(walker: &W, settings: &WalkSettings, mut sink: F) -> Result<WalkSummary>
where
    W: Walker + ?Sized,
    F: FnMut(Record<'_>),
{
    let mut model = WalkPhases::new(walker, settings)?;
    let gravity = settings.ground.load()?.g;
    let mut summary = WalkSummary {
        samples: 0,
        switches: 0,
        energy_balance_error: 0.0,
        relative_balance_error: 0.0,
        loop_residual: 0.0,
        steps: 0,
        stalled: None,
    };
    let mut error = None;
    let records = |r: RunRecord<'_, WalkPhases<'_, W>>| match r {
        RunRecord::Sample { .. } if error.is_some() => {}
        RunRecord::Sample {
            sample,
            model,
            workspace,
        } => match model.sample(sample, workspace, gravity) {
            Ok(s) => {
                let residual = model.eom().linkage().residual(workspace);
                summary.loop_residual = summary.loop_residual.max(residual);
                summary.samples += 1;
                sink(Record::Sample {
                    walk: &s,
                    run: sample,
                    pose: workspace,
                });
            }
            Err(e) => error = Some(e.during(sample.t, [sample.theta, sample.omega])),
        },
        RunRecord::Event { model, .. } => {
            if let Some(s) = &model.last_switch {
                summary.switches += 1;
                sink(Record::Switch(s));
            }
        }
    };
    let books = Bookkeeping {
        work: settings.work,
        events: EventStorage::Streamed,
    };
    let run = run_phases(&mut model, &settings.run, books, settings.start, records)
        .map_err(|f| f.error)?;
    if let Some(e) = error {
        return Err(e);
    }
    summary.energy_balance_error = run.energy_balance_error;
    summary.relative_balance_error = run.relative_balance_error();
    summary.steps = run.stats.accepted;
    summary.stalled = model.stalled;
    Ok(summary)
}

/// Walks `walker` under `settings` as [`walk_with`] does and stores the samples and the
/// support changes.
///
/// # Errors
/// As [`walk_with`].
pub fn walk<W: Walker + ?Sized>(walker: &W, settings: &WalkSettings) -> Result<Walk> {
    let mut samples = Vec::new();
    let mut switches = Vec::new();
    let summary = walk_with(walker, settings, |r| match r {
        Record::Sample { walk, .. } => samples.push(*walk),
        Record::Switch(s) => switches.push(*s),
    })?;
    Ok(Walk {
        samples,
        switches,
        summary,
    })
}
