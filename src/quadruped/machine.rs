//! The whole walking machine as one single-DOF linkage per support foot.

use crate::eom::MassProperties;
use crate::error::{finite, non_negative, positive, Error};
use crate::linkage::{BodyId, JointId, PlanarBuilder, PlanarLinkage, Topology};
use crate::math::Vec2;
use crate::quadruped::geometry::{LegDimensions, LegPose, LegSide};
use crate::walking::jansen::{add_jansen_leg, JansenPoser, LegMount};
use crate::Result;
use std::f64::consts::PI;

/// The four legs, in the paper's order of Table 2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Leg {
    /// Left front.
    LeftFront,
    /// Left rear.
    LeftRear,
    /// Right front.
    RightFront,
    /// Right rear.
    RightRear,
}

impl Leg {
    /// All legs in the order LF, LR, RF, RR.
    pub const ALL: [Leg; 4] = [
        Leg::LeftFront,
        Leg::LeftRear,
        Leg::RightFront,
        Leg::RightRear,
    ];

    /// Index 0..4 in [`Leg::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The paper's abbreviation: `"LF"`, `"LR"`, `"RF"`, `"RR"`.
    pub fn abbreviation(self) -> &'static str {
        ["LF", "LR", "RF", "RR"][self.index()]
    }

    /// Front or rear geometry.
    pub fn side(self) -> LegSide {
        match self {
            Leg::LeftFront | Leg::RightFront => LegSide::Front,
            Leg::LeftRear | Leg::RightRear => LegSide::Rear,
        }
    }
}

/// Crank phases of the four legs (the angle added to θ for each leg's crank pin).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CrankArrangement {
    /// Type A of Table 2: LF, LR, RF, RR = 0°, 0°, 180°, 180°.
    A,
    /// Type B: 0°, 90°, 180°, 270°.
    B,
    /// Type C: 0°, 180°, 90°, 270°.
    C,
    /// Any phases (rad) for LF, LR, RF, RR.
    Custom([f64; 4]),
}

impl CrankArrangement {
    /// Phases in rad for LF, LR, RF, RR.
    pub fn phases(&self) -> [f64; 4] {
        let d = |a: [f64; 4]| a.map(f64::to_radians);
        match self {
            CrankArrangement::A => d([0.0, 0.0, 180.0, 180.0]),
            CrankArrangement::B => d([0.0, 90.0, 180.0, 270.0]),
            CrankArrangement::C => d([0.0, 180.0, 90.0, 270.0]),
            CrankArrangement::Custom(p) => *p,
        }
    }
}

/// Assumed material and mass data (not in the paper; see the design notes §5).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassAssumptions {
    /// Density of the wooden bars and wheels, kg/m³. Default 650.
    pub wood_density: f64,
    /// Bar cross-section (width × thickness), m². Default 6 mm × 4 mm.
    pub bar_section: f64,
    /// Wheel thickness, m (two wheels on one axle). Default 6 mm.
    pub wheel_thickness: f64,
    /// Number of wheels on the axle. Default 2.
    pub wheels: f64,
    /// Mass of frame + carriage, kg (fitted; see `calibrate`).
    pub carriage_mass: f64,
    /// Centre of gravity of frame + carriage in the frame, m (x fitted; y assumed at the
    /// crank-axis height, 0).
    pub carriage_cg: Vec2,
    /// Radius of gyration of frame + carriage about its centre of gravity, m. Default 60 mm.
    pub carriage_gyration_radius: f64,
}

/// Viscous friction in the crank bearing, N·m·s/rad, that goes with
/// [`MassAssumptions::pushing_feet`].
pub const PUSHING_FEET_BEARING_FRICTION: f64 = 1e-4;

impl Default for MassAssumptions {
    fn default() -> Self {
        Self {
            wood_density: 650.0,
            bar_section: 6e-3 * 4e-3,
            wheel_thickness: 6e-3,
            wheels: 2.0,
            carriage_mass: super::DEFAULT_CARRIAGE_MASS,
            carriage_cg: Vec2::new(super::DEFAULT_CARRIAGE_CG_X, 0.0),
            carriage_gyration_radius: 0.06,
        }
    }
}

