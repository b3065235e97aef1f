//! The README's pictures, written into `docs/img/`:
//! - `four_bar.svg`: a crank-rocker four-bar turning once, its coupler curve traced;
//! - `walking_horse.svg`: the wooden horse carriage walking for 2 s in real time (the
//!   steady part of a run from rest), the support foot marked, the feet's paths traced.
//!
//! `cargo run --release --example readme_images`

use linkdyn::draw::{self, AnimationOptions, Drawing, Style};
use linkdyn::quadruped::*;
use linkdyn::reference::four_bar;
use linkdyn::{Assembly, Vec2};
use std::fs;
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/img");
    fs::create_dir_all(&dir)?;

    // A Grashof crank-rocker (mm: ground 100, crank 30, coupler 90, rocker 70) with a
    // coupler point off the coupler line (traced, so the coupler is a triangular plate).
    let (fb, _) = four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0)?;
    let coupler_point = Vec2::new(0.05, 0.035);
    let drawing = Drawing::of(&fb)
        .with_style(Style {
            width_px: 640.0,
            height_px: 480.0,
            ..Style::default()
        })
        .with_trace(2, coupler_point)?;
    let frames = draw::crank_turn(&fb, 0.0, 120)?;
    let svg = drawing.animate(
        &frames,
        &AnimationOptions {
            duration: 4.0,
            ..Default::default()
        },
    )?;
    fs::write(dir.join("four_bar.svg"), &svg)?;
    println!("docs/img/four_bar.svg        {:>7} bytes", svg.len());

    let horse = Machine::new(
        LegDimensions::design_n(),
        CrankArrangement::A,
        MassAssumptions::default(),
    )?;
    let walk = horse.walk(&WalkOptions {
        duration: 4.0,
        ..Default::default()
    })?;
    let picture = WalkPicture {
        start: 2.0,
        duration: 2.0,
        ..Default::default()
    };
    let svg = horse.walk_svg(&walk, &picture)?;
    fs::write(dir.join("walking_horse.svg"), &svg)?;
    println!("docs/img/walking_horse.svg   {:>7} bytes", svg.len());
    Ok(())
}
