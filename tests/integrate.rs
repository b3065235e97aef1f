//! Integrators against known solutions; event location; guards. A check that holds for
//! every method is written once, generic over [`Integrator`], and run for DOPRI5, DOP853
//! and Adams (and RK4 where it applies), each with its own bounds; tests/adams.rs and
//! tests/dop853.rs hold what is Adams' and DOP853's own.

use std::f64::consts::PI;

use linkdyn::integrate::{
    Adams, AdamsOptions, AdaptiveOptions, Direction, Dop853, Dopri5, Dopri5Options, EventAction,
    Integrator, Report, Rk4, Rk4Options, State, Termination,
};
use linkdyn::Error;

#[path = "common/ode.rs"]
mod ode;
use ode::*;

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

#[test]
fn exponential_growth_and_decay() {
    fn check<I: Integrator>(name: &str, mut integrator: I) {
        let lambda = [-1.5, 0.7];
        let out = integrator
            .integrate(&mut Linear(lambda), 0.0, [1.0, 1.0], 5.0, |_| {})
            .unwrap();
        let mut worst = 0.0_f64;
        for (i, l) in lambda.iter().enumerate() {
            let ex = (l * 5.0).exp();
            worst = worst.max((out.y[i] / ex - 1.0).abs());
        }
        eprintln!(
            "exponentials, {name}, rtol 1e-12: relative error {worst:e} (bound 1e-9), {:?}",
            out.stats
        );
        assert!(worst < 1e-9, "{name}: {:?}", out.y);
    }
    check(
        "DOPRI5",
        Dopri5::new(Dopri5Options {
            rtol: 1e-12,
            atol: [1e-20; 2],
            ..Default::default()
        })
        .unwrap(),
    );
    check(
        "DOP853",
        Dop853::new(Dopri5Options {
            rtol: 1e-12,
            atol: [1e-20; 2],
            ..Default::default()
        })
        .unwrap(),
    );
    check(
        "Adams",
        Adams::new(AdamsOptions {
            adaptive: AdaptiveOptions {
                rtol: 1e-12,
                atol: [1e-20; 2],
                ..Default::default()
            },
            ..Default::default()
        })
        .unwrap(),
    );
}

#[test]
fn pendulum_period_matches_elliptic_integral() {
    /// `bound`: on the relative error of the period (and of the half period).
    fn check<I: Integrator>(name: &str, make: impl Fn() -> I, bound: f64) {
        let omega0 = (9.81_f64 / 0.5).sqrt();
        let amplitude: f64 = 2.0; // rad: far from the small-angle period
        let period = 4.0 * elliptic_k((0.5 * amplitude).sin()) / omega0;
        // θ̇ = 0 at the start does not fire; it rises through 0 at T/2 (at the other
        // extreme) and falls through 0 at T.
        for (direction, fraction, end) in [
            (Direction::Falling, 1.0, amplitude),
            (Direction::Rising, 0.5, -amplitude),
        ] {
            let mut sys = Pendulum { omega0, direction };
            let (events, out) = events_of(&mut make(), &mut sys, [amplitude, 0.0], 10.0);
            assert_eq!(
                out.termination,
                Termination::Event { index: 0 },
                "{name} {direction:?}"
            );
            assert_eq!(events.len(), 1, "{name} {direction:?}");
            let error = (out.t / (fraction * period) - 1.0).abs();
            eprintln!(
                "pendulum, {name}, {direction:?}: relative period error {error:e} (bound \
                 {bound:e})"
            );
            assert!(error < bound, "{name}: {} vs {}", out.t, fraction * period);
            assert!((out.y[0] - end).abs() < 1e-9, "{name}: {:?}", out.y);
        }
    }
    check("DOPRI5", dopri_tight, 1e-9);
    check("DOP853", dop853_tight, 1e-9);
    check("Adams", || adams(1e-12), 1e-10);
}

#[test]
fn dense_output_matches_analytic_inside_steps() {
    /// `bound`: on the worst error inside a step, θ and θ̇/ω.
    fn check<I: Integrator>(name: &str, mut integrator: I, bound: f64) {
        let omega = 3.0;
        let y0 = [0.2, 1.0];
        let reference = Oscillator::plain(omega);
        let (steps, _) = steps_of(&mut integrator, &mut Oscillator::plain(omega), y0, 5.0);
        let mut worst = 0.0_f64;
        let mut worst_end = 0.0_f64;
        let mut t_prev = 0.0;
        for s in &steps {
            assert_eq!(s.t0(), t_prev, "{name}: steps tile the span");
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
            assert_eq!(s.interpolate(s.t0()), s.y0(), "{name}");
            assert_eq!(s.interpolate(s.t1()), s.y1(), "{name}");
            // Just inside the end, the polynomial meets the step-end state: it differs by
            // the derivative times the 1e-9 h offset, and round-off.
            let dt = 1e-9 * (s.t1() - s.t0());
            let near = s.interpolate(s.t1() - dt);
            let f = [s.y1()[1], -omega * omega * s.y1()[0]];
            for i in 0..2 {
                let gap = (near[i] - s.y1()[i] + dt * f[i]).abs();
                assert!(gap < 1e-14, "{name} {i}: {near:?} vs {:?}, {gap:e}", s.y1());
            }
        }
        assert_eq!(t_prev, 5.0, "{name}");
        eprintln!(
            "dense output, {name}: worst inside {worst:e} (bound {bound:e}), at step ends \
             {worst_end:e}, {} steps",
            steps.len()
        );
        assert!(worst < bound, "{name}: dense error {worst:e}");
        // Inside a step the interpolant is as good as the step ends, within a small factor.
        assert!(
            worst < 3.0 * worst_end.max(1e-10),
            "{name}: {worst:e} vs {worst_end:e}"
        );
    }
    let options = Dopri5Options {
        rtol: 1e-10,
        ..Default::default()
    };
    check("DOPRI5 rtol 1e-10", Dopri5::new(options).unwrap(), 1e-8);
    check("DOP853 rtol 1e-10", Dop853::new(options).unwrap(), 1e-9);
    check("RK4 h = 2 ms", rk4(2e-3), 1e-8);
    check("Adams rtol 1e-10", adams(1e-10), 2e-9);
}

