//! The walk on tables against the exact walk of the wooden horse carriage.
#![cfg(feature = "quadruped")]

use linkdyn::eom::TableOptions;
use linkdyn::quadruped::{
    CrankArrangement, LegDimensions, Machine, MassAssumptions, Walk, WalkOptions, WalkTables,
};
use linkdyn::{Error, Linkage};
use std::f64::consts::TAU;
use std::sync::OnceLock;

/// Intervals per crank turn that bring the 10 s walk within 1e-8 rad (see docs/performance.md
/// for coarser tables).
const INTERVALS: usize = 16_384;

fn machine() -> Machine {
    Machine::new(
        LegDimensions::design_n(),
        CrankArrangement::A,
        MassAssumptions::default(),
    )
    .unwrap()
}

/// The tables for the default drive, gravity and slope, built once for all tests here.
fn tables(m: &Machine) -> &'static WalkTables {
    static TABLES: OnceLock<WalkTables> = OnceLock::new();
    TABLES.get_or_init(|| {
        let t = WalkTables::new(
            m,
            &WalkOptions::default(),
            &TableOptions {
                intervals: INTERVALS,
                ..Default::default()
            },
        )
        .unwrap();
        eprintln!("{t:?}");
        t
    })
}

/// Largest |Δθ| over the samples (rad) and |Δt| over the switches (s); panics if the
/// support sequences differ.
fn compare(exact: &Walk, tab: &linkdyn::quadruped::TabulatedWalk) -> (f64, f64) {
    assert_eq!(exact.samples.len(), tab.samples.len());
    assert_eq!(exact.switches.len(), tab.switches.len(), "touch-down count");
    let mut dtheta = 0.0f64;
    for (a, b) in exact.samples.iter().zip(&tab.samples) {
        assert_eq!((a.t, a.support), (b.t, b.support));
        dtheta = dtheta.max((a.theta - b.theta).abs());
    }
    let mut dt = 0.0f64;
    for (a, b) in exact.switches.iter().zip(&tab.switches) {
        assert_eq!((a.from, a.to), (b.from, b.to));
        dt = dt.max((a.t - b.t).abs());
        let close = |x: f64, y: f64, scale: f64, what: &str| {
            assert!(
                (x - y).abs() <= 1e-7 * scale,
                "{what} at t = {}: {x} vs {y}",
                a.t
            );
        };
        close(a.omega.1, b.omega.1, a.omega.0.abs(), "crank rate after");
        close(
            a.energy_lost,
            b.energy_lost,
            a.energy_lost.abs(),
            "energy lost",
        );
        close(
            a.frame_speed.0,
            b.frame_speed.0,
            a.frame_speed.0.abs(),
            "carriage speed before",
        );
        close(
            a.frame_speed.1,
            b.frame_speed.1,
            a.frame_speed.0.abs(),
            "carriage speed after",
        );
        close(
            a.skid_speed,
            b.skid_speed,
            a.frame_speed.0.abs(),
            "skid speed",
        );
        close(a.foot_x, b.foot_x, 1.0, "foot x (m)");
    }
    (dtheta, dt)
}

#[test]
fn support_eom_depends_on_neither_foot_position_nor_wheel_angle_and_repeats_every_turn() {
    let m = machine();
    let options = WalkOptions {
        slope: 0.05,
        ..Default::default()
    };
    for s in linkdyn::quadruped::Leg::ALL {
        for theta in [0.0, -1.1, -2.5, -4.0, 2.0] {
            let here = m
                .eom(m.linkage(s, theta, 0.0, 0.0).unwrap().linkage, &options)
                .unwrap();
            let there = m
                .eom(m.linkage(s, theta, 0.37, 1.3).unwrap().linkage, &options)
                .unwrap();
            let a = here
                .terms(0.0, theta, -30.0, &mut here.linkage().configuration())
                .unwrap();
            let b = there
                .terms(0.0, theta, -30.0, &mut there.linkage().configuration())
                .unwrap();
            let mut cfg = here.linkage().configuration();
            here.linkage().solve(theta, &mut cfg).unwrap();
            let c = here.terms(0.0, theta - TAU, -30.0, &mut cfg).unwrap();
            for (x, y, z, what) in [
                (a.inertia, b.inertia, c.inertia, "I"),
                (a.centripetal, b.centripetal, c.centripetal, "C"),
                (a.moment, b.moment, c.moment, "M"),
            ] {
                let scale = a.inertia.abs().max(x.abs());
                assert!(
                    (x - y).abs() <= 1e-11 * scale,
                    "{s:?} θ {theta}: {what} {x} vs {y} elsewhere"
                );
                assert!(
                    (x - z).abs() <= 1e-11 * scale,
                    "{s:?} θ {theta}: {what} {x} vs {z} a turn on"
                );
            }
        }
    }
}

#[test]
fn walk_on_tables_follows_the_exact_walk_within_1e_8_rad_over_10_s() {
    let m = machine();
    let options = WalkOptions {
        duration: 10.0,
        ..Default::default()
    };
    let exact = m.walk(&options).unwrap();
    let tables = tables(&m);
    let e = tables.errors();
    assert!(e.foot_height < 1e-13 && e.cross_inertia < 1e-12, "{e:?}");
    for k in e.eom {
        // At 16 384 intervals C = ½ I′ carries the round-off of I/Δθ (≈ 1e-10), not O(Δθ³).
        assert!(k.max() < 1e-9, "{k:?}");
    }
    let tab = tables.walk(&options).unwrap();
    let (dtheta, dt) = compare(&exact, &tab);
    eprintln!(
        "10 s, {} touch-downs, {} vs {} steps: max |Δθ| {dtheta:e} rad, max |Δt_switch| {dt:e} s",
        exact.switches.len(),
        exact.steps,
        tab.steps
    );
    assert!(exact.switches.len() > 100, "the machine hardly walked");
    assert!(dtheta <= 1e-8, "θ differs by {dtheta:e} rad");
    assert!(dt <= 1e-9, "switch times differ by {dt:e} s");
}

