//! The data of a model file, as plain serde types. `docs/model-file.md` describes every
//! field; this module is its Rust mirror.

use serde::de::{DeserializeOwned, Error as _};
use serde::{Deserialize, Deserializer, Serialize};
use std::collections::BTreeMap;

/// The model-file format version this crate writes (it reads versions 1 and 2; version 2
/// adds the pose form, [`PoseModelFile`](super::PoseModelFile)).
pub const FORMAT_VERSION: u32 = 2;

/// A whole model file: a generic planar linkage, its mass properties and loads, the
/// initial state and the run settings.
///
/// Body indices are positions in [`ModelFile::bodies`]; entry 0 is the ground.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// Format version: 1, or [`FORMAT_VERSION`] (2).
    pub version: u32,
    /// A free-text name. Default empty.
    #[serde(default)]
    pub name: String,
    /// Free text for people reading the file (what it models, where the numbers come
    /// from). Default empty; kept on writing.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// The bodies, the ground first.
    pub bodies: Vec<BodySpec>,
    /// The pairs between bodies (a multiple joint of k bodies is k − 1 revolute pairs).
    pub joints: Vec<JointSpec>,
    /// The input joint and the input of the approximate pose.
    pub input: InputSpec,
    /// Position-solver settings. Default: the solver's defaults.
    #[serde(default)]
    pub solver: SolverSpec,
    /// Loads. Default none.
    #[serde(default)]
    pub loads: Vec<LoadSpec>,
    /// Initial state.
    pub initial: InitialSpec,
    /// Run settings. Default: 1 s at 1 ms with DOPRI5 defaults.
    #[serde(default)]
    pub run: RunSpec,
}

/// One body.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Name, for reports.
    pub name: String,
    /// Approximate absolute angle in the reference pose, rad (0 for the ground). Default 0.
    #[serde(default)]
    pub angle: f64,
    /// Mass properties; absent for a massless body (and for the ground).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<MassSpec>,
    /// Named points of the body, `name → [x, y]` in the body frame, m (a coupler tip, a
    /// foot), for output columns and traces. Names are unique across the file and made of
    /// ASCII letters, digits and `_`. Default none.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub points: BTreeMap<String, [f64; 2]>,
}

/// Mass properties of a body.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassSpec {
    /// Mass, kg, ≥ 0.
    pub mass: f64,
    /// Centre of gravity in the body frame, m.
    pub cg: [f64; 2],
    /// Centroidal moment of inertia, kg·m², ≥ 0.
    pub inertia: f64,
}

/// A pair between two bodies; points in the bodies' own frames, m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum JointSpec {
    /// Revolute pair: `point_a` on body `a` and `point_b` on body `b` coincide.
    Revolute(RevoluteSpec),
    /// Prismatic pair: `point_b` of `b` slides on the line through `point_a` of `a` with
    /// `direction` (a's frame, normalised on reading); `slide` is the approximate
    /// displacement in the reference pose, m.
    Prismatic(PrismaticSpec),
    /// Rolling without slip of a disc on a straight line.
    Rolling(RollingSpec),
}

impl<'de> Deserialize<'de> for JointSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (tag, value) = split_tag(d, "kind", &["revolute", "prismatic", "rolling"])?;
        Ok(match tag.as_str() {
            "revolute" => JointSpec::Revolute(inner(value)?),
            "prismatic" => JointSpec::Prismatic(inner(value)?),
            "rolling" => JointSpec::Rolling(inner(value)?),
            _ => return Err(D::Error::custom(format!("{AT}{tag}`: unknown variant"))),
        })
    }
}

/// Revolute pair: `point_a` on body `a` and `point_b` on body `b` coincide.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RevoluteSpec {
    /// Body index a.
    pub a: usize,
    /// Point on a, m.
    pub point_a: [f64; 2],
    /// Body index b.
    pub b: usize,
    /// Point on b, m.
    pub point_b: [f64; 2],
    /// The assembly mode of the closed-form dyad whose middle joint this pair is
    /// (`"counter_clockwise"` or `"clockwise"`, see [`Orientation`](crate::Orientation));
    /// absent: the approximate pose decides.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub assembly: Option<crate::Orientation>,
}

