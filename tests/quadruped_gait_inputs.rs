#![cfg(feature = "quadruped")]
//! `kinematic_gait` with bad arguments: typed errors, no endless loop, no capacity panic.
use linkdyn::quadruped::{
    kinematic_gait, CrankArrangement, LegDimensions, Machine, MassAssumptions,
};
use linkdyn::Error;

fn machine() -> Machine {
    Machine::new(
        LegDimensions::design_n(),
        CrankArrangement::A,
        MassAssumptions::default(),
    )
    .unwrap()
}

#[test]
fn gait_with_bad_turns_or_step_is_a_typed_error() {
    let m = machine();
    for (theta0, turns, step) in [
        (0.0, 1.0, 0.0),
        (0.0, 1.0, -0.01),
        (0.0, 1.0, f64::NAN),
        (0.0, f64::INFINITY, 0.01),
        (0.0, -1.0, 0.01),
        (f64::NAN, 1.0, 0.01),
        (0.0, 1e6, 1e-6),
    ] {
        let r = kinematic_gait(&m, theta0, turns, step);
        assert!(
            matches!(r, Err(Error::InvalidParameter { .. })),
            "θ0 {theta0}, turns {turns}, step {step}: {r:?}"
        );
    }
}

#[test]
fn gait_far_from_zero_locates_its_switches_and_ends() {
    // At |θ| = 1e5 rad the spacing of f64 (1.5e-11) is coarser than the bisection's 1e-12.
    let m = machine();
    let far = -1e5 * std::f64::consts::TAU;
    let near = kinematic_gait(&m, 0.0, 1.0, 1f64.to_radians()).unwrap();
    let g = kinematic_gait(&m, far, 1.0, 1f64.to_radians()).unwrap();
    assert_eq!(g.switches.len(), near.switches.len());
    assert!((g.advance_per_turn() - near.advance_per_turn()).abs() < 1e-6);
}
