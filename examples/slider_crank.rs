//! Flywheel sizing for a single-cylinder four-stroke engine with Eksergian's equation.
//!
//! Engine (all assumed, typical of a 500 cm³ single): bore 86 mm, stroke 86 mm (crank radius
//! 43 mm), connecting rod 143 mm between centres, no offset. Masses: balanced crankshaft
//! (centre of gravity on the axis) with J = 6e-3 kg·m² before the flywheel; rod 0.55 kg,
//! centre of gravity 40 mm from the crank pin, J = 1.2e-3 kg·m²; piston with pin and rings
//! 0.45 kg. Horizontal cylinder, gravity down.
//!
//! Gas pressure (a user-defined [`Load`]), a simple indicator-diagram model over the
//! 720° cycle, ψ = θ mod 4π from the top dead centre that starts the intake stroke:
//! intake at 0.95 bar; compression and expansion p = p_in·(V_bdc/V)^1.32·(1 + 3·x_b),
//! x_b the Wiebe burnt fraction 1 − exp(−5((ψ − ψ_s)/50°)³) from ψ_s = 20° before the
//! firing TDC (so the pressure rises 4-fold at complete combustion); exhaust blow-down
//! blended smoothly to 1.05 bar from 40° before to 20° after the bottom dead centre;
//! exhaust at 1.05 bar. Compression ratio 10; the crankcase side of the piston is at
//! 1 bar. A constant resistance torque equal to the mean indicated torque loads the crank.
//!
//! The run starts at 3000 rpm at the TDC of the intake stroke. With a moment that depends
//! on θ only and a constant resistance, the motion is periodic in θ from the first cycle
//! (the example checks it); the fluctuation is measured on the third cycle between
//! extrema of θ̇ located as events (θ̈ = 0) and the cycle ends (θ = 4πk). The flywheel
//! inertia giving (ω_max − ω_min)/ω_mean = 2 % is found by a root search over simulations
//! and compared with the energy method J = ΔE_max/(δ·ω²).
//!
//! `cargo run --release --example slider_crank`

use linkdyn::integrate::{
    Direction, Dopri5, Dopri5Options, EventAction, OdeSystem, Report, State, Termination,
};
use linkdyn::{
    Assembly, Configuration, GeneralisedEom, Gravity, Linkage, Load, LoadContext, MassProperties,
    SliderCrank, Torque, TorqueLaw, Vec2,
};
use std::f64::consts::{PI, TAU};

const BORE: f64 = 0.086; // m
const CRANK: f64 = 0.043; // m (stroke / 2)
const ROD: f64 = 0.143; // m
const COMPRESSION_RATIO: f64 = 10.0;
const P_INTAKE: f64 = 0.95e5; // Pa
const P_EXHAUST: f64 = 1.05e5; // Pa
const P_CRANKCASE: f64 = 1.0e5; // Pa
const POLYTROPIC: f64 = 1.32;
const COMBUSTION_RISE: f64 = 4.0; // pressure ratio at complete combustion
const OMEGA_START: f64 = 3000.0 * TAU / 60.0; // rad/s
const TARGET: f64 = 0.02; // (ω_max − ω_min)/ω_mean
const CYCLE: f64 = 4.0 * PI; // rad of crank per cycle

/// The cylinder's gas: pressure over the cycle and its generalised moment on the crank.
#[derive(Debug, Clone, Copy)]
struct GasPressure {
    area: f64,
    clearance: f64,
    x_tdc: f64,
}

impl GasPressure {
    fn new() -> Self {
        let area = PI * BORE * BORE / 4.0;
        let swept = area * 2.0 * CRANK;
        Self {
            area,
            clearance: swept / (COMPRESSION_RATIO - 1.0),
            x_tdc: CRANK + ROD,
        }
    }

    /// Cylinder volume (m³) with the piston pin at x (m).
    fn volume(&self, x: f64) -> f64 {
        self.clearance + self.area * (self.x_tdc - x)
    }

    /// Cylinder pressure (Pa) at crank angle θ (rad) with the pin at x (m).
    fn pressure(&self, theta: f64, x: f64) -> f64 {
        let psi = theta.rem_euclid(CYCLE);
        let deg = PI / 180.0;
        let v_bdc = self.clearance + self.area * 2.0 * CRANK;
        let closed = || {
            let start = 2.0 * PI - 20.0 * deg;
            let u = ((psi - start) / (50.0 * deg)).max(0.0);
            let burnt = 1.0 - (-5.0 * u.powi(3)).exp();
            P_INTAKE
                * (v_bdc / self.volume(x)).powf(POLYTROPIC)
                * (1.0 + (COMBUSTION_RISE - 1.0) * burnt)
        };
        let (evo, blown) = (3.0 * PI - 40.0 * deg, 3.0 * PI + 20.0 * deg);
        if psi < PI {
            P_INTAKE
        } else if psi < evo {
            closed()
        } else if psi < blown {
            let s = (psi - evo) / (blown - evo);
            let s = s * s * (3.0 - 2.0 * s);
            (1.0 - s) * closed() + s * P_EXHAUST
        } else {
            P_EXHAUST
        }
    }
}

