//! Integrators against known solutions; event location; guards.

use std::f64::consts::PI;

use linkdyn::integrate::{
    Direction, Dopri5, Dopri5Options, EventAction, EventRecord, Integrator, OdeSystem, Report, Rk4,
    Rk4Options, State, Termination,
};
use linkdyn::{Error, Result};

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

fn tight() -> Dopri5Options {
    Dopri5Options {
        rtol: 1e-12,
        atol: [1e-14; 2],
        ..Default::default()
    }
}

fn events_of(
    integrator: &mut impl Integrator,
    sys: &mut impl OdeSystem,
    y0: State,
    t_end: f64,
) -> (Vec<EventRecord>, linkdyn::integrate::Outcome) {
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

#[test]
fn dopri5_oscillator_ten_periods_matches_analytic_and_conserves_energy() {
    let omega = 2.0;
    let mut sys = Oscillator::plain(omega);
    let y0 = [1.0, 0.5];
    let t_end = 10.0 * 2.0 * PI / omega;
    let energy = |y: State| 0.5 * y[1] * y[1] + 0.5 * omega * omega * y[0] * y[0];
    let e0 = energy(y0);
    let mut drift = 0.0_f64;
    let mut worst = 0.0_f64;
    let options = Dopri5Options {
        rtol: 1e-10,
        ..Default::default()
    };
    let out = Dopri5::new(options)
        .unwrap()
        .integrate(&mut sys, 0.0, y0, t_end, |r| {
            if let Report::Step(s) = r {
                drift = drift.max((energy(s.y1()) - e0).abs() / e0);
                let ex = Oscillator::plain(omega).exact(s.t1(), y0);
                worst = worst
                    .max((s.y1()[0] - ex[0]).abs())
                    .max((s.y1()[1] - ex[1]).abs());
            }
        })
        .unwrap();
    assert_eq!(out.t, t_end);
    assert_eq!(out.termination, Termination::EndTime);
    let ex = sys.exact(t_end, y0);
    assert!((out.y[0] - ex[0]).abs() < 1e-8, "{:?} vs {ex:?}", out.y);
    assert!((out.y[1] - ex[1]).abs() < 2e-8, "{:?} vs {ex:?}", out.y);
    assert!(worst < 2e-8, "worst step-end error {worst:e}");
    assert!(drift < 1e-8, "energy drift {drift:e}");
    // FSAL: six new evaluations per attempted step, plus the first and the hinit probe.
    let s = out.stats;
    assert_eq!(
        s.derivative_evaluations,
        6 * (s.accepted + s.rejected) + 2,
        "{s:?}"
    );
    assert!(s.accepted > 50 && s.accepted < 5000, "{s:?}");
}

#[test]
fn rk4_convergence_slope_is_four() {
    let mut sys = Oscillator::plain(1.0);
    let y0 = [1.0, 0.0];
    let t_end = 10.0 * 2.0 * PI;
    let ex = sys.exact(t_end, y0);
    let errors: Vec<f64> = [0.1, 0.05, 0.025]
        .iter()
        .map(|&h| {
            let mut rk4 = Rk4::new(Rk4Options {
                step: h,
                ..Default::default()
            })
            .unwrap();
            let out = rk4.integrate(&mut sys, 0.0, y0, t_end, |_| {}).unwrap();
            assert_eq!(out.t, t_end);
            (out.y[0] - ex[0]).hypot(out.y[1] - ex[1])
        })
        .collect();
    for w in errors.windows(2) {
        let slope = (w[0] / w[1]).log2();
        assert!(
            (slope - 4.0).abs() < 0.2,
            "slope {slope}, errors {errors:?}"
        );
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
fn dopri5_exponential_growth_and_decay() {
    let lambda = [-1.5, 0.7];
    let mut sys = Linear(lambda);
    let options = Dopri5Options {
        rtol: 1e-12,
        atol: [1e-20; 2],
        ..Default::default()
    };
    let out = Dopri5::new(options)
        .unwrap()
        .integrate(&mut sys, 0.0, [1.0, 1.0], 5.0, |_| {})
        .unwrap();
    for (i, l) in lambda.iter().enumerate() {
        let ex = (l * 5.0).exp();
        assert!(
            (out.y[i] / ex - 1.0).abs() < 1e-9,
            "{i}: {} vs {ex}",
            out.y[i]
        );
    }
}

/// The complete elliptic integral of the first kind K(k) = π / (2 AGM(1, √(1 − k²))).
fn elliptic_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0_f64, (1.0 - k * k).sqrt());
    while (a - b).abs() > 1e-16 * a {
        (a, b) = (0.5 * (a + b), (a * b).sqrt());
    }
    PI / (2.0 * a)
}

/// θ̈ = −(g/L) sin θ, event g = θ̇ (the turning points).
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
    // θ̇ = 0 at the start does not fire; it rises through 0 at T/2 and falls through 0 at T.
    let mut sys = Pendulum {
        omega0,
        direction: Direction::Falling,
    };
    let (events, out) = events_of(
        &mut Dopri5::new(tight()).unwrap(),
        &mut sys,
        [amplitude, 0.0],
        10.0,
    );
    assert_eq!(out.termination, Termination::Event { index: 0 });
    assert_eq!(events.len(), 1);
    assert!(
        (out.t / period - 1.0).abs() < 1e-9,
        "period {} vs {period}",
        out.t
    );
    assert!((out.y[0] - amplitude).abs() < 1e-9);
    // Rising stops at the half period, at the other extreme.
    sys.direction = Direction::Rising;
    let (_, out) = events_of(
        &mut Dopri5::new(tight()).unwrap(),
        &mut sys,
        [amplitude, 0.0],
        10.0,
    );
    assert!((out.t / (0.5 * period) - 1.0).abs() < 1e-9);
    assert!((out.y[0] + amplitude).abs() < 1e-9);
}

