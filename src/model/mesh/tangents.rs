//! Tangents for normal maps: MikkTSpace (through `bevy_mikktspace`, a safe port of Morten
//! Mikkelsen's reference code that matches it), the frame Blender, Substance and xNormal bake
//! tangent-space normal maps in, so that a baked map reads back the normals it was baked from.

use std::collections::HashMap;

use super::Mesh;
use crate::error::{Error, Result};

/// The mesh as MikkTSpace reads it, and a tangent per corner as it writes them.
struct Corners<'a> {
    mesh: &'a Mesh,
    tangents: Vec<[f32; 4]>,
}

impl Corners<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        self.mesh.indices.get(3 * face + vert).map_or(0, |&i| i as usize)
    }
}

impl bevy_mikktspace::Geometry for Corners<'_> {
    fn num_faces(&self) -> usize {
        self.mesh.indices.len() / 3
    }

    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }

    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.positions.get(self.vertex(face, vert)).copied().unwrap_or_default()
    }

    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.normals.get(self.vertex(face, vert)).copied().unwrap_or_default()
    }

    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.mesh.uvs.get(self.vertex(face, vert)).copied().unwrap_or_default()
    }

    fn set_tangent(
        &mut self,
        tangent_space: Option<bevy_mikktspace::TangentSpace>,
        face: usize,
        vert: usize,
    ) {
        if let (Some(space), Some(slot)) = (tangent_space, self.tangents.get_mut(3 * face + vert)) {
            *slot = space.tangent_encoded();
        }
    }
}

/// A unit vector at right angles to the unit `n`: the tangent of a corner MikkTSpace leaves
/// without one (a degenerate face with no neighbour to borrow from).
fn any_tangent(n: [f32; 3]) -> [f32; 4] {
    let n = glam::Vec3::from(n);
    let t = if n.x.abs() < 0.9 { glam::Vec3::X } else { glam::Vec3::Y };
    let t = (t - n * n.dot(t)).normalize_or(glam::Vec3::X);
    [t.x, t.y, t.z, 1.0]
}

