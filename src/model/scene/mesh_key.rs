//! What an object's mesh is built from (`MeshKey`: equal keys, equal meshes, so objects of
//! one key share one upload) and a mesh built in code as an object's geometry (`SharedMesh`).

use super::{FrontFace, Geometry, NormalMode, NormalWeighting, Shape};

/// Everything of an object that its mesh is built from (`Object::mesh_key`): two objects of
/// equal keys get equal meshes.
#[derive(Clone, Debug, PartialEq)]
pub struct MeshKey {
    pub(super) geometry: Geometry,
    pub(super) normals: NormalMode,
    pub(super) crease_angle: u64,
    pub(super) normal_weighting: NormalWeighting,
    pub(super) front_face: FrontFace,
    pub(super) mirrors: bool,
    pub(super) use_file_materials: bool,
    /// The object has maps of its own (`Object::maps`): its mesh keeps texture coordinates.
    pub(super) textured: bool,
    /// Its maps have a normal map: its mesh has tangents.
    pub(super) tangents: bool,
}

impl MeshKey {
    /// A hash of the key: equal keys have equal fingerprints (so that an upload finds the
    /// objects sharing a mesh in one pass, not by comparing every pair).
    pub(crate) fn fingerprint(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        // Equal floats have equal bits but for the zeros: -0.0 is hashed as 0.0.
        let float = |h: &mut std::collections::hash_map::DefaultHasher, x: f64| {
            (if x == 0.0 { 0.0f64 } else { x }).to_bits().hash(h)
        };
        let mut h = std::collections::hash_map::DefaultHasher::new();
        match &self.geometry {
            Geometry::Mesh(path) => (0u8, path).hash(&mut h),
            Geometry::Built(mesh) => (2u8, std::sync::Arc::as_ptr(&mesh.0) as usize).hash(&mut h),
            Geometry::Shape(shape) => {
                (1u8, shape.name()).hash(&mut h);
                match *shape {
                    Shape::Sphere { radius, segments, rings } => {
                        float(&mut h, radius);
                        (segments, rings).hash(&mut h);
                    }
                    Shape::Plane { size, subdivisions } => {
                        size.iter().for_each(|&x| float(&mut h, x));
                        subdivisions.hash(&mut h);
                    }
                    Shape::Cube { size } => float(&mut h, size),
                    Shape::Torus { major_radius, minor_radius, segments, rings } => {
                        float(&mut h, major_radius);
                        float(&mut h, minor_radius);
                        (segments, rings).hash(&mut h);
                    }
                    Shape::Cylinder { radius, height, segments, caps } => {
                        float(&mut h, radius);
                        float(&mut h, height);
                        (segments, caps).hash(&mut h);
                    }
                }
            }
        }
        (self.normals as u8, self.crease_angle, self.normal_weighting).hash(&mut h);
        (self.front_face, self.mirrors, self.use_file_materials).hash(&mut h);
        h.finish()
    }
}

/// A mesh built in code for `Geometry::Built`, checked once and unchangeable: two handles
/// are equal when they are clones of one (`Arc::ptr_eq`), so comparing scenes never compares
/// vertices; a changed mesh is a new `SharedMesh`.
#[derive(Clone)]
pub struct SharedMesh(std::sync::Arc<crate::model::mesh::indexed::Mesh>);

impl SharedMesh {
    /// The mesh, checked as `Mesh::check` checks one (whole triangles, indices that name
    /// vertices, finite positions within the scene's bound, no normals or one finite normal
    /// per vertex, groups that cover the triangles).
    pub fn new(mesh: crate::model::mesh::indexed::Mesh) -> crate::error::Result<SharedMesh> {
        mesh.check_named("a built mesh (SharedMesh::new)")?;
        Ok(SharedMesh(std::sync::Arc::new(mesh)))
    }

    /// The mesh.
    pub fn mesh(&self) -> &crate::model::mesh::indexed::Mesh {
        &self.0
    }
}

impl PartialEq for SharedMesh {
    fn eq(&self, other: &SharedMesh) -> bool {
        std::sync::Arc::ptr_eq(&self.0, &other.0)
    }
}

impl std::fmt::Debug for SharedMesh {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.debug_struct("SharedMesh")
            .field("vertices", &self.0.positions.len())
            .field("triangles", &self.0.triangle_count())
            .finish()
    }
}

/// Mesh keys found by value in one step: a hash of each key (`fingerprint`), then the keys of
/// that hash compared, so that grouping objects by mesh never compares every pair. Each key
/// gets the index it was pushed at.
#[derive(Default)]
pub(crate) struct KeyIndex {
    keys: Vec<MeshKey>,
    by_print: std::collections::HashMap<u64, Vec<u32>>,
}

impl KeyIndex {
    /// The index of `keys`, each at its position.
    pub(crate) fn of(keys: Vec<MeshKey>) -> KeyIndex {
        let mut index = KeyIndex::default();
        for key in keys {
            index.push(key);
        }
        index
    }

    /// Where a key equal to `key` was pushed.
    pub(crate) fn find(&self, key: &MeshKey) -> Option<u32> {
        let same = self.by_print.get(&key.fingerprint())?;
        same.iter().copied().find(|&i| self.keys.get(i as usize) == Some(key))
    }

    /// Adds `key` (whether or not an equal one is there) and returns its index.
    pub(crate) fn push(&mut self, key: MeshKey) -> u32 {
        let index = self.keys.len() as u32;
        self.by_print.entry(key.fingerprint()).or_default().push(index);
        self.keys.push(key);
        index
    }

    /// The keys, in the order pushed.
    pub(crate) fn into_keys(self) -> Vec<MeshKey> {
        self.keys
    }
}