#[test]
fn dense_output_matches_analytic_inside_steps() {
    let omega = 3.0;
    let y0 = [0.2, 1.0];
    let reference = Oscillator::plain(omega);
    for use_rk4 in [false, true] {
        let mut worst = 0.0_f64;
        let mut t_prev = 0.0;
        let mut gaps = 0.0_f64;
        let mut observer = |r: Report<'_>| {
            if let Report::Step(s) = r {
                gaps = gaps.max((s.t0() - t_prev).abs());
                t_prev = s.t1();
                for j in 1..8 {
                    let t = s.t0() + (s.t1() - s.t0()) * j as f64 / 8.0;
                    let (y, ex) = (s.interpolate(t), reference.exact(t, y0));
                    worst = worst
                        .max((y[0] - ex[0]).abs())
                        .max((y[1] - ex[1]).abs() / omega);
                }
                assert_eq!(s.interpolate(s.t0()), s.y0());
                assert_eq!(s.interpolate(s.t1()), s.y1());
            }
        };
        let mut sys = Oscillator::plain(omega);
        if use_rk4 {
            let options = Rk4Options {
                step: 2e-3,
                ..Default::default()
            };
            Rk4::new(options)
                .unwrap()
                .integrate(&mut sys, 0.0, y0, 5.0, &mut observer)
                .unwrap();
        } else {
            let options = Dopri5Options {
                rtol: 1e-10,
                ..Default::default()
            };
            Dopri5::new(options)
                .unwrap()
                .integrate(&mut sys, 0.0, y0, 5.0, &mut observer)
                .unwrap();
        }
        assert_eq!(gaps, 0.0, "steps tile the span");
        assert!((t_prev - 5.0).abs() == 0.0);
        assert!(worst < 1e-8, "rk4 = {use_rk4}: dense error {worst:e}");
    }
}