/// Prismatic pair: `point_b` of `b` slides on the line through `point_a` of `a` with
/// `direction` (a's frame, normalised on reading); `slide` is the approximate
/// displacement in the reference pose, m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PrismaticSpec {
    /// Guide body index a.
    pub a: usize,
    /// Point of the guide line on a, m.
    pub point_a: [f64; 2],
    /// Direction of the guide line in a's frame (non-zero).
    pub direction: [f64; 2],
    /// Slider body index b.
    pub b: usize,
    /// Point on b that slides on the line, m.
    pub point_b: [f64; 2],
    /// Approximate displacement along the line in the reference pose, m.
    pub slide: f64,
}

/// Rolling without slip of a disc on a straight line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RollingSpec {
    /// Body index of the line.
    pub line: usize,
    /// A point of the line, in the line body's frame, m.
    pub point: [f64; 2],
    /// Direction of the line (non-zero); the disc lies on its left.
    pub direction: [f64; 2],
    /// Body index of the disc.
    pub disc: usize,
    /// Disc centre in the disc's frame, m.
    pub centre: [f64; 2],
    /// Disc radius, m, > 0.
    pub radius: f64,
    /// Contact position along the line when the relative angle is 0, m.
    pub contact_at_zero: f64,
}

/// The input.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputSpec {
    /// Index in `joints` of the input pair (revolute: θ = φ_b − φ_a, rad; prismatic: the
    /// slide, m).
    pub joint: usize,
    /// Input of the approximate pose given by the bodies' angles, rad (or m).
    pub theta: f64,
}

/// Position-solver settings ([`SolverOptions`](crate::SolverOptions)); defaults per field.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolverSpec {
    /// Relative loop residual accepted as closed. Default 1e-13.
    pub tolerance: f64,
    /// Newton iterations. Default 50.
    pub max_iterations: usize,
    /// Pivot ratio beyond which a pose is a dead point. Default 1e9.
    pub singular_ratio: f64,
    /// Largest input change per continuation step, rad (or m). Default 0.2.
    pub max_step: f64,
    /// Branch-jump tolerance, a fraction of the predicted change. Default 0.5.
    pub branch_tolerance: f64,
}

impl Default for SolverSpec {
    fn default() -> Self {
        let o = crate::SolverOptions::default();
        Self {
            tolerance: o.tolerance,
            max_iterations: o.max_iterations,
            singular_ratio: o.singular_ratio,
            max_step: o.max_step,
            branch_tolerance: o.branch_tolerance,
        }
    }
}

/// A body and a point on it (body frame, m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodyPointSpec {
    /// Body index.
    pub body: usize,
    /// Point in the body frame, m.
    pub point: [f64; 2],
}

/// A load, every kind of [`crate::eom`] that is data.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum LoadSpec {
    /// Uniform gravity of magnitude `g` (m/s², ≥ 0) on a slope `slope` (rad, downhill for
    /// > 0; default 0): [`Gravity::on_slope`](crate::Gravity::on_slope).
    Gravity(GravitySpec),
    /// A torque on body `on` reacting on body `reaction` ([`Torque`](crate::Torque)).
    Torque(TorqueSpec),
    /// A constant force (ground frame, N) at a body point ([`PointForce`](crate::PointForce)).
    PointForce(PointForceSpec),
    /// A linear spring and damper between two body points
    /// ([`SpringDamper`](crate::SpringDamper)).
    SpringDamper(SpringDamperSpec),
    /// A torsional spring and damper between bodies a and b
    /// ([`TorsionSpringDamper`](crate::TorsionSpringDamper)).
    TorsionSpringDamper(TorsionSpringDamperSpec),
}

