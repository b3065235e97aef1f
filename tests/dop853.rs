//! What is DOP853's own: its order (8 at the step ends, 7 for the dense output) on a
//! nonlinear problem with a known solution, and its work against DOPRI5 and Adams on the
//! crank–rocker of `examples/crank_rocker_2s.json`. The checks every integrator shares
//! (events, resets, guards) run for it in tests/integrate.rs; Hairer's Arenstorf orbit,
//! four-dimensional, is a unit test of `integrate::dop853`.

use std::f64::consts::PI;

use linkdyn::integrate::{Dop853, Dopri5Options, EventAction, OdeSystem, Report, State, StepView};
#[cfg(feature = "serde")] // model files
use linkdyn::model::ModelFile;
#[cfg(feature = "serde")] // model files
use linkdyn::simulate::{Method, Simulation, SimulationOptions, Trajectory};
use linkdyn::Result;

/// θ′ = 1 + θ², θ̇′ = −θ θ̇ from (0, 1): θ = tan t, θ̇ = cos t (nonlinear, coupled).
struct Riccati;
impl OdeSystem for Riccati {
    fn derivative(&mut self, _t: f64, y: State) -> Result<State> {
        Ok([1.0 + y[0] * y[0], -y[0] * y[1]])
    }
}

fn exact(t: f64) -> State {
    [t.tan(), t.cos()]
}

/// DOP853 held to steps of exactly `h` (s): the tolerance is so loose that every step is
/// accepted, and `max_step` stops the controller from growing it.
fn fixed(h: f64) -> Dop853 {
    Dop853::new(Dopri5Options {
        rtol: 1.0,
        atol: [1e6; 2],
        initial_step: Some(h),
        max_step: h,
        ..Default::default()
    })
    .expect("valid options")
}

fn max_error(y: State, ex: State) -> f64 {
    (y[0] - ex[0]).abs().max((y[1] - ex[1]).abs())
}

/// `v` as "[1.2e-3, 4.5e-6]".
fn sci(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:.2e}")).collect();
    format!("[{}]", items.join(", "))
}

