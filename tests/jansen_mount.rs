//! `reference::add_jansen_leg`: a leg mounted mirrored and with a crank phase follows the
//! closed-form `JansenDimensions::pose` over a turn, and bad mounts are typed errors.
use linkdyn::linkage::{BodyId, PlanarBuilder};
use linkdyn::reference::{add_jansen_leg, JansenDimensions, LegMirror, LegMount};
use linkdyn::{Error, Linkage, Vec2};

fn mount(mirror: LegMirror, crank_phase: f64, crank: BodyId) -> LegMount<'static> {
    LegMount {
        frame: BodyId::GROUND,
        crank,
        mirror,
        crank_phase,
        frame_angle: 0.0,
        label: "",
    }
}

#[test]
fn mirrored_phased_leg_follows_the_closed_form_over_a_turn() {
    let dims = JansenDimensions::default();
    let phase = 0.7;
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", 0.0);
    let a = b.revolute(BodyId::GROUND, Vec2::zeros(), crank, Vec2::zeros());
    let leg = add_jansen_leg(
        &mut b,
        &dims,
        &mount(LegMirror::Mirrored, phase, crank),
        0.0,
    )
    .unwrap();
    b.input(a, 0.0);
    let linkage = b.build().unwrap();
    assert_eq!(linkage.body_count(), 8);
    assert_eq!(linkage.topology().mobility(), 1);
    let mut cfg = linkage.configuration();
    for k in 0..=72 {
        let th = -(k as f64) * 5f64.to_radians();
        linkage.solve(th, &mut cfg).unwrap();
        let p = dims.pose(LegMirror::Mirrored, th + phase).unwrap();
        for (name, point, expected) in [
            ("b", leg.b, p.b),
            ("c", leg.c, p.c),
            ("d", leg.d, p.d),
            ("e", leg.e, p.e),
            ("f", leg.f, p.f),
            ("g", leg.g, p.g),
            ("foot", leg.foot, p.foot),
        ] {
            let got = point.kinematics(&cfg).position;
            assert!(
                (got - expected).norm() < 1e-12,
                "{name} at θ = {th}: {got} vs {expected}"
            );
        }
        assert!(p.d.x < 0.0, "mirrored hip pivot at {}", p.d);
    }
}

#[test]
fn bad_mounts_are_typed_errors() {
    let dims = JansenDimensions::default();
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", 0.0);
    let r = add_jansen_leg(
        &mut b,
        &dims,
        &mount(LegMirror::AsGiven, f64::NAN, crank),
        0.0,
    );
    assert!(matches!(r, Err(Error::InvalidParameter { .. })), "{r:?}");
    let r = add_jansen_leg(
        &mut b,
        &dims,
        &mount(LegMirror::AsGiven, 0.0, crank),
        f64::INFINITY,
    );
    assert!(matches!(r, Err(Error::InvalidParameter { .. })), "{r:?}");
    let short = JansenDimensions { r3: 0.005, ..dims };
    let r = add_jansen_leg(&mut b, &short, &mount(LegMirror::AsGiven, 0.0, crank), 0.0);
    assert!(matches!(r, Err(Error::ClosureFailed { .. })), "{r:?}");
}
