//! Piecewise cubic Hermite tables on a uniform grid: several channels of f(θ) sampled with
//! their exact derivatives f′(θ), interpolated in O(1) per lookup.

use crate::error::{finite, Error};
use crate::Result;

/// Whether a table stops at its ends or repeats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Extent {
    /// θ outside [start, end] is an [`Error::OutsideTable`].
    #[default]
    Bounded,
    /// The tabulated functions have period end − start: θ is wrapped into the interval.
    Periodic,
}

/// Cubic Hermite interpolation of `channels` functions of θ on `intervals` equal intervals
/// of [start, end]: on [θₖ, θₖ₊₁] with s = (θ − θₖ)/Δ,
/// p(θ) = h₀₀(s)·fₖ + h₁₀(s)·Δ·fₖ′ + h₀₁(s)·fₖ₊₁ + h₁₁(s)·Δ·fₖ₊₁′, so p and p′ are
/// continuous and p′ is the exact derivative of p. The error is O(Δ⁴) in p and O(Δ³) in p′.
///
/// # Example
/// ```
/// use linkdyn::eom::{Extent, HermiteTable};
/// let mut t = HermiteTable::new(0.0, 1.0, 8, 1, Extent::Bounded)?;
/// for k in 0..=8 {
///     let x = t.node(k);
///     t.set(k, 0, x.sin(), x.cos());
/// }
/// let c = t.locate(0.3)?;
/// assert!((c.value(0) - 0.3f64.sin()).abs() < 1e-5);
/// # Ok::<(), linkdyn::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct HermiteTable {
    start: f64,
    end: f64,
    step: f64,
    /// 1/Δ, per rad (or per m).
    inv_step: f64,
    intervals: usize,
    channels: usize,
    extent: Extent,
    /// Per node, per channel: value then slope.
    data: Vec<f64>,
}

impl HermiteTable {
    /// A table of zeros over [start, end] (rad or m) with `intervals` intervals
    /// (`intervals + 1` nodes) and `channels` functions.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for non-finite ends, end ≤ start, zero intervals or
    /// channels, or more than 2³⁰ stored numbers (2·channels·(intervals + 1)).
    pub fn new(
        start: f64,
        end: f64,
        intervals: usize,
        channels: usize,
        extent: Extent,
    ) -> Result<Self> {
        finite(|| "table: start".into(), start)?;
        finite(|| "table: end".into(), end)?;
        let step = (end - start) / intervals as f64;
        if !(step > 0.0 && step.is_finite()) || channels == 0 {
            return Err(Error::InvalidParameter {
                item: format!(
                    "table [{start}, {end}] with {intervals} intervals, {channels} channels"
                ),
                value: end - start,
                reason: "needs end > start, at least one interval and one channel",
            });
        }
        // Two numbers per channel and node; past 2³⁰ of them (8 GiB) it is a mistake.
        let len = intervals
            .checked_add(1)
            .and_then(|n| n.checked_mul(2 * channels))
            .filter(|&n| n <= 1 << 30)
            .ok_or_else(|| Error::InvalidParameter {
                item: format!("table of {intervals} intervals × {channels} channels"),
                value: intervals as f64,
                reason: "needs more than 2³⁰ stored numbers",
            })?;
        Ok(Self {
            start,
            end,
            step,
            inv_step: 1.0 / step,
            intervals,
            channels,
            extent,
            data: vec![0.0; len],
        })
    }

    /// θ of node k = start + k·Δ (rad or m); node `intervals` is exactly `end`.
    pub fn node(&self, k: usize) -> f64 {
        if k == self.intervals {
            self.end
        } else {
            self.start + k as f64 * self.step
        }
    }

    /// Stores f(θₖ) = `value` and f′(θₖ) = `slope` for `channel` at node `k`.
    ///
    /// # Panics
    /// If k > intervals or channel ≥ channels (a caller's bug).
    pub fn set(&mut self, k: usize, channel: usize, value: f64, slope: f64) {
        assert!(
            k <= self.intervals && channel < self.channels,
            "node or channel out of range"
        );
        let i = 2 * (k * self.channels + channel);
        self.data[i] = value;
        self.data[i + 1] = slope;
    }

    /// (f(θₖ), f′(θₖ)) stored for `channel` at node k.
    ///
    /// # Panics
    /// As [`Self::set`].
    pub fn get(&self, k: usize, channel: usize) -> (f64, f64) {
        assert!(
            k <= self.intervals && channel < self.channels,
            "node or channel out of range"
        );
        let i = 2 * (k * self.channels + channel);
        (self.data[i], self.data[i + 1])
    }

    /// Start of the interval (rad or m).
    pub fn start(&self) -> f64 {
        self.start
    }
    /// End of the interval (rad or m).
    pub fn end(&self) -> f64 {
        self.end
    }
    /// Number of intervals.
    pub fn intervals(&self) -> usize {
        self.intervals
    }
    /// Number of channels.
    pub fn channels(&self) -> usize {
        self.channels
    }
    /// Bounded or periodic.
    pub fn extent(&self) -> Extent {
        self.extent
    }

