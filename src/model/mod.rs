//! Model files: a versioned JSON description of a generic planar linkage with its mass
//! properties, loads, initial state and run settings (feature `serde`, on by default).
//!
//! The format is documented field by field in `docs/model-file.md`, with a complete
//! four-bar in `examples/four_bar.json`. Reading validates everything: a JSON syntax error
//! names its line and column, every other fault the field, as a JSON path
//! (`loads[2].stiffness`), in [`Error::ModelFile`]. Writing and reading again gives the
//! same [`ModelFile`].
//!
//! # Example
//! ```
//! use linkdyn::model::ModelFile;
//! let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/four_bar.json"))?;
//! let file = ModelFile::from_json(&text)?;
//! assert_eq!(ModelFile::from_json(&file.to_json()?)?, file);
//! let model = file.build()?;
//! let run = model.simulation()?.run(model.initial)?;
//! assert!(run.relative_balance_error() < 1e-6);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod pose_form;
mod spec;
mod strict;

pub use pose_form::{Form, PoseBodySpec, PoseInputSpec, PoseJointSpec, PoseModelFile};
pub use spec::{
    AdamsSpec, BodyPointSpec, BodySpec, ConstantTorqueSpec, Dopri5Spec, GravitySpec, InitialSpec,
    InputSpec, IntegratorSpec, JointSpec, LoadSpec, MassSpec, ModelFile, MotorLineSpec,
    PointForceSpec, PrismaticSpec, RevoluteSpec, Rk4Spec, RollingSpec, RunSpec, SolverSpec,
    SpringDamperSpec, TableSpec, TorqueLawSpec, TorqueSpec, TorsionSpringDamperSpec,
    FORMAT_VERSION,
};

use crate::eom::{
    Extent, GeneralisedEom, Gravity, Load, MassProperties, PointForce, SpringDamper, TableOptions,
    TabulatedEom, Torque, TorqueLaw, TorsionSpringDamper,
};
use crate::integrate::{AdamsOptions, AdaptiveOptions, Dopri5Options, Rk4Options};
use crate::linkage::{BodyId, Linkage, PlanarBuilder, PlanarLinkage, SolverOptions};
use crate::math::Vec2;
use crate::simulate::{
    InitialState, Method, NamedPoint, Simulation, SimulationOptions, MAX_SAMPLES,
};
use crate::{Error, Result};

/// Farthest the initial input may lie from the reference input, rad (or m): the solver
/// marches between them.
const MAX_INITIAL_OFFSET: f64 = 1e4;
/// Most continuation steps the solver may need to reach the initial input.
const MAX_MARCH_STEPS: f64 = 1e6;
/// Most Newton iterations a file may ask for.
const MAX_NEWTON_ITERATIONS: usize = 1000;
/// Finest absolute tolerance a file may ask of θ and θ̇: f64 resolves a unit θ to 2.2e-16,
/// so a finer one cannot be met (1e-300 made the step-size guess overflow).
const MIN_ATOL: f64 = 1e-15;

/// A model built from a file: the equation of motion, the initial state and the run
/// settings.
#[derive(Debug)]
pub struct Model {
    /// The generalised EOM of the file's linkage, masses and loads.
    pub eom: GeneralisedEom<PlanarLinkage>,
    /// The file's initial state.
    pub initial: InitialState,
    /// The file's run settings.
    pub options: SimulationOptions,
    /// The named points of the file's bodies, by body index and then by name.
    pub points: Vec<NamedPoint>,
    /// The tables of the EOM the run takes θ̈ from (`run.table`), `None` for an exact run.
    pub table: Option<TabulatedEom>,
}

impl Model {
    /// A [`Simulation`] of the model with its run settings.
    ///
    /// # Errors
    /// As [`Simulation::new`] (the settings were validated on reading, so only a caller's
    /// change of `options` can fail here).
    pub fn simulation(&self) -> Result<Simulation<'_, PlanarLinkage>> {
        let sim = Simulation::new(&self.eom, self.options)?;
        match &self.table {
            Some(table) => sim.with_table(table),
            None => Ok(sim),
        }
    }
}

