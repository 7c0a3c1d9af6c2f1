//! Frames that change without a new upload: the lights (every parameter), each object's
//! transform, material and visibility, written into the upload's host-visible buffers and
//! push constants. An upload applies its scene through the same code (`GpuScene::apply`), so
//! an update gives exactly what uploading the changed scene would.
//!
//! An upload of the scene's own meshes also takes other objects (`Renderer::update`: only
//! meshes it holds no block for are built); an upload of meshes given in code keeps its
//! objects and their meshes (upload again to swap a mesh). A change that alters the
//! feature key (a light added, a kind changed, an effect switched on) makes the next render
//! build or find the pipelines for the new key; more lights than the light buffer holds
//! reallocate it; a different count of shadow layers or map size reallocates the shadow maps.
//! The shadow maps are redrawn only when a shadowed light's view or an object moved, appeared
//! or disappeared; each frame slot has its own, drawn by its next frame, so an update of a
//! shadowed scene does not wait for the frames in flight.

use std::sync::Arc;

use super::interface::{
    BINDING_FRAME, BINDING_LIGHTS, BINDING_LIGHT_BLOCK, BINDING_OBJECTS, BINDING_SHADOW_MAPS,
    BINDING_SHADOW_VIEWS, LIGHT_BYTES,
};
use super::pipelines::Layouts;
use super::scene_state::{Geometry, Limits, SceneState};
use super::shadow_views;
use super::types::{GpuFrame, GpuShadowView};
use super::uploaded::{GpuScene, ShadowDesc, SlotShadows, SlotState};
use crate::error::{Error, Result, Setting};
use crate::model::Scene;
use crate::vulkan::buffer::{Buffer, BufferDesc};
use crate::vulkan::descriptor::{DescriptorSet, Resource};
use crate::vulkan::device::Device;
use crate::vulkan::pod::slice_bytes;
use crate::vulkan::shadow_maps::ShadowMaps;

/// What an update changed beyond the buffers' contents.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct UpdateReport {
    /// The scene's feature key changed: the next render uses other pipelines (built then if
    /// this renderer has not built them before).
    pub feature_key_changed: bool,
    /// The light buffer grew (and the descriptor set was written again).
    pub lights_reallocated: bool,
    /// The shadow maps were made anew (another count of layers or another size).
    pub shadow_maps_reallocated: bool,
    /// The next frame redraws the shadow maps.
    pub shadows_redrawn: bool,
    /// The objects' meshes differed from the upload's (objects added, removed, reordered or
    /// of another geometry): the upload took the scene's objects (`Renderer::update`).
    pub objects_changed: bool,
    /// Meshes built and uploaded for keys the upload held no mesh for (0: every object's
    /// mesh was there already, as when objects are only removed or reordered).
    pub meshes_uploaded: usize,
    /// Meshes no object uses any more, let go (freed once the frames in flight are done).
    pub meshes_released: usize,
    /// The bytes of the meshes uploaded.
    pub bytes_uploaded: u64,
}

/// Set 0: the frame uniform, the lights (storage, and `block` bytes of them as the block, from
/// each draw's dynamic offset) and the objects.
pub(crate) fn scene_set(
    device: &Arc<Device>,
    layouts: &Layouts,
    frame: &Buffer,
    lights: &Buffer,
    objects: &Buffer,
    block: u64,
) -> Result<DescriptorSet> {
    let whole = |buffer| Resource::Buffer { buffer, range: ash::vk::WHOLE_SIZE };
    DescriptorSet::new(
        device,
        &layouts.scene_set,
        &[
            (BINDING_FRAME, whole(frame)),
            (BINDING_LIGHTS, whole(lights)),
            (BINDING_OBJECTS, whole(objects)),
            (BINDING_LIGHT_BLOCK, Resource::Buffer { buffer: lights, range: block }),
        ],
    )
}