#[test]
fn crossing_times_of_an_angle_with_direction_filtering() {
    fn check<I: Integrator>(name: &str, make: impl Fn() -> I) {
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
            let (events, out) = events_of(&mut make(), &mut sys, [1.0, 0.0], t_end);
            assert_eq!(out.t, t_end, "{name}");
            assert_eq!(out.termination, Termination::EndTime, "{name}");
            assert_eq!(events.len(), expected.len(), "{name} {direction:?}");
            for (e, &t) in events.iter().zip(expected) {
                worst = worst.max((e.t - t).abs());
                assert!(
                    (e.t - t).abs() <= 1e-10,
                    "{name} {direction:?}: {} vs {t}",
                    e.t
                );
                assert!((e.before[0] - 0.5).abs() < 1e-10, "{name}: {e:?}");
                assert_eq!(e.after, e.before, "{name}");
            }
        }
        eprintln!("crossings of cos 2t = 0.5, {name}: worst time error {worst:e} s (bound 1e-10)");
    }
    check("DOPRI5", dopri_tight);
    check("DOP853", dop853_tight);
    check("RK4 h = 1 ms", || rk4(1e-3));
    check("Adams", || adams(1e-12));
}

#[test]
fn stop_ends_the_run_at_the_event() {
    fn check<I: Integrator>(name: &str, mut integrator: I) {
        let mut sys = Oscillator {
            omega: 2.0,
            level: Some((0.5, Direction::Rising, EventAction::Stop)),
        };
        let mut last_t1 = 0.0;
        let mut events = 0;
        let out = integrator
            .integrate(&mut sys, 0.0, [1.0, 0.0], 100.0, |r| match r {
                Report::Step(s) => last_t1 = s.t1(),
                Report::Event(_) => events += 1,
            })
            .unwrap();
        assert_eq!(out.termination, Termination::Event { index: 0 }, "{name}");
        assert!((out.t - 5.0 * PI / 6.0).abs() <= 1e-10, "{name}: {}", out.t);
        assert_eq!(last_t1, out.t, "{name}: no step reported past the event");
        assert_eq!(events, 1, "{name}");
        assert!((out.y[0] - 0.5).abs() < 1e-10, "{name}: {:?}", out.y);
        assert!(
            (out.y[1] - 2.0 * (5.0 * PI / 3.0_f64).sin().abs()).abs() < 1e-9,
            "{name}: {:?}",
            out.y
        );
    }
    check("DOPRI5", dopri_tight());
    check("DOP853", dop853_tight());
    check("Adams", adams(1e-12));
}

#[test]
fn bouncing_ball_reset_gives_analytic_bounce_times_without_refiring() {
    /// `bounces`: how many bounces the run covers (all must be found, none twice).
    fn check<I: Integrator>(name: &str, make: impl Fn() -> I, bounces: usize) {
        let e = 0.8;
        let expected = bounce_times(e, bounces);
        let t_end = expected[bounces - 1] + 0.01;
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
            let (events, out) = events_of(&mut make(), &mut ball, [1.0, 0.0], t_end);
            let times: Vec<f64> = events.iter().map(|e| e.t).collect();
            assert_eq!(
                events.len(),
                bounces,
                "{name}, {direction:?} snap {snap}: {times:?} vs {expected:?}"
            );
            for (ev, &t) in events.iter().zip(&expected) {
                worst = worst.max((ev.t - t).abs());
                assert!((ev.t - t).abs() <= 1e-10, "{name}: {} vs {t}", ev.t);
                assert!(ev.before[1] < 0.0 && ev.after[1] > 0.0, "{name}: {ev:?}");
                assert!(
                    (ev.after[1] + e * ev.before[1]).abs() < 1e-15,
                    "{name}: {ev:?}"
                );
            }
            // The flight is a parabola: DOPRI5's error estimate vanishes on it; Adams'
            // does from order 2 on, and order 1's (the Euler predictor's ½h²g) scales
            // exactly as h², so the controller's prediction holds. No step is rejected.
            assert_eq!(out.stats.rejected, 0, "{name}: {:?}", out.stats);
        }
        eprintln!(
            "bouncing ball, {name}, {bounces} bounces: worst bounce-time error {worst:e} s \
             (bound 1e-10)"
        );
    }
    check("DOPRI5", dopri_tight, 8);
    check("DOP853", dop853_tight, 8);
    check("RK4 h = 10 ms", || rk4(0.01), 8);
    check("Adams rtol 1e-12", || adams(1e-12), 8);
    check("Adams rtol 1e-6", || adams(1e-6), 8);
}

