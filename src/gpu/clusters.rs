//! Cluster back-face culling: a dense mesh's triangles in runs of `CLUSTER_TRIANGLES`
//! consecutive ones, each run with a bounding sphere and a cone around its face normals, so
//! that a frame skips the runs that face away from the eye as a whole. The device would shade
//! their vertices and set them up only to cull every one of them (on lavapipe a back face
//! costs about half of a front one); skipping them keeps the image, since only triangles the
//! rasteriser culls are left out, and the rest are drawn in their own order.
//!
//! A run is left out only when every one of its triangles faces away by a margin: the cosine
//! between its normal and the direction to the eye is below `-MARGIN` at every point of it, so
//! that neither f32 transforms nor the rasteriser's snapping of vertices to its sub-pixel grid
//! could turn one of them towards the eye.
//!
//! Each run also has a cone around its vertex normals (`Cluster::unlit_by`): a light that every
//! normal the run's vertices interpolate to faces away from, at every point of its sphere, adds
//! exactly nothing to it in Gouraud and Phong shading (the equation's direct term is 0 where
//! n . l <= 0), so a draw's runs are drawn with a light list without it (`gpu::light_lists`).

use glam::DVec3;

/// Triangles per cluster: small enough that a sphere's run spans a few degrees of normals,
/// large enough that the per-frame test and the draws it splits into stay cheap.
pub(crate) const CLUSTER_TRIANGLES: usize = 64;
/// Draws of fewer triangles are not clustered (their back faces cost less than the test).
pub(crate) const MIN_CLUSTERED_TRIANGLES: usize = 16 * 1024;
/// How far past edge-on (in cosine) every triangle of a skipped cluster is.
const MARGIN: f64 = 0.1;
/// How far past edge-on (in cosine) every shading normal of a run is from a light left out of
/// its list: room for the f32 transforms and normalisations of the shaders and for a fragment
/// whose interpolation weights the rasteriser's snapping puts a little outside its triangle.
const LIGHT_MARGIN: f64 = 0.01;
/// Room for where the shaders place a surface point and a light, relative to the magnitudes
/// (as `gpu::light_lists` allows for).
const LIGHT_POSITION_MARGIN: f64 = 1e-3;

/// A run of consecutive triangles of one draw, in object space and the winding uploaded.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Cluster {
    /// Its first triangle, counted from the draw's first.
    pub first: u32,
    /// How many triangles.
    pub count: u32,
    centre: [f32; 3],
    /// Over every corner's distance from `centre` (inflated for rounding); infinite: never
    /// skipped.
    radius: f32,
    /// The unit mean of its face normals.
    axis: [f32; 3],
    /// Cosine and sine of the cone's half-angle: the widest angle between `axis` and a face
    /// normal (with a little room for rounding). A cosine of 0 or less: never skipped.
    cos_spread: f32,
    sin_spread: f32,
    /// The cone around its corners' vertex normals, as `axis`, `cos_spread` and `sin_spread`
    /// are around its face normals (a cosine of 0 or less: every light reaches it).
    shading: Cone,
}

/// A unit axis and the cosine and sine of the widest angle from it.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Cone {
    axis: [f32; 3],
    cos: f32,
    sin: f32,
}

impl Cone {
    const NONE: Cone = Cone { axis: [0.0; 3], cos: -1.0, sin: 0.0 };
}

/// Where a light is in a draw's object space, for `Cluster::unlit_by`.
#[derive(Clone, Copy, Debug)]
pub(crate) enum LightAt {
    /// A point or spot light's position.
    Point(DVec3),
    /// The direction towards a directional light (l, of any length).
    Toward(DVec3),
}

/// Relative room for the f32 arithmetic of `build` in the radius and the spread.
const ROUNDING: f32 = 1e-4;