impl GpuScene {
    /// Each draw's texture maps (its group's, else its object's) where its mesh has texture
    /// coordinates, uploaded where they are new; returns which maps the visible draws have
    /// (`SceneFeatures::texture_maps`).
    fn apply_maps(&mut self, scene: &Scene) -> Result<u32> {
        self.textured = self
            .blocks
            .iter()
            .any(|b| b.uvs.is_some() || b.flat.as_ref().is_some_and(|f| f.uvs.is_some()));
        if !self.textured {
            return Ok(0);
        }
        let wanted: Vec<_> = self
            .draws
            .iter()
            .map(|d| {
                let block = self.blocks.get(d.block as usize).filter(|b| b.has_uvs)?;
                let object = scene.objects.get(d.object_index as usize)?;
                let group = block.groups.get(d.group as usize).and_then(|g| g.maps.clone());
                group.or_else(|| object.maps.clone())
            })
            .collect();
        let indices = self.textures.assign(&wanted)?;
        let mut bits = 0;
        for ((draw, maps), index) in self.draws.iter_mut().zip(&wanted).zip(indices) {
            draw.maps = match maps {
                Some(maps) => {
                    let visible =
                        scene.objects.get(draw.object_index as usize).is_some_and(|o| o.visible);
                    if visible {
                        bits |= maps.bits();
                    }
                    index
                }
                None => super::textures::NO_MAPS,
            };
        }
        Ok(bits)
    }

    /// Writes everything of `scene` that is not geometry into this upload (see the module).
    pub(crate) fn apply(&mut self, device: &Arc<Device>, scene: &Scene) -> Result<UpdateReport> {
        let geometry = Geometry {
            objects: self.object_count,
            draws: &self.draws,
            local_boxes: &self.local_boxes,
            normals_agree: &self.normals_agree,
            convex: &self.convex,
            clusters: self
                .draws
                .iter()
                .map(|d| {
                    let block = self.blocks.get(d.block as usize);
                    block.and_then(|b| b.clusters.get(d.group as usize)).map_or(&[][..], |c| c)
                })
                .collect(),
        };
        let limits = Limits {
            max_uniform_range: u64::from(device.info.limits.max_uniform_buffer_range),
            uniform_alignment: device.info.limits.min_uniform_buffer_offset_alignment,
        };
        let mut state = SceneState::derive(scene, &geometry, limits)?;
        state.features.texture_maps = self.apply_maps(scene)?;
        let mut report = UpdateReport {
            feature_key_changed: state.features != self.features,
            lights_reallocated: self
                .slots
                .iter()
                .any(|slot| state.light_bytes.len() as u64 > slot.lights.size),
            ..UpdateReport::default()
        };
        let moved = state.placements != self.placements;
        if moved {
            self.bounds = None;
        }
        self.version += 1;
        for (draw, &(material, visible)) in self.draws.iter_mut().zip(&state.draws) {
            (draw.material, draw.visible) = (material, visible);
        }
        self.features = state.features;
        self.object_bytes = state.object_bytes;
        self.placements = state.placements;
        self.world_boxes = state.world_boxes;
        self.block_range = state.block_range;
        self.light_lists = state.light_lists;
        self.light_bytes = state.light_bytes;
        self.light_counts = state.light_counts;
        self.lights_apart = state.lights_apart;
        self.normals_plain = state.normals_plain;
        self.one_convex_object = state.one_convex_object;
        self.ambient = state.ambient;

        let shadowed = shadow_views::shadowed(&scene.lights);
        if shadowed.is_empty() {
            self.shadow_warning = None;
            report.shadow_maps_reallocated = self.shadow_desc.take().is_some();
            return Ok(report);
        }
        let size = scene.output.shadow_map_size;
        let max = device.info.limits.max_image_dimension2_d;
        if size > max {
            return Err(Error::unsupported(
                Setting::ShadowMapSize,
                format!("{size} is beyond the device's largest image, {max}"),
            ));
        }
        // The scene's bounds read every vertex: only again when an object moved, appeared or
        // disappeared (a light moving every frame costs no pass over the geometry).
        let (centre, radius) = match self.bounds {
            Some(bounds) => bounds,
            None => {
                let visible: Vec<(&crate::model::Transform, &[[f32; 3]])> = scene
                    .objects
                    .iter()
                    .zip(self.object_positions())
                    .filter(|(o, _)| o.visible)
                    .map(|(o, p)| (&o.transform, p))
                    .collect();
                let bounds = shadow_views::bounds_of(&visible);
                let spheres: Vec<(glam::DVec3, f64)> = visible
                    .iter()
                    .filter_map(|&(t, p)| shadow_views::object_sphere(t, p))
                    .collect();
                self.object_spheres = spheres;
                self.bounds = Some(bounds);
                bounds
            }
        };
        let (width, height) = (scene.output.width, scene.output.height);
        self.shadow_warning = shadow_views::fit_warning(
            &shadowed,
            &self.object_spheres,
            radius,
            &scene.camera,
            width as f64 / height.max(1) as f64,
            size,
        );
        let views: Vec<GpuShadowView> = shadowed
            .iter()
            .flat_map(|l| shadow_views::views(l, centre, radius, size))
            .map(|v| GpuShadowView::new(&v, size))
            .collect();
        let bytes = slice_bytes(&views);
        let layers = views.len() as u32;
        // What the maps hold; each frame slot draws its own maps from it when its frame comes
        // (`slot`), so that an update never waits for the frames in flight.
        match &mut self.shadow_desc {
            Some(d) if d.layers == layers && d.size == size => {
                if d.views != bytes || moved {
                    d.views = bytes.to_vec();
                    d.version += 1;
                }
            }
            other => {
                let version = other.as_ref().map_or(0, |d| d.version + 1);
                *other = Some(ShadowDesc { size, layers, views: bytes.to_vec(), version });
                report.shadow_maps_reallocated = true;
            }
        }
        report.shadows_redrawn = report.shadow_maps_reallocated
            || self.slots.iter().any(|slot| self.shadow_redraw_of(slot))
            || self.slots.is_empty();
        Ok(report)
    }

