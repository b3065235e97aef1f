//! Pictures of linkages: any [`Linkage`] at a solved configuration as an SVG drawing, and a
//! sequence of configurations as a self-contained animated SVG (SMIL, no scripts).
//!
//! A [`Sketch`] says what each body looks like in its own frame. [`Sketch::of`] derives it
//! from the linkage's joints with zero configuration: a body with two joint points is a
//! bar, one with three or more is a plate (the convex polygon through its joint points), a
//! disc of a rolling pair is a circle with a spoke, a slider is a block; revolute pairs with
//! the ground are hatched pivots, rolling and sliding pairs with the ground draw the ground
//! line. Its fields are public, so a caller can add outline points, remove pivots or add
//! ground lines before drawing.
//!
//! A [`Frame`] is what moves: the pose (origin, m; angle, rad) of every body in the ground
//! frame, and optional marks (world points, m, such as a support foot). A [`Drawing`] holds
//! the sketch, the [`Style`] and the traced points (coupler curves, foot paths) and renders
//! one frame ([`Drawing::svg`]) or a sequence ([`Drawing::animate`]). World coordinates are
//! written in mm (y up, rounded to 0.01 mm), the document is sized in px with a scale bar
//! in mm; the bounds come from the content.
//!
//! The animation's body groups carry the first frame's transform, so a viewer without SMIL,
//! and the first instant of the animation, show exactly the static drawing of that frame.
//!
//! # Example
//! ```
//! use linkdyn::draw::{self, AnimationOptions, Drawing, Frame, Sketch};
//! use linkdyn::reference::four_bar;
//! use linkdyn::{Assembly, BodyId, Linkage, Vec2};
//!
//! let (fb, _) = four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0)?;
//! let drawing = Drawing::new(Sketch::of(&fb)).with_trace(2, Vec2::new(0.045, 0.02))?;
//! let frames = draw::crank_turn(&fb, 0.0, 72)?;
//! let picture = drawing.svg(&frames[0], &frames)?;
//! let movie = drawing.animate(&frames, &AnimationOptions::default())?;
//! assert!(picture.contains("class=\"trace\"") && movie.contains("<animateTransform"));
//! # Ok::<(), linkdyn::Error>(())
//! ```

mod frames;
mod sketch;
mod svg;

pub use frames::{crank_turn, trajectory_frames};
pub use sketch::{BodyShape, Disc, GroundLine, Pivot, Sketch};

use crate::error::{finite, positive, Error};
use crate::kinematics::{BodyKinematics, Configuration};
use crate::linkage::Linkage;
use crate::math::{rotate, Vec2};
use crate::Result;

/// Pose of one body in the ground frame: where its local origin is and how its local x
/// axis is turned.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Pose {
    /// World position of the body frame's origin, m.
    pub origin: Vec2,
    /// Angle of the body's x axis from the ground x axis, rad (counter-clockwise).
    pub angle: f64,
}

impl Pose {
    /// World position (m) of the point with local coordinates `local` (m).
    ///
    /// # Example
    /// ```
    /// use linkdyn::draw::Pose;
    /// use linkdyn::Vec2;
    /// let p = Pose { origin: Vec2::new(1.0, 0.0), angle: std::f64::consts::FRAC_PI_2 };
    /// assert!((p.world(Vec2::new(0.5, 0.0)) - Vec2::new(1.0, 0.5)).norm() < 1e-15);
    /// ```
    pub fn world(&self, local: Vec2) -> Vec2 {
        self.origin + rotate(self.angle, local)
    }
}

impl From<&BodyKinematics> for Pose {
    fn from(b: &BodyKinematics) -> Self {
        Self {
            origin: b.origin,
            angle: b.angle,
        }
    }
}

/// One picture's worth of motion: every body's pose (by body index, the ground first) and
/// the marks shown in it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Frame {
    /// Pose of each body, by body index (index 0, the ground, is not drawn moving).
    pub poses: Vec<Pose>,
    /// World points (m) drawn as filled marks, for example a support foot. Every frame of
    /// an animation must have the same number of marks; mark k moves from frame to frame.
    pub marks: Vec<Vec2>,
}

