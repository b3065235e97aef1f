//! Runs in phases (`simulate::run_phases`): switches with the plastic map and a rebound
//! map against answers derived by hand, the energy books across switches, the one output
//! grid and the one sample cap.

use linkdyn::integrate::{Direction, Dopri5Options};
use linkdyn::simulate::{
    run_phases, Bookkeeping, HitAction, InitialState, Method, OnEvent, Phase, PhaseEvent, PhaseSet,
    Record, Sample, Simulation, SimulationOptions, SwitchMap, WorkBooking,
};
use linkdyn::{
    reference, Assembly, BodyId, Error, GeneralisedEom, Gravity, MassProperties, PlanarBuilder,
    PlanarLinkage, Torque, TorqueLaw, Vec2,
};
use std::f64::consts::PI;

/// Spokes of the rimless wheel, spoke length (m), hub mass (kg), slope (rad), g (m/s²).
const SPOKES: usize = 8;
const LENGTH: f64 = 1.0;
const MASS: f64 = 2.0;
const SLOPE: f64 = 0.15;
const G: f64 = 9.81;

/// Angle between spokes, rad.
fn spacing() -> f64 {
    2.0 * PI / SPOKES as f64
}

/// Spoke j's tip in the wheel's frame (hub at the origin), m: spoke 0 points down at θ = 0,
/// spoke j + 1 lies ahead (+x) of spoke j, so rolling forward turns the wheel clockwise.
fn tip(j: usize) -> Vec2 {
    let a = j as f64 * spacing();
    Vec2::new(LENGTH * a.sin(), -LENGTH * a.cos())
}

/// The rimless wheel standing on spoke k, its tip pinned where it lands on the ground
/// line y = 0, the input the wheel's angle (rad).
fn stance(k: usize) -> PlanarLinkage {
    let step = 2.0 * LENGTH * (0.5 * spacing()).sin();
    let mut b = PlanarBuilder::new();
    let theta = -(k as f64) * spacing();
    let wheel = b.body("wheel", theta);
    let pin = b.revolute(
        BodyId::GROUND,
        Vec2::new(k as f64 * step, 0.0),
        wheel,
        tip(k),
    );
    b.input(pin, theta);
    b.build().unwrap()
}

/// The wheel on spoke k, hub mass `MASS` with centroidal inertia `inertia`, on the slope.
fn stance_eom(k: usize, inertia: f64) -> GeneralisedEom<PlanarLinkage> {
    let masses = vec![
        MassProperties::massless(),
        MassProperties::new(MASS, Vec2::zeros(), inertia).unwrap(),
    ];
    GeneralisedEom::new(stance(k), masses)
        .unwrap()
        .with_load(Gravity::on_slope(G, SLOPE).unwrap())
        .unwrap()
}

/// Phases 0..n: on spoke k, the event "spoke k + 1 touches down" switches to phase k + 1
/// through the plastic map (the last phase stops there).
fn rimless_wheel(n: usize, inertia: f64) -> PhaseSet<GeneralisedEom<PlanarLinkage>> {
    let phases = (0..n)
        .map(|k| {
            let (here, next) = (tip(k), tip(k + 1));
            let touch = move |_t: f64, theta: f64, _w: f64| {
                let (s, c) = theta.sin_cos();
                let d = next - here;
                s * d.x + c * d.y // height of tip k + 1 above the pinned tip k
            };
            let action = if k + 1 < n {
                OnEvent::Switch {
                    to: k + 1,
                    map: SwitchMap::Plastic,
                }
            } else {
                OnEvent::Stop
            };
            Phase {
                equations: stance_eom(k, inertia),
                events: vec![PhaseEvent::new(
                    "touch-down",
                    Direction::Falling,
                    touch,
                    action,
                )],
            }
        })
        .collect();
    PhaseSet::new(phases, 0).unwrap()
}

fn options(duration: f64) -> SimulationOptions {
    SimulationOptions {
        duration,
        output_interval: 1e-3,
        ..Default::default()
    }
}