#[test]
fn crossing_times_of_an_angle_with_direction_filtering() {
    // θ = cos 2t crosses 0.5 falling at π/6 + kπ and rising at 5π/6 + kπ.
    let omega = 2.0;
    let t_end = 3.0 * PI;
    let falling: Vec<f64> = (0..3).map(|k| PI / 6.0 + k as f64 * PI).collect();
    let rising: Vec<f64> = (0..3).map(|k| 5.0 * PI / 6.0 + k as f64 * PI).collect();
    let mut either: Vec<f64> = falling.iter().chain(&rising).copied().collect();
    either.sort_by(f64::total_cmp);
    for (direction, expected) in [
        (Direction::Falling, &falling),
        (Direction::Rising, &rising),
        (Direction::Either, &either),
    ] {
        let mut sys = Oscillator {
            omega,
            level: Some((0.5, direction, EventAction::Continue)),
        };
        let (events, out) = events_of(
            &mut Dopri5::new(tight()).unwrap(),
            &mut sys,
            [1.0, 0.0],
            t_end,
        );
        assert_eq!(out.t, t_end);
        assert_eq!(out.termination, Termination::EndTime);
        assert_eq!(events.len(), expected.len(), "{direction:?}");
        for (e, &t) in events.iter().zip(expected) {
            assert!((e.t - t).abs() <= 1e-10, "{direction:?}: {} vs {t}", e.t);
            assert!((e.before[0] - 0.5).abs() < 1e-10);
            assert_eq!(e.after, e.before);
        }
        let (events, _) = events_of(
            &mut Rk4::new(Rk4Options {
                step: 1e-3,
                ..Default::default()
            })
            .unwrap(),
            &mut sys,
            [1.0, 0.0],
            t_end,
        );
        assert_eq!(events.len(), expected.len(), "RK4 {direction:?}");
        for (e, &t) in events.iter().zip(expected) {
            assert!(
                (e.t - t).abs() <= 1e-10,
                "RK4 {direction:?}: {} vs {t}",
                e.t
            );
        }
    }
}

#[test]
fn stop_ends_the_run_at_the_event() {
    let mut sys = Oscillator {
        omega: 2.0,
        level: Some((0.5, Direction::Rising, EventAction::Stop)),
    };
    let mut last_t1 = 0.0;
    let mut events = 0;
    let out = Dopri5::new(tight())
        .unwrap()
        .integrate(&mut sys, 0.0, [1.0, 0.0], 100.0, |r| match r {
            Report::Step(s) => last_t1 = s.t1(),
            Report::Event(_) => events += 1,
        })
        .unwrap();
    assert_eq!(out.termination, Termination::Event { index: 0 });
    assert!((out.t - 5.0 * PI / 6.0).abs() <= 1e-10);
    assert_eq!(last_t1, out.t, "no step reported past the event");
    assert_eq!(events, 1);
    assert!((out.y[0] - 0.5).abs() < 1e-10);
    assert!((out.y[1] - 2.0 * (5.0 * PI / 3.0_f64).sin().abs()).abs() < 1e-9);
}

/// Height y (m), velocity (m/s); bounce with restitution e when the height reaches 0.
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

/// One integration of the ball returning its events.
type BallRun<'a> = &'a mut dyn FnMut(&mut Ball) -> Vec<EventRecord>;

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
    let expected = bounce_times(e, 6);
    let t_end = expected[5] + 0.01;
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
        let integrators: [BallRun<'_>; 2] = [
            &mut |b| events_of(&mut Dopri5::new(tight()).unwrap(), b, [1.0, 0.0], t_end).0,
            &mut |b| {
                let options = Rk4Options {
                    step: 0.01,
                    ..Default::default()
                };
                events_of(&mut Rk4::new(options).unwrap(), b, [1.0, 0.0], t_end).0
            },
        ];
        for run in integrators {
            let events = run(&mut ball);
            let times: Vec<f64> = events.iter().map(|e| e.t).collect();
            assert_eq!(
                events.len(),
                6,
                "{direction:?} snap {snap}: {times:?} vs {expected:?}"
            );
            for (ev, &t) in events.iter().zip(&expected) {
                assert!((ev.t - t).abs() <= 1e-10, "{} vs {t}", ev.t);
                assert!(ev.before[1] < 0.0 && ev.after[1] > 0.0);
                assert!((ev.after[1] + e * ev.before[1]).abs() < 1e-15);
            }
        }
    }
}

#[test]
fn a_zero_at_the_start_does_not_fire() {
    // θ = sin t: g = θ is 0 at t = 0, then crosses at π and 2π.
    let mut sys = Oscillator {
        omega: 1.0,
        level: Some((0.0, Direction::Either, EventAction::Continue)),
    };
    let (events, _) = events_of(
        &mut Dopri5::new(tight()).unwrap(),
        &mut sys,
        [0.0, 1.0],
        7.0,
    );
    let times: Vec<f64> = events.iter().map(|e| e.t).collect();
    assert_eq!(times.len(), 2, "{times:?}");
    assert!((times[0] - PI).abs() < 1e-10 && (times[1] - 2.0 * PI).abs() < 1e-10);
}

