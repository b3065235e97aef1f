//! Kinematic coefficients: the pose of every body and point as a function of the input θ,
//! with its first and second derivatives with respect to θ.
//!
//! For a body i: angle φᵢ (rad), hᵢ = dφᵢ/dθ, hᵢ′ = d²φᵢ/dθ². For a point with local
//! coordinates p on body i, r = oᵢ + R(φᵢ)p (m), h_g = dr/dθ and h_g′ = d²r/dθ², where oᵢ
//! is the origin of the body's local frame. Units of h and h_g are per unit of input: per
//! radian for a crank input, per metre for a slider input.

use crate::math::{perp, rotate, Vec2};

/// Pose of one body and its kinematic coefficients at a solved configuration.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[repr(C)]
pub struct BodyKinematics {
    /// Angle φ of the body's local x axis from the ground x axis, rad.
    pub angle: f64,
    /// h = dφ/dθ, rad per unit input.
    pub h: f64,
    /// h′ = d²φ/dθ², rad per unit input².
    pub h_prime: f64,
    /// World position of the body frame's origin, m.
    pub origin: Vec2,
    /// d(origin)/dθ, m per unit input.
    pub origin_h: Vec2,
    /// d²(origin)/dθ², m per unit input².
    pub origin_h_prime: Vec2,
}

/// Position and kinematic coefficients of a point fixed in a body.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PointKinematics {
    /// World position r, m.
    pub position: Vec2,
    /// h_g = dr/dθ (components h_gx, h_gy), m per unit input.
    pub h: Vec2,
    /// h_g′ = d²r/dθ², m per unit input².
    pub h_prime: Vec2,
}

impl BodyKinematics {
    /// A body at angle φ with coefficients h, h′ whose origin is the pin `pin` (m) of a
    /// crank turning about the ground origin with the input (h = 1): origin b, b′ = k×b,
    /// b″ = −b. The coupler of the closed-form four-bar and slider-crank.
    pub(crate) fn on_crank_pin(angle: f64, h: f64, h_prime: f64, pin: Vec2) -> Self {
        BodyKinematics {
            angle,
            h,
            h_prime,
            origin: pin,
            origin_h: perp(pin),
            origin_h_prime: -pin,
        }
    }

    /// Kinematics of the point with local coordinates `local` (m) on this body.
    ///
    /// r = o + R(φ)p, h_g = o′ + h·k×R(φ)p, h_g′ = o″ + h′·k×R(φ)p − h²·R(φ)p.
    ///
    /// # Example
    /// ```
    /// use linkdyn::{BodyKinematics, Vec2};
    /// let crank = BodyKinematics { angle: 0.0, h: 1.0, ..Default::default() };
    /// let pin = crank.point(Vec2::new(0.1, 0.0));
    /// assert!((pin.h.y - 0.1).abs() < 1e-15); // moves up at 0.1 m/rad
    /// ```
    #[inline]
    pub fn point(&self, local: Vec2) -> PointKinematics {
        self.point_rotated(self.angle.sin_cos(), local)
    }

    /// As [`Self::point`] with (sin φ, cos φ) given.
    #[inline]
    pub(crate) fn point_rotated(&self, (s, c): (f64, f64), local: Vec2) -> PointKinematics {
        let arm = Vec2::new(c * local.x - s * local.y, s * local.x + c * local.y);
        let arm_perp = perp(arm);
        PointKinematics {
            position: self.origin + arm,
            h: self.origin_h + arm_perp * self.h,
            h_prime: self.origin_h_prime + arm_perp * self.h_prime - arm * (self.h * self.h),
        }
    }

    /// Local coordinates (m) of the world point `world` (m) in this body's frame.
    pub fn to_local(&self, world: Vec2) -> Vec2 {
        rotate(-self.angle, world - self.origin)
    }
}

/// A solved configuration of a linkage at one input value: every body's pose and
/// coefficients, and the dependent coordinates q with q′ and q″.
///
/// It is also the solver's memory: solving again from it starts at its q, which keeps the
/// assembly branch continuous. Create one with [`Linkage::configuration`](crate::Linkage::configuration)
/// and reuse it; solving into it does not allocate. It belongs to the linkage that made or
/// first solved it ([`Self::owner`]): a [`PlanarLinkage`](crate::PlanarLinkage) refuses one
/// of another build ([`Error::OtherLinkage`](crate::Error::OtherLinkage)); reading two
/// linkages' configurations together is fine.
#[derive(Debug)]
pub struct Configuration {
    theta: f64,
    solved: bool,
    bodies: Vec<BodyKinematics>,
    q: Vec<f64>,
    q_h: Vec<f64>,
    q_h_prime: Vec<f64>,
    /// (sin φ, cos φ) of every body, valid when `rotations_valid` (set by the solver that
    /// knows them; any write through `parts_mut` clears it).
    rotations: Vec<(f64, f64)>,
    rotations_valid: bool,
    /// Sign of det Φ_q at this solution when a Newton solve found it, else 0.
    branch_sign: f64,
    /// Identity of the linkage that solved it (0: none known).
    solver: u64,
    /// Identity of the linkage build it belongs to (0: none yet): stamped by the
    /// linkage's `configuration()` or its first solve, kept by clones.
    owner: u64,
    /// Per closed-form dyad of the solver's plan: assembly mode and margin (see
    /// [`DyadState`]); empty when the solver has none.
    dyads: Vec<DyadState>,
}

