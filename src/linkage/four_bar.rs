//! The four-bar linkage in closed form.

use crate::error::{finite, positive, Error};
use crate::kinematics::{BodyKinematics, Configuration};
use crate::linkage::dyad::{small_atan2, wrap};
use crate::linkage::{JointId, JointKind, JointView, Linkage};
use crate::math::{perp, sin_cos, Vec2};
use crate::Result;

/// Which of the two assemblies of a four-bar (or slider-crank) at one input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Assembly {
    /// Four-bar: joint C on the left of the line B → D (above the ground at θ = 0).
    /// Slider-crank: slider on the +x side of the crank pin.
    #[default]
    Open,
    /// The mirror assembly.
    Crossed,
}

impl Assembly {
    pub(crate) fn sign(self) -> f64 {
        match self {
            Assembly::Open => 1.0,
            Assembly::Crossed => -1.0,
        }
    }
}

/// Grashof classification of a four-bar with input link r2, coupler r3, output r4,
/// ground r1.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GrashofClass {
    /// s + l < p + q, the input is the shortest link: the crank turns fully, the output rocks.
    CrankRocker,
    /// s + l < p + q, the ground is the shortest: both side links turn fully.
    DoubleCrank,
    /// s + l < p + q, the coupler is the shortest: both side links rock, the coupler turns.
    DoubleRocker,
    /// s + l < p + q, the output is the shortest: the input rocks, the output turns fully.
    RockerCrank,
    /// s + l = p + q: the linkage can fold flat (change point).
    ChangePoint,
    /// s + l > p + q: no link turns fully relative to another (triple rocker).
    NonGrashof,
}

/// Range of the input angle θ over which a four-bar assembles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InputRange {
    /// Every θ.
    FullTurn,
    /// θ ∈ [min_abs, max_abs] ∪ [−max_abs, −min_abs], rad, with 0 ≤ min_abs ≤ max_abs ≤ π.
    Limited {
        /// Smallest |θ|, rad.
        min_abs: f64,
        /// Largest |θ|, rad.
        max_abs: f64,
    },
}

/// A four-bar: ground pivots A = (0, 0) and D = (r1, 0), crank A→B (r2, angle θ), coupler
/// B→C (r3), rocker D→C (r4), solved in closed form.
///
/// Bodies: 0 ground, 1 crank (origin A, x axis along A→B), 2 coupler (origin B, along
/// B→C), 3 rocker (origin D, along D→C). Coordinates q = (θ, φ₃, φ₄).
///
/// # Example
/// ```
/// use linkdyn::{FourBar, Assembly, GrashofClass, Linkage};
/// let fb = FourBar::new(0.10, 0.03, 0.09, 0.07, Assembly::Open)?;
/// assert_eq!(fb.grashof(), GrashofClass::CrankRocker);
/// let c = fb.solve_new(1.0)?;
/// assert!(c.body(3).h.abs() < 1.0);
/// # Ok::<(), linkdyn::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FourBar {
    /// Ground link A→D, m.
    pub r1: f64,
    /// Input crank A→B, m.
    pub r2: f64,
    /// Coupler B→C, m.
    pub r3: f64,
    /// Output rocker D→C, m.
    pub r4: f64,
    /// Which assembly.
    pub assembly: Assembly,
    /// |sin(φ₃ − φ₄)| below which the position is reported as a toggle. Default 1e-9.
    pub toggle_limit: f64,
}

const NAMES: [&str; 4] = ["ground", "crank", "coupler", "rocker"];

impl FourBar {
    /// A four-bar with the given lengths (m) and assembly.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a length that is not finite and positive.
    pub fn new(r1: f64, r2: f64, r3: f64, r4: f64, assembly: Assembly) -> Result<Self> {
        for (name, v) in [
            ("r1 (ground)", r1),
            ("r2 (crank)", r2),
            ("r3 (coupler)", r3),
            ("r4 (rocker)", r4),
        ] {
            positive(|| format!("four-bar {name}"), v)?;
        }
        Ok(Self {
            r1,
            r2,
            r3,
            r4,
            assembly,
            toggle_limit: 1e-9,
        })
    }

