//! A linkage described where it stands: joint positions in the ground frame at the
//! reference input (as pylinkage and Pyslvs users describe a mechanism), turned into the
//! body-frame form of [`PlanarBuilder`] with each body's frame and approximate angle
//! derived from the pose, so the assembly the user drew is the one solved.

use super::builder::PlanarBuilder;
use super::ids::{check_builder, next_id, BodyId, JointId};
use super::joint::JointKind;
use super::options::SolverOptions;
use super::planar::PlanarLinkage;
use crate::error::{finite, Error};
use crate::kinematics::Orientation;
use crate::linkage::Linkage;
use crate::math::{rotate, Vec2};
use crate::Result;

/// A pair given by where it is in the ground frame at the reference input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PoseJoint {
    /// Revolute pair between bodies `a` and `b` at `at` (m).
    Revolute {
        /// Body a.
        a: BodyId,
        /// Body b.
        b: BodyId,
        /// The pair's position, ground frame, m.
        at: Vec2,
    },
    /// Prismatic pair: b's point at `at` slides on a's line through `at` with direction
    /// `direction` (ground frame at the reference input; any length but zero).
    Prismatic {
        /// Body a, which carries the guide.
        a: BodyId,
        /// Body b, which slides.
        b: BodyId,
        /// Where b's point is on the line, ground frame, m.
        at: Vec2,
        /// Direction of the line, ground frame.
        direction: Vec2,
    },
    /// Rolling without slip of disc `disc` (centre `centre`, radius `radius` m) on a
    /// straight line of body `line` with direction `direction`, the disc on its left.
    Rolling {
        /// The body that carries the line.
        line: BodyId,
        /// The disc.
        disc: BodyId,
        /// The disc's centre, ground frame, m.
        centre: Vec2,
        /// Direction of the line, ground frame.
        direction: Vec2,
        /// Disc radius, m.
        radius: f64,
    },
}

/// Builder of a [`PlanarLinkage`] from its pose: bodies by name, joints by their
/// positions in the ground frame at the reference input.
///
/// Each moving body's frame has its origin at its first joint (in the order given) and
/// its x axis towards its next joint at another point (a bar's centre of gravity is then
/// at (L/2, 0)); a body with a single joint position keeps the ground's axes. The
/// pose is exact, so it also fixes every dyad's assembly mode
/// ([`PlanarLinkage::branches`] reports it read off the pose).
///
/// # Example: a crank–rocker drawn at θ = 0
/// ```
/// use linkdyn::{BodyId, Linkage, PoseBuilder, Vec2};
/// let mut b = PoseBuilder::new();
/// let (crank, coupler, rocker) = (b.body("crank"), b.body("coupler"), b.body("rocker"));
/// let g = BodyId::GROUND;
/// let input = b.revolute(g, crank, Vec2::new(0.0, 0.0));
/// b.revolute(crank, coupler, Vec2::new(0.03, 0.0));
/// // C where the coupler (0.09 m) meets the rocker (0.07 m) above the ground line.
/// let x = (0.0049 + 0.0081 - 0.0049) / 0.14 + 0.03; // from B = (0.03, 0), D = (0.10, 0)
/// let c = Vec2::new(x, (0.0081 - (x - 0.03) * (x - 0.03)).sqrt());
/// b.revolute(coupler, rocker, c);
/// b.revolute(g, rocker, Vec2::new(0.10, 0.0));
/// b.input(input, 0.0);
/// let linkage = b.build()?;
/// let cfg = linkage.solve_new(0.0)?;
/// assert!((cfg.point(2, Vec2::new(0.09, 0.0)).position - c).norm() < 1e-12);
/// # Ok::<(), linkdyn::Error>(())
/// ```
#[derive(Debug, Clone, Default)]
pub struct PoseBuilder {
    names: Vec<String>,
    joints: Vec<PoseJoint>,
    input: Option<(JointId, f64)>,
    options: SolverOptions,
    modes: Vec<(JointId, Orientation)>,
    /// Identity carried by its ids and by the [`PlanarBuilder`] it makes.
    identity: u64,
}

impl PoseBuilder {
    /// A builder with only the ground.
    pub fn new() -> Self {
        Self {
            names: vec!["ground".into()],
            identity: next_id(),
            ..Default::default()
        }
    }