#[test]
fn a_zero_at_the_start_does_not_fire() {
    fn check<I: Integrator>(name: &str, mut integrator: I) {
        // θ = sin t: g = θ is 0 at t = 0, then crosses at π and 2π.
        let mut sys = Oscillator {
            omega: 1.0,
            level: Some((0.0, Direction::Either, EventAction::Continue)),
        };
        let (events, _) = events_of(&mut integrator, &mut sys, [0.0, 1.0], 7.0);
        let times: Vec<f64> = events.iter().map(|e| e.t).collect();
        assert_eq!(times.len(), 2, "{name}: {times:?}");
        assert!(
            (times[0] - PI).abs() < 1e-10 && (times[1] - 2.0 * PI).abs() < 1e-10,
            "{name}: {times:?}"
        );
    }
    check("DOPRI5", dopri_tight());
    check("DOP853", dop853_tight());
    check("Adams", adams(1e-12));
}

#[test]
fn earliest_of_several_events_in_one_step_wins() {
    /// `make`: the integrator with a first step (10 s) longer than the span (1 s).
    fn check<I: Integrator>(name: &str, make: impl Fn() -> I) {
        let mut ramp = Ramp {
            levels: vec![0.7, 0.3, 0.5],
            action: EventAction::Continue,
        };
        let (steps, out) = steps_of(&mut make(), &mut ramp, [0.0, 0.0], 1.0);
        assert_eq!(out.stats.rejected, 0, "{name}");
        assert_eq!(out.stats.events, 3, "{name}");
        // one step cut at each event, and the rest of the span in one step
        assert_eq!(steps.len(), 4, "{name}: {steps:?}");
        let (events, _) = events_of(&mut make(), &mut ramp, [0.0, 0.0], 1.0);
        let order: Vec<(usize, f64)> = events.iter().map(|e| (e.index, e.t)).collect();
        assert_eq!(
            order.iter().map(|o| o.0).collect::<Vec<_>>(),
            [1, 2, 0],
            "{name}"
        );
        for ((_, t), ex) in order.iter().zip([0.3, 0.5, 0.7]) {
            assert!((t - ex).abs() <= 1e-12, "{name}: {t} vs {ex}");
        }
        ramp.action = EventAction::Stop;
        let (_, out) = events_of(&mut make(), &mut ramp, [0.0, 0.0], 1.0);
        assert_eq!(out.termination, Termination::Event { index: 1 }, "{name}");
        assert!((out.t - 0.3).abs() <= 1e-12, "{name}: {}", out.t);
    }
    check("DOPRI5", || {
        Dopri5::new(Dopri5Options {
            initial_step: Some(10.0),
            ..Default::default()
        })
        .unwrap()
    });
    check("DOP853", || {
        Dop853::new(Dopri5Options {
            initial_step: Some(10.0),
            ..Default::default()
        })
        .unwrap()
    });
    check("Adams", || {
        Adams::new(AdamsOptions {
            adaptive: AdaptiveOptions {
                initial_step: Some(10.0),
                ..Default::default()
            },
            ..Default::default()
        })
        .unwrap()
    });
}

#[test]
fn event_count_may_grow_after_an_event() {
    fn check<I: Integrator>(name: &str, mut integrator: I) {
        // θ = cos t: 0.5 at π/3, then −0.5 at 2π/3 (index 1), 4π/3 (index 1), 0.5 at 5π/3.
        let mut sys = Switching { phase: 0 };
        let (events, _) = events_of(&mut integrator, &mut sys, [1.0, 0.0], 6.0);
        let got: Vec<usize> = events.iter().map(|e| e.index).collect();
        assert_eq!(got, [0, 1, 1, 0], "{name}");
        for (e, k) in events.iter().zip([1.0, 2.0, 4.0, 5.0]) {
            assert!(
                (e.t - k * PI / 3.0).abs() < 1e-10,
                "{name}: {} vs {}",
                e.t,
                k * PI / 3.0
            );
        }
    }
    check("DOPRI5", dopri_tight());
    check("DOP853", dop853_tight());
    check("Adams", adams(1e-12));
}

