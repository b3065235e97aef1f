//! [`Configuration`]: the solved pose of a linkage at one input value, as plain data.

use super::{BodyKinematics, Branch, PointKinematics};
use crate::math::Vec2;

/// A solved configuration of a linkage at one input value: every body's pose (angle,
/// origin, and the rotation (sin φ, cos φ) that goes with the angle) and coefficients,
/// the dependent coordinates q with q′ and q″, and the branch the pose lies on
/// ([`Branch`]).
///
/// Plain data: what it holds is the solution and nothing of how it was found. Solving
/// again from it starts at its q and continues its branch, so a motion stays on the
/// assembly it started on. Create one with
/// [`Linkage::configuration`](crate::Linkage::configuration) and reuse it; solving into it
/// does not allocate. It belongs to the linkage that made or first solved it
/// ([`Self::owner`]): a [`PlanarLinkage`](crate::PlanarLinkage) refuses one of another
/// build ([`Error::OtherLinkage`](crate::Error::OtherLinkage)); reading two linkages'
/// configurations together is fine.
#[derive(Debug)]
pub struct Configuration {
    theta: f64,
    solved: bool,
    bodies: Vec<BodyKinematics>,
    q: Vec<f64>,
    q_h: Vec<f64>,
    q_h_prime: Vec<f64>,
    /// (sin φ, cos φ) of every body's angle, when `solved`.
    rotations: Vec<(f64, f64)>,
    branch: Branch,
    /// Identity of the linkage build it belongs to (0: none yet): stamped by the
    /// linkage's `configuration()` or its first solve, kept by clones.
    owner: u64,
    /// Identity of the builder whose ids name the owner's bodies (0: none known).
    builder: u64,
}

/// Equal when every field but the owner is: the same pose solved by two builds of one
/// mechanism compares equal.
impl PartialEq for Configuration {
    fn eq(&self, other: &Self) -> bool {
        let Configuration {
            theta,
            solved,
            bodies,
            q,
            q_h,
            q_h_prime,
            rotations,
            branch,
            owner: _,
            builder: _,
        } = self;
        *theta == other.theta
            && *solved == other.solved
            && *bodies == other.bodies
            && *q == other.q
            && *q_h == other.q_h
            && *q_h_prime == other.q_h_prime
            && *rotations == other.rotations
            && *branch == other.branch
    }
}

impl Clone for Configuration {
    fn clone(&self) -> Self {
        Self {
            theta: self.theta,
            solved: self.solved,
            bodies: self.bodies.clone(),
            q: self.q.clone(),
            q_h: self.q_h.clone(),
            q_h_prime: self.q_h_prime.clone(),
            rotations: self.rotations.clone(),
            branch: self.branch.clone(),
            owner: self.owner,
            builder: self.builder,
        }
    }

    /// Copies into the existing buffers: no allocation when the sizes match (the solver
    /// keeps a previous configuration this way on every step).
    fn clone_from(&mut self, source: &Self) {
        self.theta = source.theta;
        self.solved = source.solved;
        self.bodies.clone_from(&source.bodies);
        self.q.clone_from(&source.q);
        self.q_h.clone_from(&source.q_h);
        self.q_h_prime.clone_from(&source.q_h_prime);
        self.rotations.clone_from(&source.rotations);
        self.branch.clone_from(&source.branch);
        self.owner = source.owner;
        self.builder = source.builder;
    }
}

impl Configuration {
    /// An unsolved configuration for `bodies` bodies and `coordinates` dependent coordinates.
    pub fn new(bodies: usize, coordinates: usize) -> Self {
        Self {
            theta: f64::NAN,
            solved: false,
            bodies: vec![BodyKinematics::default(); bodies],
            q: vec![0.0; coordinates],
            q_h: vec![0.0; coordinates],
            q_h_prime: vec![0.0; coordinates],
            rotations: vec![(0.0, 1.0); bodies],
            branch: Branch::default(),
            owner: 0,
            builder: 0,
        }
    }

    /// The input θ this configuration was solved at (rad or m); NaN before the first solve.
    pub fn theta(&self) -> f64 {
        self.theta
    }

