//! The Adams–Bashforth–Moulton integrator against polynomial and analytic solutions and
//! DOPRI5; its events that keep or restart the history; its own guards. The checks every
//! integrator meets (events, resets, NaN and error guards) are in tests/integrate.rs, run
//! for Adams there.

use std::f64::consts::PI;

use linkdyn::integrate::{
    Adams, AdamsOptions, AdaptiveOptions, Dopri5, Dopri5Options, EventAction, Integrator,
    OdeSystem, Outcome, Report, State, StepView, Termination,
};
use linkdyn::{reference, Assembly, Configuration, Error, GeneralisedEom, Gravity, Linkage};
use linkdyn::{FourBar, MassProperties, Result, Torque, TorqueLaw, Vec2};
use proptest::prelude::*;

#[path = "common/ode.rs"]
mod ode;
use ode::{adams, dopri_tight, steps_of, Linear, Oscillator};

// ---------------------------------------------------------------------------------------
// Polynomial solutions: exact once the order reaches the degree.

/// y′ = (p(t), q(t)) with p, q polynomials (coefficients lowest first); y(0) = 0.
struct Quadrature {
    p: Vec<f64>,
    q: Vec<f64>,
}

fn poly(c: &[f64], t: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, a| acc * t + a)
}

/// ∫₀ᵗ of the polynomial with coefficients c.
fn poly_integral(c: &[f64], t: f64) -> f64 {
    c.iter()
        .enumerate()
        .rev()
        .fold(0.0, |acc, (i, a)| acc * t + a / (i as f64 + 1.0))
        * t
}

impl Quadrature {
    fn exact(&self, t: f64) -> State {
        [poly_integral(&self.p, t), poly_integral(&self.q, t)]
    }
}

impl OdeSystem for Quadrature {
    fn derivative(&mut self, t: f64, _y: State) -> Result<State> {
        Ok([poly(&self.p, t), poly(&self.q, t)])
    }
}

/// Error of a step's increment y₁ − y₀ against the exact one, and the worst dense-output
/// error of the increment inside the step, both relative to `scale`.
fn increment_errors(sys: &Quadrature, s: &StepView, scale: f64) -> (f64, f64) {
    let (a, b) = (sys.exact(s.t0()), sys.exact(s.t1()));
    let end = (0..2)
        .map(|i| ((s.y1()[i] - s.y0()[i]) - (b[i] - a[i])).abs() / scale)
        .fold(0.0, f64::max);
    let mut inside = 0.0_f64;
    for j in 1..8 {
        let t = s.t0() + (s.t1() - s.t0()) * j as f64 / 8.0;
        let (y, e) = (s.interpolate(t), sys.exact(t));
        for i in 0..2 {
            inside = inside.max(((y[i] - s.y0()[i]) - (e[i] - a[i])).abs() / scale);
        }
    }
    (end, inside)
}

/// The order-1 corrector is the trapezoidal rule: a linear derivative is integrated exactly
/// from the first step on, and the dense output (a quadratic) is exact inside every step.
#[test]
fn linear_derivative_is_exact_from_the_first_step() {
    let mut sys = Quadrature {
        p: vec![1.0, 2.0],
        q: vec![3.0, -1.5],
    };
    for max_order in [1, 2, 12] {
        let mut a = Adams::new(AdamsOptions {
            adaptive: AdaptiveOptions {
                rtol: 1e-6,
                ..Default::default()
            },
            max_order,
        })
        .unwrap();
        let (steps, out) = steps_of(&mut a, &mut sys, [0.0, 0.0], 10.0);
        let ex = sys.exact(10.0);
        let scale = 110.0; // |y| at t = 10 s
        for i in 0..2 {
            assert!(
                (out.y[i] - ex[i]).abs() <= 1e-14 * scale,
                "{out:?} vs {ex:?}"
            );
        }
        for s in &steps {
            let (end, inside) = increment_errors(&sys, s, scale);
            assert!(end <= 1e-15 && inside <= 1e-15, "{end:e} {inside:e} {s:?}");
        }
        // (order 1 rejects a few steps where a component crosses 0 and its tolerance
        // drops to atol: the Euler predictor it is controlled by is not exact)
        assert!(max_order == 1 || out.stats.rejected == 0, "{:?}", out.stats);
    }
}

