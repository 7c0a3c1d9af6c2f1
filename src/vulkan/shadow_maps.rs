//! Shadow maps on the GPU: a D32 2D-array image with one layer per shadowed light, a view of
//! each layer to render into, an array view and a comparison sampler to read them with, and
//! the lights' views (plain bytes, laid out by the caller) in a storage buffer. `Drop`
//! destroys the sampler and the layer views; the image and the buffer free themselves after.

use ash::vk;
use std::sync::Arc;

use super::buffer::Buffer;
use super::device::Device;
use super::image::{subresource_layers, Image, ImageDesc, DEPTH_FORMAT};
use crate::error::{Error, Result, Setting, VkResultExt};

pub struct ShadowMaps {
    /// One 2D view per layer, the shadow pass's depth attachment.
    pub layer_views: Vec<vk::ImageView>,
    pub size: u32,
    pub layers: u32,
    /// The comparison sampler the lighting stages read the maps with.
    pub sampler: vk::Sampler,
    pub image: Image,
    /// The lights' views, as the shaders read them.
    pub views: Buffer,
    device: Arc<Device>,
}

impl ShadowMaps {
    /// `layers` maps of `size` x `size`; `views` holds the lights' views, as the shaders read
    /// them.
    pub fn new(device: &Arc<Device>, size: u32, layers: u32, views: Buffer) -> Result<ShadowMaps> {
        let limits = &device.info.limits;
        if layers > limits.max_image_array_layers {
            return Err(Error::unsupported(
                Setting::Shadows,
                format!(
                    "{layers} lights cast shadows; this device holds at most {} shadow maps",
                    limits.max_image_array_layers
                ),
            ));
        }
        let image = Image::new(device, &ImageDesc::shadow_maps(size, layers))?;
        let mut maps = ShadowMaps {
            layer_views: Vec::with_capacity(layers as usize),
            size,
            layers,
            sampler: vk::Sampler::null(),
            image,
            views,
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
            self.device.raw.destroy_sampler(self.sampler, None);
            for &view in &self.layer_views {
                self.device.raw.destroy_image_view(view, None);
            }
        }
    }
}
