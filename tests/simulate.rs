//! The simulation driver: energy balance, output grid, events, failures with partial
//! samples, streaming, determinism.

use linkdyn::integrate::{Direction, Dopri5Options, Rk4Options, Termination};
use linkdyn::simulate::{
    Handler, HitAction, InitialState, Method, Sample, Simulation, SimulationFailure,
    SimulationOptions, UserEvent,
};
use linkdyn::{
    reference, Assembly, BodyId, Error, FourBar, GeneralisedEom, Gravity, Linkage, MassProperties,
    PlanarBuilder, PlanarLinkage, Torque, TorqueLaw, TorsionSpringDamper, Vec2,
};

const R: [f64; 4] = [0.10, 0.03, 0.09, 0.07];

fn bars() -> Vec<MassProperties> {
    let bar = |m: f64, l: f64| MassProperties::uniform_bar(m, Vec2::zeros(), Vec2::new(l, 0.0));
    vec![
        MassProperties::massless(),
        bar(0.1, R[1]).unwrap(),
        bar(0.3, R[2]).unwrap(),
        bar(0.2, R[3]).unwrap(),
    ]
}

/// The crank–rocker as a pendulum: gravity only.
fn pendulum() -> GeneralisedEom<PlanarLinkage> {
    let (fb, _) = reference::four_bar(R[0], R[1], R[2], R[3], Assembly::Open, 0.5).unwrap();
    GeneralisedEom::new(fb, bars())
        .unwrap()
        .with_load(Gravity::down(9.81).unwrap())
        .unwrap()
}

/// The same four-bar driven by a motor line on the crank, damped at the rocker pivot,
/// under gravity.
fn driven_damped() -> GeneralisedEom<PlanarLinkage> {
    let motor = TorqueLaw::MotorLine {
        stall_torque: 0.5,
        no_load_speed: 40.0,
    };
    pendulum()
        .with_load(Torque::new(1, 0, motor).unwrap())
        .unwrap()
        .with_load(TorsionSpringDamper {
            a: BodyId::GROUND,
            b: BodyId::new(3),
            stiffness: 0.0,
            rest_angle: 0.0,
            damping: 2e-4,
        })
        .unwrap()
}

fn tight(duration: f64, dt: f64) -> SimulationOptions {
    SimulationOptions {
        duration,
        output_interval: dt,
        method: Method::Dopri5(Dopri5Options {
            rtol: 1e-12,
            atol: [1e-14, 1e-14],
            ..Default::default()
        }),
    }
}

#[test]
fn unforced_pendulum_four_bar_conserves_energy() {
    let eom = pendulum();
    let run = Simulation::new(&eom, tight(10.0, 0.01))
        .unwrap()
        .run(InitialState::new(0.5, 0.0))
        .unwrap();
    assert_eq!(run.termination, Termination::EndTime);
    // It swings: the kinetic energy reaches a real fraction of the scale.
    let peak = run.samples.iter().map(|s| s.kinetic).fold(0.0, f64::max);
    assert!(peak > 1e-3, "peak kinetic {peak}");
    assert!(
        run.relative_balance_error() < 1e-9,
        "balance {:e} of {:e}",
        run.energy_balance_error,
        run.energy_scale
    );
    // Gravity alone: no non-conservative work, work of gravity = −ΔV.
    for s in &run.samples {
        assert_eq!(s.non_conservative_work, 0.0);
        assert!((s.work[0] + (s.potential - run.samples[0].potential)).abs() < 1e-15);
    }
}

#[test]
fn driven_and_damped_four_bar_balance_closes() {
    let eom = driven_damped();
    let run = Simulation::new(&eom, tight(5.0, 0.01))
        .unwrap()
        .run(InitialState::new(0.5, 0.0))
        .unwrap();
    assert_eq!(
        run.load_names,
        ["gravity", "torque_1_0", "torsion_0_3"].map(String::from)
    );
    let last = run.samples.last().unwrap();
    // The motor did work and the damper took some.
    assert!(last.work[1] > 0.1, "drive work {}", last.work[1]);
    assert!(last.work[2] < -1e-3, "damper work {}", last.work[2]);
    assert!(last.theta > 20.0, "crank turns: θ = {}", last.theta);
    assert!(
        run.relative_balance_error() < 1e-9,
        "balance {:e} of {:e}",
        run.energy_balance_error,
        run.energy_scale
    );
}

