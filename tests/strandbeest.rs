//! Theo Jansen's leg from his lettering ([`JansenLetters`]), mounted with
//! [`add_jansen_leg`] as in his drawings (hip pivot a behind and l below the crank axis),
//! against a position analysis written here from the letters alone (five circle
//! intersections, no law of cosines, no `JansenDimensions`), and against the joint
//! coordinates of an independent reproduction (GIBBON's `DEMO_Jansen_linkage_animation_01`);
//! and the cart of `examples/strandbeest` walking on the walking layer: its assumed masses
//! where they belong, the energy books of a walk from rest, the steady walk's multiplier
//! against the impacts' energy ratio, a third of a crank turn as the support cycle, and the
//! critical slope.
use linkdyn::linkage::{BodyId, PlanarBuilder, PlanarLinkage};
use linkdyn::walking::jansen::{
    add_jansen_leg, JansenLegLinks, JansenLetters, LegMirror, LegMount,
};
use linkdyn::walking::{walk, Walker};
use linkdyn::{cross_inertia, Error, Linkage, Vec2};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

#[allow(dead_code)]
#[path = "../examples/strandbeest/cart.rs"]
mod cart;
#[allow(dead_code)]
#[path = "../examples/strandbeest/slope.rs"]
mod slope;

use cart::{Cart, CartWalker};

fn jansen_leg(letters: &JansenLetters) -> (PlanarLinkage, JansenLegLinks) {
    let mut b = PlanarBuilder::new();
    let crank = b.body("crank", FRAC_PI_2);
    let a = b.revolute(BodyId::GROUND, Vec2::zeros(), crank, Vec2::zeros());
    let mount = LegMount {
        frame: BodyId::GROUND,
        crank,
        mirror: LegMirror::Mirrored,
        crank_phase: 0.0,
        frame_angle: 0.0,
        hip_angle: letters.hip_angle(),
        label: "",
    };
    let leg = add_jansen_leg(&mut b, &letters.dimensions().unwrap(), &mount, FRAC_PI_2).unwrap();
    b.input(a, FRAC_PI_2);
    (b.build().unwrap(), leg)
}

/// The circle of radius `rp` about `p` meets the circle of radius `rq` about `q` on the
/// left of p → q (`left`) or on its right.
fn meet(p: Vec2, rp: f64, q: Vec2, rq: f64, left: bool) -> Vec2 {
    let d = (q - p).norm();
    let u = (q - p) / d;
    let along = (rp * rp - rq * rq + d * d) / (2.0 * d);
    let across = (rp * rp - along * along).sqrt();
    let n = Vec2::new(-u.y, u.x);
    p + u * along + n * if left { across } else { -across }
}

/// Joints b, c, e, f, g, foot of Jansen's leg at crank angle `theta` (rad), crank axis at
/// the origin, hip pivot at (−a, −l); the sides are those of his drawings.
fn by_hand(l: &JansenLetters, theta: f64) -> [Vec2; 6] {
    let pin = Vec2::new(theta.cos(), theta.sin()) * l.m;
    let hip = Vec2::new(-l.a, -l.l);
    let c = meet(pin, l.j, hip, l.b, false);
    let e = meet(pin, l.k, hip, l.c, true);
    let f = meet(c, l.e, hip, l.d, false);
    let g = meet(f, l.f, e, l.g, false);
    let foot = meet(g, l.h, e, l.i, false);
    [pin, c, e, f, g, foot]
}

#[test]
fn jansen_leg_follows_the_circle_intersections_over_a_turn() {
    let letters = JansenLetters::HOLY_NUMBERS;
    let (linkage, leg) = jansen_leg(&letters);
    let mut cfg = linkage.configuration();
    for k in 0..=360 {
        let theta = FRAC_PI_2 - TAU * k as f64 / 360.0;
        linkage.solve(theta, &mut cfg).unwrap();
        let expected = by_hand(&letters, theta);
        for (name, point, want) in [
            ("b", leg.b, expected[0]),
            ("c", leg.c, expected[1]),
            ("e", leg.e, expected[2]),
            ("f", leg.f, expected[3]),
            ("g", leg.g, expected[4]),
            ("foot", leg.foot, expected[5]),
        ] {
            let got = point.kinematics(&cfg).position;
            assert!(
                (got - want).norm() < 1e-12,
                "{name} at θ = {theta}: {got} vs {want}"
            );
        }
        let d = leg.d.kinematics(&cfg).position;
        assert!(
            (d - Vec2::new(-letters.a, -letters.l)).norm() < 1e-15,
            "hip at {d}"
        );
    }
}

