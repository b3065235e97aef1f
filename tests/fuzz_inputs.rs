//! Property-based fuzzing of every public constructor and solver with hostile numbers
//! (NaN, ±∞, zero, negative zero, huge and tiny values mixed with ordinary ones): no panic,
//! never a silent NaN — either a typed error or finite results. proptest turns any panic
//! into a failure, so each property only has to check the results that do come back.
//! 12 700 cases in all (2 000 of them arbitrary builder topologies).

use linkdyn::eom::{Gravity, MassProperties, SpringDamper, Torque, TorqueLaw};
use linkdyn::integrate::{Dopri5, Dopri5Options, Rk4, Rk4Options};
use linkdyn::reference;
use linkdyn::{Assembly, Configuration, FourBar, GeneralisedEom, Linkage, SliderCrank, Vec2};
use proptest::prelude::*;

/// Ordinary values most of the time, hostile ones often.
fn nasty() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -2.0..2.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(1e300),
        1 => Just(-1e-300),
        1 => 1e-14..1e-9f64,
    ]
}

fn length() -> impl Strategy<Value = f64> {
    prop_oneof![4 => 0.01..0.2f64, 1 => nasty()]
}

fn assembly() -> impl Strategy<Value = Assembly> {
    prop_oneof![Just(Assembly::Open), Just(Assembly::Crossed)]
}

