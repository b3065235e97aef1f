//! The pose form of a model file (format version 2, `"form": "pose"`): every position in
//! the ground frame at the reference input, as pylinkage and Pyslvs users describe a
//! mechanism. Reading turns it into the body-frame [`ModelFile`] with the body frames of
//! [`PoseBuilder`]; [`ModelFile::to_pose_form`] writes a model back in this form.

use super::spec::{
    inner, split_tag, BodyPointSpec, BodySpec, InitialSpec, InputSpec, JointSpec, LoadSpec,
    MassSpec, PrismaticSpec, RevoluteSpec, RollingSpec, RunSpec, SolverSpec,
};
use super::{check, check_body, check_direction, check_point, fault, vec2, ModelFile, Rule};
use crate::kinematics::{Configuration, Orientation};
use crate::linkage::{BodyId, JointId, JointKind, Linkage, PoseBuilder, PoseJoint};
use crate::math::{perp, rotate, Vec2};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Which form a version-2 model file is written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Form {
    /// Points in each body's own frame, with approximate body angles (the only form of
    /// version 1).
    #[default]
    BodyFrames,
    /// Every position in the ground frame at the reference input ([`PoseModelFile`]).
    Pose,
}

/// A model file in the pose form: the same model as a [`ModelFile`], with every joint,
/// centre of gravity, named point and load attachment given where it is in the ground
/// frame at the reference input. The body frames are [`PoseBuilder`]'s: origin at a
/// body's first joint, x axis towards its next joint at another point; the pose also fixes
/// every dyad's assembly mode, so the branch drawn is the branch solved.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseModelFile {
    /// Format version, 2.
    pub version: u32,
    /// Always [`Form::Pose`].
    pub form: Form,
    /// A free-text name. Default empty.
    #[serde(default)]
    pub name: String,
    /// Free text for people reading the file. Default empty; kept on writing.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// The bodies, the ground first.
    pub bodies: Vec<PoseBodySpec>,
    /// The pairs, by their positions.
    pub joints: Vec<PoseJointSpec>,
    /// The input pair.
    pub input: PoseInputSpec,
    /// Position-solver settings.
    #[serde(default)]
    pub solver: SolverSpec,
    /// Loads; `point_force.point` and the spring attachments' `point`s are ground-frame
    /// positions at the reference input, and a torsion spring's `rest_angle` is measured
    /// from the drawn pose (0: relaxed as drawn).
    #[serde(default)]
    pub loads: Vec<LoadSpec>,
    /// Initial state.
    pub initial: InitialSpec,
    /// Run settings.
    #[serde(default)]
    pub run: RunSpec,
}

/// A body of the pose form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseBodySpec {
    /// Name, for reports.
    pub name: String,
    /// Mass properties, the centre of gravity in the ground frame at the reference input.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<MassSpec>,
    /// Named points, ground frame at the reference input, m.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub points: BTreeMap<String, [f64; 2]>,
}

/// A pair of the pose form, by its position in the ground frame at the reference input.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PoseJointSpec {
    /// Revolute pair between `a` and `b` at `at` (m).
    Revolute {
        /// Body a.
        a: usize,
        /// Body b.
        b: usize,
        /// Position, m.
        at: [f64; 2],
        /// A stated assembly mode of the dyad whose middle joint this is; absent: the
        /// pose's.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        assembly: Option<Orientation>,
    },
    /// Prismatic pair: b's point at `at` slides on a's line through it with `direction`.
    Prismatic {
        /// Guide body.
        a: usize,
        /// Slider body.
        b: usize,
        /// Position of the sliding point, m.
        at: [f64; 2],
        /// Direction of the guide line (non-zero).
        direction: [f64; 2],
    },
    /// Rolling without slip of disc `disc` on a straight line of body `line`.
    Rolling {
        /// The body carrying the line.
        line: usize,
        /// The disc.
        disc: usize,
        /// The disc's centre, m.
        centre: [f64; 2],
        /// Direction of the line (non-zero); the disc on its left, touching it.
        direction: [f64; 2],
        /// Radius, m, > 0.
        radius: f64,
    },
}

