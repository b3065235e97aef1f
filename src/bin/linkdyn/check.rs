//! `linkdyn check`: what the model's linkage can do, as a text report.

use crate::output::write_all;
use crate::{model, Failure};
use linkdyn::survey::Survey;
use linkdyn::{BranchSource, DyadKind, GrashofClass, InputInterval, Linkage, Orientation};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `linkdyn check`.
#[derive(clap::Args)]
pub struct Args {
    /// The model file (JSON; see docs/model-file.md).
    file: PathBuf,
    /// Write to FILE instead of stdout.
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
}

/// Runs `linkdyn check`.
pub fn run(args: Args) -> Result<(), Failure> {
    let path = &args.file;
    let file = model::read(path)?;
    let model = model::build(&file, path)?;
    let linkage = model.eom.linkage();
    let survey = Survey::of(linkage, model.initial.theta)
        .map_err(|e| Failure::run(format!("{}: {e}", path.display())))?;
    let unit = if linkage.input_joint().is_some_and(|j| {
        matches!(
            linkage.joints()[j.index()].kind,
            linkdyn::JointKind::Prismatic { .. }
        )
    }) {
        "m"
    } else {
        "rad"
    };
    let mut r = String::new();
    let _ = writeln!(r, "model: {}", file.name);
    if !file.description.is_empty() {
        let _ = writeln!(r, "description: {}", file.description.replace('\n', " "));
    }
    let t = survey.topology;
    let _ = writeln!(
        r,
        "mobility: F = 3(N - 1) - 2 J1 - J2 = 3({} - 1) - 2·{} - {} = {}",
        t.links, t.lower_pairs, t.higher_pairs, survey.mobility
    );
    let _ = writeln!(r, "grashof: {}", grashof(survey.grashof));
    let _ = writeln!(
        r,
        "input range: {}",
        range(survey.range, model.initial.theta, unit)
    );
    for d in &survey.dead_points {
        let _ = writeln!(r, "dead point: theta = {d} {unit}");
    }
    if survey.dead_points.is_empty() {
        let _ = writeln!(r, "dead points: none");
    }
    let (a, b) = survey.scanned;
    let _ = writeln!(r, "scanned for change points: theta in [{a}, {b}] {unit}");
    for c in &survey.change_points {
        let _ = writeln!(
            r,
            "change point: theta = {} {unit}, dyad at joint {} (pivots at joints {} and {})",
            c.theta, c.joint, c.pivots[0], c.pivots[1]
        );
    }
    if survey.change_points.is_empty() {
        let _ = writeln!(r, "change points: none");
    }
    if survey.branches.is_empty() {
        let _ = writeln!(
            r,
            "branches: none (no closed-form dyads; Newton keeps the branch)"
        );
    }
    for d in &survey.branches {
        let name = |b: linkdyn::BodyId| linkage.body_name(b.index()).to_string();
        let _ = writeln!(
            r,
            "branch: joint {}, {} dyad (pivots at joints {} and {}; bodies {} {:?} and {} {:?}): {}, {}",
            d.joint.index(),
            match d.kind {
                DyadKind::Rrr => "RRR",
                DyadKind::Rrp => "RRP",
            },
            d.pivots[0].index(),
            d.pivots[1].index(),
            d.bodies[0].index(),
            name(d.bodies[0]),
            d.bodies[1].index(),
            name(d.bodies[1]),
            match d.orientation {
                Orientation::CounterClockwise => "counter_clockwise",
                Orientation::Clockwise => "clockwise",
            },
            match d.source {
                BranchSource::Stated => "stated in the file",
                BranchSource::Pose => "read off the pose",
            }
        );
    }
    write_all(args.output.as_deref(), &r)
}

fn grashof(class: Option<GrashofClass>) -> &'static str {
    match class {
        None => "n/a (not a four-bar of revolute pairs driven at a ground pivot)",
        Some(GrashofClass::CrankRocker) => {
            "crank-rocker (s + l < p + q, the input is the shortest link)"
        }
        Some(GrashofClass::DoubleCrank) => {
            "double crank (s + l < p + q, the ground is the shortest link)"
        }
        Some(GrashofClass::DoubleRocker) => {
            "double rocker (s + l < p + q, the coupler is the shortest link)"
        }
        Some(GrashofClass::RockerCrank) => {
            "rocker-crank (s + l < p + q, the output is the shortest link)"
        }
        Some(GrashofClass::ChangePoint) => "change point (s + l = p + q: the linkage folds flat)",
        Some(GrashofClass::NonGrashof) => "non-Grashof (s + l > p + q: triple rocker)",
    }
}

fn range(r: InputInterval, theta: f64, unit: &str) -> String {
    let side = |v: Option<f64>| v.map_or("none found".to_string(), |v| format!("{v} {unit}"));
    match r {
        InputInterval::FullTurn => "full turn".into(),
        InputInterval::Limited { min, max } => {
            format!("limited: theta in [{min}, {max}] {unit} (the assembly at {theta} {unit})")
        }
        InputInterval::Unbounded {
            min: None,
            max: None,
        } => "unbounded: no dead point within the span marched (four turns each way for a crank, 100 length scales for a slider)".into(),
        InputInterval::Unbounded { min, max } => format!(
            "unbounded on one side: lower limit {}, upper limit {}",
            side(min),
            side(max)
        ),
    }
}
