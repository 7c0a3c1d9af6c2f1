//! What an upload reads of a mesh and does not write to the device (`Analysis`: each of its
//! draws' clusters, whether its normals agree, its box), and meshes checked
//! and analysed ahead of their upload (`PreparedMeshes`), without a device: on a thread of an
//! engine's own that loads its assets, or while the device starts. For a 1M-triangle mesh the
//! check and the analysis are 25-40 ms of CPU time that the upload is then left without.

use glam::DVec3;

use super::clusters::Cluster;
use super::provoking::{provoking_layout, ProvokingLayout};
use crate::error::Result;
use crate::model::mesh::{FaceGroup, Mesh};
use crate::model::ShadingModel;

/// Whether a mesh's vertex normals are uploaded: where it has one for every vertex (the
/// renderer refuses a variant that needs them otherwise).
pub(crate) fn with_normals(mesh: &Mesh) -> bool {
    !mesh.normals.is_empty() && mesh.has_normals()
}

/// Each mesh's draws, in the upload's order: one per material group, or one for the whole
/// mesh where it has none.
pub(crate) fn draw_groups(mesh: &Mesh) -> std::borrow::Cow<'_, [FaceGroup]> {
    match mesh.groups.is_empty() {
        true => std::borrow::Cow::Owned(vec![FaceGroup {
            first_triangle: 0,
            triangle_count: (mesh.indices.len() / 3) as u32,
            material: None,
            maps: None,
        }]),
        false => std::borrow::Cow::Borrowed(&mesh.groups),
    }
}

/// What flat shading adds to one mesh's vertices: the copies its provoking-vertex layout
/// appends (positions, and normals where the upload has them), and for each vertex, own and
/// copied, the other two corners of the triangle it starts.
pub(crate) struct FlatPart {
    pub copy_positions: Vec<[f32; 3]>,
    pub copy_normals: Vec<[f32; 3]>,
    pub corners: Vec<[[f32; 3]; 2]>,
    /// Where the mesh has vertex colours: for each vertex that starts a triangle, the mean of
    /// the triangle's three (its colour at the centroid, where flat evaluates); empty without.
    pub tints: Vec<[f32; 3]>,
    /// The copies' texture coordinates (their sources'), where the mesh has them.
    pub copy_uvs: Vec<[f32; 2]>,
}

impl FlatPart {
    fn new(mesh: &Mesh, layout: &ProvokingLayout, with_normals: bool) -> FlatPart {
        let take = |from: &[[f32; 3]]| -> Vec<[f32; 3]> {
            layout
                .copies
                .iter()
                .map(|&c| from.get(c as usize).copied().unwrap_or_default())
                .collect()
        };
        let copy_positions = take(&mesh.positions);
        let copy_normals = if with_normals { take(&mesh.normals) } else { Vec::new() };
        let own = mesh.positions.len();
        let position = |v: u32| {
            let v = v as usize;
            mesh.positions.get(v).or_else(|| copy_positions.get(v.wrapping_sub(own))).copied()
        };
        let mut corners = vec![[[0.0; 3]; 2]; own + layout.copies.len()];
        for t in layout.indices.chunks_exact(3) {
            if let (Some(slot), Some(b), Some(c)) =
                (corners.get_mut(t[0] as usize), position(t[1]), position(t[2]))
            {
                *slot = [b, c];
            }
        }
        let mut tints = Vec::new();
        if mesh.has_colors() {
            // A copy's colour is its source vertex's.
            let color = |v: u32| {
                let v = layout.copies.get((v as usize).wrapping_sub(own)).copied().unwrap_or(v);
                glam::Vec3::from(mesh.colors.get(v as usize).copied().unwrap_or_default())
            };
            tints = vec![[0.0; 3]; corners.len()];
            for t in layout.indices.chunks_exact(3) {
                if let Some(slot) = tints.get_mut(t[0] as usize) {
                    *slot = ((color(t[0]) + color(t[1]) + color(t[2])) / 3.0).to_array();
                }
            }
        }
        let copy_uvs = match mesh.has_uvs() {
            true => layout
                .copies
                .iter()
                .map(|&c| mesh.uvs.get(c as usize).copied().unwrap_or_default())
                .collect(),
            false => Vec::new(),
        };
        FlatPart { copy_positions, copy_normals, corners, tints, copy_uvs }
    }
}

