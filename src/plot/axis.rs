//! The axes of a chart: a range covering the data (or a fixed one), its "nice" 1-2-5 tick
//! step, and compact tick labels.

/// Data magnitudes beyond this are clamped when choosing a range, so spans stay finite.
const VALUE_LIMIT: f64 = 1.0e300;

const TARGET_TICKS: f64 = 6.0;

const MAX_TICKS: i64 = 100;

/// One axis: its range in data units and its tick step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Axis {
    pub(super) lo: f64,
    pub(super) hi: f64,
    pub(super) step: f64,
}

impl Axis {
    /// A fixed range when it is usable, otherwise one covering `data` and extended to the
    /// nearest ticks.
    pub(super) fn new(fixed: Option<(f64, f64)>, data: impl Iterator<Item = f64>) -> Self {
        if let Some((a, b)) = fixed.filter(|(a, b)| a.is_finite() && b.is_finite()) {
            let (lo, hi) = pad(a.min(b), a.max(b));
            return Self {
                lo,
                hi,
                step: nice_step(hi - lo),
            };
        }
        let (lo, hi) = data
            .filter(|v| v.is_finite())
            .map(|v| v.clamp(-VALUE_LIMIT, VALUE_LIMIT))
            .fold(None, |acc: Option<(f64, f64)>, v| {
                Some(acc.map_or((v, v), |(lo, hi)| (lo.min(v), hi.max(v))))
            })
            .unwrap_or((0.0, 1.0));
        let (lo, hi) = pad(lo, hi);
        let step = nice_step(hi - lo);
        let (nlo, nhi) = ((lo / step).floor() * step, (hi / step).ceil() * step);
        if nlo.is_finite() && nhi.is_finite() && nlo < nhi {
            // min/max: k·step can land an ulp inside the data.
            Self {
                lo: nlo.min(lo),
                hi: nhi.max(hi),
                step,
            }
        } else {
            Self { lo, hi, step }
        }
    }

    /// Tick values (multiples of the step within the range) with their labels.
    pub(super) fn labels(&self) -> Vec<(f64, String)> {
        let step = self.step;
        let fallback = || vec![self.lo, self.hi];
        let values = if step.is_finite() && step > 0.0 {
            let k0 = (self.lo / step - 1e-9).ceil() as i64;
            let k1 = (self.hi / step + 1e-9).floor() as i64;
            if k1 >= k0 && k1 - k0 <= MAX_TICKS {
                (k0..=k1).map(|k| k as f64 * step).collect()
            } else {
                fallback()
            }
        } else {
            fallback()
        };
        let max_abs = values.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
        values
            .into_iter()
            .map(|v| (v, tick_label(v, step, max_abs)))
            .collect()
    }
}

/// Widens a degenerate range: ±10 % of the value, or ±1 around zero.
fn pad(lo: f64, hi: f64) -> (f64, f64) {
    if hi - lo > f64::EPSILON * lo.abs().max(hi.abs()) {
        return (lo, hi);
    }
    let mid = lo / 2.0 + hi / 2.0;
    let d = if mid == 0.0 { 1.0 } else { mid.abs() * 0.1 };
    (mid - d, mid + d)
}

/// The 1-2-5 step giving about [`TARGET_TICKS`] intervals over `span`.
fn nice_step(span: f64) -> f64 {
    let raw = span / TARGET_TICKS;
    if !(raw.is_finite() && raw > 0.0) {
        return span;
    }
    let mag = 10f64.powf(raw.log10().floor());
    let norm = raw / mag;
    let m = if norm <= 1.0 + 1e-9 {
        1.0
    } else if norm <= 2.0 + 1e-9 {
        2.0
    } else if norm <= 5.0 + 1e-9 {
        5.0
    } else {
        10.0
    };
    m * mag
}

/// A short label for tick `v` on an axis stepping by `step`: only the decimals the step needs,
/// scientific notation when the largest tick magnitude `max_abs` is very large or very small.
fn tick_label(v: f64, step: f64, max_abs: f64) -> String {
    if !(v.is_finite() && step.is_finite() && step > 0.0) {
        return String::new();
    }
    let e_step = (step.log10() + 1e-9).floor();
    let e_max = (max_abs.log10() + 1e-9).floor();
    let scientific = e_max >= 6.0 || e_max <= -4.0;
    // Float noise in k·step must not print as a tiny number or as "-0".
    let v = if v.abs() < step * 1e-6 { 0.0 } else { v };
    if v == 0.0 && scientific {
        return "0".to_owned();
    }
    let s = if scientific {
        let e_v = (v.abs().log10() + 1e-9).floor();
        let digits = (e_v - e_step).clamp(0.0, 16.0) as usize;
        let s = format!("{v:.digits$e}");
        match s.split_once('e') {
            Some((mantissa, exp)) if mantissa.contains('.') => {
                let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
                format!("{mantissa}e{exp}")
            }
            _ => s,
        }
    } else {
        let decimals = (-e_step).clamp(0.0, 16.0) as usize;
        format!("{v:.decimals$}")
    };
    match s.strip_prefix('-') {
        Some(unsigned) if unsigned.chars().all(|c| c == '0' || c == '.') => unsigned.to_owned(),
        _ => s,
    }
}