impl<'de> Deserialize<'de> for PoseJointSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Revolute {
            a: usize,
            b: usize,
            at: [f64; 2],
            #[serde(default)]
            assembly: Option<Orientation>,
        }
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Prismatic {
            a: usize,
            b: usize,
            at: [f64; 2],
            direction: [f64; 2],
        }
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Rolling {
            line: usize,
            disc: usize,
            centre: [f64; 2],
            direction: [f64; 2],
            radius: f64,
        }
        let (tag, value) = split_tag(d, "kind", &["revolute", "prismatic", "rolling"])?;
        Ok(match tag.as_str() {
            "revolute" => {
                let Revolute { a, b, at, assembly } = inner(value)?;
                PoseJointSpec::Revolute { a, b, at, assembly }
            }
            "prismatic" => {
                let Prismatic {
                    a,
                    b,
                    at,
                    direction,
                } = inner(value)?;
                PoseJointSpec::Prismatic {
                    a,
                    b,
                    at,
                    direction,
                }
            }
            _ => {
                let Rolling {
                    line,
                    disc,
                    centre,
                    direction,
                    radius,
                } = inner(value)?;
                PoseJointSpec::Rolling {
                    line,
                    disc,
                    centre,
                    direction,
                    radius,
                }
            }
        })
    }
}

/// Names the field of a [`PoseBuilder`] error ("PoseBuilder joint j: …" → `joints[j]`);
/// a drawing that does not assemble names the joints.
fn pose_fault(e: Error) -> Error {
    let message = e.to_string();
    match &e {
        Error::InvalidParameter { item, .. } | Error::UnknownIndex { item, .. } => {
            match super::leading_index(item, "PoseBuilder joint ") {
                Some(j) => fault(format!("joints[{j}]"), message),
                None => super::builder_fault(e),
            }
        }
        Error::ClosureFailed { .. } | Error::Singular { .. } | Error::BranchJump { .. } => fault(
            "joints",
            format!("the drawn pose does not assemble: {message}"),
        ),
        _ => super::builder_fault(e),
    }
}

/// The input of the pose form.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseInputSpec {
    /// Index of the input pair in `joints`.
    pub joint: usize,
    /// The input at the drawn pose: for a prismatic input the slide (m, default 0); for a
    /// revolute input the pose fixes it (the angle between the two bodies' frames) and a
    /// value given must agree with it to 1e-9 rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta: Option<f64>,
}

/// Tolerance on a revolute input's stated angle against the drawn pose (modulo 2π), rad:
/// coordinates written to 6–7 digits, as pylinkage writes them, draw an angle to ≈ 1e-7.
const INPUT_AGREEMENT: f64 = 1e-6;

/// A body frame: origin (m) and angle (rad) in the ground frame.
type BodyFrame = (Vec2, f64);

/// `p` (ground frame) in the body frame `frame`.
fn local(frame: BodyFrame, p: Vec2) -> [f64; 2] {
    let l = rotate(-frame.1, p - frame.0);
    [l.x, l.y]
}

fn world(cfg: &Configuration, body: usize, p: [f64; 2]) -> [f64; 2] {
    let w = cfg.point(body, vec2(p)).position;
    [w.x, w.y]
}

impl PoseModelFile {
    /// Checks indices and numbers with the field's JSON path, and builds the pose.
    fn pose_builder(&self) -> Result<PoseBuilder> {
        let n = self.bodies.len();
        let mut pb = PoseBuilder::new();
        for body in self.bodies.iter().skip(1) {
            pb.body(&body.name);
        }
        for (j, joint) in self.joints.iter().enumerate() {
            let f = |name: &str| format!("joints[{j}].{name}");
            let (a, b, pose) = match *joint {
                PoseJointSpec::Revolute { a, b, at, assembly } => {
                    check_point(&f("at"), at)?;
                    if let Some(mode) = assembly {
                        pb.assembly(JointId::new(j), mode);
                    }
                    let (a, b) = (BodyId::new(a), BodyId::new(b));
                    (a, b, PoseJoint::Revolute { a, b, at: vec2(at) })
                }
                PoseJointSpec::Prismatic {
                    a,
                    b,
                    at,
                    direction,
                } => {
                    check_point(&f("at"), at)?;
                    check_direction(&f("direction"), direction)?;
                    let (a, b) = (BodyId::new(a), BodyId::new(b));
                    let (at, direction) = (vec2(at), vec2(direction));
                    (
                        a,
                        b,
                        PoseJoint::Prismatic {
                            a,
                            b,
                            at,
                            direction,
                        },
                    )
                }
                PoseJointSpec::Rolling {
                    line,
                    disc,
                    centre,
                    direction,
                    radius,
                } => {
                    check_point(&f("centre"), centre)?;
                    check_direction(&f("direction"), direction)?;
                    check(|| f("radius"), radius, Rule::Positive)?;
                    let (line, disc) = (BodyId::new(line), BodyId::new(disc));
                    let (centre, direction) = (vec2(centre), vec2(direction));
                    let pose = PoseJoint::Rolling {
                        line,
                        disc,
                        centre,
                        direction,
                        radius,
                    };
                    (line, disc, pose)
                }
            };
            let (na, nb) = match joint {
                PoseJointSpec::Rolling { .. } => ("line", "disc"),
                _ => ("a", "b"),
            };
            check_body(|| f(na), a.index(), n)?;
            check_body(|| f(nb), b.index(), n)?;
            if a == b {
                return Err(fault(f(nb), format!("joins body {} to itself", a.index())));
            }
            pb.push(pose);
        }
        let theta = self.input_theta(&pb)?;
        pb.input(JointId::new(self.input.joint), theta);
        Ok(pb)
    }

