//! The generic planar linkage: bodies joined by revolute, prismatic and rolling pairs,
//! solved by Newton on its loop-closure equations.
//!
//! Formulation (see `docs/theory.md`): the dependent coordinates q are the absolute angle
//! of every moving body and the displacement of every prismatic pair. A breadth-first
//! spanning tree of the body–joint graph, rooted at the ground, places every body from its
//! parent; each joint outside the tree (a *cut joint*) closes one independent loop and
//! contributes two equations, w_a(p_a) − w_b(p_b) = 0. A prismatic pair adds the angle
//! equation φ_b − φ_a − δ = 0 and the input adds φ_b − φ_a − θ = 0 (or s − θ = 0). The
//! system is square exactly when the Grübler–Kutzbach mobility is 1.

use super::builder::PlanarBuilder;
use super::closed_form::Context;
use super::dyad::DyadBranch;
use super::dyad::{DyadScratch, Plan};
use super::graph::{self, Graph, Input, LoopDef, TreeEdge};
use super::ids::{check_builder, next_id, Bodies, BodyId, JointId};
use super::joint::{side_point, Joint, JointKind, JointView, Side};
use super::options::{SolveMethod, SolverOptions};
use super::workspace;
use crate::error::{finite, Error, JointLabel};
use crate::kinematics::{BodyKinematics, Configuration};
use crate::linkage::{Linkage, Topology};
use crate::math::{perp, rotate_sc, DenseLu, Vec2};
use crate::Result;
use std::cell::RefCell;
use std::f64::consts::PI;

/// Most continuation steps (of at most `SolverOptions::max_step`) one solve marches: an
/// input 10⁶ steps from the previous solution is an error, not an endless loop.
const MAX_CONTINUATION_STEPS: f64 = 1e6;

thread_local! {
    /// Each thread's solver scratch by linkage (see [`workspace`](super::workspace)).
    static SCRATCH: RefCell<workspace::Cache<Scratch>> =
        const { RefCell::new(workspace::Cache::new()) };
}

/// Scratch of the solver, reused between solves.
#[derive(Debug, Clone)]
struct Scratch {
    lu: DenseLu,
    rhs: Vec<f64>,
    tmp: Vec<f64>,
    q: Vec<f64>,
    q_try: Vec<f64>,
    resid: Vec<f64>,
    world: Vec<[Vec2; 2]>,
    sc: Vec<(f64, f64)>,
    origin: Vec<Vec2>,
    prev: Option<Configuration>,
    dyad: Option<DyadScratch>,
    /// The input and coordinates of the last solution this scratch found (θ NaN: none).
    last: (f64, Vec<f64>),
}

/// A generic planar single-DOF linkage, built with [`PlanarBuilder`].
///
/// Immutable once built, `Send + Sync`: one linkage can be solved from many threads at
/// once, each with its own [`Configuration`]. Solving allocates nothing once the
/// configuration exists, except the first solve of this linkage on a thread (the
/// solver's scratch is kept per thread, see [`Self::solve`](Linkage::solve)).
#[derive(Debug)]
pub struct PlanarLinkage {
    names: Vec<String>,
    joints: Vec<Joint>,
    tree: Vec<TreeEdge>,
    loops: Vec<LoopDef>,
    input: Input,
    n_q: usize,
    scale: f64,
    options: SolverOptions,
    /// `options.validate()` passed (checked once, when they were set, not per solve).
    options_valid: bool,
    reference: Configuration,
    reference_theta: f64,
    input_joint: usize,
    cut_joints: Vec<usize>,
    plan: Option<Plan>,
    /// Unique per build and per clone: the key of the solver's scratch and of the
    /// configurations it solved.
    id: u64,
    /// Unique per build, shared by clones ([`Self::identity`]): the owner stamped on
    /// the configurations it makes and solves.
    family: u64,
    /// Identity of the builder whose ids name its bodies and joints (0: none).
    builder: u64,
}

impl Clone for PlanarLinkage {
    fn clone(&self) -> Self {
        Self {
            names: self.names.clone(),
            joints: self.joints.clone(),
            tree: self.tree.clone(),
            loops: self.loops.clone(),
            input: self.input,
            n_q: self.n_q,
            scale: self.scale,
            options: self.options,
            options_valid: self.options_valid,
            reference: self.reference.clone(),
            reference_theta: self.reference_theta,
            input_joint: self.input_joint,
            cut_joints: self.cut_joints.clone(),
            plan: self.plan.clone(),
            id: next_id(),
            family: self.family,
            builder: self.builder,
        }
    }
}

impl Drop for PlanarLinkage {
    fn drop(&mut self) {
        workspace::forget(&SCRATCH, self.id);
    }
}

