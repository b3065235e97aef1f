//! The structural (dyad) path equals the Newton path on the same mechanisms: positions,
//! h and h′ of every coordinate and body to 1e-12.

use linkdyn::walking::jansen;
use linkdyn::{
    reference, Assembly, BodyId, Configuration, Linkage, PlanarBuilder, PlanarLinkage, SolveMethod,
    SolverOptions, Vec2,
};
use proptest::prelude::*;
use std::f64::consts::{PI, TAU};

fn newton(pl: &PlanarLinkage) -> PlanarLinkage {
    pl.clone().with_options(SolverOptions {
        method: SolveMethod::Newton,
        ..*pl.options()
    })
}

/// |a − b| ≤ 1e-12·(1 + |b|): absolute for angles and lengths of order one, relative for
/// large coefficients near a poor transmission angle.
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + b.abs())
}

fn assert_same(d: &Configuration, n: &Configuration, what: &str) {
    assert_eq!(d.theta(), n.theta());
    let pairs = [
        (d.coordinates(), n.coordinates(), "q"),
        (d.coordinates_h(), n.coordinates_h(), "q′"),
        (d.coordinates_h_prime(), n.coordinates_h_prime(), "q″"),
    ];
    for (a, b, name) in pairs {
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(
                close(*x, *y),
                "{what}: {name}[{i}] {x} vs {y} at θ = {}",
                d.theta()
            );
        }
    }
    for (i, (x, y)) in d.bodies().iter().zip(n.bodies()).enumerate() {
        for (a, b) in [
            (x.origin, y.origin),
            (x.origin_h, y.origin_h),
            (x.origin_h_prime, y.origin_h_prime),
        ] {
            assert!(
                close(a.x, b.x) && close(a.y, b.y),
                "{what}: body {i} origin {a:?} vs {b:?} at θ = {}",
                d.theta()
            );
        }
    }
}

