//! The linkage drawing: well-formed SVG with the expected elements, the animation's first
//! frame equal to the static drawing, typed errors for bad input.

use linkdyn::draw::{
    self, AnimationOptions, Camera, Drawing, Frame, Interpolation, Pose, Sketch, Style,
};
use linkdyn::reference::{four_bar, slider_crank};
use linkdyn::{Assembly, Error, Linkage, Vec2};

fn count_class(doc: &roxmltree::Document, class: &str) -> usize {
    doc.descendants()
        .filter(|n| n.attribute("class") == Some(class))
        .count()
}

/// The document without its SMIL elements (all self-closing `<animate…/>`).
fn strip_animation(svg: &str) -> String {
    let mut out = String::with_capacity(svg.len());
    let mut rest = svg;
    while let Some(i) = rest.find("<animate") {
        out.push_str(&rest[..i]);
        let end = rest[i..].find("/>").expect("self-closing animate element");
        rest = &rest[i + end + 2..];
    }
    out.push_str(rest);
    out
}

#[test]
fn four_bar_drawing_parses_and_has_one_element_per_part() {
    let (fb, _) = four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).unwrap();
    let svg = draw::svg(&fb, &fb.solve_new(0.7).unwrap()).unwrap();
    let doc = roxmltree::Document::parse(&svg).expect("well-formed XML");
    assert_eq!(doc.root_element().tag_name().name(), "svg");
    // 3 moving bodies (crank, coupler, rocker), 4 revolute joints, 2 of them on the ground.
    assert_eq!(count_class(&doc, "body"), 3);
    assert_eq!(count_class(&doc, "link"), 3);
    assert_eq!(count_class(&doc, "joint"), 4);
    assert_eq!(count_class(&doc, "pivot"), 2);
    assert_eq!(count_class(&doc, "scale-bar"), 1);
    assert_eq!(count_class(&doc, "trace"), 0);
    assert_eq!(
        doc.descendants()
            .filter(|n| n.has_tag_name("animateTransform"))
            .count(),
        0
    );
}

#[test]
fn drawing_is_in_mm_with_y_up_and_fits_the_style_box() {
    let (fb, _) = four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).unwrap();
    let cfg = fb.solve_new(std::f64::consts::FRAC_PI_2).unwrap();
    let svg = draw::svg(&fb, &cfg).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let w: f64 = doc
        .root_element()
        .attribute("width")
        .unwrap()
        .parse()
        .unwrap();
    let h: f64 = doc
        .root_element()
        .attribute("height")
        .unwrap()
        .parse()
        .unwrap();
    let st = Style::default();
    assert!(w <= st.width_px && h <= st.height_px, "{w} × {h}");
    // The crank at 90° points up: its group is at the origin, turned +90°.
    let crank = doc
        .descendants()
        .find(|n| n.attribute("class") == Some("body") && n.attribute("data-body") == Some("1"))
        .unwrap();
    assert_eq!(
        crank.attribute("transform"),
        Some("translate(0 0) rotate(90)")
    );
    // The rocker's ground pivot D = (100 mm, 0) in world mm, world group flips y.
    let world = doc
        .descendants()
        .find(|n| n.attribute("class") == Some("world"))
        .unwrap();
    let m: Vec<f64> = world.attribute("transform").unwrap()["matrix(".len()..]
        .trim_end_matches(')')
        .split(' ')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(m[0] > 0.0 && (m[3] + m[0]).abs() < 1e-12, "{m:?}");
    let x_d = m[0] * 100.0 + m[4];
    assert!(x_d > 0.0 && x_d < w);
}

#[test]
fn first_animation_frame_equals_the_static_drawing() {
    let (fb, _) = four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.3).unwrap();
    let drawing = Drawing::of(&fb)
        .with_trace(2, Vec2::new(0.045, 0.02))
        .unwrap();
    let frames = draw::crank_turn(&fb, 0.3, 48).unwrap();
    let still = drawing.svg(&frames[0], &frames).unwrap();
    for interpolation in [Interpolation::Discrete, Interpolation::Linear] {
        let options = AnimationOptions {
            interpolation,
            ..Default::default()
        };
        let movie = drawing.animate(&frames, &options).unwrap();
        let doc = roxmltree::Document::parse(&movie).expect("well-formed XML");
        // translate + rotate for each of the 3 bodies' link and joint groups.
        let anims: Vec<_> = doc
            .descendants()
            .filter(|n| n.has_tag_name("animateTransform"))
            .collect();
        assert_eq!(anims.len(), 12);
        for a in &anims {
            assert_eq!(a.attribute("values").unwrap().split(';').count(), 48);
        }
        assert_ne!(movie, still);
        assert_eq!(strip_animation(&movie), still);
    }
    // The static drawing of θ₀ alone: same bodies at the same place.
    let alone = drawing
        .svg(&Frame::of(&fb.solve_new(0.3).unwrap()), &[])
        .unwrap();
    let doc = roxmltree::Document::parse(&alone).unwrap();
    let movie_doc_src = drawing
        .animate(&frames, &AnimationOptions::default())
        .unwrap();
    let movie = roxmltree::Document::parse(&movie_doc_src).unwrap();
    let transforms = |d: &roxmltree::Document| -> Vec<String> {
        d.descendants()
            .filter(|n| n.attribute("class") == Some("body"))
            .map(|n| n.attribute("transform").unwrap().to_string())
            .collect()
    };
    assert_eq!(transforms(&doc), transforms(&movie));
}

