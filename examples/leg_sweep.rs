//! A 10 000-design sweep of the walking machine's leg: the kinematic figures of every
//! design of a 10 × 10 × 10 × 10 grid around design N, across all cores.
//!
//! ```text
//! cargo run --release --example leg_sweep [-- --out PATH]
//! ```
//!
//! Axes (Table 1's symbols, mm): crank r2 7–11.5, couplers r3 = r5 36–45, rockers
//! r4 = r6 21–30, foot arm r10 40–49, ten values each, design N (9, 40, 25, 45) among
//! them; everything else as design N, crank arrangement A. For each design: advance per
//! crank turn, stride height, pitch range, crank-shaft height range and the support
//! sequence over two crank turns of the kinematic gait (1° steps, touch-downs located to
//! 1e-12 rad), or the reason it cannot walk. Writes CSV (default
//! `target/leg_sweep/sweep.csv`, written to a temporary file and renamed, so a failed run
//! never leaves a complete-looking file) and prints a summary.

use linkdyn::quadruped::{kinematic_gait, CrankArrangement, GaitFigures, LegDimensions};
use linkdyn::quadruped::{Machine, MassAssumptions};
use linkdyn::sweep::{sweep_grid, Axis, ParameterGrid};
use std::error::Error;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

fn figures(p: &[f64]) -> linkdyn::Result<GaitFigures> {
    let mm = 1e-3;
    let dims = LegDimensions {
        r2: p[0] * mm,
        r3: p[1] * mm,
        r5: p[1] * mm,
        r4: p[2] * mm,
        r6: p[2] * mm,
        r10: p[3] * mm,
        ..LegDimensions::design_n()
    };
    let machine = Machine::new(dims, CrankArrangement::A, MassAssumptions::default())?;
    Ok(kinematic_gait(&machine, 0.0, 2.0, 1f64.to_radians())?.figures())
}

fn main() -> Result<(), Box<dyn Error>> {
    let mut out = PathBuf::from("target/leg_sweep/sweep.csv");
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = args.next().ok_or("--out needs a path")?.into(),
            _ => return Err(format!("unknown argument `{a}` (expected --out PATH)").into()),
        }
    }
    let grid = ParameterGrid::new()
        .axis(Axis::linspace("r2_mm", 7.0, 11.5, 10)?)?
        .axis(Axis::linspace("r3_r5_mm", 36.0, 45.0, 10)?)?
        .axis(Axis::linspace("r4_r6_mm", 21.0, 30.0, 10)?)?
        .axis(Axis::linspace("r10_mm", 40.0, 49.0, 10)?)?;

    let start = Instant::now();
    let results = sweep_grid(&grid, figures);
    let elapsed = start.elapsed();

    let mut csv = String::from(
        "r2_mm,r3_r5_mm,r4_r6_mm,r10_mm,advance_m,stride_height_m,pitch_min_deg,\
         pitch_max_deg,crank_height_min_m,crank_height_max_m,support_sequence,error\n",
    );
    let (mut walking, mut best): (usize, Option<(f64, usize)>) = (0, None);
    let mut lf_lr_rf_rr = 0;
    for (i, r) in results.iter().enumerate() {
        let p = grid.point(i).ok_or("grid index")?;
        write!(csv, "{},{},{},{},", p[0], p[1], p[2], p[3])?;
        match r {
            Ok(f) => {
                walking += 1;
                let seq: Vec<&str> = f
                    .support_sequence
                    .iter()
                    .map(|l| l.abbreviation())
                    .collect();
                if seq == ["LF", "LR", "RF", "RR"] {
                    lf_lr_rf_rr += 1;
                }
                if best.is_none_or(|(a, _)| f.advance_per_turn > a) {
                    best = Some((f.advance_per_turn, i));
                }
                writeln!(
                    csv,
                    "{},{},{},{},{},{},{},",
                    f.advance_per_turn,
                    f.stride_height,
                    f.pitch_deg.0,
                    f.pitch_deg.1,
                    f.crank_height.0,
                    f.crank_height.1,
                    seq.join(" ")
                )?;
            }
            Err(e) => {
                // Quote the message: it may contain commas.
                writeln!(csv, ",,,,,,,\"{}\"", e.to_string().replace('"', "'"))?;
            }
        }
    }
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let tmp = out.with_extension("csv.tmp");
    std::fs::write(&tmp, csv)?;
    std::fs::rename(&tmp, &out)?;

    println!(
        "{} designs in {:.3} s ({} threads): {} walk, {} with the support order LF LR RF RR",
        grid.len(),
        elapsed.as_secs_f64(),
        threads(),
        walking,
        lf_lr_rf_rr
    );
    if let Some((adv, i)) = best {
        let p = grid.point(i).ok_or("grid index")?;
        println!(
            "largest advance per turn: {:.4} m at r2 = {:.2}, r3 = r5 = {:.2}, r4 = r6 = {:.2}, r10 = {:.2} mm",
            adv, p[0], p[1], p[2], p[3]
        );
    }
    let n = (0..grid.len()).find(|&i| grid.point(i).is_some_and(|p| p == [9.0, 40.0, 25.0, 45.0]));
    if let Some(Ok(f)) = n.map(|i| &results[i]) {
        println!(
            "design N: advance {:.4} m, stride height {:.4} m, pitch {:.3}…{:.3}°",
            f.advance_per_turn, f.stride_height, f.pitch_deg.0, f.pitch_deg.1
        );
    }
    println!("CSV: {}", out.display());
    Ok(())
}

#[cfg(feature = "parallel")]
fn threads() -> usize {
    rayon::current_num_threads()
}

#[cfg(not(feature = "parallel"))]
fn threads() -> usize {
    1
}
