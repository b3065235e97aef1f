//! The spoked walker of the walking layer's tests (`tests/walking.rs`,
//! `tests/walking_rules.rs` include it with `#[path = "support/spokes.rs"] mod spokes;`):
//! a rimless wheel of any number of spokes, pushed along by a drive on a frame with a
//! trailing wheel, built from the public API; its frame pose on a foot is closed form,
//! written here independently of the crate.
#![allow(dead_code)] // each test uses only some of the pieces

use linkdyn::linkage::{BodyId, PlanarBuilder, PlanarLinkage};
use linkdyn::walking::{Foot, Walker, Wheel};
use linkdyn::{
    rotate, BodyPoint, Configuration, Error, GeneralisedEom, MassProperties, Torque, TorqueLaw,
    Vec2,
};
use std::f64::consts::{PI, TAU};

/// Spoke length, m.
pub const SPOKE: f64 = 0.1;
/// Wheel axle in the frame (crank axis at the origin), m, and wheel radius, m: the wheel's
/// bottom is at the height of a spoke pointing straight down.
pub const AXLE: Vec2 = Vec2::new(-0.3, -0.05);
pub const RADIUS: f64 = 0.05;
/// Drive torque, N·m, forward (clockwise crank).
pub const TORQUE: f64 = 1.0;
pub const FRAME: BodyId = BodyId::new(1);
pub const CRANK: BodyId = BodyId::new(2);
pub const WHEEL: BodyId = BodyId::new(3);

/// A rimless wheel of `n` spokes on a frame with a trailing wheel; `refuse` lists feet it
/// cannot stand on (ClosureFailed), `broken` one whose stand fails otherwise.
pub struct Spokes {
    pub n: usize,
    pub feet: Vec<Foot>,
    pub refuse: Vec<usize>,
    pub broken: Option<usize>,
    /// Drive torque, N·m, forward.
    pub torque: f64,
}

impl Spokes {
    pub fn new(n: usize) -> Self {
        let feet = (0..n)
            .map(|k| Foot {
                name: format!("spoke {k}"),
                point: BodyPoint {
                    body: CRANK,
                    local: spoke_local(n, k),
                },
            })
            .collect();
        Self {
            n,
            feet,
            refuse: Vec::new(),
            broken: None,
            torque: TORQUE,
        }
    }
}

/// Spoke k's tip on the crank of an n-spoke walker, m.
pub fn spoke_local(n: usize, k: usize) -> Vec2 {
    let a = -PI / 2.0 + TAU * k as f64 / n as f64;
    Vec2::new(a.cos(), a.sin()) * SPOKE
}

/// The frame's pitch standing on a tip at `tip` (frame coordinates) with the wheel down.
pub fn pitch_on(tip: Vec2) -> Option<f64> {
    let d = AXLE - tip;
    let s = RADIUS / d.norm();
    if s > 1.0 {
        return None;
    }
    let phase = d.y.atan2(d.x);
    let wrap = |a: f64| (a + PI).rem_euclid(TAU) - PI;
    let (a, b) = (wrap(s.asin() - phase), wrap(PI - s.asin() - phase));
    Some(if a.abs() <= b.abs() { a } else { b })
}

impl Walker for Spokes {
    fn feet(&self) -> &[Foot] {
        &self.feet
    }
    fn frame(&self) -> BodyId {
        FRAME
    }
    fn wheel(&self) -> Option<Wheel> {
        Some(Wheel {
            body: WHEEL,
            radius: RADIUS,
            shaft_torque: 0.0,
        })
    }
    fn stand(
        &self,
        support: usize,
        theta: f64,
        foot_x: f64,
        from: Option<&Configuration>,
    ) -> linkdyn::Result<PlanarLinkage> {
        let refused = Error::ClosureFailed {
            theta,
            loop_index: 0,
            residual: 1.0,
            iterations: 0,
            joints: Vec::new(),
        };
        if self.refuse.contains(&support) {
            return Err(refused);
        }
        if self.broken == Some(support) {
            return Err(Error::InvalidParameter {
                item: "broken foot".into(),
                value: support as f64,
                reason: "test",
            });
        }
        let tip = rotate(theta, spoke_local(self.n, support));
        let pitch = pitch_on(tip).ok_or(refused)?;
        let origin = Vec2::new(foot_x, 0.0) - rotate(pitch, tip);
        let wheel_angle = from.map_or(0.0, |c| c.body(WHEEL).angle);
        let mut b = PlanarBuilder::new();
        let frame = b.body("frame", pitch);
        let crank = b.body("crank", pitch + theta);
        let wheel = b.body("wheel", wheel_angle);
        let input = b.revolute(frame, Vec2::zeros(), crank, Vec2::zeros());
        b.revolute(frame, AXLE, wheel, Vec2::zeros());
        let centre = origin + rotate(pitch, AXLE);
        b.rolling(
            BodyId::GROUND,
            Vec2::zeros(),
            Vec2::new(1.0, 0.0),
            wheel,
            Vec2::zeros(),
            RADIUS,
            centre.x + RADIUS * wheel_angle,
        );
        b.revolute(
            BodyId::GROUND,
            Vec2::new(foot_x, 0.0),
            crank,
            spoke_local(self.n, support),
        );
        b.input(input, theta);
        b.build()
    }
    fn eom(&self, linkage: PlanarLinkage) -> linkdyn::Result<GeneralisedEom<PlanarLinkage>> {
        let spokes: Vec<MassProperties> = (0..self.n)
            .map(|k| MassProperties::uniform_bar(0.05, Vec2::zeros(), spoke_local(self.n, k)))
            .collect::<linkdyn::Result<_>>()?;
        let masses = vec![
            MassProperties::massless(),
            MassProperties {
                mass: 1.0,
                cg: Vec2::new(-0.12, 0.02),
                inertia: 0.012,
            },
            MassProperties::combine(&spokes),
            MassProperties {
                mass: 0.1,
                cg: Vec2::zeros(),
                inertia: 0.5 * 0.1 * RADIUS * RADIUS,
            },
        ];
        GeneralisedEom::new(linkage, masses)?.with_load(drive(self.torque)?)
    }
}

/// The drive: a constant torque T (N·m) on the crank against the frame, forward.
pub fn drive(torque: f64) -> linkdyn::Result<Torque> {
    Torque::new(CRANK, FRAME, TorqueLaw::Constant(-torque))
}
