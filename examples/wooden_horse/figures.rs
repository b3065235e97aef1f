//! The paper's Figs. 3–10 and our additional figures, from the runs of `main`.

use crate::studies::{runs, Validity, MU};
use linkdyn::plot::{Figure, Grid};
use linkdyn::quadruped::{Gait, GaitSample, Leg, LegSide, Walk, WalkSample};
use std::path::Path;

type Run<'a> = &'a Result<Walk, linkdyn::Error>;

fn series(w: &Walk, f: impl Fn(&WalkSample) -> f64) -> Vec<(f64, f64)> {
    w.samples.iter().map(|s| (s.t, f(s))).collect()
}

/// A sampled quantity with its exact values just before and after every touch-down
/// inserted, so the impulsive drops are drawn as they are (not aliased by the 1 ms grid).
fn with_jumps(
    w: &Walk,
    f: impl Fn(&WalkSample) -> f64,
    jump: impl Fn(&linkdyn::quadruped::Switch) -> (f64, f64),
) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(w.samples.len() + 2 * w.switches.len());
    let mut switches = w.switches.iter().peekable();
    for s in &w.samples {
        while let Some(sw) = switches.next_if(|sw| sw.t <= s.t) {
            let (before, after) = jump(sw);
            out.push((sw.t, before));
            out.push((sw.t, after));
        }
        out.push((s.t, f(s)));
    }
    out
}

fn crank_turn_deg(s: &GaitSample) -> f64 {
    (-s.theta).to_degrees()
}

/// The runs the figures show.
pub struct Runs<'a> {
    /// Arrangements A, B, C under the crank-shaft drive.
    pub arrangements: [(&'static str, Run<'a>); 3],
    /// A under the wheel-shaft drive.
    pub wheel: Run<'a>,
    /// A downhill at 4° without torque.
    pub downhill: Run<'a>,
    /// The steady downhill speed against the slope, (deg, m/s).
    pub downhill_speeds: &'a [(f64, f64)],
    /// The critical slope, deg.
    pub critical_slope_deg: f64,
    /// Mean advance per crank turn, m (kinematic).
    pub stroke: f64,
}

/// Figs. 3–7 (the dynamic runs) and the downhill speed against slope.
pub fn dynamics(dir: &Path, runs: &Runs, wa: &Walk) -> std::io::Result<()> {
    let mut fig3 = Figure::new(
        "Fig. 3: carriage velocity by crank arrangement",
        "t (s)",
        "v (m/s)",
    );
    for (name, w) in runs.arrangements {
        if let Ok(w) = w {
            let label = match w.stalled {
                Some(t) => format!("arrangement {name} (stalls at t = {t:.3} s)"),
                None => format!("arrangement {name}"),
            };
            fig3 = fig3.line(&label, &series(w, |s| s.carriage_velocity.x));
        }
    }
    fig3.write(&dir.join("fig3_arrangements.svg"))?;
    // The paper quotes its crank- and wheel-drive speeds for Fig. 4 only.
    let mut fig4 = Figure::new("Fig. 4: crank- vs wheel-shaft drive", "t (s)", "v (m/s)")
        .line("ours, crank shaft", &series(wa, |s| s.carriage_velocity.x))
        .reference("paper, crank shaft: 0.70 m/s", 0.70)
        .reference("paper, wheel shaft: 0.36 m/s", 0.36);
    if let Ok(w) = runs.wheel {
        fig4 = fig4.line("ours, wheel shaft", &series(w, |s| s.carriage_velocity.x));
    }
    fig4.write(&dir.join("fig4_drive.svg"))?;
    Grid::new(1)
        .push(
            Figure::new("Fig. 5: crank shaft", "t (s)", "turn −θ (rad)")
                .line("ours", &series(wa, |s| -s.theta)),
        )
        .push(
            Figure::new("", "t (s)", "−θ̇ (rad/s)")
                .line(
                    "ours (touch-downs exact)",
                    &with_jumps(wa, |s| -s.omega, |sw| (-sw.omega.0, -sw.omega.1)),
                )
                .reference("paper: 30 rad/s", 30.0),
        )
        .push(
            Figure::new(
                "θ̈ between impacts (each touch-down is an impulse: the drops of θ̇)",
                "t (s)",
                "−θ̈ (rad/s²)",
            )
            .line("ours", &series(wa, |s| -s.alpha)),
        )
        .write(&dir.join("fig5_crank.svg"))?;
    let derived = 30.0 * runs.stroke / std::f64::consts::TAU;
    Grid::new(1)
        .push(
            Figure::new("Fig. 6: carriage", "t (s)", "x (m)")
                .line("ours", &series(wa, |s| s.crank_axis.x)),
        )
        .push(
            Figure::new("", "t (s)", "v (m/s)")
                .line(
                    "ours (touch-downs exact)",
                    &with_jumps(wa, |s| s.carriage_velocity.x, |sw| sw.frame_speed),
                )
                .scatter(
                    "after a touch-down (impulse)",
                    &wa.switches
                        .iter()
                        .map(|sw| (sw.t, sw.frame_speed.1))
                        .collect::<Vec<_>>(),
                )
                .reference(
                    &format!("paper's 30 rad/s × our stroke: {derived:.2} m/s"),
                    derived,
                ),
        )
        .push(
            Figure::new(
                "a between impacts (the impulsive drops of v are not in it)",
                "t (s)",
                "a (m/s²)",
            )
            .line("ours", &series(wa, |s| s.carriage_acceleration.x)),
        )
        .write(&dir.join("fig6_carriage.svg"))?;
    if let Ok(w) = runs.downhill {
        Figure::new(
            "Fig. 7: downhill at 4° (our choice of slope), no torque",
            "t (s)",
            "v (m/s)",
        )
        .line("ours", &series(w, |s| s.carriage_velocity.x))
        .reference("paper (slope not given): 0.60 m/s", 0.60)
        .write(&dir.join("fig7_downhill.svg"))?;
    }
    Figure::new(
        "Downhill without torque: steady speed against slope",
        "slope (°)",
        "mean carriage speed, t ≥ 2 s (m/s)",
    )
    .line("ours", runs.downhill_speeds)
    .scatter("runs", runs.downhill_speeds)
    .reference("paper, Fig. 7: 0.60 m/s", 0.60)
    .x_range(runs.critical_slope_deg, 6.0)
    .write(&dir.join("fig7_downhill_vs_slope.svg"))
}

