//! What a linkage can do, in one look: its mobility, its Grashof class when it is a
//! four-bar, the input interval of its assembly with the dead points that end it, the
//! change points met over that interval, and the assembly mode of every dyad.
//!
//! # Example
//! ```
//! use linkdyn::{reference, survey::Survey, Assembly, GrashofClass, InputInterval};
//! let (pl, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.5)?;
//! let s = Survey::of(&pl, 0.5)?;
//! assert_eq!(s.mobility, 1);
//! assert_eq!(s.grashof, Some(GrashofClass::CrankRocker));
//! assert_eq!(s.range, InputInterval::FullTurn);
//! assert!(s.dead_points.is_empty() && s.change_points.is_empty());
//! # Ok::<(), linkdyn::Error>(())
//! ```

use crate::linkage::{
    Assembly, ChangePoints, DyadBranch, FourBar, GrashofClass, InputInterval, JointKind, Linkage,
    PlanarLinkage, SolverOptions, Topology,
};
use crate::{Error, Result};
use std::f64::consts::TAU;

/// Steps of the change-point scan over the scanned interval.
const SCAN_STEPS: usize = 720;
/// How far a slider input without limits is scanned each way, in length scales.
const SLIDER_SCAN: f64 = 10.0;

/// A change point met by the scan: where a dyad's triangle flattens and two assemblies
/// cross ([`Error::ChangePoint`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ChangePointHit {
    /// Input at the crossing, rad (or m), located to 1e-13 relative.
    pub theta: f64,
    /// The dyad's middle joint.
    pub joint: usize,
    /// The joints that attach the dyad.
    pub pivots: [usize; 2],
}

/// The survey of a linkage from one assembly.
#[derive(Debug, Clone, PartialEq)]
pub struct Survey {
    /// The Grübler–Kutzbach count.
    pub topology: Topology,
    /// Its mobility F = 3(N − 1) − 2J₁ − J₂.
    pub mobility: i64,
    /// The Grashof class when the linkage is a four-bar of four revolute pairs driven at a
    /// ground pivot, else `None`.
    pub grashof: Option<GrashofClass>,
    /// The input interval of the assembly ([`PlanarLinkage::input_range`]).
    pub range: InputInterval,
    /// The limits of the interval, rad (or m): dead points of the input.
    pub dead_points: Vec<f64>,
    /// The input interval scanned for change points, rad (or m): the range, or one turn
    /// from θ (a slider: ten length scales each way) where the range has no limit.
    pub scanned: (f64, f64),
    /// The change points met over `scanned`, in increasing θ.
    pub change_points: Vec<ChangePointHit>,
    /// Every closed-form dyad with its assembly mode ([`PlanarLinkage::branches`]).
    pub branches: Vec<DyadBranch>,
}

impl Survey {
    /// Surveys `linkage` from its assembly at input θ (rad or m): the input range by
    /// continuation, then a scan of it in 720 steps, each tried with
    /// [`ChangePoints::Stop`] to locate a crossing and taken with the linkage's own
    /// options. O(720) solves plus those of the input range.
    ///
    /// # Errors
    /// The errors of [`PlanarLinkage::input_range`] (θ does not assemble); the solve errors
    /// of the scan other than a change point.
    pub fn of(linkage: &PlanarLinkage, theta: f64) -> Result<Survey> {
        let topology = linkage.topology();
        let range = linkage.input_range(theta)?;
        let (lo, hi) = match range {
            InputInterval::FullTurn => (None, None),
            InputInterval::Limited { min, max } => (Some(min), Some(max)),
            InputInterval::Unbounded { min, max } => (min, max),
        };
        let dead_points: Vec<f64> = lo.into_iter().chain(hi).collect();
        let span = if slider_input(linkage) {
            SLIDER_SCAN * linkage.length_scale()
        } else {
            TAU
        };
        let scanned = match (lo, hi) {
            (Some(a), Some(b)) => (a, b),
            (Some(a), None) => (a, a + span),
            (None, Some(b)) => (b - span, b),
            (None, None) if slider_input(linkage) => (theta - span, theta + span),
            (None, None) => (theta, theta + span),
        };
        let change_points = scan(linkage, theta, scanned)?;
        Ok(Survey {
            topology,
            mobility: topology.mobility(),
            grashof: grashof(linkage),
            range,
            dead_points,
            scanned,
            change_points,
            branches: linkage.branches(),
        })
    }
}

fn slider_input(linkage: &PlanarLinkage) -> bool {
    let joints = linkage.joints();
    linkage
        .input_joint()
        .and_then(|j| joints.get(j.index()))
        .is_some_and(|v| matches!(v.kind, JointKind::Prismatic { .. }))
}

/// The change points over [a, b], marching from θ to a, then from a to b.
fn scan(linkage: &PlanarLinkage, theta: f64, (a, b): (f64, f64)) -> Result<Vec<ChangePointHit>> {
    let stopping = linkage.clone().with_options(SolverOptions {
        change_points: ChangePoints::Stop,
        ..*linkage.options()
    });
    let mut cfg = linkage.configuration();
    linkage.solve(theta, &mut cfg)?;
    linkage.solve(a, &mut cfg)?;
    let mut hits: Vec<ChangePointHit> = Vec::new();
    let step = (b - a) / SCAN_STEPS as f64;
    for k in 1..=SCAN_STEPS {
        let next = if k == SCAN_STEPS {
            b
        } else {
            a + step * k as f64
        };
        let mut probe = cfg.clone();
        match stopping.solve(next, &mut probe) {
            Err(Error::ChangePoint {
                theta,
                joint,
                pivots,
                ..
            }) => hits.push(ChangePointHit {
                theta,
                joint,
                pivots,
            }),
            Err(e) => return Err(e),
            Ok(()) => {}
        }
        linkage.solve(next, &mut cfg)?;
    }
    Ok(hits)
}

/// The Grashof class of a four-bar of four revolute pairs with the input at a ground
/// pivot: ground, input, coupler and output lengths from the joint points.
fn grashof(linkage: &PlanarLinkage) -> Option<GrashofClass> {
    let joints = linkage.joints();
    if linkage.body_count() != 4
        || joints.len() != 4
        || joints.iter().any(|j| j.kind != JointKind::Revolute)
    {
        return None;
    }
    let input = &joints[linkage.input_joint()?.index()];
    if input.a != 0 && input.b != 0 {
        return None;
    }
    let crank = if input.a == 0 { input.b } else { input.a };
    // Each body's joint points in its own frame.
    let points = |body: usize| -> Vec<crate::Vec2> {
        joints
            .iter()
            .flat_map(|j| [(j.a, j.point_a), (j.b, j.point_b)])
            .filter(|&(b, _)| b == body)
            .map(|(_, p)| p)
            .collect()
    };
    let length = |body: usize| {
        let p = points(body);
        (p.len() == 2).then(|| crate::length(p[1] - p[0]))
    };
    let output = joints
        .iter()
        .filter(|j| (j.a == 0) != (j.b == 0))
        .map(|j| if j.a == 0 { j.b } else { j.a })
        .find(|&b| b != crank)?;
    let coupler = (1..4).find(|&b| b != crank && b != output)?;
    let fb = FourBar::new(
        length(0)?,
        length(crank)?,
        length(coupler)?,
        length(output)?,
        Assembly::Open,
    )
    .ok()?;
    Some(fb.grashof())
}
