//! A scene uploaded: each distinct mesh in buffers of its own (`gpu::mesh_block`), objects
//! naming their mesh's block; for each frame slot of the renderer (frames in flight), a
//! frame uniform, the lights and the objects in host-visible buffers and a descriptor set.
//! Dropping it frees them (the set's pool first); it holds the device alive.

use glam::DVec3;
use std::sync::Arc;

use super::features::{PlainVectors, SceneFeatures};
use super::mesh_block::MeshBlock;
use super::pipelines::Layouts;
use super::plan::SceneFacts;
use super::types::{GpuMaterial, LightCounts};
use crate::error::{Error, Result};
use crate::model::scene::Scene;
use crate::model::ShadingModel;
use crate::vulkan::buffer::Buffer;
use crate::vulkan::descriptor::DescriptorSet;
use crate::vulkan::device::Device;
use crate::vulkan::shadow_maps::ShadowMaps;

/// One draw of an object: a material group of its mesh's block, its range in the block's
/// index buffers (the same in the smooth and the flat ones: both hold the mesh's triangles in
/// the same order).
#[derive(Clone, Copy, Debug)]
pub struct Draw {
    /// The object's index in the scene (and in the objects buffer).
    pub object_index: u32,
    /// Its mesh's block (`GpuScene::blocks`).
    pub block: u32,
    /// The group of the block it draws (`MeshBlock::groups`, `clusters`).
    pub group: u32,
    /// Its first index in the block's index buffers.
    pub first_index: u32,
    /// How many indices it draws.
    pub index_count: u32,
    /// Pushed with the draw.
    pub material: GpuMaterial,
    /// The material of the mesh's own group (an OBJ's `usemtl`), which the object's does not
    /// replace; None: the object's material.
    pub group_material: Option<crate::model::Material>,
    /// Hidden objects are not drawn (`Object::visible`).
    pub visible: bool,
    /// Its texture maps, an index into `GpuScene::textures` (`textures::NO_MAPS`: none, or
    /// an upload without texture coordinates).
    pub maps: u32,
}

/// A scene uploaded to one renderer's device: geometry in device-local buffers, lights,
/// objects and frame uniforms per frame slot, shadow maps where a light casts shadows. Made by
/// `Renderer::upload`, brought up to date by `Renderer::update`, rendered by the same renderer.
pub struct GpuScene {
    /// The renderer that uploaded it (`Renderer`'s number); only it renders or updates it.
    pub(crate) renderer: u64,
    /// The variants it was uploaded for.
    pub(crate) variants: Vec<ShadingModel>,
    /// What each block's mesh was built from, where the upload built them from the scene
    /// (`Renderer::upload`); None for meshes given in code.
    pub(crate) block_keys: Option<Vec<crate::model::scene::MeshKey>>,
    /// One per distinct mesh (`gpu::mesh_block`); frames in flight hold those they draw.
    pub(crate) blocks: Vec<Arc<MeshBlock>>,
    /// Each object's block.
    pub(crate) object_blocks: Vec<u32>,
    /// Whether the blocks have flat shading's buffers.
    pub(crate) with_flat: bool,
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
    /// Triangles of the objects (an instance's counted again: what is drawn).
    pub triangle_count: u64,
    /// Vertices of the objects, flat's copies included (an instance's counted again).
    pub vertex_count: u64,
    /// Whether vertex normals were uploaded (not for a flat-only upload).
    pub has_normals: bool,
    /// Whether every block has vertex colour streams (some mesh has vertex colours; those
    /// without have white): the pipelines read them (`PipelineKey::vertex_colors`).
    pub vertex_colors: bool,
    /// Whether every block has texture coordinate streams (some mesh has them; those without
    /// have zeros and no maps): the pipelines sample the draws' maps (`PipelineKey::textured`).
    pub textured: bool,
    /// The draws' texture maps on the device.
    pub(crate) textures: super::textures::TextureStore,
    /// What the scene calls for: what its pipelines are specialized to.
    pub features: SceneFeatures,
    /// Each object's mesh is `Mesh::convex`.
    pub(crate) convex: Vec<bool>,
    /// Exactly one object is visible and its mesh is convex: with back faces culled, no two
    /// drawn triangles cover each other (`DepthTest::Auto` tests no depth).
    pub(crate) one_convex_object: bool,
    /// Why flat shading cannot render this upload on this device, if it cannot.
    pub flat_unsupported: Option<String>,
    /// What the shadow maps hold, only where some light casts shadows (each frame slot has
    /// its own maps, drawn from it).
    pub(crate) shadow_desc: Option<ShadowDesc>,
    /// A frame was submitted without waiting: drop waits for the device first.
    pub(crate) submitted_async: bool,
    /// Frames submitted of it: its first draws the runs of dense meshes with their draws'
    /// light lists (`Renderer::prepare_plan`).
    pub(crate) frames: u64,
    device: Arc<Device>,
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
}

