//! The tabulated walk: building the walking machine's tables, and 10 s of walking on them
//! at rtol 1e-9 with located touch-downs (target ≤ 3 ms).

use criterion::{criterion_group, criterion_main, Criterion};
use linkdyn::eom::TableOptions;
use linkdyn::quadruped::{CrankArrangement, LegDimensions, Machine, MassAssumptions};
use linkdyn::quadruped::{WalkOptions, WalkTables};
use std::hint::black_box;
use std::time::Duration;

/// Intervals per crank turn of the walk (within 1e-8 rad of the exact walk over 10 s).
const INTERVALS: usize = 16_384;
/// Intervals of the build bench (the build is linear in the intervals).
const BUILD_INTERVALS: usize = 1_024;

fn tabulated(c: &mut Criterion) {
    let m = Machine::new(
        LegDimensions::design_n(),
        CrankArrangement::A,
        MassAssumptions::default(),
    )
    .expect("design N assembles");
    let options = WalkOptions {
        duration: 10.0,
        ..Default::default()
    };
    let table = |intervals| TableOptions {
        intervals,
        ..Default::default()
    };
    let mut g = c.benchmark_group("tabulated");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    g.bench_function("build_tables_1024_intervals", |b| {
        b.iter(|| {
            black_box(
                WalkTables::new(&m, &options, &table(BUILD_INTERVALS))
                    .expect("tables build")
                    .intervals(),
            )
        })
    });
    let tables = WalkTables::new(&m, &options, &table(INTERVALS)).expect("tables build");
    g.bench_function("walk_10s_rtol1e-9_on_16384_interval_tables", |b| {
        b.iter(|| black_box(tables.walk(black_box(&options)).expect("walks").steps))
    });
    g.finish();
}

criterion_group!(benches, tabulated);
criterion_main!(benches);
