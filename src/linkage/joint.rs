//! Joints as the solver sees them: the kinds of pair, and each joint's two sides (a point on a body, moving along a guide for
//! prismatic and rolling pairs) with the world position of a side and its θ-derivatives.

#[cfg(doc)]
use super::PlanarLinkage;
use crate::kinematics::BodyKinematics;
use crate::math::{perp, rotate_sc, Vec2};

/// The kind of a pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointKind {
    /// Revolute pair: the two points coincide.
    Revolute,
    /// Prismatic pair: the point on body b slides along the line through the point on body a
    /// with direction `direction` (unit, body a's frame); the two bodies keep their relative
    /// angle. `slide` is the displacement, m, along the line.
    Prismatic {
        /// Unit direction of the guide line in body a's frame.
        direction: Vec2,
    },
    /// Rolling without slip of a disc (body b, centre at its point, `radius` m) on a straight
    /// line of body a (through a's point, with unit `direction`; the disc lies on the left
    /// of the direction). The contact sits at `contact_at_zero − radius·(φ_b − φ_a)` along
    /// the line.
    Rolling {
        /// Unit direction of the line in body a's frame.
        direction: Vec2,
        /// Disc radius, m.
        radius: f64,
        /// Position of the contact along the line when φ_b − φ_a = 0, m.
        contact_at_zero: f64,
    },
}

/// A joint as seen from outside: its two bodies and the points on them.
#[derive(Debug, Clone, PartialEq)]
pub struct JointView {
    /// Body a (the guide or line body for prismatic and rolling pairs).
    pub a: usize,
    /// Point on body a, body a's frame, m.
    pub point_a: Vec2,
    /// Body b.
    pub b: usize,
    /// Point on body b, body b's frame, m.
    pub point_b: Vec2,
    /// The kind of pair.
    pub kind: JointKind,
}

/// A linear function of q: c0 + Σ coef·q[index].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Affine {
    pub(super) c0: f64,
    pub(super) terms: [(usize, f64); 2],
    pub(super) len: usize,
}

impl Affine {
    pub(super) const ZERO: Affine = Affine {
        c0: 0.0,
        terms: [(0, 0.0); 2],
        len: 0,
    };
    pub(super) fn eval(&self, q: &[f64]) -> f64 {
        self.terms[..self.len]
            .iter()
            .fold(self.c0, |s, &(i, c)| s + c * q[i])
    }
    pub(super) fn rate(&self, qd: &[f64]) -> f64 {
        self.terms[..self.len]
            .iter()
            .fold(0.0, |s, &(i, c)| s + c * qd[i])
    }
}

/// One side of a joint: a point p0 + λ(q)·w on a body (λ = 0 for fixed points).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Side {
    pub(super) body: usize,
    pub(super) p0: Vec2,
    pub(super) w: Vec2,
    pub(super) lambda: Affine,
}

impl Side {
    pub(super) fn has_lambda(&self) -> bool {
        self.lambda.len > 0
    }
    pub(super) fn local(&self, q: &[f64]) -> Vec2 {
        if self.has_lambda() {
            self.p0 + self.w * self.lambda.eval(q)
        } else {
            self.p0
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub(super) struct Joint {
    pub(super) kind: JointKind,
    pub(super) sides: [Side; 2],
    /// For prismatic pairs, the angle offset δ = φ_b − φ_a and the slide's q index.
    pub(super) prismatic: Option<(f64, usize)>,
}

/// World position of a side point and its first and second θ-derivatives.
pub(super) fn side_point(
    body: &BodyKinematics,
    sd: &Side,
    sc: (f64, f64),
    q: &[f64],
    qh: &[f64],
    qhh: &[f64],
) -> (Vec2, Vec2, Vec2) {
    let arm = rotate_sc(sc, sd.local(q));
    let ap = perp(arm);
    let p = body.origin + arm;
    let mut pd = body.origin_h + ap * body.h;
    let mut pdd = body.origin_h_prime + ap * body.h_prime - arm * (body.h * body.h);
    if sd.has_lambda() {
        let u = rotate_sc(sc, sd.w);
        let (l1, l2) = (sd.lambda.rate(qh), sd.lambda.rate(qhh));
        pd += u * l1;
        pdd += perp(u) * (2.0 * body.h * l1) + u * l2;
    }
    (p, pd, pdd)
}
