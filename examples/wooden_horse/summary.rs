//! `summary.json` and the table of ours against the paper on stdout.

use crate::studies::{Budget, Study, Validity};
use linkdyn::quadruped::{Leg, Walk};
use std::fmt::Write as _;

fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x}")
    } else {
        "null".into()
    }
}

fn list(xs: impl Iterator<Item = String>) -> String {
    format!("[{}]", xs.collect::<Vec<_>>().join(", "))
}

fn legs(seq: &[Leg]) -> String {
    list(seq.iter().map(|l| format!("\"{}\"", l.abbreviation())))
}

/// Everything `summary.json` and the stdout table report.
pub struct Summary<'a> {
    pub stroke: f64,
    pub stride: f64,
    pub pitch: (f64, f64),
    pub crank_height: (f64, f64),
    pub sequence: &'a [Leg],
    pub gamma_deg: f64,
    pub a: &'a Study,
    pub b: &'a Study,
    pub c: &'a Study,
    pub wheel: &'a Study,
    pub downhill: &'a Study,
    pub energy_per_switch: &'a [f64],
    pub validity: &'a [(&'static str, Validity)],
    pub budgets: &'a [(&'static str, Budget)],
    pub downhill_speeds: &'a [(f64, f64)],
    pub slope_for_paper_speed: Option<f64>,
    pub carriage_mass: f64,
    pub carriage_cg_x: f64,
}

fn study_json(s: &Study) -> String {
    format!(
        "{{\"carriage_speed_m_s\": {}, \"speed_fluctuation_rel\": {}, \"crank_speed_rad_s\": {}, \"crank_speed_fluctuation_rel\": {}, \"multiplier_per_turn\": {}, \"settling_time_s\": {}, \"walks\": {}}}",
        num(s.carriage_speed),
        num(s.speed_fluctuation),
        num(s.crank_speed),
        num(s.crank_fluctuation),
        num(s.multiplier),
        num(s.settling_time),
        s.walks
    )
}

fn validity_json(v: &Validity) -> String {
    format!(
        "{{\"pull_fraction\": {}, \"largest_pull_n\": {}, \"pull_intervals_deg\": {}, \"friction_ratio_median\": {}, \"friction_ratio_p95\": {}, \"within_mu_fraction\": {}}}",
        num(v.pull_fraction),
        num(v.largest_pull),
        list(v.pull_intervals_deg.iter().map(|(a, b)| format!("[{}, {}]", num(*a), num(*b)))),
        num(v.friction_ratio_median),
        num(v.friction_ratio_p95),
        num(v.within_mu_fraction)
    )
}

fn budget_json(b: &Budget) -> String {
    format!(
        "{{\"work_per_turn_j\": {}, \"loss_per_turn_j\": {}, \"switches_per_turn\": {}, \"kappa_per_turn_j_s2\": {}, \"kappa_j_s2\": {}, \"predicted_crank_speed_rad_s\": {}, \"touchdown_crank_speed_rms_rad_s\": {}, \"mean_crank_speed_rad_s\": {}, \"advance_per_turn_m\": {}}}",
        num(b.work_per_turn),
        num(b.loss_per_turn),
        num(b.switches_per_turn),
        num(b.kappa_per_turn),
        list(b.kappa.iter().map(|(leg, k)| format!("{{\"to\": \"{}\", \"kappa\": {}}}", leg.abbreviation(), num(*k)))),
        num(b.predicted_crank_speed),
        num(b.touchdown_crank_speed),
        num(b.mean_crank_speed),
        num(b.advance_per_turn)
    )
}

fn object<T>(items: &[(&str, T)], f: impl Fn(&T) -> String) -> String {
    format!(
        "{{{}}}",
        items
            .iter()
            .map(|(k, v)| format!("\"{k}\": {}", f(v)))
            .collect::<Vec<_>>()
            .join(", ")
    )
}