/// The ticks of an axis: the fixed ones inside its range, else its automatic labels.
pub(super) fn ticks_in(fixed: Option<&[(f64, String)]>, axis: &Axis) -> Vec<(f64, String)> {
    match fixed {
        Some(t) => t
            .iter()
            .filter(|(v, _)| *v >= axis.lo && *v <= axis.hi)
            .cloned()
            .collect(),
        None => axis.labels(),
    }
}

/// Fixed ticks with their labels, the non-finite ones left out.
pub(super) fn owned_ticks(ticks: &[(f64, &str)]) -> Vec<(f64, String)> {
    ticks
        .iter()
        .filter(|(v, _)| v.is_finite())
        .map(|&(v, l)| (v, l.to_owned()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn is_nice(step: f64) -> bool {
        let mag = 10f64.powf(step.log10().floor());
        let m = step / mag;
        [1.0, 2.0, 5.0, 10.0].iter().any(|n| (m - n).abs() < 1e-9)
    }

    #[test]
    fn auto_ticks_are_nice_and_cover_the_data() {
        for &(lo, hi) in &[
            (0.0, 1.0),
            (-3.7, 12.2),
            (0.013, 0.0171),
            (-2.0e7, 5.5e7),
            (1.0e-6, 3.0e-6),
            (-0.5, -0.1),
            (997.0, 1003.0),
        ] {
            let axis = Axis::new(None, [lo, hi].into_iter());
            assert!(is_nice(axis.step), "{lo}..{hi}: step {}", axis.step);
            let ticks = axis.labels();
            let (first, last) = (ticks[0].0, ticks[ticks.len() - 1].0);
            let ulp = 1e-9 * axis.step;
            assert!(axis.lo <= lo && axis.hi >= hi, "{lo}..{hi}: {axis:?}");
            assert!(
                first <= lo + ulp && last >= hi - ulp,
                "{lo}..{hi}: {first}..{last}"
            );
            assert!((4..=12).contains(&ticks.len()), "{lo}..{hi}: {ticks:?}");
            let mut labels: Vec<_> = ticks.iter().map(|(_, s)| s.clone()).collect();
            labels.dedup();
            assert_eq!(labels.len(), ticks.len(), "{lo}..{hi}: {labels:?}");
        }
    }

    #[test]
    fn fixed_range_ticks_stay_inside() {
        let axis = Axis::new(Some((0.3, 2.9)), std::iter::empty());
        assert_eq!((axis.lo, axis.hi), (0.3, 2.9));
        let ticks = axis.labels();
        assert!(ticks.iter().all(|(v, _)| (0.3..=2.9).contains(v)));
        let axis = Axis::new(Some((5.0, 1.0)), std::iter::empty());
        assert_eq!((axis.lo, axis.hi), (1.0, 5.0));
    }

    #[test]
    fn degenerate_ranges_are_padded() {
        let axis = Axis::new(None, [2.0, 2.0].into_iter());
        assert!(axis.lo < 2.0 && axis.hi > 2.0);
        let axis = Axis::new(None, [0.0].into_iter());
        assert!(axis.lo < 0.0 && axis.hi > 0.0);
        let axis = Axis::new(None, std::iter::empty());
        assert!(axis.lo < axis.hi);
        let axis = Axis::new(Some((3.0, 3.0)), std::iter::empty());
        assert!(axis.lo < 3.0 && axis.hi > 3.0);
        let axis = Axis::new(None, [-f64::MAX, f64::MAX].into_iter());
        assert!(axis.lo.is_finite() && axis.hi.is_finite() && axis.lo < axis.hi);
        assert!(!axis.labels().is_empty());
    }

    #[test]
    fn tick_labels_are_compact() {
        assert_eq!(tick_label(0.5, 0.1, 1.0), "0.5");
        assert_eq!(tick_label(0.30000000000000004, 0.1, 1.0), "0.3");
        assert_eq!(tick_label(-1e-17, 0.1, 1.0), "0.0");
        assert_eq!(tick_label(0.0, 2.0, 10.0), "0");
        assert_eq!(tick_label(0.0, 1e6, 5e6), "0");
        assert_eq!(tick_label(20.0, 5.0, 30.0), "20");
        assert_eq!(tick_label(2.5e7, 5e6, 3e7), "2.5e7");
        assert_eq!(tick_label(5e5, 5e5, 3e6), "5e5");
        assert_eq!(tick_label(3e-5, 1e-5, 5e-5), "3e-5");
        assert_eq!(tick_label(0.02, 0.005, 0.03), "0.020");
        assert_eq!(tick_label(-1.5, 0.5, 2.0), "-1.5");
    }
}
