//! `PlanarLinkage::input_range` (issue 14, item 5): the interval of input θ in which the
//! assembly at θ exists, found by continuation and bisection, against the four-bar's law
//! of cosines, the slider-crank's geometry and a six-bar's second loop.

use linkdyn::{
    reference, Assembly, BodyId, Error, FourBar, InputInterval, InputRange, Linkage, PlanarBuilder,
    PlanarLinkage, SolveMethod, SolverOptions, Vec2,
};
use proptest::prelude::*;
use std::f64::consts::{PI, TAU};

/// Tolerance on a limit against the closed form: 1e-12 plus the closed form's own
/// rounding, acos(x) near x = ±1 (an error 4e-16 in x is 4e-16/|sin θ| in θ).
fn closed_form_tolerance(limit: f64) -> f64 {
    1e-12 + 4e-16 / limit.sin().abs()
}

/// |BD| of a four-bar at crank angle θ, m.
fn bd(fb: &FourBar, theta: f64) -> f64 {
    (fb.r1 * fb.r1 + fb.r2 * fb.r2 - 2.0 * fb.r1 * fb.r2 * theta.cos()).sqrt()
}

/// Checks the generic linkage's interval against the closed form's at θ0, and each limit
/// against the geometry: a dead point has coupler and rocker in line, |BD| = r3 ± r4.
fn check_four_bar(pl: &PlanarLinkage, fb: &FourBar, theta0: f64) -> Result<(), String> {
    let found = pl.input_range(theta0).map_err(|e| e.to_string())?;
    let closed = fb.input_interval(theta0).map_err(|e| e.to_string())?;
    let ctx = format!("{fb:?} at θ0 = {theta0}: found {found:?}, closed form {closed:?}");
    match (found, closed) {
        (InputInterval::FullTurn, InputInterval::FullTurn) => Ok(()),
        (
            InputInterval::Limited { min, max },
            InputInterval::Limited {
                min: cmin,
                max: cmax,
            },
        ) => {
            for (got, want) in [(min, cmin), (max, cmax)] {
                let err = (got - want).abs();
                if err > closed_form_tolerance(want) {
                    return Err(format!("{ctx}: limit off by {err:e}"));
                }
                let stretched = fb.r3 + fb.r4;
                let folded = (fb.r3 - fb.r4).abs();
                let d = bd(fb, got);
                let gap = (d - stretched).abs().min((d - folded).abs());
                if gap > 1e-11 * fb.r1.max(fb.r2) {
                    return Err(format!("{ctx}: |BD| = {d} at the limit {got}"));
                }
            }
            Ok(())
        }
        _ => Err(ctx),
    }
}

/// Crank–rocker, double crank, double rockers, rocker–crank (the input is the rocker) and
/// non-Grashof linkages (rocking across θ = 0 or across θ = π), each assembly, from a θ0
/// in each interval and one turn on. One double rocker's intervals are closer than a
/// continuation step: the march must not step over the gap onto the other interval,
/// where the closed-form dyads (which keep their branch sign at any step) would solve.
#[test]
fn four_bar_limits_agree_with_the_closed_form() {
    let cases = [
        (0.10, 0.03, 0.09, 0.07), // crank–rocker
        (2.0, 4.0, 5.0, 4.5),     // double crank
        (4.0, 4.5, 2.0, 5.0),     // double rocker
        (4.0, 4.5, 2.0, 2.52),    // double rocker, its two intervals 0.067 rad apart
        (0.10, 0.07, 0.09, 0.03), // rocker–crank: driven by its rocker
        (2.0, 3.0, 4.0, 6.0),     // non-Grashof, rocks across θ = π
        (1.0, 4.0, 2.0, 2.5),     // non-Grashof, rocks across θ = 0
        (3.0, 2.0, 2.5, 4.0),     // non-Grashof, rocks across θ = π
    ];
    let mut limited = 0;
    for (r1, r2, r3, r4) in cases {
        for asm in [Assembly::Open, Assembly::Crossed] {
            let fb = FourBar::new(r1, r2, r3, r4, asm).unwrap();
            let starts: Vec<f64> = match fb.input_range() {
                InputRange::FullTurn => vec![0.4, -2.0],
                InputRange::Limited { min_abs, max_abs } => {
                    limited += 1;
                    // The middle, and 0.07 rad from the lower limit: one continuation
                    // step (0.2 rad) on from there is past the gap at θ = 0 if it is
                    // narrower than 0.13 rad.
                    let mid = 0.5 * (min_abs + max_abs);
                    let near = (min_abs + 0.07).min(mid);
                    vec![mid, -mid, near, -near]
                }
            };
            for t0 in starts {
                for theta0 in [t0, t0 + TAU] {
                    let (pl, _) = reference::four_bar(r1, r2, r3, r4, asm, theta0).unwrap();
                    assert!(pl.is_structural());
                    check_four_bar(&pl, &fb, theta0).unwrap();
                }
            }
        }
    }
    assert_eq!(limited, 12, "six limited linkages, two assemblies each");
}

