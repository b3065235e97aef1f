//! The equation of motion sampled once and interpolated: an optional speed path for many
//! runs of one mechanism (torque sweeps, long simulations).

use crate::eom::hermite::{Extent, HermiteTable};
use crate::eom::{GeneralisedEom, Load, Tabulation, Terms};
use crate::error::Error;
use crate::integrate::{OdeSystem, State};
use crate::kinematics::Configuration;
use crate::linkage::Linkage;
use crate::Result;

const INERTIA: usize = 0;
const POTENTIAL: usize = 1;
const FIRST_FACTOR: usize = 2;

/// How a [`TabulatedEom`] is sampled. Defaults per field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableOptions {
    /// Number of equal intervals (the first try when `tolerance` is set). Default 256.
    pub intervals: usize,
    /// Target for the largest relative interpolation error of I, C and M
    /// ([`TableErrors::max`]); when set, the intervals are doubled until it is met.
    /// Default `None` (use `intervals` as given).
    pub tolerance: Option<f64>,
    /// Most intervals the refinement may reach. Default 65 536.
    pub max_intervals: usize,
    /// Bounded, or periodic over the interval (a crank turn). Default bounded.
    pub extent: Extent,
}

impl Default for TableOptions {
    fn default() -> Self {
        Self {
            intervals: 256,
            tolerance: None,
            max_intervals: 65_536,
            extent: Extent::Bounded,
        }
    }
}

/// Interpolation errors of a table, measured against the exact equation of motion (a
/// linkage solve) at two points of every interval, the midpoint (where the error of a cubic
/// Hermite value peaks) and s = (3 − √3)/6 (where the error of its slope peaks):
/// max |tabulated − exact| divided by the largest |exact| over the samples (the absolute
/// error where that is zero).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TableErrors {
    /// Of I(θ).
    pub inertia: f64,
    /// Of C(θ) = ½ I′(θ).
    pub centripetal: f64,
    /// Of the position-dependent moment: the conservative moment −V′(θ) and every load's
    /// position factor, the largest of them.
    pub moment: f64,
}

impl TableErrors {
    /// The largest of the three.
    pub fn max(&self) -> f64 {
        self.inertia.max(self.centripetal).max(self.moment)
    }
}

/// The generalised EOM of a mechanism sampled once over a θ interval and interpolated by
/// cubic Hermite polynomials built from exact values and exact derivatives.
///
/// What is tabulated, and why it keeps the energy exact for the tabulated model:
/// - I(θ) with slope I′ = 2C, and C is taken as ½·(interpolant of I)′, so C = ½ dI/dθ
///   holds exactly for the table;
/// - the potential V(θ) of all conservative loads with slope V′ = −M_conservative, and the
///   conservative moment is taken as −(interpolant of V)′: an unforced, undamped run keeps
///   ½·I·θ̇² + V constant. The node values of V are Simpson's rule on the exact moment,
///   anchored to the exact V at both ends (Simpson's drift, O(Δθ⁴), is removed as a
///   constant from the moment), so that the slope of the interpolant does not carry the
///   round-off of V/Δθ and a periodic V closes exactly;
/// - for each [`Tabulation::Factor`] load its position factor f(θ) with slope f′(θ) (a
///   torque's h_on − h_reaction, a damper's dL/dθ); the law in t, θ, θ̇ is evaluated at run
///   time by [`Load::moment_from_factor`], so a torque sweep reuses one table.
///
/// A load whose [`Load::tabulation`] is `None` is refused ([`Error::LoadNotTabulated`]);
/// it is never silently evaluated exactly, which would need the linkage solve the table
/// exists to avoid.
///
/// # Example
/// ```
/// use linkdyn::eom::{TableOptions, TabulatedEom};
/// use linkdyn::{Assembly, FourBar, GeneralisedEom, Gravity, MassProperties, Linkage, Vec2};
/// let fb = FourBar::new(0.1, 0.03, 0.09, 0.07, Assembly::Open)?;
/// let bar = |m, l| MassProperties::uniform_bar(m, Vec2::zeros(), Vec2::new(l, 0.0));
/// let masses = vec![MassProperties::massless(), bar(0.1, 0.03)?, bar(0.3, 0.09)?, bar(0.2, 0.07)?];
/// let eom = GeneralisedEom::new(fb, masses)?.with_load(Gravity::down(9.81)?)?;
/// let table = TabulatedEom::new(&eom, 0.0, 1.0, &TableOptions::default())?;
/// assert!(table.errors().max() < 1e-6);
/// let fast = table.terms(eom.loads(), 0.0, 0.5, 2.0)?;
/// let exact = eom.terms(0.0, 0.5, 2.0, &mut eom.linkage().configuration())?;
/// assert!((fast.acceleration - exact.acceleration).abs() < 1e-6 * exact.acceleration.abs());
/// # Ok::<(), linkdyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct TabulatedEom {
    table: HermiteTable,
    /// (load index, channel) of each factor load.
    factors: Vec<(usize, usize)>,
    /// ∫ f dθ from the start to each node of each factor load's channel, in the order of
    /// `factors` ([`HermiteTable::node_integrals`]).
    factor_integrals: Vec<Vec<f64>>,
    /// Name and tabulation of each load the table was built with.
    loads: Vec<(String, Tabulation)>,
    errors: TableErrors,
    /// V at `start`, J: the table holds V − V(start), which keeps the round-off of the
    /// interpolant's slope −V′ at the size of V's variation rather than of V itself.
    potential_offset: f64,
}

