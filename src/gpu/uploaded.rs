//! A scene uploaded once: vertex streams, indices, objects, lights and flat shading's colour
//! slots in device-local buffers; for each frame slot of the renderer (frames in flight), a
//! frame uniform, the lights and the objects in host-visible buffers and a descriptor set.
//! Dropping it frees them (the set's pool first); it holds the device alive.

use glam::DVec3;
use std::sync::Arc;

use super::features::{PlainVectors, SceneFeatures};
use super::pipelines::Layouts;
use super::plan::SceneFacts;
use super::prepared::{draw_groups, with_normals, Analysis, FlatArrays};
use super::types::{GpuMaterial, LightCounts};
use crate::error::{Error, Result, Setting};
use crate::model::mesh::Mesh;
use crate::model::scene::Scene;
use crate::model::ShadingModel;
use crate::vulkan::buffer::{Buffer, BufferDesc};
use crate::vulkan::descriptor::DescriptorSet;
use crate::vulkan::device::Device;
use crate::vulkan::pod::slice_bytes;
use crate::vulkan::shadow_maps::ShadowMaps;

/// One object's draw: its ranges in the shared buffers (the same in the smooth and the flat
/// index buffers: both hold the object's triangles in the same order).
#[derive(Clone, Copy, Debug)]
pub struct Draw {
    /// The object's index in the scene (and in the objects buffer).
    pub object_index: u32,
    /// Its first index in the index buffers.
    pub first_index: u32,
    /// How many indices it draws.
    pub index_count: u32,
    /// Added to each of its indices.
    pub vertex_offset: i32,
    /// Pushed with the draw.
    pub material: GpuMaterial,
    /// The material of the mesh's own group (an OBJ's `usemtl`), which the object's does not
    /// replace; None: the object's material.
    pub group_material: Option<crate::model::Material>,
    /// Hidden objects are not drawn (`Object::visible`).
    pub visible: bool,
}