/// θ′ = 1 (θ = t) with two levels inside one large step.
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
    let options = Dopri5Options {
        initial_step: Some(10.0),
        ..Default::default()
    };
    let mut ramp = Ramp {
        levels: vec![0.7, 0.3, 0.5],
        action: EventAction::Continue,
    };
    let (events, out) = events_of(
        &mut Dopri5::new(options).unwrap(),
        &mut ramp,
        [0.0, 0.0],
        1.0,
    );
    assert_eq!(out.stats.rejected, 0);
    let order: Vec<(usize, f64)> = events.iter().map(|e| (e.index, e.t)).collect();
    assert_eq!(order.iter().map(|o| o.0).collect::<Vec<_>>(), [1, 2, 0]);
    for ((_, t), ex) in order.iter().zip([0.3, 0.5, 0.7]) {
        assert!((t - ex).abs() <= 1e-12);
    }
    ramp.action = EventAction::Stop;
    let (_, out) = events_of(
        &mut Dopri5::new(options).unwrap(),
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
    let (events, _) = events_of(
        &mut Dopri5::new(tight()).unwrap(),
        &mut sys,
        [1.0, 0.0],
        6.0,
    );
    let got: Vec<usize> = events.iter().map(|e| e.index).collect();
    assert_eq!(got, [0, 1, 1, 0]);
    for (e, k) in events.iter().zip([1.0, 2.0, 4.0, 5.0]) {
        assert!((e.t - k * PI / 3.0).abs() < 1e-10);
    }
}

/// θ′ = √(1 − t): the derivative is NaN beyond t = 1 s.
struct Nan;
impl OdeSystem for Nan {
    fn derivative(&mut self, t: f64, _y: State) -> Result<State> {
        Ok([(1.0 - t).sqrt(), 0.0])
    }
}

