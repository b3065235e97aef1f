//! Periodic steady states: the fixed point of the return map against a long run, the
//! multiplier against a measured perturbation, the θ-domain energy equation, and the typed
//! errors.

use linkdyn::integrate::{Direction, Dopri5Options, Termination};
use linkdyn::simulate::{
    Handler, InitialState, Method, OnUnstable, PeriodicOptions, PeriodicOrbit, Simulation,
    SimulationOptions, UserEvent,
};
use linkdyn::BodyId;
use linkdyn::{
    reference, Assembly, Error, GeneralisedEom, Gravity, Linkage, MassProperties, PlanarLinkage,
    Torque, TorqueLaw, TorsionSpringDamper, Vec2,
};
use std::f64::consts::TAU;

const R: [f64; 4] = [0.10, 0.03, 0.09, 0.07];
/// Flywheel on the crank, kg·m² (the bars give I(θ) ≈ 1e-4 kg·m²).
const FLYWHEEL: f64 = 5e-3;
const THETA0: f64 = 0.3;

fn masses(flywheel: f64) -> Vec<MassProperties> {
    let bar =
        |m: f64, l: f64| MassProperties::uniform_bar(m, Vec2::zeros(), Vec2::new(l, 0.0)).unwrap();
    let wheel = MassProperties::new(0.0, Vec2::zeros(), flywheel).unwrap();
    vec![
        MassProperties::massless(),
        MassProperties::combine(&[bar(0.1, R[1]), wheel]),
        bar(0.3, R[2]),
        bar(0.2, R[3]),
    ]
}

fn four_bar(flywheel: f64) -> GeneralisedEom<PlanarLinkage> {
    let (fb, _) = reference::four_bar(R[0], R[1], R[2], R[3], Assembly::Open, THETA0).unwrap();
    GeneralisedEom::new(fb, masses(flywheel))
        .unwrap()
        .with_load(Gravity::down(9.81).unwrap())
        .unwrap()
}

