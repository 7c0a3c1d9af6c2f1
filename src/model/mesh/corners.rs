//! The indexed mesh from a topology's corners (`Mesh::from_corners`: a vertex per distinct
//! position, normal and colour), and the colours of a topology that colours each position once
//! (`per_position`), which lets a coloured mesh take the paths of one vertex a position.

use glam::DVec3;
use std::collections::HashMap;

use super::{Mesh, Topology};

impl Mesh {
    /// One vertex per distinct (position, normal) pair, with colour and texture coordinate
    /// where the topology has them per corner.
    pub fn from_corners(topology: &Topology, corner_normals: &[[DVec3; 3]]) -> Mesh {
        // Vertices are numbered in the order their (position, f32 normal) pair is first met.
        // The vertices of one position form a chain (`first`, then `next`), almost always of
        // one: a corner compares its normal with those, no hashing. A chain stops at `CHAIN`
        // vertices; a position's further ones (a hub of many face normals: flat shading or
        // creases around a vertex of high valence) are found through a map, so that no
        // position costs more than `CHAIN` comparisons a corner.
        const NONE: u32 = u32::MAX;
        const CHAIN: usize = 8;
        let mut overflow: HashMap<(u32, [u32; 8]), u32> = HashMap::new();
        let corners = 3 * topology.triangles.len();
        let colors = topology.corner_colors.as_deref();
        let uvs = topology.corner_uvs.as_deref();
        let mut mesh = Mesh {
            positions: Vec::with_capacity(topology.positions.len()),
            normals: Vec::with_capacity(topology.positions.len()),
            indices: Vec::with_capacity(corners),
            ..Mesh::default()
        };
        let mut first = vec![NONE; topology.positions.len()];
        let mut next: Vec<u32> = Vec::with_capacity(topology.positions.len());
        for (t, (triangle, normals)) in topology.triangles.iter().zip(corner_normals).enumerate() {
            for (k, (&position, normal)) in triangle.iter().zip(normals).enumerate() {
                let normal = normal.as_vec3().to_array();
                let color = colors.and_then(|c| c.get(t)).map(|c| c[k]);
                let bits = normal.map(f32::to_bits);
                let color_bits = color.map_or([0; 3], |c| c.map(f32::to_bits));
                let uv = uvs.and_then(|c| c.get(t)).map(|c| c[k]);
                let uv_bits = uv.map_or([0; 2], |c| c.map(f32::to_bits));
                let same = |at: u32| {
                    mesh.normals[at as usize].map(f32::to_bits) == bits
                        && color.is_none_or(|_| {
                            mesh.colors[at as usize].map(f32::to_bits) == color_bits
                        })
                        && uv.is_none_or(|_| mesh.uvs[at as usize].map(f32::to_bits) == uv_bits)
                };
                let mut at = first[position as usize];
                let (mut last, mut length) = (NONE, 0);
                while at != NONE && !same(at) {
                    (last, length) = (at, length + 1);
                    at = next[at as usize];
                }
                let key = [
                    bits[0],
                    bits[1],
                    bits[2],
                    color_bits[0],
                    color_bits[1],
                    color_bits[2],
                    uv_bits[0],
                    uv_bits[1],
                ];
                if at == NONE && length == CHAIN {
                    at = overflow.get(&(position, key)).copied().unwrap_or(NONE);
                }
                if at == NONE {
                    at = mesh.positions.len() as u32;
                    mesh.positions.push(topology.positions[position as usize].as_vec3().to_array());
                    mesh.normals.push(normal);
                    if let Some(color) = color {
                        mesh.colors.push(color);
                    }
                    if let Some(uv) = uv {
                        mesh.uvs.push(uv);
                    }
                    next.push(NONE);
                    match last {
                        NONE => first[position as usize] = at,
                        _ if length == CHAIN => {
                            overflow.insert((position, key), at);
                        }
                        _ => next[last as usize] = at,
                    }
                }
                mesh.indices.push(at);
            }
        }
        mesh
    }
}

