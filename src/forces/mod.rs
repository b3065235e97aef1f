//! Force analysis of any [`Linkage`] that shows its joints: the force every joint
//! transmits, the drive effort for a prescribed motion (inverse dynamics) and the shaking
//! force and moment on the frame.
//!
//! Body-by-body Newton–Euler (see `docs/theory.md`, *Force analysis*): for every moving
//! body i, with a_gᵢ = h_gᵢθ̈ + h_gᵢ′θ̇² and αᵢ = hᵢθ̈ + hᵢ′θ̇²,
//!
//! ```text
//! Σ F_joints + Σ F_loads = mᵢ a_gᵢ,    Σ (r − gᵢ) × F + Σ couples = Jᵢ αᵢ,
//! ```
//!
//! with two unknowns per pair (a revolute pin's force vector; a guide's normal force and
//! couple; a rolling contact's normal and tangential force) and one for the drive: 3(N − 1)
//! equations for 2J + 1 unknowns, square exactly when the mobility is 1.

mod reactions;

pub use reactions::{GroundReaction, JointReaction, Reactions};

use crate::eom::{GeneralisedEom, Wrench};
use crate::error::{finite, positive, Error};
use crate::kinematics::Configuration;
use crate::linkage::{JointId, JointKind, JointView, Linkage, Topology};
use crate::math::{perp, rotate, rotate_sc, DenseLu, Vec2};
use crate::Result;
use reactions::{cross, Column, Scratch};

/// Options of the force analysis. Defaults are stated per field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceOptions {
    /// Ratio of largest to smallest LU pivot of the scaled Newton–Euler matrix beyond which
    /// the reactions are reported as undetermined, [`Error::ReactionsUndetermined`]; also
    /// 1/(smallest |drive rate|) accepted by [`ForceAnalysis::inverse_dynamics`].
    /// Default 1e9 (the position solver's dead-point threshold).
    pub singular_ratio: f64,
}

impl Default for ForceOptions {
    fn default() -> Self {
        Self {
            singular_ratio: 1e9,
        }
    }
}

/// Joint reactions and inverse dynamics of a [`GeneralisedEom`]: its linkage, mass
/// properties and every load (gravity, torques and their reactions, point forces,
/// springs and dampers), with a drive across one joint — by default the input joint.
///
/// # Example: the torque to turn a crank–rocker at constant speed
/// ```
/// use linkdyn::{reference, Assembly, GeneralisedEom, Gravity, Linkage, MassProperties, Vec2};
/// use linkdyn::forces::ForceAnalysis;
/// let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0)?;
/// let bar = |m, l| MassProperties::uniform_bar(m, Vec2::zeros(), Vec2::new(l, 0.0));
/// let masses = vec![MassProperties::massless(), bar(0.1, 0.03)?, bar(0.3, 0.09)?, bar(0.2, 0.07)?];
/// let eom = GeneralisedEom::new(fb, masses)?.with_load(Gravity::down(9.81)?)?;
/// let forces = ForceAnalysis::new(&eom)?;
/// let mut cfg = eom.linkage().configuration();
/// let r = forces.solve(0.0, 1.0, 30.0, 0.0, &mut cfg)?; // θ = 1 rad, θ̇ = 30 rad/s, θ̈ = 0
/// let torque = forces.inverse_dynamics(0.0, 30.0, 0.0, &cfg)?;
/// assert!((r.drive() - torque).abs() < 1e-9 * (1.0 + torque.abs()));
/// let pin_b = r.joints()[1].magnitude(); // crank pin, N
/// assert!(pin_b > 0.0);
/// # Ok::<(), linkdyn::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct ForceAnalysis<'a, L> {
    eom: &'a GeneralisedEom<L>,
    joints: Vec<JointView>,
    drive: usize,
    scale: f64,
    options: ForceOptions,
    /// Angle of each joint frame from body a's x axis, rad.
    frame_offsets: Vec<f64>,
}

