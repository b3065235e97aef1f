//! Grids of panels: several figures in one SVG document, filled row by row.

use super::text::Px;
use super::{open_document, Figure};
use std::fmt::Write as _;
use std::path::Path;

/// Several [`Figure`]s in one SVG document, filled row by row into `columns` columns (one
/// column stacks them: θ, θ̇ and θ̈ over time, as in a paper's figure).
///
/// Every cell is as large as the largest figure; each figure keeps its own size, ranges and
/// legend.
///
/// # Example
///
/// ```
/// use linkdyn::plot::{Figure, Grid};
///
/// let points = [(0.0, 0.0), (1.0, 2.0)];
/// let svg = Grid::new(2)
///     .push(Figure::new("θ", "t (s)", "θ (rad)").line("θ", &points))
///     .push(Figure::new("θ̇", "t (s)", "θ̇ (rad/s)").line("θ̇", &points))
///     .to_svg();
/// assert!(svg.contains("width=\"1280\""));
/// ```
#[derive(Debug, Clone)]
pub struct Grid {
    columns: usize,
    figures: Vec<Figure>,
}

impl Grid {
    /// An empty grid with `columns` columns (0 is taken as 1).
    #[must_use]
    pub fn new(columns: usize) -> Self {
        Self {
            columns: columns.max(1),
            figures: Vec::new(),
        }
    }

    /// Appends a figure in the next cell, row by row.
    #[must_use]
    pub fn push(mut self, figure: Figure) -> Self {
        self.figures.push(figure);
        self
    }

    /// All the figures as one standalone SVG 1.1 document (0×0 px when there are none).
    #[must_use]
    pub fn to_svg(&self) -> String {
        let n = self.figures.len();
        let columns = self.columns.min(n.max(1));
        let rows = n.div_ceil(columns);
        let cell_w = self.figures.iter().map(|f| f.width_px).max().unwrap_or(0);
        let cell_h = self.figures.iter().map(|f| f.height_px).max().unwrap_or(0);
        let total_w = cell_w.saturating_mul(u32::try_from(columns).unwrap_or(u32::MAX));
        let total_h = cell_h.saturating_mul(u32::try_from(rows).unwrap_or(u32::MAX));
        let mut lefts = vec![0.0_f64; columns];
        for (i, f) in self.figures.iter().enumerate() {
            let margin = f.left_margin(&f.axes().1.labels());
            lefts[i % columns] = lefts[i % columns].max(margin);
        }
        let mut out = String::new();
        open_document(&mut out, total_w, total_h);
        for (i, f) in self.figures.iter().enumerate() {
            let cx = f64::from(cell_w) * (i % columns) as f64;
            let cy = f64::from(cell_h) * (i / columns) as f64;
            let _ = writeln!(out, r#"<g transform="translate({} {})">"#, Px(cx), Px(cy));
            f.render(&mut out, &format!("p{i}"), lefts[i % columns]);
            out.push_str("</g>\n");
        }
        out.push_str("</svg>\n");
        out
    }

    /// Writes [`to_svg`](Grid::to_svg) to `path`, replacing any existing file.
    ///
    /// # Errors
    ///
    /// Any I/O error from creating or writing the file.
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        std::fs::write(path, self.to_svg())
    }
}
