//! Grübler–Kutzbach mobility from a topology, without geometry.

use crate::Error;

/// Links and pairs of a planar mechanism, for the mobility count
/// F = 3(N − 1) − 2J₁ − J₂.
///
/// N counts the ground; J₁ counts one-DOF pairs (revolute, prismatic, rolling without
/// slip), a multiple joint of k bodies counting as k − 1 pairs; J₂ counts two-DOF pairs
/// (cam or rolling-with-slip contacts).
///
/// # Example: the paper's walking machine, equation (1)
/// ```
/// use linkdyn::Topology;
/// // 28 links; 39 revolute pairs and 1 rolling pair.
/// let t = Topology::new(28, 39 + 1, 0);
/// assert_eq!(t.mobility(), 1);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Topology {
    /// Number of links N, the ground included.
    pub links: usize,
    /// Number of one-DOF pairs J₁.
    pub lower_pairs: usize,
    /// Number of two-DOF pairs J₂.
    pub higher_pairs: usize,
}

impl Topology {
    /// A topology with `links` links, `lower_pairs` one-DOF and `higher_pairs` two-DOF pairs.
    pub fn new(links: usize, lower_pairs: usize, higher_pairs: usize) -> Self {
        Self {
            links,
            lower_pairs,
            higher_pairs,
        }
    }

    /// Adds a multiple joint of `k` bodies (k − 1 one-DOF pairs); `k < 2` adds nothing.
    pub fn with_multiple_joint(mut self, k: usize) -> Self {
        self.lower_pairs += k.saturating_sub(1);
        self
    }

    /// Adds `n` one-DOF pairs.
    pub fn with_pairs(mut self, n: usize) -> Self {
        self.lower_pairs += n;
        self
    }

    /// Adds `n` links.
    pub fn with_links(mut self, n: usize) -> Self {
        self.links += n;
        self
    }

    /// The degrees of freedom F = 3(N − 1) − 2J₁ − J₂ (negative for an over-constrained
    /// count).
    pub fn mobility(&self) -> i64 {
        3 * (self.links as i64 - 1) - 2 * self.lower_pairs as i64 - self.higher_pairs as i64
    }

    /// Number of independent loops L = J − N + 1 of a connected topology.
    pub fn loops(&self) -> i64 {
        (self.lower_pairs + self.higher_pairs) as i64 - self.links as i64 + 1
    }

    /// `Ok(())` when F = 1, otherwise [`Error::Mobility`] with the counts.
    ///
    /// # Errors
    /// [`Error::Mobility`] when F ≠ 1.
    pub fn check_single_dof(&self) -> crate::Result<()> {
        if self.mobility() == 1 {
            Ok(())
        } else {
            Err(self.mobility_error())
        }
    }

    pub(crate) fn mobility_error(&self) -> Error {
        Error::Mobility {
            mobility: self.mobility(),
            links: self.links,
            lower_pairs: self.lower_pairs,
            higher_pairs: self.higher_pairs,
        }
    }
}