impl Summary<'_> {
    /// The contents of `summary.json` (every key of earlier versions kept).
    pub fn json(&self) -> String {
        let mut j = String::from("{\n");
        let mut kv = |k: &str, v: String| {
            let _ = writeln!(j, "  \"{k}\": {v},");
        };
        kv("stroke_m", num(self.stroke));
        kv("stride_height_m", num(self.stride));
        kv("pitch_min_deg", num(self.pitch.0));
        kv("pitch_max_deg", num(self.pitch.1));
        kv("crank_height_min_m", num(self.crank_height.0));
        kv("crank_height_max_m", num(self.crank_height.1));
        kv("support_sequence", legs(self.sequence));
        kv("steady_crank_speed_rad_s", num(self.a.crank_speed));
        kv("steady_carriage_speed_m_s", num(self.a.carriage_speed));
        kv(
            "wheel_drive_carriage_speed_m_s",
            num(self.wheel.carriage_speed),
        );
        kv(
            "steady_state",
            format!(
                "{{\"crank_drive\": {}, \"wheel_drive\": {}, \"downhill_4deg\": {}, \"settling_tolerance_rel\": 1e-3, \"paper_steady_after_s\": 1.5}}",
                study_json(self.a),
                study_json(self.wheel),
                study_json(self.downhill)
            ),
        );
        kv("critical_slope_deg", num(self.gamma_deg));
        kv("downhill_speed_m_s", num(self.downhill.carriage_speed));
        kv(
            "arrangements",
            format!(
                "{{\"A\": {}, \"B\": {}, \"C\": {}}}",
                study_json(self.a),
                study_json(self.b),
                study_json(self.c)
            ),
        );
        kv(
            "energy_lost_per_switch_j",
            list(self.energy_per_switch.iter().map(|x| num(*x))),
        );
        let pull = self
            .validity
            .first()
            .map_or(f64::NAN, |v| v.1.pull_fraction);
        kv("foot_pull_fraction", num(pull));
        kv("validity", object(self.validity, validity_json));
        kv("energy_budget", object(self.budgets, budget_json));
        kv(
            "downhill_speed_by_slope",
            list(self.downhill_speeds.iter().map(|(g, v)| {
                format!("{{\"slope_deg\": {}, \"speed_m_s\": {}}}", num(*g), num(*v))
            })),
        );
        kv(
            "slope_for_paper_downhill_speed_deg",
            num(self.slope_for_paper_speed.unwrap_or(f64::NAN)),
        );
        let _ = write!(
            j,
            "  \"calibration\": {{\"carriage_mass_kg\": {}, \"carriage_cg_x_m\": {}}}\n}}\n",
            num(self.carriage_mass),
            num(self.carriage_cg_x)
        );
        j
    }

    /// Prints ours against the paper.
    pub fn print(&self, runs: &[(&str, &Result<Walk, linkdyn::Error>)], balance_error: f64) {
        println!(
            "{:<40} {:>12} {:>12} {:>8}",
            "quantity", "ours", "paper", "ratio"
        );
        let row = |name: &str, ours: f64, paper: f64| {
            println!(
                "{:<40} {:>12.4} {:>12.4} {:>8.3}",
                name,
                ours,
                paper,
                ours / paper
            );
        };
        let note = |name: &str, ours: String, paper: &str| {
            println!("{name:<40} {ours:>12} {paper:>12}");
        };
        row("stroke (m)", self.stroke, 0.11);
        row("stride height (m)", self.stride, 0.015);
        row("pitch min (deg)", self.pitch.0, -0.5);
        row("pitch max (deg)", self.pitch.1, 0.5);
        row(
            "steady crank speed (rad/s) [fitted]",
            self.a.crank_speed,
            30.0,
        );
        row(
            "carriage speed, crank drive (m/s)",
            self.a.carriage_speed,
            0.70,
        );
        row(
            "carriage speed, wheel drive (m/s)",
            self.wheel.carriage_speed,
            0.36,
        );
        row(
            "wheel/crank speed ratio",
            self.wheel.carriage_speed / self.a.carriage_speed,
            0.36 / 0.70,
        );
        row(
            "time from rest to 1e-3 of steady, A (s)",
            self.a.settling_time,
            1.5,
        );
        row(
            "time from rest to 1e-3, wheel drive (s)",
            self.wheel.settling_time,
            1.5,
        );
        note(
            "multiplier per turn λ, A / B",
            format!("{:.4} / {:.4}", self.a.multiplier, self.b.multiplier),
            "n/a",
        );
        row(
            "critical downhill angle (deg) [fitted]",
            self.gamma_deg,
            3.0,
        );
        row(
            "downhill speed at 4 deg (m/s)",
            self.downhill.carriage_speed,
            0.60,
        );
        note(
            "slope for 0.60 m/s downhill (deg)",
            self.slope_for_paper_speed
                .map_or("none".into(), |g| format!("{g:.2}")),
            "not given",
        );
        let seq = self
            .sequence
            .iter()
            .map(|l| l.abbreviation())
            .collect::<Vec<_>>();
        note("support sequence", seq.join(" "), "LF LR RF RR");
        note(
            "crank-shaft height min (m)",
            format!("{:.4}", self.crank_height.0),
            "n/a",
        );
        note(
            "crank-shaft height max (m)",
            format!("{:.4}", self.crank_height.1),
            "n/a",
        );
        note(
            "arrangement walks A / B / C",
            format!("{} {} {}", self.a.walks, self.b.walks, self.c.walks),
            "A best",
        );
        for (name, w) in runs {
            if let Ok(Walk {
                stalled: Some(t), ..
            }) = w
            {
                note(
                    &format!("type {name} stalls in double support at t (s)"),
                    format!("{t:.4}"),
                    "rocks/stalls",
                );
            }
        }
        self.print_budgets_and_validity();
        println!(
            "{:<40} {:>12.3e} {:>12}",
            "energy balance error, A (J)", balance_error, ""
        );
    }

    /// Prints the energy budgets and the contact validity of the runs.
    fn print_budgets_and_validity(&self) {
        let note = |name: &str, ours: String, paper: &str| {
            println!("{name:<40} {ours:>12} {paper:>12}");
        };
        for (name, b) in self.budgets {
            note(
                &format!("{name}: drive work / impact loss per turn (mJ)"),
                format!(
                    "{:.2} / {:.2}",
                    1e3 * b.work_per_turn,
                    1e3 * b.loss_per_turn
                ),
                "n/a",
            );
            note(
                &format!("{name}: touch-down θ̇ √(W/Σκ) / κ-rms"),
                format!(
                    "{:.1} / {:.1}",
                    b.predicted_crank_speed, b.touchdown_crank_speed
                ),
                "n/a",
            );
        }
        for (name, v) in self.validity {
            note(
                &format!("{name}: foot pulls (share, max N)"),
                format!("{:.3}, {:.2}", v.pull_fraction, v.largest_pull),
                "n/a",
            );
            note(
                &format!("{name}: needed |Ft/Fn| median"),
                format!("{:.2}", v.friction_ratio_median),
                "n/a",
            );
        }
    }
}