/// A scene uploaded to one renderer's device: geometry in device-local buffers, lights,
/// objects and frame uniforms per frame slot, shadow maps where a light casts shadows. Made by
/// `Renderer::upload`, brought up to date by `Renderer::update`, rendered by the same renderer.
pub struct GpuScene {
    /// The renderer that uploaded it (`Renderer`'s number); only it renders or updates it.
    pub(crate) renderer: u64,
    /// The variants it was uploaded for.
    pub(crate) variants: Vec<ShadingModel>,
    /// What each object's mesh was built from, where the upload built them from the scene
    /// (`Renderer::upload`); None for meshes given in code.
    pub(crate) built_from: Option<Vec<crate::model::scene::MeshKey>>,
    /// Every object's vertices, then (for flat) the copies its provoking-vertex layout adds.
    pub(crate) positions: Buffer,
    /// None for a flat-only upload: no normal buffer is made.
    pub(crate) normals: Option<Buffer>,
    /// The triangles as built, for Gouraud and Phong (None for a flat-only upload).
    pub(crate) indices: Option<Buffer>,
    /// Flat shading's triangles, each starting with a vertex of its own (`mesh::provoking`),
    /// and for each vertex the other two corners of the triangle it starts (24 bytes a
    /// vertex): flat's vertex shader evaluates that triangle's colour. None where flat was
    /// not asked for.
    pub(crate) flat: Option<FlatBuffers>,
    /// One per frame slot of the renderer, made on the slot's first frame.
    pub(crate) slots: Vec<SlotState>,
    /// The lights and the objects' matrices as the shaders read them, as last applied; each
    /// slot copies them when its `version` is behind.
    pub(crate) light_bytes: Vec<u8>,
    pub(crate) object_bytes: Vec<u8>,
    pub(crate) version: u64,
    pub(crate) draws: Vec<Draw>,
    /// The objects uploaded (an object of several material groups has a draw for each).
    pub(crate) object_count: usize,
    pub(crate) ambient: DVec3,
    pub(crate) light_counts: LightCounts,
    /// Each draw's lights (`gpu::light_lists`), as last applied; list 0 is the full one.
    pub(crate) light_lists: super::light_lists::LightLists,
    /// The bytes the light block views from each draw's offset.
    pub(crate) block_range: u64,
    /// Triangles uploaded.
    pub triangle_count: u64,
    /// Vertices uploaded, flat's copies included.
    pub vertex_count: u64,
    /// Whether vertex normals were uploaded (not for a flat-only upload).
    pub has_normals: bool,
    /// What the scene calls for: what its pipelines are specialized to.
    pub features: SceneFeatures,
    /// Each draw's clusters (`gpu::clusters`), in the order of `draws`; empty for small draws.
    pub(crate) clusters: Vec<Vec<super::clusters::Cluster>>,
    /// Each object's mesh is `Mesh::convex`.
    pub(crate) convex: Vec<bool>,
    /// Exactly one object is visible and its mesh is convex: with back faces culled, no two
    /// drawn triangles cover each other (`DepthTest::Auto` tests no depth).
    pub(crate) one_convex_object: bool,
    /// Why flat shading cannot render this upload on this device, if it cannot.
    pub flat_unsupported: Option<String>,
    /// The shadow maps and their descriptor set, only where some light casts shadows.
    pub(crate) shadows: Option<SceneShadows>,
    /// A frame was submitted without waiting: drop waits for the device first.
    pub(crate) submitted_async: bool,
    device: Arc<Device>,
    /// Each object's vertices as built, for fitting the shadow maps after objects move; never
    /// changed: `positions` may read them in place (`Buffer::import_host`), so they are
    /// declared (and dropped) after it.
    pub(crate) local_positions: Vec<Vec<[f32; 3]>>,
    /// The meshes' normals and indices that `normals` and `indices` read in place, kept
    /// unchanged and dropped after them.
    _held_normals: Vec<Vec<[f32; 3]>>,
    _held_indices: Vec<Vec<u32>>,
    /// Flat shading's indices and corners that its buffers read in place (made by the upload).
    _held_flat_indices: Vec<Vec<u32>>,
    _held_corners: Vec<Vec<[[f32; 3]; 2]>>,
    /// The bytes of the meshes that the device reads where they are (none copied).
    imported_bytes: u64,
    /// The bytes of flat shading's arrays, made by the upload, that the device reads where
    /// they are.
    made_bytes_in_place: u64,
    /// Each object's box in object space (lowest and highest corner; None for no vertex).
    pub(crate) local_boxes: Vec<Option<(DVec3, DVec3)>>,
    /// Each visible object's box in world space as last applied.
    pub(crate) world_boxes: Vec<(DVec3, DVec3)>,
    /// Every point and spot light is apart from every visible object (`features::PlainVectors`).
    pub(crate) lights_apart: bool,
    /// Each object's corner normals agree (`features::normals_agree`).
    pub(crate) normals_agree: Vec<bool>,
    /// Every visible object's normals agree and its transform keeps angles.
    pub(crate) normals_plain: bool,
    /// Each object's transform and visibility as last applied.
    pub(crate) placements: Vec<(crate::model::Transform, bool)>,
    /// The visible objects' bounding sphere as last computed (for the shadow views).
    pub(crate) bounds: Option<(DVec3, f64)>,
    /// Each visible object's bounding sphere, computed with `bounds`.
    pub(crate) object_spheres: Vec<(DVec3, f64)>,
    /// Why the shadows may be coarser than the scene deserves (see `warnings`).
    pub(crate) shadow_warning: Option<String>,
    /// The shadow maps no longer hold what the lights see: the next frame redraws them.
    pub(crate) shadows_dirty: bool,
}

impl std::fmt::Debug for GpuScene {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.debug_struct("GpuScene")
            .field("objects", &self.object_count)
            .field("triangle_count", &self.triangle_count)
            .field("vertex_count", &self.vertex_count)
            .field("has_normals", &self.has_normals)
            .field("flat", &self.flat.is_some())
            .field("features", &self.features)
            .field("shadow_layers", &self.shadow_map_count())
            .finish_non_exhaustive()
    }
}

/// What one frame in flight reads of the scene and the host writes: the frame uniform, the
/// lights and the objects, and set 0 binding them.
pub(crate) struct SlotState {
    pub descriptors: DescriptorSet,
    pub frame: Buffer,
    pub lights: Buffer,
    pub objects: Buffer,
    pub version: u64,
    /// The bytes its set's light block views from each draw's offset.
    pub block: u64,
}

impl Drop for GpuScene {
    fn drop(&mut self) {
        if self.submitted_async {
            // Frames in flight may still read the buffers: they go only once the GPU is done.
            let _ = self.device.wait_idle();
        }
    }
}

/// A scene's shadow maps and set 1, which binds them (dropped first).
pub(crate) struct SceneShadows {
    pub set: DescriptorSet,
    pub maps: ShadowMaps,
}

