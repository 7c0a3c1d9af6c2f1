//! Frames that change without a new upload: the lights (every parameter), each object's
//! transform, material and visibility, written into the upload's host-visible buffers and
//! push constants. An upload applies its scene through the same code (`GpuScene::apply`), so
//! an update gives exactly what uploading the changed scene would.
//!
//! What an update may not change is the geometry: the same objects, in the same order, with
//! the meshes they were uploaded with (upload again to swap a mesh). A change that alters the
//! feature key (a light added, a kind changed, an effect switched on) makes the next render
//! build or find the pipelines for the new key; more lights than the light buffer holds
//! reallocate it; a different count of shadow layers or map size reallocates the shadow maps.
//! The shadow maps are redrawn only when a shadowed light's view or an object moved, appeared
//! or disappeared.

use std::sync::Arc;

use super::features::{self, SceneFeatures};
use super::interface::{
    BINDING_FRAME, BINDING_LIGHTS, BINDING_LIGHT_BLOCK, BINDING_OBJECTS, BINDING_SHADOW_MAPS,
    BINDING_SHADOW_VIEWS, LIGHT_BYTES,
};
use super::light_lists;
use super::pipelines::Layouts;
use super::shadow_views;
use super::types::{sorted_lights, GpuFrame, GpuMaterial, GpuObject, GpuShadowView};
use super::uploaded::{GpuScene, SceneShadows, SlotState};
use crate::error::{Error, Result, Setting};
use crate::model::{Light, LightKind, Scene};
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
}

