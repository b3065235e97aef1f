//! Structural decomposition of a [`PlanarLinkage`](super::PlanarLinkage): dyads solved in
//! closed form, Newton only for what is left.
//!
//! At `build()` time the topology is read from the input joint outwards. The *base* is
//! the input joint's reference body (the ground when the input touches it); the input
//! body's pose relative to the base follows from θ alone. Then, as long as one exists, a
//! *dyad* — two unknown bodies X, Y joined by a revolute pair, X joined to a known body by
//! a revolute pair and Y by a revolute (RRR) or a prismatic pair (RRP) — is placed in
//! closed form (two circles, or a circle and a line, with the root fixed by a branch sign
//! read from the first assembly). Its velocity and acceleration coefficients come from the
//! dyad's own 2×2 linear system. Every pose in this cluster is relative to the base.
//!
//! What does not decompose (bodies outside the cluster, the joints among them, and the
//! base's own placement when it is not the ground — for instance a walking machine whose
//! frame is placed by a foot pin and a rolling wheel) is solved by a small Newton: each
//! remaining body and the cluster as a whole is a node; a node joined by a revolute pair
//! to the ground or to a placed node hangs from it (its angle is the only unknown),
//! others get a pose (x, y, φ), each remaining prismatic pair its slide. Its coefficients
//! follow from the same Jacobian with the cluster's relative motion as the θ-dependent
//! part.

mod crossing;

use super::closed_form::{Context, DyadKind, DyadStep, Slide};
use super::joint::{side_point, Joint, Side};
use super::motion::{cross, Anchor, Motion};
use crate::error::Error;
use crate::kinematics::{Configuration, DyadState, Orientation};
use crate::linkage::{BodyId, JointId, JointKind};
use crate::math::{perp, DenseLu, Vec2};
use crate::Result;
use std::f64::consts::PI;

/// The input body's pose relative to the base.
#[derive(Debug, Clone, Copy, PartialEq)]
enum InputStep {
    /// φ = σθ, the point `p_body` of the body on the point `p_base` of the base.
    Revolute {
        body: usize,
        sigma: f64,
        p_base: Vec2,
        p_body: Vec2,
    },
    /// φ = `angle`; the point `p_body + θ·w_body` of the body on `p_base + θ·w_base` of the
    /// base (one of the two w is the guide direction, the other zero).
    Slide {
        body: usize,
        angle: f64,
        p_base: Vec2,
        w_base: Vec2,
        p_body: Vec2,
        w_body: Vec2,
        q: usize,
    },
}

/// One closed-form dyad of a [`PlanarLinkage`](super::PlanarLinkage)'s solve plan, as
/// [`PlanarLinkage::branches`](super::PlanarLinkage::branches) reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DyadBranch {
    /// RRR (three revolutes) or RRP (the second body on a prismatic pair).
    pub kind: DyadKind,
    /// The revolute pair between the dyad's two bodies (C).
    pub joint: JointId,
    /// The pairs that attach it to known bodies: the first body's revolute at P, the
    /// second's revolute at Q (RRR) or its prismatic pair (RRP).
    pub pivots: [JointId; 2],
    /// The dyad's two bodies, the first one pinned at P.
    pub bodies: [BodyId; 2],
    /// The assembly mode in the reference pose.
    pub orientation: Orientation,
    /// Whether the mode was stated or read off the approximate pose.
    pub source: BranchSource,
}

/// Where a dyad's assembly mode came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BranchSource {
    /// Stated with [`PlanarBuilder::assembly`](super::PlanarBuilder::assembly) (or a model
    /// file's `assembly`).
    Stated,
    /// Read off the approximate pose the bodies' angles describe.
    Pose,
}

/// A rigid unit of the reduced Newton: the cluster (moving with the base) or one
/// remaining body.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Node {
    /// The body whose pose is the node's: the base for the cluster, else the body itself.
    body: usize,
    cluster: bool,
    angle_col: usize,
    /// Columns of x/scale and y/scale when the node hangs from nothing placed.
    origin_col: Option<usize>,
    /// The revolute pair it hangs from (joint, side of the joint on this node): its
    /// origin then follows from its angle and the node it hangs from.
    hinge: Option<(usize, usize)>,
    /// The node it hangs from; `None` for the ground (or the fixed cluster).
    parent: Option<usize>,
}

/// The reduced Newton over what does not decompose.
#[derive(Debug, Clone, PartialEq)]
struct Reduced {
    /// In placement order: a node comes after the node it hangs from.
    nodes: Vec<Node>,
    /// For each body, the node that moves it (`None`: fixed).
    node_of: Vec<Option<usize>>,
    /// q index → column of a remaining prismatic pair's slide.
    slides: Vec<(usize, usize)>,
    /// The pairs that give equations (the hinges are satisfied by construction).
    joints: Vec<usize>,
    /// Cluster bodies whose absolute pose the remaining joints need.
    touched: Vec<usize>,
    n: usize,
}

