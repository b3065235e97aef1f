//! h and h′ (bodies and points) against central finite differences of solved positions.

use linkdyn::reference::{self, BodyPoint};
use linkdyn::walking::jansen;
use linkdyn::{Assembly, BodyId, Configuration, InputRange, Linkage, PlanarLinkage, Vec2};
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
            body: BodyId::new(i),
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
        // Some of these dimensions cannot assemble at θ = 0 (|r3 − r4| > |BD|): skip them.
        let built = reference::four_bar(r1, r2, r3, r4, asm, 0.0);
        prop_assume!(built.is_ok());
        let (pl, closed) = built.unwrap();
        // A non-Grashof crank swings between ±max_abs around θ = 0 (where it was
        // assembled): beyond, the loop cannot close and there is nothing to check. Near the
        // limit h grows like 1/√Δθ and the differences' truncation errors like Δθ^(−5/2)
        // and Δθ^(−7/2): keep 0.3 rad away, where they are good to the tolerances above
        // (nearer the limit, `non_grashof_crank_past_its_limit_is_a_typed_error` checks
        // against the closed form instead).
        if let InputRange::Limited { max_abs, .. } = closed.input_range() {
            prop_assume!(th.abs() < max_abs - 0.3);
        }
        // Likewise near a toggle of a Grashof linkage that only just rotates (coupler and
        // rocker nearly aligned, sin μ → 0): tests/closed_form.rs covers those exactly.
        prop_assume!(closed.transmission_angle(th).is_ok_and(|mu| mu.sin() > 0.25));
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
        let leg = jansen::jansen_leg(&Default::default(), 0.0).unwrap();
        check_fd(&leg.linkage, th, &[leg.foot, leg.b, leg.c, leg.e, leg.f, leg.g]);
    }
}

/// The case proptest once found: a non-Grashof crank driven past its input limit. Inside
/// the range the coefficients check out; past it the solve is a typed error, not a panic.
#[test]
fn non_grashof_crank_past_its_limit_is_a_typed_error() {
    let (r1, r2, r3, r4) = (
        0.117_920_807_030_453_13,
        0.028_901_855_687_093_154,
        0.08,
        0.06,
    );
    let (pl, closed) = reference::four_bar(r1, r2, r3, r4, Assembly::Crossed, 0.0).unwrap();
    let InputRange::Limited { min_abs, max_abs } = closed.input_range() else {
        panic!("s + l = {} > p + q = {}: not Grashof", r2 + r1, r3 + r4);
    };
    assert_eq!(min_abs, 0.0);
    // 0.02 rad from the limit, finite differences are too coarse: the closed form is the
    // reference there.
    let th = -(max_abs - 0.02);
    let (g, c) = (pl.solve_new(th).unwrap(), closed.solve_new(th).unwrap());
    for i in 1..4 {
        let (a, b) = (g.body(i), c.body(i));
        assert!(
            (a.h - b.h).abs() < 1e-9 * (1.0 + b.h.abs()),
            "h{i}: {} vs {}",
            a.h,
            b.h
        );
        assert!(
            (a.h_prime - b.h_prime).abs() < 1e-9 * (1.0 + b.h_prime.abs()),
            "h'{i}: {} vs {}",
            a.h_prime,
            b.h_prime
        );
    }
    // Past the limit the closure failure names it (issue 14, item 5).
    let past = pl.solve_new(-2.543_980_658_543_138_6);
    let named = match &past {
        Err(linkdyn::Error::OutOfRange { limit, source, .. }) => {
            matches!(**source, linkdyn::Error::ClosureFailed { .. })
                && (limit + max_abs).abs() < 1e-12
        }
        Err(linkdyn::Error::Singular { .. }) => true,
        _ => false,
    };
    assert!(named, "{past:?}");
}
