//! h and h′ (bodies and points) against central finite differences of solved positions.

use linkdyn::reference::{self, BodyPoint};
use linkdyn::{Assembly, BodyId, Configuration, Linkage, PlanarLinkage, Vec2};
use proptest::prelude::*;
use std::f64::consts::PI;

/// Checks every body's h, h′ and the point's h_g, h_g′ at θ against central differences
/// of positions solved at θ ± δ (continuing from the solution at θ).
fn check_fd(pl: &PlanarLinkage, th: f64, extra: &[BodyPoint]) {
    let cfg = pl.solve_new(th).unwrap();
    let at = |t: f64| -> Configuration {
        let mut c = cfg.clone();
        pl.solve(t, &mut c).unwrap();
        c
    };
    // δ balances truncation (δ²) against the solver's round-off (~1e-13 m / δ or / δ²).
    let (d1, d2) = (1e-4, 1e-3);
    let (p1, m1, p2, m2) = (at(th + d1), at(th - d1), at(th + d2), at(th - d2));
    let scale = pl.length_scale();
    for i in 1..pl.body_count() {
        let k = cfg.body(i);
        let h_fd = (p1.body(i).angle - m1.body(i).angle) / (2.0 * d1);
        let hp_fd = (p2.body(i).angle - 2.0 * k.angle + m2.body(i).angle) / (d2 * d2);
        assert!(
            (k.h - h_fd).abs() < 1e-7 * (1.0 + k.h.abs()),
            "h{i} at {th}: {} vs {h_fd}",
            k.h
        );
        assert!(
            (k.h_prime - hp_fd).abs() < 1e-5 * (1.0 + k.h_prime.abs()),
            "h'{i} at {th}: {} vs {hp_fd}",
            k.h_prime
        );
        // Sharper: h′ against the central difference of the solved h.
        let hp_fd1 = (p1.body(i).h - m1.body(i).h) / (2.0 * d1);
        assert!(
            (k.h_prime - hp_fd1).abs() < 1e-7 * (1.0 + k.h_prime.abs()),
            "h'{i} at {th}: {} vs {hp_fd1} (from h)",
            k.h_prime
        );
    }
    let mut points: Vec<BodyPoint> = extra.to_vec();
    for i in 1..pl.body_count() {
        points.push(BodyPoint {
            body: BodyId(i),
            local: Vec2::new(0.7, -0.4) * scale,
        });
    }
    for p in points {
        let k = p.kinematics(&cfg);
        let pos = |c: &Configuration| p.kinematics(c).position;
        let h_fd = (pos(&p1) - pos(&m1)) / (2.0 * d1);
        let hp_fd = (pos(&p2) - 2.0 * k.position + pos(&m2)) / (d2 * d2);
        assert!(
            (k.h - h_fd).norm() < 1e-7 * (scale + k.h.norm()),
            "h_g at {th}: {} vs {h_fd}",
            k.h
        );
        assert!(
            (k.h_prime - hp_fd).norm() < 1e-5 * (scale + k.h_prime.norm()),
            "h_g' at {th}: {:?} vs {hp_fd:?}",
            k.h_prime
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn four_bar_and_slider_crank_coefficients_match_finite_differences(
        r1 in 0.08f64..0.12, r3 in 0.08f64..0.11, r4 in 0.06f64..0.08, r2 in 0.01f64..0.035,
        open in any::<bool>(), th in -PI..PI, e in -0.02f64..0.02,
    ) {
        let asm = if open { Assembly::Open } else { Assembly::Crossed };
        let (pl, _) = reference::four_bar(r1, r2, r3, r4, asm, 0.0).unwrap();
        check_fd(&pl, th, &[]);
        let (pl, _) = reference::slider_crank(r2, r3, e, asm, 0.0).unwrap();
        check_fd(&pl, th, &[]);
    }

    #[test]
    fn six_bar_coefficients_match_finite_differences(th in -PI..PI, th0 in -PI..PI) {
        for sb in [reference::watt_six_bar(th0).unwrap(), reference::stephenson_six_bar(th0).unwrap()] {
            check_fd(&sb.linkage, th, &[sb.coupler_point]);
        }
    }

    #[test]
    fn jansen_leg_coefficients_match_finite_differences(th in -PI..PI) {
        let leg = reference::jansen_leg(&Default::default(), 0.0).unwrap();
        check_fd(&leg.linkage, th, &[leg.foot, leg.b, leg.c, leg.e, leg.f, leg.g]);
    }
}
