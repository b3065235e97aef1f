//! The reduced Newton over what the closed form does not place: its nodes and unknowns
//! ([`Node`], [`Reduced`]), the Newton iteration on the remaining pairs' residual, and the
//! coefficients from the same Jacobian with the cluster's relative motion as the
//! θ-dependent part.

use super::{DyadScratch, Plan};
use crate::error::Error;
use crate::kinematics::Configuration;
use crate::linkage::closed_form::Context;
use crate::linkage::joint::{side_point, Side};
use crate::linkage::motion::Motion;
use crate::math::{perp, Vec2};
use crate::Result;

/// A rigid unit of the reduced Newton: the cluster (moving with the base) or one
/// remaining body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Node {
    /// The body whose pose is the node's: the base for the cluster, else the body itself.
    pub(super) body: usize,
    pub(super) cluster: bool,
    pub(super) angle_col: usize,
    /// Columns of x/scale and y/scale when the node hangs from nothing placed.
    pub(super) origin_col: Option<usize>,
    /// The revolute pair it hangs from (joint, side of the joint on this node): its
    /// origin then follows from its angle and the node it hangs from.
    pub(super) hinge: Option<(usize, usize)>,
    /// The node it hangs from; `None` for the ground (or the fixed cluster).
    pub(super) parent: Option<usize>,
}

/// The reduced Newton over what does not decompose.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Reduced {
    /// In placement order: a node comes after the node it hangs from.
    pub(super) nodes: Vec<Node>,
    /// For each body, the node that moves it (`None`: fixed).
    pub(super) node_of: Vec<Option<usize>>,
    /// q index → column of a remaining prismatic pair's slide.
    pub(super) slides: Vec<(usize, usize)>,
    /// The pairs that give equations (the hinges are satisfied by construction).
    pub(super) joints: Vec<usize>,
    /// Cluster bodies whose absolute pose the remaining joints need.
    pub(super) touched: Vec<usize>,
    pub(super) n: usize,
}

impl Plan {
    /// Newton over the remaining bodies and the base's placement, then their coefficients
    /// and every body's absolute motion.
    pub(super) fn reduced_newton(
        &self,
        cx: &Context<'_>,
        r: &Reduced,
        theta: f64,
        cfg: &Configuration,
        s: &mut DyadScratch,
    ) -> Result<()> {
        let scale = self.scale;
        // Predicted start: angles and slides, and origins, by Taylor from cfg.
        let dt = theta - cfg.theta();
        let predict = |b: usize| {
            let k = cfg.body(b);
            k.origin + k.origin_h * dt + k.origin_h_prime * (0.5 * dt * dt)
        };
        let (q0, d1, d2) = (
            cfg.coordinates(),
            cfg.coordinates_h(),
            cfg.coordinates_h_prime(),
        );
        let q_pred = |i: usize| q0[i] + (d1[i] * dt + 0.5 * d2[i] * dt * dt);
        for nd in &r.nodes {
            s.z[nd.angle_col] = q_pred(nd.body - 1);
            if let Some(oc) = nd.origin_col {
                let o = predict(nd.body);
                s.z[oc] = o.x / scale;
                s.z[oc + 1] = o.y / scale;
            }
        }
        for &(q, col) in &r.slides {
            s.z[col] = q_pred(q);
        }
        let tol = cx.tolerance;
        let mut z = std::mem::take(&mut s.z);
        let mut norm = self.reduced_residual(cx, r, &z, s);
        let mut iterations = 0;
        let outcome = loop {
            if !norm.is_finite() {
                break Err(iterations);
            }
            let piv = self.reduced_jacobian(cx, r, s);
            if norm <= tol {
                if piv.ratio > cx.singular_ratio {
                    let row = piv.weakest_row;
                    let j = r.joints[self.row_joint(cx, r, row)];
                    z_back(s, z);
                    return Err(Error::Singular {
                        theta,
                        condition: piv.ratio,
                        limit: cx.singular_ratio,
                        loop_index: cx.loop_of(&[j]),
                    });
                }
                break Ok(());
            }
            if iterations >= cx.max_iterations || !piv.ratio.is_finite() {
                break Err(iterations);
            }
            iterations += 1;
            for (x, y) in s.rhs.iter_mut().zip(&s.resid) {
                *x = -y;
            }
            s.lu.solve(&mut s.rhs, &mut s.tmp);
            let mut t = 1.0;
            let mut accepted = false;
            let mut z_try = std::mem::take(&mut s.z_try);
            for _ in 0..30 {
                for i in 0..z.len() {
                    z_try[i] = z[i] + t * s.rhs[i];
                }
                let n = self.reduced_residual(cx, r, &z_try, s);
                if n < norm || n <= tol {
                    norm = n;
                    accepted = true;
                    break;
                }
                t *= 0.5;
            }
            std::mem::swap(&mut z, &mut z_try);
            s.z_try = z_try;
            if !accepted {
                break Err(iterations);
            }
        };
        if let Err(iterations) = outcome {
            let (j, residual) = self.worst_joint(cx, r, s);
            z_back(s, z);
            return Err(Error::ClosureFailed {
                theta,
                loop_index: cx.loop_of(&[j]),
                residual,
                iterations,
                joints: Vec::new(),
            });
        }
        // s.abs holds the positions at z (the last residual evaluated z). First order.
        self.set_rates(cx, r, None, None, s);
        self.rate_residual(cx, r, s, 1);
        for (x, y) in s.rhs.iter_mut().zip(&s.resid) {
            *x = -y;
        }
        s.lu.solve(&mut s.rhs, &mut s.tmp);
        let z1 = std::mem::take(&mut s.z_try);
        let mut z1 = z1;
        z1.copy_from_slice(&s.rhs);
        self.set_rates(cx, r, Some(&z1), None, s);
        self.rate_residual(cx, r, s, 2);
        for (x, y) in s.rhs.iter_mut().zip(&s.resid) {
            *x = -y;
        }
        s.lu.solve(&mut s.rhs, &mut s.tmp);
        let z2 = std::mem::take(&mut s.rhs);
        self.set_rates(cx, r, Some(&z1), Some(&z2), s);
        // Every cluster body, absolute.
        let base = s.abs[self.base];
        for &b in &self.cluster {
            s.abs[b] = base.compose(&s.rel[b]);
        }
        s.rhs = z2;
        s.z_try = z1;
        s.z = z;
        Ok(())
    }