/// Marches both paths over `thetas` from their reference and compares at every θ.
fn march(pl: &PlanarLinkage, thetas: impl Iterator<Item = f64>, what: &str) {
    assert!(pl.is_structural(), "{what}: no dyad found");
    let nw = newton(pl);
    let (mut d, mut n) = (pl.configuration(), nw.configuration());
    for th in thetas {
        pl.solve(th, &mut d).unwrap();
        nw.solve(th, &mut n).unwrap();
        assert_same(&d, &n, what);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    /// Grashof crank–rockers, both assemblies, a turn in 1° steps.
    #[test]
    fn four_bar_dyad_path_equals_newton(
        r1 in 0.05f64..0.5, r3 in 0.05f64..0.5, r4 in 0.05f64..0.5,
        crank_frac in 0.05f64..1.0, open in any::<bool>(), theta0 in -PI..PI,
    ) {
        let longest = r1.max(r3).max(r4);
        let r2_max = (r1 + r3 + r4 - 2.0 * longest - 0.05 * longest).min(r1.min(r3).min(r4));
        prop_assume!(r2_max > 0.005);
        let asm = if open { Assembly::Open } else { Assembly::Crossed };
        let (pl, closed) = reference::four_bar(r1, crank_frac * r2_max, r3, r4, asm, theta0).unwrap();
        // Both paths' round-off grows like 1/sin²μ near a toggle (transmission angle μ → 0):
        // at μ = 6° they part by 1.5e-12 relative in h′ (each within 5e-14 of the closed
        // form at a single solve; the difference builds up along the turn). Keep μ ≥ 15°,
        // beyond what a designer would accept anyway.
        let mu_ok = (0..360).all(|k| {
            closed
                .transmission_angle(k as f64 * TAU / 360.0)
                .is_ok_and(|mu| mu.sin() >= 15f64.to_radians().sin())
        });
        prop_assume!(mu_ok);
        march(&pl, (0..=360).map(|k| theta0 + k as f64 * TAU / 360.0), "four-bar");
    }

    /// Offset slider-cranks (an RRP dyad), both assemblies.
    #[test]
    fn slider_crank_dyad_path_equals_newton(
        crank in 0.01f64..0.2, rod_extra in 0.2f64..3.0, offset_frac in -0.8f64..0.8,
        open in any::<bool>(), theta0 in -PI..PI,
    ) {
        let rod = crank * (1.0 + rod_extra) / (1.0 - offset_frac.abs());
        let offset = offset_frac * (rod - crank);
        let asm = if open { Assembly::Open } else { Assembly::Crossed };
        let (pl, _) = reference::slider_crank(crank, rod, offset, asm, theta0).unwrap();
        march(&pl, (0..=360).map(|k| theta0 - k as f64 * TAU / 360.0), "slider-crank");
    }

    /// Watt and Stephenson six-bars and the eight-bar leg, from a random start, with steps
    /// of random size (up to a whole turn: both paths march).
    #[test]
    fn multi_loop_dyad_paths_equal_newton(
        theta0 in -PI..PI, steps in prop::collection::vec(-7.0f64..7.0, 1..20),
    ) {
        let thetas = || steps.iter().scan(theta0, |t, d| { *t += d; Some(*t) });
        march(&reference::watt_six_bar(theta0).unwrap().linkage, thetas(), "Watt six-bar");
        march(&reference::stephenson_six_bar(theta0).unwrap().linkage, thetas(), "Stephenson six-bar");
        march(&jansen::jansen_leg(&Default::default(), theta0).unwrap().linkage, thetas(), "leg");
    }
}

/// The slider as input (the guide on the ground): the crank follows by an RRR dyad.
/// Lengths of order 1 m: with a slider input h′ scales as 1/length², and the 1e-12 bound
/// is meant for dimensionless numbers. The slide stops 0.1 m short of the toggle at
/// r2 + r3 (within 0.06 m both paths still agree only to ~1e-12 relative in h′).
#[test]
fn slider_driven_slider_crank_dyad_path_equals_newton() {
    let (r2, r3) = (0.3, 1.0);
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", 1.0);
    let rod = b.body("rod", -0.3);
    let slider = b.body("slider", 0.0);
    let g = BodyId::GROUND;
    b.revolute(g, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(r2, 0.0), rod, Vec2::zeros());
    b.revolute(rod, Vec2::new(r3, 0.0), slider, Vec2::zeros());
    let s = b.prismatic(
        g,
        Vec2::zeros(),
        Vec2::new(1.0, 0.0),
        slider,
        Vec2::zeros(),
        0.8,
    );
    b.input(s, 0.8);
    let pl = b.build().unwrap();
    march(
        &pl,
        (0..=100).map(|k| 0.8 + 0.4 * k as f64 / 100.0),
        "slider input",
    );
}

#[cfg(feature = "quadruped")]
mod machine {
    use super::*;
    use linkdyn::quadruped::{CrankArrangement, Leg, LegDimensions, Machine, MassAssumptions};

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(12))]

        /// The whole machine: the legs decompose from frame + crank; the frame's placement
        /// (foot pin and rolling wheel) is the reduced Newton.
        #[test]
        fn walking_machine_dyad_path_equals_newton(
            leg in 0usize..4, theta0 in -PI..PI,
            steps in prop::collection::vec(-0.3f64..0.3, 1..12),
            arrangement in prop::sample::select(vec![CrankArrangement::A, CrankArrangement::B]),
        ) {
            let m = Machine::new(LegDimensions::design_n(), arrangement, MassAssumptions::default()).unwrap();
            let sl = m.linkage(Leg::ALL[leg], theta0, 0.02, 0.1).unwrap();
            let thetas = steps.iter().scan(theta0, |t, d| { *t += d; Some(*t) });
            march(&sl.linkage, thetas, "walking machine");
        }
    }
}