    /// Whether a solve has filled this configuration.
    pub fn is_solved(&self) -> bool {
        self.solved
    }

    /// Kinematics of body `index` (0 is the ground): a [`BodyId`](crate::BodyId) from the
    /// builder, or a plain index.
    ///
    /// # Panics
    /// If `index` is not a body of the linkage, or is the id of another builder's body (a
    /// caller's bug; use [`Self::try_body`] for ids that come from user data).
    #[inline]
    pub fn body(&self, index: impl Into<crate::BodyId>) -> &BodyKinematics {
        &self.bodies[self.index_of(index.into())]
    }

    /// Kinematics of body `index` (a [`BodyId`](crate::BodyId) or a plain index), or an
    /// [`Error::UnknownIndex`](crate::Error::UnknownIndex) for a body the linkage does not
    /// have, [`Error::ForeignId`](crate::Error::ForeignId) for an id of another builder's.
    pub fn try_body(&self, index: impl Into<crate::BodyId>) -> crate::Result<&BodyKinematics> {
        let id = index.into();
        crate::linkage::check_builder("body", id.index(), id.builder(), self.builder, || {
            "Configuration::try_body".into()
        })?;
        self.bodies
            .get(id.index())
            .ok_or_else(|| crate::Error::UnknownIndex {
                kind: "body",
                index: id.index(),
                count: self.bodies.len(),
                item: "Configuration::try_body".into(),
            })
    }

    /// The index of `id`, which must not be another builder's.
    #[inline]
    fn index_of(&self, id: crate::BodyId) -> usize {
        let b = id.builder();
        if b != 0 && self.builder != 0 && b != self.builder {
            foreign_body(id.index(), b, self.builder);
        }
        id.index()
    }

    /// All bodies' kinematics, by body index.
    pub fn bodies(&self) -> &[BodyKinematics] {
        &self.bodies
    }

    /// Kinematics of the point `local` (m, body frame) of body `index` (a
    /// [`BodyId`](crate::BodyId) or a plain index).
    ///
    /// # Panics
    /// If `index` is out of range (see [`Self::try_body`]).
    #[inline]
    pub fn point(&self, index: impl Into<crate::BodyId>, local: Vec2) -> PointKinematics {
        let index = self.index_of(index.into());
        self.bodies[index].point_rotated(self.rotation(index), local)
    }

    /// The dependent coordinates q (rad for angles, m for slider displacements).
    pub fn coordinates(&self) -> &[f64] {
        &self.q
    }

    /// q′ = dq/dθ.
    pub fn coordinates_h(&self) -> &[f64] {
        &self.q_h
    }

    /// q″ = d²q/dθ².
    pub fn coordinates_h_prime(&self) -> &[f64] {
        &self.q_h_prime
    }