/// Building is solving the reference pose: it lives with the solver.
impl PlanarBuilder {
    /// Checks the parts, finds the loops and assembles the reference pose.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] (non-finite point, zero direction, non-positive radius,
    /// a body whose joint points all coincide — the ground too, when all its pivots are
    /// revolute), [`Error::UnknownIndex`] (a body or the
    /// input joint that does not exist, an input on a rolling pair),
    /// [`Error::Mobility`] (F ≠ 1), [`Error::Disconnected`], invalid
    /// [`SolverOptions`], and the solver's errors
    /// when the approximate pose does not assemble.
    pub fn build(&self) -> Result<PlanarLinkage> {
        self.check_ids()?;
        PlanarLinkage::from_builder(self)
    }

    /// Every id given to this builder was made by it (or is a plain index).
    fn check_ids(&self) -> Result<()> {
        let me = self.identity;
        for (j, &(_, a, _, b, _, _)) in self.joints.iter().enumerate() {
            for (id, side) in [(a, "body a"), (b, "body b")] {
                check_builder("body", id.index(), id.builder(), me, || {
                    format!("PlanarBuilder joint {j}: {side}")
                })?;
            }
        }
        let joints = self.input.iter().map(|&(j, _)| (j, "PlanarBuilder::input"));
        let modes = self
            .modes
            .iter()
            .map(|&(j, _)| (j, "PlanarBuilder::assembly"));
        for (id, item) in joints.chain(modes) {
            check_builder("joint", id.index(), id.builder(), me, || item.into())?;
        }
        Ok(())
    }
}

impl PlanarLinkage {
    pub(super) fn from_builder(bld: &PlanarBuilder) -> Result<Self> {
        bld.options.validate()?;
        let n_bodies = bld.names.len();
        let topo = bld.topology();
        if topo.mobility() != 1 {
            return Err(topo.mobility_error());
        }
        for (i, g) in bld.guesses.iter().enumerate() {
            finite(
                || format!("body {i} ({}): approximate angle", bld.names[i]),
                *g,
            )?;
        }
        let Graph {
            joints,
            slide_guess,
            n_slides,
            tree,
            loops,
            scale,
        } = graph::graph(bld)?;
        let n_angles = n_bodies - 1;
        let (input, ij, theta0) = graph::input(bld, &joints)?;
        let n_q = n_angles + n_slides;
        let cut_joints = loops.iter().map(|l| l.cut_joint).collect();
        let mut linkage = PlanarLinkage {
            names: bld.names.clone(),
            joints,
            tree,
            loops,
            input,
            n_q,
            scale,
            options: bld.options,
            options_valid: true,
            reference: Configuration::new(n_bodies, n_q),
            reference_theta: theta0,
            input_joint: ij,
            cut_joints,
            plan: None,
            id: next_id(),
            family: next_id(),
            builder: bld.identity,
        };
        debug_assert_eq!(linkage.equation_count(), n_q);
        let mut cfg = linkage.configuration();
        {
            let parts = cfg.parts_mut();
            parts.q[..n_angles].copy_from_slice(&bld.guesses[1..]);
            parts.q[n_angles..].copy_from_slice(&slide_guess);
        }
        // The guessed pose is the builder's, and the reference is this linkage's.
        cfg.set_owner(linkage.family, linkage.builder);
        linkage
            .newton(theta0, &mut cfg, &mut linkage.new_scratch())
            .map_err(|e| linkage.name_joints(e))?;
        linkage.plan = Plan::new(&linkage.context(), &cfg);
        let restated = match linkage.plan.as_mut() {
            Some(plan) => plan.state_modes(&bld.modes, bld.joints.len())?,
            None => match bld.modes.first() {
                Some(&(j, _)) => return Err(Plan::not_a_dyad(j.index(), joints_len(&linkage))),
                None => false,
            },
        };
        if let Some(plan) = &linkage.plan {
            let mut ds = plan.scratch(n_bodies, n_q);
            cfg.branch_mut().dyads = plan.reference_states(&linkage.context(), theta0, &mut ds)?;
            if restated {
                // A stated mode differs from the guessed pose's: assemble it.
                plan.solve(&linkage.context(), theta0, &mut cfg, &mut ds)?;
            }
        }
        linkage.reference = cfg;
        Ok(linkage)
    }

    fn equation_count(&self) -> usize {
        2 * self.loops.len() + self.joints.iter().filter(|j| j.prismatic.is_some()).count() + 1
    }

    fn new_scratch(&self) -> Scratch {
        let n = self.n_q;
        Scratch {
            lu: DenseLu::new(n),
            rhs: vec![0.0; n],
            tmp: vec![0.0; n],
            q: vec![0.0; n],
            q_try: vec![0.0; n],
            resid: vec![0.0; n],
            world: vec![[Vec2::zeros(); 2]; self.joints.len()],
            sc: vec![(0.0, 1.0); self.names.len()],
            origin: vec![Vec2::zeros(); self.names.len()],
            prev: None,
            last: (f64::NAN, vec![0.0; n]),
            dyad: self
                .plan
                .as_ref()
                .map(|p| p.scratch(self.names.len(), self.n_q)),
        }
    }