/// Exact values at one θ: I, C, V, −V′ and the factors with their slopes.
struct Sample {
    inertia: f64,
    centripetal: f64,
    potential: f64,
    moment: f64,
    factors: Vec<(f64, f64)>,
}

impl TabulatedEom {
    /// Samples `eom` over [start, end] (rad, or m for a slider input), solving the linkage
    /// in order from `start` (so the assembly branch is the one continued from there).
    ///
    /// # Errors
    /// [`Error::LoadNotTabulated`] for a load that cannot be tabulated (or one that claims
    /// [`Tabulation::Conservative`] without a potential); [`Error::InvalidParameter`] for a
    /// bad interval or option, or a periodic table whose ends disagree (relative 1e-8);
    /// [`Error::TableTolerance`] when refinement stops at `max_intervals` above the target;
    /// the linkage's solve errors (a dead point inside the interval) and
    /// [`Error::NonFinite`].
    pub fn new<L: Linkage>(
        eom: &GeneralisedEom<L>,
        start: f64,
        end: f64,
        options: &TableOptions,
    ) -> Result<Self> {
        let mut loads = Vec::with_capacity(eom.loads().len());
        for (index, l) in eom.loads().iter().enumerate() {
            match l.tabulation() {
                Some(kind) => loads.push((l.name(), kind)),
                None => {
                    return Err(Error::LoadNotTabulated {
                        index,
                        name: l.name(),
                    })
                }
            }
        }
        let factors: Vec<(usize, usize)> = loads
            .iter()
            .enumerate()
            .filter(|(_, (_, k))| *k == Tabulation::Factor)
            .enumerate()
            .map(|(slot, (i, _))| (i, FIRST_FACTOR + slot))
            .collect();
        if let Some(tol) = options.tolerance {
            if !(tol > 0.0) {
                return Err(Error::InvalidParameter {
                    item: "table: tolerance".into(),
                    value: tol,
                    reason: "must be > 0",
                });
            }
        }
        let mut intervals = options.intervals;
        loop {
            let t = Self::build(eom, start, end, intervals, options.extent, &loads, &factors)?;
            match options.tolerance {
                Some(tol) if t.errors.max() > tol => {
                    if intervals.saturating_mul(2) > options.max_intervals {
                        return Err(Error::TableTolerance {
                            tolerance: tol,
                            achieved: t.errors.max(),
                            intervals,
                        });
                    }
                    intervals *= 2;
                }
                _ => return Ok(t),
            }
        }
    }