/// GIBBON's demo lists the joints with the hip pivot at the origin and the crank pin
/// straight up (cm, 4 decimals); shifted to the crank axis (38, 7.8) they are these.
#[test]
fn jansen_leg_with_the_crank_up_is_gibbons_drawing() {
    let (linkage, leg) = jansen_leg(&JansenLetters::HOLY_NUMBERS);
    let cfg = linkage.solve_new(FRAC_PI_2).unwrap();
    let cm = |x: f64, y: f64| Vec2::new(x - 38.0, y - 7.8) * 0.01;
    for (name, point, want) in [
        ("c", leg.c, cm(-8.7357, 40.5702)),
        ("f", leg.f, cm(-39.6678, -5.8717)),
        ("g", leg.g, cm(-19.4476, -39.6874)),
        ("e", leg.e, cm(17.0047, -35.4306)),
        ("foot", leg.foot, cm(30.3109, -82.5894)),
    ] {
        let got = point.kinematics(&cfg).position;
        assert!((got - want).norm() < 1e-6, "{name}: {got} vs {want}");
    }
}

/// Jansen's design aim: a flat bottom stroke over a third to a half of the turn. Here:
/// the crank angles where the foot is within 1 cm of its lowest, ≈ 2 % of the path's
/// height.
#[test]
fn foot_path_is_flat_over_a_third_to_a_half_of_the_turn() {
    let letters = JansenLetters::HOLY_NUMBERS;
    let path: Vec<Vec2> = (0..3600)
        .map(|k| by_hand(&letters, TAU * k as f64 / 3600.0)[5])
        .collect();
    let low = path.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
    let flat = path.iter().filter(|p| p.y <= low + 0.01).count() as f64 / path.len() as f64;
    assert!(
        (1.0 / 3.0..=0.5).contains(&flat),
        "flat over {flat} of the turn"
    );
}

#[test]
fn letters_that_do_not_close_a_triangle_are_typed_errors() {
    let bad = JansenLetters {
        h: 0.367 + 0.49 + 0.01,
        ..JansenLetters::HOLY_NUMBERS
    };
    let r = bad.dimensions();
    assert!(
        matches!(&r, Err(Error::InvalidParameter { item, .. }) if item == "Jansen letter h"),
        "{r:?}"
    );
    let bad = JansenLetters {
        m: f64::NAN,
        ..JansenLetters::HOLY_NUMBERS
    };
    assert!(matches!(
        bad.dimensions(),
        Err(Error::InvalidParameter { .. })
    ));
}

/// The cart's legs carry their bars: each bar's two ends keep their coordinates in the
/// link that carries its mass over a crank turn (a bar put on the wrong link would not),
/// the bars of a leg add up to Jansen's ten leg letters, and the whole cart weighs what
/// the assumptions add up to, computed here from the letters.
#[test]
fn the_carts_assumed_masses_ride_on_their_links() {
    let letters = JansenLetters::HOLY_NUMBERS;
    let cart = Cart::new(&letters).unwrap();
    let reference = cart.linkage.solve_new(0.0).unwrap();
    let mut cfg = cart.linkage.configuration();
    for k in 1..=36 {
        let theta = -TAU * k as f64 / 36.0;
        cart.linkage.solve(theta, &mut cfg).unwrap();
        for leg in &cart.legs {
            for (link, bars) in leg.links.iter().zip(cart::leg_bars(leg)) {
                for (p, q) in bars {
                    for end in [p, q] {
                        let at0 = cart::local_in(&reference, *link, end);
                        let now = cart::local_in(&cfg, *link, end);
                        assert!((at0 - now).norm() < 1e-12, "θ = {theta}: {at0} vs {now}");
                    }
                }
            }
        }
    }
    let l = &letters;
    let leg_letters = l.b + l.c + l.d + l.e + l.f + l.g + l.h + l.i + l.j + l.k;
    for leg in &cart.legs {
        let bars: f64 = cart::leg_bars(leg)
            .iter()
            .flatten()
            .map(|(p, q)| {
                (p.kinematics(&reference).position - q.kinematics(&reference).position).norm()
            })
            .sum();
        assert!(
            (bars - leg_letters).abs() < 1e-12,
            "{bars} vs {leg_letters}"
        );
    }
    let walker = CartWalker::new(&cart, 0.0).unwrap();
    let total: f64 = walker.masses().iter().map(|m| m.mass).sum();
    let tube = cart::PVC_DENSITY * PI * (0.02 * 0.02 - 0.017 * 0.017) / 4.0;
    let wheel = cart::PLYWOOD_DENSITY * PI * 0.25 * 0.25 * cart::WHEEL_THICKNESS;
    let expected = tube * 3.0 * (leg_letters + l.m) + cart::FRAME_MASS + wheel;
    assert!(
        (total - expected).abs() < 1e-12 * expected,
        "{total} vs {expected}"
    );
}