impl std::fmt::Debug for GpuScene {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.debug_struct("GpuScene")
            .field("objects", &self.object_count)
            .field("triangle_count", &self.triangle_count)
            .field("vertex_count", &self.vertex_count)
            .field("has_normals", &self.has_normals)
            .field("meshes", &self.blocks.len())
            .field("flat", &self.with_flat)
            .field("features", &self.features)
            .field("shadow_layers", &self.shadow_map_count())
            .finish_non_exhaustive()
    }
}

/// What one frame in flight reads of the scene and the host writes: the frame uniform, the
/// lights and the objects, and set 0 binding them.
pub(crate) struct SlotState {
    /// The slot's shadow maps and set 1 (before the buffers: the set goes first).
    pub shadows: Option<SlotShadows>,
    pub descriptors: DescriptorSet,
    pub frame: Buffer,
    pub lights: Buffer,
    pub objects: Buffer,
    pub version: u64,
    /// The bytes its set's light block views from each draw's offset.
    pub block: u64,
    /// Its next frame's kept small triangles (`gpu::small_triangles`).
    pub culled: crate::gpu::kept::CulledIndices,
}

impl Drop for GpuScene {
    fn drop(&mut self) {
        if self.submitted_async {
            // Frames in flight may still read the buffers: they go only once the GPU is done.
            let _ = self.device.wait_idle();
        }
    }
}

/// One frame slot's shadow maps and set 1, which binds them (dropped first).
pub(crate) struct SlotShadows {
    pub set: DescriptorSet,
    pub maps: ShadowMaps,
    pub size: u32,
    pub layers: u32,
    /// The `ShadowDesc::version` its views buffer holds.
    pub written: u64,
    /// The version its maps were last drawn for (None: never).
    pub drawn: Option<u64>,
}

/// What the shadow maps hold: their size, layers and the views' bytes; `version` grows with
/// every change (a frame slot whose maps were drawn for another redraws them).
pub(crate) struct ShadowDesc {
    pub size: u32,
    pub layers: u32,
    pub views: Vec<u8>,
    pub version: u64,
}