/// The assembly mode of a dyad: the orientation of its triangle. For an RRR dyad with
/// pivots P (first body) and Q (second body) and their common joint C, the orientation of
/// P → Q → C; for an RRP dyad (pivot P, C sliding on a guide of direction u), that of
/// P → C → C + u⊥, i.e. whether C lies ahead of P along u.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "snake_case")
)]
pub enum Orientation {
    /// Counter-clockwise (positive) orientation.
    CounterClockwise,
    /// Clockwise (negative) orientation.
    Clockwise,
}

impl Orientation {
    /// +1 for counter-clockwise, −1 for clockwise.
    pub fn sign(self) -> f64 {
        match self {
            Orientation::CounterClockwise => 1.0,
            Orientation::Clockwise => -1.0,
        }
    }

    /// The orientation of sign `s`; `None` for 0 or NaN.
    pub fn from_sign(s: f64) -> Option<Orientation> {
        if s > 0.0 {
            Some(Orientation::CounterClockwise)
        } else if s < 0.0 {
            Some(Orientation::Clockwise)
        } else {
            None
        }
    }

    /// The other orientation.
    pub fn reversed(self) -> Orientation {
        match self {
            Orientation::CounterClockwise => Orientation::Clockwise,
            Orientation::Clockwise => Orientation::CounterClockwise,
        }
    }
}

