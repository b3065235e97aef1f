//! Fitting the two unknown mass data (carriage mass and centre-of-gravity x) to the
//! paper's steady crank speed and critical downhill angle, and the studies built on them.

use crate::eom::Gravity;
use crate::error::Error;
use crate::linkage::{Linkage, PlanarLinkage};
use crate::math::Vec2;
use crate::quadruped::{Leg, Machine, Walk, WalkOptions};
use crate::Result;
use std::f64::consts::PI;

/// Crank angles per turn used for the critical slope (0.25°).
pub const CYCLE_SAMPLES: usize = 1440;

/// The samples after `settle` s that span whole crank turns (at least one).
fn whole_turns(walk: &Walk, settle: f64) -> Option<&[crate::quadruped::WalkSample]> {
    let from = walk.samples.iter().position(|s| s.t >= settle)?;
    let s = &walk.samples[from..];
    let (first, last) = (s.first()?, s.last()?);
    let turns = ((first.theta - last.theta) / (2.0 * PI)).floor();
    if turns < 1.0 {
        return None;
    }
    let target = first.theta - turns * 2.0 * PI;
    let n = s.iter().position(|x| x.theta <= target)?;
    Some(&s[..=n])
}

/// Mean crank rate over whole crank turns after `settle` s, rad/s (negative forward): a
/// window of one walk. The steady state itself is the walk's periodic orbit,
/// [`Machine::periodic_orbit`].
pub fn steady_crank_speed(walk: &Walk, settle: f64) -> Option<f64> {
    let s = whole_turns(walk, settle)?;
    let (first, end) = (s.first()?, s.last()?);
    Some((end.theta - first.theta) / (end.t - first.t))
}

/// Mean of a sample quantity over whole crank turns after `settle` s.
pub fn steady_mean(
    walk: &Walk,
    settle: f64,
    f: impl Fn(&crate::quadruped::WalkSample) -> f64,
) -> Option<f64> {
    let s = whole_turns(walk, settle)?;
    let n = s.len() - 1;
    Some(s[..n].iter().map(f).sum::<f64>() / n as f64)
}

/// Σ mᵢ h_gᵢ (kg·m per rad) over every body, at `n` crank angles of one forward turn from
/// θ = 0, each with the support foot the geometry gives there. Returns (θ, Σm h_gx, Σm h_gy).
///
/// # Errors
/// The linkage's errors.
pub fn mass_moment_cycle(machine: &Machine, n: usize) -> Result<Vec<(f64, f64, f64)>> {
    let masses = machine.masses();
    let mut cache: Vec<(Leg, PlanarLinkage, crate::Configuration)> = Vec::new();
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let th = -(k as f64) * 2.0 * PI / n as f64;
        let support = machine.support_leg(th)?;
        let idx = match cache.iter().position(|c| c.0 == support) {
            Some(i) => i,
            None => {
                let sl = machine.linkage(support, th, 0.0, 0.0)?;
                let cfg = sl.linkage.configuration();
                cache.push((support, sl.linkage, cfg));
                cache.len() - 1
            }
        };
        let (_, lk, cfg) = &mut cache[idx];
        lk.solve(th, cfg)?;
        let (mut ax, mut ay) = (0.0, 0.0);
        for (m, b) in masses.iter().zip(cfg.bodies()).skip(1) {
            let h = b.point(m.cg).h;
            ax += m.mass * h.x;
            ay += m.mass * h.y;
        }
        out.push((th, ax, ay));
    }
    Ok(out)
}

/// The critical downhill angle γ_c (rad): the smallest slope at which gravity alone drives
/// the machine forward at every crank angle of the support cycle (the forward generalised
/// moment −M_g(θ, γ) > 0 for all θ), found by bisection to 1e-10 rad on
/// min_θ −M_g(θ, γ) over `n` crank angles.
///
/// # Errors
/// The linkage's errors; [`Error::RootNotBracketed`] when no slope in [−45°, 45°] does
/// it (the function is min_θ −M_g, N·m).
pub fn critical_slope(machine: &Machine, n: usize) -> Result<f64> {
    let cycle = mass_moment_cycle(machine, n)?;
    let f = |gamma: f64| -> Result<f64> {
        let g = Gravity::on_slope(9.81, gamma)?.g;
        Ok(cycle
            .iter()
            .map(|&(_, ax, ay)| -(g.x * ax + g.y * ay))
            .fold(f64::INFINITY, f64::min))
    };
    let (mut lo, mut hi) = (-PI / 4.0, PI / 4.0);
    let (f_lo, f_hi) = (f(lo)?, f(hi)?);
    if f_lo > 0.0 || f_hi <= 0.0 {
        return Err(Error::RootNotBracketed {
            item: "critical slope γ (rad): forward gravity moment min_θ −M_g (N·m)".into(),
            lo,
            hi,
            f_lo,
            f_hi,
        });
    }
    while hi - lo > 1e-10 {
        let m = 0.5 * (lo + hi);
        if f(m)? > 0.0 {
            hi = m;
        } else {
            lo = m;
        }
    }
    Ok(hi)
}

