#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod error;

pub use error::{Error, Result};
pub mod kinematics;
pub mod linkage;
mod math;
pub mod reference;

pub use kinematics::{BodyKinematics, Configuration, PointKinematics};
pub use linkage::{
    Assembly, BodyId, FourBar, GrashofClass, InputRange, JointId, JointKind, Linkage,
    PlanarBuilder, PlanarLinkage, SliderCrank, SolverOptions, Topology,
};
pub use math::{perp, rotate, Vec2};
