//! `linkdyn forces`: joint reactions and the drive torque over a turn at a constant input
//! speed (inverse dynamics), CSV.

use crate::output::{self, write_failure};
use crate::{model, Failure};
use linkdyn::forces::ForceAnalysis;
use linkdyn::simulate::write_csv_row;
use linkdyn::{InputInterval, JointKind, Linkage};
use std::f64::consts::TAU;
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `linkdyn forces`.
#[derive(clap::Args)]
pub struct Args {
    /// The model file (JSON; see docs/model-file.md).
    file: PathBuf,
    /// The constant input speed θ̇, rad/s (m/s for a slider input); default the file's
    /// initial.omega.
    #[arg(long, value_name = "RAD_PER_S", allow_negative_numbers = true)]
    speed: Option<f64>,
    /// Rows over the turn (or over the input range where it is limited).
    #[arg(long, value_name = "N", default_value_t = 360)]
    steps: usize,
    /// Write to FILE instead of stdout.
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
}

/// Runs `linkdyn forces`.
pub fn run(args: Args) -> Result<(), Failure> {
    let path = &args.file;
    let file = model::read(path)?;
    let model = model::build(&file, path)?;
    let omega = args.speed.unwrap_or(model.initial.omega);
    if !omega.is_finite() {
        return Err(Failure::usage(format!(
            "--speed: must be finite, got {omega}"
        )));
    }
    if args.steps == 0 {
        return Err(Failure::usage("--steps: at least one row"));
    }
    let at = |e: linkdyn::Error| Failure::run(format!("{}: {e}", path.display()));
    let fa = ForceAnalysis::new(&model.eom).map_err(|e| model::fault(path, e))?;
    let linkage = model.eom.linkage();
    let joints = linkage.joints();
    let theta0 = model.initial.theta;
    let thetas: Vec<f64> = match linkage.input_range(theta0).map_err(at)? {
        InputInterval::Limited { min, max } => (0..=args.steps)
            .map(|k| min + (max - min) * k as f64 / args.steps as f64)
            .collect(),
        _ => (0..args.steps)
            .map(|k| theta0 + TAU * k as f64 / args.steps as f64)
            .collect(),
    };
    let slider = |j: usize| matches!(joints[j].kind, JointKind::Prismatic { .. });
    let unit = if slider(fa.drive_joint().index()) {
        "m"
    } else {
        "rad"
    };
    let mut names = vec![
        format!("theta_{unit}"),
        format!("omega_{unit}_s"),
        if unit == "m" { "drive_N" } else { "drive_Nm" }.to_string(),
    ];
    for j in 0..joints.len() {
        names.push(format!("joint{j}_fx_N"));
        names.push(format!("joint{j}_fy_N"));
        if slider(j) {
            names.push(format!("joint{j}_moment_Nm"));
        }
    }
    let mut out = output::open(args.output.as_deref())?;
    writeln!(out, "{}", names.join(",")).map_err(write_failure)?;
    let mut cfg = linkage.configuration();
    linkage.solve(theta0, &mut cfg).map_err(at)?;
    let mut r = fa.workspace();
    let mut row = Vec::with_capacity(names.len());
    let t = model.initial.t;
    let mut failure = None;
    for theta in thetas {
        let done = linkage
            .solve(theta, &mut cfg)
            .and_then(|()| fa.reactions_into(t, omega, 0.0, &cfg, &mut r))
            .and_then(|()| fa.inverse_dynamics(t, omega, 0.0, &cfg));
        let drive = match done {
            Ok(d) => d,
            Err(e) => {
                failure = Some(at(e));
                break;
            }
        };
        row.clear();
        row.extend([theta, omega, drive]);
        for j in r.joints() {
            row.extend([j.force.x, j.force.y]);
            if matches!(j.kind, JointKind::Prismatic { .. }) {
                row.push(j.moment);
            }
        }
        write_csv_row(&mut out, &row).map_err(write_failure)?;
    }
    out.flush().map_err(write_failure)?;
    failure.map_or(Ok(()), Err)
}
