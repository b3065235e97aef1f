//! The tabulated equation of motion against the exact one: interpolation error within the
//! reported bound, C = ½ I′ for the table itself, energy kept by an unforced tabulated run,
//! factor loads evaluated at run time, and typed errors for what cannot be tabulated.

mod common;

use common::{dopri_steps, four_bar_masses, tight};
use linkdyn::eom::{Extent, TableOptions, TabulatedEom};
use linkdyn::BodyId;
use linkdyn::{
    Assembly, Error, FourBar, GeneralisedEom, Gravity, Linkage, Load, LoadContext, SpringDamper,
    Torque, TorqueLaw, TorsionSpringDamper, Vec2,
};
use std::f64::consts::TAU;
use std::sync::Arc;

/// A crank-rocker four-bar (the crank turns fully) with gravity and an undamped spring from
/// the coupler to the ground.
fn four_bar(damping: f64) -> GeneralisedEom<FourBar> {
    let (r2, r3, r4) = (0.03, 0.09, 0.07);
    let fb = FourBar::new(0.10, r2, r3, r4, Assembly::Open).unwrap();
    let spring = SpringDamper::new(
        (2, Vec2::new(0.05, 0.01)),
        (0, Vec2::new(0.02, 0.09)),
        40.0,
        0.03,
        damping,
    )
    .unwrap();
    GeneralisedEom::new(fb, four_bar_masses(r2, r3, r4))
        .unwrap()
        .with_load(Gravity::down(9.81).unwrap())
        .unwrap()
        .with_load(spring)
        .unwrap()
}

fn periodic(intervals: usize) -> TableOptions {
    TableOptions {
        intervals,
        extent: Extent::Periodic,
        ..Default::default()
    }
}

/// Points that fall anywhere inside the intervals (not on the check points).
fn probes(n: usize) -> impl Iterator<Item = f64> {
    (0..n).map(move |k| TAU * ((k as f64 + 0.5) / n as f64 + 0.013 * (k as f64 * 1.618).sin()))
}

/// Largest errors of I, C and the (conservative) moment of the table over `probes`,
/// relative to the largest exact values.
fn probed_errors(eom: &GeneralisedEom<FourBar>, table: &TabulatedEom) -> [f64; 3] {
    let mut cfg = eom.linkage().configuration();
    let (mut err, mut scale) = ([0.0f64; 3], [0.0f64; 3]);
    for theta in probes(2000) {
        let exact = eom.terms(0.0, theta, 0.0, &mut cfg).unwrap();
        let tab = table.terms(eom.loads(), 0.0, theta, 0.0).unwrap();
        for (i, (a, b)) in [
            (exact.inertia, tab.inertia),
            (exact.centripetal, tab.centripetal),
            (exact.moment, tab.moment),
        ]
        .into_iter()
        .enumerate()
        {
            err[i] = err[i].max((a - b).abs());
            scale[i] = scale[i].max(a.abs());
        }
    }
    [err[0] / scale[0], err[1] / scale[1], err[2] / scale[2]]
}

#[test]
fn four_bar_table_error_anywhere_is_within_the_reported_bound() {
    let eom = four_bar(0.0);
    let mut previous: Option<[f64; 3]> = None;
    for n in [64, 128] {
        let table = TabulatedEom::new(&eom, 0.0, TAU, &periodic(n)).unwrap();
        let r = table.errors();
        let probed = probed_errors(&eom, &table);
        eprintln!("{n} intervals: reported {r:?}, probed {probed:?}");
        // The reported figures are maxima at the points where cubic Hermite errors peak;
        // elsewhere the error is smaller, up to the variation of f'''' across an interval.
        for (p, bound) in probed.iter().zip([r.inertia, r.centripetal, r.moment]) {
            assert!(*p <= 1.2 * bound, "probed {p:e} above reported {bound:e}");
            assert!(bound < 1e-3, "{n} intervals: error {bound:e}");
        }
        if let Some(prev) = previous {
            // Fourth order in the values, third in the slopes.
            let order = |a: f64, b: f64| (a / b).log2();
            assert!(
                order(prev[0], r.inertia) > 3.5,
                "I order {}",
                order(prev[0], r.inertia)
            );
            assert!(order(prev[1], r.centripetal) > 2.5);
            assert!(order(prev[2], r.moment) > 2.5);
        }
        previous = Some([r.inertia, r.centripetal, r.moment]);
    }
}