impl GpuScene {
    /// What the render plan reads of this upload as it stands, for a camera at `eye` and the
    /// next frame of frame slot `slot` (whether it redraws its shadow maps).
    pub fn facts(&self, eye: DVec3, slot: usize) -> SceneFacts<'_> {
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
            vertex_colors: self.vertex_colors,
            textured: self.textured,
            flat_unsupported: self.flat_unsupported.as_deref(),
            light_lists: &self.light_lists,
            shadow_passes: if self.shadow_redraw(slot) { self.shadow_map_count() } else { 0 },
        }
    }

    /// How many lights cast shadows (one shadow pass each per frame).
    pub fn shadow_map_count(&self) -> u32 {
        self.shadow_desc.as_ref().map_or(0, |d| d.layers)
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

    /// The distinct meshes uploaded: objects of one mesh key share one (`Renderer::upload`);
    /// meshes given in code are one per object.
    pub fn mesh_count(&self) -> usize {
        self.blocks.len()
    }

    /// The bytes of the meshes' buffers (each shared mesh counted once).
    pub fn mesh_bytes(&self) -> u64 {
        self.blocks.iter().map(|b| b.bytes).sum()
    }

    /// Device memory taken by shadow maps, in bytes, every frame slot's (0 without shadowed
    /// lights).
    pub fn shadow_map_bytes(&self) -> u64 {
        self.slots.iter().filter_map(|s| s.shadows.as_ref()).map(|s| s.maps.bytes()).sum()
    }

    /// An upload of `blocks`, object `i` drawing block `object_blocks[i]`; `keys`: what each
    /// block was built from, where the upload built the meshes from the scene; `flat`: the
    /// blocks have flat shading's buffers.
    pub(crate) fn new(
        device: &Arc<Device>,
        layouts: &Layouts,
        scene: &Scene,
        (blocks, object_blocks): (Vec<Arc<MeshBlock>>, Vec<u32>),
        keys: Option<Vec<crate::model::scene::MeshKey>>,
        flat: bool,
    ) -> Result<GpuScene> {
        let mut uploaded = GpuScene {
            renderer: 0,
            variants: Vec::new(),
            block_keys: keys,
            blocks: Vec::new(),
            object_blocks: Vec::new(),
            with_flat: flat,
            shadow_desc: None,
            slots: Vec::new(),
            light_bytes: Vec::new(),
            object_bytes: Vec::new(),
            version: 0,
            object_count: 0,
            draws: Vec::new(),
            ambient: DVec3::ZERO,
            light_counts: LightCounts::default(),
            light_lists: super::light_lists::LightLists::default(),
            block_range: super::interface::LIGHT_BYTES,
            triangle_count: 0,
            vertex_count: 0,
            submitted_async: false,
            frames: 0,
            device: device.clone(),
            made_bytes_in_place: 0,
            imported_bytes: 0,
            local_boxes: Vec::new(),
            world_boxes: Vec::new(),
            lights_apart: false,
            normals_agree: Vec::new(),
            normals_plain: false,
            placements: Vec::new(),
            bounds: None,
            object_spheres: Vec::new(),
            shadow_warning: None,
            has_normals: true,
            vertex_colors: false,
            textured: false,
            textures: super::textures::TextureStore::new(device),
            features: SceneFeatures::default(),
            convex: Vec::new(),
            one_convex_object: false,
            flat_unsupported: None,
        };
        uploaded.set_geometry(scene, blocks, object_blocks)?;
        // The lights, objects, materials and shadow maps: the same path an update takes.
        uploaded.apply(device, scene)?;
        uploaded.slot(device, layouts, 0)?;
        Ok(uploaded)
    }

    /// Takes `blocks` as this upload's geometry, object `i` drawing `object_blocks[i]`, and
    /// derives the draws and what the frames read of the objects' meshes.
    pub(crate) fn set_geometry(
        &mut self,
        scene: &Scene,
        blocks: Vec<Arc<MeshBlock>>,
        object_blocks: Vec<u32>,
    ) -> Result<()> {
        let block_of = |object: usize| -> Result<&MeshBlock> {
            let index = object_blocks.get(object).copied().unwrap_or(u32::MAX);
            blocks
                .get(index as usize)
                .map(|b| &**b)
                .ok_or(Error::internal("an object without its mesh's block"))
        };
        let mut draws = Vec::with_capacity(object_blocks.len());
        let (mut triangles, mut vertices) = (0u64, 0u64);
        let (mut boxes, mut agree, mut convex) = (Vec::new(), Vec::new(), Vec::new());
        for (object_index, object) in scene.objects.iter().enumerate().take(object_blocks.len()) {
            let block = block_of(object_index)?;
            let index = object_blocks.get(object_index).copied().unwrap_or_default();
            for (group_index, group) in block.groups.iter().enumerate() {
                let group_material = group.material;
                draws.push(Draw {
                    object_index: object_index as u32,
                    block: index,
                    group: group_index as u32,
                    first_index: 3 * group.first_triangle,
                    index_count: 3 * group.triangle_count,
                    material: GpuMaterial::new(group_material.as_ref().unwrap_or(&object.material)),
                    group_material,
                    visible: object.visible,
                    maps: super::textures::NO_MAPS,
                });
            }
            triangles += block.triangles;
            vertices += block.vertices;
            boxes.push(block.local_box);
            agree.push(block.normals_agree);
            convex.push(block.convex);
        }
        if object_blocks.len() != scene.objects.len() {
            return Err(Error::internal("an upload's objects differ from its scene's"));
        }
        self.flat_unsupported = (!self.with_flat)
            .then(|| "this scene was uploaded without flat shading's buffers".to_string());
        self.has_normals = blocks.iter().all(|b| b.has_normals);
        self.imported_bytes = blocks.iter().map(|b| b.imported_bytes).sum();
        self.made_bytes_in_place = blocks.iter().map(|b| b.made_bytes_in_place).sum();
        (self.triangle_count, self.vertex_count) = (triangles, vertices);
        (self.local_boxes, self.normals_agree, self.convex) = (boxes, agree, convex);
        self.object_count = object_blocks.len();
        self.draws = draws;
        (self.blocks, self.object_blocks) = (blocks, object_blocks);
        // New objects: their bounds and placements are derived again by `apply`.
        self.bounds = None;
        self.placements.clear();
        Ok(())
    }

    /// Each object's vertices as built (for fitting the shadow maps).
    pub(crate) fn object_positions(&self) -> impl Iterator<Item = &[[f32; 3]]> {
        self.object_blocks
            .iter()
            .map(|&b| self.blocks.get(b as usize).map_or(&[][..], |b| &b.local_positions[..]))
    }
}