    /// The input at the drawn pose (see [`PoseInputSpec::theta`]).
    fn input_theta(&self, pb: &PoseBuilder) -> Result<f64> {
        let j = self.input.joint;
        let Some(joint) = self.joints.get(j) else {
            return Err(fault(
                "input.joint",
                format!(
                    "unknown joint index {j} (there are {} joints)",
                    self.joints.len()
                ),
            ));
        };
        let given = self.input.theta;
        if let Some(t) = given {
            check(|| "input.theta".into(), t, Rule::Finite)?;
        }
        match *joint {
            PoseJointSpec::Revolute { a, b, .. } => {
                let frames = pb.frames().map_err(pose_fault)?;
                let drawn = frames[b].1 - frames[a].1;
                let Some(t) = given else {
                    return Ok(drawn);
                };
                let off = (t - drawn + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
                if off.abs() > INPUT_AGREEMENT {
                    return Err(fault(
                        "input.theta",
                        format!(
                            "the pose draws the input at {drawn} rad (mod 2π), not {t}: the angle between the frames of bodies {a} and {b}, each from its first joint towards its next"
                        ),
                    ));
                }
                // The stated value names the turn (and the digits) the user means.
                Ok(t)
            }
            PoseJointSpec::Prismatic { .. } => Ok(given.unwrap_or(0.0)),
            PoseJointSpec::Rolling { .. } => Err(fault(
                "input.joint",
                "the input must be a revolute or prismatic pair",
            )),
        }
    }

    /// The same model in the body-frame form (version 2, [`Form::BodyFrames`]): body frames
    /// and angles from the pose, every point moved into its body's frame.
    ///
    /// # Errors
    /// [`Error::ModelFile`] naming the field: an unknown index, a non-finite position, a
    /// zero direction, a revolute input stated against the pose, a pose that does not
    /// assemble; then every check of [`ModelFile::build`].
    pub fn to_body_frames(&self) -> Result<ModelFile> {
        if self.version != 2 || self.form != Form::Pose {
            return Err(fault(
                "form",
                "the pose form is version 2 with \"form\": \"pose\"",
            ));
        }
        if self.bodies.is_empty() {
            return Err(fault("bodies", "must list at least the ground (body 0)"));
        }
        let pb = self.pose_builder()?;
        // Every point goes into the frames the joints were drawn in (a stated assembly
        // that differs from the drawing changes the solved pose, not the bodies).
        let frames = pb.frames().map_err(pose_fault)?;
        let linkage = pb.build().map_err(pose_fault)?;
        let bodies = self.bodies.iter().enumerate().map(|(i, body)| {
            let mass = match body.mass {
                Some(m) => {
                    check_point(&format!("bodies[{i}].mass.cg"), m.cg)?;
                    Some(MassSpec {
                        cg: local(frames[i], vec2(m.cg)),
                        ..m
                    })
                }
                None => None,
            };
            let points = body.points.iter().map(|(name, &p)| {
                check_point(&format!("bodies[{i}].points.{name}"), p)?;
                Ok((name.clone(), local(frames[i], vec2(p))))
            });
            Ok(BodySpec {
                name: body.name.clone(),
                angle: frames[i].1,
                mass,
                points: points.collect::<Result<_>>()?,
            })
        });
        let bodies = bodies.collect::<Result<Vec<_>>>()?;
        let joints = linkage
            .joints()
            .iter()
            .zip(&self.joints)
            .map(|(jv, spec)| body_frame_joint(&frames, jv, spec))
            .collect();
        let loads = self
            .loads
            .iter()
            .enumerate()
            .map(|(i, l)| {
                let to = |b: usize, p: [f64; 2]| local(frames[b], vec2(p));
                move_load(i, l, &frames, to, 1.0)
            })
            .collect::<Result<Vec<_>>>()?;
        let file = ModelFile {
            version: 2,
            name: self.name.clone(),
            description: self.description.clone(),
            bodies,
            joints,
            input: InputSpec {
                joint: self.input.joint,
                theta: linkage.reference_theta(),
            },
            solver: self.solver,
            loads,
            initial: self.initial,
            run: self.run,
        };
        file.build()?;
        Ok(file)
    }
}

/// A joint of the built linkage as a body-frame spec in the drawn `frames`; `spec` gives
/// the stated assembly.
fn body_frame_joint(
    frames: &[BodyFrame],
    jv: &crate::linkage::JointView,
    spec: &PoseJointSpec,
) -> JointSpec {
    let at = |body: usize, p: Vec2| frames[body].0 + rotate(frames[body].1, p);
    let p = |v: Vec2| [v.x, v.y];
    match jv.kind {
        JointKind::Revolute => JointSpec::Revolute(RevoluteSpec {
            a: jv.a,
            point_a: p(jv.point_a),
            b: jv.b,
            point_b: p(jv.point_b),
            assembly: match *spec {
                PoseJointSpec::Revolute { assembly, .. } => assembly,
                _ => None,
            },
        }),
        JointKind::Prismatic { direction } => {
            let (on_a, on_b) = (at(jv.a, jv.point_a), at(jv.b, jv.point_b));
            let d = rotate(frames[jv.a].1, direction);
            JointSpec::Prismatic(PrismaticSpec {
                a: jv.a,
                point_a: p(jv.point_a),
                direction: p(direction),
                b: jv.b,
                point_b: p(jv.point_b),
                slide: (on_b - on_a).dot(&d),
            })
        }
        JointKind::Rolling {
            direction,
            radius,
            contact_at_zero,
        } => JointSpec::Rolling(RollingSpec {
            line: jv.a,
            // The view's point on the line body is on the line of disc centres, one radius
            // to the left of the rolling line.
            point: p(jv.point_a - perp(direction) * radius),
            direction: p(direction),
            disc: jv.b,
            centre: p(jv.point_b),
            radius,
            contact_at_zero,
        }),
    }
}

/// `load` with its attachment points moved by `to` (body, point) and a torsion spring's
/// rest angle shifted by `sign` × the bodies' relative angle in `frames`; body indices
/// checked against the frames' count.
fn move_load(
    i: usize,
    load: &LoadSpec,
    frames: &[BodyFrame],
    to: impl Fn(usize, [f64; 2]) -> [f64; 2],
    sign: f64,
) -> Result<LoadSpec> {
    let n = frames.len();
    let f = |name: &str| format!("loads[{i}].{name}");
    let at = |name: &str, bp: BodyPointSpec| -> Result<BodyPointSpec> {
        check_body(|| f(&format!("{name}.body")), bp.body, n)?;
        check_point(&f(&format!("{name}.point")), bp.point)?;
        Ok(BodyPointSpec {
            point: to(bp.body, bp.point),
            ..bp
        })
    };
    Ok(match *load {
        LoadSpec::PointForce(mut pf) => {
            check_body(|| f("body"), pf.body, n)?;
            check_point(&f("point"), pf.point)?;
            pf.point = to(pf.body, pf.point);
            LoadSpec::PointForce(pf)
        }
        LoadSpec::SpringDamper(mut s) => {
            s.a = at("a", s.a)?;
            s.b = at("b", s.b)?;
            LoadSpec::SpringDamper(s)
        }
        LoadSpec::TorsionSpringDamper(mut s) => {
            check_body(|| f("a"), s.a, n)?;
            check_body(|| f("b"), s.b, n)?;
            check(|| f("rest_angle"), s.rest_angle, Rule::Finite)?;
            s.rest_angle += sign * (frames[s.b].1 - frames[s.a].1);
            LoadSpec::TorsionSpringDamper(s)
        }
        other => other,
    })
}

impl ModelFile {
    /// The same model in the pose form: every joint, centre of gravity, named point and
    /// load attachment where it is in the ground frame at the reference input
    /// (`input.theta`), as [`PoseModelFile`].
    ///
    /// # Errors
    /// The validation errors of [`ModelFile::build`].
    ///
    /// # Example
    /// ```
    /// use linkdyn::model::ModelFile;
    /// let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/four_bar.json"))?;
    /// let file = ModelFile::from_json(&text)?;
    /// let pose = file.to_pose_form()?;
    /// let again = ModelFile::from_json(&serde_json::to_string(&pose)?)?;
    /// let (a, b) = (file.build()?, again.build()?);
    /// let (ra, rb) = (a.simulation()?.run(a.initial)?, b.simulation()?.run(b.initial)?);
    /// // The pose's frames may count θ from another zero; the motion is the same.
    /// let (ea, eb) = (ra.samples.last().unwrap(), rb.samples.last().unwrap());
    /// assert!((ea.kinetic - eb.kinetic).abs() < 1e-9 * ea.kinetic);
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn to_pose_form(&self) -> Result<PoseModelFile> {
        let model = self.build()?;
        let linkage = model.eom.linkage();
        let cfg = linkage.reference();
        let pose = PoseBuilder::from_linkage(linkage);
        // The pose's body frames differ from the file's: a revolute input's θ moves by a
        // constant, and the initial input with it.
        let mut initial = self.initial;
        if let JointSpec::Revolute(r) = self.joints[self.input.joint] {
            let frames = pose.frames()?;
            initial.theta += frames[r.b].1 - frames[r.a].1 - linkage.reference_theta();
        }
        let joints = pose
            .pose_joints()
            .iter()
            .zip(&self.joints)
            .map(|(pj, spec)| pose_joint(pj, spec))
            .collect();
        let bodies = self
            .bodies
            .iter()
            .enumerate()
            .map(|(i, b)| PoseBodySpec {
                name: b.name.clone(),
                mass: b.mass.map(|m| MassSpec {
                    cg: world(cfg, i, m.cg),
                    ..m
                }),
                points: b
                    .points
                    .iter()
                    .map(|(name, &p)| (name.clone(), world(cfg, i, p)))
                    .collect(),
            })
            .collect();
        let frames: Vec<BodyFrame> = (0..self.bodies.len())
            .map(|b| (cfg.body(b).origin, cfg.body(b).angle))
            .collect();
        let loads = self
            .loads
            .iter()
            .enumerate()
            .map(|(i, l)| move_load(i, l, &frames, |b, p| world(cfg, b, p), -1.0))
            .collect::<Result<Vec<_>>>()?;
        let prismatic_input = matches!(self.joints[self.input.joint], JointSpec::Prismatic(_));
        Ok(PoseModelFile {
            version: 2,
            form: Form::Pose,
            name: self.name.clone(),
            description: self.description.clone(),
            bodies,
            joints,
            input: PoseInputSpec {
                joint: self.input.joint,
                theta: prismatic_input.then_some(linkage.reference_theta()),
            },
            solver: self.solver,
            loads,
            initial,
            run: self.run,
        })
    }

