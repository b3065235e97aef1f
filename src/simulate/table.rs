//! Tables of a run: the columns of every sample, named with their units, written as CSV.
//!
//! A [`Table`] turns a [`Sample`] into one row of numbers. The base columns are always
//! there; the [`ColumnGroup`]s add every body's angle and rate, named points' positions and
//! velocities, the joint reactions with the drive effort, and every load's work and
//! generalised moment. Units follow the input: rad for a revolute input, m for a slider
//! (`theta_rad` or `theta_m`).
//!
//! | column | unit | meaning |
//! | --- | --- | --- |
//! | `t_s` | s | time |
//! | `theta_rad` (`theta_m`) | rad (m) | input θ |
//! | `omega_rad_s` (`omega_m_s`) | rad/s (m/s) | input rate θ̇ |
//! | `alpha_rad_s2` (`alpha_m_s2`) | rad/s² (m/s²) | input acceleration θ̈ |
//! | `kinetic_J`, `potential_J` | J | kinetic and potential energy |
//! | `impact_loss_J` | J | energy lost at mapped events so far |
//! | `balance_error_J` | J | the run's energy-balance error here ([`Sample::balance_error`]) |
//! | bodies: `phi_<body>_rad`, `phidot_<body>_rad_s` | rad, rad/s | every moving body's angle φ and rate φ̇ = h·θ̇ |
//! | points: `<point>_x_m`, `<point>_y_m` | m | a named point's position, ground frame |
//! | points: `<point>_vx_m_s`, `<point>_vy_m_s` | m/s | its velocity h_g·θ̇ |
//! | forces: `joint<j>_fx_N`, `joint<j>_fy_N` | N | force on joint j's body a from its body b, ground frame |
//! | forces: `joint<j>_moment_Nm` | N·m | couple on body a from body b (prismatic pairs only) |
//! | forces: `drive_Nm` (`drive_N`) | N·m (N) | the effort a drive across the input joint must add for the sample's θ̈ ([`ForceAnalysis::inverse_dynamics`]); 0 to round-off along a simulated motion, whose loads already give it |
//! | loads: `work_<load>_J` | J | the load's work since the start ([`Sample::work`]) |
//! | loads: `moment_<load>_Nm` (`moment_<load>_N`) | N·m (N) | the load's generalised moment Qₖ at the sample ([`Load::generalised`](crate::Load::generalised)): a motor on the input gives its torque |
//!
//! Body and load names are written with every character other than an ASCII letter or
//! digit replaced by `_`; a name met twice gets its index appended (`work_torque_1_J`).
//!
//! # Example
//! ```
//! use linkdyn::model::ModelFile;
//! use linkdyn::simulate::{ColumnGroup, Columns, Table};
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/four_bar.json");
//! let model = ModelFile::read(path.as_ref())?.build()?;
//! let run = model.simulation()?.run(model.initial)?;
//! let columns = Columns::default().with(ColumnGroup::Bodies);
//! let mut table = Table::new(&model.eom, &model.points, columns)?;
//! let mut csv = Vec::new();
//! run.write_csv(&mut csv, &mut table)?;
//! let text = String::from_utf8(csv)?;
//! assert!(text.starts_with("t_s,theta_rad,omega_rad_s,"));
//! assert_eq!(text.lines().count(), run.samples.len() + 1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::{Sample, Trajectory};
use crate::eom::GeneralisedEom;
use crate::forces::{ForceAnalysis, Reactions};
use crate::kinematics::Configuration;
use crate::linkage::{JointKind, Linkage};
use crate::math::Vec2;
#[cfg(doc)]
use crate::Error;
use crate::Result;
use std::fmt;
use std::io::{self, Write};

/// A named point of a body (a coupler tip, a foot): body index and the point in the body
/// frame, m.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedPoint {
    /// Name, used in column names and drawings.
    pub name: String,
    /// The body (0 is the ground).
    pub body: crate::BodyId,
    /// The point in the body frame, m.
    pub local: Vec2,
}

/// A group of columns a [`Table`] can add to its base columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnGroup {
    /// Every moving body's angle φ (rad) and rate φ̇ = h·θ̇ (rad/s).
    Bodies,
    /// Every named point's position (m) and velocity (m/s), ground frame.
    Points,
    /// Every joint's reaction (N, N·m) and the drive effort across the input joint.
    Forces,
    /// Every load's work (J) and generalised moment.
    Loads,
}

/// Which column groups a [`Table`] writes besides its base columns. Default: the loads
/// ([`ColumnGroup::Loads`]), as the `simulate` output always had them.
///
/// # Example
/// ```
/// use linkdyn::simulate::{ColumnGroup, Columns};
/// let c = Columns::BASE.with(ColumnGroup::Points);
/// assert!(c.contains(ColumnGroup::Points) && !c.contains(ColumnGroup::Loads));
/// assert!(Columns::default().contains(ColumnGroup::Loads));
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Columns {
    groups: [bool; 4],
}

impl Columns {
    /// The base columns only.
    pub const BASE: Columns = Columns { groups: [false; 4] };
    /// Every group.
    pub const ALL: Columns = Columns { groups: [true; 4] };

