//! The generic solver agrees with the closed forms on random mechanisms over full turns.

use linkdyn::{reference, Assembly, BodyKinematics, Configuration, Linkage, Vec2};
use proptest::prelude::*;
use std::f64::consts::{PI, TAU};

/// Difference of two angles, wrapped to (−π, π].
fn dangle(a: f64, b: f64) -> f64 {
    (a - b + PI).rem_euclid(TAU) - PI
}

/// Mixed absolute/relative tolerance 1e-10·(1 + |want|).
fn close(got: f64, want: f64) -> bool {
    (got - want).abs() <= 1e-10 * (1.0 + want.abs())
}

fn close_v(got: Vec2, want: Vec2) -> bool {
    close(got.x, want.x) && close(got.y, want.y)
}

fn assert_same(g: &Configuration, c: &Configuration, point: Vec2, th: f64) {
    for (i, (x, y)) in g.bodies().iter().zip(c.bodies()).enumerate() {
        let (x, y): (&BodyKinematics, &BodyKinematics) = (x, y);
        assert!(dangle(x.angle, y.angle).abs() < 1e-10, "φ{i} at {th}");
        assert!(close(x.h, y.h), "h{i} at {th}: {} vs {}", x.h, y.h);
        assert!(
            close(x.h_prime, y.h_prime),
            "h'{i} at {th}: {} vs {}",
            x.h_prime,
            y.h_prime
        );
        let (px, py) = (x.point(point), y.point(point));
        assert!(close_v(px.position, py.position), "r{i} at {th}");
        assert!(close_v(px.h, py.h), "h_g{i} at {th}");
        assert!(close_v(px.h_prime, py.h_prime), "h_g'{i} at {th}");
    }
}

fn assembly(open: bool) -> Assembly {
    if open {
        Assembly::Open
    } else {
        Assembly::Crossed
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Grashof crank–rockers: crank r2 the shortest, s + l < p + q with a margin of 5 % of
    /// l (keeps the transmission angle away from 0 and π).
    #[test]
    fn generic_four_bar_matches_closed_form_over_a_turn(
        r1 in 0.05f64..0.5, r3 in 0.05f64..0.5, r4 in 0.05f64..0.5,
        crank_frac in 0.05f64..1.0, open in any::<bool>(), theta0 in -PI..PI,
        u in -1.0f64..1.0, v in -1.0f64..1.0, dir in prop::sample::select(vec![1.0, -1.0]),
    ) {
        let longest = r1.max(r3).max(r4);
        let others = r1 + r3 + r4 - longest;
        let r2_max = (others - longest - 0.05 * longest).min(r1.min(r3).min(r4));
        prop_assume!(r2_max > 0.005);
        let r2 = crank_frac * r2_max;
        let (pl, fb) = reference::four_bar(r1, r2, r3, r4, assembly(open), theta0).unwrap();
        prop_assert_eq!(fb.grashof(), linkdyn::GrashofClass::CrankRocker);
        let point = Vec2::new(u, v) * longest;
        let mut cfg = pl.configuration();
        for k in 0..=180 {
            let th = theta0 + dir * k as f64 * TAU / 180.0;
            pl.solve(th, &mut cfg).unwrap();
            assert_same(&cfg, &fb.solve_new(th).unwrap(), point, th);
        }
    }

    /// Offset slider-cranks with rod > crank + |offset| (full turn), both assemblies.
    #[test]
    fn generic_slider_crank_matches_closed_form_over_a_turn(
        crank in 0.01f64..0.2, rod_extra in 0.1f64..3.0, offset_frac in -0.9f64..0.9,
        open in any::<bool>(), theta0 in -PI..PI, u in -1.0f64..1.0, v in -1.0f64..1.0,
    ) {
        let rod = crank * (1.0 + rod_extra) / (1.0 - offset_frac.abs()).max(0.1);
        let offset = offset_frac * (rod - crank);
        let (pl, sc) = reference::slider_crank(crank, rod, offset, assembly(open), theta0).unwrap();
        let point = Vec2::new(u, v) * rod;
        let mut cfg = pl.configuration();
        for k in 0..=180 {
            let th = theta0 - k as f64 * TAU / 180.0;
            pl.solve(th, &mut cfg).unwrap();
            assert_same(&cfg, &sc.solve_new(th).unwrap(), point, th);
        }
    }
}

#[test]
fn generic_four_bar_matches_closed_form_over_many_small_steps() {
    let (pl, fb) = reference::four_bar(0.1, 0.03, 0.09, 0.07, Assembly::Open, 0.3).unwrap();
    let mut cfg = pl.configuration();
    for k in 0..=720 {
        let th = 0.3 + k as f64 * 0.05;
        pl.solve(th, &mut cfg).unwrap();
        assert_same(&cfg, &fb.solve_new(th).unwrap(), Vec2::new(0.02, 0.01), th);
        assert!(pl.residual(&cfg) < 1e-12);
    }
}

/// The closed forms name their bodies as the generic linkages `reference` builds for them
/// do (the names a drawing, a table or a CSV column shows).
#[test]
fn closed_forms_name_their_bodies() {
    let (pl, fb) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.5).unwrap();
    let (sl, sc) = reference::slider_crank(0.03, 0.10, 0.01, Assembly::Open, 0.5).unwrap();
    for (generic, closed, names) in [
        (
            &pl,
            &fb as &dyn Linkage,
            ["ground", "crank", "coupler", "rocker"],
        ),
        (
            &sl,
            &sc as &dyn Linkage,
            ["ground", "crank", "rod", "slider"],
        ),
    ] {
        assert_eq!(closed.body_count(), names.len());
        for (i, name) in names.iter().enumerate() {
            assert_eq!(closed.body_name(i), *name);
            assert_eq!(generic.body_name(i), *name);
        }
    }
}