    /// Grashof class of the linkage (input r2, coupler r3, output r4, ground r1).
    pub fn grashof(&self) -> GrashofClass {
        let mut l = [self.r1, self.r2, self.r3, self.r4];
        l.sort_by(f64::total_cmp);
        let (s, big, p, q) = (l[0], l[3], l[1], l[2]);
        let lhs = s + big;
        let rhs = p + q;
        let eps = 1e-12 * rhs;
        if (lhs - rhs).abs() <= eps {
            return GrashofClass::ChangePoint;
        }
        if lhs > rhs {
            return GrashofClass::NonGrashof;
        }
        if s == self.r2 {
            GrashofClass::CrankRocker
        } else if s == self.r1 {
            GrashofClass::DoubleCrank
        } else if s == self.r3 {
            GrashofClass::DoubleRocker
        } else {
            GrashofClass::RockerCrank
        }
    }

    /// The range of input angles at which the linkage assembles.
    pub fn input_range(&self) -> InputRange {
        let (r1, r2, r3, r4) = (self.r1, self.r2, self.r3, self.r4);
        let k = 2.0 * r1 * r2;
        let cos_min = (r1 * r1 + r2 * r2 - (r3 + r4).powi(2)) / k;
        let cos_max = (r1 * r1 + r2 * r2 - (r3 - r4).powi(2)) / k;
        if cos_min <= -1.0 && cos_max >= 1.0 {
            InputRange::FullTurn
        } else {
            InputRange::Limited {
                min_abs: cos_max.clamp(-1.0, 1.0).acos(),
                max_abs: cos_min.clamp(-1.0, 1.0).acos(),
            }
        }
    }

    /// Transmission angle μ (rad, in [0, π]) between coupler and rocker at input `theta`.
    ///
    /// # Errors
    /// [`Error::ClosureFailed`] where the linkage does not assemble.
    pub fn transmission_angle(&self, theta: f64) -> Result<f64> {
        let (_, _, phi3, phi4) = self.positions(theta)?;
        let mut mu = (phi3 - phi4).rem_euclid(2.0 * std::f64::consts::PI);
        if mu > std::f64::consts::PI {
            mu = 2.0 * std::f64::consts::PI - mu;
        }
        Ok(mu)
    }

    /// B, C, φ₃, φ₄ at θ.
    fn positions(&self, theta: f64) -> Result<(Vec2, Vec2, f64, f64)> {
        let (_, b, c, _) = self.pins(theta)?;
        let d = Vec2::new(self.r1, 0.0);
        let phi3 = (c.y - b.y).atan2(c.x - b.x);
        let phi4 = (c.y - d.y).atan2(c.x - d.x);
        Ok((b, c, phi3, phi4))
    }

    /// The crank's unit vector e₂ = (cos θ, sin θ) and the pins B, C at θ: one sin/cos,
    /// one division and one square root on the dependency chain. With e = D − B and
    /// q = 1/|e|², C = B + α e + β e⊥, α = (r₃² − r₄² + |e|²)·q/2, β = ±√(r₃² q − α²)
    /// (the circle intersection scaled by |e|, which needs no √|e|). Also returns β and q.
    // Always inlined: as a call, its `Result` goes through memory on the solve's chain.
    #[inline(always)]
    fn pins(&self, theta: f64) -> Result<(Vec2, Vec2, Vec2, (f64, f64))> {
        finite(|| "four-bar input θ".into(), theta)?;
        let (sn, cs) = sin_cos(theta);
        let e2 = Vec2::new(cs, sn);
        let b = e2 * self.r2;
        let e = Vec2::new(self.r1, 0.0) - b;
        let dist_sq = e.norm_squared();
        let q = 1.0 / dist_sq;
        let r3_sq = self.r3 * self.r3;
        let alpha = (r3_sq - self.r4 * self.r4 + dist_sq) * (0.5 * q);
        let beta_sq = r3_sq * q - alpha * alpha;
        if beta_sq.is_nan() || beta_sq < 0.0 || dist_sq == 0.0 {
            return Err(Error::ClosureFailed {
                theta,
                loop_index: 0,
                residual: if beta_sq.is_nan() {
                    f64::INFINITY
                } else {
                    (-beta_sq * dist_sq).max(0.0).sqrt()
                },
                iterations: 0,
                joints: Vec::new(),
            });
        }
        let beta = self.assembly.sign() * beta_sq.sqrt();
        let c = b + e * alpha + perp(e) * beta;
        Ok((e2, b, c, (beta, q)))
    }
}

