//! Input intervals: the θ over which one assembly (one branch) of a linkage exists.
//!
//! [`PlanarLinkage::input_range`] finds them by continuation and bisection; the closed-form
//! four-bar gives the same type from its law of cosines ([`FourBar::input_interval`]).

use super::four_bar::{FourBar, InputRange};
use super::joint::JointKind;
use super::planar::PlanarLinkage;
use crate::error::{finite, Error};
use crate::kinematics::Configuration;
use crate::linkage::Linkage;
use crate::Result;
use std::f64::consts::{PI, TAU};

/// The march's shortest step, rad or m: a limit is the last θ that solved with a step of
/// this length beyond it failing, so it is bracketed to this width.
const SMALLEST_STEP: f64 = 5e-14;
/// How far a slider input is marched each way before its side is reported unbounded, in
/// length scales ([`PlanarLinkage::length_scale`]). Beyond some 500 length scales the
/// solver's residual tolerance (1e-13 length scales by default) is below the round-off of
/// the coordinates themselves, and solves fail for that reason alone.
const SLIDER_SPAN: f64 = 100.0;
/// How far a revolute input is marched each way (in turns) when one turn does not bring
/// the pose back, before its side is reported unbounded.
const MAX_TURNS: f64 = 4.0;
/// A march step is at most this fraction of |q′|/|q″| (largest over the coordinates): at
/// a fold, where q ≈ q* + a√(θ* − θ), that ratio is 2(θ* − θ), so the march halves its
/// distance to the fold at every step and never steps over it.
const STEP_FRACTION: f64 = 0.25;
/// Most solves in one march: a march that takes more has lost its way (it needs about
/// 2π / `max_step` for a turn, and some 80 per limit), and says so rather than looping.
const MAX_MARCH_SOLVES: usize = 100_000;
/// Most consecutive marching steps of the smallest length: a march that keeps solving
/// steps of [`SMALLEST_STEP`] is not approaching a fold, and reports where it stopped.
const MAX_TINY_STEPS: usize = 64;

/// The interval of input θ over which one assembly of a single-DOF linkage exists: the
/// connected set of inputs reached from a given pose by continuation, without passing a
/// dead point and without changing branch.
///
/// Why a new type beside [`InputRange`]: `InputRange` is the set of inputs at which a
/// four-bar assembles *in either assembly*, |θ| ∈ [min_abs, max_abs], which is two
/// mirror intervals when it is limited; an `InputInterval` is the one connected piece a
/// given assembly moves in, in unwrapped θ (a limited revolute range may straddle ±π, as
/// [min, 2π − min]). One concept, one type: both [`PlanarLinkage::input_range`] and the
/// closed form, [`FourBar::input_interval`] (through [`InputRange::interval_at`]), return
/// it, and `InputRange` stays what it was.
///
/// # Example
/// ```
/// use linkdyn::{reference, Assembly, InputInterval};
/// // A double rocker: the input rocks between two dead points.
/// let (pl, fb) = reference::four_bar(4.0, 4.5, 2.0, 5.0, Assembly::Open, 1.2)?;
/// let found = pl.input_range(1.2)?;
/// let closed = fb.input_interval(1.2)?;
/// let (InputInterval::Limited { min: a, max: b }, InputInterval::Limited { min: c, max: d }) =
///     (found, closed) else { panic!("limited") };
/// assert!((a - c).abs() < 1e-12 && (b - d).abs() < 1e-12);
/// # Ok::<(), linkdyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InputInterval {
    /// A revolute input that turns fully: the assembly exists at every θ, and one turn of
    /// the input brings every body back to the same pose.
    FullTurn,
    /// θ ∈ [min, max] (rad, or m for a slider input), min ≤ max: the assembly ends at a
    /// fold (a dead point of the input) at each limit. A limit is the last θ at which a
    /// solve succeeded, continuing in steps that shrink towards it.
    Limited {
        /// Lower limit, rad or m.
        min: f64,
        /// Upper limit, rad or m.
        max: f64,
    },
    /// No limit was found on at least one side within the span marched (a slider input:
    /// 100 length scales each way; a revolute input whose pose does not come back after
    /// one turn: four turns each way). `None` on the unbounded side, the limit on the
    /// other side if there is one (rad or m).
    Unbounded {
        /// Lower limit, if one was found, rad or m.
        min: Option<f64>,
        /// Upper limit, if one was found, rad or m.
        max: Option<f64>,
    },
}