/// Regression: from θ = −0.14 a 0.2 rad step of this rocker–crank landed at 0.059, on
/// the far side of the 0.079 rad gap between its two intervals, and passed the forward
/// Taylor check (the march then reported [−0.569, 0.569]). From the far side the rates
/// predict the start badly (the rocker turns the other way there), which the backward
/// check sees.
#[test]
fn gap_that_looks_continuous_forwards_is_not_stepped_over() {
    let (r1, r2, r3, r4) = (
        0.7608023824410914,
        1.2548453666035,
        0.616745263104519,
        0.1212,
    );
    let theta0 = -0.5316433182147;
    let (pl, fb) = reference::four_bar(r1, r2, r3, r4, Assembly::Crossed, theta0).unwrap();
    check_four_bar(&pl, &fb, theta0).unwrap();
}

/// The range found from a pose away from the reference is the one of the assembly
/// reached by continuation: the reference's.
#[test]
fn range_at_another_input_is_the_continued_assemblys() {
    let (pl, fb) = reference::four_bar(4.0, 4.5, 2.0, 5.0, Assembly::Crossed, 1.0).unwrap();
    let InputInterval::Limited { min, max } = pl.input_range(1.0).unwrap() else {
        panic!("limited")
    };
    let at = 0.25 * min + 0.75 * max;
    check_four_bar(&pl, &fb, at).unwrap();
    // Outside the assembly's interval (the mirror interval, reached by no continuation)
    // there is no range to give.
    assert!(pl.input_range(-1.0).is_err());
    // Nor between the two intervals, in the closed form: how far |BD| is too short.
    let e = fb.input_interval(0.0).unwrap_err();
    let Error::ClosureFailed { residual, .. } = e else {
        panic!("{e}")
    };
    assert!((residual - (3.0 - 0.5)).abs() < 1e-12, "{e}");
}

#[test]
fn grashof_crank_rocker_turns_fully() {
    for asm in [Assembly::Open, Assembly::Crossed] {
        let (pl, fb) = reference::four_bar(0.10, 0.03, 0.09, 0.07, asm, 0.3).unwrap();
        assert_eq!(fb.input_range(), InputRange::FullTurn);
        assert_eq!(pl.input_range(0.3).unwrap(), InputInterval::FullTurn);
        assert_eq!(pl.input_range(-7.0).unwrap(), InputInterval::FullTurn);
        // The same by Newton continuation.
        let nw = pl.with_options(SolverOptions {
            method: SolveMethod::Newton,
            ..Default::default()
        });
        assert_eq!(nw.input_range(0.3).unwrap(), InputInterval::FullTurn);
    }
}

/// B of a dyad: the point at `l1` from P and `l2` from Q, on the left of P → Q for
/// `sign` = 1.
fn circle_meet(p: Vec2, l1: f64, q: Vec2, l2: f64, sign: f64) -> Vec2 {
    let d = q - p;
    let dd = d.norm_squared();
    let a = 0.5 + 0.5 * (l1 * l1 - l2 * l2) / dd;
    let b = (l1 * l1 / dd - a * a).sqrt();
    p + d * a + Vec2::new(-d.y, d.x) * (sign * b)
}

