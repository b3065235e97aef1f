//! Simulates a model file and prints CSV on stdout.
//!
//! ```text
//! cargo run --release --example simulate -- MODEL.json [--duration S] [--dt S]
//! ```
//!
//! Columns: `t,theta,omega,alpha,kinetic,potential,impact_loss,balance_error`, then
//! `work_<load>` for every load (s, rad, rad/s, rad/s², J). `--duration` and `--dt` (the
//! output interval) override the file's `run` settings. A malformed or inconsistent file
//! or a bad flag prints one error line naming the field (line and column for a JSON syntax
//! error) on stderr and exits with status 2; a run that fails part-way (a dead point, a
//! step-size underflow) prints its error on stderr and exits with status 1. Only stdout is
//! written, so no file is left behind that looks complete.

use linkdyn::model::ModelFile;
use std::io::Write;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let code = run(&args, &mut out, &mut std::io::stderr());
    std::process::exit(code);
}

const USAGE: &str = "usage: simulate MODEL.json [--duration S] [--dt S]";

/// A command-line fault: one line for stderr, and the exit status.
struct Fault {
    status: i32,
    message: String,
}

fn usage_fault(message: String) -> Fault {
    Fault {
        status: 2,
        message: format!("{message} ({USAGE})"),
    }
}

struct Args {
    path: String,
    duration: Option<f64>,
    dt: Option<f64>,
}

fn parse_args(args: &[String]) -> Result<Args, Fault> {
    let mut path = None;
    let mut duration = None;
    let mut dt = None;
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--duration" | "--dt" => {
                let Some(v) = it.next() else {
                    return Err(usage_fault(format!("{a}: missing value")));
                };
                let x: f64 = v
                    .parse()
                    .map_err(|_| usage_fault(format!("{a}: not a number: {v:?}")))?;
                let ok = if a == "--dt" {
                    x.is_finite() && x > 0.0
                } else {
                    x.is_finite() && x >= 0.0
                };
                if !ok {
                    let want = if a == "--dt" { "> 0" } else { "≥ 0" };
                    return Err(usage_fault(format!(
                        "{a}: must be finite and {want}, got {v}"
                    )));
                }
                if a == "--dt" {
                    dt = Some(x);
                } else {
                    duration = Some(x);
                }
            }
            flag if flag.starts_with("--") => {
                return Err(usage_fault(format!("unknown flag {flag}")));
            }
            file if path.is_none() => path = Some(file.to_string()),
            extra => return Err(usage_fault(format!("unexpected argument {extra:?}"))),
        }
    }
    let Some(path) = path else {
        return Err(usage_fault("missing MODEL.json".into()));
    };
    Ok(Args { path, duration, dt })
}

/// Runs the command line `args` (without the program name), writing CSV to `out` and at
/// most one error line to `err`; returns the exit status.
pub fn run(args: &[String], out: &mut dyn Write, err: &mut dyn Write) -> i32 {
    if args.iter().any(|a| a == "--help" || a == "-h") {
        let _ = writeln!(out, "{USAGE}");
        return 0;
    }
    match simulate(args, out) {
        Ok(()) => 0,
        Err(f) => {
            let line = f.message.replace('\n', " ");
            let _ = writeln!(err, "simulate: {line}");
            f.status
        }
    }
}

fn simulate(args: &[String], out: &mut dyn Write) -> Result<(), Fault> {
    let args = parse_args(args)?;
    let file_fault = |e: linkdyn::Error| Fault {
        status: 2,
        message: format!("{}: {e}", args.path),
    };
    let mut file = ModelFile::read(std::path::Path::new(&args.path)).map_err(file_fault)?;
    if let Some(d) = args.duration {
        file.run.duration = d;
    }
    if let Some(dt) = args.dt {
        file.run.output_interval = dt;
    }
    let model = file.build().map_err(file_fault)?;
    let sim = model.simulation().map_err(file_fault)?;
    let io_fault = |e: std::io::Error| Fault {
        status: 1,
        message: format!("writing CSV: {e}"),
    };
    let mut header =
        String::from("t,theta,omega,alpha,kinetic,potential,impact_loss,balance_error");
    let names: Vec<String> = model.eom.loads().iter().map(|l| l.name()).collect();
    for (k, name) in names.iter().enumerate() {
        let repeated = names.iter().filter(|n| *n == name).count() > 1;
        if repeated {
            header.push_str(&format!(",work_{name}_{k}"));
        } else {
            header.push_str(&format!(",work_{name}"));
        }
    }
    writeln!(out, "{header}").map_err(io_fault)?;
    let mut write_error = None;
    let result = sim.run_with(model.initial, |s| {
        if write_error.is_some() {
            return;
        }
        let mut line = format!(
            "{},{},{},{},{},{},{},{}",
            s.t, s.theta, s.omega, s.alpha, s.kinetic, s.potential, s.impact_loss, s.balance_error
        );
        for w in &s.work {
            line.push_str(&format!(",{w}"));
        }
        if let Err(e) = writeln!(out, "{line}") {
            write_error = Some(e);
        }
    });
    if let Some(e) = write_error {
        return Err(io_fault(e));
    }
    out.flush().map_err(io_fault)?;
    result.map(|_| ()).map_err(|f| Fault {
        status: 1,
        message: format!("{}: {f}", args.path),
    })
}