/// Figs. 8–10: the gait diagram, the feet in the ground frame and the pitch.
pub fn kinematics(dir: &Path, gait: &Gait) -> std::io::Result<()> {
    // Fig. 8 as a gait diagram over the first turn: a bar per leg, stance shaded.
    let mut fig8 = Figure::new("Fig. 8: support legs (stance shaded)", "crank turn (°)", "");
    let turn: Vec<&GaitSample> = gait
        .samples
        .iter()
        .filter(|s| crank_turn_deg(s) <= 360.0)
        .collect();
    for leg in Leg::ALL {
        let spans = runs(turn.iter().map(|s| (crank_turn_deg(s), s.support == leg)));
        fig8 = fig8.spans(leg.abbreviation(), leg.index() as f64, &spans);
    }
    let x_ticks: Vec<(f64, String)> = (0..=4)
        .map(|k| (f64::from(90 * k), format!("{}", 90 * k)))
        .collect();
    let x_ticks: Vec<(f64, &str)> = x_ticks.iter().map(|(v, l)| (*v, l.as_str())).collect();
    fig8.x_ticks(&x_ticks)
        .x_range(0.0, 360.0)
        .y_ticks(&[(0.0, "LF"), (1.0, "LR"), (2.0, "RF"), (3.0, "RR")])
        .y_range(-0.5, 3.5)
        .size(640, 260)
        .write(&dir.join("fig8_support.svg"))?;
    let mut fig9 = Figure::new("Fig. 9: foot trajectories, ground frame", "x (m)", "y (m)");
    for leg in Leg::ALL {
        let pts: Vec<(f64, f64)> = gait
            .samples
            .iter()
            .map(|s| (s.feet[leg.index()].x, s.feet[leg.index()].y))
            .collect();
        fig9 = fig9.line(leg.abbreviation(), &pts);
    }
    fig9.reference("paper: stride height ≈ 0.015 m", 0.015)
        .y_range(0.0, 0.025)
        .write(&dir.join("fig9_feet.svg"))?;
    let pitch: Vec<(f64, f64)> = gait
        .samples
        .iter()
        .map(|s| (crank_turn_deg(s), s.pitch.to_degrees()))
        .collect();
    Figure::new("Fig. 10: pitch", "crank turn (°)", "pitch (°)")
        .line("ours", &pitch)
        .reference("paper: ±0.5°", 0.5)
        .reference("paper: ±0.5°", -0.5)
        .write(&dir.join("fig10_pitch.svg"))
}

/// The energy lost per switch (front and rear landings apart) and the support-foot force
/// with the friction ratio the stance needs.
pub fn contact(dir: &Path, wa: &Walk, validity: &Validity) -> std::io::Result<()> {
    let landings = |side: LegSide| -> Vec<(f64, f64)> {
        wa.switches
            .iter()
            .filter(|s| s.to.side() == side)
            .map(|s| (s.t, s.energy_lost))
            .collect()
    };
    Figure::new("Energy lost per support change", "t (s)", "ΔE (J)")
        .scatter("a front foot lands (to LF, RF)", &landings(LegSide::Front))
        .scatter("a rear foot lands (to LR, RR)", &landings(LegSide::Rear))
        .write(&dir.join("energy_per_switch.svg"))?;
    let ratio: Vec<(f64, f64)> = wa
        .samples
        .iter()
        .map(|s| {
            let r = if s.foot_force.y > 0.0 {
                (s.foot_force.x / s.foot_force.y).abs()
            } else {
                f64::NAN
            };
            (s.t, r)
        })
        .collect();
    let title = format!(
        "Support-foot ground force: pulls {:.0} % of the steady turn, up to {:.2} N",
        100.0 * validity.pull_fraction,
        validity.largest_pull
    );
    Grid::new(1)
        .push(
            Figure::new(&title, "t (s)", "F (N)")
                .line("normal", &series(wa, |s| s.foot_force.y))
                .line("tangential", &series(wa, |s| s.foot_force.x))
                .reference("0: below it the foot pulls", 0.0),
        )
        .push(
            Figure::new(
                &format!(
                    "Friction ratio the stance needs (median {:.2} over the steady turn)",
                    validity.friction_ratio_median
                ),
                "t (s)",
                "|Fₜ/Fₙ| while the foot pushes",
            )
            .line("needed", &ratio)
            .reference(&format!("μ = {MU}"), MU)
            .y_range(0.0, 10.0),
        )
        .write(&dir.join("foot_force.svg"))
}
