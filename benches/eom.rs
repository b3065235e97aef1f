//! Generalised EOM evaluation and integration: I, C, M (with the linkage solve) for the
//! closed-form and the generic four-bar and for the Jansen-type eight-bar leg, the EOM's
//! own share at a solved four-bar configuration, and one simulated second of a
//! motor-driven four-bar at rtol 1e-9 with DOPRI5 and with the Adams integrator.

use criterion::{criterion_group, criterion_main, Criterion};
use linkdyn::integrate::{
    Adams, AdamsOptions, AdaptiveOptions, Dopri5, Dopri5Options, OdeSystem, State,
};
use linkdyn::walking::jansen;
use linkdyn::{
    reference, Assembly, Configuration, GeneralisedEom, Gravity, Linkage, MassProperties, Torque,
    TorqueLaw, Vec2,
};
use std::hint::black_box;
use std::time::Duration;

/// θ advances by this much per evaluation (rad), about 1000 per turn.
const STEP: f64 = std::f64::consts::TAU / 1000.0;

fn bar(m: f64, len: f64) -> MassProperties {
    MassProperties::uniform_bar(m, Vec2::zeros(), Vec2::new(len, 0.0)).expect("valid")
}

/// The textbook crank–rocker (0.10, 0.03, 0.09, 0.07 m) with uniform bars, gravity and a
/// DC-motor drive T = 0.2(1 − ω/30) N·m on the crank.
fn four_bar_eom<L: Linkage>(linkage: L) -> GeneralisedEom<L> {
    let masses = vec![
        MassProperties::massless(),
        bar(0.1, 0.03),
        bar(0.3, 0.09),
        bar(0.2, 0.07),
    ];
    GeneralisedEom::new(linkage, masses)
        .and_then(|e| e.with_load(Gravity::down(9.81)?))
        .and_then(|e| {
            e.with_load(Torque::new(
                1,
                0,
                TorqueLaw::MotorLine {
                    stall_torque: 0.2,
                    no_load_speed: 30.0,
                },
            )?)
        })
        .expect("valid model")
}

struct Reduced<L: Linkage> {
    eom: GeneralisedEom<L>,
    cfg: Configuration,
}

impl<L: Linkage> OdeSystem for Reduced<L> {
    fn derivative(&mut self, t: f64, y: State) -> linkdyn::Result<State> {
        let terms = self.eom.terms(t, y[0], y[1], &mut self.cfg)?;
        Ok([y[1], terms.acceleration])
    }
}

fn eom(c: &mut Criterion) {
    let (generic, closed) =
        reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).expect("assembles");
    let leg = jansen::jansen_leg(&Default::default(), 0.0).expect("assembles");
    let mut g = c.benchmark_group("eom");
    g.measurement_time(Duration::from_secs(3))
        .sample_size(30)
        .warm_up_time(Duration::from_secs(1));

    let closed_eom = four_bar_eom(closed);
    let mut cfg = closed.configuration();
    let mut theta = 0.0;
    g.bench_function("four_bar_closed_form_terms", |b| {
        b.iter(|| {
            theta += STEP;
            let t = closed_eom
                .terms(0.0, black_box(theta), black_box(10.0), &mut cfg)
                .expect("solves");
            black_box(t.acceleration)
        })
    });

    // The EOM's own share, at a solved configuration: (I, C), and M of the two loads.
    let solved = closed.solve_new(1.0).expect("solves");
    g.bench_function("four_bar_inertia_terms_at", |b| {
        b.iter(|| black_box(closed_eom.inertia_terms(black_box(&solved))))
    });
    g.bench_function("four_bar_moment_at", |b| {
        b.iter(|| black_box(closed_eom.moment(0.0, black_box(10.0), black_box(&solved))))
    });

    let generic_eom = four_bar_eom(generic);
    let mut cfg = generic_eom.linkage().configuration();
    let mut theta = 0.0;
    g.bench_function("four_bar_generic_terms", |b| {
        b.iter(|| {
            theta += STEP;
            let t = generic_eom
                .terms(0.0, black_box(theta), black_box(10.0), &mut cfg)
                .expect("solves");
            black_box(t.acceleration)
        })
    });

    // Eight-bar leg: 6 × 4 mm wooden bars (650 kg/m³, as DESIGN §5), gravity, a drive.
    let rod = |len: f64| bar(650.0 * 0.006 * 0.004 * len, len);
    let d = jansen::JansenDimensions::default();
    let ternary = |a: f64, b: f64| MassProperties::combine(&[rod(a), rod(b)]);
    let masses = vec![
        MassProperties::massless(),
        rod(d.r2),
        rod(d.r3),
        ternary(d.r4, d.r7),
        rod(d.r5),
        rod(d.r6),
        rod(d.r8),
        ternary(d.r9, d.r10),
    ];
    let leg_eom = GeneralisedEom::new(leg.linkage, masses)
        .and_then(|e| e.with_load(Gravity::down(9.81)?))
        .and_then(|e| e.with_load(Torque::new(1, 0, TorqueLaw::Constant(0.004))?))
        .expect("valid model");
    let mut cfg = leg_eom.linkage().configuration();
    let mut theta = 0.0;
    g.bench_function("jansen_leg_terms", |b| {
        b.iter(|| {
            theta -= STEP;
            let t = leg_eom
                .terms(0.0, black_box(theta), black_box(-30.0), &mut cfg)
                .expect("solves");
            black_box(t.acceleration)
        })
    });

    let eom = four_bar_eom(closed);
    let cfg = closed.configuration();
    let mut sys = Reduced { eom, cfg };
    let mut dopri = Dopri5::new(Dopri5Options {
        rtol: 1e-9,
        atol: [1e-9, 1e-9],
        ..Default::default()
    })
    .expect("valid options");
    g.bench_function("four_bar_dopri5_one_second_rtol_1e-9", |b| {
        b.iter(|| {
            let out = dopri
                .integrate(&mut sys, 0.0, black_box([0.0, 20.0]), 1.0, |_| {})
                .expect("integrates");
            black_box(out.y)
        })
    });
    let mut adams = Adams::new(AdamsOptions {
        adaptive: AdaptiveOptions {
            rtol: 1e-9,
            atol: [1e-9, 1e-9],
            ..Default::default()
        },
        ..Default::default()
    })
    .expect("valid options");
    g.bench_function("four_bar_adams_one_second_rtol_1e-9", |b| {
        b.iter(|| {
            let out = adams
                .integrate(&mut sys, 0.0, black_box([0.0, 20.0]), 1.0, |_| {})
                .expect("integrates");
            black_box(out.y)
        })
    });
    g.finish();

    // Work counters of that run, for the report.
    let out = dopri
        .integrate(&mut sys, 0.0, [0.0, 20.0], 1.0, |_| {})
        .expect("integrates");
    let adams_out = adams
        .integrate(&mut sys, 0.0, [0.0, 20.0], 1.0, |_| {})
        .expect("integrates");
    for (name, out) in [("DOPRI5", out), ("Adams", adams_out)] {
        eprintln!(
            "four-bar, 1 s at rtol 1e-9, {name}: {} steps ({} rejected), {} derivative \
             evaluations, θ(1 s) = {:.9} rad, θ̇ = {:.9} rad/s",
            out.stats.accepted,
            out.stats.rejected,
            out.stats.derivative_evaluations,
            out.y[0],
            out.y[1]
        );
    }
}

criterion_group!(benches, eom);
criterion_main!(benches);
