//! Energy identities of the reduced equation of motion I θ̈ + C θ̇² = M, integrated with the
//! crate's DOPRI5 and RK4: conservation when unforced and undamped, RK4's fourth order on
//! a linkage, and the work–energy balance with a drive and dampers.

mod common;

use common::{
    bar_with_mass, dopri_steps, four_bar_masses, gauss_legendre, slider_crank_masses, tight,
    Reduced,
};
use linkdyn::integrate::{Dopri5, Report, Rk4, Rk4Options, State};
use linkdyn::BodyId;
use linkdyn::{
    reference, Assembly, FourBar, GeneralisedEom, Gravity, Linkage, MassProperties, SliderCrank,
    SpringDamper, Torque, TorqueLaw, TorsionSpringDamper, Vec2,
};

/// Runs `sys` 10 s from `y0` with DOPRI5 (rtol 1e-12) and returns
/// (max |E − E₀| / max T, (max T − min T) / max T) over every step end. The kinetic energy
/// is the scale because the zero of V is arbitrary; the second figure shows that gravity
/// really exchanged energy with the motion.
fn energy_drift<L: Linkage>(sys: &mut Reduced<L>, y0: State) -> (f64, f64) {
    let steps = dopri_steps(sys, tight(), y0, 10.0);
    let e0 = sys.energy(y0);
    let (mut drift, mut t_max, mut t_min) = (0.0_f64, 0.0_f64, f64::INFINITY);
    for (_, y) in &steps {
        drift = drift.max((sys.energy(*y) - e0).abs());
        let t = sys.kinetic(*y);
        t_max = t_max.max(t);
        t_min = t_min.min(t);
    }
    (drift / t_max, (t_max - t_min) / t_max)
}

fn assert_conserved(name: &str, (drift, swing): (f64, f64)) {
    eprintln!("{name}: energy drift {drift:e} of max T, T swing {swing:.3}");
    assert!(swing > 0.1, "{name}: gravity hardly acts (T swing {swing})");
    assert!(
        drift < 1e-9,
        "{name}: energy drift {drift:e} of max kinetic energy over 10 s"
    );
}

#[test]
fn unforced_four_bar_under_gravity_conserves_energy_over_ten_seconds() {
    let (r2, r3, r4) = (0.03, 0.09, 0.07);
    let fb = FourBar::new(0.10, r2, r3, r4, Assembly::Open).unwrap();
    let eom = GeneralisedEom::new(fb, four_bar_masses(r2, r3, r4))
        .unwrap()
        .with_load(Gravity::down(9.81).unwrap())
        .unwrap();
    // Swinging (released at 1 rad with 2 rad/s) and rotating (12 rad/s) runs.
    for y0 in [[1.0, 2.0], [0.3, 12.0]] {
        let eom = GeneralisedEom::new(*eom.linkage(), eom.masses().to_vec())
            .unwrap()
            .with_load(Gravity::down(9.81).unwrap())
            .unwrap();
        let mut sys = Reduced::new(eom, y0[0]);
        assert_conserved(&format!("four-bar from {y0:?}"), energy_drift(&mut sys, y0));
    }
}

#[test]
fn unforced_slider_crank_on_a_slope_conserves_energy_over_ten_seconds() {
    // Closed form and the generic solver; gravity tilted by 0.4 rad so the slider's weight
    // works along its line too.
    let (r, l, e) = (0.04, 0.15, 0.01);
    let gravity = Gravity::on_slope(9.81, 0.4).unwrap();
    let y0 = [0.5, 6.0];
    let closed = SliderCrank::new(r, l, e, Assembly::Open).unwrap();
    let eom = GeneralisedEom::new(closed, slider_crank_masses(r, l))
        .unwrap()
        .with_load(gravity)
        .unwrap();
    assert_conserved(
        "slider-crank (closed form)",
        energy_drift(&mut Reduced::new(eom, y0[0]), y0),
    );
    let (generic, _) = reference::slider_crank(r, l, e, Assembly::Open, y0[0]).unwrap();
    let eom = GeneralisedEom::new(generic, slider_crank_masses(r, l))
        .unwrap()
        .with_load(gravity)
        .unwrap();
    assert_conserved(
        "slider-crank (generic)",
        energy_drift(&mut Reduced::new(eom, y0[0]), y0),
    );
}

