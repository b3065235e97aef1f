//! Solve + kinematic coefficients per input angle: closed-form four-bar, generic four-bar
//! stepping from the previous θ, and the Jansen-type eight-bar leg.

use criterion::{criterion_group, criterion_main, Criterion};
use linkdyn::{reference, Assembly, Linkage};
use std::hint::black_box;
use std::time::Duration;

/// θ advances by this much per solve (rad), about 1000 solves per turn.
const STEP: f64 = std::f64::consts::TAU / 1000.0;

fn kinematics(c: &mut Criterion) {
    let (generic, closed) =
        reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).expect("assembles");
    let leg = reference::jansen_leg(&Default::default(), 0.0).expect("assembles");
    let mut g = c.benchmark_group("kinematics");
    g.measurement_time(Duration::from_secs(3))
        .sample_size(30)
        .warm_up_time(Duration::from_secs(1));

    let mut cfg = closed.configuration();
    let mut theta = 0.0;
    g.bench_function("four_bar_closed_form", |b| {
        b.iter(|| {
            theta += STEP;
            closed.solve(black_box(theta), &mut cfg).expect("solves");
            black_box(cfg.body(3).h_prime)
        })
    });

    let mut cfg = generic.configuration();
    let mut theta = 0.0;
    g.bench_function("four_bar_generic_from_previous", |b| {
        b.iter(|| {
            theta += STEP;
            generic.solve(black_box(theta), &mut cfg).expect("solves");
            black_box(cfg.body(3).h_prime)
        })
    });

    let mut cfg = leg.linkage.configuration();
    let mut theta = 0.0;
    g.bench_function("jansen_leg_from_previous", |b| {
        b.iter(|| {
            theta -= STEP;
            leg.linkage
                .solve(black_box(theta), &mut cfg)
                .expect("solves");
            black_box(leg.foot.kinematics(&cfg).h_prime)
        })
    });
    g.finish();
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