    fn build<L: Linkage>(
        eom: &GeneralisedEom<L>,
        start: f64,
        end: f64,
        intervals: usize,
        extent: Extent,
        loads: &[(String, Tabulation)],
        factors: &[(usize, usize)],
    ) -> Result<Self> {
        let mut table =
            HermiteTable::new(start, end, intervals, FIRST_FACTOR + factors.len(), extent)?;
        let mut cfg = eom.linkage().configuration();
        let channels = table.channels();
        let mut scale = vec![0.0f64; channels + 1];
        let mut offset = None;
        let mut at = |theta: f64| -> Result<Sample> {
            eom.linkage().solve(theta, &mut cfg)?;
            let mut s = sample(eom, loads, factors, &cfg)?;
            s.potential -= *offset.get_or_insert(s.potential);
            for (sc, v) in scale.iter_mut().zip(
                [s.inertia, s.centripetal, s.moment]
                    .into_iter()
                    .chain(s.factors.iter().map(|f| f.0)),
            ) {
                *sc = sc.max(v.abs());
            }
            Ok(s)
        };
        let set = |table: &mut HermiteTable, k: usize, s: &Sample, potential: f64| {
            table.set(k, INERTIA, s.inertia, 2.0 * s.centripetal);
            table.set(k, POTENTIAL, potential, -s.moment);
            for (&(_, ch), f) in factors.iter().zip(&s.factors) {
                table.set(k, ch, f.0, f.1);
            }
        };
        // Checks at each midpoint (largest error of a value) and at s = (3 − √3)/6 of the
        // interval (largest error of a slope: p′ − f′ ∝ s(1 − s)(1 − 2s)).
        let s_slope = (3.0 - 3f64.sqrt()) / 6.0;
        let mut checks: Vec<(f64, Sample)> = Vec::with_capacity(2 * intervals);
        let mut left = at(table.node(0))?;
        let mut v_left = left.potential;
        set(&mut table, 0, &left, v_left);
        for k in 0..intervals {
            let (a, b) = (table.node(k), table.node(k + 1));
            let h = b - a;
            let slope_check = (a + s_slope * h, at(a + s_slope * h)?);
            let mid = at(a + 0.5 * h)?;
            let right = at(b)?;
            // V from Simpson's rule on the exact moment over each interval, so the slope of
            // the interpolant carries the round-off of M, not that of V divided by Δθ.
            let v_right = v_left - h / 6.0 * (left.moment + 4.0 * mid.moment + right.moment);
            set(&mut table, k + 1, &right, v_right);
            checks.push(slope_check);
            checks.push((a + 0.5 * h, mid));
            left = right;
            v_left = v_right;
        }
        // Anchor V at both ends: remove Simpson's drift δ over the table as a ramp, i.e. a
        // constant δ/span from the moment (O(Δθ⁴)), so a periodic V closes exactly and an
        // unforced run keeps its energy over whole turns too.
        let span = end - start;
        let drift = v_left - left.potential;
        for k in 0..=intervals {
            let (v, slope) = table.get(k, POTENTIAL);
            let along = (table.node(k) - start) / span;
            table.set(k, POTENTIAL, v - drift * along, slope - drift / span);
        }
        let rel = |err: f64, scale: f64| if scale > 0.0 { err / scale } else { err };
        let mut errors = TableErrors::default();
        for (theta, s) in &checks {
            let c = table.locate(*theta)?;
            errors.inertia = errors
                .inertia
                .max(rel((c.value(INERTIA) - s.inertia).abs(), scale[0]));
            errors.centripetal = errors.centripetal.max(rel(
                (0.5 * c.slope(INERTIA) - s.centripetal).abs(),
                scale[1],
            ));
            errors.moment = errors
                .moment
                .max(rel((-c.slope(POTENTIAL) - s.moment).abs(), scale[2]));
            for (slot, (&(_, ch), f)) in factors.iter().zip(&s.factors).enumerate() {
                errors.moment = errors
                    .moment
                    .max(rel((c.value(ch) - f.0).abs(), scale[3 + slot]));
            }
        }
        if extent == Extent::Periodic {
            for ch in 0..channels {
                let (a, b) = (table.get(0, ch), table.get(intervals, ch));
                let size = (0..=intervals)
                    .map(|k| table.get(k, ch).0.abs())
                    .fold(0.0f64, f64::max);
                let slope_size = (0..=intervals)
                    .map(|k| table.get(k, ch).1.abs())
                    .fold(0.0f64, f64::max);
                // Scales in the channel's own units: a constant channel has zero slopes.
                if (a.0 - b.0).abs() > 1e-8 * size.max(slope_size * span)
                    || (a.1 - b.1).abs() > 1e-8 * slope_size.max(size / span)
                {
                    return Err(Error::InvalidParameter {
                        item: format!(
                            "periodic table [{start}, {end}]: channel {ch} at the two ends"
                        ),
                        value: b.0 - a.0,
                        reason: "the mechanism is not periodic over the interval",
                    });
                }
            }
        }
        let factor_integrals = factors
            .iter()
            .map(|&(_, ch)| table.node_integrals(ch))
            .collect();
        Ok(Self {
            table,
            factors: factors.to_vec(),
            factor_integrals,
            loads: loads.to_vec(),
            errors,
            potential_offset: offset.unwrap_or(0.0),
        })
    }