/// After a reset the step restarts from the starting-step estimate at the new state, not
/// from the step the slow phase had grown to (100× too long for the fast one), and (for
/// Adams) from a fresh history at order 1: the first step after the event is short, and the
/// fast phase follows the exact solution of the new model.
#[test]
fn a_reset_restarts_the_step_size_and_follows_the_new_model() {
    /// `max_rejected`: the rejected steps allowed in the whole run.
    fn check<I: Integrator>(name: &str, mut integrator: I, max_rejected: usize) {
        let mut sys = Stiffening { omega: 1.0 };
        let t_event = PI / 2.0; // θ = cos t falls through 0
        let mut slow_last = 0.0f64;
        let mut fast_first = None;
        let mut event_seen = false;
        let out = integrator
            .integrate(&mut sys, 0.0, [1.0, 0.0], t_event + 0.1, |r| match r {
                Report::Event(_) => event_seen = true,
                Report::Step(s) if !event_seen => slow_last = s.t1() - s.t0(),
                Report::Step(s) => {
                    fast_first.get_or_insert(s.t1() - s.t0());
                }
            })
            .unwrap();
        let fast_first = fast_first.expect("steps after the event");
        eprintln!(
            "model switch to ω = 100 rad/s, {name}: first fast step {fast_first:e} s after \
             {slow_last:e} s, {:?} (at most {max_rejected} rejections)",
            out.stats
        );
        // The slow phase grew its steps to ≈ 0.1 s; the first fast step is a hundredth of
        // that.
        assert!(
            fast_first < 0.05 * slow_last.max(0.05),
            "{name}: {fast_first} after {slow_last}"
        );
        // Carrying the slow step over would cost a cascade of rejections (each shrinks by
        // at most 5×, and 0.1 s must come down to ≈ 1 ms); restarting costs few.
        assert!(
            out.stats.rejected <= max_rejected,
            "{name}: {:?}",
            out.stats
        );
        // From θ = 0, θ̇ = −1 at t_event: θ = −sin(100 (t − t_event)) / 100.
        let tau = out.t - t_event;
        let exact = [-(100.0 * tau).sin() / 100.0, -(100.0 * tau).cos()];
        assert!(
            (out.y[0] - exact[0]).abs() < 1e-9,
            "{name}: {:?} vs {exact:?}",
            out.y
        );
        assert!(
            (out.y[1] - exact[1]).abs() < 1e-7,
            "{name}: {:?} vs {exact:?}",
            out.y
        );
    }
    let dopri = Dopri5::new(Dopri5Options {
        rtol: 1e-10,
        atol: [1e-12; 2],
        ..Default::default()
    });
    let adams = Adams::new(AdamsOptions {
        adaptive: AdaptiveOptions {
            rtol: 1e-10,
            atol: [1e-12; 2],
            ..Default::default()
        },
        ..Default::default()
    });
    let dop853 = Dop853::new(Dopri5Options {
        rtol: 1e-10,
        atol: [1e-12; 2],
        ..Default::default()
    });
    check("DOPRI5", dopri.unwrap(), 2);
    check("DOP853", dop853.unwrap(), 2);
    check("Adams", adams.unwrap(), 3);
}

/// Regression (the adaptive integrators): at t = 1000 s the step floor is 1e-11 s, and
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
    check("DOP853", || Dop853::new(Dopri5Options::default()).unwrap());
}

/// A span shorter than the step floor is one step, as the floor is relative to the time
/// (the adaptive integrators).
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
    check(Dop853::new(Dopri5Options::default()).unwrap());
}

// ---------------------------------------------------------------------------------------
// Guards.

#[test]
fn nan_derivative_is_non_finite_error() {
    fn check<I: Integrator>(name: &str, mut integrator: I) {
        let r = integrator.integrate(&mut Nan, 0.0, [0.0, 0.0], 2.0, |_| {});
        assert!(
            matches!(r, Err(Error::NonFinite { what: "derivative", t, .. }) if t > 1.0),
            "{name}: {r:?}"
        );
    }
    check("DOPRI5", Dopri5::new(Dopri5Options::default()).unwrap());
    check("DOP853", Dop853::new(Dopri5Options::default()).unwrap());
    check("RK4 h = 0.3 s", rk4(0.3));
    check("Adams", Adams::new(AdamsOptions::default()).unwrap());
}

#[test]
fn nan_event_function_and_nan_reset_are_non_finite_errors() {
    fn check<I: Integrator>(name: &str, mut make: impl FnMut() -> I) {
        let r = make().integrate(&mut NanEvent, 0.0, [0.0, 0.0], 2.0, |_| {});
        assert!(
            matches!(
                r,
                Err(Error::NonFinite {
                    what: "event function",
                    ..
                })
            ),
            "{name}: {r:?}"
        );
        let mut ball = Ball {
            restitution: f64::NAN,
            direction: Direction::Falling,
            snap: true,
        };
        let r = make().integrate(&mut ball, 0.0, [1.0, 0.0], 2.0, |_| {});
        assert!(
            matches!(
                r,
                Err(Error::NonFinite {
                    what: "state after an event reset",
                    ..
                })
            ),
            "{name}: {r:?}"
        );
    }
    check("DOPRI5", || Dopri5::new(Dopri5Options::default()).unwrap());
    check("DOP853", || Dop853::new(Dopri5Options::default()).unwrap());
    check("RK4", || Rk4::new(Rk4Options::default()).unwrap());
    check("Adams", || Adams::new(AdamsOptions::default()).unwrap());
}

