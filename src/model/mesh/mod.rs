//! Geometry on the CPU: procedural shapes and OBJ files become a `Topology` (welded positions,
//! counter-clockwise triangles, optionally a normal per corner), a normal mode fills in the
//! corner normals, and `Mesh::from_corners` turns that into the indexed f32 mesh the GPU gets.

mod cone_tree;
mod corners;
pub(crate) mod indexed;
pub mod mtl;
mod normals;
mod obj;
mod obj_fast;
mod obj_lines;
mod obj_summary;
mod order;
mod shape_uvs;
mod shapes;
mod statements;
mod tangents;
mod winding;

pub use mtl::{MapFile, MapFiles};
pub(crate) use normals::unit_or_zero;
pub use normals::{
    corner_angles, face_normal, flat_corner_normals, smooth_corner_normals,
    smooth_corner_normals_weighted,
};
pub use obj::parse as parse_obj;
pub use obj_summary::{
    summary as obj_summary, summary_of_bytes as obj_summary_of_bytes, ObjSummary,
};
pub use shapes::{sphere_implicit_normal, sphere_parametric_normal};

use glam::DVec3;
use std::collections::HashMap;

use crate::error::Result;
use crate::model::scene::{FrontFace, Geometry, NormalMode, NormalWeighting, Object, Shape};
use winding::inside_out;

/// Welded positions and triangles, counter-clockwise seen from outside.
#[derive(Clone, Debug, Default)]
pub struct Topology {
    /// The welded positions.
    pub positions: Vec<DVec3>,
    /// Counter-clockwise triangles of position indices.
    pub triangles: Vec<[u32; 3]>,
    /// A normal per corner (the file's for OBJ, a cube's faces'), if the source has them.
    pub corner_normals: Option<Vec<[DVec3; 3]>>,
    /// A normal per position, where the source has exactly one at each (the analytic normals
    /// of a sphere, torus, cylinder or plane): read in place of corner normals.
    pub vertex_normals: Option<Vec<DVec3>>,
    /// A colour per corner (an OBJ's `v x y z r g b`, each corner its vertex line's), if the
    /// source has them: a position of two colours is one point for the normals and two
    /// vertices of the mesh.
    pub corner_colors: Option<Vec<[[f32; 3]; 3]>>,
    /// A texture coordinate per corner (an OBJ's `vt`), where every face corner names one: a
    /// position of two coordinates (a seam of the texture) is two vertices of the mesh.
    pub corner_uvs: Option<Vec<[[f32; 2]; 3]>>,
    /// The materials an OBJ's `usemtl` groups name (from its `mtllib` files).
    pub materials: Vec<crate::model::scene::Material>,
    /// Each material's texture maps (beside `materials`, in the same order), where it has any.
    pub material_maps: Vec<Option<std::sync::Arc<crate::model::texture::MaterialMaps>>>,
    /// Each triangle's index into `materials` (`u32::MAX`: none, the default material); empty
    /// where the source names no material.
    pub triangle_materials: Vec<u32>,
    /// What reading the source found worth saying (an MTL `illum` rendered as another).
    pub warnings: Vec<String>,
    /// Every triangle lies on the boundary of one convex solid, facing out, or all lie in one
    /// plane facing one way (the sphere, cube, cylinder and plane shapes): seen from any
    /// point, no two front faces cover each other.
    pub convex: bool,
}

impl Topology {
    /// The source's normals, corner by corner (from `vertex_normals` where it has those).
    pub fn given_corner_normals(&self) -> Option<Vec<[DVec3; 3]>> {
        match (&self.corner_normals, &self.vertex_normals) {
            (Some(corners), _) => Some(corners.clone()),
            (None, Some(normals)) => {
                Some(self.triangles.iter().map(|t| t.map(|v| normals[v as usize])).collect())
            }
            (None, None) => None,
        }
    }