    fn context(&self) -> Context<'_> {
        Context {
            joints: &self.joints,
            n_bodies: self.names.len(),
            input_joint: self.input_joint,
            scale: self.scale,
            loop_cut_joints: &self.cut_joints,
            tolerance: self.options.tolerance,
            max_iterations: self.options.max_iterations,
            singular_ratio: self.options.singular_ratio,
            change_points: self.options.change_points,
        }
    }

    /// The plan in use, unless the options force Newton.
    fn structural(&self) -> Option<&Plan> {
        match self.options.method {
            SolveMethod::Structural => self.plan.as_ref(),
            SolveMethod::Newton => None,
        }
    }

    /// The closed-form dyads of the solve plan, in solve order, each with its joints, its
    /// bodies and its assembly mode in the reference pose, and whether that mode was
    /// stated ([`PlanarBuilder::assembly`]) or read off the approximate pose. Empty when
    /// nothing decomposes into dyads. [`Configuration::branch`] gives the modes
    /// along a motion (they flip at change points).
    pub fn branches(&self) -> Vec<DyadBranch> {
        let mut branches = self.plan.as_ref().map_or_else(Vec::new, |p| p.branches());
        for d in &mut branches {
            d.joint = self.joint_id(d.joint.index());
            d.pivots = d.pivots.map(|j| self.joint_id(j.index()));
            d.bodies = d
                .bodies
                .map(|b| BodyId::of_builder(b.index(), self.builder));
        }
        branches
    }

    /// Whether solves use the structural (dyad) decomposition: some dyad was found and
    /// [`SolverOptions::method`] does not force Newton.
    pub fn is_structural(&self) -> bool {
        self.structural().is_some()
    }

    /// The loops found from the topology: for each, the index of its cut joint.
    pub fn loop_joints(&self) -> Vec<JointId> {
        self.loops
            .iter()
            .map(|l| self.joint_id(l.cut_joint))
            .collect()
    }

    /// The topology: N links and J₁ one-DOF pairs.
    pub fn topology(&self) -> Topology {
        Topology::new(self.names.len(), self.joints.len(), 0)
    }

    /// The input of the reference (first) assembly, rad or m.
    pub fn reference_theta(&self) -> f64 {
        self.reference_theta
    }

    /// The reference assembly solved by [`PlanarBuilder::build`].
    pub fn reference(&self) -> &Configuration {
        &self.reference
    }

    /// The same linkage solved with other options (for instance
    /// [`SolveMethod::Newton`] to compare with the structural path). The reference
    /// assembly and the decomposition are kept.
    ///
    /// # Example
    /// ```
    /// use linkdyn::{reference, Assembly, Linkage, SolveMethod, SolverOptions};
    /// let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0)?;
    /// assert!(fb.is_structural());
    /// let newton = fb.clone().with_options(SolverOptions {
    ///     method: SolveMethod::Newton,
    ///     ..Default::default()
    /// });
    /// assert!(!newton.is_structural());
    /// let (a, b) = (fb.solve_new(1.0)?, newton.solve_new(1.0)?);
    /// assert!((a.body(3).h - b.body(3).h).abs() < 1e-12);
    /// # Ok::<(), linkdyn::Error>(())
    /// ```
    pub fn with_options(mut self, options: SolverOptions) -> Self {
        self.options = options;
        self.options_valid = options.validate().is_ok();
        self
    }

    /// The solver options in force.
    pub fn options(&self) -> &SolverOptions {
        &self.options
    }

    /// Length scale used for the residual tolerance and row scaling, m.
    pub fn length_scale(&self) -> f64 {
        self.scale
    }

    /// Largest loop-closure residual |w_a(p_a) − w_b(p_b)| of a solved configuration, m,
    /// recomputed from its body poses.
    pub fn residual(&self, cfg: &Configuration) -> f64 {
        let q = cfg.coordinates();
        self.loops
            .iter()
            .map(|l| {
                let jt = &self.joints[l.cut_joint];
                let w = |s: &Side| cfg.point(s.body, s.local(q)).position;
                (w(&jt.sides[0]) - w(&jt.sides[1])).norm()
            })
            .fold(0.0, f64::max)
    }

    /// Positions of all bodies and joint points for coordinates q; returns the residual
    /// vector (scaled loop rows) in `s.resid`.
    fn positions(&self, theta: f64, q: &[f64], s: &mut Scratch) {
        s.sc[0] = (0.0, 1.0);
        s.origin[0] = Vec2::zeros();
        for b in 1..self.names.len() {
            s.sc[b] = q[b - 1].sin_cos();
        }
        for e in &self.tree {
            let jt = &self.joints[e.joint];
            let ps = &jt.sides[1 - e.child_side];
            let cs = &jt.sides[e.child_side];
            let w = s.origin[ps.body] + rotate_sc(s.sc[ps.body], ps.local(q));
            s.origin[e.body] = w - rotate_sc(s.sc[e.body], cs.local(q));
        }
        for (j, jt) in self.joints.iter().enumerate() {
            for k in 0..2 {
                let sd = &jt.sides[k];
                s.world[j][k] = s.origin[sd.body] + rotate_sc(s.sc[sd.body], sd.local(q));
            }
        }
        let inv = 1.0 / self.scale;
        let mut row = 0;
        for l in &self.loops {
            let d = s.world[l.cut_joint][0] - s.world[l.cut_joint][1];
            s.resid[row] = d.x * inv;
            s.resid[row + 1] = d.y * inv;
            row += 2;
        }
        let ang = |b: usize| if b == 0 { 0.0 } else { q[b - 1] };
        for jt in &self.joints {
            if let Some((delta, _)) = jt.prismatic {
                s.resid[row] = ang(jt.sides[1].body) - ang(jt.sides[0].body) - delta;
                row += 1;
            }
        }
        s.resid[row] = match self.input {
            Input::Angle { a, b } => ang(b) - ang(a) - theta,
            Input::Slide { q: qi } => q[qi] - theta,
        };
    }

    /// Fills and factorises the Jacobian Φ_q at the positions in `s`.
    fn jacobian(&self, s: &mut Scratch) -> crate::math::Pivots {
        s.lu.clear();
        let inv = 1.0 / self.scale;
        let mut row = 0;
        for l in &self.loops {
            for arm in &l.arms {
                let v = s.world[arm.to.0][arm.to.1] - s.world[arm.from.0][arm.from.1];
                if arm.body != 0 {
                    let c = perp(v) * (arm.sign * inv);
                    s.lu.add(row, arm.body - 1, c.x);
                    s.lu.add(row + 1, arm.body - 1, c.y);
                }
                for (pt, sg) in [(arm.to, 1.0), (arm.from, -1.0)] {
                    let sd = &self.joints[pt.0].sides[pt.1];
                    if sd.has_lambda() {
                        let u = rotate_sc(s.sc[sd.body], sd.w) * (arm.sign * sg * inv);
                        for &(qi, coef) in &sd.lambda.terms[..sd.lambda.len] {
                            s.lu.add(row, qi, u.x * coef);
                            s.lu.add(row + 1, qi, u.y * coef);
                        }
                    }
                }
            }
            row += 2;
        }
        for jt in &self.joints {
            if jt.prismatic.is_some() {
                if jt.sides[1].body != 0 {
                    s.lu.add(row, jt.sides[1].body - 1, 1.0);
                }
                if jt.sides[0].body != 0 {
                    s.lu.add(row, jt.sides[0].body - 1, -1.0);
                }
                row += 1;
            }
        }
        match self.input {
            Input::Angle { a, b } => {
                if b != 0 {
                    s.lu.add(row, b - 1, 1.0);
                }
                if a != 0 {
                    s.lu.add(row, a - 1, -1.0);
                }
            }
            Input::Slide { q: qi } => s.lu.set(row, qi, 1.0),
        }
        s.lu.factor()
    }

    fn row_loop(&self, row: usize) -> usize {
        (row / 2).min(self.loops.len().saturating_sub(1))
    }

    /// Newton from the q in `cfg` (overwritten with the solution and coefficients).
    fn newton(&self, theta: f64, cfg: &mut Configuration, s: &mut Scratch) -> Result<()> {
        let tol = self.options.tolerance;
        s.q.copy_from_slice(cfg.coordinates());
        let mut q = std::mem::take(&mut s.q);
        self.positions(theta, &q, s);
        let mut norm = inf_norm(&s.resid);
        let mut iterations = 0;
        let result = loop {
            if !norm.is_finite() {
                break Err(self.closure_failed(theta, s, iterations));
            }
            let piv = self.jacobian(s);
            if norm <= tol {
                if piv.ratio > self.options.singular_ratio {
                    break Err(Error::Singular {
                        theta,
                        condition: piv.ratio,
                        limit: self.options.singular_ratio,
                        loop_index: self.row_loop(piv.weakest_row),
                    });
                }
                break Ok(piv.det_sign);
            }
            if iterations >= self.options.max_iterations || !piv.ratio.is_finite() {
                break Err(self.closure_failed(theta, s, iterations));
            }
            iterations += 1;
            for (r, x) in s.rhs.iter_mut().zip(&s.resid) {
                *r = -x;
            }
            let (lu, rhs, tmp) = (&s.lu, &mut s.rhs, &mut s.tmp);
            lu.solve(rhs, tmp);
            // Damped step: halve while the residual does not decrease.
            let mut t = 1.0;
            let mut accepted = false;
            let mut q_try = std::mem::take(&mut s.q_try);
            for _ in 0..30 {
                for i in 0..q.len() {
                    q_try[i] = q[i] + t * s.rhs[i];
                }
                self.positions(theta, &q_try, s);
                let n = inf_norm(&s.resid);
                if n < norm || n <= tol {
                    norm = n;
                    accepted = true;
                    break;
                }
                t *= 0.5;
            }
            std::mem::swap(&mut q, &mut q_try);
            s.q_try = q_try;
            if !accepted {
                break Err(self.closure_failed(theta, s, iterations));
            }
        };
        let result = result.and_then(|sign| {
            self.coefficients(theta, &q, cfg, s);
            cfg.branch_mut().jacobian_sign = sign;
            cfg.check_finite(theta).inspect_err(|_| cfg.invalidate())
        });
        s.q = q;
        result
    }

    /// A closure failure with its loop's joints (when it names none) and their bodies'
    /// names; other errors as they are.
    fn name_joints(&self, mut e: Error) -> Error {
        if let Error::ClosureFailed {
            loop_index, joints, ..
        } = &mut e
        {
            if joints.is_empty() {
                if let Some(l) = self.loops.get(*loop_index) {
                    let mut js: Vec<usize> =
                        l.arms.iter().flat_map(|a| [a.to.0, a.from.0]).collect();
                    js.push(l.cut_joint);
                    js.sort_unstable();
                    js.dedup();
                    joints.extend(js.into_iter().map(|index| JointLabel {
                        index,
                        ..JointLabel::default()
                    }));
                }
            }
            for label in joints.iter_mut() {
                if let Some(jt) = self.joints.get(label.index) {
                    label.bodies = jt.sides.map(|sd| self.names[sd.body].clone());
                }
            }
        }
        e
    }

    fn closure_failed(&self, theta: f64, s: &Scratch, iterations: usize) -> Error {
        let mut worst = (0usize, 0.0f64);
        for (i, l) in self.loops.iter().enumerate() {
            let r = (s.world[l.cut_joint][0] - s.world[l.cut_joint][1]).norm();
            if r.is_nan() || r > worst.1 {
                worst = (i, r);
            }
        }
        Error::ClosureFailed {
            theta,
            loop_index: worst.0,
            residual: worst.1,
            iterations,
            joints: Vec::new(),
        }
    }

    /// With Φ_q factorised at the solution, q′ from Φ_q q′ = −Φ_θ and q″ from
    /// Φ_q q″ = −γ; then every body's pose and coefficients through the tree.
    fn coefficients(&self, theta: f64, q: &[f64], cfg: &mut Configuration, s: &mut Scratch) {
        let n = self.n_q;
        // First order: Φ_θ is −1 in the input row only.
        s.rhs.iter_mut().for_each(|x| *x = 0.0);
        s.rhs[n - 1] = 1.0;
        s.lu.solve(&mut s.rhs, &mut s.tmp);
        let parts = cfg.solver_parts();
        parts.q.copy_from_slice(q);
        parts.q_h.copy_from_slice(&s.rhs);
        // Second order: γ, the second directional derivative of Φ along q′.
        let qh = &*parts.q_h;
        let rate = |b: usize| if b == 0 { 0.0 } else { qh[b - 1] };
        let inv = 1.0 / self.scale;
        let mut row = 0;
        for l in &self.loops {
            let mut gs = Vec2::zeros();
            for arm in &l.arms {
                let v = s.world[arm.to.0][arm.to.1] - s.world[arm.from.0][arm.from.1];
                let w = rate(arm.body);
                let mut t = -v * (w * w);
                for (pt, sg) in [(arm.to, 1.0), (arm.from, -1.0)] {
                    let sd = &self.joints[pt.0].sides[pt.1];
                    if sd.has_lambda() {
                        let u = rotate_sc(s.sc[sd.body], sd.w);
                        t += perp(u) * (2.0 * w * sd.lambda.rate(qh) * sg);
                    }
                }
                gs += t * arm.sign;
            }
            s.rhs[row] = -gs.x * inv;
            s.rhs[row + 1] = -gs.y * inv;
            row += 2;
        }
        for r in row..n {
            s.rhs[r] = 0.0;
        }
        s.lu.solve(&mut s.rhs, &mut s.tmp);
        parts.q_h_prime.copy_from_slice(&s.rhs);
        let (qh, qhh) = (&*parts.q_h, &*parts.q_h_prime);
        let bodies = &mut *parts.bodies;
        bodies[0] = BodyKinematics::default();
        for b in 1..self.names.len() {
            bodies[b].angle = q[b - 1];
            bodies[b].h = qh[b - 1];
            bodies[b].h_prime = qhh[b - 1];
        }
        for e in &self.tree {
            let jt = &self.joints[e.joint];
            let ps = &jt.sides[1 - e.child_side];
            let cs = &jt.sides[e.child_side];
            let parent = bodies[ps.body];
            let (p, pd, pdd) = side_point(&parent, ps, s.sc[ps.body], q, qh, qhh);
            let child = &mut bodies[e.body];
            // The child's own arm to its entry point, with the origin solved for.
            let mut probe = *child;
            probe.origin = Vec2::zeros();
            probe.origin_h = Vec2::zeros();
            probe.origin_h_prime = Vec2::zeros();
            let (c, cd, cdd) = side_point(&probe, cs, s.sc[e.body], q, qh, qhh);
            child.origin = p - c;
            child.origin_h = pd - cd;
            child.origin_h_prime = pdd - cdd;
        }
        parts.rotations.copy_from_slice(&s.sc);
        cfg.mark_solved_as_written(theta);
    }

    fn solve_inner(&self, theta: f64, cfg: &mut Configuration, s: &mut Scratch) -> Result<()> {
        if !cfg.is_solved() {
            cfg.clone_from(&self.reference);
        }
        let start = cfg.theta();
        let span = theta - start;
        let closed_form = match (self.structural(), s.dyad.as_mut()) {
            (Some(plan), Some(ds)) if plan.is_closed_form() => Some((plan, ds)),
            _ => None,
        };
        if span.abs() <= self.options.max_step {
            // One continuation step, the common case (an integrator's stage).
            return match closed_form {
                Some((plan, ds)) => plan.solve(&self.context(), theta, cfg, ds),
                None => self.step_to(theta, cfg, s, 0),
            };
        }
        let steps = (span.abs() / self.options.max_step).ceil().max(1.0);
        if !(steps <= MAX_CONTINUATION_STEPS) {
            return Err(Error::InvalidParameter {
                item: format!("input θ (continuing from θ = {start})"),
                value: theta,
                reason: "more than 10⁶ continuation steps from the previous solution",
            });
        }
        let steps = steps as usize;
        let target = |k: usize| {
            if k == steps {
                theta
            } else {
                start + span * (k as f64 / steps as f64)
            }
        };
        match closed_form {
            Some((plan, ds)) => {
                let cx = self.context();
                for k in 1..=steps {
                    plan.solve(&cx, target(k), cfg, ds)?;
                }
            }
            None => {
                for k in 1..=steps {
                    self.step_to(target(k), cfg, s, 0)?;
                }
            }
        }
        Ok(())
    }

    /// One continuation step from the solution in `cfg` to `theta`, halving on a
    /// suspected branch jump.
    fn step_to(
        &self,
        theta: f64,
        cfg: &mut Configuration,
        s: &mut Scratch,
        depth: usize,
    ) -> Result<()> {
        let t0 = cfg.theta();
        let dt = theta - t0;
        let outcome;
        let jump;
        if let (Some(plan), Some(ds)) = (self.structural(), s.dyad.as_mut()) {
            let cx = self.context();
            if plan.is_closed_form() {
                // Exact at any θ, branch explicit, and `cfg` untouched on failure (but
                // for a non-finite result): no copy of the previous solution, no
                // prediction written, no halving. `solve_inner` calls it directly.
                return plan.solve(&cx, theta, cfg, ds);
            }
            // The solution waits in the scratch until the branch check has passed: `cfg`
            // still holds the previous one, so a halving needs no copy of it.
            outcome = plan.solve_scratch(&cx, theta, cfg, ds);
            let sign = cfg.branch().jacobian_sign;
            jump = match outcome {
                Ok(()) => {
                    let before = (
                        cfg.coordinates(),
                        cfg.coordinates_h(),
                        cfg.coordinates_h_prime(),
                    );
                    let after = plan.scratch_coordinates(ds);
                    let j = self.branch_check(theta, dt, before, (sign, sign), after);
                    if j.is_none() {
                        plan.commit(theta, cfg, ds);
                        return Ok(());
                    }
                    j
                }
                Err(Error::ClosureFailed { .. }) if depth < 12 => Some(Error::ClosureFailed {
                    theta,
                    loop_index: 0,
                    residual: f64::NAN,
                    iterations: 0,
                    joints: Vec::new(),
                }),
                Err(e) => return Err(e),
            };
        } else {
            // Newton writes `cfg` as it goes: keep the previous solution (in a buffer
            // reused from solve to solve) for the branch check and a halving.
            let mut prev = s.prev.take().unwrap_or_else(|| cfg.clone());
            prev.clone_from(cfg);
            let rates = prev.coordinates_h().iter().zip(prev.coordinates_h_prime());
            for (q, (d1, d2)) in cfg.coordinates_mut()[..self.n_q].iter_mut().zip(rates) {
                *q += d1 * dt + 0.5 * d2 * dt * dt;
            }
            outcome = self.newton(theta, cfg, s);
            jump = match outcome {
                Ok(()) => self.branch_check(
                    theta,
                    dt,
                    (
                        prev.coordinates(),
                        prev.coordinates_h(),
                        prev.coordinates_h_prime(),
                    ),
                    (prev.branch().jacobian_sign, cfg.branch().jacobian_sign),
                    cfg.coordinates(),
                ),
                Err(Error::ClosureFailed { .. }) if depth < 12 => Some(Error::ClosureFailed {
                    theta,
                    loop_index: 0,
                    residual: f64::NAN,
                    iterations: 0,
                    joints: Vec::new(),
                }),
                Err(e) => {
                    // Newton started from the prediction: give back the last solution.
                    cfg.clone_from(&prev);
                    s.prev = Some(prev);
                    return Err(e);
                }
            };
            if jump.is_some() {
                cfg.clone_from(&prev);
            }
            s.prev = Some(prev);
        }
        match jump {
            None => Ok(()),
            Some(e) => {
                if depth >= 12 {
                    outcome?;
                    return Err(self.dead_point_or(e, theta, s));
                }
                let mid = t0 + 0.5 * dt;
                self.step_to(mid, cfg, s, depth + 1)?;
                self.step_to(theta, cfg, s, depth + 1)
            }
        }
    }

    /// A jump that the Taylor prediction misses even at the smallest step is the input
    /// running into a fold (a dead point, where q′ grows like 1/√|θ − θ*|) when Φ_q at the
    /// new solution is ill-conditioned: report that as [`Error::Singular`], else `e`.
    fn dead_point_or(&self, e: Error, theta: f64, s: &mut Scratch) -> Error {
        let q = std::mem::take(&mut s.q);
        self.positions(theta, &q, s);
        let piv = self.jacobian(s);
        s.q = q;
        // At a fold Newton converges only to |Δq| ~ √tolerance, so the pivot ratio there
        // reaches about the square root of the limit used at a converged regular solve.
        let limit = self.options.singular_ratio.sqrt();
        if piv.ratio > limit {
            Error::Singular {
                theta,
                condition: piv.ratio,
                limit,
                loop_index: self.row_loop(piv.weakest_row),
            }
        } else {
            e
        }
    }

    /// A jump of the solution q1 away from the Taylor prediction from (q0, q0′, q0″) over
    /// `dt`, or a change of the sign of det Φ_q (s0 → s1).
    fn branch_check(
        &self,
        theta: f64,
        dt: f64,
        (q0, d1, d2): (&[f64], &[f64], &[f64]),
        (s0, s1): (f64, f64),
        q1: &[f64],
    ) -> Option<Error> {
        if s0 != 0.0 && s1 != 0.0 && s0 != s1 {
            // det Φ_q changed sign: the solution crossed a singular position, onto the
            // mirror assembly, even if its Taylor prediction looked plausible (near a
            // toggle the wrong branch can run almost parallel to the right one).
            let (mut worst, mut coordinate) = (-1.0, 0);
            for i in 0..self.n_q {
                let predicted = d1[i] * dt + 0.5 * d2[i] * dt * dt;
                let off = (q1[i] - q0[i] - predicted).abs();
                if off > worst {
                    (worst, coordinate) = (off, i);
                }
            }
            let predicted = d1[coordinate] * dt + 0.5 * d2[coordinate] * dt * dt;
            return Some(Error::BranchJump {
                theta,
                coordinate,
                jump: q1[coordinate] - q0[coordinate],
                predicted,
            });
        }
        let n_angles = self.names.len() - 1;
        let tol = self.options.branch_tolerance;
        // The test below without its branches first (it runs on every step and almost
        // never finds a jump): err > tol·max(a, b) + 1e-9 is err > tol·a + 1e-9 and
        // err > tol·b + 1e-9 for tol > 0, and an angle may not be off by more than π.
        let off = |((q0, q1), (d1, d2)): ((&f64, &f64), (&f64, &f64))| {
            let predicted = d1 * dt + 0.5 * d2 * dt * dt;
            let err = (q1 - q0 - predicted).abs();
            (
                err,
                tol * (d1 * dt).abs() + 1e-9,
                tol * predicted.abs() + 1e-9,
            )
        };
        let rows = || q0.iter().zip(q1).zip(d1.iter().zip(d2));
        let angles = rows().take(n_angles.min(self.n_q)).fold(false, |any, r| {
            let (err, a, b) = off(r);
            any | ((err > a) & (err > b)) | (err > PI)
        });
        let slides = rows().take(self.n_q).skip(n_angles).fold(false, |any, r| {
            let (err, a, b) = off(r);
            any | ((err > a) & (err > b))
        });
        if !(angles | slides) {
            return None;
        }
        let steps = q0.iter().zip(q1).zip(d1.iter().zip(d2)).take(self.n_q);
        for (i, ((q0, q1), (d1, d2))) in steps.enumerate() {
            let predicted = d1 * dt + 0.5 * d2 * dt * dt;
            let jump = q1 - q0;
            let allowed =
                self.options.branch_tolerance * (d1 * dt).abs().max(predicted.abs()) + 1e-9;
            // An angle that lands more than half a turn off its prediction was wound onto
            // another turn, however large the coefficients near a toggle allow it to be.
            let wound = i < n_angles && (jump - predicted).abs() > PI;
            if wound || (jump - predicted).abs() > allowed {
                return Some(Error::BranchJump {
                    theta,
                    coordinate: i,
                    jump,
                    predicted,
                });
            }
        }
        None
    }
}