    fn row_joint(&self, cx: &Context<'_>, r: &Reduced, row: usize) -> usize {
        let mut at = 0;
        for (k, &j) in r.joints.iter().enumerate() {
            at += if cx.joints[j].prismatic.is_some() {
                3
            } else {
                2
            };
            if row < at {
                return k;
            }
        }
        r.joints.len().saturating_sub(1)
    }

    fn worst_joint(&self, cx: &Context<'_>, r: &Reduced, s: &DyadScratch) -> (usize, f64) {
        let mut worst = (r.joints.first().copied().unwrap_or(0), 0.0f64);
        for &j in &r.joints {
            let jt = &cx.joints[j];
            let d = self.side_world(&jt.sides[0], s) - self.side_world(&jt.sides[1], s);
            let n = d.norm();
            if n.is_nan() || n > worst.1 {
                worst = (j, n);
            }
        }
        worst
    }

    /// Absolute poses (zero rates) of the reduced bodies at z into `s.abs`, current angles
    /// and slides into `s.q`, hinge points into `s.hinge`.
    fn set_positions(&self, cx: &Context<'_>, r: &Reduced, z: &[f64], s: &mut DyadScratch) {
        let scale = self.scale;
        s.abs[0] = Motion::default();
        if self.base == 0 {
            for &b in &r.touched {
                s.abs[b] = s.rel[b];
            }
        }
        for (k, nd) in r.nodes.iter().enumerate() {
            let phi = z[nd.angle_col];
            let (sn, cs) = phi.sin_cos();
            let mut m = Motion {
                angle: phi,
                s: sn,
                c: cs,
                ..Motion::default()
            };
            match (nd.hinge, nd.origin_col) {
                (Some((j, side)), _) => {
                    let jt = &cx.joints[j];
                    let wp = self.side_world(&jt.sides[1 - side], s);
                    s.hinge[k] = wp;
                    let own = &jt.sides[side];
                    let local = if nd.cluster {
                        let rel = &s.rel[own.body];
                        rel.o + rel.rot(own.p0)
                    } else {
                        own.p0
                    };
                    m.o = wp - m.rot(local);
                }
                (None, Some(oc)) => m.o = Vec2::new(z[oc], z[oc + 1]) * scale,
                (None, None) => {}
            }
            s.abs[nd.body] = m;
            s.q[nd.body - 1] = phi;
            if nd.cluster {
                for &b in &r.touched {
                    s.abs[b] = m.compose(&s.rel[b]);
                    s.q[b - 1] = s.abs[b].angle;
                }
            }
        }
        for &(q, col) in &r.slides {
            s.q[q] = z[col];
        }
    }