    /// [`Self::to_pose_form`] as pretty-printed JSON.
    ///
    /// # Errors
    /// As [`Self::to_pose_form`].
    pub fn to_pose_json(&self) -> Result<String> {
        serde_json::to_string_pretty(&self.to_pose_form()?)
            .map_err(|e| fault("(top level)", e.to_string()))
    }
}

fn pose_joint(pj: &PoseJoint, spec: &JointSpec) -> PoseJointSpec {
    let p = |v: Vec2| [v.x, v.y];
    match *pj {
        PoseJoint::Revolute { a, b, at } => PoseJointSpec::Revolute {
            a: a.index(),
            b: b.index(),
            at: p(at),
            assembly: match spec {
                JointSpec::Revolute(r) => r.assembly,
                _ => None,
            },
        },
        PoseJoint::Prismatic {
            a,
            b,
            at,
            direction,
        } => PoseJointSpec::Prismatic {
            a: a.index(),
            b: b.index(),
            at: p(at),
            direction: p(direction),
        },
        PoseJoint::Rolling {
            line,
            disc,
            centre,
            direction,
            radius,
        } => PoseJointSpec::Rolling {
            line: line.index(),
            disc: disc.index(),
            centre: p(centre),
            direction: p(direction),
            radius,
        },
    }
}
