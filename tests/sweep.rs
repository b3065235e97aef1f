//! `sweep`: results equal the sequential loop's, in input order, with or without threads.

use linkdyn::sweep::{sweep, sweep_grid, sweep_with, Axis, ParameterGrid};
use linkdyn::{Assembly, Error, FourBar, Linkage};

/// A non-trivial per-item computation: the coupler angle of a four-bar at θ = 1 rad.
fn coupler_angle(r2: f64) -> Result<f64, Error> {
    let m = FourBar::new(0.1, r2, 0.09, 0.08, Assembly::Open)?;
    Ok(m.solve_new(1.0)?.bodies()[2].angle)
}

#[test]
fn sweep_equals_the_sequential_loop_in_order() {
    let params: Vec<f64> = (0..2000).map(|i| 0.01 + 1e-4 * i as f64).collect();
    let seq: Vec<_> = params.iter().map(|&r| coupler_angle(r)).collect();
    let par = sweep(&params, |&r| coupler_angle(r));
    assert_eq!(par.len(), seq.len());
    for (i, (a, b)) in par.iter().zip(&seq).enumerate() {
        match (a, b) {
            (Ok(x), Ok(y)) => assert_eq!(x.to_bits(), y.to_bits(), "item {i}"),
            (Err(x), Err(y)) => assert_eq!(x.to_string(), y.to_string(), "item {i}"),
            _ => panic!("item {i}: {a:?} vs {b:?}"),
        }
    }
    // Some crank lengths assemble and some do not: both kinds of result are in order.
    assert!(seq.iter().any(|r| r.is_ok()) && seq.iter().any(|r| r.is_err()));
}

#[test]
fn sweep_with_reuses_a_workspace_and_keeps_order() {
    let linkage = FourBar::new(0.1, 0.03, 0.09, 0.08, Assembly::Open).unwrap();
    let thetas: Vec<f64> = (0..3000).map(|i| 1e-3 * i as f64).collect();
    let seq: Vec<f64> = thetas
        .iter()
        .map(|&t| linkage.solve_new(t).unwrap().bodies()[3].h)
        .collect();
    let par = sweep_with(
        &thetas,
        || linkage.configuration(),
        |cfg, &t| {
            // A fresh solve at every item: the workspace's previous state must not matter.
            cfg.invalidate();
            linkage.solve(t, cfg).unwrap();
            cfg.bodies()[3].h
        },
    );
    let same = par
        .iter()
        .zip(&seq)
        .all(|(a, b)| a.to_bits() == b.to_bits());
    assert!(same);
}

#[test]
fn grid_enumerates_last_axis_fastest() {
    let grid = ParameterGrid::new()
        .axis(Axis::new("a", vec![1.0, 2.0]).unwrap())
        .unwrap()
        .axis(Axis::linspace("b", 10.0, 30.0, 3).unwrap())
        .unwrap();
    assert_eq!(grid.len(), 6);
    assert_eq!(grid.dimension(), 2);
    assert_eq!(grid.point(0), Some(vec![1.0, 10.0]));
    assert_eq!(grid.point(1), Some(vec![1.0, 20.0]));
    assert_eq!(grid.point(3), Some(vec![2.0, 10.0]));
    assert_eq!(grid.point(5), Some(vec![2.0, 30.0]));
    assert_eq!(grid.point(6), None);
    let all = sweep_grid(&grid, |p| p.to_vec());
    let expected: Vec<Vec<f64>> = (0..6).map(|i| grid.point(i).unwrap()).collect();
    assert_eq!(all, expected);
}

#[test]
fn bad_axes_are_typed_errors() {
    assert!(matches!(
        Axis::new("empty", vec![]),
        Err(Error::InvalidParameter { .. })
    ));
    let e = Axis::new("r2", vec![1.0, f64::NAN]).unwrap_err();
    assert!(e.to_string().contains("r2"), "{e}");
    assert!(Axis::linspace("n0", 0.0, 1.0, 0).is_err());
    assert!(Axis::linspace("inf", 0.0, f64::INFINITY, 3).is_err());
    let huge = Axis::new("huge", vec![0.0; 1 << 20]).unwrap();
    let g = ParameterGrid::new()
        .axis(huge.clone())
        .and_then(|g| g.axis(huge.clone()))
        .and_then(|g| g.axis(huge.clone()))
        .and_then(|g| g.axis(huge.clone()));
    assert!(matches!(g, Err(Error::InvalidParameter { .. })));
    assert!(ParameterGrid::new().is_empty());
}
