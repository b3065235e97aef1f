//! The quadruped walking machine: the reconstruction of the ancient Chinese wooden horse
//! carriage, design N of the paper, built only from the public API of the core.
//!
//! Four identical eight-bar legs share one crank; frame and carriage are one body; a wheel
//! rolls on the ground. With one support foot pinned to the ground the whole machine is a
//! single-DOF linkage of 28 links, 39 revolute pairs and 1 rolling pair (F = 1). The
//! generalised coordinate θ is the crank angle relative to the frame; forward walking
//! turns the crank clockwise (θ decreasing).
//!
//! Each leg is the walking layer's Jansen-type eight-bar
//! ([`crate::walking::jansen::add_jansen_leg`], [`crate::walking::jansen::JansenDimensions`]);
//! this module adds the wheel, the four legs' phases, the masses, the support changes and
//! the paper's studies. Lengths are in m, angles in rad, times in s, torques in N·m, unless
//! a name says otherwise (`_deg`).
//!
//! # Another machine: design W, or your own
//! Design N ([`LegDimensions::design_n`]) is the only geometry the paper gives. Yan's
//! existing machine, design W, has no published dimensions and the crate does not invent
//! any; the moment you have them, W (or any other parameter set) runs through the same
//! calls as N. The numbers below are placeholders — design N's, written out — for you to
//! replace:
//! ```
//! use linkdyn::quadruped::{
//!     calibrate, kinematic_gait, CrankArrangement, LegDimensions, Machine, MassAssumptions,
//!     WalkOptions,
//! };
//! let mm = 1e-3;
//! let w = LegDimensions {
//!     r1: 27.5 * mm, r2: 9.0 * mm, r3: 40.0 * mm, r4: 25.0 * mm, r5: 40.0 * mm,
//!     r6: 25.0 * mm, r7: 25.0 * mm, r8: 25.0 * mm, r9: 25.0 * mm, r10: 45.0 * mm,
//!     r11: 34.0 * mm, r12: 120.0 * mm, r13: 34.0 * mm,
//!     alpha: 85f64.to_radians(), beta: 90f64.to_radians(),
//! };
//! // Mass data are assumptions too: set W's, or fit carriage mass and cg x with
//! // `calibrate::calibrate` to W's own figures.
//! let machine = Machine::new(w, CrankArrangement::A, MassAssumptions::default())?;
//! let gait = kinematic_gait(&machine, 0.0, 2.0, 1f64.to_radians())?.figures();
//! assert!((gait.advance_per_turn - 0.1102).abs() < 1e-3); // stroke per crank turn, m
//! let walk = machine.walk(&WalkOptions { duration: 0.5, ..Default::default() })?;
//! let (first, last) = (&walk.samples[0], &walk.samples[walk.samples.len() - 1]);
//! assert!(last.crank_axis.x > first.crank_axis.x + 0.01); // it walks forward, m
//! let gamma = calibrate::critical_slope(&machine, calibrate::CYCLE_SAMPLES)?; // rad
//! assert!(gamma.to_degrees() > 0.0);
//! # Ok::<(), linkdyn::Error>(())
//! ```

pub mod calibrate;
mod gait;
mod geometry;
mod machine;
mod orbit;
mod picture;
mod tabulated;
mod walk;

pub use gait::{kinematic_gait, Gait, GaitFigures, GaitSample, GaitSwitch};
pub use geometry::{LegDimensions, LegPose, LegSide};
pub use machine::{
    bodies, CrankArrangement, FramePose, Leg, Machine, MassAssumptions, SupportLinkage,
    PUSHING_FEET_BEARING_FRICTION,
};
pub use orbit::{WalkOrbit, MAX_SETTLING_TURNS};
pub use picture::WalkPicture;
pub use tabulated::{TabulatedWalk, TabulatedWalkSample, WalkTableErrors, WalkTables};
pub use walk::{
    Drive, ImpactLaw, Switch, Walk, WalkIntegrator, WalkOptions, WalkRecord, WalkSample,
    WalkSummary,
};

/// Fitted mass of frame + carriage, kg (see `calibrate`).
pub const DEFAULT_CARRIAGE_MASS: f64 = 0.3887;
/// Fitted x of the frame + carriage centre of gravity in the frame, m (see `calibrate`).
pub const DEFAULT_CARRIAGE_CG_X: f64 = -0.11141;