/// Mass properties of the Watt six-bar's bodies (see `reference::watt_six_bar`).
fn watt_masses() -> Vec<MassProperties> {
    vec![
        MassProperties::massless(),
        bar_with_mass(0.10, 0.0, 0.03, 0.0, Vec2::zeros()),
        bar_with_mass(0.30, 0.0, 0.09, 0.05, Vec2::new(0.03, 0.02)),
        bar_with_mass(0.25, -0.05, 0.07, 0.0, Vec2::zeros()),
        bar_with_mass(0.30, 0.0, 0.10, 0.0, Vec2::zeros()),
        bar_with_mass(0.20, 0.0, 0.08, 0.04, Vec2::new(0.08, 0.0)),
    ]
}

/// Mass properties of the Stephenson six-bar's bodies (ternary coupler B, C, E).
fn stephenson_masses() -> Vec<MassProperties> {
    vec![
        MassProperties::massless(),
        bar_with_mass(0.10, 0.0, 0.03, 0.0, Vec2::zeros()),
        bar_with_mass(0.30, 0.0, 0.09, 0.1, Vec2::new(0.045, 0.04)),
        bar_with_mass(0.20, 0.0, 0.07, 0.0, Vec2::zeros()),
        bar_with_mass(0.30, 0.0, 0.10, 0.0, Vec2::zeros()),
        bar_with_mass(0.20, 0.0, 0.08, 0.0, Vec2::zeros()),
    ]
}

#[test]
fn unforced_six_bars_under_gravity_conserve_energy_over_ten_seconds() {
    let y0 = [0.2, 5.0];
    let watt = reference::watt_six_bar(y0[0]).unwrap();
    let eom = GeneralisedEom::new(watt.linkage, watt_masses())
        .unwrap()
        .with_load(Gravity::down(9.81).unwrap())
        .unwrap();
    assert_conserved(
        "Watt six-bar",
        energy_drift(&mut Reduced::new(eom, y0[0]), y0),
    );
    let st = reference::stephenson_six_bar(y0[0]).unwrap();
    let eom = GeneralisedEom::new(st.linkage, stephenson_masses())
        .unwrap()
        .with_load(Gravity::down(9.81).unwrap())
        .unwrap();
    assert_conserved(
        "Stephenson six-bar",
        energy_drift(&mut Reduced::new(eom, y0[0]), y0),
    );
}

#[test]
fn rk4_converges_at_fourth_order_on_a_four_bar() {
    let (r2, r3, r4) = (0.03, 0.09, 0.07);
    let fb = FourBar::new(0.10, r2, r3, r4, Assembly::Open).unwrap();
    // A flywheel on the crank (2e-3 kg·m²) keeps the motion smooth enough that the ladder
    // sits in RK4's asymptotic range.
    let mut masses = four_bar_masses(r2, r3, r4);
    masses[1].inertia += 2e-3;
    let eom = GeneralisedEom::new(fb, masses)
        .unwrap()
        .with_load(Gravity::down(9.81).unwrap())
        .unwrap()
        .with_load(Torque::new(1, 0, TorqueLaw::Constant(0.02)).unwrap())
        .unwrap();
    let y0 = [0.3, 4.0];
    let t_end = 1.0;
    let mut sys = Reduced::new(eom, y0[0]);
    let mut reference = tight();
    reference.rtol = 1e-13;
    let exact = Dopri5::new(reference)
        .unwrap()
        .integrate(&mut sys, 0.0, y0, t_end, |_| {})
        .unwrap()
        .y;
    let ladder = [0.01, 0.005, 0.0025, 0.00125];
    let errors: Vec<f64> = ladder
        .iter()
        .map(|&h| {
            let y = Rk4::new(Rk4Options {
                step: h,
                ..Default::default()
            })
            .unwrap()
            .integrate(&mut sys, 0.0, y0, t_end, |_| {})
            .unwrap()
            .y;
            (y[0] - exact[0]).abs().max((y[1] - exact[1]).abs() * t_end)
        })
        .collect();
    // Least-squares slope of log(error) against log(h).
    let xs: Vec<f64> = ladder.iter().map(|h| h.ln()).collect();
    let ys: Vec<f64> = errors.iter().map(|e| e.ln()).collect();
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let slope = xs
        .iter()
        .zip(&ys)
        .map(|(x, y)| (x - mx) * (y - my))
        .sum::<f64>()
        / xs.iter().map(|x| (x - mx).powi(2)).sum::<f64>();
    assert!(
        errors[3] > 1e-11,
        "finest error {:e} too close to the reference's (~1e-13)",
        errors[3]
    );
    let last_ratio = errors[2] / errors[3];
    assert!(
        (14.0..18.0).contains(&last_ratio),
        "halving h divided the error by {last_ratio}, not ≈16"
    );
    eprintln!("RK4 errors {errors:?} for h {ladder:?}: slope {slope:.3}");
    assert!(
        (slope - 4.0).abs() < 0.15,
        "measured order {slope} (errors {errors:?})"
    );
}

