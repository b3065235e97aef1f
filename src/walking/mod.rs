//! The walking layer (DESIGN §1): single-DOF planar linkages with feet, above
//! [`simulate`](crate::simulate), which knows nothing of legs. A [`Walker`] names its feet
//! (points of bodies), its frame, an optional wheel rolling on the ground line, and the
//! linkage standing on each foot; [`walk`] and [`walk_with`] run it on a [`Ground`] line
//! with a slope as a run in phases ([`WalkPhases`]): touch-down events, the impact law,
//! the unilateral-contact rules of a landing (two feet down together, a landing cascade)
//! and per sample the ground forces on the support foot and the wheel. The Jansen-type
//! eight-bar leg ([`jansen`]) is here too: the wooden horse
//! ([`quadruped`](crate::quadruped), with the `quadruped` feature) and the Strandbeest
//! example build their legs with it.

mod contact;
pub mod jansen;
mod orbit;
mod run;
mod stance;
mod tables;
mod walker;

pub use contact::{
    ground_forces, landing, undoes, GroundForces, ImpactLaw, Landing, Wheel, CHATTER_WINDOW,
};
pub use orbit::{periodic_orbit_with, settling_time, WalkOrbit};
pub use run::{
    walk, walk_with, Record, Switch, Walk, WalkPhases, WalkSample, WalkSettings, WalkSummary,
};
pub use stance::{stance, FramePose};
pub use tables::{TabulatedWalk, TabulatedWalkSample, WalkTableErrors, WalkTables};
pub use walker::{Foot, Ground, Walker};