/// The decomposition found at build time.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Plan {
    base: usize,
    input: InputStep,
    steps: Vec<DyadStep>,
    /// Cluster bodies other than the base, in solve order.
    cluster: Vec<usize>,
    reduced: Option<Reduced>,
    n_angles: usize,
    scale: f64,
    /// Per dyad, whether its mode was stated.
    stated: Vec<bool>,
}

/// Scratch of the structural path.
#[derive(Debug, Clone)]
pub(super) struct DyadScratch {
    rel: Vec<Motion>,
    abs: Vec<Motion>,
    q: Vec<f64>,
    qh: Vec<f64>,
    qhh: Vec<f64>,
    lu: DenseLu,
    z: Vec<f64>,
    z_try: Vec<f64>,
    resid: Vec<f64>,
    rhs: Vec<f64>,
    tmp: Vec<f64>,
    hinge: Vec<Vec2>,
    /// Assembly mode of each dyad in this solve.
    sigma: Vec<f64>,
    /// Where a dyad's mode flipped in this solve (a change point passed), if it did.
    flip: Vec<Option<f64>>,
    /// The dyad records of this solve's solution.
    state: Vec<DyadState>,
    /// Poses of a probe solve (the cluster at another input, up to one dyad).
    probe: Vec<Motion>,
    /// The input of the solve in progress.
    theta: f64,
}

pub(super) fn wrap(a: f64) -> f64 {
    if a.abs() <= PI {
        a
    } else {
        a - (2.0 * PI) * ((a + PI) / (2.0 * PI)).floor()
    }
}

/// atan2(y, x), by its series when the angle is below 0.01 rad (error < 1e-22).
#[inline(always)]
pub(super) fn small_atan2(y: f64, x: f64) -> f64 {
    if x > 0.0 && y.abs() < 0.01 * x {
        let t = y / x;
        let t2 = t * t;
        t * (1.0 - t2 * (1.0 / 3.0 - t2 * (0.2 - t2 * (1.0 / 7.0 - t2 * (1.0 / 9.0)))))
    } else {
        y.atan2(x)
    }
}

/// A body's angle not needed on the way (NaN in `m`): from its rotation, as an increment
/// on the previous solution's `prev` angle and rotation when there is one (no atan2 of a
/// full angle); then, whichever way it came, onto the branch of its Taylor prediction from
/// the previous q, q′, q″ `rates` over `dt`.
#[inline(always)]
fn settle_angle(
    m: &mut Motion,
    dt: f64,
    incremental: bool,
    prev: f64,
    (s0, c0): (f64, f64),
    (q0, d1, d2): (f64, f64, f64),
) {
    let pred = q0 + (d1 * dt + 0.5 * d2 * dt * dt);
    if m.angle.is_nan() {
        m.angle = if incremental {
            prev + small_atan2(m.s * c0 - m.c * s0, m.c * c0 + m.s * s0)
        } else {
            m.s.atan2(m.c)
        };
    }
    m.angle = pred + wrap(m.angle - pred);
}

/// 0 when the angle, its coefficients and the origin's are finite, else NaN: x·0 is 0 for
/// a finite x (a sum of the values themselves could overflow).
#[inline(always)]
fn non_finite(m: &Motion) -> f64 {
    let v = m.o * 0.0 + m.oh * 0.0 + m.ohp * 0.0;
    (m.angle * 0.0 + m.h * 0.0) + (m.hp * 0.0 + v.x) + v.y
}

fn non_finite_error(theta: f64) -> Error {
    Error::NonFinite {
        what: "kinematic coefficients",
        t: f64::NAN,
        theta,
        omega: f64::NAN,
    }
}

impl Context<'_> {
    fn loop_of(&self, joints: &[usize]) -> usize {
        self.loop_cut_joints
            .iter()
            .position(|c| joints.contains(c))
            .unwrap_or(0)
    }
}

impl Plan {
    /// Reads the decomposition off the topology and the branch signs off the solved
    /// reference `reference`. `None` when nothing decomposes (plain Newton is as good).
    pub(super) fn new(cx: &Context<'_>, reference: &Configuration) -> Option<Plan> {
        let nb = cx.n_bodies;
        let (base, input) = input_step(cx)?;
        let input_body = match input {
            InputStep::Revolute { body, .. } | InputStep::Slide { body, .. } => body,
        };
        let mut known = vec![false; nb];
        known[base] = true;
        known[input_body] = true;
        let mut used = vec![false; cx.joints.len()];
        used[cx.input_joint] = true;
        let mut adjacency: Vec<Vec<usize>> = vec![Vec::new(); nb];
        for (j, jt) in cx.joints.iter().enumerate() {
            adjacency[jt.sides[0].body].push(j);
            adjacency[jt.sides[1].body].push(j);
        }
        let mut steps = Vec::new();
        let mut cluster = vec![input_body];
        while let Some((js, bs, step)) = next_dyad(cx, reference, base, &known, &used, &adjacency) {
            let sigma = step.sigma();
            if sigma == 0.0 || sigma.is_nan() {
                return None;
            }
            for j in js {
                used[j] = true;
            }
            for b in bs {
                known[b] = true;
                cluster.push(b);
            }
            steps.push(step);
        }
        if steps.is_empty() {
            return None;
        }
        let reduced = reduced_plan(cx, base, &known, &used, &mut steps)?;
        Some(Plan {
            base,
            input,
            stated: vec![false; steps.len()],
            steps,
            cluster,
            reduced,
            n_angles: nb - 1,
            scale: cx.scale,
        })
    }