/// The worst increment error (step end or inside) of the steps after the first `skip`, and
/// the smallest step-end error among them, relative to `scale`.
fn late_errors(sys: &Quadrature, steps: &[StepView], scale: f64, skip: usize) -> (f64, f64) {
    assert!(steps.len() > skip, "{} steps", steps.len());
    let late = steps[skip..]
        .iter()
        .map(|s| increment_errors(sys, s, scale));
    late.fold((0.0_f64, f64::INFINITY), |(worst, best), (end, inside)| {
        (worst.max(end).max(inside), best.min(end))
    })
}

/// A degree-6 polynomial derivative; the scale of y on [0, 4 s].
fn degree_six() -> (Quadrature, f64) {
    // roots spread over the span, so no term dominates
    let sys = Quadrature {
        p: vec![1.0, -3.0, 2.0, 0.5, -0.8, 0.3, -0.04],
        q: vec![-2.0, 1.0, 0.7, -0.6, 0.2, -0.05, 0.004],
    };
    let scale = (0..=400)
        .map(|j| sys.exact(4.0 * j as f64 / 400.0))
        .map(|y| y[0].abs().max(y[1].abs()))
        .fold(1.0, f64::max);
    (sys, scale)
}

/// Unit spacing: with `initial_step` = `max_step` the steps settle to a constant h, the
/// classical fixed-step Adams formulas. For y′ = a degree-d polynomial a step of order
/// k ≥ d (the corrector has order k + 1) is then exact to round-off; at order d − 1 it is
/// not, which shows the test can fail.
#[test]
fn fixed_spacing_steps_are_exact_once_the_order_reaches_the_degree() {
    let (mut sys, scale) = degree_six();
    let d = sys.p.len() - 1;
    let h = 0.05;
    // The steps of the second half of the span, after the start phase and its rejections.
    let run = |sys: &mut Quadrature, max_order: usize| {
        let options = AdamsOptions {
            adaptive: AdaptiveOptions {
                rtol: 1e-6,
                atol: [1e-9; 2],
                initial_step: Some(h),
                max_step: h,
                ..Default::default()
            },
            max_order,
        };
        let (steps, _) = steps_of(&mut Adams::new(options).unwrap(), sys, [0.0, 0.0], 4.0);
        let late: Vec<StepView> = steps.into_iter().filter(|s| s.t0() >= 2.0).collect();
        let n = late.len();
        assert!(n >= 30, "{n} late steps");
        // all h long but the last, cut to end at 4 s
        for s in &late[..n - 1] {
            assert!((s.t1() - s.t0() - h).abs() < 1e-15, "{s:?}");
        }
        late
    };
    for max_order in [d, d + 1, 12] {
        let steps = run(&mut sys, max_order);
        let (worst, _) = late_errors(&sys, &steps, scale, 0);
        eprintln!("degree {d}, h = {h} s, max order {max_order}: worst late error {worst:e} (bound 1e-14, relative)");
        assert!(worst <= 1e-14, "max order {max_order}: {worst:e}");
    }
    let steps = run(&mut sys, d - 1);
    let (_, best) = late_errors(&sys, &steps, scale, 0);
    eprintln!(
        "degree {d}, h = {h} s, max order {}: smallest late step error {best:e}",
        d - 1
    );
    assert!(best > 1e-13, "order d − 1 exact? {best:e}");
}

