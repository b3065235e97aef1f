//! Reading the solve plan off the linkage graph at build time: the input body's step
//! relative to the base, the closed-form dyads one after another (each with its assembly
//! mode from the reference pose), and the layout of the reduced Newton over what is left.

use super::reduced::{Node, Reduced};
use super::InputStep;
use crate::kinematics::Configuration;
use crate::linkage::closed_form::{Context, DyadStep};
use crate::linkage::joint::Joint;
use crate::linkage::motion::{cross, Anchor};
use crate::linkage::JointKind;
use crate::math::Vec2;

/// The base (the input joint's reference body, the ground when the input touches it) and
/// the input body's motion relative to it; `None` for a rolling input.
pub(super) fn input_step(cx: &Context<'_>) -> Option<(usize, InputStep)> {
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
pub(super) fn next_dyad(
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
pub(super) fn reduced_plan(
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
