//! Procedural shapes with exact normals: the cross product of the parametric partial
//! derivatives where the surface is given parametrically, the gradient of the implicit
//! function where that is the natural form (the cylinder's side, the sphere's poles).

use glam::DVec3;
use std::f64::consts::{PI, TAU};

use super::{weld, Topology};

/// p(theta, phi) = r (sin theta cos phi, cos theta, -sin theta sin phi); theta from +y.
#[cfg(test)]
fn sphere_point(radius: f64, theta: f64, phi: f64) -> DVec3 {
    radius * DVec3::new(theta.sin() * phi.cos(), theta.cos(), -theta.sin() * phi.sin())
}

/// normalize(dp/dtheta x dp/dphi); zero at the poles, where the parametrisation degenerates.
pub fn sphere_parametric_normal(theta: f64, phi: f64) -> DVec3 {
    let d_theta = DVec3::new(theta.cos() * phi.cos(), -theta.sin(), -theta.cos() * phi.sin());
    let d_phi = DVec3::new(-theta.sin() * phi.sin(), 0.0, -theta.sin() * phi.cos());
    super::normals::unit_or_zero(d_theta.cross(d_phi))
}

/// The gradient of x^2 + y^2 + z^2 - r^2, normalised: defined everywhere but the centre.
pub fn sphere_implicit_normal(p: DVec3) -> DVec3 {
    super::normals::unit_or_zero(2.0 * p)
}

/// A UV sphere's (sin, cos) of theta for each ring (the poles' own first and last) and of phi
/// for each segment: every vertex's values are computed from these.
struct SphereAngles {
    rings: Vec<(f64, f64)>,
    around: Vec<(f64, f64)>,
}

impl SphereAngles {
    fn new(segments: usize, rings: usize) -> SphereAngles {
        let trig = |a: f64| (a.sin(), a.cos());
        let mut theta: Vec<(f64, f64)> = vec![trig(0.0)];
        theta.extend((1..rings).map(|i| trig(PI * i as f64 / rings as f64)));
        theta.push(trig(PI));
        let around = (0..segments).map(|j| trig(TAU * j as f64 / segments as f64)).collect();
        SphereAngles { rings: theta, around }
    }

    /// Calls `vertex` with each vertex's number, point and normal (`sphere_point` and
    /// `sphere_parametric_normal`, the implicit normal where that is zero, at the poles), in
    /// order: vertex 0 the north pole, then each ring's `segments` vertices from the north,
    /// then the south pole.
    fn each_vertex(&self, radius: f64, mut vertex: impl FnMut(usize, DVec3, DVec3)) {
        let at = |(st, ct): (f64, f64), (sp, cp): (f64, f64)| {
            let p = radius * DVec3::new(st * cp, ct, -st * sp);
            let d_theta = DVec3::new(ct * cp, -st, -ct * sp);
            let d_phi = DVec3::new(-st * sp, 0.0, -st * cp);
            let n = super::normals::unit_or_zero(d_theta.cross(d_phi));
            (p, if n == DVec3::ZERO { sphere_implicit_normal(p) } else { n })
        };
        let pole_phi = (0.0f64.sin(), 0.0f64.cos());
        let (north, south) = (self.rings[0], self.rings[self.rings.len() - 1]);
        let (p, n) = at(north, pole_phi);
        vertex(0, p, n);
        let mut v = 1;
        for &ring in &self.rings[1..self.rings.len() - 1] {
            for &phi in &self.around {
                let (p, n) = at(ring, phi);
                vertex(v, p, n);
                v += 1;
            }
        }
        let (p, n) = at(south, pole_phi);
        vertex(v, p, n);
    }
}