    /// Corner `k` (0, 1, 2) of `triangle`.
    pub fn corner(&self, triangle: usize, k: usize) -> DVec3 {
        self.positions[self.triangles[triangle][k] as usize]
    }
}

pub use indexed::{FaceGroup, Mesh};

impl Mesh {
    /// Reverses every triangle's winding (for mirroring transforms).
    pub fn flip_winding(&mut self) {
        for triangle in self.indices.chunks_exact_mut(3) {
            triangle.swap(1, 2);
        }
    }
}

/// The object's geometry with the normals its `normals` mode asks for, and its material
/// groups.
pub fn object_mesh(object: &Object) -> Result<Mesh> {
    let mut mesh = object_mesh_untangented(object)?;
    // A normal map reads its texels in the tangent frame.
    let normal_mapped = |maps: Option<&std::sync::Arc<crate::model::MaterialMaps>>| {
        maps.is_some_and(|m| m.normal.is_some())
    };
    if !mesh.has_tangents()
        && (normal_mapped(object.maps.as_ref())
            || mesh.groups.iter().any(|g| normal_mapped(g.maps.as_ref())))
    {
        mesh.generate_tangents()?;
    }
    Ok(mesh)
}

fn object_mesh_untangented(object: &Object) -> Result<Mesh> {
    if let Geometry::Built(shared) = &object.geometry {
        let mut mesh = shared.mesh().clone();
        if object.front_face == FrontFace::Cw {
            mesh.flip_winding();
        }
        return Ok(mesh);
    }
    if matches!(object.normals, NormalMode::Auto | NormalMode::Analytic) {
        if let Some(mesh) = direct_mesh(object, true) {
            return Ok(mesh);
        }
    }
    let topology = object_topology(object)?;
    let mut mesh = mesh_with_normals_weighted(
        &topology,
        object.normals,
        object.crease_angle,
        object.normal_weighting,
    );
    mesh.convex = topology.convex;
    (mesh.groups, mesh.warnings) = (groups_of(&topology), topology.warnings);
    Ok(mesh)
}

/// The runs of `triangle_materials` (sorted by `object_topology`).
fn groups_of(topology: &Topology) -> Vec<FaceGroup> {
    let mut groups: Vec<FaceGroup> = Vec::new();
    for (t, &m) in topology.triangle_materials.iter().enumerate() {
        match groups.last_mut() {
            Some(g) if topology.triangle_materials[g.first_triangle as usize] == m => {
                g.triangle_count += 1
            }
            _ => groups.push(FaceGroup {
                first_triangle: t as u32,
                triangle_count: 1,
                material: topology.materials.get(m as usize).copied(),
                maps: topology.material_maps.get(m as usize).cloned().flatten(),
            }),
        }
    }
    groups
}

/// Puts the triangles of each material together (stable: in file order within a material,
/// the materials in order of first use, triangles without one last), corner normals and
/// colours with them.
fn sort_by_material(topology: &mut Topology) {
    let keys = &topology.triangle_materials;
    if keys.is_empty() || keys.windows(2).all(|w| w[0] <= w[1]) {
        return;
    }
    let mut order: Vec<usize> = (0..keys.len()).collect();
    order.sort_by_key(|&t| keys[t]);
    topology.triangles = order.iter().map(|&t| topology.triangles[t]).collect();
    if let Some(normals) = &topology.corner_normals {
        topology.corner_normals = Some(order.iter().map(|&t| normals[t]).collect());
    }
    if let Some(colors) = &topology.corner_colors {
        topology.corner_colors = Some(order.iter().map(|&t| colors[t]).collect());
    }
    if let Some(uvs) = &topology.corner_uvs {
        topology.corner_uvs = Some(order.iter().map(|&t| uvs[t]).collect());
    }
    topology.triangle_materials = order.iter().map(|&t| keys[t]).collect();
}