    /// Applies stated assembly modes, (middle joint, orientation) pairs; true when one
    /// differs from the mode read off the reference pose.
    ///
    /// # Errors
    /// [`Error::UnknownIndex`] for a joint that is no dyad's middle joint.
    pub(super) fn state_modes(
        &mut self,
        modes: &[(JointId, Orientation)],
        joint_count: usize,
    ) -> Result<bool> {
        let mut changed = false;
        for &(joint, orientation) in modes {
            let Some(k) = self
                .steps
                .iter()
                .position(|st| st.joints()[0] == joint.index())
            else {
                return Err(Self::not_a_dyad(joint.index(), joint_count));
            };
            let sigma = orientation.sign();
            changed |= self.steps[k].sigma() != sigma;
            self.steps[k].set_sigma(sigma);
            self.stated[k] = true;
        }
        Ok(changed)
    }

    /// The error for a stated mode on joint `joint`, which is no dyad's middle joint.
    pub(super) fn not_a_dyad(joint: usize, count: usize) -> Error {
        Error::UnknownIndex {
            kind: "dyad joint",
            index: joint,
            count,
            item:
                "PlanarBuilder::assembly (the joint is not the middle joint of a closed-form dyad)"
                    .into(),
        }
    }

    /// The dyads as [`DyadBranch`]es.
    pub(super) fn branches(&self) -> Vec<DyadBranch> {
        self.steps
            .iter()
            .zip(&self.stated)
            .map(|(st, &stated)| {
                let [joint, p, q] = st.joints();
                DyadBranch {
                    kind: st.kind(),
                    joint: JointId::new(joint),
                    pivots: [JointId::new(p), JointId::new(q)],
                    bodies: st.bodies().map(BodyId::new),
                    orientation: Orientation::from_sign(st.sigma())
                        .unwrap_or(Orientation::CounterClockwise),
                    source: if stated {
                        BranchSource::Stated
                    } else {
                        BranchSource::Pose
                    },
                }
            })
            .collect()
    }

    /// True when every coordinate follows in closed form (no reduced Newton).
    pub(super) fn is_closed_form(&self) -> bool {
        self.reduced.is_none()
    }

    pub(super) fn scratch(&self, n_bodies: usize, n_q: usize) -> DyadScratch {
        let n = self.reduced.as_ref().map_or(0, |r| r.n);
        DyadScratch {
            rel: vec![Motion::default(); n_bodies],
            abs: vec![Motion::default(); n_bodies],
            q: vec![0.0; n_q],
            qh: vec![0.0; n_q],
            qhh: vec![0.0; n_q],
            lu: DenseLu::new(n),
            z: vec![0.0; n],
            z_try: vec![0.0; n],
            resid: vec![0.0; n],
            rhs: vec![0.0; n],
            tmp: vec![0.0; n],
            hinge: vec![Vec2::zeros(); self.reduced.as_ref().map_or(0, |r| r.nodes.len())],
            sigma: self.steps.iter().map(DyadStep::sigma).collect(),
            flip: vec![None; self.steps.len()],
            state: vec![
                DyadState {
                    sigma: 0.0,
                    margin: f64::NAN,
                    rate: f64::NAN,
                    crossing: None,
                };
                self.steps.len()
            ],
            probe: vec![Motion::default(); n_bodies],
            theta: f64::NAN,
        }
    }

    /// Solves at `theta` into `cfg`, which holds the previous solution at `cfg.theta()`
    /// (the Taylor prediction from it is made here). `cfg` is written only on success,
    /// but for a non-finite result, which invalidates it.
    pub(super) fn solve(
        &self,
        cx: &Context<'_>,
        theta: f64,
        cfg: &mut Configuration,
        s: &mut DyadScratch,
    ) -> Result<()> {
        if self.reduced.is_none() {
            return self.solve_closed_form(cx, theta, cfg, s);
        }
        self.solve_scratch(cx, theta, cfg, s)?;
        self.commit(theta, cfg, s);
        Ok(())
    }

