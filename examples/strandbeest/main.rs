//! A Strandbeest cart: Theo Jansen's legs, with his published dimensions (the "holy
//! numbers"), on one crank, and a wheel on the frame; the kinematics of one crank turn and
//! the dynamics on the walking layer, from the public API only.
//!
//! `cargo run --release --example strandbeest` prints the foot path's flat stroke and lift,
//! the support sequence (which foot carries the cart with the wheel), the advance per
//! crank turn, the frame's bob and pitch, and the static critical downhill slope with the
//! mass at a point of the frame (legs massless); then, with assumed masses (`cart.rs`),
//! the gravity moment over the support cycle (the critical slope, the torque that starts
//! the cart), the steady level walk under a constant crank torque as a periodic orbit
//! (over one support and over one turn), the walk from rest, and the steady walk down a
//! slope without drive (`dynamics.rs`). It writes into `target/strandbeest/`:
//! `foot_path.csv` (one leg's foot in the frame over a turn), `gait.csv` (support foot,
//! pitch, crank-axis height and position over a turn), `legs.svg` (the legs animated in
//! the frame, the three foot paths traced), `walk.svg` (the kinematic walk of one turn on
//! level ground, the support foot marked) and `walk_dynamic.svg` (the walk from rest under
//! the drive, 8 s in real time).
//!
//! The cart: three legs on one crank with crank pins 120° apart (a three-throw
//! crankshaft, as Strandbeests are commonly built; docs/walkers.md argues it), all on the
//! same side of the crank (hip pivots D a = 38 cm ahead of and l = 7.8 cm below the crank
//! axis), and a wheel behind. The frame rests on the wheel and one foot, the support rule
//! of the wooden horse (DESIGN §3): the support foot is the one whose line tangent to the
//! wheel from below has every other foot above it. The kinematic walk here uses that rule
//! with the frame as the ground body; the dynamic walk is the walking layer's, on the
//! cart as a `Walker` (`cart::CartWalker`: a floating frame standing on one foot and the
//! wheel), whose touch-downs happen where that rule changes the support.

mod cart;
mod dynamics;
mod slope;

use cart::{support, tangent_angle, Cart, PHASES, WHEEL_AXLE, WHEEL_RADIUS};
use linkdyn::draw::{AnimationOptions, BodyShape, Camera, Disc, Drawing, Frame, GroundLine, Pose};
use linkdyn::walking::jansen::JansenLetters;
use linkdyn::{rotate, Configuration, Linkage, Vec2};
use std::f64::consts::TAU;
use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

/// Samples per crank turn.
const SAMPLES: usize = 3600;
/// Tolerances (m) above the lowest foot height that count as the flat part of the path.
const FLAT_TOLERANCES: [f64; 3] = [0.005, 0.01, 0.02];

/// One sample of the kinematic walk: crank turn τ = −θ (rad), support foot, and the
/// frame's pose in the world (origin = crank axis, m; pitch, rad).
struct GaitSample {
    turn: f64,
    support: usize,
    origin: Vec2,
    pitch: f64,
    feet: Vec<Vec2>,
}

/// The samples of one crank turn (τ = 0 … 2π) and the support changes (τ, new foot).
struct Walk {
    samples: Vec<GaitSample>,
    switches: Vec<(f64, usize)>,
}

