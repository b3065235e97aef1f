//! The cart's dynamics on the walking layer: the gravity moment over the support cycle
//! (critical slope, starting torque), the steady level walk under a drive torque as a
//! periodic orbit, the walk from rest, the downhill walk without drive, and an animated
//! SVG of the walk from rest.

use crate::cart::{orbit, settings, Cart, CartWalker};
use crate::slope::{critical_slope, scan};
use linkdyn::draw::{AnimationOptions, Camera, Drawing, Frame};
use linkdyn::simulate::{phases_settling_time, Bookkeeping, EventStorage, PeriodicOrbit};
use linkdyn::walking::{walk, walk_with, Record, Walk, WalkPhases, Walker};
use linkdyn::Linkage;
use std::f64::consts::TAU;
use std::fmt::Write as _;
use std::fs;
use std::path::Path;

type Res<T> = Result<T, Box<dyn std::error::Error>>;

/// Start of every period and of the walks, θ₀ = −60°: mid-support (the supports change at
/// θ ≈ −119.7°, −239.7°, −359.7°).
pub const THETA0: f64 = -TAU / 6.0;
/// Drive torque of the level walk, N·m (forward sense).
pub const DRIVE_TORQUE: f64 = 1.5;
/// Relative tolerance of the walks' integration.
pub const RTOL: f64 = 1e-10;
/// How far above the critical slope the downhill walk runs, rad.
pub const DOWNHILL_MARGIN: f64 = 0.5 * std::f64::consts::PI / 180.0;

/// The walk along an orbit: one period from (θ₀, θ̇₀*), sampled every period/600.
fn along(walker: &CartWalker<'_>, slope: f64, o: &PeriodicOrbit) -> Res<Walk> {
    let t = o.period_time;
    Ok(walk(
        walker,
        &settings(slope, (o.theta0, o.omega0), (t, t / 600.0), RTOL),
    )?)
}

/// Prints an orbit's figures: crank and cart speed, λ, the support changes' losses and
/// energy ratios κ (λ = Π κ for loads that depend on θ alone), the ground forces.
fn print_orbit(name: &str, walker: &CartWalker<'_>, o: &PeriodicOrbit, w: &Walk) -> Res<()> {
    let advance = w.switches.last().map_or(0.0, |s| s.foot_x);
    println!(
        "{name}: period {:.0}° of crank, T = {:.4} s; crank {:.4} rad/s mean ({:.4} to {:.4}, fluctuation {:.3}); cart {:.4} m/s ({:.2} cm per period); λ = {:.6} ({} Newton iterations, residual {:.1e} rad/s)",
        o.period.to_degrees(), o.period_time, o.mean_speed, o.omega_max, o.omega_min, o.fluctuation,
        advance / o.period_time, advance * 100.0, o.multiplier, o.iterations, o.residual
    );
    let mut kept = 1.0;
    for s in &w.switches {
        let l = walker.stand(s.from, s.theta, 0.0, None)?;
        let cfg = l.solve_new(s.theta)?;
        let before = walker.eom(l)?.kinetic_energy(s.omega.0, &cfg);
        let kappa = 1.0 - s.energy_lost / before;
        kept *= kappa;
        println!(
            "  leg {} → leg {} at θ = {:.3}°: θ̇ {:.4} → {:.4} rad/s, cart {:.4} → {:.4} m/s, {:.4} J lost ({:.2}% of {:.4} J), skid {:.4} m/s",
            s.from + 1, s.to + 1, s.theta.to_degrees(), s.omega.0, s.omega.1,
            s.frame_speed.0, s.frame_speed.1, s.energy_lost, 100.0 * (1.0 - kappa), before, s.skid_speed
        );
    }
    let loss: f64 = w.switches.iter().map(|s| s.energy_lost).sum();
    let fn_min = w
        .samples
        .iter()
        .map(|s| s.foot_force.y)
        .fold(f64::INFINITY, f64::min);
    let wheel_min = w
        .samples
        .iter()
        .map(|s| s.wheel_force.y)
        .fold(f64::INFINITY, f64::min);
    println!(
        "  Π κ = {kept:.6} (λ − Π κ = {:.1e}); impact loss per period {loss:.5} J; smallest normal force foot {fn_min:.2} N, wheel {wheel_min:.2} N",
        o.multiplier - kept
    );
    Ok(())
}

