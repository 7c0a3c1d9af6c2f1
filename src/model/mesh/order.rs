//! Vertex numbering for the post-transform vertex cache: the same triangles, in the same
//! order, with the vertices renumbered so that a vertex shared by neighbouring triangles is
//! shaded once where the device's cache can keep it. Nothing but the numbering changes, so
//! every image is the same to the bit (the rasteriser sees the same triangles in the same
//! order with the same corner order).
//!
//! The cache it is made for is lavapipe's (Mesa's draw module, `draw_pt_vsplit.c`): a draw's
//! indices are taken in runs of 1023, and within a run each index is looked up in a direct-
//! mapped table of 256 entries at `index % 256`; a miss shades the vertex again. A regular
//! grid numbered row by row with a row of a multiple of 256 vertices (a 1024-segment sphere's
//! rings) puts each vertex in the same entry as its neighbour in the next row, and the two
//! evict each other in every quad: two vertex invocations a triangle instead of one. Here the
//! vertices are numbered in the order the triangles first use them, and each block of 256 is
//! rotated by a further 97 entries, so that vertices first used about a row apart land in
//! different entries for any row length. GPUs with a real post-transform cache look vertices
//! up by index, where the numbering costs nothing; the first-use order also keeps the vertex
//! fetches close together in memory (meshoptimizer's fetch optimisation).

use super::Mesh;

/// The entries of the direct-mapped cache the numbering spreads vertices over.
const CACHE_ENTRIES: u32 = 256;
/// How far each block of `CACHE_ENTRIES` vertices is rotated against the one before: odd and
/// far from 0 and from a multiple of 256 for small multiples, so that the blocks a few rows
/// apart start at well separated entries.
const BLOCK_ROTATION: u32 = 97;

/// Where the vertex first used `rank`-th goes, of `count` vertices: rotated within its full
/// block of `CACHE_ENTRIES`; a last, partial block keeps its order.
pub(super) fn slot(rank: u32, count: u32) -> u32 {
    rotated(rank, count, false)
}

/// The vertex first used `rank`-th, of `count`: the inverse of `slot`.
fn rank_at(slot: u32, count: u32) -> u32 {
    rotated(slot, count, true)
}

/// `value` rotated within its full block by the block's shift, or back by it (`inverse`).
fn rotated(value: u32, count: u32, inverse: bool) -> u32 {
    let block = value / CACHE_ENTRIES;
    if (block + 1) * CACHE_ENTRIES > count {
        return value;
    }
    let shift = block.wrapping_mul(BLOCK_ROTATION) % CACHE_ENTRIES;
    let shift = if inverse { CACHE_ENTRIES - shift } else { shift };
    block * CACHE_ENTRIES + (value % CACHE_ENTRIES + shift) % CACHE_ENTRIES
}

/// A vertex's value, as `build_ordered` reads it (from every core).
pub(crate) type VertexValue<'a> = &'a (dyn Fn(usize) -> [f32; 3] + Sync);

/// The vertices a thread fills at least (the arrays are filled on every core: for a
/// million-triangle OBJ, 25 MB of fresh pages and 3M indices, about 40 ms on one).
const RUN: usize = 1 << 15;