impl InputInterval {
    /// Whether θ (rad or m) lies in the interval, limits included.
    ///
    /// # Example
    /// ```
    /// use linkdyn::InputInterval;
    /// let i = InputInterval::Limited { min: -1.0, max: 2.0 };
    /// assert!(i.contains(2.0) && !i.contains(2.5));
    /// assert!(InputInterval::FullTurn.contains(1e6));
    /// ```
    pub fn contains(&self, theta: f64) -> bool {
        let (lo, hi) = self.bounds();
        lo.is_none_or(|lo| theta >= lo) && hi.is_none_or(|hi| theta <= hi)
    }

    /// The limit nearest to θ (rad or m); `None` for a full turn or an unbounded
    /// interval without limits.
    ///
    /// # Example
    /// ```
    /// use linkdyn::InputInterval;
    /// let i = InputInterval::Limited { min: -1.0, max: 2.0 };
    /// assert_eq!(i.nearest_limit(2.5), Some(2.0));
    /// assert_eq!(i.nearest_limit(-3.0), Some(-1.0));
    /// ```
    pub fn nearest_limit(&self, theta: f64) -> Option<f64> {
        match self.bounds() {
            (Some(lo), Some(hi)) => Some(if (theta - lo).abs() <= (theta - hi).abs() {
                lo
            } else {
                hi
            }),
            (lo, hi) => lo.or(hi),
        }
    }

    /// The lower and upper limits, `None` where there is none.
    fn bounds(&self) -> (Option<f64>, Option<f64>) {
        match *self {
            InputInterval::FullTurn => (None, None),
            InputInterval::Limited { min, max } => (Some(min), Some(max)),
            InputInterval::Unbounded { min, max } => (min, max),
        }
    }
}

impl InputRange {
    /// The interval of this range that holds θ (rad, any number of turns), in the same
    /// turn as θ: [min_abs, max_abs] or [−max_abs, −min_abs] shifted by 2πk, joined
    /// across 0 when min_abs = 0 and across ±π when max_abs = π. `None` when θ is in
    /// neither.
    ///
    /// # Example
    /// ```
    /// use linkdyn::{InputInterval, InputRange};
    /// let r = InputRange::Limited { min_abs: 1.0, max_abs: std::f64::consts::PI };
    /// let InputInterval::Limited { min, max } = r.interval_at(3.0).unwrap() else { panic!() };
    /// assert_eq!(min, 1.0);
    /// assert!((max - (2.0 * std::f64::consts::PI - 1.0)).abs() < 1e-15);
    /// assert_eq!(r.interval_at(0.5), None);
    /// ```
    pub fn interval_at(&self, theta: f64) -> Option<InputInterval> {
        let InputRange::Limited { min_abs, max_abs } = *self else {
            return Some(InputInterval::FullTurn);
        };
        if !theta.is_finite() {
            return None;
        }
        let shift = ((theta + PI) / TAU).floor() * TAU;
        let w = theta - shift; // in [−π, π)
        let (lo, hi) = match (min_abs == 0.0, max_abs == PI) {
            (true, true) => return Some(InputInterval::FullTurn),
            (true, false) => (-max_abs, max_abs),
            (false, true) if w >= 0.0 => (min_abs, TAU - min_abs),
            (false, true) => (min_abs - TAU, -min_abs),
            (false, false) if w >= 0.0 => (min_abs, max_abs),
            (false, false) => (-max_abs, -min_abs),
        };
        (lo <= w && w <= hi).then_some(InputInterval::Limited {
            min: lo + shift,
            max: hi + shift,
        })
    }
}

