//! SVG path data of the series: lines and steps broken at non-finite points, round
//! markers, filled bars, and the per-pixel-column thinning of long series.

use super::frame::Frame;
use super::text::Px;
use super::{Series, Style, MARKER_RADIUS_PX};
use std::collections::HashSet;
use std::fmt::Write as _;

/// Line and step series with more points than this are thinned per pixel column.
const DOWNSAMPLE_ABOVE: usize = 4000;

/// Buffers reused across the series of one figure.
#[derive(Default)]
pub(super) struct Scratch {
    run: Vec<(f64, f64)>,
    thin: Vec<(f64, f64)>,
    pub(super) d: String,
}

/// Path data for filled bars: a rectangle 0.6 row units tall per (x₀, row), (x₁, row) pair.
pub(super) fn spans_path(frame: &Frame, points: &[(f64, f64)], scratch: &mut Scratch) {
    for pair in points.chunks_exact(2) {
        let ((x0, row), (x1, _)) = (pair[0], pair[1]);
        let (a, top) = frame.px((x0, row + 0.3));
        let (b, bottom) = frame.px((x1, row - 0.3));
        let _ = write!(
            scratch.d,
            "M{} {}H{}V{}H{}Z",
            Px(a.min(b)),
            Px(top),
            Px(a.max(b)),
            Px(bottom),
            Px(a.min(b))
        );
    }
}

/// Path data for a line or step series: one subpath per run of finite points.
pub(super) fn line_path(frame: &Frame, s: &Series, scratch: &mut Scratch) {
    let thin = s.points.len() > DOWNSAMPLE_ABOVE;
    for run in s
        .points
        .split(|p| !(p.0.is_finite() && p.1.is_finite()))
        .filter(|r| !r.is_empty())
    {
        scratch.run.clear();
        match s.style {
            Style::Steps => {
                for pair in run.windows(2) {
                    scratch.run.push(frame.px(pair[0]));
                    scratch.run.push(frame.px((pair[1].0, pair[0].1)));
                }
                scratch.run.extend(run.last().map(|&p| frame.px(p)));
            }
            _ => scratch.run.extend(run.iter().map(|&p| frame.px(p))),
        }
        let points = if thin {
            thin_columns(&scratch.run, &mut scratch.thin);
            &scratch.thin
        } else {
            &scratch.run
        };
        for (i, &(x, y)) in points.iter().enumerate() {
            let cmd = match i {
                0 => "M",
                1 => "L",
                _ => " ",
            };
            let _ = write!(scratch.d, "{cmd}{} {}", Px(x), Px(y));
        }
        if points.len() == 1 {
            // A lone point: a zero-length segment, drawn as a dot by the round cap.
            scratch.d.push_str("h0");
        }
    }
}

/// Keeps the first, lowest, highest and last pixel of each run of points in one pixel column,
/// in their original order, so the drawn envelope is unchanged.
fn thin_columns(points: &[(f64, f64)], out: &mut Vec<(f64, f64)>) {
    out.clear();
    let mut i = 0;
    while i < points.len() {
        let column = points[i].0.floor();
        let (mut lo, mut hi, mut j) = (i, i, i);
        while j < points.len() && points[j].0.floor() == column {
            if points[j].1 < points[lo].1 {
                lo = j;
            }
            if points[j].1 > points[hi].1 {
                hi = j;
            }
            j += 1;
        }
        let mut keep = [i, lo, hi, j - 1];
        keep.sort_unstable();
        let mut previous = None;
        for k in keep {
            if previous != Some(k) {
                out.push(points[k]);
                previous = Some(k);
            }
        }
        i = j;
    }
}

/// Path data for round markers; above the threshold, only the first point in each 2 px cell.
pub(super) fn scatter_path(frame: &Frame, points: &[(f64, f64)], scratch: &mut Scratch) {
    let thin = points.len() > DOWNSAMPLE_ABOVE;
    let mut seen = HashSet::new();
    let r = MARKER_RADIUS_PX;
    for &p in points.iter().filter(|p| p.0.is_finite() && p.1.is_finite()) {
        let (x, y) = frame.px(p);
        if thin && !seen.insert(((x / 2.0).floor() as i64, (y / 2.0).floor() as i64)) {
            continue;
        }
        let _ = write!(
            scratch.d,
            "M{} {}a{r} {r} 0 1 0 {} 0a{r} {r} 0 1 0 -{} 0",
            Px(x - r),
            Px(y),
            Px(2.0 * r),
            Px(2.0 * r)
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinning_keeps_the_column_envelope() {
        let points: Vec<_> = (0..1000)
            .map(|i| (f64::from(i) / 100.0, f64::from(i % 7)))
            .collect();
        let mut out = Vec::new();
        thin_columns(&points, &mut out);
        assert!(out.len() <= 40);
        assert_eq!(out.first(), points.first());
        assert_eq!(out.last(), points.last());
        assert!(out.iter().any(|p| p.1 == 6.0) && out.iter().any(|p| p.1 == 0.0));
    }
}
