#![cfg(feature = "quadruped")]
//! Long runs of the walking machine (issue 6 item 7): 60 s of design N, streamed, keep the
//! support linkage closed to round-off and the energy balance closed relative to the drive
//! work; a rebuilt machine walks bit-identically.
//!
//! The 60 s run uses rtol = 1e-10, not the default 1e-9: at the default the balance error
//! grows with time to 2.6e-7 of the drive work (1.9e-6 J of 7.17 J), past the issue's
//! 1e-7; at 1e-10 it stays at 1.2e-9 J (see docs/robustness.md).

use linkdyn::quadruped::*;

fn design_n() -> Machine {
    Machine::new(
        LegDimensions::design_n(),
        CrankArrangement::A,
        MassAssumptions::default(),
    )
    .unwrap()
}

/// Every number of every record, as bits, folded into one 64-bit FNV-1a hash.
fn fingerprint(m: &Machine, options: &WalkOptions) -> (u64, WalkSummary) {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut mix = |x: f64| {
        h ^= x.to_bits();
        h = h.wrapping_mul(0x0100_0000_01b3);
    };
    let summary = m
        .walk_with(options, |r| match r {
            WalkRecord::Sample(s) => {
                for v in [
                    s.t,
                    s.theta,
                    s.omega,
                    s.alpha,
                    s.crank_axis.x,
                    s.crank_axis.y,
                    s.carriage_velocity.x,
                    s.pitch,
                    s.foot_force.x,
                    s.foot_force.y,
                    s.wheel_force.y,
                    s.kinetic,
                    s.potential,
                    s.drive_work,
                ] {
                    mix(v);
                }
                mix(s.support.index() as f64);
            }
            WalkRecord::Switch(s) => {
                for v in [s.t, s.theta, s.omega.0, s.omega.1, s.energy_lost, s.foot_x] {
                    mix(v);
                }
            }
            _ => unreachable!("no other record kinds yet"),
        })
        .unwrap();
    (h, summary)
}

#[test]
fn sixty_seconds_of_walking_keep_the_loop_closed_and_the_energy_balanced() {
    let m = design_n();
    let options = WalkOptions {
        duration: 60.0,
        rtol: 1e-10,
        ..Default::default()
    };
    let (mut n, mut last, mut max_x) = (0usize, None, 0.0f64);
    let summary = m
        .walk_with(&options, |r| {
            if let WalkRecord::Sample(s) = r {
                n += 1;
                max_x = max_x.max(s.crank_axis.x.abs());
                last = Some(*s);
            }
        })
        .unwrap();
    let last = last.unwrap();
    assert_eq!((n, summary.samples), (60_001, 60_001));
    assert_eq!(last.t, 60.0);
    // It really walked: 31 m forward (+x), many support changes, work done by the drive.
    assert!(summary.switches > 200, "{} switches", summary.switches);
    assert!(summary.drive_work > 0.0, "{}", summary.drive_work);
    assert!(max_x > 1.0, "carriage travelled {max_x} m");
    assert!(
        summary.loop_residual <= 1e-12,
        "loop residual {:e} m",
        summary.loop_residual
    );
    let relative = summary.relative_balance_error();
    assert!(
        relative <= 1e-7,
        "energy balance {:e} J of {:e} J drive work",
        summary.energy_balance_error,
        summary.drive_work
    );
    println!(
        "60 s walk (rtol 1e-10): {} steps, {} switches, carriage {max_x:.3} m, loop residual ≤ {:.1e} m, \
         balance {relative:.1e} relative ({:.2e} J of {:.3e} J drive work)",
        summary.steps,
        summary.switches,
        summary.loop_residual,
        summary.energy_balance_error,
        summary.drive_work
    );
}

#[test]
fn a_rebuilt_machine_walks_bit_identically() {
    let options = WalkOptions {
        duration: 10.0,
        ..Default::default()
    };
    let (a, sa) = fingerprint(&design_n(), &options);
    let (b, sb) = fingerprint(&design_n(), &options);
    assert_eq!(a, b);
    assert_eq!(sa, sb);
    assert!(sa.samples == 10_001 && sa.switches > 10);
}

#[test]
fn walk_stores_exactly_what_walk_with_hands_over() {
    let m = design_n();
    let options = WalkOptions {
        duration: 3.0,
        ..Default::default()
    };
    let walk = m.walk(&options).unwrap();
    let (mut samples, mut switches) = (Vec::new(), Vec::new());
    let summary = m
        .walk_with(&options, |r| match r {
            WalkRecord::Sample(s) => samples.push(*s),
            WalkRecord::Switch(s) => switches.push(*s),
            _ => {}
        })
        .unwrap();
    assert_eq!(walk.samples, samples);
    assert_eq!(walk.switches, switches);
    assert_eq!(walk.energy_balance_error, summary.energy_balance_error);
    assert_eq!(walk.loop_residual, summary.loop_residual);
    assert_eq!(walk.steps, summary.steps);
    assert_eq!(walk.samples.last().unwrap().drive_work, summary.drive_work);
}

#[test]
fn records_come_in_time_order_with_each_switch_before_the_samples_of_its_support() {
    let m = design_n();
    let options = WalkOptions {
        duration: 3.0,
        ..Default::default()
    };
    let (mut t_prev, mut support, mut switches) = (f64::NEG_INFINITY, None, 0);
    m.walk_with(&options, |r| match r {
        WalkRecord::Sample(s) => {
            assert!(s.t > t_prev, "{} after {t_prev}", s.t);
            t_prev = s.t;
            if let Some(l) = support {
                assert_eq!(s.support, l, "sample at {} on the wrong foot", s.t);
            }
            support = Some(s.support);
        }
        WalkRecord::Switch(w) => {
            assert!(w.t >= t_prev);
            if let Some(l) = support {
                assert_eq!(w.from, l);
            }
            support = Some(w.to);
            switches += 1;
        }
        _ => {}
    })
    .unwrap();
    assert!(switches > 5);
}

#[test]
fn a_walk_past_its_step_budget_stops_with_the_state_and_keeps_its_samples() {
    let m = design_n();
    let options = WalkOptions {
        duration: 10.0,
        max_steps: 2_000,
        ..Default::default()
    };
    let mut last_t = None;
    let r = m.walk_with(&options, |r| {
        if let WalkRecord::Sample(s) = r {
            last_t = Some(s.t);
        }
    });
    match r {
        Err(linkdyn::Error::TooManySteps {
            t,
            steps,
            theta,
            omega,
        }) => {
            assert_eq!(steps, 2_000);
            assert!(t > 1.0 && t < 10.0, "t = {t}");
            assert!(theta.is_finite() && omega.is_finite());
            let last = last_t.expect("samples before the stop were handed over");
            assert!(
                last <= t && last > t - 0.01,
                "last sample {last} s, stop {t} s"
            );
        }
        other => panic!("{other:?}"),
    }
    // The default budget walks the same 10 s through.
    let full = m
        .walk_with(
            &WalkOptions {
                duration: 10.0,
                ..Default::default()
            },
            |_| {},
        )
        .unwrap();
    assert!(full.steps > 2_000);
}