/// Every angle, coefficient and point of a solved configuration is finite.
fn all_finite(cfg: &Configuration) -> bool {
    cfg.bodies().iter().all(|b| {
        let p = b.point(Vec2::new(0.01, 0.0));
        [b.angle, b.h, b.h_prime].iter().all(|v| v.is_finite())
            && [p.position, p.h, p.h_prime]
                .iter()
                .all(|v| v.x.is_finite() && v.y.is_finite())
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2500))]

    #[test]
    fn four_bars_closed_and_generic(
        r in (length(), length(), length(), length()),
        asm in assembly(),
        theta0 in nasty(),
        theta in nasty(),
    ) {
        if let Ok(fb) = FourBar::new(r.0, r.1, r.2, r.3, asm) {
            prop_assert!(r.0 > 0.0 && r.1 > 0.0 && r.2 > 0.0 && r.3 > 0.0);
            let _ = fb.grashof();
            let _ = fb.input_range();
            if let Ok(cfg) = fb.solve_new(theta) {
                prop_assert!(theta.is_finite());
                prop_assert!(all_finite(&cfg));
            }
        }
        if let Ok((generic, _)) = reference::four_bar(r.0, r.1, r.2, r.3, asm, theta0) {
            let mut cfg = generic.configuration();
            if generic.solve(theta, &mut cfg).is_ok() {
                prop_assert!(all_finite(&cfg));
                prop_assert!(generic.residual(&cfg) < 1e-9);
            }
        }
    }

    #[test]
    fn slider_cranks_closed_and_generic(
        crank in length(), rod in length(), offset in nasty(),
        asm in assembly(), theta0 in nasty(), theta in nasty(),
    ) {
        if let Ok(sc) = SliderCrank::new(crank, rod, offset, asm) {
            if let Ok(cfg) = sc.solve_new(theta) {
                prop_assert!(all_finite(&cfg));
            }
        }
        if let Ok((generic, _)) = reference::slider_crank(crank, rod, offset, asm, theta0) {
            if let Ok(cfg) = generic.solve_new(theta) {
                prop_assert!(all_finite(&cfg));
            }
        }
    }

    #[test]
    fn mass_properties_and_loads(
        m in nasty(), cg in (nasty(), nasty()), j in nasty(),
        k in nasty(), l0 in nasty(), c in nasty(),
        g in nasty(), gamma in nasty(), t0 in nasty(), w0 in nasty(),
        body in 0usize..6,
    ) {
        let mp = MassProperties::new(m, Vec2::new(cg.0, cg.1), j);
        if mp.is_ok() {
            prop_assert!(m >= 0.0 && j >= 0.0 && cg.0.is_finite() && cg.1.is_finite());
        }
        if let Ok(p) = MassProperties::point(m, Vec2::new(cg.0, cg.1)) {
            prop_assert!(p.mass.is_finite() && p.mass >= 0.0);
        }
        let spring = SpringDamper::new((body, Vec2::zeros()), (0, Vec2::new(cg.0, cg.1)), k, l0, c);
        if spring.is_ok() {
            prop_assert!(k >= 0.0 && l0 >= 0.0 && c >= 0.0);
        }
        let gravity = Gravity::on_slope(g, gamma);
        let torque = Torque::new(body, 0, TorqueLaw::MotorLine { stall_torque: t0, no_load_speed: w0 });

        // A four-bar EOM with these parts: building validates, evaluating stays finite.
        let (fb, _) = reference::four_bar(0.1, 0.03, 0.09, 0.08, Assembly::Open, 0.3).unwrap();
        let masses = vec![MassProperties::massless(), mp.unwrap_or(MassProperties::massless()),
            MassProperties::point(0.2, Vec2::new(0.045, 0.0)).unwrap(),
            MassProperties::point(0.1, Vec2::new(0.04, 0.0)).unwrap()];
        let Ok(mut eom) = GeneralisedEom::new(fb, masses) else { return Ok(()) };
        let mut accepted = 0;
        for load in [
            spring.map(|s| Box::new(s) as Box<dyn linkdyn::Load>),
            gravity.map(|s| Box::new(s) as Box<dyn linkdyn::Load>),
            torque.map(|s| Box::new(s) as Box<dyn linkdyn::Load>),
        ].into_iter().flatten() {
            if eom.add_load(load).is_ok() {
                accepted += 1;
            }
        }
        if body >= 4 {
            // A body that does not exist: every load naming it must have been refused.
            prop_assert!(accepted <= 1, "loads on body {body} accepted");
        }
        let mut cfg = eom.linkage().configuration();
        if let Ok(terms) = eom.terms(0.0, 0.5, 3.0, &mut cfg) {
            prop_assert!(terms.inertia.is_finite() && terms.inertia > 0.0);
            prop_assert!(terms.centripetal.is_finite());
            prop_assert!(terms.moment.is_finite(), "{terms:?}");
            prop_assert!(terms.acceleration.is_finite());
        }
    }

    #[test]
    fn integrator_options(
        rtol in nasty(), atol in nasty(), h0 in nasty(), hmax in nasty(), hmin in nasty(),
        steps in 0usize..50, tend in nasty(), y0 in (nasty(), nasty()),
    ) {
        struct Oscillator;
        impl linkdyn::integrate::OdeSystem for Oscillator {
            fn derivative(&mut self, _t: f64, y: linkdyn::integrate::State)
                -> linkdyn::Result<linkdyn::integrate::State> {
                Ok([y[1], -y[0]])
            }
        }
        let o = Dopri5Options {
            rtol,
            atol: [atol, atol],
            initial_step: Some(h0),
            max_step: hmax,
            min_step_relative: hmin,
            max_steps: steps,
            ..Default::default()
        };
        if let Ok(mut d) = Dopri5::new(o) {
            if let Ok(out) = d.integrate(&mut Oscillator, 0.0, [y0.0, y0.1], tend, |_| {}) {
                prop_assert!(out.y[0].is_finite() && out.y[1].is_finite());
                prop_assert_eq!(out.t, tend);
            }
        }
        if let Ok(mut r) = Rk4::new(Rk4Options { step: h0, max_steps: steps, ..Default::default() }) {
            if let Ok(out) = r.integrate(&mut Oscillator, 0.0, [y0.0, y0.1], tend, |_| {}) {
                prop_assert!(out.y[0].is_finite() && out.y[1].is_finite());
            }
        }
    }
}

#[cfg(feature = "quadruped")]
mod quadruped {
    use super::nasty;