impl<'de> Deserialize<'de> for LoadSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (tag, value) = split_tag(
            d,
            "type",
            &[
                "gravity",
                "torque",
                "point_force",
                "spring_damper",
                "torsion_spring_damper",
            ],
        )?;
        Ok(match tag.as_str() {
            "gravity" => LoadSpec::Gravity(inner(value)?),
            "torque" => LoadSpec::Torque(inner(value)?),
            "point_force" => LoadSpec::PointForce(inner(value)?),
            "spring_damper" => LoadSpec::SpringDamper(inner(value)?),
            "torsion_spring_damper" => LoadSpec::TorsionSpringDamper(inner(value)?),
            _ => return Err(D::Error::custom(format!("{AT}{tag}`: unknown variant"))),
        })
    }
}

/// Uniform gravity of magnitude `g` (m/s², ≥ 0) on a slope `slope` (rad, downhill for
/// > 0; default 0): [`Gravity::on_slope`](crate::Gravity::on_slope).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GravitySpec {
    /// Magnitude, m/s².
    pub g: f64,
    /// Slope angle, rad. Default 0.
    #[serde(default)]
    pub slope: f64,
}

/// A torque on body `on` reacting on body `reaction` ([`Torque`](crate::Torque)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorqueSpec {
    /// Body the torque acts on.
    pub on: usize,
    /// Body that takes the reaction.
    pub reaction: usize,
    /// The torque law.
    pub law: TorqueLawSpec,
}

/// A constant force (ground frame, N) at a body point ([`PointForce`](crate::PointForce)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointForceSpec {
    /// Body index.
    pub body: usize,
    /// Point in the body frame, m.
    pub point: [f64; 2],
    /// Force, N.
    pub force: [f64; 2],
}

/// A linear spring and damper between two body points
/// ([`SpringDamper`](crate::SpringDamper)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpringDamperSpec {
    /// First end.
    pub a: BodyPointSpec,
    /// Second end.
    pub b: BodyPointSpec,
    /// Stiffness, N/m, ≥ 0.
    pub stiffness: f64,
    /// Free length, m, ≥ 0.
    pub free_length: f64,
    /// Viscous coefficient, N·s/m, ≥ 0. Default 0.
    #[serde(default)]
    pub damping: f64,
}

/// A torsional spring and damper between bodies a and b
/// ([`TorsionSpringDamper`](crate::TorsionSpringDamper)).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TorsionSpringDamperSpec {
    /// Body a.
    pub a: usize,
    /// Body b.
    pub b: usize,
    /// Stiffness, N·m/rad, ≥ 0.
    pub stiffness: f64,
    /// Relative rest angle φ_b − φ_a, rad. Default 0.
    #[serde(default)]
    pub rest_angle: f64,
    /// Viscous coefficient, N·m·s/rad, ≥ 0. Default 0.
    #[serde(default)]
    pub damping: f64,
}

/// A torque law that is data ([`TorqueLaw`](crate::TorqueLaw) without closures).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum TorqueLawSpec {
    /// T constant, N·m.
    Constant(ConstantTorqueSpec),
    /// T = T₀(1 − ω/ω₀), ω the relative speed of the two bodies.
    MotorLine(MotorLineSpec),
}

impl<'de> Deserialize<'de> for TorqueLawSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (tag, value) = split_tag(d, "kind", &["constant", "motor_line"])?;
        Ok(match tag.as_str() {
            "constant" => TorqueLawSpec::Constant(inner(value)?),
            "motor_line" => TorqueLawSpec::MotorLine(inner(value)?),
            _ => return Err(D::Error::custom(format!("{AT}{tag}`: unknown variant"))),
        })
    }
}

/// T constant, N·m.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstantTorqueSpec {
    /// Torque, N·m.
    pub torque: f64,
}