/// The observed orders log₂(eₖ / eₖ₊₁) of successive errors at halved steps.
fn slopes(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

#[test]
fn fixed_steps_converge_at_order_eight() {
    let t_end = 1.0;
    let errors: Vec<f64> = [1.0 / 4.0, 1.0 / 8.0, 1.0 / 16.0]
        .iter()
        .map(|&h| {
            let out = fixed(h)
                .integrate(&mut Riccati, 0.0, [0.0, 1.0], t_end, |_| {})
                .unwrap();
            assert_eq!(out.stats.accepted, (t_end / h).round() as usize);
            max_error(out.y, exact(t_end))
        })
        .collect();
    let slopes = slopes(&errors);
    eprintln!(
        "DOP853, fixed steps 1/4 … 1/16 s: errors {}, orders {slopes:.2?}",
        sci(&errors)
    );
    for s in &slopes {
        assert!(
            (*s - 8.0).abs() < 0.6,
            "orders {slopes:?}, errors {}",
            sci(&errors)
        );
    }
}

/// One step of size h from the exact state at t0 = 0.3 s: the local error at the step end
/// is O(h⁹) (order 8), inside the step that of the dense output, O(h⁸) (order 7): a
/// 4th-order interpolant (DOPRI5's) would show slopes of 5 inside.
#[test]
fn dense_output_is_of_order_seven() {
    let t0 = 0.3;
    let mut inside = Vec::new();
    let mut at_end = Vec::new();
    for h in [0.2, 0.1, 0.05] {
        let mut step: Option<StepView> = None;
        fixed(h)
            .integrate(&mut Riccati, t0, exact(t0), t0 + h, |r| {
                if let Report::Step(s) = r {
                    step = Some(*s);
                }
            })
            .unwrap();
        let s = step.expect("one step");
        let worst = (1..8)
            .map(|j| {
                let t = t0 + h * f64::from(j) / 8.0;
                max_error(s.interpolate(t), exact(t))
            })
            .fold(0.0, f64::max);
        inside.push(worst);
        at_end.push(max_error(s.y1(), exact(t0 + h)));
    }
    let (dense, end) = (slopes(&inside), slopes(&at_end));
    eprintln!(
        "DOP853, one step h = 0.2, 0.1, 0.05 s: dense output errors {} (slopes {dense:.2?}), \
         step end {} (slopes {end:.2?})",
        sci(&inside),
        sci(&at_end)
    );
    for s in &dense {
        assert!((*s - 8.0).abs() < 0.6, "dense slopes {dense:?}");
    }
    // The step end at h = 0.05 s is at round-off (≈ 1e-16): only the first halving counts.
    assert!((end[0] - 9.0).abs() < 0.7, "step-end slopes {end:?}");
}

/// θ = cos 2t crosses 0.5 at π/6 + kπ/2 … : at rtol 1e-13 the solution's own error is
/// far below the event tolerance, so the located times are within that tolerance
/// (1e-12 s) of the exact ones.
#[test]
fn events_are_located_to_the_event_tolerance() {
    struct Level;
    impl OdeSystem for Level {
        fn derivative(&mut self, _t: f64, y: State) -> Result<State> {
            Ok([y[1], -4.0 * y[0]])
        }
        fn event_count(&self) -> usize {
            1
        }
        fn events(&mut self, _t: f64, y: State, out: &mut [f64]) -> Result<()> {
            out[0] = y[0] - 0.5;
            Ok(())
        }
        fn on_event(&mut self, _i: usize, _t: f64, _y: State) -> Result<EventAction> {
            Ok(EventAction::Continue)
        }
    }
    let options = Dopri5Options {
        rtol: 1e-13,
        atol: [1e-15; 2],
        ..Default::default()
    };
    let mut times = Vec::new();
    Dop853::new(options)
        .unwrap()
        .integrate(&mut Level, 0.0, [1.0, 0.0], 3.0 * PI, |r| {
            if let Report::Event(e) = r {
                times.push(e.t);
            }
        })
        .unwrap();
    let mut expected: Vec<f64> = (0..3)
        .flat_map(|k| [PI / 6.0, 5.0 * PI / 6.0].map(|t| t + k as f64 * PI))
        .collect();
    expected.sort_by(f64::total_cmp);
    assert_eq!(times.len(), expected.len(), "{times:?}");
    let worst = times
        .iter()
        .zip(&expected)
        .map(|(t, e)| (t - e).abs())
        .fold(0.0, f64::max);
    eprintln!("DOP853 rtol 1e-13: crossings of cos 2t = 0.5 within {worst:.2e} s");
    assert!(worst <= 1e-12, "{times:?} vs {expected:?}");
}

// ---------------------------------------------------------------------------------------
// The crank–rocker of examples/crank_rocker_2s.json: uniform rods, constant crank torque,
// gravity, 2 s from rest.

#[cfg(feature = "serde")]
fn crank_rocker() -> linkdyn::model::Model {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/crank_rocker_2s.json");
    ModelFile::read(std::path::Path::new(path))
        .expect("the example reads")
        .build()
        .expect("the example builds")
}

#[cfg(feature = "serde")]
fn run(model: &linkdyn::model::Model, method: Method) -> Trajectory {
    let options = SimulationOptions {
        method,
        ..model.options
    };
    Simulation::new(&model.eom, options)
        .unwrap()
        .run(model.initial)
        .unwrap()
}

#[cfg(feature = "serde")]
fn pair(rtol: f64) -> Dopri5Options {
    Dopri5Options {
        rtol,
        atol: [rtol; 2],
        ..Default::default()
    }
}

#[test]
#[cfg(feature = "serde")]
fn crank_rocker_agrees_with_dopri5_and_takes_fewer_evaluations() {
    let model = crank_rocker();
    let dop853 = run(&model, Method::Dop853(pair(1e-12)));
    let dopri5 = run(&model, Method::Dopri5(pair(1e-12)));
    assert_eq!(dop853.samples.len(), dopri5.samples.len());
    let mut worst = [0.0_f64; 2];
    for (a, b) in dop853.samples.iter().zip(&dopri5.samples) {
        assert_eq!(a.t, b.t);
        worst[0] = worst[0].max((a.theta - b.theta).abs() / b.theta.abs().max(1.0));
        worst[1] = worst[1].max((a.omega - b.omega).abs() / b.omega.abs().max(1.0));
    }
    eprintln!(
        "crank-rocker, rtol 1e-12: DOP853 and DOPRI5 differ by {} (relative θ, θ̇); \
         evaluations {} and {}",
        sci(&worst),
        dop853.stats.derivative_evaluations,
        dopri5.stats.derivative_evaluations
    );
    // Both are within 1e-8 rad and 1e-6 rad/s of the reference at 2 s (the table of
    // docs/performance.md): θ̈ swings by ±3.5e4 rad/s² within a turn, so a phase off by
    // 1e-11 s is 3.5e-7 rad/s.
    assert!(worst[0] < 1e-10 && worst[1] < 1e-8, "{}", sci(&worst));
    let last = dop853.samples.last().unwrap();
    assert!(
        last.theta > 100.0,
        "the crank turns: θ(2 s) = {}",
        last.theta
    );
    let dop853 = run(&model, Method::Dop853(pair(1e-10)));
    let dopri5 = run(&model, Method::Dopri5(pair(1e-10)));
    let (a, b) = (
        dop853.stats.derivative_evaluations,
        dopri5.stats.derivative_evaluations,
    );
    eprintln!("crank-rocker, rtol 1e-10: DOP853 {a} evaluations, DOPRI5 {b}");
    assert!(
        a < b,
        "DOP853 {:?}, DOPRI5 {:?}",
        dop853.stats,
        dopri5.stats
    );
}

/// The table of docs/performance.md, § DOP853: evaluations and error at t = 2 s of the
/// three adaptive integrators (atol = rtol), against DOP853 at rtol 1e-14, itself checked
/// against DOPRI5 and Adams at 1e-14 (DOP853 at 1e-13 is 7e-10 rad off them). `cargo test --release --test dop853 -- --ignored
/// --nocapture`.
#[test]
#[ignore]
#[cfg(feature = "serde")]
fn crank_rocker_work_precision_table() {
    use linkdyn::integrate::AdamsOptions;
    let model = crank_rocker();
    let end = |t: &Trajectory| t.final_state;
    let reference = end(&run(&model, Method::Dop853(pair(1e-14))));
    let adams = |rtol: f64| {
        Method::Adams(AdamsOptions {
            adaptive: pair(rtol),
            ..Default::default()
        })
    };
    for (name, method) in [
        ("DOPRI5 at 1e-14", Method::Dopri5(pair(1e-14))),
        ("Adams at 1e-14", adams(1e-14)),
        ("DOP853 at 1e-13", Method::Dop853(pair(1e-13))),
    ] {
        let y = end(&run(&model, method));
        println!(
            "reference (DOP853 at 1e-14) θ(2 s) = {:.12} rad, θ̇ = {:.10} rad/s; {name} \
             differs by {:.1e} / {:.1e}",
            reference[0],
            reference[1],
            (y[0] - reference[0]).abs(),
            (y[1] - reference[1]).abs()
        );
    }
    println!(
        "| rtol | DOPRI5 evaluations (steps, rejected) | error θ / θ̇ | Adams evaluations \
         (steps, rejected) | error θ / θ̇ | DOP853 evaluations (steps, rejected) | error θ / θ̇ |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    // The bench's case: examples/four_bar.json (rtol 1e-10, atol 1e-12), 1 s.
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/four_bar.json");
    let bench = ModelFile::read(std::path::Path::new(path))
        .unwrap()
        .build()
        .unwrap();
    let Method::Dopri5(options) = bench.options.method else {
        panic!("the example runs DOPRI5");
    };
    let mut one_second = bench;
    one_second.options.duration = 1.0;
    for (name, method) in [
        ("DOPRI5", Method::Dopri5(options)),
        ("DOP853", Method::Dop853(options)),
    ] {
        let stats = run(&one_second, method).stats;
        println!("four_bar.json, 1 s, {name}: {stats:?}");
    }
    for rtol in [1e-8, 1e-9, 1e-10, 1e-11, 1e-12] {
        let mut row = format!("| {rtol:.0e} |");
        for method in [
            Method::Dopri5(pair(rtol)),
            adams(rtol),
            Method::Dop853(pair(rtol)),
        ] {
            let t = run(&model, method);
            let y = end(&t);
            row += &format!(
                " {} ({}, {}) | {:.1e} / {:.1e} |",
                t.stats.derivative_evaluations,
                t.stats.accepted,
                t.stats.rejected,
                (y[0] - reference[0]).abs(),
                (y[1] - reference[1]).abs()
            );
        }
        println!("{row}");
    }
}