/// The same with the step and order free: once the order exceeds the degree the error
/// estimate vanishes, the step doubles at every step, and the steps stay exact up to
/// round-off amplified by the clustered past nodes (the price of doubling at high order).
#[test]
fn free_steps_are_exact_once_the_order_exceeds_the_degree() {
    let (mut sys, scale) = degree_six();
    let d = sys.p.len() - 1;
    for (max_order, rtol) in [(d + 1, 1e-6), (12, 1e-6), (d + 1, 1e-10), (12, 1e-10)] {
        let options = AdamsOptions {
            adaptive: AdaptiveOptions {
                rtol,
                ..Default::default()
            },
            max_order,
        };
        let (steps, out) = steps_of(&mut Adams::new(options).unwrap(), &mut sys, [0.0, 0.0], 4.0);
        // the last steps: past the start phase (orders 1 … d + 1), where the order stays
        let (worst, _) = late_errors(&sys, &steps[steps.len() - 4..], scale, 0);
        eprintln!(
            "degree {d}, max order {max_order}, rtol {rtol:e}: {} steps, worst of the last \
             four {worst:e} (bound 1e-11, relative), {:?}",
            steps.len(),
            out.stats
        );
        assert!(
            worst <= 1e-11,
            "max order {max_order}, rtol {rtol:e}: {worst:e}"
        );
        assert!(out.stats.accepted < 60, "{:?}", out.stats);
    }
}

// ---------------------------------------------------------------------------------------
// Analytic solutions.

/// Worst error of the step ends against the exact oscillator, θ and θ̇/ω.
fn oscillator_error(rtol: f64, periods: f64) -> (f64, Outcome) {
    let omega = 2.0;
    let y0 = [1.0, 0.5];
    let mut sys = Oscillator::plain(omega);
    let t_end = periods * 2.0 * PI / omega;
    let mut worst = 0.0_f64;
    let exact = Oscillator::plain(omega);
    let out = Adams::new(AdamsOptions {
        adaptive: AdaptiveOptions {
            rtol,
            atol: [1e-3 * rtol; 2],
            ..Default::default()
        },
        ..Default::default()
    })
    .unwrap()
    .integrate(&mut sys, 0.0, y0, t_end, |r| {
        if let Report::Step(s) = r {
            let ex = exact.exact(s.t1(), y0);
            worst = worst
                .max((s.y1()[0] - ex[0]).abs())
                .max((s.y1()[1] - ex[1]).abs() / omega);
        }
    })
    .unwrap();
    assert_eq!(out.t, t_end);
    assert_eq!(out.termination, Termination::EndTime);
    (worst, out)
}

#[test]
fn oscillator_over_fifty_periods_matches_analytic() {
    let (worst, out) = oscillator_error(1e-10, 50.0);
    eprintln!(
        "oscillator, 50 periods, rtol 1e-10: worst error {worst:e} (bound 1e-7), {:?}",
        out.stats
    );
    assert!(worst < 1e-7, "worst step-end error {worst:e}");
    // PECE: two evaluations per accepted step, one per rejected step, plus the first
    // evaluation and the starting-step probe.
    let s = out.stats;
    assert_eq!(
        s.derivative_evaluations,
        2 * s.accepted + s.rejected + 2,
        "{s:?}"
    );
    assert!(s.rejected * 10 < s.accepted, "{s:?}");
}

/// The global error follows the tolerance: 1000× tighter rtol, 1000× smaller error within
/// a factor of 10 either way.
#[test]
fn global_error_decreases_in_proportion_to_rtol() {
    let errors: Vec<f64> = [1e-6, 1e-9, 1e-12]
        .iter()
        .map(|&rtol| oscillator_error(rtol, 10.0).0)
        .collect();
    eprintln!("oscillator, 10 periods: error at rtol 1e-6, 1e-9, 1e-12 = {errors:?}");
    for (e, rtol) in errors.iter().zip([1e-6, 1e-9, 1e-12]) {
        assert!(*e < 100.0 * rtol && *e > 0.01 * rtol, "{errors:?}");
    }
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!(ratio > 100.0 && ratio < 1e4, "{errors:?}");
    }
}

// ---------------------------------------------------------------------------------------
// Events.

/// θ̈ = −θ + c with a clock event g = sin(2π t / period) (a crossing every half period)
/// whose handler returns `Continue`; with `kick` the handler also raises c by 1 (the
/// derivative jumps there).
struct Clocked {
    period: f64,
    kick: bool,
    c: f64,
}