/// Whether the object's mesh has texture coordinates that the scene alone shows (its upload is
/// then textured, as `object_topology` and `object_mesh` make it): a shape's where the object
/// has maps, a built mesh's own. A mesh file's are its reading's to tell (`ObjSummary::uvs`).
pub(crate) fn scene_shows_uvs(object: &Object) -> bool {
    match &object.geometry {
        Geometry::Shape(_) => object.maps.is_some(),
        Geometry::Built(mesh) => mesh.mesh().has_uvs(),
        Geometry::Mesh(_) => false,
    }
}

/// The object's triangles, counter-clockwise seen from outside: a `front_face = "cw"`
/// object's are reversed (with their corner normals) as they are read.
fn object_topology(object: &Object) -> Result<Topology> {
    let mut topology = match &object.geometry {
        Geometry::Mesh(path) => obj::load_with(path, object.use_file_materials)?,
        Geometry::Shape(shape) => {
            let mut topology = shape_topology(shape);
            if object.maps.is_some() {
                topology.corner_uvs = Some(shape_uvs::shape_uvs(shape, &topology));
            }
            topology
        }
        // Used as it is (`object_mesh`), never as a topology.
        Geometry::Built(_) => {
            return Err(crate::error::Error::internal("a built mesh read as a topology"))
        }
    };
    // A scene material on the object overrides the file's; else each group's own.
    if object.use_file_materials {
        sort_by_material(&mut topology);
    } else {
        topology.materials.clear();
        topology.material_maps.clear();
        topology.triangle_materials.clear();
    }
    // Texture coordinates only where some map will read them (they split vertices at seams).
    if object.maps.is_none() && topology.material_maps.iter().all(Option::is_none) {
        topology.corner_uvs = None;
    }
    if object.front_face == FrontFace::Cw {
        for triangle in &mut topology.triangles {
            triangle.swap(1, 2);
        }
        if let Some(normals) = &mut topology.corner_normals {
            normals.iter_mut().for_each(|corners| corners.swap(1, 2));
        }
        if let Some(colors) = &mut topology.corner_colors {
            colors.iter_mut().for_each(|corners| corners.swap(1, 2));
        }
        if let Some(uvs) = &mut topology.corner_uvs {
            uvs.iter_mut().for_each(|corners| corners.swap(1, 2));
        }
    }
    if let (Geometry::Mesh(path), true) = (&object.geometry, inside_out(&topology)) {
        let other = match object.front_face {
            FrontFace::Ccw => "cw",
            FrontFace::Cw => "ccw",
        };
        topology.warnings.push(format!(
            "{}: a closed mesh whose faces point inwards (its volume is negative with front_face = \"{}\"): it is drawn inside out; front_face = \"{other}\" on the object turns it",
            path.display(),
            match object.front_face {
                FrontFace::Ccw => "ccw",
                FrontFace::Cw => "cw",
            }
        ));
    }
    Ok(topology)
}

/// A counter-clockwise sphere's mesh built straight into its arrays (`shapes::sphere_mesh`),
/// with its analytic normals or (`normals` false) none; None for any other object, whose mesh
/// comes from its topology.
fn direct_mesh(object: &Object, normals: bool) -> Option<Mesh> {
    match object.geometry {
        Geometry::Shape(Shape::Sphere { radius, segments, rings })
            if object.front_face == FrontFace::Ccw && object.maps.is_none() =>
        {
            Some(shapes::sphere_mesh(radius, segments, rings, normals))
        }
        _ => None,
    }
}

