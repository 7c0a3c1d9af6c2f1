//! The one descriptor-set layout (the bindings of shaders/include/interface.glsl) and a
//! scene's descriptor set in a pool of its own. The pool's drop frees its set.

use ash::vk;
use std::sync::Arc;

use super::buffer::Buffer;
use super::device::Device;
use crate::error::{Result, VkResultExt};

pub const BINDING_FRAME: u32 = 0;
pub const BINDING_LIGHTS: u32 = 1;
pub const BINDING_OBJECTS: u32 = 2;
/// The lights again, as a uniform block (specialized pipelines whose lights fit in one).
pub const BINDING_LIGHT_BLOCK: u32 = 3;

/// (binding, type, stages)
fn bindings() -> [(u32, vk::DescriptorType, vk::ShaderStageFlags); 4] {
    let all = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
    let storage = vk::DescriptorType::STORAGE_BUFFER;
    [
        (BINDING_FRAME, vk::DescriptorType::UNIFORM_BUFFER, all),
        (BINDING_LIGHTS, storage, all),
        (BINDING_OBJECTS, storage, all),
        (BINDING_LIGHT_BLOCK, vk::DescriptorType::UNIFORM_BUFFER, all),
    ]
}

pub struct DescriptorSetLayout {
    pub raw: vk::DescriptorSetLayout,
    device: Arc<Device>,
}

/// Set 1 of the shadowed pipelines (shaders/include/shadows.glsl): the shadow maps and the
/// lights' views, read by whichever stage lights.
pub const BINDING_SHADOW_MAPS: u32 = 0;
pub const BINDING_SHADOW_VIEWS: u32 = 1;

fn shadow_bindings() -> [(u32, vk::DescriptorType, vk::ShaderStageFlags); 2] {
    let lighting = vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT;
    [
        (BINDING_SHADOW_MAPS, vk::DescriptorType::COMBINED_IMAGE_SAMPLER, lighting),
        (BINDING_SHADOW_VIEWS, vk::DescriptorType::STORAGE_BUFFER, lighting),
    ]
}

impl DescriptorSetLayout {
    /// Set 0: the scene's buffers.
    pub fn new(device: &Arc<Device>) -> Result<DescriptorSetLayout> {
        Self::with_bindings(device, &bindings())
    }

    /// Set 1 of the shadowed pipelines.
    pub fn shadows(device: &Arc<Device>) -> Result<DescriptorSetLayout> {
        Self::with_bindings(device, &shadow_bindings())
    }

    fn with_bindings(
        device: &Arc<Device>,
        list: &[(u32, vk::DescriptorType, vk::ShaderStageFlags)],
    ) -> Result<DescriptorSetLayout> {
        let bindings: Vec<_> = list
            .iter()
            .map(|&(binding, kind, stages)| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(binding)
                    .descriptor_type(kind)
                    .descriptor_count(1)
                    .stage_flags(stages)
            })
            .collect();
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        // SAFETY: a valid create info on a live device.
        let raw = unsafe { device.raw.create_descriptor_set_layout(&info, None) }
            .vk("vkCreateDescriptorSetLayout")?;
        Ok(DescriptorSetLayout { raw, device: device.clone() })
    }
}

impl Drop for DescriptorSetLayout {
    fn drop(&mut self) {
        // SAFETY: pipelines layouts made from it hold no reference that outlives creation.
        unsafe { self.device.raw.destroy_descriptor_set_layout(self.raw, None) };
    }
}

/// The buffers a scene binds, in binding order.
pub struct SceneBindings<'a> {
    pub frame: &'a Buffer,
    pub lights: &'a Buffer,
    pub objects: &'a Buffer,
}

pub struct DescriptorSet {
    pub raw: vk::DescriptorSet,
    pool: vk::DescriptorPool,
    device: Arc<Device>,
}

impl DescriptorSet {
    pub fn new(
        device: &Arc<Device>,
        layout: &DescriptorSetLayout,
        buffers: &SceneBindings,
    ) -> Result<DescriptorSet> {
        let sizes = [
            vk::DescriptorPoolSize { ty: vk::DescriptorType::UNIFORM_BUFFER, descriptor_count: 2 },
            vk::DescriptorPoolSize { ty: vk::DescriptorType::STORAGE_BUFFER, descriptor_count: 2 },
        ];
        let info = vk::DescriptorPoolCreateInfo::default().max_sets(1).pool_sizes(&sizes);
        // SAFETY: a valid create info on a live device.
        let pool = unsafe { device.raw.create_descriptor_pool(&info, None) }
            .vk("vkCreateDescriptorPool")?;
        let layouts = [layout.raw];
        let alloc =
            vk::DescriptorSetAllocateInfo::default().descriptor_pool(pool).set_layouts(&layouts);
        // SAFETY: the pool has room for exactly this set.
        let raw = match unsafe { device.raw.allocate_descriptor_sets(&alloc) } {
            Ok(sets) => sets[0],
            Err(e) => {
                // SAFETY: the pool is unused.
                unsafe { device.raw.destroy_descriptor_pool(pool, None) };
                return Err(crate::Error::vulkan("vkAllocateDescriptorSets", e));
            }
        };
        let set = DescriptorSet { raw, pool, device: device.clone() };
        // The light block views at most what a uniform binding may (pipelines read it only
        // when all their lights fit).
        let block = buffers.lights.size.min(device.info.limits.max_uniform_buffer_range as u64);
        let order = [
            (buffers.frame, vk::WHOLE_SIZE),
            (buffers.lights, vk::WHOLE_SIZE),
            (buffers.objects, vk::WHOLE_SIZE),
            (buffers.lights, block),
        ];
        let infos: Vec<[vk::DescriptorBufferInfo; 1]> = order
            .iter()
            .map(|(b, range)| {
                [vk::DescriptorBufferInfo { buffer: b.raw, offset: 0, range: *range }]
            })
            .collect();
        let writes: Vec<_> = bindings()
            .iter()
            .zip(&infos)
            .map(|(&(binding, kind, _), info)| {
                vk::WriteDescriptorSet::default()
                    .dst_set(raw)
                    .dst_binding(binding)
                    .descriptor_type(kind)
                    .buffer_info(info)
            })
            .collect();
        // SAFETY: every buffer is alive and has the usage its descriptor type needs.
        unsafe { device.raw.update_descriptor_sets(&writes, &[]) };
        Ok(set)
    }
}

impl Drop for DescriptorSet {
    fn drop(&mut self) {
        // SAFETY: no pending GPU work uses the set; destroying the pool frees it.
        unsafe { self.device.raw.destroy_descriptor_pool(self.pool, None) };
    }
}
