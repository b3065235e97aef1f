//! A walk whose sample fails: the walk returns the sample's error and hands the sink no
//! sample after it. A sample fails only in the ground forces, when the support foot and
//! the wheel's contact share one vertical line; the walker here is built so that they do
//! at θ = 0 and nowhere near it.

use linkdyn::linkage::{BodyId, PlanarBuilder, PlanarLinkage};
use linkdyn::simulate::{InitialState, SimulationOptions};
use linkdyn::walking::{walk, walk_with, Foot, Record, WalkSettings, Walker, Wheel};
use linkdyn::{BodyPoint, Configuration, Error, GeneralisedEom, MassProperties, Vec2};

/// Pole length, m: the foot is its bottom end, the wheel's centre its top end.
const POLE: f64 = 0.5;
/// Wheel radius, m.
const RADIUS: f64 = 0.05;
const POLE_BODY: BodyId = BodyId::new(1);

/// An inverted pole on one foot, pinned to the ground there; the input θ is its angle from
/// upright (positive leaning back, −x). The wheel is the pole's top end (its origin, at
/// (x_foot − L·sin θ, L·cos θ)): its contact, r below the centre, is right above the foot
/// at θ = 0 and L·sin θ behind it elsewhere.
struct Pole {
    feet: Vec<Foot>,
}

impl Pole {
    fn new() -> Self {
        Self {
            feet: vec![Foot {
                name: "foot".into(),
                point: BodyPoint {
                    body: POLE_BODY,
                    local: Vec2::new(0.0, -POLE),
                },
            }],
        }
    }
}

impl Walker for Pole {
    fn feet(&self) -> &[Foot] {
        &self.feet
    }
    fn frame(&self) -> BodyId {
        POLE_BODY
    }
    fn wheel(&self) -> Option<Wheel> {
        Some(Wheel {
            body: POLE_BODY,
            radius: RADIUS,
            shaft_torque: 0.0,
        })
    }
    fn stand(
        &self,
        _support: usize,
        theta: f64,
        foot_x: f64,
        _from: Option<&Configuration>,
    ) -> linkdyn::Result<PlanarLinkage> {
        let mut b = PlanarBuilder::new();
        let pole = b.body("pole", theta);
        let pin = b.revolute(
            BodyId::GROUND,
            Vec2::new(foot_x, 0.0),
            pole,
            Vec2::new(0.0, -POLE),
        );
        b.input(pin, theta);
        b.build()
    }
    fn eom(&self, linkage: PlanarLinkage) -> linkdyn::Result<GeneralisedEom<PlanarLinkage>> {
        let masses = vec![
            MassProperties::massless(),
            MassProperties::uniform_bar(1.0, Vec2::new(0.0, -POLE), Vec2::zeros())?,
        ];
        GeneralisedEom::new(linkage, masses)
    }
}

fn settings(theta0: f64) -> WalkSettings {
    WalkSettings {
        run: SimulationOptions {
            duration: 0.1,
            output_interval: 0.01,
            ..Default::default()
        },
        // Falling forward from θ₀ (θ decreasing): the pole leaves θ = 0 at once.
        start: InitialState::new(theta0, -1.0),
        ..Default::default()
    }
}

/// Away from θ = 0 the pole walks (falls) and every sample on the grid is handed over:
/// the sink counts what it gets, the same count the failing walk is held to.
#[test]
fn the_pole_hands_over_every_sample_when_none_fails() {
    let s = settings(-1e-3);
    let mut count = 0;
    let summary = walk_with(&Pole::new(), &s, |r| {
        if let Record::Sample { walk, .. } = r {
            assert!(walk.wheel_force.y.is_finite(), "{walk:?}");
            count += 1;
        }
    })
    .unwrap();
    assert_eq!(count, s.run.sample_count() as usize);
    assert_eq!(summary.samples, count);
}

/// Standing upright at the start, the first sample's ground forces are undetermined: the
/// walk returns that error at t = 0, θ = 0, and the samples after it, whose forces are
/// determined (the pole has left θ = 0), are not handed to the sink.
#[test]
fn a_failed_sample_ends_the_samples_handed_over() {
    let s = settings(0.0);
    let mut times = Vec::new();
    let result = walk_with(&Pole::new(), &s, |r| {
        if let Record::Sample { walk, .. } = r {
            times.push(walk.t);
        }
    });
    let Err(Error::During {
        t,
        theta,
        omega,
        source,
    }) = result
    else {
        panic!("{result:?}");
    };
    assert_eq!((t, theta, omega), (0.0, 0.0, -1.0));
    assert!(
        matches!(
            *source,
            Error::ReactionsUndetermined { theta, body, .. }
                if theta == 0.0 && body == POLE_BODY.index()
        ),
        "{source:?}"
    );
    // No sample at or after the failing one's time: with t = 0 the first, none at all.
    assert!(times.iter().all(|&ts| ts < t), "{times:?}");
    assert!(times.is_empty(), "{times:?}");
    // The stored walk returns the same error.
    let stored = walk(&Pole::new(), &s).unwrap_err();
    assert!(
        matches!(&stored, Error::During { t: 0.0, source, .. }
            if matches!(**source, Error::ReactionsUndetermined { .. })),
        "{stored:?}"
    );
}