/// Test 1's machine: the four-bar with a flywheel, a motor line on the crank, gravity.
fn motor_flywheel() -> GeneralisedEom<PlanarLinkage> {
    let motor = TorqueLaw::MotorLine {
        stall_torque: 0.5,
        no_load_speed: 40.0,
    };
    four_bar(FLYWHEEL)
        .with_load(Torque::new(1, 0, motor).unwrap())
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

fn orbit_of(eom: &GeneralisedEom<PlanarLinkage>, guess: f64, dt: f64) -> PeriodicOrbit {
    Simulation::new(eom, tight(1.0, dt))
        .unwrap()
        .periodic_orbit(PeriodicOptions {
            theta0: THETA0,
            omega_guess: guess,
            ..Default::default()
        })
        .unwrap()
}

/// θ̇ where a plain run from (θ₀, θ̇₀) first reaches θ₀ + n·2π (a Stop event).
fn after_periods(eom: &GeneralisedEom<PlanarLinkage>, omega0: f64, n: f64) -> f64 {
    let end = THETA0 + n * TAU;
    let run = Simulation::new(eom, tight(100.0, 10.0))
        .unwrap()
        .with_event(UserEvent::new(
            "end",
            Direction::Rising,
            move |_, th, _| th - end,
            Handler::Stop,
        ))
        .run(InitialState::new(THETA0, omega0))
        .unwrap();
    assert_eq!(run.termination, Termination::Event { index: 0 });
    run.final_state[1]
}

#[test]
fn orbit_of_a_flywheel_four_bar_matches_the_end_of_a_long_run() {
    let eom = motor_flywheel();
    let orbit = orbit_of(&eom, 20.0, 1e-3);
    eprintln!(
        "orbit: θ̇₀ {} rad/s, T {} s, mean {} rad/s, δ {:e}, λ {}, {} iterations, {} maps, residual {:e}",
        orbit.omega0,
        orbit.period_time,
        orbit.mean_speed,
        orbit.fluctuation,
        orbit.multiplier,
        orbit.iterations,
        orbit.return_maps,
        orbit.residual
    );
    assert!(orbit.is_stable() && orbit.multiplier > 0.0, "{orbit:?}");
    assert!(orbit.residual <= 1e-12 * orbit.omega0);
    assert!(orbit.iterations >= 2, "Newton did some work from 20 rad/s");
    // A run from rest: the transient decays by λ per period, so after `duration` it is
    // below λ^(duration/T) of its start.
    let duration = 200.0;
    let left = orbit.multiplier.powf(duration / orbit.period_time);
    assert!(left < 1e-10, "transient left after {duration} s: {left:e}");
    let turn = UserEvent::new(
        "θ₀ + 2πk",
        Direction::Either,
        |_, th, _| ((th - THETA0) / 2.0).sin(),
        Handler::Continue,
    );
    let run = Simulation::new(&eom, tight(duration, 1.0))
        .unwrap()
        .with_event(turn)
        .run_with(InitialState::at_rest(THETA0), |_| {})
        .unwrap();
    let last = run.events.last().unwrap();
    assert!(last.t > duration - orbit.period_time - 1e-9, "{last:?}");
    let rel = (last.before[1] - orbit.omega0).abs() / orbit.omega0;
    eprintln!(
        "long run: θ̇ {} at θ = {} (t = {} s); relative difference {rel:e}",
        last.before[1], last.before[0], last.t
    );
    assert!(rel < 1e-9, "{rel:e}");
    // The samples cover one period, and the extrema bracket every sample.
    let first = &orbit.samples[0];
    assert_eq!(
        (first.t, first.theta, first.omega),
        (0.0, THETA0, orbit.omega0)
    );
    let end = orbit.samples.last().unwrap();
    assert!(end.theta < THETA0 + TAU && end.t > orbit.period_time - 1e-3 - 1e-12);
    assert!(orbit
        .samples
        .iter()
        .all(|s| orbit.omega_min <= s.omega && s.omega <= orbit.omega_max));
    let mean = TAU / orbit.period_time;
    assert_eq!(orbit.mean_speed, mean);
    let fluctuation = (orbit.omega_max - orbit.omega_min) / mean;
    assert!((orbit.fluctuation - fluctuation).abs() <= 1e-15);
    assert!(
        orbit.fluctuation > 1e-3,
        "gravity makes the speed fluctuate"
    );
}

#[test]
fn multiplier_is_the_measured_decay_of_a_perturbation() {
    let eom = motor_flywheel();
    let orbit = orbit_of(&eom, 30.0, 1e-3);
    let lambda = orbit.multiplier;
    let delta = 1e-4 * orbit.omega0;
    // One period: the central difference of the deviation cancels its δ² term.
    let (up, down) = (
        after_periods(&eom, orbit.omega0 + delta, 1.0),
        after_periods(&eom, orbit.omega0 - delta, 1.0),
    );
    let measured = (up - down) / (2.0 * delta);
    let rel = (measured - lambda).abs() / lambda;
    eprintln!("λ {lambda}, measured over one period {measured}: {rel:e}");
    assert!(rel < 1e-6, "{rel:e}");
    // One side only: the deviation after one period is δ·λ (to the δ² term).
    let one_sided = (up - orbit.omega0) / delta;
    assert!((one_sided - lambda).abs() < 1e-3 * lambda, "{one_sided}");
    // Five periods: λ⁵.
    let (up, down) = (
        after_periods(&eom, orbit.omega0 + delta, 5.0),
        after_periods(&eom, orbit.omega0 - delta, 5.0),
    );
    let measured = (up - down) / (2.0 * delta);
    let rel = (measured - lambda.powi(5)).abs() / lambda.powi(5);
    eprintln!(
        "λ⁵ {}, measured over five periods {measured}: {rel:e}",
        lambda.powi(5)
    );
    assert!(rel < 1e-6, "{rel:e}");
}

/// Position-dependent generalised moment (gravity + constant drive) and the viscous
/// coefficient c(θ) with M = M₀(θ) − c(θ)·θ̇, and I(θ), all from the EOM at θ.
struct ThetaDomain<'a> {
    eom: &'a GeneralisedEom<PlanarLinkage>,
    cfg: linkdyn::Configuration,
}