impl<'a, L: Linkage> ForceAnalysis<'a, L> {
    /// The force analysis of `eom`, driven at its linkage's input joint.
    ///
    /// # Errors
    /// [`Error::UnknownIndex`] when the linkage shows no joints or no input joint, or a
    /// joint names a body that does not exist; [`Error::Mobility`] when its joints do not
    /// make a single-DOF mechanism (the equations would not be square).
    pub fn new(eom: &'a GeneralisedEom<L>) -> Result<Self> {
        let linkage = eom.linkage();
        let mut joints = linkage.joints();
        let n = linkage.body_count();
        if joints.is_empty() {
            return Err(Error::UnknownIndex {
                kind: "joint",
                index: 0,
                count: 0,
                item: "ForceAnalysis::new (the linkage shows no joints)".into(),
            });
        }
        let topology = Topology::new(n, joints.len(), 0);
        topology.check_single_dof()?;
        for (j, v) in joints.iter_mut().enumerate() {
            for body in [v.a, v.b] {
                if body >= n {
                    return Err(Error::UnknownIndex {
                        kind: "body",
                        index: body,
                        count: n,
                        item: format!("ForceAnalysis::new: joint {j}"),
                    });
                }
            }
            // Unit guide and line directions, whatever the implementor shows.
            if let JointKind::Prismatic { direction } | JointKind::Rolling { direction, .. } =
                &mut v.kind
            {
                let norm = direction.norm();
                positive(
                    || format!("ForceAnalysis::new: joint {j} direction length"),
                    norm,
                )?;
                *direction /= norm;
            }
        }
        let drive = linkage.input_joint().ok_or_else(|| Error::UnknownIndex {
            kind: "joint",
            index: usize::MAX,
            count: joints.len(),
            item: "ForceAnalysis::new (the linkage names no input joint)".into(),
        })?;
        let scale = length_scale(&joints, n);
        let frame_offsets = joints
            .iter()
            .map(|v| match v.kind {
                JointKind::Revolute => 0.0,
                JointKind::Prismatic { direction } | JointKind::Rolling { direction, .. } => {
                    direction.y.atan2(direction.x)
                }
            })
            .collect();
        let fa = Self {
            frame_offsets,
            eom,
            joints,
            drive: 0,
            scale,
            options: ForceOptions::default(),
        };
        fa.with_drive(drive)
    }

    /// Moves the drive to joint `joint` (a revolute or prismatic pair), e.g. a motor on the
    /// output shaft. Its effort is then the torque (force) across that joint.
    ///
    /// # Errors
    /// [`Error::UnknownIndex`] for a joint that does not exist or a rolling pair,
    /// [`Error::ForeignId`] for a joint id of another builder's linkage.
    pub fn with_drive(mut self, joint: JointId) -> Result<Self> {
        let builder = self.eom.linkage().bodies().builder();
        crate::linkage::check_builder("joint", joint.index(), joint.builder(), builder, || {
            "ForceAnalysis::with_drive".into()
        })?;
        match self.joints.get(joint.index()).map(|j| j.kind) {
            Some(JointKind::Revolute | JointKind::Prismatic { .. }) => {
                self.drive = joint.index();
                Ok(self)
            }
            Some(JointKind::Rolling { .. }) => Err(Error::UnknownIndex {
                kind: "joint",
                index: joint.index(),
                count: self.joints.len(),
                item: "ForceAnalysis::with_drive (a rolling pair cannot carry the drive)".into(),
            }),
            None => Err(Error::UnknownIndex {
                kind: "joint",
                index: joint.index(),
                count: self.joints.len(),
                item: "ForceAnalysis::with_drive".into(),
            }),
        }
    }

