//! The walking machine: one I, C, M evaluation of the whole 28-body machine (solve from
//! the previous θ included) and a 2 s walk with located touch-downs at rtol 1e-9.

use criterion::{criterion_group, criterion_main, Criterion};
use linkdyn::quadruped::{CrankArrangement, LegDimensions, Machine, MassAssumptions, WalkOptions};
use linkdyn::Linkage;
use std::hint::black_box;
use std::time::Duration;

fn quadruped(c: &mut Criterion) {
    let m = Machine::new(
        LegDimensions::design_n(),
        CrankArrangement::A,
        MassAssumptions::default(),
    )
    .expect("design N assembles");
    let support = m.support_leg(0.0).expect("a support foot");
    let sl = m
        .linkage(support, 0.0, 0.0, 0.0)
        .expect("the machine assembles");
    let eom = m
        .eom(sl.linkage.clone(), &WalkOptions::default())
        .expect("valid options");
    let mut cfg = sl.linkage.configuration();
    let mut g = c.benchmark_group("quadruped");
    g.measurement_time(Duration::from_secs(3))
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1));
    let mut theta = 0.0;
    g.bench_function("machine_icm", |b| {
        b.iter(|| {
            // Stay inside this support phase: sweep back and forth over 0.5 rad.
            theta -= 1e-3;
            if theta < -0.5 {
                theta = 0.0;
                cfg.invalidate();
            }
            black_box(
                eom.terms(0.0, black_box(theta), -30.0, &mut cfg)
                    .expect("solves"),
            )
        })
    });
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    g.bench_function("walk_2s_rtol1e-9", |b| {
        b.iter(|| {
            black_box(
                m.walk(&WalkOptions {
                    duration: 2.0,
                    ..Default::default()
                })
                .expect("walks")
                .steps,
            )
        })
    });
    g.finish();
}

criterion_group!(benches, quadruped);
criterion_main!(benches);