/// The mesh of these vertex values and triangles, ordered for the cache. Where the values
/// are numbered in the order the triangles first use them (a shape's, an OBJ's weld), in one
/// pass: what `order_for_cache` would make of it, without the rotations and the second pass
/// over the indices; else built as given and then ordered. `position`, `normal` and `color`
/// give vertex v's values (no normals without `normal`, no colours without `color`).
pub(crate) fn build_ordered(
    count: usize,
    triangles: &[[u32; 3]],
    position: VertexValue,
    normal: Option<VertexValue>,
    color: Option<VertexValue>,
) -> Mesh {
    let corners = triangles.as_flattened();
    match u32::try_from(count) {
        Ok(count32) if first_use_numbered(corners.iter().copied(), count) => {
            let source = |slot: usize| rank_at(slot as u32, count32) as usize;
            let mut indices = vec![0; corners.len()];
            crate::threads::fill(&mut indices, 3 * RUN, |k| slot(corners[k], count32));
            Mesh {
                positions: gather(count, position, source),
                normals: normal.map_or_else(Vec::new, |n| gather(count, n, source)),
                colors: color.map_or_else(Vec::new, |c| gather(count, c, source)),
                indices,
                ..Mesh::default()
            }
        }
        _ => {
            let mut mesh = Mesh {
                positions: gather(count, position, |v| v),
                normals: normal.map_or_else(Vec::new, |n| gather(count, n, |v| v)),
                colors: color.map_or_else(Vec::new, |c| gather(count, c, |v| v)),
                indices: corners.to_vec(),
                ..Mesh::default()
            };
            mesh.order_for_cache();
            mesh
        }
    }
}

/// The values of vertices `source(0)`, `source(1)`... `source(count - 1)`.
fn gather(
    count: usize,
    value: VertexValue,
    source: impl Fn(usize) -> usize + Sync,
) -> Vec<[f32; 3]> {
    let mut values = vec![[0.0; 3]; count];
    crate::threads::fill(&mut values, RUN, |v| value(source(v)));
    values
}

/// Whether `indices` number their vertices in the order of first use (each index at most one
/// past the largest before it) and all lie below `count`.
fn first_use_numbered(mut indices: impl Iterator<Item = u32>, count: usize) -> bool {
    let mut next = 0u32;
    indices.all(|i| {
        next += u32::from(i == next);
        i < next
    }) && next as usize <= count
}

impl Mesh {
    /// Renumbers the vertices for the vertex cache (see the module): the triangles, their
    /// order and their corners' order stay as they are. Every mesh vkshade builds is already
    /// ordered so; a mesh built in code can call this before it is uploaded. Time and memory
    /// linear in the mesh; indices out of range are left for `check` to report.
    pub fn order_for_cache(&mut self) {
        let count = self.positions.len();
        let Ok(count32) = u32::try_from(count) else { return };
        let with_normals = self.normals.len() == count;
        let with_colors = self.colors.len() == count;
        let with_uvs = self.uvs.len() == count;
        let with_tangents = self.tangents.len() == count;
        if (!with_normals && !self.normals.is_empty())
            || (!with_colors && !self.colors.is_empty())
            || (!with_uvs && !self.uvs.is_empty())
            || (!with_tangents && !self.tangents.is_empty())
            || self.indices.iter().any(|&i| i as usize >= count)
        {
            return;
        }
        // The rank of each vertex in the order of first use, unused vertices after the rest;
        // None where that order is the numbering already (every mesh built here).
        // Already ordered (built so): nothing to do.
        if first_use_numbered(self.indices.iter().map(|&i| rank_at(i, count32)), count) {
            return;
        }
        let ranks = first_use_ranks(&self.indices, count);
        if let Some(ranks) = &ranks {
            self.positions = permuted(&self.positions, ranks);
            if with_normals {
                self.normals = permuted(&self.normals, ranks);
            }
            if with_colors {
                self.colors = permuted(&self.colors, ranks);
            }
            if with_uvs {
                self.uvs = permuted(&self.uvs, ranks);
            }
            if with_tangents {
                self.tangents = permuted(&self.tangents, ranks);
            }
        }
        // Rotating a block by `shift` moves the vertex at `offset` to `offset + shift`.
        for (block, chunk) in self.positions.chunks_exact_mut(CACHE_ENTRIES as usize).enumerate() {
            chunk.rotate_right((block as u32).wrapping_mul(BLOCK_ROTATION) as usize % 256);
        }
        for values in [&mut self.normals, &mut self.colors] {
            for (block, chunk) in values.chunks_exact_mut(CACHE_ENTRIES as usize).enumerate() {
                chunk.rotate_right((block as u32).wrapping_mul(BLOCK_ROTATION) as usize % 256);
            }
        }
        for (block, chunk) in self.uvs.chunks_exact_mut(CACHE_ENTRIES as usize).enumerate() {
            chunk.rotate_right((block as u32).wrapping_mul(BLOCK_ROTATION) as usize % 256);
        }
        for (block, chunk) in self.tangents.chunks_exact_mut(CACHE_ENTRIES as usize).enumerate() {
            chunk.rotate_right((block as u32).wrapping_mul(BLOCK_ROTATION) as usize % 256);
        }
        for index in &mut self.indices {
            let rank = ranks.as_ref().map_or(*index, |r| r[*index as usize]);
            *index = slot(rank, count32);
        }
    }
}