#[test]
fn trace_follows_the_coupler_point() {
    let (fb, _) = four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).unwrap();
    let local = Vec2::new(0.045, 0.02);
    let frames = draw::crank_turn(&fb, 0.0, 36).unwrap();
    let svg = Drawing::of(&fb)
        .with_trace(2, local)
        .unwrap()
        .svg(&frames[0], &frames)
        .unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    // The traced point joins the coupler's outline: a triangle through B, C and the point.
    let plate = doc
        .descendants()
        .find(|n| n.has_tag_name("polygon"))
        .unwrap();
    assert_eq!(plate.attribute("points").unwrap().split(' ').count(), 3);
    let trace = doc
        .descendants()
        .find(|n| n.attribute("class") == Some("trace"))
        .unwrap();
    let pts: Vec<(f64, f64)> = trace
        .attribute("points")
        .unwrap()
        .split(' ')
        .map(|p| {
            let (x, y) = p.split_once(',').unwrap();
            (x.parse().unwrap(), y.parse().unwrap())
        })
        .collect();
    // 36 frames of a full turn, closed back to the first point.
    assert_eq!(pts.len(), 37);
    assert_eq!(pts[36], pts[0]);
    for (k, &(x, y)) in pts.iter().take(36).enumerate() {
        let cfg = fb
            .solve_new(std::f64::consts::TAU * k as f64 / 36.0)
            .unwrap();
        let p = cfg.point(2, local).position * 1000.0;
        assert!((p.x - x).abs() <= 0.005 + 1e-9 && (p.y - y).abs() <= 0.005 + 1e-9);
    }
}

#[test]
fn slider_crank_draws_its_guide_and_block() {
    let (sc, _) = slider_crank(0.03, 0.1, 0.01, Assembly::Open, 0.0).unwrap();
    let svg = draw::svg(&sc, &sc.solve_new(1.0).unwrap()).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    assert_eq!(count_class(&doc, "ground"), 1);
    assert_eq!(count_class(&doc, "block"), 1);
    assert_eq!(count_class(&doc, "pivot"), 1);
}

#[test]
fn plates_are_the_hull_of_three_or_more_points() {
    let (fb, _) = four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).unwrap();
    let mut sketch = Sketch::of(&fb);
    sketch.bodies[2].add_outline_point(Vec2::new(0.05, 0.03));
    sketch.bodies[2].add_outline_point(Vec2::new(0.04, 0.01)); // inside the triangle
    let svg = Drawing::new(sketch)
        .svg(&Frame::of(&fb.solve_new(0.0).unwrap()), &[])
        .unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let plate = doc
        .descendants()
        .find(|n| n.has_tag_name("polygon"))
        .unwrap();
    assert_eq!(plate.attribute("points").unwrap().split(' ').count(), 3);
}

#[test]
fn bad_frames_and_options_are_typed_errors() {
    let (fb, _) = four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).unwrap();
    let d = Drawing::of(&fb);
    let short = Frame {
        poses: vec![Pose::default(); 2],
        marks: vec![],
    };
    assert!(matches!(
        d.svg(&short, &[]),
        Err(Error::UnknownIndex {
            index: 2,
            count: 4,
            ..
        })
    ));
    let mut nan = Frame::of(&fb.solve_new(0.0).unwrap());
    nan.poses[3].angle = f64::NAN;
    assert!(matches!(
        d.svg(&nan, &[]),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        d.animate(&[], &AnimationOptions::default()),
        Err(Error::InvalidParameter { .. })
    ));
    let ok = Frame::of(&fb.solve_new(0.0).unwrap());
    let bad = AnimationOptions {
        duration: 0.0,
        ..Default::default()
    };
    assert!(matches!(
        d.animate(std::slice::from_ref(&ok), &bad),
        Err(Error::InvalidParameter { .. })
    ));
    let marked = ok.clone().with_marks(vec![Vec2::zeros()]);
    assert!(matches!(
        d.animate(&[marked, ok.clone()], &AnimationOptions::default()),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        Drawing::of(&fb).with_trace(9, Vec2::zeros()),
        Err(Error::UnknownIndex { index: 9, .. })
    ));
    let style = Style {
        bar_width_px: -1.0,
        ..Default::default()
    };
    assert!(matches!(
        Drawing::of(&fb).with_style(style).svg(&ok, &[]),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        draw::crank_turn(&fb, 0.0, 0),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        draw::trajectory_frames(&fb, &[(0.0, 0.0), (f64::NAN, 1.0)], 4),
        Err(Error::InvalidParameter { .. })
    ));
}