/// Most intervals a file's table may reach (2²⁰: 16 MB of tables per channel pair).
const MAX_TABLE_INTERVALS: usize = 1 << 20;

/// The EOM's tables as `run.table` asks: one periodic turn from θ₀ = `theta0` (rad), or
/// the bounded `range`.
fn table(
    eom: &GeneralisedEom<PlanarLinkage>,
    spec: TableSpec,
    theta0: f64,
) -> Result<TabulatedEom> {
    check(
        || "run.table.tolerance".into(),
        spec.tolerance,
        Rule::Positive,
    )?;
    if spec.intervals == 0 || spec.intervals > spec.max_intervals {
        return Err(fault(
            "run.table.intervals",
            format!(
                "must be 1 ..= run.table.max_intervals ({}), got {}",
                spec.max_intervals, spec.intervals
            ),
        ));
    }
    if spec.max_intervals > MAX_TABLE_INTERVALS {
        return Err(fault(
            "run.table.max_intervals",
            format!(
                "must be at most {MAX_TABLE_INTERVALS}, got {}",
                spec.max_intervals
            ),
        ));
    }
    let (start, end, extent, field) = match spec.range {
        Some([from, to]) => {
            check(|| "run.table.range[0]".into(), from, Rule::Finite)?;
            check(|| "run.table.range[1]".into(), to, Rule::Finite)?;
            if !(to > from) {
                return Err(fault(
                    "run.table.range",
                    format!("must have to > from, got [{from}, {to}]"),
                ));
            }
            (from, to, Extent::Bounded, "run.table.range")
        }
        None => (
            theta0,
            theta0 + std::f64::consts::TAU,
            Extent::Periodic,
            "run.table",
        ),
    };
    let options = TableOptions {
        intervals: spec.intervals,
        tolerance: Some(spec.tolerance),
        max_intervals: spec.max_intervals,
        extent,
    };
    TabulatedEom::new(eom, start, end, &options).map_err(|e| fault(field, e.to_string()))
}

fn fault(field: impl Into<String>, message: impl Into<String>) -> Error {
    Error::ModelFile {
        field: field.into(),
        message: message.into(),
    }
}

/// How a number is checked.
#[derive(Clone, Copy)]
enum Rule {
    Finite,
    NonNegative,
    Positive,
}

fn check(field: impl FnOnce() -> String, value: f64, rule: Rule) -> Result<()> {
    let (ok, want) = match rule {
        Rule::Finite => (value.is_finite(), "finite"),
        Rule::NonNegative => (value.is_finite() && value >= 0.0, "finite and ≥ 0"),
        Rule::Positive => (value.is_finite() && value > 0.0, "finite and > 0"),
    };
    if ok {
        Ok(())
    } else {
        Err(fault(field(), format!("must be {want}, got {value}")))
    }
}

/// The adaptive integrators' tolerances, largest step and step count.
fn check_tolerances(
    rtol: f64,
    atol: [f64; 2],
    max_step: Option<f64>,
    max_steps: usize,
) -> Result<()> {
    check(|| "run.integrator.rtol".into(), rtol, Rule::NonNegative)?;
    for (i, a) in atol.into_iter().enumerate() {
        let field = || format!("run.integrator.atol[{i}]");
        check(field, a, Rule::Positive)?;
        if a < MIN_ATOL {
            return Err(fault(
                field(),
                format!("{a:e} is finer than f64 resolves (at least {MIN_ATOL:e})"),
            ));
        }
    }
    if let Some(h) = max_step {
        check(|| "run.integrator.max_step".into(), h, Rule::Positive)?;
    }
    check_max_steps(max_steps)
}

