//! Parameter sweeps: one closure evaluated over many parameter sets, across all cores.
//!
//! Users of a mechanism model rarely run it once: they sweep link lengths, crank phases
//! and torques by the thousand. [`sweep`] evaluates a closure over a list, [`sweep_with`]
//! gives every worker thread its own reusable workspace (a [`Configuration`], say), and
//! [`ParameterGrid`] enumerates a Cartesian grid without materialising it. Results always
//! come back **in input order**, whatever the number of threads, so a parallel sweep
//! equals the sequential loop element by element.
//!
//! With the cargo feature `parallel` (on by default) the work is spread over rayon's
//! global thread pool (one thread per core unless the caller configures the pool, e.g.
//! with `RAYON_NUM_THREADS`); without it the same functions run on the calling thread.
//!
//! [`Configuration`]: crate::Configuration
//!
//! ```
//! use linkdyn::sweep::{sweep_grid, Axis, ParameterGrid};
//! use linkdyn::{Assembly, FourBar};
//!
//! // Grashof class of 20 × 20 crank and coupler lengths of a four-bar.
//! let grid = ParameterGrid::new()
//!     .axis(Axis::linspace("crank", 0.02, 0.08, 20)?)?
//!     .axis(Axis::linspace("coupler", 0.05, 0.20, 20)?)?;
//! let classes = sweep_grid(&grid, |p| {
//!     FourBar::new(0.1, p[0], p[1], 0.12, Assembly::Open).map(|m| m.grashof())
//! });
//! assert_eq!(classes.len(), 400);
//! # Ok::<(), linkdyn::Error>(())
//! ```

use crate::error::{finite, Error};
use crate::Result;

/// Evaluates `f` at every element of `params`; the results are in input order.
///
/// Runs across all cores with the feature `parallel`, sequentially without it; the
/// results are the same either way (as long as `f` itself is deterministic).
pub fn sweep<P, R, F>(params: &[P], f: F) -> Vec<R>
where
    P: Sync,
    R: Send,
    F: Fn(&P) -> R + Sync + Send,
{
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        params.par_iter().map(f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        params.iter().map(f).collect()
    }
}

/// Like [`sweep`], with a workspace per worker: `init` makes one (a solver configuration,
/// scratch buffers, a model to modify) and `f` receives it mutably with each parameter
/// set. A workspace serves many parameter sets in turn, so `f` must not rely on its state
/// beyond what it sets itself. Results are in input order.
pub fn sweep_with<P, W, R, I, F>(params: &[P], init: I, f: F) -> Vec<R>
where
    P: Sync,
    R: Send,
    I: Fn() -> W + Sync + Send,
    F: Fn(&mut W, &P) -> R + Sync + Send,
{
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        params.par_iter().map_init(init, f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        let mut w = init();
        params.iter().map(|p| f(&mut w, p)).collect()
    }
}

/// Evaluates `f` at every point of `grid` (in the grid's order, see
/// [`ParameterGrid::point`]); `f` receives the point's values, one per axis.
pub fn sweep_grid<R, F>(grid: &ParameterGrid, f: F) -> Vec<R>
where
    R: Send,
    F: Fn(&[f64]) -> R + Sync + Send,
{
    let eval = |i: usize| {
        let mut p = vec![0.0; grid.dimension()];
        grid.point_into(i, &mut p);
        f(&p)
    };
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        (0..grid.len()).into_par_iter().map(eval).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        (0..grid.len()).map(eval).collect()
    }
}

/// One named axis of a [`ParameterGrid`]: the values a parameter takes.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    name: String,
    values: Vec<f64>,
}

impl Axis {
    /// An axis with the given values (any units; at least one value, all finite).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for an empty list or a non-finite value.
    pub fn new(name: impl Into<String>, values: Vec<f64>) -> Result<Self> {
        let name = name.into();
        if values.is_empty() {
            return Err(Error::InvalidParameter {
                item: format!("sweep axis `{name}`"),
                value: 0.0,
                reason: "needs at least one value",
            });
        }
        for (i, &v) in values.iter().enumerate() {
            finite(|| format!("sweep axis `{name}` value {i}"), v)?;
        }
        Ok(Self { name, values })
    }

    /// `n` evenly spaced values from `lo` to `hi` inclusive (`n = 1` gives `lo`).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for `n = 0` or non-finite bounds.
    pub fn linspace(name: impl Into<String>, lo: f64, hi: f64, n: usize) -> Result<Self> {
        let name = name.into();
        finite(|| format!("sweep axis `{name}` lower bound"), lo)?;
        finite(|| format!("sweep axis `{name}` upper bound"), hi)?;
        let values = match n {
            1 => vec![lo],
            _ => (0..n)
                .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
                .collect(),
        };
        Self::new(name, values)
    }

    /// The axis name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The values, in order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
}

/// A Cartesian grid of parameter values, enumerated without being stored: point `i` is
/// computed from `i` with the **last axis varying fastest** (row-major order).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ParameterGrid {
    axes: Vec<Axis>,
    len: usize,
}

impl ParameterGrid {
    /// An empty grid (no axes, no points).
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds an axis.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] when the number of points would overflow `usize`.
    pub fn axis(mut self, axis: Axis) -> Result<Self> {
        let base = if self.axes.is_empty() { 1 } else { self.len };
        self.len = base
            .checked_mul(axis.values.len())
            .ok_or_else(|| Error::InvalidParameter {
                item: format!("sweep axis `{}`", axis.name),
                value: axis.values.len() as f64,
                reason: "the grid's point count overflows",
            })?;
        self.axes.push(axis);
        Ok(self)
    }

    /// The axes, in order.
    pub fn axes(&self) -> &[Axis] {
        &self.axes
    }

    /// Number of axes (the length of each point).
    pub fn dimension(&self) -> usize {
        self.axes.len()
    }

    /// Number of points (the product of the axes' lengths; 0 without axes).
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the grid has no points.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Point `index` (values one per axis), or `None` past the end.
    pub fn point(&self, index: usize) -> Option<Vec<f64>> {
        (index < self.len).then(|| {
            let mut p = vec![0.0; self.dimension()];
            self.point_into(index, &mut p);
            p
        })
    }

    /// Writes point `index` into `out` (length [`dimension`](Self::dimension)) without
    /// allocating. An index past the end wraps around; a shorter `out` receives the first
    /// `out.len()` values of the point.
    pub fn point_into(&self, index: usize, out: &mut [f64]) {
        let mut rest = index;
        for (k, axis) in self.axes.iter().enumerate().rev() {
            let n = axis.values.len();
            if let Some(slot) = out.get_mut(k) {
                *slot = axis.values[rest % n];
            }
            rest /= n;
        }
    }
}