    /// [`Self::solve`] without a reduced Newton: the bodies go from the closed form
    /// straight into `cfg` (each body's previous angle and rates, which its prediction
    /// needs, are read just before they are overwritten), in one pass that also tests them
    /// for finiteness, with no copy of the solution through the scratch.
    fn solve_closed_form(
        &self,
        cx: &Context<'_>,
        theta: f64,
        cfg: &mut Configuration,
        s: &mut DyadScratch,
    ) -> Result<()> {
        let dt = theta - cfg.theta();
        let incremental = cfg.is_solved();
        self.cluster_motion(cx, theta, self.previous(cfg), s)?;
        let n = self.n_angles;
        let parts = cfg.solver_parts();
        // Without a reduced Newton the base is the ground: relative is absolute, and
        // entry 0 is the ground's identity.
        let (rel, bodies, rotations) = (
            &mut s.rel[..=n],
            &mut parts.bodies[..=n],
            &mut parts.rotations[..=n],
        );
        let (q, qh, qhh) = (
            &mut parts.q[..n],
            &mut parts.q_h[..n],
            &mut parts.q_h_prime[..n],
        );
        bodies[0] = rel[0].kinematics();
        rotations[0] = (rel[0].s, rel[0].c);
        let mut zero = 0.0;
        for k in 0..n {
            let m = &mut rel[k + 1];
            let rates = (q[k], qh[k], qhh[k]);
            settle_angle(
                m,
                dt,
                incremental,
                bodies[k + 1].angle,
                rotations[k + 1],
                rates,
            );
            zero += non_finite(m);
            bodies[k + 1] = m.kinematics();
            rotations[k + 1] = (m.s, m.c);
            (q[k], qh[k], qhh[k]) = (m.angle, m.h, m.hp);
        }
        if parts.q.len() > n {
            // The slides, which the closed form wrote to the scratch.
            parts.q[n..].copy_from_slice(&s.q[n..]);
            parts.q_h[n..].copy_from_slice(&s.qh[n..]);
            parts.q_h_prime[n..].copy_from_slice(&s.qhh[n..]);
        }
        if zero != 0.0 {
            cfg.invalidate();
            return Err(non_finite_error(theta));
        }
        self.record(theta, cfg, s);
        Ok(())
    }

    /// As [`Self::solve`], but the solution stays in the scratch (its q for
    /// [`Self::scratch_coordinates`]) until [`Self::commit`]: `cfg` is only read, except that a
    /// non-finite result invalidates it.
    pub(super) fn solve_scratch(
        &self,
        cx: &Context<'_>,
        theta: f64,
        cfg: &mut Configuration,
        s: &mut DyadScratch,
    ) -> Result<()> {
        let dt = theta - cfg.theta();
        self.cluster_motion(cx, theta, self.previous(cfg), s)?;
        if let Some(r) = &self.reduced {
            self.reduced_newton(cx, r, theta, cfg, s)?;
        }
        // One pass over the bodies, which also tests them for finiteness.
        let DyadScratch {
            rel,
            abs,
            q,
            qh,
            qhh,
            ..
        } = s;
        // Without a reduced Newton the base is the ground: relative is absolute.
        let src: &mut [Motion] = if self.reduced.is_none() { rel } else { abs };
        let incremental = cfg.is_solved();
        let previous = cfg.bodies().iter().zip(cfg.rotations()).skip(1);
        let rates = cfg
            .coordinates()
            .iter()
            .zip(cfg.coordinates_h())
            .zip(cfg.coordinates_h_prime());
        let out = q.iter_mut().zip(qh.iter_mut()).zip(qhh.iter_mut());
        let mut zero = 0.0;
        for (((m, (prev, &rotation)), ((&q0, &d1), &d2)), ((q, qh), qhh)) in
            src.iter_mut().skip(1).zip(previous).zip(rates).zip(out)
        {
            settle_angle(m, dt, incremental, prev.angle, rotation, (q0, d1, d2));
            (*q, *qh, *qhh) = (m.angle, m.h, m.hp);
            zero += non_finite(m);
        }
        if zero != 0.0 {
            cfg.invalidate();
            return Err(non_finite_error(theta));
        }
        Ok(())
    }