impl Load for GasPressure {
    /// M = F·h_g of the pin: the net gas force −(p − p_crankcase)·A along x.
    fn generalised(&self, ctx: &LoadContext<'_>) -> f64 {
        let pin = ctx.config.body(3);
        let p = self.pressure(ctx.theta, pin.origin.x);
        -(p - P_CRANKCASE) * self.area * pin.origin_h.x
    }
    fn name(&self) -> String {
        "gas".into()
    }
}

fn masses(flywheel: f64) -> linkdyn::Result<Vec<MassProperties>> {
    Ok(vec![
        MassProperties::massless(),
        MassProperties::new(0.0, Vec2::zeros(), 6e-3 + flywheel)?,
        MassProperties::new(0.55, Vec2::new(0.040, 0.0), 1.2e-3)?,
        MassProperties::point(0.45, Vec2::zeros())?,
    ])
}

fn engine(flywheel: f64, resistance: f64) -> linkdyn::Result<GeneralisedEom<SliderCrank>> {
    let sc = SliderCrank::new(CRANK, ROD, 0.0, Assembly::Open)?;
    GeneralisedEom::new(sc, masses(flywheel)?)?
        .with_load(GasPressure::new())?
        .with_load(Gravity::down(9.81)?)?
        .with_load(Torque::new(1, 0, TorqueLaw::Constant(-resistance))?)
}

