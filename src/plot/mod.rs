//! Dependency-free SVG charts of simulation output: line, step and scatter series, labelled
//! reference lines, and grids of panels (θ, θ̇, θ̈ over time, one above the other).
//!
//! The output is a standalone SVG 1.1 document. Axes get "nice" ticks (1-2-5 steps) with
//! compact labels, light grey gridlines, a legend box, and one colour per series from the
//! colour-blind-safe Okabe–Ito palette. All text is XML-escaped.
//!
//! User data never makes rendering fail: non-finite points are skipped (a line or step series
//! is broken at them), an empty figure is a valid empty chart, and an all-equal range is padded.
//! Line and step series with more than 4000 points keep only the first, lowest, highest and last
//! point of each pixel column, so a 20 s run sampled every millisecond stays a few tens of kB.
//!
//! # Example
//!
//! ```
//! use linkdyn::plot::{Figure, Grid};
//!
//! let theta: Vec<(f64, f64)> = (0..=200)
//!     .map(|i| {
//!         let t = f64::from(i) * 0.01;
//!         (t, (6.0 * t).sin())
//!     })
//!     .collect();
//! let speed = Figure::new("Crank angle", "t (s)", "θ (rad)")
//!     .line("simulation", &theta)
//!     .reference("limit: 0.9 rad", 0.9);
//! let svg = speed.to_svg();
//! assert!(svg.starts_with("<?xml"));
//! assert_eq!(svg.matches("<path").count(), 1);
//!
//! let panels = Grid::new(1).push(speed.clone()).push(speed);
//! assert_eq!(panels.to_svg().matches("<path").count(), 2);
//! ```

mod axis;
mod frame;
mod grid;
mod legend;
mod path;
mod text;

pub use grid::Grid;

use axis::{owned_ticks, ticks_in, Axis};
use frame::{draw_ticks, Frame};
use path::{line_path, scatter_path, spans_path, Scratch};
use std::fmt::Write as _;
use std::path::Path;
use text::{text_px, Esc, Px};

/// Okabe–Ito colours, ordered so the first few are distinct in greyscale too.
const PALETTE: [&str; 8] = [
    "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#F0E442",
];
const DEFAULT_WIDTH_PX: u32 = 640;
const DEFAULT_HEIGHT_PX: u32 = 400;
const MIN_WIDTH_PX: u32 = 160;
const MIN_HEIGHT_PX: u32 = 120;
const FONT_PX: f64 = 12.0;
const TITLE_FONT_PX: f64 = 14.0;
const MARKER_RADIUS_PX: f64 = 2.5;
/// Dash patterns of reference lines, used in turn, so two references stay apart in the
/// legend.
const DASHES: [&str; 3] = ["6 4", "2 3", "10 3 2 3"];
/// Colour of reference lines and their legend swatches.
const REFERENCE_INK: &str = "#555555";

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Style {
    Line,
    Steps,
    Scatter,
    /// Filled bars: consecutive point pairs (x₀, row), (x₁, row).
    Spans,
}

#[derive(Debug, Clone)]
struct Series {
    name: String,
    style: Style,
    points: Vec<(f64, f64)>,
}

#[derive(Debug, Clone)]
struct Reference {
    label: String,
    y: f64,
}

/// One chart: a title, two labelled axes, any number of series and reference lines.
///
/// Built by chaining: [`Figure::new`], then [`line`](Figure::line), [`steps`](Figure::steps),
/// [`scatter`](Figure::scatter) and [`reference`](Figure::reference) in any order; ranges are
/// automatic unless fixed with [`x_range`](Figure::x_range) / [`y_range`](Figure::y_range).
/// Each non-empty series renders as exactly one `<path>` element.
///
/// # Example
///
/// ```
/// use linkdyn::plot::Figure;
///
/// let legs = [(0.0, 1.0), (0.4, 2.0), (0.9, 1.0), (1.3, 2.0)];
/// let svg = Figure::new("Support legs", "t (s)", "legs on ground")
///     .steps("support", &legs)
///     .y_range(0.0, 4.0)
///     .size(480, 240)
///     .to_svg();
/// assert!(svg.contains("width=\"480\""));
/// ```
#[derive(Debug, Clone)]
pub struct Figure {
    title: String,
    x_label: String,
    y_label: String,
    series: Vec<Series>,
    references: Vec<Reference>,
    x_fixed: Option<(f64, f64)>,
    y_fixed: Option<(f64, f64)>,
    x_ticks: Option<Vec<(f64, String)>>,
    y_ticks: Option<Vec<(f64, String)>>,
    width_px: u32,
    height_px: u32,
}