impl OdeSystem for Clocked {
    fn derivative(&mut self, _t: f64, y: State) -> Result<State> {
        Ok([y[1], -y[0] + self.c])
    }
    fn event_count(&self) -> usize {
        1
    }
    fn events(&mut self, t: f64, _y: State, out: &mut [f64]) -> Result<()> {
        out[0] = (2.0 * PI * t / self.period).sin();
        Ok(())
    }
    fn on_event(&mut self, _i: usize, _t: f64, _y: State) -> Result<EventAction> {
        if self.kick {
            self.c += 1.0;
        }
        Ok(EventAction::Continue)
    }
}

/// Adams at rtol 1e-10 with steps of at most 4 ms, so no two crossings of a 5 ms clock
/// fall into one step.
fn clock_adams() -> Adams {
    Adams::new(AdamsOptions {
        adaptive: AdaptiveOptions {
            rtol: 1e-10,
            atol: [1e-13; 2],
            max_step: 0.004,
            ..Default::default()
        },
        ..Default::default()
    })
    .expect("valid options")
}

/// The step lengths of a run and the times of its events.
fn steps_and_events(sys: &mut impl OdeSystem, t_end: f64) -> (Vec<(f64, f64)>, Vec<f64>, Outcome) {
    let (mut steps, mut events) = (Vec::new(), Vec::new());
    let out = clock_adams()
        .integrate(sys, 0.0, [1.0, 0.0], t_end, |r| match r {
            Report::Step(s) => steps.push((s.t0(), s.t1() - s.t0())),
            Report::Event(e) => events.push(e.t),
        })
        .expect("integrates");
    (steps, events, out)
}

/// A `Continue` event of an unchanged model keeps the history: a crossing every 5 ms costs
/// a few evaluations each (the truncated step, the re-evaluation), not a restart from
/// order 1, and the solution stays cos t.
#[test]
fn continue_events_of_an_unchanged_model_keep_the_history() {
    let t_end = 1.9975; // half-way between two crossings
    let plain = clock_adams()
        .integrate(&mut Oscillator::plain(1.0), 0.0, [1.0, 0.0], t_end, |_| {})
        .unwrap();
    let mut sys = Clocked {
        period: 0.01,
        kick: false,
        c: 0.0,
    };
    let (steps, events, out) = steps_and_events(&mut sys, t_end);
    assert_eq!(events.len(), 399, "a crossing every 5 ms");
    let per_event = (out.stats.derivative_evaluations - plain.stats.derivative_evaluations) as f64
        / events.len() as f64;
    eprintln!(
        "399 Continue events in 2 s: {} evaluations against {} without events \
         ({per_event:.1} per event)",
        out.stats.derivative_evaluations, plain.stats.derivative_evaluations
    );
    // A restart costs ≈ 25 evaluations (the probe, ≈ 12 steps of the start phase).
    assert!(per_event < 6.0, "{per_event} evaluations per event");
    // No step after the first event is a start-phase step (those at t = 0 are).
    let shortest = steps
        .iter()
        .filter(|s| s.0 > events[0])
        .map(|s| s.1)
        .fold(f64::INFINITY, f64::min);
    assert!(shortest > 1e-5, "shortest step {shortest:e} s");
    assert!((out.y[0] - t_end.cos()).abs() < 1e-8, "{:?}", out.y);
    assert!((out.y[1] + t_end.sin()).abs() < 1e-8, "{:?}", out.y);
}

/// A `Continue` whose handler changes the model (the derivative jumps) still restarts,
/// so each new regime is integrated from its own derivatives: θ = c + (1 − c)·cos t
/// piecewise, checked against that solution after three kicks.
#[test]
fn a_continue_that_changes_the_derivative_restarts_the_history() {
    let period = 1.0;
    let mut sys = Clocked {
        period,
        kick: true,
        c: 0.0,
    };
    let (steps, events, out) = steps_and_events(&mut sys, 1.6);
    eprintln!("three kicks: {:?}", out.stats);
    assert_eq!(events.len(), 3);
    // Carrying the old derivatives across the jumps costs ≈ 9 rejected steps per kick
    // (27 measured with the continuation forced); the restart none.
    assert!(out.stats.rejected <= 3, "{:?}", out.stats);
    for &te in &events {
        let after = steps
            .iter()
            .find(|s| s.0 >= te)
            .expect("a step after the event");
        assert!(after.1 < 1e-4, "first step after {te}: {:e} s", after.1);
    }
    // Piecewise: between kicks θ̈ = −θ + c, so (θ − c, θ̇) rotates at 1 rad/s.
    let mut y = [1.0, 0.0];
    let mut t = 0.0;
    for (k, &te) in events.iter().chain(std::iter::once(&out.t)).enumerate() {
        let c = k as f64;
        let (sn, cs) = (te - t).sin_cos();
        y = [
            c + (y[0] - c) * cs + y[1] * sn,
            -(y[0] - c) * sn + y[1] * cs,
        ];
        t = te;
    }
    assert!((out.y[0] - y[0]).abs() < 1e-8, "{:?} vs {y:?}", out.y);
    assert!((out.y[1] - y[1]).abs() < 1e-8, "{:?} vs {y:?}", out.y);
}

