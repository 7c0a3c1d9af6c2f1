//! Descriptor-set layouts from plain binding lists, and descriptor sets, each in a pool of its
//! own sized from its layout. The pool's drop frees its set. Which binding holds what is the
//! caller's to say (`crate::gpu::interface` names every binding once).

use ash::vk;
use std::sync::Arc;

use super::buffer::Buffer;
use super::device::Device;
use crate::error::{Error, Result, VkResultExt};

/// One binding of a set layout: its number, what it holds, and the stages that read it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BindingDesc {
    pub binding: u32,
    pub kind: vk::DescriptorType,
    pub stages: vk::ShaderStageFlags,
}

pub struct DescriptorSetLayout {
    pub raw: vk::DescriptorSetLayout,
    bindings: Vec<BindingDesc>,
    device: Arc<Device>,
}

impl DescriptorSetLayout {
    pub fn new(device: &Arc<Device>, list: &[BindingDesc]) -> Result<DescriptorSetLayout> {
        let bindings: Vec<_> = list
            .iter()
            .map(|b| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(b.binding)
                    .descriptor_type(b.kind)
                    .descriptor_count(1)
                    .stage_flags(b.stages)
            })
            .collect();
        let info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        // SAFETY: a valid create info on a live device.
        let raw = unsafe { device.raw.create_descriptor_set_layout(&info, None) }
            .vk("vkCreateDescriptorSetLayout")?;
        Ok(DescriptorSetLayout { raw, bindings: list.to_vec(), device: device.clone() })
    }

    /// The bindings it was made with.
    pub fn bindings(&self) -> &[BindingDesc] {
        &self.bindings
    }
}

impl Drop for DescriptorSetLayout {
    fn drop(&mut self) {
        // SAFETY: pipelines layouts made from it hold no reference that outlives creation.
        unsafe { self.device.raw.destroy_descriptor_set_layout(self.raw, None) };
    }
}

/// What one binding of a set is given.
#[derive(Clone, Copy)]
pub enum Resource<'a> {
    /// `range` bytes of the buffer from its start (`vk::WHOLE_SIZE`: all of it).
    Buffer { buffer: &'a Buffer, range: u64 },
    /// A view read through a sampler, in the given layout.
    SampledImage { view: vk::ImageView, sampler: vk::Sampler, layout: vk::ImageLayout },
}

pub struct DescriptorSet {
    pub raw: vk::DescriptorSet,
    pool: vk::DescriptorPool,
    device: Arc<Device>,
}

impl DescriptorSet {
    /// A set of `layout` with every binding written: `resources` gives each binding of the
    /// layout, by number, exactly once.
    pub fn new(
        device: &Arc<Device>,
        layout: &DescriptorSetLayout,
        resources: &[(u32, Resource)],
    ) -> Result<DescriptorSet> {
        let mut sizes: Vec<vk::DescriptorPoolSize> = Vec::new();
        for b in layout.bindings() {
            match sizes.iter_mut().find(|s| s.ty == b.kind) {
                Some(size) => size.descriptor_count += 1,
                None => sizes.push(vk::DescriptorPoolSize { ty: b.kind, descriptor_count: 1 }),
            }
        }
        let kinds: Vec<vk::DescriptorType> =
            resources
                .iter()
                .map(|(binding, _)| {
                    layout.bindings().iter().find(|b| b.binding == *binding).map(|b| b.kind).ok_or(
                        Error::internal(format!("binding {binding} is not in the set's layout")),
                    )
                })
                .collect::<Result<_>>()?;
        if resources.len() != layout.bindings().len() {
            return Err(Error::internal(format!(
                "{} resources for a layout of {} bindings",
                resources.len(),
                layout.bindings().len()
            )));
        }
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
                return Err(Error::vulkan("vkAllocateDescriptorSets", e));
            }
        };
        let set = DescriptorSet { raw, pool, device: device.clone() };
        let buffer_infos: Vec<[vk::DescriptorBufferInfo; 1]> = resources
            .iter()
            .map(|(_, r)| match r {
                Resource::Buffer { buffer, range } => {
                    [vk::DescriptorBufferInfo { buffer: buffer.raw, offset: 0, range: *range }]
                }
                Resource::SampledImage { .. } => [vk::DescriptorBufferInfo::default()],
            })
            .collect();
        let image_infos: Vec<[vk::DescriptorImageInfo; 1]> = resources
            .iter()
            .map(|(_, r)| match r {
                Resource::SampledImage { view, sampler, layout } => [vk::DescriptorImageInfo {
                    sampler: *sampler,
                    image_view: *view,
                    image_layout: *layout,
                }],
                Resource::Buffer { .. } => [vk::DescriptorImageInfo::default()],
            })
            .collect();
        let writes: Vec<_> = resources
            .iter()
            .zip(&kinds)
            .zip(buffer_infos.iter().zip(&image_infos))
            .map(|(((binding, resource), &kind), (buffer_info, image_info))| {
                let write = vk::WriteDescriptorSet::default()
                    .dst_set(raw)
                    .dst_binding(*binding)
                    .descriptor_type(kind);
                match resource {
                    Resource::Buffer { .. } => write.buffer_info(buffer_info),
                    Resource::SampledImage { .. } => write.image_info(image_info),
                }
            })
            .collect();
        // SAFETY: every resource is alive and has the usage its descriptor type needs.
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