#[test]
fn tabulated_centripetal_is_half_the_derivative_of_tabulated_inertia() {
    let eom = four_bar(0.0);
    // Coarse on purpose: the exact C is far from the table's, the table's own identity is not.
    let table = TabulatedEom::new(&eom, 0.0, TAU, &periodic(12)).unwrap();
    let mut cfg = eom.linkage().configuration();
    let (mut own, mut exact, mut scale) = (0.0f64, 0.0f64, 0.0f64);
    let d = 1e-6;
    for theta in probes(300) {
        let fd =
            (table.inertia(theta + d).unwrap().0 - table.inertia(theta - d).unwrap().0) / (4.0 * d);
        let (_, c) = table.inertia(theta).unwrap();
        let c_exact = eom.terms(0.0, theta, 0.0, &mut cfg).unwrap().centripetal;
        own = own.max((c - fd).abs());
        exact = exact.max((c_exact - fd).abs());
        scale = scale.max(c_exact.abs());
    }
    eprintln!(
        "|C_table − ½I′_table| {:e}, |C_exact − ½I′_table| {:e} (of max C)",
        own / scale,
        exact / scale
    );
    assert!(
        own < 1e-8 * scale,
        "table C is not ½ dI/dθ of the table: {:e}",
        own / scale
    );
    assert!(
        exact > 1e3 * own,
        "the table is too fine for this test to tell"
    );
}

#[test]
fn unforced_tabulated_run_keeps_the_tabulated_energy() {
    let eom = four_bar(0.0);
    let table = TabulatedEom::new(&eom, 0.0, TAU, &periodic(16)).unwrap();
    assert!(table.errors().max() > 1e-6, "coarse table expected");
    let mut sys = table.system(eom.loads()).unwrap();
    let energy = |y: [f64; 2]| {
        let (i, _) = table.inertia(y[0]).unwrap();
        (0.5 * i * y[1] * y[1], table.potential_energy(y[0]).unwrap())
    };
    for y0 in [[0.3, 12.0], [1.0, 2.0]] {
        let steps = dopri_steps(&mut sys, tight(), y0, 10.0);
        let (t0, v0) = energy(y0);
        let mut cfg = eom.linkage().configuration();
        let mut exact_energy = |y: [f64; 2]| {
            eom.linkage().solve(y[0], &mut cfg).unwrap();
            eom.kinetic_energy(y[1], &cfg) + eom.potential_energy(&cfg)
        };
        let e0 = exact_energy(y0);
        let (mut drift, mut exact_drift, mut t_max, mut t_min) =
            (0.0f64, 0.0f64, 0.0f64, f64::INFINITY);
        for (_, y) in &steps {
            let (t, v) = energy(*y);
            drift = drift.max((t + v - t0 - v0).abs());
            exact_drift = exact_drift.max((exact_energy(*y) - e0).abs());
            t_max = t_max.max(t);
            t_min = t_min.min(t);
        }
        eprintln!(
            "from {y0:?}: tabulated energy drift {:e}, exact energy along it {:e} of max T, T swing {:.3}",
            drift / t_max,
            exact_drift / t_max,
            (t_max - t_min) / t_max
        );
        assert!(
            (t_max - t_min) / t_max > 0.1,
            "gravity and spring hardly act"
        );
        // The integrator's share at rtol 1e-12 over 10 s across the table's knots (it is C¹).
        assert!(
            drift < 1e-8 * t_max,
            "tabulated energy drifts {:e}",
            drift / t_max
        );
        assert!(
            exact_drift > 1e3 * drift,
            "the table is too fine for this test to tell"
        );
    }
}

