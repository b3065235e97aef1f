#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
#![forbid(unsafe_code)]
// `!(x > 0.0)` is how this crate sends NaN down the error path; keep it.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod error;
pub mod integrate;

pub use error::{Error, JointLabel, Result};
pub mod draw;
pub mod eom;
pub mod forces;
pub mod kinematics;
pub mod linkage;
mod math;
#[cfg(feature = "serde")]
pub mod model;
#[cfg(feature = "optimise")]
pub mod optimise;
pub mod plot;
#[cfg(feature = "quadruped")]
pub mod quadruped;
pub mod reference;
pub mod simulate;
pub mod survey;
pub mod sweep;
pub mod walking;

pub use eom::{
    cross_inertia, impact_speed, GeneralisedEom, Gravity, Load, LoadContext, MassProperties,
    PointForce, SpringDamper, Terms, Torque, TorqueLaw, TorsionSpringDamper, Wrench,
};
pub use forces::{ForceAnalysis, Reactions};
pub use kinematics::{
    BodyKinematics, BodyPoint, Branch, Configuration, Orientation, PointKinematics,
};
pub use linkage::{
    Assembly, Bodies, BodyId, BranchSource, ChangePoints, DyadBranch, DyadKind, FourBar,
    GrashofClass, InputInterval, InputRange, JointId, JointKind, Linkage, PlanarBuilder,
    PlanarLinkage, PoseBuilder, PoseJoint, SliderCrank, SolveMethod, SolverOptions, Topology,
};
pub use math::{length, perp, rotate, Vec2};
