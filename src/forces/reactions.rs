//! The results of a force analysis: one reaction per joint, the drive effort and the
//! shaking force and moment on the frame.

use crate::eom::Wrench;
use crate::linkage::{JointId, JointKind};
use crate::math::{DenseLu, Vec2};

/// The force one joint transmits, at one state.
///
/// Sign convention: `force` and `moment` act **on body a from body b** (a and b as in
/// [`JointView`](crate::linkage::JointView)); body b receives −`force` and −`moment`.
///
/// | kind | `point` | `local` (joint frame) | `moment` |
/// | --- | --- | --- | --- |
/// | revolute | the pin | components in body a's axes | 0 |
/// | prismatic | the slider point on b | (0, normal force) along (guide, normal) | couple about `point` |
/// | rolling | the contact point | (tangential, normal) along (line, normal) | 0 |
///
/// The normal n of a prismatic or rolling pair is the guide (line) direction d turned by
/// +90° (for a rolling pair it points from the line to the disc's centre). A frictionless
/// guide transmits no force along d; the rolling contact transmits whatever tangential
/// force keeps it from slipping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointReaction {
    /// Body a.
    pub a: usize,
    /// Body b.
    pub b: usize,
    /// The kind of pair.
    pub kind: JointKind,
    /// World point the force acts through, m.
    pub point: Vec2,
    /// Force on body a from body b, N, ground frame.
    pub force: Vec2,
    /// Angle of the joint frame's x axis from the ground x axis, rad (not wrapped): φ_a for
    /// a revolute pair, φ_a plus the guide's or line's angle in body a for a prismatic or
    /// rolling pair.
    pub frame_angle: f64,
    /// `force` in the joint frame, N.
    pub local: Vec2,
    /// Couple on body a from body b, N·m (non-zero only for a prismatic pair).
    pub moment: f64,
}

impl JointReaction {
    /// Magnitude of the transmitted force |F|, N (the pin load of a revolute pair).
    pub fn magnitude(&self) -> f64 {
        self.force.norm()
    }
}

/// What the frame (body 0) exerts on a moving body at one of its joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundReaction {
    /// The joint.
    pub joint: JointId,
    /// The moving body the frame acts on.
    pub body: usize,
    /// World point of the force, m.
    pub point: Vec2,
    /// Force on the moving body from the frame, N.
    pub force: Vec2,
    /// Couple on the moving body from the frame, N·m.
    pub moment: f64,
}

/// One force-analysis column: a force along a unit vector through a point, or a couple.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Column {
    Force { along: Vec2, at: Vec2 },
    Couple,
}

/// Joint reactions, drive effort and shaking force at one state, plus the workspace of the
/// solve (reuse one [`Reactions`] with
/// [`ForceAnalysis::reactions_into`](crate::forces::ForceAnalysis::reactions_into) and
/// nothing is allocated).
#[derive(Debug, Clone)]
pub struct Reactions {
    pub(crate) theta: f64,
    pub(crate) omega: f64,
    pub(crate) alpha: f64,
    pub(crate) joints: Vec<JointReaction>,
    pub(crate) drive_joint: usize,
    pub(crate) drive: f64,
    pub(crate) shaking_force: Vec2,
    pub(crate) shaking_moment: f64,
    pub(crate) scratch: Scratch,
}

#[derive(Debug, Clone)]
pub(crate) struct Scratch {
    pub(crate) lu: DenseLu,
    pub(crate) rhs: Vec<f64>,
    pub(crate) cg: Vec<Vec2>,
    pub(crate) sc: Vec<(f64, f64)>,
    pub(crate) axes: Vec<Vec2>,
    pub(crate) columns: Vec<[Column; 2]>,
    pub(crate) wrenches: Vec<Wrench>,
}

