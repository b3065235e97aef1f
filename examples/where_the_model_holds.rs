//! Where the wooden horse's single-DOF model holds: a scan of the carriage's mass, its
//! centre of gravity (x and height) and a viscous bearing friction on the crank for walks
//! whose support foot pushes on the ground (Fₙ ≥ 0) over the whole steady cycle with a
//! friction ratio |Fₜ/Fₙ| ≤ μ = 0.8 (issue 18, item 6).
//!
//! `cargo run --release --example where_the_model_holds` runs each case (design N,
//! arrangement A, 0.004 N·m on the crank shaft): 3 s from rest to see whether the drive
//! starts it, then its periodic orbit (the steady cycle, `Machine::periodic_orbit`), judged
//! over one turn by the definitions of `wooden_horse`'s `validity`, and its critical slope.
//! It prints the cases that walk (the share of the turn the foot pulls, the largest pull,
//! the share of the pushing samples within μ, the crank and carriage speeds), the count of
//! those that do not start, and then every case where the model holds, with the paper's
//! other figures there: the critical slope and the downhill speed without torque 1° above
//! it.

// The same validity figures as `wooden_horse` reports (one definition for both).
#[allow(dead_code)]
#[path = "wooden_horse/studies.rs"]
mod studies;

use linkdyn::quadruped::calibrate::{critical_slope, CYCLE_SAMPLES};
use linkdyn::quadruped::*;
use linkdyn::Vec2;
use rayon::prelude::*;
use studies::{validity, Validity, MU};

/// One case of the scan.
#[derive(Debug, Clone, Copy)]
struct Case {
    /// Carriage mass, kg.
    mass: f64,
    /// Its centre of gravity in the frame, m (y: height above the crank axis).
    cg: Vec2,
    /// Viscous bearing friction on the crank, N·m·s/rad.
    friction: f64,
}

/// What a case does: its steady walk's validity and speeds (θ̇ rad/s, v m/s), or None when
/// the drive does not start it; its critical slope, deg.
struct Row {
    walk: Option<(Validity, f64, f64)>,
    critical_slope_deg: f64,
}

fn machine(case: Case) -> Result<Machine, linkdyn::Error> {
    let assumptions = MassAssumptions {
        carriage_mass: case.mass,
        carriage_cg: case.cg,
        ..Default::default()
    };
    Machine::new(LegDimensions::design_n(), CrankArrangement::A, assumptions)
}

fn options(case: Case) -> WalkOptions {
    WalkOptions {
        bearing_friction: case.friction,
        ..Default::default()
    }
}

fn row(case: Case) -> Result<Row, linkdyn::Error> {
    let m = machine(case)?;
    let critical_slope_deg = critical_slope(&m, CYCLE_SAMPLES)?.to_degrees();
    let start = m.walk(&WalkOptions {
        duration: 3.0,
        ..options(case)
    })?;
    let last = start.samples.last().map_or(0.0, |s| s.omega);
    let started = start.stalled.is_none() && start.samples.last().is_some_and(|s| s.theta < -6.3);
    let walk = if started && last < 0.0 {
        let orbit = m.periodic_orbit(&options(case), last, 1e-10)?;
        let v = orbit.carriage_speed;
        (v > 0.05).then(|| (validity(&orbit.walk, 0.0), -orbit.crank.mean_speed, v))
    } else {
        None
    };
    Ok(Row {
        walk,
        critical_slope_deg,
    })
}

/// The downhill speed without torque at `slope_deg`, m/s (None: no steady walk there).
fn downhill(case: Case, slope_deg: f64) -> Option<f64> {
    let m = machine(case).ok()?;
    let o = WalkOptions {
        torque: 0.0,
        slope: slope_deg.to_radians(),
        ..options(case)
    };
    Some(m.periodic_orbit(&o, -20.0, 1e-10).ok()?.carriage_speed)
}

fn main() -> Result<(), linkdyn::Error> {
    let masses = [0.2, DEFAULT_CARRIAGE_MASS, 0.5, 0.7, 1.0];
    let cg_xs = [
        DEFAULT_CARRIAGE_CG_X,
        -0.09,
        -0.08,
        -0.075,
        -0.07,
        -0.06,
        -0.045,
        -0.03,
    ];
    let cg_ys = [0.0, -0.02, 0.02];
    let frictions = [0.0, 2.5e-5, 5e-5, 1e-4];
    let mut cases = Vec::new();
    for &mass in &masses {
        for &x in &cg_xs {
            for &y in &cg_ys {
                for &friction in &frictions {
                    let cg = Vec2::new(x, y);
                    cases.push(Case { mass, cg, friction });
                }
            }
        }
    }
    let rows: Vec<_> = cases.par_iter().map(|&c| (c, row(c))).collect();
    println!(
        "{:>8} {:>8} {:>8} {:>10} {:>7} {:>9} {:>10} {:>9} {:>7} {:>7}",
        "mass kg",
        "cg x mm",
        "cg y mm",
        "c N·m·s",
        "pulls",
        "max pull",
        "push ≤ μ",
        "θ̇ rad/s",
        "v m/s",
        "γc deg"
    );
    let (mut holds, mut idle) = (Vec::new(), 0);
    for (c, r) in &rows {
        let r = match r {
            Ok(r) => r,
            Err(e) => {
                println!("{c:?}: no walk: {e}");
                continue;
            }
        };
        let Some((v, w, speed)) = &r.walk else {
            idle += 1;
            continue;
        };
        println!(
            "{:>8.4} {:>8.1} {:>8.1} {:>10.1e} {:>6.1}% {:>8.2}N {:>9.1}% {w:>9.2} {speed:>7.3} {:>7.2}",
            c.mass,
            1e3 * c.cg.x,
            1e3 * c.cg.y,
            c.friction,
            100.0 * v.pull_fraction,
            v.largest_pull,
            100.0 * v.within_mu_fraction,
            r.critical_slope_deg
        );
        if v.pull_fraction == 0.0 && v.within_mu_fraction == 1.0 {
            holds.push((*c, *w, *speed, r.critical_slope_deg));
        }
    }
    println!(
        "cases that do not start under 0.004 N·m (or stall): {idle} of {}",
        rows.len()
    );
    println!(
        "walking cases whose foot pushes within μ = {MU} over the whole steady cycle: {}",
        holds.len()
    );
    for (c, w, v, g) in holds {
        let down = downhill(c, g + 1.0).map_or("none".into(), |v| format!("{v:.3} m/s"));
        println!(
            "  {} kg, cg ({:.1}, {:.1}) mm, c = {:.1e} N·m·s/rad: {w:.2} rad/s, {v:.3} m/s, \
             critical slope {g:.2}°, downhill without torque at {:.2}°: {down}",
            c.mass,
            1e3 * c.cg.x,
            1e3 * c.cg.y,
            c.friction,
            g + 1.0
        );
    }
    Ok(())
}
