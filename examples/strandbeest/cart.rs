//! The cart: its geometry (three Jansen legs on one crank, a wheel on the frame), the
//! assumed masses, and the cart as the walking layer's [`Walker`]. Shared by the example
//! and `tests/strandbeest.rs` (included there with `#[path]`).

use linkdyn::eom::{GeneralisedEom, MassProperties, Torque, TorqueLaw};
use linkdyn::integrate::Dopri5Options;
use linkdyn::linkage::{BodyId, PlanarBuilder, PlanarLinkage};
use linkdyn::reference::BodyPoint;
use linkdyn::simulate::{
    phases_periodic_orbit, Bookkeeping, EventStorage, InitialState, Method, PeriodicOptions,
    PeriodicOrbit, SimulationOptions, WorkBooking,
};
use linkdyn::walking::jansen::{
    add_jansen_leg, JansenDimensions, JansenLegLinks, JansenLetters, LegMirror, LegMount,
};
use linkdyn::walking::{
    stance, Foot, FramePose, Ground, ImpactLaw, WalkPhases, WalkSettings, Walker, Wheel,
};
use linkdyn::{rotate, Configuration, Linkage, Vec2};
use std::f64::consts::{PI, TAU};

/// Crank phases of the three legs, rad (a three-throw crankshaft).
pub const PHASES: [f64; 3] = [0.0, TAU / 3.0, 2.0 * TAU / 3.0];
/// Wheel axle in the frame (crank axis at the origin), m: behind the crank and so low that
/// the wheel's bottom is at the height of the feet's flat stroke (the frame rides level).
pub const WHEEL_AXLE: Vec2 = Vec2::new(-0.55, -0.668);
/// Wheel radius, m.
pub const WHEEL_RADIUS: f64 = 0.25;

// Masses: none are published, so these are assumptions. Jansen builds his legs of PVC
// electrical conduit; taken here: 20 mm medium-duty rigid PVC conduit, 20 mm outside
// diameter and 1.5 mm wall, PVC at 1 400 kg/m³, which is 0.122 kg per metre of bar; every
// bar of a leg (its ten lettered bars, the triangles as three bars each) and the crank's
// three arms (m = 15 cm) a uniform tube of it, joints and fasteners massless.
/// Outside diameter of the PVC tube, m (assumed).
pub const TUBE_OUTSIDE_DIAMETER: f64 = 0.020;
/// Wall thickness of the PVC tube, m (assumed).
pub const TUBE_WALL: f64 = 0.0015;
/// Density of PVC, kg/m³ (assumed).
pub const PVC_DENSITY: f64 = 1400.0;
/// Frame plus payload, kg (assumed), one rigid body with the wheel axle and the crank
/// bearing.
pub const FRAME_MASS: f64 = 5.0;
/// Its centre of gravity in the frame, m (assumed): midway between the crank axis and the
/// wheel axle.
pub const FRAME_CG: Vec2 = Vec2::new(-0.275, -0.334);
/// Its radius of gyration about that centre, m (assumed: about a third of the 0.87 m
/// between crank axis and wheel axle).
pub const FRAME_GYRATION_RADIUS: f64 = 0.3;
/// Wheel: a plywood disc of the wheel radius, this thick, m (assumed) ...
pub const WHEEL_THICKNESS: f64 = 0.012;
/// ... at this density, kg/m³ (assumed).
pub const PLYWOOD_DENSITY: f64 = 600.0;

/// Mass per metre of the PVC tube, kg/m.
pub fn tube_mass_per_metre() -> f64 {
    let (d, w) = (TUBE_OUTSIDE_DIAMETER, TUBE_WALL);
    PVC_DENSITY * PI / 4.0 * (d * d - (d - 2.0 * w).powi(2))
}

/// The wheel's mass properties: a uniform disc, kg, J = ½·m·r².
pub fn wheel_mass() -> MassProperties {
    let m = PLYWOOD_DENSITY * PI * WHEEL_RADIUS * WHEEL_RADIUS * WHEEL_THICKNESS;
    MassProperties {
        mass: m,
        cg: Vec2::zeros(),
        inertia: 0.5 * m * WHEEL_RADIUS * WHEEL_RADIUS,
    }
}