    /// The input and dyad records of the solution `cfg` holds, from which the next solve
    /// tells a change point passed; `None` without one of this plan's.
    #[inline]
    fn previous<'c>(&self, cfg: &'c Configuration) -> Option<(f64, &'c [DyadState])> {
        let dyads = &cfg.branch().dyads;
        (cfg.is_solved() && dyads.len() == self.steps.len()).then(|| (cfg.theta(), &dyads[..]))
    }

    /// Records the branch of the solution just written into `cfg` (its dyads' records, no
    /// Newton orientation) and marks it solved at `theta`.
    #[inline]
    fn record(&self, theta: f64, cfg: &mut Configuration, s: &DyadScratch) {
        let branch = cfg.branch_mut();
        branch.dyads.clone_from(&s.state);
        branch.jacobian_sign = 0.0;
        cfg.mark_solved_as_written(theta);
    }

    /// Writes the solution that [`Self::solve_scratch`] left in `s` into `cfg`.
    pub(super) fn commit(&self, theta: f64, cfg: &mut Configuration, s: &DyadScratch) {
        let src = if self.reduced.is_none() {
            &s.rel
        } else {
            &s.abs
        };
        let parts = cfg.solver_parts();
        // Entry 0 of `src` is the ground (the identity).
        for ((k, r), m) in parts
            .bodies
            .iter_mut()
            .zip(parts.rotations.iter_mut())
            .zip(src)
        {
            *k = m.kinematics();
            *r = (m.s, m.c);
        }
        parts.q.copy_from_slice(&s.q);
        parts.q_h.copy_from_slice(&s.qh);
        parts.q_h_prime.copy_from_slice(&s.qhh);
        self.record(theta, cfg, s);
    }

    /// The dyad records at the reference input `theta` (modes as the plan holds them),
    /// for the reference configuration, which a Newton solve found.
    pub(super) fn reference_states(
        &self,
        cx: &Context<'_>,
        theta: f64,
        s: &mut DyadScratch,
    ) -> Result<Vec<DyadState>> {
        self.cluster_motion(cx, theta, None, s)?;
        Ok(s.state.clone())
    }

    /// The dependent coordinates q of the solution in the scratch.
    pub(super) fn scratch_coordinates<'a>(&self, s: &'a DyadScratch) -> &'a [f64] {
        &s.q
    }

    /// Poses and coefficients of the cluster relative to the base, the cluster's slides
    /// into `s.q`, `s.qh`, `s.qhh` and the dyad records into `s.state`, each dyad on the
    /// mode in `s.sigma` unless its margin touched zero since `prev` (the previous input
    /// and its records): see [`crossing`].
    #[inline(always)]
    fn cluster_motion(
        &self,
        cx: &Context<'_>,
        theta: f64,
        prev: Option<(f64, &[DyadState])>,
        s: &mut DyadScratch,
    ) -> Result<()> {
        let slide = self.place_input(theta, &mut s.rel);
        write_slide(slide, s);
        s.theta = theta;
        for (k, step) in self.steps.iter().enumerate() {
            let geo = step.geometry(&s.rel);
            let margin = step.margin(&geo);
            // The mode at the previous solution (the plan's without one); a flip in this
            // solve is recorded for the probes of the dyads after this one.
            let mut sigma = prev.map_or(step.sigma(), |(_, d)| d[k].sigma);
            s.sigma[k] = sigma;
            s.flip[k] = None;
            s.state[k].crossing = None;
            if let Some((theta0, states)) = prev {
                if let Some(at) = states[k].crossing {
                    // The previous solution lies in a change point's bridge: the sides of
                    // the two inputs decide.
                    if crossing::beyond(theta0, at) != crossing::beyond(theta, at) {
                        sigma = self.cross_known(cx, k, at, s)?;
                    }
                } else if crossing::may_touch_zero(&states[k], &margin, theta - theta0) {
                    sigma = self.pass_minimum(cx, k, (theta0, theta), s)?;
                }
            }
            let mut at = None;
            let bridged = if step.relative_margin(&margin) < crossing::BRIDGE_MARGIN {
                let before = prev.map(|(t0, st)| (t0, st[k].sigma));
                let dt = prev.map_or(1.0, |(t0, _)| theta - t0);
                self.bridge(cx, k, theta, (&geo, &margin, sigma), before, dt, s)?
            } else {
                None
            };
            let slide = match bridged {
                Some((root, mode, crossing)) => {
                    sigma = mode;
                    at = Some(crossing);
                    step.place_from_root(&geo, root, &mut s.rel)
                }
                None => step.place(cx, theta, &geo, sigma, &mut s.rel)?,
            };
            write_slide(slide, s);
            s.sigma[k] = sigma;
            s.state[k] = DyadState {
                sigma,
                margin: margin.value,
                rate: margin.rate,
                crossing: at,
            };
        }
        Ok(())
    }

    /// The input body's pose relative to the base at `theta`, into `rel` (whose entry of
    /// the base is the identity: nothing writes it after [`Self::scratch`]); the input
    /// slide for a prismatic input.
    #[inline(always)]
    fn place_input(&self, theta: f64, rel: &mut [Motion]) -> Slide {
        match self.input {
            InputStep::Revolute {
                body,
                sigma,
                p_base,
                p_body,
            } => {
                let angle = sigma * theta;
                let (sn, cs) = angle.sin_cos();
                let mut m = Motion {
                    angle,
                    s: sn,
                    c: cs,
                    h: sigma,
                    ..Motion::default()
                };
                let r = m.rot(p_body);
                m.o = p_base - r;
                m.oh = -perp(r) * sigma;
                m.ohp = r;
                rel[body] = m;
            }
            InputStep::Slide {
                body,
                angle,
                p_base,
                w_base,
                p_body,
                w_body,
                q,
            } => {
                let (sn, cs) = angle.sin_cos();
                let mut m = Motion {
                    angle,
                    s: sn,
                    c: cs,
                    ..Motion::default()
                };
                m.o = p_base + w_base * theta - m.rot(p_body + w_body * theta);
                m.oh = w_base - m.rot(w_body);
                rel[body] = m;
                return Some((q, [theta, 1.0, 0.0]));
            }
        }
        None
    }

    /// Newton over the remaining bodies and the base's placement, then their coefficients
    /// and every body's absolute motion.
    fn reduced_newton(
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

/// The base (the input joint's reference body, the ground when the input touches it) and
/// the input body's motion relative to it; `None` for a rolling input.
fn input_step(cx: &Context<'_>) -> Option<(usize, InputStep)> {
    let joints = cx.joints;
    let ij = &joints[cx.input_joint];
    let (sa, sb) = (&ij.sides[0], &ij.sides[1]);
    let (base, input) = match (ij.kind, ij.prismatic) {
        (JointKind::Revolute, _) => {
            if sb.body == 0 && sa.body != 0 {
                (
                    0,
                    InputStep::Revolute {
                        body: sa.body,
                        sigma: -1.0,
                        p_base: sb.p0,
                        p_body: sa.p0,
                    },
                )
            } else {
                (
                    sa.body,
                    InputStep::Revolute {
                        body: sb.body,
                        sigma: 1.0,
                        p_base: sa.p0,
                        p_body: sb.p0,
                    },
                )
            }
        }
        (JointKind::Prismatic { direction }, Some((delta, q))) => {
            if sb.body == 0 && sa.body != 0 {
                (
                    0,
                    InputStep::Slide {
                        body: sa.body,
                        angle: -delta,
                        p_base: sb.p0,
                        w_base: Vec2::zeros(),
                        p_body: sa.p0,
                        w_body: direction,
                        q,
                    },
                )
            } else {
                (
                    sa.body,
                    InputStep::Slide {
                        body: sb.body,
                        angle: delta,
                        p_base: sa.p0,
                        w_base: direction,
                        p_body: sb.p0,
                        w_body: Vec2::zeros(),
                        q,
                    },
                )
            }
        }
        _ => return None,
    };
    Some((base, input))
}

/// The next dyad of the sequence: two unknown bodies joined by a revolute at C, the first
/// pinned to a known body, the second pinned (RRR) or guided by a prismatic pair (RRP),
/// with its assembly mode read off `reference`; its three joints and two bodies.
fn next_dyad(
    cx: &Context<'_>,
    reference: &Configuration,
    base: usize,
    known: &[bool],
    used: &[bool],
    adjacency: &[Vec<usize>],
) -> Option<([usize; 3], [usize; 2], DyadStep)> {
    let joints = cx.joints;
    // The point of body `me` at joint j and the other side.
    let ends = |j: usize, me: usize| {
        let jt = &joints[j];
        if jt.sides[0].body == me {
            (&jt.sides[0], &jt.sides[1])
        } else {
            (&jt.sides[1], &jt.sides[0])
        }
    };
    let world = |body: usize, local: Vec2| reference.body(body).point(local).position;
    'search: for (j3, jt) in joints.iter().enumerate() {
        if used[j3] || !matches!(jt.kind, JointKind::Revolute) {
            continue;
        }
        for (xs, ys) in [(0, 1), (1, 0)] {
            let (x, y) = (jt.sides[xs].body, jt.sides[ys].body);
            if known[x] || known[y] {
                continue 'search;
            }
            let (x_c, y_c) = (jt.sides[xs].p0, jt.sides[ys].p0);
            // X: a revolute to a known body at a point other than C.
            let jx = adjacency[x].iter().copied().find(|&j| {
                let (me, other) = ends(j, x);
                j != j3
                    && !used[j]
                    && matches!(joints[j].kind, JointKind::Revolute)
                    && known[other.body]
                    && (me.p0 - x_c).norm() > 0.0
            });
            let Some(jx) = jx else { continue };
            let (xm, xa) = ends(jx, x);
            let l1 = (xm.p0 - x_c).norm();
            let ex = (x_c - xm.p0) / l1;
            // Y: a revolute (RRR) at a point other than C, else a prismatic (RRP).
            let jy_r = adjacency[y].iter().copied().find(|&j| {
                let (me, other) = ends(j, y);
                j != j3
                    && j != jx
                    && !used[j]
                    && matches!(joints[j].kind, JointKind::Revolute)
                    && known[other.body]
                    && (me.p0 - y_c).norm() > 0.0
            });
            let cpos = world(x, x_c);
            let ppos = world(xa.body, xa.p0);
            if let Some(jy) = jy_r {
                let (ym, yb) = ends(jy, y);
                let l2 = (ym.p0 - y_c).norm();
                let qpos = world(yb.body, yb.p0);
                let sigma = cross(qpos - ppos, cpos - ppos).signum();
                let loop_index = cx.loop_of(&[j3, jx, jy]);
                return Some((
                    [j3, jx, jy],
                    [x, y],
                    DyadStep::Rrr {
                        x,
                        y,
                        pa: Anchor::new(xa.body, xa.p0, base),
                        pb: Anchor::new(yb.body, yb.p0, base),
                        x_c,
                        ex: ex / l1,
                        y_c,
                        ey: (y_c - ym.p0) / (l2 * l2),
                        l1,
                        l2,
                        l1_sq: l1 * l1,
                        half_k: 0.5 * (l1 * l1 - l2 * l2),
                        inv_l1l2: 1.0 / (l1 * l2),
                        sigma,
                        joints: [j3, jx, jy],
                        loop_index,
                        angles: false,
                    },
                ));
            }
            let jy_p = adjacency[y].iter().copied().find(|&j| {
                let (_, other) = ends(j, y);
                j != j3 && !used[j] && joints[j].prismatic.is_some() && known[other.body]
            });
            if let Some(jy) = jy_p {
                let pj = &joints[jy];
                let Some((delta, q)) = pj.prismatic else {
                    continue;
                };
                let (b, k, v, w, d) = guide(pj, y, y_c, delta);
                let uy = reference.body(y).angle;
                let u = crate::math::rotate(uy, w);
                let sigma = u.dot(&(cpos - ppos)).signum();
                let loop_index = cx.loop_of(&[j3, jx, jy]);
                return Some((
                    [j3, jx, jy],
                    [x, y],
                    DyadStep::Rrp {
                        x,
                        y,
                        pa: Anchor::new(xa.body, xa.p0, base),
                        x_c,
                        ex: ex / l1,
                        l1,
                        b,
                        k,
                        delta_sc: d.sin_cos(),
                        v,
                        w,
                        y_c,
                        q,
                        sigma,
                        joints: [j3, jx, jy],
                        loop_index,
                        angles: false,
                    },
                ));
            }
        }
    }
    None
}