/// Drive torque of the cart's walks in the tests, N·m (the example's).
const TORQUE: f64 = 1.5;
/// The walks' start, mid-support: θ₀ = −60°.
const THETA0: f64 = -PI / 3.0;
const RTOL: f64 = 1e-10;

/// A walk from rest on level ground under a constant crank torque T: at every sample the
/// kinetic and potential energy plus the impact losses so far equal the drive's work
/// T·(θ₀ − θ), each from the samples and switches (not the run's own balance), within the
/// integration's error: at most rtol per step of the energies, over all steps. Every
/// support change under the plastic law loses energy, and the supports take turns
/// 3 → 1 → 2 → 3 as in the kinematic walk.
#[test]
fn the_carts_walk_from_rest_closes_its_energy_books() {
    let cart = Cart::new(&JansenLetters::HOLY_NUMBERS).unwrap();
    let walker = CartWalker::new(&cart, TORQUE).unwrap();
    let w = walk(
        &walker,
        &cart::settings(0.0, (THETA0, 0.0), (2.5, 1e-3), RTOL),
    )
    .unwrap();
    assert!(w.switches.len() >= 4, "{} switches", w.switches.len());
    for (k, s) in w.switches.iter().enumerate() {
        assert!(s.energy_lost > 0.0, "{s:?}");
        assert_eq!((s.from, s.to), ((k + 2) % 3, k % 3), "{s:?}");
        // The landing foot's skid: its x along the ground standing on the old foot, a
        // central difference in θ, times θ̇⁻. The feet ride on different links, so it is
        // not zero.
        let foot_x = |theta: f64| {
            let pose = walker
                .stand(s.from, theta, 0.0, None)
                .unwrap()
                .solve_new(theta)
                .unwrap();
            walker.feet()[s.to].point.kinematics(&pose).position.x
        };
        let h = 1e-6;
        let skid = (foot_x(s.theta + h) - foot_x(s.theta - h)) / (2.0 * h) * s.omega.0;
        assert!(skid.abs() > 1e-3, "{s:?}: {skid}");
        assert!(
            (s.skid_speed - skid).abs() < 1e-5 * skid.abs(),
            "{s:?} vs {skid}"
        );
    }
    let first = &w.samples[0];
    let last = w.samples.last().unwrap();
    let drive = TORQUE * (THETA0 - last.theta);
    let bound = w.summary.steps as f64 * RTOL * drive;
    let mut worst = 0.0f64;
    for s in &w.samples {
        let lost: f64 = w
            .switches
            .iter()
            .filter(|c| c.t <= s.t)
            .map(|c| c.energy_lost)
            .sum();
        let books =
            s.kinetic + (s.potential - first.potential) + lost - TORQUE * (THETA0 - s.theta);
        worst = worst.max(books.abs());
    }
    assert!(worst < bound, "{worst} J vs {bound} J");
    assert!(last.kinetic > 0.05 * drive, "{} of {drive}", last.kinetic);
}

