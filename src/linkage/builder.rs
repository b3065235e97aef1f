//! The builder of a [`PlanarLinkage`]: bodies with approximate angles, joints with points
//! in body coordinates, one input joint, stated assembly modes.

use super::ids::{next_id, BodyId, JointId};
use super::joint::JointKind;
use super::mobility::Topology;
use super::options::SolverOptions;
use crate::kinematics::Orientation;
use crate::math::Vec2;
#[cfg(doc)]
use crate::{Error, PlanarLinkage};

/// Builder of a [`PlanarLinkage`] from parts: bodies with approximate angles, joints with
/// points in body coordinates, one input joint.
///
/// # Example: a four-bar crank–rocker
/// ```
/// use linkdyn::{PlanarBuilder, BodyId, Linkage, Vec2};
/// let mut b = PlanarBuilder::new();
/// let crank = b.body("crank", 0.5);
/// let coupler = b.body("coupler", 0.3);
/// let rocker = b.body("rocker", 1.6);
/// let g = BodyId::GROUND;
/// let a = b.revolute(g, Vec2::zeros(), crank, Vec2::zeros());
/// b.revolute(crank, Vec2::new(0.03, 0.0), coupler, Vec2::zeros());
/// b.revolute(coupler, Vec2::new(0.09, 0.0), rocker, Vec2::new(0.07, 0.0));
/// b.revolute(g, Vec2::new(0.1, 0.0), rocker, Vec2::zeros());
/// b.input(a, 0.5);
/// let linkage = b.build()?;
/// let cfg = linkage.solve_new(1.0)?;
/// assert!(linkage.residual(&cfg) < 1e-12);
/// # Ok::<(), linkdyn::Error>(())
/// ```
///
/// # Ids
/// The ids it returns name the bodies and joints of every linkage it builds, and of no
/// other builder's ([`Error::ForeignId`]). A clone keeps the identity: a mechanism
/// rebuilt again and again with the same parts in the same order (a walker standing on
/// each foot in turn) clones one builder, and the ids of any build name the parts of all.
#[derive(Debug, Clone, Default)]
pub struct PlanarBuilder {
    pub(super) names: Vec<String>,
    pub(super) guesses: Vec<f64>,
    pub(super) joints: Vec<(JointKind, BodyId, Vec2, BodyId, Vec2, f64)>,
    pub(super) input: Option<(JointId, f64)>,
    pub(super) options: SolverOptions,
    pub(super) modes: Vec<(JointId, Orientation)>,
    /// Identity of this builder, carried by the ids it returns (0: a builder of
    /// `Default::default()`, whose ids are plain indices).
    pub(super) identity: u64,
}

impl PlanarBuilder {
    /// A builder with only the ground.
    pub fn new() -> Self {
        Self::with_identity(next_id())
    }

    /// A builder whose ids carry `identity` (a [`PoseBuilder`](super::PoseBuilder)'s, so
    /// that its ids name the parts of the linkage it describes).
    pub(super) fn with_identity(identity: u64) -> Self {
        Self {
            names: vec!["ground".into()],
            guesses: vec![0.0],
            identity,
            ..Default::default()
        }
    }

    /// Adds a body named `name` whose approximate angle in the reference pose is
    /// `approx_angle` (rad); returns its id.
    pub fn body(&mut self, name: &str, approx_angle: f64) -> BodyId {
        self.names.push(name.to_string());
        self.guesses.push(approx_angle);
        BodyId::of_builder(self.names.len() - 1, self.identity)
    }

    /// Joins point `pa` of body `a` and point `pb` of body `b` (body coordinates, m) by a
    /// revolute pair.
    pub fn revolute(&mut self, a: BodyId, pa: Vec2, b: BodyId, pb: Vec2) -> JointId {
        self.push(JointKind::Revolute, a, pa, b, pb, 0.0)
    }

    /// A multiple revolute joint of k bodies at one point (k − 1 pairs, from the first body
    /// to each other). Returns the pairs' ids.
    pub fn multiple_revolute(&mut self, members: &[(BodyId, Vec2)]) -> Vec<JointId> {
        let Some(&(first, p0)) = members.first() else {
            return Vec::new();
        };
        members[1..]
            .iter()
            .map(|&(b, p)| self.revolute(first, p0, b, p))
            .collect()
    }