impl ThetaDomain<'_> {
    /// (M₀, c, I) at θ.
    fn at(&mut self, theta: f64) -> (f64, f64, f64) {
        self.eom.linkage().solve(theta, &mut self.cfg).unwrap();
        let m0 = self.eom.moment(0.0, 0.0, &self.cfg);
        let c = m0 - self.eom.moment(0.0, 1.0, &self.cfg);
        (m0, c, self.eom.inertia_terms(&self.cfg).0)
    }

    /// dE/dθ = M₀(θ) − c(θ)·ω with ω = √(2E/I).
    fn slope(&mut self, theta: f64, e: f64) -> f64 {
        let (m0, c, i) = self.at(theta);
        m0 - c * (2.0 * e / i).sqrt()
    }

    /// E over one period from E₀ by RK4 in θ with n steps: the grid values.
    fn rk4(&mut self, e0: f64, n: usize) -> Vec<f64> {
        let h = TAU / n as f64;
        let mut out = vec![e0];
        let mut e = e0;
        for k in 0..n {
            let th = THETA0 + k as f64 * h;
            let k1 = self.slope(th, e);
            let k2 = self.slope(th + 0.5 * h, e + 0.5 * h * k1);
            let k3 = self.slope(th + 0.5 * h, e + 0.5 * h * k2);
            let k4 = self.slope(th + h, e + h * k3);
            e += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            out.push(e);
        }
        out
    }
}

#[test]
fn orbit_with_position_loads_and_a_damper_is_the_theta_domain_solution() {
    // Constant drive on the crank and gravity (functions of θ only) against a viscous
    // damper at the rocker pivot.
    let eom = four_bar(1e-3)
        .with_load(Torque::new(1, 0, TorqueLaw::Constant(0.08)).unwrap())
        .unwrap()
        .with_load(TorsionSpringDamper {
            a: BodyId::GROUND,
            b: BodyId::new(3),
            stiffness: 0.0,
            rest_angle: 0.0,
            damping: 0.04,
        })
        .unwrap();
    let orbit = orbit_of(&eom, 10.0, 1e-4);
    eprintln!(
        "damped orbit: θ̇₀ {}, λ {}, {} iterations, residual {:e}, δ {:e}",
        orbit.omega0, orbit.multiplier, orbit.iterations, orbit.residual, orbit.fluctuation
    );
    assert!(orbit.is_stable());
    // The θ-domain fixed point E(θ₀ + 2π) = E₀ by the secant method on RK4 passes.
    let mut td = ThetaDomain {
        eom: &eom,
        cfg: eom.linkage().configuration(),
    };
    let n = 4000;
    let i0 = td.at(THETA0).2;
    let (mut a, mut b) = (0.5 * i0 * 15.0f64.powi(2), 0.5 * i0 * 25.0f64.powi(2));
    let mut fa = td.rk4(a, n)[n] - a;
    let mut grid = td.rk4(b, n);
    let mut fb = grid[n] - b;
    for _ in 0..30 {
        if fb.abs() <= 1e-15 * b || fb == fa {
            break;
        }
        let c = b - fb * (b - a) / (fb - fa);
        (a, fa) = (b, fb);
        b = c;
        grid = td.rk4(b, n);
        fb = grid[n] - b;
    }
    assert!(fb.abs() <= 1e-12 * b, "θ-domain fixed point: {fb:e} J");
    let h = TAU / n as f64;
    let mut worst = 0.0f64;
    for (k, e) in grid.iter().enumerate() {
        let th = THETA0 + k as f64 * h;
        let omega = (2.0 * e / td.at(th).2).sqrt();
        worst = worst.max((orbit.omega_at(th) - omega).abs() / orbit.mean_speed);
    }
    eprintln!(
        "largest |θ̇_orbit − θ̇_θ-domain|/θ̇_mean over {} nodes: {worst:e}",
        n + 1
    );
    assert!(worst < 1e-8, "{worst:e}");
    // The multiplier in the θ domain: with dE = Iθ̇·dθ̇, dE₁/dE₀ = (I₁θ̇₁)/(I₀θ̇₀)·λ = λ on
    // the orbit.
    let de = 1e-6 * b;
    let slope = (td.rk4(b + de, n)[n] - td.rk4(b - de, n)[n]) / (2.0 * de);
    let rel = (slope - orbit.multiplier).abs() / orbit.multiplier;
    eprintln!(
        "λ {} vs θ-domain dE₁/dE₀ {slope}: {rel:e}",
        orbit.multiplier
    );
    assert!(rel < 1e-6, "{rel:e}");
}