/// Solves i(a·x·e_a − b·y·e_b) = A for real x, y, with e_a, e_b the unit vectors
/// e^{iφa}, e^{iφb} (the structure of the four-bar's first- and second-order loop
/// equations): x = −A·e_b / (a sin(φa − φb)), y = −A·e_a / (b sin(φa − φb)), given
/// `ka` = 1/(a sin(φa − φb)) and `kb` = 1/(b sin(φa − φb)) (shared by both orders).
fn solve_pair(ka: f64, ea: Vec2, kb: f64, eb: Vec2, rhs: Vec2) -> (f64, f64) {
    (-rhs.dot(&eb) * ka, -rhs.dot(&ea) * kb)
}

/// The angles of the coupler's and the rocker's unit vectors (cos φ, sin φ) = `e3`, `e4`,
/// in [−π, π]: increments on the previous solution's angles and rotations where `config`
/// has them (a series instead of a full atan2 for a small step), else atan2.
#[inline]
fn angles_of(e3: Vec2, e4: Vec2, config: &Configuration) -> (f64, f64) {
    if config.is_solved() {
        let r = config.rotations();
        let ((s3, c3), (s4, c4)) = (r[2], r[3]);
        // The common case, both bodies at once (two-lane arithmetic, one division): the
        // series of small_atan2 with no wrap, exactly as `angle_slow` computes each.
        // Everything else is out of line, so that its calls (atan2, floor) do not make the
        // solve spill its registers on every call.
        let y = Vec2::new(e3.y * c3 - e3.x * s3, e4.y * c4 - e4.x * s4);
        let x = Vec2::new(e3.x * c3 + e3.y * s3, e4.x * c4 + e4.y * s4);
        if x.x > 0.0 && x.y > 0.0 && y.x.abs() < 0.01 * x.x && y.y.abs() < 0.01 * x.y {
            let t = y.component_div(&x);
            let t2 = t.component_mul(&t);
            let c = |v: f64| Vec2::new(v, v);
            let series = c(1.0 / 7.0) - t2 * (1.0 / 9.0);
            let series = c(0.2) - t2.component_mul(&series);
            let series = c(1.0 / 3.0) - t2.component_mul(&series);
            let series = t.component_mul(&(c(1.0) - t2.component_mul(&series)));
            let a = Vec2::new(config.body(2).angle, config.body(3).angle) + series;
            if a.x.abs() <= std::f64::consts::PI && a.y.abs() <= std::f64::consts::PI {
                return (a.x, a.y);
            }
        }
    }
    (angle_slow(e3, config, 2), angle_slow(e4, config, 3))
}

/// One angle of [`angles_of`] in full: wrap(previous + small_atan2(…)), or atan2 without a previous
/// solution.
#[cold]
#[inline(never)]
fn angle_slow(e: Vec2, config: &Configuration, body: usize) -> f64 {
    if config.is_solved() {
        let (s0, c0) = config.rotations()[body];
        let prev = config.body(body).angle;
        wrap(prev + small_atan2(e.y * c0 - e.x * s0, e.x * c0 + e.y * s0))
    } else {
        e.y.atan2(e.x)
    }
}

/// The N slots (bodies: 4, coordinates: 3) of a four-bar's configuration.
///
/// # Panics
/// If the configuration was not made for a four-bar: unreachable, as
/// [`FourBar::solve`] checks the shape first.
#[inline]
fn slots<T, const N: usize>(s: &mut [T]) -> &mut [T; N] {
    let n = s.len();
    match s.try_into() {
        Ok(slots) => slots,
        Err(_) => wrong_size(N, n),
    }
}

#[cold]
#[inline(never)]
fn wrong_size(expected: usize, found: usize) -> ! {
    panic!("a four-bar configuration has {expected} slots here, this one {found}")
}

impl Linkage for FourBar {
    fn body_count(&self) -> usize {
        4
    }

