//! The kinematic gait: walking by geometry alone (no dynamics), for the paper's
//! kinematic figures and for design sweeps.

use crate::error::{finite, non_negative, positive, Error};
use crate::math::Vec2;
use crate::quadruped::{Leg, Machine};
use crate::Result;
use std::f64::consts::PI;

/// Most steps one gait may take.
const MAX_STEPS: f64 = 1e7;

/// A support change found by geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitSwitch {
    /// Crank angle relative to the frame at touch-down, rad.
    pub theta: f64,
    /// Crank turn since the start, −θ + θ₀, rad.
    pub turn: f64,
    /// The foot that was supporting.
    pub from: Leg,
    /// The foot that touches down.
    pub to: Leg,
    /// Where the new foot touches down, m.
    pub foot_x: f64,
}

/// One sample of the kinematic gait.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitSample {
    /// Crank angle relative to the frame, rad.
    pub theta: f64,
    /// The support foot.
    pub support: Leg,
    /// World position of the crank axis A, m.
    pub crank_axis: Vec2,
    /// Frame pitch, rad.
    pub pitch: f64,
    /// World positions of the four feet (LF, LR, RF, RR), m.
    pub feet: [Vec2; 4],
}

/// The kinematic gait over some crank turns.
#[derive(Debug, Clone, PartialEq)]
pub struct Gait {
    /// Samples, θ decreasing.
    pub samples: Vec<GaitSample>,
    /// Support changes.
    pub switches: Vec<GaitSwitch>,
}

/// Walks `turns` crank turns forward (θ decreasing from `theta0`, rad) in steps of `step`
/// rad, switching support whenever a swinging foot reaches the ground (located by
/// bisection to 1e-12 rad, or to the spacing of f64 at θ where that is coarser).
///
/// # Errors
/// [`crate::Error::InvalidParameter`] for a non-finite `theta0`, `turns` that are negative
/// or not finite, a `step` that is not finite and positive, or more than 10⁷ steps; the
/// geometry's errors where a leg cannot assemble.
///
/// # Example
/// ```
/// use linkdyn::quadruped::{kinematic_gait, CrankArrangement, LegDimensions, Machine, MassAssumptions};
/// let m = Machine::new(LegDimensions::design_n(), CrankArrangement::A, MassAssumptions::default())?;
/// let gait = kinematic_gait(&m, 0.0, 1.0, 1f64.to_radians())?;
/// assert_eq!(gait.switches.len(), 4); // LF → LR → RF → RR → LF in one crank turn
/// assert!(kinematic_gait(&m, 0.0, 1.0, 0.0).is_err());
/// # Ok::<(), linkdyn::Error>(())
/// ```
pub fn kinematic_gait(machine: &Machine, theta0: f64, turns: f64, step: f64) -> Result<Gait> {
    finite(|| "kinematic gait: θ0".into(), theta0)?;
    non_negative(|| "kinematic gait: turns".into(), turns)?;
    positive(|| "kinematic gait: step".into(), step)?;
    if turns * 2.0 * PI / step > MAX_STEPS {
        return Err(Error::InvalidParameter {
            item: "kinematic gait: step".into(),
            value: step,
            reason: "takes more than 10⁷ steps over the turns; raise the step",
        });
    }
    let mut support = machine.support_leg(theta0)?;
    let pose0 = machine.frame_pose(support, theta0, 0.0)?;
    let start_foot = pose0.world(machine.leg_pose(support, theta0)?.foot).x;
    let mut foot_x = start_foot;
    let n = (turns * 2.0 * PI / step).ceil() as usize;
    let mut samples = Vec::with_capacity(n + 1);
    let mut switches = Vec::new();
    // Four leg poses per sample: the support foot's serves the frame pose too.
    let poser = machine.leg_poser();
    let sample = |support: Leg, foot_x: f64, th: f64| -> Result<GaitSample> {
        let local = machine.feet_with(&poser, th)?;
        let pose = machine.frame_pose_on(local[support.index()], th, foot_x)?;
        Ok(GaitSample {
            theta: th,
            support,
            crank_axis: pose.origin,
            pitch: pose.pitch,
            feet: local.map(|f| pose.world(f)),
        })
    };
    // One foot's height with `support` on the ground: two leg poses, not five.
    let height = |support: Leg, foot_x: f64, th: f64, leg: Leg| -> Result<f64> {
        let support_foot = machine.foot_with(&poser, support, th)?;
        let pose = machine.frame_pose_on(support_foot, th, foot_x)?;
        Ok(pose.world(machine.foot_with(&poser, leg, th)?).y)
    };
    let mut prev = sample(support, foot_x, theta0)?;
    samples.push(prev);
    let mut th = theta0;
    let end = theta0 - turns * 2.0 * PI;
    while th > end {
        let next_th = (th - step).max(end);
        let cur = sample(support, foot_x, next_th)?;
        // The first swinging foot to cross the ground, by bisection.
        let mut hit: Option<(f64, Leg)> = None;
        for leg in Leg::ALL {
            if leg == support {
                continue;
            }
            let (h0, h1) = (prev.feet[leg.index()].y, cur.feet[leg.index()].y);
            if h0 > 0.0 && h1 <= 0.0 {
                let (mut a, mut b) = (th, next_th);
                while (a - b).abs() > 1e-12 {
                    let m = 0.5 * (a + b);
                    if m == a || m == b {
                        break;
                    }
                    if height(support, foot_x, m, leg)? > 0.0 {
                        a = m;
                    } else {
                        b = m;
                    }
                }
                if hit.is_none_or(|(t, _)| b > t) {
                    hit = Some((b, leg));
                }
            }
        }
        if let Some((t, leg)) = hit {
            let at = sample(support, foot_x, t)?;
            let x = at.feet[leg.index()].x;
            switches.push(GaitSwitch {
                theta: t,
                turn: theta0 - t,
                from: support,
                to: leg,
                foot_x: x,
            });
            support = leg;
            foot_x = x;
            prev = sample(support, foot_x, t)?;
            samples.push(prev);
            th = t;
            continue;
        }
        samples.push(cur);
        prev = cur;
        th = next_th;
    }
    Ok(Gait { samples, switches })
}