/// A slider-crank driven by its slider: crank `r` about A = (0, 0), rod `l`, slider C on
/// y = `e`, at slide `s0`, the crank pin on side `sign` of A → C.
fn slider_driven(r: f64, l: f64, e: f64, s0: f64, sign: f64) -> PlanarLinkage {
    let c = Vec2::new(s0, e);
    let bpin = circle_meet(Vec2::zeros(), r, c, l, sign);
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", bpin.y.atan2(bpin.x));
    let rod = b.body("rod", (c.y - bpin.y).atan2(c.x - bpin.x));
    let slider = b.body("slider", 0.0);
    let g = BodyId::GROUND;
    b.revolute(g, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(r, 0.0), rod, Vec2::zeros());
    b.revolute(rod, Vec2::new(l, 0.0), slider, Vec2::zeros());
    let input = b.prismatic(
        g,
        Vec2::new(0.0, e),
        Vec2::new(1.0, 0.0),
        slider,
        Vec2::zeros(),
        s0,
    );
    b.input(input, s0);
    b.build().unwrap()
}

/// The slider reaches from √((l − r)² − e²) (crank and rod folded) to √((l + r)² − e²)
/// (stretched), on either side of the crank.
#[test]
fn slider_driven_slider_crank_reaches_between_folded_and_stretched() {
    for (r, l, e) in [
        (0.03f64, 0.09f64, 0.0f64),
        (0.03, 0.09, 0.02),
        (0.5, 1.2, -0.3),
    ] {
        let lo = ((l - r) * (l - r) - e * e).sqrt();
        let hi = ((l + r) * (l + r) - e * e).sqrt();
        for sign in [1.0, -1.0] {
            for frac in [0.3, 0.8] {
                let s0 = lo + frac * (hi - lo);
                let pl = slider_driven(r, l, e, s0, sign);
                let found = pl.input_range(s0).unwrap();
                let InputInterval::Limited { min, max } = found else {
                    panic!("{found:?}")
                };
                assert!(
                    (min - lo).abs() < 1e-12,
                    "min {min} vs {lo}: r {r} l {l} e {e}"
                );
                assert!(
                    (max - hi).abs() < 1e-12,
                    "max {max} vs {hi}: r {r} l {l} e {e}"
                );
            }
        }
    }
}

/// A slider whose assembly has no end: a rod pinned to the ground passes through a
/// collar pinned to the slider (an inverted slider-crank driven by its slider). Marched
/// 100 length scales each way, it is reported unbounded on both sides.
#[test]
fn slider_without_limits_is_reported_unbounded() {
    let mut b = PlanarBuilder::new();
    let slider = b.body("slider", 0.0);
    let rod = b.body("rod", (0.1f64).atan2(0.2));
    let collar = b.body("collar", (0.1f64).atan2(0.2));
    let g = BodyId::GROUND;
    let input = b.prismatic(
        g,
        Vec2::new(0.0, 0.1),
        Vec2::new(1.0, 0.0),
        slider,
        Vec2::zeros(),
        0.2,
    );
    b.revolute(g, Vec2::zeros(), rod, Vec2::zeros());
    b.revolute(slider, Vec2::zeros(), collar, Vec2::zeros());
    let along = (0.2f64 * 0.2 + 0.1 * 0.1).sqrt();
    b.prismatic(
        rod,
        Vec2::zeros(),
        Vec2::new(1.0, 0.0),
        collar,
        Vec2::zeros(),
        along,
    );
    b.input(input, 0.2);
    let pl = b.build().unwrap();
    let found = pl.input_range(0.2).unwrap();
    assert_eq!(
        found,
        InputInterval::Unbounded {
            min: None,
            max: None
        }
    );
}

/// A Watt six-bar whose crank–rocker first loop turns fully but whose second dyad
/// (E on the rocker, F, ground pivot G) is too short for part of the rocker's swing:
/// the crank is limited by the second loop, where E-F-G is stretched, |EG| = EF + GF.
/// `reach` places EF + GF between the shortest and longest |EG| of a turn (0 to 1),
/// `split` is EF / (EF + GF), `side` the side of E → G that F is on (±1).
#[derive(Debug, Clone, Copy)]
struct Watt {
    g_pivot: Vec2,
    reach: f64,
    split: f64,
    side: f64,
}

const WATT: Watt = Watt {
    g_pivot: Vec2::new(0.02, -0.10),
    reach: 0.5,
    split: 0.6,
    side: 1.0,
};

/// E, on the rocker at 0.05 m from D, opposite C.
const E_LOCAL: Vec2 = Vec2::new(-0.05, 0.0);