/// Every integrator needs at least one step.
fn check_max_steps(max_steps: usize) -> Result<()> {
    if max_steps == 0 {
        return Err(fault(
            "run.integrator.max_steps",
            "must be ≥ 1, got 0 (no step could be taken)",
        ));
    }
    Ok(())
}

/// The shared settings of an adaptive integrator from its file settings, validated; the
/// rest at their defaults.
fn adaptive_options(
    rtol: f64,
    atol: [f64; 2],
    max_step: Option<f64>,
    max_steps: usize,
) -> Result<AdaptiveOptions> {
    check_tolerances(rtol, atol, max_step, max_steps)?;
    Ok(AdaptiveOptions {
        rtol,
        atol,
        max_step: max_step.unwrap_or(f64::INFINITY),
        max_steps,
        ..Default::default()
    })
}

/// The options of DOPRI5 or DOP853 from their file settings, validated.
fn pair_options(spec: Dopri5Spec) -> Result<Dopri5Options> {
    adaptive_options(spec.rtol, spec.atol, spec.max_step, spec.max_steps)
}

fn check_point(field: &str, p: [f64; 2]) -> Result<()> {
    check(|| format!("{field}[0]"), p[0], Rule::Finite)?;
    check(|| format!("{field}[1]"), p[1], Rule::Finite)
}

fn check_direction(field: &str, d: [f64; 2]) -> Result<()> {
    check_point(field, d)?;
    if d[0] == 0.0 && d[1] == 0.0 {
        return Err(fault(field, "must not be the zero vector"));
    }
    Ok(())
}

fn check_body(field: impl FnOnce() -> String, index: usize, count: usize) -> Result<()> {
    if index < count {
        Ok(())
    } else {
        Err(fault(
            field(),
            format!("unknown body index {index} (there are {count} bodies, the ground is 0)"),
        ))
    }
}

fn vec2(p: [f64; 2]) -> Vec2 {
    Vec2::new(p[0], p[1])
}

/// The number after `prefix` at the start of `item` ("joint 3 (…)" → 3).
fn leading_index(item: &str, prefix: &str) -> Option<usize> {
    let rest = item.strip_prefix(prefix)?;
    let digits: String = rest.chars().take_while(char::is_ascii_digit).collect();
    digits.parse().ok()
}

/// Names the field of a builder error.
fn builder_fault(e: Error) -> Error {
    let message = e.to_string();
    let field = match &e {
        Error::InvalidParameter { item, .. } | Error::UnknownIndex { item, .. } => {
            if let Some(j) = leading_index(item, "joint ") {
                format!("joints[{j}]")
            } else if let Some(b) = leading_index(item, "body ") {
                format!("bodies[{b}]")
            } else if item.contains("input") {
                "input.joint".into()
            } else {
                "joints".into()
            }
        }
        Error::Disconnected { body, .. } => format!("bodies[{body}]"),
        Error::Mobility { .. } => "joints".into(),
        Error::ClosureFailed { .. } | Error::Singular { .. } | Error::BranchJump { .. } => {
            return fault(
                "input.theta",
                format!("the approximate pose (bodies[].angle at input.theta) does not assemble: {message}"),
            )
        }
        _ => "joints".into(),
    };
    fault(field, message)
}

/// Joins JSON path segments: `a` + `b` → `a.b`, `a` + `[1]` → `a[1]`.
fn join_path(base: &str, rest: &str) -> String {
    if base.is_empty() {
        rest.to_string()
    } else if rest.starts_with('[') {
        format!("{base}{rest}")
    } else {
        format!("{base}.{rest}")
    }
}

