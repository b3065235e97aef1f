//! The books of a run in phases (`simulate::run_phases`): the energy scale, the work of
//! every load, the balance at the end, and the energy lost at maps and switches that move
//! θ or keep it. The model is a disc on a fixed axle whose equations the test writes
//! itself (constant inertia J, each load in closed form), so every number the books report
//! has a reference computed here from the state alone.

use linkdyn::eom::Terms;
use linkdyn::integrate::{Direction, Dopri5Options, State};
use linkdyn::simulate::{
    run_phases, Bookkeeping, Equations, HitAction, InitialState, Method, Phases, Record, Sample,
    SimulationOptions, Trajectory, Transition, WorkBooking, Workspace,
};
use linkdyn::{Load, LoadContext, Result};

/// One load on the disc.
#[derive(Debug, Clone, Copy)]
enum Part {
    /// A constant torque T, N·m: no potential, exact work T·Δθ.
    Torque(f64),
    /// A torsion spring of stiffness k (N·m/rad) about `rest` (rad), potential ½k(θ − rest)²,
    /// with a viscous damper c (N·m·s/rad) whose work has no closed form.
    Spring { k: f64, rest: f64, c: f64 },
}

impl Part {
    fn potential(self, theta: f64) -> Option<f64> {
        match self {
            Part::Torque(_) => None,
            Part::Spring { k, rest, .. } => Some(0.5 * k * (theta - rest) * (theta - rest)),
        }
    }
    fn non_conservative(self, omega: f64) -> f64 {
        match self {
            Part::Torque(t) => t,
            Part::Spring { c, .. } => -c * omega,
        }
    }
    fn moment(self, theta: f64, omega: f64) -> f64 {
        let spring = match self {
            Part::Torque(_) => 0.0,
            Part::Spring { k, rest, .. } => -k * (theta - rest),
        };
        spring + self.non_conservative(omega)
    }
}

/// A load known to the books by its name only: the disc's equations give its terms.
#[derive(Debug)]
struct Named(String);

impl Load for Named {
    fn generalised(&self, _ctx: &LoadContext<'_>) -> f64 {
        unreachable!("the disc's equations evaluate their loads themselves")
    }
    fn name(&self) -> String {
        self.0.clone()
    }
}

/// The disc: inertia J (kg·m²), its loads; the workspace is the solved θ.
struct Disc {
    inertia: f64,
    parts: Vec<Part>,
    names: Vec<Box<dyn Load>>,
}

impl Disc {
    fn new(inertia: f64, parts: &[Part]) -> Self {
        let names = (0..parts.len())
            .map(|k| Box::new(Named(format!("part {k}"))) as Box<dyn Load>)
            .collect();
        Self {
            inertia,
            parts: parts.to_vec(),
            names,
        }
    }
    fn kinetic(&self, omega: f64) -> f64 {
        0.5 * self.inertia * omega * omega
    }
    fn potential_sum(&self, theta: f64) -> f64 {
        self.parts.iter().filter_map(|p| p.potential(theta)).sum()
    }
}

impl Equations for Disc {
    type Workspace = f64;
    fn workspace(&self) -> f64 {
        f64::NAN
    }
    fn solve(&self, theta: f64, ws: &mut f64) -> Result<()> {
        *ws = theta;
        Ok(())
    }
    fn terms_at(&self, _t: f64, omega: f64, ws: &f64) -> Result<Terms> {
        let moment: f64 = self.parts.iter().map(|p| p.moment(*ws, omega)).sum();
        Ok(Terms {
            inertia: self.inertia,
            centripetal: 0.0,
            moment,
            acceleration: moment / self.inertia,
        })
    }
    fn loads(&self) -> &[Box<dyn Load>] {
        &self.names
    }
    fn potential(&self, k: usize, ws: &f64) -> Option<f64> {
        self.parts[k].potential(*ws)
    }
    fn non_conservative_into(&self, _t: f64, omega: f64, _ws: &f64, out: &mut [f64]) {
        for (o, p) in out.iter_mut().zip(&self.parts) {
            *o = p.non_conservative(omega);
        }
    }
    fn kinetic_energy(&self, omega: f64, _ws: &f64) -> f64 {
        self.kinetic(omega)
    }
    fn work(&self, k: usize, from: &f64, to: &f64) -> Option<f64> {
        match self.parts[k] {
            Part::Torque(t) => Some(t * (to - from)),
            Part::Spring { .. } => None,
        }
    }
}