#[test]
fn rimless_wheel_impacts_keep_cos_2alpha_of_the_rate_and_close_the_books() {
    let inertia = 0.05;
    let mut model = rimless_wheel(40, inertia);
    let mut samples = 0usize;
    // Tight tolerances, so the balance shows the booking at the switches, not the steps.
    let tight = SimulationOptions {
        method: Method::Dop853(Dopri5Options {
            rtol: 1e-13,
            atol: [1e-14, 1e-14],
            ..Default::default()
        }),
        ..options(30.0)
    };
    let run = run_phases(
        &mut model,
        &tight,
        Bookkeeping::default(),
        InitialState::new(0.0, -1.5),
        |r| {
            if let Record::Sample { .. } = r {
                samples += 1
            }
        },
    )
    .unwrap();
    let switches: Vec<_> = run
        .events
        .iter()
        .filter(|e| matches!(e.action, HitAction::Switched(_)))
        .collect();
    assert_eq!(switches.len(), 39, "the wheel rolls over every spoke");
    // Plastic map about the new tip: I_ab/I_b = (m l² cos 2α + J)/(m l² + J), 2α the spacing.
    let ml2 = MASS * LENGTH * LENGTH;
    let ratio = (ml2 * spacing().cos() + inertia) / (ml2 + inertia);
    for (k, e) in switches.iter().enumerate() {
        assert_eq!(e.action, HitAction::Switched(k + 1));
        assert!(
            (e.before[0] + (k as f64 + 0.5) * spacing()).abs() < 1e-9,
            "{e:?}"
        );
        assert!((e.after[1] - ratio * e.before[1]).abs() < 1e-12 * e.before[1].abs());
        let lost = 0.5 * (ml2 + inertia) * e.before[1].powi(2) * (1.0 - ratio * ratio);
        assert!(
            (e.energy_lost - lost).abs() < 1e-12 * lost,
            "{} vs {lost}",
            e.energy_lost
        );
    }
    // Steady rolling: ½I ω⁻² (1 − r²) = m g · 2 l sin α sin γ per step (α half the spacing).
    let alpha = 0.5 * spacing();
    let fixed = (4.0 * MASS * G * LENGTH * alpha.sin() * SLOPE.sin()
        / ((ml2 + inertia) * (1.0 - ratio * ratio)))
        .sqrt();
    let last = switches.last().unwrap().before[1].abs();
    assert!((last - fixed).abs() < 1e-8 * fixed, "{last} vs {fixed}");
    assert!(
        run.relative_balance_error() < 1e-11,
        "{}",
        run.relative_balance_error()
    );
    assert!(run.impact_loss > 0.0 && samples > 1000);
}

#[test]
fn a_rebound_at_a_stop_matches_constant_acceleration_by_hand() {
    // A disc on a fixed axle (I = J), constant torque T: θ̈ = T/J; a stop at θ_s returns
    // θ̇⁺ = −e θ̇⁻, so the k-th strike comes 2 e^(k−1) ω₁ J/T after the one before.
    let (j, torque, stop, e) = (0.02, 0.1, 1.0, 0.6);
    let mut b = PlanarBuilder::new();
    let disc = b.body("disc", 0.0);
    let axle = b.revolute(BodyId::GROUND, Vec2::zeros(), disc, Vec2::zeros());
    b.input(axle, 0.0);
    let masses = vec![
        MassProperties::massless(),
        MassProperties::new(0.5, Vec2::zeros(), j).unwrap(),
    ];
    let eom = GeneralisedEom::new(b.build().unwrap(), masses)
        .unwrap()
        .with_load(Torque::new(1, 0, TorqueLaw::Constant(torque)).unwrap())
        .unwrap();
    let strike = PhaseEvent::new(
        "stop",
        Direction::Rising,
        move |_, theta, _| theta - stop,
        OnEvent::Switch {
            to: 0,
            map: SwitchMap::Restitution(e),
        },
    );
    let mut model = PhaseSet::new(
        vec![Phase {
            equations: eom,
            events: vec![strike],
        }],
        0,
    )
    .unwrap();
    let a = torque / j;
    let t1 = (2.0 * stop / a).sqrt();
    let run = run_phases(
        &mut model,
        &options(3.0),
        Bookkeeping {
            work: WorkBooking::Exact,
            ..Default::default()
        },
        InitialState::at_rest(0.0),
        |_| {},
    )
    .unwrap();
    assert!(run.events.len() >= 5);
    let (mut t, mut w) = (t1, a * t1);
    for hit in run.events.iter().take(5) {
        assert!((hit.t - t).abs() < 1e-9, "{} vs {t}", hit.t);
        assert!((hit.before[1] - w).abs() < 1e-8 * w);
        let lost = 0.5 * j * w * w * (1.0 - e * e);
        assert!((hit.energy_lost - lost).abs() < 1e-8 * lost);
        t += 2.0 * e * w / a;
        w *= e;
    }
    assert!(
        run.relative_balance_error() < 1e-12,
        "{}",
        run.relative_balance_error()
    );
}