    /// The state of frame slot `index`, made on first use, with the lights and objects as last
    /// applied (copied when the slot is behind; the slot's last frame must be finished).
    pub(crate) fn slot(
        &mut self,
        device: &Arc<Device>,
        layouts: &Layouts,
        index: usize,
    ) -> Result<&mut SlotState> {
        while self.slots.len() <= index {
            let objects = Buffer::new(
                device,
                &BufferDesc::dynamic_storage("objects", self.object_bytes.len() as u64),
            )?;
            let lights = Buffer::new(
                device,
                &BufferDesc::dynamic_storage_and_uniform(
                    "lights",
                    (self.light_bytes.len() as u64).max(LIGHT_BYTES),
                ),
            )?;
            let frame = Buffer::new(
                device,
                &BufferDesc::uniform("frame", std::mem::size_of::<GpuFrame>() as u64),
            )?;
            let block = self.block_range;
            let descriptors = scene_set(device, layouts, &frame, &lights, &objects, block)?;
            let shadows = None;
            let version = 0;
            self.slots.push(SlotState {
                shadows,
                descriptors,
                frame,
                lights,
                objects,
                version,
                block,
                culled: Default::default(),
            });
        }
        let version = self.version;
        let (light_bytes, object_bytes) = (&self.light_bytes, &self.object_bytes);
        let block = self.block_range;
        let slot = &mut self.slots[index];
        if slot.version != version {
            if object_bytes.len() as u64 > slot.objects.size {
                // More objects than the slot's buffer holds (an update added them).
                let objects = Buffer::new(
                    device,
                    &BufferDesc::dynamic_storage("objects", object_bytes.len() as u64),
                )?;
                slot.descriptors =
                    scene_set(device, layouts, &slot.frame, &slot.lights, &objects, slot.block)?;
                slot.objects = objects;
            }
            let capacity = (light_bytes.len() as u64).max(LIGHT_BYTES);
            if capacity > slot.lights.size {
                let lights = Buffer::new(
                    device,
                    &BufferDesc::dynamic_storage_and_uniform("lights", capacity),
                )?;
                slot.descriptors =
                    scene_set(device, layouts, &slot.frame, &lights, &slot.objects, block)?;
                slot.lights = lights;
                slot.block = block;
            } else if block != slot.block {
                slot.descriptors =
                    scene_set(device, layouts, &slot.frame, &slot.lights, &slot.objects, block)?;
                slot.block = block;
            }
            // Zeros after the lights: the block is declared with at least one.
            let mut data = light_bytes.clone();
            data.resize(slot.lights.size as usize, 0);
            slot.lights.write(0, &data)?;
            slot.objects.write(0, object_bytes)?;
            slot.version = version;
        }
        sync_shadows(device, layouts, self.shadow_desc.as_ref(), slot)?;
        Ok(slot)
    }

