//! The branch a configuration lies on: the assembly mode of every closed-form dyad and
//! the sign of every Newton cluster's constraint Jacobian, as data.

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
/// The branch a solved configuration lies on, as data: the assembly mode of every
/// closed-form dyad of the solving linkage (in the order of
/// [`PlanarLinkage::branches`](crate::PlanarLinkage::branches)) and, for a linkage solved
/// by Newton's method on its loop equations, the sign of det Φ_q at the solution (which
/// cannot change along a branch without passing a singular position).
///
/// # Example
/// ```
/// use linkdyn::{reference, Assembly, Linkage, Orientation};
/// let (pl, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.5)?;
/// let cfg = pl.solve_new(0.5)?;
/// let modes: Vec<Orientation> = cfg.branch().modes().collect();
/// assert_eq!(modes.len(), pl.branches().len());
/// let again = pl.solve_new(0.5)?; // the same assembly, solved again
/// assert_eq!(again.branch(), cfg.branch());
/// # Ok::<(), linkdyn::Error>(())
/// ```
#[derive(Debug, Default, PartialEq)]
pub struct Branch {
    /// Per closed-form dyad: its mode, margin and the change point it straddles.
    pub(crate) dyads: Vec<DyadState>,
    /// Sign of det Φ_q where Newton's method found the solution, else 0.
    pub(crate) jacobian_sign: f64,
}

impl Clone for Branch {
    fn clone(&self) -> Self {
        Self {
            dyads: self.dyads.clone(),
            jacobian_sign: self.jacobian_sign,
        }
    }

    /// Copies into the existing buffer: no allocation when the sizes match.
    fn clone_from(&mut self, source: &Self) {
        self.dyads.clone_from(&source.dyads);
        self.jacobian_sign = source.jacobian_sign;
    }
}

impl Branch {
    /// The assembly mode of every closed-form dyad, in the order of
    /// [`PlanarLinkage::branches`](crate::PlanarLinkage::branches); empty when the
    /// linkage has no dyads or the branch is unknown.
    pub fn modes(&self) -> impl ExactSizeIterator<Item = Orientation> + '_ {
        self.dyads
            .iter()
            .map(|d| Orientation::from_sign(d.sigma).unwrap_or(Orientation::CounterClockwise))
    }

    /// The orientation of the loop equations where Newton's method solved them: the sign
    /// of det Φ_q at the solution as an orientation; `None` when no Newton solve found
    /// this pose (a closed-form linkage, or a pose written by hand).
    pub fn jacobian_orientation(&self) -> Option<Orientation> {
        Orientation::from_sign(self.jacobian_sign)
    }

    /// Forgets the branch (a pose whose branch no solver has recorded).
    pub(crate) fn forget(&mut self) {
        self.dyads.clear();
        self.jacobian_sign = 0.0;
    }
}