impl Frame {
    /// The frame of a solved configuration, without marks.
    ///
    /// # Example
    /// ```
    /// use linkdyn::{draw::Frame, Assembly, FourBar, Linkage};
    /// let fb = FourBar::new(0.1, 0.03, 0.09, 0.07, Assembly::Open)?;
    /// let frame = Frame::of(&fb.solve_new(0.3)?);
    /// assert_eq!(frame.poses.len(), 4);
    /// # Ok::<(), linkdyn::Error>(())
    /// ```
    pub fn of(cfg: &Configuration) -> Self {
        Self {
            poses: cfg.bodies().iter().map(Pose::from).collect(),
            marks: Vec::new(),
        }
    }

    /// The same frame with `marks` (world points, m).
    pub fn with_marks(mut self, marks: Vec<Vec2>) -> Self {
        self.marks = marks;
        self
    }
}

/// Whether the drawing has a scale bar.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ScaleBar {
    /// A bar of a round length in mm (1-2-5 steps, about a fifth of the width), labelled.
    #[default]
    Shown,
    /// No scale bar.
    Hidden,
}

/// Colours and sizes of a drawing. Sizes are screen pixels of the output document;
/// defaults are stated per field.
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    /// Largest width of the document, px. Default 800.
    pub width_px: f64,
    /// Largest height of the document, px. Default 600. The content keeps its aspect
    /// ratio and fits in `width_px × height_px`.
    pub height_px: f64,
    /// Free space around the content, px. Default 24.
    pub margin_px: f64,
    /// Width of bars and of plate outlines, px. Default 6.
    pub bar_width_px: f64,
    /// Radius of joint circles, px. Default 4.
    pub joint_radius_px: f64,
    /// Height of a ground-pivot triangle, px. Default 14.
    pub pivot_size_px: f64,
    /// Width of trace polylines, px. Default 1.5.
    pub trace_width_px: f64,
    /// Radius of marks, px. Default 6.
    pub mark_radius_px: f64,
    /// Background fill (CSS colour). Default `"#ffffff"`.
    pub background: String,
    /// Ink of joints, pivots, ground lines and text (CSS colour). Default `"#222222"`.
    pub ink: String,
    /// Fill of joint circles (CSS colour). Default `"#ffffff"`.
    pub joint_fill: String,
    /// Colours of the moving bodies, used in turn by body index. Default: the Okabe–Ito
    /// palette (blue, vermillion, green, purple, orange, sky blue).
    pub body_colors: Vec<String>,
    /// Colours of traces, used in turn. Default: grey-blue, grey-red, grey-green, purple.
    pub trace_colors: Vec<String>,
    /// Colour of marks. Default `"#D55E00"`.
    pub mark_color: String,
    /// Scale bar. Default [`ScaleBar::Shown`].
    pub scale_bar: ScaleBar,
}

impl Default for Style {
    fn default() -> Self {
        let s = |v: &[&str]| v.iter().map(|c| c.to_string()).collect();
        Self {
            width_px: 800.0,
            height_px: 600.0,
            margin_px: 24.0,
            bar_width_px: 6.0,
            joint_radius_px: 4.0,
            pivot_size_px: 14.0,
            trace_width_px: 1.5,
            mark_radius_px: 6.0,
            background: "#ffffff".into(),
            ink: "#222222".into(),
            joint_fill: "#ffffff".into(),
            body_colors: s(&[
                "#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9",
            ]),
            trace_colors: s(&["#4477AA", "#AA4466", "#228833", "#7755AA"]),
            mark_color: "#D55E00".into(),
            scale_bar: ScaleBar::Shown,
        }
    }
}

