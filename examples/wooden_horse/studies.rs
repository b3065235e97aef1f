//! What the example measures on a steady walk (the periodic orbit of the crank over one
//! turn): speeds and fluctuations, the multiplier and the time to reach it from rest, the
//! energy budget per crank turn, and how far the model's contact assumptions hold.

use linkdyn::quadruped::{Leg, Walk, WalkOrbit, WalkSample};
use std::f64::consts::TAU;

/// The friction coefficient the validity figures compare the needed ratio |Fₜ/Fₙ| with.
pub const MU: f64 = 0.8;

/// Steady figures of one run: its periodic orbit.
pub struct Study {
    /// Mean carriage speed, m/s.
    pub carriage_speed: f64,
    /// (max − min)/mean of the carriage speed over the turn (samples and both sides of
    /// each support change).
    pub speed_fluctuation: f64,
    /// Mean crank speed in the walking sense (−θ̇), rad/s.
    pub crank_speed: f64,
    /// (max − min)/mean of the crank speed over the turn.
    pub crank_fluctuation: f64,
    /// Multiplier λ per crank turn.
    pub multiplier: f64,
    /// Time from rest to within 1e-3 of the orbit, s.
    pub settling_time: f64,
    /// Whether the machine walks (an orbit with a mean speed above 0.05 m/s).
    pub walks: bool,
}

fn range(samples: &[&WalkSample], f: impl Fn(&WalkSample) -> f64) -> (f64, f64) {
    samples
        .iter()
        .map(|s| f(s))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        })
}

/// The steady figures of `orbit` with its settling time from rest (NaN and
/// `walks: false` when there is no orbit).
pub fn study(orbit: &Result<WalkOrbit, linkdyn::Error>, settling: Option<f64>) -> Study {
    let Ok(o) = orbit else {
        return Study {
            carriage_speed: f64::NAN,
            speed_fluctuation: f64::NAN,
            crank_speed: f64::NAN,
            crank_fluctuation: f64::NAN,
            multiplier: f64::NAN,
            settling_time: f64::NAN,
            walks: false,
        };
    };
    let turn: Vec<&WalkSample> = o.walk.samples.iter().collect();
    let v = o.carriage_speed;
    // The carriage speed jumps at the support changes: their speeds before and after count.
    let (vlo, vhi) = o
        .walk
        .switches
        .iter()
        .flat_map(|s| [s.frame_speed.0, s.frame_speed.1])
        .fold(range(&turn, |s| s.carriage_velocity.x), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    Study {
        carriage_speed: v,
        speed_fluctuation: (vhi - vlo) / v.abs(),
        crank_speed: -o.crank.mean_speed,
        crank_fluctuation: o.crank.fluctuation,
        multiplier: o.crank.multiplier,
        settling_time: settling.unwrap_or(f64::NAN),
        walks: v.is_finite() && v > 0.05,
    }
}

/// The energy budget of a steady walk over one crank turn of its orbit: the drive's work
/// against the impact losses, and the loss coefficient κ = ΔE/θ̇⁻² of each support change.
///
/// At a plastic switch ΔE = ½I_s(1 − I_js²/(I_j·I_s))·θ̇⁻², so κ depends on the geometry
/// (the crank angle of the switch) only. A steady walk spends the work per turn W = 2π·T
/// in the turn's impacts, W = Σκ·θ̇⁻², so the touch-down speed it allows is √(W/Σκ) in the
/// κ-weighted root-mean-square sense.
pub struct Budget {
    /// Drive work per crank turn (2π·T), J.
    pub work_per_turn: f64,
    /// Impact losses over the turn, J.
    pub loss_per_turn: f64,
    /// Support changes in the turn.
    pub switches_per_turn: f64,
    /// Σκ over the turn, J·s²/rad².
    pub kappa_per_turn: f64,
    /// Loss coefficient of each of the turn's switches, J·s²/rad², with its new foot.
    pub kappa: Vec<(Leg, f64)>,
    /// The touch-down crank speed the budget allows, √(W/Σκ), rad/s.
    pub predicted_crank_speed: f64,
    /// The κ-weighted root-mean-square crank speed just before the turn's touch-downs,
    /// √(Σκθ̇⁻²/Σκ), rad/s.
    pub touchdown_crank_speed: f64,
    /// The mean crank speed of the orbit, rad/s.
    pub mean_crank_speed: f64,
    /// Carriage advance per crank turn, m.
    pub advance_per_turn: f64,
}

/// The energy budget of `orbit` under drive torque `torque` (N·m).
pub fn budget(orbit: &WalkOrbit, torque: f64) -> Budget {
    let switches = &orbit.walk.switches;
    let kappa: Vec<(Leg, f64)> = switches
        .iter()
        .map(|s| (s.to, s.energy_lost / (s.omega.0 * s.omega.0)))
        .collect();
    let kappa_per_turn: f64 = kappa.iter().map(|k| k.1).sum();
    let work_per_turn = TAU * torque;
    Budget {
        work_per_turn,
        loss_per_turn: orbit.impact_loss,
        switches_per_turn: switches.len() as f64,
        kappa_per_turn,
        kappa,
        predicted_crank_speed: (work_per_turn / kappa_per_turn).sqrt(),
        touchdown_crank_speed: (orbit.impact_loss / kappa_per_turn).sqrt(),
        mean_crank_speed: -orbit.crank.mean_speed,
        advance_per_turn: orbit.advance,
    }
}

/// Where the model's contact assumptions hold over a turn of the steady walk: the support
/// foot is a bilateral pin, so it can pull; a real foot cannot, and slides unless the
/// ground offers |Fₜ/Fₙ| by friction.
pub struct Validity {
    /// Share of the turn's samples in which the support foot pulls (Fₙ < 0).
    pub pull_fraction: f64,
    /// The largest pull, N (0 when it never pulls).
    pub largest_pull: f64,
    /// Crank-angle intervals (deg of −θ mod 360°, as on Fig. 8) of the turn in
    /// which the foot pulls, in increasing order.
    pub pull_intervals_deg: Vec<(f64, f64)>,
    /// Median of |Fₜ/Fₙ| over the samples in which the foot pushes (NaN: it never does).
    pub friction_ratio_median: f64,
    /// 95th percentile of |Fₜ/Fₙ| over the samples in which the foot pushes.
    pub friction_ratio_p95: f64,
    /// Share of the pushing samples with |Fₜ/Fₙ| ≤ [`MU`].
    pub within_mu_fraction: f64,
}

/// The validity figures of `walk` (one turn of an orbit) over t ≥ `from` (s).
pub fn validity(walk: &Walk, from: f64) -> Validity {
    let tail: Vec<&WalkSample> = walk.samples.iter().filter(|s| s.t >= from).collect();
    let pulls = tail.iter().filter(|s| s.foot_force.y < 0.0).count();
    let largest_pull = tail.iter().map(|s| -s.foot_force.y).fold(0.0f64, f64::max);
    let mut ratios: Vec<f64> = tail
        .iter()
        .filter(|s| s.foot_force.y > 0.0)
        .map(|s| (s.foot_force.x / s.foot_force.y).abs())
        .collect();
    ratios.sort_by(f64::total_cmp);
    let quantile = |q: f64| {
        if ratios.is_empty() {
            f64::NAN
        } else {
            ratios[((ratios.len() - 1) as f64 * q).round() as usize]
        }
    };
    let within = ratios.iter().filter(|r| **r <= MU).count();
    Validity {
        pull_fraction: pulls as f64 / tail.len().max(1) as f64,
        largest_pull,
        pull_intervals_deg: pull_intervals(&tail),
        friction_ratio_median: quantile(0.5),
        friction_ratio_p95: quantile(0.95),
        within_mu_fraction: within as f64 / ratios.len().max(1) as f64,
    }
}

/// The runs of `true` in `marks` ((x, mark), x increasing) as (x where it starts, x of the
/// first point after it; the last x for a run that lasts to the end).
pub fn runs(marks: impl IntoIterator<Item = (f64, bool)>) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let (mut open, mut last_x) = (None, f64::NAN);
    for (x, mark) in marks {
        match (mark, open) {
            (true, None) => open = Some(x),
            (false, Some(a)) => {
                out.push((a, x));
                open = None;
            }
            _ => {}
        }
        last_x = x;
    }
    if let Some(a) = open {
        out.push((a, last_x));
    }
    out
}