/// Calls `triangle` with each of a UV sphere's triangles, counter-clockwise from outside: the
/// north cap's, two for each quad of each band, then the south cap's.
fn sphere_triangles(segments: usize, rings: usize, mut triangle: impl FnMut([u32; 3])) {
    let ring = |i: usize, j: usize| (1 + (i - 1) * segments + j % segments) as u32;
    let south = (segments * (rings - 1) + 1) as u32;
    for j in 0..segments {
        triangle([0, ring(1, j), ring(1, j + 1)]);
    }
    for i in 1..rings - 1 {
        for j in 0..segments {
            let (a, b, c, d) = (ring(i, j), ring(i + 1, j), ring(i, j + 1), ring(i + 1, j + 1));
            triangle([a, b, c]);
            triangle([c, b, d]);
        }
    }
    for j in 0..segments {
        triangle([ring(rings - 1, j), south, ring(rings - 1, j + 1)]);
    }
}

pub fn sphere(radius: f64, segments: u32, rings: u32) -> Topology {
    let (segments, rings) = (segments as usize, rings as usize);
    let angles = SphereAngles::new(segments, rings);
    let count = segments * (rings - 1) + 2;
    let (mut positions, mut normals) = (Vec::with_capacity(count), Vec::with_capacity(count));
    angles.each_vertex(radius, |_, p, n| {
        positions.push(p);
        normals.push(n);
    });
    let mut triangles = Vec::with_capacity(2 * segments * (rings - 1));
    sphere_triangles(segments, rings, |t| triangles.push(t));
    with_vertex_normals(positions, triangles, normals)
}

/// A UV sphere's mesh with its analytic normals (or none), counter-clockwise, ordered for the
/// vertex cache: the mesh its topology gives (`mesh_with_normals` or `positions_only`, then
/// `Mesh::order_for_cache`), to the bit, written straight into its arrays. Its vertices are
/// numbered in the order its triangles first use them, so `order::slot` alone places them;
/// without the topology's f64 arrays, a 1M-triangle sphere touches 38 MB less fresh memory.
pub(crate) fn sphere_mesh(radius: f64, segments: u32, rings: u32, normals: bool) -> super::Mesh {
    let (segments, rings) = (segments as usize, rings as usize);
    let angles = SphereAngles::new(segments, rings);
    let count = segments * (rings - 1) + 2;
    let count32 = count as u32;
    let mut mesh = super::Mesh {
        positions: vec![[0.0; 3]; count],
        normals: vec![[0.0; 3]; if normals { count } else { 0 }],
        indices: Vec::with_capacity(6 * segments * (rings - 1)),
        convex: true,
        ..super::Mesh::default()
    };
    // Each vertex where its slot is (`order::slot` moves it within its block of 256 only).
    angles.each_vertex(radius, |v, p, n| {
        let slot = super::order::slot(v as u32, count32) as usize;
        if let Some(position) = mesh.positions.get_mut(slot) {
            *position = p.as_vec3().to_array();
        }
        if let Some(normal) = mesh.normals.get_mut(slot) {
            *normal = n.as_vec3().to_array();
        }
    });
    sphere_triangles(segments, rings, |t| {
        mesh.indices.extend(t.map(|v| super::order::slot(v, count32)));
    });
    mesh
}

pub fn plane(size: [f64; 2], subdivisions: u32) -> Topology {
    let n = subdivisions as usize;
    let mut positions = Vec::with_capacity((n + 1) * (n + 1));
    for j in 0..=n {
        for i in 0..=n {
            let x = size[0] * (i as f64 / n as f64 - 0.5);
            let z = size[1] * (j as f64 / n as f64 - 0.5);
            positions.push(DVec3::new(x, 0.0, z));
        }
    }
    let at = |i: usize, j: usize| (j * (n + 1) + i) as u32;
    let mut triangles = Vec::with_capacity(2 * n * n);
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
            triangles.push([a, c, b]);
            triangles.push([b, c, d]);
        }
    }
    let normals = vec![DVec3::Y; positions.len()];
    with_vertex_normals(positions, triangles, normals)
}