    /// Mutable access for implementors of [`Linkage`](crate::Linkage): bodies, q, q′, q″.
    /// Call [`Self::mark_solved`] when all are filled.
    ///
    /// A pose written this way is the writer's: until [`Self::mark_solved`] the
    /// configuration holds no solution, and until a linkage solves it, it belongs to none
    /// ([`Self::owner`] is `None`) and has no known branch.
    pub fn parts_mut(&mut self) -> ConfigurationParts<'_> {
        self.branch.forget();
        self.owner = 0;
        self.builder = 0;
        self.solved = false;
        ConfigurationParts {
            bodies: &mut self.bodies,
            q: &mut self.q,
            q_h: &mut self.q_h,
            q_h_prime: &mut self.q_h_prime,
        }
    }

    /// Checks that this configuration has the shape of a linkage with `bodies` bodies
    /// (the ground included) and `coordinates` coordinates, as a solver does before it
    /// writes: a configuration made for another linkage is an error, not a panic.
    ///
    /// # Errors
    /// [`Error::UnknownIndex`](crate::Error::UnknownIndex) naming `solver`, with the body
    /// count found and expected.
    ///
    /// # Example
    /// ```
    /// use linkdyn::{Configuration, FourBar, Assembly, Linkage};
    /// let fb = FourBar::new(0.10, 0.03, 0.09, 0.07, Assembly::Open)?;
    /// let mut six = Configuration::new(6, 5);
    /// assert!(fb.solve(0.0, &mut six).is_err());
    /// assert!(fb.configuration().check_shape(4, 3, "FourBar::solve").is_ok());
    /// # Ok::<(), linkdyn::Error>(())
    /// ```
    pub fn check_shape(
        &self,
        bodies: usize,
        coordinates: usize,
        solver: &'static str,
    ) -> crate::Result<()> {
        if self.bodies.len() == bodies && self.q.len() == coordinates {
            return Ok(());
        }
        Err(crate::Error::UnknownIndex {
            kind: "body",
            index: self.bodies.len(),
            count: bodies,
            item: format!(
                "{solver} (a configuration of {} bodies and {} coordinates, made for another \
                 linkage; this one has {bodies} and {coordinates})",
                self.bodies.len(),
                self.q.len()
            ),
        })
    }

    /// Checks that every angle, coefficient and origin of the bodies is finite (a solver
    /// calls it before [`Self::mark_solved`], so that an overflow — a length of 1e300, say —
    /// is an error, not a configuration of infinities).
    ///
    /// # Errors
    /// [`Error::NonFinite`](crate::Error::NonFinite) naming the body (`t` and θ̇ are NaN:
    /// no time is involved).
    pub fn check_finite(&self, theta: f64) -> crate::Result<()> {
        for b in &self.bodies {
            let v = [b.angle, b.h, b.h_prime];
            let p = [b.origin, b.origin_h, b.origin_h_prime];
            if !(v.iter().all(|x| x.is_finite())
                && p.iter().all(|x| x.x.is_finite() && x.y.is_finite()))
            {
                return Err(crate::Error::NonFinite {
                    what: "kinematic coefficients",
                    t: f64::NAN,
                    theta,
                    omega: f64::NAN,
                });
            }
        }
        Ok(())
    }

    /// (sin φ, cos φ) of the angle φ of body `index` (a [`BodyId`](crate::BodyId) or a
    /// plain index): kept with the solution, computed for an unsolved configuration.
    ///
    /// # Panics
    /// If `index` is out of range (see [`Self::try_body`]).
    #[inline]
    pub fn rotation(&self, index: impl Into<crate::BodyId>) -> (f64, f64) {
        let index = self.index_of(index.into());
        if self.solved {
            self.rotations[index]
        } else {
            self.bodies[index].angle.sin_cos()
        }
    }

    /// (sin φ, cos φ) of every body, by body index: those of the angles when the
    /// configuration is solved, meaningless otherwise (the callers check).
    #[inline]
    pub(crate) fn rotations(&self) -> &[(f64, f64)] {
        &self.rotations
    }

    /// The branch of the solution: the assembly mode of every closed-form dyad of the
    /// solving linkage, in the order of
    /// [`PlanarLinkage::branches`](crate::PlanarLinkage::branches), and the orientation of
    /// its Newton-solved loops. Empty before the first solve and after a pose is written
    /// through [`Self::parts_mut`]. A mode flips where the motion passes a change point.
    pub fn branch(&self) -> &Branch {
        &self.branch
    }

    /// Identity of the linkage build this configuration belongs to
    /// ([`PlanarLinkage::identity`](crate::PlanarLinkage::identity)): the one whose
    /// [`configuration`](crate::Linkage::configuration) made it or that first solved it;
    /// `None` for one made by [`Configuration::new`] or written through
    /// [`Self::parts_mut`], and not yet solved by a linkage that stamps its configurations.
    pub fn owner(&self) -> Option<u64> {
        (self.owner != 0).then_some(self.owner)
    }

    /// Stamps the owner `id` and the identity of the builder whose ids name its bodies.
    pub(crate) fn set_owner(&mut self, id: u64, builder: u64) {
        self.owner = id;
        self.builder = builder;
    }

    /// The coordinates q alone, for a solver's predictor: the bodies and their rotations
    /// stay as they are (still the previous solution, consistently).
    pub(crate) fn coordinates_mut(&mut self) -> &mut [f64] {
        &mut self.q
    }

    /// The branch, for a solver to record.
    pub(crate) fn branch_mut(&mut self) -> &mut Branch {
        &mut self.branch
    }

    /// Everything a solver writes, in one borrow: bodies, q, q′, q″ and the rotations
    /// (fill them all). Call [`Self::mark_solved_as_written`] when done.
    pub(crate) fn solver_parts(&mut self) -> SolverParts<'_> {
        SolverParts {
            bodies: &mut self.bodies,
            q: &mut self.q,
            q_h: &mut self.q_h,
            q_h_prime: &mut self.q_h_prime,
            rotations: &mut self.rotations,
        }
    }

    /// Records that the configuration now holds the solution at `theta` (and sets each
    /// body's rotation from its angle).
    pub fn mark_solved(&mut self, theta: f64) {
        for (r, b) in self.rotations.iter_mut().zip(&self.bodies) {
            *r = b.angle.sin_cos();
        }
        self.mark_solved_as_written(theta);
    }

    /// [`Self::mark_solved`] for a solver that wrote the rotations through
    /// [`Self::solver_parts`].
    pub(crate) fn mark_solved_as_written(&mut self, theta: f64) {
        self.theta = theta;
        self.solved = true;
    }

    /// Forgets the solution (the next solve starts from the linkage's reference pose) and
    /// its branch.
    pub fn invalidate(&mut self) {
        self.solved = false;
        self.branch.forget();
    }
}