/// Names the field of a serde error at `path` (serde_path_to_error's, `.` for the top).
fn deserialize_fault(path: &str, message: String) -> Error {
    let mut base = if path == "." {
        String::new()
    } else {
        path.to_string()
    };
    let mut message = message;
    // A tagged object reports the path inside it as "at `inner`: message".
    while let Some(rest) = message.strip_prefix(spec::AT) {
        let Some((inner, tail)) = rest.split_once("`: ") else {
            break;
        };
        base = join_path(&base, inner);
        message = tail.to_string();
    }
    // serde names a missing field in the message, at its parent's path; an unknown field
    // is already the last segment of the path.
    let quoted = |marker: &str| {
        message
            .strip_prefix(marker)
            .and_then(|r| r.split('`').next())
            .map(str::to_string)
    };
    if let Some(name) = quoted("missing field `") {
        base = join_path(&base, &name);
    } else if let Some(name) = quoted("unknown field `") {
        if !base.ends_with(&name) {
            base = join_path(&base, &name);
        }
    }
    if base.is_empty() {
        base = "(top level)".into();
    }
    fault(base, message)
}

impl ModelFile {
    /// Reads and validates a model file from JSON text.
    ///
    /// # Errors
    /// [`Error::ModelFile`] naming `line L, column C` for a JSON syntax error and the
    /// field's JSON path (`bodies[2].mass.inertia`) for anything else: a key given twice
    /// in one object (its line and column in the message), a wrong version, a missing or
    /// unknown field, a wrong type, a value out of its domain, an unknown body
    /// or joint index, a mobility other than 1, a pose that does not assemble.
    pub fn from_json(text: &str) -> Result<ModelFile> {
        Self::from_slice(text.as_bytes())
    }

    /// As [`Self::from_json`], from bytes (invalid UTF-8 is a syntax error with its
    /// position; a leading UTF-8 byte-order mark is skipped).
    ///
    /// # Errors
    /// As [`Self::from_json`].
    pub fn from_slice(bytes: &[u8]) -> Result<ModelFile> {
        let value = strict::parse(bytes)?;
        let Some(object) = value.as_object() else {
            return Err(fault("(top level)", "a model file is a JSON object"));
        };
        let version = match object.get("version") {
            None => {
                return Err(fault(
                    "version",
                    "missing field (this reader knows versions 1 and 2)",
                ))
            }
            Some(v) => match v.as_u64() {
                Some(1) => 1,
                Some(2) => 2,
                _ => {
                    return Err(fault(
                        "version",
                        format!("unsupported version {v} (this reader knows versions 1 and 2)"),
                    ))
                }
            },
        };
        let mut value = value;
        let form = match (
            version,
            value.as_object_mut().and_then(|o| o.remove("form")),
        ) {
            (_, None) => Form::BodyFrames,
            (1, Some(_)) => {
                return Err(fault(
                    "form",
                    "unknown field in version 1 (the pose form is version 2)",
                ))
            }
            (_, Some(f)) => serde_json::from_value::<Form>(f)
                .map_err(|e| fault("form", format!("{e}: \"body_frames\" or \"pose\"")))?,
        };
        let typed_fault = |e: serde_path_to_error::Error<serde_json::Error>| {
            let path = e.path().to_string();
            deserialize_fault(&path, e.into_inner().to_string())
        };
        if form == Form::Pose {
            if let Some(o) = value.as_object_mut() {
                o.insert("form".into(), serde_json::Value::from("pose"));
            }
            let pose: PoseModelFile =
                serde_path_to_error::deserialize(value).map_err(typed_fault)?;
            return pose.to_body_frames();
        }
        let file: ModelFile = serde_path_to_error::deserialize(value).map_err(typed_fault)?;
        file.build()?;
        Ok(file)
    }

    /// Reads and validates a model file.
    ///
    /// # Errors
    /// [`Error::ModelFile`] naming the path for an I/O error, otherwise as
    /// [`Self::from_json`].
    pub fn read(path: &std::path::Path) -> Result<ModelFile> {
        let bytes =
            std::fs::read(path).map_err(|e| fault(path.display().to_string(), e.to_string()))?;
        Self::from_slice(&bytes)
    }

    /// The file as pretty-printed JSON (numbers written so they read back bit-identical).
    ///
    /// # Errors
    /// The validation errors of [`Self::build`]: an invalid model is not written.
    pub fn to_json(&self) -> Result<String> {
        self.build()?;
        serde_json::to_string_pretty(self).map_err(|e| fault("(top level)", e.to_string()))
    }

