//! The crate's one error type.

/// Everything that can go wrong in linkdyn, with the numbers that tell where and why.
///
/// Each variant names the offending item (a body, a joint, a loop, a field) and carries
/// the value that was rejected, so a caller can report it without re-deriving it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A parameter is out of its domain: a zero or negative length, a negative mass, a
    /// NaN or infinite number. `item` names it (for example `"joint 3 (c): point on body 2"`).
    #[error("invalid parameter {item}: {value} ({reason})")]
    InvalidParameter {
        /// What the parameter is, in words.
        item: String,
        /// The rejected value.
        value: f64,
        /// Why it is rejected.
        reason: &'static str,
    },
    /// An index refers to a body, joint or point that does not exist.
    #[error("unknown {kind} index {index} in {item} (there are {count})")]
    UnknownIndex {
        /// `"body"`, `"joint"`, `"point"`, …
        kind: &'static str,
        /// The index given.
        index: usize,
        /// How many there are.
        count: usize,
        /// Where the index was used.
        item: String,
    },
    /// A configuration (or an id) that belongs to one linkage was passed to another: a
    /// [`Configuration`](crate::Configuration) made or solved by one
    /// [`PlanarLinkage`](crate::PlanarLinkage) build, given to another's
    /// [`solve`](crate::Linkage::solve). Both are named by their
    /// [`PlanarLinkage::identity`](crate::PlanarLinkage::identity) (clones of a linkage
    /// share it); a new configuration of the linkage
    /// ([`Linkage::configuration`](crate::Linkage::configuration),
    /// [`solve_new`](crate::Linkage::solve_new)) is the way to solve it there.
    #[error("{item} belongs to linkage {owner}, not to linkage {linkage} it was passed to")]
    OtherLinkage {
        /// What was passed, and to what (`"PlanarLinkage::solve: configuration"`).
        item: String,
        /// Identity of the linkage it belongs to.
        owner: u64,
        /// Identity of the linkage it was passed to.
        linkage: u64,
    },
    /// An id made by one builder was given to a linkage (or its configuration) of
    /// another: a [`BodyId`](crate::BodyId) or [`JointId`](crate::JointId) names a part of
    /// the linkages its builder builds. A plain index (`BodyId::new`) is not checked.
    #[error("{item}: {kind} id {index} was made by builder {builder}, not by builder {expected} of this linkage")]
    ForeignId {
        /// Where the id was used.
        item: String,
        /// `"body"` or `"joint"`.
        kind: &'static str,
        /// The id's index.
        index: usize,
        /// Identity of the builder that made the id.
        builder: u64,
        /// Identity of the builder of the linkage it was given to.
        expected: u64,
    },
    /// The topology has the wrong mobility: a single-DOF solver needs F = 1.
    #[error("mobility F = {mobility} (Grübler–Kutzbach: 3(N−1) − 2J₁ − J₂ with N = {links}, J₁ = {lower_pairs}, J₂ = {higher_pairs}); a single-input linkage needs F = 1")]
    Mobility {
        /// The computed degrees of freedom.
        mobility: i64,
        /// Number of links N, the ground included.
        links: usize,
        /// Number of one-DOF pairs J₁ (a multiple joint of k bodies counts k − 1).
        lower_pairs: usize,
        /// Number of two-DOF pairs J₂.
        higher_pairs: usize,
    },
    /// The topology is not connected: some body cannot be reached from the ground.
    #[error("body {body} ({name}) is not connected to the ground through joints")]
    Disconnected {
        /// Index of the first unreachable body.
        body: usize,
        /// Its name.
        name: String,
    },
    /// The linkage cannot be assembled at this input: Newton did not converge, or the
    /// closed form has no real solution.
    #[error("loop {loop_index}{} does not close at θ = {theta}: residual {residual:e} m after {iterations} iterations", joint_list(.joints))]
    ClosureFailed {
        /// Input coordinate (rad, or m for a slider input).
        theta: f64,
        /// Index of the loop (cut joint) with the largest residual.
        loop_index: usize,
        /// Largest residual of that loop's equations (m for position rows).
        residual: f64,
        /// Newton iterations done.
        iterations: usize,
        /// The joints of that loop (of the dyad that failed, for a closed-form dyad), with
        /// their bodies' names; empty where the linkage has no joints to name.
        joints: Vec<JointLabel>,
    },
    /// The constraint Jacobian is (nearly) singular: a dead point or toggle position.
    #[error("dead point / toggle position at θ = {theta}: constraint Jacobian condition measure {condition:e} exceeds {limit:e} (loop {loop_index})")]
    Singular {
        /// Input coordinate (rad or m).
        theta: f64,
        /// Condition measure of Φ_q (ratio of largest to smallest LU pivot).
        condition: f64,
        /// The threshold that was exceeded.
        limit: f64,
        /// The loop whose equation row met the smallest pivot.
        loop_index: usize,
    },
    /// The input cannot pass θ: a closed-form dyad reaches a dead point there (its
    /// triangle flattens and beyond it the dyad does not assemble), met between two
    /// solves that both assembled.
    #[error("dead point at θ = {theta}: the dyad at joint {joint} (pivots at joints {pivots:?}, loop {loop_index}) does not assemble beyond it")]
    DeadPoint {
        /// Input coordinate of the dead point (rad or m).
        theta: f64,
        /// The dyad's middle joint (index into the linkage's joints).
        joint: usize,
        /// The joints that attach the dyad to known bodies.
        pivots: [usize; 2],
        /// The loop the dyad closes.
        loop_index: usize,
    },
    /// A change point: a closed-form dyad's triangle flattens while the input can go on,
    /// and two assembly branches cross; reported only when
    /// [`SolverOptions::change_points`](crate::SolverOptions::change_points) says
    /// [`ChangePoints::Stop`](crate::ChangePoints::Stop).
    #[error("change point at θ = {theta}: the dyad at joint {joint} (pivots at joints {pivots:?}, loop {loop_index}) flattens and two assemblies cross")]
    ChangePoint {
        /// Input coordinate of the change point (rad or m).
        theta: f64,
        /// The dyad's middle joint (index into the linkage's joints).
        joint: usize,
        /// The joints that attach the dyad to known bodies.
        pivots: [usize; 2],
        /// The loop the dyad closes.
        loop_index: usize,
    },
    /// A dependent coordinate moved further between two solves than its kinematic
    /// coefficients predict: the solver jumped to another assembly branch.
    #[error("branch jump at θ = {theta}: coordinate {coordinate} moved {jump:e}, coefficients predicted {predicted:e}")]
    BranchJump {
        /// Input coordinate after the step.
        theta: f64,
        /// Index of the dependent coordinate in q.
        coordinate: usize,
        /// The change that happened.
        jump: f64,
        /// The change the Taylor prediction from the previous solve allowed.
        predicted: f64,
    },
    /// A solve failed because the input lies beyond the interval in which the assembly
    /// it continued from exists
    /// ([`PlanarLinkage::input_range`](crate::PlanarLinkage::input_range)); produced by
    /// [`PlanarLinkage`](crate::PlanarLinkage)'s [`solve`](crate::Linkage::solve) for a
    /// loop that does not close there (`source` is then [`Error::ClosureFailed`]), and by
    /// [`PlanarLinkage::solve_in_range`](crate::PlanarLinkage::solve_in_range) and
    /// [`PlanarLinkage::name_limit`](crate::PlanarLinkage::name_limit) for any failure.
    #[error("θ = {theta} is beyond the input range of this assembly (nearest limit θ = {limit}): {source}")]
    OutOfRange {
        /// The input asked for (rad, or m for a slider input).
        theta: f64,
        /// The limit of the assembly's interval nearest to θ (rad or m): the last input
        /// at which it solves.
        limit: f64,
        /// The solver's own error at θ.
        source: Box<Error>,
    },
    /// The integrator's step size fell below its minimum.
    #[error("step size underflow at t = {t} s: h = {step:e} s (state θ = {theta}, θ̇ = {omega})")]
    StepSizeUnderflow {
        /// Time reached, s.
        t: f64,
        /// The step size that was too small, s.
        step: f64,
        /// Input coordinate at t.
        theta: f64,
        /// Input rate at t.
        omega: f64,
    },
    /// A run's output grid t₀ + k·Δt ≤ t₀ + duration holds more samples than
    /// [`simulate::MAX_SAMPLES`](crate::simulate::MAX_SAMPLES).
    #[error("{samples:e} samples (duration {duration} s at an output interval of {output_interval:e} s) exceed the cap of {limit} samples per run")]
    TooManySamples {
        /// The run's duration, s.
        duration: f64,
        /// The output interval Δt, s.
        output_interval: f64,
        /// Samples on the grid (may be ∞).
        samples: f64,
        /// The cap.
        limit: u64,
    },
    /// The integrator took more steps than allowed.
    #[error("too many steps: {steps} steps reached t = {t} s of the requested span (state θ = {theta}, θ̇ = {omega})")]
    TooManySteps {
        /// Time reached, s.
        t: f64,
        /// Steps taken.
        steps: usize,
        /// Input coordinate at t.
        theta: f64,
        /// Input rate at t.
        omega: f64,
    },
    /// A right-hand side, an event function or a model value was NaN or infinite.
    #[error("non-finite {what} at t = {t} s (θ = {theta}, θ̇ = {omega})")]
    NonFinite {
        /// Which quantity.
        what: &'static str,
        /// Time, s.
        t: f64,
        /// Input coordinate.
        theta: f64,
        /// Input rate.
        omega: f64,
    },
    /// The generalised inertia is not positive: the model cannot be integrated there.
    #[error("generalised inertia I = {inertia:e} is not positive at θ = {theta}")]
    NonPositiveInertia {
        /// Input coordinate.
        theta: f64,
        /// The value of I(θ).
        inertia: f64,
    },
    /// The generalised inertia (nearly) vanishes: I(θ) is below `limit` times its scale
    /// (the inertia the masses would have if each moved as fast as the fastest body), so
    /// the masses stand still here while the linkage moves and θ̈ = (M − C·θ̇²)/I has no
    /// bound — a slider-crank whose only mass is the piston, at a dead centre.
    #[error("generalised inertia I = {inertia:e} at θ = {theta} is below {limit:e} of its scale {scale:e}: the masses stand still here while the linkage moves")]
    VanishingInertia {
        /// Input coordinate (rad or m).
        theta: f64,
        /// The value of I(θ), kg·m² (kg for a slider input).
        inertia: f64,
        /// The scale it is compared with, in the unit of I.
        scale: f64,
        /// The ratio I/scale below which I counts as vanished.
        limit: f64,
    },
    /// The joint reactions are not determined by the Newton–Euler equations at this pose:
    /// the drive cannot move the mechanism there (a dead point for the chosen drive joint)
    /// or the pairs constrain a body redundantly.
    #[error("joint reactions undetermined at θ = {theta}: equation matrix condition measure {condition:e} exceeds {limit:e} (weakest row: body {body})")]
    ReactionsUndetermined {
        /// Input coordinate (rad or m).
        theta: f64,
        /// Ratio of largest to smallest LU pivot of the scaled equation matrix.
        condition: f64,
        /// The threshold that was exceeded.
        limit: f64,
        /// The body whose equation row met the smallest pivot.
        body: usize,
    },
    /// A load gives only its generalised moment, not the forces it puts on each body, so
    /// the joint reactions cannot be found (implement [`Load::wrenches`](crate::Load::wrenches)).
    #[error("load {index} ({name}) does not provide body wrenches, needed for joint reactions")]
    LoadWithoutWrenches {
        /// Index of the load, in the order added.
        index: usize,
        /// Its [`Load::name`](crate::Load::name).
        name: String,
    },
    /// A load cannot be tabulated: it does not say how its generalised moment splits into
    /// a potential and a position factor ([`Load::tabulation`](crate::Load::tabulation)).
    #[error("load {index} ({name}) cannot be tabulated (Load::tabulation is None)")]
    LoadNotTabulated {
        /// Index of the load, in the order added.
        index: usize,
        /// Its [`Load::name`](crate::Load::name).
        name: String,
    },
    /// An input coordinate outside a bounded table's interval.
    #[error("θ = {theta} is outside the table [{start}, {end}]")]
    OutsideTable {
        /// The input coordinate asked for (rad or m).
        theta: f64,
        /// Start of the table (rad or m).
        start: f64,
        /// End of the table (rad or m).
        end: f64,
    },
    /// A table's automatic refinement did not reach its error target.
    #[error("table error {achieved:e} above the target {tolerance:e} at {intervals} intervals")]
    TableTolerance {
        /// The target relative error.
        tolerance: f64,
        /// The largest relative error reached.
        achieved: f64,
        /// Intervals of the finest table tried.
        intervals: usize,
    },
    /// An iterative fit or search ended without meeting its target.
    #[error("{item}: not converged after {iterations} iterations (residual {residual:e})")]
    NotConverged {
        /// What was being fitted or searched for, with the residual's unit.
        item: String,
        /// Iterations done.
        iterations: usize,
        /// The last residual, in the unit `item` states.
        residual: f64,
    },
    /// The motion does not complete a period of the input: from θ̇₀ at θ₀ the rate fell to
    /// 0 (or reversed) at θ, or the period took more than
    /// [`simulate::STALL_TIME_FACTOR`](crate::simulate::STALL_TIME_FACTOR) times as long as
    /// it would at the constant rate θ̇₀.
    #[error("the motion stalls: from θ̇₀ = {omega0} at θ₀ = {theta0} it reaches only θ = {theta} (θ̇ = {omega}, t = {t} s) of a period ending at θ = {theta_end}")]
    Stalled {
        /// Start of the period, rad (or m).
        theta0: f64,
        /// Rate at the start, rad/s (or m/s).
        omega0: f64,
        /// Where the period would end, θ₀ + Θ.
        theta_end: f64,
        /// Input coordinate reached.
        theta: f64,
        /// Rate there.
        omega: f64,
        /// Time taken to get there from the start of the period, s.
        t: f64,
    },
    /// A periodic orbit was found but is not asymptotically stable: its multiplier
    /// λ = dP/dθ̇₀ of the return map has |λ| ≥ 1 − 10⁻⁹
    /// ([`simulate::NEUTRAL_BAND`](crate::simulate::NEUTRAL_BAND)), so a perturbation does
    /// not decay.
    #[error("the periodic orbit through θ₀ = {theta0} with θ̇₀ = {omega0} is not stable: multiplier λ = {multiplier} (|λ| ≥ 1 − 1e-9)")]
    UnstableOrbit {
        /// Start of the period, rad (or m).
        theta0: f64,
        /// Rate at the fixed point, rad/s (or m/s).
        omega0: f64,
        /// The multiplier λ.
        multiplier: f64,
    },
    /// A root search whose interval holds no sign change of the function.
    #[error("{item}: no sign change in [{lo}, {hi}] (f = {f_lo:e} at {lo}, {f_hi:e} at {hi})")]
    RootNotBracketed {
        /// The quantity searched for and the function's meaning, with units.
        item: String,
        /// Lower end of the interval.
        lo: f64,
        /// Upper end of the interval.
        hi: f64,
        /// The function at `lo`.
        f_lo: f64,
        /// The function at `hi`.
        f_hi: f64,
    },
    /// A model file could not be read.
    #[error("model file: {field}: {message}")]
    ModelFile {
        /// The field path (for example `"bodies[2].mass"`) or `"line L, column C"`.
        field: String,
        /// What is wrong.
        message: String,
    },
    /// An error of the model during a run (a dead point reached mid-walk, for example),
    /// with the time and state of the evaluation that failed.
    #[error("at t = {t} s (θ = {theta}, θ̇ = {omega}): {source}")]
    During {
        /// Time of the failed evaluation, s (a stage of the step being attempted, or an
        /// output sample).
        t: f64,
        /// Input coordinate there.
        theta: f64,
        /// Input rate there.
        omega: f64,
        /// The model's error.
        source: Box<Error>,
    },
}

