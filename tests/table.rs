//! `simulate::Table`: every column group against the library computed at the same sample,
//! and the CSV written by `Trajectory::write_csv` reading back to those numbers.

mod common;

use common::four_bar_masses;
use linkdyn::forces::ForceAnalysis;
use linkdyn::simulate::{
    ColumnGroup, Columns, InitialState, NamedPoint, Simulation, SimulationOptions, Table,
};
use linkdyn::{
    reference, Assembly, BodyId, GeneralisedEom, Gravity, Linkage, PlanarBuilder, Torque,
    TorqueLaw, Vec2,
};

fn eom() -> GeneralisedEom<linkdyn::PlanarLinkage> {
    let (pl, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.5).unwrap();
    GeneralisedEom::new(pl, four_bar_masses(0.03, 0.09, 0.07))
        .unwrap()
        .with_load(Gravity::down(9.81).unwrap())
        .unwrap()
        .with_load(Torque::new(1, 0, TorqueLaw::Constant(0.05)).unwrap())
        .unwrap()
}

fn tip() -> NamedPoint {
    NamedPoint {
        name: "tip".into(),
        body: BodyId::new(2),
        local: Vec2::new(0.045, 0.02),
    }
}

#[test]
fn every_group_is_the_library_at_the_sample() {
    let eom = eom();
    let options = SimulationOptions {
        duration: 0.3,
        output_interval: 0.03,
        ..Default::default()
    };
    let run = Simulation::new(&eom, options)
        .unwrap()
        .run(InitialState::at_rest(0.5))
        .unwrap();
    let mut table = Table::new(&eom, &[tip()], Columns::ALL).unwrap();
    let names = table.names().to_vec();
    let at = |n: &str| {
        names
            .iter()
            .position(|m| m == n)
            .unwrap_or_else(|| panic!("{n}: {names:?}"))
    };
    let fa = ForceAnalysis::new(&eom).unwrap();
    let mut cfg = eom.linkage().configuration();
    for s in &run.samples {
        let row = table.row(s).unwrap().to_vec();
        assert_eq!(row.len(), names.len());
        let r = fa.solve(s.t, s.theta, s.omega, s.alpha, &mut cfg).unwrap();
        let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
        assert_eq!(row[at("t_s")], s.t);
        assert!(close(row[at("phi_coupler_rad")], cfg.body(2).angle));
        assert!(close(
            row[at("phidot_rocker_rad_s")],
            cfg.body(3).h * s.omega
        ));
        let p = cfg.point(2, tip().local);
        assert!(close(row[at("tip_y_m")], p.position.y));
        assert!(close(row[at("tip_vx_m_s")], p.h.x * s.omega));
        assert!(close(row[at("joint2_fx_N")], r.joints()[2].force.x));
        // The loads give the motion: a drive would add nothing.
        assert!(row[at("drive_Nm")].abs() < 1e-9, "{}", row[at("drive_Nm")]);
        assert_eq!(row[at("work_gravity_J")], s.work[0]);
        // A constant torque on the crank against the ground: Q = T.
        let torque = names
            .iter()
            .position(|n| n.starts_with("moment_torque"))
            .unwrap();
        assert!(close(row[torque], 0.05), "{}", row[torque]);
    }
    let mut csv = Vec::new();
    let mut table = Table::new(&eom, &[tip()], Columns::ALL).unwrap();
    run.write_csv(&mut csv, &mut table).unwrap();
    let text = String::from_utf8(csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), names.join(","));
    let mut again = Table::new(&eom, &[tip()], Columns::ALL).unwrap();
    for (line, s) in lines.zip(&run.samples) {
        let read: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
        assert_eq!(read, again.row(s).unwrap(), "CSV numbers read back exactly");
    }
}

#[test]
fn the_groups_asked_for_are_the_columns_written() {
    let eom = eom();
    let base = Table::new(&eom, &[tip()], Columns::BASE).unwrap();
    assert_eq!(base.names().len(), 8);
    assert_eq!(base.names()[1], "theta_rad");
    let bodies = Table::new(&eom, &[], Columns::BASE.with(ColumnGroup::Bodies)).unwrap();
    assert_eq!(bodies.names().len(), 8 + 2 * 3);
    let loads = Table::new(&eom, &[], Columns::default()).unwrap();
    assert_eq!(loads.names().len(), 8 + 2 * 2);
    let bad = NamedPoint {
        body: BodyId::new(9),
        ..tip()
    };
    assert!(Table::new(&eom, &[bad], Columns::BASE).is_err());
}

#[test]
fn a_slider_input_names_its_units_in_metres() {
    // A slider-crank driven at its slider: θ is the slide, m.
    let (r, l, theta) = (0.02, 0.08, 0.3_f64);
    let rod_angle = -(r * theta.sin() / l).asin();
    let x = r * theta.cos() + l * rod_angle.cos();
    let mut b = PlanarBuilder::new();
    let g = BodyId::GROUND;
    let (crank, rod, slider) = (
        b.body("crank", theta),
        b.body("rod", rod_angle),
        b.body("slider", 0.0),
    );
    b.revolute(g, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(r, 0.0), rod, Vec2::zeros());
    b.revolute(rod, Vec2::new(l, 0.0), slider, Vec2::zeros());
    let slide = b.prismatic(
        g,
        Vec2::zeros(),
        Vec2::new(1.0, 0.0),
        slider,
        Vec2::zeros(),
        x,
    );
    b.input(slide, x);
    let pl = b.build().unwrap();
    let eom = GeneralisedEom::new(pl, common::slider_crank_masses(r, l))
        .unwrap()
        .with_load(Gravity::down(9.81).unwrap())
        .unwrap();
    let table = Table::new(&eom, &[], Columns::ALL).unwrap();
    let names = table.names();
    for n in [
        "theta_m",
        "omega_m_s",
        "alpha_m_s2",
        "drive_N",
        "moment_gravity_N",
    ] {
        assert!(names.iter().any(|m| m == n), "{n}: {names:?}");
    }
    assert!(
        names
            .iter()
            .any(|n| n == &format!("joint{}_moment_Nm", slide.index())),
        "{names:?}"
    );
}
