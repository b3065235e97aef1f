//! Branch continuity near a toggle (issues 2 and 6): a Grashof crank–rocker built within
//! ε of the change-point four-bar (2, 1, 2, 1) has its transmission angle pass within
//! about √ε of zero at θ = 0, where the open assembly turns sharply and the crossed one
//! runs nearly parallel to where the open one came from. Driving across θ = 0 in one
//! solve is the classic place for a solver to hop silently onto the other assembly.

use linkdyn::{reference, Assembly, Error, FourBar, Linkage, PlanarLinkage, SolveMethod};
use linkdyn::{Configuration, SolverOptions};
use std::f64::consts::{PI, TAU};

fn near_change_point(eps: f64, theta0: f64) -> (PlanarLinkage, FourBar) {
    reference::four_bar(2.0, 1.0, 2.0, 1.0 + eps, Assembly::Open, theta0).unwrap()
}

fn forced_newton(pl: &PlanarLinkage, singular_ratio: f64) -> PlanarLinkage {
    pl.clone().with_options(SolverOptions {
        method: SolveMethod::Newton,
        singular_ratio,
        ..Default::default()
    })
}

/// Largest wrapped angle difference of the moving bodies.
fn angle_error(a: &Configuration, b: &Configuration) -> f64 {
    (1..4)
        .map(|i| ((a.body(i).angle - b.body(i).angle + PI).rem_euclid(TAU) - PI).abs())
        .fold(0.0, f64::max)
}

/// With ε = 1e-3 the Newton path used to land on the crossed assembly at θ = 0.3 with
/// no error (rocker 1.16 rad off): the Taylor check passed because the wrong branch is
/// smooth too. The sign of det Φ_q now flags it, the step is halved, and the path follows
/// the open assembly.
#[test]
fn newton_path_stays_on_its_branch_across_a_near_toggle() {
    let (pl, fb) = near_change_point(1e-3, -0.3);
    let nw = forced_newton(&pl, SolverOptions::default().singular_ratio);
    let mut cfg = nw.solve_new(-0.3).unwrap();
    nw.solve(0.3, &mut cfg).unwrap();
    let err = angle_error(&cfg, &fb.solve_new(0.3).unwrap());
    assert!(err < 1e-10, "off the open assembly by {err} rad");
}

/// With ε = 1e-10 the sharp turn is narrower than the smallest halved step: the Newton
/// path cannot follow and says so. (With the default singular threshold the same place
/// is reported as a dead point, `Error::Singular`; a looser threshold leaves the branch
/// jump as the diagnosis.)
#[test]
fn newton_path_reports_a_branch_jump_it_cannot_resolve() {
    let (pl, _) = near_change_point(1e-10, -0.3);
    let nw = forced_newton(&pl, 1e12);
    let mut cfg = nw.solve_new(-0.3).unwrap();
    let r = nw.solve(0.3, &mut cfg);
    assert!(matches!(r, Err(Error::BranchJump { .. })), "{r:?}");
    let r = forced_newton(&pl, 1e9).solve_new(0.3);
    assert!(matches!(r, Err(Error::Singular { .. })), "{r:?}");
}

/// The dyad path at the same place: the branch is the sign of (Q − P) × (C − P), kept
/// from the first assembly, so one solve across θ = 0 lands on the open assembly, and so
/// does every small step through the turn.
#[test]
fn dyad_path_keeps_its_branch_across_the_same_near_toggle() {
    let (pl, fb) = near_change_point(1e-10, -0.3);
    assert!(pl.is_structural());
    let mut cfg = pl.solve_new(-0.3).unwrap();
    pl.solve(0.3, &mut cfg).unwrap();
    assert!(angle_error(&cfg, &fb.solve_new(0.3).unwrap()) < 1e-12);
    let mut cfg = pl.solve_new(-1e-3).unwrap();
    for k in 0..=200 {
        let th = -1e-3 + 1e-5 * k as f64;
        pl.solve(th, &mut cfg).unwrap();
        let err = angle_error(&cfg, &fb.solve_new(th).unwrap());
        assert!(err < 1e-9, "θ = {th}: {err} rad");
        assert!(pl.residual(&cfg) < 1e-12);
    }
}