#[test]
fn undamped_orbit_is_neutral_and_follows_the_energy_equation() {
    // Gravity alone: every θ̇₀ high enough to pass the top is periodic, λ = 1.
    let eom = four_bar(1e-3);
    let sim = Simulation::new(&eom, tight(1.0, 1e-4)).unwrap();
    let options = PeriodicOptions {
        theta0: THETA0,
        omega_guess: 20.0,
        ..Default::default()
    };
    let e = sim.periodic_orbit(options).unwrap_err();
    assert!(
        matches!(e, Error::UnstableOrbit { multiplier, .. } if (multiplier - 1.0).abs() < 1e-10),
        "{e}"
    );
    let orbit = sim
        .periodic_orbit(PeriodicOptions {
            on_unstable: OnUnstable::Accept,
            ..options
        })
        .unwrap();
    eprintln!(
        "neutral orbit: θ̇₀ {}, λ − 1 = {:e}, {} iterations, residual {:e}",
        orbit.omega0,
        orbit.multiplier - 1.0,
        orbit.iterations,
        orbit.residual
    );
    assert!(!orbit.is_stable() && (orbit.multiplier - 1.0).abs() < 1e-10);
    assert!(orbit.residual <= 1e-12 * orbit.omega0);
    // ½I(θ)θ̇² + V(θ) = ½I(θ₀)θ̇₀² + V(θ₀) in closed form.
    let mut cfg = eom.linkage().configuration();
    let mut energy = |th: f64| {
        eom.linkage().solve(th, &mut cfg).unwrap();
        (eom.inertia_terms(&cfg).0, eom.potential_energy(&cfg))
    };
    let (i0, v0) = energy(THETA0);
    let total = 0.5 * i0 * orbit.omega0.powi(2) + v0;
    let mut worst = 0.0f64;
    for k in 0..=1000 {
        let th = THETA0 + TAU * k as f64 / 1000.0;
        let (i, v) = energy(th);
        let omega = (2.0 * (total - v) / i).sqrt();
        worst = worst.max((orbit.omega_at(th) - omega).abs() / orbit.mean_speed);
    }
    assert!(worst < 1e-8, "{worst:e}");
}

#[test]
fn settling_from_rest_takes_the_periods_the_multiplier_predicts() {
    let eom = motor_flywheel();
    let orbit = orbit_of(&eom, 30.0, 1e-3);
    let sim = Simulation::new(&eom, tight(30.0, 1e-3)).unwrap();
    let t3 = sim
        .settling_time(&orbit, InitialState::at_rest(THETA0), 1e-3)
        .unwrap();
    let t4 = sim
        .settling_time(&orbit, InitialState::at_rest(THETA0), 1e-4)
        .unwrap();
    // Each factor 10 takes ln 10 / (−ln λ) periods once the deviation decays by λ.
    let predicted = orbit.period_time * 10f64.ln() / -orbit.multiplier.ln();
    eprintln!(
        "settling to 1e-3: {t3} s, to 1e-4: {t4} s; difference {} s, predicted {predicted} s",
        t4 - t3
    );
    assert!(t3 > 1.0, "{t3}");
    assert!(((t4 - t3) - predicted).abs() < 0.25 * predicted);
    // On the orbit from the start: settled at once.
    let on = InitialState::new(THETA0, orbit.omega0);
    assert_eq!(sim.settling_time(&orbit, on, 1e-6).unwrap(), 0.0);
    // Too short a run: not settled, with the deviation at its end.
    let short = Simulation::new(&eom, tight(0.5, 1e-3)).unwrap();
    let e = short
        .settling_time(&orbit, InitialState::at_rest(THETA0), 1e-3)
        .unwrap_err();
    assert!(
        matches!(e, Error::NotConverged { residual, .. } if residual > 1e-3),
        "{e}"
    );
}