impl Figure {
    /// An empty 640×400 px chart; the axis labels should carry units, e.g. `"t (s)"`.
    ///
    /// Empty strings leave out the title or the label and the space it would take.
    #[must_use]
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Self {
            title: title.to_owned(),
            x_label: x_label.to_owned(),
            y_label: y_label.to_owned(),
            series: Vec::new(),
            references: Vec::new(),
            x_fixed: None,
            y_fixed: None,
            x_ticks: None,
            y_ticks: None,
            width_px: DEFAULT_WIDTH_PX,
            height_px: DEFAULT_HEIGHT_PX,
        }
    }

    /// Adds a polyline through `points` (x, y) in the given order, with a legend entry.
    ///
    /// Non-finite points are skipped and break the line there.
    #[must_use]
    pub fn line(self, name: &str, points: &[(f64, f64)]) -> Self {
        self.with_series(name, Style::Line, points)
    }

    /// Adds a step series: each y holds from its x until the next point's x (a support-leg
    /// sequence, a switched torque). The last point ends the series.
    ///
    /// Non-finite points are skipped and break the series there.
    #[must_use]
    pub fn steps(self, name: &str, points: &[(f64, f64)]) -> Self {
        self.with_series(name, Style::Steps, points)
    }

    /// Adds unconnected round markers at `points`, with a legend entry.
    ///
    /// Non-finite points are skipped. Above 4000 points, one marker per 2 px cell is kept.
    #[must_use]
    pub fn scatter(self, name: &str, points: &[(f64, f64)]) -> Self {
        self.with_series(name, Style::Scatter, points)
    }

    /// Adds filled bars along the row at height `row` (data units), one from x₀ to x₁ for
    /// each `(x₀, x₁)` of `spans`, 0.6 row units tall: the stance phases of a gait diagram,
    /// one row per leg. One legend entry per call.
    ///
    /// Spans with a non-finite end, or a non-finite `row`, are skipped.
    ///
    /// # Example
    /// ```
    /// use linkdyn::plot::Figure;
    /// let svg = Figure::new("Gait", "crank turn (°)", "")
    ///     .spans("LF", 0.0, &[(0.0, 90.0), (360.0, 450.0)])
    ///     .y_ticks(&[(0.0, "LF")])
    ///     .to_svg();
    /// assert_eq!(svg.matches("<path").count(), 1);
    /// ```
    #[must_use]
    pub fn spans(self, name: &str, row: f64, spans: &[(f64, f64)]) -> Self {
        let points: Vec<(f64, f64)> = spans
            .iter()
            .filter(|(a, b)| a.is_finite() && b.is_finite() && row.is_finite())
            .flat_map(|&(a, b)| [(a, row), (b, row)])
            .collect();
        self.with_series(name, Style::Spans, &points)
    }

    /// Adds a dashed horizontal line at `y`, named `label` in the legend, e.g. a published
    /// value (`"paper: 0.70 m/s"`); references with different labels get different dash
    /// patterns, those with the same label (two bounds, `"paper: ±0.5°"`) one legend entry. A
    /// non-finite `y` draws nothing, an empty label leaves the line out of the legend.
    ///
    /// Automatic y ranges include every reference line, one tick step clear of the frame.
    #[must_use]
    pub fn reference(mut self, label: &str, y: f64) -> Self {
        self.references.push(Reference {
            label: label.to_owned(),
            y,
        });
        self
    }

    /// Fixes the x axis to `lo..hi` (data units); data outside is clipped.
    ///
    /// Reversed bounds are swapped, equal bounds are padded, and a non-finite bound restores
    /// the automatic range.
    #[must_use]
    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_fixed = Some((lo, hi));
        self
    }

    /// Fixes the y axis to `lo..hi` (data units); data outside is clipped.
    ///
    /// Reversed bounds are swapped, equal bounds are padded, and a non-finite bound restores
    /// the automatic range.
    #[must_use]
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_fixed = Some((lo, hi));
        self
    }

    /// Replaces the automatic y ticks by `ticks` (value, label): category names such as
    /// `[(0.0, "LF"), (1.0, "LR")]`. Automatic y ranges include every tick; ticks outside a
    /// fixed range are left out.
    #[must_use]
    pub fn y_ticks(mut self, ticks: &[(f64, &str)]) -> Self {
        self.y_ticks = Some(owned_ticks(ticks));
        self
    }

    /// Replaces the automatic x ticks by `ticks` (value, label), e.g. every 90° of a crank
    /// turn. Automatic x ranges include every tick; ticks outside a fixed range are left out.
    #[must_use]
    pub fn x_ticks(mut self, ticks: &[(f64, &str)]) -> Self {
        self.x_ticks = Some(owned_ticks(ticks));
        self
    }

    /// Sets the chart size in pixels (default 640×400), at least 160×120.
    #[must_use]
    pub fn size(mut self, width_px: u32, height_px: u32) -> Self {
        self.width_px = width_px.max(MIN_WIDTH_PX);
        self.height_px = height_px.max(MIN_HEIGHT_PX);
        self
    }

    /// The chart as a standalone SVG 1.1 document.
    #[must_use]
    pub fn to_svg(&self) -> String {
        let mut out = String::new();
        open_document(&mut out, self.width_px, self.height_px);
        self.render(&mut out, "f0", 0.0);
        out.push_str("</svg>\n");
        out
    }

    /// Writes [`to_svg`](Figure::to_svg) to `path`, replacing any existing file.
    ///
    /// # Errors
    ///
    /// Any I/O error from creating or writing the file.
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        std::fs::write(path, self.to_svg())
    }

    fn with_series(mut self, name: &str, style: Style, points: &[(f64, f64)]) -> Self {
        self.series.push(Series {
            name: name.to_owned(),
            style,
            points: points.to_vec(),
        });
        self
    }

    /// The x and y axes: fixed ranges where set, otherwise covering every finite point (and,
    /// for y, every reference line).
    fn axes(&self) -> (Axis, Axis) {
        let finite = || {
            self.series
                .iter()
                .flat_map(|s| s.points.iter())
                .filter(|p| p.0.is_finite() && p.1.is_finite())
        };
        let x_ticks = self.x_ticks.iter().flatten().map(|t| t.0);
        let x = Axis::new(self.x_fixed, finite().map(|p| p.0).chain(x_ticks));
        let ticks = self.y_ticks.iter().flatten().map(|t| t.0);
        // A bar is drawn 0.3 row units either side of its row: keep it inside.
        let bar_edges = self
            .series
            .iter()
            .filter(|s| s.style == Style::Spans)
            .flat_map(|s| s.points.iter().flat_map(|p| [p.1 - 0.5, p.1 + 0.5]));
        let mut y = Axis::new(
            self.y_fixed,
            finite()
                .map(|p| p.1)
                .chain(self.references.iter().map(|r| r.y))
                .chain(ticks)
                .chain(bar_edges),
        );
        if self.y_fixed.is_none() {
            // A reference on the frame would hide under it: move the edge a step out.
            let span = y.hi - y.lo;
            let near = |edge: f64, r: f64| (edge - r).abs() <= 1e-6 * span;
            let refs = || {
                self.references
                    .iter()
                    .map(|r| r.y)
                    .filter(|v| v.is_finite())
            };
            if refs().any(|r| near(y.hi, r)) {
                y.hi += y.step;
            }
            if refs().any(|r| near(y.lo, r)) {
                y.lo -= y.step;
            }
        }
        (x, y)
    }

    /// Room left of the plot area for the y label and the widest y tick label, px.
    fn left_margin(&self, y_ticks: &[(f64, String)]) -> f64 {
        let widest_y_tick = y_ticks.iter().map(|(_, s)| text_px(s)).fold(0.0, f64::max);
        let y_label_px = if self.y_label.is_empty() {
            0.0
        } else {
            FONT_PX + 10.0
        };
        8.0 + y_label_px + widest_y_tick + 8.0
    }

    /// Writes the chart's elements with its top-left corner at the origin; `id` makes the
    /// clip-path id unique within a document, and the plot area starts at least `min_left`
    /// px from the left edge (so the panels of a grid column line up).
    fn render(&self, out: &mut String, id: &str, min_left: f64) {
        let (x, y) = self.axes();
        let x_ticks = ticks_in(self.x_ticks.as_deref(), &x);
        let y_ticks = ticks_in(self.y_ticks.as_deref(), &y);
        let frame = self.layout(x, y, &x_ticks, &y_ticks, min_left);
        let (width, height) = (f64::from(self.width_px), f64::from(self.height_px));
        let (l, t, w, h) = (frame.left, frame.top, frame.width, frame.height);

        let _ = writeln!(
            out,
            r#"<rect x="0" y="0" width="{}" height="{}" fill="white"/>"#,
            Px(width),
            Px(height)
        );
        let _ = writeln!(
            out,
            r#"<clipPath id="{id}-clip"><rect x="{}" y="{}" width="{}" height="{}"/></clipPath>"#,
            Px(l),
            Px(t),
            Px(w),
            Px(h)
        );

        draw_ticks(out, &frame, &x_ticks, &y_ticks);
        self.draw_series(out, &frame, id);

        let _ = writeln!(
            out,
            r##"<rect x="{}" y="{}" width="{}" height="{}" fill="none" stroke="#333333" stroke-width="1"/>"##,
            Px(l),
            Px(t),
            Px(w),
            Px(h)
        );
        self.legend(out, &frame);

        if !self.title.is_empty() {
            let _ = writeln!(
                out,
                r#"<text x="{}" y="{}" text-anchor="middle" font-size="{}" font-weight="bold">{}</text>"#,
                Px(width / 2.0),
                Px(10.0 + TITLE_FONT_PX),
                Px(TITLE_FONT_PX),
                Esc(&self.title)
            );
        }
        if !self.x_label.is_empty() {
            let _ = writeln!(
                out,
                r#"<text x="{}" y="{}" text-anchor="middle">{}</text>"#,
                Px(l + w / 2.0),
                Px(height - 8.0),
                Esc(&self.x_label)
            );
        }
        if !self.y_label.is_empty() {
            let (cx, cy) = (8.0 + FONT_PX, t + h / 2.0);
            let _ = writeln!(
                out,
                r#"<text x="{0}" y="{1}" text-anchor="middle" transform="rotate(-90 {0} {1})">{2}</text>"#,
                Px(cx),
                Px(cy),
                Esc(&self.y_label)
            );
        }
    }

    /// The plot area: margins for the title, the axis labels and the tick labels.
    fn layout(
        &self,
        x: Axis,
        y: Axis,
        x_ticks: &[(f64, String)],
        y_ticks: &[(f64, String)],
        min_left: f64,
    ) -> Frame {
        let width = f64::from(self.width_px);
        let height = f64::from(self.height_px);
        let x_label_px = if self.x_label.is_empty() {
            0.0
        } else {
            FONT_PX + 8.0
        };
        let title_px = if self.title.is_empty() {
            0.0
        } else {
            TITLE_FONT_PX + 12.0
        };
        let left = self.left_margin(y_ticks).max(min_left).min(width / 2.0);
        let right = 16.0 + text_px(x_ticks.last().map_or("", |(_, s)| s.as_str())) / 2.0;
        let top = 10.0 + title_px;
        let bottom = 8.0 + FONT_PX + 8.0 + x_label_px;
        Frame {
            left,
            top,
            width: (width - left - right).max(1.0),
            height: (height - top - bottom).max(1.0),
            x,
            y,
        }
    }

    /// The reference lines and the series, clipped to the plot area.
    fn draw_series(&self, out: &mut String, frame: &Frame, id: &str) {
        let (l, w) = (frame.left, frame.width);
        let _ = writeln!(out, r#"<g clip-path="url(#{id}-clip)">"#);
        for (k, r) in self
            .references
            .iter()
            .enumerate()
            .filter(|(_, r)| r.y.is_finite())
        {
            let py = frame.px_y(r.y);
            let _ = writeln!(
                out,
                r#"<line x1="{1}" y1="{0}" x2="{2}" y2="{0}" stroke="{REFERENCE_INK}" stroke-width="1.2" stroke-dasharray="{3}"/>"#,
                Px(py),
                Px(l),
                Px(l + w),
                self.dash(k)
            );
        }
        let mut scratch = Scratch::default();
        for (i, s) in self.series.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            scratch.d.clear();
            match s.style {
                Style::Line | Style::Steps => line_path(frame, s, &mut scratch),
                Style::Scatter => scatter_path(frame, &s.points, &mut scratch),
                Style::Spans => spans_path(frame, &s.points, &mut scratch),
            }
            if scratch.d.is_empty() {
                continue;
            }
            let paint = if s.style == Style::Scatter {
                format!(r#"fill="{colour}" stroke="none""#)
            } else if s.style == Style::Spans {
                format!(r#"fill="{colour}" fill-opacity="0.75" stroke="none""#)
            } else {
                format!(
                    r#"fill="none" stroke="{colour}" stroke-width="1.5" stroke-linejoin="round" stroke-linecap="round""#
                )
            };
            let _ = writeln!(out, r#"<path {paint} d="{}"/>"#, scratch.d);
        }
        out.push_str("</g>\n");
    }

    /// Index of the first reference with reference `k`'s label (references sharing a label,
    /// such as the two bounds of a band, share one dash pattern and one legend entry).
    fn first_with_label(&self, k: usize) -> usize {
        let label = &self.references[k].label;
        self.references
            .iter()
            .position(|r| &r.label == label)
            .unwrap_or(k)
    }

    fn dash(&self, k: usize) -> &'static str {
        DASHES[self.first_with_label(k) % DASHES.len()]
    }
}

fn open_document(out: &mut String, width_px: u32, height_px: u32) {
    let _ = writeln!(
        out,
        "<?xml version=\"1.0\" encoding=\"UTF-8\" standalone=\"no\"?>\n\
         <svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" \
         width=\"{width_px}\" height=\"{height_px}\" viewBox=\"0 0 {width_px} {height_px}\" \
         font-family=\"Helvetica, Arial, sans-serif\" font-size=\"{}\">",
        Px(FONT_PX)
    );
}
