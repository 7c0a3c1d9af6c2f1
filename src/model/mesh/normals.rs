//! Face normals, corner angles, and averaged vertex normals with crease splitting.

use glam::DVec3;
use std::collections::HashMap;

use super::cone_tree::ConeTree;
use super::Topology;
use crate::model::scene::NormalWeighting;

/// normalize((p1 - p0) x (p2 - p0)): out of the counter-clockwise side; zero for a
/// degenerate triangle.
pub fn face_normal(p0: DVec3, p1: DVec3, p2: DVec3) -> DVec3 {
    // The edges are scaled to unit size first: the cross product of two 1e-200 edges would
    // underflow to zero (and of two 1e200 edges overflow) although the direction is clear.
    let scaled = |e: DVec3| {
        let m = e.abs().max_element();
        if m > 0.0 && m.is_finite() {
            e / m
        } else {
            e
        }
    };
    unit_or_zero(scaled(p1 - p0).cross(scaled(p2 - p0)))
}

/// The interior angle at each corner, in radians; 0 at a corner with a zero-length edge.
pub fn corner_angles(p0: DVec3, p1: DVec3, p2: DVec3) -> [f64; 3] {
    let angle = |a: DVec3, b: DVec3| a.cross(b).length().atan2(a.dot(b));
    [angle(p1 - p0, p2 - p0), angle(p2 - p1, p0 - p1), angle(p0 - p2, p1 - p2)]
}

/// A unit vector, or zero where the length is zero (scaled first so that neither huge nor
/// tiny vectors over- or underflow).
pub(crate) fn unit_or_zero(v: DVec3) -> DVec3 {
    let m = v.abs().max_element();
    if m == 0.0 || !m.is_finite() {
        return DVec3::ZERO;
    }
    let s = v / m;
    s / s.length()
}

/// Above this many corners a vertex's creased means are summed through a `ConeTree`.
const TREE_VALENCE: usize = 128;

/// Each corner's normal for flat shading: its triangle's plane normal.
pub fn flat_corner_normals(topology: &Topology) -> Vec<[DVec3; 3]> {
    (0..topology.triangles.len())
        .map(|t| {
            let n =
                face_normal(topology.corner(t, 0), topology.corner(t, 1), topology.corner(t, 2));
            [n; 3]
        })
        .collect()
}

/// Each corner's normal is the corner-angle-weighted mean of the face normals around its
/// vertex, taking only faces whose normal is within `crease_angle` degrees of this corner's
/// own face (so a ridge sharper than the crease keeps two normals). A vertex whose weighted
/// sum is zero (opposite faces cancelling) falls back to its own face's normal.
pub fn smooth_corner_normals(topology: &Topology, crease_angle: f64) -> Vec<[DVec3; 3]> {
    smooth_corner_normals_weighted(topology, crease_angle, NormalWeighting::Angle)
}

/// `smooth_corner_normals` with the faces around a vertex weighted by `weighting`: the
/// corner's angle, the face's area, or 1 each.
pub fn smooth_corner_normals_weighted(
    topology: &Topology,
    crease_angle: f64,
    weighting: NormalWeighting,
) -> Vec<[DVec3; 3]> {
    match smooth_normals(topology, crease_angle, weighting, false) {
        SmoothNormals::Corners(corners) => corners,
        // Not asked for: every corner its vertex's normal.
        SmoothNormals::Vertices(means) => {
            topology.triangles.iter().map(|triangle| triangle.map(|v| means[v as usize])).collect()
        }
    }
}

/// Smooth normals as `smooth_corner_normals_weighted` makes them: a normal each corner, or,
/// where every corner of a vertex has the same one, a normal each vertex.
pub(crate) enum SmoothNormals {
    Corners(Vec<[DVec3; 3]>),
    /// Position v's normal for every corner at v: without a crease, where every position is
    /// some triangle's corner and no vertex's mean is zero (which would fall back to each
    /// corner's own face).
    Vertices(Vec<DVec3>),
}

/// The triangles a thread takes at least.
const RUN: usize = 1 << 14;

