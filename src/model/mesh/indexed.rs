//! The indexed mesh that is uploaded (`Mesh`) and its material groups, with what reads only
//! the mesh itself: counts and the check of a mesh built in code. Kept apart from the building
//! of meshes from objects (the module above), which reads the scene.

use crate::model::scene::material::Material;
use crate::model::scene::rules;

/// The indexed mesh that is uploaded: what the GPU draws and the CPU reference rasterises.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions, object space.
    pub positions: Vec<[f32; 3]>,
    /// One unit normal per vertex, or none (flat shading needs none).
    pub normals: Vec<[f32; 3]>,
    /// One linear RGB colour per vertex multiplying the material's k_a and k_d (an OBJ's
    /// `v x y z r g b`), or none: the material as it is.
    pub colors: Vec<[f32; 3]>,
    /// One texture coordinate per vertex (an OBJ's `vt`: u across, v = 0 at the bottom of the
    /// image), or none: where the mesh has none, its maps are not sampled.
    pub uvs: Vec<[f32; 2]>,
    /// One tangent per vertex (xyz, with its bitangent's handedness as w: b = w n x t), or
    /// none; what a normal map is read in (`Mesh::generate_tangents`, MikkTSpace).
    pub tangents: Vec<[f32; 4]>,
    /// Counter-clockwise triangles, three indices each.
    pub indices: Vec<u32>,
    /// Runs of triangles with a material of their own (an OBJ's `usemtl` groups, in order of
    /// the materials' first use); empty: every triangle takes the object's material.
    pub groups: Vec<FaceGroup>,
    /// What reading the mesh found worth saying (an MTL `illum` rendered as another).
    pub warnings: Vec<String>,
    /// As `Topology::convex`: no two front faces can cover each other, so one such mesh
    /// alone in a pass needs no depth test (`RenderOptions::depth_test`). False unless the
    /// mesh was built from a convex shape; a mesh changed after that must clear it.
    pub convex: bool,
}

/// A run of a mesh's triangles that share a material.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceGroup {
    /// Its first triangle.
    pub first_triangle: u32,
    /// How many triangles.
    pub triangle_count: u32,
    /// Its material; None: the object's.
    pub material: Option<Material>,
    /// Its material's texture maps (an MTL's `map_Kd`...); None: the object's, if any.
    pub maps: Option<std::sync::Arc<crate::model::texture::MaterialMaps>>,
}

impl Mesh {
    /// The material of triangle `t`: its group's, else `object`'s.
    pub fn material_of<'a>(&'a self, t: usize, object: &'a Material) -> &'a Material {
        self.groups
            .iter()
            .find(|g| {
                (g.first_triangle as usize..(g.first_triangle + g.triangle_count) as usize)
                    .contains(&t)
            })
            .and_then(|g| g.material.as_ref())
            .unwrap_or(object)
    }
}

impl Mesh {
    /// Whole triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }

    /// Whether it has a normal for every vertex (an empty mesh has).
    pub fn has_normals(&self) -> bool {
        self.normals.len() == self.positions.len()
    }

    /// Whether it has vertex colours (then one for every vertex, once checked).
    pub fn has_colors(&self) -> bool {
        !self.colors.is_empty()
    }

    /// Whether it has texture coordinates (then one for every vertex, once checked).
    pub fn has_uvs(&self) -> bool {
        !self.uvs.is_empty()
    }

    /// Whether it has tangents (then one for every vertex, once checked).
    pub fn has_tangents(&self) -> bool {
        !self.tangents.is_empty()
    }

    /// Checks a mesh built in code (an OBJ's is checked as it is read): whole triangles,
    /// indices that name vertices, finite positions within the scene's bound, and either no
    /// normals or one finite normal per vertex. `object` names it in the error.
    pub fn check(&self, object: usize) -> crate::error::Result<()> {
        self.check_named(&format!("object[{object}] mesh"))
    }

