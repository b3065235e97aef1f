//! The wooden horse carriage (design N): the paper's studies from the embedded defaults.
//!
//! `cargo run --release --example wooden_horse` writes CSV series, SVG figures and
//! `summary.json` into `target/wooden_horse/`, the walking machine as an animated SVG
//! (`walk.svg`), and prints ours-vs-paper on stdout. It writes into a fresh
//! `target/wooden_horse.partial/` and renames that into place once every file is written,
//! so a run stopped part-way leaves the last complete output (or none) in
//! `target/wooden_horse/`, never new files beside an earlier run's.

mod figures;
mod studies;
mod summary;

use linkdyn::quadruped::calibrate::{critical_slope, CYCLE_SAMPLES};
use linkdyn::quadruped::*;
use std::fs;
use std::path::{Path, PathBuf};
use studies::{budget, slope_for_speed, study, validity, Budget, Study, Validity};

/// Newton tolerance of the periodic orbits, relative.
const ORBIT_TOLERANCE: f64 = 1e-12;
/// The orbits' integration tolerance: tight, for the multiplier (a difference quotient).
const ORBIT_RTOL: f64 = 1e-10;

fn csv(path: &Path, header: &str, rows: impl Iterator<Item = String>) -> std::io::Result<()> {
    let mut s = String::from(header);
    s.push('\n');
    for r in rows {
        s.push_str(&r);
        s.push('\n');
    }
    fs::write(path, s)
}

fn walk_csv(dir: &Path, name: &str, w: &Walk) -> std::io::Result<()> {
    csv(
        &dir.join(name),
        "t,theta,omega,alpha,support,carriage_x,carriage_v,carriage_a,crank_height,pitch_deg,foot_force_x,foot_force_y,wheel_force_x,wheel_force_y,kinetic,potential,drive_work",
        w.samples.iter().map(|s| {
            format!(
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                s.t, s.theta, s.omega, s.alpha, s.support.abbreviation(), s.crank_axis.x, s.carriage_velocity.x,
                s.carriage_acceleration.x, s.crank_axis.y, s.pitch.to_degrees(), s.foot_force.x, s.foot_force.y,
                s.wheel_force.x, s.wheel_force.y, s.kinetic, s.potential, s.drive_work
            )
        }),
    )
}

fn gait_csv(dir: &Path, gait: &Gait) -> std::io::Result<()> {
    csv(
        &dir.join("foot_trajectories.csv"),
        "theta,support,lf_x,lf_y,lr_x,lr_y,rf_x,rf_y,rr_x,rr_y,pitch_deg,crank_height",
        gait.samples.iter().map(|s| {
            let feet: Vec<String> = s.feet.iter().map(|f| format!("{},{}", f.x, f.y)).collect();
            format!(
                "{},{},{},{},{}",
                s.theta,
                s.support.abbreviation(),
                feet.join(","),
                s.pitch.to_degrees(),
                s.crank_axis.y
            )
        }),
    )
}

fn switches_csv(dir: &Path, w: &Walk) -> std::io::Result<()> {
    csv(
        &dir.join("switches_A.csv"),
        "t,theta,from,to,omega_before,omega_after,v_before,v_after,energy_lost,skid_speed,foot_x",
        w.switches.iter().map(|s| {
            format!(
                "{},{},{},{},{},{},{},{},{},{},{}",
                s.t,
                s.theta,
                s.from.abbreviation(),
                s.to.abbreviation(),
                s.omega.0,
                s.omega.1,
                s.frame_speed.0,
                s.frame_speed.1,
                s.energy_lost,
                s.skid_speed,
                s.foot_x
            )
        }),
    )
}

/// The steady walk of `m` under `opts` (its periodic orbit), from a first guess of the crank
/// rate (rad/s, negative forward).
fn orbit(m: &Machine, opts: &WalkOptions, guess: f64) -> Steady {
    m.periodic_orbit(
        &WalkOptions {
            rtol: ORBIT_RTOL,
            ..*opts
        },
        guess,
        ORBIT_TOLERANCE,
    )
}

