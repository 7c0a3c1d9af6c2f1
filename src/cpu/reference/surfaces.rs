//! Exact ray intersections with the procedural shapes, in object space. Each returns every
//! crossing along the ray, nearest first, with the outward unit normal there, so that a
//! culled back face can be skipped to the next crossing.

use glam::{DVec2, DVec3};

use crate::model::mesh::unit_or_zero;
use crate::model::scene::Shape;

/// A ray's crossing of an exact surface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing {
    /// The ray parameter of the crossing.
    pub t: f64,
    /// Outward, unit, object space.
    pub normal: DVec3,
}

fn push(out: &mut Vec<Crossing>, t: f64, normal: DVec3) {
    if t.is_finite() && t > 0.0 {
        out.push(Crossing { t, normal: unit_or_zero(normal) });
    }
}

/// Roots of a t^2 + b t + c = 0, in the numerically stable form.
fn quadratic(a: f64, b: f64, c: f64) -> Option<(f64, f64)> {
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 || a == 0.0 {
        return None;
    }
    let q = -0.5 * (b + b.signum() * disc.sqrt());
    let (t0, t1) = (q / a, if q != 0.0 { c / q } else { -b / (2.0 * a) });
    Some((t0.min(t1), t0.max(t1)))
}

/// The exact crossings of the ray o + t d (d need not be unit) with `shape`.
pub fn crossings(shape: &Shape, o: DVec3, d: DVec3) -> Vec<Crossing> {
    let mut out = Vec::with_capacity(4);
    match *shape {
        Shape::Sphere { radius, .. } => {
            if let Some((t0, t1)) = quadratic(d.dot(d), 2.0 * o.dot(d), o.dot(o) - radius * radius)
            {
                for t in [t0, t1] {
                    push(&mut out, t, o + t * d);
                }
            }
        }
        Shape::Plane { size, .. } => {
            if d.y != 0.0 {
                let t = -o.y / d.y;
                let p = o + t * d;
                if p.x.abs() <= size[0] / 2.0 && p.z.abs() <= size[1] / 2.0 {
                    push(&mut out, t, DVec3::Y);
                }
            }
        }
        Shape::Cube { size } => {
            let h = size / 2.0;
            let (mut near, mut far) = (f64::NEG_INFINITY, f64::INFINITY);
            let (mut near_n, mut far_n) = (DVec3::ZERO, DVec3::ZERO);
            for axis in 0..3 {
                let (oa, da) = (o[axis], d[axis]);
                let mut n = DVec3::ZERO;
                n[axis] = 1.0;
                if da == 0.0 {
                    if oa.abs() > h {
                        return out;
                    }
                    continue;
                }
                let (mut t0, mut t1) = ((-h - oa) / da, (h - oa) / da);
                let (mut n0, mut n1) = (-n, n);
                if t0 > t1 {
                    std::mem::swap(&mut t0, &mut t1);
                    std::mem::swap(&mut n0, &mut n1);
                }
                if t0 > near {
                    near = t0;
                    near_n = n0;
                }
                if t1 < far {
                    far = t1;
                    far_n = n1;
                }
            }
            if near <= far {
                push(&mut out, near, near_n);
                push(&mut out, far, far_n);
            }
        }
        Shape::Cylinder { radius, height, caps, .. } => {
            let h = height / 2.0;
            let (a, b, c) = (
                d.x * d.x + d.z * d.z,
                2.0 * (o.x * d.x + o.z * d.z),
                o.x * o.x + o.z * o.z - radius * radius,
            );
            if let Some((t0, t1)) = quadratic(a, b, c) {
                for t in [t0, t1] {
                    let p = o + t * d;
                    if p.y.abs() <= h {
                        push(&mut out, t, DVec3::new(p.x, 0.0, p.z));
                    }
                }
            }
            if caps && d.y != 0.0 {
                for (y, n) in [(h, DVec3::Y), (-h, -DVec3::Y)] {
                    let t = (y - o.y) / d.y;
                    let p = o + t * d;
                    if p.x * p.x + p.z * p.z <= radius * radius {
                        push(&mut out, t, n);
                    }
                }
            }
        }
        Shape::Torus { major_radius, minor_radius, .. } => {
            torus(&mut out, major_radius, minor_radius, o, d)
        }
    }
    out.sort_by(|a, b| a.t.total_cmp(&b.t));
    out
}

/// The torus's exact distance function: |(|p.xz| - R, p.y)| - r.
fn torus_distance(p: DVec3, major: f64, minor: f64) -> f64 {
    DVec2::new(DVec2::new(p.x, p.z).length() - major, p.y).length() - minor
}