/// Positions and triangles only, one vertex per position: what flat shading reads (it takes
/// its face normals from the positions). No vertex normal is computed.
pub fn positions_only(topology: &Topology) -> Mesh {
    let by_position = corners::per_position(topology);
    if (topology.corner_colors.is_some() && by_position.is_none()) || topology.corner_uvs.is_some()
    {
        // A position of two colours (or with texture coordinates): a vertex per (position, colour), from the corners, with
        // one zero normal for all.
        let zero = vec![[DVec3::ZERO; 3]; topology.triangles.len()];
        let mut mesh = Mesh { normals: Vec::new(), ..Mesh::from_corners(topology, &zero) };
        mesh.order_for_cache();
        return mesh;
    }
    let position = |v: usize| topology.positions[v].as_vec3().to_array();
    let color = by_position.as_ref().map(|c| move |v: usize| c[v]);
    let color = color.as_ref().map(|c| c as order::VertexValue);
    order::build_ordered(topology.positions.len(), &topology.triangles, &position, None, color)
}

pub use crate::model::scene::{shape_triangle_count, MAX_SHAPE_TRIANGLES};

/// A procedural shape's welded triangles.
pub fn shape_topology(shape: &Shape) -> Topology {
    let mut topology = match *shape {
        Shape::Sphere { radius, segments, rings } => shapes::sphere(radius, segments, rings),
        Shape::Plane { size, subdivisions } => shapes::plane(size, subdivisions),
        Shape::Cube { size } => shapes::cube(size),
        Shape::Torus { major_radius, minor_radius, segments, rings } => {
            shapes::torus(major_radius, minor_radius, segments, rings)
        }
        Shape::Cylinder { radius, height, segments, caps } => {
            shapes::cylinder(radius, height, segments, caps)
        }
    };
    topology.convex = shape_is_convex(shape);
    topology
}

/// Whether the shape is the boundary of a convex solid, facing out (or a plane): all but the
/// torus (`Topology::convex`).
pub fn shape_is_convex(shape: &Shape) -> bool {
    !matches!(shape, Shape::Torus { .. })
}

/// A mesh of `topology` with vertex normals by `mode` (smooth ones split at edges sharper than
/// `crease_angle` degrees).
pub fn mesh_with_normals(topology: &Topology, mode: NormalMode, crease_angle: f64) -> Mesh {
    mesh_with_normals_weighted(topology, mode, crease_angle, NormalWeighting::Angle)
}

/// `mesh_with_normals` with smooth normals weighted by `weighting`.
pub fn mesh_with_normals_weighted(
    topology: &Topology,
    mode: NormalMode,
    crease_angle: f64,
    weighting: NormalWeighting,
) -> Mesh {
    // Colours of one a position keep the paths of one vertex a position; a seam's (a
    // position of two colours) takes the corners'.
    let by_position = corners::per_position(topology);
    // Texture coordinates are keyed per corner as a seam's colours are.
    let colored = (topology.corner_colors.is_some() && by_position.is_none())
        || topology.corner_uvs.is_some();
    let color = by_position.as_ref().map(|c| move |v: usize| c[v]);
    let color = color.as_ref().map(|c| c as order::VertexValue);
    if let (NormalMode::Auto | NormalMode::Analytic, Some(normals), false) =
        (mode, &topology.vertex_normals, colored)
    {
        // One normal per position: the mesh is the topology itself, nothing to split (a
        // position without a normal gets NaN, which `Mesh::check` refuses).
        let normal = |v: usize| normals.get(v).map_or([f32::NAN; 3], |n| n.as_vec3().to_array());
        let position = |v: usize| topology.positions[v].as_vec3().to_array();
        let count = topology.positions.len();
        return order::build_ordered(count, &topology.triangles, &position, Some(&normal), color);
    }
    let corners = match (mode, &topology.corner_normals) {
        // The source's own normals, read in place.
        (NormalMode::Auto | NormalMode::Analytic, Some(given)) => {
            let mut mesh = Mesh::from_corners(topology, given);
            mesh.order_for_cache();
            return mesh;
        }
        // Coloured: a vertex per (position, normal, colour), from the corners.
        (NormalMode::Auto | NormalMode::Analytic, None) if topology.vertex_normals.is_some() => {
            topology.given_corner_normals().unwrap_or_default()
        }
        (NormalMode::Flat, _) => flat_corner_normals(topology),
        // Smooth, or auto / analytic for a source without normals (analytic is refused for
        // meshes when the scene is read, so only an OBJ without normals gets here).
        _ => match normals::smooth_normals(topology, crease_angle, weighting, true) {
            normals::SmoothNormals::Corners(corners) => corners,
            // One normal a position: built as a topology with vertex normals is (the same
            // mesh as from its corners: vertices in the order of first use either way).
            normals::SmoothNormals::Vertices(means) if colored => {
                topology.triangles.iter().map(|t| t.map(|v| means[v as usize])).collect()
            }
            normals::SmoothNormals::Vertices(means) => {
                let normal = |v: usize| means[v].as_vec3().to_array();
                let position = |v: usize| topology.positions[v].as_vec3().to_array();
                return order::build_ordered(
                    topology.positions.len(),
                    &topology.triangles,
                    &position,
                    Some(&normal),
                    color,
                );
            }
        },
    };
    let mut mesh = Mesh::from_corners(topology, &corners);
    mesh.order_for_cache();
    mesh
}