/// The steady downhill speed without torque at slopes from just above the critical one to
/// 6°, (deg, m/s), each the mean speed of the orbit; a slope at which the machine has no
/// steady walk is left out.
fn downhill_speeds(a: &Machine, opts: &WalkOptions, critical_deg: f64) -> Vec<(f64, f64)> {
    let first = (critical_deg / 0.25).floor() * 0.25 + 0.25;
    let n = ((6.0 - first) / 0.25).round() as usize;
    (0..=n)
        .map(|k| first + 0.25 * k as f64)
        .filter_map(|g| {
            let down = WalkOptions {
                torque: 0.0,
                slope: g.to_radians(),
                ..*opts
            };
            Some((g, orbit(a, &down, -30.0).ok()?.carriage_speed))
        })
        .collect()
}

type Steady = Result<WalkOrbit, linkdyn::Error>;

/// The steady walks (periodic orbits) of the runs of [`Walks`], with their settling times
/// from rest (1e-3 of the orbit).
struct Orbits {
    a: (Steady, Option<f64>),
    b: (Steady, Option<f64>),
    c: (Steady, Option<f64>),
    wheel: (Steady, Option<f64>),
    down: (Steady, Option<f64>),
}

impl Orbits {
    fn new(
        machine: impl Fn(CrankArrangement) -> linkdyn::Result<Machine>,
        opts: &WalkOptions,
    ) -> linkdyn::Result<Self> {
        let settled = |m: &Machine, o: &WalkOptions, guess: f64| {
            let steady = orbit(m, o, guess);
            let t = steady.as_ref().ok().and_then(|s| {
                let from_rest = WalkOptions {
                    rtol: ORBIT_RTOL,
                    ..*o
                };
                m.settling_time(&from_rest, s, 1e-3).ok()
            });
            (steady, t)
        };
        let a = machine(CrankArrangement::A)?;
        let (wheel, down) = (Walks::wheel(opts), Walks::downhill(opts));
        Ok(Self {
            a: settled(&a, opts, -30.0),
            b: settled(&machine(CrankArrangement::B)?, opts, -60.0),
            c: settled(&machine(CrankArrangement::C)?, opts, -30.0),
            wheel: settled(&a, &wheel, -20.0),
            down: settled(&a, &down, -30.0),
        })
    }

    fn studies(&self) -> [Study; 5] {
        [&self.a, &self.b, &self.c, &self.wheel, &self.down].map(|(o, t)| study(o, *t))
    }

    /// The contact validity of every orbit, and the energy budget of A and B.
    fn checks(&self, torque: f64) -> (Named<Validity>, Named<Budget>) {
        let named = [
            ("A", self.a.0.as_ref().ok()),
            ("B", self.b.0.as_ref().ok()),
            ("wheel_drive", self.wheel.0.as_ref().ok()),
            ("downhill_4deg", self.down.0.as_ref().ok()),
        ]
        .map(|(n, w)| w.map(|w| (n, w)));
        let checks = named
            .iter()
            .flatten()
            .map(|(n, o)| (*n, validity(&o.walk, 0.0)))
            .collect();
        let budgets = named[..2]
            .iter()
            .flatten()
            .map(|(n, o)| (*n, budget(o, torque)))
            .collect();
        (checks, budgets)
    }
}