#[test]
fn a_damped_undriven_four_bar_stalls_with_its_error() {
    let eom = four_bar(1e-3)
        .with_load(TorsionSpringDamper {
            a: BodyId::GROUND,
            b: BodyId::new(1),
            stiffness: 0.0,
            rest_angle: 0.0,
            damping: 1.0,
        })
        .unwrap();
    let e = Simulation::new(&eom, tight(1.0, 1e-3))
        .unwrap()
        .periodic_orbit(PeriodicOptions {
            theta0: THETA0,
            omega_guess: 1.0,
            ..Default::default()
        })
        .unwrap_err();
    let Error::Stalled {
        theta,
        omega,
        omega0,
        theta_end,
        ..
    } = e
    else {
        panic!("expected a stall, got {e}");
    };
    // The guess was doubled 8 times before giving up; θ̇ reached 0 short of the end.
    assert_eq!(omega0, 256.0);
    assert!(theta < theta_end && omega.abs() < 1e-6, "{e}");
}

#[test]
fn negative_damping_gives_an_unstable_orbit_with_its_multiplier() {
    // A drive whose torque rises with speed against a constant resistance: the fixed point
    // near 20 rad/s repels.
    let law = TorqueLaw::Custom(std::sync::Arc::new(|_, _, w| -0.2 + 0.01 * w));
    let eom = four_bar(FLYWHEEL)
        .with_load(Torque::new(1, 0, law).unwrap())
        .unwrap();
    let sim = Simulation::new(&eom, tight(1.0, 1e-3)).unwrap();
    let options = PeriodicOptions {
        theta0: THETA0,
        omega_guess: 21.0,
        ..Default::default()
    };
    let e = sim.periodic_orbit(options).unwrap_err();
    let Error::UnstableOrbit {
        multiplier, omega0, ..
    } = e
    else {
        panic!("expected an unstable orbit, got {e}");
    };
    assert!(multiplier > 1.2, "{e}");
    let orbit = sim
        .periodic_orbit(PeriodicOptions {
            on_unstable: OnUnstable::Accept,
            ..options
        })
        .unwrap();
    assert!(!orbit.is_stable());
    assert_eq!((orbit.multiplier, orbit.omega0), (multiplier, omega0));
    // The multiplier is the measured growth of a perturbation.
    let delta = 1e-5 * omega0;
    let measured = (after_periods(&eom, omega0 + delta, 1.0)
        - after_periods(&eom, omega0 - delta, 1.0))
        / (2.0 * delta);
    assert!(
        (measured - multiplier).abs() < 1e-6 * multiplier,
        "{measured}"
    );
}

#[test]
fn an_iteration_limit_gives_not_converged_and_bad_options_are_refused() {
    let eom = motor_flywheel();
    let sim = Simulation::new(&eom, tight(1.0, 1e-3)).unwrap();
    let e = sim
        .periodic_orbit(PeriodicOptions {
            theta0: THETA0,
            omega_guess: 10.0,
            max_iterations: 1,
            ..Default::default()
        })
        .unwrap_err();
    assert!(
        matches!(e, Error::NotConverged { iterations: 1, residual, .. } if residual > 1e-3),
        "{e}"
    );
    for options in [
        PeriodicOptions {
            period: 0.0,
            ..Default::default()
        },
        PeriodicOptions {
            omega_guess: -1.0,
            ..Default::default()
        },
        PeriodicOptions {
            tolerance: 0.0,
            ..Default::default()
        },
        PeriodicOptions {
            theta0: f64::NAN,
            ..Default::default()
        },
    ] {
        assert!(
            matches!(
                sim.periodic_orbit(options),
                Err(Error::InvalidParameter { .. })
            ),
            "{options:?}"
        );
    }
    // A Stop event would end the period early; a map on a function of θ̇ cannot be
    // followed in θ: both refused.
    let stop = Simulation::new(&eom, tight(1.0, 1e-3))
        .unwrap()
        .with_event(UserEvent::new(
            "halt",
            Direction::Rising,
            |_, th, _| th - 1.0,
            Handler::Stop,
        ));
    let e = stop.periodic_orbit(PeriodicOptions::default()).unwrap_err();
    assert!(
        matches!(&e, Error::InvalidParameter { item, .. } if item.contains("halt")),
        "{e}"
    );
    let mapped = Simulation::new(&eom, tight(1.0, 1e-3))
        .unwrap()
        .with_event(UserEvent::new(
            "kick",
            Direction::Rising,
            |_, _, w| w - 39.0,
            Handler::Map(Box::new(|_, y| [y[0], 0.9 * y[1]])),
        ));
    let options = PeriodicOptions {
        theta0: THETA0,
        omega_guess: 30.0,
        ..Default::default()
    };
    let e = mapped.periodic_orbit(options).unwrap_err();
    assert!(
        matches!(&e, Error::InvalidParameter { item, .. } if item.contains("kick")),
        "{e}"
    );
}

