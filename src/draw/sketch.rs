//! What each body looks like in its own frame, derived from the joints.

use crate::linkage::{JointKind, JointView, Linkage};
use crate::math::{perp, Vec2};

/// Points closer than this (m) are one point.
const SAME_POINT: f64 = 1e-9;

/// A circle fixed in a body: the disc of a rolling pair, drawn with a spoke so its turning
/// shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disc {
    /// Centre, body frame, m.
    pub centre: Vec2,
    /// Radius, m.
    pub radius: f64,
}

/// The look of one body, in its own frame (m).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BodyShape {
    /// Outline points: two make a bar, three or more a plate (their convex hull), fewer
    /// draw no link. [`Sketch::of`] puts the body's joint points here.
    pub outline: Vec<Vec2>,
    /// Joint circles.
    pub joints: Vec<Vec2>,
    /// Discs (wheels of rolling pairs).
    pub discs: Vec<Disc>,
    /// Slider blocks (the sliding point of a prismatic pair), drawn square to the body's x
    /// axis.
    pub blocks: Vec<Vec2>,
    /// Further closed polygons in the body's colour (a carriage box on a frame), each a
    /// list of points.
    pub polygons: Vec<Vec<Vec2>>,
}

impl BodyShape {
    /// Adds `p` to the outline unless it is already there.
    pub fn add_outline_point(&mut self, p: Vec2) {
        push_unique(&mut self.outline, p);
    }

    /// Adds a joint circle at `p` (and the point to the outline) unless it is already there.
    pub fn add_joint(&mut self, p: Vec2) {
        push_unique(&mut self.joints, p);
        push_unique(&mut self.outline, p);
    }

    /// Whether the shape draws anything.
    pub fn is_empty(&self) -> bool {
        self.outline.len() < 2
            && self.joints.is_empty()
            && self.discs.is_empty()
            && self.blocks.is_empty()
            && self.polygons.is_empty()
    }
}

fn push_unique(v: &mut Vec<Vec2>, p: Vec2) {
    if !v.iter().any(|q| (q - p).norm() < SAME_POINT) {
        v.push(p);
    }
}

/// A revolute pair with the ground: a hatched pivot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pivot {
    /// World (ground-frame) position, m.
    pub at: Vec2,
    /// The moving body it holds.
    pub body: usize,
}

/// A straight ground line (the track of a rolling or sliding pair with the ground), drawn
/// across the picture, hatched on its right-hand side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundLine {
    /// A point of the line, ground frame, m.
    pub point: Vec2,
    /// Its direction (unit), ground frame.
    pub direction: Vec2,
}

/// What a linkage looks like: a shape per body (by body index, the ground's unused), the
/// ground pivots and ground lines.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Sketch {
    /// Shapes by body index; index 0 is the ground and is not drawn.
    pub bodies: Vec<BodyShape>,
    /// Hatched ground pivots.
    pub pivots: Vec<Pivot>,
    /// Ground lines.
    pub ground_lines: Vec<GroundLine>,
}

impl Sketch {
    /// An empty sketch of `bodies` bodies (the ground included).
    pub fn new(bodies: usize) -> Self {
        Self {
            bodies: vec![BodyShape::default(); bodies],
            ..Default::default()
        }
    }

    /// The sketch of a linkage from its [`joints`](Linkage::joints): every joint point
    /// becomes an outline point of its body, and each pair one joint circle (on its body
    /// b, or a when b is the ground); a revolute pair with the
    /// ground adds a pivot; a rolling pair adds a disc on its disc body, a prismatic pair a
    /// block on its sliding body; either adds a ground line when its line body is the
    /// ground. A linkage that shows no joints gives a sketch with empty shapes.
    ///
    /// # Example
    /// ```
    /// use linkdyn::{draw::Sketch, reference, Assembly};
    /// let (fb, _) = reference::four_bar(0.10, 0.03, 0.09, 0.07, Assembly::Open, 0.0)?;
    /// let s = Sketch::of(&fb);
    /// assert_eq!((s.bodies.len(), s.pivots.len()), (4, 2));
    /// assert_eq!(s.bodies[2].outline.len(), 2); // the coupler is a bar
    /// # Ok::<(), linkdyn::Error>(())
    /// ```
    pub fn of<L: Linkage + ?Sized>(linkage: &L) -> Self {
        let mut s = Self::new(linkage.body_count());
        for j in linkage.joints() {
            s.add_joint_view(&j);
        }
        s
    }

    fn add_joint_view(&mut self, j: &JointView) {
        let n = self.bodies.len();
        if j.a >= n || j.b >= n {
            return;
        }
        match j.kind {
            JointKind::Revolute => {
                // One circle per pair, on body b (on a when b is the ground).
                let (circle, other) = if j.b != 0 {
                    ((j.b, j.point_b), (j.a, j.point_a))
                } else {
                    ((j.a, j.point_a), (j.b, j.point_b))
                };
                if circle.0 != 0 {
                    self.bodies[circle.0].add_joint(circle.1);
                }
                if other.0 != 0 {
                    self.bodies[other.0].add_outline_point(other.1);
                }
                if j.a == 0 && j.b != 0 {
                    self.pivots.push(Pivot {
                        at: j.point_a,
                        body: j.b,
                    });
                } else if j.b == 0 && j.a != 0 {
                    self.pivots.push(Pivot {
                        at: j.point_b,
                        body: j.a,
                    });
                }
            }
            JointKind::Prismatic { direction } | JointKind::Rolling { direction, .. } => {
                if j.a == 0 {
                    let d = direction.try_normalize(0.0).unwrap_or(Vec2::new(1.0, 0.0));
                    // A rolling pair's JointView point is on the line of disc centres,
                    // one radius to the left of the track.
                    let point = match j.kind {
                        JointKind::Rolling { radius, .. } => j.point_a - perp(d) * radius,
                        _ => j.point_a,
                    };
                    self.ground_lines.push(GroundLine {
                        point,
                        direction: d,
                    });
                } else {
                    self.bodies[j.a].add_outline_point(j.point_a);
                }
                if j.b != 0 {
                    let shape = &mut self.bodies[j.b];
                    match j.kind {
                        JointKind::Rolling { radius, .. } => shape.discs.push(Disc {
                            centre: j.point_b,
                            radius,
                        }),
                        _ => push_unique(&mut shape.blocks, j.point_b),
                    }
                    shape.add_joint(j.point_b);
                }
            }
        }
    }
}

/// Convex hull (counter-clockwise, Andrew's monotone chain) of `points`; collinear points
/// give the two ends.
pub(crate) fn convex_hull(points: &[Vec2]) -> Vec<Vec2> {
    let mut p: Vec<Vec2> = points.to_vec();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup_by(|a, b| (*a - *b).norm() < SAME_POINT);
    if p.len() < 3 {
        return p;
    }
    let cross = |o: Vec2, a: Vec2, b: Vec2| (a - o).perp(&(b - o));
    let mut hull: Vec<Vec2> = Vec::with_capacity(2 * p.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &Vec2>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for &q in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], q) <= 0.0
            {
                hull.pop();
            }
            hull.push(q);
        }
        hull.pop();
    }
    hull
}
