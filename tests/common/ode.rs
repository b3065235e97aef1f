//! ODE systems with known solutions and events, the integrators that run them, and ways to
//! collect a run's steps and events; shared by tests/integrate.rs and tests/adams.rs
//! (`#[path = "common/ode.rs"] mod ode;`).
#![allow(dead_code)] // each test file uses its own part

use std::f64::consts::PI;

use linkdyn::integrate::{
    Adams, AdamsOptions, AdaptiveOptions, Direction, Dop853, Dopri5, Dopri5Options, EventAction,
    EventRecord, Integrator, OdeSystem, Outcome, Report, Rk4, Rk4Options, State, StepView,
};
use linkdyn::{Error, Result};

/// Adams with relative tolerance `rtol` and absolute tolerance 1e-3·rtol.
pub fn adams(rtol: f64) -> Adams {
    Adams::new(AdamsOptions {
        adaptive: AdaptiveOptions {
            rtol,
            atol: [1e-3 * rtol; 2],
            ..Default::default()
        },
        ..Default::default()
    })
    .expect("valid options")
}

/// Tight DOPRI5 options: rtol 1e-12, atol 1e-14 on both components.
pub fn tight() -> Dopri5Options {
    Dopri5Options {
        rtol: 1e-12,
        atol: [1e-14; 2],
        ..Default::default()
    }
}

/// DOPRI5 with [`tight`] options.
pub fn dopri_tight() -> Dopri5 {
    Dopri5::new(tight()).expect("valid options")
}

/// DOP853 with [`tight`] options.
pub fn dop853_tight() -> Dop853 {
    Dop853::new(tight()).expect("valid options")
}

/// RK4 with the fixed step `step` (s).
pub fn rk4(step: f64) -> Rk4 {
    Rk4::new(Rk4Options {
        step,
        ..Default::default()
    })
    .expect("valid options")
}

/// Every accepted step of one run from t = 0, and the outcome.
pub fn steps_of(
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

/// Every event of one run from t = 0, and the outcome.
pub fn events_of(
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

/// θ̈ = −ω²θ; optional event g = θ − level with a direction and an action.
pub struct Oscillator {
    pub omega: f64,
    pub level: Option<(f64, Direction, EventAction)>,
}

impl Oscillator {
    pub fn plain(omega: f64) -> Self {
        Oscillator { omega, level: None }
    }
    pub fn exact(&self, t: f64, y0: State) -> State {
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

/// y₀′ = λ₀y₀, y₁′ = λ₁y₁.
pub struct Linear(pub [f64; 2]);
impl OdeSystem for Linear {
    fn derivative(&mut self, _t: f64, y: State) -> Result<State> {
        Ok([self.0[0] * y[0], self.0[1] * y[1]])
    }
}

/// The complete elliptic integral of the first kind K(k) = π / (2 AGM(1, √(1 − k²))).
pub fn elliptic_k(k: f64) -> f64 {
    let (mut a, mut b) = (1.0_f64, (1.0 - k * k).sqrt());
    while (a - b).abs() > 1e-16 * a {
        (a, b) = (0.5 * (a + b), (a * b).sqrt());
    }
    PI / (2.0 * a)
}

/// θ̈ = −ω₀² sin θ, event g = θ̇ (the turning points).
pub struct Pendulum {
    pub omega0: f64,
    pub direction: Direction,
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

/// Height (m), velocity (m/s); bounce with restitution e when the height reaches 0.
pub struct Ball {
    pub restitution: f64,
    pub direction: Direction,
    /// Put the height exactly on the ground at a bounce (else keep the interpolated one).
    pub snap: bool,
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

/// The first `n` bounce times (s) of a ball dropped from 1 m at rest, restitution `e`.
pub fn bounce_times(e: f64, n: usize) -> Vec<f64> {
    let t1 = (2.0_f64 / 9.81).sqrt();
    let v1 = 9.81 * t1;
    let mut times = vec![t1];
    for k in 1..n {
        times.push(times[k - 1] + 2.0 * e.powi(k as i32) * v1 / 9.81);
    }
    times
}

/// θ′ = 1 (θ = t) with several levels inside one large step.
pub struct Ramp {
    pub levels: Vec<f64>,
    pub action: EventAction,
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

/// A model that switches from one event function to two at its first event.
pub struct Switching {
    pub phase: usize,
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

/// θ̈ = −ω²θ with ω = 1 rad/s until θ falls through 0, then a reset onto a 100× faster
/// oscillator (ω = 100 rad/s) with the same state.
pub struct Stiffening {
    pub omega: f64,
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

/// θ′ = 1, θ̇′ = −θ̇, one event g = θ − level; `Continue` or a `Reset` that sets θ̇ = 2.
pub struct LateLevel {
    pub level: f64,
    pub reset: bool,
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

/// θ′ = √(1 − t): the derivative is NaN beyond t = 1 s.
pub struct Nan;
impl OdeSystem for Nan {
    fn derivative(&mut self, t: f64, _y: State) -> Result<State> {
        Ok([(1.0 - t).sqrt(), 0.0])
    }
}

/// θ′ = 1 with an event function that is NaN beyond t = 0.5 s.
pub struct NanEvent;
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

/// y′ = y², y(0) = 1: y = 1/(1 − t) blows up at t = 1 s.
pub struct BlowUp;
impl OdeSystem for BlowUp {
    fn derivative(&mut self, _t: f64, y: State) -> Result<State> {
        Ok([y[0] * y[0], 0.0])
    }
}

/// θ′ = 1 until t = 0.5 s, then a `ClosureFailed` (loop 2, 7 iterations) from the system.
pub struct Failing;
impl OdeSystem for Failing {
    fn derivative(&mut self, t: f64, y: State) -> Result<State> {
        if t > 0.5 {
            Err(Error::ClosureFailed {
                theta: y[0],
                loop_index: 2,
                residual: 1.0,
                iterations: 7,
                joints: Vec::new(),
            })
        } else {
            Ok([1.0, 0.0])
        }
    }
}