    /// Validates the file and builds the model: the linkage, its EOM, the initial state
    /// and the run settings.
    ///
    /// # Errors
    /// [`Error::ModelFile`] naming the field, as [`Self::from_json`].
    pub fn build(&self) -> Result<Model> {
        if !(1..=FORMAT_VERSION).contains(&self.version) {
            return Err(fault(
                "version",
                format!(
                    "unsupported version {} (this reader knows versions 1 and 2)",
                    self.version
                ),
            ));
        }
        let masses = self.masses()?;
        let linkage = self.linkage()?;
        let mut eom =
            GeneralisedEom::new(linkage, masses).map_err(|e| fault("bodies", e.to_string()))?;
        for (i, spec) in self.loads.iter().enumerate() {
            let load = self.load(i, spec)?;
            eom.add_load(load)
                .map_err(|e| fault(format!("loads[{i}]"), e.to_string()))?;
        }
        let initial = self.initial_state()?;
        let mut cfg = eom.linkage().configuration();
        eom.terms(initial.t, initial.theta, initial.omega, &mut cfg)
            .map_err(|e| match e {
                Error::NonPositiveInertia { .. } => {
                    fault("bodies", format!("every body is massless: {e}"))
                }
                other => fault(
                    "initial.theta",
                    format!("the linkage cannot start here: {other}"),
                ),
            })?;
        let options = self.simulation_options()?;
        let points = self.named_points()?;
        let table = match self.run.table {
            Some(spec) => Some(table(&eom, spec, initial.theta)?),
            None => None,
        };
        Ok(Model {
            eom,
            initial,
            options,
            points,
            table,
        })
    }

    /// The bodies' named points, validated: finite, names unique and made of ASCII
    /// letters, digits and `_` (they become CSV column names).
    fn named_points(&self) -> Result<Vec<NamedPoint>> {
        let mut out: Vec<NamedPoint> = Vec::new();
        for (i, b) in self.bodies.iter().enumerate() {
            for (name, &p) in &b.points {
                let field = format!("bodies[{i}].points.{name}");
                let plain = name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
                if name.is_empty() || !plain {
                    return Err(fault(
                        field,
                        format!("a point name is ASCII letters, digits and `_`, got {name:?}"),
                    ));
                }
                if let Some(other) = out.iter().find(|q| q.name == *name) {
                    return Err(fault(
                        field,
                        format!("the name is taken by a point of body {}", other.body),
                    ));
                }
                check_point(&field, p)?;
                out.push(NamedPoint {
                    name: name.clone(),
                    body: i.into(),
                    local: vec2(p),
                });
            }
        }
        Ok(out)
    }

    fn masses(&self) -> Result<Vec<MassProperties>> {
        let Some(ground) = self.bodies.first() else {
            return Err(fault("bodies", "must list at least the ground (body 0)"));
        };
        if ground.mass.is_some() {
            return Err(fault(
                "bodies[0].mass",
                "the ground (body 0) carries no mass",
            ));
        }
        if ground.angle != 0.0 {
            return Err(fault(
                "bodies[0].angle",
                format!("the ground's angle is 0, got {}", ground.angle),
            ));
        }
        let mut out = Vec::with_capacity(self.bodies.len());
        for (i, b) in self.bodies.iter().enumerate() {
            check(|| format!("bodies[{i}].angle"), b.angle, Rule::Finite)?;
            let Some(m) = b.mass else {
                out.push(MassProperties::massless());
                continue;
            };
            check(
                || format!("bodies[{i}].mass.mass"),
                m.mass,
                Rule::NonNegative,
            )?;
            check_point(&format!("bodies[{i}].mass.cg"), m.cg)?;
            check(
                || format!("bodies[{i}].mass.inertia"),
                m.inertia,
                Rule::NonNegative,
            )?;
            out.push(
                MassProperties::new(m.mass, vec2(m.cg), m.inertia)
                    .map_err(|e| fault(format!("bodies[{i}].mass"), e.to_string()))?,
            );
        }
        Ok(out)
    }