    /// Replaces the options.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if `singular_ratio` is not finite and ≥ 1 (a pivot
    /// ratio is never below 1, so a smaller limit would refuse every configuration).
    ///
    /// # Example
    /// ```
    /// use linkdyn::{reference, Assembly, GeneralisedEom, MassProperties, Vec2};
    /// use linkdyn::forces::{ForceAnalysis, ForceOptions};
    /// let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0)?;
    /// let bar = |m, l| MassProperties::uniform_bar(m, Vec2::zeros(), Vec2::new(l, 0.0));
    /// let masses = vec![MassProperties::massless(), bar(0.1, 0.03)?, bar(0.3, 0.09)?, bar(0.2, 0.07)?];
    /// let eom = GeneralisedEom::new(fb, masses)?;
    /// let _strict = ForceAnalysis::new(&eom)?.with_options(ForceOptions { singular_ratio: 1e6 })?;
    /// assert!(ForceAnalysis::new(&eom)?.with_options(ForceOptions { singular_ratio: f64::NAN }).is_err());
    /// # Ok::<(), linkdyn::Error>(())
    /// ```
    pub fn with_options(mut self, options: ForceOptions) -> Result<Self> {
        let r = options.singular_ratio;
        if !(r.is_finite() && r >= 1.0) {
            return Err(Error::InvalidParameter {
                item: "ForceOptions::singular_ratio".into(),
                value: r,
                reason: "must be finite and ≥ 1",
            });
        }
        self.options = options;
        Ok(self)
    }