impl FourBar {
    /// The interval of input angles (rad) in which the assembly at θ exists, from the
    /// closed form ([`FourBar::input_range`] and [`InputRange::interval_at`]): the limits
    /// are where |BD| = r3 + r4 or |r3 − r4|.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite θ, [`Error::ClosureFailed`] when the
    /// linkage does not assemble at θ (residual: how far |BD| is outside
    /// [|r3 − r4|, r3 + r4], m).
    ///
    /// # Example
    /// ```
    /// use linkdyn::{Assembly, FourBar, InputInterval};
    /// let fb = FourBar::new(0.10, 0.03, 0.09, 0.07, Assembly::Open)?;
    /// assert_eq!(fb.input_interval(0.3)?, InputInterval::FullTurn);
    /// # Ok::<(), linkdyn::Error>(())
    /// ```
    pub fn input_interval(&self, theta: f64) -> Result<InputInterval> {
        finite(|| "four-bar input θ".into(), theta)?;
        self.input_range().interval_at(theta).ok_or_else(|| {
            let (r1, r2) = (self.r1, self.r2);
            let bd = (r1 * r1 + r2 * r2 - 2.0 * r1 * r2 * theta.cos())
                .max(0.0)
                .sqrt();
            let gap = (bd - (self.r3 + self.r4)).max((self.r3 - self.r4).abs() - bd);
            Error::ClosureFailed {
                theta,
                loop_index: 0,
                residual: gap.max(0.0),
                iterations: 0,
                joints: Vec::new(),
            }
        })
    }
}

/// How a march from a pose ended.
enum Reach {
    /// The assembly ends at this θ (rad or m): the last input that solved.
    Limit(f64),
    /// The span was marched without a failure; the pose at its end.
    Free(Configuration),
}

impl PlanarLinkage {
    /// The interval of input θ (rad, or m for a slider input) in which the assembly at θ
    /// exists: the assembly [`solve`](Linkage::solve) reaches by continuation from the
    /// reference assembly, followed both ways without leaving its branch.
    ///
    /// A revolute input that marches a full turn and comes back to the same pose (every
    /// body angle equal mod 2π to 1e-9 rad, every origin to 1e-9 length scales) gives
    /// [`InputInterval::FullTurn`]. Otherwise each limit is located by marching in steps
    /// of at most [`SolverOptions::max_step`](crate::SolverOptions::max_step) and at most
    /// ¼ of |q′|/|q″| (which halves the distance to a fold at every step), each solved
    /// from the last solution and checked against its Taylor prediction both ways. A
    /// step that fails is halved, which bisects the bracket between the last θ that
    /// solved and the first that failed, down to a step of 5e-14; the limit returned is
    /// the last θ that solved.
    ///
    /// What the limit is: the fold (dead point) where the assembly ends, as closely as
    /// the solve resolves it: 1e-13 against the four-bar's closed form for links within
    /// 10:1, 3e-12 at 100:1, where the fold's place is ill-conditioned in θ. On the
    /// structural path ([`SolveMethod::Structural`](crate::SolveMethod::Structural),
    /// closed-form dyads) any solve reaches it. A Newton path
    /// ([`SolveMethod::Newton`](crate::SolveMethod::Newton), or the reduced Newton of a
    /// linkage that does not fully decompose) converges as close in the march's halving
    /// steps, but an ordinary [`solve`](Linkage::solve) in steps of `max_step` gives up
    /// earlier, 1e-9 to 1e-7 rad before the fold on a double rocker, with
    /// [`Error::Singular`]: an input inside the interval that such a continuation does
    /// not reach. A change point (two assemblies crossing) ends the interval on the
    /// structural path, where the dyad's transmission angle passes the singular
    /// threshold; Newton may cross it. A slider input with no failure within 100 length
    /// scales on a side, and a revolute input whose pose does not come back after a turn
    /// and still solves after four, report that side unbounded
    /// ([`InputInterval::Unbounded`]). Figures: `docs/robustness.md`, "Input ranges".
    ///
    /// Cost: a solve per step, some 50 to 100 per limit, plus the full turn (2π /
    /// `max_step` steps or more) or the march across the interval: about 70 µs for a
    /// four-bar on the structural path, 0.4 ms by Newton (`docs/robustness.md`).
    ///
    /// # Errors
    /// The errors of [`solve`](Linkage::solve) at θ itself (θ is outside the assembly's
    /// interval, or not finite); [`Error::InvalidParameter`] or [`Error::UnknownIndex`]
    /// from a solve on the way (other failures of a solve mark a limit);
    /// [`Error::NotConverged`] for a march that took 100 000 solves without ending.
    ///
    /// # Example
    /// ```
    /// use linkdyn::{BodyId, InputInterval, Linkage, PlanarBuilder, Vec2};
    /// // A slider-crank driven by its slider: crank 0.03 m, rod 0.09 m, no offset. The
    /// // slider reaches from rod − crank to rod + crank.
    /// let mut b = PlanarBuilder::new();
    /// let crank = b.body("crank", 1.0);
    /// let rod = b.body("rod", -0.3);
    /// let slider = b.body("slider", 0.0);
    /// let g = BodyId::GROUND;
    /// b.revolute(g, Vec2::zeros(), crank, Vec2::zeros());
    /// b.revolute(crank, Vec2::new(0.03, 0.0), rod, Vec2::zeros());
    /// b.revolute(rod, Vec2::new(0.09, 0.0), slider, Vec2::zeros());
    /// let s = b.prismatic(g, Vec2::zeros(), Vec2::new(1.0, 0.0), slider, Vec2::zeros(), 0.1);
    /// b.input(s, 0.1);
    /// let pl = b.build()?;
    /// let InputInterval::Limited { min, max } = pl.input_range(0.1)? else { panic!() };
    /// assert!((min - 0.06).abs() < 1e-12 && (max - 0.12).abs() < 1e-12);
    /// assert!(pl.solve_new(max).is_ok() && pl.solve_new(max + 1e-9).is_err());
    /// # Ok::<(), linkdyn::Error>(())
    /// ```
    pub fn input_range(&self, theta: f64) -> Result<InputInterval> {
        let start = self.solve_new(theta)?;
        self.input_range_of(&start)
    }