impl Error {
    /// This error as [`Error::During`] at time t (s) and state y; an error that already
    /// says when it happened is returned as it is.
    #[cfg_attr(not(feature = "quadruped"), allow(dead_code))] // the walk's
    pub(crate) fn during(self, t: f64, y: [f64; 2]) -> Error {
        match self {
            Error::During { .. }
            | Error::NonFinite { .. }
            | Error::StepSizeUnderflow { .. }
            | Error::TooManySteps { .. } => self,
            other => Error::During {
                t,
                theta: y[0],
                omega: y[1],
                source: Box::new(other),
            },
        }
    }

    /// The error under any [`Error::During`] wrappers: the model's own.
    ///
    /// # Example
    /// ```
    /// use linkdyn::quadruped::{CrankArrangement, LegDimensions, Machine, MassAssumptions};
    /// use linkdyn::quadruped::WalkOptions;
    /// let m = Machine::new(LegDimensions::design_n(), CrankArrangement::A, MassAssumptions::default())?;
    /// let e = m.walk(&WalkOptions { output_interval: -1.0, ..Default::default() }).unwrap_err();
    /// assert!(matches!(e.root(), linkdyn::Error::InvalidParameter { .. }));
    /// # Ok::<(), linkdyn::Error>(())
    /// ```
    pub fn root(&self) -> &Error {
        match self {
            Error::During { source, .. } => source.root(),
            other => other,
        }
    }
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Checks that `value` is finite; `item` names it in the error.
/// [`Error::InvalidParameter`] for `item` with `value` and `reason`.
pub(crate) fn invalid(item: String, value: f64, reason: &'static str) -> Error {
    Error::InvalidParameter {
        item,
        value,
        reason,
    }
}

pub(crate) fn finite(item: impl FnOnce() -> String, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(Error::InvalidParameter {
            item: item(),
            value,
            reason: "must be finite",
        })
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(item: impl FnOnce() -> String, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::InvalidParameter {
            item: item(),
            value,
            reason: "must be finite and > 0",
        })
    }
}

/// Checks that `value` is finite and not negative.
#[allow(dead_code)] // for mass properties (the eom layer)
pub(crate) fn non_negative(item: impl FnOnce() -> String, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::InvalidParameter {
            item: item(),
            value,
            reason: "must be finite and ≥ 0",
        })
    }
}

/// A joint named in an error: its index in the linkage and the names of its two bodies
/// (empty where not known).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct JointLabel {
    /// Index of the joint (the order of `PlanarBuilder`'s pairs).
    pub index: usize,
    /// Names of its bodies a and b.
    pub bodies: [String; 2],
}

impl std::fmt::Display for JointLabel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.bodies {
            [a, b] if !a.is_empty() || !b.is_empty() => write!(f, "{} ({a}–{b})", self.index),
            _ => write!(f, "{}", self.index),
        }
    }
}

/// " (joints 1 (crank–coupler), 2 (coupler–rocker))", or nothing for no joints.
fn joint_list(joints: &[JointLabel]) -> String {
    if joints.is_empty() {
        return String::new();
    }
    let names: Vec<String> = joints.iter().map(ToString::to_string).collect();
    format!(" (joints {})", names.join(", "))
}