/// The driven, damped four-bar of the work–energy test: load 0 is the drive.
fn driven_damped_four_bar(drive_torque: f64) -> GeneralisedEom<FourBar> {
    let (r2, r3, r4) = (0.03, 0.09, 0.07);
    let fb = FourBar::new(0.10, r2, r3, r4, Assembly::Open).unwrap();
    GeneralisedEom::new(fb, four_bar_masses(r2, r3, r4))
        .unwrap()
        .with_load(Torque::new(1, 0, TorqueLaw::Constant(drive_torque)).unwrap())
        .unwrap()
        .with_load(Gravity::down(9.81).unwrap())
        .unwrap()
        .with_load(
            SpringDamper::new(
                (2, Vec2::new(0.05, 0.02)),
                (0, Vec2::new(0.0, 0.12)),
                40.0,
                0.08,
                0.8,
            )
            .unwrap(),
        )
        .unwrap()
        .with_load(TorsionSpringDamper {
            a: BodyId::GROUND,
            b: BodyId::new(3),
            stiffness: 0.2,
            rest_angle: 1.5,
            damping: 0.004,
        })
        .unwrap()
}

#[test]
fn work_energy_balance_closes_with_a_drive_a_spring_damper_and_a_torsion_damper() {
    let y0 = [0.0, 8.0];
    let t_end = 5.0;
    let mut sys = Reduced::new(driven_damped_four_bar(0.3), y0[0]);
    // The observer evaluates load powers on a twin (the integrator borrows `sys`).
    let twin = driven_damped_four_bar(0.3);
    let n_loads = twin.loads().len();
    let mut cfg = twin.linkage().configuration();
    let mut nc = vec![0.0; n_loads];
    // Work of each load's non-conservative part, by 5-point Gauss–Legendre quadrature of
    // its power M_nc·θ̇ over every step on the dense output (order 10 per step).
    let mut work = vec![0.0; n_loads];
    let mut ends = Vec::new();
    Dopri5::new(tight())
        .unwrap()
        .integrate(&mut sys, 0.0, y0, t_end, |r| {
            if let Report::Step(s) = r {
                for (k, w) in work.iter_mut().enumerate() {
                    *w += gauss_legendre(
                        |t| {
                            let y = s.interpolate(t);
                            twin.linkage().solve(y[0], &mut cfg).unwrap();
                            twin.non_conservative_into(t, y[1], &cfg, &mut nc);
                            nc[k] * y[1]
                        },
                        s.t0(),
                        s.t1(),
                        1,
                    );
                }
                ends.push((s.t1(), s.y1(), work.clone()));
            }
        })
        .unwrap();
    let start = twin.linkage().solve_new(y0[0]).unwrap();
    let e0 = sys.energy(y0);
    let (mut worst, mut drive_gap) = (0.0_f64, 0.0_f64);
    let (mut w_drive, mut w_damp) = (0.0, 0.0);
    for (_, y, w) in &ends {
        let here = twin.linkage().solve_new(y[0]).unwrap();
        // The drive's exact work T·Δφ (Load::work) and its integrated power must agree.
        w_drive = twin.loads()[0].work(&start, &here).unwrap();
        drive_gap = drive_gap.max((w_drive - w[0]).abs());
        w_damp = w[1..].iter().sum::<f64>();
        worst = worst.max((sys.energy(*y) - e0 - w_drive - w_damp).abs());
    }
    eprintln!("drive {w_drive} J, dampers {w_damp} J, balance error {worst:e} J, drive gap {drive_gap:e} J");
    assert!(w_drive > 0.5, "drive work {w_drive} J: the crank must turn");
    assert!(
        -w_damp > 0.05 * w_drive,
        "dampers dissipate {} J of {w_drive} J: too little to test",
        -w_damp
    );
    assert!(
        drive_gap < 1e-9 * w_drive,
        "drive: exact work vs integrated power differ by {drive_gap:e} J"
    );
    assert!(
        worst < 1e-9 * w_drive,
        "work–energy balance error {worst:e} J = {:e} of the drive work",
        worst / w_drive
    );
}