/// What an event of a [`Script`] does.
enum Action {
    /// Ends the run.
    Stop,
    /// θ, θ̇ mapped within the phase.
    Map(fn(State) -> State),
    /// To phase `to`, θ, θ̇ mapped.
    Switch(usize, fn(State) -> State),
}

/// Discs as phases; one event, g = θ − `level` crossing in `direction`, in every phase.
struct Script {
    phases: Vec<Disc>,
    current: usize,
    level: f64,
    direction: Direction,
    action: Action,
}

impl Script {
    fn one(disc: Disc) -> Self {
        Self {
            phases: vec![disc],
            current: 0,
            level: f64::INFINITY,
            direction: Direction::Either,
            action: Action::Stop,
        }
    }
    fn at(mut self, level: f64, direction: Direction, action: Action) -> Self {
        self.level = level;
        self.direction = direction;
        self.action = action;
        self
    }
}

impl Phases for Script {
    type Equations = Disc;
    fn equations(&self, phase: usize) -> &Disc {
        &self.phases[phase]
    }
    fn current(&self) -> usize {
        self.current
    }
    fn event_count(&self) -> usize {
        usize::from(self.level.is_finite())
    }
    fn events(&mut self, _t: f64, y: State, _ws: &mut f64, out: &mut [f64]) -> Result<()> {
        out[0] = y[0] - self.level;
        Ok(())
    }
    fn event_direction(&self, _i: usize) -> Direction {
        self.direction
    }
    fn on_event(
        &mut self,
        _i: usize,
        _t: f64,
        y: State,
        ws: &mut Workspace<Self>,
    ) -> Result<Transition> {
        Ok(match self.action {
            Action::Stop => Transition::Stop,
            Action::Map(map) => Transition::Map(map(y)),
            Action::Switch(to, map) => {
                self.current = to;
                let state = map(y);
                *ws = state[0];
                Transition::Switch { to, state }
            }
        })
    }
}

fn options(duration: f64, output_interval: f64) -> SimulationOptions {
    SimulationOptions {
        duration,
        output_interval,
        method: Method::Dop853(Dopri5Options {
            rtol: 1e-12,
            atol: [1e-13, 1e-13],
            ..Default::default()
        }),
    }
}

const BOOKINGS: [WorkBooking; 2] = [WorkBooking::Exact, WorkBooking::Quadrature];

/// Runs `model` with the work booked by `work`; the run and its samples.
fn simulate(
    model: &mut Script,
    opts: &SimulationOptions,
    work: WorkBooking,
    initial: InitialState,
) -> (Trajectory, Vec<Sample>) {
    let mut samples = Vec::new();
    let books = Bookkeeping {
        work,
        ..Default::default()
    };
    let run = run_phases(model, opts, books, initial, |r| {
        if let Record::Sample { sample, .. } = r {
            samples.push(sample.clone());
        }
    })
    .unwrap();
    (run, samples)
}

/// Two opposed torques T₁ = 1 N·m and T₂ = −3 N·m on J = 0.5 kg·m², θ̇₀ = 4 rad/s: the
/// disc decelerates at 4 rad/s², turns back at t = 1 s after Δθ = 2 rad and is back at θ₀
/// at t = 2 s. The loads' summed |work| (|T₁| + |T₂|)·|Δθ| = 8 J at the turn is twice the
/// largest kinetic energy (4 J), and it is found only at a sample: at the end it is 0.
#[test]
fn opposed_torques_set_the_scale_with_their_summed_work_where_the_disc_turns_back() {
    let (j, torques, theta0, omega0) = (0.5, [1.0, -3.0], 0.3, 4.0);
    let accel = (torques[0] + torques[1]) / j;
    let opts = options(2.0, 0.01);
    for booking in BOOKINGS {
        let parts = torques.map(Part::Torque);
        let mut model = Script::one(Disc::new(j, &parts));
        let (run, samples) = simulate(
            &mut model,
            &opts,
            booking,
            InitialState::new(theta0, omega0),
        );
        assert_eq!(samples.len() as f64, opts.sample_count());
        let mut scale = 0.0_f64;
        for s in &samples {
            // Constant acceleration: θ and θ̇ by hand.
            let dtheta = omega0 * s.t + 0.5 * accel * s.t * s.t;
            let omega = omega0 + accel * s.t;
            assert!((s.theta - theta0 - dtheta).abs() < 1e-12, "{s:?}");
            assert!((s.omega - omega).abs() < 1e-12, "{s:?}");
            for (k, t) in torques.iter().enumerate() {
                assert!((s.work[k] - t * dtheta).abs() < 1e-11, "{booking:?} {s:?}");
            }
            let w_nc = (torques[0] + torques[1]) * dtheta;
            assert!((s.non_conservative_work - w_nc).abs() < 1e-11, "{s:?}");
            assert_eq!(s.potential, 0.0);
            assert!((s.kinetic - 0.5 * j * omega * omega).abs() < 1e-11, "{s:?}");
            let summed = (torques[0].abs() + torques[1].abs()) * dtheta.abs();
            scale = scale.max(0.5 * j * omega * omega).max(summed);
        }
        let at_end = 0.5 * j * run.final_state[1].powi(2);
        assert!(
            scale > 1.9 * at_end,
            "{scale} vs {at_end}: the turn sets the scale"
        );
        assert!(
            (run.energy_scale - scale).abs() < 1e-11 * scale,
            "{booking:?}: {} vs {scale}",
            run.energy_scale
        );
        assert!(run.relative_balance_error() < 1e-12, "{booking:?}");
    }
}