#[test]
fn max_steps_is_too_many_steps() {
    /// `integrator`: allowed 10 steps, far fewer than 100 s of the oscillator take.
    fn check<I: Integrator>(name: &str, mut integrator: I) {
        let r = integrator.integrate(&mut Oscillator::plain(1.0), 0.0, [1.0, 0.0], 100.0, |_| {});
        assert!(
            matches!(r, Err(Error::TooManySteps { steps: 10, t, .. }) if t < 100.0),
            "{name}: {r:?}"
        );
    }
    let dopri = Dopri5Options {
        max_steps: 10,
        ..Default::default()
    };
    let rk4 = Rk4Options {
        step: 0.1,
        max_steps: 10,
        ..Default::default()
    };
    let adams = AdamsOptions {
        adaptive: AdaptiveOptions {
            max_steps: 10,
            ..Default::default()
        },
        ..Default::default()
    };
    check("DOPRI5", Dopri5::new(dopri).unwrap());
    check("DOP853", Dop853::new(dopri).unwrap());
    check("RK4", Rk4::new(rk4).unwrap());
    check("Adams", Adams::new(adams).unwrap());
}

/// Runs y′ = y² from y(0) = 1 towards t = 2 s; past the pole at 1 s the run must end in
/// `StepSizeUnderflow` or `TooManySteps` on a finite state. The failure's t (s) and θ.
fn blow_up<I: Integrator>(name: &str, mut integrator: I) -> (f64, f64) {
    match integrator.integrate(&mut BlowUp, 0.0, [1.0, 0.0], 2.0, |_| {}) {
        Err(ref e @ Error::StepSizeUnderflow { t, theta, .. })
        | Err(ref e @ Error::TooManySteps { t, theta, .. }) => {
            eprintln!("blow-up, {name}: {e}");
            assert!(theta.is_finite(), "{name}: θ = {theta}");
            (t, theta)
        }
        other => panic!("{name}: {other:?}"),
    }
}

#[test]
fn finite_time_blow_up_is_underflow_or_too_many_steps_never_a_hang() {
    let (t, theta) = blow_up("DOPRI5", Dopri5::new(Dopri5Options::default()).unwrap());
    assert!(t < 1.0 && t > 0.999, "t = {t}");
    assert!(theta > 1e3, "θ = {theta}");
    // A looser tolerance and a small step budget end with an error too, quickly (it may
    // step past the pole before failing: explicit methods can at this rtol).
    let options = Dopri5Options {
        rtol: 1e-6,
        atol: [1e-6; 2],
        max_steps: 200,
        ..Default::default()
    };
    blow_up("DOPRI5 rtol 1e-6", Dopri5::new(options).unwrap());
    let (t, theta) = blow_up("DOP853", Dop853::new(Dopri5Options::default()).unwrap());
    // Its pole sits within the tolerance of the exact one, on either side.
    assert!((t - 1.0).abs() < 1e-6, "DOP853: t = {t}");
    assert!(theta > 1e3, "DOP853: θ = {theta}");
    blow_up("DOP853 rtol 1e-6", Dop853::new(options).unwrap());
    for (rtol, max_order) in [(1e-9, 12), (1e-6, 12), (1e-3, 12), (1e-4, 1), (1e-6, 3)] {
        let options = AdamsOptions {
            adaptive: AdaptiveOptions {
                rtol,
                atol: [rtol; 2],
                max_steps: 20_000,
                ..Default::default()
            },
            max_order,
        };
        let name = format!("Adams rtol {rtol:e}, max order {max_order}");
        let (t, theta) = blow_up(&name, Adams::new(options).unwrap());
        // At the pole, within what the tolerance makes of it: the numerical solution is
        // 1/(t* − t) for a t* off by the error in 1/θ + t = 1.
        assert!((t - 1.0).abs() < 1e3 * rtol, "{name}: t = {t}");
        assert!(theta > 1e2, "{name}: θ = {theta}");
    }
}

#[test]
fn system_errors_propagate_unchanged() {
    fn check<I: Integrator>(name: &str, mut integrator: I) {
        let r = integrator.integrate(&mut Failing, 0.0, [0.0, 0.0], 1.0, |_| {});
        assert!(
            matches!(
                r,
                Err(Error::ClosureFailed {
                    loop_index: 2,
                    iterations: 7,
                    ..
                })
            ),
            "{name}: {r:?}"
        );
    }
    check("DOPRI5", Dopri5::new(Dopri5Options::default()).unwrap());
    check("DOP853", Dop853::new(Dopri5Options::default()).unwrap());
    check("RK4", Rk4::new(Rk4Options::default()).unwrap());
    check("Adams", Adams::new(AdamsOptions::default()).unwrap());
}

#[test]
fn invalid_options_are_rejected() {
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
        match Dop853::new(o) {
            Err(Error::InvalidParameter { item, .. }) => assert!(
                item.contains("DOP853") || item.starts_with("event"),
                "{item}"
            ),
            other => panic!("{o:?}: {other:?}"),
        }
    }
    assert!(matches!(
        Rk4::new(Rk4Options {
            step: -0.1,
            ..Default::default()
        }),
        Err(Error::InvalidParameter { .. })
    ));
}