// ---------------------------------------------------------------------------------------
// Against DOPRI5.

/// The textbook crank–rocker (0.10, 0.03, 0.09, 0.07 m), uniform bars, gravity, and with
/// `driven` the bench's motor T = 0.2(1 − θ̇/30) N·m on the crank (benches/eom.rs).
struct FourBarUnderGravity {
    eom: GeneralisedEom<FourBar>,
    cfg: Configuration,
}

impl FourBarUnderGravity {
    fn new() -> Self {
        Self::with_drive(false)
    }

    fn with_drive(driven: bool) -> Self {
        let (_, closed) =
            reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).expect("assembles");
        let bar = |m: f64, len: f64| {
            MassProperties::uniform_bar(m, Vec2::zeros(), Vec2::new(len, 0.0)).expect("valid")
        };
        let masses = vec![
            MassProperties::massless(),
            bar(0.1, 0.03),
            bar(0.3, 0.09),
            bar(0.2, 0.07),
        ];
        let mut eom = GeneralisedEom::new(closed, masses)
            .and_then(|e| e.with_load(Gravity::down(9.81)?))
            .expect("valid model");
        if driven {
            let motor = TorqueLaw::MotorLine {
                stall_torque: 0.2,
                no_load_speed: 30.0,
            };
            eom = eom
                .with_load(Torque::new(1, 0, motor).expect("valid"))
                .expect("valid model");
        }
        let cfg = eom.linkage().configuration();
        FourBarUnderGravity { eom, cfg }
    }
}

impl OdeSystem for FourBarUnderGravity {
    fn derivative(&mut self, t: f64, y: State) -> Result<State> {
        let terms = self.eom.terms(t, y[0], y[1], &mut self.cfg)?;
        Ok([y[1], terms.acceleration])
    }
}

/// θ(t), θ̇(t) on a grid from the dense output of every step.
fn sampled(steps: &[StepView], grid: &[f64]) -> Vec<State> {
    grid.iter()
        .map(|&t| {
            let s = steps
                .iter()
                .find(|s| s.t0() <= t && t <= s.t1())
                .expect("t in the span");
            s.interpolate(t)
        })
        .collect()
}

#[test]
fn agrees_with_dopri5_on_a_four_bar_under_gravity() {
    let t_end = 3.0;
    // From 8 rad/s the crank swings through a large arc and back, its speed varying fast.
    let y0 = [0.3, 8.0];
    let grid: Vec<f64> = (0..=300).map(|i| t_end * i as f64 / 300.0).collect();
    let (reference, _) = steps_of(
        &mut dopri_tight(),
        &mut FourBarUnderGravity::new(),
        y0,
        t_end,
    );
    let reference = sampled(&reference, &grid);
    let (steps, out) = steps_of(
        &mut adams(1e-11),
        &mut FourBarUnderGravity::new(),
        y0,
        t_end,
    );
    let ours = sampled(&steps, &grid);
    let (mut d_theta, mut d_omega) = (0.0_f64, 0.0_f64);
    for (a, b) in ours.iter().zip(&reference) {
        d_theta = d_theta.max((a[0] - b[0]).abs());
        d_omega = d_omega.max((a[1] - b[1]).abs());
    }
    let (lo, hi) = reference
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), y| {
            (lo.min(y[1]), hi.max(y[1]))
        });
    eprintln!(
        "four-bar under gravity, 3 s, Adams rtol 1e-11 vs DOPRI5 rtol 1e-12: |Δθ| {d_theta:e} \
         rad, |Δθ̇| {d_omega:e} rad/s (bounds 1e-8, 1e-7); θ̇ in [{lo:.2}, {hi:.2}], θ(3 s) = \
         {:.3}; {:?}",
        out.y[0], out.stats
    );
    assert!(
        lo < -1.0 && hi > 1.0,
        "the crank swings back and forth: [{lo}, {hi}]"
    );
    assert!(d_theta < 1e-8 && d_omega < 1e-7, "{d_theta:e} {d_omega:e}");
}