    /// Adds a body named `name`; returns its id.
    pub fn body(&mut self, name: &str) -> BodyId {
        self.names.push(name.to_string());
        BodyId::of_builder(self.names.len() - 1, self.identity)
    }

    /// A revolute pair between `a` and `b` at `at` (ground frame, m).
    pub fn revolute(&mut self, a: BodyId, b: BodyId, at: Vec2) -> JointId {
        self.push(PoseJoint::Revolute { a, b, at })
    }

    /// A prismatic pair: `b` slides on `a`'s line through `at` with `direction` (ground
    /// frame at the reference input).
    pub fn prismatic(&mut self, a: BodyId, b: BodyId, at: Vec2, direction: Vec2) -> JointId {
        self.push(PoseJoint::Prismatic {
            a,
            b,
            at,
            direction,
        })
    }

    /// A disc `disc` (centre `centre`, `radius` m) rolling without slip on `line`'s
    /// straight line of `direction`, the disc on its left, touching it in this pose.
    pub fn rolling(
        &mut self,
        line: BodyId,
        disc: BodyId,
        centre: Vec2,
        direction: Vec2,
        radius: f64,
    ) -> JointId {
        self.push(PoseJoint::Rolling {
            line,
            disc,
            centre,
            direction,
            radius,
        })
    }

    /// Any joint.
    pub fn push(&mut self, joint: PoseJoint) -> JointId {
        self.joints.push(joint);
        JointId::of_builder(self.joints.len() - 1, self.identity)
    }

    /// Drives the linkage by `joint`; `theta` is the input in the pose given (rad, or m
    /// for a prismatic input: the guide's zero is then `theta` behind the given point).
    pub fn input(&mut self, joint: JointId, theta: f64) -> &mut Self {
        self.input = Some((joint, theta));
        self
    }

    /// Replaces the solver options.
    pub fn options(&mut self, options: SolverOptions) -> &mut Self {
        self.options = options;
        self
    }

    /// States a dyad's assembly mode, as [`PlanarBuilder::assembly`]; a statement that
    /// contradicts the pose wins (the pose then only guides the other bodies).
    pub fn assembly(&mut self, joint: JointId, orientation: Orientation) -> &mut Self {
        self.modes.push((joint, orientation));
        self
    }

    /// The joints as given.
    pub fn pose_joints(&self) -> &[PoseJoint] {
        &self.joints
    }

    /// The same mechanism in body-frame form: body frames and approximate angles from
    /// the pose (see [`PoseBuilder`]), joint points in them.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite position or direction, a zero
    /// direction, a non-positive radius or a disc not touching its line;
    /// [`Error::UnknownIndex`] for a body that does not exist.
    pub fn to_builder(&self) -> Result<PlanarBuilder> {
        let frames = self.frames()?;
        let mut b = PlanarBuilder::with_identity(self.identity);
        for (name, &(_, angle)) in self.names.iter().zip(&frames).skip(1) {
            b.body(name, angle);
        }
        let local = |body: BodyId, p: Vec2| {
            let (o, angle) = frames[body.index()];
            rotate(-angle, p - o)
        };
        for (j, jt) in self.joints.iter().enumerate() {
            match *jt {
                PoseJoint::Revolute { a, b: bb, at } => {
                    b.revolute(a, local(a, at), bb, local(bb, at));
                }
                PoseJoint::Prismatic {
                    a,
                    b: bb,
                    at,
                    direction,
                } => {
                    let u = unit(j, direction)?;
                    // A slide input is at θ in this pose: the line's point sits θ behind.
                    let slide = match self.input {
                        Some((input, theta)) if input.index() == j => theta,
                        _ => 0.0,
                    };
                    let d = rotate(-frames[a.index()].1, u);
                    let on_line = local(a, at - u * slide);
                    b.prismatic(a, on_line, d, bb, local(bb, at), slide);
                }
                PoseJoint::Rolling {
                    line,
                    disc,
                    centre,
                    direction,
                    radius,
                } => {
                    let u = unit(j, direction)?;
                    if !(radius > 0.0 && radius.is_finite()) {
                        return Err(bad(j, "radius", radius, "must be finite and > 0"));
                    }
                    // The line passes through the contact, radius to the right of the centre.
                    let contact = centre - crate::math::perp(u) * radius;
                    let d = rotate(-frames[line.index()].1, u);
                    let relative = frames[disc.index()].1 - frames[line.index()].1;
                    b.rolling(
                        line,
                        local(line, contact),
                        d,
                        disc,
                        local(disc, centre),
                        radius,
                        radius * relative,
                    );
                }
            }
        }
        if let Some((joint, theta)) = self.input {
            b.input(joint, theta);
        }
        b.options(self.options);
        for &(joint, mode) in &self.modes {
            b.assembly(joint, mode);
        }
        Ok(b)
    }