/// Flat shading's arrays for one mesh, from the mesh alone: its provoking-vertex layout
/// (each triangle rotated to start with a vertex of its own, or given a copy of its first)
/// and what that adds to its vertices.
pub(crate) struct FlatArrays {
    pub layout: ProvokingLayout,
    pub part: FlatPart,
}

impl FlatArrays {
    pub(crate) fn of(mesh: &Mesh) -> FlatArrays {
        let layout = provoking_layout(&mesh.indices, mesh.positions.len());
        let part = FlatPart::new(mesh, &layout, with_normals(mesh));
        FlatArrays { layout, part }
    }
}

/// Everything an upload derives from one mesh alone: the clusters of each of its draws
/// (`draw_groups`), whether its normals agree (`features::normals_agree`), its box (None for
/// no vertices), and flat shading's arrays where they were made ahead.
pub(crate) struct Analysis {
    pub clusters: Vec<Vec<Cluster>>,
    pub normals_agree: bool,
    pub local_box: Option<(DVec3, DVec3)>,
    pub flat: Option<FlatArrays>,
}

impl Analysis {
    /// The analysis of `mesh` (checked or not: a bad index or coordinate gives a cluster that
    /// is never skipped and normals that do not agree, never a panic).
    pub(crate) fn of(mesh: &Mesh) -> Analysis {
        let clusters = draw_groups(mesh)
            .iter()
            .map(|group| {
                let start = 3 * group.first_triangle as usize;
                let end = start + 3 * group.triangle_count as usize;
                let indices = mesh.indices.get(start..end).unwrap_or_default();
                super::clusters::build(&mesh.positions, &mesh.normals, indices)
            })
            .collect();
        let normals_agree = super::features::normals_agree(&mesh.normals, &mesh.indices);
        Analysis { clusters, normals_agree, local_box: local_box(&mesh.positions), flat: None }
    }
}

/// The lowest and highest corner of `positions`' box, None for none.
fn local_box(positions: &[[f32; 3]]) -> Option<(DVec3, DVec3)> {
    let first = glam::Vec3::from(*positions.first()?);
    let (lo, hi) = positions.iter().fold((first, first), |(lo, hi), p| {
        let p = glam::Vec3::from(*p);
        (lo.min(p), hi.max(p))
    });
    Some((lo.as_dvec3(), hi.as_dvec3()))
}

/// Meshes, one per object, checked (`Mesh::check`) and analysed for an upload ahead of it
/// and without a device (with flat shading's arrays where flat is among the variants);
/// `Renderer::upload_prepared` uploads them as `upload_meshes` would the same meshes by
/// value, with the same images, leaving it only the writing of its buffers. The meshes cannot
/// change in between: they are the upload's to keep.
///
/// ```no_run
/// use vkshade::{PreparedMeshes, Renderer, RendererDesc, Scene, ShadingModel};
///
/// # fn main() -> vkshade::Result<()> {
/// let scene = Scene::load("assets/sphere_phong.toml")?;
/// // On a thread that loads assets: the meshes, checked and analysed.
/// let meshes = vkshade::model::mesh::scene_meshes(&scene)?;
/// let variants = [ShadingModel::Phong];
/// let prepared = std::thread::spawn(move || PreparedMeshes::new(meshes, &variants));
/// // On the renderer's: the upload.
/// let renderer = Renderer::new(&RendererDesc::default())?;
/// if let Ok(prepared) = prepared.join() {
///     let uploaded = renderer.upload_prepared(&scene, prepared?, &variants)?;
/// }
/// # Ok(())
/// # }
/// ```
pub struct PreparedMeshes {
    pub(crate) meshes: Vec<Mesh>,
    /// One per mesh.
    pub(crate) analysis: Vec<Analysis>,
    /// Made from a scene (`of_scene`): each object's mesh and each mesh's key; None: one mesh
    /// per object, in order.
    pub(crate) shared: Option<(Vec<u32>, Vec<crate::model::scene::MeshKey>)>,
}

