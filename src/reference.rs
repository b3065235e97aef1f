//! Reference mechanisms shared by tests, benches and examples.
//!
//! Each function builds a [`PlanarLinkage`] with the generic [`PlanarBuilder`], taking its
//! starting guesses from a closed-form position analysis at the reference input, so the
//! assembly branch is the one named by the arguments. Lengths are in metres, angles in
//! radians; the input θ is the crank angle from the ground x axis (counter-clockwise).
//!
//! | function | bodies | loops | closed-form twin |
//! | --- | --- | --- | --- |
//! | [`four_bar`] | 4 | 1 | [`FourBar`] |
//! | [`slider_crank`] | 4 | 1 | [`SliderCrank`] |
//! | [`watt_six_bar`] | 6 | 2 | — |
//! | [`stephenson_six_bar`] | 6 | 2 | — |
//!
//! The eight-bar (three-loop) mechanism the tests and benches use beside these is the
//! Jansen-type leg, [`crate::walking::jansen::jansen_leg`]: a leg, so it lives in the
//! walking layer, not here.
//!
//! # Example
//! ```
//! use linkdyn::reference;
//! use linkdyn::{Assembly, Linkage};
//! let (generic, closed) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0)?;
//! let (g, c) = (generic.solve_new(1.0)?, closed.solve_new(1.0)?);
//! assert!((g.body(3).h - c.body(3).h).abs() < 1e-10);
//! # Ok::<(), linkdyn::Error>(())
//! ```

use crate::error::{finite, Error};
pub use crate::kinematics::BodyPoint;
use crate::linkage::{
    Assembly, BodyId, FourBar, Linkage, PlanarBuilder, PlanarLinkage, SliderCrank,
};
use crate::math::{perp, rotate, Vec2};
use crate::Result;

/// The intersection of the circle of radius `rp` about `p` with the circle of radius `rq`
/// about `q` on the left (`Assembly::Open`) or the right (`Crossed`) of the line p → q.
pub(crate) fn dyad(p: Vec2, rp: f64, q: Vec2, rq: f64, side: Assembly, theta: f64) -> Result<Vec2> {
    let e = q - p;
    let d = e.norm();
    let a = (rp * rp - rq * rq + d * d) / (2.0 * d);
    let h2 = rp * rp - a * a;
    if h2.is_nan() || h2 < 0.0 || d == 0.0 {
        return Err(Error::ClosureFailed {
            theta,
            loop_index: 0,
            residual: if h2.is_finite() {
                (-h2).max(0.0).sqrt()
            } else {
                f64::INFINITY
            },
            iterations: 0,
            joints: Vec::new(),
        });
    }
    let u = e / d;
    Ok(p + u * a + perp(u) * (side.sign() * h2.sqrt()))
}

fn angle_of(v: Vec2) -> f64 {
    v.y.atan2(v.x)
}

/// A four-bar built with the generic solver, and its closed-form twin.
///
/// Ground pivots A = (0, 0) and D = (`r1`, 0); crank A→B (`r2`), coupler B→C (`r3`),
/// rocker D→C (`r4`), all in m. The bodies and their local frames are those of
/// [`FourBar`] (1 crank, 2 coupler, 3 rocker; x axes along A→B, B→C, D→C), so the two
/// configurations can be compared body by body. The reference pose is the closed form's at
/// `theta0` (rad) with the given `assembly`.
///
/// # Errors
/// [`Error::InvalidParameter`] for a length that is not finite and positive or a
/// non-finite `theta0`; [`Error::ClosureFailed`] or [`Error::Singular`] when the
/// linkage does not assemble (or sits at a toggle) at `theta0`.
///
/// # Example
/// ```
/// use linkdyn::{reference, Assembly, Linkage};
/// let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Crossed, 0.5)?;
/// assert!(fb.residual(&fb.solve_new(2.0)?) < 1e-12);
/// # Ok::<(), linkdyn::Error>(())
/// ```
pub fn four_bar(
    r1: f64,
    r2: f64,
    r3: f64,
    r4: f64,
    assembly: Assembly,
    theta0: f64,
) -> Result<(PlanarLinkage, FourBar)> {
    let closed = FourBar::new(r1, r2, r3, r4, assembly)?;
    let c0 = closed.solve_new(theta0)?;
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", theta0);
    let coupler = b.body("coupler", c0.body(2).angle);
    let rocker = b.body("rocker", c0.body(3).angle);
    let g = BodyId::GROUND;
    let a = b.revolute(g, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(r2, 0.0), coupler, Vec2::zeros());
    b.revolute(coupler, Vec2::new(r3, 0.0), rocker, Vec2::new(r4, 0.0));
    b.revolute(g, Vec2::new(r1, 0.0), rocker, Vec2::zeros());
    b.input(a, theta0);
    Ok((b.build()?, closed))
}