    /// A (ground–crank, the input), B (crank–coupler), C (coupler–rocker), D
    /// (rocker–ground), in the bodies' frames described on [`FourBar`].
    fn joints(&self) -> Vec<JointView> {
        let x = |l: f64| Vec2::new(l, 0.0);
        let pin = |a, point_a, b, point_b| JointView {
            a,
            point_a,
            b,
            point_b,
            kind: JointKind::Revolute,
        };
        vec![
            pin(0, Vec2::zeros(), 1, Vec2::zeros()),
            pin(1, x(self.r2), 2, Vec2::zeros()),
            pin(2, x(self.r3), 3, x(self.r4)),
            pin(0, x(self.r1), 3, Vec2::zeros()),
        ]
    }

    fn input_joint(&self) -> Option<JointId> {
        Some(JointId::new(0))
    }

    fn body_name(&self, index: usize) -> &str {
        NAMES[index]
    }

    fn coordinate_count(&self) -> usize {
        3
    }

    fn solve(&self, theta: f64, config: &mut Configuration) -> Result<()> {
        config.check_shape(4, 3, "FourBar::solve")?;
        let (e2, b, c, (beta, q)) = self.pins(theta)?;
        let (r3, r4) = (self.r3, self.r4);
        let (inv_r3, inv_r4) = (1.0 / r3, 1.0 / r4);
        let d = Vec2::new(self.r1, 0.0);
        let (e3, e4) = ((c - b) * inv_r3, (c - d) * inv_r4);
        // sin(φ₃ − φ₄) = e₄ × e₃ = −β/(q r₃ r₄) (C − D = C − B − e), so 1/(r₃ sin μ) and
        // 1/(r₄ sin μ) follow from 1/β right after its square root.
        let s34 = -beta * (inv_r3 * inv_r4) / q;
        if s34.abs() < self.toggle_limit {
            return Err(Error::Singular {
                theta,
                condition: 1.0 / s34.abs(),
                limit: 1.0 / self.toggle_limit,
                loop_index: 0,
            });
        }
        let kq = -q / beta;
        let (k3, k4) = (r4 * kq, r3 * kq);
        // First order: i(r3 h3 e3 − r4 h4 e4) = −i r2 e2.
        let (h3, h4) = solve_pair(k3, e3, k4, e4, -perp(b));
        // Second order: i(r3 h3′ e3 − r4 h4′ e4) = r2 e2 + r3 h3² e3 − r4 h4² e4.
        let rhs = b + e3 * (r3 * h3 * h3) - e4 * (r4 * h4 * h4);
        let (h3p, h4p) = solve_pair(k3, e3, k4, e4, rhs);
        let (phi3, phi4) = angles_of(e3, e4, config);
        // x · 0 is 0 for every finite x and NaN for ±∞ or NaN: one test for all outputs
        // (an overflow, a length of 1e300 say, is an error, not a configuration of ∞).
        // (In pairs, as the two-lane vector arithmetic it compiles to.)
        let pair = |x: f64, y: f64| Vec2::new(x, y) * 0.0;
        let zero = pair(phi3, phi4) + pair(h3, h4) + pair(h3p, h4p) + b * 0.0;
        if zero.x + zero.y != 0.0 {
            config.invalidate();
            return Err(Error::NonFinite {
                what: "kinematic coefficients",
                t: f64::NAN,
                theta,
                omega: f64::NAN,
            });
        }
        let parts = config.solver_parts();
        let ([q, q_h, q_h_prime], [ground, crank, coupler, rocker]) = (
            [parts.q, parts.q_h, parts.q_h_prime].map(slots),
            slots(parts.bodies),
        );
        *q = [theta, phi3, phi4];
        *q_h = [1.0, h3, h4];
        *q_h_prime = [0.0, h3p, h4p];
        *ground = BodyKinematics::default();
        *crank = BodyKinematics {
            angle: theta,
            h: 1.0,
            ..Default::default()
        };
        *coupler = BodyKinematics::on_crank_pin(phi3, h3, h3p, b);
        *rocker = BodyKinematics {
            angle: phi4,
            h: h4,
            h_prime: h4p,
            origin: d,
            ..Default::default()
        };
        let rot = |e: Vec2| (e.y, e.x);
        *slots(parts.rotations) = [(0.0, 1.0), rot(e2), rot(e3), rot(e4)];
        config.mark_solved_as_written(theta);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every slot but the angles (which are increments on the previous solution's, or
    /// atan2 without one) bit for bit, the angles to 1e-14 rad.
    fn assert_same(a: &Configuration, b: &Configuration) {
        assert_eq!(a.coordinates_h(), b.coordinates_h());
        assert_eq!(a.coordinates_h_prime(), b.coordinates_h_prime());
        for (x, y) in a.coordinates().iter().zip(b.coordinates()) {
            assert!((x - y).abs() < 1e-14, "{x} vs {y}");
        }
        for (k, (x, y)) in a.bodies().iter().zip(b.bodies()).enumerate() {
            let angle_free = |b: &BodyKinematics| BodyKinematics { angle: 0.0, ..*b };
            assert_eq!(angle_free(x), angle_free(y), "body {k}");
            assert!((x.angle - y.angle).abs() < 1e-14, "body {k}");
            assert_eq!(a.rotation(k), b.rotation(k), "rotation of body {k}");
        }
    }

    #[test]
    fn paired_angle_increments_are_bit_for_bit_the_one_at_a_time_ones() {
        let fb = FourBar::new(0.10, 0.03, 0.09, 0.07, Assembly::Open).expect("valid");
        let mut cfg = fb.solve_new(0.0).expect("solves");
        let (mut fast, mut slow) = (0, 0);
        // Steps from 1e-6 rad to 0.2 rad: small ones take the series, large ones atan2.
        for k in 0..2000 {
            let theta = 0.1 * k as f64 * (1.0 + (k % 7) as f64);
            fb.solve(theta, &mut cfg).expect("solves");
            for step in [1e-6, 1e-3, 6e-3, 0.05, 0.2] {
                let (_, b, c, _) = fb.pins(theta + step).expect("assembles");
                let e3 = (c - b) / fb.r3;
                let e4 = (c - Vec2::new(fb.r1, 0.0)) / fb.r4;
                let paired = angles_of(e3, e4, &cfg);
                let single = (angle_slow(e3, &cfg, 2), angle_slow(e4, &cfg, 3));
                assert_eq!(
                    (paired.0.to_bits(), paired.1.to_bits()),
                    (single.0.to_bits(), single.1.to_bits()),
                    "θ = {theta}, step {step}"
                );
                let increment = (paired.0 - cfg.body(2).angle).abs();
                if increment < 0.009 {
                    fast += 1;
                } else {
                    slow += 1;
                }
            }
        }
        assert!(fast > 1000 && slow > 1000, "{fast} series, {slow} atan2");
    }

    #[test]
    fn a_configuration_scribbled_on_by_another_solver_is_rewritten_in_full() {
        let fb = FourBar::new(0.10, 0.03, 0.09, 0.07, Assembly::Open).expect("valid");
        let mut cfg = fb.solve_new(0.3).expect("solves");
        let parts = cfg.parts_mut();
        let junk = BodyKinematics {
            angle: 9.0,
            h: -7.0,
            h_prime: 5.0,
            origin: Vec2::new(1.0, 2.0),
            origin_h: Vec2::new(3.0, 4.0),
            origin_h_prime: Vec2::new(5.0, 6.0),
        };
        parts.bodies.fill(junk);
        parts.q.fill(8.0);
        parts.q_h.fill(8.0);
        parts.q_h_prime.fill(8.0);
        fb.solve(0.7, &mut cfg).expect("solves");
        assert_same(&cfg, &fb.solve_new(0.7).expect("solves"));
    }

    #[test]
    fn another_four_bar_reusing_a_configuration_gets_its_own_ground_pivot() {
        let a = FourBar::new(0.10, 0.03, 0.09, 0.07, Assembly::Open).expect("valid");
        let b = FourBar::new(0.11, 0.03, 0.09, 0.07, Assembly::Open).expect("valid");
        let mut cfg = a.solve_new(0.5).expect("solves");
        b.solve(0.5, &mut cfg).expect("solves");
        assert_eq!(cfg.body(3).origin, Vec2::new(0.11, 0.0));
        assert_same(&cfg, &b.solve_new(0.5).expect("solves"));
        // And back, stepping on from that solution.
        a.solve(0.501, &mut cfg).expect("solves");
        assert_same(&cfg, &a.solve_new(0.501).expect("solves"));
    }
}