impl Watt {
    /// The linkage, its reference input (where |EG| is shortest) and EF + GF, m.
    fn build(&self, method: SolveMethod) -> (PlanarLinkage, f64, f64) {
        let (r1, r2, r3, r4) = (0.10, 0.03, 0.09, 0.07);
        let fb = FourBar::new(r1, r2, r3, r4, Assembly::Open).unwrap();
        let d = Vec2::new(r1, 0.0);
        let g_pivot = self.g_pivot;
        let e_at =
            |theta: f64| d + linkdyn::rotate(fb.solve_new(theta).unwrap().body(3).angle, E_LOCAL);
        let eg: Vec<f64> = (0..720)
            .map(|k| (e_at(k as f64 * TAU / 720.0) - g_pivot).norm())
            .collect();
        let (lo, hi) = eg
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &x| (a.min(x), b.max(x)));
        let reach = lo + self.reach * (hi - lo);
        let (r5, r6) = (self.split * reach, (1.0 - self.split) * reach);
        let k0 = eg.iter().position(|&x| x == lo).unwrap();
        let theta0 = k0 as f64 * TAU / 720.0;
        let c0 = fb.solve_new(theta0).unwrap();
        let e = e_at(theta0);
        let f = circle_meet(e, r5, g_pivot, r6, self.side);
        let mut b = PlanarBuilder::new();
        let crank = b.body("crank", theta0);
        let coupler = b.body("coupler", c0.body(2).angle);
        let rocker = b.body("rocker DCE", c0.body(3).angle);
        let link5 = b.body("link EF", (f.y - e.y).atan2(f.x - e.x));
        let output = b.body("output GF", (f.y - g_pivot.y).atan2(f.x - g_pivot.x));
        let gr = BodyId::GROUND;
        let a = b.revolute(gr, Vec2::zeros(), crank, Vec2::zeros());
        b.revolute(crank, Vec2::new(r2, 0.0), coupler, Vec2::zeros());
        b.revolute(coupler, Vec2::new(r3, 0.0), rocker, Vec2::new(r4, 0.0));
        b.revolute(gr, d, rocker, Vec2::zeros());
        b.revolute(rocker, E_LOCAL, link5, Vec2::zeros());
        b.revolute(link5, Vec2::new(r5, 0.0), output, Vec2::new(r6, 0.0));
        b.revolute(gr, g_pivot, output, Vec2::zeros());
        b.input(a, theta0);
        b.options(SolverOptions {
            method,
            ..Default::default()
        });
        (b.build().unwrap(), theta0, r5 + r6)
    }

    /// The structural linkage's limits, checked: inside [min, max] around θ0, |EG| =
    /// EF + GF at each to 1e-12 m, a solve 1e-9 inside succeeds and 1e-9 outside fails.
    fn checked_limits(&self) -> Result<(f64, f64), String> {
        let (pl, theta0, reach) = self.build(SolveMethod::Structural);
        if !pl.is_structural() {
            return Err("not structural".into());
        }
        let found = pl.input_range(theta0).map_err(|e| e.to_string())?;
        let InputInterval::Limited { min, max } = found else {
            return Err(format!("{found:?}"));
        };
        if !(min < theta0 && theta0 < max && max - min < TAU) {
            return Err(format!("{found:?} around {theta0}"));
        }
        for (limit, outward) in [(min, -1.0), (max, 1.0)] {
            let at = pl
                .solve_new(limit)
                .map_err(|e| format!("at {limit}: {e}"))?;
            let e = at.point(3, E_LOCAL).position;
            let stretch = (e - self.g_pivot).norm() - reach;
            if stretch.abs() > 1e-12 {
                return Err(format!("|EG| − (EF + GF) = {stretch:e} at {limit}"));
            }
            if let Err(e) = pl.solve_new(limit - outward * 1e-9) {
                return Err(format!("inside {limit}: {e}"));
            }
            // Beyond the limit the closure failure names it (issue 14, item 5).
            let r = pl.solve_new(limit + outward * 1e-9);
            let named = match &r {
                Err(Error::OutOfRange {
                    limit: named,
                    source,
                    ..
                }) => {
                    matches!(**source, Error::ClosureFailed { .. }) && (named - limit).abs() < 1e-12
                }
                Err(Error::Singular { .. }) => true,
                _ => false,
            };
            if !named {
                return Err(format!("outside {limit}: {r:?}"));
            }
        }
        Ok((min, max))
    }
}