/// The bars of each leg link 3 … 8 as pairs of the leg's joints (`JansenLegLinks`
/// points), with Jansen's letter: link 3 is j (b–c), link 4 the hip triangle b, d, e
/// (D–c, D–f, c–f), link 5 k (b–e), link 6 c (D–e), link 7 f (f–g), link 8 the foot
/// triangle g, i, h (e–g, e–foot, g–foot).
pub fn leg_bars(leg: &JansenLegLinks) -> [Vec<(BodyPoint, BodyPoint)>; 6] {
    let l = leg;
    [
        vec![(l.b, l.c)],
        vec![(l.d, l.c), (l.d, l.f), (l.c, l.f)],
        vec![(l.b, l.e)],
        vec![(l.d, l.e)],
        vec![(l.f, l.g)],
        vec![(l.e, l.g), (l.e, l.foot), (l.g, l.foot)],
    ]
}

/// A point's coordinates in body `body` at a solved pose, m.
pub fn local_in(cfg: &Configuration, body: BodyId, point: BodyPoint) -> Vec2 {
    let b = cfg.body(body);
    rotate(-b.angle, point.kinematics(cfg).position - b.origin)
}

/// The cart's linkage with the frame as the ground body (frame coordinates), and its legs:
/// the kinematics of the legs relative to the frame.
pub struct Cart {
    /// The linkage, input the crank angle relative to the frame.
    pub linkage: PlanarLinkage,
    /// The three legs.
    pub legs: Vec<JansenLegLinks>,
    dims: JansenDimensions,
    hip_angle: f64,
    /// The empty builder every standing linkage is cloned from, so that the ids of one
    /// (the walker keeps the first's) name the bodies of all.
    standing: PlanarBuilder,
}

impl Cart {
    /// The cart on Jansen's legs of `letters`.
    ///
    /// # Errors
    /// A letter set that does not close its triangles; the builder's errors.
    pub fn new(letters: &JansenLetters) -> linkdyn::Result<Self> {
        let dims = letters.dimensions()?;
        let mut b = PlanarBuilder::new();
        let crank = b.body("crank", 0.0);
        let axle = b.revolute(BodyId::GROUND, Vec2::zeros(), crank, Vec2::zeros());
        let mut legs = Vec::new();
        for (k, phase) in PHASES.iter().enumerate() {
            let label = format!("leg {} ", k + 1);
            let mount = mount(
                BodyId::GROUND,
                crank,
                *phase,
                0.0,
                letters.hip_angle(),
                &label,
            );
            legs.push(add_jansen_leg(&mut b, &dims, &mount, 0.0)?);
        }
        b.input(axle, 0.0);
        Ok(Self {
            linkage: b.build()?,
            legs,
            dims,
            hip_angle: letters.hip_angle(),
            standing: PlanarBuilder::new(),
        })
    }

    /// The feet in the frame at a solved pose, m.
    pub fn feet(&self, cfg: &Configuration) -> Vec<Vec2> {
        self.legs
            .iter()
            .map(|l| l.foot.kinematics(cfg).position)
            .collect()
    }
}

fn mount<'a>(
    frame: BodyId,
    crank: BodyId,
    crank_phase: f64,
    frame_angle: f64,
    hip_angle: f64,
    label: &'a str,
) -> LegMount<'a> {
    LegMount {
        frame,
        crank,
        mirror: LegMirror::AsGiven,
        crank_phase,
        frame_angle,
        hip_angle,
        label,
    }
}

/// Angle (rad, frame coordinates) of the line through `foot` tangent to the wheel from
/// below: the ground line if this foot supports.
pub fn tangent_angle(foot: Vec2) -> f64 {
    let d = foot - WHEEL_AXLE;
    d.y.atan2(d.x) + (WHEEL_RADIUS / d.norm()).asin()
}

/// The support foot: its tangent line leaves every other foot above it.
pub fn support(feet: &[Vec2]) -> usize {
    (0..feet.len())
        .min_by(|&i, &j| tangent_angle(feet[i]).total_cmp(&tangent_angle(feet[j])))
        .unwrap_or(0)
}

/// The bodies of a support linkage (the same in all three).
#[derive(Debug, Clone)]
pub struct StandingBodies {
    /// The floating frame (with the payload).
    pub frame: BodyId,
    /// The crank.
    pub crank: BodyId,
    /// The wheel.
    pub wheel: BodyId,
    /// The three legs.
    pub legs: Vec<JansenLegLinks>,
}