impl MassAssumptions {
    /// The documented alternative to the calibrated masses: a carriage under which the
    /// pinned-foot model holds, the support foot pushing on the ground over the whole
    /// steady cycle with |Fₜ/Fₙ| ≤ 0.8, when the crank bearing has the viscous friction
    /// [`PUSHING_FEET_BEARING_FRICTION`] ([`WalkOptions::bearing_friction`](super::WalkOptions::bearing_friction)):
    /// 1 kg with its centre of gravity at (−90, −20) mm in the frame (30 mm ahead of the
    /// wheel axle, 20 mm below the crank axis), the rest as [`Default`]. Found by
    /// `examples/where_the_model_holds.rs`; it walks at about half the paper's crank speed
    /// under its 0.004 N·m, and its critical slope is not the paper's 3° (docs/results.md,
    /// "Where the model holds").
    pub fn pushing_feet() -> Self {
        Self {
            carriage_mass: 1.0,
            carriage_cg: Vec2::new(-0.09, -0.02),
            ..Self::default()
        }
    }

    fn validate(&self) -> Result<()> {
        positive(
            || "mass assumptions: wood density".into(),
            self.wood_density,
        )?;
        positive(|| "mass assumptions: bar section".into(), self.bar_section)?;
        non_negative(
            || "mass assumptions: wheel thickness".into(),
            self.wheel_thickness,
        )?;
        non_negative(|| "mass assumptions: wheels".into(), self.wheels)?;
        non_negative(
            || "mass assumptions: carriage mass".into(),
            self.carriage_mass,
        )?;
        finite(
            || "mass assumptions: carriage cg x".into(),
            self.carriage_cg.x,
        )?;
        finite(
            || "mass assumptions: carriage cg y".into(),
            self.carriage_cg.y,
        )?;
        non_negative(
            || "mass assumptions: gyration radius".into(),
            self.carriage_gyration_radius,
        )?;
        Ok(())
    }
}

/// Body indices of the machine's linkage.
pub mod bodies {
    /// The ground.
    pub const GROUND: usize = 0;
    /// Frame and carriage, one body (link 1).
    pub const FRAME: usize = 1;
    /// The crank shared by the four legs (link 2).
    pub const CRANK: usize = 2;
    /// The wheel (both wheels on one axle).
    pub const WHEEL: usize = 3;
    /// First body of leg k's links 3..8: `LEG_BASE + 6k + (link − 3)`.
    pub const LEG_BASE: usize = 4;
    /// Number of bodies, the ground included (28).
    pub const COUNT: usize = 28;
    /// Body index of link `link` (3..=8) of leg `leg` (0..4).
    pub const fn leg_link(leg: usize, link: usize) -> usize {
        LEG_BASE + 6 * leg + (link - 3)
    }
}

/// The wooden horse carriage: four identical eight-bar legs on one crank, frame and
/// carriage as one body, a wheel rolling on the ground.
#[derive(Debug, Clone, PartialEq)]
pub struct Machine {
    /// Leg and wheel dimensions.
    pub dims: LegDimensions,
    /// Crank phases.
    pub arrangement: CrankArrangement,
    /// Mass data.
    pub mass: MassAssumptions,
}

pub use crate::walking::FramePose;

impl Machine {
    /// A machine from its parts, validated.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a bad dimension or mass datum, and the leg's
    /// [`Error::ClosureFailed`] if a leg cannot assemble over a full crank turn.
    ///
    /// # Example
    /// ```
    /// use linkdyn::quadruped::{CrankArrangement, Leg, LegDimensions, Machine, MassAssumptions};
    /// let m = Machine::new(LegDimensions::design_n(), CrankArrangement::A, MassAssumptions::default())?;
    /// assert_eq!(m.topology().mobility(), 1);
    /// assert_eq!(m.support_leg(0.0)?, Leg::RightFront);
    /// let short = LegDimensions { r3: 0.01, ..LegDimensions::design_n() };
    /// assert!(Machine::new(short, CrankArrangement::A, MassAssumptions::default()).is_err());
    /// # Ok::<(), linkdyn::Error>(())
    /// ```
    pub fn new(
        dims: LegDimensions,
        arrangement: CrankArrangement,
        mass: MassAssumptions,
    ) -> Result<Self> {
        dims.validate()?;
        mass.validate()?;
        for p in arrangement.phases() {
            finite(|| "crank phase".into(), p)?;
        }
        for k in 0..72 {
            let a = k as f64 * 5f64.to_radians();
            dims.leg_pose(LegSide::Front, a)?;
        }
        Ok(Self {
            dims,
            arrangement,
            mass,
        })
    }