    /// Values from `range` most of the time, hostile ones often enough.
    fn mostly(range: std::ops::Range<f64>) -> impl Strategy<Value = f64> {
        prop_oneof![6 => range, 1 => nasty()]
    }
    use linkdyn::quadruped::{
        kinematic_gait, CrankArrangement, Drive, LegDimensions, Machine, MassAssumptions,
        WalkOptions,
    };
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(500))]

        #[test]
        fn leg_dimensions_and_masses(
            scale in (0.5..1.5f64, 0.5..1.5f64, 0.5..1.5f64),
            bad in nasty(), which in 0usize..4, density in nasty(),
        ) {
            let mut d = LegDimensions::design_n();
            d.r2 *= scale.0;
            d.r3 *= scale.1;
            d.r4 *= scale.2;
            match which {
                0 => d.r10 = bad,
                1 => d.alpha = bad,
                2 => d.r11 = bad,
                _ => {}
            }
            let mass = MassAssumptions { wood_density: density, ..Default::default() };
            if let Ok(m) = Machine::new(d, CrankArrangement::B, mass) {
                prop_assert!(density.is_finite() && density >= 0.0, "density {density} accepted");
                if let Ok(g) = kinematic_gait(&m, 0.0, 1.0, 2f64.to_radians()) {
                    let f = g.figures();
                    prop_assert!(f.advance_per_turn.is_finite() && f.stride_height.is_finite());
                    prop_assert!(f.pitch_deg.0.is_finite() && f.pitch_deg.1.is_finite());
                }
            }
        }

    }

    proptest! {
        // Each case walks the whole machine (a few ms): fewer of them.
        #![proptest_config(ProptestConfig::with_cases(200))]

        #[test]
        fn walk_options(
            torque in mostly(-0.01..0.01), slope in mostly(-0.1..0.1),
            gravity in mostly(0.0..10.0), duration in mostly(0.0..0.02),
            dt in mostly(1e-4..1e-2), rtol in mostly(1e-10..1e-6), wheel in any::<bool>(),
        ) {
            let m = Machine::new(
                LegDimensions::design_n(), CrankArrangement::A, MassAssumptions::default(),
            ).unwrap();
            let o = WalkOptions {
                torque, slope, gravity,
                duration,
                output_interval: dt,
                rtol,
                drive: if wheel { Drive::WheelShaft } else { Drive::CrankShaft },
                ..Default::default()
            };
            if let Ok(w) = m.walk(&o) {
                for s in &w.samples {
                    prop_assert!(s.t.is_finite() && s.theta.is_finite() && s.omega.is_finite());
                    prop_assert!(s.alpha.is_finite() && s.kinetic.is_finite());
                }
                prop_assert!(w.energy_balance_error.is_finite());
            }
        }
    }
}

/// One random pair for the builder fuzz: kind, bodies (possibly unknown), points.
#[derive(Debug, Clone)]
struct PairSpec {
    kind: u8,
    a: usize,
    b: usize,
    pa: (f64, f64),
    pb: (f64, f64),
    dir: (f64, f64),
    extra: f64,
}

fn pair_spec() -> impl Strategy<Value = PairSpec> {
    (
        0u8..4,
        0usize..6,
        0usize..6,
        (length(), length()),
        (length(), length()),
        (nasty(), nasty()),
        nasty(),
    )
        .prop_map(|(kind, a, b, pa, pb, dir, extra)| PairSpec {
            kind,
            a,
            b,
            pa,
            pb,
            dir,
            extra,
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Arbitrary topologies (random pairs of every kind between up to five bodies, bodies
    /// that do not exist, coincident and hostile points, any input): building and solving
    /// never panics, and a linkage that builds solves to finite, closed configurations.
    #[test]
    fn planar_builder_with_arbitrary_topologies(
        bodies in 1usize..5,
        angles in proptest::collection::vec(nasty(), 5),
        pairs in proptest::collection::vec(pair_spec(), 1..9),
        input in 0usize..9,
        theta in nasty(),
    ) {
        use linkdyn::{BodyId, PlanarBuilder};
        let mut b = PlanarBuilder::new();
        for (i, a) in angles.iter().take(bodies).enumerate() {
            b.body(&format!("body {}", i + 1), *a);
        }
        let v = |p: (f64, f64)| Vec2::new(p.0, p.1);
        let mut joints = Vec::new();
        for p in &pairs {
            let (a, bb) = (BodyId::new(p.a), BodyId::new(p.b));
            let j = match p.kind {
                0 | 1 => b.revolute(a, v(p.pa), bb, v(p.pb)),
                2 => b.prismatic(a, v(p.pa), v(p.dir), bb, v(p.pb), p.extra),
                _ => b.rolling(a, v(p.pa), v(p.dir), bb, v(p.pb), p.extra, 0.0),
            };
            joints.push(j);
        }
        let j = joints[input % joints.len()];
        b.input(j, 0.0);
        if let Ok(linkage) = b.build() {
            let mut cfg = linkage.configuration();
            if linkage.solve(theta, &mut cfg).is_ok() {
                prop_assert!(all_finite(&cfg));
                prop_assert!(linkage.residual(&cfg) < 1e-9);
            }
        }
    }
}