/// The steady level walk over one support (a third of a turn): with loads that depend on
/// θ alone the kinetic energy after a period is an affine map of that before, of slope κ,
/// the share the period's one plastic impact keeps, so λ = κ; κ = I_js²/(I_j·I_s) here
/// from the two support linkages' poses at the switch's crank angle (geometry only). On
/// the orbit the drive's work per period, T·2π/3, is the impact's loss, within the energy
/// error of a period (about 300 steps at rtol 1e-10 of an 80 J kinetic energy: < 1e-6 of
/// the 3 J). The legs are identical and 120° apart, so the orbit over a whole turn is the
/// same: θ̇₀* again, λ cubed.
#[test]
fn the_carts_steady_walk_is_periodic_in_a_third_of_a_turn_with_lambda_kappa() {
    let cart = Cart::new(&JansenLetters::HOLY_NUMBERS).unwrap();
    let walker = CartWalker::new(&cart, TORQUE).unwrap();
    let s = cart::settings(0.0, (THETA0, 0.0), (1.0, 1e-3), RTOL);
    let third = cart::orbit(&walker, &s, -TAU / 3.0, -3.0, 1e-12).unwrap();
    assert!(third.is_stable(), "λ = {}", third.multiplier);
    let t = third.period_time;
    let along = walk(
        &walker,
        &cart::settings(0.0, (THETA0, third.omega0), (t, t / 100.0), RTOL),
    )
    .unwrap();
    assert_eq!(along.switches.len(), 1, "{:?}", along.switches);
    let sw = &along.switches[0];
    let before = walker
        .stand(sw.from, sw.theta, 0.0, None)
        .unwrap()
        .solve_new(sw.theta)
        .unwrap();
    let after = walker
        .stand(sw.to, sw.theta, sw.foot_x, Some(&before))
        .unwrap()
        .solve_new(sw.theta)
        .unwrap();
    let m = walker.masses();
    let kappa = cross_inertia(m, &before, &after).powi(2)
        / (cross_inertia(m, &before, &before) * cross_inertia(m, &after, &after));
    assert!(kappa < 1.0);
    assert!(
        (third.multiplier - kappa).abs() < 1e-5,
        "λ = {}, κ = {kappa}",
        third.multiplier
    );
    let work = TORQUE * TAU / 3.0;
    assert!(
        (sw.energy_lost - work).abs() < 1e-6 * work,
        "{} vs {work}",
        sw.energy_lost
    );
    let turn = cart::orbit(&walker, &s, -TAU, third.omega0, 1e-12).unwrap();
    assert!(
        (turn.omega0 - third.omega0).abs() < 1e-7 * third.omega0.abs(),
        "{} vs {}",
        turn.omega0,
        third.omega0
    );
    assert!(
        (turn.multiplier - third.multiplier.powi(3)).abs() < 1e-5,
        "{} vs {}³",
        turn.multiplier,
        third.multiplier
    );
}

/// The critical slope from the scan's two gravity moments (level and along the line,
/// combined as cos γ·M₀ + sin γ·M₁) against the walk's own gravity on a slope
/// (`Ground::load`) on every fifth crank angle of the scan's turn, each on its support foot: 0.01°
/// above γ_c the cart at rest accelerates forward (θ̈ < 0) at all of them, 0.01° below it
/// backward at the binding one (the scan here without the touch-down angles, so the binding
/// one is a grid angle); and with the masses the legs add, γ_c lies above the
/// frame-only figure.
#[test]
fn the_critical_slope_is_where_gravity_drives_at_every_crank_angle() {
    let cart = Cart::new(&JansenLetters::HOLY_NUMBERS).unwrap();
    let walker = CartWalker::new(&cart, 0.0).unwrap();
    // The crank-angle grid alone (no support-change angles): the binding angle is on it.
    let moments = slope::scan(&cart, &walker, &[]).unwrap();
    let (gamma_c, binding) = slope::critical_slope(&moments).unwrap();
    let accel = |gamma: f64, theta: f64| {
        let frame = cart.linkage.solve_new(theta).unwrap();
        let s = cart::support(&cart.feet(&frame));
        let ground = linkdyn::walking::Ground {
            slope: gamma,
            ..Default::default()
        };
        let l = walker.stand(s, theta, 0.0, None).unwrap();
        let eom = walker
            .eom(l)
            .unwrap()
            .with_load(ground.load().unwrap())
            .unwrap();
        let mut cfg = eom.linkage().solve_new(theta).unwrap();
        eom.terms(0.0, theta, 0.0, &mut cfg).unwrap().acceleration
    };
    let d = 0.01f64.to_radians();
    for k in 0..720 {
        let theta = -TAU * k as f64 / 720.0;
        let a = accel(gamma_c + d, theta);
        assert!(a < 0.0, "θ = {theta}: θ̈ = {a} at γ_c + 0.01°");
    }
    let a = accel(gamma_c - d, binding);
    assert!(a > 0.0, "θ̈ = {a} at γ_c − 0.01°, θ = {binding}");
    let frame_only = CartWalker::new(&cart, 0.0).unwrap().frame_only();
    let (gamma_f, _) =
        slope::critical_slope(&slope::scan(&cart, &frame_only, &[]).unwrap()).unwrap();
    assert!(gamma_c > gamma_f, "{gamma_c} vs {gamma_f}");
}