    /// As [`input_range`](Self::input_range), for the assembly held in a solved
    /// configuration `config` (of this linkage), at its θ.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] when `config` is not solved; otherwise as
    /// [`input_range`](Self::input_range).
    pub fn input_range_of(&self, config: &Configuration) -> Result<InputInterval> {
        if !config.is_solved() {
            return Err(Error::InvalidParameter {
                item: "PlanarLinkage::input_range_of: configuration".into(),
                value: config.theta(),
                reason: "must be solved",
            });
        }
        // Re-solve in place: a configuration of another solver, or one solved with other
        // options, gets this linkage's solution (and coefficients) at its θ.
        let mut start = config.clone();
        self.solve_unnamed(config.theta(), &mut start)?;
        if self.slider_input() {
            let span = SLIDER_SPAN * self.length_scale();
            let up = self.march(&start, 1.0, span)?;
            let down = self.march(&start, -1.0, span)?;
            return Ok(interval(down, up));
        }
        let up = match self.march(&start, 1.0, TAU)? {
            Reach::Free(end) if self.same_pose(&start, &end) => {
                return Ok(InputInterval::FullTurn);
            }
            Reach::Free(end) => self.march(&end, 1.0, (MAX_TURNS - 1.0) * TAU)?,
            limit => limit,
        };
        let down = self.march(&start, -1.0, MAX_TURNS * TAU)?;
        Ok(interval(down, up))
    }