fn joints_len(l: &PlanarLinkage) -> usize {
    l.joints.len()
}

fn inf_norm(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| {
        if x.abs() > m || x.is_nan() {
            x.abs()
        } else {
            m
        }
    })
}

impl PlanarLinkage {
    /// Identity of this linkage: unique per [`build`](PlanarBuilder::build), shared by
    /// its clones (and [`with_options`](Self::with_options)), which solve the same
    /// mechanism. Every configuration it makes or solves carries it
    /// ([`Configuration::owner`]); [`solve`](Linkage::solve) refuses one that carries
    /// another's ([`Error::OtherLinkage`]).
    pub fn identity(&self) -> u64 {
        self.family
    }

    /// The id of joint `index`, as this linkage's builder names it.
    fn joint_id(&self, index: usize) -> JointId {
        JointId::of_builder(index, self.builder)
    }

    /// Takes an unowned configuration (one of [`Configuration::new`], or solved by a
    /// linkage that does not stamp its own) as this linkage's; refuses another's.
    fn adopt(&self, config: &mut Configuration) -> Result<()> {
        match config.owner() {
            Some(owner) => Err(Error::OtherLinkage {
                item: "PlanarLinkage::solve: configuration".into(),
                owner,
                linkage: self.family,
            }),
            None => {
                config.set_owner(self.family, self.builder);
                Ok(())
            }
        }
    }