/// The crank-angle intervals (deg of −θ mod 360°) of the last whole turn of `tail` in
/// which the foot pulls: the turn's samples taken in order of crank angle, so the time at
/// which the window starts leaves no seam; an interval through 0° is given as its two
/// parts, [a, 360] and [0, b].
fn pull_intervals(tail: &[&WalkSample]) -> Vec<(f64, f64)> {
    let Some(last) = tail.last() else {
        return Vec::new();
    };
    let mut turn: Vec<(f64, bool)> = tail
        .iter()
        .filter(|s| s.theta - last.theta < TAU)
        .map(|s| {
            (
                (-s.theta).rem_euclid(TAU).to_degrees(),
                s.foot_force.y < 0.0,
            )
        })
        .collect();
    turn.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = runs(turn.iter().copied());
    // A pull through 0° ends at the turn's last angle: close it at 360°, and open the
    // first one at 0°.
    if let (Some(first), Some(end)) = (turn.first(), turn.last()) {
        if end.1 {
            if let Some(r) = out.last_mut() {
                r.1 = 360.0;
            }
        }
        if first.1 {
            if let Some(r) = out.first_mut() {
                r.0 = 0.0;
            }
        }
    }
    out
}

/// The slope (deg) at which `speeds` ((slope deg, speed m/s), slope increasing) reach
/// `target` m/s, by linear interpolation between the two runs that bracket it.
pub fn slope_for_speed(speeds: &[(f64, f64)], target: f64) -> Option<f64> {
    speeds.windows(2).find_map(|w| {
        let ((g0, v0), (g1, v1)) = (w[0], w[1]);
        ((v0 - target) * (v1 - target) <= 0.0 && v0 != v1)
            .then(|| g0 + (target - v0) / (v1 - v0) * (g1 - g0))
    })
}
