//! Sampled images: a texture's mip levels copied from a staging buffer into an image in the
//! shader-read layout (one submission, waited for), and the samplers that read them, one for
//! each filter and wrap mode, made once a device.

use ash::vk;
use std::sync::Arc;

use super::buffer::{Buffer, BufferDesc};
use super::device::Device;
use super::image::{Image, ImageDesc};
use super::recorder::Recorder;
use crate::error::{Error, Result, VkResultExt};

/// How a sampler filters: the nearest texel, bilinear in level 0, trilinear across the mip
/// levels, or anisotropically with at most this many probes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SamplerFilter {
    Nearest,
    Linear,
    LinearMipmaps,
    Anisotropic(u32),
}

/// Every sampler filter, in `Samplers`' order.
const FILTERS: [SamplerFilter; 7] = [
    SamplerFilter::Nearest,
    SamplerFilter::Linear,
    SamplerFilter::LinearMipmaps,
    SamplerFilter::Anisotropic(2),
    SamplerFilter::Anisotropic(4),
    SamplerFilter::Anisotropic(8),
    SamplerFilter::Anisotropic(16),
];

/// The wrap modes, in `Samplers`' order.
pub const ADDRESS_MODES: [vk::SamplerAddressMode; 3] = [
    vk::SamplerAddressMode::REPEAT,
    vk::SamplerAddressMode::CLAMP_TO_EDGE,
    vk::SamplerAddressMode::MIRRORED_REPEAT,
];

/// A sampler for each filter and wrap mode, and for a filter that reads mip levels, one for
/// each count of levels a render asks (made when first asked: at most 5 x 3 x 15 of them,
/// within the 4000 samplers every device allows).
pub struct Samplers {
    raw: Vec<vk::Sampler>,
    /// By (filter, wrap mode, levels).
    clamped: std::sync::Mutex<std::collections::HashMap<(usize, usize, u32), vk::Sampler>>,
    device: Arc<Device>,
}

/// Every sampler's create info: `filter`, wrap mode `mode`, the level of detail clamped to
/// `max_lod` where the filter reads mip levels.
fn sampler_info(
    device: &Device,
    filter: SamplerFilter,
    mode: vk::SamplerAddressMode,
    max_lod: f32,
) -> vk::SamplerCreateInfo<'static> {
    let (texel, mip, max_lod) = match filter {
        SamplerFilter::Nearest => (vk::Filter::NEAREST, vk::SamplerMipmapMode::NEAREST, 0.0),
        SamplerFilter::Linear => (vk::Filter::LINEAR, vk::SamplerMipmapMode::NEAREST, 0.0),
        SamplerFilter::LinearMipmaps | SamplerFilter::Anisotropic(_) => {
            (vk::Filter::LINEAR, vk::SamplerMipmapMode::LINEAR, max_lod)
        }
    };
    let anisotropy = match (filter, device.max_anisotropy) {
        (SamplerFilter::Anisotropic(most), Some(limit)) => Some((most as f32).min(limit).max(1.0)),
        _ => None,
    };
    vk::SamplerCreateInfo::default()
        .mag_filter(texel)
        .min_filter(texel)
        .mipmap_mode(mip)
        .address_mode_u(mode)
        .address_mode_v(mode)
        .address_mode_w(mode)
        .anisotropy_enable(anisotropy.is_some())
        .max_anisotropy(anisotropy.unwrap_or(1.0))
        .min_lod(0.0)
        .max_lod(max_lod)
}

impl Samplers {
    /// The samplers; an anisotropic one asks at most the device's limit, and where the device
    /// has no `samplerAnisotropy` enabled (`Device::max_anisotropy`) it is trilinear.
    pub fn new(device: &Arc<Device>) -> Result<Samplers> {
        let count = FILTERS.len() * ADDRESS_MODES.len();
        let mut samplers = Samplers {
            raw: Vec::with_capacity(count),
            clamped: Default::default(),
            device: device.clone(),
        };
        for filter in FILTERS {
            for mode in ADDRESS_MODES {
                let info = sampler_info(device, filter, mode, vk::LOD_CLAMP_NONE);
                // SAFETY: a valid create info on a live device (anisotropy only where its
                // feature is enabled, within the limit).
                let sampler =
                    unsafe { device.raw.create_sampler(&info, None) }.vk("vkCreateSampler")?;
                samplers.raw.push(sampler);
            }
        }
        Ok(samplers)
    }

    /// The sampler of `filter` and wrap mode `mode` (an index into `ADDRESS_MODES`), reading
    /// at most `levels` mip levels (None: every level the image has; a filter without mip
    /// levels reads level 0 whatever it is given).
    pub fn get(
        &self,
        filter: SamplerFilter,
        mode: usize,
        levels: Option<u32>,
    ) -> Result<vk::Sampler> {
        let f = FILTERS.iter().position(|&f| f == filter).unwrap_or(0);
        let mode = mode.min(ADDRESS_MODES.len() - 1);
        let mips = matches!(filter, SamplerFilter::LinearMipmaps | SamplerFilter::Anisotropic(_));
        let Some(levels) = levels.filter(|_| mips) else {
            let raw = self.raw.get(ADDRESS_MODES.len() * f + mode).copied();
            return raw.ok_or(Error::internal("a sampler that was not made"));
        };
        let levels = levels.max(1);
        let mut clamped = self.clamped.lock().map_err(|_| Error::internal("samplers poisoned"))?;
        if let Some(&sampler) = clamped.get(&(f, mode, levels)) {
            return Ok(sampler);
        }
        let address = ADDRESS_MODES.get(mode).copied().unwrap_or_default();
        let info = sampler_info(&self.device, filter, address, (levels - 1) as f32);
        // SAFETY: as in `new`.
        let sampler =
            unsafe { self.device.raw.create_sampler(&info, None) }.vk("vkCreateSampler")?;
        clamped.insert((f, mode, levels), sampler);
        Ok(sampler)
    }
}

