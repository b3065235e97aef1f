//! The walking machine: one I, C, M evaluation of the whole 28-body machine (solve from
//! the previous θ included; issue 7 target ≤ 1.5 µs), structural and forced-Newton paths,
//! and 10 s of walking with located touch-downs at rtol 1e-9 (target ≤ 20 ms), with DOPRI5
//! and with the Adams integrator.

use criterion::{criterion_group, criterion_main, Criterion};
use linkdyn::quadruped::{
    CrankArrangement, LegDimensions, Machine, MassAssumptions, WalkIntegrator, WalkOptions,
};
use linkdyn::{Linkage, SolveMethod, SolverOptions};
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
    let mut g = c.benchmark_group("quadruped");
    g.measurement_time(Duration::from_secs(3))
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1));
    let newton = sl.linkage.clone().with_options(SolverOptions {
        method: SolveMethod::Newton,
        ..Default::default()
    });
    for (name, pl) in [
        ("machine_icm", sl.linkage.clone()),
        ("machine_icm_newton", newton),
    ] {
        let eom = m.eom(pl, &WalkOptions::default()).expect("valid options");
        let mut cfg = eom.linkage().configuration();
        let mut theta = 0.0;
        g.bench_function(name, |b| {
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
    }
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    // The same walk with the Adams integrator beside DOPRI5 (the case).
    for (name, integrator) in [
        ("walk_10s_rtol1e-9_events", WalkIntegrator::Dopri5),
        ("walk_10s_rtol1e-9_events_adams", WalkIntegrator::Adams),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                black_box(
                    m.walk(&WalkOptions {
                        duration: 10.0,
                        rtol: 1e-9,
                        integrator,
                        ..Default::default()
                    })
                    .expect("walks")
                    .steps,
                )
            })
        });
    }
    g.finish();
}

criterion_group!(benches, quadruped);
criterion_main!(benches);
