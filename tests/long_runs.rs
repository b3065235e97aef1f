//! Long runs (issue 6 item 7): 1000 s of a driven four-bar streamed through the simulation
//! driver keep the loop-closure residual at round-off and the energy balance closed, with
//! no samples stored; the same model twice gives bit-identical output.

use linkdyn::integrate::{Dopri5Options, Termination};
use linkdyn::simulate::{InitialState, Method, Sample, Simulation, SimulationOptions};
use linkdyn::BodyId;
use linkdyn::{
    reference, Assembly, GeneralisedEom, Gravity, Linkage, MassProperties, PlanarLinkage, Torque,
    TorqueLaw, TorsionSpringDamper, Vec2,
};

/// A crank–rocker with a flywheel on the crank, driven by a motor line against a damper
/// at the rocker pivot, under gravity: it settles to a periodic motion at ≈ 5 rad/s.
fn driven_four_bar() -> GeneralisedEom<PlanarLinkage> {
    let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).unwrap();
    let bar = |m: f64, l: f64| MassProperties::uniform_bar(m, Vec2::zeros(), Vec2::new(l, 0.0));
    let flywheel = MassProperties::new(0.5, Vec2::zeros(), 2e-3).unwrap();
    let crank = MassProperties::combine(&[bar(0.1, 0.03).unwrap(), flywheel]);
    let masses = vec![
        MassProperties::massless(),
        crank,
        bar(0.3, 0.09).unwrap(),
        bar(0.2, 0.07).unwrap(),
    ];
    let motor = TorqueLaw::MotorLine {
        stall_torque: 0.5,
        no_load_speed: 8.0,
    };
    GeneralisedEom::new(fb, masses)
        .unwrap()
        .with_load(Gravity::down(9.81).unwrap())
        .unwrap()
        .with_load(Torque::new(1, 0, motor).unwrap())
        .unwrap()
        .with_load(TorsionSpringDamper {
            a: BodyId::GROUND,
            b: BodyId::new(3),
            stiffness: 0.0,
            rest_angle: 0.0,
            damping: 5e-4,
        })
        .unwrap()
}

fn options(duration: f64) -> SimulationOptions {
    SimulationOptions {
        duration,
        output_interval: 0.05,
        method: Method::Dopri5(Dopri5Options {
            rtol: 1e-10,
            atol: [1e-12, 1e-12],
            max_steps: 10_000_000,
            ..Default::default()
        }),
    }
}

#[test]
fn a_driven_four_bar_runs_1000_s_with_the_loop_closed_and_the_energy_balanced() {
    let eom = driven_four_bar();
    let linkage = eom.linkage();
    let mut cfg = linkage.configuration();
    let (mut worst_residual, mut n, mut last) = (0.0_f64, 0, None);
    let run = Simulation::new(&eom, options(1000.0))
        .unwrap()
        .run_with(InitialState::at_rest(0.0), |s: &Sample| {
            // The positions at every output sample, continued from the previous one as
            // the integrator does: the residual of the loop equations there.
            linkage.solve(s.theta, &mut cfg).unwrap();
            worst_residual = worst_residual.max(linkage.residual(&cfg));
            n += 1;
            last = Some((s.t, s.omega));
        })
        .unwrap();
    assert_eq!(run.termination, Termination::EndTime);
    assert!(run.samples.is_empty(), "streaming stores nothing");
    assert_eq!(n, 20_001);
    let (t_end, omega_end) = last.unwrap();
    assert_eq!(t_end, 1000.0);
    // It really ran: ~5 rad/s, hundreds of turns (θ decreasing or increasing).
    assert!(omega_end.abs() > 2.0, "ω(1000 s) = {omega_end}");
    assert!(
        run.final_state[0].abs() > 500.0 * std::f64::consts::TAU,
        "{}",
        run.final_state[0]
    );
    assert!(worst_residual <= 1e-12, "loop residual {worst_residual:e}");
    let relative = run.relative_balance_error();
    assert!(
        relative <= 1e-7,
        "energy balance {:e} J of {:e} J",
        run.energy_balance_error,
        run.energy_scale
    );
    println!(
        "1000 s: {} steps, loop residual ≤ {worst_residual:.1e}, balance {:.1e} relative \
         ({:.2e} J of {:.2e} J), ω(end) = {omega_end:.4} rad/s",
        run.stats.accepted, relative, run.energy_balance_error, run.energy_scale
    );
}

#[test]
fn the_same_model_twice_gives_bit_identical_samples() {
    let eom = driven_four_bar();
    let sim = Simulation::new(&eom, options(20.0)).unwrap();
    let a = sim.run(InitialState::at_rest(0.3)).unwrap();
    // A second model built from scratch, not just the same object run again.
    let eom2 = driven_four_bar();
    let b = Simulation::new(&eom2, options(20.0))
        .unwrap()
        .run(InitialState::at_rest(0.3))
        .unwrap();
    assert_eq!(a.samples.len(), b.samples.len());
    let bits = |s: &Sample| {
        let mut v = vec![s.t, s.theta, s.omega, s.alpha, s.kinetic, s.potential];
        v.extend(&s.work);
        v.into_iter().map(f64::to_bits).collect::<Vec<_>>()
    };
    for (x, y) in a.samples.iter().zip(&b.samples) {
        assert_eq!(bits(x), bits(y), "at t = {}", x.t);
    }
    assert_eq!(a.stats, b.stats);
}