    /// The equation of motion analysed.
    pub fn eom(&self) -> &'a GeneralisedEom<L> {
        self.eom
    }

    /// The joint the drive acts across.
    pub fn drive_joint(&self) -> JointId {
        JointId::new(self.drive)
    }

    /// Length scale dividing the moment equations, m (mean distance between the joint
    /// points of a body).
    pub fn length_scale(&self) -> f64 {
        self.scale
    }

    /// The drive's rate per unit input at a solved configuration: h_b − h_a (rad per unit
    /// input) for a revolute drive joint, ds/dθ (m per unit input) for a prismatic one;
    /// exactly 1 when the drive is the input joint. The drive's generalised moment is its
    /// effort times this rate.
    pub fn drive_rate(&self, config: &Configuration) -> f64 {
        let j = &self.joints[self.drive];
        let (ba, bb) = (config.body(j.a), config.body(j.b));
        match j.kind {
            JointKind::Prismatic { direction } => {
                let d = rotate(ba.angle, direction);
                let pa = ba.point(j.point_a);
                let pb = bb.point(j.point_b);
                ba.h * perp(d).dot(&(pb.position - pa.position)) + d.dot(&(pb.h - pa.h))
            }
            _ => bb.h - ba.h,
        }
    }

    /// Inverse dynamics from the generalised equation of motion: the drive effort that
    /// gives the input acceleration `alpha` at rate `omega` with every load acting,
    /// (I·θ̈ + C·θ̇² − M_loads)/rate (N·m, or N for a prismatic drive), `rate` being
    /// [`Self::drive_rate`] (1 at the input joint).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite t, θ̇, θ̈ or an unsolved configuration;
    /// [`Error::ReactionsUndetermined`] where the drive cannot move the mechanism
    /// (|rate| < 1/`singular_ratio`); [`Error::NonFinite`] for a non-finite result.
    pub fn inverse_dynamics(
        &self,
        t: f64,
        omega: f64,
        alpha: f64,
        config: &Configuration,
    ) -> Result<f64> {
        self.check_state(t, omega, alpha, config)?;
        let theta = config.theta();
        let (i, c) = self.eom.inertia_terms(config);
        let m = self.eom.moment(t, omega, config);
        let rate = self.drive_rate(config);
        if !(rate.abs() * self.options.singular_ratio >= 1.0) {
            return Err(Error::ReactionsUndetermined {
                theta,
                condition: 1.0 / rate.abs(),
                limit: self.options.singular_ratio,
                body: self.joints[self.drive].b,
            });
        }
        let effort = (i * alpha + c * omega * omega - m) / rate;
        if !effort.is_finite() {
            return Err(Error::NonFinite {
                what: "inverse-dynamics drive effort",
                t,
                theta,
                omega,
            });
        }
        Ok(effort)
    }

    /// A workspace for [`Self::reactions_into`], sized for this linkage.
    pub fn workspace(&self) -> Reactions {
        Reactions::new(self.eom.linkage().body_count(), self.joints.len())
    }

    /// Solves the linkage at `theta` into `config`, then the reactions at (θ, θ̇ = `omega`,
    /// θ̈ = `alpha`) and time `t` (s).
    ///
    /// # Errors
    /// The linkage's solve errors, then as [`Self::reactions_into`].
    pub fn solve(
        &self,
        t: f64,
        theta: f64,
        omega: f64,
        alpha: f64,
        config: &mut Configuration,
    ) -> Result<Reactions> {
        self.eom.linkage().solve(theta, config)?;
        self.reactions(t, omega, alpha, config)
    }

    /// The reactions at an already solved configuration, in a new [`Reactions`].
    ///
    /// # Errors
    /// As [`Self::reactions_into`].
    pub fn reactions(
        &self,
        t: f64,
        omega: f64,
        alpha: f64,
        config: &Configuration,
    ) -> Result<Reactions> {
        let mut out = self.workspace();
        self.reactions_into(t, omega, alpha, config, &mut out)?;
        Ok(out)
    }

    /// Joint reactions, drive effort and shaking force at the solved `config` with input
    /// rate `omega` (rad/s or m/s), input acceleration `alpha` (rad/s² or m/s²) and time
    /// `t` (s), into `out` (allocation-free once `out` has been used).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite t, θ̇, θ̈, or a configuration that is
    /// not solved or belongs to another linkage; [`Error::LoadWithoutWrenches`] for a load
    /// known only by its generalised moment; [`Error::UnknownIndex`] for a load wrench on a
    /// body that does not exist; [`Error::ReactionsUndetermined`] where the
    /// Newton–Euler matrix is singular (the drive joint at a dead point);
    /// [`Error::NonFinite`] for a non-finite reaction.
    pub fn reactions_into(
        &self,
        t: f64,
        omega: f64,
        alpha: f64,
        config: &Configuration,
        out: &mut Reactions,
    ) -> Result<()> {
        self.check_state(t, omega, alpha, config)?;
        let nb = self.eom.linkage().body_count();
        if out.joints.len() != self.joints.len() || out.scratch.cg.len() != nb {
            *out = self.workspace();
        }
        let theta = config.theta();
        // The moment rows are divided by the length scale L, so that they weigh as the
        // force rows do.
        let inv_l = 1.0 / self.scale;
        let s = &mut out.scratch;
        s.lu.clear();
        // Right-hand side: inertia terms, then minus the loads' wrenches.
        self.inertia_rows(omega, alpha, config, inv_l, s);
        self.collect_wrenches(t, omega, config, &mut s.wrenches)?;
        let mut frame = subtract_wrenches(inv_l, s);
        // Matrix: two columns per joint (force on a, minus on b), one for the drive.
        self.joint_columns(config, inv_l, s, &mut out.joints);
        let drive_col = self.drive_column(config, inv_l, s);
        self.factor_solve(theta, s)?;
        // Unpack: forces on a, the drive, and what the frame receives.
        self.unpack_joints(&out.scratch, &mut out.joints, &mut frame);
        let effort = self.drive_effort(drive_col, &out.scratch.rhs, &mut frame);
        let (f_frame, m_frame) = frame;
        let finite_all = out
            .joints
            .iter()
            .all(|r| r.force.x.is_finite() && r.force.y.is_finite() && r.moment.is_finite())
            && effort.is_finite()
            && f_frame.x.is_finite()
            && f_frame.y.is_finite()
            && m_frame.is_finite();
        if !finite_all {
            return Err(Error::NonFinite {
                what: "joint reaction",
                t,
                theta,
                omega,
            });
        }
        out.theta = theta;
        out.omega = omega;
        out.alpha = alpha;
        out.drive_joint = self.drive;
        out.drive = effort;
        out.shaking_force = f_frame;
        out.shaking_moment = m_frame;
        Ok(())
    }

    /// The inertia part of the right-hand side: mᵢ a_gᵢ and Jᵢ αᵢ / L for every moving
    /// body, keeping each body's (sin φ, cos φ) and its centre of gravity's position in `s`.
    fn inertia_rows(
        &self,
        omega: f64,
        alpha: f64,
        config: &Configuration,
        inv_l: f64,
        s: &mut Scratch,
    ) {
        let masses = self.eom.masses();
        let w2 = omega * omega;
        for (i, b) in config.bodies().iter().enumerate() {
            s.sc[i] = b.angle.sin_cos();
        }
        for (i, (b, m)) in config.bodies().iter().zip(masses).enumerate().skip(1) {
            // The centre of gravity's r, h_g, h_g′ with the body's (sin φ, cos φ) reused.
            let arm = rotate_sc(s.sc[i], m.cg);
            let arm_perp = perp(arm);
            s.cg[i] = b.origin + arm;
            let h_g = b.origin_h + arm_perp * b.h;
            let h_g_prime = b.origin_h_prime + arm_perp * b.h_prime - arm * (b.h * b.h);
            let a = h_g * alpha + h_g_prime * w2;
            let r = 3 * (i - 1);
            s.rhs[r] = m.mass * a.x;
            s.rhs[r + 1] = m.mass * a.y;
            s.rhs[r + 2] = m.inertia * (b.h * alpha + b.h_prime * w2) * inv_l;
        }
        s.cg[0] = Vec2::zeros();
    }

    /// Every load's wrenches at (t, θ̇, `config`) into `wrenches`.
    ///
    /// # Errors
    /// [`Error::LoadWithoutWrenches`] for a load known only by its generalised moment,
    /// [`Error::UnknownIndex`] for a wrench on a body that does not exist.
    fn collect_wrenches(
        &self,
        t: f64,
        omega: f64,
        config: &Configuration,
        wrenches: &mut Vec<Wrench>,
    ) -> Result<()> {
        let nb = self.eom.linkage().body_count();
        wrenches.clear();
        let ctx = self.eom.context(t, omega, config);
        for (k, load) in self.eom.loads().iter().enumerate() {
            let first = wrenches.len();
            if !load.wrenches(&ctx, wrenches) {
                return Err(Error::LoadWithoutWrenches {
                    index: k,
                    name: load.name(),
                });
            }
            if let Some(w) = wrenches[first..].iter().find(|w| w.body >= nb) {
                return Err(Error::UnknownIndex {
                    kind: "body",
                    index: w.body,
                    count: nb,
                    item: format!("force analysis: a wrench of load {k} ({})", load.name()),
                });
            }
        }
        Ok(())
    }

    /// Each joint's two columns into the matrix (and `s`), and its bodies, kind, point and
    /// frame angle into `joints`.
    fn joint_columns(
        &self,
        config: &Configuration,
        inv_l: f64,
        s: &mut Scratch,
        joints: &mut [JointReaction],
    ) {
        for (j, v) in self.joints.iter().enumerate() {
            let (cols, axis, point) = pair_columns(v, config, &s.sc);
            s.columns[j] = cols;
            s.axes[j] = axis;
            let rj = &mut joints[j];
            rj.a = v.a;
            rj.b = v.b;
            rj.kind = v.kind;
            rj.point = point;
            rj.frame_angle = config.body(v.a).angle + self.frame_offsets[j];
            for (c, col) in cols.iter().enumerate() {
                let k = 2 * j + c;
                for (body, sign) in [(v.a, 1.0), (v.b, -1.0)] {
                    add_column(&mut s.lu, body, k, col, sign, &s.cg, inv_l);
                }
            }
        }
    }

    /// The drive's column (a couple, or a force along a prismatic drive's guide) into the
    /// matrix, last; returns it.
    fn drive_column(&self, config: &Configuration, inv_l: f64, s: &mut Scratch) -> Column {
        let dv = &self.joints[self.drive];
        let drive_col = match dv.kind {
            JointKind::Prismatic { direction } => Column::Force {
                along: rotate(config.body(dv.a).angle, direction),
                at: config.body(dv.b).point(dv.point_b).position,
            },
            _ => Column::Couple,
        };
        let kd = 2 * self.joints.len();
        for (body, sign) in [(dv.b, 1.0), (dv.a, -1.0)] {
            add_column(&mut s.lu, body, kd, &drive_col, sign, &s.cg, inv_l);
        }
        drive_col
    }

    /// Factors the matrix and solves in place of the right-hand side.
    ///
    /// # Errors
    /// [`Error::ReactionsUndetermined`] beyond the options' pivot ratio.
    fn factor_solve(&self, theta: f64, s: &mut Scratch) -> Result<()> {
        let piv = s.lu.factor_solve(&mut s.rhs);
        if !(piv.ratio <= self.options.singular_ratio) {
            return Err(Error::ReactionsUndetermined {
                theta,
                condition: piv.ratio,
                limit: self.options.singular_ratio,
                body: piv.weakest_row / 3 + 1,
            });
        }
        Ok(())
    }

    /// Each joint's force and couple on body a from the solution, in the ground and the
    /// joint frame, adding what the frame receives to `frame` (force, moment).
    fn unpack_joints(&self, s: &Scratch, joints: &mut [JointReaction], frame: &mut (Vec2, f64)) {
        let x = &s.rhs;
        for (j, cols) in s.columns.iter().enumerate() {
            let rj = &mut joints[j];
            let (mut f, mut m) = (Vec2::zeros(), 0.0);
            for (c, col) in cols.iter().enumerate() {
                match col {
                    Column::Force { along, .. } => f += along * x[2 * j + c],
                    Column::Couple => m += x[2 * j + c] * self.scale,
                }
            }
            rj.force = f;
            rj.moment = m;
            let axis = s.axes[j];
            rj.local = Vec2::new(f.dot(&axis), f.dot(&perp(axis)));

            let sign = if rj.a == 0 {
                1.0
            } else if rj.b == 0 {
                -1.0
            } else {
                0.0
            };
            frame.0 += f * sign;
            frame.1 += (cross(rj.point, f) + m) * sign;
        }
    }

    /// The drive effort from the solution `x` (N·m, or N along a prismatic guide), adding
    /// its share on the frame to `frame` (force, moment).
    fn drive_effort(&self, drive_col: Column, x: &[f64], frame: &mut (Vec2, f64)) -> f64 {
        let dv = &self.joints[self.drive];
        let kd = 2 * self.joints.len();
        let effort = match drive_col {
            Column::Couple => x[kd] * self.scale,
            Column::Force { .. } => x[kd],
        };
        for (body, sign) in [(dv.b, 1.0), (dv.a, -1.0)] {
            if body == 0 {
                match drive_col {
                    Column::Couple => frame.1 += sign * effort,
                    Column::Force { along, at } => {
                        frame.0 += along * (sign * effort);
                        frame.1 += sign * effort * cross(at, along);
                    }
                }
            }
        }
        effort
    }

    fn check_state(&self, t: f64, omega: f64, alpha: f64, config: &Configuration) -> Result<()> {
        finite(|| "force analysis: time t".into(), t)?;
        finite(|| "force analysis: input rate θ̇".into(), omega)?;
        finite(|| "force analysis: input acceleration θ̈".into(), alpha)?;
        let linkage = self.eom.linkage();
        config.check_shape(
            linkage.body_count(),
            linkage.coordinate_count(),
            "force analysis",
        )?;
        if !config.is_solved() {
            return Err(Error::InvalidParameter {
                item: "force analysis: configuration".into(),
                value: config.theta(),
                reason: "not solved (solve the linkage at θ first)",
            });
        }
        Ok(())
    }
}