/// T = T₀(1 − ω/ω₀), ω the relative speed of the two bodies.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorLineSpec {
    /// Stall torque T₀, N·m.
    pub stall_torque: f64,
    /// No-load speed ω₀, rad/s, > 0.
    pub no_load_speed: f64,
}

/// The initial state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    /// Start time, s. Default 0.
    #[serde(default)]
    pub t: f64,
    /// Input θ₀, rad (or m); within 10⁴ of `input.theta`.
    pub theta: f64,
    /// Input rate θ̇₀, rad/s (or m/s). Default 0.
    #[serde(default)]
    pub omega: f64,
}

/// Run settings; defaults per field.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RunSpec {
    /// Duration, s, ≥ 0. Default 1.
    pub duration: f64,
    /// Output interval, s, > 0. Default 0.001.
    pub output_interval: f64,
    /// Integrator. Default Adams with its defaults (rtol 1e-9, atol 1e-12).
    pub integrator: IntegratorSpec,
    /// Run on tables of I, C and the position-dependent moment instead of a linkage
    /// solve per evaluation; absent = exact.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub table: Option<TableSpec>,
}

/// Tables of the EOM for a run (cubic Hermite, `eom::TabulatedEom`); defaults per field.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TableSpec {
    /// Target of the largest relative interpolation error of I, C and M, > 0; the
    /// intervals are doubled from `intervals` until it is met. Default 1e-9.
    pub tolerance: f64,
    /// First number of equal intervals, ≥ 1. Default 256.
    pub intervals: usize,
    /// Most intervals the refinement may reach, ≥ `intervals`, ≤ 2²⁰. Default 65 536.
    pub max_intervals: usize,
    /// Input range tabulated, rad (or m), `[from, to]` with to > from, the run's θ
    /// bounded to it; absent = one turn from `initial.theta`, periodic (a crank that
    /// turns fully).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range: Option<[f64; 2]>,
}

impl Default for TableSpec {
    fn default() -> Self {
        Self {
            tolerance: 1e-9,
            intervals: 256,
            max_intervals: 65_536,
            range: None,
        }
    }
}

impl Default for RunSpec {
    fn default() -> Self {
        Self {
            duration: 1.0,
            output_interval: 1e-3,
            integrator: IntegratorSpec::default(),
            table: None,
        }
    }
}

/// The integrator and its settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "method", rename_all = "snake_case")]
pub enum IntegratorSpec {
    /// Adaptive Dormand–Prince 5(4).
    Dopri5(Dopri5Spec),
    /// Adaptive Dormand–Prince of order 8 (DOP853), with DOPRI5's settings.
    Dop853(Dopri5Spec),
    /// Fixed-step classical Runge–Kutta 4.
    Rk4(Rk4Spec),
    /// Variable-order Adams–Bashforth–Moulton.
    Adams(AdamsSpec),
}

impl<'de> Deserialize<'de> for IntegratorSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let (tag, value) = split_tag(d, "method", &["dopri5", "dop853", "rk4", "adams"])?;
        Ok(match tag.as_str() {
            "dopri5" => IntegratorSpec::Dopri5(inner(value)?),
            "dop853" => IntegratorSpec::Dop853(inner(value)?),
            "rk4" => IntegratorSpec::Rk4(inner(value)?),
            "adams" => IntegratorSpec::Adams(inner(value)?),
            _ => return Err(D::Error::custom(format!("{AT}{tag}`: unknown variant"))),
        })
    }
}

/// The settings of the adaptive Runge–Kutta pairs, Dormand–Prince 5(4) and DOP853.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Dopri5Spec {
    /// Relative tolerance, ≥ 0. Default 1e-9.
    #[serde(default = "default_rtol")]
    pub rtol: f64,
    /// Absolute tolerances of θ and θ̇, > 0. Default \[1e-12, 1e-12\].
    #[serde(default = "default_atol")]
    pub atol: [f64; 2],
    /// Largest step, s, > 0; absent = unbounded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_step: Option<f64>,
    /// Most steps. Default 1 000 000.
    #[serde(default = "default_max_steps")]
    pub max_steps: usize,
}

