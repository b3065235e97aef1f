//! What the walking layer needs of a machine: its feet, its frame, an optional wheel, the
//! single-DOF linkage standing on each foot and that linkage's equation of motion.

use crate::eom::{GeneralisedEom, Gravity};
use crate::kinematics::BodyPoint;
use crate::kinematics::Configuration;
use crate::linkage::{BodyId, Linkage, PlanarLinkage};
use crate::walking::Wheel;
use crate::{Error, Result};

/// A foot: a named point of a body that can stand on the ground line.
#[derive(Debug, Clone, PartialEq)]
pub struct Foot {
    /// Its name in records and errors.
    pub name: String,
    /// The body and the point's coordinates in it, m.
    pub point: BodyPoint,
}

/// The ground line and gravity. The ground frame's x axis runs along the line, downhill
/// for a slope γ > 0, so gravity is g⃗ = g·(sin γ, −cos γ) in it ([`Gravity::on_slope`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ground {
    /// Slope γ, rad, downhill positive. Default 0.
    pub slope: f64,
    /// Gravity g, m/s², finite and ≥ 0. Default 9.81.
    pub gravity: f64,
}

impl Default for Ground {
    fn default() -> Self {
        Self {
            slope: 0.0,
            gravity: 9.81,
        }
    }
}

impl Ground {
    /// Gravity on this ground as a load.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a negative or non-finite g or a non-finite γ.
    pub fn load(&self) -> Result<Gravity> {
        Gravity::on_slope(self.gravity, self.slope)
    }
}

/// A single-DOF planar walking machine as the walking layer sees it: feet that take turns
/// to stand on the ground line (a foot standing is a revolute pair with the ground), a
/// frame whose motion the walk reports, optionally a wheel rolling on the line, and for
/// each support foot the linkage that stands on it and its equation of motion.
///
/// Four methods are required; the support rule at the start ([`Walker::first_support`])
/// is provided and may be replaced by a closed form.
///
/// The ground frame of every support linkage is the ground line's (x along it, y up from
/// it): a foot stands where its y is 0, a swinging foot touches down where its y falls
/// through 0.
pub trait Walker {
    /// The feet, in the order support indices refer to.
    fn feet(&self) -> &[Foot];

    /// The body whose origin's motion and angle the walk reports (the frame).
    fn frame(&self) -> BodyId;

    /// The wheel rolling on the ground line, with the torque a drive puts on its shaft;
    /// `None` without one. Default `None`.
    fn wheel(&self) -> Option<Wheel> {
        None
    }

    /// The linkage with foot `support` pinned to the ground at x = `foot_x` (m), assembled
    /// at input θ (rad). `from` is the pose of the linkage it replaces at a touch-down (the
    /// same θ; the new foot stands where that pose puts it), `None` at the start; a walker
    /// takes from it what the input does not fix (a wheel's angle). Every linkage it
    /// returns has the same bodies in the same order, so that the feet, the frame and the
    /// loads name them all: build each from a clone of one
    /// [`PlanarBuilder`](crate::PlanarBuilder) (whose ids then name the bodies of every
    /// build), or name the bodies by plain index ([`BodyId::new`]).
    ///
    /// # Errors
    /// [`Error::ClosureFailed`] when the machine cannot stand on that foot at θ; the
    /// builder's and solver's errors.
    fn stand(
        &self,
        support: usize,
        theta: f64,
        foot_x: f64,
        from: Option<&Configuration>,
    ) -> Result<PlanarLinkage>;

    /// The equation of motion on a support linkage: masses and the machine's own loads
    /// (a drive, friction). The walking layer adds gravity on its ground line last.
    ///
    /// # Errors
    /// Those of [`GeneralisedEom::new`] and the loads'.
    fn eom(&self, linkage: PlanarLinkage) -> Result<GeneralisedEom<PlanarLinkage>>;

    /// The foot that stands at input θ (rad) when the walk starts: of the feet the machine
    /// can stand on at θ, the one that leaves the others highest above the ground line
    /// (the largest lowest clearance of the others). Default: each foot stood on at θ by
    /// [`Walker::stand`] and the others' heights compared.
    ///
    /// # Errors
    /// [`Error::ClosureFailed`] when the machine stands on no foot at θ; the others of
    /// [`Walker::stand`].
    fn first_support(&self, theta: f64) -> Result<usize> {
        let feet = self.feet();
        let mut best: Option<(usize, f64)> = None;
        let mut refused = None;
        for s in 0..feet.len() {
            let pose = match self
                .stand(s, theta, 0.0, None)
                .and_then(|l| l.solve_new(theta))
            {
                Ok(p) => p,
                Err(e @ Error::ClosureFailed { .. }) => {
                    refused = Some(e);
                    continue;
                }
                Err(e) => return Err(e),
            };
            let lowest = feet
                .iter()
                .enumerate()
                .filter(|&(k, _)| k != s)
                .map(|(_, f)| f.point.kinematics(&pose).position.y)
                .fold(f64::INFINITY, f64::min);
            if best.is_none_or(|(_, b)| lowest > b) {
                best = Some((s, lowest));
            }
        }
        match (best, refused) {
            (Some((s, _)), _) => Ok(s),
            (None, Some(e)) => Err(e),
            (None, None) => Err(Error::InvalidParameter {
                item: "walker: feet".into(),
                value: 0.0,
                reason: "a walker needs at least one foot",
            }),
        }
    }
}