#[test]
fn six_bar_limits_are_where_its_second_loop_stretches() {
    let (min, max) = WATT.checked_limits().unwrap();
    // Newton continuation, with the march's steps halving towards the fold, gets as
    // close: it accepts a pose whose residual is below its tolerance, and so do the
    // closed-form dyads, within a few 1e-13 rad either side of the exact fold.
    let (nw, theta0, _) = WATT.build(SolveMethod::Newton);
    let InputInterval::Limited {
        min: nmin,
        max: nmax,
    } = nw.input_range(theta0).unwrap()
    else {
        panic!("limited")
    };
    for (n, s) in [(nmin - min, "min"), (max - nmax, "max")] {
        assert!(
            n.abs() < 1e-11,
            "Newton's {s} {n:e} inside the structural one"
        );
    }
}

/// Solving beyond the limit names it; inside the interval nothing changes.
#[test]
fn solving_outside_names_the_nearest_limit() {
    let (pl, theta0, _) = WATT.build(SolveMethod::Structural);
    let InputInterval::Limited { min, max } = pl.input_range(theta0).unwrap() else {
        panic!("limited")
    };
    let mut cfg = pl.solve_new(theta0).unwrap();
    for (target, limit) in [(max + 0.1, max), (min - 0.05, min)] {
        let e = pl.solve_in_range(target, &mut cfg).unwrap_err();
        let Error::OutOfRange {
            theta,
            limit: named,
            source,
        } = &e
        else {
            panic!("{e}")
        };
        assert_eq!(*theta, target);
        assert!((named - limit).abs() < 1e-12, "{e}");
        assert!(matches!(
            **source,
            Error::ClosureFailed { .. } | Error::Singular { .. }
        ));
        // The configuration keeps its assembly: it solves on from where it was.
        assert_eq!(cfg.theta(), theta0);
    }
    pl.solve_in_range(0.5 * (min + max), &mut cfg).unwrap();
}

#[test]
fn an_unsolved_configuration_has_no_range() {
    let (pl, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.3).unwrap();
    let r = pl.input_range_of(&pl.configuration());
    assert!(matches!(r, Err(Error::InvalidParameter { .. })), "{r:?}");
    assert_eq!(
        pl.input_range_of(pl.reference()).unwrap(),
        InputInterval::FullTurn
    );
}

fn length() -> impl Strategy<Value = f64> {
    0.2f64..2.0
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, ..ProptestConfig::default() })]

    /// Random limited Watt six-bars: the ground pivot G within ±2 cm, EF + GF anywhere
    /// in the middle 80 % of |EG|'s swing, either side.
    #[test]
    fn random_six_bars_end_where_their_second_loop_stretches(
        dx in -0.02f64..0.02,
        dy in -0.02f64..0.02,
        reach in 0.1f64..0.9,
        split in 0.3f64..0.7,
        left in any::<bool>(),
    ) {
        let watt = Watt {
            g_pivot: WATT.g_pivot + Vec2::new(dx, dy),
            reach,
            split,
            side: if left { 1.0 } else { -1.0 },
        };
        let checked = watt.checked_limits();
        prop_assert!(checked.is_ok(), "{:?}: {:?}", watt, checked);
    }

    /// Random four-bars, either assembly, from a random θ0 where they assemble.
    #[test]
    fn random_four_bars_agree_with_the_closed_form(
        r in (length(), length(), length(), length()),
        crossed in any::<bool>(),
        frac in 0.05f64..0.95,
        negative in any::<bool>(),
        turns in -1i32..2,
    ) {
        let (r1, r2, r3, r4) = r;
        let mut l = [r1, r2, r3, r4];
        l.sort_by(f64::total_cmp);
        // Away from change points, where the branch passes a bifurcation.
        prop_assume!((l[0] + l[3] - l[1] - l[2]).abs() > 1e-3 * l[3]);
        let asm = if crossed { Assembly::Crossed } else { Assembly::Open };
        let fb = FourBar::new(r1, r2, r3, r4, asm).unwrap();
        let t = match fb.input_range() {
            InputRange::FullTurn => frac * TAU - PI,
            InputRange::Limited { min_abs, max_abs } => min_abs + frac * (max_abs - min_abs),
        };
        let theta0 = if negative { -t } else { t } + turns as f64 * TAU;
        let built = reference::four_bar(r1, r2, r3, r4, asm, theta0);
        prop_assume!(built.is_ok());
        let (pl, _) = built.unwrap();
        let checked = check_four_bar(&pl, &fb, theta0);
        prop_assert!(checked.is_ok(), "{:?}", checked);
    }
}

