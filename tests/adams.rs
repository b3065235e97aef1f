//! The Adams–Bashforth–Moulton integrator against polynomial and analytic solutions, DOPRI5
//! and its own guards; events as tests/integrate.rs holds DOPRI5 to them.

use std::f64::consts::PI;

use linkdyn::integrate::{
    Adams, AdamsOptions, Direction, Dopri5, Dopri5Options, EventAction, EventRecord, Integrator,
    OdeSystem, Outcome, Report, State, StepView, Termination,
};
use linkdyn::{reference, Assembly, Configuration, Error, GeneralisedEom, Gravity, Linkage};
use linkdyn::{FourBar, MassProperties, Result, Torque, TorqueLaw, Vec2};
use proptest::prelude::*;

fn adams(rtol: f64) -> Adams {
    Adams::new(AdamsOptions {
        rtol,
        atol: [1e-3 * rtol; 2],
        ..Default::default()
    })
    .expect("valid options")
}

fn dopri_tight() -> Dopri5 {
    Dopri5::new(Dopri5Options {
        rtol: 1e-12,
        atol: [1e-14; 2],
        ..Default::default()
    })
    .expect("valid options")
}

/// Every accepted step of one run, and the outcome.
fn steps_of(
    integrator: &mut impl Integrator,
    sys: &mut impl OdeSystem,
    y0: State,
    t_end: f64,
) -> (Vec<StepView>, Outcome) {
    let mut steps = Vec::new();
    let out = integrator
        .integrate(sys, 0.0, y0, t_end, |r| {
            if let Report::Step(s) = r {
                steps.push(*s);
            }
        })
        .expect("integration succeeds");
    (steps, out)
}

fn events_of(
    integrator: &mut impl Integrator,
    sys: &mut impl OdeSystem,
    y0: State,
    t_end: f64,
) -> (Vec<EventRecord>, Outcome) {
    let mut events = Vec::new();
    let out = integrator
        .integrate(sys, 0.0, y0, t_end, |r| {
            if let Report::Event(e) = r {
                events.push(*e);
            }
        })
        .expect("integration succeeds");
    (events, out)
}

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
            rtol: 1e-6,
            max_order,
            ..Default::default()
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
            rtol: 1e-6,
            atol: [1e-9; 2],
            initial_step: Some(h),
            max_step: h,
            max_order,
            ..Default::default()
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
            rtol,
            max_order,
            ..Default::default()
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

/// θ̈ = −ω²θ; optional event g = θ − level with a direction and an action.
struct Oscillator {
    omega: f64,
    level: Option<(f64, Direction, EventAction)>,
}

impl Oscillator {
    fn plain(omega: f64) -> Self {
        Oscillator { omega, level: None }
    }
    fn exact(&self, t: f64, y0: State) -> State {
        let (w, (s, c)) = (self.omega, (self.omega * t).sin_cos());
        [y0[0] * c + y0[1] / w * s, -y0[0] * w * s + y0[1] * c]
    }
}

impl OdeSystem for Oscillator {
    fn derivative(&mut self, _t: f64, y: State) -> Result<State> {
        Ok([y[1], -self.omega * self.omega * y[0]])
    }
    fn event_count(&self) -> usize {
        usize::from(self.level.is_some())
    }
    fn events(&mut self, _t: f64, y: State, out: &mut [f64]) -> Result<()> {
        if let Some((level, _, _)) = self.level {
            out[0] = y[0] - level;
        }
        Ok(())
    }
    fn event_direction(&self, _i: usize) -> Direction {
        self.level.map_or(Direction::Either, |l| l.1)
    }
    fn on_event(&mut self, _i: usize, _t: f64, _y: State) -> Result<EventAction> {
        Ok(self.level.map_or(EventAction::Stop, |l| l.2))
    }
}