#[test]
fn balance_error_shrinks_with_the_tolerance() {
    // The balance measures the integration, not an identity: a loose run shows a larger error.
    let eom = driven_damped();
    let mut loose = tight(2.0, 0.01);
    loose.method = Method::Dopri5(Dopri5Options {
        rtol: 1e-5,
        atol: [1e-7, 1e-7],
        ..Default::default()
    });
    let sim = |o| {
        Simulation::new(&eom, o)
            .unwrap()
            .run(InitialState::new(0.5, 0.0))
            .unwrap()
            .relative_balance_error()
    };
    let (e_loose, e_tight) = (sim(loose), sim(tight(2.0, 0.01)));
    assert!(e_loose > 100.0 * e_tight, "{e_loose:e} vs {e_tight:e}");
}

#[test]
fn rk4_run_balance_error_falls_faster_than_second_order() {
    // Halving h divides a 4th-order error by 16 (2nd order: 4); the largest balance error
    // over the samples is not yet asymptotic at these steps, so ask for more than 8.
    let eom = driven_damped();
    let err = |h: f64| {
        let o = SimulationOptions {
            duration: 1.0,
            output_interval: 0.01,
            method: Method::Rk4(Rk4Options {
                step: h,
                ..Default::default()
            }),
        };
        Simulation::new(&eom, o)
            .unwrap()
            .run(InitialState::new(0.5, 0.0))
            .unwrap()
            .energy_balance_error
    };
    let (e1, e2) = (err(1e-3), err(5e-4));
    assert!(e1 / e2 > 8.0, "ratio {} ({e1:e}, {e2:e})", e1 / e2);
    assert!(e2 < 1e-7, "{e2:e}");
}

#[test]
fn samples_lie_on_the_output_grid() {
    let eom = pendulum();
    let initial = InitialState {
        t: 0.25,
        theta: 0.5,
        omega: 1.0,
    };
    let run = Simulation::new(&eom, tight(0.3, 0.1))
        .unwrap()
        .run(initial)
        .unwrap();
    let times: Vec<f64> = run.samples.iter().map(|s| s.t).collect();
    assert_eq!(times, vec![0.25, 0.35, 0.45, 0.55]);
    assert_eq!(run.final_time, 0.55);
    assert_eq!(run.samples[0].theta, 0.5);
    assert_eq!(run.samples[0].omega, 1.0);
    assert_eq!(run.samples[0].balance_error, 0.0);
    // θ̈ of every sample is the EOM's at its state.
    let mut cfg = eom.linkage().configuration();
    for s in &run.samples {
        let terms = eom.terms(s.t, s.theta, s.omega, &mut cfg).unwrap();
        assert!((terms.acceleration - s.alpha).abs() <= 1e-12 * terms.acceleration.abs());
    }
}

#[test]
fn events_are_recorded_and_impact_losses_booked() {
    let eom = pendulum();
    // The crank swings about θ ≈ −1.34 rad; count crossings of θ = −1 rad, and halve the
    // speed (reversing it) whenever it passes θ = −1.6 rad going down.
    let sim = Simulation::new(&eom, tight(3.0, 0.01))
        .unwrap()
        .with_event(UserEvent::new(
            "level",
            Direction::Either,
            |_, th, _| th + 1.0,
            Handler::Continue,
        ))
        .with_event(UserEvent::new(
            "stop-block",
            Direction::Falling,
            |_, th, _| th + 1.6,
            Handler::Map(Box::new(|_, y| [y[0], -0.5 * y[1]])),
        ));
    let run = sim.run(InitialState::new(0.5, 0.0)).unwrap();
    let levels: Vec<_> = run.events.iter().filter(|e| e.index == 0).collect();
    let blocks: Vec<_> = run.events.iter().filter(|e| e.index == 1).collect();
    assert!(levels.len() >= 2 && !blocks.is_empty(), "{:?}", run.events);
    for e in &levels {
        assert_eq!(e.action, HitAction::Continued);
        assert_eq!(e.name, "level");
        assert!((e.before[0] + 1.0).abs() < 1e-9, "{e:?}");
        assert_eq!(e.energy_lost, 0.0);
    }
    let mut cfg = eom.linkage().configuration();
    for e in &blocks {
        assert_eq!(e.action, HitAction::Mapped);
        assert_eq!(e.after, [e.before[0], -0.5 * e.before[1]]);
        let i = eom.terms(e.t, e.before[0], 0.0, &mut cfg).unwrap().inertia;
        let expected = 0.5 * i * e.before[1].powi(2) * 0.75;
        assert!((e.energy_lost - expected).abs() < 1e-12 * expected, "{e:?}");
    }
    let total: f64 = blocks.iter().map(|e| e.energy_lost).sum();
    assert!((run.impact_loss - total).abs() < 1e-15);
    assert!(
        run.relative_balance_error() < 1e-9,
        "{:e}",
        run.relative_balance_error()
    );
    // The times are in order.
    assert!(run.events.windows(2).all(|w| w[0].t <= w[1].t));
}