/// Triangle t's face normal and its corners' weights.
fn face_and_weights(
    topology: &Topology,
    t: usize,
    weighting: NormalWeighting,
) -> (DVec3, [f64; 3]) {
    let [p0, p1, p2] = [0, 1, 2].map(|k| topology.corner(t, k));
    let weights = match weighting {
        NormalWeighting::Angle => corner_angles(p0, p1, p2),
        NormalWeighting::Area => [0.5 * (p1 - p0).cross(p2 - p0).length(); 3],
        NormalWeighting::Uniform => [1.0; 3],
    };
    (face_normal(p0, p1, p2), weights)
}

/// Each vertex's mean of all its faces (no crease), where every position is some triangle's
/// corner and no mean is zero; None otherwise. The faces' normals and weights are made a block
/// of triangles at a time (on every core) and added to their vertices' sums in triangle and
/// corner order: the same sums, in the same order, as the corners' lists of `smooth_normals`
/// give, without those lists or an array of a normal and three weights a triangle (for a
/// million triangles, 80 MB of fresh pages whose faults cost more than the sums).
fn vertex_means(topology: &Topology, weighting: NormalWeighting) -> Option<Vec<DVec3>> {
    const BLOCK: usize = 1 << 16;
    let (count, vertices) = (topology.triangles.len(), topology.positions.len());
    let mut sums = vec![DVec3::ZERO; vertices];
    let mut used = vec![false; vertices];
    let size = BLOCK.min(count);
    let (mut faces, mut weights) = (vec![DVec3::ZERO; size], vec![[0.0; 3]; size]);
    for start in (0..count).step_by(BLOCK) {
        let n = BLOCK.min(count - start);
        crate::threads::fill_pair(&mut faces[..n], &mut weights[..n], RUN, |i| {
            face_and_weights(topology, start + i, weighting)
        });
        for (i, triangle) in topology.triangles[start..start + n].iter().enumerate() {
            for (k, &v) in triangle.iter().enumerate() {
                if let (Some(sum), Some(used)) =
                    (sums.get_mut(v as usize), used.get_mut(v as usize))
                {
                    *sum += weights[i][k] * faces[i];
                    *used = true;
                }
            }
        }
    }
    if !used.iter().all(|&u| u) {
        return None;
    }
    crate::threads::map_in_place(&mut sums, RUN, unit_or_zero);
    sums.iter().all(|&n| n != DVec3::ZERO).then_some(sums)
}