/// The kinematics of a body by its typed id: `cfg[rocker]` is `cfg.body(rocker)`.
///
/// # Panics
/// If the id is not a body of the linkage (a caller's bug, as for [`Configuration::body`]).
///
/// # Example
/// ```
/// use linkdyn::{BodyId, Linkage, PlanarBuilder, Vec2};
/// let mut b = PlanarBuilder::new();
/// let (crank, coupler, rocker) = (b.body("crank", 0.0), b.body("coupler", 0.4), b.body("rocker", 1.3));
/// let input = b.revolute(BodyId::GROUND, Vec2::zeros(), crank, Vec2::zeros());
/// b.revolute(crank, Vec2::new(0.03, 0.0), coupler, Vec2::zeros());
/// b.revolute(coupler, Vec2::new(0.09, 0.0), rocker, Vec2::new(0.07, 0.0));
/// b.revolute(BodyId::GROUND, Vec2::new(0.10, 0.0), rocker, Vec2::zeros());
/// b.input(input, 0.0);
/// let cfg = b.build()?.solve_new(0.3)?;
/// assert_eq!(cfg[rocker], *cfg.body(3));
/// # Ok::<(), linkdyn::Error>(())
/// ```
impl std::ops::Index<crate::BodyId> for Configuration {
    type Output = BodyKinematics;

    fn index(&self, id: crate::BodyId) -> &BodyKinematics {
        self.body(id)
    }
}

#[cold]
#[inline(never)]
fn foreign_body(index: usize, builder: u64, expected: u64) -> ! {
    panic!(
        "body id {index} was made by builder {builder}, not by builder {expected} of this \
         configuration's linkage"
    )
}

/// Mutable views into a [`Configuration`], for implementors of [`Linkage`](crate::Linkage).
#[derive(Debug)]
pub struct ConfigurationParts<'a> {
    /// Per-body kinematics, by body index.
    pub bodies: &'a mut [BodyKinematics],
    /// Dependent coordinates q.
    pub q: &'a mut [f64],
    /// q′.
    pub q_h: &'a mut [f64],
    /// q″.
    pub q_h_prime: &'a mut [f64],
}

/// What a solver of the crate writes: as [`ConfigurationParts`], with the rotations,
/// which it knows (no trigonometry spent on them).
pub(crate) struct SolverParts<'a> {
    pub(crate) bodies: &'a mut [BodyKinematics],
    pub(crate) q: &'a mut [f64],
    pub(crate) q_h: &'a mut [f64],
    pub(crate) q_h_prime: &'a mut [f64],
    pub(crate) rotations: &'a mut [(f64, f64)],
}
