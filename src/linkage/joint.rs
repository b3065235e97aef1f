//! Bodies and joints as the solver sees them: the typed ids a user passes, the kinds of
//! pair, and each joint's two sides (a point on a body, moving along a guide for
//! prismatic and rolling pairs) with the world position of a side and its θ-derivatives.

#[cfg(doc)]
use super::PlanarLinkage;
use crate::kinematics::BodyKinematics;
use crate::math::{perp, rotate_sc, Vec2};

/// A body of a [`PlanarLinkage`]: its index (0 is the ground, [`BodyId::GROUND`]) and the
/// builder that made it.
///
/// An id returned by a builder ([`PlanarBuilder::body`](super::PlanarBuilder::body),
/// [`PoseBuilder::body`](super::PoseBuilder::body)) names a body of the linkages that
/// builder builds, and is refused, with [`Error::ForeignId`](crate::Error::ForeignId),
/// where a linkage of another builder or its [`Configuration`](crate::Configuration) is
/// given it. A plain index (`BodyId::new(3)`, or `3` where an `impl Into<BodyId>` is
/// taken) is checked against the body count only. Two ids are equal when their indices are.
#[derive(Debug, Clone, Copy)]
pub struct BodyId {
    index: usize,
    /// Identity of the builder that made it; 0 for a plain index.
    builder: u64,
}

impl BodyId {
    /// The ground (fixed frame), body 0.
    pub const GROUND: BodyId = BodyId::new(0);

    /// The body of index `index`, as a plain index (of no builder in particular).
    pub const fn new(index: usize) -> Self {
        Self { index, builder: 0 }
    }

    /// The body's index in its linkage (0 is the ground).
    pub const fn index(self) -> usize {
        self.index
    }

    pub(crate) const fn of_builder(index: usize, builder: u64) -> Self {
        Self { index, builder }
    }

    /// The identity of the builder that made it (0 for a plain index).
    pub(crate) const fn builder(self) -> u64 {
        self.builder
    }
}

/// A plain body index, as the functions that take a body (`impl Into<BodyId>`:
/// [`Configuration::body`](crate::Configuration::body), [`Torque::new`](crate::Torque::new),
/// …) accept it beside the [`BodyId`] the builder returns.
///
/// # Example
/// ```
/// use linkdyn::{reference, Assembly, BodyId, Linkage};
/// let (pl, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.5)?;
/// let cfg = pl.solve_new(0.5)?;
/// assert_eq!(cfg.body(BodyId::new(3)).angle, cfg.body(3).angle);
/// # Ok::<(), linkdyn::Error>(())
/// ```
impl From<usize> for BodyId {
    fn from(index: usize) -> Self {
        BodyId::new(index)
    }
}

/// A joint (a pair between two bodies) of a [`PlanarLinkage`]: its index and the builder
/// that made it, with the same rules as [`BodyId`]. Two ids are equal when their indices
/// are.
#[derive(Debug, Clone, Copy)]
pub struct JointId {
    index: usize,
    builder: u64,
}

impl JointId {
    /// The joint of index `index`, as a plain index (of no builder in particular).
    pub const fn new(index: usize) -> Self {
        Self { index, builder: 0 }
    }

    /// The joint's index in its linkage.
    pub const fn index(self) -> usize {
        self.index
    }

    pub(crate) const fn of_builder(index: usize, builder: u64) -> Self {
        Self { index, builder }
    }

    /// The identity of the builder that made it (0 for a plain index).
    pub(crate) const fn builder(self) -> u64 {
        self.builder
    }
}

impl From<usize> for JointId {
    fn from(index: usize) -> Self {
        JointId::new(index)
    }
}

/// The ground.
impl Default for BodyId {
    fn default() -> Self {
        BodyId::GROUND
    }
}

/// The index.
impl std::fmt::Display for BodyId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.index)
    }
}

/// The index.
impl std::fmt::Display for JointId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.index)
    }
}