impl PreparedMeshes {
    /// Checks every mesh (the error names the first bad one, as an upload's would) and
    /// analyses them for an upload for `variants` (as `upload_prepared` will be given: with
    /// other variants, the upload makes or drops flat shading's arrays itself), on this thread
    /// and, for a dense mesh, a second one.
    pub fn new(meshes: Vec<Mesh>, variants: &[ShadingModel]) -> Result<PreparedMeshes> {
        Self::prepare(meshes, variants, None)
    }

    /// The meshes of `scene`'s objects for an upload for `variants`, one per distinct mesh
    /// key (`model::mesh::distinct_meshes`: instances share one), built, checked and
    /// analysed; `Renderer::upload_prepared` uploads them as `upload` uploads the scene (and
    /// its updates take any objects, as `upload`'s do). `meshes` are then the distinct ones.
    pub fn of_scene(
        scene: &crate::model::scene::Scene,
        variants: &[ShadingModel],
    ) -> Result<PreparedMeshes> {
        let normals = ShadingModel::any_needs_normals(variants);
        let (meshes, objects, keys) = crate::model::mesh::distinct_meshes(scene, normals)?;
        Self::shared(meshes, objects, keys, variants)
    }

    /// `of_scene`, from what `distinct_meshes` gave.
    pub(crate) fn shared(
        meshes: Vec<Mesh>,
        objects: Vec<u32>,
        keys: Vec<crate::model::scene::MeshKey>,
        variants: &[ShadingModel],
    ) -> Result<PreparedMeshes> {
        Self::prepare(meshes, variants, Some((objects, keys)))
    }

    fn prepare(
        meshes: Vec<Mesh>,
        variants: &[ShadingModel],
        shared: Option<(Vec<u32>, Vec<crate::model::scene::MeshKey>)>,
    ) -> Result<PreparedMeshes> {
        // A shared mesh's error names the first object that uses it.
        let mut first: Vec<usize> = (0..meshes.len()).collect();
        if let Some((objects, _)) = &shared {
            for (object, &mesh) in objects.iter().enumerate().rev() {
                if let Some(slot) = first.get_mut(mesh as usize) {
                    *slot = object;
                }
            }
        }
        let object_of = |mesh: usize| first.get(mesh).copied().unwrap_or(mesh);
        let flat = variants.iter().any(|&m| super::variant_of(m).needs_flat_buffers());
        // Flat's arrays for dense meshes on a second thread, beside the check and the rest
        // (for small ones, or where no thread can be made, after them).
        let triangles: usize = meshes.iter().map(|m| m.indices.len() / 3).sum();
        let beside = flat && triangles >= super::clusters::MIN_CLUSTERED_TRIANGLES;
        let (checked, analysis, flat_arrays) = std::thread::scope(|scope| {
            let helper = beside.then(|| {
                let all = || meshes.iter().map(FlatArrays::of).collect::<Vec<_>>();
                std::thread::Builder::new().spawn_scoped(scope, all).ok()
            });
            let checked = meshes.iter().enumerate().try_for_each(|(i, m)| m.check(object_of(i)));
            let analysis = checked.is_ok().then(|| meshes.iter().map(Analysis::of).collect());
            let arrays = match helper {
                Some(Some(handle)) => handle.join().ok(),
                _ => None,
            };
            (checked, analysis, arrays)
        });
        checked?;
        let mut analysis: Vec<Analysis> =
            analysis.unwrap_or_else(|| meshes.iter().map(Analysis::of).collect());
        if flat {
            let arrays = flat_arrays.unwrap_or_else(|| meshes.iter().map(FlatArrays::of).collect());
            for (a, arrays) in analysis.iter_mut().zip(arrays) {
                a.flat = Some(arrays);
            }
        }
        Ok(PreparedMeshes { meshes, analysis, shared })
    }

    /// The meshes, one per object in order (`new`), or one per distinct mesh (`of_scene`).
    pub fn meshes(&self) -> &[Mesh] {
        &self.meshes
    }

    /// The meshes back, without their analysis.
    pub fn into_meshes(self) -> Vec<Mesh> {
        self.meshes
    }
}

impl std::fmt::Debug for PreparedMeshes {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        let triangles: usize = self.meshes.iter().map(|m| m.indices.len() / 3).sum();
        f.debug_struct("PreparedMeshes")
            .field("meshes", &self.meshes.len())
            .field("triangles", &triangles)
            .finish()
    }
}