#[test]
fn stop_event_ends_the_run_there() {
    let eom = pendulum();
    let run = Simulation::new(&eom, tight(3.0, 0.01))
        .unwrap()
        .with_event(UserEvent::new(
            "bottom",
            Direction::Falling,
            |_, th, _| th + 1.0,
            Handler::Stop,
        ))
        .run(InitialState::new(0.5, 0.0))
        .unwrap();
    assert_eq!(run.termination, Termination::Event { index: 0 });
    assert_eq!(run.events.len(), 1);
    assert_eq!(run.final_time, run.events[0].t);
    assert!((run.final_state[0] + 1.0).abs() < 1e-9);
    assert!(run.samples.last().unwrap().t <= run.final_time);
}

/// The crank–rocker driven by its rocker: the rocker's extreme positions are dead points.
fn rocker_driven() -> GeneralisedEom<PlanarLinkage> {
    let closed = FourBar::new(R[0], R[1], R[2], R[3], Assembly::Open).unwrap();
    let c0 = closed.solve_new(0.5).unwrap();
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", 0.5);
    let coupler = b.body("coupler", c0.body(2).angle);
    let rocker = b.body("rocker", c0.body(3).angle);
    let g = BodyId::GROUND;
    b.revolute(g, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(R[1], 0.0), coupler, Vec2::zeros());
    b.revolute(coupler, Vec2::new(R[2], 0.0), rocker, Vec2::new(R[3], 0.0));
    let d = b.revolute(g, Vec2::new(R[0], 0.0), rocker, Vec2::zeros());
    b.input(d, c0.body(3).angle);
    GeneralisedEom::new(b.build().unwrap(), bars())
        .unwrap()
        .with_load(Torque::new(3, 0, TorqueLaw::Constant(0.01)).unwrap())
        .unwrap()
}

/// Runs `eom` from rest at its reference θ into the rocker's dead point: the failure, and
/// the θ and loop its `Error::Singular` names. The solver reports the fold, with θ and the
/// loop, before the step size collapses, just ahead of the state the run ended in.
fn run_into_the_dead_point(
    eom: &GeneralisedEom<PlanarLinkage>,
) -> (Box<SimulationFailure>, f64, usize) {
    let theta0 = eom.linkage().reference_theta();
    let failure = Simulation::new(eom, tight(5.0, 1e-3))
        .unwrap()
        .run(InitialState::at_rest(theta0))
        .unwrap_err();
    let Error::Singular {
        theta, loop_index, ..
    } = failure.error
    else {
        panic!("expected a dead point, got {failure}");
    };
    assert!(
        theta >= failure.state[0] && theta - failure.state[0] < 1e-3,
        "{failure}"
    );
    (failure, theta, loop_index)
}

#[test]
fn dead_point_error_keeps_the_samples_up_to_there() {
    let eom = rocker_driven();
    let theta0 = eom.linkage().reference_theta();
    let (failure, _, loop_index) = run_into_the_dead_point(&eom);
    assert_eq!(loop_index, 0);
    assert!(failure.samples.len() > 10, "{}", failure.samples.len());
    let last = failure.samples.last().unwrap();
    assert!(last.t <= failure.t && failure.t < 5.0);
    assert!(failure.state.iter().all(|v| v.is_finite()));
    // The rocker was driven towards its limit: θ grew monotonically.
    assert!(failure.samples.windows(2).all(|w| w[1].theta >= w[0].theta));
    assert!(failure.state[0] > theta0);
    // `?` into linkdyn::Error keeps the cause.
    let e: Error = failure.clone().into();
    assert_eq!(e, failure.error);
}