    /// [`Linkage::solve`] without naming the limit of an input range: the march of
    /// [`Self::input_range_of`] solves through it.
    pub(super) fn solve_unnamed(&self, theta: f64, config: &mut Configuration) -> Result<()> {
        if theta * 0.0 != 0.0 {
            finite(|| "input θ".into(), theta)?;
        }
        if !self.options_valid {
            self.options.validate()?;
        }
        config.check_shape(self.names.len(), self.n_q, "PlanarLinkage::solve")?;
        if config.owner() != Some(self.family) {
            self.adopt(config)?;
        }
        let solved = workspace::with(
            &SCRATCH,
            self.id,
            || self.new_scratch(),
            |s| self.solve_remembered(theta, config, s),
        );
        match solved {
            Ok(()) => Ok(()),
            Err(e) => Err(self.name_joints(e)),
        }
    }

    /// Solves with this thread's scratch `s`, which remembers the last solution it
    /// found.
    #[inline(always)]
    fn solve_remembered(
        &self,
        theta: f64,
        config: &mut Configuration,
        s: &mut Scratch,
    ) -> Result<()> {
        if config.is_solved()
            && config.theta() == theta
            && s.last.0 == theta
            && config.coordinates() == &s.last.1[..]
        {
            // The solution this linkage last found, at exactly this input (an
            // integrator's event check after its last stage): solving again would
            // reproduce it.
            return Ok(());
        }
        s.last.0 = f64::NAN;
        self.solve_inner(theta, config, s)?;
        s.last.0 = theta;
        s.last.1.copy_from_slice(config.coordinates());
        Ok(())
    }
}