#[test]
fn a_decreasing_input_has_its_orbit_over_a_negative_period() {
    // The drive turns the crank clockwise: T = −0.5·(1 + θ̇/40) N·m, zero at −40 rad/s.
    let law = TorqueLaw::Custom(std::sync::Arc::new(|_, _, w| -0.5 * (1.0 + w / 40.0)));
    let eom = four_bar(FLYWHEEL)
        .with_load(Torque::new(1, 0, law).unwrap())
        .unwrap();
    let orbit = Simulation::new(&eom, tight(1.0, 1e-3))
        .unwrap()
        .periodic_orbit(PeriodicOptions {
            theta0: THETA0,
            period: -TAU,
            omega_guess: -20.0,
            ..Default::default()
        })
        .unwrap();
    assert!(orbit.omega0 < 0.0 && orbit.mean_speed < 0.0, "{orbit:?}");
    assert!(orbit.is_stable() && orbit.multiplier > 0.0);
    assert!(orbit.samples.windows(2).all(|w| w[1].theta < w[0].theta));
    assert!(orbit.fluctuation > 0.0 && orbit.omega_min < orbit.omega_max);
    // A plain run from the orbit's state returns to it one turn back.
    let end = THETA0 - TAU;
    let run = Simulation::new(&eom, tight(10.0, 1.0))
        .unwrap()
        .with_event(UserEvent::new(
            "end",
            Direction::Falling,
            move |_, th, _| th - end,
            Handler::Stop,
        ))
        .run(InitialState::new(THETA0, orbit.omega0))
        .unwrap();
    let rel = (run.final_state[1] - orbit.omega0).abs() / orbit.omega0.abs();
    assert!(rel < 1e-10, "{rel:e}");
    assert!((run.final_time - orbit.period_time).abs() < 1e-10 * orbit.period_time);
    // θ̇*(θ) at the samples is the samples, one period on as well.
    for s in orbit.samples.iter().step_by(17) {
        for shift in [0.0, -TAU, 2.0 * TAU] {
            let w = orbit.omega_at(s.theta + shift);
            assert!(
                (w - s.omega).abs() < 1e-9 * s.omega.abs(),
                "{w} vs {}",
                s.omega
            );
        }
    }
}

#[cfg(feature = "serde")]
#[test]
fn an_orbit_round_trips_through_json() {
    let eom = motor_flywheel();
    let orbit = orbit_of(&eom, 30.0, 1e-2);
    let json = serde_json::to_string(&orbit).unwrap();
    let back: PeriodicOrbit = serde_json::from_str(&json).unwrap();
    // serde_json's default float parsing may miss the last bit: compare to a few ulps.
    assert_eq!(back.samples.len(), orbit.samples.len());
    assert_eq!(
        (back.iterations, back.return_maps),
        (orbit.iterations, orbit.return_maps)
    );
    for (a, b) in [
        (back.omega0, orbit.omega0),
        (back.multiplier, orbit.multiplier),
        (back.residual, orbit.residual),
        (back.samples[7].omega, orbit.samples[7].omega),
    ] {
        assert!((a - b).abs() <= 4.0 * f64::EPSILON * b.abs(), "{a} vs {b}");
    }
}

