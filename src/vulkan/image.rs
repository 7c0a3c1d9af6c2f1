//! Render targets (`ImageDesc::color_target`, `::depth_target`), each an image, its view and a
//! named allocation; `Drop` destroys the view, frees the memory, then destroys the image.

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

use super::device::Device;
use crate::error::{Error, Result, VkResultExt};

pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

#[derive(Clone, Debug)]
pub struct ImageDesc {
    pub name: String,
    pub format: vk::Format,
    pub width: u32,
    pub height: u32,
    pub samples: vk::SampleCountFlags,
    pub usage: vk::ImageUsageFlags,
    pub aspect: vk::ImageAspectFlags,
    /// Array layers; with more than one (or `array_view`) the view is a 2D array of them all.
    pub layers: u32,
    pub array_view: bool,
    /// Linear tiling in host-visible memory, so that the host reads the pixels in place
    /// (`Image::mapped_rows`); optimal tiling in device memory otherwise.
    pub host_readable: bool,
    /// Mip levels (the view has them all).
    pub levels: u32,
}

impl ImageDesc {
    /// A colour attachment; single-sampled ones are also copied to the host.
    pub fn color_target(
        format: vk::Format,
        width: u32,
        height: u32,
        samples: vk::SampleCountFlags,
    ) -> Self {
        let mut usage = vk::ImageUsageFlags::COLOR_ATTACHMENT;
        if samples == vk::SampleCountFlags::TYPE_1 {
            usage |= vk::ImageUsageFlags::TRANSFER_SRC;
        }
        let name = if samples == vk::SampleCountFlags::TYPE_1 {
            "colour target"
        } else {
            "multisampled colour target"
        };
        ImageDesc {
            name: name.into(),
            format,
            width,
            height,
            samples,
            usage,
            aspect: vk::ImageAspectFlags::COLOR,
            layers: 1,
            array_view: false,
            host_readable: false,
            levels: 1,
        }
    }

    pub fn depth_target(width: u32, height: u32, samples: vk::SampleCountFlags) -> Self {
        ImageDesc {
            name: "depth target".into(),
            format: DEPTH_FORMAT,
            width,
            height,
            samples,
            usage: vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
            aspect: vk::ImageAspectFlags::DEPTH,
            layers: 1,
            array_view: false,
            host_readable: false,
            levels: 1,
        }
    }

    /// A single-sample depth image that is read back: the depth target itself without MSAA,
    /// the target's resolve (sample 0) with it.
    pub fn readable_depth(width: u32, height: u32) -> Self {
        ImageDesc {
            name: "readable depth".into(),
            format: DEPTH_FORMAT,
            width,
            height,
            samples: vk::SampleCountFlags::TYPE_1,
            usage: vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT
                | vk::ImageUsageFlags::TRANSFER_SRC,
            aspect: vk::ImageAspectFlags::DEPTH,
            layers: 1,
            array_view: false,
            host_readable: false,
            levels: 1,
        }
    }

    /// A texture of `levels` mip levels, copied into and then sampled (UNORM, or sRGB-encoded).
    pub fn texture(width: u32, height: u32, levels: u32, srgb: bool) -> Self {
        ImageDesc {
            name: "texture".into(),
            format: if srgb { vk::Format::R8G8B8A8_SRGB } else { vk::Format::R8G8B8A8_UNORM },
            width,
            height,
            samples: vk::SampleCountFlags::TYPE_1,
            usage: vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::SAMPLED,
            aspect: vk::ImageAspectFlags::COLOR,
            layers: 1,
            array_view: false,
            host_readable: false,
            levels,
        }
    }

    /// Shadow maps: one square depth layer per shadowed light, rendered, then sampled.
    pub fn shadow_maps(size: u32, layers: u32) -> Self {
        ImageDesc {
            name: "shadow maps".into(),
            format: DEPTH_FORMAT,
            width: size,
            height: size,
            samples: vk::SampleCountFlags::TYPE_1,
            usage: vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | vk::ImageUsageFlags::SAMPLED,
            aspect: vk::ImageAspectFlags::DEPTH,
            layers,
            array_view: true,
            host_readable: false,
            levels: 1,
        }
    }
}

pub struct Image {
    pub raw: vk::Image,
    pub view: vk::ImageView,
    /// What it was made as (its size, format, samples and usage).
    pub desc: ImageDesc,
    allocation: Option<Allocation>,
    device: Arc<Device>,
}

/// The mapped memory of a host-readable image, row by row.
pub struct MappedRows<'a> {
    bytes: &'a [u8],
    pitch: usize,
    row_bytes: usize,
    rows: usize,
}

impl<'a> MappedRows<'a> {
    /// Row `y`'s `row_bytes` bytes (None past the last row).
    pub fn row(&self, y: usize) -> Option<&'a [u8]> {
        if y >= self.rows {
            return None;
        }
        self.bytes.get(y * self.pitch..y * self.pitch + self.row_bytes)
    }

    /// Every row in order, as one slice where the rows are packed (no padding between them).
    pub fn packed(&self) -> Option<&'a [u8]> {
        (self.pitch == self.row_bytes).then_some(self.bytes)
    }
}