#[test]
fn damper_and_torque_laws_are_evaluated_at_run_time_on_tabulated_factors() {
    let motor = TorqueLaw::MotorLine {
        stall_torque: 0.2,
        no_load_speed: 40.0,
    };
    let custom = TorqueLaw::Custom(Arc::new(|t: f64, theta: f64, omega: f64| {
        0.01 * (3.0 * t).sin() + 0.002 * theta.cos() - 1e-4 * omega
    }));
    let eom = four_bar(0.3)
        .with_load(Torque::new(1, 0, motor).unwrap())
        .unwrap()
        .with_load(Torque::new(3, 2, custom).unwrap())
        .unwrap()
        .with_load(TorsionSpringDamper {
            a: BodyId::new(2),
            b: BodyId::new(3),
            stiffness: 0.5,
            rest_angle: 0.2,
            damping: 0.01,
        })
        .unwrap();
    let options = TableOptions {
        tolerance: Some(1e-7),
        ..periodic(256)
    };
    let table = TabulatedEom::new(&eom, 0.0, TAU, &options).unwrap();
    let bound = table.errors().max();
    assert!(bound <= 1e-7, "{:?}", table.errors());
    let mut cfg = eom.linkage().configuration();
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for (k, theta) in probes(500).enumerate() {
        let (t, omega) = (0.01 * k as f64, 20.0 * (k as f64 * 0.37).sin());
        let exact = eom.terms(t, theta, omega, &mut cfg).unwrap();
        let tab = table.terms(eom.loads(), t, theta, omega).unwrap();
        worst = worst.max((tab.moment - exact.moment).abs());
        scale = scale.max(exact.moment.abs());
    }
    let worst = worst / scale;
    eprintln!("moment error with dampers and torque laws: {worst:e}, table bound {bound:e}");
    assert!(worst < 10.0 * bound);
}

#[derive(Debug)]
struct Opaque;
impl Load for Opaque {
    fn generalised(&self, ctx: &LoadContext<'_>) -> f64 {
        ctx.theta.sin()
    }
    fn name(&self) -> String {
        "opaque".into()
    }
}

#[test]
fn load_without_tabulation_is_refused_by_name() {
    let eom = four_bar(0.0).with_load(Opaque).unwrap();
    match TabulatedEom::new(&eom, 0.0, 1.0, &TableOptions::default()) {
        Err(Error::LoadNotTabulated { index, name }) => {
            assert_eq!((index, name.as_str()), (2, "opaque"));
        }
        other => panic!("expected LoadNotTabulated, got {other:?}"),
    }
}

#[test]
fn outside_a_bounded_table_is_an_error_not_a_nan() {
    let eom = four_bar(0.0);
    let table = TabulatedEom::new(&eom, 0.0, 1.0, &TableOptions::default()).unwrap();
    for theta in [1.5, -0.1, f64::NAN, f64::INFINITY] {
        assert!(
            matches!(
                table.terms(eom.loads(), 0.0, theta, 1.0),
                Err(Error::OutsideTable { .. })
            ),
            "θ = {theta}"
        );
    }
    let periodic = TabulatedEom::new(&eom, 0.0, TAU, &periodic(64)).unwrap();
    let a = periodic.terms(eom.loads(), 0.0, 0.7, 1.0).unwrap();
    let b = periodic
        .terms(eom.loads(), 0.0, 0.7 - 3.0 * TAU, 1.0)
        .unwrap();
    assert!((a.acceleration - b.acceleration).abs() < 1e-9 * a.acceleration.abs());
    assert!(matches!(
        periodic.terms(eom.loads(), 0.0, f64::NAN, 1.0),
        Err(Error::OutsideTable { .. })
    ));
}

#[test]
fn a_four_bar_that_does_not_turn_fully_is_not_periodic() {
    // A bounded quarter turn is not a period: the ends disagree.
    let eom = four_bar(0.0);
    let err = TabulatedEom::new(&eom, 0.0, 1.5, &periodic(32)).unwrap_err();
    assert!(matches!(err, Error::InvalidParameter { .. }), "{err:?}");
}

#[test]
fn tolerance_doubles_the_intervals_until_it_is_met() {
    let eom = four_bar(0.0);
    let options = TableOptions {
        intervals: 16,
        tolerance: Some(1e-9),
        extent: Extent::Periodic,
        ..Default::default()
    };
    let table = TabulatedEom::new(&eom, 0.0, TAU, &options).unwrap();
    assert!(table.errors().max() <= 1e-9 && table.intervals() > 16);
    let strict = TableOptions {
        tolerance: Some(1e-30),
        max_intervals: 64,
        ..options
    };
    assert!(matches!(
        TabulatedEom::new(&eom, 0.0, TAU, &strict),
        Err(Error::TableTolerance { intervals: 64, .. })
    ));
}