    /// Rates of the reduced unknowns (z′, z″; `None` = zero) with the cluster's relative
    /// motion, into `s.abs`, `s.qh`, `s.qhh`, at the positions already in `s.abs` and `s.q`
    /// (those of the last residual evaluated, the solution's).
    fn set_rates(
        &self,
        cx: &Context<'_>,
        r: &Reduced,
        z1: Option<&[f64]>,
        z2: Option<&[f64]>,
        s: &mut DyadScratch,
    ) {
        let scale = self.scale;
        let get = |v: Option<&[f64]>, i: usize| v.map_or(0.0, |v| v[i]);
        for &(q, col) in &r.slides {
            s.qh[q] = get(z1, col);
            s.qhh[q] = get(z2, col);
        }
        if self.base == 0 {
            for &b in &r.touched {
                s.qh[b - 1] = s.abs[b].h;
                s.qhh[b - 1] = s.abs[b].hp;
            }
        }
        for nd in &r.nodes {
            let mut m = s.abs[nd.body];
            m.h = get(z1, nd.angle_col);
            m.hp = get(z2, nd.angle_col);
            match (nd.hinge, nd.origin_col) {
                (Some((j, side)), _) => {
                    let jt = &cx.joints[j];
                    let ps = &jt.sides[1 - side];
                    let pm = &s.abs[ps.body];
                    let (_, w1, w2) =
                        side_point(&pm.kinematics(), ps, (pm.s, pm.c), &s.q, &s.qh, &s.qhh);
                    let own = &jt.sides[side];
                    let (h, hp) = (m.h, m.hp);
                    if nd.cluster {
                        // o = W_p − R·r(θ), r the hinge in the base frame, moving with θ.
                        let (r0, r1, r2) = s.rel[own.body].point(own.p0);
                        let (rr, rr1, rr2) = (m.rot(r0), m.rot(r1), m.rot(r2));
                        m.oh = w1 - perp(rr) * h - rr1;
                        m.ohp = w2 - perp(rr) * hp + rr * (h * h) - perp(rr1) * (2.0 * h) - rr2;
                    } else {
                        let rl = m.rot(own.p0);
                        m.oh = w1 - perp(rl) * h;
                        m.ohp = w2 - perp(rl) * hp + rl * (h * h);
                    }
                }
                (None, Some(oc)) => {
                    m.oh = Vec2::new(get(z1, oc), get(z1, oc + 1)) * scale;
                    m.ohp = Vec2::new(get(z2, oc), get(z2, oc + 1)) * scale;
                }
                (None, None) => {}
            }
            s.abs[nd.body] = m;
            s.qh[nd.body - 1] = m.h;
            s.qhh[nd.body - 1] = m.hp;
            if nd.cluster {
                for &b in &r.touched {
                    let c = m.compose(&s.rel[b]);
                    s.abs[b] = c;
                    s.qh[b - 1] = c.h;
                    s.qhh[b - 1] = c.hp;
                }
            }
        }
    }

    fn side_world(&self, sd: &Side, s: &DyadScratch) -> Vec2 {
        let m = &s.abs[sd.body];
        m.o + m.rot(sd.local(&s.q))
    }

    /// Scaled residual at z into `s.resid`; returns its ∞-norm.
    fn reduced_residual(
        &self,
        cx: &Context<'_>,
        r: &Reduced,
        z: &[f64],
        s: &mut DyadScratch,
    ) -> f64 {
        self.set_positions(cx, r, z, s);
        let inv = 1.0 / self.scale;
        let mut row = 0;
        let mut norm = 0.0f64;
        for &j in &r.joints {
            let jt = &cx.joints[j];
            let d = (self.side_world(&jt.sides[0], s) - self.side_world(&jt.sides[1], s)) * inv;
            s.resid[row] = d.x;
            s.resid[row + 1] = d.y;
            row += 2;
            if let Some((delta, _)) = jt.prismatic {
                s.resid[row] =
                    s.abs[jt.sides[1].body].angle - s.abs[jt.sides[0].body].angle - delta;
                row += 1;
            }
        }
        for x in &s.resid[..row] {
            if x.is_nan() {
                return f64::NAN;
            }
            norm = norm.max(x.abs());
        }
        norm
    }

