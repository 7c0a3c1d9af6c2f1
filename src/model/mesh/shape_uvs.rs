//! Texture coordinates of the procedural shapes (where an object's maps read them), from each
//! corner's position in the shape's own parametrisation: the plane and the cube's faces
//! projected (each face the whole image), the sphere by longitude and latitude, the torus by its
//! two angles, the cylinder's side by angle and height and its caps projected. A triangle
//! across a parametrisation's seam takes the coordinates of its own side (u past 1 rather than
//! back to 0), and a pole corner the mean of its triangle's other two longitudes.

use glam::DVec3;
use std::f64::consts::{PI, TAU};

use super::Topology;
use crate::model::scene::Shape;

/// The corner texture coordinates of `topology`, the shape's as built (counter-clockwise).
pub(super) fn shape_uvs(shape: &Shape, topology: &Topology) -> Vec<[[f32; 2]; 3]> {
    let angle = |p: DVec3| (-p.z).atan2(p.x).rem_euclid(TAU) / TAU;
    let corners =
        |t: &[u32; 3]| t.map(|v| topology.positions.get(v as usize).copied().unwrap_or_default());
    topology
        .triangles
        .iter()
        .map(|t| {
            let p = corners(t);
            let uv: [[f64; 2]; 3] = match *shape {
                Shape::Plane { size, .. } => p.map(|p| [p.x / size[0] + 0.5, 0.5 - p.z / size[1]]),
                Shape::Cube { size } => {
                    let n = super::face_normal(p[0], p[1], p[2]);
                    // The face's axis, and tangents u, v with u x v = n (as `shapes::cube`).
                    let a = n.abs();
                    let axis = if a.x >= a.y && a.x >= a.z {
                        DVec3::X * n.x.signum()
                    } else if a.y >= a.z {
                        DVec3::Y * n.y.signum()
                    } else {
                        DVec3::Z * n.z.signum()
                    };
                    let u = DVec3::new(axis.z.abs(), axis.x.abs(), axis.y.abs());
                    let v = axis.cross(u);
                    p.map(|p| [p.dot(u) / size + 0.5, p.dot(v) / size + 0.5])
                }
                Shape::Sphere { radius, .. } => {
                    let lat = |p: DVec3| 1.0 - (p.y / radius).clamp(-1.0, 1.0).acos() / PI;
                    let mut uv = p.map(|p| [angle(p), lat(p)]);
                    seam(&mut uv, 0);
                    // A pole's longitude is its triangle's.
                    let pole = |p: DVec3| p.x == 0.0 && p.z == 0.0;
                    if let Some(k) = (0..3).find(|&k| pole(p[k])) {
                        let others: Vec<f64> =
                            (0..3).filter(|&j| j != k).map(|j| uv[j][0]).collect();
                        uv[k][0] = others.iter().sum::<f64>() / others.len() as f64;
                    }
                    uv
                }
                Shape::Torus { major_radius, .. } => {
                    let mut uv = p.map(|p| {
                        let ring = DVec3::new(p.x, 0.0, p.z);
                        let out = ring.length() - major_radius;
                        [angle(p), p.y.atan2(out).rem_euclid(TAU) / TAU]
                    });
                    seam(&mut uv, 0);
                    seam(&mut uv, 1);
                    uv
                }
                Shape::Cylinder { radius, height, .. } => {
                    let n = super::face_normal(p[0], p[1], p[2]);
                    if n.y.abs() > 0.5 {
                        p.map(|p| {
                            [0.5 + p.x / (2.0 * radius), 0.5 - p.z / (2.0 * radius) * n.y.signum()]
                        })
                    } else {
                        let mut uv = p.map(|p| [angle(p), p.y / height + 0.5]);
                        seam(&mut uv, 0);
                        uv
                    }
                }
            };
            uv.map(|c| c.map(|x| x as f32))
        })
        .collect()
}

/// A triangle whose coordinate `axis` spans more than half the range crosses the seam: its
/// corners below a half are moved past 1.
fn seam(uv: &mut [[f64; 2]; 3], axis: usize) {
    let (low, high) =
        uv.iter().fold((f64::MAX, f64::MIN), |(l, h), c| (l.min(c[axis]), h.max(c[axis])));
    if high - low > 0.5 {
        for c in uv.iter_mut().filter(|c| c[axis] < 0.5) {
            c[axis] += 1.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::mesh::shape_topology;

    #[test]
    fn shapes_map_the_image_once_round_and_no_triangle_spans_the_seam() {
        let plane = Shape::Plane { size: [2.0, 4.0], subdivisions: 2 };
        let uvs = shape_uvs(&plane, &shape_topology(&plane));
        let all: Vec<[f32; 2]> = uvs.iter().flatten().copied().collect();
        assert!(
            all.contains(&[0.0, 1.0]) && all.contains(&[1.0, 0.0]) && all.contains(&[0.5, 0.5])
        );
        // The axes that wrap round (the sphere's and the cylinder's longitude, both of the
        // torus): no triangle spans more than a half of them.
        for (shape, axes) in [
            (Shape::Sphere { radius: 1.0, segments: 16, rings: 8 }, 1),
            (Shape::Torus { major_radius: 1.0, minor_radius: 0.3, segments: 16, rings: 8 }, 2),
            (Shape::Cylinder { radius: 1.0, height: 2.0, segments: 16, caps: true }, 1),
        ] {
            let uvs = shape_uvs(&shape, &shape_topology(&shape));
            for t in &uvs {
                for axis in 0..axes {
                    let (l, h) = t
                        .iter()
                        .fold((f32::MAX, f32::MIN), |(l, h), c| (l.min(c[axis]), h.max(c[axis])));
                    assert!(h - l <= 0.5 && l >= 0.0 && h <= 1.5, "{shape:?}: {t:?}");
                }
            }
        }
        // The cube's faces each cover the whole image.
        let cube = Shape::Cube { size: 2.0 };
        let uvs = shape_uvs(&cube, &shape_topology(&cube));
        for face in uvs.chunks(2) {
            let corners: Vec<[f32; 2]> = face.iter().flatten().copied().collect();
            for want in [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]] {
                assert!(corners.contains(&want), "{face:?}");
            }
        }
    }
}