/// Subtracts the loads' wrenches on the moving bodies from the right-hand side; returns
/// what the loads put on the frame (force, N; moment about the origin, N·m); the moment
/// rows scaled by `inv_l` = 1/L.
fn subtract_wrenches(inv_l: f64, s: &mut Scratch) -> (Vec2, f64) {
    let (mut f_frame, mut m_frame) = (Vec2::zeros(), 0.0);
    for w in &s.wrenches {
        if w.body == 0 {
            f_frame += w.force;
            m_frame += cross(w.point, w.force) + w.moment;
        } else {
            let r = 3 * (w.body - 1);
            s.rhs[r] -= w.force.x;
            s.rhs[r + 1] -= w.force.y;
            s.rhs[r + 2] -= (cross(w.point - s.cg[w.body], w.force) + w.moment) * inv_l;
        }
    }
    (f_frame, m_frame)
}

/// A joint's two columns, its frame's x axis (world) and its point: a revolute pin's two
/// force components at the pin; a guide's normal force through the slider point and its
/// couple; a rolling contact's tangential and normal force at the contact.
fn pair_columns(
    v: &JointView,
    config: &Configuration,
    sc: &[(f64, f64)],
) -> ([Column; 2], Vec2, Vec2) {
    let (ba, bb) = (config.body(v.a), config.body(v.b));
    let (sa, sb) = (sc[v.a], sc[v.b]);
    match v.kind {
        JointKind::Revolute => {
            let at = ba.origin + rotate_sc(sa, v.point_a);
            (
                [
                    Column::Force {
                        along: Vec2::new(1.0, 0.0),
                        at,
                    },
                    Column::Force {
                        along: Vec2::new(0.0, 1.0),
                        at,
                    },
                ],
                Vec2::new(sa.1, sa.0),
                at,
            )
        }
        JointKind::Prismatic { direction } => {
            let d = rotate_sc(sa, direction);
            let at = bb.origin + rotate_sc(sb, v.point_b);
            (
                [Column::Force { along: perp(d), at }, Column::Couple],
                d,
                at,
            )
        }
        JointKind::Rolling {
            direction, radius, ..
        } => {
            let d = rotate_sc(sa, direction);
            let at = bb.origin + rotate_sc(sb, v.point_b) - perp(d) * radius;
            (
                [
                    Column::Force { along: d, at },
                    Column::Force { along: perp(d), at },
                ],
                d,
                at,
            )
        }
    }
}