/// The reduced Newton over what does not decompose: `Some(None)` when nothing is left
/// (the base is the ground and every body a dyad's), `None` when its equations and
/// unknowns do not match. Marks the dyads whose angles it reads on the way.
#[allow(clippy::option_option)]
fn reduced_plan(
    cx: &Context<'_>,
    base: usize,
    known: &[bool],
    used: &[bool],
    steps: &mut [DyadStep],
) -> Option<Option<Reduced>> {
    let joints = cx.joints;
    let nb = cx.n_bodies;
    let n_angles = nb - 1;
    let rest_joints: Vec<usize> = (0..joints.len()).filter(|&j| !used[j]).collect();
    let free: Vec<usize> = (1..nb).filter(|&b| !known[b]).collect();
    let reduced = if rest_joints.is_empty() && free.is_empty() && base == 0 {
        None
    } else {
        let moving_base = base != 0;
        // Candidate nodes: the cluster (when it moves) and each remaining body.
        let mut member: Vec<Option<usize>> = vec![None; nb];
        let mut cands: Vec<(usize, bool)> = Vec::new();
        if moving_base {
            cands.push((base, true));
            for (b, m) in member.iter_mut().enumerate() {
                if known[b] && b != 0 {
                    *m = Some(0);
                }
            }
        }
        for &b in &free {
            member[b] = Some(cands.len());
            cands.push((b, false));
        }
        let (nodes, node_index, hinge_used, mut col) =
            hang_nodes(joints, &rest_joints, &member, &cands);
        let node_of: Vec<Option<usize>> = member
            .iter()
            .map(|m| m.and_then(|c| node_index[c]))
            .collect();
        let mut slides = Vec::new();
        let mut rows = 0;
        let mut touched = Vec::new();
        // Of those, the ones whose angle the equations read: sides of a prismatic pair
        // (its angle row) and bodies in a slide λ(q) (a rolling contact's arc).
        let mut angled = Vec::new();
        let mut eq_joints = Vec::new();
        for &j in &rest_joints {
            let jt = &joints[j];
            if !hinge_used[j] {
                eq_joints.push(j);
                rows += 2;
                if let Some((_, q)) = jt.prismatic {
                    rows += 1;
                    slides.push((q, col));
                    col += 1;
                }
            }
            // A hinge's own side is placed through the cluster's relative motion: only
            // the side it hangs from needs an absolute pose.
            let own = nodes
                .iter()
                .find_map(|nd| nd.hinge.filter(|&(hj, _)| hj == j).map(|(_, side)| side));
            for (k, sd) in jt.sides.iter().enumerate() {
                let mut add = |b: usize, angle: bool| {
                    if b != 0 && known[b] && b != base {
                        if !touched.contains(&b) {
                            touched.push(b);
                        }
                        if angle && !angled.contains(&b) {
                            angled.push(b);
                        }
                    }
                };
                if own != Some(k) {
                    add(sd.body, jt.prismatic.is_some());
                }
                for &(qi, _) in &sd.lambda.terms[..sd.lambda.len] {
                    if qi < n_angles {
                        add(qi + 1, true);
                    }
                }
            }
        }
        if rows != col {
            return None;
        }
        // The reduced Newton reads those angles on the way: their dyads keep them
        // (the others' come from the rotations at the end).
        for st in steps.iter_mut() {
            match st {
                DyadStep::Rrr { x, y, angles, .. } | DyadStep::Rrp { x, y, angles, .. } => {
                    *angles = angled.contains(x) || angled.contains(y);
                }
            }
        }
        Some(Reduced {
            nodes,
            node_of,
            slides,
            joints: eq_joints,
            touched,
            n: col,
        })
    };
    Some(reduced)
}