impl Image {
    /// A host-readable image's pixels in place, `bytes_per_pixel` each: after the frame that
    /// wrote them has finished and made them visible to the host, in the GENERAL layout.
    pub fn mapped_rows(&self, bytes_per_pixel: u64) -> Result<MappedRows<'_>> {
        let not_mapped = || Error::Allocation {
            name: format!("host read of the {}", self.desc.name),
            size: 0,
            message: "image is not host readable".into(),
        };
        if !self.desc.host_readable {
            return Err(not_mapped());
        }
        let mapped =
            self.allocation.as_ref().and_then(|a| a.mapped_slice()).ok_or_else(not_mapped)?;
        let subresource = vk::ImageSubresource {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            mip_level: 0,
            array_layer: 0,
        };
        // SAFETY: a linear image of this device, colour aspect, mip 0, layer 0.
        let layout = unsafe { self.device.raw.get_image_subresource_layout(self.raw, subresource) };
        let row_bytes = self.desc.width as usize * bytes_per_pixel as usize;
        let rows = self.desc.height as usize;
        let pitch = layout.row_pitch as usize;
        let offset = layout.offset as usize;
        let end = offset + pitch * rows.saturating_sub(1) + row_bytes;
        if pitch < row_bytes || end > mapped.len() {
            return Err(Error::internal("a host-readable image's layout lies outside its memory"));
        }
        Ok(MappedRows { bytes: &mapped[offset..end], pitch, row_bytes, rows })
    }

    pub fn new(device: &Arc<Device>, desc: &ImageDesc) -> Result<Image> {
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(desc.format)
            .extent(vk::Extent3D { width: desc.width, height: desc.height, depth: 1 })
            .mip_levels(desc.levels)
            .array_layers(desc.layers)
            .samples(desc.samples)
            .tiling(if desc.host_readable {
                vk::ImageTiling::LINEAR
            } else {
                vk::ImageTiling::OPTIMAL
            })
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: sizes and sample counts were checked against the device limits by the
        // renderer before this call.
        let raw = unsafe { device.raw.create_image(&info, None) }.vk("vkCreateImage")?;
        // SAFETY: raw was just created on this device.
        let requirements = unsafe { device.raw.get_image_memory_requirements(raw) };
        let allocation = device.allocator().allocate(&AllocationCreateDesc {
            name: &desc.name,
            requirements,
            location: if desc.host_readable {
                MemoryLocation::GpuToCpu
            } else {
                MemoryLocation::GpuOnly
            },
            linear: desc.host_readable,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        });
        let allocation = match allocation {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: unused, unbound image.
                unsafe { device.raw.destroy_image(raw, None) };
                return Err(Error::Allocation {
                    name: desc.name.clone(),
                    size: requirements.size,
                    message: e.to_string(),
                });
            }
        };
        // SAFETY: memory from an allocation made for these requirements.
        if let Err(e) =
            unsafe { device.raw.bind_image_memory(raw, allocation.memory(), allocation.offset()) }
        {
            let _ = device.allocator().free(allocation);
            // SAFETY: unused image.
            unsafe { device.raw.destroy_image(raw, None) };
            return Err(Error::vulkan("vkBindImageMemory", e));
        }
        let view_type = if desc.layers > 1 || desc.array_view {
            vk::ImageViewType::TYPE_2D_ARRAY
        } else {
            vk::ImageViewType::TYPE_2D
        };
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(view_type)
            .format(desc.format)
            .subresource_range(vk::ImageSubresourceRange {
                level_count: desc.levels,
                ..subresource_layers(desc.aspect, 0, desc.layers)
            });
        // SAFETY: a bound image of this format.
        let view = match unsafe { device.raw.create_image_view(&view_info, None) } {
            Ok(v) => v,
            Err(e) => {
                let _ = device.allocator().free(allocation);
                // SAFETY: unused image.
                unsafe { device.raw.destroy_image(raw, None) };
                return Err(Error::vulkan("vkCreateImageView", e));
            }
        };
        Ok(Image {
            raw,
            view,
            desc: desc.clone(),
            allocation: Some(allocation),
            device: device.clone(),
        })
    }
}

pub fn subresource_range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    subresource_layers(aspect, 0, 1)
}

/// Mip 0 of `count` layers from `first`.
pub fn subresource_layers(
    aspect: vk::ImageAspectFlags,
    first: u32,
    count: u32,
) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        aspect_mask: aspect,
        base_mip_level: 0,
        level_count: 1,
        base_array_layer: first,
        layer_count: count,
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        // SAFETY: no pending GPU work uses the image (every submission is waited for).
        unsafe { self.device.raw.destroy_image_view(self.view, None) };
        if let Some(allocation) = self.allocation.take() {
            let _ = self.device.allocator().free(allocation);
        }
        // SAFETY: as above; the view is gone.
        unsafe { self.device.raw.destroy_image(self.raw, None) };
    }
}