/// An offset slider-crank built with the generic solver, and its closed-form twin.
///
/// Crank A = (0, 0) → B (`crank` m), rod B → C (`rod` m), slider C on the line
/// y = `offset` (m), a prismatic pair with the ground. Bodies and frames are those of
/// [`SliderCrank`] (1 crank, 2 rod, 3 slider with origin C and angle 0). The reference pose
/// is the closed form's at `theta0` (rad) with the given `assembly`.
///
/// # Errors
/// [`Error::InvalidParameter`] for a non-positive length or non-finite offset or
/// `theta0`; [`Error::ClosureFailed`] / [`Error::Singular`] when it does not assemble at
/// `theta0`.
pub fn slider_crank(
    crank: f64,
    rod: f64,
    offset: f64,
    assembly: Assembly,
    theta0: f64,
) -> Result<(PlanarLinkage, SliderCrank)> {
    let closed = SliderCrank::new(crank, rod, offset, assembly)?;
    let c0 = closed.solve_new(theta0)?;
    let mut b = PlanarBuilder::new();
    let crank_id = b.body("crank", theta0);
    let rod_id = b.body("rod", c0.body(2).angle);
    let slider = b.body("slider", 0.0);
    let g = BodyId::GROUND;
    let a = b.revolute(g, Vec2::zeros(), crank_id, Vec2::zeros());
    b.revolute(crank_id, Vec2::new(crank, 0.0), rod_id, Vec2::zeros());
    b.revolute(rod_id, Vec2::new(rod, 0.0), slider, Vec2::zeros());
    b.prismatic(
        g,
        Vec2::new(0.0, offset),
        Vec2::new(1.0, 0.0),
        slider,
        Vec2::zeros(),
        c0.body(3).origin.x,
    );
    b.input(a, theta0);
    Ok((b.build()?, closed))
}

/// A two-loop (six-bar) reference mechanism and the bodies of interest.
#[derive(Debug, Clone)]
pub struct SixBar {
    /// The linkage (6 bodies, 7 revolute pairs, 2 loops).
    pub linkage: PlanarLinkage,
    /// The input crank.
    pub crank: BodyId,
    /// The output rocker of the second loop.
    pub output: BodyId,
    /// The joint between the two loops' dyad (the point E of the docs), on its first body.
    pub coupler_point: BodyPoint,
}

/// Lengths of the first loop of both six-bars: A = (0, 0), D = (0.10, 0) m, crank 0.03 m,
/// coupler 0.09 m, rocker 0.07 m (a Grashof crank–rocker, open assembly).
const SIX_R: [f64; 4] = [0.10, 0.03, 0.09, 0.07];