#[test]
fn invalid_spans_are_rejected_and_an_empty_span_is_the_start() {
    fn check<I: Integrator>(name: &str, mut integrator: I) {
        let mut sys = Oscillator::plain(1.0);
        for (t0, y0, t_end) in [
            (1.0, [0.0, 0.0], 0.0),
            (0.0, [f64::NAN, 0.0], 1.0),
            (0.0, [0.0, f64::INFINITY], 1.0),
            (0.0, [0.0, 0.0], f64::INFINITY),
            (f64::NAN, [0.0, 0.0], 1.0),
        ] {
            let r = integrator.integrate(&mut sys, t0, y0, t_end, |_| {});
            assert!(
                matches!(r, Err(Error::InvalidParameter { .. })),
                "{name}: {r:?}"
            );
        }
        let out = integrator
            .integrate(&mut sys, 2.0, [1.0, 0.0], 2.0, |_| {})
            .unwrap();
        assert_eq!((out.t, out.y), (2.0, [1.0, 0.0]), "{name}");
    }
    check("DOPRI5", Dopri5::new(Dopri5Options::default()).unwrap());
    check("DOP853", Dop853::new(Dopri5Options::default()).unwrap());
    check("RK4", Rk4::new(Rk4Options::default()).unwrap());
    check("Adams", Adams::new(AdamsOptions::default()).unwrap());
}

// ---------------------------------------------------------------------------------------
// The event machinery's corner cases, on event functions of t alone (their crossings are
// known exactly, whatever the integrator's dense output), and the adaptive pairs' handling
// of a stage that overflows (issue 16, item 4: mutants of `src/integrate/events.rs` and
// `src/integrate/embedded.rs` that no test noticed).

/// One event function g(t, y) of [`Timed`], the crossings it counts, and what happens then.
#[derive(Clone, Copy)]
struct TimedEvent {
    g: fn(f64, State) -> f64,
    direction: Direction,
    /// On firing: continue, stop, or shift θ by this much (a reset).
    action: Action,
}

#[derive(Clone, Copy)]
enum Action {
    Continue,
    Stop,
    ShiftTheta(f64),
}

/// y′ = `rate` (constant) with the event functions `events`.
struct Timed {
    rate: State,
    events: Vec<TimedEvent>,
}

impl linkdyn::integrate::OdeSystem for Timed {
    fn derivative(&mut self, _t: f64, _y: State) -> linkdyn::Result<State> {
        Ok(self.rate)
    }
    fn event_count(&self) -> usize {
        self.events.len()
    }
    fn events(&mut self, t: f64, y: State, out: &mut [f64]) -> linkdyn::Result<()> {
        for (o, e) in out.iter_mut().zip(&self.events) {
            *o = (e.g)(t, y);
        }
        Ok(())
    }
    fn event_direction(&self, i: usize) -> Direction {
        self.events[i].direction
    }
    fn on_event(&mut self, i: usize, _t: f64, y: State) -> linkdyn::Result<EventAction> {
        Ok(match self.events[i].action {
            Action::Continue => EventAction::Continue,
            Action::Stop => EventAction::Stop,
            Action::ShiftTheta(d) => EventAction::Reset([y[0] + d, y[1]]),
        })
    }
}

fn timed(events: &[TimedEvent]) -> Timed {
    Timed {
        rate: [0.0, 0.0],
        events: events.to_vec(),
    }
}

fn event(g: fn(f64, State) -> f64, direction: Direction, action: Action) -> TimedEvent {
    TimedEvent {
        g,
        direction,
        action,
    }
}

/// A function that starts at exactly 0 takes its sign one tolerance into the step, so a
/// crossing later in the same first step is found: g = t·(0.5 − t) is 0 at t₀ = 0,
/// positive, and falls through 0 at 0.5, inside the first step (1 s).
#[test]
fn a_zero_at_the_start_still_sees_a_crossing_in_the_first_step() {
    fn check<I: Integrator>(name: &str, mut integrator: I) {
        let g = |t: f64, _: State| t * (0.5 - t);
        let mut sys = timed(&[event(g, Direction::Either, Action::Continue)]);
        let (events, out) = events_of(&mut integrator, &mut sys, [0.0, 0.0], 1.0);
        assert_eq!(out.t, 1.0, "{name}");
        let times: Vec<f64> = events.iter().map(|e| e.t).collect();
        assert_eq!(times.len(), 1, "{name}: {times:?}");
        assert!(
            times[0] >= 0.5 && times[0] - 0.5 <= 1e-12,
            "{name}: {times:?}"
        );
    }
    check("RK4", rk4(1.0));
    let one_step = Dopri5Options {
        initial_step: Some(1.0),
        ..Default::default()
    };
    check("DOPRI5", Dopri5::new(one_step).unwrap());
}

