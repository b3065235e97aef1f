//! A chart's legend: one entry per series and per labelled reference line, in a box placed
//! in the corner of the plot area that hides the fewest points.

use super::frame::Frame;
use super::text::{text_px, Esc, Px};
use super::{Figure, Style, FONT_PX, MARKER_RADIUS_PX, PALETTE, REFERENCE_INK};
use std::fmt::Write as _;

impl Figure {
    pub(super) fn legend(&self, out: &mut String, frame: &Frame) {
        enum Swatch {
            Line(&'static str),
            Bar(&'static str),
            Marker(&'static str),
            Dashed(&'static str),
        }
        let mut entries: Vec<(Swatch, &str)> = Vec::new();
        for (i, s) in self.series.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            let swatch = match s.style {
                Style::Scatter => Swatch::Marker(colour),
                Style::Spans => Swatch::Bar(colour),
                Style::Line | Style::Steps => Swatch::Line(colour),
            };
            entries.push((swatch, &s.name));
        }
        for (k, r) in self.references.iter().enumerate() {
            if r.y.is_finite() && !r.label.is_empty() && self.first_with_label(k) == k {
                entries.push((Swatch::Dashed(self.dash(k)), &r.label));
            }
        }
        if entries.is_empty() {
            return;
        }
        let row = FONT_PX + 6.0;
        let swatch = 22.0;
        let widest = entries
            .iter()
            .map(|(_, name)| text_px(name))
            .fold(0.0, f64::max);
        let box_w = 8.0 + swatch + 6.0 + widest + 8.0;
        let box_h = 6.0 + row * entries.len() as f64;
        let (x0, y0) = self.legend_corner(frame, box_w, box_h);
        let _ = writeln!(
            out,
            r##"<g><rect x="{}" y="{}" width="{}" height="{}" fill="white" fill-opacity="0.85" stroke="#999999" stroke-width="1"/>"##,
            Px(x0),
            Px(y0),
            Px(box_w),
            Px(box_h)
        );
        for (i, (sw, name)) in entries.iter().enumerate() {
            let cy = y0 + 3.0 + row * (i as f64 + 0.5);
            let sx = x0 + 8.0;
            let _ = match sw {
                Swatch::Marker(colour) => writeln!(
                    out,
                    r#"<circle cx="{}" cy="{}" r="{}" fill="{colour}"/>"#,
                    Px(sx + swatch / 2.0),
                    Px(cy),
                    Px(MARKER_RADIUS_PX + 0.5)
                ),
                Swatch::Bar(colour) => writeln!(
                    out,
                    r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{colour}" fill-opacity="0.75"/>"#,
                    Px(sx),
                    Px(cy - 4.0),
                    Px(swatch),
                    Px(8.0)
                ),
                Swatch::Line(colour) => writeln!(
                    out,
                    r#"<line x1="{}" y1="{2}" x2="{}" y2="{2}" stroke="{colour}" stroke-width="2"/>"#,
                    Px(sx),
                    Px(sx + swatch),
                    Px(cy)
                ),
                Swatch::Dashed(dash) => writeln!(
                    out,
                    r#"<line x1="{}" y1="{2}" x2="{}" y2="{2}" stroke="{REFERENCE_INK}" stroke-width="1.2" stroke-dasharray="{dash}"/>"#,
                    Px(sx),
                    Px(sx + swatch),
                    Px(cy)
                ),
            };
            let _ = writeln!(
                out,
                r#"<text x="{}" y="{}">{}</text>"#,
                Px(sx + swatch + 6.0),
                Px(cy + FONT_PX * 0.35),
                Esc(name)
            );
        }
        out.push_str("</g>\n");
    }

    /// Top-left corner (px) of the legend box: the corner of the plot area (top right, top
    /// left, bottom right, bottom left, in that order of preference) that hides the fewest
    /// data points and reference lines.
    fn legend_corner(&self, frame: &Frame, box_w: f64, box_h: f64) -> (f64, f64) {
        let inset = 8.0;
        let right = (frame.left + frame.width - box_w - inset).max(frame.left);
        let left = frame.left + inset;
        let top = frame.top + inset;
        let bottom = (frame.top + frame.height - box_h - inset).max(frame.top);
        let corners = [(right, top), (left, top), (right, bottom), (left, bottom)];
        let hidden = |&(x0, y0): &(f64, f64)| -> usize {
            let inside = |(px, py): (f64, f64)| {
                px >= x0 - 2.0 && px <= x0 + box_w + 2.0 && py >= y0 - 2.0 && py <= y0 + box_h + 2.0
            };
            let mut n = 0;
            for s in &self.series {
                // About 2000 probes per series keep this cheap for long runs.
                let stride = (s.points.len() / 2000).max(1);
                n += s
                    .points
                    .iter()
                    .step_by(stride)
                    .filter(|p| p.0.is_finite() && p.1.is_finite())
                    .filter(|&&p| inside(frame.px(p)))
                    .count()
                    * stride;
            }
            for r in self.references.iter().filter(|r| r.y.is_finite()) {
                let py = frame.px_y(r.y);
                if py >= y0 - 2.0 && py <= y0 + box_h + 2.0 {
                    n += 1000;
                }
            }
            n
        };
        let mut best = corners[0];
        let mut fewest = hidden(&best);
        for c in &corners[1..] {
            let h = hidden(c);
            if h < fewest {
                fewest = h;
                best = *c;
            }
        }
        best
    }
}