/// `smooth_corner_normals_weighted`, a normal each vertex where `per_vertex` allows it and the
/// corners' normals are their vertices' (the same values: a mesh of one vertex a position
/// needs no corner array three times the triangles' and no search for equal normals).
pub(crate) fn smooth_normals(
    topology: &Topology,
    crease_angle: f64,
    weighting: NormalWeighting,
    per_vertex: bool,
) -> SmoothNormals {
    let count = topology.triangles.len();
    let splitting = crease_angle < 180.0;
    if per_vertex && !splitting {
        if let Some(means) = vertex_means(topology, weighting) {
            return SmoothNormals::Vertices(means);
        }
    }
    // Each face's normal and its corners' weights, on every core (a million faces' angles
    // are a million arc tangents).
    let (mut faces, mut angles) = (vec![DVec3::ZERO; count], vec![[0.0; 3]; count]);
    crate::threads::fill_pair(&mut faces, &mut angles, RUN, |t| {
        face_and_weights(topology, t, weighting)
    });
    // The corners around each vertex, as (triangle, corner) pairs, in triangle order: vertex
    // v's are `corners[first[v]..first[v + 1]]` (one array for all, not a list a vertex).
    let vertices = topology.positions.len();
    let mut first = vec![0usize; vertices + 1];
    for &v in topology.triangles.iter().flatten() {
        if let Some(slot) = first.get_mut(v as usize + 1) {
            *slot += 1;
        }
    }
    for v in 0..vertices {
        first[v + 1] += first[v];
    }
    let mut next = first.clone();
    let mut corners = vec![(0u32, 0u8); first[vertices]];
    for (t, triangle) in topology.triangles.iter().enumerate() {
        for (k, &v) in triangle.iter().enumerate() {
            if let Some(at) = next.get_mut(v as usize) {
                corners[*at] = (t as u32, k as u8);
                *at += 1;
            }
        }
    }
    let around = |v: usize| &corners[first[v]..first[v + 1]];
    // Slightly below the cosine so that a dihedral angle equal to the crease stays smooth.
    let threshold = crease_angle.to_radians().cos() - 1e-9;
    // Around a vertex of high valence the faces within the crease are summed through a tree
    // of cones (the same faces, added in the tree's order: equal to the direct sum to within
    // rounding); around the usual vertices, directly, face by face.
    let limit = if threshold <= -1.0 { 4.0 } else { threshold.min(1.0).acos() };
    let trees: HashMap<usize, ConeTree> = if splitting {
        (0..vertices)
            .filter(|&v| around(v).len() > TREE_VALENCE)
            .map(|v| {
                let faces = around(v).iter().map(|&(t, k)| {
                    let (t, k) = (t as usize, k as usize);
                    (faces[t], angles[t][k])
                });
                (v, ConeTree::new(faces))
            })
            .collect()
    } else {
        HashMap::new()
    };
    // The all-faces mean, shared by every corner of a vertex when nothing is split.
    let mean = |v: usize, own: usize| -> DVec3 {
        if let Some(tree) = trees.get(&v) {
            let sum = match faces[own] {
                // A degenerate own face takes the faces whose normal dots with zero above the
                // threshold: all or none.
                DVec3::ZERO if 0.0 >= threshold => tree.total(),
                DVec3::ZERO => DVec3::ZERO,
                direction => tree.sum_within(direction, threshold, limit),
            };
            return unit_or_zero(sum);
        }
        let mut sum = DVec3::ZERO;
        for &(t, k) in around(v) {
            let (t, k) = (t as usize, k as usize);
            if !splitting || t == own || faces[t].dot(faces[own]) >= threshold {
                sum += angles[t][k] * faces[t];
            }
        }
        unit_or_zero(sum)
    };
    // Linear in the corners for the usual meshes: which faces a corner's mean takes depends on
    // its own face only through that face's normal (and not at all without splitting), so the
    // mean is computed once per vertex and distinct own-face normal, the same sum in the same
    // order as computing it for each corner. (A degenerate own face, whose zero normal is
    // included by identity, is computed directly.)
    if !splitting {
        // One mean a vertex, whatever the corner's face; a zero mean (opposite faces
        // cancelling) falls back to the corner's own face.
        let mut means = vec![DVec3::ZERO; vertices];
        crate::threads::fill(&mut means, RUN, |v| mean(v, 0));
        let all_used = (0..vertices).all(|v| first[v + 1] > first[v]);
        if per_vertex && all_used && means.iter().all(|&n| n != DVec3::ZERO) {
            return SmoothNormals::Vertices(means);
        }
        let mut normals = vec![[DVec3::ZERO; 3]; count];
        crate::threads::fill(&mut normals, RUN, |t| {
            topology.triangles[t].map(|v| match means[v as usize] {
                DVec3::ZERO => faces[t],
                n => n,
            })
        });
        return SmoothNormals::Corners(normals);
    }
    const MEMO: usize = 16;
    let mut memo: Vec<Vec<([u64; 3], DVec3)>> = vec![Vec::new(); topology.positions.len()];
    let corners = topology
        .triangles
        .iter()
        .enumerate()
        .map(|(t, triangle)| {
            triangle.map(|v| {
                let v = v as usize;
                let cacheable = !splitting || faces[t] != DVec3::ZERO;
                let key = if splitting { faces[t].to_array().map(f64::to_bits) } else { [0; 3] };
                let cached = memo[v].iter().find(|(k, _)| cacheable && *k == key).map(|e| e.1);
                let n = match cached {
                    Some(n) => n,
                    None => {
                        let n = mean(v, t);
                        if cacheable && memo[v].len() < MEMO {
                            memo[v].push((key, n));
                        }
                        n
                    }
                };
                // A zero mean (opposite faces cancelling) falls back to the corner's own face.
                if n == DVec3::ZERO {
                    faces[t]
                } else {
                    n
                }
            })
        })
        .collect();
    SmoothNormals::Corners(corners)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::mesh::{shapes, weld};

    #[test]
    fn face_normal_points_out_of_the_counter_clockwise_side() {
        let n = face_normal(DVec3::ZERO, DVec3::X, DVec3::Y);
        assert_eq!(n, DVec3::Z);
        let n = face_normal(DVec3::ZERO, DVec3::Y, DVec3::X);
        assert_eq!(n, -DVec3::Z);
        assert_eq!(face_normal(DVec3::ZERO, DVec3::X, DVec3::X * 2.0), DVec3::ZERO);
        assert_eq!(face_normal(DVec3::ONE, DVec3::ONE, DVec3::ONE), DVec3::ZERO);
        let tiny = face_normal(DVec3::ZERO, DVec3::X * 1e-200, DVec3::Y * 1e-200);
        assert_eq!(tiny, DVec3::Z);
    }

    #[test]
    fn corner_angles_sum_to_pi() {
        let a = corner_angles(DVec3::ZERO, DVec3::X, DVec3::new(0.3, 2.0, 0.0));
        assert!((a.iter().sum::<f64>() - std::f64::consts::PI).abs() < 1e-12);
        let right = corner_angles(DVec3::ZERO, DVec3::X, DVec3::Y);
        assert!((right[0] - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert_eq!(corner_angles(DVec3::ZERO, DVec3::ZERO, DVec3::X)[0], 0.0);
    }

    #[test]
    fn cube_face_normals_are_the_axes() {
        let cube = shapes::cube(2.0);
        let normals = flat_corner_normals(&cube);
        for (t, corners) in normals.iter().enumerate() {
            let n = corners[0];
            assert_eq!(n.abs().max_element(), 1.0, "triangle {t}: {n}");
            assert_eq!(n.abs().min_element(), 0.0);
            // Outward: the face centre lies on the normal's side.
            let centre = (cube.corner(t, 0) + cube.corner(t, 1) + cube.corner(t, 2)) / 3.0;
            assert!(centre.dot(n) > 0.0);
        }
        let mut axes: Vec<_> = normals.iter().map(|c| c[0].to_array().map(|x| x as i32)).collect();
        axes.sort();
        axes.dedup();
        assert_eq!(axes.len(), 6);
    }

    #[test]
    fn smooth_cube_corners_point_along_the_diagonals() {
        // Angle weighting gives each of the three faces at a corner a total weight of pi/2,
        // whatever way each face is split into triangles.
        let cube = shapes::cube(2.0);
        for corners in smooth_corner_normals(&cube, 180.0) {
            for n in corners {
                let expected = DVec3::new(n.x.signum(), n.y.signum(), n.z.signum()).normalize();
                assert!((n - expected).length() < 1e-12, "{n}");
            }
        }
        // With a crease below 90 degrees every face keeps its own normal.
        assert_eq!(smooth_corner_normals(&cube, 89.0), flat_corner_normals(&cube));
    }

    #[test]
    fn smooth_sphere_normals_approach_the_analytic_ones() {
        let mut previous = f64::INFINITY;
        for segments in [8, 16, 32, 64] {
            let sphere = shapes::sphere(1.0, segments, segments / 2);
            let smooth = smooth_corner_normals(&sphere, 180.0);
            let exact = sphere.given_corner_normals().unwrap();
            let worst = smooth
                .iter()
                .flatten()
                .zip(exact.iter().flatten())
                .map(|(a, b)| a.angle_between(*b))
                .fold(0.0, f64::max);
            // Symmetric rings: the averaged normal of a vertex on a sphere is radial except
            // for the asymmetry of the triangle split, which shrinks with the tessellation.
            assert!(worst < previous || worst < 1e-9, "{segments}: {worst} after {previous}");
            assert!(worst < 0.2, "{segments}: {worst}");
            previous = worst;
        }
    }

    /// Two faces meeting at a ridge along the z axis at the top, at a right angle.
    fn roof() -> Topology {
        let ridge = [DVec3::new(0.0, 1.0, -1.0), DVec3::new(0.0, 1.0, 1.0)];
        let left = [DVec3::new(-1.0, 0.0, -1.0), DVec3::new(-1.0, 0.0, 1.0)];
        let right = [DVec3::new(1.0, 0.0, -1.0), DVec3::new(1.0, 0.0, 1.0)];
        weld(
            &[
                [left[0], left[1], ridge[1]],
                [left[0], ridge[1], ridge[0]],
                [right[1], right[0], ridge[0]],
                [right[1], ridge[0], ridge[1]],
            ],
            None,
        )
    }

    #[test]
    fn roof_ridge_is_flattened_without_crease_and_kept_with_it() {
        let roof = roof();
        let faces = flat_corner_normals(&roof);
        assert!((faces[0][0] - DVec3::new(-1.0, 1.0, 0.0).normalize()).length() < 1e-12);
        assert!((faces[2][0] - DVec3::new(1.0, 1.0, 0.0).normalize()).length() < 1e-12);
        let averaged = smooth_corner_normals(&roof, 180.0);
        // Triangle 0's corner 2 is on the ridge: straight up, the ridge flattened.
        assert!((averaged[0][2] - DVec3::Y).length() < 1e-12, "{}", averaged[0][2]);
        // The faces meet at 90 degrees; a 60 degree crease splits the ridge.
        let creased = smooth_corner_normals(&roof, 60.0);
        assert_eq!(creased, faces);
        // Exactly at the crease angle the edge stays smooth.
        assert!((smooth_corner_normals(&roof, 90.0)[0][2] - DVec3::Y).length() < 1e-12);
    }

    #[test]
    fn cancelling_normals_fall_back_to_the_face() {
        // Two faces back to back on the same three points.
        let p = [DVec3::ZERO, DVec3::X, DVec3::Y];
        let topology = weld(&[p, [p[0], p[2], p[1]]], None);
        let n = smooth_corner_normals(&topology, 180.0);
        assert_eq!(n[0], [DVec3::Z; 3]);
        assert_eq!(n[1], [-DVec3::Z; 3]);
    }
}

#[cfg(test)]
mod linear {
    use super::*;

    /// A hub vertex shared by `n` triangles of slightly different normals, with a crease
    /// between every other pair.
    fn fan(n: u32) -> Topology {
        let mut positions = vec![DVec3::ZERO];
        for i in 0..=n {
            let a = i as f64 / n as f64 * std::f64::consts::PI;
            positions.push(DVec3::new(a.cos(), a.sin(), 0.3 * (i % 3) as f64));
        }
        let triangles = (0..n).map(|i| [0, i + 1, i + 2]).collect();
        Topology { positions, triangles, ..Topology::default() }
    }

    /// The definition, corner by corner (quadratic in a vertex's valence).
    fn direct(topology: &Topology, crease_angle: f64) -> Vec<[DVec3; 3]> {
        let faces: Vec<DVec3> = (0..topology.triangles.len())
            .map(|t| {
                face_normal(topology.corner(t, 0), topology.corner(t, 1), topology.corner(t, 2))
            })
            .collect();
        let threshold = crease_angle.to_radians().cos() - 1e-9;
        topology
            .triangles
            .iter()
            .enumerate()
            .map(|(own, triangle)| {
                triangle.map(|v| {
                    let mut sum = DVec3::ZERO;
                    for (t, other) in topology.triangles.iter().enumerate() {
                        for (k, &w) in other.iter().enumerate() {
                            let p = [0, 1, 2].map(|c| topology.corner(t, c));
                            if w == v
                                && (crease_angle >= 180.0
                                    || t == own
                                    || faces[t].dot(faces[own]) >= threshold)
                            {
                                sum += corner_angles(p[0], p[1], p[2])[k] * faces[t];
                            }
                        }
                    }
                    let n = unit_or_zero(sum);
                    if n == DVec3::ZERO {
                        faces[own]
                    } else {
                        n
                    }
                })
            })
            .collect()
    }

    #[test]
    fn the_shared_means_equal_the_definition_bit_for_bit() {
        for crease in [180.0, 60.0, 20.0] {
            let topology = fan(TREE_VALENCE as u32);
            assert_eq!(
                smooth_corner_normals(&topology, crease),
                direct(&topology, crease),
                "{crease}"
            );
        }
    }

    /// A hub whose faces' normals are spread over a wide cone, each at its own angle, so that
    /// a crease takes a different set of faces at nearly every corner.
    fn spread_fan(n: u32) -> Topology {
        let mut positions = vec![DVec3::ZERO];
        for i in 0..=n {
            let a = i as f64 / n as f64 * 2.0 * std::f64::consts::PI;
            let lift = ((i as f64 * 0.618_033_988_75).fract() - 0.5) * 1.6;
            positions.push(DVec3::new(a.cos(), a.sin(), lift));
        }
        let triangles = (0..n).map(|i| [0, i + 1, i + 2]).collect();
        Topology { positions, triangles, ..Topology::default() }
    }

    #[test]
    fn a_creased_hub_of_high_valence_takes_the_definitions_faces() {
        // Past TREE_VALENCE the faces within the crease are summed through the cone tree: the
        // same faces as the definition's, in another order.
        for (topology, creases) in
            [(fan(300), [60.0, 20.0, 5.0]), (spread_fan(2000), [40.0, 15.0, 1.0])]
        {
            for crease in creases {
                let fast = smooth_corner_normals(&topology, crease);
                let slow = direct(&topology, crease);
                for (t, (a, b)) in fast.iter().zip(&slow).enumerate() {
                    for k in 0..3 {
                        let off = (a[k] - b[k]).length();
                        assert!(off < 1e-12, "crease {crease}, triangle {t}: {} {}", a[k], b[k]);
                    }
                }
                // Not every corner of the hub gets one normal: the crease does split it.
                let hub: std::collections::HashSet<_> =
                    fast.iter().map(|c| c[0].to_array().map(f64::to_bits)).collect();
                assert!(hub.len() > 10, "crease {crease}: {} normals at the hub", hub.len());
            }
        }
    }

    #[test]
    fn a_creased_hub_of_many_corners_is_not_quadratic() {
        // 400 000 corners at one vertex with a crease (the definition: 1.6e11 face visits, past
        // two minutes); a sample of corners checked against it. The time is not asserted.
        let topology = spread_fan(400_000);
        let fast = smooth_corner_normals(&topology, 10.0);
        let faces: Vec<DVec3> = (0..topology.triangles.len())
            .map(|t| {
                face_normal(topology.corner(t, 0), topology.corner(t, 1), topology.corner(t, 2))
            })
            .collect();
        let threshold = 10f64.to_radians().cos() - 1e-9;
        for own in (0..topology.triangles.len()).step_by(39_999) {
            let mut sum = DVec3::ZERO;
            for (t, triangle) in topology.triangles.iter().enumerate() {
                if faces[t].dot(faces[own]) >= threshold {
                    let p = triangle.map(|v| topology.positions[v as usize]);
                    sum += corner_angles(p[0], p[1], p[2])[0] * faces[t];
                }
            }
            let expected = unit_or_zero(sum);
            assert!(
                (fast[own][0] - expected).length() < 1e-12,
                "{own}: {} {expected}",
                fast[own][0]
            );
        }
    }

    #[test]
    fn a_hub_of_many_corners_gets_one_normal() {
        // 200 000 corners at one vertex: computed once (the definition would visit 4e10
        // corners). What this costs is not asserted here.
        let normals = smooth_corner_normals(&fan(200_000), 180.0);
        assert_eq!(normals.len(), 200_000);
        assert!(normals.iter().all(|c| c[0] == normals[0][0]));
    }
}