/// The kinematic figures of a gait: what the paper quotes and what a design sweep ranks.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitFigures {
    /// Forward advance of the crank axis per crank turn (the stroke), m.
    pub advance_per_turn: f64,
    /// Largest foot height above the ground, m.
    pub stride_height: f64,
    /// Smallest and largest frame pitch, degrees (counter-clockwise, nose up, positive).
    pub pitch_deg: (f64, f64),
    /// Lowest and highest crank-axis height above the ground, m.
    pub crank_height: (f64, f64),
    /// Support legs in the order they take over, one cycle, starting with LF when LF
    /// supports at all (the paper's way of writing it).
    pub support_sequence: Vec<Leg>,
}

impl Gait {
    /// The gait's figures (see [`GaitFigures`]).
    pub fn figures(&self) -> GaitFigures {
        let mut support_sequence = self.support_sequence();
        if let Some(i) = support_sequence.iter().position(|l| *l == Leg::LeftFront) {
            support_sequence.rotate_left(i);
        }
        GaitFigures {
            advance_per_turn: self.advance_per_turn(),
            stride_height: self.stride_height(),
            pitch_deg: self.range(|s| s.pitch.to_degrees()),
            crank_height: self.range(|s| s.crank_axis.y),
            support_sequence,
        }
    }

    /// Forward advance of the crank axis per crank turn over the last full turn, m
    /// (interpolated linearly between samples; over the whole gait if it is shorter than a
    /// turn).
    pub fn advance_per_turn(&self) -> f64 {
        let last = self.samples.last().map_or(0.0, |s| s.theta);
        let target = last + 2.0 * PI;
        // Linear interpolation between the samples that bracket θ (θ decreases).
        let x_at = |th: f64| {
            let i = self.samples.partition_point(|s| s.theta > th);
            match (
                i.checked_sub(1).map(|j| &self.samples[j]),
                self.samples.get(i),
            ) {
                (Some(a), Some(b)) if a.theta > b.theta => {
                    let w = (a.theta - th) / (a.theta - b.theta);
                    a.crank_axis.x + w * (b.crank_axis.x - a.crank_axis.x)
                }
                (_, Some(s)) | (Some(s), None) => s.crank_axis.x,
                (None, None) => 0.0,
            }
        };
        x_at(last) - x_at(target)
    }

    /// Largest foot height above the ground, m (the stride height).
    pub fn stride_height(&self) -> f64 {
        self.samples
            .iter()
            .flat_map(|s| s.feet.iter().map(|f| f.y))
            .fold(0.0, f64::max)
    }

    /// (min, max) of a quantity over the samples.
    pub fn range(&self, f: impl Fn(&GaitSample) -> f64) -> (f64, f64) {
        self.samples
            .iter()
            .map(f)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            })
    }

    /// The support legs in the order they take over, one cycle, starting with the first
    /// support after the start.
    pub fn support_sequence(&self) -> Vec<Leg> {
        let mut seq: Vec<Leg> = Vec::new();
        if let Some(first) = self.samples.first() {
            seq.push(first.support);
        }
        for s in &self.switches {
            if seq.contains(&s.to) {
                break;
            }
            seq.push(s.to);
        }
        seq
    }
}