/// Bytes the light block views from each draw's offset: the scene's every direct light, at
/// least one light's worth (the block is declared with at least one), at most what a uniform
/// binding may view (pipelines read the block only when all their lights fit).
pub(crate) fn block_range(device: &Device, lights: &[Light]) -> u64 {
    let direct = lights.iter().filter(|l| l.kind != crate::model::LightKind::Ambient).count();
    (direct as u64 * LIGHT_BYTES)
        .max(LIGHT_BYTES)
        .min(device.info.limits.max_uniform_buffer_range as u64)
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
    /// Writes everything of `scene` that is not geometry into this upload (see the module).
    pub(crate) fn apply(
        &mut self,
        device: &Arc<Device>,
        layouts: &Layouts,
        scene: &Scene,
    ) -> Result<UpdateReport> {
        if scene.objects.len() != self.object_count {
            return Err(Error::invalid(
                Setting::Meshes,
                format!(
                    "{} objects for an upload of {}: an update keeps the objects (upload again to change them)",
                    scene.objects.len(),
                    self.object_count
                ),
            ));
        }
        let mut report = UpdateReport::default();
        let seen = scene.visible_objects();
        // The materials of visible objects' own groups call for effects too.
        let groups: Vec<crate::model::Material> = self
            .draws
            .iter()
            .filter(|d| scene.objects.get(d.object_index as usize).is_some_and(|o| o.visible))
            .filter_map(|d| d.group_material)
            .collect();
        let features = SceneFeatures::of_with(&seen, &groups);
        report.feature_key_changed = features != self.features;

        let (lights, counts) = sorted_lights(&scene.lights);
        let objects: Vec<GpuObject> =
            scene.objects.iter().map(|o| GpuObject::new(&o.transform)).collect();
        self.object_bytes = slice_bytes(&objects).to_vec();
        self.version += 1;
        for draw in &mut self.draws {
            let object = &scene.objects[draw.object_index as usize];
            draw.material =
                GpuMaterial::new(draw.group_material.as_ref().unwrap_or(&object.material));
            draw.visible = object.visible;
        }
        let placed: Vec<_> = scene.objects.iter().map(|o| (o.transform, o.visible)).collect();
        let moved = placed != self.placed;
        if moved {
            self.bounds = None;
        }
        self.placed = placed;
        // Each visible object's box in the world (None: hidden, or no vertex).
        let object_boxes: Vec<Option<(glam::DVec3, glam::DVec3)>> = scene
            .objects
            .iter()
            .zip(&self.local_boxes)
            .map(|(o, b)| {
                b.filter(|_| o.visible).map(|b| features::world_box(&o.transform.matrix(), b))
            })
            .collect();
        self.world_boxes = object_boxes.iter().flatten().copied().collect();
        // Each draw's own list of the lights that reach its box, where the block holds every
        // light (pipelines that read the storage buffer, or the uber pipeline, read the full
        // list at its start).
        self.block_range = block_range(device, &scene.lights);
        let fits = lights.len() as u64 * LIGHT_BYTES <= self.block_range;
        let spaces: Vec<light_lists::DrawSpace> = self
            .draws
            .iter()
            .map(|d| light_lists::DrawSpace {
                world_box: object_boxes.get(d.object_index as usize).copied().flatten(),
                material: d.material,
            })
            .collect();
        let reach = counts.point + counts.spot > 0;
        self.light_lists = if fits && reach {
            let alignment = device.info.limits.min_uniform_buffer_offset_alignment;
            light_lists::build(&lights, counts, &spaces, alignment)
        } else {
            let why = match reach {
                true => light_lists::NoCulling::TooManyLights,
                false => light_lists::NoCulling::NoLights,
            };
            light_lists::LightLists::full(&lights, counts, spaces.len(), why)
        };
        // Every list's offset, with the block's range after it, lies inside the buffer.
        let mut light_bytes = self.light_lists.bytes();
        let last = self.light_lists.lists.iter().map(|l| l.offset).max().unwrap_or(0);
        light_bytes.resize(light_bytes.len().max((last + self.block_range) as usize), 0);
        report.lights_reallocated =
            self.slots.iter().any(|slot| light_bytes.len() as u64 > slot.lights.size);
        self.light_bytes = light_bytes;
        self.lights_apart = scene
            .lights
            .iter()
            .filter(|l| matches!(l.kind, LightKind::Point | LightKind::Spot))
            .all(|l| features::apart_from(l.position, &self.world_boxes));
        // Rotations, uniform scales and mirrors keep the angles between normals; a scale
        // within 1e-6..1e6 keeps a transformed unit normal's squared length (1 / scale^2)
        // in range too.
        let keeps_angles = |s: glam::DVec3| {
            s.x.abs() == s.y.abs() && s.y.abs() == s.z.abs() && (1e-6..=1e6).contains(&s.x.abs())
        };
        self.normals_apart = scene
            .objects
            .iter()
            .zip(&self.normals_agree)
            .filter(|(o, _)| o.visible)
            .all(|(o, &agree)| agree && keeps_angles(o.transform.scale));
        let mut visible = scene.objects.iter().zip(&self.convex).filter(|(o, _)| o.visible);
        self.one_convex_object =
            matches!((visible.next(), visible.next()), (Some((_, true)), None));
        self.ambient = scene.ambient_sum();
        self.light_counts = counts;
        self.features = features;

        let shadowed = shadow_views::shadowed(&scene.lights);
        if shadowed.is_empty() {
            self.shadow_warning = None;
            report.shadow_maps_reallocated = self.shadows.take().is_some();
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
                    .zip(&self.local_positions)
                    .filter(|(o, _)| o.visible)
                    .map(|(o, p)| (&o.transform, p.as_slice()))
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
        match &mut self.shadows {
            Some(s) if s.maps.layers == layers && s.maps.size == size => {
                if s.maps.views.read()?.get(..bytes.len()) != Some(bytes) || moved {
                    s.maps.views.write(0, bytes)?;
                    self.shadows_dirty = true;
                }
            }
            _ => {
                self.shadows = None;
                let mut buffer = Buffer::new(
                    device,
                    &BufferDesc::dynamic_storage("shadow views", bytes.len() as u64),
                )?;
                buffer.write(0, bytes)?;
                let maps = ShadowMaps::new(device, size, layers, buffer)?;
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
                self.shadows = Some(SceneShadows { set, maps });
                self.shadows_dirty = true;
                report.shadow_maps_reallocated = true;
            }
        }
        report.shadows_redrawn = self.shadows_dirty;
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
            self.slots.push(SlotState { descriptors, frame, lights, objects, version: 0, block });
        }
        let version = self.version;
        let (light_bytes, object_bytes) = (&self.light_bytes, &self.object_bytes);
        let block = self.block_range;
        let slot = &mut self.slots[index];
        if slot.version != version {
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
        Ok(slot)
    }

    /// Makes the next frame redraw the shadow maps even though nothing moved (to measure what
    /// a redraw costs).
    pub fn invalidate_shadows(&mut self) {
        self.shadows_dirty = true;
    }
}