/// Each position's colour where every corner of it has the same one, bit for bit (a file that
/// writes each vertex once with its colour); None where the topology has no colours or some
/// position has two (a seam, which must split the vertex).
pub(super) fn per_position(topology: &Topology) -> Option<Vec<[f32; 3]>> {
    let corners = topology.corner_colors.as_ref()?;
    const UNSET: u32 = u32::MAX;
    let mut colors = vec![[f32::from_bits(UNSET); 3]; topology.positions.len()];
    for (triangle, colors_here) in topology.triangles.iter().zip(corners) {
        for (&position, color) in triangle.iter().zip(colors_here) {
            let slot = colors.get_mut(position as usize)?;
            if slot[0].to_bits() == UNSET {
                *slot = *color;
            } else if slot.map(f32::to_bits) != color.map(f32::to_bits) {
                return None;
            }
        }
    }
    Some(colors)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::mesh::{
        flat_corner_normals, mesh_with_normals, positions_only, shape_topology,
        smooth_corner_normals,
    };
    use crate::model::scene::{NormalMode, Shape};

    /// The topology with a colour a position (from the position), given per corner.
    fn painted(mut topology: Topology) -> Topology {
        let color = |p: DVec3| [p.x.abs().fract(), 0.5, p.y.abs().fract()].map(|c| c as f32);
        let corners =
            topology.triangles.iter().map(|t| t.map(|v| color(topology.positions[v as usize])));
        topology.corner_colors = Some(corners.collect());
        topology
    }

    /// Colours of one a position take the paths of one vertex a position: the mesh the
    /// corners give, to the bit, smooth, flat and without normals; a seam takes the corners'.
    #[test]
    fn colours_of_one_a_position_make_the_corners_mesh_by_the_faster_path() {
        let shapes = [
            Shape::Sphere { radius: 1.0, segments: 24, rings: 12 },
            Shape::Torus { major_radius: 1.0, minor_radius: 0.3, segments: 40, rings: 17 },
            Shape::Cube { size: 1.3 },
        ];
        for shape in shapes {
            let topology = painted(shape_topology(&shape));
            assert!(per_position(&topology).is_some(), "{shape:?}");
            for mode in [NormalMode::Smooth, NormalMode::Flat, NormalMode::Auto] {
                let made = mesh_with_normals(&topology, mode, 180.0);
                let corners = match mode {
                    NormalMode::Flat => flat_corner_normals(&topology),
                    NormalMode::Auto => topology.given_corner_normals().unwrap(),
                    _ => smooth_corner_normals(&topology, 180.0),
                };
                let mut expected = Mesh::from_corners(&topology, &corners);
                expected.order_for_cache();
                assert_eq!(made, expected, "{shape:?} {mode:?}");
                assert_eq!(made.colors.len(), made.positions.len());
            }
            let bare = positions_only(&topology);
            let zero = vec![[DVec3::ZERO; 3]; topology.triangles.len()];
            let mut expected = Mesh { normals: Vec::new(), ..Mesh::from_corners(&topology, &zero) };
            expected.order_for_cache();
            assert_eq!(bare, expected, "{shape:?}");
        }
        // One corner of another colour: a seam, two vertices at that position.
        let mut seam = painted(shape_topology(&Shape::Cube { size: 1.0 }));
        if let Some(corners) = &mut seam.corner_colors {
            corners[0][0] = [0.25, 0.75, 1.0];
        }
        assert!(per_position(&seam).is_none());
        let mesh = mesh_with_normals(&seam, NormalMode::Smooth, 180.0);
        let plain = mesh_with_normals(
            &shape_topology(&Shape::Cube { size: 1.0 }),
            NormalMode::Smooth,
            180.0,
        );
        assert_eq!(mesh.positions.len(), plain.positions.len() + 1);
    }
}
