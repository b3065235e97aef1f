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

/// `eom` tabulated on `n` equal intervals of [`start`, `end`] (rad), the other table
/// options at their defaults.
fn coarse_table<L: Linkage>(
    eom: &GeneralisedEom<L>,
    start: f64,
    end: f64,
    n: usize,
) -> TabulatedEom {
    let options = TableOptions {
        intervals: n,
        ..Default::default()
    };
    TabulatedEom::new(eom, start, end, &options).unwrap()
}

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

/// The four-bar of [`four_bar`] (damper 0.3) with loads evaluated at run time on tables: a
/// motor line on the crank, a custom law between coupler and rocker, a damped torsion
/// spring.
fn four_bar_with_run_time_loads() -> GeneralisedEom<FourBar> {
    let motor = TorqueLaw::MotorLine {
        stall_torque: 0.2,
        no_load_speed: 40.0,
    };
    let custom = TorqueLaw::Custom(Arc::new(|t: f64, theta: f64, omega: f64| {
        0.01 * (3.0 * t).sin() + 0.002 * theta.cos() - 1e-4 * omega
    }));
    four_bar(0.3)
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
        .unwrap()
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
    let eom = four_bar_with_run_time_loads();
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

/// Exact I, C and M (at θ̇ = 0) of `eom` at θ.
fn exact_terms(eom: &GeneralisedEom<FourBar>, theta: f64) -> [f64; 3] {
    let mut cfg = eom.linkage().configuration();
    let e = eom.terms(0.0, theta, 0.0, &mut cfg).unwrap();
    [e.inertia, e.centripetal, e.moment]
}

/// The reported errors are their definition ([`TableErrors`]): at the midpoint and at
/// s = (3 − √3)/6 of every interval, max |tabulated − exact| over the largest |exact| of all
/// the samples (nodes and those points), recomputed here on a coarse bounded table.
#[test]
fn the_reported_errors_are_the_errors_at_the_check_points() {
    let eom = four_bar(0.0);
    let (start, end, n) = (0.2, 1.7, 6);
    let table = coarse_table(&eom, start, end, n);
    let h = (end - start) / n as f64;
    let s_slope = (3.0 - 3f64.sqrt()) / 6.0;
    let (mut err, mut scale) = ([0.0f64; 3], [0.0f64; 3]);
    for k in 0..=n {
        let a = start + k as f64 * h;
        let mut points = vec![a];
        if k < n {
            points.extend([a + s_slope * h, a + 0.5 * h]);
        }
        for (p, theta) in points.into_iter().enumerate() {
            let exact = exact_terms(&eom, theta);
            let (i, c) = table.inertia(theta).unwrap();
            let m = table.terms(eom.loads(), 0.0, theta, 0.0).unwrap().moment;
            for q in 0..3 {
                scale[q] = scale[q].max(exact[q].abs());
                if p > 0 {
                    err[q] = err[q].max(([i, c, m][q] - exact[q]).abs());
                }
            }
        }
    }
    let r = table.errors();
    for (q, got) in [r.inertia, r.centripetal, r.moment].into_iter().enumerate() {
        let want = err[q] / scale[q];
        assert!(want > 1e-6, "{q}: too fine a table to tell: {want}");
        assert!((got - want).abs() < 1e-6 * want, "{q}: {got} vs {want}");
    }
    assert_eq!(r.max(), r.inertia.max(r.centripetal).max(r.moment));
    assert!(r.max() > 0.0);
    assert_eq!(table.table().intervals(), n);
    assert_eq!((table.table().start(), table.table().end()), (start, end));
}

/// V on a coarse bounded table: exact at both ends and, between them, V(start) minus
/// Simpson's rule on the exact moment per interval; the difference at the end (Simpson's
/// drift δ) is removed as a ramp, so at every node the tabulated moment is the exact one
/// plus δ/span. All recomputed here from the exact EOM.
#[test]
fn the_tabulated_potential_is_simpsons_rule_anchored_at_both_ends() {
    let eom = four_bar(0.0);
    let (start, end, n) = (0.2, 1.7, 4);
    let table = coarse_table(&eom, start, end, n);
    let mut cfg = eom.linkage().configuration();
    let mut v_exact = |theta: f64| {
        eom.linkage().solve(theta, &mut cfg).unwrap();
        eom.potential_energy(&cfg)
    };
    let (v0, v1) = (v_exact(start), v_exact(end));
    assert!(v0.abs() > 0.1, "V(start) = {v0}: the offset must show");
    let h = (end - start) / n as f64;
    let m = |theta: f64| exact_terms(&eom, theta)[2];
    let mut simpson = vec![v0];
    for k in 0..n {
        let a = start + k as f64 * h;
        let last = simpson[k];
        simpson.push(last - h / 6.0 * (m(a) + 4.0 * m(a + 0.5 * h) + m(a + h)));
    }
    let span = end - start;
    let drift = simpson[n] - v1;
    assert!(
        drift.abs() > 1e-7,
        "Simpson's drift {drift} too small to tell"
    );
    for (k, s) in simpson.iter().enumerate() {
        let theta = start + k as f64 * h;
        let want = s - drift * (theta - start) / span;
        let got = table.potential_energy(theta).unwrap();
        assert!(
            (got - want).abs() < 1e-12 * (1.0 + want.abs()),
            "node {k}: {got} vs {want}"
        );
        let moment = table.terms(eom.loads(), 0.0, theta, 0.0).unwrap().moment;
        let want = m(theta) + drift / span;
        assert!(
            (moment - want).abs() < 1e-10 * want.abs(),
            "node {k}: {moment} vs {want}"
        );
    }
    assert!((table.potential_energy(end).unwrap() - v1).abs() < 1e-12 * v1.abs());
}

#[test]
fn a_zero_tolerance_is_refused_as_a_bad_option() {
    let eom = four_bar(0.0);
    let options = TableOptions {
        intervals: 8,
        tolerance: Some(0.0),
        max_intervals: 16,
        ..Default::default()
    };
    assert!(matches!(
        TabulatedEom::new(&eom, 0.0, 1.0, &options),
        Err(Error::InvalidParameter { .. })
    ));
}

/// The run-time moments of every load from the table against the exact EOM's (a damper, a
/// motor line, a custom law, a damped torsion spring; gravity's is 0), and `terms` with
/// fewer loads than the table's is an error naming the load.
#[test]
fn the_tabulated_non_conservative_moments_are_the_exact_ones() {
    let eom = four_bar_with_run_time_loads();
    let table = TabulatedEom::new(&eom, 0.0, TAU, &periodic(512)).unwrap();
    let count = eom.loads().len();
    let mut cfg = eom.linkage().configuration();
    for (t, theta, omega) in [(0.1, 0.4, 7.0), (0.7, 3.3, -12.0), (2.0, -1.0, 3.0)] {
        eom.linkage().solve(theta, &mut cfg).unwrap();
        let mut want = vec![0.0; count];
        eom.non_conservative_into(t, omega, &cfg, &mut want);
        let mut got = vec![f64::NAN; count];
        table
            .non_conservative_into(eom.loads(), (t, theta, omega), &mut got)
            .unwrap();
        assert!(
            want.iter().filter(|w| w.abs() > 1e-4).count() >= 4,
            "{want:?}"
        );
        for (g, w) in got.iter().zip(&want) {
            assert!(
                (g - w).abs() < 1e-6 * (1e-3 + w.abs()),
                "{got:?} vs {want:?}"
            );
        }
    }
    assert!(table
        .non_conservative_into(eom.loads(), (0.0, f64::NAN, 1.0), &mut vec![0.0; count])
        .is_err());
    assert!(matches!(
        table.terms(&eom.loads()[..count - 1], 0.0, 0.5, 1.0),
        Err(Error::UnknownIndex { index, .. }) if index == count - 1
    ));
}

/// Root of `f` in [a, b] by bisection (f(a), f(b) of opposite signs).
fn bisect(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let fa = f(a);
    for _ in 0..80 {
        let m = 0.5 * (a + b);
        if (f(m) > 0.0) == (fa > 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// First θ in [0, 2π) where `f` changes sign.
fn first_root(f: impl Fn(f64) -> f64) -> f64 {
    let n = 256;
    let x = |k: usize| TAU * k as f64 / n as f64;
    let k = (0..n)
        .find(|&k| (f(x(k)) > 0.0) != (f(x(k + 1)) > 0.0))
        .unwrap();
    bisect(f, x(k), x(k + 1))
}

/// The documented periodic check, on tables a little longer than a turn: the ends of each
/// channel must agree within 1e-8 of max(max|f|, max|f′|·span) in value and of
/// max(max|f′|, max|f|/span) in slope. Read off the bounded table over the same interval
/// (the same nodes), for I (the only channel that varies: no loads, V ≡ 0, which a whole
/// turn must pass), (value, slope) mismatch over those limits.
fn periodic_mismatch(eom: &GeneralisedEom<FourBar>, start: f64, eps: f64, n: usize) -> (f64, f64) {
    let span = TAU + eps;
    let b = coarse_table(eom, start, start + span, n);
    let t = b.table();
    let (size, slope_size) = (0..=n).fold((0.0f64, 0.0f64), |(v, s), k| {
        let (a, d) = t.get(k, 0);
        (v.max(a.abs()), s.max(d.abs()))
    });
    let ((a, da), (e, de)) = (t.get(0, 0), t.get(n, 0));
    (
        (a - e).abs() / (1e-8 * size.max(slope_size * span)),
        (da - de).abs() / (1e-8 * slope_size.max(size / span)),
    )
}

/// Once as it is (I varies by about its size: the slopes set the limits), once with a
/// flywheel of 0.1 kg·m² on the crank (I varies by 0.1 % of it: its size sets them).
#[test]
fn a_periodic_table_refuses_ends_that_disagree_by_more_than_1e_8() {
    let (r2, r3, r4) = (0.03, 0.09, 0.07);
    let fb = FourBar::new(0.10, r2, r3, r4, Assembly::Open).unwrap();
    let eom = GeneralisedEom::new(fb, four_bar_masses(r2, r3, r4)).unwrap();
    periodic_check_on(&eom);
    let mut masses = four_bar_masses(r2, r3, r4);
    masses[1].inertia += 0.1;
    let flywheel = GeneralisedEom::new(fb, masses).unwrap();
    let t = TabulatedEom::new(&flywheel, 0.0, TAU, &periodic(64)).unwrap();
    let (size, slope_size) = (0..=64).fold((0.0f64, 0.0f64), |(v, s), k| {
        let (a, d) = t.table().get(k, 0);
        (v.max(a.abs()), s.max(d.abs()))
    });
    assert!(size / TAU > 10.0 * slope_size, "{size} {slope_size}");
    periodic_check_on(&flywheel);
}

fn periodic_check_on(eom: &GeneralisedEom<FourBar>) {
    let n = 64;
    let c = |theta: f64| exact_terms(eom, theta)[1];
    // Where I′ = 2C = 0 the ends' values differ at second order in ε, their slopes at
    // first; where I″ = 0 (C′ = 0, a central difference of the exact C) the other way.
    let flat = first_root(c);
    let steep = first_root(|theta| (c(theta + 1e-6) - c(theta - 1e-6)) / 2e-6);
    let periodic_ok =
        |start: f64, eps: f64| TabulatedEom::new(eom, start, start + TAU + eps, &periodic(n));
    // A whole turn passes, V ≡ 0 with it (both ends exactly 0 in value and slope).
    periodic_ok(flat, 0.0).unwrap();
    periodic_ok(steep, 0.0).unwrap();
    // ε scaled so that the ratio that matters is 0.5 (passes) or 2 (refused).
    let scaled = |start: f64, which: fn((f64, f64)) -> f64, target: f64| {
        let trial = 1e-6;
        let eps = trial * target / which(periodic_mismatch(eom, start, trial, n));
        (eps, periodic_mismatch(eom, start, eps, n))
    };
    let slope = |m: (f64, f64)| m.1;
    let value = |m: (f64, f64)| m.0;
    let (eps, m) = scaled(flat, slope, 0.5);
    assert!(m.1 > 0.4 && m.1 < 0.6 && m.0 < 0.1, "{m:?}");
    periodic_ok(flat, eps).unwrap();
    let (eps, m) = scaled(flat, slope, 2.0);
    assert!(m.1 > 1.6 && m.1 < 2.4 && m.0 < 0.1, "{m:?}");
    assert!(
        matches!(periodic_ok(flat, eps), Err(Error::InvalidParameter { .. })),
        "slopes {m:?}"
    );
    let (eps, m) = scaled(steep, value, 0.5);
    assert!(m.0 > 0.4 && m.0 < 0.6 && m.1 < 0.1, "{m:?}");
    periodic_ok(steep, eps).unwrap();
    let (eps, m) = scaled(steep, value, 2.0);
    assert!(m.0 > 1.6 && m.0 < 2.4 && m.1 < 0.1, "{m:?}");
    // The refusal names the value the ends differ by: I(end) − I(start), exact at nodes.
    let (i0, i1) = (
        exact_terms(eom, steep)[0],
        exact_terms(eom, steep + TAU + eps)[0],
    );
    match periodic_ok(steep, eps) {
        Err(Error::InvalidParameter { value, .. }) => {
            assert!(
                (value - (i1 - i0)).abs() < 1e-3 * (i1 - i0).abs(),
                "{value} vs {}",
                i1 - i0
            );
        }
        other => panic!("values {m:?}: {other:?}"),
    }
}

/// Each factor's error is relative to its own largest value: with no conservative load
/// (V ≡ 0) and two constant torques, one on the crank (f = 1, tabulated exactly) and one on
/// the coupler (f = h₃), the reported moment error is max |f_tab − f| at the check points
/// over max |f| of h₃, recomputed here from the exact EOM's moments (T = 1: the moment is f).
#[test]
fn each_factor_error_is_relative_to_its_own_scale() {
    let (r2, r3, r4) = (0.03, 0.09, 0.07);
    let fb = FourBar::new(0.10, r2, r3, r4, Assembly::Open).unwrap();
    let eom = GeneralisedEom::new(fb, four_bar_masses(r2, r3, r4))
        .unwrap()
        .with_load(Torque::new(1, 0, TorqueLaw::Constant(1.0)).unwrap())
        .unwrap()
        .with_load(Torque::new(2, 0, TorqueLaw::Constant(1.0)).unwrap())
        .unwrap();
    let (start, end, n) = (0.2, 1.7, 6);
    let table = coarse_table(&eom, start, end, n);
    let h = (end - start) / n as f64;
    let s_slope = (3.0 - 3f64.sqrt()) / 6.0;
    let mut cfg = eom.linkage().configuration();
    let (mut err, mut scale) = (0.0f64, 0.0f64);
    for k in 0..=n {
        let a = start + k as f64 * h;
        let mut points = vec![(a, false)];
        if k < n {
            points.extend([(a + s_slope * h, true), (a + 0.5 * h, true)]);
        }
        for (theta, check) in points {
            eom.linkage().solve(theta, &mut cfg).unwrap();
            let mut exact = [0.0; 2];
            eom.non_conservative_into(0.0, 0.0, &cfg, &mut exact);
            let mut tab = [0.0; 2];
            table
                .non_conservative_into(eom.loads(), (0.0, theta, 0.0), &mut tab)
                .unwrap();
            assert!((exact[0] - 1.0).abs() < 1e-15 && (tab[0] - 1.0).abs() < 1e-15);
            scale = scale.max(exact[1].abs());
            if check {
                err = err.max((tab[1] - exact[1]).abs());
            }
        }
    }
    let want = err / scale;
    assert!(
        want > 1e-6 && (scale - 1.0).abs() > 0.1,
        "{want}, scale {scale}"
    );
    let got = table.errors().moment;
    assert!((got - want).abs() < 1e-6 * want, "{got} vs {want}");
    assert!(table.errors().inertia > 0.0);
}

/// A factor the samples see as zero everywhere (f = 0) with a slope of 1 at every node:
/// its interpolant on an interval is Δ·(h₁₀(s) + h₁₁(s)) = Δ·s(1 − s)(1 − 2s).
#[derive(Debug)]
struct ZeroWithSlope;
impl Load for ZeroWithSlope {
    fn generalised(&self, _ctx: &LoadContext<'_>) -> f64 {
        0.0
    }
    fn name(&self) -> String {
        "zero with slope".into()
    }
    fn tabulation(&self) -> Option<linkdyn::eom::Tabulation> {
        Some(linkdyn::eom::Tabulation::Factor)
    }
    fn position_factor(&self, _ctx: &LoadContext<'_>) -> (f64, f64) {
        (0.0, 1.0)
    }
    fn moment_from_factor(&self, _t: f64, _theta: f64, _omega: f64, factor: f64) -> f64 {
        factor
    }
}

/// Where a quantity is zero at every sample its error is reported absolute, not relative:
/// here Δ·s(1 − s)(1 − 2s) at s = (3 − √3)/6 (at the midpoint it is 0).
#[test]
fn a_factor_zero_at_every_sample_reports_its_absolute_error() {
    let (r2, r3, r4) = (0.03, 0.09, 0.07);
    let fb = FourBar::new(0.10, r2, r3, r4, Assembly::Open).unwrap();
    let eom = GeneralisedEom::new(fb, four_bar_masses(r2, r3, r4))
        .unwrap()
        .with_load(ZeroWithSlope)
        .unwrap();
    let (start, end, n) = (0.2, 1.7, 6);
    let table = coarse_table(&eom, start, end, n);
    let h = (end - start) / n as f64;
    let s = (3.0 - 3f64.sqrt()) / 6.0;
    let want = h * s * (1.0 - s) * (1.0 - 2.0 * s);
    let got = table.errors().moment;
    assert!((got - want).abs() < 1e-12, "{got} vs {want}");
}

/// A torsion spring on the input, V = ½k(θ − θ₀)², with a torque T·cos θ in the same load
/// (factor cos θ): a factor load with a potential whose non-conservative part is not zero at
/// rest, nor constant (a constant would be taken out with Simpson's drift).
#[derive(Debug)]
struct SpringAndTorque {
    k: f64,
    theta0: f64,
    torque: f64,
}
impl Load for SpringAndTorque {
    fn generalised(&self, ctx: &LoadContext<'_>) -> f64 {
        -self.k * (ctx.theta - self.theta0) + self.torque * ctx.theta.cos()
    }
    fn potential(
        &self,
        config: &linkdyn::Configuration,
        _masses: &[linkdyn::MassProperties],
    ) -> Option<f64> {
        Some(0.5 * self.k * (config.theta() - self.theta0).powi(2))
    }
    fn non_conservative(&self, ctx: &LoadContext<'_>, potential: bool) -> f64 {
        if potential {
            self.torque * ctx.theta.cos()
        } else {
            self.generalised(ctx)
        }
    }
    fn name(&self) -> String {
        "spring and torque".into()
    }
    fn tabulation(&self) -> Option<linkdyn::eom::Tabulation> {
        Some(linkdyn::eom::Tabulation::Factor)
    }
    fn position_factor(&self, ctx: &LoadContext<'_>) -> (f64, f64) {
        (ctx.theta.cos(), -ctx.theta.sin())
    }
    fn moment_from_factor(&self, _t: f64, _theta: f64, _omega: f64, factor: f64) -> f64 {
        self.torque * factor
    }
}

/// A load claiming to be conservative without a potential.
#[derive(Debug)]
struct ClaimsConservative;
impl Load for ClaimsConservative {
    fn generalised(&self, ctx: &LoadContext<'_>) -> f64 {
        ctx.theta.cos()
    }
    fn name(&self) -> String {
        "claims conservative".into()
    }
    fn tabulation(&self) -> Option<linkdyn::eom::Tabulation> {
        Some(linkdyn::eom::Tabulation::Conservative)
    }
}

/// The tabulated moment of a factor load with a potential is −V′ (its generalised moment
/// less its non-conservative part) plus the run-time part: the exact moment,
/// −k(θ − θ₀) + T·cos θ.
#[test]
fn a_factor_load_with_a_potential_keeps_its_run_time_part_apart() {
    let (r2, r3, r4) = (0.03, 0.09, 0.07);
    let fb = FourBar::new(0.10, r2, r3, r4, Assembly::Open).unwrap();
    let load = SpringAndTorque {
        k: 0.3,
        theta0: 0.5,
        torque: 0.2,
    };
    let eom = GeneralisedEom::new(fb, four_bar_masses(r2, r3, r4))
        .unwrap()
        .with_load(load)
        .unwrap();
    let table = TabulatedEom::new(&eom, 0.0, 1.0, &TableOptions::default()).unwrap();
    for theta in [0.1, 0.45, 0.9] {
        let want = -0.3 * (theta - 0.5) + 0.2 * f64::cos(theta);
        let got = table.terms(eom.loads(), 0.0, theta, 0.0).unwrap().moment;
        assert!((got - want).abs() < 1e-9, "θ {theta}: {got} vs {want}");
    }
    // Claiming conservative without a potential is refused, by name.
    let claims = GeneralisedEom::new(fb, four_bar_masses(r2, r3, r4))
        .unwrap()
        .with_load(ClaimsConservative)
        .unwrap();
    match TabulatedEom::new(&claims, 0.0, 1.0, &TableOptions::default()) {
        Err(Error::LoadNotTabulated { index: 0, name }) => assert_eq!(name, "claims conservative"),
        other => panic!("{other:?}"),
    }
}

/// A torque on another body is another load, though both are factor loads: refused.
#[test]
fn a_load_with_another_name_is_refused_though_it_tabulates_alike() {
    let eom = |on: usize| {
        let (r2, r3, r4) = (0.03, 0.09, 0.07);
        let fb = FourBar::new(0.10, r2, r3, r4, Assembly::Open).unwrap();
        GeneralisedEom::new(fb, four_bar_masses(r2, r3, r4))
            .unwrap()
            .with_load(Torque::new(on, 0, TorqueLaw::Constant(1.0)).unwrap())
            .unwrap()
    };
    let (built, other) = (eom(1), eom(3));
    assert_ne!(built.loads()[0].name(), other.loads()[0].name());
    assert_eq!(built.loads()[0].tabulation(), other.loads()[0].tabulation());
    let table = TabulatedEom::new(&built, 0.0, 1.0, &TableOptions::default()).unwrap();
    assert!(matches!(
        table.check_loads(other.loads()),
        Err(Error::InvalidParameter { .. })
    ));
    table.check_loads(built.loads()).unwrap();
}

/// A massless four-bar tabulates I ≡ 0, and the tabulated terms refuse it as the exact
/// path does: NonPositiveInertia, not a non-finite acceleration.
#[test]
fn a_tabulated_zero_inertia_is_non_positive_inertia() {
    let fb = FourBar::new(0.10, 0.03, 0.09, 0.07, Assembly::Open).unwrap();
    let masses = vec![linkdyn::MassProperties::massless(); 4];
    let eom = GeneralisedEom::new(fb, masses)
        .unwrap()
        .with_load(Torque::new(1, 0, TorqueLaw::Constant(1.0)).unwrap())
        .unwrap();
    let table = TabulatedEom::new(&eom, 0.0, 1.0, &TableOptions::default()).unwrap();
    assert_eq!(table.inertia(0.5).unwrap(), (0.0, 0.0));
    assert!(matches!(
        table.terms(eom.loads(), 0.0, 0.5, 1.0),
        Err(Error::NonPositiveInertia { inertia, .. }) if inertia == 0.0
    ));
}