/// The event that fired takes its starting sign max(tolerance, 10⁻⁶·h) into the next step
/// (h = 0.125 s here: 1.25·10⁻⁷ s), so a second crossing of the same function 5·10⁻⁷ s
/// after the first, in that next step, is found. g = (t − a)(t − b) with a and b either
/// side of the step end 1.125 s (two crossings inside one step would cancel in the sign
/// test).
#[test]
fn a_second_crossing_just_after_an_event_is_found() {
    const A: f64 = 1.125 - 2e-7;
    const B: f64 = 1.125 + 3e-7;
    let g = |t: f64, _: State| (t - A) * (t - B);
    let mut sys = timed(&[event(g, Direction::Either, Action::Continue)]);
    let options = Rk4Options {
        step: 0.125,
        ..Default::default()
    };
    let mut integrator = Rk4::new(options).unwrap();
    assert_eq!(*integrator.options(), options);
    let (events, out) = events_of(&mut integrator, &mut sys, [0.0, 0.0], 2.0);
    let times: Vec<f64> = events.iter().map(|e| e.t).collect();
    assert_eq!(times.len(), 2, "{times:?}");
    assert_eq!(out.stats.events, 2);
    // Every step reported is counted as accepted, the two cut at the events included.
    let (steps, _) = steps_of(&mut integrator, &mut sys, [0.0, 0.0], 2.0);
    assert_eq!(out.stats.accepted, steps.len());
    let cut = steps.iter().filter(|s| times.contains(&s.t1())).count();
    assert_eq!(cut, 2, "{steps:?}");
    for (t, ex) in times.iter().zip([A, B]) {
        assert!(*t >= ex && t - ex <= 1e-12, "{t} vs {ex}");
    }
}

/// Of several events crossing in one step the earliest wins, whatever their indices and
/// directions: here the later index (falling, from above) crosses first; and events
/// located at the same time go to the lower index. Both functions cross inside one RK4
/// step of 1 s.
#[test]
fn the_earliest_event_wins_and_a_tie_goes_to_the_lower_index() {
    let rising = event(|t, _| t - 0.6, Direction::Rising, Action::Stop);
    let falling = event(|t, _| 0.55 - t, Direction::Falling, Action::Stop);
    let (_, out) = events_of(
        &mut rk4(1.0),
        &mut timed(&[rising, falling]),
        [0.0, 0.0],
        1.0,
    );
    assert_eq!(out.termination, Termination::Event { index: 1 });
    assert!(out.t >= 0.55 && out.t - 0.55 <= 1e-12, "{}", out.t);
    // Two functions exactly 0 at the same step end (0.5 s, a binary fraction of the
    // 0.25 s steps): both located there, the lower index reported.
    let at_half = event(|t, _| t - 0.5, Direction::Rising, Action::Stop);
    let twice = event(|t, _| 2.0 * (t - 0.5), Direction::Rising, Action::Stop);
    let (_, out) = events_of(
        &mut rk4(0.25),
        &mut timed(&[at_half, twice]),
        [0.0, 0.0],
        1.0,
    );
    assert_eq!(
        (out.t, out.termination),
        (0.5, Termination::Event { index: 0 })
    );
    let (_, out) = events_of(
        &mut rk4(0.25),
        &mut timed(&[twice, at_half]),
        [0.0, 0.0],
        1.0,
    );
    assert_eq!(
        (out.t, out.termination),
        (0.5, Termination::Event { index: 0 })
    );
}

/// A later event that has not crossed yet at the earliest one's time costs one evaluation
/// of the event functions there and no search: the same run with it costs exactly one
/// evaluation more than without it.
#[test]
fn an_event_after_the_earliest_costs_one_evaluation() {
    let first = event(|t, _| t - 0.3, Direction::Either, Action::Stop);
    let later = event(|t, _| t - 0.8, Direction::Either, Action::Stop);
    let (_, alone) = events_of(&mut rk4(1.0), &mut timed(&[first]), [0.0, 0.0], 1.0);
    let (_, both) = events_of(&mut rk4(1.0), &mut timed(&[first, later]), [0.0, 0.0], 1.0);
    assert_eq!(alone.termination, Termination::Event { index: 0 });
    assert_eq!((both.t, both.termination), (alone.t, alone.termination));
    assert_eq!(
        both.stats.event_evaluations,
        alone.stats.event_evaluations + 1,
        "{:?} vs {:?}",
        both.stats,
        alone.stats
    );
}

/// After a reset every event function takes its sign at the mapped state: a map that
/// moves θ across another function's zero does not fire it. θ stays 0 (y′ = 0) until
/// the reset at t = 0.3 s moves it to 1, across g₁ = θ − 0.5, which is then positive for
/// the rest of the run.
#[test]
fn a_reset_across_another_events_zero_does_not_fire_it() {
    fn check<I: Integrator>(name: &str, mut integrator: I) {
        let reset = event(|t, _| t - 0.3, Direction::Rising, Action::ShiftTheta(1.0));
        let level = event(|_, y| y[0] - 0.5, Direction::Either, Action::Continue);
        let (events, out) = events_of(
            &mut integrator,
            &mut timed(&[reset, level]),
            [0.0, 0.0],
            1.0,
        );
        let fired: Vec<(usize, f64)> = events.iter().map(|e| (e.index, e.t)).collect();
        assert_eq!(fired.len(), 1, "{name}: {fired:?}");
        assert_eq!(fired[0].0, 0, "{name}");
        assert!((fired[0].1 - 0.3).abs() <= 1e-12, "{name}: {fired:?}");
        assert_eq!(out.y, [1.0, 0.0], "{name}");
    }
    check("RK4", rk4(0.25));
    check("DOPRI5", dopri_tight());
}