type Run = Result<Walk, linkdyn::Error>;
/// Per-run figures, by the run's name.
type Named<T> = Vec<(&'static str, T)>;

/// The dynamic runs: arrangements A, B, C under the crank drive, A under the wheel drive,
/// A downhill at 4° without torque.
struct Walks {
    a: Run,
    b: Run,
    c: Run,
    wheel: Run,
    down: Run,
}

impl Walks {
    fn new(
        machine: impl Fn(CrankArrangement) -> linkdyn::Result<Machine>,
        opts: &WalkOptions,
    ) -> linkdyn::Result<Self> {
        let a = machine(CrankArrangement::A)?;
        Ok(Self {
            a: a.walk(opts),
            b: machine(CrankArrangement::B)?.walk(opts),
            c: machine(CrankArrangement::C)?.walk(opts),
            wheel: a.walk(&Self::wheel(opts)),
            down: a.walk(&Self::downhill(opts)),
        })
    }

    /// `opts` under the wheel-shaft drive.
    fn wheel(opts: &WalkOptions) -> WalkOptions {
        WalkOptions {
            drive: Drive::WheelShaft,
            ..*opts
        }
    }

    /// `opts` without torque, 4° downhill.
    fn downhill(opts: &WalkOptions) -> WalkOptions {
        WalkOptions {
            torque: 0.0,
            slope: 4f64.to_radians(),
            ..*opts
        }
    }

    fn write_csvs(&self, dir: &Path) -> std::io::Result<()> {
        for (name, w) in [
            ("crank_drive_A.csv", &self.a),
            ("arrangement_B.csv", &self.b),
            ("arrangement_C.csv", &self.c),
            ("wheel_drive.csv", &self.wheel),
            ("downhill_4deg.csv", &self.down),
        ] {
            match w {
                Ok(w) => walk_csv(dir, name, w)?,
                Err(e) => eprintln!("{name}: no walk ({e})"),
            }
        }
        Ok(())
    }
}

/// Replaces `target` by the finished `dir` (every file is written only now).
fn publish(dir: &Path, target: &Path) -> std::io::Result<()> {
    if target.exists() {
        fs::remove_dir_all(target)?;
    }
    fs::rename(dir, target)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let target = PathBuf::from("target/wooden_horse");
    let dir = PathBuf::from("target/wooden_horse.partial");
    if dir.exists() {
        fs::remove_dir_all(&dir)?;
    }
    fs::create_dir_all(&dir)?;
    let machine = |arr| Machine::new(LegDimensions::design_n(), arr, MassAssumptions::default());
    let a = machine(CrankArrangement::A)?;
    let opts = WalkOptions {
        duration: 5.0,
        ..Default::default()
    };

    // Kinematics (geometry alone).
    let gait = kinematic_gait(&a, 0.0, 3.0, 0.25f64.to_radians())?;
    let mut seq = gait.support_sequence();
    if let Some(i) = seq.iter().position(|l| *l == Leg::LeftFront) {
        seq.rotate_left(i);
    }
    gait_csv(&dir, &gait)?;

    // Dynamics.
    let walks = Walks::new(machine, &opts)?;
    let gamma = critical_slope(&a, CYCLE_SAMPLES)?.to_degrees();
    let wa = walks.a.as_ref().map_err(|e| e.clone())?;
    walks.write_csvs(&dir)?;
    switches_csv(&dir, wa)?;
    let speeds = downhill_speeds(&a, &opts, gamma);
    let orbits = Orbits::new(machine, &opts)?;
    let (checks, budgets) = orbits.checks(opts.torque);
    let oa = orbits.a.0.as_ref().map_err(|e| e.clone())?;
    let cycle: Vec<f64> = oa.walk.switches.iter().map(|s| s.energy_lost).collect();

    let runs = figures::Runs {
        arrangements: [("A", &walks.a), ("B", &walks.b), ("C", &walks.c)],
        wheel: &walks.wheel,
        downhill: &walks.down,
        downhill_speeds: &speeds,
        critical_slope_deg: gamma,
        stroke: gait.advance_per_turn(),
    };
    figures::dynamics(&dir, &runs, wa)?;
    figures::kinematics(&dir, &gait)?;
    figures::contact(&dir, wa, &checks[0].1)?;
    // The walk itself: the last 2 s of run A (steady walking), in real time.
    let window = 2.0f64.min(opts.duration);
    let picture = WalkPicture {
        start: opts.duration - window,
        duration: window,
        ..Default::default()
    };
    fs::write(dir.join("walk.svg"), a.walk_svg(wa, &picture)?)?;

    let [sa, sb, sc, sw, sd] = orbits.studies();
    let summary = summary::Summary {
        stroke: gait.advance_per_turn(),
        stride: gait.stride_height(),
        pitch: gait.range(|s| s.pitch.to_degrees()),
        crank_height: gait.range(|s| s.crank_axis.y),
        sequence: &seq,
        gamma_deg: gamma,
        a: &sa,
        b: &sb,
        c: &sc,
        wheel: &sw,
        downhill: &sd,
        energy_per_switch: &cycle,
        validity: &checks,
        budgets: &budgets,
        downhill_speeds: &speeds,
        slope_for_paper_speed: slope_for_speed(&speeds, 0.60),
        carriage_mass: a.mass.carriage_mass,
        carriage_cg_x: a.mass.carriage_cg.x,
    };
    fs::write(dir.join("summary.json"), summary.json())?;
    publish(&dir, &target)?;
    summary.print(
        &[("A", &walks.a), ("B", &walks.b), ("C", &walks.c)],
        wa.energy_balance_error,
    );
    println!("outputs in {}", target.display());
    Ok(())
}