#[test]
fn loads_other_than_the_table_was_built_with_are_refused() {
    let eom = four_bar(0.0);
    let table = TabulatedEom::new(&eom, 0.0, 1.0, &TableOptions::default()).unwrap();
    let other = GeneralisedEom::new(*eom.linkage(), eom.masses().to_vec())
        .unwrap()
        .with_load(Torque::new(1, 0, TorqueLaw::Constant(1.0)).unwrap())
        .unwrap();
    assert!(table.check_loads(other.loads()).is_err());
    assert!(table.system(other.loads()).is_err());
    // A torque sweep: the same loads with another law pass.
    let swept = |t: f64| {
        GeneralisedEom::new(*eom.linkage(), eom.masses().to_vec())
            .unwrap()
            .with_load(Torque::new(1, 0, TorqueLaw::Constant(t)).unwrap())
            .unwrap()
    };
    let built = TabulatedEom::new(&swept(1.0), 0.0, 1.0, &TableOptions::default()).unwrap();
    let run = swept(-2.0);
    built.check_loads(run.loads()).unwrap();
    let mut cfg = run.linkage().configuration();
    let exact = run.terms(0.0, 0.5, 3.0, &mut cfg).unwrap();
    let tab = built.terms(run.loads(), 0.0, 0.5, 3.0).unwrap();
    assert!((exact.moment - tab.moment).abs() < 1e-9 * exact.moment.abs());
}

#[test]
fn hostile_table_parameters_are_typed_errors() {
    use linkdyn::eom::HermiteTable;
    for (start, end, n, ch) in [
        (f64::NAN, 1.0, 8, 1),
        (0.0, f64::INFINITY, 8, 1),
        (1.0, 1.0, 8, 1),
        (1.0, 0.0, 8, 1),
        (0.0, 1.0, 0, 1),
        (0.0, 1.0, 8, 0),
        (0.0, 1.0, usize::MAX, 1),
        (0.0, 1.0, 1 << 40, 3),
        (-1e308, 1e308, 8, 1), // the span overflows
    ] {
        let r = HermiteTable::new(start, end, n, ch, Extent::Periodic);
        assert!(
            matches!(r, Err(Error::InvalidParameter { .. })),
            "{start} {end} {n} {ch}: {r:?}"
        );
    }
    let eom = four_bar(0.0);
    for options in [
        TableOptions {
            intervals: 0,
            ..Default::default()
        },
        TableOptions {
            tolerance: Some(f64::NAN),
            ..Default::default()
        },
        TableOptions {
            tolerance: Some(-1.0),
            ..Default::default()
        },
    ] {
        assert!(
            TabulatedEom::new(&eom, 0.0, 1.0, &options).is_err(),
            "{options:?}"
        );
    }
    let table = TabulatedEom::new(&eom, 0.0, TAU, &periodic(32)).unwrap();
    for (t, theta, omega) in [(0.0, 1e300, 1.0), (0.0, 0.5, f64::NAN), (0.0, 0.5, 1e200)] {
        let r = table.terms(eom.loads(), t, theta, omega);
        assert!(r.is_err(), "θ {theta}, θ̇ {omega}: {r:?}");
    }
}