impl Drop for Samplers {
    fn drop(&mut self) {
        let clamped = self.clamped.get_mut().map(|c| c.values().copied().collect::<Vec<_>>());
        for &sampler in self.raw.iter().chain(clamped.iter().flatten()) {
            // SAFETY: the descriptor sets that name them are dropped first (their owners hold
            // the samplers through an Arc), and no submission is pending (every frame holds
            // what it reads until it is done).
            unsafe { self.device.raw.destroy_sampler(sampler, None) };
        }
    }
}

/// A texture on the device, in the shader-read layout.
pub struct SampledImage {
    pub image: Image,
}

impl SampledImage {
    /// An image of `levels` (each `(width, height, RGBA8 bytes)`, level 0 first, each the next
    /// mip level), `srgb`: the bytes are sRGB-encoded. Copied through a staging buffer.
    pub fn new(
        device: &Arc<Device>,
        levels: &[(u32, u32, &[u8])],
        srgb: bool,
    ) -> Result<SampledImage> {
        let Some(&(width, height, _)) = levels.first() else {
            return Err(Error::internal("a texture without levels"));
        };
        for &(w, h, bytes) in levels {
            if bytes.len() as u64 != 4 * u64::from(w) * u64::from(h) {
                return Err(Error::internal("a texture level's bytes differ from its size"));
            }
        }
        let limit = device.info.limits.max_image_dimension2_d;
        if width.max(height) > limit {
            return Err(Error::input(
                "texture",
                format!("{width} x {height} texels: this device samples at most {limit} a side"),
            ));
        }
        let total: u64 = levels.iter().map(|l| l.2.len() as u64).sum();
        let image =
            Image::new(device, &ImageDesc::texture(width, height, levels.len() as u32, srgb))?;
        let mut staging = Buffer::new(device, &BufferDesc::staging("texture staging", total))?;
        let mut regions = Vec::with_capacity(levels.len());
        let mut offset = 0u64;
        for (level, &(w, h, bytes)) in levels.iter().enumerate() {
            staging.write(offset as usize, bytes)?;
            regions.push(
                vk::BufferImageCopy::default()
                    .buffer_offset(staging.data_offset + offset)
                    .image_subresource(vk::ImageSubresourceLayers {
                        aspect_mask: vk::ImageAspectFlags::COLOR,
                        mip_level: level as u32,
                        base_array_layer: 0,
                        layer_count: 1,
                    })
                    .image_extent(vk::Extent3D { width: w, height: h, depth: 1 }),
            );
            offset += bytes.len() as u64;
        }
        let level_count = levels.len() as u32;
        device.submit_and_wait(|recorder| {
            recorder.copy_to_texture(&staging, &image, &regions, level_count);
            Ok(())
        })?;
        Ok(SampledImage { image })
    }
}

impl<'a> Recorder<'a> {
    /// Binds `set` as set number `index` of `layout`, leaving the sets below it bound.
    pub fn bind_set_at(
        &mut self,
        layout: &'a super::pipeline::PipelineLayout,
        index: u32,
        set: &'a super::descriptor::DescriptorSet,
    ) {
        // SAFETY: recording; the set and layout are borrowed for 'a.
        unsafe {
            self.device.cmd_bind_descriptor_sets(
                self.cmd,
                vk::PipelineBindPoint::GRAPHICS,
                layout.raw,
                index,
                &[set.raw],
                &[],
            )
        };
    }

    /// `regions` of `source` into every level of `image`, which is left in the shader-read
    /// layout for the fragment stage.
    fn copy_to_texture(
        &mut self,
        source: &'a Buffer,
        image: &'a Image,
        regions: &[vk::BufferImageCopy],
        levels: u32,
    ) {
        let range = vk::ImageSubresourceRange {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            base_mip_level: 0,
            level_count: levels,
            base_array_layer: 0,
            layer_count: 1,
        };
        let to_transfer = [vk::ImageMemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::NONE)
            .src_access_mask(vk::AccessFlags2::NONE)
            .dst_stage_mask(vk::PipelineStageFlags2::COPY)
            .dst_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
            .old_layout(vk::ImageLayout::UNDEFINED)
            .new_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
            .image(image.raw)
            .subresource_range(range)];
        let to_read = [vk::ImageMemoryBarrier2::default()
            .src_stage_mask(vk::PipelineStageFlags2::COPY)
            .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
            .dst_stage_mask(vk::PipelineStageFlags2::FRAGMENT_SHADER)
            .dst_access_mask(vk::AccessFlags2::SHADER_SAMPLED_READ)
            .old_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
            .new_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)
            .image(image.raw)
            .subresource_range(range)];
        // SAFETY: recording outside a pass; the buffer and the image are borrowed for 'a, and
        // every region lies within both (made from the levels' own sizes).
        unsafe {
            self.device.cmd_pipeline_barrier2(
                self.cmd,
                &vk::DependencyInfo::default().image_memory_barriers(&to_transfer),
            );
            self.device.cmd_copy_buffer_to_image(
                self.cmd,
                source.raw,
                image.raw,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                regions,
            );
            self.device.cmd_pipeline_barrier2(
                self.cmd,
                &vk::DependencyInfo::default().image_memory_barriers(&to_read),
            );
        }
    }
}