#[test]
fn trajectory_frames_play_in_real_time() {
    let (fb, _) = four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).unwrap();
    // θ = 2t over 1 s, sampled unevenly; 10 frames at t = 0, 0.1, …, 0.9.
    let samples: Vec<(f64, f64)> = [0.0, 0.05, 0.3, 0.31, 0.8, 1.0]
        .iter()
        .map(|&t| (t, 2.0 * t))
        .collect();
    let frames = draw::trajectory_frames(&fb, &samples, 10).unwrap();
    assert_eq!(frames.len(), 10);
    for (k, f) in frames.iter().enumerate() {
        let want = 2.0 * (k as f64 * 0.1);
        assert!(
            (f.poses[1].angle - want).abs() < 1e-9,
            "frame {k}: {}",
            f.poses[1].angle
        );
    }
}

#[test]
fn following_camera_moves_the_world_and_keeps_the_first_frame() {
    let (fb, _) = four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0).unwrap();
    let drawing = Drawing::of(&fb)
        .with_trace(2, Vec2::new(0.045, 0.02))
        .unwrap()
        .with_camera(Camera::Follow { body: 2 })
        .unwrap();
    let frames = draw::crank_turn(&fb, 0.0, 24).unwrap();
    let still = drawing.svg(&frames[0], &frames).unwrap();
    let movie = drawing
        .animate(&frames, &AnimationOptions::default())
        .unwrap();
    assert_eq!(strip_animation(&movie), still);
    let doc = roxmltree::Document::parse(&movie).unwrap();
    let world = doc
        .descendants()
        .find(|n| n.attribute("class") == Some("world"))
        .unwrap();
    let pan = world
        .children()
        .find(|n| n.has_tag_name("animateTransform"))
        .expect("the world group pans");
    assert_eq!(pan.attribute("additive"), Some("sum"));
    let values: Vec<&str> = pan.attribute("values").unwrap().split(';').collect();
    assert_eq!(values.len(), 24);
    assert_eq!(values[0], "0 0");
    // Frame 6 (90° of crank): the world moves back by the coupler origin's advance.
    let dx = frames[6].poses[2].origin.x - frames[0].poses[2].origin.x;
    let want = format!("{:.2}", -dx * 1000.0);
    assert_eq!(
        values[6].split(' ').next().unwrap().parse::<f64>().unwrap(),
        want.parse::<f64>().unwrap()
    );
    assert!(matches!(
        Drawing::of(&fb).with_camera(Camera::Follow { body: 4 }),
        Err(Error::UnknownIndex { index: 4, .. })
    ));
}

#[test]
fn linkage_without_joints_still_gives_a_valid_document() {
    // A linkage that shows no joints: nothing to draw, but no error and no NaN.
    let fb = Hidden(linkdyn::FourBar::new(0.10, 0.03, 0.09, 0.07, Assembly::Open).unwrap());
    let svg = draw::svg(&fb, &fb.solve_new(0.4).unwrap()).unwrap();
    let doc = roxmltree::Document::parse(&svg).expect("well-formed XML");
    assert_eq!(count_class(&doc, "body"), 0);
    assert!(!svg.contains("NaN") && !svg.contains("inf"));
}

/// A linkage that shows no joints (as a user's own closed form might not).
struct Hidden(linkdyn::FourBar);

impl linkdyn::Linkage for Hidden {
    fn body_count(&self) -> usize {
        self.0.body_count()
    }
    fn body_name(&self, index: usize) -> &str {
        self.0.body_name(index)
    }
    fn coordinate_count(&self) -> usize {
        self.0.coordinate_count()
    }
    fn solve(&self, theta: f64, config: &mut linkdyn::Configuration) -> linkdyn::Result<()> {
        self.0.solve(theta, config)
    }
}