    /// Fills and factorises the reduced Jacobian at the positions in `s.abs`.
    fn reduced_jacobian(
        &self,
        cx: &Context<'_>,
        r: &Reduced,
        s: &mut DyadScratch,
    ) -> crate::math::Pivots {
        let inv = 1.0 / self.scale;
        s.lu.clear();
        let angle_col = |b: usize| r.node_of[b].map(|k| r.nodes[k].angle_col);
        let mut row = 0;
        for &j in &r.joints {
            let jt = &cx.joints[j];
            for (sd, sign) in [(&jt.sides[0], 1.0), (&jt.sides[1], -1.0)] {
                let m = s.abs[sd.body];
                if let Some(mut k) = r.node_of[sd.body] {
                    // Up the chain of hinges: each node's angle turns everything beyond
                    // its pivot; a free node's origin translates it.
                    let mut x = self.side_world(sd, s);
                    loop {
                        let nd = &r.nodes[k];
                        let pivot = match nd.hinge {
                            Some(_) => s.hinge[k],
                            None => s.abs[nd.body].o,
                        };
                        let t = perp(x - pivot) * (sign * inv);
                        s.lu.add(row, nd.angle_col, t.x);
                        s.lu.add(row + 1, nd.angle_col, t.y);
                        if let Some(oc) = nd.origin_col {
                            s.lu.add(row, oc, sign);
                            s.lu.add(row + 1, oc + 1, sign);
                        }
                        match (nd.hinge, nd.parent) {
                            (Some(_), Some(p)) => {
                                x = pivot;
                                k = p;
                            }
                            _ => break,
                        }
                    }
                }
                if sd.has_lambda() {
                    let u = m.rot(sd.w) * (sign * inv);
                    for &(qi, coef) in &sd.lambda.terms[..sd.lambda.len] {
                        let col = if qi < self.n_angles {
                            angle_col(qi + 1)
                        } else {
                            r.slides.iter().find(|(q, _)| *q == qi).map(|&(_, c)| c)
                        };
                        if let Some(c) = col {
                            s.lu.add(row, c, u.x * coef);
                            s.lu.add(row + 1, c, u.y * coef);
                        }
                    }
                }
            }
            row += 2;
            if jt.prismatic.is_some() {
                if let Some(c) = angle_col(jt.sides[1].body) {
                    s.lu.add(row, c, 1.0);
                }
                if let Some(c) = angle_col(jt.sides[0].body) {
                    s.lu.add(row, c, -1.0);
                }
                row += 1;
            }
        }
        s.lu.factor()
    }

    /// The θ-derivative (`order` 1) or second derivative (2) of the scaled residual with
    /// the rates now in `s`, into `s.resid`.
    fn rate_residual(&self, cx: &Context<'_>, r: &Reduced, s: &mut DyadScratch, order: usize) {
        let inv = 1.0 / self.scale;
        let mut row = 0;
        for &j in &r.joints {
            let jt = &cx.joints[j];
            let mut d = Vec2::zeros();
            for (sd, sign) in [(&jt.sides[0], 1.0), (&jt.sides[1], -1.0)] {
                let m = &s.abs[sd.body];
                let (_, p1, p2) = side_point(&m.kinematics(), sd, (m.s, m.c), &s.q, &s.qh, &s.qhh);
                d += if order == 1 { p1 } else { p2 } * sign;
            }
            s.resid[row] = d.x * inv;
            s.resid[row + 1] = d.y * inv;
            row += 2;
            if jt.prismatic.is_some() {
                let (a, b) = (&s.abs[jt.sides[0].body], &s.abs[jt.sides[1].body]);
                s.resid[row] = if order == 1 { b.h - a.h } else { b.hp - a.hp };
                row += 1;
            }
        }
    }
}

fn z_back(s: &mut DyadScratch, z: Vec<f64>) {
    s.z = z;
}