/// The reduced Newton's nodes in placement order: each candidate (body, is the cluster)
/// hung by a revolute pair from the ground or a placed node where one joins them (its
/// origin follows), else given a free pose. Also each candidate's node, the pairs used
/// as hinges, and the number of columns so far.
#[allow(clippy::type_complexity)]
fn hang_nodes(
    joints: &[Joint],
    rest_joints: &[usize],
    member: &[Option<usize>],
    cands: &[(usize, bool)],
) -> (Vec<Node>, Vec<Option<usize>>, Vec<bool>, usize) {
    // Hang nodes from placed ones by revolute pairs (their origins follow), the
    // rest get a free pose.
    let mut node_index: Vec<Option<usize>> = vec![None; cands.len()];
    let mut hinge_used = vec![false; joints.len()];
    let mut nodes: Vec<Node> = Vec::new();
    let mut col = 0;
    loop {
        let mut progress = true;
        while progress {
            progress = false;
            for &j in rest_joints {
                let jt = &joints[j];
                if hinge_used[j] || !matches!(jt.kind, JointKind::Revolute) {
                    continue;
                }
                for cs in 0..2 {
                    let (cb, pb) = (jt.sides[cs].body, jt.sides[1 - cs].body);
                    let Some(c) = member[cb] else { continue };
                    let parent = match member[pb] {
                        None => None,
                        Some(p) => match node_index[p] {
                            Some(n) => Some(n),
                            None => continue,
                        },
                    };
                    if node_index[c].is_some() || member[pb] == Some(c) {
                        continue;
                    }
                    node_index[c] = Some(nodes.len());
                    nodes.push(Node {
                        body: cands[c].0,
                        cluster: cands[c].1,
                        angle_col: col,
                        origin_col: None,
                        hinge: Some((j, cs)),
                        parent,
                    });
                    col += 1;
                    hinge_used[j] = true;
                    progress = true;
                    break;
                }
            }
        }
        let Some(c) = (0..cands.len()).find(|&c| node_index[c].is_none()) else {
            break;
        };
        node_index[c] = Some(nodes.len());
        nodes.push(Node {
            body: cands[c].0,
            cluster: cands[c].1,
            angle_col: col + 2,
            origin_col: Some(col),
            hinge: None,
            parent: None,
        });
        col += 3;
    }
    (nodes, node_index, hinge_used, col)
}

