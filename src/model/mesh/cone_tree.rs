//! Sums of weighted face normals within an angle of a direction, for the faces around one
//! vertex of high valence: a tree of cones over the unit normals, each node holding its
//! faces' weighted sum, so that a query adds whole nodes that lie inside the angle, skips
//! nodes outside it and tests faces one by one only near its edge.
//!
//! Crease splitting asks, for each corner, for the sum over the faces around its vertex whose
//! normal is within the crease angle of its own face's. Done face by face that is quadratic in
//! the valence (an 80 000 triangle fan: seconds; 400 000: minutes); the tree makes it about
//! k √k for a vertex of valence k, and k log k where the normals are spread.

use glam::DVec3;

/// Faces a leaf holds, tested one by one.
const LEAF: usize = 8;

/// A cone's edge is trusted this far (radians) from the angle: nearer, its faces are tested
/// one by one with the exact dot-product test the direct sum uses. Angles from `atan2` are
/// accurate to about 1e-15 here; the margin makes a whole-node decision agree with every
/// face's own test.
const MARGIN: f64 = 1e-6;

struct Node {
    /// The node's faces: `order[start..end]`.
    start: u32,
    end: u32,
    /// Children, or `u32::MAX` for a leaf.
    left: u32,
    right: u32,
    /// The weighted sum of the node's faces' normals.
    sum: DVec3,
    /// The cone: its axis (a unit vector) and the largest angle from it to a face's normal.
    axis: DVec3,
    radius: f64,
}

/// The tree over one vertex's faces: their unit normals and weights.
pub(crate) struct ConeTree {
    normals: Vec<DVec3>,
    weighted: Vec<DVec3>,
    nodes: Vec<Node>,
}

/// The angle between two unit vectors, accurate near 0 and π alike.
fn angle(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

impl ConeTree {
    /// A tree over faces given as (unit normal, weight); zero normals are left out (their
    /// weighted normal is zero: they add nothing to any sum).
    pub(crate) fn new(faces: impl Iterator<Item = (DVec3, f64)>) -> ConeTree {
        let (mut normals, mut weighted) = (Vec::new(), Vec::new());
        for (n, w) in faces {
            if n != DVec3::ZERO {
                normals.push(n);
                weighted.push(w * n);
            }
        }
        let mut tree = ConeTree { normals, weighted, nodes: Vec::new() };
        let mut order: Vec<u32> = (0..tree.normals.len() as u32).collect();
        if !order.is_empty() {
            tree.build(&mut order, 0);
        }
        // Faces in tree order, so that a node's are one slice.
        tree.normals = order.iter().map(|&i| tree.normals[i as usize]).collect();
        tree.weighted = order.iter().map(|&i| tree.weighted[i as usize]).collect();
        tree
    }

    /// Builds the node over `order` (the faces at `start..` in tree order) and returns its
    /// index; splits at the median along the axis of the widest extent.
    fn build(&mut self, order: &mut [u32], start: usize) -> u32 {
        let normal = |i: &u32| self.normals[*i as usize];
        let (mut low, mut high) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        let mut sum = DVec3::ZERO;
        let mut mean = DVec3::ZERO;
        for i in order.iter() {
            let n = normal(i);
            (low, high) = (low.min(n), high.max(n));
            sum += self.weighted[*i as usize];
            mean += n;
        }
        let axis = match super::unit_or_zero(mean) {
            // Normals that cancel (opposite faces): any axis, the radius covers them.
            DVec3::ZERO => normal(&order[0]),
            axis => axis,
        };
        let radius = order.iter().map(|i| angle(axis, normal(i))).fold(0.0, f64::max);
        let index = self.nodes.len() as u32;
        let end = (start + order.len()) as u32;
        self.nodes.push(Node {
            start: start as u32,
            end,
            left: u32::MAX,
            right: u32::MAX,
            sum,
            axis,
            radius,
        });
        if order.len() > LEAF {
            let extent = high - low;
            let along = if extent.x >= extent.y && extent.x >= extent.z {
                0
            } else if extent.y >= extent.z {
                1
            } else {
                2
            };
            let middle = order.len() / 2;
            order.select_nth_unstable_by(middle, |a, b| {
                normal(a)[along].total_cmp(&normal(b)[along]).then(a.cmp(b))
            });
            let (first, second) = order.split_at_mut(middle);
            let left = self.build(first, start);
            let right = self.build(second, start + middle);
            let node = &mut self.nodes[index as usize];
            (node.left, node.right) = (left, right);
        }
        index
    }

    /// The weighted sum of every face.
    pub(crate) fn total(&self) -> DVec3 {
        self.nodes.first().map_or(DVec3::ZERO, |node| node.sum)
    }

    /// The weighted sum of the faces whose unit normal `n` has `n · direction >= threshold`
    /// (`direction` a unit vector; `threshold` the cosine of `limit` radians, less a little).
    pub(crate) fn sum_within(&self, direction: DVec3, threshold: f64, limit: f64) -> DVec3 {
        let mut sum = DVec3::ZERO;
        if self.nodes.is_empty() {
            return sum;
        }
        let mut stack = vec![0u32];
        while let Some(index) = stack.pop() {
            let node = &self.nodes[index as usize];
            let away = angle(direction, node.axis);
            if away + node.radius + MARGIN <= limit {
                sum += node.sum;
            } else if away - node.radius - MARGIN > limit {
                continue;
            } else if node.left == u32::MAX {
                let range = node.start as usize..node.end as usize;
                for (n, w) in self.normals[range.clone()].iter().zip(&self.weighted[range]) {
                    if n.dot(direction) >= threshold {
                        sum += *w;
                    }
                }
            } else {
                stack.push(node.right);
                stack.push(node.left);
            }
        }
        sum
    }
}
