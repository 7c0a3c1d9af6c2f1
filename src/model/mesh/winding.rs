//! Whether a mesh read from a file is wound inside out (`inside_out`), which earns a warning.

use glam::DVec3;

use super::Topology;

/// Whether the triangles look like a closed surface wound inside out: a downloaded model (and
/// the benchmark's own sphere OBJ) may be, and is then drawn as its far half's inside, which
/// reads as a wrong light rather than a wrong file. Closed: the faces' area vectors sum to
/// under a thousandth of their total area (a closed surface's sum to zero); inside out: the
/// signed volume, taken about the box's centre, is below minus a hundredth of the box's. One
/// pass, no edge map: an open mesh is never flagged, and a closed one with a few stray faces
/// may not be.
pub(super) fn inside_out(topology: &Topology) -> bool {
    let Some(first) = topology.positions.first() else { return false };
    let (low, high) =
        topology.positions.iter().fold((*first, *first), |(l, h), p| (l.min(*p), h.max(*p)));
    let (centre, size) = ((low + high) * 0.5, high - low);
    let sums = |triangles: &[[u32; 3]]| {
        let (mut sum, mut area, mut volume) = (DVec3::ZERO, 0.0, 0.0);
        for t in triangles {
            // (A topology's indices name its positions; one that did not would add nothing.)
            let [a, b, c] =
                t.map(|v| topology.positions.get(v as usize).map_or(DVec3::ZERO, |p| *p - centre));
            let cross = (b - a).cross(c - a);
            sum += cross;
            area += cross.length();
            volume += a.dot(b.cross(c));
        }
        (sum, area, volume)
    };
    // On every core for a large mesh (1M triangles: 14 ms on one here).
    let chunks = match topology.triangles.len() >= 1 << 16 {
        true => crate::threads::cpu_threads().max(1),
        false => 1,
    };
    let per = topology.triangles.len().div_ceil(chunks).max(1);
    let mut parts = vec![(DVec3::ZERO, 0.0, 0.0); chunks];
    crate::threads::fill(&mut parts, 1, |k| {
        sums(topology.triangles.chunks(per).nth(k).unwrap_or_default())
    });
    let (sum, area, volume) = parts
        .into_iter()
        .fold((DVec3::ZERO, 0.0, 0.0), |(s, a, v), (s2, a2, v2)| (s + s2, a + a2, v + v2));
    // `sum` and `area` are twice the area vectors' (their ratio is what counts), `volume` six
    // times the signed volume.
    let box_volume = size.x * size.y * size.z;
    area > 0.0
        && sum.length() <= 1e-3 * area
        && box_volume > 0.0
        && volume / 6.0 < -0.01 * box_volume
}

#[cfg(test)]
mod tests {
    use super::super::*;
    use crate::model::{Material, Object};

    /// A unit cube's OBJ, its faces counter-clockwise seen from outside, or clockwise; with
    /// `open`, one face left out.
    fn cube_obj(clockwise: bool, open: bool) -> String {
        let mut text = String::new();
        for i in 0..8 {
            let (x, y, z) = (i & 1, (i >> 1) & 1, (i >> 2) & 1);
            text += &format!("v {x} {y} {z}\n");
        }
        // Each face's corners counter-clockwise seen from outside (1-based).
        let faces =
            [[1, 3, 4, 2], [5, 6, 8, 7], [1, 2, 6, 5], [3, 7, 8, 4], [1, 5, 7, 3], [2, 4, 8, 6]];
        for face in faces.iter().skip(usize::from(open)) {
            let mut f = *face;
            if clockwise {
                f.reverse();
            }
            text += &format!("f {} {} {} {}\n", f[0], f[1], f[2], f[3]);
        }
        text
    }

    fn warnings(text: &str, front_face: FrontFace) -> Vec<String> {
        let dir = std::env::temp_dir().join(format!("vkshade-inside-out-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(format!("cube-{}.obj", text.len() + front_face as usize));
        std::fs::write(&path, text).unwrap();
        let mut object = Object::mesh(&path, Material::default());
        object.front_face = front_face;
        let mesh = object_mesh(&object).unwrap();
        std::fs::remove_file(&path).unwrap();
        mesh.warnings
    }

    #[test]
    fn a_closed_mesh_wound_inside_out_is_said_and_no_other() {
        // Counter-clockwise seen from outside: nothing to say; clockwise: said, once.
        assert!(warnings(&cube_obj(false, false), FrontFace::Ccw).is_empty());
        let said = warnings(&cube_obj(true, false), FrontFace::Ccw);
        assert_eq!(said.len(), 1, "{said:?}");
        assert!(
            said[0].contains("inside out") && said[0].contains("front_face = \"cw\""),
            "{said:?}"
        );
        // Turned by the scene: nothing to say; the other way round, said with the other advice.
        assert!(warnings(&cube_obj(true, false), FrontFace::Cw).is_empty());
        let said = warnings(&cube_obj(false, false), FrontFace::Cw);
        assert!(said.len() == 1 && said[0].contains("front_face = \"ccw\""), "{said:?}");
        // Open: never said, whichever way it winds.
        assert!(warnings(&cube_obj(true, true), FrontFace::Ccw).is_empty());
        assert!(warnings(&cube_obj(false, true), FrontFace::Ccw).is_empty());
    }
}