/// Everything dynamic: prints the figures and writes `walk_dynamic.svg`.
pub fn run(dir: &Path, cart: &Cart, switch_turns: &[f64]) -> Res<()> {
    let idle = CartWalker::new(cart, 0.0)?;
    let m = idle.masses();
    let total: f64 = m.iter().map(|p| p.mass).sum();
    let legs: f64 = idle
        .bodies
        .legs
        .iter()
        .flat_map(|l| l.links.iter().map(|b| m[b.index()].mass))
        .sum();
    println!(
        "masses (assumed): {:.3} kg in all; PVC tube {:.4} kg/m, three legs {:.3} kg, crank {:.3} kg, frame + payload {:.3} kg, wheel {:.3} kg",
        total, crate::cart::tube_mass_per_metre(), legs, m[idle.bodies.crank.index()].mass,
        m[idle.bodies.frame.index()].mass, m[idle.bodies.wheel.index()].mass
    );
    let moments = scan(cart, &idle, switch_turns)?;
    let start = moments
        .iter()
        .map(|m| m.level)
        .fold(f64::NEG_INFINITY, f64::max);
    let (gamma_c, at) = critical_slope(&moments)?;
    println!(
        "gravity moment at rest over the support cycle ({} crank angles + both feet at each of the {} support changes): level ground resists forward walking by up to {start:.4} N·m (the smallest drive torque that starts the cart at every crank angle); critical downhill slope {:.3}° (binding at θ = {:.2}°)",
        moments.len(), switch_turns.len(), gamma_c.to_degrees(), at.to_degrees()
    );
    let frame_only = CartWalker::new(cart, 0.0)?.frame_only();
    let (gamma_f, _) = critical_slope(&scan(cart, &frame_only, switch_turns)?)?;
    println!(
        "  the same scan with only the frame's mass (legs, crank and wheel massless): {:.3}° (the kinematic figure for a point mass there: above)",
        gamma_f.to_degrees()
    );

    let driven = CartWalker::new(cart, DRIVE_TORQUE)?;
    let level = |omega| settings(0.0, (THETA0, omega), (1.0, 1e-3), RTOL);
    let third = orbit(&driven, &level(0.0), -TAU / 3.0, -3.0, 1e-12)?;
    let third_walk = along(&driven, 0.0, &third)?;
    print_orbit(
        &format!("level, T = {DRIVE_TORQUE} N·m, one support (a third of a turn)"),
        &driven,
        &third,
        &third_walk,
    )?;
    let turn = orbit(&driven, &level(0.0), -TAU, third.omega0, 1e-12)?;
    let turn_walk = along(&driven, 0.0, &turn)?;
    print_orbit(
        &format!("level, T = {DRIVE_TORQUE} N·m, one crank turn"),
        &driven,
        &turn,
        &turn_walk,
    )?;
    println!(
        "  the two orbits: θ̇₀* differ by {:.1e} (relative), λ(turn) − λ(third)³ = {:.1e}",
        (turn.omega0 - third.omega0).abs() / third.omega0.abs(),
        turn.multiplier - third.multiplier.powi(3)
    );
    let work = DRIVE_TORQUE * TAU / 3.0;
    let loss: f64 = third_walk.switches.iter().map(|s| s.energy_lost).sum();
    println!(
        "  on the orbit the drive's work per support {work:.5} J = impact loss {loss:.5} J (difference {:.1e} J)",
        loss - work
    );
    let books = Bookkeeping {
        work: linkdyn::simulate::WorkBooking::Exact,
        events: EventStorage::Streamed,
    };
    let from_rest = level(0.0);
    let settle = phases_settling_time(
        || WalkPhases::new(&driven, &from_rest),
        &from_rest.run,
        books,
        &third,
        0.0,
        1e-3,
        10_000,
    )?;
    let duration = (settle + 2.0).ceil();
    let rest = walk(
        &driven,
        &settings(0.0, (THETA0, 0.0), (duration, 1e-3), RTOL),
    )?;
    print_from_rest(&rest, settle, duration)?;

    let gamma = gamma_c + DOWNHILL_MARGIN;
    let down = orbit(
        &idle,
        &settings(gamma, (THETA0, 0.0), (1.0, 1e-3), RTOL),
        -TAU / 3.0,
        -1.0,
        1e-12,
    )?;
    let down_walk = along(&idle, gamma, &down)?;
    print_orbit(
        &format!(
            "downhill γ = {:.3}° (critical + 0.5°), no drive",
            gamma.to_degrees()
        ),
        &idle,
        &down,
        &down_walk,
    )?;
    let slope_walk = walk(
        &idle,
        &settings(gamma, (THETA0, 0.0), (duration, 1e-3), RTOL),
    )?;
    let last = slope_walk.samples.last().ok_or("no samples")?;
    println!(
        "  from rest: after {duration:.0} s {} support changes, cart at x = {:.3} m, {:.4} m/s; energy balance error {:.2e} J",
        slope_walk.switches.len(), last.frame_origin.x, last.frame_velocity.x,
        slope_walk.summary.energy_balance_error
    );
    write_svg(dir, &driven, duration.min(8.0))?;
    Ok(())
}