/// Targets of the mass fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CalibrationTargets {
    /// Steady crank speed under `torque`, rad/s (magnitude): the mean speed of the walk's
    /// periodic orbit ([`Machine::periodic_orbit`]). Paper: 30.
    pub crank_speed: f64,
    /// Drive torque on the crank shaft, N·m. Paper: 0.004.
    pub torque: f64,
    /// Critical downhill angle, rad. Paper: 3°.
    pub critical_slope: f64,
}

impl Default for CalibrationTargets {
    fn default() -> Self {
        Self {
            crank_speed: 30.0,
            torque: 0.004,
            critical_slope: 3f64.to_radians(),
        }
    }
}

/// The fitted carriage mass (kg) and centre-of-gravity x (m, frame), with the residuals.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Calibration {
    /// Frame + carriage mass, kg.
    pub carriage_mass: f64,
    /// x of its centre of gravity in the frame, m.
    pub carriage_cg_x: f64,
    /// Steady crank speed reached, rad/s (magnitude).
    pub crank_speed: f64,
    /// Critical slope reached, rad.
    pub critical_slope: f64,
    /// Newton iterations.
    pub iterations: usize,
}

/// Newton tolerance of the orbit behind each speed evaluation, relative.
const ORBIT_TOLERANCE: f64 = 1e-11;

fn evaluate(machine: &Machine, t: &CalibrationTargets, mass: f64, cg_x: f64) -> Result<(f64, f64)> {
    let mut m = machine.clone();
    m.mass.carriage_mass = mass;
    m.mass.carriage_cg = Vec2::new(cg_x, m.mass.carriage_cg.y);
    let gamma = critical_slope(&m, CYCLE_SAMPLES)?;
    let options = WalkOptions {
        torque: t.torque,
        ..Default::default()
    };
    let orbit = m.periodic_orbit(&options, -t.crank_speed, ORBIT_TOLERANCE)?;
    Ok((-orbit.crank.mean_speed, gamma))
}

/// Fits the carriage mass and centre-of-gravity x of `machine` (other data as given) to
/// the targets by Newton's method with a finite-difference Jacobian, starting from the
/// machine's current values. The steady speed is the mean crank speed of the walk's
/// periodic orbit under the target torque ([`Machine::periodic_orbit`], default walk
/// options otherwise).
///
/// # Errors
/// The orbit's errors ([`Error::Stalled`] for a machine that does not walk a turn);
/// [`Error::NotConverged`] when Newton does not converge in 12 steps (the
/// residual is the larger of the speed and slope residuals in units of their tolerances,
/// 2e-3 rad/s and 1e-6 rad).
pub fn calibrate(machine: &Machine, targets: &CalibrationTargets) -> Result<Calibration> {
    const SPEED_TOL: f64 = 2e-3;
    const SLOPE_TOL: f64 = 1e-6;
    let (mut m, mut x) = (machine.mass.carriage_mass, machine.mass.carriage_cg.x);
    let mut residual = f64::INFINITY;
    for it in 1..=12 {
        let (w, g) = evaluate(machine, targets, m, x)?;
        let r = [w - targets.crank_speed, g - targets.critical_slope];
        residual = (r[0].abs() / SPEED_TOL).max(r[1].abs() / SLOPE_TOL);
        if r[0].abs() < SPEED_TOL && r[1].abs() < SLOPE_TOL {
            return Ok(Calibration {
                carriage_mass: m,
                carriage_cg_x: x,
                crank_speed: w,
                critical_slope: g,
                iterations: it,
            });
        }
        let (dm, dx) = (0.02 * m, 5e-4);
        let (wm, gm) = evaluate(machine, targets, m + dm, x)?;
        let (wx, gx) = evaluate(machine, targets, m, x + dx)?;
        let j = [
            [(wm - w) / dm, (wx - w) / dx],
            [(gm - g) / dm, (gx - g) / dx],
        ];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let step_m = (-r[0] * j[1][1] + r[1] * j[0][1]) / det;
        let step_x = (-j[0][0] * r[1] + j[1][0] * r[0]) / det;
        m = (m + step_m.clamp(-0.5 * m, 0.5 * m)).max(1e-3);
        x += step_x.clamp(-0.01, 0.01);
    }
    Err(Error::NotConverged {
        item: "carriage mass and cg x fit (residual in units of the tolerances)".into(),
        iterations: 12,
        residual,
    })
}