    /// Whether `slot`'s shadow maps are behind what the lights see (its next frame redraws
    /// them).
    pub(crate) fn shadow_redraw_of(&self, slot: &SlotState) -> bool {
        match (&self.shadow_desc, &slot.shadows) {
            (None, _) => false,
            (Some(d), Some(s)) => {
                s.drawn != Some(d.version) || (s.size, s.layers) != (d.size, d.layers)
            }
            (Some(_), None) => true,
        }
    }

    /// Whether frame slot `index`'s next frame redraws its shadow maps.
    pub(crate) fn shadow_redraw(&self, index: usize) -> bool {
        match self.slots.get(index) {
            Some(slot) => self.shadow_redraw_of(slot),
            None => self.shadow_desc.is_some(),
        }
    }

    /// Frame slot `index`'s shadow maps hold what the lights see (its frame was submitted).
    pub(crate) fn shadows_drawn(&mut self, index: usize) {
        let version = self.shadow_desc.as_ref().map(|d| d.version);
        if let Some(shadows) = self.slots.get_mut(index).and_then(|s| s.shadows.as_mut()) {
            shadows.drawn = version;
        }
    }

    /// Makes the next frame redraw the shadow maps even though nothing moved (to measure what
    /// a redraw costs); with frames in flight, each slot's next frame.
    pub fn invalidate_shadows(&mut self) {
        if let Some(d) = &mut self.shadow_desc {
            d.version += 1;
        }
    }
}

/// Gives `slot` shadow maps as `desc` describes (made anew for another size or count of
/// layers, the views written where they changed), or none. The slot's frame is finished.
fn sync_shadows(
    device: &Arc<Device>,
    layouts: &Layouts,
    desc: Option<&ShadowDesc>,
    slot: &mut SlotState,
) -> Result<()> {
    let Some(desc) = desc else {
        slot.shadows = None;
        return Ok(());
    };
    if let Some(s) = &mut slot.shadows {
        if (s.size, s.layers) == (desc.size, desc.layers) {
            if s.written != desc.version {
                s.maps.views.write(0, &desc.views)?;
                s.written = desc.version;
            }
            return Ok(());
        }
    }
    slot.shadows = None;
    let mut buffer =
        Buffer::new(device, &BufferDesc::dynamic_storage("shadow views", desc.views.len() as u64))?;
    buffer.write(0, &desc.views)?;
    let maps = ShadowMaps::new(device, desc.size, desc.layers, buffer)?;
    let set = DescriptorSet::new(
        device,
        &layouts.shadow_set,
        &[
            (
                BINDING_SHADOW_MAPS,
                Resource::SampledImage {
                    view: maps.image.view,
                    sampler: maps.sampler,
                    layout: ash::vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
                },
            ),
            (
                BINDING_SHADOW_VIEWS,
                Resource::Buffer { buffer: &maps.views, range: ash::vk::WHOLE_SIZE },
            ),
        ],
    )?;
    let (size, layers, written) = (desc.size, desc.layers, desc.version);
    slot.shadows = Some(SlotShadows { set, maps, size, layers, written, drawn: None });
    Ok(())
}