fn four_bar_eom() -> GeneralisedEom<PlanarLinkage> {
    let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.5).unwrap();
    let bar = |m: f64, l: f64| MassProperties::uniform_bar(m, Vec2::zeros(), Vec2::new(l, 0.0));
    let masses = vec![
        MassProperties::massless(),
        bar(0.1, 0.03).unwrap(),
        bar(0.3, 0.09).unwrap(),
        bar(0.2, 0.07).unwrap(),
    ];
    GeneralisedEom::new(fb, masses)
        .unwrap()
        .with_load(Gravity::down(9.81).unwrap())
        .unwrap()
        .with_load(Torque::new(1, 0, TorqueLaw::Constant(0.05)).unwrap())
        .unwrap()
}

#[test]
fn one_phase_run_is_the_simulation_sample_for_sample() {
    let eom = four_bar_eom();
    let opts = SimulationOptions {
        duration: 0.7,
        output_interval: 0.0123,
        ..Default::default()
    };
    let single = Simulation::new(&eom, opts)
        .unwrap()
        .run(InitialState::at_rest(0.5))
        .unwrap();
    let mut model = PhaseSet::new(
        vec![Phase {
            equations: four_bar_eom(),
            events: Vec::new(),
        }],
        0,
    )
    .unwrap();
    // A simulation with no user events whose loads all have exact work (gravity, a
    // constant torque) books it exactly: the phased run with exact booking is the same.
    let mut samples: Vec<Sample> = Vec::new();
    let exact_books = Bookkeeping {
        work: WorkBooking::Exact,
        ..Default::default()
    };
    let phased = run_phases(
        &mut model,
        &opts,
        exact_books,
        InitialState::at_rest(0.5),
        |r| {
            if let Record::Sample { sample, .. } = r {
                samples.push(sample.clone())
            }
        },
    )
    .unwrap();
    assert_eq!(samples, single.samples);
    assert_eq!(samples.len() as f64, opts.sample_count());
    assert_eq!(phased.energy_balance_error, single.energy_balance_error);
    // Booking by quadrature gives the same work to the integrator's error.
    let quadrature = run_phases(
        &mut model,
        &opts,
        Bookkeeping::default(),
        InitialState::at_rest(0.5),
        |_| {},
    )
    .unwrap();
    assert!(quadrature.relative_balance_error() < 1e-8);
}

#[test]
fn phased_runs_share_the_sample_cap_and_refuse_unbookable_exact_work() {
    let mut model = rimless_wheel(2, 0.0);
    let too_many = SimulationOptions {
        duration: 10.0,
        output_interval: 1e-7,
        ..Default::default()
    };
    let err = run_phases(
        &mut model,
        &too_many,
        Bookkeeping::default(),
        InitialState::new(0.0, -1.0),
        |_| {},
    )
    .unwrap_err();
    assert!(matches!(err.error, Error::TooManySamples { .. }), "{err}");
    // A viscous damper has no exact work: exact booking refuses it rather than drop it.
    let damped = four_bar_eom()
        .with_load(linkdyn::TorsionSpringDamper {
            a: BodyId::GROUND,
            b: BodyId::new(1),
            stiffness: 0.0,
            rest_angle: 0.0,
            damping: 0.01,
        })
        .unwrap();
    let mut model = PhaseSet::new(
        vec![Phase {
            equations: damped,
            events: Vec::new(),
        }],
        0,
    )
    .unwrap();
    let err = run_phases(
        &mut model,
        &options(0.1),
        Bookkeeping {
            work: WorkBooking::Exact,
            ..Default::default()
        },
        InitialState::new(0.5, 1.0),
        |_| {},
    )
    .unwrap_err();
    assert!(matches!(err.error, Error::InvalidParameter { .. }), "{err}");
}
