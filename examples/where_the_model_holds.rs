//! Where the wooden horse's single-DOF model holds: a scan of the carriage's mass and
//! centre of gravity for walks whose support foot pushes on the ground (Fₙ ≥ 0) over the
//! whole steady cycle with a friction ratio |Fₜ/Fₙ| ≤ μ = 0.8 (issue 18, item 6).
//!
//! `cargo run --release --example where_the_model_holds` prints one row per mass
//! distribution (design N, arrangement A, 0.004 N·m on the crank shaft, 8 s from rest,
//! steady window t ≥ 4 s): the share of time the foot pulls, the largest pull, the share
//! of the pushing samples whose needed friction ratio is within μ (the definitions of
//! `wooden_horse`'s `validity`), the steady crank and carriage speeds, and the critical
//! slope (or that the machine does not start); then the designs that satisfy both
//! conditions while walking.

// The same validity figures as `wooden_horse` reports (one definition for both).
#[allow(dead_code)]
#[path = "wooden_horse/studies.rs"]
mod studies;

use linkdyn::quadruped::calibrate::{
    critical_slope, steady_crank_speed, steady_mean, CYCLE_SAMPLES,
};
use linkdyn::quadruped::*;
use linkdyn::Vec2;
use rayon::prelude::*;
use studies::{validity, Validity, MU};

const SETTLE: f64 = 4.0;

/// One mass distribution's run: its validity figures and speeds, or why it has none.
struct Row {
    mass: f64,
    cg_x: f64,
    /// None: the machine did not start (it stands still, so no steady walk to judge).
    walk: Option<(Validity, f64, f64)>,
    critical_slope_deg: f64,
}

fn row(mass: f64, cg_x: f64) -> Result<Row, linkdyn::Error> {
    let assumptions = MassAssumptions {
        carriage_mass: mass,
        carriage_cg: Vec2::new(cg_x, 0.0),
        ..Default::default()
    };
    let machine = Machine::new(LegDimensions::design_n(), CrankArrangement::A, assumptions)?;
    let walk = machine.walk(&WalkOptions {
        duration: 8.0,
        ..Default::default()
    })?;
    let crank = steady_crank_speed(&walk, SETTLE).map(|w| -w);
    let carriage = steady_mean(&walk, SETTLE, |s| s.carriage_velocity.x);
    let walked = match (crank, carriage) {
        (Some(w), Some(v)) if v > 0.05 => Some((validity(&walk, SETTLE), w, v)),
        _ => None,
    };
    Ok(Row {
        mass,
        cg_x,
        walk: walked,
        critical_slope_deg: critical_slope(&machine, CYCLE_SAMPLES)?.to_degrees(),
    })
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
    let cases: Vec<(f64, f64)> = masses
        .iter()
        .flat_map(|&m| cg_xs.iter().map(move |&x| (m, x)))
        .collect();
    let rows: Vec<_> = cases.par_iter().map(|&(m, x)| (m, x, row(m, x))).collect();
    println!(
        "{:>8} {:>9} {:>7} {:>9} {:>12} {:>9} {:>9} {:>9}",
        "mass kg", "cg x mm", "pulls", "max pull", "push, ≤ μ", "θ̇ rad/s", "v m/s", "γc deg"
    );
    let mut holds = Vec::new();
    for (m, x, r) in &rows {
        let r = match r {
            Ok(r) => r,
            Err(e) => {
                println!("{m:>8.4} {:>9.1}  no walk: {e}", 1e3 * x);
                continue;
            }
        };
        let (mass, cg) = (r.mass, 1e3 * r.cg_x);
        match &r.walk {
            None => println!(
                "{mass:>8.4} {cg:>9.1} {:>51} {:>9.2}",
                "does not start under 0.004 N·m", r.critical_slope_deg
            ),
            Some((v, w, speed)) => {
                println!(
                    "{mass:>8.4} {cg:>9.1} {:>6.1}% {:>8.2}N {:>11.1}% {w:>9.2} {speed:>9.3} {:>9.2}",
                    100.0 * v.pull_fraction,
                    v.largest_pull,
                    100.0 * v.within_mu_fraction,
                    r.critical_slope_deg
                );
                if v.pull_fraction == 0.0 && v.within_mu_fraction == 1.0 {
                    holds.push((mass, cg));
                }
            }
        }
    }
    println!(
        "walking designs whose foot pushes within μ = {MU} over the whole steady cycle: {}",
        holds.len()
    );
    for (m, x) in holds {
        println!("  {m} kg at {x:.1} mm");
    }
    Ok(())
}
