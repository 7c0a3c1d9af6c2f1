//! Shadow maps on the GPU: a D32 2D-array image with one layer per shadowed light, a view of
//! each layer to render into, an array view and a comparison sampler to read them with, the
//! lights' views in a storage buffer, and descriptor set 1 binding both. Only a scene with a
//! shadowed light has one. `Drop` frees the set's pool and the layer views; the image, the
//! sampler and the buffer free themselves after.

use ash::vk;
use std::sync::Arc;

use super::buffer::{Buffer, BufferDesc};
use super::descriptor::{DescriptorSetLayout, BINDING_SHADOW_MAPS, BINDING_SHADOW_VIEWS};
use super::device::Device;
use super::image::{subresource_layers, Image, ImageDesc, DEPTH_FORMAT};
use crate::error::{Error, Result, VkResultExt};
use crate::gpu_types::{slice_bytes, GpuShadowView};

pub struct ShadowMaps {
    pub set: vk::DescriptorSet,
    /// One 2D view per layer, the shadow pass's depth attachment.
    pub layer_views: Vec<vk::ImageView>,
    pub size: u32,
    pub layers: u32,
    pool: vk::DescriptorPool,
    sampler: vk::Sampler,
    pub image: Image,
    _views: Buffer,
    device: Arc<Device>,
}

impl ShadowMaps {
    pub fn new(
        device: &Arc<Device>,
        set_layout: &DescriptorSetLayout,
        size: u32,
        views: &[GpuShadowView],
    ) -> Result<ShadowMaps> {
        let layers = views.len() as u32;
        let limits = &device.info.limits;
        if layers > limits.max_image_array_layers {
            return Err(Error::setting(
                "shadows",
                format!(
                    "{layers} lights cast shadows; this device holds at most {} shadow maps",
                    limits.max_image_array_layers
                ),
            ));
        }
        let image = Image::new(device, &ImageDesc::shadow_maps(size, layers))?;
        let views_buffer = Buffer::with_data(
            device,
            &BufferDesc::storage("shadow views", std::mem::size_of_val(views) as u64),
            slice_bytes(views),
        )?;
        let mut maps = ShadowMaps {
            set: vk::DescriptorSet::null(),
            layer_views: Vec::with_capacity(views.len()),
            size,
            layers,
            pool: vk::DescriptorPool::null(),
            sampler: vk::Sampler::null(),
            image,
            _views: views_buffer,
            device: device.clone(),
        };
        // From here `maps` owns what is made, and its Drop frees it on an error.
        for layer in 0..layers {
            let info = vk::ImageViewCreateInfo::default()
                .image(maps.image.raw)
                .view_type(vk::ImageViewType::TYPE_2D)
                .format(DEPTH_FORMAT)
                .subresource_range(subresource_layers(vk::ImageAspectFlags::DEPTH, layer, 1));
            // SAFETY: a layer of a live image of this format.
            let view =
                unsafe { device.raw.create_image_view(&info, None) }.vk("vkCreateImageView")?;
            maps.layer_views.push(view);
        }
        // Bilinear comparison where the device filters D32 (each of the 3 x 3 taps is then a
        // 2 x 2 filter), nearest otherwise. Outside the map everything is lit.
        // SAFETY: a query on the device's physical device.
        let features = unsafe {
            device.instance.raw.get_physical_device_format_properties(device.physical, DEPTH_FORMAT)
        };
        let filter = if features
            .optimal_tiling_features
            .contains(vk::FormatFeatureFlags::SAMPLED_IMAGE_FILTER_LINEAR)
        {
            vk::Filter::LINEAR
        } else {
            vk::Filter::NEAREST
        };
        let sampler_info = vk::SamplerCreateInfo::default()
            .mag_filter(filter)
            .min_filter(filter)
            .mipmap_mode(vk::SamplerMipmapMode::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_BORDER)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_BORDER)
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .border_color(vk::BorderColor::FLOAT_OPAQUE_WHITE)
            .compare_enable(true)
            .compare_op(vk::CompareOp::LESS_OR_EQUAL)
            .min_lod(0.0)
            .max_lod(0.0);
        // SAFETY: a valid create info on a live device.
        maps.sampler =
            unsafe { device.raw.create_sampler(&sampler_info, None) }.vk("vkCreateSampler")?;
        let sizes = [
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
                descriptor_count: 1,
            },
            vk::DescriptorPoolSize { ty: vk::DescriptorType::STORAGE_BUFFER, descriptor_count: 1 },
        ];
        let info = vk::DescriptorPoolCreateInfo::default().max_sets(1).pool_sizes(&sizes);
        // SAFETY: a valid create info on a live device.
        maps.pool = unsafe { device.raw.create_descriptor_pool(&info, None) }
            .vk("vkCreateDescriptorPool")?;
        let set_layouts = [set_layout.raw];
        let alloc = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(maps.pool)
            .set_layouts(&set_layouts);
        // SAFETY: the pool has room for exactly this set.
        maps.set = unsafe { device.raw.allocate_descriptor_sets(&alloc) }
            .vk("vkAllocateDescriptorSets")?[0];
        let image_info = [vk::DescriptorImageInfo {
            sampler: maps.sampler,
            image_view: maps.image.view,
            image_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
        }];
        let buffer_info = [vk::DescriptorBufferInfo {
            buffer: maps._views.raw,
            offset: 0,
            range: vk::WHOLE_SIZE,
        }];
        let writes = [
            vk::WriteDescriptorSet::default()
                .dst_set(maps.set)
                .dst_binding(BINDING_SHADOW_MAPS)
                .descriptor_type(vk::DescriptorType::COMBINED_IMAGE_SAMPLER)
                .image_info(&image_info),
            vk::WriteDescriptorSet::default()
                .dst_set(maps.set)
                .dst_binding(BINDING_SHADOW_VIEWS)
                .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                .buffer_info(&buffer_info),
        ];
        // SAFETY: the view, sampler and buffer are alive and of the right kinds.
        unsafe { device.raw.update_descriptor_sets(&writes, &[]) };
        Ok(maps)
    }

    /// Device memory the maps take, in bytes (the depth layers).
    pub fn bytes(&self) -> u64 {
        self.size as u64 * self.size as u64 * 4 * self.layers as u64
    }
}

impl Drop for ShadowMaps {
    fn drop(&mut self) {
        // SAFETY: no pending GPU work uses them (every submission is waited for); null
        // handles (a failed construction) are ignored by the destroy calls.
        unsafe {
            self.device.raw.destroy_descriptor_pool(self.pool, None);
            self.device.raw.destroy_sampler(self.sampler, None);
            for &view in &self.layer_views {
                self.device.raw.destroy_image_view(view, None);
            }
        }
    }
}