#[test]
fn one_build_serves_a_torque_sweep() {
    let m = machine();
    let tables = tables(&m);
    for torque in [0.003, 0.006] {
        let options = WalkOptions {
            torque,
            duration: 3.0,
            omega0: -5.0,
            ..Default::default()
        };
        let (dtheta, dt) = compare(&m.walk(&options).unwrap(), &tables.walk(&options).unwrap());
        eprintln!("torque {torque}: max |Δθ| {dtheta:e} rad, max |Δt_switch| {dt:e} s");
        assert!(dtheta <= 1e-8 && dt <= 1e-9);
    }
}

#[test]
fn tables_refuse_a_walk_they_were_not_built_for() {
    let m = machine();
    let none = TableOptions {
        intervals: 0,
        ..Default::default()
    };
    assert!(WalkTables::new(&m, &WalkOptions::default(), &none).is_err());
    for bad in [
        WalkOptions {
            torque: f64::NAN,
            ..Default::default()
        },
        WalkOptions {
            gravity: -1.0,
            ..Default::default()
        },
    ] {
        assert!(
            WalkTables::new(&m, &bad, &TableOptions::default()).is_err(),
            "{bad:?}"
        );
    }
    let t = WalkTables::new(
        &m,
        &WalkOptions::default(),
        &TableOptions {
            intervals: 64,
            ..Default::default()
        },
    )
    .unwrap();
    for options in [
        WalkOptions {
            slope: 0.01,
            ..Default::default()
        },
        WalkOptions {
            gravity: 9.8,
            ..Default::default()
        },
        WalkOptions {
            drive: linkdyn::quadruped::Drive::WheelShaft,
            ..Default::default()
        },
        WalkOptions {
            output_interval: 0.0,
            ..Default::default()
        },
        WalkOptions {
            omega0: f64::NAN,
            ..Default::default()
        },
        WalkOptions {
            duration: f64::INFINITY,
            ..Default::default()
        },
    ] {
        assert!(
            matches!(t.walk(&options), Err(Error::InvalidParameter { .. })),
            "{options:?}"
        );
    }
}

#[test]
fn tables_can_be_shared_across_threads() {
    fn shared<T: Send + Sync>() {}
    shared::<WalkTables>();
    shared::<linkdyn::eom::TabulatedEom>();
    // Two walks of a torque sweep on two threads from one build.
    let m = machine();
    let t = tables(&m);
    let walks: Vec<_> = std::thread::scope(|s| {
        [0.004, 0.005]
            .map(|torque| {
                s.spawn(move || {
                    t.walk(&WalkOptions {
                        torque,
                        duration: 1.0,
                        ..Default::default()
                    })
                    .unwrap()
                })
            })
            .map(|h| h.join().unwrap())
            .to_vec()
    });
    assert!(walks[1].samples.last().unwrap().theta < walks[0].samples.last().unwrap().theta);
}

/// Type C lands both front feet together: the tables see the same unilateral double
/// landing as the exact walk (the old support foot would be driven into the ground), bring
/// the machine to rest with the same loss of all kinetic energy, and stall at the same
/// instant, instead of walking on with a foot pulled through the ground.
#[test]
fn type_c_stalls_on_tables_as_on_the_exact_path() {
    let m = Machine::new(
        LegDimensions::design_n(),
        CrankArrangement::C,
        MassAssumptions::default(),
    )
    .unwrap();
    let options = WalkOptions::default();
    let exact = m.walk(&options).unwrap();
    let t_exact = exact.stalled.expect("type C stalls on the exact path");
    let tables = WalkTables::new(
        &m,
        &options,
        &TableOptions {
            intervals: 4096,
            ..Default::default()
        },
    )
    .unwrap();
    let tab = tables.walk(&options).unwrap();
    let t_tab = tab.stalled.expect("type C stalls on the tables too");
    eprintln!("type C stalls at {t_exact} s (exact), {t_tab} s (tables)");
    assert!((t_tab - t_exact).abs() < 1e-9, "{t_tab} vs {t_exact}");
    assert_eq!(exact.switches.len(), tab.switches.len());
    for (a, b) in exact.switches.iter().zip(&tab.switches) {
        assert_eq!((a.from, a.to), (b.from, b.to), "at t = {}", a.t);
    }
    let last = tab.switches.last().unwrap();
    assert_eq!(last.omega.1, 0.0);
    let kinetic_before =
        0.5 * tables.eom(last.from).inertia(last.theta).unwrap().0 * last.omega.0.powi(2);
    assert!((last.energy_lost - kinetic_before).abs() <= 1e-12 * kinetic_before);
    assert!(tab.samples.last().unwrap().t <= t_tab + 1e-12);
    // Arrangement A never lands two feet together.
    assert_eq!(tables_a_stall(), None);
}

fn tables_a_stall() -> Option<f64> {
    let m = machine();
    tables(&m)
        .walk(&WalkOptions {
            duration: 2.0,
            ..Default::default()
        })
        .unwrap()
        .stalled
}
