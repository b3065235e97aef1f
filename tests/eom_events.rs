//! Event location on a linkage EOM: a four-bar swinging under gravity crosses a given crank
//! angle on the way up and on the way back; the located times are checked against times
//! from energy conservation, t = ∫ dθ/θ̇ with θ̇(θ) = √(2(E − V(θ))/I(θ)), by quadrature.

mod common;

use common::{four_bar_masses, gauss_legendre, tight, Reduced};
use linkdyn::integrate::{Direction, Dopri5, EventAction, OdeSystem, Report, State};
use linkdyn::{Assembly, FourBar, GeneralisedEom, Gravity, Linkage, Result};

struct Crossing {
    inner: Reduced<FourBar>,
    angle: f64,
}

impl OdeSystem for Crossing {
    fn derivative(&mut self, t: f64, y: State) -> Result<State> {
        self.inner.derivative(t, y)
    }
    fn event_count(&self) -> usize {
        1
    }
    fn events(&mut self, _t: f64, y: State, out: &mut [f64]) -> Result<()> {
        out[0] = y[0] - self.angle;
        Ok(())
    }
    fn event_direction(&self, _i: usize) -> Direction {
        Direction::Either
    }
    fn on_event(&mut self, _i: usize, _t: f64, _y: State) -> Result<EventAction> {
        Ok(EventAction::Continue)
    }
}

fn pendulum() -> GeneralisedEom<FourBar> {
    // A metre-scale crank-rocker: swings last a good fraction of a second.
    let (r2, r3, r4) = (0.3, 0.9, 0.7);
    let fb = FourBar::new(1.0, r2, r3, r4, Assembly::Open).unwrap();
    GeneralisedEom::new(fb, four_bar_masses(r2, r3, r4))
        .unwrap()
        .with_load(Gravity::down(9.81).unwrap())
        .unwrap()
}

#[test]
fn located_crossings_of_a_swinging_four_bar_match_the_energy_quadrature() {
    let eom = pendulum();
    let fb = *eom.linkage();
    // I(θ) (kg·m²) and V(θ) (J) from the closed-form solve at θ.
    let iv = |th: f64| {
        let c = fb.solve_new(th).unwrap();
        (eom.inertia_terms(&c).0, eom.potential_energy(&c))
    };
    // Start at the bottom of the swing (the minimum of V on a 1 mrad grid) at 6 rad/s.
    let bottom = (0..6283)
        .map(|i| i as f64 * 1e-3)
        .min_by(|a, b| iv(*a).1.total_cmp(&iv(*b).1))
        .unwrap();
    let y0 = [bottom, 6.0];
    let (i0, v0) = iv(y0[0]);
    let energy = 0.5 * i0 * y0[1] * y0[1] + v0;
    let k = |th: f64| energy - iv(th).1; // kinetic energy at θ
                                         // The turning point θt: first zero of K above θ0 (scan, then bisection to round-off).
    let mut hi = y0[0];
    while k(hi) > 0.0 {
        hi += 1e-3;
        assert!(
            hi < y0[0] + std::f64::consts::TAU,
            "the crank goes over the top"
        );
    }
    let mut lo = hi - 1e-3;
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if k(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let turn = lo;
    assert!(turn - y0[0] > 0.5, "a swing of {} rad only", turn - y0[0]);
    // T(θa) = ∫_{θa}^{θt} dθ/θ̇ = ∫_0^{√(θt−θa)} 2u du / θ̇(θt − u²): smooth in u.
    let time_to_turn = |from: f64, panels: usize| {
        gauss_legendre(
            |u| {
                let th = turn - u * u;
                let kin = k(th);
                assert!(kin > 0.0, "K({th}) = {kin} at a node");
                2.0 * u / (2.0 * kin / iv(th).0).sqrt()
            },
            0.0,
            (turn - from).sqrt(),
            panels,
        )
    };
    let angle = y0[0] + 0.7 * (turn - y0[0]);
    let quad = |panels| {
        let (t0, t1) = (time_to_turn(y0[0], panels), time_to_turn(angle, panels));
        (t0 - t1, t0 + t1)
    };
    // Few panels of an order-10 rule: the integrand is analytic in u, and nodes close to
    // u = 0 would amplify the round-off of E − V there (∝ 1/u_min; ~5e-13 s at 50
    // panels). The check below bounds the reference's error far under the 1e-10 s target.
    let (rise, fall) = quad(25);
    let (rise2, fall2) = quad(50);
    assert!(
        (rise - rise2).abs() < 1e-12 && (fall - fall2).abs() < 1e-12,
        "quadrature not converged: {rise} vs {rise2}, {fall} vs {fall2}"
    );

    let mut sys = Crossing {
        inner: Reduced::new(pendulum(), y0[0]),
        angle,
    };
    let mut events = Vec::new();
    Dopri5::new(tight())
        .unwrap()
        .integrate(&mut sys, 0.0, y0, fall + 1e-3, |r| {
            if let Report::Event(e) = r {
                events.push(*e);
            }
        })
        .unwrap();
    assert_eq!(events.len(), 2, "{events:?}");
    assert!(events[0].before[1] > 0.0 && events[1].before[1] < 0.0);
    eprintln!(
        "crossings at {:.15} s and {:.15} s; quadrature {rise:.15} s and {fall:.15} s",
        events[0].t, events[1].t
    );
    for (e, t) in events.iter().zip([rise, fall]) {
        assert!(
            (e.t - t).abs() < 1e-10,
            "located {} s, energy quadrature {t} s: {:e} s apart",
            e.t,
            e.t - t
        );
        assert!((e.before[0] - angle).abs() < 1e-10);
    }
}
