//! The torque that drives the textbook crank–rocker (ground 0.10, crank 0.03, coupler 0.09,
//! rocker 0.07 m; uniform steel-like bars of 0.1, 0.3 and 0.2 kg; gravity) at a constant
//! 30 rad/s over one turn, and the pin forces, by `linkdyn::forces`.
//!
//! Output: CSV on stdout, one row per degree of crank angle —
//! `theta_deg, torque_Nm, pin_A_N, pin_B_N, pin_C_N, pin_D_N, shaking_x_N, shaking_y_N,
//! shaking_moment_Nm` (pins A crank bearing, B crank pin, C coupler–rocker, D rocker
//! pivot; shaking moment about the crank axis A) — and a one-line summary on stderr.
//!
//! Run: `cargo run --example four_bar_forces > forces.csv`

use linkdyn::forces::ForceAnalysis;
use linkdyn::{reference, Assembly, GeneralisedEom, Gravity, Linkage, MassProperties, Vec2};

fn main() -> Result<(), linkdyn::Error> {
    let (r2, r3, r4) = (0.03, 0.09, 0.07);
    let (linkage, _) = reference::four_bar(0.10, r2, r3, r4, Assembly::Open, 0.0)?;
    let bar = |m: f64, l: f64| MassProperties::uniform_bar(m, Vec2::zeros(), Vec2::new(l, 0.0));
    let masses = vec![
        MassProperties::massless(),
        bar(0.1, r2)?,
        bar(0.3, r3)?,
        bar(0.2, r4)?,
    ];
    let eom = GeneralisedEom::new(linkage, masses)?.with_load(Gravity::down(9.81)?)?;
    let forces = ForceAnalysis::new(&eom)?;
    let omega = 30.0; // rad/s, constant: θ̈ = 0
    let mut cfg = eom.linkage().configuration();
    let mut r = forces.workspace();
    println!("theta_deg,torque_Nm,pin_A_N,pin_B_N,pin_C_N,pin_D_N,shaking_x_N,shaking_y_N,shaking_moment_Nm");
    let mut peak_torque = (0.0f64, 0.0);
    let mut peak_pin = [(0.0f64, 0.0); 4];
    let mut mean_torque = 0.0;
    let n = 360;
    for k in 0..n {
        let theta_deg = k as f64;
        eom.linkage().solve(theta_deg.to_radians(), &mut cfg)?;
        forces.reactions_into(0.0, omega, 0.0, &cfg, &mut r)?;
        let t = r.drive();
        mean_torque += t / n as f64;
        if t.abs() > peak_torque.0.abs() {
            peak_torque = (t, theta_deg);
        }
        let pins: Vec<f64> = r.joints().iter().map(|j| j.magnitude()).collect();
        for (p, &f) in peak_pin.iter_mut().zip(&pins) {
            if f > p.0 {
                *p = (f, theta_deg);
            }
        }
        let s = r.shaking_force();
        println!(
            "{theta_deg},{t:.9},{:.9},{:.9},{:.9},{:.9},{:.9},{:.9},{:.9}",
            pins[0],
            pins[1],
            pins[2],
            pins[3],
            s.x,
            s.y,
            r.shaking_moment()
        );
    }
    eprintln!(
        "crank-rocker at {omega} rad/s: peak torque {:.4} N·m at {}°, mean {:.2e} N·m; peak pin forces A {:.2} N at {}°, B {:.2} N at {}°, C {:.2} N at {}°, D {:.2} N at {}°",
        peak_torque.0,
        peak_torque.1,
        mean_torque,
        peak_pin[0].0,
        peak_pin[0].1,
        peak_pin[1].0,
        peak_pin[1].1,
        peak_pin[2].0,
        peak_pin[2].1,
        peak_pin[3].0,
        peak_pin[3].1
    );
    Ok(())
}