/// The cart as a [`Walker`]: a support linkage per foot (the frame floating, the support
/// foot pinned to the ground line, the wheel rolling on it), the assumed masses and a
/// constant drive torque T on the crank against the frame, walking forward (θ decreasing).
pub struct CartWalker<'c> {
    cart: &'c Cart,
    /// Drive torque, N·m, in the forward sense: the load on the crank is −T.
    pub torque: f64,
    feet: Vec<Foot>,
    /// The bodies of every support linkage.
    pub bodies: StandingBodies,
    masses: Vec<MassProperties>,
}

impl<'c> CartWalker<'c> {
    /// The cart under drive torque `torque` (N·m, forward sense).
    ///
    /// # Errors
    /// The builder's and the solver's.
    pub fn new(cart: &'c Cart, torque: f64) -> linkdyn::Result<Self> {
        let (linkage, bodies) = build(cart, 0, 0.0, 0.0, 0.0)?;
        let feet = bodies
            .legs
            .iter()
            .enumerate()
            .map(|(k, l)| Foot {
                name: format!("leg {}", k + 1),
                point: l.foot,
            })
            .collect();
        let masses = masses(&linkage, &bodies)?;
        Ok(Self {
            cart,
            torque,
            feet,
            bodies,
            masses,
        })
    }

    /// The mass properties of every body of a support linkage (index 0 the ground).
    pub fn masses(&self) -> &[MassProperties] {
        &self.masses
    }

    /// The same cart with every body but the frame massless (a check against the
    /// kinematic critical slope of a point mass on the frame).
    pub fn frame_only(mut self) -> Self {
        for (k, m) in self.masses.iter_mut().enumerate() {
            if k != self.bodies.frame.index() {
                *m = MassProperties::massless();
            }
        }
        self
    }
}

/// The support linkage on foot `support` at x = `foot_x` (m), assembled at θ (rad) with
/// the wheel at `wheel_angle` (rad), as the wooden horse's `Machine::linkage` builds it.
fn build(
    cart: &Cart,
    support: usize,
    theta: f64,
    foot_x: f64,
    wheel_angle: f64,
) -> linkdyn::Result<(PlanarLinkage, StandingBodies)> {
    let feet = cart.feet(&cart.linkage.solve_new(theta)?);
    // The walking layer's stance: the foot at x = foot_x and the wheel on the ground.
    let FramePose { pitch, origin } =
        stance(feet[support], WHEEL_AXLE, WHEEL_RADIUS, foot_x, theta)?;
    let mut b = cart.standing.clone();
    let frame = b.body("frame", pitch);
    let crank = b.body("crank", pitch + theta);
    let wheel = b.body("wheel", wheel_angle);
    let g = BodyId::GROUND;
    let input = b.revolute(frame, Vec2::zeros(), crank, Vec2::zeros());
    b.revolute(frame, WHEEL_AXLE, wheel, Vec2::zeros());
    let centre = origin + rotate(pitch, WHEEL_AXLE);
    b.rolling(
        g,
        Vec2::zeros(),
        Vec2::new(1.0, 0.0),
        wheel,
        Vec2::zeros(),
        WHEEL_RADIUS,
        centre.x + WHEEL_RADIUS * wheel_angle,
    );
    let mut legs = Vec::new();
    for (k, phase) in PHASES.iter().enumerate() {
        let label = format!("leg {} ", k + 1);
        let mount = mount(frame, crank, *phase, pitch, cart.hip_angle, &label);
        let leg = add_jansen_leg(&mut b, &cart.dims, &mount, theta)?;
        if k == support {
            b.revolute(g, Vec2::new(foot_x, 0.0), leg.foot.body, leg.foot.local);
        }
        legs.push(leg);
    }
    b.input(input, theta);
    let bodies = StandingBodies {
        frame,
        crank,
        wheel,
        legs,
    };
    Ok((b.build()?, bodies))
}