    /// The same set with `group` added.
    pub fn with(mut self, group: ColumnGroup) -> Self {
        self.groups[group as usize] = true;
        self
    }

    /// Whether `group` is in the set.
    pub fn contains(&self, group: ColumnGroup) -> bool {
        self.groups[group as usize]
    }
}

impl Default for Columns {
    fn default() -> Self {
        Columns::BASE.with(ColumnGroup::Loads)
    }
}

/// Rows of numbers from the samples of a run of `eom`, with their column names (see the
/// module docs for every column and its unit). Owns its configuration and force
/// workspace: a row allocates nothing.
#[derive(Debug)]
pub struct Table<'a, L> {
    eom: &'a GeneralisedEom<L>,
    points: Vec<NamedPoint>,
    columns: Columns,
    forces: Option<(ForceAnalysis<'a, L>, Reactions)>,
    cfg: Configuration,
    names: Vec<String>,
    values: Vec<f64>,
}

impl<'a, L: Linkage> Table<'a, L> {
    /// A table of `columns` for runs of `eom`, with the named `points` (used by
    /// [`ColumnGroup::Points`]).
    ///
    /// # Errors
    /// [`Error::UnknownIndex`] for a point on a body the linkage does not have
    /// ([`Error::ForeignId`] for another builder's body); with
    /// [`ColumnGroup::Forces`], the errors of [`ForceAnalysis::new`] (a linkage that shows
    /// no joints).
    pub fn new(
        eom: &'a GeneralisedEom<L>,
        points: &[NamedPoint],
        columns: Columns,
    ) -> Result<Self> {
        let linkage = eom.linkage();
        let bodies = linkage.bodies();
        for p in points {
            bodies.check(p.body, &format!("Table::new: point {}", p.name))?;
        }
        let forces = if columns.contains(ColumnGroup::Forces) {
            let fa = ForceAnalysis::new(eom)?;
            let r = fa.workspace();
            Some((fa, r))
        } else {
            None
        };
        let mut table = Self {
            eom,
            points: points.to_vec(),
            columns,
            forces,
            cfg: linkage.configuration(),
            names: Vec::new(),
            values: Vec::new(),
        };
        table.names = table.column_names();
        table.values.reserve(table.names.len());
        Ok(table)
    }

    /// The column names, with their units (`t_s`, `theta_rad`, …).
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The groups written.
    pub fn columns(&self) -> Columns {
        self.columns
    }

    /// The row of sample `s`, in the order of [`Self::names`]. The linkage is solved at
    /// the sample's θ from the previous row's configuration, so the rows of a run follow
    /// its assembly branch.
    ///
    /// # Errors
    /// The linkage's solve errors at θ; with [`ColumnGroup::Forces`], the errors of
    /// [`ForceAnalysis::reactions_into`] (a dead point of the drive joint).
    pub fn row(&mut self, s: &Sample) -> Result<&[f64]> {
        self.values.clear();
        self.values.extend([
            s.t,
            s.theta,
            s.omega,
            s.alpha,
            s.kinetic,
            s.potential,
            s.impact_loss,
            s.balance_error,
        ]);
        let c = self.columns;
        let needs_pose = c.contains(ColumnGroup::Bodies)
            || c.contains(ColumnGroup::Points)
            || c.contains(ColumnGroup::Forces)
            || c.contains(ColumnGroup::Loads);
        if needs_pose {
            self.eom.linkage().solve(s.theta, &mut self.cfg)?;
        }
        if c.contains(ColumnGroup::Bodies) {
            for b in &self.cfg.bodies()[1..] {
                self.values.extend([b.angle, b.h * s.omega]);
            }
        }
        if c.contains(ColumnGroup::Points) {
            for p in &self.points {
                let k = self.cfg.point(p.body, p.local);
                let v = k.h * s.omega;
                self.values.extend([k.position.x, k.position.y, v.x, v.y]);
            }
        }
        if let Some((fa, r)) = &mut self.forces {
            fa.reactions_into(s.t, s.omega, s.alpha, &self.cfg, r)?;
            for j in r.joints() {
                self.values.extend([j.force.x, j.force.y]);
                if matches!(j.kind, JointKind::Prismatic { .. }) {
                    self.values.push(j.moment);
                }
            }
            self.values.push(r.drive());
        }
        if c.contains(ColumnGroup::Loads) {
            let ctx = self.eom.context(s.t, s.omega, &self.cfg);
            for (w, l) in s.work.iter().zip(self.eom.loads()) {
                self.values.extend([*w, l.generalised(&ctx)]);
            }
        }
        Ok(&self.values)
    }

    /// Writes the header line: the column names joined by commas.
    ///
    /// # Errors
    /// The writer's.
    pub fn write_header(&self, mut w: impl Write) -> io::Result<()> {
        writeln!(w, "{}", self.names.join(","))
    }

