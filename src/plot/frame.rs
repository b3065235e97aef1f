//! The plot area of a chart: its data-to-pixel mapping, and the gridlines, tick marks and
//! tick labels drawn on it.

use super::axis::Axis;
use super::text::{Esc, Px};
use super::FONT_PX;
use std::fmt::Write as _;

/// Pixel coordinates are clamped to this magnitude so far-off points stay printable.
const COORD_LIMIT_PX: f64 = 1.0e6;

/// Data-to-pixel mapping of the plot area.
pub(super) struct Frame {
    pub(super) left: f64,
    pub(super) top: f64,
    pub(super) width: f64,
    pub(super) height: f64,
    pub(super) x: Axis,
    pub(super) y: Axis,
}

impl Frame {
    pub(super) fn px_x(&self, x: f64) -> f64 {
        let f = (x - self.x.lo) / (self.x.hi - self.x.lo);
        (self.left + f * self.width).clamp(-COORD_LIMIT_PX, COORD_LIMIT_PX)
    }

    pub(super) fn px_y(&self, y: f64) -> f64 {
        let f = (y - self.y.lo) / (self.y.hi - self.y.lo);
        (self.top + (1.0 - f) * self.height).clamp(-COORD_LIMIT_PX, COORD_LIMIT_PX)
    }

    pub(super) fn px(&self, (x, y): (f64, f64)) -> (f64, f64) {
        (self.px_x(x), self.px_y(y))
    }
}

/// Gridlines, tick marks and tick labels of both axes.
pub(super) fn draw_ticks(
    out: &mut String,
    frame: &Frame,
    x_ticks: &[(f64, String)],
    y_ticks: &[(f64, String)],
) {
    let (l, t, w, h) = (frame.left, frame.top, frame.width, frame.height);
    out.push_str("<g stroke=\"#e0e0e0\" stroke-width=\"1\">\n");
    for &(v, _) in x_ticks {
        let px = frame.px_x(v);
        let _ = writeln!(
            out,
            r#"<line x1="{0}" y1="{1}" x2="{0}" y2="{2}"/>"#,
            Px(px),
            Px(t),
            Px(t + h)
        );
    }
    for &(v, _) in y_ticks {
        let py = frame.px_y(v);
        let _ = writeln!(
            out,
            r#"<line x1="{1}" y1="{0}" x2="{2}" y2="{0}"/>"#,
            Px(py),
            Px(l),
            Px(l + w)
        );
    }
    out.push_str("</g>\n");

    out.push_str("<g stroke=\"#333333\" stroke-width=\"1\">\n");
    for &(v, _) in x_ticks {
        let px = frame.px_x(v);
        let _ = writeln!(
            out,
            r#"<line x1="{0}" y1="{1}" x2="{0}" y2="{2}"/>"#,
            Px(px),
            Px(t + h),
            Px(t + h + 4.0)
        );
    }
    for &(v, _) in y_ticks {
        let py = frame.px_y(v);
        let _ = writeln!(
            out,
            r#"<line x1="{1}" y1="{0}" x2="{2}" y2="{0}"/>"#,
            Px(py),
            Px(l - 4.0),
            Px(l)
        );
    }
    out.push_str("</g>\n");

    out.push_str("<g fill=\"#333333\">\n");
    for (v, s) in x_ticks {
        let _ = writeln!(
            out,
            r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
            Px(frame.px_x(*v)),
            Px(t + h + 6.0 + FONT_PX),
            Esc(s)
        );
    }
    for (v, s) in y_ticks {
        let _ = writeln!(
            out,
            r#"<text x="{}" y="{}" text-anchor="end">{}</text>"#,
            Px(l - 7.0),
            Px(frame.px_y(*v) + FONT_PX * 0.35),
            Esc(s)
        );
    }
    out.push_str("</g>\n");
}