/// A crank-rocker driven at its rocker (a non-Grashof-crank input: the rocker swings
/// between two dead points), built with the generic solver, with bars of 0.1 to 0.3 kg
/// and a constant torque of 0.01 N·m on the rocker.
fn rocker_driven() -> (linkdyn::GeneralisedEom<PlanarLinkage>, f64) {
    use linkdyn::{GeneralisedEom, MassProperties, Torque, TorqueLaw};
    let r = [0.10, 0.03, 0.09, 0.07];
    let closed = FourBar::new(r[0], r[1], r[2], r[3], Assembly::Open).unwrap();
    let c0 = closed.solve_new(0.5).unwrap();
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", 0.5);
    let coupler = b.body("coupler", c0.body(2).angle);
    let rocker = b.body("rocker", c0.body(3).angle);
    let g = BodyId::GROUND;
    b.revolute(g, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(crank, Vec2::new(r[1], 0.0), coupler, Vec2::zeros());
    b.revolute(coupler, Vec2::new(r[2], 0.0), rocker, Vec2::new(r[3], 0.0));
    let d = b.revolute(g, Vec2::new(r[0], 0.0), rocker, Vec2::zeros());
    b.input(d, c0.body(3).angle);
    let bar =
        |m: f64, l: f64| MassProperties::uniform_bar(m, Vec2::zeros(), Vec2::new(l, 0.0)).unwrap();
    let masses = vec![
        MassProperties::massless(),
        bar(0.1, r[1]),
        bar(0.3, r[2]),
        bar(0.2, r[3]),
    ];
    let eom = GeneralisedEom::new(b.build().unwrap(), masses)
        .unwrap()
        .with_load(Torque::new(3, 0, TorqueLaw::Constant(0.01)).unwrap())
        .unwrap();
    (eom, c0.body(3).angle)
}

/// A plain solve beyond the limit (issue 14, item 5): a run whose integrator steps the
/// rocker past its dead point names the limit of the assembly it was on, as
/// `input_range` finds it, with the closure failure under it.
#[test]
fn a_run_past_a_rockers_limit_names_the_limit() {
    use linkdyn::integrate::Rk4Options;
    use linkdyn::simulate::{InitialState, Method, Simulation, SimulationOptions};
    let (eom, theta0) = rocker_driven();
    let InputInterval::Limited { min, max } = eom.linkage().input_range(theta0).unwrap() else {
        panic!("limited")
    };
    let options = SimulationOptions {
        duration: 5.0,
        output_interval: 1e-2,
        method: Method::Rk4(Rk4Options {
            step: 2e-2,
            ..Default::default()
        }),
    };
    let failure = Simulation::new(&eom, options)
        .unwrap()
        .run(InitialState::at_rest(theta0))
        .unwrap_err();
    let Error::OutOfRange {
        theta,
        limit,
        source,
    } = failure.error.root()
    else {
        panic!("expected the limit named, got {failure}")
    };
    // The torque drives the rocker up, towards its upper limit.
    assert!(*theta > max, "{failure}");
    assert!(
        (limit - max).abs() < 1e-9,
        "{limit} against {max} (min {min})"
    );
    assert!(matches!(**source, Error::ClosureFailed { .. }), "{source}");
    assert!(
        failure.error.to_string().contains("nearest limit θ = "),
        "{failure}"
    );
    // The same solve, outside a run: the configuration keeps the last pose it solved on
    // the way, a continuation step between θ0 and the limit.
    let pl = eom.linkage();
    let mut cfg = pl.solve_new(theta0).unwrap();
    let e = pl.solve(max + 0.05, &mut cfg).unwrap_err();
    let Error::OutOfRange { limit, .. } = e else {
        panic!("{e}")
    };
    assert!((limit - max).abs() < 1e-9, "{e}");
    assert!(
        theta0 <= cfg.theta() && cfg.theta() <= max,
        "{}",
        cfg.theta()
    );
    assert!(pl.residual(&cfg) < 1e-12);
    // Inside the interval nothing changes.
    pl.solve(0.5 * (min + max), &mut cfg).unwrap();
}