/// The clusters of the triangles `indices` (three per triangle) of `positions` with vertex
/// normals `normals` (none: no shading cone), or none for fewer than
/// `MIN_CLUSTERED_TRIANGLES`.
pub(crate) fn build(positions: &[[f32; 3]], normals: &[[f32; 3]], indices: &[u32]) -> Vec<Cluster> {
    if indices.len() / 3 < MIN_CLUSTERED_TRIANGLES {
        return Vec::new();
    }
    let runs = indices.len().div_ceil(3 * CLUSTER_TRIANGLES);
    // Two halves on two threads where there is enough to share (a 1M-triangle mesh: about
    // 10 ms in all).
    let threads = crate::threads::cpu_threads().min(2);
    let split = match threads > 1 && runs >= 4096 {
        true => runs / 2 * 3 * CLUSTER_TRIANGLES,
        false => indices.len(),
    };
    let (head, tail) = indices.split_at(split);
    let offset = (split / 3) as u32;
    std::thread::scope(|scope| {
        // Where no thread can be made, this one builds the second half too.
        let second = (!tail.is_empty()).then(|| {
            std::thread::Builder::new()
                .spawn_scoped(scope, || build_runs(positions, normals, tail, offset))
        });
        let mut clusters = build_runs(positions, normals, head, 0);
        match second {
            Some(Ok(handle)) => match handle.join() {
                Ok(rest) => clusters.extend(rest),
                // A panicked thread (it cannot: no indexing without a check) gives no culling.
                Err(_) => clusters.clear(),
            },
            Some(Err(_)) => clusters.extend(build_runs(positions, normals, tail, offset)),
            None => {}
        }
        clusters
    })
}

/// The clusters of `indices`, numbered from triangle `first`.
fn build_runs(
    positions: &[[f32; 3]],
    normals: &[[f32; 3]],
    indices: &[u32],
    first: u32,
) -> Vec<Cluster> {
    let mut clusters = Vec::with_capacity(indices.len() / 3 / CLUSTER_TRIANGLES + 1);
    let mut scratch = Scratch::default();
    for (k, run) in indices.chunks(3 * CLUSTER_TRIANGLES).enumerate() {
        let first = first + (k * CLUSTER_TRIANGLES) as u32;
        let count = (run.len() / 3) as u32;
        let never = Cluster {
            first,
            count,
            centre: [0.0; 3],
            radius: f32::INFINITY,
            axis: [0.0; 3],
            cos_spread: -1.0,
            sin_spread: 0.0,
            shading: Cone::NONE,
        };
        let found = cluster(positions, run, &mut scratch);
        let shading = |c: &Cluster| shading_cone(normals, run, glam::Vec3::from(c.axis));
        clusters.push(found.map_or(never, |c| Cluster { first, count, shading: shading(&c), ..c }));
    }
    clusters
}

/// One run's face normals, a component to an array: their lengths are taken four or eight
/// at a time (the square root and the division are most of a cluster's cost, and lane by
/// lane give what `Vec3::try_normalize` gives).
struct Scratch {
    x: [f32; CLUSTER_TRIANGLES],
    y: [f32; CLUSTER_TRIANGLES],
    z: [f32; CLUSTER_TRIANGLES],
    recip: [f32; CLUSTER_TRIANGLES],
}

impl Default for Scratch {
    fn default() -> Scratch {
        let zero = [0.0; CLUSTER_TRIANGLES];
        Scratch { x: zero, y: zero, z: zero, recip: zero }
    }
}