    /// Pin angle of leg `leg` at crank angle θ (rad).
    pub fn pin_angle(&self, leg: Leg, theta: f64) -> f64 {
        theta + self.arrangement.phases()[leg.index()]
    }

    /// Leg `leg`'s joints in the frame (m) at crank angle θ (rad, relative to the frame).
    ///
    /// # Errors
    /// As [`LegDimensions::leg_pose`].
    pub fn leg_pose(&self, leg: Leg, theta: f64) -> Result<LegPose> {
        self.dims.leg_pose(leg.side(), self.pin_angle(leg, theta))
    }

    /// The frame pose at crank angle θ (rad) with foot `support` on the ground at
    /// x = `foot_x` (m) and the wheel on the ground (closed form: the wheel centre at
    /// height r11).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a non-finite θ or `foot_x`;
    /// [`Error::ClosureFailed`] when the wheel cannot reach the ground.
    pub fn frame_pose(&self, support: Leg, theta: f64, foot_x: f64) -> Result<FramePose> {
        // `frame_pose_on` checks `foot_x`.
        let foot = self.leg_pose(support, theta)?.foot;
        self.frame_pose_on(foot, theta, foot_x)
    }

    /// The four feet in the frame (m, LF, LR, RF, RR) at crank angle θ (rad): one leg pose
    /// each, for callers that need several of them at one θ.
    pub(crate) fn feet_in_frame(&self, theta: f64) -> Result<[Vec2; 4]> {
        self.feet_with(&self.leg_poser(), theta)
    }

    /// The legs' closed-form pose with the link angles' rotations evaluated once, for
    /// [`Self::feet_with`] and [`Self::foot_with`] (the results of [`Self::leg_pose`], bit
    /// for bit).
    pub(crate) fn leg_poser(&self) -> JansenPoser {
        self.dims.leg().poser()
    }

    /// [`Self::feet_in_frame`] with a poser made once by the caller.
    pub(crate) fn feet_with(&self, poser: &JansenPoser, theta: f64) -> Result<[Vec2; 4]> {
        let mut feet = [Vec2::zeros(); 4];
        for leg in Leg::ALL {
            feet[leg.index()] = self.foot_with(poser, leg, theta)?;
        }
        Ok(feet)
    }

    /// Leg `leg`'s foot in the frame (m) at crank angle θ (rad): [`Self::leg_pose`]'s.
    pub(crate) fn foot_with(&self, poser: &JansenPoser, leg: Leg, theta: f64) -> Result<Vec2> {
        Ok(LegDimensions::leg_pose_with(poser, leg.side(), self.pin_angle(leg, theta))?.foot)
    }

    /// [`Self::frame_pose`] for a support foot already posed in the frame at `foot` (m).
    pub(crate) fn frame_pose_on(&self, foot: Vec2, theta: f64, foot_x: f64) -> Result<FramePose> {
        let d = &self.dims;
        crate::walking::stance(foot, d.wheel_axle(), d.r11, foot_x, theta)
    }

    /// World heights of the four feet (LF, LR, RF, RR), m, at crank angle θ (rad) with
    /// `support` on the ground.
    ///
    /// # Errors
    /// As [`Self::frame_pose`].
    pub fn foot_heights(&self, support: Leg, theta: f64) -> Result<[f64; 4]> {
        self.foot_heights_of(&self.feet_in_frame(theta)?, support, theta)
    }