#[test]
fn invalid_options_and_initial_states_are_errors() {
    let eom = pendulum();
    for o in [
        SimulationOptions {
            duration: -1.0,
            ..Default::default()
        },
        SimulationOptions {
            output_interval: 0.0,
            ..Default::default()
        },
        SimulationOptions {
            duration: f64::NAN,
            ..Default::default()
        },
    ] {
        assert!(matches!(
            Simulation::new(&eom, o),
            Err(Error::InvalidParameter { .. })
        ));
    }
    let sim = Simulation::new(&eom, SimulationOptions::default()).unwrap();
    let f = sim.run(InitialState::new(f64::NAN, 0.0)).unwrap_err();
    assert!(matches!(f.error, Error::InvalidParameter { .. }), "{f}");
    assert!(f.samples.is_empty());
}

#[test]
fn more_samples_than_the_cap_are_refused_for_every_run() {
    let eom = pendulum();
    // 1e-12 s over 10 s streamed without end.
    let e = Simulation::new(&eom, tight(10.0, 1e-12)).unwrap_err();
    assert!(
        matches!(e, Error::TooManySamples { samples, limit, .. }
            if samples > 1e13 && limit == linkdyn::simulate::MAX_SAMPLES),
        "{e}"
    );
    let message = e.to_string();
    assert!(
        message.contains("10 s") && message.contains("1e-12 s"),
        "{message}"
    );
    // The cap counts the t₀ sample: 10⁷ samples pass, 10⁷ + 1 do not.
    assert_eq!(tight(9999.999, 1e-3).sample_count(), 1e7);
    assert!(Simulation::new(&eom, tight(9999.999, 1e-3)).is_ok());
    assert!(matches!(
        Simulation::new(&eom, tight(1e4, 1e-3)),
        Err(Error::TooManySamples { .. })
    ));
    assert!(matches!(
        Simulation::new(&eom, tight(1.0, 5e-324)),
        Err(Error::TooManySamples { .. })
    ));
}

#[test]
fn a_run_gives_its_start_sample_or_is_refused() {
    let eom = driven_damped();
    // Duration 0 took no step and so made no sample, yet succeeded.
    let sim = Simulation::new(&eom, tight(0.0, 0.01)).unwrap();
    let run = sim.run(InitialState::new(0.5, 3.0)).unwrap();
    assert_eq!(run.samples.len(), 1);
    let s = &run.samples[0];
    assert_eq!((s.t, s.theta, s.omega), (0.0, 0.5, 3.0));
    assert!(s.kinetic > 0.0 && s.alpha.is_finite(), "{s:?}");
    assert_eq!(run.energy_balance_error, 0.0);
    let mut streamed = 0;
    sim.run_with(InitialState::new(0.5, 3.0), |_| streamed += 1)
        .unwrap();
    assert_eq!(streamed, 1);
    // 1 s after t₀ = 1e20 s is t₀ again: refused, naming the duration and t₀.
    let sim = Simulation::new(&eom, tight(1.0, 0.01)).unwrap();
    let start = InitialState {
        t: 1e20,
        theta: 0.5,
        omega: 0.0,
    };
    let f = sim.run(start).unwrap_err();
    assert!(
        matches!(&f.error, Error::InvalidParameter { item, value, .. }
            if item.contains("duration") && item.contains("t0 = 1000") && *value == 1.0),
        "{f}"
    );
    // From t₀ = 1 s, 10⁻¹⁶ s is below half the spacing of the doubles above 1 (2.2e-16)
    // and above half the spacing below: t₀ + duration = t₀ though t₀ − duration ≠ t₀.
    let (t0, duration) = (1.0_f64, 1e-16);
    assert!(t0 + duration == t0 && t0 - duration != t0);
    let sim = Simulation::new(&eom, tight(duration, 0.01)).unwrap();
    let start = InitialState { t: t0, ..start };
    let f = sim.run(start).unwrap_err();
    assert!(
        matches!(&f.error, Error::InvalidParameter { value, .. } if *value == duration),
        "{f}"
    );
}