/// The point of a multistep method: on the bench's driven four-bar (1 s from 20 rad/s),
/// Adams reaches the global error of DOPRI5 at rtol 1e-9 with far fewer evaluations.
#[test]
fn fewer_evaluations_than_dopri5_at_equal_error_on_the_driven_four_bar() {
    /// 1 s of the driven four-bar from 20 rad/s.
    fn run(mut integrator: impl Integrator) -> Outcome {
        integrator
            .integrate(
                &mut FourBarUnderGravity::with_drive(true),
                0.0,
                [0.0, 20.0],
                1.0,
                |_| {},
            )
            .unwrap()
    }
    let exact = run(Dopri5::new(Dopri5Options {
        rtol: 1e-13,
        atol: [1e-15; 2],
        ..Default::default()
    })
    .unwrap())
    .y;
    let error = |y: State| (y[0] - exact[0]).abs().max((y[1] - exact[1]).abs());
    let dopri = run(Dopri5::new(Dopri5Options {
        rtol: 1e-9,
        atol: [1e-9; 2],
        ..Default::default()
    })
    .unwrap());
    let mut rows = Vec::new();
    for rtol in [1e-9, 3e-10] {
        let out = run(Adams::new(AdamsOptions {
            adaptive: AdaptiveOptions {
                rtol,
                atol: [rtol; 2],
                ..Default::default()
            },
            ..Default::default()
        })
        .unwrap());
        rows.push((rtol, error(out.y), out.stats.derivative_evaluations));
    }
    eprintln!(
        "driven four-bar, 1 s: DOPRI5 rtol 1e-9 error {:e} with {} evaluations; Adams \
         (rtol, error, evaluations) {rows:?}",
        error(dopri.y),
        dopri.stats.derivative_evaluations
    );
    let (_, err, evaluations) = rows[1];
    assert!(err <= error(dopri.y), "{rows:?}");
    assert!(
        10 * evaluations < 6 * dopri.stats.derivative_evaluations,
        "{rows:?} vs {:?}",
        dopri.stats
    );
}

