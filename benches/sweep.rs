//! The 10 000-design kinematic sweep of `examples/leg_sweep.rs` (target ≤ 2 s on 2 cores):
//! the walking machine's gait figures over a 10⁴ grid of leg dimensions, across all cores.

use criterion::{criterion_group, criterion_main, Criterion};
use linkdyn::quadruped::MassAssumptions;
use linkdyn::quadruped::{kinematic_gait, CrankArrangement, LegDimensions, Machine};
use linkdyn::sweep::{sweep_grid, Axis, ParameterGrid};
use std::hint::black_box;
use std::time::Duration;

fn sweep(c: &mut Criterion) {
    let axis = |name, lo, hi| Axis::linspace(name, lo, hi, 10).expect("valid axis");
    let grid = ParameterGrid::new()
        .axis(axis("r2", 7.0e-3, 11.5e-3))
        .and_then(|g| g.axis(axis("r3_r5", 36.0e-3, 45.0e-3)))
        .and_then(|g| g.axis(axis("r4_r6", 21.0e-3, 30.0e-3)))
        .and_then(|g| g.axis(axis("r10", 40.0e-3, 49.0e-3)))
        .expect("10⁴ points");
    let mut g = c.benchmark_group("sweep");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(20));
    g.bench_function("leg_kinematics_10000_designs", |b| {
        b.iter(|| {
            let r = sweep_grid(&grid, |p| {
                let dims = LegDimensions {
                    r2: p[0],
                    r3: p[1],
                    r5: p[1],
                    r4: p[2],
                    r6: p[2],
                    r10: p[3],
                    ..LegDimensions::design_n()
                };
                Machine::new(dims, CrankArrangement::A, MassAssumptions::default())
                    .and_then(|m| kinematic_gait(&m, 0.0, 2.0, 1f64.to_radians()))
                    .map(|gait| gait.figures().advance_per_turn)
            });
            black_box(r.len())
        })
    });
    g.finish();
}

criterion_group!(benches, sweep);
criterion_main!(benches);