    /// [`Self::foot_heights`] from the feet already posed in the frame.
    fn foot_heights_of(&self, feet: &[Vec2; 4], support: Leg, theta: f64) -> Result<[f64; 4]> {
        let pose = self.frame_pose_on(feet[support.index()], theta, 0.0)?;
        Ok(feet.map(|f| pose.world(f).y))
    }

    /// The support foot at crank angle θ (rad): the one that lets every other foot stand on or above the
    /// ground (the largest lowest clearance of the others). A foot that cannot stand with
    /// the wheel on the ground (closer to the wheel axle than the wheel radius) is no
    /// candidate.
    ///
    /// # Errors
    /// As [`Self::frame_pose`]; [`Error::ClosureFailed`] only when no foot can stand.
    pub fn support_leg(&self, theta: f64) -> Result<Leg> {
        let mut best: Option<(Leg, f64)> = None;
        let mut refused = None;
        let feet = self.feet_in_frame(theta)?;
        for s in Leg::ALL {
            let h = match self.foot_heights_of(&feet, s, theta) {
                Ok(h) => h,
                Err(e @ Error::ClosureFailed { .. }) => {
                    refused = Some(e);
                    continue;
                }
                Err(e) => return Err(e),
            };
            let min_other = Leg::ALL
                .iter()
                .filter(|&&l| l != s)
                .map(|l| h[l.index()])
                .fold(f64::INFINITY, f64::min);
            if best.is_none_or(|(_, b)| min_other > b) {
                best = Some((s, min_other));
            }
        }
        match (best, refused) {
            (Some((leg, _)), _) => Ok(leg),
            (None, Some(e)) => Err(e),
            // Not reached: every candidate either stands or is refused with its error.
            (None, None) => Err(Error::ClosureFailed {
                theta,
                loop_index: 0,
                residual: 0.0,
                iterations: 0,
                joints: Vec::new(),
            }),
        }
    }

    /// Mass properties of the 28 bodies under the mass assumptions (kg, centre of gravity
    /// in the body frame in m, kg·m² about it), indexed as [`bodies`].
    pub fn masses(&self) -> Vec<MassProperties> {
        let d = &self.dims;
        let m = &self.mass;
        let lin = m.wood_density * m.bar_section;
        let bar = |from: Vec2, to: Vec2| {
            MassProperties::uniform_bar(lin * (to - from).norm(), from, to).unwrap_or_default()
        };
        let mut out = vec![MassProperties::massless(); bodies::COUNT];
        out[bodies::FRAME] = MassProperties {
            mass: m.carriage_mass,
            cg: m.carriage_cg,
            inertia: m.carriage_mass * m.carriage_gyration_radius.powi(2),
        };
        let mut pins: Vec<f64> = Vec::new();
        for p in self.arrangement.phases() {
            if !pins
                .iter()
                .any(|q| ((q - p + PI).rem_euclid(2.0 * PI) - PI).abs() < 1e-9)
            {
                pins.push(p);
            }
        }
        let crank_bars: Vec<MassProperties> = pins
            .iter()
            .map(|&p| bar(Vec2::zeros(), Vec2::new(p.cos(), p.sin()) * d.r2))
            .collect();
        out[bodies::CRANK] = MassProperties::combine(&crank_bars);
        let wheel_mass = m.wheels * m.wood_density * PI * d.r11 * d.r11 * m.wheel_thickness;
        out[bodies::WHEEL] = MassProperties {
            mass: wheel_mass,
            cg: Vec2::zeros(),
            inertia: 0.5 * wheel_mass * d.r11 * d.r11,
        };
        for leg in Leg::ALL {
            let k = leg.index();
            let x = |l: f64| Vec2::new(l, 0.0);
            let f_local = d.leg().f_local(leg.side().into());
            let foot_local = self.foot_local(leg);
            out[bodies::leg_link(k, 3)] = bar(Vec2::zeros(), x(d.r3));
            out[bodies::leg_link(k, 4)] = MassProperties::combine(&[
                bar(Vec2::zeros(), x(d.r4)),
                bar(Vec2::zeros(), f_local),
            ]);
            out[bodies::leg_link(k, 5)] = bar(Vec2::zeros(), x(d.r5));
            out[bodies::leg_link(k, 6)] = bar(Vec2::zeros(), x(d.r6));
            out[bodies::leg_link(k, 7)] = bar(Vec2::zeros(), x(d.r8));
            out[bodies::leg_link(k, 8)] = MassProperties::combine(&[
                bar(Vec2::zeros(), x(d.r9)),
                bar(Vec2::zeros(), foot_local),
            ]);
        }
        out
    }

