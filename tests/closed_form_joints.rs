//! The closed-form `FourBar` and `SliderCrank` show their joints like the generic linkage:
//! force analysis and drawing work on them and agree with their generic twins.

use linkdyn::draw;
use linkdyn::forces::ForceAnalysis;
use linkdyn::{
    reference, Assembly, Configuration, GeneralisedEom, Gravity, Linkage, MassProperties, Torque,
    TorqueLaw, Vec2,
};

fn masses() -> Vec<MassProperties> {
    let bar = |m: f64, l: f64| MassProperties::uniform_bar(m, Vec2::zeros(), Vec2::new(l, 0.0));
    vec![
        MassProperties::massless(),
        bar(0.1, 0.03).unwrap(),
        bar(0.3, 0.09).unwrap(),
        MassProperties::new(0.2, Vec2::new(0.02, 0.005), 1e-4).unwrap(),
    ]
}

fn with_loads<L: Linkage>(linkage: L) -> GeneralisedEom<L> {
    GeneralisedEom::new(linkage, masses())
        .unwrap()
        .with_load(Gravity::on_slope(9.81, 0.2).unwrap())
        .unwrap()
        .with_load(Torque::new(1, 0, TorqueLaw::Constant(0.3)).unwrap())
        .unwrap()
}

/// Every joint's force and moment, the drive and the shaking force and moment of both
/// twins agree to 1e-9 (relative to the largest force) over a turn.
fn same_reactions<A: Linkage, B: Linkage>(closed: A, generic: B, theta0: f64) {
    let (ec, eg) = (with_loads(closed), with_loads(generic));
    let (fc, fg) = (
        ForceAnalysis::new(&ec).unwrap(),
        ForceAnalysis::new(&eg).unwrap(),
    );
    let (mut cc, mut cg): (Configuration, Configuration) =
        (ec.linkage().configuration(), eg.linkage().configuration());
    for k in 0..36 {
        let th = theta0 + k as f64 * 10f64.to_radians();
        let rc = fc.solve(0.0, th, 20.0, -3.0, &mut cc).unwrap();
        let rg = fg.solve(0.0, th, 20.0, -3.0, &mut cg).unwrap();
        let scale = rg
            .joints()
            .iter()
            .map(|j| j.force.norm())
            .fold(1e-9, f64::max);
        assert_eq!(rc.joints().len(), rg.joints().len());
        for (i, (a, b)) in rc.joints().iter().zip(rg.joints()).enumerate() {
            assert!(
                (a.force - b.force).norm() <= 1e-9 * scale,
                "joint {i} at {th}: {:?} vs {:?}",
                a.force,
                b.force
            );
            assert!((a.moment - b.moment).abs() <= 1e-9 * scale * 0.1);
        }
        assert!((rc.drive() - rg.drive()).abs() <= 1e-9 * (1.0 + rg.drive().abs()));
        assert!((rc.shaking_force() - rg.shaking_force()).norm() <= 1e-9 * scale);
        assert!((rc.shaking_moment() - rg.shaking_moment()).abs() <= 1e-9 * scale);
    }
}

#[test]
fn closed_form_four_bar_reactions_equal_the_generic_ones() {
    let (generic, closed) =
        reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).unwrap();
    same_reactions(closed, generic, 0.0);
}

#[test]
fn closed_form_slider_crank_reactions_equal_the_generic_ones() {
    let (generic, closed) = reference::slider_crank(0.03, 0.09, 0.01, Assembly::Open, 0.0).unwrap();
    same_reactions(closed, generic, 0.0);
}

#[test]
fn closed_form_linkages_draw_like_their_generic_twins() {
    let (generic, closed) =
        reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.4).unwrap();
    let (a, b) = (
        draw::svg(&closed, &closed.solve_new(0.4).unwrap()).unwrap(),
        draw::svg(&generic, &generic.solve_new(0.4).unwrap()).unwrap(),
    );
    // Coordinates are written to 0.01 mm and the two solutions agree to 1e-10 m.
    assert_eq!(a, b);
    let (generic, closed) = reference::slider_crank(0.03, 0.09, 0.01, Assembly::Open, 0.4).unwrap();
    let (a, b) = (
        draw::svg(&closed, &closed.solve_new(1.1).unwrap()).unwrap(),
        draw::svg(&generic, &generic.solve_new(1.1).unwrap()).unwrap(),
    );
    assert_eq!(a, b);
}