/// The cart walking one crank turn forward (θ decreasing) on level ground, the first
/// support foot at the world origin. A support change is located by bisection on the two
/// feet's tangent angles to 1e-12 rad of crank turn.
fn walk(cart: &Cart) -> linkdyn::Result<Walk> {
    let mut cfg = cart.linkage.configuration();
    let mut pose_at = |turn: f64| -> linkdyn::Result<Vec<Vec2>> {
        cart.linkage.solve(-turn, &mut cfg)?;
        Ok(cart.feet(&cfg))
    };
    let mut feet = pose_at(0.0)?;
    let mut s = support(&feet);
    let mut planted = Vec2::zeros();
    let mut samples = Vec::new();
    let mut switches = Vec::new();
    for k in 0..=SAMPLES {
        let turn = TAU * k as f64 / SAMPLES as f64;
        let next = pose_at(turn)?;
        let s_next = support(&next);
        if s_next != s {
            let gap = |f: &[Vec2]| tangent_angle(f[s]) - tangent_angle(f[s_next]);
            let (mut lo, mut hi) = (TAU * (k as f64 - 1.0) / SAMPLES as f64, turn);
            while hi - lo > 1e-12 {
                let mid = 0.5 * (lo + hi);
                if gap(&pose_at(mid)?) < 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let at = pose_at(hi)?;
            let pitch = -tangent_angle(at[s]);
            let origin = planted - rotate(pitch, at[s]);
            planted = origin + rotate(pitch, at[s_next]);
            switches.push((hi, s_next));
            s = s_next;
        }
        feet = next;
        let pitch = -tangent_angle(feet[s]);
        samples.push(GaitSample {
            turn,
            support: s,
            origin: planted - rotate(pitch, feet[s]),
            pitch,
            feet: feet.clone(),
        });
    }
    Ok(Walk { samples, switches })
}

/// The flat part of one foot's path over a turn (frame coordinates): the crank-turn
/// fraction and the horizontal extent (m) where the foot is within `tol` of its lowest.
fn flat_part(path: &[Vec2], tol: f64) -> (f64, f64) {
    let low = path.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
    let flat: Vec<f64> = path
        .iter()
        .filter(|p| p.y <= low + tol)
        .map(|p| p.x)
        .collect();
    let (x0, x1) = flat
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    (flat.len() as f64 / path.len() as f64, x1 - x0)
}

/// Drawing of the cart: the legs' sketch plus the frame (a plate through the crank axis,
/// the hip pivot `hip` and the wheel axle) and the wheel, as two extra bodies; the feet
/// traced; with `ground`, the ground line y = 0 and the camera following the frame.
fn drawing(cart: &Cart, hip: Vec2, ground: bool) -> linkdyn::Result<Drawing> {
    let mut sketch = linkdyn::draw::Sketch::of(&cart.linkage);
    sketch.pivots.clear();
    let mut frame = BodyShape::default();
    for p in [Vec2::zeros(), hip, WHEEL_AXLE] {
        frame.add_joint(p);
    }
    let mut wheel = BodyShape::default();
    wheel.discs.push(Disc {
        centre: Vec2::zeros(),
        radius: WHEEL_RADIUS,
    });
    sketch.bodies.push(frame);
    sketch.bodies.push(wheel);
    let mut d = Drawing::new(sketch.clone());
    if ground {
        sketch.ground_lines.push(GroundLine {
            point: Vec2::zeros(),
            direction: Vec2::new(1.0, 0.0),
        });
        let frame_body = cart.linkage.body_count();
        d = Drawing::new(sketch).with_camera(Camera::Follow { body: frame_body })?;
    }
    for leg in &cart.legs {
        d = d.with_trace(leg.foot.body.index(), leg.foot.local)?;
    }
    Ok(d)
}

/// The poses of every body (the legs', then frame and wheel) with the frame at `origin`
/// turned by `pitch`, and the wheel turned by `wheel_angle` (rad).
fn poses(cfg: &Configuration, origin: Vec2, pitch: f64, wheel_angle: f64) -> Vec<Pose> {
    let mut poses: Vec<Pose> = Frame::of(cfg)
        .poses
        .iter()
        .map(|p| Pose {
            origin: origin + rotate(pitch, p.origin),
            angle: p.angle + pitch,
        })
        .collect();
    poses.push(Pose {
        origin,
        angle: pitch,
    });
    poses.push(Pose {
        origin: origin + rotate(pitch, WHEEL_AXLE),
        angle: wheel_angle,
    });
    poses
}

/// The critical downhill slope (rad) with the cart's whole mass at `point` of the frame
/// (legs massless): on a slope γ the geometry relative to the ground line is the level
/// one and gravity turns by γ (DESIGN §3), so gravity's moment about the crank drives the
/// cart forward wherever tan γ > dy/dx along the point's path, and the smallest γ that
/// does so at every crank angle of the support cycle is γ_c = max atan(dy/dx). Sample
/// intervals that hold a support change are left out (the path has a kink there).
fn critical_slope(samples: &[GaitSample], point: Vec2) -> f64 {
    let at = |s: &GaitSample| s.origin + rotate(s.pitch, point);
    samples
        .windows(2)
        .filter(|w| w[0].support == w[1].support)
        .map(|w| {
            let d = at(&w[1]) - at(&w[0]);
            d.y.atan2(d.x)
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

/// (min, max) of some values.
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    })
}

/// Prints the figures of one foot's path (frame) and of the walk (world).
fn print_figures(walk: &Walk) -> Result<(), std::fmt::Error> {
    let (samples, cm) = (&walk.samples, 100.0);
    let path: Vec<Vec2> = samples[..SAMPLES].iter().map(|s| s.feet[0]).collect();
    let (ylo, yhi) = range(path.iter().map(|p| p.y));
    println!(
        "foot path (frame): lowest {:.2} cm below the crank axis, lift (step height) {:.2} cm",
        -ylo * cm,
        (yhi - ylo) * cm
    );
    for tol in FLAT_TOLERANCES {
        let (fraction, stroke) = flat_part(&path, tol);
        println!(
            "  flat part within {:.1} cm of the lowest: {:.1}% of the turn ({:.0}°), stroke {:.2} cm",
            tol * cm,
            100.0 * fraction,
            360.0 * fraction,
            stroke * cm
        );
    }
    let mut seq = String::new();
    for (turn, s) in &walk.switches {
        write!(seq, " → leg {} at {:.2}°", s + 1, turn.to_degrees())?;
    }
    println!(
        "support sequence over one crank turn (turn = −θ): leg {} at 0°{seq}",
        samples[0].support + 1
    );
    let advance = samples[SAMPLES].origin.x - samples[0].origin.x;
    let (hlo, hhi) = range(samples.iter().map(|s| s.origin.y));
    let (plo, phi) = range(samples.iter().map(|s| s.pitch.to_degrees()));
    let (_, clearance) = range(
        samples
            .iter()
            .flat_map(|s| s.feet.iter().map(|f| (s.origin + rotate(s.pitch, *f)).y)),
    );
    println!(
        "advance per crank turn {:.2} cm; crank-axis height {:.2}–{:.2} cm; pitch {:+.3}° to {:+.3}°; highest foot {:.2} cm above the ground",
        advance * cm, hlo * cm, hhi * cm, plo, phi, clearance * cm
    );
    let (vlo, vhi) = range(
        samples
            .windows(2)
            .map(|w| (w[1].origin.x - w[0].origin.x) / (w[1].turn - w[0].turn)),
    );
    println!(
        "carriage advance per radian of crank turn (v/ω) {:.2}–{:.2} cm/rad (mean {:.2}): the flat stroke is not walked at a steady rate",
        vlo * cm, vhi * cm, advance / TAU * cm
    );
    for (name, point) in [
        ("the crank axis", Vec2::zeros()),
        ("midway to the wheel axle", WHEEL_AXLE / 2.0),
        ("the wheel axle", WHEEL_AXLE),
    ] {
        println!(
            "critical downhill slope, all mass on the frame at {name} (legs massless): {:.3}°",
            critical_slope(samples, point).to_degrees()
        );
    }
    Ok(())
}

/// `foot_path.csv` (leg 1's foot in the frame) and `gait.csv` (the walk).
fn write_csv(dir: &Path, samples: &[GaitSample]) -> Result<(), Box<dyn std::error::Error>> {
    let mut csv = String::from("turn_deg,theta,x,y\n");
    for s in &samples[..SAMPLES] {
        let p = s.feet[0];
        writeln!(csv, "{},{},{},{}", s.turn.to_degrees(), -s.turn, p.x, p.y)?;
    }
    fs::write(dir.join("foot_path.csv"), csv)?;
    let mut csv = String::from("turn_deg,theta,support,pitch_deg,crank_x,crank_height\n");
    for s in samples {
        writeln!(
            csv,
            "{},{},leg {},{},{},{}",
            s.turn.to_degrees(),
            -s.turn,
            s.support + 1,
            s.pitch.to_degrees(),
            s.origin.x,
            s.origin.y
        )?;
    }
    fs::write(dir.join("gait.csv"), csv)?;
    Ok(())
}

/// `legs.svg` (the legs in the frame) and `walk.svg` (the cart on the ground): 120 frames
/// of the turn (every 30th sample), played in 4 s.
fn write_pictures(
    dir: &Path,
    cart: &Cart,
    samples: &[GaitSample],
) -> Result<(), Box<dyn std::error::Error>> {
    let options = AnimationOptions {
        duration: 4.0,
        ..Default::default()
    };
    let mut cfg = cart.linkage.configuration();
    let (mut legs, mut walking) = (Vec::new(), Vec::new());
    for s in samples[..SAMPLES].iter().step_by(30) {
        cart.linkage.solve(-s.turn, &mut cfg)?;
        legs.push(Frame {
            poses: poses(&cfg, Vec2::zeros(), 0.0, 0.0),
            marks: Vec::new(),
        });
        let foot = s.origin + rotate(s.pitch, s.feet[s.support]);
        let wheel = -(s.origin.x - samples[0].origin.x) / WHEEL_RADIUS;
        walking.push(Frame {
            poses: poses(&cfg, s.origin, s.pitch, wheel),
            marks: vec![foot],
        });
    }
    let hip = cart.legs[0].d.kinematics(&cfg).position;
    let legs_svg = drawing(cart, hip, false)?.animate(&legs, &options)?;
    fs::write(dir.join("legs.svg"), legs_svg)?;
    let walk_svg = drawing(cart, hip, true)?.animate(&walking, &options)?;
    fs::write(dir.join("walk.svg"), walk_svg)?;
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = PathBuf::from("target/strandbeest");
    fs::create_dir_all(&dir)?;
    let cart = Cart::new(&JansenLetters::HOLY_NUMBERS)?;
    println!(
        "Strandbeest cart: Jansen's holy numbers, {} legs on one crank at 0°, 120°, 240°, wheel r = {:.1} cm at ({:.1}, {:.1}) cm",
        PHASES.len(), WHEEL_RADIUS * 100.0, WHEEL_AXLE.x * 100.0, WHEEL_AXLE.y * 100.0
    );
    println!(
        "linkage: {} bodies, mobility {}",
        cart.linkage.body_count(),
        cart.linkage.topology().mobility()
    );
    let walk = walk(&cart)?;
    print_figures(&walk)?;
    write_csv(&dir, &walk.samples)?;
    write_pictures(&dir, &cart, &walk.samples)?;
    let turns: Vec<f64> = walk.switches.iter().map(|s| s.0).collect();
    dynamics::run(&dir, &cart, &turns)?;
    println!(
        "wrote {}: foot_path.csv, gait.csv, legs.svg, walk.svg, walk_dynamic.svg",
        dir.display()
    );
    Ok(())
}
