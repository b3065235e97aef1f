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
//!
//! The plan is read off the graph in `build`, the reduced Newton runs in `reduced`, and
//! the change points a dyad meets between two solves are classified in `crossing`.

mod build;
mod crossing;
mod reduced;

use super::closed_form::{Context, DyadKind, DyadStep, Slide};
use super::motion::Motion;
use crate::error::Error;
use crate::kinematics::{Configuration, DyadState, Orientation};
use crate::linkage::{BodyId, JointId};
use crate::math::{perp, DenseLu, Vec2};
use crate::Result;
use build::{input_step, next_dyad, reduced_plan};
use reduced::Reduced;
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
}

fn write_slide(slide: Slide, s: &mut DyadScratch) {
    if let Some((q, [v, v1, v2])) = slide {
        s.q[q] = v;
        s.qh[q] = v1;
        s.qhh[q] = v2;
    }
}