impl Style {
    fn validate(&self) -> Result<()> {
        let sizes = [
            ("width_px", self.width_px),
            ("height_px", self.height_px),
            ("bar_width_px", self.bar_width_px),
            ("joint_radius_px", self.joint_radius_px),
            ("pivot_size_px", self.pivot_size_px),
            ("trace_width_px", self.trace_width_px),
            ("mark_radius_px", self.mark_radius_px),
        ];
        for (name, v) in sizes {
            positive(|| format!("draw style: {name}"), v)?;
        }
        crate::error::non_negative(|| "draw style: margin_px".into(), self.margin_px)?;
        for (name, list) in [
            ("body_colors", &self.body_colors),
            ("trace_colors", &self.trace_colors),
        ] {
            if list.is_empty() {
                return Err(Error::InvalidParameter {
                    item: format!("draw style: {name}"),
                    value: 0.0,
                    reason: "needs at least one colour",
                });
            }
        }
        Ok(())
    }
}

/// What the view holds still.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Camera {
    /// The ground: the view covers everything over all frames.
    #[default]
    Fixed,
    /// Body `body`'s horizontal position: the view moves along x with its origin (a
    /// walking machine stays in the picture, the ground and the traces scroll by).
    Follow {
        /// Body index.
        body: usize,
    },
}

/// How an animation moves between its frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Interpolation {
    /// Each frame is held for duration / frames (every shown pose is a solved one; frames
    /// are evenly spaced over the duration, the last one ends it).
    #[default]
    Discrete,
    /// Poses are blended linearly between frames (smoother; joints may part slightly
    /// between two frames). Frame k is shown at k·duration/(frames − 1).
    Linear,
}

/// How often an animation plays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Repeat {
    /// Loops for ever.
    #[default]
    Forever,
    /// Plays once and holds the last frame.
    Once,
}

/// Options of [`Drawing::animate`]. Defaults are stated per field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnimationOptions {
    /// Time to play all frames, s. Default 2. For a simulation played in real time, the
    /// simulated time span of the frames (see [`trajectory_frames`]).
    pub duration: f64,
    /// Between frames. Default [`Interpolation::Discrete`].
    pub interpolation: Interpolation,
    /// Default [`Repeat::Forever`].
    pub repeat: Repeat,
}

impl Default for AnimationOptions {
    fn default() -> Self {
        Self {
            duration: 2.0,
            interpolation: Interpolation::Discrete,
            repeat: Repeat::Forever,
        }
    }
}

/// A point traced over the frames: a coupler curve, a foot path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trace {
    /// Body index.
    pub body: usize,
    /// The point in the body's frame, m.
    pub local: Vec2,
}

/// A sketch with a style and traced points, ready to render frames.
#[derive(Debug, Clone, PartialEq)]
pub struct Drawing {
    sketch: Sketch,
    style: Style,
    traces: Vec<Trace>,
    paths: Vec<Vec<Vec2>>,
    camera: Camera,
}

impl Drawing {
    /// A drawing of `sketch` in the default [`Style`], without traces.
    pub fn new(sketch: Sketch) -> Self {
        Self {
            sketch,
            style: Style::default(),
            traces: Vec::new(),
            paths: Vec::new(),
            camera: Camera::Fixed,
        }
    }

    /// The zero-configuration drawing of a linkage: `Drawing::new(Sketch::of(linkage))`.
    pub fn of<L: Linkage + ?Sized>(linkage: &L) -> Self {
        Self::new(Sketch::of(linkage))
    }

    /// The same drawing in `style`.
    pub fn with_style(mut self, style: Style) -> Self {
        self.style = style;
        self
    }

    /// Adds a traced point: `local` (m) on body `body` (a [`BodyId`](crate::BodyId) or a
    /// plain index); its path over the frames is drawn
    /// as a polyline, closed when it ends within one step of its start (a full crank turn).
    /// The point joins the body's outline, so the body reaches it (a coupler plate, a foot).
    ///
    /// # Errors
    /// [`Error::UnknownIndex`] for a body the sketch does not have,
    /// [`Error::InvalidParameter`] for a non-finite point.
    pub fn with_trace(mut self, body: impl Into<crate::BodyId>, local: Vec2) -> Result<Self> {
        let body = body.into().index();
        if body >= self.sketch.bodies.len() {
            return Err(Error::UnknownIndex {
                kind: "body",
                index: body,
                count: self.sketch.bodies.len(),
                item: "Drawing::with_trace".into(),
            });
        }
        finite(|| format!("trace point x on body {body}"), local.x)?;
        finite(|| format!("trace point y on body {body}"), local.y)?;
        if body != 0 {
            self.sketch.bodies[body].add_outline_point(local);
        }
        self.traces.push(Trace { body, local });
        Ok(self)
    }