/// The bodies of a linkage, as an id given to it is checked against them: their count
/// (the ground included) and the builder whose ids name them
/// ([`Linkage::bodies`](crate::Linkage::bodies)).
///
/// # Example
/// ```
/// use linkdyn::{BodyId, Linkage, PlanarBuilder, Vec2};
/// let build = || {
///     let mut b = PlanarBuilder::new();
///     let (crank, coupler, rocker) = (b.body("crank", 0.0), b.body("coupler", 0.4), b.body("rocker", 1.3));
///     let input = b.revolute(BodyId::GROUND, Vec2::zeros(), crank, Vec2::zeros());
///     b.revolute(crank, Vec2::new(0.03, 0.0), coupler, Vec2::zeros());
///     b.revolute(coupler, Vec2::new(0.09, 0.0), rocker, Vec2::new(0.07, 0.0));
///     b.revolute(BodyId::GROUND, Vec2::new(0.10, 0.0), rocker, Vec2::zeros());
///     b.input(input, 0.0);
///     (b.build(), rocker)
/// };
/// let (one, rocker) = build();
/// let (other, _) = build();
/// assert_eq!(one?.bodies().check(rocker, "my load")?, 3);
/// assert!(other?.bodies().check(rocker, "my load").is_err()); // another builder's id
/// assert!(one_of_four().check(BodyId::new(4), "my load").is_err()); // no body 4
/// # fn one_of_four() -> linkdyn::Bodies { linkdyn::Bodies::new(4) }
/// # Ok::<(), linkdyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Bodies {
    count: usize,
    builder: u64,
}

impl Bodies {
    /// `count` bodies (the ground included) of no builder in particular: only the index
    /// of an id is checked.
    pub const fn new(count: usize) -> Self {
        Self { count, builder: 0 }
    }

    pub(crate) const fn of_builder(count: usize, builder: u64) -> Self {
        Self { count, builder }
    }

    /// The number of bodies, the ground included.
    pub const fn count(&self) -> usize {
        self.count
    }

    /// The identity of the builder whose ids name these bodies (0: none).
    pub(crate) const fn builder(&self) -> u64 {
        self.builder
    }

    /// The index of body `id`, checked.
    ///
    /// # Errors
    /// [`Error::ForeignId`](crate::Error::ForeignId) for an id made by another builder,
    /// [`Error::UnknownIndex`](crate::Error::UnknownIndex) for an index past the last body;
    /// each naming `item`.
    pub fn check(&self, id: BodyId, item: &str) -> crate::Result<usize> {
        check_builder("body", id.index, id.builder, self.builder, || item.into())?;
        if id.index < self.count {
            Ok(id.index)
        } else {
            Err(crate::Error::UnknownIndex {
                kind: "body",
                index: id.index,
                count: self.count,
                item: item.into(),
            })
        }
    }
}

macro_rules! by_index {
    ($t:ty) => {
        impl PartialEq for $t {
            fn eq(&self, other: &Self) -> bool {
                self.index == other.index
            }
        }
        impl Eq for $t {}
        impl std::hash::Hash for $t {
            fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
                self.index.hash(state);
            }
        }
        impl PartialOrd for $t {
            fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
                Some(self.cmp(other))
            }
        }
        impl Ord for $t {
            fn cmp(&self, other: &Self) -> std::cmp::Ordering {
                self.index.cmp(&other.index)
            }
        }
    };
}
by_index!(BodyId);
by_index!(JointId);

/// Source of builder and linkage identities (0 is "none").
static NEXT_ID: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