    /// `check`, the error naming the mesh `name`.
    pub(crate) fn check_named(&self, name: &str) -> crate::error::Result<()> {
        let fail =
            |message: String| crate::error::Error::input("scene", format!("{name}: {message}"));
        let triangles = (self.indices.len() / 3) as u64;
        let mut next = 0u64;
        for (g, group) in self.groups.iter().enumerate() {
            let end = group.first_triangle as u64 + group.triangle_count as u64;
            if group.first_triangle as u64 != next || end > triangles {
                return Err(fail(format!(
                    "group {g} covers triangles {}..{end}: the groups must follow each other from 0 within the {triangles} triangles",
                    group.first_triangle
                )));
            }
            next = end;
            if let Some(m) = &group.material {
                let colours = [m.ambient, m.diffuse, m.specular, m.emission];
                let values = colours
                    .iter()
                    .flat_map(|c| c.to_array())
                    .chain([m.shininess, m.blinn_exponent()]);
                let bound = rules::MAX_MAGNITUDE;
                if let Some(v) =
                    values.into_iter().find(|v| !(v.is_finite() && (0.0..=bound).contains(v)))
                {
                    return Err(fail(format!(
                        "group {g}'s material holds {v}: coefficients are finite and at least 0"
                    )));
                }
            }
        }
        if !self.groups.is_empty() && next != triangles {
            return Err(fail(format!(
                "the groups cover {next} of the {triangles} triangles; they must cover all"
            )));
        }
        if self.indices.len() % 3 != 0 {
            return Err(fail(format!("{} indices are not whole triangles", self.indices.len())));
        }
        // Each check is first a reduction over the whole array (vectorised: a 1M-triangle mesh
        // in a few milliseconds), then, where it fails, the search for the first culprit.
        let in_range = match self.indices.iter().copied().max() {
            Some(max) => (max as usize) < self.positions.len(),
            None => true,
        };
        if let Some((at, &index)) = (!in_range)
            .then(|| {
                self.indices.iter().enumerate().find(|(_, &i)| i as usize >= self.positions.len())
            })
            .flatten()
        {
            return Err(fail(format!(
                "index {at} is {index}, but there are {} vertices",
                self.positions.len()
            )));
        }
        let bound = rules::MAX_MAGNITUDE as f32;
        // NaN compares false: not within the bound.
        let within = |values: &[[f32; 3]], bound: f32| {
            values.as_flattened().iter().fold(true, |all, c| all & (c.abs() <= bound))
        };
        if let Some(at) = (!within(&self.positions, bound))
            .then(|| {
                self.positions
                    .iter()
                    .position(|p| p.iter().any(|c| !c.is_finite() || c.abs() > bound))
            })
            .flatten()
        {
            return Err(fail(format!(
                "vertex {at} is {:?}: expected finite numbers within +-1e18",
                self.positions[at]
            )));
        }
        if !self.normals.is_empty() && !self.has_normals() {
            return Err(fail(format!(
                "{} normals for {} vertices: give one per vertex or none",
                self.normals.len(),
                self.positions.len()
            )));
        }
        if let Some(at) = (!within(&self.normals, f32::MAX))
            .then(|| self.normals.iter().position(|n| n.iter().any(|c| !c.is_finite())))
            .flatten()
        {
            return Err(fail(format!(
                "normal {at} is {:?}: expected finite numbers",
                self.normals[at]
            )));
        }
        if self.has_colors() && self.colors.len() != self.positions.len() {
            return Err(fail(format!(
                "{} colours for {} vertices: give one per vertex or none",
                self.colors.len(),
                self.positions.len()
            )));
        }
        // As a material's coefficients: finite and at least 0 (NaN fails `>=`).
        let coefficient = |c: f32| c >= 0.0 && c <= bound;
        if let Some(at) =
            (!self.colors.as_flattened().iter().fold(true, |all, &c| all & coefficient(c)))
                .then(|| self.colors.iter().position(|c| !c.iter().all(|&v| coefficient(v))))
                .flatten()
        {
            return Err(fail(format!(
                "colour {at} is {:?}: expected finite numbers of at least 0",
                self.colors[at]
            )));
        }
        if self.has_uvs() && self.uvs.len() != self.positions.len() {
            return Err(fail(format!(
                "{} texture coordinates for {} vertices: give one per vertex or none",
                self.uvs.len(),
                self.positions.len()
            )));
        }
        if let Some(at) = self.uvs.iter().position(|c| !c.iter().all(|v| v.abs() <= bound)) {
            return Err(fail(format!(
                "texture coordinate {at} is {:?}: expected finite numbers within +-1e18",
                self.uvs[at]
            )));
        }
        if self.has_tangents() && self.tangents.len() != self.positions.len() {
            return Err(fail(format!(
                "{} tangents for {} vertices: give one per vertex or none",
                self.tangents.len(),
                self.positions.len()
            )));
        }
        if let Some(at) = self.tangents.iter().position(|c| !c.iter().all(|v| v.abs() <= 2.0)) {
            return Err(fail(format!(
                "tangent {at} is {:?}: expected a unit direction and a handedness of +-1",
                self.tangents[at]
            )));
        }
        Ok(())
    }
}