/// Each vertex's rank in the order `indices` first use them (unused ones after, in their
/// order), or None where every vertex's rank is its number. Indices out of range are passed
/// over (`Mesh::check` reports them).
fn first_use_ranks(indices: &[u32], count: usize) -> Option<Vec<u32>> {
    if first_use_numbered(indices.iter().copied(), count) {
        return None;
    }
    const NONE: u32 = u32::MAX;
    let mut ranks = vec![NONE; count];
    let mut next = 0u32;
    for &i in indices {
        let Some(rank) = ranks.get_mut(i as usize) else { continue };
        if *rank == NONE {
            *rank = next;
            next += 1;
        }
    }
    for rank in &mut ranks {
        if *rank == NONE {
            *rank = next;
            next += 1;
        }
    }
    Some(ranks)
}

/// `values` with the value of vertex v at `ranks[v]`.
fn permuted<const N: usize>(values: &[[f32; N]], ranks: &[u32]) -> Vec<[f32; N]> {
    let mut out = vec![[0.0; N]; values.len()];
    for (value, &rank) in values.iter().zip(ranks) {
        out[rank as usize] = *value;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Vertex-shader invocations of lavapipe's vertex cache (see the module) for `indices`.
    fn invocations(indices: &[u32]) -> usize {
        let mut total = 0;
        for run in indices.chunks(1023) {
            let mut entries = [u32::MAX; CACHE_ENTRIES as usize];
            for &i in run {
                let entry = &mut entries[(i % CACHE_ENTRIES) as usize];
                if *entry != i {
                    *entry = i;
                    total += 1;
                }
            }
        }
        total
    }

    /// A grid of `columns` x `rows` quads numbered row by row, two triangles a quad.
    fn grid(columns: u32, rows: u32) -> Mesh {
        let at = |i: u32, j: u32| j * (columns + 1) + i;
        let mut mesh = Mesh::default();
        for j in 0..=rows {
            for i in 0..=columns {
                mesh.positions.push([i as f32, j as f32, 0.0]);
                mesh.normals.push([0.0, 0.0, 1.0 + (i + j * 1000) as f32]);
            }
        }
        for j in 0..rows {
            for i in 0..columns {
                let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1));
                mesh.indices.extend([a, c, b, b, c, d]);
            }
        }
        mesh
    }

    /// The triangles as corner values: what the renumbering must keep.
    fn corners(mesh: &Mesh) -> Vec<([f32; 3], [f32; 3])> {
        mesh.indices
            .iter()
            .map(|&i| (mesh.positions[i as usize], mesh.normals[i as usize]))
            .collect()
    }

    #[test]
    fn the_same_triangles_in_the_same_order() {
        for (columns, rows) in [(1023, 3), (255, 4), (7, 5), (300, 300)] {
            let mut mesh = grid(columns, rows);
            let before = corners(&mesh);
            mesh.order_for_cache();
            assert_eq!(corners(&mesh), before, "{columns} x {rows}");
            assert_eq!(mesh.positions.len(), ((columns + 1) * (rows + 1)) as usize);
        }
    }

    #[test]
    fn rows_of_a_multiple_of_256_vertices_are_shaded_once_a_triangle() {
        // Row by row, a vertex and the one below it share an entry: two invocations a
        // triangle. Renumbered: about one, what a run of 1023 indices of one strip allows.
        for columns in [255, 511, 1023] {
            let mut mesh = grid(columns, 6);
            let triangles = mesh.indices.len() / 3;
            let before = invocations(&mesh.indices) as f64 / triangles as f64;
            mesh.order_for_cache();
            let after = invocations(&mesh.indices) as f64 / triangles as f64;
            assert!(before > 1.9, "{columns}: {before} before");
            assert!(after < 1.02, "{columns}: {after} after");
        }
    }

    #[test]
    fn a_mesh_numbered_out_of_order_is_put_in_first_use_order() {
        // Reverse the numbering: the ranks put it back, unused vertices last.
        let mut mesh = grid(300, 4);
        let n = mesh.positions.len() as u32;
        mesh.positions.reverse();
        mesh.normals.reverse();
        mesh.indices.iter_mut().for_each(|i| *i = n - 1 - *i);
        mesh.positions.push([9.0; 3]);
        mesh.normals.push([9.0; 3]);
        let before = corners(&mesh);
        mesh.order_for_cache();
        assert_eq!(corners(&mesh), before);
        assert_eq!(mesh.positions.last(), Some(&[9.0; 3]), "the unused vertex goes last");
        let per_triangle = invocations(&mesh.indices) as f64 / (mesh.indices.len() / 3) as f64;
        assert!(per_triangle < 1.02, "{per_triangle}");
    }

    #[test]
    fn indices_out_of_range_are_left_alone() {
        let mut mesh = grid(3, 3);
        mesh.indices[4] = 1000;
        let before = mesh.clone();
        mesh.order_for_cache();
        assert_eq!(mesh, before);
    }

    #[test]
    fn a_mesh_built_ordered_is_the_mesh_ordered_after() {
        for (columns, rows) in [(1023, 3), (255, 4), (7, 5)] {
            let mut mesh = grid(columns, rows);
            // The grid's numbering is row by row; first-use order is what the builder takes.
            mesh.order_for_cache();
            let ranks = first_use_ranks(&mesh.indices, mesh.positions.len());
            let (positions, normals) = match &ranks {
                Some(r) => (permuted(&mesh.positions, r), permuted(&mesh.normals, r)),
                None => (mesh.positions.clone(), mesh.normals.clone()),
            };
            let indices: Vec<u32> =
                mesh.indices.iter().map(|&i| ranks.as_ref().map_or(i, |r| r[i as usize])).collect();
            let normal = |v: usize| normals[v];
            let built = build_ordered(
                positions.len(),
                indices.as_chunks::<3>().0,
                &|v| positions[v],
                Some(&normal),
                None,
            );
            assert_eq!(built, mesh, "{columns} x {rows}");
        }
        // Numbered otherwise: built as given, then ordered; the same triangles either way.
        let mut mesh = grid(300, 4);
        mesh.indices.reverse();
        let normal = |v: usize| mesh.normals[v];
        let built = build_ordered(
            mesh.positions.len(),
            mesh.indices.as_chunks::<3>().0,
            &|v| mesh.positions[v],
            Some(&normal),
            None,
        );
        let mut ordered = mesh.clone();
        ordered.order_for_cache();
        assert_eq!(built, ordered);
        assert_eq!(corners(&built), corners(&mesh));
    }

    #[test]
    fn rank_at_undoes_slot() {
        for count in [0u32, 1, 255, 256, 257, 1000, 4096] {
            assert!((0..count).all(|r| rank_at(slot(r, count), count) == r), "{count}");
        }
    }

    #[test]
    fn slots_are_a_permutation() {
        for count in [0u32, 1, 255, 256, 257, 1000, 4096] {
            let mut seen: Vec<u32> = (0..count).map(|r| slot(r, count)).collect();
            seen.sort_unstable();
            assert_eq!(seen, (0..count).collect::<Vec<_>>(), "{count}");
        }
    }
}
