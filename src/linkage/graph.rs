//! The topology of a [`PlanarLinkage`](super::PlanarLinkage) read off its builder: the
//! joints as the solver sees them, the length scale, a spanning tree of the body–joint
//! graph rooted at the ground, one loop per cut joint, and the input.

use super::builder::PlanarBuilder;
use super::joint::{Affine, Joint, JointKind, Side};
use crate::error::{finite, invalid, positive, Error};
use crate::math::{perp, Vec2};
use crate::Result;

/// A term of a loop: sign·(W(to) − W(from)) on one body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Arm {
    pub(super) body: usize,
    pub(super) to: (usize, usize),
    pub(super) from: (usize, usize),
    pub(super) sign: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub(super) struct LoopDef {
    pub(super) cut_joint: usize,
    pub(super) arms: Vec<Arm>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct TreeEdge {
    pub(super) body: usize,
    pub(super) joint: usize,
    /// Which side of the joint the child body is (0 = a, 1 = b).
    pub(super) child_side: usize,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Input {
    Angle { a: usize, b: usize },
    Slide { q: usize },
}

/// What [`graph`] reads off a builder.
#[derive(Debug, Clone)]
pub(super) struct Graph {
    pub(super) joints: Vec<Joint>,
    /// Approximate slide of each prismatic pair, in q order after the angles.
    pub(super) slide_guess: Vec<f64>,
    pub(super) n_slides: usize,
    pub(super) tree: Vec<TreeEdge>,
    pub(super) loops: Vec<LoopDef>,
    /// Mean distance between joint points of a body, m.
    pub(super) scale: f64,
}

/// Each body's joint sides in joint order (a joint never joins a body to itself): body
/// b's are `incident[first[b]..first[b + 1]]`, (joint, side) pairs.
struct Incidence {
    first: Vec<usize>,
    incident: Vec<(usize, usize)>,
}

impl Incidence {
    fn of(&self, body: usize) -> &[(usize, usize)] {
        &self.incident[self.first[body]..self.first[body + 1]]
    }
}

/// Checks the builder's parts and reads the topology off them.
///
/// # Errors
/// As [`PlanarBuilder::build`] for everything but the assembly.
pub(super) fn graph(bld: &PlanarBuilder) -> Result<Graph> {
    let n_bodies = bld.names.len();
    let (joints, slide_guess, n_slides) = joints(bld)?;
    let inc = incidence(&joints, n_bodies);
    let scale = length_scale(bld, &joints, &inc)?;
    let (tree, in_tree, parent_edge) = spanning_tree(bld, &joints, &inc)?;
    let loops = loops(&joints, &in_tree, &parent_edge, n_bodies);
    Ok(Graph {
        joints,
        slide_guess,
        n_slides,
        tree,
        loops,
        scale,
    })
}

/// The solver's joints from the builder's, the approximate slides and their number.
fn joints(bld: &PlanarBuilder) -> Result<(Vec<Joint>, Vec<f64>, usize)> {
    let n_bodies = bld.names.len();
    let mut n_slides = 0usize;
    let n_angles = n_bodies - 1;
    let angle_q = |b: usize| if b == 0 { None } else { Some(b - 1) };
    let mut joints = Vec::with_capacity(bld.joints.len());
    let mut slide_guess = Vec::new();
    for (j, &(kind, a, pa, b, pb, s)) in bld.joints.iter().enumerate() {
        let item = |what: &str| {
            format!(
                "joint {j} ({} – {}): {what}",
                bld.names.get(a.index()).map_or("?", |s| s),
                bld.names.get(b.index()).map_or("?", |s| s)
            )
        };
        for (body, side) in [(a, "body a"), (b, "body b")] {
            if body.index() >= n_bodies {
                return Err(Error::UnknownIndex {
                    kind: "body",
                    index: body.index(),
                    count: n_bodies,
                    item: item(side),
                });
            }
        }
        if a == b {
            return Err(invalid(
                item("joins a body to itself"),
                a.index() as f64,
                "bodies must differ",
            ));
        }
        for (p, w) in [(pa, "point on a"), (pb, "point on b")] {
            finite(|| item(w), p.x)?;
            finite(|| item(w), p.y)?;
        }
        let unit = |d: Vec2| -> Result<Vec2> {
            finite(|| item("direction"), d.x)?;
            finite(|| item("direction"), d.y)?;
            let n = crate::math::length(d);
            positive(|| item("direction length"), n)?;
            Ok(d / n)
        };
        let side_b = Side {
            body: b.index(),
            p0: pb,
            w: Vec2::zeros(),
            lambda: Affine::ZERO,
        };
        let (kind, side_a, prismatic) = match kind {
            JointKind::Revolute => (
                kind,
                Side {
                    body: a.index(),
                    p0: pa,
                    w: Vec2::zeros(),
                    lambda: Affine::ZERO,
                },
                None,
            ),
            JointKind::Prismatic { direction } => {
                let d = unit(direction)?;
                finite(|| item("approximate slide"), s)?;
                let qi = n_angles + n_slides;
                n_slides += 1;
                slide_guess.push(s);
                let delta = bld.guesses[b.index()] - bld.guesses[a.index()];
                let mut lam = Affine::ZERO;
                lam.terms[0] = (qi, 1.0);
                lam.len = 1;
                (
                    JointKind::Prismatic { direction: d },
                    Side {
                        body: a.index(),
                        p0: pa,
                        w: d,
                        lambda: lam,
                    },
                    Some((delta, qi)),
                )
            }
            JointKind::Rolling {
                direction,
                radius,
                contact_at_zero,
            } => {
                let d = unit(direction)?;
                positive(|| item("radius"), radius)?;
                finite(|| item("contact_at_zero"), contact_at_zero)?;
                let mut lam = Affine {
                    c0: contact_at_zero,
                    ..Affine::ZERO
                };
                if let Some(qb) = angle_q(b.index()) {
                    lam.terms[lam.len] = (qb, -radius);
                    lam.len += 1;
                }
                if let Some(qa) = angle_q(a.index()) {
                    lam.terms[lam.len] = (qa, radius);
                    lam.len += 1;
                }
                (
                    JointKind::Rolling {
                        direction: d,
                        radius,
                        contact_at_zero,
                    },
                    Side {
                        body: a.index(),
                        p0: pa + perp(d) * radius,
                        w: d,
                        lambda: lam,
                    },
                    None,
                )
            }
        };
        joints.push(Joint {
            kind,
            sides: [side_a, side_b],
            prismatic,
        });
    }
    Ok((joints, slide_guess, n_slides))
}

fn incidence(joints: &[Joint], n_bodies: usize) -> Incidence {
    // A moving body whose joint points all coincide has no defined angle (zero
    // length), unless a prismatic or rolling pair fixes its angle. The same of the
    // ground: if all its pivots are revolute and coincide (a four-bar's two ground
    // pivots at one place), the moving bodies can only turn about that point as one
    // rigid structure (F = 1 leaves them no relative motion) — a zero ground link.
    //
    // Each body's joint sides in joint order (a joint never joins a body to itself):
    // body b's are `incident[first[b]..first[b + 1]]`, (joint, side) pairs.
    let mut first = vec![0usize; n_bodies + 1];
    for jt in joints {
        for s in &jt.sides {
            first[s.body + 1] += 1;
        }
    }
    for b in 0..n_bodies {
        first[b + 1] += first[b];
    }
    let mut incident = vec![(0usize, 0usize); first[n_bodies]];
    let mut fill = first.clone();
    for (j, jt) in joints.iter().enumerate() {
        for (side, s) in jt.sides.iter().enumerate() {
            incident[fill[s.body]] = (j, side);
            fill[s.body] += 1;
        }
    }
    Incidence { first, incident }
}

/// The mean distance between joint points of a body (m); a moving body whose joint
/// points all coincide is a zero-length link (unless a prismatic or rolling pair fixes
/// its angle), and so is a ground whose revolute pivots all coincide.
fn length_scale(bld: &PlanarBuilder, joints: &[Joint], inc: &Incidence) -> Result<f64> {
    let n_bodies = bld.names.len();
    let mut scale_sum = 0.0;
    let mut scale_n = 0usize;
    for body in 0..n_bodies {
        let list = inc.of(body);
        let point = |&(j, side): &(usize, usize)| joints[j].sides[side].p0;
        let angle_fixed = list
            .iter()
            .any(|&(j, _)| !matches!(joints[j].kind, JointKind::Revolute));
        let mut longest = 0.0f64;
        for (i, pi) in list.iter().map(point).enumerate() {
            for pk in list[i + 1..].iter().map(point) {
                let d = crate::math::length(pi - pk);
                longest = longest.max(d);
                if d > 0.0 {
                    scale_sum += d;
                    scale_n += 1;
                }
            }
        }
        if list.len() >= 2 && longest == 0.0 && !angle_fixed {
            let what = if body == 0 { "pivots" } else { "joint points" };
            return Err(invalid(
                format!(
                    "body {body} ({}): all {} {what} coincide",
                    bld.names[body],
                    list.len()
                ),
                0.0,
                "zero link length",
            ));
        }
    }
    let scale = if scale_n > 0 {
        scale_sum / scale_n as f64
    } else {
        1.0
    };
    if !crate::math::LENGTH_SCALE_RANGE.contains(&scale) {
        return Err(invalid(
            "linkage length scale (mean distance between a body's joint points, m)".into(),
            scale,
            "outside 1e-150 ..= 1e150 m: squares of lengths would leave f64's normal range",
        ));
    }
    Ok(scale)
}

/// Spanning tree by breadth-first search from the ground, a body's neighbours in joint
/// order: its edges, which joints are in it, and each body's edge to its parent.
#[allow(clippy::type_complexity)]
fn spanning_tree(
    bld: &PlanarBuilder,
    joints: &[Joint],
    inc: &Incidence,
) -> Result<(Vec<TreeEdge>, Vec<bool>, Vec<Option<TreeEdge>>)> {
    let n_bodies = bld.names.len();
    // Spanning tree by breadth-first search from the ground, a body's neighbours in
    // joint order.
    let mut tree = Vec::with_capacity(n_bodies);
    let mut seen = vec![false; n_bodies];
    let mut in_tree = vec![false; joints.len()];
    let mut parent_edge: Vec<Option<TreeEdge>> = vec![None; n_bodies];
    seen[0] = true;
    let mut queue = std::collections::VecDeque::from([0usize]);
    while let Some(p) = queue.pop_front() {
        for &(j, side) in inc.of(p) {
            let other = joints[j].sides[1 - side].body;
            if !seen[other] && !in_tree[j] {
                seen[other] = true;
                in_tree[j] = true;
                let e = TreeEdge {
                    body: other,
                    joint: j,
                    child_side: 1 - side,
                };
                parent_edge[other] = Some(e);
                tree.push(e);
                queue.push_back(other);
            }
        }
    }
    if let Some(b) = seen.iter().position(|s| !s) {
        return Err(Error::Disconnected {
            body: b,
            name: bld.names[b].clone(),
        });
    }
    Ok((tree, in_tree, parent_edge))
}

/// One loop per joint outside the tree: the arms from the bodies' lowest common
/// ancestor to the cut joint's two sides.
fn loops(
    joints: &[Joint],
    in_tree: &[bool],
    parent_edge: &[Option<TreeEdge>],
    n_bodies: usize,
) -> Vec<LoopDef> {
    // Path from the root: the body sequence and the entry side point of each body.
    let path = |mut body: usize| -> Vec<usize> {
        let mut v = Vec::with_capacity(n_bodies);
        v.push(body);
        while let Some(e) = parent_edge[body] {
            let j = &joints[e.joint];
            body = j.sides[1 - e.child_side].body;
            v.push(body);
        }
        v.reverse();
        v
    };
    let entry = |body: usize| -> Option<(usize, usize)> {
        parent_edge[body].map(|e| (e.joint, e.child_side))
    };
    let mut loops = Vec::new();
    for (j, jt) in joints.iter().enumerate() {
        if in_tree[j] {
            continue;
        }
        let pa = path(jt.sides[0].body);
        let pb = path(jt.sides[1].body);
        let common = pa.iter().zip(&pb).take_while(|(x, y)| x == y).count();
        let lca = pa[common - 1];
        let mut arms = Vec::new();
        // Exit point of the LCA towards a and towards b.
        let exit_towards = |p: &Vec<usize>, k: usize, cut_side: usize| -> (usize, usize) {
            if k < p.len() {
                let e = parent_edge[p[k]].expect("non-root body has a parent edge");
                (e.joint, 1 - e.child_side)
            } else {
                (j, cut_side)
            }
        };
        let ea = exit_towards(&pa, common, 0);
        let eb = exit_towards(&pb, common, 1);
        arms.push(Arm {
            body: lca,
            to: ea,
            from: eb,
            sign: 1.0,
        });
        for (p, sign, cut_side) in [(&pa, 1.0, 0usize), (&pb, -1.0, 1usize)] {
            for k in common..p.len() {
                let body = p[k];
                let from = entry(body).expect("non-root body has an entry");
                let to = exit_towards(p, k + 1, cut_side);
                arms.push(Arm {
                    body,
                    to,
                    from,
                    sign,
                });
            }
        }
        loops.push(LoopDef { cut_joint: j, arms });
    }
    loops
}

/// The input: its kind, joint index and reference θ.
///
/// # Errors
/// [`Error::UnknownIndex`] without an input, for a joint that does not exist or a rolling
/// pair; [`Error::InvalidParameter`] for a non-finite reference θ.
pub(super) fn input(bld: &PlanarBuilder, joints: &[Joint]) -> Result<(Input, usize, f64)> {
    let (ij, theta0) = bld.input.ok_or_else(|| Error::UnknownIndex {
        kind: "joint",
        index: usize::MAX,
        count: joints.len(),
        item: "PlanarBuilder::input (no input joint given)".into(),
    })?;
    finite(|| "input: reference θ".into(), theta0)?;
    let input = match joints.get(ij.index()) {
        None => {
            return Err(Error::UnknownIndex {
                kind: "joint",
                index: ij.index(),
                count: joints.len(),
                item: "PlanarBuilder::input".into(),
            })
        }
        Some(jt) => match (jt.kind, jt.prismatic) {
            (JointKind::Revolute, _) => Input::Angle {
                a: jt.sides[0].body,
                b: jt.sides[1].body,
            },
            (JointKind::Prismatic { .. }, Some((_, qi))) => Input::Slide { q: qi },
            _ => {
                return Err(Error::UnknownIndex {
                    kind: "joint",
                    index: ij.index(),
                    count: joints.len(),
                    item: "PlanarBuilder::input (a rolling pair cannot be the input)".into(),
                })
            }
        },
    };
    Ok((input, ij.index(), theta0))
}