/// One run's sphere and cone; None where an index is out of range or a corner not finite
/// (never skipped: such a mesh is the renderer's to refuse, not this test's).
fn cluster(positions: &[[f32; 3]], run: &[u32], scratch: &mut Scratch) -> Option<Cluster> {
    use glam::Vec3;
    let corner = |i: u32| positions.get(i as usize).map(|&p| Vec3::from(p));
    let (mut low, mut high) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    let count = run.len() / 3;
    for (k, t) in run.chunks_exact(3).enumerate().take(CLUSTER_TRIANGLES) {
        let (a, b, c) = (corner(t[0])?, corner(t[1])?, corner(t[2])?);
        low = low.min(a).min(b).min(c);
        high = high.max(a).max(b).max(c);
        let n = (b - a).cross(c - a);
        (scratch.x[k], scratch.y[k], scratch.z[k]) = (n.x, n.y, n.z);
    }
    if !low.is_finite() || !high.is_finite() {
        return None;
    }
    // 1 / |n|, as `Vec3::length_recip` computes it.
    let Scratch { x, y, z, recip } = scratch;
    for k in 0..CLUSTER_TRIANGLES {
        recip[k] = 1.0 / (x[k] * x[k] + y[k] * y[k] + z[k] * z[k]).sqrt();
    }
    // Degenerate triangles are never drawn: they add no normal.
    let unit = |k: usize| {
        let r = recip[k];
        (r.is_finite() && r > 0.0).then(|| Vec3::new(x[k], y[k], z[k]) * r)
    };
    let sum = (0..count).filter_map(unit).fold(Vec3::ZERO, |sum, n| sum + n);
    let axis = sum.try_normalize()?;
    let least = (0..count).filter_map(unit).map(|n| n.dot(axis)).fold(1.0, f32::min);
    Some(sphere_and_cone(low, high, axis, least))
}

/// A cone around the vertex normals of a run's corners with the axis of its face normals'
/// cone or its opposite (`axis`: any axis holds them all, and a smooth mesh's vertex normals
/// lie around its faces'); none where a corner has no normal, or one not finite, or where they spread over a
/// right angle from it. A zero normal adds no direction (the shaders light it with ambient
/// light and emission alone). The least cosine comes from cos |cos| = (n . a) |n . a| /
/// (n . n), one pass and one division a corner: under 10 ms for the 3M corners of a
/// 1M-triangle mesh, on two threads.
fn shading_cone(normals: &[[f32; 3]], run: &[u32], axis: glam::Vec3) -> Cone {
    use glam::Vec3;
    // The least and the most of cos |cos| about the axis; the uploaded winding may be the
    // mirror of the normals' (a clockwise front face), so the axis may point either way.
    let (mut least, mut most) = (1.0f32, -1.0f32);
    for &i in run {
        let Some(&n) = normals.get(i as usize) else { return Cone::NONE };
        let n = Vec3::from(n);
        let (along, square) = (n.dot(axis), n.length_squared());
        if square > 0.0 {
            let f = along * along.abs() / square;
            (least, most) = (least.min(f), most.max(f));
        } else if square.is_nan() {
            return Cone::NONE;
        }
    }
    let (axis, least) = if -most > least { (-axis, -most) } else { (axis, least) };
    let cos = least.signum() * least.abs().sqrt() - ROUNDING;
    if cos.is_nan() || cos <= 0.0 || !axis.is_finite() {
        return Cone::NONE;
    }
    Cone { axis: axis.to_array(), cos, sin: (1.0 - cos * cos).max(0.0).sqrt() }
}

/// The cluster of a run whose corners span the box `low`..`high`, whose face normals' unit
/// mean is `axis` and whose least cosine to it is `least`.
fn sphere_and_cone(low: glam::Vec3, high: glam::Vec3, axis: glam::Vec3, least: f32) -> Cluster {
    // The box's centre and half-diagonal: a sphere around every corner, found in one pass.
    let centre = (low + high) * 0.5;
    let radius =
        (high - low).length() * 0.5 * (1.0 + ROUNDING) + ROUNDING * centre.abs().max_element();
    let cos_spread = (least - ROUNDING).clamp(-1.0, 1.0);
    let sin_spread = (1.0 - cos_spread * cos_spread).max(0.0).sqrt();
    Cluster {
        first: 0,
        count: 0,
        centre: centre.to_array(),
        radius,
        axis: axis.to_array(),
        cos_spread,
        sin_spread,
        shading: Cone::NONE,
    }
}