impl Linkage for PlanarLinkage {
    fn body_count(&self) -> usize {
        self.names.len()
    }

    fn body_name(&self, index: usize) -> &str {
        &self.names[index]
    }

    fn coordinate_count(&self) -> usize {
        self.n_q
    }

    /// Its bodies, named by the ids of the builder that built it.
    fn bodies(&self) -> Bodies {
        Bodies::of_builder(self.names.len(), self.builder)
    }

    /// An unsolved configuration stamped with this linkage's [`identity`](Self::identity).
    fn configuration(&self) -> Configuration {
        let mut c = Configuration::new(self.names.len(), self.n_q);
        c.set_owner(self.family, self.builder);
        c
    }

    /// Beyond the interval of the assembly `config` held (or of the reference assembly,
    /// for an unsolved `config`), a loop that does not close is reported as
    /// [`Error::OutOfRange`] with the nearest limit of that interval
    /// ([`PlanarLinkage::input_range_of`]) and the closure failure as its source; the limit
    /// is searched for only when a solve has failed. On any failure `config` keeps the
    /// last pose solved on the way (the one it held, or a continuation step towards θ).
    fn solve(&self, theta: f64, config: &mut Configuration) -> Result<()> {
        match self.solve_unnamed(theta, config) {
            Ok(()) => Ok(()),
            Err(e @ Error::ClosureFailed { .. }) => Err(self.name_limit(theta, config, e)),
            Err(e) => Err(e),
        }
    }

    fn joints(&self) -> Vec<JointView> {
        self.joints
            .iter()
            .map(|j| JointView {
                a: j.sides[0].body,
                point_a: j.sides[0].p0,
                b: j.sides[1].body,
                point_b: j.sides[1].p0,
                kind: j.kind,
            })
            .collect()
    }

    /// Each dependent angle is put on the branch of its prediction from the previous
    /// solution, one continuation step of at most `max_step` at a time, and the input
    /// angle is θ itself: the angles are continuous.
    fn unwrapped_angles(&self) -> bool {
        true
    }

    fn input_joint(&self) -> Option<JointId> {
        self.joints
            .iter()
            .position(|j| match (self.input, j.prismatic) {
                (Input::Angle { a, b }, _) => {
                    matches!(j.kind, JointKind::Revolute)
                        && j.sides[0].body == a
                        && j.sides[1].body == b
                }
                (Input::Slide { q }, Some((_, qi))) => qi == q,
                (Input::Slide { .. }, None) => false,
            })
            .map(|j| self.joint_id(j))
    }
}