    /// Builds the linkage (see [`Self::to_builder`] and [`PlanarBuilder::build`]).
    ///
    /// # Errors
    /// As [`Self::to_builder`] and [`PlanarBuilder::build`].
    pub fn build(&self) -> Result<PlanarLinkage> {
        self.to_builder()?.build()
    }

    /// The pose form of `linkage` at its reference input: every pair's position in the
    /// ground frame there (a prismatic pair's at b's point, a rolling pair's at the
    /// disc's centre), the input and the solver options. Building it again gives the same
    /// motion in other body frames.
    pub fn from_linkage(linkage: &PlanarLinkage) -> PoseBuilder {
        let cfg = linkage.reference();
        let mut pb = PoseBuilder::new();
        for i in 1..linkage.body_count() {
            pb.body(linkage.body_name(i));
        }
        for jv in linkage.joints() {
            let (a, b) = (BodyId::new(jv.a), BodyId::new(jv.b));
            let at = cfg.point(jv.b, jv.point_b).position;
            let world_dir = |d: Vec2| rotate(cfg.body(jv.a).angle, d);
            pb.push(match jv.kind {
                JointKind::Revolute => PoseJoint::Revolute { a, b, at },
                JointKind::Prismatic { direction } => PoseJoint::Prismatic {
                    a,
                    b,
                    at,
                    direction: world_dir(direction),
                },
                JointKind::Rolling {
                    direction, radius, ..
                } => PoseJoint::Rolling {
                    line: a,
                    disc: b,
                    centre: at,
                    direction: world_dir(direction),
                    radius,
                },
            });
        }
        if let Some(j) = linkage.input_joint() {
            pb.input(JointId::new(j.index()), linkage.reference_theta());
        }
        pb.options(*linkage.options());
        pb
    }

    /// Each body's frame: origin (m) and angle (rad) in the ground frame.
    pub(crate) fn frames(&self) -> Result<Vec<(Vec2, f64)>> {
        let n = self.names.len();
        let mut points: Vec<Vec<Vec2>> = vec![Vec::new(); n];
        for (j, jt) in self.joints.iter().enumerate() {
            let (a, b, at) = match *jt {
                PoseJoint::Revolute { a, b, at } | PoseJoint::Prismatic { a, b, at, .. } => {
                    (a, b, at)
                }
                PoseJoint::Rolling {
                    line, disc, centre, ..
                } => (line, disc, centre),
            };
            for (body, side) in [(a, "a"), (b, "b")] {
                check_builder("body", body.index(), body.builder(), self.identity, || {
                    format!("PoseBuilder joint {j}: body {side}")
                })?;
                if body.index() >= n {
                    return Err(Error::UnknownIndex {
                        kind: "body",
                        index: body.index(),
                        count: n,
                        item: format!("PoseBuilder joint {j}: body {side}"),
                    });
                }
            }
            finite(|| format!("PoseBuilder joint {j}: position x"), at.x)?;
            finite(|| format!("PoseBuilder joint {j}: position y"), at.y)?;
            points[a.index()].push(at);
            points[b.index()].push(at);
        }
        Ok(points
            .iter()
            .enumerate()
            .map(|(body, ps)| match (body, ps.first()) {
                (0, _) | (_, None) => (Vec2::zeros(), 0.0),
                (_, Some(&o)) => {
                    let angle = ps
                        .iter()
                        .find(|p| (**p - o).norm() > 0.0)
                        .map_or(0.0, |p| (p.y - o.y).atan2(p.x - o.x));
                    (o, angle)
                }
            })
            .collect())
    }
}

fn bad(joint: usize, what: &str, value: f64, reason: &'static str) -> Error {
    crate::error::invalid(format!("PoseBuilder joint {joint}: {what}"), value, reason)
}

fn unit(joint: usize, d: Vec2) -> Result<Vec2> {
    let n = crate::math::length(d);
    if !(n > 0.0 && n.is_finite()) {
        return Err(bad(joint, "direction length", n, "must be finite and > 0"));
    }
    Ok(d / n)
}
