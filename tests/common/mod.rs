//! Shared by the EOM tests: the reduced equation of motion as an ODE, mass properties of
//! the reference mechanisms, and a Gauss–Legendre rule.
#![allow(dead_code)] // each test file uses its own part

use linkdyn::integrate::{Dopri5, Dopri5Options, OdeSystem, Report, State};
use linkdyn::{Configuration, GeneralisedEom, Linkage, MassProperties, Result, Vec2};

/// y′ = (θ̇, (M − Cθ̇²)/I) of a [`GeneralisedEom`], solving the linkage from the last
/// configuration (branch continuity).
pub struct Reduced<L: Linkage> {
    pub eom: GeneralisedEom<L>,
    pub cfg: Configuration,
}

impl<L: Linkage> Reduced<L> {
    pub fn new(eom: GeneralisedEom<L>, theta0: f64) -> Self {
        let mut cfg = eom.linkage().configuration();
        eom.linkage().solve(theta0, &mut cfg).unwrap();
        Self { eom, cfg }
    }

    /// ½Iθ̇² + V at (θ, θ̇), J.
    pub fn energy(&mut self, y: State) -> f64 {
        self.eom.linkage().solve(y[0], &mut self.cfg).unwrap();
        self.eom.kinetic_energy(y[1], &self.cfg) + self.eom.potential_energy(&self.cfg)
    }

    /// Kinetic energy ½Iθ̇² at (θ, θ̇), J.
    pub fn kinetic(&mut self, y: State) -> f64 {
        self.eom.linkage().solve(y[0], &mut self.cfg).unwrap();
        self.eom.kinetic_energy(y[1], &self.cfg)
    }
}

impl<L: Linkage> OdeSystem for Reduced<L> {
    fn derivative(&mut self, t: f64, y: State) -> Result<State> {
        let terms = self.eom.terms(t, y[0], y[1], &mut self.cfg)?;
        Ok([y[1], terms.acceleration])
    }
}

/// Tight DOPRI5 options: rtol 1e-12, atol 1e-14 on both components.
pub fn tight() -> Dopri5Options {
    Dopri5Options {
        rtol: 1e-12,
        atol: [1e-14; 2],
        ..Default::default()
    }
}

/// Integrates with DOPRI5 and returns the state at every accepted step end (t, y).
pub fn dopri_steps<S: OdeSystem>(
    sys: &mut S,
    opts: Dopri5Options,
    y0: State,
    t_end: f64,
) -> Vec<(f64, State)> {
    let mut out = vec![(0.0, y0)];
    Dopri5::new(opts)
        .unwrap()
        .integrate(sys, 0.0, y0, t_end, |r| {
            if let Report::Step(s) = r {
                out.push((s.t1(), s.y1()));
            }
        })
        .unwrap();
    out
}

/// A uniform bar of mass `m` (kg) along the body's x axis from `from` to `to` (m), with an
/// extra point mass `extra` (kg) at local `at` (m), so the centre of gravity is off the
/// line of the pins.
pub fn bar_with_mass(m: f64, from: f64, to: f64, extra: f64, at: Vec2) -> MassProperties {
    MassProperties::combine(&[
        MassProperties::uniform_bar(m, Vec2::new(from, 0.0), Vec2::new(to, 0.0)).unwrap(),
        MassProperties::point(extra, at).unwrap(),
    ])
}

/// Mass properties of the four-bar and the (closed-form or reference) slider-crank bodies
/// (0 ground, 1 crank, 2 coupler / rod, 3 rocker / slider), lengths in m.
pub fn four_bar_masses(r2: f64, r3: f64, r4: f64) -> Vec<MassProperties> {
    vec![
        MassProperties::massless(),
        bar_with_mass(0.10, 0.0, r2, 0.05, Vec2::new(-0.3 * r2, 0.2 * r2)),
        bar_with_mass(0.30, 0.0, r3, 0.08, Vec2::new(0.4 * r3, 0.3 * r3)),
        bar_with_mass(0.20, 0.0, r4, 0.0, Vec2::zeros()),
    ]
}

/// Crank, rod (uniform bars) and a 0.4 kg slider for a slider-crank, lengths in m.
pub fn slider_crank_masses(crank: f64, rod: f64) -> Vec<MassProperties> {
    vec![
        MassProperties::massless(),
        bar_with_mass(0.10, 0.0, crank, 0.05, Vec2::new(-0.5 * crank, 0.1 * crank)),
        bar_with_mass(0.25, 0.0, rod, 0.0, Vec2::zeros()),
        MassProperties::new(0.4, Vec2::new(0.01, 0.005), 2e-5).unwrap(),
    ]
}

/// Nodes and weights of the 5-point Gauss–Legendre rule on [−1, 1].
const GL5: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// ∫ f over [a, b] by the composite 5-point Gauss–Legendre rule on `panels` panels
/// (order 10).
pub fn gauss_legendre(mut f: impl FnMut(f64) -> f64, a: f64, b: f64, panels: usize) -> f64 {
    let w = (b - a) / panels as f64;
    (0..panels)
        .map(|k| {
            let mid = a + (k as f64 + 0.5) * w;
            GL5.iter()
                .map(|(x, wt)| wt * f(mid + 0.5 * w * x))
                .sum::<f64>()
                * 0.5
                * w
        })
        .sum()
}