/// The positions, normals, indices and flat buffers of an upload, and which of the first
/// three read the meshes' own arrays.
type SceneBuffers = (Buffer, Option<Buffer>, Option<Buffer>, Option<FlatBuffers>, Imported);

/// The bytes of each of an upload's streams that its buffer reads where the mesh holds them
/// (`Buffer::import_host`); 0: copied.
#[derive(Clone, Copy, Default)]
struct Imported {
    positions: u64,
    normals: u64,
    indices: u64,
    flat_indices: u64,
    flat_corners: u64,
}

/// A stream of at least this many bytes is read in place where it can be (below it, a copy
/// takes under a tenth of a millisecond).
const IMPORT_BYTES: usize = 1 << 20;

pub(crate) struct FlatBuffers {
    pub indices: Buffer,
    pub corners: Buffer,
}

fn too_large(what: &str) -> Error {
    Error::invalid(Setting::Scene, format!("too many {what} for 32-bit indices"))
}

impl GpuScene {
    /// What the render plan reads of this upload as it stands, for a camera at `eye`.
    pub fn facts(&self, eye: DVec3) -> SceneFacts<'_> {
        SceneFacts {
            features: self.features,
            triangles: self.triangle_count,
            one_convex_object: self.one_convex_object,
            plain_vectors: PlainVectors {
                lights: self.lights_apart,
                eye: super::features::apart_from(eye, &self.world_boxes),
                normals: self.normals_plain,
            },
            has_normals: self.has_normals,
            flat_unsupported: self.flat_unsupported.as_deref(),
            light_lists: &self.light_lists,
            shadow_passes: if self.shadows_dirty { self.shadow_map_count() } else { 0 },
        }
    }

    /// How many lights cast shadows (one shadow pass each per frame).
    pub fn shadow_map_count(&self) -> u32 {
        self.shadows.as_ref().map_or(0, |s| s.maps.layers)
    }

    /// What the user should know about this upload as it stands: today, a directional light's
    /// shadow map spread over far more than the camera sees (one far object shrinks the
    /// shadows' resolution; the map is fitted to the whole scene's bounding sphere).
    pub fn warnings(&self) -> Vec<String> {
        self.shadow_warning.iter().cloned().collect()
    }

    /// The bytes of the meshes (given by value) that the device reads in place, with no copy
    /// made: a CPU device (lavapipe) imports a dense mesh's arrays as they are
    /// (VK_EXT_external_memory_host). 0 where every stream was copied into device memory.
    pub fn host_bytes_in_place(&self) -> u64 {
        self.imported_bytes
    }

    /// The bytes of flat shading's arrays (its triangles and each vertex's other corners,
    /// made by the upload) that the device reads where the upload made them, with no copy:
    /// on a CPU device, for one dense mesh. 0 where they were copied or flat was not asked for.
    pub fn flat_bytes_in_place(&self) -> u64 {
        self.made_bytes_in_place
    }

    /// Device memory taken by shadow maps, in bytes (0 without shadowed lights).
    pub fn shadow_map_bytes(&self) -> u64 {
        self.shadows.as_ref().map_or(0, |s| s.maps.bytes())
    }

    /// The index buffer for passes that only need the geometry (the shadow pass).
    pub(crate) fn any_indices(&self) -> Option<&Buffer> {
        self.indices.as_ref().or(self.flat.as_ref().map(|f| &f.indices))
    }

    /// `flat`: also build flat shading's buffers. Vertex normals are uploaded where the meshes
    /// have them.
    pub(crate) fn new(
        device: &Arc<Device>,
        layouts: &Layouts,
        scene: &Scene,
        given: std::borrow::Cow<'_, [Mesh]>,
        mut analysed: Option<Analysis>,
        flat: bool,
    ) -> Result<GpuScene> {
        let meshes: &[Mesh] = &given;
        let with_normals = with_normals(meshes);
        // Flat shading's arrays (made ahead with the analysis, or here), then each mesh's
        // part of every buffer: the meshes' own arrays are written into the buffers in place,
        // with no array of all of them.
        let ahead_flat = analysed.as_mut().and_then(|a| a.flat.take());
        let (provoking, flat_parts) = match flat {
            true => {
                let arrays = ahead_flat.unwrap_or_else(|| FlatArrays::of(meshes));
                (arrays.layouts, arrays.parts)
            }
            false => (Vec::new(), Vec::new()),
        };
        let mut draws = Vec::with_capacity(meshes.len());
        let mut triangles: u64 = 0;
        let (mut vertex_total, mut index_total) = (0usize, 0usize);
        for (object_index, mesh) in meshes.iter().enumerate() {
            let first_index = u32::try_from(index_total).map_err(|_| too_large("indices"))?;
            let vertex_offset = i32::try_from(vertex_total).map_err(|_| too_large("vertices"))?;
            u32::try_from(mesh.indices.len()).map_err(|_| too_large("indices"))?;
            let object = &scene.objects[object_index];
            for group in draw_groups(mesh).iter() {
                let group_material = group.material;
                draws.push(Draw {
                    object_index: object_index as u32,
                    first_index: first_index + 3 * group.first_triangle,
                    index_count: 3 * group.triangle_count,
                    vertex_offset,
                    material: GpuMaterial::new(group_material.as_ref().unwrap_or(&object.material)),
                    group_material,
                    visible: object.visible,
                });
            }
            vertex_total += mesh.positions.len();
            if let Some(layout) = provoking.get(object_index) {
                vertex_total += layout.copies.len();
            }
            index_total += mesh.indices.len();
            triangles += mesh.triangle_count() as u64;
        }
        u32::try_from(vertex_total).map_err(|_| too_large("vertices"))?;
        let flat_unsupported =
            (!flat).then(|| "this scene was uploaded without flat shading's buffers".to_string());
        // What is read from the meshes and not written to the device (`Analysis`: 10-15 ms
        // for a 1M-triangle mesh): prepared meshes come with it; for the others it is made on
        // a second thread while this one fills the buffers.
        let analyse = || Analysis::of(meshes);
        let ahead = analysed.is_some();
        // Meshes given by value are the upload's to hold, as are flat shading's arrays made
        // here: a stream that is one such array is read where it is, where the device can (a
        // CPU device such as lavapipe: no copy, no fresh memory), and the array is kept with
        // the upload, unchanged (`hold`: the upload may keep it).
        let owned = matches!(given, std::borrow::Cow::Owned(_));
        let stream = |desc: BufferDesc, parts: &[&[u8]], hold: bool| -> Result<(Buffer, u64)> {
            if let ([bytes], true) = (parts, hold) {
                if bytes.len() >= IMPORT_BYTES {
                    // SAFETY: `bytes` are one array of a mesh given by value or one made here:
                    // the upload keeps it, unwritten, in a field dropped after the buffers
                    // (`GpuScene`'s order).
                    if let Some(buffer) = unsafe { Buffer::import_host(device, &desc, bytes) }? {
                        return Ok((buffer, bytes.len() as u64));
                    }
                }
            }
            Ok((Buffer::with_parts(device, &desc, parts)?, 0))
        };
        let fill = || -> Result<SceneBuffers> {
            // Each mesh's vertices, then the copies its flat layout adds.
            let mut position_parts: Vec<&[u8]> = Vec::with_capacity(2 * meshes.len());
            let mut normal_parts: Vec<&[u8]> = Vec::with_capacity(2 * meshes.len());
            for (index, mesh) in meshes.iter().enumerate() {
                position_parts.push(slice_bytes(&mesh.positions));
                normal_parts.push(slice_bytes(&mesh.normals));
                if let Some(part) = flat_parts.get(index) {
                    position_parts.push(slice_bytes(&part.copy_positions));
                    normal_parts.push(slice_bytes(&part.copy_normals));
                }
            }
            let (position_buffer, positions_imported) = stream(
                BufferDesc::vertex("positions", vertex_total as u64 * 12),
                &position_parts,
                owned,
            )?;
            let (normal_buffer, normals_imported) = if with_normals && vertex_total > 0 {
                let desc = BufferDesc::vertex("normals", vertex_total as u64 * 12);
                let (buffer, imported) = stream(desc, &normal_parts, owned)?;
                (Some(buffer), imported)
            } else {
                (None, 0)
            };
            let (index_buffer, indices_imported) = if with_normals {
                let parts: Vec<&[u8]> = meshes.iter().map(|m| slice_bytes(&m.indices)).collect();
                let desc = BufferDesc::index("indices", index_total as u64 * 4);
                let (buffer, imported) = stream(desc, &parts, owned)?;
                (Some(buffer), imported)
            } else {
                (None, 0)
            };
            let mut imported = Imported {
                positions: positions_imported,
                normals: normals_imported,
                indices: indices_imported,
                ..Imported::default()
            };
            let flat_buffers = if flat {
                let indices: Vec<&[u8]> =
                    provoking.iter().map(|l| slice_bytes(&l.indices)).collect();
                let corners: Vec<&[u8]> =
                    flat_parts.iter().map(|p| slice_bytes(&p.corners)).collect();
                let desc = BufferDesc::index("flat indices", index_total as u64 * 4);
                let (indices, flat_indices) = stream(desc, &indices, true)?;
                let desc = BufferDesc::vertex("flat corners", vertex_total as u64 * 24);
                let (corners, flat_corners) = stream(desc, &corners, true)?;
                (imported.flat_indices, imported.flat_corners) = (flat_indices, flat_corners);
                Some(FlatBuffers { indices, corners })
            } else {
                None
            };
            Ok((position_buffer, normal_buffer, index_buffer, flat_buffers, imported))
        };
        // Meshes given by value keep their positions for the shadow maps' fitting; borrowed
        // ones are copied (beside the analysis).
        let borrowed = matches!(given, std::borrow::Cow::Borrowed(_));
        let (made, filled, copied) = std::thread::scope(|scope| {
            let helper = (!ahead).then(|| std::thread::Builder::new().spawn_scoped(scope, analyse));
            let filled = fill();
            let copied: Option<Vec<Vec<[f32; 3]>>> =
                borrowed.then(|| meshes.iter().map(|m| m.positions.clone()).collect());
            let made = helper.and_then(|h| h.ok()).and_then(|h| h.join().ok());
            (made, filled, copied)
        });
        let (position_buffer, normal_buffer, index_buffer, flat_buffers, imported) = filled?;
        // Where no thread could be made (or it failed, which it cannot), here.
        let Analysis { clusters, normals_agree, boxes: local_boxes, .. } = match analysed.or(made) {
            Some(analysis) => analysis,
            None => analyse(),
        };
        // Flat's arrays that its buffers read in place stay; the rest go.
        let held_flat_indices: Vec<Vec<u32>> = match imported.flat_indices > 0 {
            true => provoking.into_iter().map(|l| l.indices).collect(),
            false => {
                drop(provoking);
                Vec::new()
            }
        };
        let held_corners: Vec<Vec<[[f32; 3]; 2]>> = match imported.flat_corners > 0 {
            true => flat_parts.into_iter().map(|p| p.corners).collect(),
            false => {
                drop(flat_parts);
                Vec::new()
            }
        };
        let convex: Vec<bool> = meshes.iter().map(|m| m.convex).collect();
        let object_count = meshes.len();
        let (mut held_normals, mut held_indices) = (Vec::new(), Vec::new());
        let local_positions = match (copied, given) {
            (Some(copied), _) => copied,
            (None, given) => given
                .into_owned()
                .into_iter()
                .map(|m| {
                    if imported.normals > 0 {
                        held_normals.push(m.normals);
                    }
                    if imported.indices > 0 {
                        held_indices.push(m.indices);
                    }
                    m.positions
                })
                .collect(),
        };
        let imported_bytes = imported.positions + imported.normals + imported.indices;
        let made_bytes_in_place = imported.flat_indices + imported.flat_corners;
        let mut uploaded = GpuScene {
            renderer: 0,
            variants: Vec::new(),
            built_from: None,
            shadows: None,
            positions: position_buffer,
            normals: normal_buffer,
            indices: index_buffer,
            flat: flat_buffers,
            slots: Vec::new(),
            light_bytes: Vec::new(),
            object_bytes: Vec::new(),
            version: 0,
            object_count,
            draws,
            ambient: DVec3::ZERO,
            light_counts: LightCounts::default(),
            light_lists: super::light_lists::LightLists::default(),
            block_range: super::interface::LIGHT_BYTES,
            triangle_count: triangles,
            vertex_count: vertex_total as u64,
            submitted_async: false,
            device: device.clone(),
            local_positions,
            _held_normals: held_normals,
            _held_indices: held_indices,
            _held_flat_indices: held_flat_indices,
            _held_corners: held_corners,
            made_bytes_in_place,
            imported_bytes,
            local_boxes,
            world_boxes: Vec::new(),
            lights_apart: false,
            normals_agree,
            normals_plain: false,
            placements: Vec::new(),
            bounds: None,
            object_spheres: Vec::new(),
            shadow_warning: None,
            shadows_dirty: true,
            has_normals: with_normals || vertex_total == 0,
            features: SceneFeatures::default(),
            convex,
            clusters,
            one_convex_object: false,
            flat_unsupported,
        };
        // The lights, objects, materials and shadow maps: the same path an update takes.
        uploaded.apply(device, layouts, scene)?;
        uploaded.slot(device, layouts, 0)?;
        Ok(uploaded)
    }
}