/// T₁ = 3 N·m and T₂ = −1 N·m from rest on J = 0.5 kg·m² (θ̈ = 4 rad/s²): every energy of
/// the books grows, and the run ends at 1.05 s, between the samples at 1.0 s and 1.1 s, so
/// the scale, (|T₁| + |T₂|)·Δθ(1.05 s), and the last balance are the final state's alone.
#[test]
fn a_run_that_ends_between_samples_takes_its_scale_and_balance_from_the_final_state() {
    let (j, torques, theta0) = (0.5, [3.0, -1.0], -0.2);
    let accel = (torques[0] + torques[1]) / j;
    let opts = options(1.05, 0.1);
    for booking in BOOKINGS {
        let parts = torques.map(Part::Torque);
        let mut model = Script::one(Disc::new(j, &parts));
        let (run, samples) = simulate(&mut model, &opts, booking, InitialState::at_rest(theta0));
        let last = samples.last().unwrap();
        assert!(
            last.t < run.final_time && run.final_time == 1.05,
            "{last:?}"
        );
        let dtheta = 0.5 * accel * 1.05 * 1.05;
        assert!((run.final_state[0] - theta0 - dtheta).abs() < 1e-12);
        let scale = (torques[0].abs() + torques[1].abs()) * dtheta;
        let at_last_sample = (torques[0].abs() + torques[1].abs()) * (last.theta - theta0);
        assert!(scale > 1.05 * at_last_sample);
        assert!(
            (run.energy_scale - scale).abs() < 1e-11 * scale,
            "{booking:?}: {} vs {scale}",
            run.energy_scale
        );
        // The work up to the end, T·Δθ per load, closes the balance there too.
        assert!(
            run.energy_balance_error < 1e-12 * scale,
            "{booking:?}: {}",
            run.energy_balance_error
        );
    }
}

/// A damped torsion spring released from rest at 0.6 rad from its rest angle: the potential
/// given up, V₀ − V, exceeds both the kinetic energy and the load's |work| (the damper takes
/// its share), so the change of potential is the scale. It peaks where the disc passes the
/// rest angle (≈ 0.84 s); a run that ends before that takes it from its final state.
#[test]
fn a_released_damped_spring_takes_its_scale_from_the_potential_given_up() {
    let (j, k, rest, c) = (0.5, 2.0, 0.1, 0.2);
    let part = Part::Spring { k, rest, c };
    let theta0 = rest + 0.6;
    let v0 = part.potential(theta0).unwrap();
    for (duration, ends_at_peak) in [(0.55, true), (3.0, false)] {
        let opts = options(duration, 0.1);
        let mut model = Script::one(Disc::new(j, &[part]));
        let (run, samples) = simulate(
            &mut model,
            &opts,
            WorkBooking::Quadrature,
            InitialState::at_rest(theta0),
        );
        let given_up = |theta: f64| v0 - part.potential(theta).unwrap();
        let mut states: Vec<State> = samples.iter().map(|s| [s.theta, s.omega]).collect();
        states.push(run.final_state);
        let mut scale = 0.0_f64;
        for &[theta, omega] in &states {
            // From rest, the load's work W = W_damper − ΔV is the kinetic energy.
            let kinetic = 0.5 * j * omega * omega;
            assert!(given_up(theta) >= kinetic);
            scale = scale.max(kinetic).max(given_up(theta).abs());
        }
        let at_end = given_up(run.final_state[0]);
        assert!(
            if ends_at_peak {
                at_end == scale
            } else {
                at_end < 0.9 * scale
            },
            "{at_end} vs {scale}"
        );
        assert!(scale > 1.05 * 0.5 * j * run.final_state[1].powi(2));
        assert!(
            (run.energy_scale - scale).abs() < 1e-12 * scale,
            "{duration}: {} vs {scale}",
            run.energy_scale
        );
        assert!(run.relative_balance_error() < 1e-9, "{duration}");
        for s in &samples {
            let spring = part.potential(s.theta).unwrap();
            assert_eq!(s.potential, spring);
            let damper = s.kinetic - given_up(s.theta); // W_damper = T − (V₀ − V)
            assert!(
                (s.non_conservative_work - damper).abs() < 1e-9 * v0,
                "{s:?}"
            );
            assert!((s.work[0] - s.kinetic).abs() < 1e-9 * v0, "{s:?}");
        }
    }
}