impl Cluster {
    /// Whether every triangle faces away from `eye` (object space) by the margin. `orientation`
    /// is the sign of the object transform's determinant: a mirroring transform turns the
    /// uploaded winding's normals around.
    pub(crate) fn faces_away(&self, eye: DVec3, orientation: f64) -> bool {
        if self.cos_spread <= 0.0 || !self.radius.is_finite() {
            return false;
        }
        let radius = self.radius as f64;
        let d = eye - DVec3::from(self.centre.map(f64::from));
        let distance = d.length();
        if distance.is_nan() || distance <= radius {
            return false;
        }
        // The angle beta between the direction to the eye and the cone's axis, less the
        // cone's half-angle alpha: how far the cone's nearest normal is from facing the eye.
        let axis = DVec3::from(self.axis.map(f64::from)) * orientation;
        let cos_beta = (d.dot(axis) / distance).clamp(-1.0, 1.0);
        let (cos_alpha, sin_alpha) = (self.cos_spread as f64, self.sin_spread as f64);
        if cos_beta >= cos_alpha {
            return false;
        }
        let sin_beta = (1.0 - cos_beta * cos_beta).max(0.0).sqrt();
        let cos_nearest = cos_beta * cos_alpha + sin_beta * sin_alpha;
        // The largest (e - p) . n over the cluster's sphere and cone, against the margin.
        distance * cos_nearest + radius < -MARGIN * (distance + radius)
    }

    /// Whether `light` (in object space) adds exactly nothing to this run's Gouraud and Phong
    /// shading: at every point of its sphere, every normal of its shading cone faces away from
    /// the light by `LIGHT_MARGIN`, so that n . l <= 0 where the shaders evaluate the equation
    /// (at its vertices, or at its fragments, whose normals and positions the vertices'
    /// interpolate). In object space, as the shaders' world space: a normal transforms by the
    /// inverse transpose, so n . (L - p) keeps its sign.
    pub(crate) fn unlit_by(&self, light: LightAt) -> bool {
        let Cone { axis, cos: cos_alpha, sin: sin_alpha } = self.shading;
        if cos_alpha <= 0.0 || !self.radius.is_finite() {
            return false;
        }
        let (cos_alpha, sin_alpha) = (cos_alpha as f64, sin_alpha as f64);
        let axis = DVec3::from(axis.map(f64::from));
        let centre = DVec3::from(self.centre.map(f64::from));
        // The light's direction from the centre, and the sphere's room for it.
        let (d, radius) = match light {
            LightAt::Point(at) => {
                let slack = LIGHT_POSITION_MARGIN * (at.length() + centre.length());
                (at - centre, self.radius as f64 + slack)
            }
            LightAt::Toward(l) => (l, 0.0),
        };
        let distance = d.length();
        if distance.is_nan() || distance <= radius || !distance.is_finite() {
            return false;
        }
        // As in `faces_away`: the cone's nearest normal to the light's direction.
        let cos_beta = (d.dot(axis) / distance).clamp(-1.0, 1.0);
        if cos_beta >= cos_alpha {
            return false;
        }
        let sin_beta = (1.0 - cos_beta * cos_beta).max(0.0).sqrt();
        let cos_nearest = cos_beta * cos_alpha + sin_beta * sin_alpha;
        distance * cos_nearest + radius < -LIGHT_MARGIN * (distance + radius)
    }
}

/// The runs of `clusters` that do not face away from `eye` (with `eye`'s orientation; None:
/// every run), merged where they follow each other and have the same list in `lists` (one per
/// cluster; None: one list): (first triangle, count, the list or None).
pub(crate) fn runs(
    clusters: &[Cluster],
    eye: Option<(DVec3, f64)>,
    lists: Option<&[u32]>,
) -> Vec<(u32, u32, Option<u32>)> {
    let mut runs: Vec<(u32, u32, Option<u32>)> = Vec::new();
    for (k, cluster) in clusters.iter().enumerate() {
        if eye.is_some_and(|(eye, orientation)| cluster.faces_away(eye, orientation)) {
            continue;
        }
        let list = lists.and_then(|l| l.get(k).copied());
        match runs.last_mut() {
            Some((first, count, last)) if *first + *count == cluster.first && *last == list => {
                *count += cluster.count
            }
            _ => runs.push((cluster.first, cluster.count, list)),
        }
    }
    runs
}

