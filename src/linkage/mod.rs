//! Mechanisms: the [`Linkage`] trait, the generic [`PlanarLinkage`], closed-form
//! reference mechanisms, mobility and Grashof classification, input intervals.

mod builder;
mod closed_form;
mod dyad;
mod four_bar;
mod graph;
mod ids;
mod joint;
mod mobility;
mod motion;
mod options;
mod planar;
mod pose;
mod range;
mod slider_crank;
mod workspace;

pub use builder::PlanarBuilder;
pub use closed_form::DyadKind;
pub use dyad::{BranchSource, DyadBranch};
pub use four_bar::{Assembly, FourBar, GrashofClass, InputRange};
pub(crate) use ids::check_builder;
pub use ids::{Bodies, BodyId, JointId};
pub use joint::{JointKind, JointView};
pub use mobility::Topology;
pub use options::{ChangePoints, SolveMethod, SolverOptions};
pub use planar::PlanarLinkage;
pub use pose::{PoseBuilder, PoseJoint};
pub use range::InputInterval;
pub use slider_crank::SliderCrank;

use crate::kinematics::Configuration;
use crate::Result;

/// A single-degree-of-freedom planar mechanism: one input θ, bodies with poses that follow
/// from θ by loop closure, and their kinematic coefficients.
///
/// Body 0 is the ground (the fixed frame). Implementors provide the body list, the number
/// of dependent coordinates and [`solve`](Linkage::solve); everything else is provided.
///
/// # Example
/// ```
/// use linkdyn::{FourBar, Assembly, Linkage};
/// let fb = FourBar::new(0.1, 0.03, 0.09, 0.07, Assembly::Open)?;
/// let cfg = fb.solve_new(0.5)?;
/// println!("rocker h = {}", cfg.body(3).h);
/// # Ok::<(), linkdyn::Error>(())
/// ```
pub trait Linkage {
    /// Number of bodies, the ground (index 0) included.
    fn body_count(&self) -> usize;

    /// Name of body `index`.
    ///
    /// # Panics
    /// If `index ≥ body_count()`.
    fn body_name(&self, index: usize) -> &str;

    /// Length of the dependent-coordinate vector q kept in a [`Configuration`].
    fn coordinate_count(&self) -> usize;

    /// The bodies, as the ids given to this linkage (by a load, say) are checked against
    /// them. Default: [`body_count`](Linkage::body_count) bodies of no builder in
    /// particular; a [`PlanarLinkage`] also refuses the ids of another builder's bodies.
    fn bodies(&self) -> Bodies {
        Bodies::new(self.body_count())
    }

    /// Solves the positions at input `theta` (rad for a crank, m for a slider) and the
    /// kinematic coefficients, starting from the solution already in `config` if it holds
    /// one (so the assembly branch stays continuous), otherwise from the linkage's
    /// reference assembly.
    ///
    /// # Errors
    /// [`Error::ClosureFailed`](crate::Error::ClosureFailed) when the loops cannot close
    /// (an implementor that knows its input range, [`PlanarLinkage`], reports one beyond
    /// it as [`Error::OutOfRange`](crate::Error::OutOfRange) with the nearest limit),
    /// [`Error::Singular`](crate::Error::Singular) at a dead point,
    /// [`Error::BranchJump`](crate::Error::BranchJump) when continuity is lost,
    /// [`Error::InvalidParameter`](crate::Error::InvalidParameter) for a non-finite θ.
    fn solve(&self, theta: f64, config: &mut Configuration) -> Result<()>;

    /// Whether successive solves into one configuration report every body angle
    /// continuously (unwrapped: a body that has turned n times reads 2πn more), so that
    /// work computed from angle differences ([`Load::work`](crate::Load::work)) is exact.
    /// Default `false`; a simulation then integrates every load's power instead.
    fn unwrapped_angles(&self) -> bool {
        false
    }

    /// An empty (unsolved) configuration sized for this linkage.
    fn configuration(&self) -> Configuration {
        Configuration::new(self.body_count(), self.coordinate_count())
    }

    /// Solves at `theta` into a new configuration.
    ///
    /// # Errors
    /// As [`solve`](Linkage::solve).
    fn solve_new(&self, theta: f64) -> Result<Configuration> {
        let mut c = self.configuration();
        self.solve(theta, &mut c)?;
        Ok(c)
    }

    /// The joints, for drawing and force analysis; empty where the implementor has none to
    /// show.
    fn joints(&self) -> Vec<JointView> {
        Vec::new()
    }

    /// Index into [`joints`](Linkage::joints) of the input pair (θ = φ_b − φ_a of a
    /// revolute pair, or the slide of a prismatic pair), where a drive acts by default;
    /// `None` where the implementor does not show its joints.
    fn input_joint(&self) -> Option<JointId> {
        None
    }
}

impl<L: Linkage + ?Sized> Linkage for &L {
    fn body_count(&self) -> usize {
        (**self).body_count()
    }
    fn body_name(&self, index: usize) -> &str {
        (**self).body_name(index)
    }
    fn coordinate_count(&self) -> usize {
        (**self).coordinate_count()
    }
    fn bodies(&self) -> Bodies {
        (**self).bodies()
    }
    fn configuration(&self) -> Configuration {
        (**self).configuration()
    }
    fn solve(&self, theta: f64, config: &mut Configuration) -> Result<()> {
        (**self).solve(theta, config)
    }
    fn unwrapped_angles(&self) -> bool {
        (**self).unwrapped_angles()
    }
    fn joints(&self) -> Vec<JointView> {
        (**self).joints()
    }
    fn input_joint(&self) -> Option<JointId> {
        (**self).input_joint()
    }
}