    /// Local coordinates of leg `leg`'s foot on its link 8, m.
    pub fn foot_local(&self, leg: Leg) -> Vec2 {
        self.dims.leg().foot_local(leg.side().into())
    }

    /// The topology of the whole machine: 28 links, 39 revolute pairs and 1 rolling pair.
    pub fn topology(&self) -> Topology {
        // Per leg: b (3 bodies), d (3), e (3) multiple joints, c, f, g; plus the crank
        // bearing a, the wheel axle, the support foot and the rolling wheel.
        let mut t = Topology::new(bodies::COUNT, 0, 0);
        for _ in Leg::ALL {
            t = t
                .with_multiple_joint(3)
                .with_multiple_joint(3)
                .with_multiple_joint(3)
                .with_pairs(3);
        }
        t.with_pairs(1 + 1 + 1).with_pairs(1)
    }

    /// Builds the machine's linkage with foot `support` pinned to the ground at
    /// x = `foot_x`, assembled near crank angle `theta` with the given wheel angle (rad,
    /// absolute). The input is the crank angle relative to the frame.
    ///
    /// # Errors
    /// The builder's and solver's errors.
    pub fn linkage(
        &self,
        support: Leg,
        theta: f64,
        foot_x: f64,
        wheel_angle: f64,
    ) -> Result<SupportLinkage> {
        let d = &self.dims;
        let pose = self.frame_pose(support, theta, foot_x)?;
        let psi = pose.pitch;
        let mut b = PlanarBuilder::new();
        let frame = b.body("frame+carriage", psi);
        let crank = b.body("crank", psi + theta);
        let wheel = b.body("wheel", wheel_angle);
        let g = BodyId::GROUND;
        let input = b.revolute(frame, Vec2::zeros(), crank, Vec2::zeros());
        let axle = d.wheel_axle();
        b.revolute(frame, axle, wheel, Vec2::zeros());
        let centre = pose.world(axle);
        b.rolling(
            g,
            Vec2::zeros(),
            Vec2::new(1.0, 0.0),
            wheel,
            Vec2::zeros(),
            d.r11,
            centre.x + d.r11 * wheel_angle,
        );
        let leg_dims = d.leg();
        let mut foot_joint = None;
        for leg in Leg::ALL {
            let label = format!("{} ", leg.abbreviation());
            let mount = LegMount {
                frame,
                crank,
                mirror: leg.side().into(),
                crank_phase: self.arrangement.phases()[leg.index()],
                frame_angle: psi,
                hip_angle: 0.0,
                label: &label,
            };
            let links = add_jansen_leg(&mut b, &leg_dims, &mount, theta)?;
            if leg == support {
                foot_joint =
                    Some(b.revolute(g, Vec2::new(foot_x, 0.0), links.foot.body, links.foot.local));
            }
        }
        b.input(input, theta);
        let linkage = b.build()?;
        Ok(SupportLinkage {
            linkage,
            support,
            foot_x,
            foot_joint: foot_joint.unwrap_or(JointId::new(usize::MAX)),
        })
    }
}

/// The machine's linkage for one support foot.
#[derive(Debug, Clone)]
pub struct SupportLinkage {
    /// The single-DOF linkage (28 bodies).
    pub linkage: PlanarLinkage,
    /// The foot pinned to the ground.
    pub support: Leg,
    /// Where it is pinned, m.
    pub foot_x: f64,
    /// The foot's ground joint.
    pub foot_joint: JointId,
}
