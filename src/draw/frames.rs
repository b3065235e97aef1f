//! Sequences of frames from a linkage: a full crank turn, or a simulated trajectory
//! resampled for real-time playback.

use super::Frame;
use crate::error::{finite, Error};
use crate::linkage::Linkage;
use crate::Result;
use std::f64::consts::TAU;

/// `frames` frames of one full turn of the input from `theta0` (rad), evenly spaced and
/// without the closing frame at θ₀ + 2π (so a looping discrete animation does not repeat
/// a picture). Each solve starts from the previous one, so the assembly branch is kept.
///
/// # Errors
/// [`Error::InvalidParameter`] for no frames or a non-finite `theta0`; the linkage's
/// errors where it cannot turn fully (a crank-rocker's rocker input, a dead point).
///
/// # Example
/// ```
/// use linkdyn::{draw, reference, Assembly};
/// let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0)?;
/// let frames = draw::crank_turn(&fb, 0.0, 36)?;
/// assert_eq!(frames.len(), 36);
/// # Ok::<(), linkdyn::Error>(())
/// ```
pub fn crank_turn<L: Linkage + ?Sized>(
    linkage: &L,
    theta0: f64,
    frames: usize,
) -> Result<Vec<Frame>> {
    finite(|| "crank_turn: theta0".into(), theta0)?;
    if frames == 0 {
        return Err(Error::InvalidParameter {
            item: "crank_turn: frames".into(),
            value: 0.0,
            reason: "needs at least one frame",
        });
    }
    let mut cfg = linkage.configuration();
    (0..frames)
        .map(|k| {
            linkage.solve(theta0 + TAU * k as f64 / frames as f64, &mut cfg)?;
            Ok(Frame::of(&cfg))
        })
        .collect()
}

/// `frames` frames of a simulated trajectory `samples` of (t s, θ), at the evenly spaced
/// times t₀ + k·T/`frames` (k = 0 … frames − 1, T the span of the samples), θ linearly
/// interpolated between samples. Played with a duration of T in
/// [`Interpolation::Discrete`](super::Interpolation::Discrete) mode, frame k is on screen
/// from its own time on: the motion runs in real time.
///
/// # Errors
/// [`Error::InvalidParameter`] for no frames, fewer than two samples, a non-finite sample
/// or times that decrease; the linkage's errors.
pub fn trajectory_frames<L: Linkage + ?Sized>(
    linkage: &L,
    samples: &[(f64, f64)],
    frames: usize,
) -> Result<Vec<Frame>> {
    if frames == 0 || samples.len() < 2 {
        return Err(Error::InvalidParameter {
            item: "trajectory_frames: frames and samples".into(),
            value: frames.min(samples.len()) as f64,
            reason: "needs at least one frame and two samples",
        });
    }
    for (k, &(t, th)) in samples.iter().enumerate() {
        finite(|| format!("trajectory sample {k}: t"), t)?;
        finite(|| format!("trajectory sample {k}: θ"), th)?;
        if k > 0 && t < samples[k - 1].0 {
            return Err(Error::InvalidParameter {
                item: format!("trajectory sample {k}: t"),
                value: t,
                reason: "times must not decrease",
            });
        }
    }
    let (t0, t1) = (samples[0].0, samples[samples.len() - 1].0);
    let mut cfg = linkage.configuration();
    let mut j = 0;
    (0..frames)
        .map(|k| {
            let t = t0 + (t1 - t0) * k as f64 / frames as f64;
            while j + 2 < samples.len() && samples[j + 1].0 <= t {
                j += 1;
            }
            let ((ta, a), (tb, b)) = (samples[j], samples[j + 1]);
            let theta = if tb > ta {
                a + (b - a) * (t - ta) / (tb - ta)
            } else {
                b
            };
            linkage.solve(theta, &mut cfg)?;
            Ok(Frame::of(&cfg))
        })
        .collect()
}