    /// Solves at θ as [`solve`](Linkage::solve) does, and when that fails with θ beyond
    /// the interval of the assembly `config` held, says so: [`Error::OutOfRange`] with
    /// the nearest limit ([`input_range_of`](Self::input_range_of)) and the solver's
    /// error, whatever that error is ([`solve`](Linkage::solve) itself restates only a
    /// closure failure, [`Error::ClosureFailed`]); on failure `config` is given back as it
    /// was, not at the last continuation step. A failure inside the interval (a Newton
    /// continuation that gives up within about 1e-7 of a fold, see
    /// [`input_range`](Self::input_range)) is returned as the solver gave it.
    ///
    /// Cost: a clone of `config` per call; on failure, the search of
    /// [`input_range_of`](Self::input_range_of).
    ///
    /// # Errors
    /// [`Error::OutOfRange`] as above, else those of [`solve`](Linkage::solve).
    ///
    /// # Example
    /// ```
    /// use linkdyn::{reference, Assembly, Error, Linkage};
    /// let (pl, fb) = reference::four_bar(4.0, 4.5, 2.0, 5.0, Assembly::Open, 1.2)?;
    /// let mut cfg = pl.solve_new(1.2)?;
    /// let linkdyn::InputRange::Limited { max_abs, .. } = fb.input_range() else { panic!() };
    /// let e = pl.solve_in_range(max_abs + 0.05, &mut cfg).unwrap_err();
    /// let Error::OutOfRange { limit, .. } = e else { panic!("{e}") };
    /// assert!((limit - max_abs).abs() < 1e-12);
    /// # Ok::<(), linkdyn::Error>(())
    /// ```
    pub fn solve_in_range(&self, theta: f64, config: &mut Configuration) -> Result<()> {
        let before = config.clone();
        match self.solve_unnamed(theta, config) {
            Ok(()) => Ok(()),
            Err(e) => {
                // The failed march may have left `config` part-way; restore its assembly.
                config.clone_from(&before);
                Err(self.name_limit(theta, &before, e))
            }
        }
    }

    /// The error `error` of a solve at θ that started from the assembly in `from`,
    /// restated as [`Error::OutOfRange`] (θ, the nearest limit, the error) when θ lies
    /// outside that assembly's interval; otherwise `error` unchanged (also when the
    /// interval cannot be found). An unsolved `from` stands for the reference assembly,
    /// where [`solve`](Linkage::solve) starts from such a configuration.
    ///
    /// Cost: the search of [`input_range_of`](Self::input_range_of).
    pub fn name_limit(&self, theta: f64, from: &Configuration, error: Error) -> Error {
        let interval = if from.is_solved() {
            self.input_range_of(from)
        } else {
            self.input_range_of(self.reference())
        };
        match interval {
            Ok(i) if !i.contains(theta) => match i.nearest_limit(theta) {
                Some(limit) => Error::OutOfRange {
                    theta,
                    limit,
                    source: Box::new(error),
                },
                None => error,
            },
            _ => error,
        }
    }

    /// Whether the input is a prismatic pair (θ in m).
    fn slider_input(&self) -> bool {
        let joints = self.joints();
        self.input_joint()
            .and_then(|j| joints.get(j.index()))
            .is_some_and(|j| matches!(j.kind, JointKind::Prismatic { .. }))
    }

    /// Every moving body at the same angle mod 2π (to 1e-9 rad) and origin (to 1e-9
    /// length scales) in both configurations.
    fn same_pose(&self, a: &Configuration, b: &Configuration) -> bool {
        let tol = 1e-9 * self.length_scale();
        a.bodies().iter().zip(b.bodies()).all(|(p, q)| {
            let turn = (p.angle - q.angle + PI).rem_euclid(TAU) - PI;
            turn.abs() <= 1e-9 && (p.origin - q.origin).norm() <= tol
        })
    }

    /// Marches from `start` in direction `dir` (±1) over at most `span` (rad or m).
    fn march(&self, start: &Configuration, dir: f64, span: f64) -> Result<Reach> {
        let theta0 = start.theta();
        let floor = SMALLEST_STEP;
        let mut cur = start.clone();
        let mut trial = start.clone();
        // Cap on the step: halved after a step that failed, doubled after one that did not.
        let mut cap = f64::INFINITY;
        let mut tiny = 0;
        let end = theta0 + dir * span;
        for _ in 0..MAX_MARCH_SOLVES {
            let remaining = (end - cur.theta()) * dir;
            if remaining <= 0.0 {
                return Ok(Reach::Free(cur));
            }
            let h = self
                .natural_step(&cur)
                .min(cap)
                .min(self.options().max_step)
                .max(floor)
                .min(remaining);
            tiny = if h <= floor { tiny + 1 } else { 0 };
            if tiny > MAX_TINY_STEPS {
                return Ok(Reach::Limit(cur.theta()));
            }
            let target = if h >= remaining {
                end
            } else {
                cur.theta() + dir * h
            };
            if self.step(&cur, target, &mut trial)? {
                std::mem::swap(&mut cur, &mut trial);
                cap *= 2.0;
            } else if h > floor {
                // Beyond the limit, or a step too long for the solver or for the
                // continuity check: halve it. Repeated, this bisects [cur, first failure],
                // and a failure that was the step's is simply passed in shorter steps.
                cap = 0.5 * h;
            } else {
                return Ok(Reach::Limit(cur.theta()));
            }
        }
        Err(Error::NotConverged {
            item: format!(
                "PlanarLinkage::input_range: march from θ = {theta0} towards {end} \
                 (residual: the input still to go, rad or m)"
            ),
            iterations: MAX_MARCH_SOLVES,
            residual: (end - cur.theta()).abs(),
        })
    }