/// Worst error of the step ends against the exact oscillator, θ and θ̇/ω.
fn oscillator_error(rtol: f64, periods: f64) -> (f64, Outcome) {
    let omega = 2.0;
    let y0 = [1.0, 0.5];
    let mut sys = Oscillator::plain(omega);
    let t_end = periods * 2.0 * PI / omega;
    let mut worst = 0.0_f64;
    let exact = Oscillator::plain(omega);
    let out = Adams::new(AdamsOptions {
        rtol,
        atol: [1e-3 * rtol; 2],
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

/// y₀′ = λ₀y₀, y₁′ = λ₁y₁.
struct Linear([f64; 2]);
impl OdeSystem for Linear {
    fn derivative(&mut self, _t: f64, y: State) -> Result<State> {
        Ok([self.0[0] * y[0], self.0[1] * y[1]])
    }
}

#[test]
fn exponential_growth_and_decay() {
    let lambda = [-1.5, 0.7];
    let mut sys = Linear(lambda);
    let options = AdamsOptions {
        rtol: 1e-12,
        atol: [1e-20; 2],
        ..Default::default()
    };
    let out = Adams::new(options)
        .unwrap()
        .integrate(&mut sys, 0.0, [1.0, 1.0], 5.0, |_| {})
        .unwrap();
    let mut worst = 0.0_f64;
    for (i, l) in lambda.iter().enumerate() {
        let ex = (l * 5.0).exp();
        worst = worst.max((out.y[i] / ex - 1.0).abs());
    }
    eprintln!(
        "exponentials, rtol 1e-12: relative error {worst:e} (bound 1e-9), {:?}",
        out.stats
    );
    assert!(worst < 1e-9, "{:?}", out.y);
}

/// The complete elliptic integral of the first kind K(k) = π / (2 AGM(1, √(1 − k²))).
fn elliptic_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0_f64, (1.0 - k * k).sqrt());
    while (a - b).abs() > 1e-16 * a {
        (a, b) = (0.5 * (a + b), (a * b).sqrt());
    }
    PI / (2.0 * a)
}

/// θ̈ = −ω₀² sin θ, event g = θ̇ (the turning points).
struct Pendulum {
    omega0: f64,
    direction: Direction,
}
impl OdeSystem for Pendulum {
    fn derivative(&mut self, _t: f64, y: State) -> Result<State> {
        Ok([y[1], -self.omega0 * self.omega0 * y[0].sin()])
    }
    fn event_count(&self) -> usize {
        1
    }
    fn events(&mut self, _t: f64, y: State, out: &mut [f64]) -> Result<()> {
        out[0] = y[1];
        Ok(())
    }
    fn event_direction(&self, _i: usize) -> Direction {
        self.direction
    }
}

#[test]
fn pendulum_period_matches_elliptic_integral() {
    let omega0 = (9.81_f64 / 0.5).sqrt();
    let amplitude: f64 = 2.0; // rad: far from the small-angle period
    let period = 4.0 * elliptic_k((0.5 * amplitude).sin()) / omega0;
    for (direction, fraction, end) in [
        (Direction::Falling, 1.0, amplitude),
        (Direction::Rising, 0.5, -amplitude),
    ] {
        let mut sys = Pendulum { omega0, direction };
        let (events, out) = events_of(&mut adams(1e-12), &mut sys, [amplitude, 0.0], 10.0);
        assert_eq!(out.termination, Termination::Event { index: 0 });
        assert_eq!(events.len(), 1);
        let error = (out.t / (fraction * period) - 1.0).abs();
        eprintln!("pendulum {direction:?}: relative period error {error:e} (bound 1e-10)");
        assert!(error < 1e-10, "{} vs {}", out.t, fraction * period);
        assert!((out.y[0] - end).abs() < 1e-9, "{:?}", out.y);
    }
}

/// The dense output inside every step against the exact oscillator at rtol 1e-10; the steps
/// tile the span and the interpolant meets the step ends.
#[test]
fn dense_output_matches_analytic_inside_steps() {
    let omega = 3.0;
    let y0 = [0.2, 1.0];
    let reference = Oscillator::plain(omega);
    let mut sys = Oscillator::plain(omega);
    let (steps, _) = steps_of(&mut adams(1e-10), &mut sys, y0, 5.0);
    let mut worst = 0.0_f64;
    let mut worst_end = 0.0_f64;
    let mut t_prev = 0.0;
    for s in &steps {
        assert_eq!(s.t0(), t_prev, "steps tile the span");
        t_prev = s.t1();
        for j in 1..16 {
            let t = s.t0() + (s.t1() - s.t0()) * j as f64 / 16.0;
            let (y, ex) = (s.interpolate(t), reference.exact(t, y0));
            worst = worst
                .max((y[0] - ex[0]).abs())
                .max((y[1] - ex[1]).abs() / omega);
        }
        let ex = reference.exact(s.t1(), y0);
        worst_end = worst_end
            .max((s.y1()[0] - ex[0]).abs())
            .max((s.y1()[1] - ex[1]).abs() / omega);
        assert_eq!(s.interpolate(s.t0()), s.y0());
        assert_eq!(s.interpolate(s.t1()), s.y1());
        // Just inside the end, the polynomial meets the corrected state: it differs by
        // the derivative times the 1e-9 h offset, and round-off.
        let dt = 1e-9 * (s.t1() - s.t0());
        let near = s.interpolate(s.t1() - dt);
        let f = [s.y1()[1], -omega * omega * s.y1()[0]];
        for i in 0..2 {
            let gap = (near[i] - s.y1()[i] + dt * f[i]).abs();
            assert!(gap < 1e-14, "{i}: {near:?} vs {:?}, {gap:e}", s.y1());
        }
    }
    assert_eq!(t_prev, 5.0);
    eprintln!(
        "dense output, rtol 1e-10: worst inside {worst:e} (bound 2e-9), at step ends \
         {worst_end:e}, {} steps",
        steps.len()
    );
    // Inside a step the interpolant is as good as the step ends, within a small factor.
    assert!(worst < 2e-9, "dense error {worst:e}");
    assert!(
        worst < 3.0 * worst_end.max(1e-10),
        "{worst:e} vs {worst_end:e}"
    );
}

// ---------------------------------------------------------------------------------------
// Events.

#[test]
fn crossing_times_of_an_angle_with_direction_filtering() {
    // θ = cos 2t crosses 0.5 falling at π/6 + kπ and rising at 5π/6 + kπ.
    let t_end = 3.0 * PI;
    let falling: Vec<f64> = (0..3).map(|k| PI / 6.0 + k as f64 * PI).collect();
    let rising: Vec<f64> = (0..3).map(|k| 5.0 * PI / 6.0 + k as f64 * PI).collect();
    let mut either: Vec<f64> = falling.iter().chain(&rising).copied().collect();
    either.sort_by(f64::total_cmp);
    let mut worst = 0.0_f64;
    for (direction, expected) in [
        (Direction::Falling, &falling),
        (Direction::Rising, &rising),
        (Direction::Either, &either),
    ] {
        let mut sys = Oscillator {
            omega: 2.0,
            level: Some((0.5, direction, EventAction::Continue)),
        };
        let (events, out) = events_of(&mut adams(1e-12), &mut sys, [1.0, 0.0], t_end);
        assert_eq!(out.t, t_end);
        assert_eq!(out.termination, Termination::EndTime);
        assert_eq!(events.len(), expected.len(), "{direction:?}");
        for (e, &t) in events.iter().zip(expected) {
            worst = worst.max((e.t - t).abs());
            assert!((e.t - t).abs() <= 1e-10, "{direction:?}: {} vs {t}", e.t);
            assert!((e.before[0] - 0.5).abs() < 1e-10);
            assert_eq!(e.after, e.before);
        }
    }
    eprintln!("crossings of cos 2t = 0.5: worst time error {worst:e} s (bound 1e-10)");
}

#[test]
fn stop_ends_the_run_at_the_event() {
    let mut sys = Oscillator {
        omega: 2.0,
        level: Some((0.5, Direction::Rising, EventAction::Stop)),
    };
    let mut last_t1 = 0.0;
    let mut events = 0;
    let out = adams(1e-12)
        .integrate(&mut sys, 0.0, [1.0, 0.0], 100.0, |r| match r {
            Report::Step(s) => last_t1 = s.t1(),
            Report::Event(_) => events += 1,
        })
        .unwrap();
    assert_eq!(out.termination, Termination::Event { index: 0 });
    assert!((out.t - 5.0 * PI / 6.0).abs() <= 1e-10, "{}", out.t);
    assert_eq!(last_t1, out.t, "no step reported past the event");
    assert_eq!(events, 1);
    assert!((out.y[0] - 0.5).abs() < 1e-10);
    assert!((out.y[1] - 2.0 * (5.0 * PI / 3.0_f64).sin().abs()).abs() < 1e-9);
}

#[test]
fn a_zero_at_the_start_does_not_fire() {
    // θ = sin t: g = θ is 0 at t = 0, then crosses at π and 2π.
    let mut sys = Oscillator {
        omega: 1.0,
        level: Some((0.0, Direction::Either, EventAction::Continue)),
    };
    let (events, _) = events_of(&mut adams(1e-12), &mut sys, [0.0, 1.0], 7.0);
    let times: Vec<f64> = events.iter().map(|e| e.t).collect();
    assert_eq!(times.len(), 2, "{times:?}");
    assert!((times[0] - PI).abs() < 1e-10 && (times[1] - 2.0 * PI).abs() < 1e-10);
}

/// Height (m), velocity (m/s); bounce with restitution e when the height reaches 0.
struct Ball {
    restitution: f64,
    direction: Direction,
    /// Put the height exactly on the ground at a bounce (else keep the interpolated one).
    snap: bool,
}
impl OdeSystem for Ball {
    fn derivative(&mut self, _t: f64, y: State) -> Result<State> {
        Ok([y[1], -9.81])
    }
    fn event_count(&self) -> usize {
        1
    }
    fn events(&mut self, _t: f64, y: State, out: &mut [f64]) -> Result<()> {
        out[0] = y[0];
        Ok(())
    }
    fn event_direction(&self, _i: usize) -> Direction {
        self.direction
    }
    fn on_event(&mut self, _i: usize, _t: f64, y: State) -> Result<EventAction> {
        let height = if self.snap { 0.0 } else { y[0] };
        Ok(EventAction::Reset([height, -self.restitution * y[1]]))
    }
}

fn bounce_times(e: f64, n: usize) -> Vec<f64> {
    let t1 = (2.0_f64 / 9.81).sqrt();
    let v1 = 9.81 * t1;
    let mut times = vec![t1];
    for k in 1..n {
        times.push(times[k - 1] + 2.0 * e.powi(k as i32) * v1 / 9.81);
    }
    times
}

#[test]
fn bouncing_ball_reset_gives_analytic_bounce_times_without_refiring() {
    let e = 0.8;
    let expected = bounce_times(e, 8);
    let t_end = expected[7] + 0.01;
    let mut worst = 0.0_f64;
    for (direction, snap) in [
        (Direction::Falling, true),
        (Direction::Either, true),
        (Direction::Either, false),
        (Direction::Falling, false),
    ] {
        let mut ball = Ball {
            restitution: e,
            direction,
            snap,
        };
        for rtol in [1e-12, 1e-6] {
            let (events, out) = events_of(&mut adams(rtol), &mut ball, [1.0, 0.0], t_end);
            let times: Vec<f64> = events.iter().map(|e| e.t).collect();
            assert_eq!(
                events.len(),
                8,
                "{direction:?} snap {snap} rtol {rtol:e}: {times:?} vs {expected:?}"
            );
            for (ev, &t) in events.iter().zip(&expected) {
                worst = worst.max((ev.t - t).abs());
                assert!((ev.t - t).abs() <= 1e-10, "rtol {rtol:e}: {} vs {t}", ev.t);
                assert!(ev.before[1] < 0.0 && ev.after[1] > 0.0);
                assert!((ev.after[1] + e * ev.before[1]).abs() < 1e-15);
            }
            // The flight is a parabola: from order 2 on the error estimate vanishes, and
            // order 1's (the Euler predictor's ½h²g) scales exactly as h², so the
            // controller's prediction holds and no step is rejected.
            assert_eq!(out.stats.rejected, 0, "{:?}", out.stats);
        }
    }
    eprintln!("bouncing ball, 8 bounces: worst bounce-time error {worst:e} s (bound 1e-10)");
}

/// θ′ = 1 (θ = t) with several levels inside one large step.
struct Ramp {
    levels: Vec<f64>,
    action: EventAction,
}
impl OdeSystem for Ramp {
    fn derivative(&mut self, _t: f64, _y: State) -> Result<State> {
        Ok([1.0, 0.0])
    }
    fn event_count(&self) -> usize {
        self.levels.len()
    }
    fn events(&mut self, _t: f64, y: State, out: &mut [f64]) -> Result<()> {
        for (g, l) in out.iter_mut().zip(&self.levels) {
            *g = y[0] - l;
        }
        Ok(())
    }
    fn on_event(&mut self, _i: usize, _t: f64, _y: State) -> Result<EventAction> {
        Ok(self.action)
    }
}

#[test]
fn earliest_of_several_events_in_one_step_wins() {
    let options = AdamsOptions {
        initial_step: Some(10.0),
        ..Default::default()
    };
    let mut ramp = Ramp {
        levels: vec![0.7, 0.3, 0.5],
        action: EventAction::Continue,
    };
    let (steps, out) = steps_of(
        &mut Adams::new(options).unwrap(),
        &mut ramp,
        [0.0, 0.0],
        1.0,
    );
    assert_eq!(out.stats.rejected, 0);
    assert_eq!(out.stats.events, 3);
    // one step cut at each event, and the rest of the span in one step
    assert_eq!(steps.len(), 4, "{steps:?}");
    let (events, _) = events_of(
        &mut Adams::new(options).unwrap(),
        &mut ramp,
        [0.0, 0.0],
        1.0,
    );
    let order: Vec<(usize, f64)> = events.iter().map(|e| (e.index, e.t)).collect();
    assert_eq!(order.iter().map(|o| o.0).collect::<Vec<_>>(), [1, 2, 0]);
    for ((_, t), ex) in order.iter().zip([0.3, 0.5, 0.7]) {
        assert!((t - ex).abs() <= 1e-12, "{t} vs {ex}");
    }
    ramp.action = EventAction::Stop;
    let (_, out) = events_of(
        &mut Adams::new(options).unwrap(),
        &mut ramp,
        [0.0, 0.0],
        1.0,
    );
    assert_eq!(out.termination, Termination::Event { index: 1 });
    assert!((out.t - 0.3).abs() <= 1e-12);
}

/// A model that switches from one event function to two at its first event.
struct Switching {
    phase: usize,
}
impl OdeSystem for Switching {
    fn derivative(&mut self, _t: f64, y: State) -> Result<State> {
        Ok([y[1], -y[0]])
    }
    fn event_count(&self) -> usize {
        1 + self.phase
    }
    fn events(&mut self, _t: f64, y: State, out: &mut [f64]) -> Result<()> {
        out[0] = y[0] - 0.5;
        if self.phase == 1 {
            out[1] = y[0] + 0.5;
        }
        Ok(())
    }
    fn on_event(&mut self, _i: usize, _t: f64, _y: State) -> Result<EventAction> {
        self.phase = 1;
        Ok(EventAction::Continue)
    }
}

#[test]
fn event_count_may_grow_after_an_event() {
    // θ = cos t: 0.5 at π/3, then −0.5 at 2π/3 (index 1), 4π/3 (index 1), 0.5 at 5π/3.
    let mut sys = Switching { phase: 0 };
    let (events, _) = events_of(&mut adams(1e-12), &mut sys, [1.0, 0.0], 6.0);
    let got: Vec<usize> = events.iter().map(|e| e.index).collect();
    assert_eq!(got, [0, 1, 1, 0]);
    for (e, k) in events.iter().zip([1.0, 2.0, 4.0, 5.0]) {
        assert!(
            (e.t - k * PI / 3.0).abs() < 1e-10,
            "{} vs {}",
            e.t,
            k * PI / 3.0
        );
    }
}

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
        rtol: 1e-10,
        atol: [1e-13; 2],
        max_step: 0.004,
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

/// θ̈ = −ω²θ with ω = 1 rad/s until θ falls through 0, then a reset onto a 100× faster
/// oscillator with the same state.
struct Stiffening {
    omega: f64,
}

impl OdeSystem for Stiffening {
    fn derivative(&mut self, _t: f64, y: State) -> Result<State> {
        Ok([y[1], -self.omega * self.omega * y[0]])
    }
    fn event_count(&self) -> usize {
        usize::from(self.omega == 1.0)
    }
    fn events(&mut self, _t: f64, y: State, out: &mut [f64]) -> Result<()> {
        out[0] = y[0];
        Ok(())
    }
    fn event_direction(&self, _i: usize) -> Direction {
        Direction::Falling
    }
    fn on_event(&mut self, _i: usize, _t: f64, y: State) -> Result<EventAction> {
        self.omega = 100.0;
        Ok(EventAction::Reset(y))
    }
}

/// After an event the history belongs to the old model: the restart at order 1 from a
/// fresh starting step follows the new (100× faster) model at once.
#[test]
fn restart_after_a_model_switch_follows_the_new_model() {
    let mut sys = Stiffening { omega: 1.0 };
    let t_event = PI / 2.0;
    let out = Adams::new(AdamsOptions {
        rtol: 1e-10,
        atol: [1e-12; 2],
        ..Default::default()
    })
    .unwrap()
    .integrate(&mut sys, 0.0, [1.0, 0.0], t_event + 0.1, |_| {})
    .unwrap();
    eprintln!(
        "model switch to ω = 100 rad/s: {:?} (at most 3 rejections)",
        out.stats
    );
    assert!(out.stats.rejected <= 3, "{:?}", out.stats);
    let tau = out.t - t_event;
    let exact = [-(100.0 * tau).sin() / 100.0, -(100.0 * tau).cos()];
    assert!(
        (out.y[0] - exact[0]).abs() < 1e-9,
        "{:?} vs {exact:?}",
        out.y
    );
    assert!(
        (out.y[1] - exact[1]).abs() < 1e-7,
        "{:?} vs {exact:?}",
        out.y
    );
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
    let y0 = [0.0, 20.0];
    let exact = Dopri5::new(Dopri5Options {
        rtol: 1e-13,
        atol: [1e-15; 2],
        ..Default::default()
    })
    .unwrap()
    .integrate(
        &mut FourBarUnderGravity::with_drive(true),
        0.0,
        y0,
        1.0,
        |_| {},
    )
    .unwrap()
    .y;
    let error = |y: State| (y[0] - exact[0]).abs().max((y[1] - exact[1]).abs());
    let dopri = Dopri5::new(Dopri5Options {
        rtol: 1e-9,
        atol: [1e-9; 2],
        ..Default::default()
    })
    .unwrap()
    .integrate(
        &mut FourBarUnderGravity::with_drive(true),
        0.0,
        y0,
        1.0,
        |_| {},
    )
    .unwrap();
    let mut rows = Vec::new();
    for rtol in [1e-9, 3e-10] {
        let out = Adams::new(AdamsOptions {
            rtol,
            atol: [rtol; 2],
            ..Default::default()
        })
        .unwrap()
        .integrate(
            &mut FourBarUnderGravity::with_drive(true),
            0.0,
            y0,
            1.0,
            |_| {},
        )
        .unwrap();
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
        let ours = Adams::new(AdamsOptions { rtol: 1e-10, atol: [1e-12; 2], ..Default::default() })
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

/// θ′ = √(1 − t): the derivative is NaN beyond t = 1 s.
struct Nan;
impl OdeSystem for Nan {
    fn derivative(&mut self, t: f64, _y: State) -> Result<State> {
        Ok([(1.0 - t).sqrt(), 0.0])
    }
}

#[test]
fn nan_derivative_is_non_finite_error() {
    let r = Adams::new(AdamsOptions::default()).unwrap().integrate(
        &mut Nan,
        0.0,
        [0.0, 0.0],
        2.0,
        |_| {},
    );
    assert!(
        matches!(r, Err(Error::NonFinite { what: "derivative", t, .. }) if t > 1.0),
        "{r:?}"
    );
}

#[test]
fn nan_reset_is_non_finite_error() {
    let mut ball = Ball {
        restitution: f64::NAN,
        direction: Direction::Falling,
        snap: true,
    };
    let r = Adams::new(AdamsOptions::default()).unwrap().integrate(
        &mut ball,
        0.0,
        [1.0, 0.0],
        2.0,
        |_| {},
    );
    assert!(matches!(r, Err(Error::NonFinite { .. })), "{r:?}");
}

#[test]
fn max_steps_is_too_many_steps() {
    let options = AdamsOptions {
        max_steps: 10,
        ..Default::default()
    };
    let r = Adams::new(options).unwrap().integrate(
        &mut Oscillator::plain(1.0),
        0.0,
        [1.0, 0.0],
        100.0,
        |_| {},
    );
    assert!(
        matches!(r, Err(Error::TooManySteps { steps: 10, t, .. }) if t < 100.0),
        "{r:?}"
    );
}

/// y′ = y², y(0) = 1: y = 1/(1 − t) blows up at t = 1 s.
struct BlowUp;
impl OdeSystem for BlowUp {
    fn derivative(&mut self, _t: f64, y: State) -> Result<State> {
        Ok([y[0] * y[0], 0.0])
    }
}

#[test]
fn finite_time_blow_up_is_underflow_or_too_many_steps_never_a_hang() {
    for (rtol, max_order) in [(1e-9, 12), (1e-6, 12), (1e-3, 12), (1e-4, 1), (1e-6, 3)] {
        let options = AdamsOptions {
            rtol,
            atol: [rtol; 2],
            max_order,
            max_steps: 20_000,
            ..Default::default()
        };
        let r = Adams::new(options)
            .unwrap()
            .integrate(&mut BlowUp, 0.0, [1.0, 0.0], 2.0, |_| {});
        match r {
            Err(ref e @ Error::StepSizeUnderflow { t, theta, .. })
            | Err(ref e @ Error::TooManySteps { t, theta, .. }) => {
                eprintln!("blow-up, rtol {rtol:e}, max order {max_order}: {e}");
                assert!(theta.is_finite(), "rtol {rtol:e}: θ = {theta}");
                // At the pole, within what the tolerance makes of it: the numerical
                // solution is 1/(t* − t) for a t* off by the error in 1/θ + t = 1.
                assert!(
                    (t - 1.0).abs() < 1e3 * rtol,
                    "rtol {rtol:e}, order {max_order}: t = {t}"
                );
                assert!(theta > 1e2, "rtol {rtol:e}, order {max_order}: θ = {theta}");
            }
            other => panic!("rtol {rtol:e}, order {max_order}: {other:?}"),
        }
    }
}

struct Failing;
impl OdeSystem for Failing {
    fn derivative(&mut self, t: f64, y: State) -> Result<State> {
        if t > 0.5 {
            Err(Error::ClosureFailed {
                theta: y[0],
                loop_index: 2,
                residual: 1.0,
                iterations: 7,
            })
        } else {
            Ok([1.0, 0.0])
        }
    }
}

#[test]
fn system_errors_propagate_unchanged() {
    let r = Adams::new(AdamsOptions::default()).unwrap().integrate(
        &mut Failing,
        0.0,
        [0.0, 0.0],
        1.0,
        |_| {},
    );
    assert!(
        matches!(
            r,
            Err(Error::ClosureFailed {
                loop_index: 2,
                iterations: 7,
                ..
            })
        ),
        "{r:?}"
    );
}

#[test]
fn invalid_options_and_spans_are_rejected() {
    let d = AdamsOptions::default();
    let bad = [
        AdamsOptions { max_order: 0, ..d },
        AdamsOptions { max_order: 13, ..d },
        AdamsOptions { rtol: -1.0, ..d },
        AdamsOptions {
            rtol: f64::NAN,
            ..d
        },
        AdamsOptions {
            atol: [0.0, 1.0],
            ..d
        },
        AdamsOptions {
            atol: [1.0, f64::INFINITY],
            ..d
        },
        AdamsOptions {
            initial_step: Some(f64::NAN),
            ..d
        },
        AdamsOptions {
            initial_step: Some(-1e-3),
            ..d
        },
        AdamsOptions { max_step: 0.0, ..d },
        AdamsOptions {
            max_step: f64::NAN,
            ..d
        },
        AdamsOptions {
            min_step_relative: -1.0,
            ..d
        },
        AdamsOptions {
            event_tolerance: 0.0,
            ..d
        },
    ];
    for o in bad {
        assert!(
            matches!(Adams::new(o), Err(Error::InvalidParameter { .. })),
            "{o:?}"
        );
    }
    for max_order in [1, 12] {
        assert!(Adams::new(AdamsOptions { max_order, ..d }).is_ok());
    }
    let mut a = Adams::new(d).unwrap();
    let mut sys = Oscillator::plain(1.0);
    for (t0, y0, t_end) in [
        (1.0, [0.0, 0.0], 0.0),
        (0.0, [f64::NAN, 0.0], 1.0),
        (0.0, [0.0, f64::INFINITY], 1.0),
        (0.0, [0.0, 0.0], f64::INFINITY),
        (f64::NAN, [0.0, 0.0], 1.0),
    ] {
        let r = a.integrate(&mut sys, t0, y0, t_end, |_| {});
        assert!(matches!(r, Err(Error::InvalidParameter { .. })), "{r:?}");
    }
    let out = a.integrate(&mut sys, 2.0, [1.0, 0.0], 2.0, |_| {}).unwrap();
    assert_eq!((out.t, out.y), (2.0, [1.0, 0.0]));
}

/// The same integrator run twice gives the same result: nothing of a run leaks into the
/// next (the history is restarted at t0).
#[test]
fn a_second_run_repeats_the_first() {
    let mut a = adams(1e-9);
    let first = a
        .integrate(
            &mut FourBarUnderGravity::new(),
            0.0,
            [0.3, 8.0],
            1.0,
            |_| {},
        )
        .unwrap();
    let _ = a
        .integrate(&mut Oscillator::plain(5.0), 0.0, [1.0, 0.0], 2.0, |_| {})
        .unwrap();
    let again = a
        .integrate(
            &mut FourBarUnderGravity::new(),
            0.0,
            [0.3, 8.0],
            1.0,
            |_| {},
        )
        .unwrap();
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

/// θ′ = 1, θ̇′ = −θ̇, one event g = θ − level; `Continue` or a `Reset` that sets θ̇ = 2.
struct LateLevel {
    level: f64,
    reset: bool,
}
impl OdeSystem for LateLevel {
    fn derivative(&mut self, _t: f64, y: State) -> Result<State> {
        Ok([1.0, -y[1]])
    }
    fn event_count(&self) -> usize {
        1
    }
    fn events(&mut self, _t: f64, y: State, out: &mut [f64]) -> Result<()> {
        out[0] = y[0] - self.level;
        Ok(())
    }
    fn on_event(&mut self, _i: usize, _t: f64, y: State) -> Result<EventAction> {
        Ok(if self.reset {
            EventAction::Reset([y[0], 2.0])
        } else {
            EventAction::Continue
        })
    }
}

/// Regression (both adaptive integrators): at t = 1000 s the step floor is 1e-11 s, and
/// an event located 2–5e-12 s before t_end left less than that to go; the restart asked
/// for that remainder as its step and the run failed with `StepSizeUnderflow`. What is
/// left below the floor is now the last step.
#[test]
fn an_event_just_short_of_the_end_is_not_a_step_size_underflow() {
    fn check<I: Integrator>(name: &str, mut make: impl FnMut() -> I) {
        let (t0, t_end) = (1000.0, 1001.0);
        for gap in [3e-12, 5e-12] {
            for reset in [false, true] {
                let mut sys = LateLevel {
                    level: 1.0 - gap,
                    reset,
                };
                let mut events = Vec::new();
                let out = make()
                    .integrate(&mut sys, t0, [0.0, 1.0], t_end, |r| {
                        if let Report::Event(e) = r {
                            events.push(*e);
                        }
                    })
                    .unwrap_or_else(|e| panic!("{name}, gap {gap:e}, reset {reset}: {e}"));
                assert_eq!(events.len(), 1, "{name}");
                let left = t_end - events[0].t;
                assert!(
                    left > 0.0 && left < 1e-11,
                    "{name}, gap {gap:e}: {left:e} s left"
                );
                assert_eq!((out.t, out.termination), (t_end, Termination::EndTime));
                assert!((out.y[0] - 1.0).abs() < 1e-9, "{name}: {:?}", out.y);
                let omega = if reset { 2.0 } else { (-1.0_f64).exp() };
                assert!((out.y[1] - omega).abs() < 1e-9, "{name}: {:?}", out.y);
            }
        }
    }
    check("Adams", || Adams::new(AdamsOptions::default()).unwrap());
    check("DOPRI5", || Dopri5::new(Dopri5Options::default()).unwrap());
}

/// A span shorter than the step floor is one step, as the floor is relative to the time
/// (both adaptive integrators).
#[test]
fn a_span_below_the_step_floor_is_one_step() {
    fn check<I: Integrator>(mut integrator: I) {
        let out = integrator
            .integrate(&mut Oscillator::plain(1.0), 0.0, [0.0, 1.0], 1e-15, |_| {})
            .unwrap();
        assert_eq!(out.t, 1e-15);
        assert_eq!(out.stats.accepted, 1);
        assert!(
            (out.y[0] - 1e-15).abs() < 1e-30 && out.y[1] == 1.0,
            "{:?}",
            out.y
        );
    }
    check(Adams::new(AdamsOptions::default()).unwrap());
    check(Dopri5::new(Dopri5Options::default()).unwrap());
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
            initial_step,
            max_steps: 10_000,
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