/// The eye the runs of dense meshes are chosen for, where back faces are culled (the runs of
/// a dense mesh that face away are not even drawn); None: every run is drawn.
pub(crate) fn draw_eye_position(settings: &super::options::FrameSettings) -> Option<glam::DVec3> {
    let culled =
        settings.shading.cull == crate::model::CullMode::Back && settings.options.cluster_culling;
    culled.then_some(settings.camera.eye)
}

/// The eye in a draw's object space and its transform's orientation (`Cluster::faces_away`),
/// where the draw has clusters and back faces are culled (`eye`).
pub(crate) fn draw_eye(
    eye: Option<glam::DVec3>,
    transform: Option<&crate::model::Transform>,
    clusters: &[Cluster],
) -> Option<(glam::DVec3, f64)> {
    match (eye, transform) {
        (Some(eye), Some(transform)) if !clusters.is_empty() => {
            let m = transform.matrix();
            Some((m.inverse().transform_point3(eye), m.determinant().signum()))
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::mesh::{mesh_with_normals, shape_topology};
    use crate::model::scene::{NormalMode, Shape};

    fn sphere(segments: u32) -> crate::model::mesh::Mesh {
        let shape = Shape::Sphere { radius: 1.0, segments, rings: segments / 2 };
        mesh_with_normals(&shape_topology(&shape), NormalMode::Analytic, 180.0)
    }

    /// Every triangle of a skipped cluster faces away from the eye by the margin, checked
    /// triangle by triangle at its corners; and a good share of a sphere's back is skipped.
    #[test]
    fn skipped_clusters_face_away_triangle_by_triangle() {
        let mesh = sphere(256);
        let clusters = build(&mesh.positions, &mesh.normals, &mesh.indices);
        assert_eq!(clusters.len(), (mesh.indices.len() / 3).div_ceil(CLUSTER_TRIANGLES));
        let corner = |i: u32| DVec3::from(mesh.positions[i as usize].map(f64::from));
        // From inside, every face of the sphere faces away (the rasteriser culls them all).
        for eye in [
            DVec3::new(0.0, 0.0, 3.0),
            DVec3::new(1.5, -2.0, 0.5),
            DVec3::new(0.0, 1.02, 0.0),
            DVec3::new(0.0, 0.0, 0.5),
        ] {
            let mut skipped = 0;
            for cluster in &clusters {
                if !cluster.faces_away(eye, 1.0) {
                    continue;
                }
                let start = 3 * cluster.first as usize;
                let end = start + 3 * cluster.count as usize;
                for t in mesh.indices[start..end].chunks_exact(3) {
                    let (a, b, c) = (corner(t[0]), corner(t[1]), corner(t[2]));
                    let Some(n) = (b - a).cross(c - a).try_normalize() else { continue };
                    for p in [a, b, c] {
                        let cosine = (eye - p).normalize().dot(n);
                        assert!(
                            cosine < -MARGIN * 0.9,
                            "a skipped triangle faces the eye: {cosine}"
                        );
                    }
                }
                skipped += cluster.count;
            }
            let total = (mesh.indices.len() / 3) as u32;
            if eye.length() > 2.0 {
                assert!(skipped > total / 4, "{skipped} of {total} skipped from {eye}");
            }
            // Mirrored, the same clusters face the other way.
            let mirrored = clusters.iter().filter(|c| c.faces_away(eye, -1.0)).count();
            assert!(mirrored > 0 || eye.length() < 2.0);
            assert!(clusters.iter().all(|c| !(c.faces_away(eye, 1.0) && c.faces_away(eye, -1.0))));
        }
        // Built on two threads, the clusters of one.
        let big = sphere(1024);
        assert_eq!(
            build(&big.positions, &big.normals, &big.indices),
            build_runs(&big.positions, &big.normals, &big.indices, 0)
        );
    }

    /// A run's normals as first written, triangle by triangle with `Vec3`'s own
    /// normalisation: the lane-wise lengths of `cluster` must give the same bits.
    fn reference(positions: &[[f32; 3]], run: &[u32]) -> Option<Cluster> {
        use glam::Vec3;
        let corner = |i: u32| positions.get(i as usize).map(|&p| Vec3::from(p));
        let (mut low, mut high) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        let mut normals = Vec::new();
        let mut sum = Vec3::ZERO;
        for t in run.chunks_exact(3) {
            let (a, b, c) = (corner(t[0])?, corner(t[1])?, corner(t[2])?);
            low = low.min(a).min(b).min(c);
            high = high.max(a).max(b).max(c);
            if let Some(n) = (b - a).cross(c - a).try_normalize() {
                normals.push(n);
                sum += n;
            }
        }
        if !low.is_finite() || !high.is_finite() {
            return None;
        }
        let axis = sum.try_normalize()?;
        let least = normals.iter().map(|n| n.dot(axis)).fold(1.0, f32::min);
        Some(sphere_and_cone(low, high, axis, least))
    }

    #[test]
    fn clusters_are_the_reference_to_the_bit() {
        let mut mesh = sphere(300);
        // Degenerate triangles (repeated and collinear corners) and a short last run.
        mesh.indices.extend([0, 0, 1, 5, 5, 5]);
        mesh.positions.extend([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]]);
        let n = mesh.positions.len() as u32;
        mesh.indices.extend([n - 3, n - 2, n - 1]);
        let mut scratch = Scratch::default();
        for run in mesh.indices.chunks(3 * CLUSTER_TRIANGLES) {
            let made = cluster(&mesh.positions, run, &mut scratch);
            let expected = reference(&mesh.positions, run);
            let bits = |c: Option<Cluster>| {
                c.map(|c| {
                    let mut v = vec![c.radius, c.cos_spread, c.sin_spread];
                    v.extend(c.centre.iter().chain(&c.axis));
                    v.iter().map(|f| f.to_bits()).collect::<Vec<_>>()
                })
            };
            assert_eq!(bits(made), bits(expected));
        }
        // A run whose corner is out of range, and one with a corner at infinity.
        assert_eq!(cluster(&mesh.positions, &[0, 1, n + 4], &mut scratch), None);
        let far = [[0.0, 0.0, 0.0], [f32::INFINITY, 0.0, 0.0], [0.0, 1.0, 0.0]];
        assert_eq!(cluster(&far, &[0, 1, 2], &mut scratch), None);
    }

    #[test]
    fn small_meshes_and_degenerate_runs_are_never_skipped() {
        let small = sphere(32);
        assert!(build(&small.positions, &small.normals, &small.indices).is_empty());
        // A run of one triangle and its reverse: the normals cancel, no cone.
        let positions = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let indices: Vec<u32> = [0, 1, 2, 0, 2, 1].repeat(MIN_CLUSTERED_TRIANGLES / 2);
        let clusters = build(&positions, &[], &indices);
        assert!(clusters.iter().all(|c| !c.faces_away(DVec3::new(0.0, 0.0, -5.0), 1.0)));
        // Indices past the positions: never skipped.
        let clusters = build(&positions, &[], &vec![7; 3 * MIN_CLUSTERED_TRIANGLES]);
        assert!(clusters.iter().all(|c| !c.faces_away(DVec3::new(0.0, 0.0, -5.0), 1.0)));
    }

    /// Where a run is unlit by a light, every normal its vertices interpolate to faces away
    /// from the light at every point its corners interpolate to, by the margin: checked at
    /// each triangle's corners and inside it. A light beside a sphere leaves out over a third
    /// of its runs, one inside it all of them; a run without normals keeps every light.
    #[test]
    fn runs_unlit_by_a_light_face_away_from_it_everywhere() {
        let mesh = sphere(256);
        let clusters = build(&mesh.positions, &mesh.normals, &mesh.indices);
        let at = |i: u32| {
            let i = i as usize;
            (
                DVec3::from(mesh.positions[i].map(f64::from)),
                DVec3::from(mesh.normals[i].map(f64::from)),
            )
        };
        let weights = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.2, 0.3, 0.5]];
        for light in [
            LightAt::Point(DVec3::new(3.0, 1.5, 0.0)),
            LightAt::Point(DVec3::new(0.0, 0.0, 1.05)),
            LightAt::Toward(DVec3::new(0.0, -2.0, 1.0)),
        ] {
            let mut unlit = 0;
            for cluster in clusters.iter().filter(|c| c.unlit_by(light)) {
                unlit += 1;
                let start = 3 * cluster.first as usize;
                let end = start + 3 * cluster.count as usize;
                for t in mesh.indices[start..end].chunks_exact(3) {
                    let corners = [at(t[0]), at(t[1]), at(t[2])];
                    for w in weights {
                        let p: DVec3 = (0..3).map(|k| corners[k].0 * w[k]).sum();
                        let n: DVec3 = (0..3).map(|k| corners[k].1 * w[k]).sum();
                        let l = match light {
                            LightAt::Point(q) => q - p,
                            LightAt::Toward(l) => l,
                        };
                        let cosine = n.normalize().dot(l.normalize());
                        assert!(cosine < -LIGHT_MARGIN, "a run lit by {light:?}: {cosine}");
                    }
                }
            }
            match light {
                LightAt::Point(q) if q.length() < 1.1 => assert!(unlit > clusters.len() / 2),
                _ => assert!(unlit > clusters.len() / 3, "{unlit} of {}", clusters.len()),
            }
        }
        // Inside the sphere, every outward normal faces away from the light.
        let inside = LightAt::Point(DVec3::new(0.0, 0.2, 0.0));
        assert!(clusters.iter().all(|c| c.unlit_by(inside)));
        let beside = LightAt::Point(DVec3::new(3.0, 0.0, 0.0));
        // Wound the other way (a clockwise front face), the same runs are unlit.
        let reversed: Vec<u32> =
            mesh.indices.chunks_exact(3).flat_map(|t| [t[0], t[2], t[1]]).collect();
        let unlit = |clusters: &[Cluster]| clusters.iter().filter(|c| c.unlit_by(beside)).count();
        let mirrored = build(&mesh.positions, &mesh.normals, &reversed);
        assert!(unlit(&clusters) > clusters.len() / 3);
        assert_eq!(unlit(&mirrored), unlit(&clusters));
        let bare = build(&mesh.positions, &[], &mesh.indices);
        assert!(bare.iter().all(|c| !c.unlit_by(beside)));
        // A normal not finite: the run has no cone.
        let mut bad = mesh.normals.clone();
        bad[mesh.indices[0] as usize] = [f32::NAN, 0.0, 1.0];
        let broken = build(&mesh.positions, &bad, &mesh.indices);
        assert!(!broken[0].unlit_by(beside) && !broken[0].unlit_by(LightAt::Toward(DVec3::X)));
    }

    #[test]
    fn runs_merge_neighbours_and_skip_the_rest() {
        let mesh = sphere(256);
        let clusters = build(&mesh.positions, &mesh.normals, &mesh.indices);
        let eye = DVec3::new(0.0, 0.0, 3.0);
        let runs = runs(&clusters, Some((eye, 1.0)), None);
        let kept: u32 = clusters.iter().filter(|c| !c.faces_away(eye, 1.0)).map(|c| c.count).sum();
        assert_eq!(runs.iter().map(|r| r.1).sum::<u32>(), kept);
        assert!(runs.iter().all(|r| r.2.is_none()));
        // Runs are in order, apart, and each starts where a kept cluster does.
        assert!(runs.windows(2).all(|w| w[0].0 + w[0].1 < w[1].0));
        assert!(runs.len() < clusters.len() / 4, "{} runs", runs.len());
    }
}