/// A Watt (II) six-bar: the crank–rocker A-B-C-D whose rocker is a ternary link (D, C, E)
/// drives a second four-bar D-E-F-G; the two ternary links (ground A, D, G and the rocker)
/// share the pivot D.
///
/// Dimensions (m): A = (0, 0), D = (0.10, 0), AB = 0.03, BC = 0.09, DC = 0.07; E on the
/// rocker at 0.05 from D, opposite C (local (−0.05, 0)); G = (0.02, −0.10); EF = 0.10,
/// GF = 0.08, F on the left of E → G. It assembles over every crank angle with the second
/// loop's transmission angle between about 60° and 100°. The reference pose is solved at `theta0` (rad).
///
/// # Errors
/// [`Error::InvalidParameter`] for a non-finite `theta0`.
pub fn watt_six_bar(theta0: f64) -> Result<SixBar> {
    finite(|| "Watt six-bar θ0".into(), theta0)?;
    let [r1, r2, r3, r4] = SIX_R;
    let (g_pivot, r5, r6) = (Vec2::new(0.02, -0.10), 0.10, 0.08);
    let e_local = Vec2::new(-0.05, 0.0);
    let fb = FourBar::new(r1, r2, r3, r4, Assembly::Open)?;
    let c0 = fb.solve_new(theta0)?;
    let d = Vec2::new(r1, 0.0);
    let e = d + rotate(c0.body(3).angle, e_local);
    let f = dyad(e, r5, g_pivot, r6, Assembly::Open, theta0)?;
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", theta0);
    let coupler = b.body("coupler", c0.body(2).angle);
    let rocker = b.body("rocker DCE", c0.body(3).angle);
    let link5 = b.body("link EF", angle_of(f - e));
    let output = b.body("output GF", angle_of(f - g_pivot));
    let gr = BodyId::GROUND;
    let a = b.revolute(gr, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(r2, 0.0), coupler, Vec2::zeros());
    b.revolute(coupler, Vec2::new(r3, 0.0), rocker, Vec2::new(r4, 0.0));
    b.revolute(gr, d, rocker, Vec2::zeros());
    b.revolute(rocker, e_local, link5, Vec2::zeros());
    b.revolute(link5, Vec2::new(r5, 0.0), output, Vec2::new(r6, 0.0));
    b.revolute(gr, g_pivot, output, Vec2::zeros());
    b.input(a, theta0);
    Ok(SixBar {
        linkage: b.build()?,
        crank,
        output,
        coupler_point: BodyPoint {
            body: rocker,
            local: e_local,
        },
    })
}

/// A Stephenson (III) six-bar: the crank–rocker A-B-C-D whose coupler is a ternary link
/// (B, C, E) drives the dyad E-F-G to a ground pivot G; the ternary links (ground A, D, G
/// and the coupler) share no joint.
///
/// Dimensions (m): A = (0, 0), D = (0.10, 0), AB = 0.03, BC = 0.09, DC = 0.07; E on the
/// coupler at local (0.045, 0.04) (x along B→C); G = (0.04, 0.16); EF = 0.10, GF = 0.08, F
/// on the left of E → G. It assembles over every crank angle with the second loop's
/// transmission angle between about 45° and 105°. The
/// reference pose is solved at `theta0` (rad).
///
/// # Errors
/// [`Error::InvalidParameter`] for a non-finite `theta0`.
pub fn stephenson_six_bar(theta0: f64) -> Result<SixBar> {
    finite(|| "Stephenson six-bar θ0".into(), theta0)?;
    let [r1, r2, r3, r4] = SIX_R;
    let (g_pivot, r5, r6) = (Vec2::new(0.04, 0.16), 0.10, 0.08);
    let e_local = Vec2::new(0.045, 0.04);
    let fb = FourBar::new(r1, r2, r3, r4, Assembly::Open)?;
    let c0 = fb.solve_new(theta0)?;
    let e = c0.body(2).point(e_local).position;
    let f = dyad(e, r5, g_pivot, r6, Assembly::Open, theta0)?;
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", theta0);
    let coupler = b.body("coupler BCE", c0.body(2).angle);
    let rocker = b.body("rocker", c0.body(3).angle);
    let link5 = b.body("link EF", angle_of(f - e));
    let output = b.body("output GF", angle_of(f - g_pivot));
    let gr = BodyId::GROUND;
    let a = b.revolute(gr, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(r2, 0.0), coupler, Vec2::zeros());
    b.revolute(coupler, Vec2::new(r3, 0.0), rocker, Vec2::new(r4, 0.0));
    b.revolute(gr, Vec2::new(r1, 0.0), rocker, Vec2::zeros());
    b.revolute(coupler, e_local, link5, Vec2::zeros());
    b.revolute(link5, Vec2::new(r5, 0.0), output, Vec2::new(r6, 0.0));
    b.revolute(gr, g_pivot, output, Vec2::zeros());
    b.input(a, theta0);
    Ok(SixBar {
        linkage: b.build()?,
        crank,
        output,
        coupler_point: BodyPoint {
            body: coupler,
            local: e_local,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dyad_reports_closure_failure() {
        let r = dyad(
            Vec2::zeros(),
            1.0,
            Vec2::new(3.0, 0.0),
            1.0,
            Assembly::Open,
            0.0,
        );
        assert!(matches!(r, Err(Error::ClosureFailed { .. })));
    }
}
