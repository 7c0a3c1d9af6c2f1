//! What an upload reads of its meshes and does not write to the device (`Analysis`: each
//! draw's clusters, whether each mesh's normals agree, each mesh's box), and meshes checked
//! and analysed ahead of their upload (`PreparedMeshes`), without a device: on a thread of an
//! engine's own that loads its assets, or while the device starts. For a 1M-triangle mesh the
//! check and the analysis are 25-40 ms of CPU time that the upload is then left without.

use glam::DVec3;

use super::clusters::Cluster;
use crate::error::Result;
use crate::model::mesh::{FaceGroup, Mesh};

/// Each mesh's draws, in the upload's order: one per material group, or one for the whole
/// mesh where it has none.
pub(crate) fn draw_groups(mesh: &Mesh) -> std::borrow::Cow<'_, [FaceGroup]> {
    match mesh.groups.is_empty() {
        true => std::borrow::Cow::Owned(vec![FaceGroup {
            first_triangle: 0,
            triangle_count: (mesh.indices.len() / 3) as u32,
            material: None,
        }]),
        false => std::borrow::Cow::Borrowed(&mesh.groups),
    }
}

/// Everything an upload derives from its meshes alone, in its order: the clusters of each
/// draw (`draw_groups` of each mesh in turn), whether each mesh's normals agree
/// (`features::normals_agree`), and each mesh's box (None for no vertices).
pub(crate) struct Analysis {
    pub clusters: Vec<Vec<Cluster>>,
    pub normals_agree: Vec<bool>,
    pub boxes: Vec<Option<(DVec3, DVec3)>>,
}

impl Analysis {
    /// The analysis of `meshes` (checked or not: a bad index or coordinate gives a cluster
    /// that is never skipped and normals that do not agree, never a panic).
    pub(crate) fn of(meshes: &[Mesh]) -> Analysis {
        let clusters = meshes
            .iter()
            .flat_map(|mesh| {
                draw_groups(mesh)
                    .iter()
                    .map(|group| {
                        let start = 3 * group.first_triangle as usize;
                        let end = start + 3 * group.triangle_count as usize;
                        let indices = mesh.indices.get(start..end).unwrap_or_default();
                        super::clusters::build(&mesh.positions, indices)
                    })
                    .collect::<Vec<_>>()
            })
            .collect();
        let normals_agree =
            meshes.iter().map(|m| super::features::normals_agree(&m.normals, &m.indices)).collect();
        let boxes = meshes.iter().map(|m| local_box(&m.positions)).collect();
        Analysis { clusters, normals_agree, boxes }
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

/// Meshes, one per object, checked (`Mesh::validate`) and analysed for an upload ahead of it
/// and without a device; `Renderer::upload_prepared` uploads them as `upload_meshes` would
/// the same meshes by value, with the same images, leaving it only the writing of its
/// buffers. The meshes cannot change in between: they are the upload's to keep.
///
/// ```no_run
/// use vkshade::{PreparedMeshes, Renderer, RendererDesc, Scene, ShadingModel};
///
/// # fn main() -> vkshade::Result<()> {
/// let scene = Scene::load("assets/sphere_phong.toml")?;
/// // On a thread that loads assets: the meshes, checked and analysed.
/// let meshes = vkshade::model::mesh::scene_meshes(&scene)?;
/// let prepared = std::thread::spawn(move || PreparedMeshes::new(meshes));
/// // On the renderer's: the upload.
/// let renderer = Renderer::new(&RendererDesc::default())?;
/// if let Ok(prepared) = prepared.join() {
///     let uploaded = renderer.upload_prepared(&scene, prepared?, &[ShadingModel::Phong])?;
/// }
/// # Ok(())
/// # }
/// ```
pub struct PreparedMeshes {
    pub(crate) meshes: Vec<Mesh>,
    pub(crate) analysis: Analysis,
}

impl PreparedMeshes {
    /// Checks every mesh (the error names the first bad one, as an upload's would) and
    /// analyses them, on this thread and, for a dense mesh, a second one.
    pub fn new(meshes: Vec<Mesh>) -> Result<PreparedMeshes> {
        for (index, mesh) in meshes.iter().enumerate() {
            mesh.validate(index)?;
        }
        let analysis = Analysis::of(&meshes);
        Ok(PreparedMeshes { meshes, analysis })
    }

    /// The meshes, one per object, in order.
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