/// θ̈ = −a sin θ − b θ̇ + c cos(Ω t).
struct Driven {
    a: f64,
    b: f64,
    c: f64,
    big_omega: f64,
}
impl OdeSystem for Driven {
    fn derivative(&mut self, t: f64, y: State) -> Result<State> {
        Ok([
            y[1],
            -self.a * y[0].sin() - self.b * y[1] + self.c * (self.big_omega * t).cos(),
        ])
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Random damped, driven pendulums from random states: Adams at rtol 1e-10 and DOPRI5
    /// at rtol 1e-12 agree to 1e-7 at the end of 3 s.
    #[test]
    fn random_driven_pendulums_agree_with_dopri5(
        a in 0.5..20.0_f64,
        b in 0.0..1.0_f64,
        c in 0.0..3.0_f64,
        big_omega in 0.5..5.0_f64,
        theta0 in -3.0..3.0_f64,
        omega0 in -5.0..5.0_f64,
    ) {
        let mut sys = Driven { a, b, c, big_omega };
        let t_end = 3.0;
        let shared = AdaptiveOptions { rtol: 1e-10, atol: [1e-12; 2], ..Default::default() };
        let ours = Adams::new(AdamsOptions { adaptive: shared, ..Default::default() })
            .unwrap()
            .integrate(&mut sys, 0.0, [theta0, omega0], t_end, |_| {})
            .unwrap();
        let reference = dopri_tight()
            .integrate(&mut sys, 0.0, [theta0, omega0], t_end, |_| {})
            .unwrap();
        let d = [(ours.y[0] - reference.y[0]).abs(), (ours.y[1] - reference.y[1]).abs()];
        prop_assert!(d[0] < 1e-7 && d[1] < 1e-7, "{d:?} {:?} vs {:?}", ours.y, reference.y);
    }
}

// ---------------------------------------------------------------------------------------
// Guards.

#[test]
fn invalid_options_are_rejected() {
    let d = AdamsOptions::default();
    let a = d.adaptive;
    let bad_shared = [
        AdaptiveOptions { rtol: -1.0, ..a },
        AdaptiveOptions {
            rtol: f64::NAN,
            ..a
        },
        AdaptiveOptions {
            atol: [0.0, 1.0],
            ..a
        },
        AdaptiveOptions {
            atol: [1.0, f64::INFINITY],
            ..a
        },
        AdaptiveOptions {
            initial_step: Some(f64::NAN),
            ..a
        },
        AdaptiveOptions {
            initial_step: Some(-1e-3),
            ..a
        },
        AdaptiveOptions { max_step: 0.0, ..a },
        AdaptiveOptions {
            max_step: f64::NAN,
            ..a
        },
        AdaptiveOptions {
            min_step_relative: -1.0,
            ..a
        },
        AdaptiveOptions {
            event_tolerance: 0.0,
            ..a
        },
    ];
    let bad = [
        AdamsOptions { max_order: 0, ..d },
        AdamsOptions { max_order: 13, ..d },
    ]
    .into_iter()
    .chain(bad_shared.map(|adaptive| AdamsOptions { adaptive, ..d }));
    for o in bad {
        assert!(
            matches!(Adams::new(o), Err(Error::InvalidParameter { .. })),
            "{o:?}"
        );
    }
    for max_order in [1, 12] {
        assert!(Adams::new(AdamsOptions { max_order, ..d }).is_ok());
    }
}

/// The same integrator run twice gives the same result: nothing of a run leaks into the
/// next (the history is restarted at t0).
#[test]
fn a_second_run_repeats_the_first() {
    let mut a = adams(1e-9);
    let four_bar = |a: &mut Adams| {
        a.integrate(
            &mut FourBarUnderGravity::new(),
            0.0,
            [0.3, 8.0],
            1.0,
            |_| {},
        )
        .unwrap()
    };
    let first = four_bar(&mut a);
    let _ = a
        .integrate(&mut Oscillator::plain(5.0), 0.0, [1.0, 0.0], 2.0, |_| {})
        .unwrap();
    let again = four_bar(&mut a);
    assert_eq!(first, again);
}

/// The walking machine with `WalkIntegrator::Adams` (a restart at every touch-down) against
/// DOPRI5: the same support changes at the same times, the same crank motion, and an
/// energy balance that closes as tightly.
#[cfg(feature = "quadruped")]
#[test]
fn walk_with_adams_agrees_with_dopri5() {
    use linkdyn::quadruped::{
        CrankArrangement, LegDimensions, Machine, MassAssumptions, WalkIntegrator, WalkOptions,
    };
    let m = Machine::new(
        LegDimensions::design_n(),
        CrankArrangement::A,
        MassAssumptions::default(),
    )
    .unwrap();
    let walk = |integrator| {
        m.walk(&WalkOptions {
            duration: 1.5,
            rtol: 1e-11,
            integrator,
            ..Default::default()
        })
        .unwrap()
    };
    let (ours, reference) = (walk(WalkIntegrator::Adams), walk(WalkIntegrator::Dopri5));
    assert!(
        reference.switches.len() >= 8,
        "{}",
        reference.switches.len()
    );
    assert_eq!(ours.switches.len(), reference.switches.len());
    let mut d_switch = 0.0_f64;
    for (a, b) in ours.switches.iter().zip(&reference.switches) {
        assert_eq!((a.from, a.to), (b.from, b.to));
        d_switch = d_switch.max((a.t - b.t).abs());
    }
    assert_eq!(ours.samples.len(), reference.samples.len());
    let (mut d_theta, mut d_omega) = (0.0_f64, 0.0_f64);
    for (a, b) in ours.samples.iter().zip(&reference.samples) {
        assert_eq!(a.t, b.t);
        d_theta = d_theta.max((a.theta - b.theta).abs());
        d_omega = d_omega.max((a.omega - b.omega).abs());
    }
    let input = reference.samples.last().unwrap().drive_work;
    let balance = ours.energy_balance_error / input;
    eprintln!(
        "walk 1.5 s, rtol 1e-11, Adams vs DOPRI5: {} switches, |Δt_switch| {d_switch:e} s \
         (bound 1e-8), |Δθ| {d_theta:e} rad (1e-8), |Δθ̇| {d_omega:e} rad/s (1e-6); Adams \
         energy balance {balance:e} of the input (1e-8); steps {} vs {}",
        ours.switches.len(),
        ours.steps,
        reference.steps
    );
    assert!(d_switch < 1e-8 && d_theta < 1e-8 && d_omega < 1e-6);
    assert!(balance.abs() < 1e-8, "{balance:e}");
}

/// y₀′ = −1000 y₀ (stiff), y₁′ = −y₁: an explicit method runs at its stability limit for
/// y₀. The run stays stable (y₀ decays to nothing, no blow-up) and y₁ keeps its accuracy;
/// the share of rejected steps at that limit is printed, not held to a target.
#[test]
fn stiff_decay_stays_stable_at_the_stability_limit() {
    let mut sys = Linear([-1000.0, -1.0]);
    let out = adams(1e-6)
        .integrate(&mut sys, 0.0, [1.0, 1.0], 10.0, |_| {})
        .unwrap();
    let reference = Dopri5::new(Dopri5Options {
        rtol: 1e-6,
        atol: [1e-9; 2],
        ..Default::default()
    })
    .unwrap()
    .integrate(&mut sys, 0.0, [1.0, 1.0], 10.0, |_| {})
    .unwrap();
    let rel = (out.y[1] / (-10.0_f64).exp() - 1.0).abs();
    let s = out.stats;
    eprintln!(
        "stiff decay, rtol 1e-6: y₀(10 s) = {:e}, y₁ relative error {rel:e} (bound 1e-5); \
         Adams {} accepted, {} rejected, {} evaluations; DOPRI5 {} accepted, {} rejected, {} \
         evaluations",
        out.y[0],
        s.accepted,
        s.rejected,
        s.derivative_evaluations,
        reference.stats.accepted,
        reference.stats.rejected,
        reference.stats.derivative_evaluations
    );
    assert!(out.y[0].abs() < 1e-8, "{:?}", out.y);
    assert!(rel < 1e-5, "{rel:e}");
    // stability-limited: h ≈ (stability interval) / 1000, so thousands of steps over 10 s
    assert!(s.accepted > 1000, "{s:?}");
}

/// θ′ = 1e300: θ leaves the finite numbers at t ≈ 1.8e8 s. Predicted states that overflow
/// only reject their steps; the run ends with an error on a finite state, no NaN, no hang.
#[test]
fn an_overflowing_state_rejects_steps_and_ends_in_an_error() {
    struct Huge;
    impl OdeSystem for Huge {
        fn derivative(&mut self, _t: f64, _y: State) -> Result<State> {
            Ok([1e300, 0.0])
        }
    }
    for initial_step in [None, Some(1e9)] {
        let options = AdamsOptions {
            adaptive: AdaptiveOptions {
                initial_step,
                max_steps: 10_000,
                ..Default::default()
            },
            ..Default::default()
        };
        let r = Adams::new(options)
            .unwrap()
            .integrate(&mut Huge, 0.0, [0.0, 0.0], 1e10, |_| {});
        match r {
            Err(ref e @ Error::StepSizeUnderflow { t, theta, .. })
            | Err(ref e @ Error::TooManySteps { t, theta, .. }) => {
                eprintln!("overflow, initial step {initial_step:?}: {e}");
                assert!(theta.is_finite() && t.is_finite() && t < 1e10, "{e}");
            }
            other => panic!("{other:?}"),
        }
    }
}