    /// The interval holding θ and its Hermite basis, for reading any channel there.
    ///
    /// # Errors
    /// [`Error::OutsideTable`] for a θ outside a bounded table, a non-finite θ, or one more
    /// than 4.5·10¹⁵ intervals from the start of a periodic table.
    #[inline(always)]
    pub fn locate(&self, theta: f64) -> Result<Cursor<'_>> {
        let u = (theta - self.start) * self.inv_step;
        // Integer floor and wrap: `f64::floor` is a libm call on baseline x86-64.
        let (k, s) = match self.extent {
            Extent::Bounded => {
                if !(theta >= self.start && theta <= self.end) {
                    return Err(self.outside(theta));
                }
                let k = (u as usize).min(self.intervals - 1);
                (k, u - k as f64)
            }
            Extent::Periodic => {
                // Beyond 2⁵² intervals the position inside an interval is lost.
                if !(u.abs() < 4.5e15) {
                    return Err(self.outside(theta));
                }
                let mut i = u as i64;
                if i as f64 > u {
                    i -= 1;
                }
                let k = i.rem_euclid(self.intervals as i64) as usize;
                (k, u - i as f64)
            }
        };
        let w = 2 * self.channels;
        let (s2, s3) = (s * s, s * s * s);
        Ok(Cursor {
            left: &self.data[k * w..(k + 1) * w],
            right: &self.data[(k + 1) * w..(k + 2) * w],
            basis: [
                2.0 * s3 - 3.0 * s2 + 1.0,
                (s3 - 2.0 * s2 + s) * self.step,
                3.0 * s2 - 2.0 * s3,
                (s3 - s2) * self.step,
            ],
            slope_basis: [
                (6.0 * s2 - 6.0 * s) * self.inv_step,
                3.0 * s2 - 4.0 * s + 1.0,
                (6.0 * s - 6.0 * s2) * self.inv_step,
                3.0 * s2 - 2.0 * s,
            ],
        })
    }

    /// ∫ p dθ of `channel`'s interpolant from the start to each node (J·rad⁻¹·rad, in the
    /// channel's units times θ's): the exact integral of the cubic, node by node,
    /// Δ·(fₖ + fₖ₊₁)/2 + Δ²·(fₖ′ − fₖ₊₁′)/12 per interval. For [`Self::integral`].
    ///
    /// # Panics
    /// If channel ≥ channels (a caller's bug).
    pub fn node_integrals(&self, channel: usize) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.intervals + 1);
        let mut sum = 0.0;
        out.push(sum);
        for k in 0..self.intervals {
            let ((f0, d0), (f1, d1)) = (self.get(k, channel), self.get(k + 1, channel));
            let h = self.step;
            sum += h * (0.5 * (f0 + f1) + h * (d0 - d1) / 12.0);
            out.push(sum);
        }
        out
    }

    /// ∫ p dθ of `channel`'s interpolant from the table's start to θ, exact for the cubic;
    /// a periodic table integrates its periodic extension (whole periods and the rest).
    /// `prefix` is [`Self::node_integrals`] of the same channel.
    ///
    /// # Errors
    /// As [`Self::locate`].
    ///
    /// # Panics
    /// If channel ≥ channels or `prefix` is not `intervals + 1` long (a caller's bug).
    pub fn integral(&self, channel: usize, prefix: &[f64], theta: f64) -> Result<f64> {
        assert!(
            prefix.len() == self.intervals + 1,
            "prefix of another table"
        );
        let u = (theta - self.start) * self.inv_step;
        let (periods, k, s) = match self.extent {
            Extent::Bounded => {
                if !(theta >= self.start && theta <= self.end) {
                    return Err(self.outside(theta));
                }
                let k = (u as usize).min(self.intervals - 1);
                (0, k, u - k as f64)
            }
            Extent::Periodic => {
                if !(u.abs() < 4.5e15) {
                    return Err(self.outside(theta));
                }
                let i = u.floor() as i64;
                let n = self.intervals as i64;
                (i.div_euclid(n), i.rem_euclid(n) as usize, u - i as f64)
            }
        };
        let ((f0, d0), (f1, d1)) = (self.get(k, channel), self.get(k + 1, channel));
        let (s2, h) = (s * s, self.step);
        let (s3, s4) = (s2 * s, s2 * s2);
        let partial = h
            * ((0.5 * s4 - s3 + s) * f0
                + (0.25 * s4 - 2.0 * s3 / 3.0 + 0.5 * s2) * h * d0
                + (s3 - 0.5 * s4) * f1
                + (0.25 * s4 - s3 / 3.0) * h * d1);
        Ok(periods as f64 * prefix[self.intervals] + prefix[k] + partial)
    }

    #[cold]
    #[inline(never)]
    fn outside(&self, theta: f64) -> Error {
        Error::OutsideTable {
            theta,
            start: self.start,
            end: self.end,
        }
    }
}

/// One interval of a [`HermiteTable`] with the basis at a located θ.
#[derive(Debug, Clone, Copy)]
pub struct Cursor<'a> {
    left: &'a [f64],
    right: &'a [f64],
    basis: [f64; 4],
    slope_basis: [f64; 4],
}

impl Cursor<'_> {
    /// The interpolant p(θ) of `channel`.
    ///
    /// # Panics
    /// If channel ≥ the table's channels (a caller's bug).
    #[inline(always)]
    pub fn value(&self, channel: usize) -> f64 {
        let i = 2 * channel;
        let b = &self.basis;
        b[0] * self.left[i]
            + b[1] * self.left[i + 1]
            + b[2] * self.right[i]
            + b[3] * self.right[i + 1]
    }

    /// Its derivative p′(θ), the exact derivative of [`Self::value`].
    ///
    /// # Panics
    /// As [`Self::value`].
    #[inline(always)]
    pub fn slope(&self, channel: usize) -> f64 {
        let i = 2 * channel;
        let b = &self.slope_basis;
        b[0] * self.left[i]
            + b[1] * self.left[i + 1]
            + b[2] * self.right[i]
            + b[3] * self.right[i + 1]
    }
}
