//! The walk on tables against the exact walk: accuracy and build time by intervals per crank
//! turn, then a torque sweep on one build. Prints the table of docs/performance.md.
//!
//! `cargo run --release --example tabulated_walk`

use linkdyn::eom::TableOptions;
use linkdyn::quadruped::{
    CrankArrangement, LegDimensions, Machine, MassAssumptions, WalkOptions, WalkTables,
};
use std::time::Instant;

fn main() -> Result<(), linkdyn::Error> {
    let m = Machine::new(
        LegDimensions::design_n(),
        CrankArrangement::A,
        MassAssumptions::default(),
    )?;
    let options = WalkOptions {
        duration: 10.0,
        ..Default::default()
    };
    let clock = Instant::now();
    let exact = m.walk(&options)?;
    println!(
        "exact 10 s walk: {:.2?}, {} steps, {} touch-downs",
        clock.elapsed(),
        exact.steps,
        exact.switches.len()
    );
    let fine = m.walk(&WalkOptions {
        rtol: 1e-12,
        ..options
    })?;
    let own = exact
        .samples
        .iter()
        .zip(&fine.samples)
        .map(|(a, b)| (a.theta - b.theta).abs())
        .fold(0.0, f64::max);
    println!("exact walk at rtol 1e-9 vs 1e-12: max |Δθ| {own:.1e} rad\n");
    println!("| intervals | build | I | C | M | foot height | I_sj | max |Δθ| rad | max |Δt_switch| s | steps |");
    let mut last = None;
    for intervals in [1024, 2048, 4096, 8192, 16384] {
        let clock = Instant::now();
        let table = TableOptions {
            intervals,
            ..Default::default()
        };
        let tables = WalkTables::new(&m, &options, &table)?;
        let build = clock.elapsed();
        let walk = tables.walk(&options)?;
        let dtheta = exact
            .samples
            .iter()
            .zip(&walk.samples)
            .map(|(a, b)| (a.theta - b.theta).abs())
            .fold(0.0, f64::max);
        let dt = exact
            .switches
            .iter()
            .zip(&walk.switches)
            .map(|(a, b)| (a.t - b.t).abs())
            .fold(0.0, f64::max);
        let e = tables.errors();
        let worst =
            |f: fn(&linkdyn::eom::TableErrors) -> f64| e.eom.iter().map(f).fold(0.0, f64::max);
        println!(
            "| {intervals} | {build:.2?} | {:.1e} | {:.1e} | {:.1e} | {:.1e} | {:.1e} | {dtheta:.1e} | {dt:.1e} | {} |",
            worst(|k| k.inertia),
            worst(|k| k.centripetal),
            worst(|k| k.moment),
            e.foot_height,
            e.cross_inertia,
            walk.steps
        );
        last = Some(tables);
    }
    if let Some(tables) = last {
        println!("\ntorque sweep on one build:");
        for torque in [0.003, 0.004, 0.005, 0.006] {
            let clock = Instant::now();
            let walk = tables.walk(&WalkOptions { torque, ..options })?;
            let turns = -walk.samples.last().map_or(0.0, |s| s.theta) / std::f64::consts::TAU;
            println!(
                "  {torque} N·m: {turns:.1} crank turns in 10 s, {} touch-downs ({:.2?})",
                walk.switches.len(),
                clock.elapsed()
            );
        }
    }
    Ok(())
}