/// The Hermite integral is exact for a cubic (the interpolant of a cubic is the cubic), on
/// a bounded table and over several periods of a periodic one.
#[test]
fn hermite_integral_is_exact_for_a_cubic_and_counts_whole_periods() {
    use linkdyn::eom::HermiteTable;
    let f = |x: f64| 2.0 * x * x * x - x * x + 0.5;
    let df = |x: f64| 6.0 * x * x - 2.0 * x;
    let big_f = |x: f64| 0.5 * x.powi(4) - x.powi(3) / 3.0 + 0.5 * x;
    let mut t = HermiteTable::new(-0.5, 1.5, 7, 1, Extent::Bounded).unwrap();
    for k in 0..=7 {
        let x = t.node(k);
        t.set(k, 0, f(x), df(x));
    }
    let prefix = t.node_integrals(0);
    for x in [-0.5, -0.31, 0.0, 0.4, 1.13, 1.5] {
        let got = t.integral(0, &prefix, x).unwrap();
        assert!((got - (big_f(x) - big_f(-0.5))).abs() < 1e-13, "{x}: {got}");
    }
    assert!(t.integral(0, &prefix, 1.6).is_err());
    // A periodic cos: ∫₀^θ cos = sin θ, and whole periods add nothing.
    let mut p = HermiteTable::new(0.0, TAU, 256, 1, Extent::Periodic).unwrap();
    for k in 0..=256 {
        let x = p.node(k);
        p.set(k, 0, x.cos() + 0.25, -x.sin());
    }
    let prefix = p.node_integrals(0);
    for x in [0.3, 2.0, -5.0, 40.0, -100.5] {
        let got = p.integral(0, &prefix, x).unwrap();
        let want = x.sin() + 0.25 * x;
        assert!(
            (got - want).abs() < 1e-9 * (1.0 + want.abs()),
            "{x}: {got} vs {want}"
        );
    }
}

/// A constant torque's work on the table, T·∫f dθ, equals its exact work T·Δφ to the
/// table's accuracy: for a torque on the rocker (f = h₄ varies, the integral runs over
/// whole turns and a part) against its rocker angle. A run on the table books it without
/// quadrature: T·Δθ to round-off for a torque on the crank (f = 1).
#[test]
fn tabulated_constant_torque_books_its_exact_work() {
    let (torque, rocker_torque) = (0.15, 0.01);
    let eom = four_bar(0.0)
        .with_load(Torque::new(1, 0, TorqueLaw::Constant(torque)).unwrap())
        .unwrap()
        .with_load(Torque::new(3, 0, TorqueLaw::Constant(rocker_torque)).unwrap())
        .unwrap();
    let (k, r) = (eom.loads().len() - 2, eom.loads().len() - 1);
    let table = TabulatedEom::new(
        &eom,
        0.0,
        TAU,
        &TableOptions {
            extent: Extent::Periodic,
            intervals: 512,
            ..Default::default()
        },
    )
    .unwrap();
    let mut cfg = eom.linkage().configuration();
    let mut exact = |theta: f64| {
        eom.linkage().solve(theta, &mut cfg).unwrap();
        cfg.clone()
    };
    for (a, b) in [
        (0.4, 0.4 + 3.0 * TAU + 1.1),
        (2.0, -7.5),
        (0.1, 0.1 + 2.0 * TAU),
    ] {
        let want = eom.loads()[r].work(&exact(a), &exact(b)).unwrap();
        let integral = table.factor_integral(r, a, b).unwrap().unwrap();
        let got = eom.loads()[r].work_from_factor(integral).unwrap();
        assert!((got - want).abs() < 1e-11, "[{a}, {b}]: {got} vs {want}");
    }
    let whole = table
        .factor_integral(r, 0.1, 0.1 + 2.0 * TAU)
        .unwrap()
        .unwrap();
    assert!(whole.abs() < 1e-12, "a rocker returns over a turn: {whole}");
    assert_eq!(
        table.factor_integral(0, 0.4, 1.0).unwrap(),
        None,
        "gravity has no factor"
    );
    use linkdyn::simulate::{InitialState, Method, Simulation, SimulationOptions};
    let options = SimulationOptions {
        duration: 1.0,
        method: Method::Dopri5(tight()),
        ..Default::default()
    };
    let run = Simulation::new(&eom, options)
        .unwrap()
        .with_table(&table)
        .unwrap()
        .run(InitialState::at_rest(0.4))
        .map_err(|f| f.error)
        .unwrap();
    let last = run.samples.last().unwrap();
    assert!(
        last.theta > 0.4 + TAU,
        "the crank turns: θ = {}",
        last.theta
    );
    let booked = last.work[k] / (torque * (last.theta - 0.4)) - 1.0;
    assert!(booked.abs() < 1e-13, "{booked}");
    assert!(
        run.relative_balance_error() < 1e-7,
        "{}",
        run.relative_balance_error()
    );
}
