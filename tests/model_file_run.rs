//! The model-file path of issue 17: `examples/crank_rocker_2s.json` run with its own
//! settings reaches 1e-6 rad at t = 2 s, and the run on tables matches the exact run
//! within the bound docs/model-file.md states.
#![cfg(feature = "serde")]

use linkdyn::integrate::{AdamsOptions, AdaptiveOptions, Dopri5Options};
use linkdyn::model::{Model, ModelFile};
use linkdyn::simulate::{Method, Simulation, SimulationOptions, Trajectory};

fn crank_rocker() -> Model {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/crank_rocker_2s.json");
    ModelFile::read(std::path::Path::new(path))
        .expect("the example reads")
        .build()
        .expect("the example builds")
}

fn run(model: &Model, method: Method) -> Trajectory {
    let options = SimulationOptions {
        method,
        ..model.options
    };
    Simulation::new(&model.eom, options)
        .unwrap()
        .run(model.initial)
        .unwrap()
}

/// θ(2 s), θ̇(2 s) of DOP853 at rtol = atol = 1e-14 (tests/dop853.rs checks it against
/// DOPRI5 and Adams at 1e-14: within 1.1e-10 rad).
fn reference(model: &Model) -> [f64; 2] {
    let tight = Dopri5Options {
        rtol: 1e-14,
        atol: [1e-14; 2],
        ..Default::default()
    };
    run(model, Method::Dop853(tight)).final_state
}

#[test]
fn the_file_settings_reach_1e_6_rad_at_2_s() {
    let model = crank_rocker();
    let exact = reference(&model);
    let run = Simulation::new(&model.eom, model.options)
        .unwrap()
        .run(model.initial)
        .unwrap();
    let error = (run.final_state[0] - exact[0]).abs();
    eprintln!(
        "file settings {:?}: θ(2 s) off by {error:.2e} rad, {:?}",
        model.options.method, run.stats
    );
    assert!(exact[0] > 300.0, "the crank turns: θ(2 s) = {}", exact[0]);
    assert!(error <= 1e-6, "{error:e} rad");
    assert!(run.relative_balance_error() < 1e-6);
}

/// The candidates of docs/model-file.md's table, printed: `cargo test --release --test
/// model_file_run -- --ignored --nocapture`.
#[test]
#[ignore]
fn candidates() {
    let model = crank_rocker();
    let exact = reference(&model);
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/crank_rocker_2s.json");
    let mut file = ModelFile::read(std::path::Path::new(path)).unwrap();
    file.run.table = Some(Default::default());
    let start = std::time::Instant::now();
    let tabulated = file.build().unwrap();
    let table = tabulated.table.as_ref().unwrap();
    println!(
        "table: {} intervals, {:?}, built in {:.1} ms",
        table.intervals(),
        table.errors(),
        start.elapsed().as_secs_f64() * 1e3
    );
    for rtol in [1e-8, 1e-9, 1e-10, 1e-11, 1e-12] {
        let pair = Dopri5Options {
            rtol,
            ..Default::default()
        };
        let adams = AdamsOptions {
            adaptive: pair,
            ..Default::default()
        };
        for (name, m) in [
            ("DOPRI5", Method::Dopri5(pair)),
            ("DOP853", Method::Dop853(pair)),
            ("Adams", Method::Adams(adams)),
        ] {
            let start = std::time::Instant::now();
            let t = run(&model, m);
            let ms = start.elapsed().as_secs_f64() * 1e3;
            let options = SimulationOptions {
                method: m,
                ..tabulated.options
            };
            let start = std::time::Instant::now();
            let on_tables = Simulation::new(&tabulated.eom, options)
                .unwrap()
                .with_table(table)
                .unwrap()
                .run(tabulated.initial)
                .unwrap();
            let tms = start.elapsed().as_secs_f64() * 1e3;
            println!(
                "| {rtol:.0e} | {name} | {} ({}, {}) | {ms:.1} ms | {:.1e} | {} ({}, {}) | {tms:.1} ms | {:.1e} |",
                t.stats.derivative_evaluations,
                t.stats.accepted,
                t.stats.rejected,
                (t.final_state[0] - exact[0]).abs(),
                on_tables.stats.derivative_evaluations,
                on_tables.stats.accepted,
                on_tables.stats.rejected,
                (on_tables.final_state[0] - exact[0]).abs()
            );
        }
    }
}

/// `run.table` (one periodic turn, tolerance ε = 1e-9 on I, C and M): the run on tables
/// ends within the bound docs/model-file.md states, ε·|θ(2 s) − θ₀| rad, of the exact run.
/// Both at Adams rtol 1e-12, whose own error (1.6e-10 rad, tests/dop853.rs) is well below
/// the bound, so the difference is the table's.
#[test]
fn the_run_on_tables_matches_the_exact_run_within_the_stated_bound() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/crank_rocker_2s.json");
    let mut file = ModelFile::read(std::path::Path::new(path)).unwrap();
    let tolerance = 1e-9;
    file.run.table = Some(linkdyn::model::TableSpec {
        tolerance,
        ..Default::default()
    });
    let tabulated = file.build().unwrap();
    let table = tabulated.table.as_ref().expect("a table was built");
    assert!(table.errors().max() <= tolerance, "{:?}", table.errors());
    let tight = Method::Adams(AdamsOptions {
        adaptive: AdaptiveOptions {
            rtol: 1e-12,
            ..Default::default()
        },
        ..Default::default()
    });
    let options = SimulationOptions {
        method: tight,
        ..tabulated.options
    };
    let on_tables = Simulation::new(&tabulated.eom, options)
        .unwrap()
        .with_table(table)
        .unwrap()
        .run(tabulated.initial)
        .unwrap();
    let exact = run(&crank_rocker(), tight);
    let travel = (exact.final_state[0] - tabulated.initial.theta).abs();
    let off = (on_tables.final_state[0] - exact.final_state[0]).abs();
    eprintln!(
        "table of {} intervals, errors {:?}: θ(2 s) off by {off:.2e} rad (bound {:.2e}); \
         evaluations {} and {}",
        table.intervals(),
        table.errors(),
        tolerance * travel,
        on_tables.stats.derivative_evaluations,
        exact.stats.derivative_evaluations
    );
    assert!(off <= tolerance * travel, "{off:e} rad");
    // The samples are exact solves at the tabulated run's states: the balance shows the
    // table's error, not the solver's.
    assert!(on_tables.relative_balance_error() < 1e-6);
    // The file's own run takes the table through `Model::simulation`.
    let default_run = tabulated
        .simulation()
        .unwrap()
        .run(tabulated.initial)
        .unwrap();
    let error = (default_run.final_state[0] - exact.final_state[0]).abs();
    assert!(error <= 1e-6, "{error:e} rad");
}