    /// One continuation step from `from` to `target` into `trial`: whether it solved
    /// and stayed on the branch ([`Self::continuous`]).
    fn step(&self, from: &Configuration, target: f64, trial: &mut Configuration) -> Result<bool> {
        trial.clone_from(from);
        match self.solve_unnamed(target, trial) {
            Ok(()) => Ok(self.continuous(from, trial)),
            Err(
                Error::ClosureFailed { .. }
                | Error::Singular { .. }
                | Error::BranchJump { .. }
                | Error::DeadPoint { .. }
                | Error::ChangePoint { .. }
                | Error::NonFinite { .. },
            ) => Ok(false),
            Err(e) => Err(e),
        }
    }

    /// The largest step the march takes from `cfg`: [`STEP_FRACTION`] of max|q′| / max|q″|
    /// over the coordinates (slides divided by the length scale), unbounded when q″ = 0.
    fn natural_step(&self, cfg: &Configuration) -> f64 {
        let n_angles = self.body_count() - 1;
        let inv = 1.0 / self.length_scale();
        let rates = cfg.coordinates_h().iter().zip(cfg.coordinates_h_prime());
        let (m1, m2) = rates
            .enumerate()
            .fold((0.0f64, 0.0f64), |(m1, m2), (i, (d1, d2))| {
                let w = if i < n_angles { 1.0 } else { inv };
                (m1.max(d1.abs() * w), m2.max(d2.abs() * w))
            });
        if m2 > 0.0 {
            STEP_FRACTION * m1 / m2
        } else {
            f64::INFINITY
        }
    }

    /// Whether the step between `a` and `b` stays on the branch: each pose predicts the
    /// other, every coordinate within half its predicted change (plus 1e-9 rad, or 1e-9
    /// length scales for a slide) of the second-order Taylor prediction. Forwards this is
    /// the solver's own branch check; it is repeated because the closed-form dyads keep
    /// their branch sign at any step and would otherwise step over a gap between two
    /// intervals of one branch. Backwards it catches the steps over a gap that forwards
    /// look plausible: from just past the gap's far fold the rates are those of another
    /// part of the branch (a rocker turning the other way).
    fn continuous(&self, a: &Configuration, b: &Configuration) -> bool {
        self.predicts(a, b) && self.predicts(b, a)
    }

    /// The Taylor check of [`Self::continuous`] from `a` to `b`.
    fn predicts(&self, a: &Configuration, b: &Configuration) -> bool {
        let n_angles = self.body_count() - 1;
        let dt = b.theta() - a.theta();
        let rows = a
            .coordinates()
            .iter()
            .zip(b.coordinates())
            .zip(a.coordinates_h().iter().zip(a.coordinates_h_prime()));
        rows.enumerate().all(|(i, ((q0, q1), (d1, d2)))| {
            let floor = if i < n_angles {
                1e-9
            } else {
                1e-9 * self.length_scale()
            };
            let predicted = d1 * dt + 0.5 * d2 * dt * dt;
            let off = (q1 - q0 - predicted).abs();
            off <= 0.5 * (d1 * dt).abs().max(predicted.abs()) + floor
        })
    }
}

/// The interval from the two marches' ends.
fn interval(down: Reach, up: Reach) -> InputInterval {
    match (down, up) {
        (Reach::Limit(min), Reach::Limit(max)) => InputInterval::Limited { min, max },
        (down, up) => {
            let limit = |r: Reach| match r {
                Reach::Limit(t) => Some(t),
                Reach::Free(_) => None,
            };
            InputInterval::Unbounded {
                min: limit(down),
                max: limit(up),
            }
        }
    }
}