/// Adds column `k` (a unit force along a direction through a point, or a unit couple
/// scaled by the length scale) with `sign` to the three rows of `body` (none for the
/// ground).
fn add_column(
    lu: &mut DenseLu,
    body: usize,
    k: usize,
    col: &Column,
    sign: f64,
    cg: &[Vec2],
    inv_l: f64,
) {
    if body == 0 {
        return;
    }
    let r = 3 * (body - 1);
    match col {
        Column::Force { along, at } => {
            lu.add(r, k, sign * along.x);
            lu.add(r + 1, k, sign * along.y);
            lu.add(r + 2, k, sign * cross(at - cg[body], *along) * inv_l);
        }
        Column::Couple => lu.add(r + 2, k, sign),
    }
}

/// Mean non-zero distance between the joint points of one body, m (1 if there is none).
fn length_scale(joints: &[JointView], bodies: usize) -> f64 {
    let mut pts: Vec<Vec<Vec2>> = vec![Vec::new(); bodies];
    for v in joints {
        pts[v.a].push(v.point_a);
        pts[v.b].push(v.point_b);
    }
    let (mut sum, mut n) = (0.0, 0usize);
    for list in &pts {
        for (i, p) in list.iter().enumerate() {
            for q in &list[i + 1..] {
                let d = (p - q).norm();
                if d > 0.0 {
                    sum += d;
                    n += 1;
                }
            }
        }
    }
    if n > 0 && sum.is_finite() {
        sum / n as f64
    } else {
        1.0
    }
}