/// The walk from rest: its first support changes, where it stands after `duration`, the
/// energy books.
fn print_from_rest(w: &Walk, settle: f64, duration: f64) -> Res<()> {
    let mut seq = String::new();
    for s in w.switches.iter().take(4) {
        write!(
            seq,
            " → leg {} at {:.3} s (θ = {:.2}°)",
            s.to + 1,
            s.t,
            s.theta.to_degrees()
        )?;
    }
    let last = w.samples.last().ok_or("no samples")?;
    let first = w.samples.first().ok_or("no samples")?;
    let drive = DRIVE_TORQUE * (first.theta - last.theta);
    println!(
        "  from rest at θ₀ = {:.0}°: leg {}{seq} …; within 1e-3 of the orbit after {settle:.3} s; after {duration:.0} s: {} support changes, cart at x = {:.3} m, {:.4} m/s",
        first.theta.to_degrees(), first.support + 1, w.switches.len(), last.frame_origin.x, last.frame_velocity.x
    );
    let onset = |bad: &dyn Fn(&linkdyn::walking::WalkSample) -> bool, what: &str| match w
        .samples
        .iter()
        .find(|s| bad(s))
    {
        Some(s) => format!(
            "{what} from t = {:.3} s (crank {:.3} rad/s, cart {:.3} m/s)",
            s.t, s.omega, s.frame_velocity.x
        ),
        None => format!("{what} never"),
    };
    println!(
        "  where the pinned foot holds: {}; {}; {}",
        onset(
            &|s| s.foot_force.y < 0.0,
            "the foot pulls on the ground (Fₙ < 0)"
        ),
        onset(&|s| s.wheel_force.y < 0.0, "the wheel pulls"),
        onset(
            &|s| s.foot_force.x.abs() > s.foot_force.y,
            "the foot needs a friction coefficient above 1 (|Fₜ| > Fₙ)"
        ),
    );
    let lost: f64 = w.switches.iter().map(|s| s.energy_lost).sum();
    println!(
        "  energy books: drive work {drive:.4} J = kinetic {:.4} J + potential {:.2e} J + impact losses {lost:.4} J; largest balance error {:.2e} J ({:.1e} of the drive work); loop residual {:.1e}; {} steps",
        last.kinetic, last.potential - first.potential, w.summary.energy_balance_error,
        w.summary.energy_balance_error / drive, w.summary.loop_residual, w.summary.steps
    );
    Ok(())
}

/// `walk_dynamic.svg`: the cart walking from rest at θ₀ under the drive for `duration` s,
/// 25 frames a second, played in real time; the camera follows the frame, the feet
/// traced, the support foot marked.
fn write_svg(dir: &Path, walker: &CartWalker<'_>, duration: f64) -> Res<()> {
    let s = settings(0.0, (THETA0, 0.0), (duration, 0.04), RTOL);
    let mut frames = Vec::new();
    walk_with(walker, &s, |r| {
        if let Record::Sample { walk, pose, .. } = r {
            let foot = walker.feet()[walk.support].point.kinematics(pose).position;
            frames.push(Frame::of(pose).with_marks(vec![foot]));
        }
    })?;
    let linkage = walker.stand(0, THETA0, 0.0, None)?;
    let mut sketch = linkdyn::draw::Sketch::of(&linkage);
    sketch.pivots.clear();
    let mut d = Drawing::new(sketch).with_camera(Camera::Follow {
        body: walker.frame().index(),
    })?;
    for f in walker.feet() {
        d = d.with_trace(f.point.body, f.point.local)?;
    }
    let options = AnimationOptions {
        duration,
        ..Default::default()
    };
    fs::write(dir.join("walk_dynamic.svg"), d.animate(&frames, &options)?)?;
    Ok(())
}