impl Mesh {
    /// Fills `tangents` by MikkTSpace from the positions, unit normals and texture
    /// coordinates (a mesh without normals or coordinates gets none). MikkTSpace gives each
    /// corner its tangent; a vertex whose corners get two (a mirrored seam of the texture) is
    /// split, the copies appended. Time O(n log n) in the corners, memory linear.
    pub fn generate_tangents(&mut self) -> Result<()> {
        if !self.has_uvs() || !self.has_normals() || self.uvs.len() != self.positions.len() {
            self.tangents.clear();
            return Ok(());
        }
        let mut corners = Corners {
            mesh: self,
            tangents: vec![[f32::NAN; 4]; self.indices.len() - self.indices.len() % 3],
        };
        // The port keeps the reference code's asserts of its own invariants; a mesh that broke
        // one would be a bug of that code, reported here rather than unwinding through ours.
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            bevy_mikktspace::generate_tangents(&mut corners)
        }))
        .map_err(|_| Error::internal("MikkTSpace failed on this mesh"))?
        .map_err(|e| Error::internal(format!("MikkTSpace: {e:?}")))?;
        let per_corner = corners.tangents;
        const UNSET: u32 = u32::MAX;
        let mut tangents = vec![[f32::from_bits(UNSET); 4]; self.positions.len()];
        let mut copies: HashMap<(u32, [u32; 4]), u32> = HashMap::new();
        for (corner, tangent) in per_corner.iter().enumerate() {
            let vertex = self.indices[corner];
            let v = vertex as usize;
            let tangent = match tangent[0].is_nan() {
                true => any_tangent(self.normals[v]),
                false => *tangent,
            };
            let bits = tangent.map(f32::to_bits);
            let slot = &mut tangents[v];
            if slot[0].to_bits() == UNSET {
                *slot = tangent;
            } else if slot.map(f32::to_bits) != bits {
                let copy = *copies.entry((vertex, bits)).or_insert_with(|| {
                    let at = self.positions.len() as u32;
                    self.positions.push(self.positions[v]);
                    self.normals.push(self.normals[v]);
                    self.uvs.push(self.uvs[v]);
                    if self.colors.len() > v {
                        self.colors.push(self.colors[v]);
                    }
                    tangents.push(tangent);
                    at
                });
                self.indices[corner] = copy;
            }
        }
        // A vertex no triangle uses has none from MikkTSpace.
        for (v, t) in tangents.iter_mut().enumerate() {
            if t[0].to_bits() == UNSET {
                *t = any_tangent(self.normals[v]);
            }
        }
        self.tangents = tangents;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A quad in z = 0 facing +z, its texture coordinates `uv` at (0,0), (1,0), (1,1), (0,1).
    fn quad(uv: [[f32; 2]; 4]) -> Mesh {
        Mesh {
            positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]],
            normals: vec![[0.0, 0.0, 1.0]; 4],
            uvs: uv.to_vec(),
            indices: vec![0, 1, 2, 0, 2, 3],
            ..Mesh::default()
        }
    }

    #[test]
    fn a_quad_textured_along_x_has_the_x_tangent_and_a_right_handed_frame() {
        let mut mesh = quad([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        mesh.generate_tangents().unwrap();
        assert_eq!(mesh.positions.len(), 4, "nothing split");
        for t in &mesh.tangents {
            assert!((glam::Vec4::from(*t) - glam::Vec4::new(1.0, 0.0, 0.0, 1.0)).length() < 1e-6);
        }
        // u along -x (the texture mirrored): the tangent turns, the handedness flips.
        let mut mirrored = quad([[1.0, 0.0], [0.0, 0.0], [0.0, 1.0], [1.0, 1.0]]);
        mirrored.generate_tangents().unwrap();
        for t in &mirrored.tangents {
            assert!((glam::Vec4::from(*t) - glam::Vec4::new(-1.0, 0.0, 0.0, -1.0)).length() < 1e-6);
        }
        // u along y: the tangent is +y, and v along -x keeps b = w n x t = -x.
        let mut turned = quad([[0.0, 1.0], [0.0, 0.0], [1.0, 0.0], [1.0, 1.0]]);
        turned.generate_tangents().unwrap();
        for t in &turned.tangents {
            assert!((glam::Vec4::from(*t) - glam::Vec4::new(0.0, 1.0, 0.0, 1.0)).length() < 1e-6);
        }
    }

    #[test]
    fn a_vertex_shared_by_a_mirrored_seam_is_split_and_degenerate_faces_stay_finite() {
        // Two quads side by side sharing the edge x = 1, the second's texture mirrored: the
        // shared vertices get two tangents and are split.
        let mut mesh = Mesh {
            positions: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [1.0, 1.0, 0.0],
                [0.0, 1.0, 0.0],
                [2.0, 0.0, 0.0],
                [2.0, 1.0, 0.0],
            ],
            normals: vec![[0.0, 0.0, 1.0]; 6],
            uvs: vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0], [0.0, 0.0], [0.0, 1.0]],
            indices: vec![0, 1, 2, 0, 2, 3, 1, 4, 5, 1, 5, 2],
            ..Mesh::default()
        };
        mesh.generate_tangents().unwrap();
        assert_eq!(mesh.positions.len(), 8, "vertices 1 and 2 split");
        mesh.check(0).unwrap();
        for (t, &i) in mesh.indices.iter().enumerate() {
            let w = mesh.tangents[i as usize][3];
            assert_eq!(w, if t < 6 { 1.0 } else { -1.0 }, "corner {t}");
        }
        // Every corner at one point, every coordinate equal: finite unit tangents.
        let mut flat = quad([[0.5, 0.5]; 4]);
        flat.positions = vec![[0.0; 3]; 4];
        flat.generate_tangents().unwrap();
        for t in &flat.tangents {
            assert!(t.iter().all(|v| v.is_finite()), "{t:?}");
            assert!((glam::Vec3::from_slice(&t[..3]).length() - 1.0).abs() < 1e-5, "{t:?}");
        }
    }
}