/// A closed-form dyad at a solution: its assembly mode σ = ±1 and its margin B with
/// dB/dθ, from which the next solve tells whether B touched zero in between (a change
/// point, where the mode flips to continue the motion's tangent).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DyadState {
    pub(crate) sigma: f64,
    pub(crate) margin: f64,
    pub(crate) rate: f64,
    /// θ* of the change point whose bridge this solution lies in: the next solve's side
    /// of θ* decides its mode.
    pub(crate) crossing: Option<f64>,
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
            rotations_valid,
            branch_sign,
            solver,
            owner: _,
            dyads,
        } = self;
        *theta == other.theta
            && *solved == other.solved
            && *bodies == other.bodies
            && *q == other.q
            && *q_h == other.q_h
            && *q_h_prime == other.q_h_prime
            && *rotations == other.rotations
            && *rotations_valid == other.rotations_valid
            && *branch_sign == other.branch_sign
            && *solver == other.solver
            && *dyads == other.dyads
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
            rotations_valid: self.rotations_valid,
            branch_sign: self.branch_sign,
            solver: self.solver,
            owner: self.owner,
            dyads: self.dyads.clone(),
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
        self.rotations_valid = source.rotations_valid;
        self.branch_sign = source.branch_sign;
        self.solver = source.solver;
        self.owner = source.owner;
        self.dyads.clone_from(&source.dyads);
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
            rotations_valid: false,
            branch_sign: 0.0,
            solver: 0,
            owner: 0,
            dyads: Vec::new(),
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
    /// If `index` is not a body of the linkage (a caller's bug; use [`Self::try_body`] for
    /// indices that come from user data).
    #[inline]
    pub fn body(&self, index: impl Into<crate::BodyId>) -> &BodyKinematics {
        &self.bodies[index.into().0]
    }

    /// Kinematics of body `index` (a [`BodyId`](crate::BodyId) or a plain index), or an
    /// [`Error::UnknownIndex`](crate::Error::UnknownIndex).
    pub fn try_body(&self, index: impl Into<crate::BodyId>) -> crate::Result<&BodyKinematics> {
        let index = index.into().0;
        self.bodies
            .get(index)
            .ok_or_else(|| crate::Error::UnknownIndex {
                kind: "body",
                index,
                count: self.bodies.len(),
                item: "Configuration::try_body".into(),
            })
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
        let index = index.into().0;
        let b = &self.bodies[index];
        if self.rotations_valid {
            b.point_rotated(self.rotations[index], local)
        } else {
            b.point(local)
        }
    }

    /// The bodies' rotations (sin φ, cos φ) for a solver to fill; marks them valid, so
    /// [`Self::point`] skips the trigonometry. Call after the last `parts_mut`.
    pub(crate) fn rotations_mut(&mut self) -> &mut [(f64, f64)] {
        self.rotations_valid = true;
        &mut self.rotations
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
    pub fn parts_mut(&mut self) -> ConfigurationParts<'_> {
        // Whoever writes the pose this way leaves the dyad records stale: forget them.
        self.dyads.clear();
        self.split_mut(false).0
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

    /// The coordinates q alone, for a solver's predictor: the bodies and their cached
    /// rotations stay as they are (still the previous solution, consistently).
    pub(crate) fn coordinates_mut(&mut self) -> &mut [f64] {
        &mut self.q
    }

    /// Sign of det Φ_q at this solution (0 when unknown): it cannot change along a
    /// branch without passing a singular position.
    pub(crate) fn branch_sign(&self) -> f64 {
        self.branch_sign
    }

    /// Identity of the linkage that last solved this configuration (0: unknown).
    pub(crate) fn solver(&self) -> u64 {
        self.solver
    }

    pub(crate) fn set_solver(&mut self, id: u64) {
        self.solver = id;
    }

    /// Identity of the linkage build this configuration belongs to
    /// ([`PlanarLinkage::identity`](crate::PlanarLinkage::identity)): the one whose
    /// [`configuration`](crate::Linkage::configuration) made it or that first solved it;
    /// `None` for one made by [`Configuration::new`] and not yet solved by a linkage
    /// that stamps its configurations.
    pub fn owner(&self) -> Option<u64> {
        (self.owner != 0).then_some(self.owner)
    }

    pub(crate) fn set_owner(&mut self, id: u64) {
        self.owner = id;
    }

    pub(crate) fn set_branch_sign(&mut self, sign: f64) {
        self.branch_sign = sign;
    }

    /// The cached (sin φ, cos φ) of every body, if valid.
    pub(crate) fn rotations(&self) -> Option<&[(f64, f64)]> {
        self.rotations_valid.then_some(&self.rotations[..])
    }

    /// Whether the cached rotations are valid.
    pub(crate) fn rotations_are_valid(&self) -> bool {
        self.rotations_valid
    }

    /// The cached (sin φ, cos φ) of every body, valid or not (see
    /// [`Self::rotations_are_valid`]).
    pub(crate) fn rotations_raw(&self) -> &[(f64, f64)] {
        &self.rotations
    }

    /// Everything a solver writes, in one borrow: bodies, q, q′, q″ and the rotations
    /// (marked valid; fill them all). Call [`Self::mark_solved`] when done.
    pub(crate) fn solver_parts_mut(&mut self) -> (ConfigurationParts<'_>, &mut [(f64, f64)]) {
        self.split_mut(true)
    }

    /// The writable parts and the rotations, which are marked valid or not; the solver
    /// identity is cleared either way.
    fn split_mut(&mut self, rotations_valid: bool) -> (ConfigurationParts<'_>, &mut [(f64, f64)]) {
        self.rotations_valid = rotations_valid;
        self.solver = 0;
        (
            ConfigurationParts {
                bodies: &mut self.bodies,
                q: &mut self.q,
                q_h: &mut self.q_h,
                q_h_prime: &mut self.q_h_prime,
            },
            &mut self.rotations,
        )
    }

    /// The cached (sin φ, cos φ) of body `index`, if valid.
    pub(crate) fn rotation(&self, index: usize) -> Option<(f64, f64)> {
        self.rotations_valid.then(|| self.rotations[index])
    }

    /// The assembly mode of every closed-form dyad of the solving linkage at this
    /// solution, in the order of [`PlanarLinkage::branches`](crate::PlanarLinkage::branches);
    /// empty when the linkage has no dyads or the configuration is unsolved. A mode flips
    /// where the motion passes a change point.
    pub fn assembly_modes(&self) -> impl ExactSizeIterator<Item = Orientation> + '_ {
        let n = if self.solved { self.dyads.len() } else { 0 };
        self.dyads[..n]
            .iter()
            .map(|d| Orientation::from_sign(d.sigma).unwrap_or(Orientation::CounterClockwise))
    }

    /// The dyad records (see [`DyadState`]).
    pub(crate) fn dyads(&self) -> &[DyadState] {
        &self.dyads
    }

    /// The dyad records, to be written by the solver.
    pub(crate) fn dyads_mut(&mut self) -> &mut Vec<DyadState> {
        &mut self.dyads
    }

    /// Records that the configuration now holds the solution at `theta`.
    pub fn mark_solved(&mut self, theta: f64) {
        self.theta = theta;
        self.solved = true;
    }

    /// Forgets the solution (the next solve starts from the linkage's reference pose).
    pub fn invalidate(&mut self) {
        self.solved = false;
    }
}

/// The kinematics of a body by its typed id: `cfg[rocker]` is `cfg.body(rocker.0)`.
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
        &self.bodies[id.0]
    }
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

/// A point fixed in a body: the body's id and the point's local coordinates, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyPoint {
    /// The body.
    pub body: crate::BodyId,
    /// Local coordinates in the body's frame, m.
    pub local: Vec2,
}

impl BodyPoint {
    /// Position (m), h_g (m/rad) and h_g′ (m/rad²) of the point in a solved configuration.
    ///
    /// # Panics
    /// If the configuration belongs to a linkage without this body (a caller's bug).
    pub fn kinematics(&self, cfg: &Configuration) -> PointKinematics {
        cfg.point(self.body, self.local)
    }
}
