//! The SVG writer behind [`Drawing::svg`] and [`Drawing::animate`].

use super::sketch::{convex_hull, GroundLine};
use super::{AnimationOptions, Camera, Drawing, Frame, Interpolation, Pose, Repeat, ScaleBar};
use crate::error::{finite, Error};
use crate::math::Vec2;
use crate::Result;
use std::fmt::Write as _;

/// World units of the document: mm per m.
const MM: f64 = 1000.0;
/// Room below the content for the scale bar, px.
const SCALE_BAR_BAND_PX: f64 = 28.0;
const FONT_PX: f64 = 12.0;

/// `x` rounded to `digits` decimals, without trailing zeros and without "-0".
fn num(x: f64, digits: usize) -> String {
    let mut s = format!("{x:.digits$}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}

/// A length or coordinate in mm (0.01 mm).
fn mm(x_m: f64) -> String {
    num(x_m * MM, 2)
}

fn pt(p: Vec2) -> String {
    format!("{},{}", mm(p.x), mm(p.y))
}

/// An angle in degrees (0.001°, about 0.002 mm at 100 mm).
fn deg(a_rad: f64) -> String {
    num(a_rad.to_degrees(), 3)
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[derive(Debug, Clone, Copy)]
struct Bounds {
    lo: Vec2,
    hi: Vec2,
}

impl Bounds {
    fn empty() -> Self {
        Self {
            lo: Vec2::repeat(f64::INFINITY),
            hi: Vec2::repeat(f64::NEG_INFINITY),
        }
    }
    fn add(&mut self, p: Vec2) {
        self.lo = self.lo.inf(&p);
        self.hi = self.hi.sup(&p);
    }
    fn is_empty(&self) -> bool {
        !(self.lo.x <= self.hi.x && self.lo.y <= self.hi.y)
    }
}

/// The pieces of a document that do not depend on the frame: scale and sizes.
struct Layout {
    /// px per m.
    scale: f64,
    width_px: f64,
    height_px: f64,
    /// World (m) → px: x_px = scale·x + tx, y_px = −scale·y + ty.
    tx: f64,
    ty: f64,
    bounds: Bounds,
}

impl Layout {
    /// A length of `px` screen pixels in document world units (mm).
    fn px(&self, px: f64) -> f64 {
        px / self.scale
    }
}

fn check_frame(d: &Drawing, f: &Frame, k: usize) -> Result<()> {
    let n = d.sketch.bodies.len();
    if f.poses.len() < n {
        return Err(Error::UnknownIndex {
            kind: "body",
            index: f.poses.len(),
            count: n,
            item: format!("draw frame {k} (a pose for every body of the sketch)"),
        });
    }
    for (i, p) in f.poses.iter().enumerate().take(n) {
        finite(|| format!("draw frame {k}: body {i} origin x"), p.origin.x)?;
        finite(|| format!("draw frame {k}: body {i} origin y"), p.origin.y)?;
        finite(|| format!("draw frame {k}: body {i} angle"), p.angle)?;
    }
    for (i, m) in f.marks.iter().enumerate() {
        finite(|| format!("draw frame {k}: mark {i} x"), m.x)?;
        finite(|| format!("draw frame {k}: mark {i} y"), m.y)?;
    }
    Ok(())
}

/// How far the camera has moved (m, world) at frame `f` since frame `first`.
fn camera_offset(d: &Drawing, first: &Frame, f: &Frame) -> Vec2 {
    match d.camera {
        Camera::Fixed => Vec2::zeros(),
        Camera::Follow { body } => {
            Vec2::new(f.poses[body].origin.x - first.poses[body].origin.x, 0.0)
        }
    }
}

/// The box (m) the moving content covers as the camera sees it, over `frames`; with a
/// fixed camera also the pivots (a following camera lets the ground scroll by).
fn content_bounds(d: &Drawing, frames: &[&Frame]) -> Bounds {
    let mut b = Bounds::empty();
    for f in frames {
        let shift = camera_offset(d, frames[0], f);
        let mut add = |p: Vec2| b.add(p - shift);
        for (shape, pose) in d.sketch.bodies.iter().zip(&f.poses).skip(1) {
            for &p in shape
                .outline
                .iter()
                .chain(&shape.joints)
                .chain(&shape.blocks)
                .chain(shape.polygons.iter().flatten())
            {
                add(pose.world(p));
            }
            for disc in &shape.discs {
                let c = pose.world(disc.centre);
                add(c - Vec2::repeat(disc.radius));
                add(c + Vec2::repeat(disc.radius));
            }
        }
        for &m in &f.marks {
            add(m);
        }
        for t in &d.traces {
            add(f.poses[t.body].world(t.local));
        }
    }
    if d.camera == Camera::Fixed {
        for p in d
            .sketch
            .pivots
            .iter()
            .map(|p| &p.at)
            .chain(d.paths.iter().flatten())
        {
            b.add(*p);
        }
    }
    if b.is_empty() {
        b.add(Vec2::zeros());
    }
    // A flat or point-sized picture still gets an extent on both axes.
    let span = (b.hi - b.lo).max().max(1e-3);
    let short = (Vec2::repeat(0.05 * span) - (b.hi - b.lo)).sup(&Vec2::zeros()) * 0.5;
    b.lo -= short;
    b.hi += short;
    b
}

fn layout(d: &Drawing, frames: &[&Frame]) -> Layout {
    let st = &d.style;
    let bounds = content_bounds(d, frames);
    // Room for strokes, joints, marks and pivot triangles around the world box.
    let pad = st.margin_px
        + st.pivot_size_px
            .max(st.mark_radius_px)
            .max(st.joint_radius_px)
            .max(0.5 * st.bar_width_px);
    let band = match st.scale_bar {
        ScaleBar::Shown => SCALE_BAR_BAND_PX,
        ScaleBar::Hidden => 0.0,
    };
    let size = bounds.hi - bounds.lo;
    let avail_w = (st.width_px - 2.0 * pad).max(1.0);
    let avail_h = (st.height_px - 2.0 * pad - band).max(1.0);
    let scale = (avail_w / size.x.max(1e-9)).min(avail_h / size.y.max(1e-9));
    let width_px = (size.x * scale + 2.0 * pad).ceil();
    let height_px = (size.y * scale + 2.0 * pad + band).ceil();
    Layout {
        scale,
        width_px,
        height_px,
        tx: pad - scale * bounds.lo.x,
        ty: pad + scale * bounds.hi.y,
        bounds,
    }
}

/// The part of `line` inside the box `b` grown by `grow` (m), or `None`.
fn clip_line(line: &GroundLine, b: &Bounds, grow: f64) -> Option<(Vec2, Vec2)> {
    let (lo, hi) = (b.lo - Vec2::repeat(grow), b.hi + Vec2::repeat(grow));
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..2 {
        let (p, d) = (line.point[k], line.direction[k]);
        if d.abs() < 1e-12 {
            if p < lo[k] || p > hi[k] {
                return None;
            }
        } else {
            let (a, c) = ((lo[k] - p) / d, (hi[k] - p) / d);
            t0 = t0.max(a.min(c));
            t1 = t1.min(a.max(c));
        }
    }
    (t0 < t1).then(|| {
        (
            line.point + line.direction * t0,
            line.point + line.direction * t1,
        )
    })
}

/// Discrete or linear SMIL timing attributes shared by every animated element.
fn timing(o: &AnimationOptions) -> String {
    let mode = match o.interpolation {
        Interpolation::Discrete => "discrete",
        Interpolation::Linear => "linear",
    };
    let repeat = match o.repeat {
        Repeat::Forever => "repeatCount=\"indefinite\"",
        Repeat::Once => "fill=\"freeze\"",
    };
    format!(
        "dur=\"{}s\" calcMode=\"{mode}\" {repeat}",
        num(o.duration, 6)
    )
}

/// Translate and rotate values (`;`-separated) of body `i` over the frames, angles
/// unwrapped so a linear blend never spins the long way round; `None` when the body's
/// pose never changes.
fn body_values(frames: &[&Frame], i: usize) -> Option<(String, String)> {
    let mut tr: Vec<String> = Vec::with_capacity(frames.len());
    let mut rot: Vec<String> = Vec::with_capacity(frames.len());
    let mut angle = frames[0].poses[i].angle;
    let mut prev = angle;
    for (k, f) in frames.iter().enumerate() {
        let p = f.poses[i];
        if k > 0 {
            let step = p.angle - prev;
            angle += (step + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            prev = p.angle;
        }
        tr.push(format!("{} {}", mm(p.origin.x), mm(p.origin.y)));
        rot.push(deg(angle));
    }
    let still = tr.iter().all(|t| *t == tr[0]) && rot.iter().all(|r| *r == rot[0]);
    (!still).then(|| (tr.join(";"), rot.join(";")))
}

fn pose_transform(p: &Pose) -> String {
    format!(
        "translate({} {}) rotate({})",
        mm(p.origin.x),
        mm(p.origin.y),
        deg(p.angle)
    )
}

/// Opens a body group at the first frame's pose, with its animation (a translate, then a
/// rotate added to it) when there is one and the body moves.
fn open_body_group(out: &mut String, class: &str, i: usize, frames: &[&Frame], anim: Option<&str>) {
    let _ = write!(
        out,
        "<g class=\"{class}\" data-body=\"{i}\" transform=\"{}\">",
        pose_transform(&frames[0].poses[i])
    );
    if let (Some(timing), Some((tr, rot))) = (anim, body_values(frames, i)) {
        let _ = write!(
            out,
            "<animateTransform attributeName=\"transform\" type=\"translate\" values=\"{tr}\" {timing}/><animateTransform attributeName=\"transform\" type=\"rotate\" additive=\"sum\" values=\"{rot}\" {timing}/>"
        );
    }
}

pub(super) fn render(
    d: &Drawing,
    first: &Frame,
    history: &[Frame],
    anim: Option<&AnimationOptions>,
) -> Result<String> {
    d.style.validate()?;
    check_frame(d, first, 0)?;
    for (k, f) in history.iter().enumerate() {
        check_frame(d, f, k)?;
    }
    let st = &d.style;
    let mut all: Vec<&Frame> = Vec::with_capacity(history.len() + 1);
    all.push(first);
    all.extend(history.iter());
    // The frames that move: the history for an animation, the one frame otherwise.
    let moving: Vec<&Frame> = if anim.is_some() {
        history.iter().collect()
    } else {
        vec![first]
    };
    let lay = layout(d, &all);
    let timing = anim.map(timing);
    let timing = timing.as_deref();
    let ink = xml_escape(&st.ink);
    let mut out = String::with_capacity(16 * 1024);
    let _ = write!(
        out,
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n",
        w = num(lay.width_px, 0),
        h = num(lay.height_px, 0)
    );
    let _ = writeln!(
        out,
        "<rect class=\"background\" width=\"100%\" height=\"100%\" fill=\"{}\"/>",
        xml_escape(&st.background)
    );
    // World group: mm, y up.
    let s = lay.scale / MM;
    let _ = writeln!(
        out,
        "<g class=\"world\" transform=\"matrix({} 0 0 {} {} {})\" stroke-linecap=\"round\" stroke-linejoin=\"round\">",
        num(s, 6),
        num(-s, 6),
        num(lay.tx, 3),
        num(lay.ty, 3)
    );
    // The camera's path: the world box it sweeps, and its animation.
    let offsets: Vec<Vec2> = moving.iter().map(|f| camera_offset(d, first, f)).collect();
    let mut travelled = lay.bounds;
    for c in all.iter().map(|f| camera_offset(d, first, f)) {
        travelled.add(lay.bounds.lo + c);
        travelled.add(lay.bounds.hi + c);
    }
    if let Some(timing) = timing {
        if offsets.iter().any(|c| c.x != 0.0) {
            let values: Vec<String> = offsets.iter().map(|c| format!("{} 0", mm(-c.x))).collect();
            let _ = write!(
                out,
                "<animateTransform attributeName=\"transform\" type=\"translate\" additive=\"sum\" values=\"{}\" {timing}/>",
                values.join(";")
            );
        }
    }
    let px = |v: f64| num(lay.px(v) * MM, 3);
    let world_px = |v: f64| lay.px(v); // m

    // Ground lines, hatched on their right.
    for g in &d.sketch.ground_lines {
        if let Some((a, b)) = clip_line(g, &travelled, world_px(st.margin_px + st.pivot_size_px)) {
            let n = Vec2::new(g.direction.y, -g.direction.x);
            let step = world_px(10.0);
            let h = world_px(7.0);
            let len = (b - a).norm();
            let mut path = format!("M{}L{}", pt(a), pt(b));
            let mut s_along = 0.0;
            while s_along <= len {
                let q = a + g.direction * s_along;
                let _ = write!(path, "M{}L{}", pt(q), pt(q + (n - g.direction) * h));
                s_along += step;
            }
            let _ = writeln!(
                out,
                "<path class=\"ground\" d=\"{path}\" fill=\"none\" stroke=\"{ink}\" stroke-width=\"{}\"/>",
                px(1.2)
            );
        }
    }
    // Ground pivots: triangle, base line, hatch.
    for p in &d.sketch.pivots {
        let h = world_px(st.pivot_size_px);
        let w = 0.6 * h;
        let (apex, l, r) = (p.at, p.at + Vec2::new(-w, -h), p.at + Vec2::new(w, -h));
        let mut path = format!(
            "M{}L{}L{}Z M{}L{}",
            pt(apex),
            pt(l),
            pt(r),
            pt(l - Vec2::new(0.4 * w, 0.0)),
            pt(r + Vec2::new(0.4 * w, 0.0))
        );
        let hatch = 0.35 * h;
        for k in 0..5 {
            let x0 = l.x - 0.2 * w + k as f64 * (2.6 * w / 4.0);
            let q = Vec2::new(x0, l.y);
            let _ = write!(path, "M{}L{}", pt(q), pt(q + Vec2::new(-hatch, -hatch)));
        }
        let _ = writeln!(
            out,
            "<path class=\"pivot\" d=\"{path}\" fill=\"{}\" stroke=\"{ink}\" stroke-width=\"{}\"/>",
            xml_escape(&st.joint_fill),
            px(1.2)
        );
    }
    // Traces over the history, then the given paths.
    let traced = d.traces.iter().filter(|_| history.len() > 1).map(|t| {
        let path: Vec<Vec2> = history
            .iter()
            .map(|f| f.poses[t.body].world(t.local))
            .collect();
        (format!(" data-body=\"{}\"", t.body), path)
    });
    let given = d.paths.iter().map(|p| (String::new(), p.clone()));
    for (k, (attr, path)) in traced.chain(given).enumerate() {
        let color = xml_escape(&st.trace_colors[k % st.trace_colors.len()]);
        let _ = writeln!(
            out,
            "<polyline class=\"trace\"{attr} points=\"{}\" fill=\"none\" stroke=\"{color}\" stroke-width=\"{}\"/>",
            polyline_points(&path),
            px(st.trace_width_px)
        );
    }
    // Links of every moving body.
    for (i, shape) in d.sketch.bodies.iter().enumerate().skip(1) {
        let link = link_outline(&shape.outline);
        if link.is_none()
            && shape.discs.is_empty()
            && shape.blocks.is_empty()
            && shape.polygons.is_empty()
        {
            continue;
        }
        let color = xml_escape(&st.body_colors[(i - 1) % st.body_colors.len()]);
        open_body_group(&mut out, "body", i, &moving, timing);
        for poly in shape.polygons.iter().filter(|p| p.len() >= 2) {
            let pts: Vec<String> = poly.iter().map(|&p| pt(p)).collect();
            let _ = write!(
                out,
                "<polygon class=\"shape\" points=\"{}\" fill=\"{color}\" fill-opacity=\"0.2\" stroke=\"{color}\" stroke-width=\"{}\"/>",
                pts.join(" "),
                px(0.5 * st.bar_width_px)
            );
        }
        for disc in &shape.discs {
            let _ = write!(
                out,
                "<circle class=\"disc\" cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{color}\" fill-opacity=\"0.15\" stroke=\"{color}\" stroke-width=\"{}\"/><path class=\"spoke\" d=\"M{}L{}\" stroke=\"{color}\" stroke-width=\"{}\"/>",
                mm(disc.centre.x),
                mm(disc.centre.y),
                mm(disc.radius),
                px(0.5 * st.bar_width_px),
                pt(disc.centre),
                pt(disc.centre + Vec2::new(disc.radius, 0.0)),
                px(0.5 * st.bar_width_px)
            );
        }
        match link {
            Some(Link::Bar(a, b)) => {
                let _ = write!(
                    out,
                    "<line class=\"link\" x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{color}\" stroke-width=\"{}\"/>",
                    mm(a.x),
                    mm(a.y),
                    mm(b.x),
                    mm(b.y),
                    px(st.bar_width_px)
                );
            }
            Some(Link::Plate(poly)) => {
                let pts: Vec<String> = poly.iter().map(|&p| pt(p)).collect();
                let _ = write!(
                    out,
                    "<polygon class=\"link\" points=\"{}\" fill=\"{color}\" fill-opacity=\"0.35\" stroke=\"{color}\" stroke-width=\"{}\"/>",
                    pts.join(" "),
                    px(st.bar_width_px)
                );
            }
            None => {}
        }
        for &b in &shape.blocks {
            let h = world_px(2.5 * st.bar_width_px);
            let _ = write!(
                out,
                "<rect class=\"block\" x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{color}\" fill-opacity=\"0.5\" stroke=\"{color}\" stroke-width=\"{}\"/>",
                mm(b.x - h),
                mm(b.y - 0.6 * h),
                mm(2.0 * h),
                mm(1.2 * h),
                px(0.5 * st.bar_width_px)
            );
        }
        out.push_str("</g>\n");
    }
    // Joint circles above every link.
    for (i, shape) in d.sketch.bodies.iter().enumerate().skip(1) {
        if shape.joints.is_empty() {
            continue;
        }
        open_body_group(&mut out, "joints", i, &moving, timing);
        for &j in &shape.joints {
            let _ = write!(
                out,
                "<circle class=\"joint\" cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{}\" stroke=\"{ink}\" stroke-width=\"{}\"/>",
                mm(j.x),
                mm(j.y),
                px(st.joint_radius_px),
                xml_escape(&st.joint_fill),
                px(1.5)
            );
        }
        out.push_str("</g>\n");
    }
    // Marks.
    for (k, &m) in first.marks.iter().enumerate() {
        let _ = write!(
            out,
            "<g class=\"mark\" transform=\"translate({} {})\">",
            mm(m.x),
            mm(m.y)
        );
        if let Some(timing) = timing {
            let values: Vec<String> = moving
                .iter()
                .map(|f| format!("{} {}", mm(f.marks[k].x), mm(f.marks[k].y)))
                .collect();
            if values.iter().any(|v| *v != values[0]) {
                let _ = write!(
                    out,
                    "<animateTransform attributeName=\"transform\" type=\"translate\" values=\"{}\" {timing}/>",
                    values.join(";")
                );
            }
        }
        let _ = writeln!(
            out,
            "<circle r=\"{}\" fill=\"{}\" fill-opacity=\"0.8\" stroke=\"{ink}\" stroke-width=\"{}\"/></g>",
            px(st.mark_radius_px),
            xml_escape(&st.mark_color),
            px(1.0)
        );
    }
    out.push_str("</g>\n");
    if st.scale_bar == ScaleBar::Shown {
        scale_bar(&mut out, &lay, &ink);
    }
    out.push_str("</svg>\n");
    Ok(out)
}

/// The points of a trace polyline (mm, repeated points once), closed when it ends within
/// one step of its start (a full crank turn).
fn polyline_points(path: &[Vec2]) -> String {
    let longest_step = path
        .windows(2)
        .map(|w| (w[1] - w[0]).norm())
        .fold(0.0, f64::max);
    let closes = path.len() > 2
        && longest_step > 0.0
        && (path[path.len() - 1] - path[0]).norm() <= 1.5 * longest_step;
    let mut pts = String::new();
    let mut last = String::new();
    for &q in path.iter().chain(path.first().filter(|_| closes)) {
        let p = pt(q);
        if p != last {
            if !pts.is_empty() {
                pts.push(' ');
            }
            pts.push_str(&p);
            last = p;
        }
    }
    pts
}

enum Link {
    Bar(Vec2, Vec2),
    Plate(Vec<Vec2>),
}

fn link_outline(points: &[Vec2]) -> Option<Link> {
    let hull = convex_hull(points);
    match hull.len() {
        0 | 1 => None,
        2 => Some(Link::Bar(hull[0], hull[1])),
        _ => Some(Link::Plate(hull)),
    }
}

/// A 1-2-5 length (mm) near a fifth of the drawn width, with its label.
fn scale_bar(out: &mut String, lay: &Layout, ink: &str) {
    let width_mm = (lay.bounds.hi.x - lay.bounds.lo.x) * MM;
    let target = (0.2 * width_mm).max(1e-3);
    let decade = 10f64.powf(target.log10().floor());
    let length_mm = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|k| k * decade)
        .filter(|l| *l <= target * 1.0001)
        .fold(decade, f64::max);
    let len_px = length_mm / MM * lay.scale;
    let x0 = lay.tx + lay.scale * lay.bounds.lo.x;
    let y0 = lay.height_px - 0.5 * SCALE_BAR_BAND_PX;
    let label = if length_mm >= 1.0 {
        num(length_mm, 0)
    } else {
        num(length_mm, 3)
    };
    let _ = writeln!(
        out,
        "<g class=\"scale-bar\" stroke=\"{ink}\" stroke-width=\"1.5\"><path d=\"M{a},{t}V{y}H{b}V{t}\" fill=\"none\"/><text x=\"{tx}\" y=\"{ty}\" font-family=\"sans-serif\" font-size=\"{FONT_PX}\" fill=\"{ink}\" stroke=\"none\">{label} mm</text></g>",
        a = num(x0, 2),
        b = num(x0 + len_px, 2),
        y = num(y0, 2),
        t = num(y0 - 5.0, 2),
        tx = num(x0 + len_px + 6.0, 2),
        ty = num(y0 + 4.0, 2),
    );
}