/// ∫₀^{4π} f(θ) dθ by the composite Simpson rule on 7200 intervals (0.1°).
fn over_cycle(mut f: impl FnMut(f64) -> linkdyn::Result<f64>) -> linkdyn::Result<f64> {
    let n = 7200;
    let h = CYCLE / n as f64;
    let mut s = f(0.0)? + f(CYCLE)?;
    for k in 1..n {
        s += f(k as f64 * h)? * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    Ok(s * h / 3.0)
}

/// The engine as an ODE with three event functions: θ̈ (extrema of θ̇), sin(θ/4) (the
/// ends of the cycles, θ = 4πk) and θ̇ falling through 0 (a stall).
struct Run {
    eom: GeneralisedEom<SliderCrank>,
    cfg: Configuration,
    /// The run stops at the cycle end θ = `stop_at` (rad).
    stop_at: f64,
}

impl OdeSystem for Run {
    fn derivative(&mut self, t: f64, y: State) -> linkdyn::Result<State> {
        Ok([
            y[1],
            self.eom.terms(t, y[0], y[1], &mut self.cfg)?.acceleration,
        ])
    }
    fn event_count(&self) -> usize {
        3
    }
    fn events(&mut self, t: f64, y: State, out: &mut [f64]) -> linkdyn::Result<()> {
        out[0] = self.eom.terms(t, y[0], y[1], &mut self.cfg)?.acceleration;
        out[1] = (y[0] / 4.0).sin();
        out[2] = y[1];
        Ok(())
    }
    fn event_direction(&self, i: usize) -> Direction {
        if i == 2 {
            Direction::Falling
        } else {
            Direction::Either
        }
    }
    fn on_event(&mut self, i: usize, _t: f64, y: State) -> linkdyn::Result<EventAction> {
        Ok(if i == 2 || (i == 1 && y[0] > self.stop_at - 1.0) {
            EventAction::Stop
        } else {
            EventAction::Continue
        })
    }
}

/// Speed over one cycle: (ω_max − ω_min)/ω_mean, ω_mean = 4π / cycle time (rad/s).
#[derive(Debug, Clone, Copy)]
struct Fluctuation {
    delta: f64,
    mean: f64,
}

/// Simulates three cycles with flywheel inertia `flywheel` (kg·m²) and returns the
/// fluctuation of the second and of the third, or the crank angle (rad) where the engine
/// stalled.
fn simulate(flywheel: f64, resistance: f64) -> linkdyn::Result<Result<[Fluctuation; 2], f64>> {
    let eom = engine(flywheel, resistance)?;
    let cfg = eom.linkage().solve_new(0.0)?;
    let mut run = Run {
        eom,
        cfg,
        stop_at: 3.0 * CYCLE,
    };
    let mut dopri = Dopri5::new(Dopri5Options {
        rtol: 1e-10,
        atol: [1e-10, 1e-8],
        // at most 0.2 rad of crank per step at the start speed, so that two extrema of θ̇
        // never fall in one step (they would cancel and go unseen)
        max_step: 0.2 / OMEGA_START,
        ..Default::default()
    })?;
    // (t, θ, θ̇) at every event, in order.
    let mut marks: Vec<(f64, f64, f64)> = vec![(0.0, 0.0, OMEGA_START)];
    // The cycle-end or the stall event stops the run; the time limit is a guard.
    let out = dopri.integrate(&mut run, 0.0, [0.0, OMEGA_START], 10.0, |r| {
        if let Report::Event(e) = r {
            marks.push((e.t, e.before[0], e.before[1]));
        }
    })?;
    if out.termination != (Termination::Event { index: 1 }) {
        return Ok(Err(out.y[0]));
    }
    let cycle = |k: f64| -> linkdyn::Result<Fluctuation> {
        let (from, to) = (k * CYCLE, (k + 1.0) * CYCLE);
        let inside: Vec<_> = marks
            .iter()
            .filter(|m| m.1 >= from - 1e-6 && m.1 <= to + 1e-6)
            .collect();
        let (first, last) = match (inside.first(), inside.last()) {
            (Some(a), Some(b)) if (a.1 - from).abs() < 1e-6 && (b.1 - to).abs() < 1e-6 => (a, b),
            _ => {
                return Err(linkdyn::Error::InvalidParameter {
                    item: format!("cycle {k} of the engine run (flywheel {flywheel} kg·m²)"),
                    value: k,
                    reason: "the cycle ends were not both located",
                })
            }
        };
        let (lo, hi) = inside.iter().fold((f64::INFINITY, 0.0_f64), |(lo, hi), m| {
            (lo.min(m.2), hi.max(m.2))
        });
        let mean = (last.1 - first.1) / (last.0 - first.0);
        Ok(Fluctuation {
            delta: (hi - lo) / mean,
            mean,
        })
    };
    Ok(Ok([cycle(1.0)?, cycle(2.0)?]))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let gas = GasPressure::new();
    let sc = SliderCrank::new(CRANK, ROD, 0.0, Assembly::Open)?;
    let bare = GeneralisedEom::new(sc, masses(0.0)?)?.with_load(gas)?;
    let mut cfg = sc.configuration();
    // (gas moment N·m, I kg·m², pin x m) at θ.
    let mut at = |th: f64| -> linkdyn::Result<(f64, f64, f64)> {
        sc.solve(th, &mut cfg)?;
        let pin = cfg.body(3).origin.x;
        Ok((bare.moment(0.0, 0.0, &cfg), bare.inertia_terms(&cfg).0, pin))
    };
    // Indicated work per cycle two ways: ∮M dθ with the crate's h_g, and ∮(p − p_cc) dV
    // by differences of the volume.
    let work = over_cycle(|th| Ok(at(th)?.0))?;
    let n = 7200;
    let h = CYCLE / n as f64;
    let (mut work_pv, mut peak) = (0.0, 0.0_f64);
    for k in 0..n {
        let (t0, t1) = (k as f64 * h, (k + 1) as f64 * h);
        let (x0, x1) = (at(t0)?.2, at(t1)?.2);
        let pm = 0.5 * (gas.pressure(t0, x0) + gas.pressure(t1, x1));
        work_pv += (pm - P_CRANKCASE) * (gas.volume(x1) - gas.volume(x0));
        peak = peak.max(gas.pressure(t0, x0));
    }
    let torque = work / CYCLE;
    let swept = gas.area * 2.0 * CRANK;
    println!("single-cylinder four-stroke: bore 86 mm, stroke 86 mm, rod 143 mm, ε = 10");
    println!(
        "indicated work {work:.2} J/cycle (∮(p − p_cc)dV: {work_pv:.2} J), \
         IMEP {:.2} bar, peak pressure {:.1} bar",
        work / swept / 1e5,
        peak / 1e5
    );
    println!(
        "mean indicated torque {torque:.3} N·m = the resistance; {:.2} kW at 3000 rpm",
        torque * OMEGA_START / 1e3
    );

    // Energy method (constant inertia): ΔE_max of the turning-moment diagram over a cycle,
    // (a) gas torque only, E(θ) = ∫(M_gas − T)dθ; (b) with the reciprocating-mass inertia
    // torque −C(θ)ω̄² as well, E(θ) − ½(I(θ) − I(0))ω̄².
    let w2 = OMEGA_START * OMEGA_START;
    let (m0, i0, _) = at(0.0)?;
    let (mut prev, mut e_gas, mut inertia_mean) = (m0 - torque, 0.0, 0.0);
    let (mut gas_range, mut all_range) = ((0.0_f64, 0.0_f64), (0.0_f64, 0.0_f64));
    for k in 1..=n {
        let (m, i, _) = at(k as f64 * h)?;
        e_gas += 0.5 * h * (prev + m - torque);
        prev = m - torque;
        inertia_mean += i / n as f64;
        let e_all = e_gas - 0.5 * (i - i0) * w2;
        gas_range = (gas_range.0.min(e_gas), gas_range.1.max(e_gas));
        all_range = (all_range.0.min(e_all), all_range.1.max(e_all));
    }
    let j_gas = (gas_range.1 - gas_range.0) / (TARGET * w2);
    let j_all = (all_range.1 - all_range.0) / (TARGET * w2);

    match simulate(0.0, torque)? {
        Ok([c2, c3]) => println!(
            "no flywheel (mechanism mean I {inertia_mean:.4} kg·m²): fluctuation {:.2} % \
             at ω_mean {:.1} rad/s (previous cycle {:.2} %)",
            100.0 * c3.delta,
            c3.mean,
            100.0 * c2.delta
        ),
        Err(theta) => println!(
            "no flywheel (mechanism mean I {inertia_mean:.4} kg·m²): the engine stalls at \
             θ = {:.0}° of the cycle",
            theta.to_degrees()
        ),
    }

    let mut trend = String::new();
    for j in [0.1, 0.2, 0.4, 0.8] {
        match simulate(j, torque)? {
            Ok([_, c]) => trend += &format!(" {j} → {:.2} %;", 100.0 * c.delta),
            Err(_) => trend += &format!(" {j} → stalls;"),
        }
    }
    println!(
        "fluctuation by flywheel inertia (kg·m²):{}",
        trend.trim_end_matches(';')
    );

    // Root search on the flywheel inertia (δ decreases with J): bracket by doubling, then
    // the Illinois method on ln J.
    // A stall counts as too much fluctuation.
    let f = |j: f64| -> linkdyn::Result<f64> {
        Ok(simulate(j, torque)?.map_or(1.0, |c| c[1].delta) - TARGET)
    };
    let (mut a, mut fa) = (1e-3, f(1e-3)?);
    let (mut b, mut fb) = (a, fa);
    while fb > 0.0 {
        (a, fa) = (b, fb);
        b *= 2.0;
        fb = f(b)?;
    }
    let (mut la, mut lb) = (a.ln(), b.ln());
    let (mut side, mut evaluations) = (0, 0);
    while (lb - la).abs() > 1e-9 && evaluations < 60 {
        let lc = lb - fb * (lb - la) / (fb - fa);
        let fc = f(lc.exp())?;
        evaluations += 1;
        if fc == 0.0 {
            (la, lb) = (lc, lc);
        } else if (fc > 0.0) == (fa > 0.0) {
            (la, fa) = (lc, fc);
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        } else {
            (lb, fb) = (lc, fc);
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        }
    }
    let flywheel = (0.5 * (la + lb)).exp();
    let [previous, check] =
        simulate(flywheel, torque)?.map_err(|theta| linkdyn::Error::InvalidParameter {
            item: "the flywheel found by the root search".into(),
            value: theta,
            reason: "stalls",
        })?;
    println!(
        "periodic in θ: cycles 2 and 3 differ by {:.1e} in fluctuation",
        (check.delta - previous.delta).abs()
    );
    println!(
        "simulated: flywheel {flywheel:.4} kg·m² gives {:.3} % at ω_mean {:.1} rad/s \
         (bracket, then {evaluations} Illinois steps); total at the crank {:.4} kg·m² \
         (+ mechanism mean I: {:.4})",
        100.0 * check.delta,
        check.mean,
        flywheel + 6e-3,
        flywheel + inertia_mean
    );
    println!(
        "energy method J = ΔE_max/(δ·ω²) at 3000 rpm: gas torque only {j_gas:.4} kg·m² \
         (ΔE_max {:.1} J); with the inertia torque −Cω² {j_all:.4} kg·m² (ΔE_max {:.1} J)",
        gas_range.1 - gas_range.0,
        all_range.1 - all_range.0
    );
    Ok(())
}
