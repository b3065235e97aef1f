//! The quadruped walking machine: the reconstruction of the ancient Chinese wooden horse
//! carriage, design N of the paper, built only from the public API of the core.
//!
//! Four identical eight-bar legs share one crank; frame and carriage are one body; a wheel
//! rolls on the ground. With one support foot pinned to the ground the whole machine is a
//! single-DOF linkage of 28 links, 39 revolute pairs and 1 rolling pair (F = 1). The
//! generalised coordinate θ is the crank angle relative to the frame; forward walking
//! turns the crank clockwise (θ decreasing).

pub mod calibrate;
mod gait;
mod geometry;
mod machine;
mod picture;
mod tabulated;
mod walk;

pub use gait::{kinematic_gait, Gait, GaitFigures, GaitSample, GaitSwitch};
pub use geometry::{LegDimensions, LegPose, LegSide};
pub use machine::{
    bodies, CrankArrangement, FramePose, Leg, Machine, MassAssumptions, SupportLinkage,
};
pub use picture::WalkPicture;
pub use tabulated::{TabulatedWalk, TabulatedWalkSample, WalkTableErrors, WalkTables};
pub use walk::{Drive, ImpactLaw, Switch, Walk, WalkOptions, WalkRecord, WalkSample, WalkSummary};

/// Fitted mass of frame + carriage, kg (see `calibrate`).
pub const DEFAULT_CARRIAGE_MASS: f64 = 0.3815;
/// Fitted x of the frame + carriage centre of gravity in the frame, m (see `calibrate`).
pub const DEFAULT_CARRIAGE_CG_X: f64 = -0.11147;