    /// Interpolation errors measured when the table was built (see [`TableErrors`]).
    pub fn errors(&self) -> TableErrors {
        self.errors
    }

    /// The underlying table: channel 0 is I (kg·m²), 1 is V − V(start) (J), 2.. the position factors
    /// of the [`Tabulation::Factor`] loads in load order.
    pub fn table(&self) -> &HermiteTable {
        &self.table
    }

    /// Number of intervals.
    pub fn intervals(&self) -> usize {
        self.table.intervals()
    }

    /// Tabulated I(θ) (kg·m²) and C(θ) = ½ dI/dθ (kg·m² per rad).
    ///
    /// # Errors
    /// [`Error::OutsideTable`] outside a bounded table.
    pub fn inertia(&self, theta: f64) -> Result<(f64, f64)> {
        let c = self.table.locate(theta)?;
        Ok((c.value(INERTIA), 0.5 * c.slope(INERTIA)))
    }

    /// Tabulated potential energy V(θ) of the conservative loads, J: exact at the table's
    /// ends, in between V(start) − ∫M_conservative dθ by Simpson's rule per interval
    /// (corrected by the ramp that closes it on V(end)).
    ///
    /// # Errors
    /// [`Error::OutsideTable`] outside a bounded table.
    pub fn potential_energy(&self, theta: f64) -> Result<f64> {
        Ok(self.table.locate(theta)?.value(POTENTIAL) + self.potential_offset)
    }

    /// ∫ f dθ (the load's own units times rad) of load `load`'s position factor from θ₁ =
    /// `from` to θ₂ = `to`, exact for the interpolant the moment is taken from (so a
    /// constant torque's work T·∫f dθ is the work the tabulated run sees); `None` for a
    /// load that is not a [`Tabulation::Factor`] load.
    ///
    /// # Errors
    /// [`Error::OutsideTable`] for a θ outside a bounded table.
    pub fn factor_integral(&self, load: usize, from: f64, to: f64) -> Result<Option<f64>> {
        let Some(slot) = self.factors.iter().position(|&(i, _)| i == load) else {
            return Ok(None);
        };
        let (ch, prefix) = (self.factors[slot].1, &self.factor_integrals[slot]);
        let a = self.table.integral(ch, prefix, from)?;
        let b = self.table.integral(ch, prefix, to)?;
        Ok(Some(b - a))
    }

    /// Checks that `loads` are the ones the table was built with, or ones with the same
    /// names and tabulations (a torque on the same bodies with another law).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first load that differs.
    pub fn check_loads(&self, loads: &[Box<dyn Load>]) -> Result<()> {
        if loads.len() != self.loads.len() {
            return Err(Error::InvalidParameter {
                item: format!(
                    "tabulated EOM: {} loads given, built with {}",
                    loads.len(),
                    self.loads.len()
                ),
                value: loads.len() as f64,
                reason: "the table was built with other loads",
            });
        }
        for (i, (l, (name, kind))) in loads.iter().zip(&self.loads).enumerate() {
            if l.name() != *name || l.tabulation() != Some(*kind) {
                return Err(Error::InvalidParameter {
                    item: format!(
                        "tabulated EOM: load {i} ({}) where the table has {name}",
                        l.name()
                    ),
                    value: i as f64,
                    reason: "the table was built with other loads",
                });
            }
        }
        Ok(())
    }