pub fn cube(size: f64) -> Topology {
    let h = size / 2.0;
    let mut triangles = Vec::with_capacity(12);
    let mut normals = Vec::with_capacity(12);
    // Each face from its normal n and tangents u, v with u x v = n: c - u - v, c + u - v,
    // c + u + v, c - u + v is counter-clockwise seen from outside.
    for n in [DVec3::X, -DVec3::X, DVec3::Y, -DVec3::Y, DVec3::Z, -DVec3::Z] {
        // Any unit u perpendicular to n will do, with v = n x u (then u x v = n).
        let u = DVec3::new(n.z.abs(), n.x.abs(), n.y.abs());
        let v = n.cross(u);
        let c = n * h;
        let corners = [c - (u + v) * h, c + (u - v) * h, c + (u + v) * h, c + (v - u) * h];
        triangles.push([corners[0], corners[1], corners[2]]);
        triangles.push([corners[0], corners[2], corners[3]]);
        normals.extend([[n; 3]; 2]);
    }
    weld(&triangles, Some(normals))
}

/// p(u, v) = ((R + r cos v) cos u, r sin v, -(R + r cos v) sin u).
pub fn torus(major: f64, minor: f64, segments: u32, rings: u32) -> Topology {
    let (segments, rings) = (segments as usize, rings as usize);
    let mut positions = Vec::with_capacity(segments * rings);
    let mut normals = Vec::with_capacity(segments * rings);
    for i in 0..segments {
        let u = TAU * i as f64 / segments as f64;
        for j in 0..rings {
            let v = TAU * j as f64 / rings as f64;
            let w = major + minor * v.cos();
            positions.push(DVec3::new(w * u.cos(), minor * v.sin(), -w * u.sin()));
            let d_u = DVec3::new(-w * u.sin(), 0.0, -w * u.cos());
            let d_v =
                DVec3::new(-minor * v.sin() * u.cos(), minor * v.cos(), minor * v.sin() * u.sin());
            normals.push(super::normals::unit_or_zero(d_u.cross(d_v)));
        }
    }
    let at = |i: usize, j: usize| ((i % segments) * rings + j % rings) as u32;
    let mut triangles = Vec::with_capacity(2 * segments * rings);
    for i in 0..segments {
        for j in 0..rings {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
            triangles.push([a, b, c]);
            triangles.push([b, d, c]);
        }
    }
    with_vertex_normals(positions, triangles, normals)
}

pub fn cylinder(radius: f64, height: f64, segments: u32, caps: bool) -> Topology {
    let segments = segments as usize;
    let rim = |i: usize, y: f64| {
        let u = TAU * (i % segments) as f64 / segments as f64;
        DVec3::new(radius * u.cos(), y, -radius * u.sin())
    };
    // The side's normal is the gradient of x^2 + z^2 - r^2.
    let side_normal =
        |p: DVec3| super::normals::unit_or_zero(DVec3::new(2.0 * p.x, 0.0, 2.0 * p.z));
    let (bottom, top) = (-height / 2.0, height / 2.0);
    let mut triangles = Vec::new();
    let mut normals = Vec::new();
    for i in 0..segments {
        let (a, b, c, d) = (rim(i, bottom), rim(i + 1, bottom), rim(i, top), rim(i + 1, top));
        triangles.push([a, b, c]);
        triangles.push([b, d, c]);
        normals.push([a, b, c].map(side_normal));
        normals.push([b, d, c].map(side_normal));
        if caps {
            triangles.push([DVec3::new(0.0, top, 0.0), c, d]);
            normals.push([DVec3::Y; 3]);
            triangles.push([DVec3::new(0.0, bottom, 0.0), b, a]);
            normals.push([-DVec3::Y; 3]);
        }
    }
    weld(&triangles, Some(normals))
}