/// Sphere tracing on the exact distance function from where the ray enters the bounding
/// sphere; each crossing is refined by bisection on the sign of the distance.
fn torus(out: &mut Vec<Crossing>, major: f64, minor: f64, o: DVec3, d: DVec3) {
    let length = d.length();
    if length == 0.0 {
        return;
    }
    let u = d / length;
    let bound = major + minor;
    let Some((enter, exit)) = quadratic(1.0, 2.0 * o.dot(u), o.dot(o) - bound * bound) else {
        return;
    };
    let epsilon = 1e-12 * bound;
    let mut s = enter.max(0.0);
    let mut inside = torus_distance(o + s * u, major, minor) < 0.0;
    let mut steps = 0;
    while s <= exit && steps < 4096 {
        steps += 1;
        let distance = torus_distance(o + s * u, major, minor);
        if (distance < 0.0) != inside {
            // Crossed between the previous step and here; bisect back.
            let (mut lo, mut hi) = (s - distance.abs().max(epsilon) * 2.0, s);
            lo = lo.max(enter.max(0.0));
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                if (torus_distance(o + mid * u, major, minor) < 0.0) == inside {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let p = o + hi * u;
            let ring = DVec3::new(p.x, 0.0, p.z);
            let centre = unit_or_zero(ring) * major;
            push(out, hi / length, p - centre);
            inside = !inside;
            s = hi + epsilon * 4.0;
            continue;
        }
        s += distance.abs().max(epsilon);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_crossings() {
        let shape = Shape::Sphere { radius: 2.0, segments: 3, rings: 2 };
        let hits = crossings(&shape, DVec3::new(0.0, 0.0, 5.0), DVec3::new(0.0, 0.0, -2.0));
        assert_eq!(hits.len(), 2);
        assert!((hits[0].t - 1.5).abs() < 1e-15 && hits[0].normal == DVec3::Z);
        assert!((hits[1].t - 3.5).abs() < 1e-15 && hits[1].normal == -DVec3::Z);
        assert!(crossings(&shape, DVec3::new(0.0, 3.0, 5.0), -DVec3::Z).is_empty());
    }

    #[test]
    fn box_plane_and_cylinder() {
        let cube = crossings(&Shape::Cube { size: 2.0 }, DVec3::new(5.0, 0.2, 0.3), -DVec3::X);
        assert_eq!((cube[0].t, cube[0].normal), (4.0, DVec3::X));
        assert_eq!((cube[1].t, cube[1].normal), (6.0, -DVec3::X));
        let plane = crossings(
            &Shape::Plane { size: [2.0, 2.0], subdivisions: 1 },
            DVec3::new(0.5, 2.0, 0.5),
            -DVec3::Y,
        );
        assert_eq!((plane[0].t, plane[0].normal), (2.0, DVec3::Y));
        let cylinder = Shape::Cylinder { radius: 1.0, height: 2.0, segments: 3, caps: true };
        let from_above = crossings(&cylinder, DVec3::new(0.5, 3.0, 0.0), -DVec3::Y);
        assert_eq!((from_above[0].t, from_above[0].normal), (2.0, DVec3::Y));
        let from_side = crossings(&cylinder, DVec3::new(3.0, 0.5, 0.0), -DVec3::X);
        assert_eq!((from_side[0].t, from_side[0].normal), (2.0, DVec3::X));
        let open = Shape::Cylinder { radius: 1.0, height: 2.0, segments: 3, caps: false };
        assert_eq!(crossings(&open, DVec3::new(0.5, 3.0, 0.0), -DVec3::Y).len(), 0);
    }

    #[test]
    fn torus_crossings_are_exact() {
        let torus = Shape::Torus { major_radius: 1.0, minor_radius: 0.25, segments: 3, rings: 3 };
        // Along the x axis: the tube is crossed at x = 1.25, 0.75, -0.75, -1.25.
        let hits = crossings(&torus, DVec3::new(3.0, 0.0, 0.0), -DVec3::X);
        let t: Vec<f64> = hits.iter().map(|c| c.t).collect();
        assert_eq!(t.len(), 4, "{t:?}");
        for (got, want) in t.iter().zip([1.75, 2.25, 3.75, 4.25]) {
            assert!((got - want).abs() < 1e-9, "{t:?}");
        }
        assert!((hits[0].normal - DVec3::X).length() < 1e-9);
        assert!((hits[1].normal + DVec3::X).length() < 1e-9);
        // From above through the tube's centre line.
        let down = crossings(&torus, DVec3::new(1.0, 2.0, 0.0), -DVec3::Y);
        assert!((down[0].t - 1.75).abs() < 1e-9 && (down[0].normal - DVec3::Y).length() < 1e-9);
        // Through the hole: nothing.
        assert!(crossings(&torus, DVec3::new(0.0, 2.0, 0.0), -DVec3::Y).is_empty());
    }
}