/// A crank–rocker (a dyad) whose rocker pushes, through a rod, a wheel rolling on the
/// ground: rod and wheel hang from the rocker in the reduced Newton, closed by rolling.
#[test]
fn four_bar_pushing_a_rolling_wheel_dyad_path_equals_newton() {
    let (r1, r2, r3, r4) = (0.10, 0.03, 0.09, 0.07);
    let fb = linkdyn::FourBar::new(r1, r2, r3, r4, Assembly::Open).unwrap();
    let c0 = fb.solve_new(0.0).unwrap();
    let tip = c0.body(3).point(Vec2::new(r4, 0.0)).position;
    let radius = 0.02;
    let centre = Vec2::new(tip.x + 0.15, radius);
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", 0.0);
    let coupler = b.body("coupler", c0.body(2).angle);
    let rocker = b.body("rocker", c0.body(3).angle);
    let rod = b.body("rod", (centre - tip).y.atan2((centre - tip).x));
    let wheel = b.body("wheel", 0.0);
    let g = BodyId::GROUND;
    let a = b.revolute(g, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(r2, 0.0), coupler, Vec2::zeros());
    b.revolute(coupler, Vec2::new(r3, 0.0), rocker, Vec2::new(r4, 0.0));
    b.revolute(g, Vec2::new(r1, 0.0), rocker, Vec2::zeros());
    let len = (centre - tip).norm();
    b.revolute(rocker, Vec2::new(r4, 0.0), rod, Vec2::zeros());
    b.revolute(rod, Vec2::new(len, 0.0), wheel, Vec2::zeros());
    b.rolling(
        g,
        Vec2::zeros(),
        Vec2::new(1.0, 0.0),
        wheel,
        Vec2::zeros(),
        radius,
        centre.x,
    );
    b.input(a, 0.0);
    let pl = b.build().unwrap();
    march(
        &pl,
        (0..=720).map(|k| k as f64 * TAU / 360.0),
        "four-bar + rolling wheel",
    );
}

/// A configuration is returned as is only to the linkage that solved it at that θ; one
/// solved by another mechanism of the same size is refused (issue 14, item 6), and that
/// mechanism's own configuration gets its own solution.
#[test]
fn solve_at_the_same_theta_reuses_only_its_own_solution() {
    let (a, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).unwrap();
    let (b, fb) = reference::four_bar(0.11, 0.03, 0.09, 0.08, Assembly::Open, 0.0).unwrap();
    let mut theirs = a.solve_new(0.5).unwrap();
    let r = b.solve(0.5, &mut theirs);
    assert!(
        matches!(r, Err(linkdyn::Error::OtherLinkage { .. })),
        "{r:?}"
    );
    let mut cfg = b.solve_new(0.5).unwrap();
    assert!(b.residual(&cfg) < 1e-12);
    let want = fb.solve_new(0.5).unwrap();
    assert!((cfg.body(3).angle - want.body(3).angle).abs() < 1e-12);
    let before = cfg.clone();
    b.solve(0.5, &mut cfg).unwrap();
    assert_eq!(cfg, before);
}

/// The slide of a point at distance `l` from `a` on the line `p0 + s·u` (|u| = 1), the far
/// root: s = u·(a − p0) + √(l² − (u × (a − p0))²).
fn far_slide(a: Vec2, p0: Vec2, u: Vec2, l: f64) -> f64 {
    let e = a - p0;
    let along = u.dot(&e);
    let across = u.perp(&e);
    along + (l * l - across * across).sqrt()
}

/// An RRP dyad on an inclined, offset guide: the slider stays on the line through
/// (0.02, −0.03) at 0.6 rad, at the far root of the rod's circle about the crank pin,
/// and the dyad path equals Newton.
#[test]
fn slider_crank_on_an_inclined_guide() {
    let (r, l, gamma) = (0.1, 0.3, 0.6f64);
    let (p0, u) = (Vec2::new(0.02, -0.03), Vec2::new(gamma.cos(), gamma.sin()));
    let theta0 = 0.3f64;
    let a0 = Vec2::new(theta0.cos(), theta0.sin()) * r;
    let s0 = far_slide(a0, p0, u, l);
    let c0 = p0 + u * s0;
    let mut b = PlanarBuilder::new();
    let g = BodyId::GROUND;
    let crank = b.body("crank", theta0);
    let rod = b.body("rod", (c0.y - a0.y).atan2(c0.x - a0.x));
    let slider = b.body("slider", 0.0);
    let input = b.revolute(g, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(r, 0.0), rod, Vec2::zeros());
    b.revolute(rod, Vec2::new(l, 0.0), slider, Vec2::zeros());
    b.prismatic(g, p0, u, slider, Vec2::zeros(), s0);
    b.input(input, theta0);
    let pl = b.build().unwrap();
    let thetas = || (0..=360).map(|k| theta0 + k as f64 * TAU / 360.0);
    march(&pl, thetas(), "inclined guide");
    let mut cfg = pl.configuration();
    for th in thetas() {
        pl.solve(th, &mut cfg).unwrap();
        let a = Vec2::new(th.cos(), th.sin()) * r;
        let want = p0 + u * far_slide(a, p0, u, l);
        let got = cfg.body(slider).origin;
        assert!((got - want).norm() < 1e-12, "θ = {th}: {got:?} vs {want:?}");
    }
}

