//! The gravity moment about the crank at rest over the support cycle, from the walk's
//! EOM: the critical downhill slope and the torque that starts the cart. Shared by the
//! example and `tests/strandbeest.rs`.

use crate::cart::{support, Cart, CartWalker};
use linkdyn::walking::Walker;
use linkdyn::{Configuration, GeneralisedEom, Gravity, Linkage, PlanarLinkage, Vec2};
use std::f64::consts::TAU;

type Res<T> = Result<T, Box<dyn std::error::Error>>;

/// Crank samples per turn of the gravity-moment scan (and each support change evaluated
/// on both feet at its exact crank angle).
pub const SCAN_SAMPLES: usize = 3600;
/// Gravity, m/s² (the walking layer's default).
const G: f64 = 9.81;

/// The gravity moment about the crank at rest (N·m, generalised, θ the crank angle
/// relative to the frame) at one crank angle of the scan: `level` under gravity on level
/// ground, (0, −g); `along` under a gravity (g, 0) along the ground line. On a slope γ the
/// moment is cos γ·level + sin γ·along (gravity is linear in g⃗).
pub struct Moment {
    /// Crank angle, rad.
    pub theta: f64,
    /// Under (0, −g), N·m.
    pub level: f64,
    /// Under (g, 0), N·m.
    pub along: f64,
}

/// The gravity moments over one crank turn on the support foot of each crank angle:
/// [`SCAN_SAMPLES`] crank angles and, at each support change (`switch_turns`, turn = −θ,
/// rad), the moment on both feet.
pub fn scan(cart: &Cart, walker: &CartWalker<'_>, switch_turns: &[f64]) -> Res<Vec<Moment>> {
    let mut out = Vec::new();
    let eom_on = |support: usize, theta: f64| -> Res<[GeneralisedEom<PlanarLinkage>; 2]> {
        let l = walker.stand(support, theta, 0.0, None)?;
        let level = walker.eom(l.clone())?.with_load(Gravity {
            g: Vec2::new(0.0, -G),
        })?;
        let along = walker.eom(l)?.with_load(Gravity {
            g: Vec2::new(G, 0.0),
        })?;
        Ok([level, along])
    };
    let moment = |eoms: &[GeneralisedEom<PlanarLinkage>; 2], cfg: &mut Configuration, theta| {
        let level = eoms[0].terms(0.0, theta, 0.0, cfg)?.moment;
        let along = eoms[1].terms_at(0.0, 0.0, cfg)?.moment;
        Ok::<_, linkdyn::Error>(Moment {
            theta,
            level,
            along,
        })
    };
    let mut frame_cfg = cart.linkage.configuration();
    let mut current: Option<(usize, [GeneralisedEom<PlanarLinkage>; 2], Configuration)> = None;
    for k in 0..SCAN_SAMPLES {
        let theta = -TAU * k as f64 / SCAN_SAMPLES as f64;
        cart.linkage.solve(theta, &mut frame_cfg)?;
        let s = support(&cart.feet(&frame_cfg));
        if current.as_ref().is_none_or(|c| c.0 != s) {
            let eoms = eom_on(s, theta)?;
            let cfg = eoms[0].linkage().solve_new(theta)?;
            current = Some((s, eoms, cfg));
        }
        if let Some((_, eoms, cfg)) = current.as_mut() {
            out.push(moment(eoms, cfg, theta)?);
        }
    }
    for turn in switch_turns {
        let theta = -turn;
        for s in 0..walker.feet().len() {
            let eoms = eom_on(s, theta)?;
            let mut cfg = eoms[0].linkage().solve_new(theta)?;
            // Only the two feet on the ground at the change: both at height 0.
            let heights: Vec<f64> = walker
                .feet()
                .iter()
                .map(|f| f.point.kinematics(&cfg).position.y)
                .collect();
            if heights.iter().filter(|h| h.abs() < 1e-9).count() == 2 {
                out.push(moment(&eoms, &mut cfg, theta)?);
            }
        }
    }
    Ok(out)
}

/// The critical downhill slope (rad): the smallest γ with cos γ·M₀ + sin γ·M₁ < 0 (a
/// moment driving θ down, forward) at every scanned crank angle, γ_c = atan max(M₀/(−M₁));
/// and the crank angle (rad) where it binds. Requires M₁ < 0 everywhere (gravity along the
/// line pushes the cart forward at every crank angle).
pub fn critical_slope(moments: &[Moment]) -> Res<(f64, f64)> {
    if let Some(m) = moments.iter().find(|m| m.along >= 0.0) {
        return Err(format!("gravity along the line does not drive at θ = {}", m.theta).into());
    }
    let worst = moments
        .iter()
        .max_by(|a, b| (a.level / -a.along).total_cmp(&(b.level / -b.along)))
        .ok_or("empty scan")?;
    Ok(((worst.level / -worst.along).atan(), worst.theta))
}