    fn linkage(&self) -> Result<PlanarLinkage> {
        let n = self.bodies.len();
        let mut b = PlanarBuilder::new();
        for body in &self.bodies[1..] {
            b.body(&body.name, body.angle);
        }
        for (j, joint) in self.joints.iter().enumerate() {
            let f = |name: &str| format!("joints[{j}].{name}");
            let (a, bb) = match *joint {
                JointSpec::Revolute(RevoluteSpec {
                    a,
                    point_a,
                    b: jb,
                    point_b,
                    assembly,
                }) => {
                    check_body(|| f("a"), a, n)?;
                    check_body(|| f("b"), jb, n)?;
                    check_point(&f("point_a"), point_a)?;
                    check_point(&f("point_b"), point_b)?;
                    let j = b.revolute(
                        BodyId::new(a),
                        vec2(point_a),
                        BodyId::new(jb),
                        vec2(point_b),
                    );
                    if let Some(mode) = assembly {
                        b.assembly(j, mode);
                    }
                    (a, jb)
                }
                JointSpec::Prismatic(PrismaticSpec {
                    a,
                    point_a,
                    direction,
                    b: jb,
                    point_b,
                    slide,
                }) => {
                    check_body(|| f("a"), a, n)?;
                    check_body(|| f("b"), jb, n)?;
                    check_point(&f("point_a"), point_a)?;
                    check_point(&f("point_b"), point_b)?;
                    check_direction(&f("direction"), direction)?;
                    check(|| f("slide"), slide, Rule::Finite)?;
                    b.prismatic(
                        BodyId::new(a),
                        vec2(point_a),
                        vec2(direction),
                        BodyId::new(jb),
                        vec2(point_b),
                        slide,
                    );
                    (a, jb)
                }
                JointSpec::Rolling(RollingSpec {
                    line,
                    point,
                    direction,
                    disc,
                    centre,
                    radius,
                    contact_at_zero,
                }) => {
                    check_body(|| f("line"), line, n)?;
                    check_body(|| f("disc"), disc, n)?;
                    check_point(&f("point"), point)?;
                    check_direction(&f("direction"), direction)?;
                    check_point(&f("centre"), centre)?;
                    check(|| f("radius"), radius, Rule::Positive)?;
                    check(|| f("contact_at_zero"), contact_at_zero, Rule::Finite)?;
                    b.rolling(
                        BodyId::new(line),
                        vec2(point),
                        vec2(direction),
                        BodyId::new(disc),
                        vec2(centre),
                        radius,
                        contact_at_zero,
                    );
                    (line, disc)
                }
            };
            if a == bb {
                return Err(fault(f("b"), format!("joins body {a} to itself")));
            }
        }
        let input = self.input;
        if input.joint >= self.joints.len() {
            return Err(fault(
                "input.joint",
                format!(
                    "unknown joint index {} (there are {} joints)",
                    input.joint,
                    self.joints.len()
                ),
            ));
        }
        if matches!(self.joints[input.joint], JointSpec::Rolling(_)) {
            return Err(fault(
                "input.joint",
                "the input must be a revolute or prismatic pair",
            ));
        }
        check(|| "input.theta".into(), input.theta, Rule::Finite)?;
        b.input(crate::linkage::JointId::new(input.joint), input.theta);
        b.options(self.solver_options()?);
        let topology = b.topology();
        if topology.mobility() != 1 {
            return Err(fault("joints", topology.mobility_error().to_string()));
        }
        b.build().map_err(builder_fault)
    }

