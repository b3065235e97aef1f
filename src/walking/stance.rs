//! Where a walker's frame stands: on a foot and a wheel, both on the ground line.

use crate::error::finite;
use crate::math::{rotate, Vec2};
use crate::{Error, Result};
use std::f64::consts::PI;

/// Pose of a walker's frame in the ground frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FramePose {
    /// World position of the frame's origin, m.
    pub origin: Vec2,
    /// Pitch angle of the frame to the ground line, rad (counter-clockwise positive).
    pub pitch: f64,
}

impl FramePose {
    /// World position of a frame point `p` (frame coordinates, m), m.
    pub fn world(&self, p: Vec2) -> Vec2 {
        self.origin + rotate(self.pitch, p)
    }
}

/// The frame's pose with a foot at `foot` (frame coordinates, m) standing on the ground
/// line at x = `foot_x` (m) and a wheel of `radius` (m) on an axle at `axle` (frame
/// coordinates, m) touching the line from above: the pitch ψ makes R(ψ)(axle − foot) as
/// high as the radius, |d|·sin(ψ + atan2(d_y, d_x)) = r with d = axle − foot, of its two
/// roots the one nearer level (ψ wrapped into (−π, π]). `theta` is the walker's input
/// (rad) the pose is for, named in the error.
///
/// # Errors
/// [`Error::InvalidParameter`] for a non-finite `foot_x`; [`Error::ClosureFailed`] when
/// the foot is within a wheel radius of the axle (the wheel cannot reach the ground).
///
/// # Example
/// ```
/// use linkdyn::walking::stance;
/// use linkdyn::Vec2;
/// // A foot 0.1 m below the origin, a wheel of 0.05 m on an axle 0.05 m below it: level.
/// let pose = stance(Vec2::new(0.0, -0.1), Vec2::new(-0.3, -0.05), 0.05, 2.0, 0.0)?;
/// assert!(pose.pitch.abs() < 1e-15 && (pose.origin - Vec2::new(2.0, 0.1)).norm() < 1e-15);
/// # Ok::<(), linkdyn::Error>(())
/// ```
pub fn stance(foot: Vec2, axle: Vec2, radius: f64, foot_x: f64, theta: f64) -> Result<FramePose> {
    finite(|| "frame pose: support foot x".into(), foot_x)?;
    let d = axle - foot;
    let s = radius / d.norm();
    if !(s.abs() <= 1.0) {
        return Err(Error::ClosureFailed {
            theta,
            loop_index: 0,
            residual: d.norm() - radius,
            iterations: 0,
            joints: Vec::new(),
        });
    }
    let phase = d.y.atan2(d.x);
    let mut pitch = s.asin() - phase;
    let alt = PI - s.asin() - phase;
    let wrap = |a: f64| (a + PI).rem_euclid(2.0 * PI) - PI;
    if wrap(alt).abs() < wrap(pitch).abs() {
        pitch = alt;
    }
    let pitch = wrap(pitch);
    let origin = Vec2::new(foot_x, 0.0) - rotate(pitch, foot);
    Ok(FramePose { origin, pitch })
}
