//! Prints the kinematics of the textbook crank–rocker (ground 0.10, crank 0.03, coupler
//! 0.09, rocker 0.07 m) over one crank turn, solved by the generic solver, as CSV:
//! θ (rad), coupler and rocker angles (rad), their h (rad/rad) and h′ (rad/rad²).

use linkdyn::{reference, Assembly, Linkage};

fn main() -> Result<(), linkdyn::Error> {
    let (linkage, _closed) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0)?;
    let mut cfg = linkage.configuration();
    println!("theta,phi_coupler,phi_rocker,h_coupler,h_rocker,h_coupler_prime,h_rocker_prime");
    for k in 0..=360 {
        let theta = (k as f64).to_radians();
        linkage.solve(theta, &mut cfg)?;
        let (c, r) = (cfg.body(2), cfg.body(3));
        println!(
            "{theta:.6},{:.9},{:.9},{:.9},{:.9},{:.9},{:.9}",
            c.angle, r.angle, c.h, r.h, c.h_prime, r.h_prime
        );
    }
    Ok(())
}