impl Reactions {
    pub(crate) fn new(bodies: usize, joints: usize) -> Self {
        let n = 3 * bodies.saturating_sub(1);
        let blank = JointReaction {
            a: 0,
            b: 0,
            kind: JointKind::Revolute,
            point: Vec2::zeros(),
            force: Vec2::zeros(),
            frame_angle: 0.0,
            local: Vec2::zeros(),
            moment: 0.0,
        };
        Self {
            theta: f64::NAN,
            omega: f64::NAN,
            alpha: f64::NAN,
            joints: vec![blank; joints],
            drive_joint: 0,
            drive: f64::NAN,
            shaking_force: Vec2::zeros(),
            shaking_moment: 0.0,
            scratch: Scratch {
                lu: DenseLu::new(n),
                rhs: vec![0.0; n],
                cg: vec![Vec2::zeros(); bodies],
                sc: vec![(0.0, 1.0); bodies],
                axes: vec![Vec2::new(1.0, 0.0); joints],
                columns: vec![[Column::Couple; 2]; joints],
                wrenches: Vec::with_capacity(4 * bodies),
            },
        }
    }

    /// Input θ of the state, rad (or m).
    pub fn theta(&self) -> f64 {
        self.theta
    }

    /// Input rate θ̇ of the state, rad/s (or m/s).
    pub fn omega(&self) -> f64 {
        self.omega
    }

    /// Input acceleration θ̈ of the state, rad/s² (or m/s²).
    pub fn acceleration(&self) -> f64 {
        self.alpha
    }

    /// Every joint's reaction, in the order of [`Linkage::joints`](crate::Linkage::joints).
    pub fn joints(&self) -> &[JointReaction] {
        &self.joints
    }

    /// The reaction of joint `joint`, `None` if there is no such joint.
    pub fn joint(&self, joint: JointId) -> Option<&JointReaction> {
        self.joints.get(joint.index())
    }

    /// The joint the drive acts across.
    pub fn drive_joint(&self) -> JointId {
        JointId::new(self.drive_joint)
    }

    /// The drive effort that produces the prescribed motion: for a revolute drive joint the
    /// torque on its body b from its body a (N·m), for a prismatic one the force on b along
    /// the guide (N). With the drive at the input joint this is the inverse-dynamics
    /// torque I·θ̈ + C·θ̇² − M_loads.
    pub fn drive(&self) -> f64 {
        self.drive
    }

    /// The reactions of the frame on the moving bodies at every joint with the ground
    /// (the ground pivots and guides): force and couple on the moving body from the frame.
    pub fn ground_reactions(&self) -> impl Iterator<Item = GroundReaction> + '_ {
        self.joints
            .iter()
            .enumerate()
            .filter(|(_, r)| (r.a == 0) != (r.b == 0))
            .map(|(j, r)| {
                let (body, sign) = if r.a == 0 { (r.b, -1.0) } else { (r.a, 1.0) };
                GroundReaction {
                    joint: JointId::new(j),
                    body,
                    point: r.point,
                    force: r.force * sign,
                    moment: r.moment * sign,
                }
            })
    }

    /// Shaking force: the resultant force the mechanism exerts on the frame (body 0), N —
    /// through its joints with the ground, the drive's reaction and the loads that act on
    /// the frame (the reaction of a torque, a spring anchored to it). It equals
    /// Σ F_loads − Σ mᵢ·a_gᵢ over all bodies: with gravity alone, the weight minus the
    /// inertia forces.
    pub fn shaking_force(&self) -> Vec2 {
        self.shaking_force
    }

    /// Shaking moment: the resultant moment the mechanism exerts on the frame about the
    /// ground origin (0, 0), N·m, counter-clockwise; the same contributions as
    /// [`Self::shaking_force`].
    pub fn shaking_moment(&self) -> f64 {
        self.shaking_moment
    }

    /// The shaking moment about the world point `point` (m): M_O − point × F_s, N·m.
    pub fn shaking_moment_about(&self, point: Vec2) -> f64 {
        self.shaking_moment - cross(point, self.shaking_force)
    }
}

/// z component of the plane cross product a × b.
#[inline]
pub(crate) fn cross(a: Vec2, b: Vec2) -> f64 {
    a.x * b.y - a.y * b.x
}