/// The assumed masses on the bodies of a support linkage: each leg link's bars (their
/// ends located in the link from a solved pose), the crank's three arms, the frame and
/// payload, the wheel.
fn masses(
    linkage: &PlanarLinkage,
    bodies: &StandingBodies,
) -> linkdyn::Result<Vec<MassProperties>> {
    let cfg = linkage.solve_new(0.0)?;
    let per_metre = tube_mass_per_metre();
    let bar = |cfg: &Configuration, body: BodyId, (p, q): (BodyPoint, BodyPoint)| {
        let (a, b) = (local_in(cfg, body, p), local_in(cfg, body, q));
        MassProperties::uniform_bar(per_metre * (b - a).norm(), a, b)
    };
    let mut out = vec![MassProperties::massless(); linkage.body_count()];
    out[bodies.frame.index()] = MassProperties::new(
        FRAME_MASS,
        FRAME_CG,
        FRAME_MASS * FRAME_GYRATION_RADIUS * FRAME_GYRATION_RADIUS,
    )?;
    out[bodies.wheel.index()] = wheel_mass();
    let arms = bodies
        .legs
        .iter()
        .map(|l| {
            MassProperties::uniform_bar(per_metre * l.b.local.norm(), Vec2::zeros(), l.b.local)
        })
        .collect::<linkdyn::Result<Vec<_>>>()?;
    out[bodies.crank.index()] = MassProperties::combine(&arms);
    for leg in &bodies.legs {
        for (link, bars) in leg.links.iter().zip(leg_bars(leg)) {
            let parts = bars
                .into_iter()
                .map(|ends| bar(&cfg, *link, ends))
                .collect::<linkdyn::Result<Vec<_>>>()?;
            out[link.index()] = MassProperties::combine(&parts);
        }
    }
    Ok(out)
}

impl Walker for CartWalker<'_> {
    fn feet(&self) -> &[Foot] {
        &self.feet
    }
    fn frame(&self) -> BodyId {
        self.bodies.frame
    }
    fn wheel(&self) -> Option<Wheel> {
        Some(Wheel {
            body: self.bodies.wheel,
            radius: WHEEL_RADIUS,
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
        let wheel_angle = from.map_or(0.0, |c| c.body(self.bodies.wheel).angle);
        Ok(build(self.cart, support, theta, foot_x, wheel_angle)?.0)
    }
    fn eom(&self, linkage: PlanarLinkage) -> linkdyn::Result<GeneralisedEom<PlanarLinkage>> {
        GeneralisedEom::new(linkage, self.masses.clone())?.with_load(Torque::new(
            self.bodies.crank,
            self.bodies.frame,
            TorqueLaw::Constant(-self.torque),
        )?)
    }
    /// The tangent-line rule of the kinematic walk, in closed form: the same foot as the
    /// provided rule's (the one leaving the others highest), without standing on each.
    fn first_support(&self, theta: f64) -> linkdyn::Result<usize> {
        Ok(support(
            &self.cart.feet(&self.cart.linkage.solve_new(theta)?),
        ))
    }
}

/// The walk's settings on a ground of slope γ (rad, downhill positive): DOPRI5 at `rtol`,
/// absolute tolerances 1e-12 rad and 1e-10 rad/s, touch-downs located to 1e-12 s (the
/// wooden horse's), the plastic impact law, the work of the drive and gravity booked
/// exactly, the start (θ₀, θ̇₀), the duration and output interval (s).
pub fn settings(
    slope: f64,
    start: (f64, f64),
    (duration, output_interval): (f64, f64),
    rtol: f64,
) -> WalkSettings {
    WalkSettings {
        ground: Ground {
            slope,
            ..Ground::default()
        },
        impact: ImpactLaw::Plastic,
        run: SimulationOptions {
            duration,
            output_interval,
            method: Method::Dopri5(Dopri5Options {
                rtol,
                atol: [1e-12, 1e-10],
                event_tolerance: 1e-12,
                ..Default::default()
            }),
        },
        work: WorkBooking::Exact,
        start: InitialState::new(start.0, start.1),
    }
}

/// The periodic orbit of the crank through θ₀ = `settings.start.theta` over `period` (rad,
/// negative: forward), by `phases_periodic_orbit` on the walk from `guess` (rad/s) to the
/// relative tolerance `tolerance`.
///
/// # Errors
/// Those of `phases_periodic_orbit` and the walk's.
pub fn orbit(
    walker: &CartWalker<'_>,
    settings: &WalkSettings,
    period: f64,
    guess: f64,
    tolerance: f64,
) -> linkdyn::Result<PeriodicOrbit> {
    let books = Bookkeeping {
        work: settings.work,
        events: EventStorage::Streamed,
    };
    let periodic = PeriodicOptions {
        theta0: settings.start.theta,
        period,
        omega_guess: guess,
        tolerance,
        ..Default::default()
    };
    phases_periodic_orbit(
        || WalkPhases::new(walker, settings),
        &settings.run,
        books,
        periodic,
    )
}