/// A fast, non-cryptographic hasher for the procedural shapes' own keys (positions' bits,
/// which come from their parameters' sines and cosines): the Fx hash (a rotate, a xor and a
/// multiply per word). Keys a file gives are hashed with a per-process key instead
/// (`RandomState`): a fixed hash lets a file collide on purpose.
#[derive(Clone, Copy, Default)]
pub(crate) struct FxHasher(u64);

impl std::hash::Hasher for FxHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(word));
        }
    }

    fn write_u64(&mut self, word: u64) {
        self.0 = (self.0.rotate_left(5) ^ word).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }

    fn write_u32(&mut self, word: u32) {
        self.write_u64(word as u64);
    }

    fn write_usize(&mut self, word: usize) {
        self.write_u64(word as u64);
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

/// `FxHasher` for `HashMap`.
pub(crate) type FastHash = std::hash::BuildHasherDefault<FxHasher>;

/// A position's key for welding: equal values give equal keys (-0.0 and 0.0 are one point).
pub(crate) fn value_bits(p: DVec3) -> [u64; 3] {
    // Adding +0.0 turns -0.0 into +0.0 and changes nothing else (positions are finite).
    (p + DVec3::ZERO).to_array().map(f64::to_bits)
}

/// Joins triangles given by their corner positions, merging positions equal in value.
fn weld(triangles: &[[DVec3; 3]], corner_normals: Option<Vec<[DVec3; 3]>>) -> Topology {
    let mut topology = Topology { corner_normals, ..Topology::default() };
    let mut seen: HashMap<[u64; 3], u32, FastHash> =
        HashMap::with_capacity_and_hasher(triangles.len() / 2 + 3, FastHash::default());
    topology.triangles.reserve(triangles.len());
    for triangle in triangles {
        let indices = triangle.map(|p| {
            *seen.entry(value_bits(p)).or_insert_with(|| {
                topology.positions.push(p);
                (topology.positions.len() - 1) as u32
            })
        });
        topology.triangles.push(indices);
    }
    topology
}

/// Every object's mesh in scene order, with the winding of mirrored objects reversed so that
/// front faces stay front faces after the transform. What the GPU draws.
pub fn scene_meshes(scene: &crate::model::scene::Scene) -> Result<Vec<Mesh>> {
    scene_meshes_with(scene, true)
}

/// As `scene_meshes`; without `normals`, positions and triangles only (`positions_only`).
pub fn scene_meshes_with(scene: &crate::model::scene::Scene, normals: bool) -> Result<Vec<Mesh>> {
    scene.objects.iter().map(|object| object_mesh_with(object, normals)).collect()
}

/// The meshes of `scene`'s objects as `scene_meshes_with` builds them, one per distinct mesh
/// key (`Object::mesh_key`: objects of equal keys get equal meshes, built once), with each
/// object's mesh (an index into the meshes) and each mesh's key. Objects are grouped by a hash
/// of their keys, then the keys compared: no pass over every pair.
pub fn distinct_meshes(
    scene: &crate::model::scene::Scene,
    normals: bool,
) -> Result<(Vec<Mesh>, Vec<u32>, Vec<crate::model::scene::MeshKey>)> {
    let mut keys = crate::model::scene::mesh_key::KeyIndex::default();
    let (mut meshes, mut objects) = (Vec::new(), Vec::with_capacity(scene.objects.len()));
    for object in &scene.objects {
        let key = object.mesh_key();
        let index = match keys.find(&key) {
            Some(index) => index,
            None => {
                meshes.push(object_mesh_with(object, normals)?);
                keys.push(key)
            }
        };
        objects.push(index);
    }
    let keys = keys.into_keys();
    Ok((meshes, objects, keys))
}

/// One object's mesh as `scene_meshes_with` builds it: with or without `normals`, its winding
/// reversed where its transform mirrors it.
pub fn object_mesh_with(object: &crate::model::Object, normals: bool) -> Result<Mesh> {
    let mut mesh = if normals || matches!(object.geometry, Geometry::Built(_)) {
        object_mesh(object)?
    } else if let Some(mesh) = direct_mesh(object, false) {
        mesh
    } else {
        let topology = object_topology(object)?;
        let mut mesh = positions_only(&topology);
        mesh.convex = topology.convex;
        (mesh.groups, mesh.warnings) = (groups_of(&topology), topology.warnings);
        mesh
    };
    if object.transform.mirrors() {
        mesh.flip_winding();
    }
    Ok(mesh)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Material, Object};

    /// One vertex per distinct (position, f32 normal) pair, numbered in the order first met:
    /// the definition through one map.
    fn from_corners_by_map(topology: &Topology, normals: &[[DVec3; 3]]) -> Vec<u32> {
        let mut seen: HashMap<(u32, [u32; 3]), u32> = HashMap::new();
        let mut indices = Vec::new();
        for (triangle, normals) in topology.triangles.iter().zip(normals) {
            for (&p, n) in triangle.iter().zip(normals) {
                let key = (p, n.as_vec3().to_array().map(f32::to_bits));
                let next = seen.len() as u32;
                indices.push(*seen.entry(key).or_insert(next));
            }
        }
        indices
    }

    #[test]
    fn a_flat_hub_of_many_faces_gets_a_vertex_per_face_in_linear_time() {
        // A fan of n faces around one position, each face its own normal (flat): the hub's
        // vertices pass the chain's length and continue through the map, numbered as before.
        for n in [3u32, 8, 9, 200, 100_000] {
            let mut positions = vec![DVec3::ZERO];
            for i in 0..=n {
                let a = i as f64 / n as f64 * 6.0;
                positions.push(DVec3::new(a.cos(), a.sin(), 0.01 * (i % 7) as f64));
            }
            // Each face twice, so that the hub meets every normal again.
            let triangles = (0..2 * n).map(|i| [0, i % n + 1, i % n + 2]).collect();
            let fan = Topology { positions, triangles, ..Topology::default() };
            let normals = flat_corner_normals(&fan);
            let mesh = Mesh::from_corners(&fan, &normals);
            assert_eq!(mesh.indices, from_corners_by_map(&fan, &normals), "{n}");
            for (corner, &v) in normals.iter().flatten().zip(&mesh.indices) {
                assert_eq!(mesh.normals[v as usize], corner.as_vec3().to_array());
            }
        }
    }

    /// Smooth normals without a crease, made a normal a position (`SmoothNormals::Vertices`,
    /// no corner array): the mesh made from every corner's normal, to the bit, for every
    /// weighting, on shapes whose meshes take that path; a position no triangle uses, or a
    /// vertex whose faces cancel, takes the corners' path.
    #[test]
    fn smooth_meshes_made_a_normal_a_position_equal_those_made_from_corners() {
        use crate::model::scene::NormalWeighting;
        let shapes = [
            Shape::Sphere { radius: 1.0, segments: 24, rings: 12 },
            Shape::Sphere { radius: 2.5, segments: 301, rings: 150 },
            Shape::Cube { size: 1.3 },
            Shape::Torus { major_radius: 1.0, minor_radius: 0.3, segments: 40, rings: 17 },
            Shape::Cylinder { radius: 0.5, height: 2.0, segments: 33, caps: true },
            Shape::Plane { size: [2.0, 3.0], subdivisions: 7 },
        ];
        let mut topologies: Vec<Topology> = shapes.iter().map(shape_topology).collect();
        let mut unused = shape_topology(&Shape::Cube { size: 1.0 });
        unused.positions.push(DVec3::splat(9.0));
        // Two faces back to back: their vertices' means are zero.
        let cancelling = Topology {
            positions: vec![DVec3::ZERO, DVec3::X, DVec3::Y],
            triangles: vec![[0, 1, 2], [0, 2, 1]],
            ..Topology::default()
        };
        topologies.extend([unused, cancelling]);
        let last = topologies.len() - 2;
        for (i, topology) in topologies.iter().enumerate() {
            for weighting in
                [NormalWeighting::Angle, NormalWeighting::Area, NormalWeighting::Uniform]
            {
                let at = format!("topology {i}, {weighting:?}");
                let per_vertex = matches!(
                    normals::smooth_normals(topology, 180.0, weighting, true),
                    normals::SmoothNormals::Vertices(_)
                );
                assert_eq!(per_vertex, i < last, "{at}: the path taken");
                let made =
                    mesh_with_normals_weighted(topology, NormalMode::Smooth, 180.0, weighting);
                let corners = smooth_corner_normals_weighted(topology, 180.0, weighting);
                let mut expected = Mesh::from_corners(topology, &corners);
                expected.order_for_cache();
                assert_eq!(made, expected, "{at}");
            }
        }
    }

    /// A sphere's mesh written straight into its arrays is the mesh its topology gives, to the
    /// bit, with and without normals, from the fewest rings up (and a clockwise sphere, which
    /// takes the topology's path, too).
    #[test]
    fn a_sphere_built_directly_is_the_mesh_of_its_topology() {
        for (segments, rings) in [(3, 2), (4, 3), (16, 8), (37, 19), (256, 128), (300, 150)] {
            for front_face in [FrontFace::Ccw, FrontFace::Cw] {
                let shape = Shape::Sphere { radius: 1.7, segments, rings };
                let mut object = Object::shape(shape, Material::default());
                object.front_face = front_face;
                let topology = object_topology(&object).unwrap();
                let mut built = mesh_with_normals(&topology, NormalMode::Auto, 30.0);
                built.convex = topology.convex;
                let at = format!("{segments} x {rings}, {front_face:?}");
                let direct = object_mesh(&object).unwrap();
                assert_eq!(direct.positions, built.positions, "{at}: positions");
                assert_eq!(direct.normals, built.normals, "{at}: normals");
                assert_eq!(direct.indices, built.indices, "{at}: indices");
                assert!(direct.convex && built.convex && direct.groups.is_empty(), "{at}");
                let bare = direct_mesh(&object, false).unwrap_or_else(|| Mesh {
                    convex: topology.convex,
                    ..positions_only(&topology)
                });
                let plain = positions_only(&topology);
                assert_eq!(
                    (bare.positions, bare.indices, bare.normals.len(), bare.convex),
                    (plain.positions, plain.indices, 0, true),
                    "{at}: positions only"
                );
            }
        }
        let cube = Object::shape(Shape::Cube { size: 1.0 }, Material::default());
        assert!(direct_mesh(&cube, true).is_none());
    }
}