    fn solver_options(&self) -> Result<SolverOptions> {
        let s = self.solver;
        check(|| "solver.tolerance".into(), s.tolerance, Rule::Positive)?;
        check(
            || "solver.singular_ratio".into(),
            s.singular_ratio,
            Rule::Positive,
        )?;
        check(|| "solver.max_step".into(), s.max_step, Rule::Positive)?;
        check(
            || "solver.branch_tolerance".into(),
            s.branch_tolerance,
            Rule::Positive,
        )?;
        if s.max_iterations == 0 || s.max_iterations > MAX_NEWTON_ITERATIONS {
            return Err(fault(
                "solver.max_iterations",
                format!(
                    "must be 1 to {MAX_NEWTON_ITERATIONS}, got {}",
                    s.max_iterations
                ),
            ));
        }
        Ok(SolverOptions {
            tolerance: s.tolerance,
            max_iterations: s.max_iterations,
            singular_ratio: s.singular_ratio,
            max_step: s.max_step,
            branch_tolerance: s.branch_tolerance,
            // The method changes speed, not results (tests/dyad.rs): not a model datum.
            ..SolverOptions::default()
        })
    }

    fn load(&self, i: usize, spec: &LoadSpec) -> Result<Box<dyn Load>> {
        let n = self.bodies.len();
        let f = |name: &str| format!("loads[{i}].{name}");
        let wrap = |e: Error| fault(format!("loads[{i}]"), e.to_string());
        Ok(match *spec {
            LoadSpec::Gravity(GravitySpec { g, slope }) => {
                check(|| f("g"), g, Rule::NonNegative)?;
                check(|| f("slope"), slope, Rule::Finite)?;
                Box::new(Gravity::on_slope(g, slope).map_err(wrap)?)
            }
            LoadSpec::Torque(TorqueSpec { on, reaction, law }) => {
                check_body(|| f("on"), on, n)?;
                check_body(|| f("reaction"), reaction, n)?;
                if on == reaction {
                    return Err(fault(
                        f("reaction"),
                        format!("must differ from `on` ({on})"),
                    ));
                }
                let law = match law {
                    TorqueLawSpec::Constant(ConstantTorqueSpec { torque }) => {
                        check(|| f("law.torque"), torque, Rule::Finite)?;
                        TorqueLaw::Constant(torque)
                    }
                    TorqueLawSpec::MotorLine(MotorLineSpec {
                        stall_torque,
                        no_load_speed,
                    }) => {
                        check(|| f("law.stall_torque"), stall_torque, Rule::Finite)?;
                        check(|| f("law.no_load_speed"), no_load_speed, Rule::Positive)?;
                        TorqueLaw::MotorLine {
                            stall_torque,
                            no_load_speed,
                        }
                    }
                };
                Box::new(Torque::new(on, reaction, law).map_err(wrap)?)
            }
            LoadSpec::PointForce(PointForceSpec { body, point, force }) => {
                check_body(|| f("body"), body, n)?;
                check_point(&f("point"), point)?;
                check_point(&f("force"), force)?;
                Box::new(PointForce {
                    body: body.into(),
                    point: vec2(point),
                    force: vec2(force),
                })
            }
            LoadSpec::SpringDamper(SpringDamperSpec {
                a,
                b,
                stiffness,
                free_length,
                damping,
            }) => {
                check_body(|| f("a.body"), a.body, n)?;
                check_point(&f("a.point"), a.point)?;
                check_body(|| f("b.body"), b.body, n)?;
                check_point(&f("b.point"), b.point)?;
                check(|| f("stiffness"), stiffness, Rule::NonNegative)?;
                check(|| f("free_length"), free_length, Rule::NonNegative)?;
                check(|| f("damping"), damping, Rule::NonNegative)?;
                Box::new(
                    SpringDamper::new(
                        (a.body, vec2(a.point)),
                        (b.body, vec2(b.point)),
                        stiffness,
                        free_length,
                        damping,
                    )
                    .map_err(wrap)?,
                )
            }
            LoadSpec::TorsionSpringDamper(TorsionSpringDamperSpec {
                a,
                b,
                stiffness,
                rest_angle,
                damping,
            }) => {
                check_body(|| f("a"), a, n)?;
                check_body(|| f("b"), b, n)?;
                if a == b {
                    return Err(fault(f("b"), format!("must differ from `a` ({a})")));
                }
                check(|| f("stiffness"), stiffness, Rule::NonNegative)?;
                check(|| f("rest_angle"), rest_angle, Rule::Finite)?;
                check(|| f("damping"), damping, Rule::NonNegative)?;
                Box::new(TorsionSpringDamper {
                    a: a.into(),
                    b: b.into(),
                    stiffness,
                    rest_angle,
                    damping,
                })
            }
        })
    }

