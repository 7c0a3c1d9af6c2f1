//! Flat shading without `gl_PrimitiveID` and without de-indexing every vertex.
//!
//! A `flat` vertex output takes, across a whole triangle, the value of the triangle's
//! provoking vertex (in Vulkan, its first). If every triangle starts with a vertex that no
//! other triangle starts with, a per-vertex colour slot can hold each triangle's flat colour.
//! Rotating a triangle's indices (a, b, c) to (b, c, a) or (c, a, b) keeps its winding, so each
//! triangle is rotated to start with one of its vertices that is still free; where all three
//! are taken, a copy of its first corner is appended and starts it instead. A closed mesh has
//! about twice as many triangles as vertices, so about half of them need a copy: the vertex
//! count roughly doubles, where full de-indexing would multiply it by six.

/// The flat layout of an indexed mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ProvokingLayout {
    /// The triangles, each rotated (or given a copied first vertex) so that no two start
    /// with the same vertex.
    pub indices: Vec<u32>,
    /// For each vertex appended after the mesh's own `vertex_count`, the vertex it copies.
    pub copies: Vec<u32>,
}

/// Greedy, in triangle order: the first of a, b, c that no earlier triangle starts with.
pub fn provoking_layout(indices: &[u32], vertex_count: usize) -> ProvokingLayout {
    let mut taken = vec![false; vertex_count];
    let mut out =
        ProvokingLayout { indices: Vec::with_capacity(indices.len()), copies: Vec::new() };
    for t in indices.chunks_exact(3) {
        let (a, b, c) = (t[0], t[1], t[2]);
        let free = |v: u32| !taken.get(v as usize).copied().unwrap_or(true);
        let rotated = if free(a) {
            [a, b, c]
        } else if free(b) {
            [b, c, a]
        } else if free(c) {
            [c, a, b]
        } else {
            let copy = (vertex_count + out.copies.len()) as u32;
            out.copies.push(a);
            [copy, b, c]
        };
        if let Some(slot) = taken.get_mut(rotated[0] as usize) {
            *slot = true;
        }
        out.indices.extend_from_slice(&rotated);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::mesh::{mesh_with_normals, shape_topology};
    use crate::model::scene::{NormalMode, Shape};

    /// The triangle as a set of positions in cyclic order, starting at its least index.
    fn canonical(t: [u32; 3]) -> [u32; 3] {
        let k = (0..3).min_by_key(|&k| t[k]).unwrap_or(0);
        [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
    }

    #[test]
    fn every_triangle_starts_with_a_vertex_of_its_own_and_keeps_its_winding() {
        let sphere = Shape::Sphere { radius: 1.0, segments: 24, rings: 12 };
        let mesh = mesh_with_normals(&shape_topology(&sphere), NormalMode::Analytic, 180.0);
        let v = mesh.positions.len();
        let layout = provoking_layout(&mesh.indices, v);
        assert_eq!(layout.indices.len(), mesh.indices.len());
        let source = |i: u32| if (i as usize) < v { i } else { layout.copies[i as usize - v] };
        let mut first = std::collections::HashSet::new();
        for (old, new) in mesh.indices.chunks_exact(3).zip(layout.indices.chunks_exact(3)) {
            assert!(first.insert(new[0]), "vertex {} starts two triangles", new[0]);
            let mapped = [source(new[0]), new[1], new[2]];
            assert_eq!(canonical(mapped), canonical([old[0], old[1], old[2]]));
        }
        // About one copy for every other triangle on a closed mesh, never one per corner.
        let triangles = mesh.indices.len() / 3;
        assert!(layout.copies.len() < triangles, "{} copies", layout.copies.len());
        assert!(v + layout.copies.len() >= triangles);
    }

    #[test]
    fn a_strip_needs_no_copies() {
        // Two triangles sharing an edge: each can start with a vertex of its own.
        let layout = provoking_layout(&[0, 1, 2, 2, 1, 3], 4);
        assert!(layout.copies.is_empty());
        assert_ne!(layout.indices[0], layout.indices[3]);
        // A triangle whose vertices all start others gets a copy.
        let layout = provoking_layout(&[0, 1, 2, 1, 2, 0, 2, 0, 1, 0, 1, 2], 3);
        assert_eq!(layout.copies, vec![0]);
        assert_eq!(&layout.indices[9..], &[3, 1, 2]);
    }
}