#[test]
fn every_integrator_finds_the_same_orbit() {
    use linkdyn::integrate::{AdamsOptions, AdaptiveOptions, Rk4Options};
    let eom = motor_flywheel();
    let reference = orbit_of(&eom, 30.0, 1e-3);
    let tight_rk = Dopri5Options {
        rtol: 1e-12,
        atol: [1e-14, 1e-14],
        ..Default::default()
    };
    for method in [
        Method::Dop853(tight_rk),
        Method::Adams(AdamsOptions {
            adaptive: AdaptiveOptions {
                rtol: 1e-12,
                atol: [1e-14, 1e-14],
                ..Default::default()
            },
            ..Default::default()
        }),
        Method::Rk4(Rk4Options {
            step: 2e-5,
            ..Default::default()
        }),
    ] {
        let options = SimulationOptions {
            method,
            ..tight(1.0, 1e-3)
        };
        let orbit = Simulation::new(&eom, options)
            .unwrap()
            .periodic_orbit(PeriodicOptions {
                theta0: THETA0,
                omega_guess: 30.0,
                ..Default::default()
            })
            .unwrap();
        let d_omega = (orbit.omega0 - reference.omega0).abs() / reference.omega0;
        let d_lambda = (orbit.multiplier - reference.multiplier).abs() / reference.multiplier;
        let d_range = (orbit.omega_max - reference.omega_max).abs() / reference.omega0;
        eprintln!("{method:?}: θ̇₀ {d_omega:e}, λ {d_lambda:e}, θ̇_max {d_range:e}");
        assert!(d_omega < 1e-10 && d_lambda < 1e-9 && d_range < 1e-10);
    }
}

/// A knock half a turn from θ₀ on every turn: θ̇⁺ = 0.97·θ̇⁻ − 0.2 rad/s.
fn knock() -> UserEvent {
    UserEvent::new(
        "knock",
        Direction::Either,
        |_, th, _| ((th - THETA0 - std::f64::consts::PI) / 2.0).sin(),
        Handler::Map(Box::new(|_, y| [y[0], 0.97 * y[1] - 0.2])),
    )
}

/// θ̇ where a run with the knock from (θ₀, θ̇₀) reaches θ₀ + n·2π.
fn knocked_after(eom: &GeneralisedEom<PlanarLinkage>, omega0: f64, n: f64) -> f64 {
    let end = THETA0 + n * TAU;
    let run = Simulation::new(eom, tight(100.0, 10.0))
        .unwrap()
        .with_event(knock())
        .with_event(UserEvent::new(
            "end",
            Direction::Rising,
            move |_, th, _| th - end,
            Handler::Stop,
        ))
        .run(InitialState::new(THETA0, omega0))
        .unwrap();
    assert_eq!(run.termination, Termination::Event { index: 1 });
    run.final_state[1]
}

#[test]
fn a_state_map_every_turn_enters_the_orbit_and_its_multiplier() {
    let eom = motor_flywheel();
    let orbit = Simulation::new(&eom, tight(1.0, 1e-3))
        .unwrap()
        .with_event(knock())
        .periodic_orbit(PeriodicOptions {
            theta0: THETA0,
            omega_guess: 30.0,
            ..Default::default()
        })
        .unwrap();
    let smooth = orbit_of(&eom, 30.0, 1e-3);
    eprintln!(
        "knocked orbit: θ̇₀ {} (smooth {}), λ {} (smooth {}), {} iterations, residual {:e}",
        orbit.omega0,
        smooth.omega0,
        orbit.multiplier,
        smooth.multiplier,
        orbit.iterations,
        orbit.residual
    );
    assert!(orbit.omega0 < smooth.omega0 - 0.1 && orbit.is_stable());
    // A plain run with the same knock returns to θ̇₀ one turn on.
    let rel = (knocked_after(&eom, orbit.omega0, 1.0) - orbit.omega0).abs() / orbit.omega0;
    assert!(rel < 1e-10, "{rel:e}");
    // The multiplier, jump included, is the measured decay of a perturbation.
    let delta = 1e-4 * orbit.omega0;
    let measured = (knocked_after(&eom, orbit.omega0 + delta, 1.0)
        - knocked_after(&eom, orbit.omega0 - delta, 1.0))
        / (2.0 * delta);
    let rel = (measured - orbit.multiplier).abs() / orbit.multiplier;
    eprintln!("λ {} vs measured {measured}: {rel:e}", orbit.multiplier);
    assert!(rel < 1e-6, "{rel:e}");
    // The samples book the knock's loss, and the jump is inside the range of θ̇.
    let last = orbit.samples.last().unwrap();
    assert!(last.impact_loss > 0.0, "{last:?}");
    // θ̇⁻ − θ̇⁺ = 0.03·θ̇⁻ + 0.2 rad/s, with θ̇⁻ ≤ θ̇_max and θ̇⁺ ≥ θ̇_min.
    assert!(orbit.omega_max - orbit.omega_min >= 0.03 * orbit.omega_min + 0.2 - 1e-9);
}
