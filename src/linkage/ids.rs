//! Typed ids of a linkage's bodies and joints, which know the builder that made them, and
//! the identities builders and linkages are told apart by.

#[cfg(doc)]
use super::PlanarLinkage;

/// An id type: an index and the identity of the builder that made it; equal, ordered and
/// hashed by the index alone.
macro_rules! typed_id {
    ($(#[$doc:meta])* $name:ident, $kind:literal) => {
        $(#[$doc])*
        #[derive(Debug, Clone, Copy)]
        pub struct $name {
            index: usize,
            /// Identity of the builder that made it; 0 for a plain index.
            builder: u64,
        }

        impl $name {
            #[doc = concat!("The ", $kind, " of index `index`, as a plain index (of no builder in particular).")]
            pub const fn new(index: usize) -> Self {
                Self { index, builder: 0 }
            }

            #[doc = concat!("The ", $kind, "'s index in its linkage.")]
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

        impl PartialEq for $name {
            fn eq(&self, other: &Self) -> bool {
                self.index == other.index
            }
        }

        impl Eq for $name {}

        impl std::hash::Hash for $name {
            fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
                self.index.hash(state);
            }
        }

        impl PartialOrd for $name {
            fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
                Some(self.cmp(other))
            }
        }

        impl Ord for $name {
            fn cmp(&self, other: &Self) -> std::cmp::Ordering {
                self.index.cmp(&other.index)
            }
        }

        /// The index.
        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "{}", self.index)
            }
        }

        impl From<usize> for $name {
            fn from(index: usize) -> Self {
                Self::new(index)
            }
        }
    };
}

typed_id!(
    /// A body of a [`PlanarLinkage`]: its index (0 is the ground, [`BodyId::GROUND`]) and the
    /// builder that made it.
    ///
    /// An id returned by a builder ([`PlanarBuilder::body`](super::PlanarBuilder::body),
    /// [`PoseBuilder::body`](super::PoseBuilder::body)) names a body of the linkages that
    /// builder builds, and is refused, with [`Error::ForeignId`](crate::Error::ForeignId),
    /// where a linkage of another builder or its [`Configuration`](crate::Configuration) is
    /// given it. A plain index (`BodyId::new(3)`, or `3` where an `impl Into<BodyId>` is
    /// taken) is checked against the body count only. Two ids are equal when their indices are.
    ///
    /// A plain index converts: the functions that take a body (`impl Into<BodyId>`:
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
    BodyId,
    "body"
);

typed_id!(
    /// A joint (a pair between two bodies) of a [`PlanarLinkage`]: its index and the builder
    /// that made it, with the same rules as [`BodyId`]. Two ids are equal when their indices
    /// are.
    JointId,
    "joint"
);

impl BodyId {
    /// The ground (fixed frame), body 0.
    pub const GROUND: BodyId = BodyId::new(0);
}

/// The ground.
impl Default for BodyId {
    fn default() -> Self {
        BodyId::GROUND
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
/// assert!(linkdyn::Bodies::new(4).check(BodyId::new(4), "my load").is_err()); // no body 4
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
