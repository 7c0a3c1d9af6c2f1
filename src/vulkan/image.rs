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
        }
    }
}

pub struct Image {
    pub raw: vk::Image,
    pub view: vk::ImageView,
    /// What it was made as (its size, format, samples and usage).
    #[allow(dead_code, reason = "kept for debugging and future readers of a target")]
    pub desc: ImageDesc,
    allocation: Option<Allocation>,
    device: Arc<Device>,
}

impl Image {
    pub fn new(device: &Arc<Device>, desc: &ImageDesc) -> Result<Image> {
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(desc.format)
            .extent(vk::Extent3D { width: desc.width, height: desc.height, depth: 1 })
            .mip_levels(1)
            .array_layers(desc.layers)
            .samples(desc.samples)
            .tiling(vk::ImageTiling::OPTIMAL)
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
            location: MemoryLocation::GpuOnly,
            linear: false,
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
            .subresource_range(subresource_layers(desc.aspect, 0, desc.layers));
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