    /// Writes the row of sample `s` as one CSV line (numbers in the shortest form that
    /// reads back to the same `f64`).
    ///
    /// # Errors
    /// The writer's; an error of [`Self::row`] as an [`io::Error`] of kind `Other`
    /// wrapping the [`Error`] (`e.into_inner()` and `downcast::<linkdyn::Error>()` give it
    /// back).
    pub fn write_row(&mut self, mut w: impl Write, s: &Sample) -> io::Result<()> {
        let row = self.row(s).map_err(io::Error::other)?;
        write_csv_row(&mut w, row)
    }

    fn column_names(&self) -> Vec<String> {
        let linkage = self.eom.linkage();
        let prismatic = |j: Option<usize>| {
            let joints = linkage.joints();
            j.and_then(|j| joints.get(j).map(|v| v.kind))
                .is_some_and(|k| matches!(k, JointKind::Prismatic { .. }))
        };
        let u = if prismatic(linkage.input_joint().map(|j| j.index())) {
            "m"
        } else {
            "rad"
        };
        let mut names: Vec<String> = [
            "t_s".to_string(),
            format!("theta_{u}"),
            format!("omega_{u}_s"),
            format!("alpha_{u}_s2"),
            "kinetic_J".into(),
            "potential_J".into(),
            "impact_loss_J".into(),
            "balance_error_J".into(),
        ]
        .into();
        let c = self.columns;
        if c.contains(ColumnGroup::Bodies) {
            let bodies: Vec<String> = (1..linkage.body_count())
                .map(|i| linkage.body_name(i).to_string())
                .collect();
            for name in unique(&bodies) {
                names.push(format!("phi_{name}_rad"));
                names.push(format!("phidot_{name}_rad_s"));
            }
        }
        if c.contains(ColumnGroup::Points) {
            let points: Vec<String> = self.points.iter().map(|p| p.name.clone()).collect();
            for name in unique(&points) {
                for part in ["x_m", "y_m", "vx_m_s", "vy_m_s"] {
                    names.push(format!("{name}_{part}"));
                }
            }
        }
        if let Some((fa, _)) = &self.forces {
            for (j, v) in linkage.joints().iter().enumerate() {
                names.push(format!("joint{j}_fx_N"));
                names.push(format!("joint{j}_fy_N"));
                if matches!(v.kind, JointKind::Prismatic { .. }) {
                    names.push(format!("joint{j}_moment_Nm"));
                }
            }
            let drive = if prismatic(Some(fa.drive_joint().index())) {
                "drive_N"
            } else {
                "drive_Nm"
            };
            names.push(drive.into());
        }
        if c.contains(ColumnGroup::Loads) {
            let loads: Vec<String> = self.eom.loads().iter().map(|l| l.name()).collect();
            let moment = if u == "m" { "N" } else { "Nm" };
            for name in unique(&loads) {
                names.push(format!("work_{name}_J"));
                names.push(format!("moment_{name}_{moment}"));
            }
        }
        names
    }
}

/// `names` with every character but ASCII letters and digits as `_`, and the index
/// appended to a name met more than once.
fn unique(names: &[String]) -> Vec<String> {
    let clean: Vec<String> = names
        .iter()
        .map(|n| {
            n.chars()
                .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
                .collect()
        })
        .collect();
    clean
        .iter()
        .enumerate()
        .map(|(k, n)| {
            if clean.iter().filter(|m| *m == n).count() > 1 {
                format!("{n}_{k}")
            } else {
                n.clone()
            }
        })
        .collect()
}

/// A number in the shortest form that reads back to the same `f64`, with an exponent
/// outside 1e-5 ..= 1e16 (plain `{}` would write 1e-300 with 300 digits).
struct Number(f64);

impl fmt::Display for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let a = self.0.abs();
        if a == 0.0 || (1e-5..1e16).contains(&a) || !a.is_finite() {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

/// Writes `row` as one CSV line: the numbers joined by commas, each in the shortest form
/// that reads back to the same `f64` (with an exponent below 1e-5 and from 1e16 on).
///
/// # Errors
/// The writer's.
///
/// # Example
/// ```
/// let mut line = Vec::new();
/// linkdyn::simulate::write_csv_row(&mut line, &[0.0, 0.5, 1e-300])?;
/// assert_eq!(line, b"0,0.5,1e-300\n");
/// # Ok::<(), std::io::Error>(())
/// ```
pub fn write_csv_row(mut w: impl Write, row: &[f64]) -> io::Result<()> {
    for (k, v) in row.iter().enumerate() {
        if k > 0 {
            w.write_all(b",")?;
        }
        write!(w, "{}", Number(*v))?;
    }
    w.write_all(b"\n")
}

impl Trajectory {
    /// Writes the run's samples as CSV through `table`: a header naming every column with
    /// its unit, then one line per sample (see [`Table`]).
    ///
    /// # Errors
    /// As [`Table::write_row`].
    pub fn write_csv<L: Linkage>(
        &self,
        mut w: impl Write,
        table: &mut Table<'_, L>,
    ) -> io::Result<()> {
        table.write_header(&mut w)?;
        for s in &self.samples {
            table.write_row(&mut w, s)?;
        }
        w.flush()
    }
}
