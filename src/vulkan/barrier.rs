//! The few pipeline barriers the frame needs, as named synchronization2 helpers. They are
//! recorded through `command::Recorder::transition` and `::memory_barrier`.

use ash::vk;
use std::marker::PhantomData;

use super::image::{subresource_layers, Image};

/// A layout transition for a whole single-mip image, borrowed for `'a`.
pub struct Transition<'a> {
    image: vk::Image,
    pub aspect: vk::ImageAspectFlags,
    pub layers: u32,
    pub old_layout: vk::ImageLayout,
    pub new_layout: vk::ImageLayout,
    pub src: (vk::PipelineStageFlags2, vk::AccessFlags2),
    pub dst: (vk::PipelineStageFlags2, vk::AccessFlags2),
    _image: PhantomData<&'a Image>,
}

impl<'a> Transition<'a> {
    /// Contents discarded: a target about to be cleared.
    pub fn to_color_attachment(image: &'a Image) -> Self {
        Transition {
            image: image.raw,
            layers: 1,
            aspect: vk::ImageAspectFlags::COLOR,
            old_layout: vk::ImageLayout::UNDEFINED,
            new_layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
            src: (vk::PipelineStageFlags2::TOP_OF_PIPE, vk::AccessFlags2::NONE),
            dst: (
                vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
                vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
            ),
            _image: PhantomData,
        }
    }

    pub fn to_depth_attachment(image: &'a Image) -> Self {
        let tests = vk::PipelineStageFlags2::EARLY_FRAGMENT_TESTS
            | vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS;
        Transition {
            image: image.raw,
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
            _image: PhantomData,
        }
    }

    /// After rendering (or resolving) into it, before copying it to the host.
    pub fn color_to_transfer_src(image: &'a Image) -> Self {
        Transition {
            image: image.raw,
            layers: 1,
            aspect: vk::ImageAspectFlags::COLOR,
            old_layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
            new_layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            src: (
                vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
                vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
            ),
            dst: (vk::PipelineStageFlags2::COPY, vk::AccessFlags2::TRANSFER_READ),
            _image: PhantomData,
        }
    }

    /// After rendering (or resolving) into a linear, host-visible image, before the host
    /// reads it in place (host access needs the GENERAL layout).
    pub fn color_to_host_read(image: &'a Image) -> Self {
        Transition {
            new_layout: vk::ImageLayout::GENERAL,
            dst: HOST_READ,
            ..Self::color_to_transfer_src(image)
        }
    }

    /// After rendering (or resolving) depth into it, before copying it to the host.
    pub fn depth_to_transfer_src(image: &'a Image) -> Self {
        Transition {
            image: image.raw,
            layers: 1,
            aspect: vk::ImageAspectFlags::DEPTH,
            old_layout: vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL,
            new_layout: vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            src: (
                vk::PipelineStageFlags2::EARLY_FRAGMENT_TESTS
                    | vk::PipelineStageFlags2::LATE_FRAGMENT_TESTS
                    | vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
                vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE,
            ),
            dst: (vk::PipelineStageFlags2::COPY, vk::AccessFlags2::TRANSFER_READ),
            _image: PhantomData,
        }
    }

    /// Every layer of the shadow maps, contents discarded, to be rendered: after the lighting
    /// stages of earlier frames (still in flight) have read them.
    pub fn shadow_maps_to_attachment(image: &'a Image, layers: u32) -> Self {
        let readers =
            vk::PipelineStageFlags2::VERTEX_SHADER | vk::PipelineStageFlags2::FRAGMENT_SHADER;
        Transition {
            layers,
            src: (readers, vk::AccessFlags2::NONE),
            ..Self::to_depth_attachment(image)
        }
    }

    /// After the shadow passes, before any lighting stage samples the maps.
    pub fn shadow_maps_to_sampled(image: &'a Image, layers: u32) -> Self {
        Transition {
            image: image.raw,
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
            _image: PhantomData,
        }
    }

    pub(super) fn barrier(&self) -> vk::ImageMemoryBarrier2<'static> {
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

/// A stage and the accesses of it that a memory barrier orders.
pub const TRANSFER_WRITE: (vk::PipelineStageFlags2, vk::AccessFlags2) =
    (vk::PipelineStageFlags2::COPY, vk::AccessFlags2::TRANSFER_WRITE);
/// The host reading what was copied.
pub const HOST_READ: (vk::PipelineStageFlags2, vk::AccessFlags2) =
    (vk::PipelineStageFlags2::HOST, vk::AccessFlags2::HOST_READ);