/// y′ = (0, −y₂) from y₂ = 10³⁰⁶ over 50 s in one first step (h = 50 s, where DOPRI5's
/// stage states grow like hᵏ·y₂ and overflow while every derivative of a finite state is
/// finite): the overflowing attempt is a rejected step, the step shrinks, and the run ends
/// on the exact 10³⁰⁶·e^(−t). Each DOPRI5 attempt costs 6 evaluations once it is complete
/// (one more for the first stage at t₀); an attempt abandoned at a stage that overflowed
/// costs fewer, and counts as rejected.
#[test]
fn an_overflowing_stage_is_a_rejected_step_and_the_step_shrinks() {
    struct Decay;
    impl linkdyn::integrate::OdeSystem for Decay {
        fn derivative(&mut self, _t: f64, y: State) -> linkdyn::Result<State> {
            Ok([0.0, -y[1]])
        }
    }
    let mut dopri = Dopri5::new(Dopri5Options {
        initial_step: Some(1e3),
        max_steps: 10_000,
        ..Default::default()
    })
    .unwrap();
    let t_end = 50.0;
    let out = dopri
        .integrate(&mut Decay, 0.0, [0.0, 1e306], t_end, |_| {})
        .unwrap();
    let s = out.stats;
    assert!(s.rejected >= 1, "{s:?}");
    assert!(
        s.derivative_evaluations < 1 + 6 * (s.accepted + s.rejected),
        "an attempt stopped at an overflowing stage and was counted: {s:?}"
    );
    let exact = 1e306 * (-t_end).exp();
    assert_eq!(out.t, t_end);
    assert!(
        ((out.y[1] - exact) / exact).abs() < 1e-6,
        "{:e} vs {exact:e}",
        out.y[1]
    );
}

/// The location is a secant method with Illinois' halving, not a bisection: on a linear
/// event function the first secant point is the root, and one more evaluation half a
/// tolerance beside it closes the bracket; on a quadratic with a simple root it converges
/// superlinearly, in fewer than half the 40 halvings that take 1 s to 10⁻¹² s.
/// (Besides the located ones, a run that stops in its first step evaluates the event
/// functions twice: at t₀ and at the step end.)
#[test]
fn a_crossing_is_located_in_a_few_secant_steps() {
    let cost = |g: fn(f64, State) -> f64, root: f64| {
        let mut sys = timed(&[event(g, Direction::Either, Action::Stop)]);
        let (_, out) = events_of(&mut rk4(1.0), &mut sys, [0.0, 0.0], 1.0);
        assert!(
            out.t >= root && out.t - root <= 1e-12,
            "{} vs {root}",
            out.t
        );
        out.stats.event_evaluations - 2
    };
    let linear = cost(|t, _| t - 0.3, 0.3);
    assert!(linear <= 2, "{linear} evaluations on a line");
    let quadratic = cost(|t, _| t * t - 0.3, 0.3f64.sqrt());
    eprintln!("located in {linear} (linear) and {quadratic} (quadratic) evaluations");
    assert!(quadratic < 20, "{quadratic} evaluations on a quadratic");
}

/// RK4 on a quadrature θ′ = cos t is Simpson's rule on each step (its middle stages sit at
/// t + h/2): over [0, 1 s] with h = 0.1 s the error of θ(1) = sin 1 is within Simpson's
/// bound span·h⁴/2880·max|cos⁗| = 3.5·10⁻⁹ rad. A span 10⁻¹¹ s longer than ten steps ends
/// in ten (a remainder within 10⁻⁹·h of the end is no step of its own).
#[test]
fn rk4_stages_sit_at_the_step_middle_and_a_sliver_is_no_step() {
    struct Quadrature;
    impl linkdyn::integrate::OdeSystem for Quadrature {
        fn derivative(&mut self, t: f64, _y: State) -> linkdyn::Result<State> {
            Ok([t.cos(), 0.0])
        }
    }
    let h: f64 = 0.1;
    let bound = 1.0 * h.powi(4) / 2880.0;
    let out = rk4(h)
        .integrate(&mut Quadrature, 0.0, [0.0, 0.0], 1.0, |_| {})
        .unwrap();
    let err = (out.y[0] - 1.0f64.sin()).abs();
    assert!(err <= bound, "{err:e} > {bound:e}");
    let t_end = 1.0 + 1e-11;
    let (steps, out) = steps_of(&mut rk4(h), &mut Quadrature, [0.0, 0.0], t_end);
    assert_eq!(out.t, t_end);
    assert_eq!(steps.len(), 10);
    assert_eq!(out.stats.accepted, 10);
}