    /// Adds a given path: a polyline through `points` (world, m) drawn like a trace, for a
    /// path known more finely than the frames (a foot path from every simulation sample).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite point.
    pub fn with_path(mut self, points: &[Vec2]) -> Result<Self> {
        for (k, p) in points.iter().enumerate() {
            finite(|| format!("path {} point {k} x", self.paths.len()), p.x)?;
            finite(|| format!("path {} point {k} y", self.paths.len()), p.y)?;
        }
        self.paths.push(points.to_vec());
        Ok(self)
    }

    /// The same drawing seen by `camera` (default [`Camera::Fixed`]). A still of a frame
    /// with [`Camera::Follow`] frames the bodies as the animation sees them there.
    ///
    /// # Errors
    /// [`Error::UnknownIndex`] for a followed body the sketch does not have.
    pub fn with_camera(mut self, camera: Camera) -> Result<Self> {
        if let Camera::Follow { body } = camera {
            if body >= self.sketch.bodies.len() {
                return Err(Error::UnknownIndex {
                    kind: "body",
                    index: body,
                    count: self.sketch.bodies.len(),
                    item: "Drawing::with_camera".into(),
                });
            }
        }
        self.camera = camera;
        Ok(self)
    }

    /// The sketch drawn.
    pub fn sketch(&self) -> &Sketch {
        &self.sketch
    }

    /// The style used.
    pub fn style(&self) -> &Style {
        &self.style
    }

    /// A static SVG document of `frame`; the traces follow their points over `history`
    /// (none are drawn when it is empty), and the bounds hold `frame` and `history`.
    ///
    /// # Errors
    /// [`Error::UnknownIndex`] when a frame has fewer poses than the sketch has bodies;
    /// [`Error::InvalidParameter`] for a non-finite pose or mark, or a bad style.
    pub fn svg(&self, frame: &Frame, history: &[Frame]) -> Result<String> {
        svg::render(self, frame, history, None)
    }

    /// A self-contained animated SVG of `frames` (SMIL `animateTransform`, no scripts),
    /// played over `options.duration`. The first frame's picture is exactly
    /// `self.svg(&frames[0], frames)`; the traces follow their points over all frames.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for no frames, a non-positive duration, frames with
    /// different numbers of marks, and as [`Self::svg`].
    pub fn animate(&self, frames: &[Frame], options: &AnimationOptions) -> Result<String> {
        let Some(first) = frames.first() else {
            return Err(Error::InvalidParameter {
                item: "Drawing::animate: frames".into(),
                value: 0.0,
                reason: "needs at least one frame",
            });
        };
        positive(|| "animation duration (s)".into(), options.duration)?;
        if let Some((k, f)) = frames
            .iter()
            .enumerate()
            .find(|(_, f)| f.marks.len() != first.marks.len())
        {
            return Err(Error::InvalidParameter {
                item: format!("Drawing::animate: marks of frame {k}"),
                value: f.marks.len() as f64,
                reason: "every frame needs as many marks as the first",
            });
        }
        svg::render(self, first, frames, Some(options))
    }
}

/// The zero-configuration SVG of `linkage` at the solved configuration `cfg`.
///
/// # Errors
/// As [`Drawing::svg`].
///
/// # Example
/// ```
/// use linkdyn::{draw, reference, Assembly, Linkage};
/// let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0)?;
/// let svg = draw::svg(&fb, &fb.solve_new(1.0)?)?;
/// assert_eq!(svg.matches("class=\"pivot\"").count(), 2);
/// # Ok::<(), linkdyn::Error>(())
/// ```
pub fn svg<L: Linkage + ?Sized>(linkage: &L, cfg: &Configuration) -> Result<String> {
    Drawing::of(linkage).svg(&Frame::of(cfg), &[])
}