    /// I, C, M and θ̈ at (t, θ, θ̇) from the table, the run-time laws of the factor loads
    /// taken from `loads` (those the table was built with, or any that pass
    /// [`Self::check_loads`]).
    ///
    /// # Errors
    /// [`Error::OutsideTable`]; [`Error::UnknownIndex`] when `loads` is shorter than the
    /// table's; [`Error::NonPositiveInertia`] and [`Error::NonFinite`] as the exact path.
    #[inline]
    pub fn terms(&self, loads: &[Box<dyn Load>], t: f64, theta: f64, omega: f64) -> Result<Terms> {
        let c = self.table.locate(theta)?;
        let inertia = c.value(INERTIA);
        let centripetal = 0.5 * c.slope(INERTIA);
        let mut moment = -c.slope(POTENTIAL);
        for &(i, ch) in &self.factors {
            let load = loads.get(i).ok_or_else(|| Error::UnknownIndex {
                kind: "load",
                index: i,
                count: loads.len(),
                item: "TabulatedEom::terms: the loads the table was built with".into(),
            })?;
            moment += load.moment_from_factor(t, theta, omega, c.value(ch));
        }
        if !(inertia > 0.0) {
            return Err(Error::NonPositiveInertia { theta, inertia });
        }
        Terms::with_acceleration(inertia, centripetal, moment, (t, theta, omega))
    }

    /// The run-time (non-conservative) generalised moment of every load at (t, θ, θ̇) into
    /// `out`, N·m: a factor load's [`Load::moment_from_factor`], 0 for a conservative one.
    ///
    /// # Errors
    /// [`Error::OutsideTable`] outside a bounded table.
    pub fn non_conservative_into(
        &self,
        loads: &[Box<dyn Load>],
        (t, theta, omega): (f64, f64, f64),
        out: &mut [f64],
    ) -> Result<()> {
        let c = self.table.locate(theta)?;
        out.iter_mut().for_each(|o| *o = 0.0);
        for &(i, ch) in &self.factors {
            if let (Some(o), Some(l)) = (out.get_mut(i), loads.get(i)) {
                *o = l.moment_from_factor(t, theta, omega, c.value(ch));
            }
        }
        Ok(())
    }

    /// An [`OdeSystem`] of the tabulated EOM with the laws of `loads`.
    ///
    /// # Errors
    /// As [`Self::check_loads`].
    pub fn system<'a>(&'a self, loads: &'a [Box<dyn Load>]) -> Result<TabulatedSystem<'a>> {
        self.check_loads(loads)?;
        Ok(TabulatedSystem { table: self, loads })
    }
}

/// Exact I, C, V, conservative moment and factors at a solved configuration.
fn sample<L: Linkage>(
    eom: &GeneralisedEom<L>,
    loads: &[(String, Tabulation)],
    factors: &[(usize, usize)],
    cfg: &Configuration,
) -> Result<Sample> {
    let (inertia, centripetal) = eom.inertia_terms(cfg);
    let ctx = eom.context(0.0, 0.0, cfg);
    let mut potential = 0.0;
    let mut moment = 0.0;
    for (index, (l, (_, kind))) in eom.loads().iter().zip(loads).enumerate() {
        match l.potential(cfg, eom.masses()) {
            Some(v) => {
                potential += v;
                moment += l.generalised(&ctx) - l.non_conservative(&ctx, true);
            }
            None if *kind == Tabulation::Conservative => {
                return Err(Error::LoadNotTabulated {
                    index,
                    name: l.name(),
                });
            }
            None => {}
        }
    }
    let factors: Vec<(f64, f64)> = factors
        .iter()
        .map(|&(i, _)| eom.loads()[i].position_factor(&ctx))
        .collect();
    let all = [inertia, centripetal, potential, moment];
    if all
        .iter()
        .chain(factors.iter().flat_map(|f| [&f.0, &f.1]))
        .any(|v| !v.is_finite())
    {
        return Err(Error::NonFinite {
            what: "tabulated sample",
            t: 0.0,
            theta: cfg.theta(),
            omega: 0.0,
        });
    }
    Ok(Sample {
        inertia,
        centripetal,
        potential,
        moment,
        factors,
    })
}

/// The tabulated EOM as an [`OdeSystem`] (no events): y = [θ, θ̇].
#[derive(Debug, Clone, Copy)]
pub struct TabulatedSystem<'a> {
    table: &'a TabulatedEom,
    loads: &'a [Box<dyn Load>],
}

impl OdeSystem for TabulatedSystem<'_> {
    fn derivative(&mut self, t: f64, y: State) -> Result<State> {
        let terms = self.table.terms(self.loads, t, y[0], y[1])?;
        Ok([y[1], terms.acceleration])
    }
}