fn with_vertex_normals(
    positions: Vec<DVec3>,
    triangles: Vec<[u32; 3]>,
    normals: Vec<DVec3>,
) -> Topology {
    Topology { positions, triangles, vertex_normals: Some(normals), ..Topology::default() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::mesh::face_normal;

    /// Every triangle's face normal agrees in direction with its corners' analytic normals.
    fn assert_outward(name: &str, topology: &Topology) {
        let normals = topology.given_corner_normals().unwrap();
        for (t, corners) in normals.iter().enumerate() {
            let face =
                face_normal(topology.corner(t, 0), topology.corner(t, 1), topology.corner(t, 2));
            assert_ne!(face, DVec3::ZERO, "{name}: triangle {t} is degenerate");
            for n in corners {
                assert!((n.length() - 1.0).abs() < 1e-12, "{name}: normal {n} not unit");
                assert!(face.dot(*n) > 0.0, "{name}: triangle {t} winds inward ({face} vs {n})");
            }
        }
    }

    #[test]
    fn shapes_wind_outward_with_unit_normals() {
        assert_outward("sphere", &sphere(1.0, 12, 6));
        assert_outward("sphere 3x2", &sphere(2.0, 3, 2));
        assert_outward("plane", &plane([2.0, 3.0], 4));
        assert_outward("cube", &cube(1.0));
        assert_outward("torus", &torus(1.0, 0.3, 12, 8));
        assert_outward("cylinder", &cylinder(0.5, 2.0, 10, true));
    }

    #[test]
    fn counts_and_welding() {
        let s = sphere(1.0, 32, 16);
        assert_eq!(s.positions.len(), 32 * 15 + 2);
        assert_eq!(s.triangles.len(), 2 * 32 * 15);
        assert_eq!(cube(1.0).positions.len(), 8);
        assert_eq!(cube(1.0).triangles.len(), 12);
        assert_eq!(torus(1.0, 0.25, 8, 6).positions.len(), 48);
        assert_eq!(cylinder(1.0, 1.0, 8, true).positions.len(), 18);
        assert_eq!(cylinder(1.0, 1.0, 8, false).positions.len(), 16);
    }

    #[test]
    fn sphere_points_lie_on_the_sphere_and_normals_are_radial() {
        let s = sphere(2.5, 24, 12);
        for p in &s.positions {
            assert!((p.length() - 2.5).abs() < 1e-12);
        }
        for (t, corners) in s.given_corner_normals().unwrap().iter().enumerate() {
            for (k, n) in corners.iter().enumerate() {
                let radial = s.corner(t, k) / 2.5;
                assert!((*n - radial).length() < 1e-12);
            }
        }
    }

    #[test]
    fn parametric_and_implicit_sphere_normals_agree_except_at_the_poles() {
        for (theta, phi) in [(0.3, 0.1), (1.5, 2.0), (2.9, 5.0)] {
            let p = sphere_point(1.0, theta, phi);
            let a = sphere_parametric_normal(theta, phi);
            let b = sphere_implicit_normal(p);
            assert!((a - b).length() < 1e-12, "{a} {b}");
        }
        assert_eq!(sphere_parametric_normal(0.0, 1.0), DVec3::ZERO);
        assert_eq!(sphere_implicit_normal(DVec3::new(0.0, 3.0, 0.0)), DVec3::Y);
        assert_eq!(sphere_implicit_normal(DVec3::ZERO), DVec3::ZERO);
    }

    #[test]
    fn the_sphere_is_its_definition_bit_for_bit() {
        let (segments, rings) = (24usize, 12usize);
        let s = sphere(1.5, segments as u32, rings as u32);
        let normals = s.vertex_normals.as_ref().unwrap();
        let mut k = 1;
        for i in 1..rings {
            for j in 0..segments {
                let (theta, phi) = (PI * i as f64 / rings as f64, TAU * j as f64 / segments as f64);
                assert_eq!(s.positions[k], sphere_point(1.5, theta, phi));
                assert_eq!(normals[k], sphere_parametric_normal(theta, phi));
                k += 1;
            }
        }
        assert_eq!(s.positions[0], sphere_point(1.5, 0.0, 0.0));
        assert_eq!(s.positions[k], sphere_point(1.5, PI, 0.0));
    }
}