/// Variable-order Adams–Bashforth–Moulton: DOPRI5's settings plus the highest order.
// DOPRI5's four fields are repeated, not `#[serde(flatten)]`ed: flattened, an unknown key
// is still refused, but a wrong type inside them loses its path (`run.integrator` instead
// of `run.integrator.rtol`), the flattened values being read after serde_path_to_error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdamsSpec {
    /// Relative tolerance, ≥ 0. Default 1e-9.
    #[serde(default = "default_rtol")]
    pub rtol: f64,
    /// Absolute tolerances of θ and θ̇, > 0. Default \[1e-12, 1e-12\].
    #[serde(default = "default_atol")]
    pub atol: [f64; 2],
    /// Largest step, s, > 0; absent = unbounded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_step: Option<f64>,
    /// Most steps. Default 1 000 000.
    #[serde(default = "default_max_steps")]
    pub max_steps: usize,
    /// Highest predictor order, 1 ..= 12. Default 12.
    #[serde(default = "default_max_order")]
    pub max_order: usize,
}

/// Fixed-step classical Runge–Kutta 4.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rk4Spec {
    /// Step, s, > 0.
    pub step: f64,
    /// Most steps. Default 1 000 000.
    #[serde(default = "default_max_steps")]
    pub max_steps: usize,
}

impl Default for IntegratorSpec {
    /// Adams at rtol 1e-9, atol 1e-12: the method that reaches a given error in the
    /// fewest evaluations on the linkages measured (docs/model-file.md, "Choosing the
    /// integrator").
    fn default() -> Self {
        IntegratorSpec::Adams(AdamsSpec {
            rtol: default_rtol(),
            atol: default_atol(),
            max_step: None,
            max_steps: default_max_steps(),
            max_order: default_max_order(),
        })
    }
}

fn default_rtol() -> f64 {
    crate::integrate::Dopri5Options::default().rtol
}
fn default_atol() -> [f64; 2] {
    crate::integrate::Dopri5Options::default().atol
}
fn default_max_steps() -> usize {
    crate::integrate::Dopri5Options::default().max_steps
}
fn default_max_order() -> usize {
    crate::integrate::Adams::MAX_ORDER
}

/// Marks the field path of an error inside a tagged object, so the reader can extend the
/// outer path with it: "at `path`: message".
pub(super) const AT: &str = "at `";

/// Reads a tagged object: the tag's value (one of `names`) and the object without the tag.
pub(super) fn split_tag<'de, D: Deserializer<'de>>(
    d: D,
    key: &str,
    names: &[&str],
) -> Result<(String, serde_json::Value), D::Error> {
    let mut value = serde_json::Value::deserialize(d)?;
    let Some(map) = value.as_object_mut() else {
        return Err(D::Error::custom(format!(
            "expected an object with a `{key}` field"
        )));
    };
    let tag = match map.remove(key) {
        None => return Err(D::Error::custom(format!("missing field `{key}`"))),
        Some(serde_json::Value::String(t)) => t,
        Some(other) => {
            return Err(D::Error::custom(format!(
                "{AT}{key}`: expected a string, got {other}"
            )))
        }
    };
    if !names.contains(&tag.as_str()) {
        return Err(D::Error::custom(format!(
            "{AT}{key}`: unknown {key} `{tag}`, expected one of {}",
            names.join(", ")
        )));
    }
    Ok((tag, value))
}

/// Deserializes a variant's fields, keeping the path of an error inside them.
pub(super) fn inner<T: DeserializeOwned, E: serde::de::Error>(
    value: serde_json::Value,
) -> Result<T, E> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let path = e.path().to_string();
        let message = e.into_inner().to_string();
        if path == "." || message.starts_with(AT) {
            E::custom(message)
        } else {
            E::custom(format!("{AT}{path}`: {message}"))
        }
    })
}