#[test]
fn streaming_stores_nothing_and_sees_every_sample() {
    let eom = driven_damped();
    let sim = Simulation::new(&eom, tight(1.0, 1e-3)).unwrap();
    let stored = sim.run(InitialState::new(0.5, 0.0)).unwrap();
    let mut count = 0usize;
    let mut same = true;
    let streamed = sim
        .run_with(InitialState::new(0.5, 0.0), |s: &Sample| {
            same &= stored.samples.get(count) == Some(s);
            count += 1;
        })
        .unwrap();
    assert!(streamed.samples.is_empty());
    assert_eq!(count, 1001);
    assert!(same);
    assert_eq!(streamed.energy_balance_error, stored.energy_balance_error);
}

fn bits(s: &Sample) -> Vec<u64> {
    let mut v = vec![
        s.t,
        s.theta,
        s.omega,
        s.alpha,
        s.kinetic,
        s.potential,
        s.balance_error,
    ];
    v.extend(&s.work);
    v.into_iter().map(f64::to_bits).collect()
}

#[test]
fn same_inputs_give_bit_identical_trajectories() {
    let run = || {
        let eom = driven_damped();
        Simulation::new(&eom, tight(2.0, 1e-3))
            .unwrap()
            .with_event(UserEvent::new(
                "level",
                Direction::Rising,
                |_, th, _| th - 3.0,
                Handler::Map(Box::new(|_, y| [y[0], 0.9 * y[1]])),
            ))
            .run(InitialState::new(0.5, 0.0))
            .unwrap()
    };
    let (a, b) = (run(), run());
    assert_eq!(a.samples.len(), b.samples.len());
    assert!(a
        .samples
        .iter()
        .zip(&b.samples)
        .all(|(x, y)| bits(x) == bits(y)));
    assert_eq!(a.events, b.events);
    assert_eq!(
        a.energy_balance_error.to_bits(),
        b.energy_balance_error.to_bits()
    );
}

/// A borrowed linkage is the linkage: a run over `&PlanarLinkage` books the work as one
/// over the `PlanarLinkage` itself does (exactly, its angles being unwrapped), to the bit.
#[test]
fn a_run_over_a_borrowed_linkage_is_the_run_over_the_linkage() {
    let (fb, _) = reference::four_bar(R[0], R[1], R[2], R[3], Assembly::Open, 0.5).unwrap();
    assert!(fb.unwrapped_angles());
    assert!(<&PlanarLinkage as Linkage>::unwrapped_angles(&&fb));
    let torque = || Torque::new(1, 0, TorqueLaw::Constant(0.05)).unwrap();
    let gravity = || Gravity::down(9.81).unwrap();
    let owned = GeneralisedEom::new(fb.clone(), bars())
        .unwrap()
        .with_load(gravity())
        .unwrap()
        .with_load(torque())
        .unwrap();
    let borrowed = GeneralisedEom::new(&fb, bars())
        .unwrap()
        .with_load(gravity())
        .unwrap()
        .with_load(torque())
        .unwrap();
    let start = InitialState::new(0.5, 0.0);
    let a = Simulation::new(&owned, tight(0.5, 1e-2))
        .unwrap()
        .run(start)
        .unwrap();
    let b = Simulation::new(&borrowed, tight(0.5, 1e-2))
        .unwrap()
        .run(start)
        .unwrap();
    assert_eq!(a.samples.len(), b.samples.len());
    for (x, y) in a.samples.iter().zip(&b.samples) {
        assert_eq!(bits(x), bits(y), "at t = {}", x.t);
    }
}

/// The Newton path names the loop of the fold as the dyad path does: the rocker-driven
/// four-bar solved by Newton alone ends at the dead point with loop 0.
#[test]
fn a_dead_point_on_the_newton_path_names_its_loop() {
    let dyads = rocker_driven();
    let newton = dyads
        .linkage()
        .clone()
        .with_options(linkdyn::SolverOptions {
            method: linkdyn::SolveMethod::Newton,
            ..*dyads.linkage().options()
        });
    let eom = GeneralisedEom::new(newton, bars())
        .unwrap()
        .with_load(Torque::new(3, 0, TorqueLaw::Constant(0.01)).unwrap())
        .unwrap();
    let (_, _, loop_index) = run_into_the_dead_point(&eom);
    assert_eq!(loop_index, 0);
}