/// Kinetic energy before minus after, plus V(θ⁻) − V(θ⁺) for a map that moves θ, J.
fn loss(before: (&Disc, State), after: (&Disc, State)) -> f64 {
    let (a, x) = before;
    let (b, y) = after;
    a.kinetic(x[1]) - b.kinetic(y[1]) + a.potential_sum(x[0]) - b.potential_sum(y[0])
}

/// A ratchet that slips a tooth: each time the disc rises through θ = 0.5 rad it jumps
/// 0.2 rad ahead at 0.8 of its rate, in a spring's field (k = 2 N·m/rad about 0) under a
/// constant torque; the potential it gains at the jump is energy the map gave it, and the
/// torque does no work across the jump, whichever way the work is booked.
#[test]
fn a_map_that_moves_theta_books_the_change_of_potential_and_no_work() {
    let disc = || {
        Disc::new(
            0.5,
            &[
                Part::Spring {
                    k: 2.0,
                    rest: 0.0,
                    c: 0.0,
                },
                Part::Torque(0.3),
            ],
        )
    };
    let slip = |y: State| [y[0] + 0.2, 0.8 * y[1]];
    let d = disc();
    for booking in BOOKINGS {
        let mut model = Script::one(disc()).at(0.5, Direction::Rising, Action::Map(slip));
        let (run, samples) = simulate(
            &mut model,
            &options(10.0, 0.01),
            booking,
            InitialState::at_rest(-0.6),
        );
        assert!(run.events.len() >= 2, "{:?}", run.events);
        for e in &run.events {
            assert_eq!(e.action, HitAction::Mapped);
            // Only a rising crossing slips a tooth; the disc falls back through 0.5 too.
            assert!(e.before[1] > 0.0, "{e:?}");
            assert_eq!(e.after, slip(e.before));
            let lost = loss((&d, e.before), (&d, e.after));
            // The jump raises the spring's potential by 0.24 J or more: not a rounding.
            let potential = d.potential_sum(e.before[0]) - d.potential_sum(e.after[0]);
            assert!(potential < -0.2, "{potential} {lost}");
            assert!((e.energy_lost - lost).abs() < 1e-13, "{e:?} vs {lost}");
        }
        let total: f64 = run.events.iter().map(|e| e.energy_lost).sum();
        assert!((run.impact_loss - total).abs() < 1e-14);
        // The torque's work: T times the path, θ − θ₀ less the jumps made so far.
        for s in &samples {
            let jumps = run.events.iter().filter(|e| e.t < s.t).count();
            let path = s.theta + 0.6 - 0.2 * jumps as f64;
            assert!((s.work[1] - 0.3 * path).abs() < 1e-10, "{booking:?} {s:?}");
        }
        assert!(
            run.relative_balance_error() < 1e-10,
            "{booking:?}: {}",
            run.relative_balance_error()
        );
    }
}