/// The guide of an RRP dyad's second body Y on prismatic pair `pj` (angle offset
/// `delta`), C being Y's point `y_c`: the known body, its point K, the offset v from K to
/// C and the direction w in Y's frame, and the angle of Y relative to the known body.
fn guide(pj: &Joint, y: usize, y_c: Vec2, delta: f64) -> (usize, Vec2, Vec2, Vec2, f64) {
    if pj.sides[1].body == y {
        // Y slides on b's guide line.
        let rd = (-delta).sin_cos();
        let dir = pj.sides[0].w;
        let wy = Vec2::new(rd.1 * dir.x - rd.0 * dir.y, rd.0 * dir.x + rd.1 * dir.y);
        (
            pj.sides[0].body,
            pj.sides[0].p0,
            y_c - pj.sides[1].p0,
            wy,
            delta,
        )
    } else {
        // Y is the guide; b's point slides on it.
        (
            pj.sides[1].body,
            pj.sides[1].p0,
            y_c - pj.sides[0].p0,
            -pj.sides[0].w,
            -delta,
        )
    }
}

fn write_slide(slide: Slide, s: &mut DyadScratch) {
    if let Some((q, [v, v1, v2])) = slide {
        s.q[q] = v;
        s.qh[q] = v1;
        s.qhh[q] = v2;
    }
}

fn z_back(s: &mut DyadScratch, z: Vec<f64>) {
    s.z = z;
}