/// An RRP dyad whose guide is on a moving body: a block slides along the crank's own
/// axis, held by a link pinned to the ground at (d, 0); the block sits at
/// s = d·cos θ + √(l² − d² sin² θ) along the crank, and the dyad path equals Newton.
#[test]
fn a_block_sliding_on_the_turning_crank() {
    let (d, l) = (0.1, 0.25);
    let slide = |th: f64| d * th.cos() + (l * l - (d * th.sin()).powi(2)).sqrt();
    let theta0 = 0.3f64;
    let c0 = Vec2::new(theta0.cos(), theta0.sin()) * slide(theta0);
    let mut b = PlanarBuilder::new();
    let g = BodyId::GROUND;
    let crank = b.body("crank", theta0);
    let block = b.body("block", theta0);
    let link = b.body("link", c0.y.atan2(c0.x - d));
    let input = b.revolute(g, Vec2::zeros(), crank, Vec2::zeros());
    b.prismatic(
        crank,
        Vec2::zeros(),
        Vec2::new(1.0, 0.0),
        block,
        Vec2::zeros(),
        slide(theta0),
    );
    b.revolute(g, Vec2::new(d, 0.0), link, Vec2::zeros());
    b.revolute(link, Vec2::new(l, 0.0), block, Vec2::zeros());
    b.input(input, theta0);
    let pl = b.build().unwrap();
    let thetas = || (0..=360).map(|k| theta0 - k as f64 * TAU / 360.0);
    march(&pl, thetas(), "block on the crank");
    let mut cfg = pl.configuration();
    for th in thetas() {
        pl.solve(th, &mut cfg).unwrap();
        let want = Vec2::new(th.cos(), th.sin()) * slide(th);
        let got = cfg.body(block).origin;
        assert!((got - want).norm() < 1e-12, "θ = {th}: {got:?} vs {want:?}");
        assert!(
            (cfg.body(block).angle - th).abs() < 1e-12,
            "the block turns with the crank"
        );
    }
}

/// A crank pinned to the ground away from its own origin (body point (−0.02, 0.01)): its
/// origin circles the pivot, and the dyad path (which places the input body first)
/// equals Newton in the origin's position, velocity and acceleration coefficients.
#[test]
fn a_crank_pinned_away_from_its_origin() {
    let pin = Vec2::new(-0.02, 0.01);
    let mut b = PlanarBuilder::new();
    let g = BodyId::GROUND;
    let (crank, coupler, rocker) = (
        b.body("crank", 0.0),
        b.body("coupler", 0.4),
        b.body("rocker", 1.3),
    );
    let input = b.revolute(g, Vec2::zeros(), crank, pin);
    b.revolute(crank, pin + Vec2::new(0.03, 0.0), coupler, Vec2::zeros());
    b.revolute(coupler, Vec2::new(0.09, 0.0), rocker, Vec2::new(0.07, 0.0));
    b.revolute(g, Vec2::new(0.10, 0.0), rocker, Vec2::zeros());
    b.input(input, 0.0);
    let pl = b.build().unwrap();
    march(
        &pl,
        (0..=360).map(|k| k as f64 * TAU / 360.0),
        "offset crank pin",
    );
    let mut cfg = pl.configuration();
    for k in 0..36 {
        let th = k as f64 * TAU / 36.0;
        pl.solve(th, &mut cfg).unwrap();
        let (s, c) = th.sin_cos();
        let rotated = Vec2::new(c * pin.x - s * pin.y, s * pin.x + c * pin.y);
        let o = cfg.body(crank);
        // origin = −R(θ)·pin, so dO/dθ = −R′(θ)·pin and d²O/dθ² = R(θ)·pin.
        let want = [-rotated, -Vec2::new(-rotated.y, rotated.x), rotated];
        for (got, want) in [o.origin, o.origin_h, o.origin_h_prime]
            .into_iter()
            .zip(want)
        {
            assert!((got - want).norm() < 1e-15, "θ = {th}: {got:?} vs {want:?}");
        }
    }
}