#[test]
fn nan_derivative_is_non_finite_error() {
    let r = Dopri5::new(Dopri5Options::default()).unwrap().integrate(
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
    let r = Rk4::new(Rk4Options {
        step: 0.3,
        ..Default::default()
    })
    .unwrap()
    .integrate(&mut Nan, 0.0, [0.0, 0.0], 2.0, |_| {});
    assert!(matches!(r, Err(Error::NonFinite { .. })), "{r:?}");
}

struct NanEvent;
impl OdeSystem for NanEvent {
    fn derivative(&mut self, _t: f64, _y: State) -> Result<State> {
        Ok([1.0, 0.0])
    }
    fn event_count(&self) -> usize {
        1
    }
    fn events(&mut self, t: f64, _y: State, out: &mut [f64]) -> Result<()> {
        out[0] = if t > 0.5 { f64::NAN } else { 1.0 };
        Ok(())
    }
}

#[test]
fn nan_event_function_and_nan_reset_are_non_finite_errors() {
    let r = Dopri5::new(Dopri5Options::default()).unwrap().integrate(
        &mut NanEvent,
        0.0,
        [0.0, 0.0],
        2.0,
        |_| {},
    );
    assert!(
        matches!(
            r,
            Err(Error::NonFinite {
                what: "event function",
                ..
            })
        ),
        "{r:?}"
    );
    let mut ball = Ball {
        restitution: f64::NAN,
        direction: Direction::Falling,
        snap: true,
    };
    let r = Dopri5::new(Dopri5Options::default()).unwrap().integrate(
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
    let options = Dopri5Options {
        max_steps: 10,
        ..Default::default()
    };
    let r = Dopri5::new(options).unwrap().integrate(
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
    let options = Rk4Options {
        step: 0.1,
        max_steps: 10,
        ..Default::default()
    };
    let r = Rk4::new(options).unwrap().integrate(
        &mut Oscillator::plain(1.0),
        0.0,
        [1.0, 0.0],
        100.0,
        |_| {},
    );
    assert!(
        matches!(r, Err(Error::TooManySteps { steps: 10, .. })),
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
    let r = Dopri5::new(Dopri5Options::default()).unwrap().integrate(
        &mut BlowUp,
        0.0,
        [1.0, 0.0],
        2.0,
        |_| {},
    );
    match r {
        Err(Error::StepSizeUnderflow { t, theta, .. })
        | Err(Error::TooManySteps { t, theta, .. }) => {
            assert!(t < 1.0 && t > 0.999, "t = {t}");
            assert!(theta.is_finite() && theta > 1e3);
        }
        other => panic!("{other:?}"),
    }
    // A looser tolerance and a small step budget end with an error too, quickly.
    let options = Dopri5Options {
        rtol: 1e-6,
        atol: [1e-6; 2],
        max_steps: 200,
        ..Default::default()
    };
    let r = Dopri5::new(options)
        .unwrap()
        .integrate(&mut BlowUp, 0.0, [1.0, 0.0], 2.0, |_| {});
    match r {
        // (it may step past the pole before failing: explicit methods can at this rtol)
        Err(Error::StepSizeUnderflow { theta, .. }) | Err(Error::TooManySteps { theta, .. }) => {
            assert!(theta.is_finite())
        }
        other => panic!("{other:?}"),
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
    let r = Dopri5::new(Dopri5Options::default()).unwrap().integrate(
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
    let bad = [
        Dopri5Options {
            rtol: -1.0,
            ..Default::default()
        },
        Dopri5Options {
            atol: [0.0, 1.0],
            ..Default::default()
        },
        Dopri5Options {
            initial_step: Some(f64::NAN),
            ..Default::default()
        },
        Dopri5Options {
            max_step: 0.0,
            ..Default::default()
        },
        Dopri5Options {
            event_tolerance: 0.0,
            ..Default::default()
        },
    ];
    for o in bad {
        assert!(
            matches!(Dopri5::new(o), Err(Error::InvalidParameter { .. })),
            "{o:?}"
        );
    }
    assert!(matches!(
        Rk4::new(Rk4Options {
            step: -0.1,
            ..Default::default()
        }),
        Err(Error::InvalidParameter { .. })
    ));
    let mut d = Dopri5::new(Dopri5Options::default()).unwrap();
    let mut sys = Oscillator::plain(1.0);
    for (t0, y0, t_end) in [
        (1.0, [0.0, 0.0], 0.0),
        (0.0, [f64::NAN, 0.0], 1.0),
        (0.0, [0.0, 0.0], f64::INFINITY),
    ] {
        let r = d.integrate(&mut sys, t0, y0, t_end, |_| {});
        assert!(matches!(r, Err(Error::InvalidParameter { .. })), "{r:?}");
    }
    let out = d.integrate(&mut sys, 2.0, [1.0, 0.0], 2.0, |_| {}).unwrap();
    assert_eq!((out.t, out.y), (2.0, [1.0, 0.0]));
}

/// θ̈ = −ω²θ with ω = 1 rad/s until θ falls through 0, then a reset onto a 100× faster
/// oscillator (ω = 100 rad/s) with the same state.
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

/// After a reset the step restarts from the starting-step estimate at the new state, not
/// from the step the slow phase had grown to (100× too long for the fast one): the first
/// step after the event is accepted, and the fast phase still follows the exact solution.
#[test]
fn dopri5_restarts_the_step_size_after_a_reset() {
    let mut sys = Stiffening { omega: 1.0 };
    let mut dopri = Dopri5::new(Dopri5Options {
        rtol: 1e-10,
        atol: [1e-12; 2],
        ..Default::default()
    })
    .unwrap();
    let t_event = PI / 2.0; // θ = cos t falls through 0
    let mut slow_last = 0.0f64;
    let mut fast_first = None;
    let mut event_seen = false;
    let out = dopri
        .integrate(&mut sys, 0.0, [1.0, 0.0], t_event + 0.1, |r| match r {
            Report::Event(_) => event_seen = true,
            Report::Step(s) if !event_seen => slow_last = s.t1() - s.t0(),
            Report::Step(s) => {
                fast_first.get_or_insert(s.t1() - s.t0());
            }
        })
        .unwrap();
    let fast_first = fast_first.expect("steps after the event");
    // The slow phase grew its steps to ≈ 0.1 s; the first fast step is a hundredth of that.
    assert!(
        fast_first < 0.05 * slow_last.max(0.05),
        "{fast_first} after {slow_last}"
    );
    // Carrying the slow step over would cost a cascade of rejections (each shrinks by at
    // most 5×, and 0.1 s must come down to ≈ 1 ms); restarting costs none or one.
    assert!(out.stats.rejected <= 2, "{:?}", out.stats);
    // From θ = 0, θ̇ = −1 at t_event: θ = −sin(100 (t − t_event)) / 100.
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
