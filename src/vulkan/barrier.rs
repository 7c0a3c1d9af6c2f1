//! The few pipeline barriers the frame needs, as named synchronization2 helpers.

use ash::vk;

use super::image::subresource_layers;

/// A layout transition for a whole single-mip image.
pub struct Transition {
    pub image: vk::Image,
    pub aspect: vk::ImageAspectFlags,
    pub layers: u32,
    pub old_layout: vk::ImageLayout,
    pub new_layout: vk::ImageLayout,
    pub src: (vk::PipelineStageFlags2, vk::AccessFlags2),
    pub dst: (vk::PipelineStageFlags2, vk::AccessFlags2),
}

impl Transition {
    /// Contents discarded: a target about to be cleared.
    pub fn to_color_attachment(image: vk::Image) -> Self {
        Transition {
            image,
            layers: 1,
            aspect: vk::ImageAspectFlags::COLOR,
            old_layout: vk::ImageLayout::UNDEFINED,
            new_layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
            src: (vk::PipelineStageFlags2::TOP_OF_PIPE, vk::AccessFlags2::NONE),
            dst: (
                vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
                vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
            ),
        }
    }

    pub fn to_depth_attachment(image: vk::Image) -> Self {
        let tests = vk::PipelineStageFlags2::EARLY_FRAGMENT_TESTS
            | vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS;
        Transition {
            image,
            layers: 1,
            aspect: vk::ImageAspectFlags::DEPTH,
            old_layout: vk::ImageLayout::UNDEFINED,
            new_layout: vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
            src: (vk::PipelineStageFlags2::TOP_OF_PIPE, vk::AccessFlags2::NONE),
            dst: (
                tests,
                vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE
                    | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_READ,
            ),
        }
    }

    /// After rendering (or resolving) into it, before copying it to the host.
    pub fn color_to_transfer_src(image: vk::Image) -> Self {
        Transition {
            image,
            layers: 1,
            aspect: vk::ImageAspectFlags::COLOR,
            old_layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
            new_layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            src: (
                vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
                vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
            ),
            dst: (vk::PipelineStageFlags2::COPY, vk::AccessFlags2::TRANSFER_READ),
        }
    }

    /// Every layer of the shadow maps, contents discarded, to be rendered.
    pub fn shadow_maps_to_attachment(image: vk::Image, layers: u32) -> Self {
        Transition { layers, ..Self::to_depth_attachment(image) }
    }

    /// After the shadow passes, before any lighting stage samples the maps.
    pub fn shadow_maps_to_sampled(image: vk::Image, layers: u32) -> Self {
        Transition {
            image,
            layers,
            aspect: vk::ImageAspectFlags::DEPTH,
            old_layout: vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
            new_layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            src: (
                vk::PipelineStageFlags2::EARLY_FRAGMENT_TESTS
                    | vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS,
                vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE,
            ),
            dst: (
                vk::PipelineStageFlags2::VERTEX_SHADER | vk::PipelineStageFlags2::FRAGMENT_SHADER,
                vk::AccessFlags2::SHADER_SAMPLED_READ,
            ),
        }
    }

    fn barrier(&self) -> vk::ImageMemoryBarrier2<'static> {
        vk::ImageMemoryBarrier2::default()
            .src_stage_mask(self.src.0)
            .src_access_mask(self.src.1)
            .dst_stage_mask(self.dst.0)
            .dst_access_mask(self.dst.1)
            .old_layout(self.old_layout)
            .new_layout(self.new_layout)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .image(self.image)
            .subresource_range(subresource_layers(self.aspect, 0, self.layers))
    }
}

/// # Safety
/// `cmd` is recording and every image in `transitions` is alive.
pub unsafe fn transition(device: &ash::Device, cmd: vk::CommandBuffer, transitions: &[Transition]) {
    let barriers: Vec<_> = transitions.iter().map(Transition::barrier).collect();
    let info = vk::DependencyInfo::default().image_memory_barriers(&barriers);
    // SAFETY: per the function's contract.
    unsafe { device.cmd_pipeline_barrier2(cmd, &info) };
}

/// Writes of one stage made visible to reads of another: transfer writes to the host.
///
/// # Safety
/// `cmd` is recording.
pub unsafe fn memory(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    src: (vk::PipelineStageFlags2, vk::AccessFlags2),
    dst: (vk::PipelineStageFlags2, vk::AccessFlags2),
) {
    let barriers = [vk::MemoryBarrier2::default()
        .src_stage_mask(src.0)
        .src_access_mask(src.1)
        .dst_stage_mask(dst.0)
        .dst_access_mask(dst.1)];
    let info = vk::DependencyInfo::default().memory_barriers(&barriers);
    // SAFETY: per the function's contract.
    unsafe { device.cmd_pipeline_barrier2(cmd, &info) };
}

pub const TRANSFER_WRITE: (vk::PipelineStageFlags2, vk::AccessFlags2) =
    (vk::PipelineStageFlags2::COPY, vk::AccessFlags2::TRANSFER_WRITE);
pub const HOST_READ: (vk::PipelineStageFlags2, vk::AccessFlags2) =
    (vk::PipelineStageFlags2::HOST, vk::AccessFlags2::HOST_READ);