    /// The initial state, validated.
    fn initial_state(&self) -> Result<InitialState> {
        let s = self.initial;
        check(|| "initial.t".into(), s.t, Rule::Finite)?;
        check(|| "initial.theta".into(), s.theta, Rule::Finite)?;
        check(|| "initial.omega".into(), s.omega, Rule::Finite)?;
        let offset = (s.theta - self.input.theta).abs();
        if offset > MAX_INITIAL_OFFSET || offset / self.solver.max_step > MAX_MARCH_STEPS {
            return Err(fault(
                "initial.theta",
                format!(
                    "lies {offset:e} from input.theta: at most {MAX_INITIAL_OFFSET} and {MAX_MARCH_STEPS} solver steps (solver.max_step)"
                ),
            ));
        }
        Ok(InitialState {
            t: s.t,
            theta: s.theta,
            omega: s.omega,
        })
    }

    /// The run settings, validated.
    fn simulation_options(&self) -> Result<SimulationOptions> {
        let r = self.run;
        check(|| "run.duration".into(), r.duration, Rule::NonNegative)?;
        check(
            || "run.output_interval".into(),
            r.output_interval,
            Rule::Positive,
        )?;
        let samples = SimulationOptions {
            duration: r.duration,
            output_interval: r.output_interval,
            ..Default::default()
        }
        .sample_count();
        if !(samples <= MAX_SAMPLES as f64) {
            return Err(fault(
                "run.output_interval",
                format!(
                    "run.duration = {} s at run.output_interval = {:e} s gives {samples:e} samples, more than the cap of {MAX_SAMPLES} (simulate::MAX_SAMPLES)",
                    r.duration, r.output_interval
                ),
            ));
        }
        let method = match r.integrator {
            IntegratorSpec::Dopri5(spec) => Method::Dopri5(pair_options(spec)?),
            IntegratorSpec::Dop853(spec) => Method::Dop853(pair_options(spec)?),
            IntegratorSpec::Adams(AdamsSpec {
                rtol,
                atol,
                max_step,
                max_steps,
                max_order,
            }) => {
                let adaptive = adaptive_options(rtol, atol, max_step, max_steps)?;
                if !(1..=crate::integrate::Adams::MAX_ORDER).contains(&max_order) {
                    return Err(fault(
                        "run.integrator.max_order",
                        format!("must be in 1 ..= 12, got {max_order}"),
                    ));
                }
                Method::Adams(AdamsOptions::new(adaptive, max_order))
            }
            IntegratorSpec::Rk4(Rk4Spec { step, max_steps }) => {
                check(|| "run.integrator.step".into(), step, Rule::Positive)?;
                // One step past the whole run is no integration (a 10 s step over 2 s
                // threw the linkage 5.7e6 rad away).
                if r.duration > 0.0 && step > r.duration {
                    return Err(fault(
                        "run.integrator.step",
                        format!(
                            "{step} s is longer than the run (run.duration = {} s)",
                            r.duration
                        ),
                    ));
                }
                check_max_steps(max_steps)?;
                Method::Rk4(Rk4Options {
                    step,
                    max_steps,
                    ..Default::default()
                })
            }
        };
        Ok(SimulationOptions {
            duration: r.duration,
            output_interval: r.output_interval,
            method,
        })
    }
}