    /// A prismatic pair: point `pb` of body `b` slides on the line through point `pa` of
    /// body `a` with direction `direction` (a's frame; normalised here); `approx_slide` (m)
    /// is the displacement along the line in the reference pose. The relative angle
    /// φ_b − φ_a is kept at its value in the approximate pose.
    pub fn prismatic(
        &mut self,
        a: BodyId,
        pa: Vec2,
        direction: Vec2,
        b: BodyId,
        pb: Vec2,
        approx_slide: f64,
    ) -> JointId {
        self.push(
            JointKind::Prismatic { direction },
            a,
            pa,
            b,
            pb,
            approx_slide,
        )
    }

    /// A disc (body `disc`, centre at its point `centre`, `radius` m) rolling without slip
    /// on the line of body `line` through `pa` with direction `direction` (disc on its left);
    /// `contact_at_zero` (m) places the contact along the line when φ_disc − φ_line = 0.
    #[allow(clippy::too_many_arguments)] // mirrors `prismatic`, plus the disc's two numbers
    pub fn rolling(
        &mut self,
        line: BodyId,
        pa: Vec2,
        direction: Vec2,
        disc: BodyId,
        centre: Vec2,
        radius: f64,
        contact_at_zero: f64,
    ) -> JointId {
        self.push(
            JointKind::Rolling {
                direction,
                radius,
                contact_at_zero,
            },
            line,
            pa,
            disc,
            centre,
            0.0,
        )
    }

    fn push(&mut self, k: JointKind, a: BodyId, pa: Vec2, b: BodyId, pb: Vec2, s: f64) -> JointId {
        self.joints.push((k, a, pa, b, pb, s));
        JointId::of_builder(self.joints.len() - 1, self.identity)
    }

    /// Drives the linkage by joint `joint`: θ = φ_b − φ_a for a revolute pair (rad), the
    /// slide for a prismatic pair (m). `reference_theta` is the input of the approximate
    /// pose, where the first assembly is solved.
    pub fn input(&mut self, joint: JointId, reference_theta: f64) -> &mut Self {
        self.input = Some((joint, reference_theta));
        self
    }

    /// States the assembly mode of the closed-form dyad whose middle joint (the revolute
    /// pair between its two bodies) is `joint`: the orientation of its triangle (see
    /// [`Orientation`]). Without a statement the approximate pose decides;
    /// [`PlanarLinkage::branches`] reports which was taken and why. A statement for a
    /// joint that is no dyad's middle joint fails at [`Self::build`].
    ///
    /// # Example: the crossed four-bar from an open-looking guess
    /// ```
    /// use linkdyn::{BodyId, Linkage, Orientation, PlanarBuilder, Vec2};
    /// let mut b = PlanarBuilder::new();
    /// let (crank, coupler, rocker) = (b.body("crank", 0.0), b.body("coupler", 0.4), b.body("rocker", 1.3));
    /// let g = BodyId::GROUND;
    /// let input = b.revolute(g, Vec2::zeros(), crank, Vec2::zeros());
    /// b.revolute(crank, Vec2::new(0.03, 0.0), coupler, Vec2::zeros());
    /// let c = b.revolute(coupler, Vec2::new(0.09, 0.0), rocker, Vec2::new(0.07, 0.0));
    /// b.revolute(g, Vec2::new(0.10, 0.0), rocker, Vec2::zeros());
    /// b.input(input, 0.0);
    /// let open = b.build()?;
    /// let mode = open.branches()[0].orientation;
    /// b.assembly(c, mode.reversed());
    /// let crossed = b.build()?;
    /// // The rocker is mirrored in the line of centres of the crank pin and its pivot.
    /// assert!((open.reference().body(3).angle + crossed.reference().body(3).angle).abs() > 0.1);
    /// assert_eq!(crossed.branches()[0].orientation, mode.reversed());
    /// # Ok::<(), linkdyn::Error>(())
    /// ```
    pub fn assembly(&mut self, joint: JointId, orientation: Orientation) -> &mut Self {
        self.modes.retain(|(j, _)| *j != joint);
        self.modes.push((joint, orientation));
        self
    }

    /// Replaces the solver options.
    pub fn options(&mut self, options: SolverOptions) -> &mut Self {
        self.options = options;
        self
    }

    /// The topology (links and pairs) built so far, for a mobility count.
    pub fn topology(&self) -> Topology {
        Topology::new(self.names.len(), self.joints.len(), 0)
    }
}