/// A new identity, unique in the process.
pub(crate) fn next_id() -> u64 {
    NEXT_ID.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

/// Checks that an id made by builder `id_builder` may name a part of a linkage built by
/// `builder` (either 0: no builder to compare).
pub(crate) fn check_builder(
    kind: &'static str,
    index: usize,
    id_builder: u64,
    builder: u64,
    item: impl FnOnce() -> String,
) -> crate::Result<()> {
    if id_builder == 0 || builder == 0 || id_builder == builder {
        return Ok(());
    }
    Err(crate::Error::ForeignId {
        item: item(),
        kind,
        index,
        builder: id_builder,
        expected: builder,
    })
}

/// The kind of a pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointKind {
    /// Revolute pair: the two points coincide.
    Revolute,
    /// Prismatic pair: the point on body b slides along the line through the point on body a
    /// with direction `direction` (unit, body a's frame); the two bodies keep their relative
    /// angle. `slide` is the displacement, m, along the line.
    Prismatic {
        /// Unit direction of the guide line in body a's frame.
        direction: Vec2,
    },
    /// Rolling without slip of a disc (body b, centre at its point, `radius` m) on a straight
    /// line of body a (through a's point, with unit `direction`; the disc lies on the left
    /// of the direction). The contact sits at `contact_at_zero − radius·(φ_b − φ_a)` along
    /// the line.
    Rolling {
        /// Unit direction of the line in body a's frame.
        direction: Vec2,
        /// Disc radius, m.
        radius: f64,
        /// Position of the contact along the line when φ_b − φ_a = 0, m.
        contact_at_zero: f64,
    },
}

/// A joint as seen from outside: its two bodies and the points on them.
#[derive(Debug, Clone, PartialEq)]
pub struct JointView {
    /// Body a (the guide or line body for prismatic and rolling pairs).
    pub a: usize,
    /// Point on body a, body a's frame, m.
    pub point_a: Vec2,
    /// Body b.
    pub b: usize,
    /// Point on body b, body b's frame, m.
    pub point_b: Vec2,
    /// The kind of pair.
    pub kind: JointKind,
}

/// A linear function of q: c0 + Σ coef·q[index].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Affine {
    pub(super) c0: f64,
    pub(super) terms: [(usize, f64); 2],
    pub(super) len: usize,
}

impl Affine {
    pub(super) const ZERO: Affine = Affine {
        c0: 0.0,
        terms: [(0, 0.0); 2],
        len: 0,
    };
    pub(super) fn eval(&self, q: &[f64]) -> f64 {
        self.terms[..self.len]
            .iter()
            .fold(self.c0, |s, &(i, c)| s + c * q[i])
    }
    pub(super) fn rate(&self, qd: &[f64]) -> f64 {
        self.terms[..self.len]
            .iter()
            .fold(0.0, |s, &(i, c)| s + c * qd[i])
    }
}

/// One side of a joint: a point p0 + λ(q)·w on a body (λ = 0 for fixed points).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Side {
    pub(super) body: usize,
    pub(super) p0: Vec2,
    pub(super) w: Vec2,
    pub(super) lambda: Affine,
}

impl Side {
    pub(super) fn has_lambda(&self) -> bool {
        self.lambda.len > 0
    }
    pub(super) fn local(&self, q: &[f64]) -> Vec2 {
        if self.has_lambda() {
            self.p0 + self.w * self.lambda.eval(q)
        } else {
            self.p0
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub(super) struct Joint {
    pub(super) kind: JointKind,
    pub(super) sides: [Side; 2],
    /// For prismatic pairs, the angle offset δ = φ_b − φ_a and the slide's q index.
    pub(super) prismatic: Option<(f64, usize)>,
}

/// World position of a side point and its first and second θ-derivatives.
pub(super) fn side_point(
    body: &BodyKinematics,
    sd: &Side,
    sc: (f64, f64),
    q: &[f64],
    qh: &[f64],
    qhh: &[f64],
) -> (Vec2, Vec2, Vec2) {
    let arm = rotate_sc(sc, sd.local(q));
    let ap = perp(arm);
    let p = body.origin + arm;
    let mut pd = body.origin_h + ap * body.h;
    let mut pdd = body.origin_h_prime + ap * body.h_prime - arm * (body.h * body.h);
    if sd.has_lambda() {
        let u = rotate_sc(sc, sd.w);
        let (l1, l2) = (sd.lambda.rate(qh), sd.lambda.rate(qhh));
        pd += u * l1;
        pdd += perp(u) * (2.0 * body.h * l1) + u * l2;
    }
    (p, pd, pdd)
}