/// A clutch that engages a second flywheel and slips the disc 0.3 rad back as it does: the
/// disc (J = 0.5 kg·m²) runs into θ = 1 rad against a spring; from there the phase with
/// J = 0.8 kg·m² goes on at 0.5 of the rate. Kinetic energy of the old phase minus the
/// new, plus the spring's V(θ⁻) − V(θ⁺).
#[test]
fn a_switch_that_moves_theta_books_both_phases_energies() {
    let spring = Part::Spring {
        k: 1.5,
        rest: -0.2,
        c: 0.0,
    };
    let phases = || {
        vec![
            Disc::new(0.5, &[spring, Part::Torque(0.4)]),
            Disc::new(0.8, &[spring, Part::Torque(0.4)]),
        ]
    };
    let engage = |y: State| [y[0] - 0.3, 0.5 * y[1]];
    for booking in BOOKINGS {
        let mut model = Script {
            phases: phases(),
            current: 0,
            level: 1.0,
            direction: Direction::Rising,
            action: Action::Switch(1, engage),
        };
        let (run, _) = simulate(
            &mut model,
            &options(3.0, 0.01),
            booking,
            InitialState::new(0.0, 3.0),
        );
        let switches: Vec<_> = run
            .events
            .iter()
            .filter(|e| e.action == HitAction::Switched(1))
            .collect();
        assert!(!switches.is_empty(), "{:?}", run.events);
        let p = phases();
        // The first switch leaves phase 0; the later ones leave phase 1 for itself.
        for (n, e) in switches.iter().enumerate() {
            let from = &p[usize::from(n > 0)];
            let lost = loss((from, e.before), (&p[1], e.after));
            assert!((e.energy_lost - lost).abs() < 1e-13, "{e:?} vs {lost}");
        }
        let total: f64 = run.events.iter().map(|e| e.energy_lost).sum();
        assert!((run.impact_loss - total).abs() < 1e-14);
        assert!(
            run.relative_balance_error() < 1e-10,
            "{booking:?}: {}",
            run.relative_balance_error()
        );
    }
}

/// A weak spring wound 10⁶ rad from its rest angle (V ≈ 6·10⁵ J, a moment of about
/// −1.2 N·m), as two members of 0.3 and 0.7 of its stiffness, drives a disc into a stop at
/// θ = 0 where it rebounds; in a second model the disc engages a flywheel there, and the
/// new phase shares the stiffness as 0.4 and 0.6, so its potential at the same pose agrees
/// only to rounding. Neither moves θ, so the loss is the change of kinetic energy to the
/// last bit: the large potential is neither added and taken away nor its rounding booked.
#[test]
fn a_map_or_switch_that_keeps_theta_books_the_kinetic_change_to_the_bit() {
    let wound = |share: f64| {
        [share, 1.0 - share].map(|s| Part::Spring {
            k: s * 1.2345e-6,
            rest: -987_654.321,
            c: 0.0,
        })
    };
    let rebound = |y: State| [y[0], -0.6 * y[1]];
    let disc = Disc::new(0.5, &wound(0.3));
    let mut model = Script::one(disc).at(0.0, Direction::Falling, Action::Map(rebound));
    let (run, _) = simulate(
        &mut model,
        &options(2.0, 0.01),
        WorkBooking::Exact,
        InitialState::at_rest(0.7),
    );
    assert!(run.events.len() >= 2, "{:?}", run.events);
    let d = Disc::new(0.5, &wound(0.3));
    for e in &run.events {
        assert_eq!(e.after, rebound(e.before));
        assert!(d.potential_sum(e.before[0]) > 1e5);
        assert_eq!(
            e.energy_lost,
            d.kinetic(e.before[1]) - d.kinetic(e.after[1])
        );
        assert!(e.energy_lost > 0.0);
    }
    // The clutch keeps the momentum: J₀θ̇⁻ = J₁θ̇⁺.
    let engage = |y: State| [y[0], y[1] * 0.5 / 0.8];
    let phases = || vec![Disc::new(0.5, &wound(0.3)), Disc::new(0.8, &wound(0.4))];
    let mut model = Script {
        phases: phases(),
        current: 0,
        level: 0.0,
        direction: Direction::Falling,
        action: Action::Switch(1, engage),
    };
    let (run, _) = simulate(
        &mut model,
        &options(2.0, 0.01),
        WorkBooking::Exact,
        InitialState::at_rest(0.7),
    );
    let e = &run.events[0];
    assert_eq!(e.action, HitAction::Switched(1));
    let p = phases();
    let theta = e.before[0];
    assert_ne!(p[0].potential_sum(theta), p[1].potential_sum(theta));
    assert_eq!(
        e.energy_lost,
        p[0].kinetic(e.before[1]) - p[1].kinetic(e.after[1])
    );
    assert!(e.energy_lost > 0.0);
}
