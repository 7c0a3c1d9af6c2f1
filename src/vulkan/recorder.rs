//! The `Recorder` through which every command is recorded, and `Device::submit_and_wait`, the
//! only place that makes one and the only place that submits work.
//!
//! The recorder's safe methods take the wrappers (`Image`, `Buffer`, `Pipeline`...) borrowed
//! for its lifetime `'a`, a lifetime parameter of `submit_and_wait` that therefore outlives
//! the call, which waits for the GPU: nothing recorded can be destroyed while the GPU may use
//! it. What the recorder cannot check is documented on the method (the draws' vertex range).

use ash::vk;
use std::marker::PhantomData;

use std::sync::Arc;

use super::barrier::Transition;
use super::buffer::Buffer;
use super::command::CommandContext;
use super::descriptor::DescriptorSet;
use super::device::Device;
use super::image::Image;
use super::pipeline::{Pipeline, PipelineLayout};
use super::pod::{bytes_of, Pod};
use super::query::QueryPool;
use super::shadow_maps::ShadowMaps;
use crate::error::{Error, Result};

impl Device {
    /// Records `record` into a one-shot command buffer, submits it and waits for its fence.
    /// The only place that submits work, and the only one that hands out a `Recorder`.
    pub fn submit_and_wait<'a>(
        &self,
        record: impl FnOnce(&mut Recorder<'a>) -> Result<()>,
    ) -> Result<()> {
        self.submit_raw(|cmd| {
            let mut recorder = Recorder {
                device: self.raw.clone(),
                multi_draw: self.multi_draw.clone(),
                cmd,
                index_bytes: 0,
                _borrows: PhantomData,
            };
            record(&mut recorder)
        })
    }
}

/// A command buffer and a fence of their own, for frames submitted without waiting (frames in
/// flight). Drop waits for the last submission, then destroys them.
pub struct FrameCommands {
    context: Option<CommandContext>,
    in_flight: bool,
    device: Arc<Device>,
}

impl FrameCommands {
    pub fn new(device: &Arc<Device>) -> Result<FrameCommands> {
        let context = CommandContext::new(&device.raw, device.queue_family)?;
        Ok(FrameCommands { context: Some(context), in_flight: false, device: device.clone() })
    }

    fn context(&self) -> Result<&CommandContext> {
        self.context.as_ref().ok_or_else(|| Error::internal("frame commands already destroyed"))
    }

    /// Records a frame and submits it without waiting (after waiting for this buffer's last
    /// frame, if that is still in flight), waiting for the `wait` semaphores before any command
    /// and signalling `signal` when the frame is done (an engine's synchronisation).
    ///
    /// # Safety
    /// Everything `record` names must stay alive, and host-visible memory it reads must not be
    /// written, until `wait` returns or `is_done` says true: the recorder's borrows end when
    /// this returns, but the GPU's use ends only then. The semaphores are binary semaphores of
    /// this device, `wait` ones with a signal pending.
    pub unsafe fn submit_with<'a>(
        &mut self,
        record: impl FnOnce(&mut Recorder<'a>) -> Result<()>,
        wait: &[vk::Semaphore],
        signal: &[vk::Semaphore],
    ) -> Result<()> {
        self.wait()?;
        let device = self.device.clone();
        let context = self.context()?;
        context.record(&device.raw, |cmd| {
            let mut recorder = Recorder {
                device: device.raw.clone(),
                multi_draw: device.multi_draw.clone(),
                cmd,
                index_bytes: 0,
                _borrows: PhantomData,
            };
            record(&mut recorder)
        })?;
        device.with_queue(|queue| context.submit(&device.raw, queue, wait, signal))?;
        self.in_flight = true;
        Ok(())
    }

    /// Waits for the last submission (nothing when none is in flight).
    pub fn wait(&mut self) -> Result<()> {
        if self.in_flight {
            self.context()?.wait(&self.device.raw)?;
            self.in_flight = false;
        }
        Ok(())
    }

    /// Whether the last submission has finished (true when none is in flight).
    pub fn is_done(&self) -> Result<bool> {
        if !self.in_flight {
            return Ok(true);
        }
        self.context()?.is_done(&self.device.raw)
    }
}

impl Drop for FrameCommands {
    fn drop(&mut self) {
        let _ = self.wait();
        if let Some(context) = self.context.take() {
            // SAFETY: its last submission was waited for just above (or failed, in which case
            // the device is lost and idle); it is never used again.
            unsafe { context.destroy(&self.device.raw) };
        }
    }
}

/// Where a pass renders its colour: the target, its clear colour, and the single-sample image
/// that a multisampled target resolves into (averaging).
pub struct ColorAttachment<'a> {
    pub image: AttachmentView<'a>,
    pub clear: [f32; 4],
    pub resolve: Option<AttachmentView<'a>>,
}

/// A colour attachment's view: one of vkshade's images, or a view of an engine's image that
/// the frame's slot keeps until the frame is done (`gpu::flight::ExternalView`).
#[derive(Clone, Copy)]
pub enum AttachmentView<'a> {
    Own(&'a Image),
    External(vk::ImageView),
}

impl AttachmentView<'_> {
    fn view(self) -> vk::ImageView {
        match self {
            AttachmentView::Own(image) => image.view,
            AttachmentView::External(view) => view,
        }
    }
}

/// The depth attachment of a pass, cleared to `clear` and discarded after the pass unless it is
/// a shadow-map layer (kept, to be sampled).
pub enum DepthAttachment<'a> {
    /// No depth attachment: a pass whose pipelines test no depth (nothing is cleared).
    None,
    /// `keep`: stored after the pass (to be read back); `resolve`: the single-sample image
    /// a multisampled depth target resolves into (sample 0).
    Image {
        image: &'a Image,
        clear: f32,
        keep: bool,
        resolve: Option<&'a Image>,
    },
    ShadowLayer {
        maps: &'a ShadowMaps,
        layer: u32,
        clear: f32,
    },
}

/// A command buffer being recorded, with every resource it names borrowed for `'a`.
pub struct Recorder<'a> {
    pub(super) device: ash::Device,
    multi_draw: Option<super::device::MultiDraw>,
    pub(super) cmd: vk::CommandBuffer,
    /// Size of the bound index buffer, for the draws' range check.
    index_bytes: u64,
    _borrows: PhantomData<&'a ()>,
}

impl<'a> Recorder<'a> {
    /// Image layout transitions.
    pub fn transition(&mut self, transitions: &[Transition<'a>]) {
        let barriers: Vec<_> = transitions.iter().map(Transition::barrier).collect();
        let info = vk::DependencyInfo::default().image_memory_barriers(&barriers);
        // SAFETY: recording; every image is borrowed for 'a.
        unsafe { self.device.cmd_pipeline_barrier2(self.cmd, &info) };
    }

    /// Writes of one stage made visible to reads of another (`barrier::TRANSFER_WRITE`...).
    pub fn memory_barrier(
        &mut self,
        src: (vk::PipelineStageFlags2, vk::AccessFlags2),
        dst: (vk::PipelineStageFlags2, vk::AccessFlags2),
    ) {
        let barriers = [vk::MemoryBarrier2::default()
            .src_stage_mask(src.0)
            .src_access_mask(src.1)
            .dst_stage_mask(dst.0)
            .dst_access_mask(dst.1)];
        let info = vk::DependencyInfo::default().memory_barriers(&barriers);
        // SAFETY: recording.
        unsafe { self.device.cmd_pipeline_barrier2(self.cmd, &info) };
    }

    /// Begins dynamic rendering over `width` x `height` with the attachments cleared, and sets
    /// the viewport (depth 0 to 1) and scissor to that whole area. The attachments must be in
    /// their attachment layouts (`Transition::to_color_attachment`...).
    pub fn begin_rendering(
        &mut self,
        width: u32,
        height: u32,
        color: Option<ColorAttachment<'a>>,
        depth: DepthAttachment<'a>,
    ) {
        let colors: Vec<vk::RenderingAttachmentInfo> = color
            .iter()
            .map(|c| {
                let clear = vk::ClearValue { color: vk::ClearColorValue { float32: c.clear } };
                let info = vk::RenderingAttachmentInfo::default()
                    .image_view(c.image.view())
                    .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                    .load_op(vk::AttachmentLoadOp::CLEAR)
                    .store_op(vk::AttachmentStoreOp::STORE)
                    .clear_value(clear);
                match c.resolve {
                    Some(resolve) => info
                        .store_op(vk::AttachmentStoreOp::DONT_CARE)
                        .resolve_mode(vk::ResolveModeFlags::AVERAGE)
                        .resolve_image_view(resolve.view())
                        .resolve_image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL),
                    None => info,
                }
            })
            .collect();
        let (view, clear, store, resolve) = match depth {
            DepthAttachment::None => {
                (vk::ImageView::null(), 0.0, vk::AttachmentStoreOp::NONE, None)
            }
            DepthAttachment::Image { image, clear, keep, resolve } => {
                let store = if keep {
                    vk::AttachmentStoreOp::STORE
                } else {
                    vk::AttachmentStoreOp::DONT_CARE
                };
                (image.view, clear, store, resolve)
            }
            DepthAttachment::ShadowLayer { maps, layer, clear } => (
                maps.layer_views.get(layer as usize).copied().unwrap_or(vk::ImageView::null()),
                clear,
                vk::AttachmentStoreOp::STORE,
                None,
            ),
        };
        let clear = vk::ClearValue {
            depth_stencil: vk::ClearDepthStencilValue { depth: clear, stencil: 0 },
        };
        let mut depth = vk::RenderingAttachmentInfo::default()
            .image_view(view)
            .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(vk::AttachmentLoadOp::CLEAR)
            .store_op(store)
            .clear_value(clear);
        if let Some(resolve) = resolve {
            depth = depth
                .resolve_mode(vk::ResolveModeFlags::SAMPLE_ZERO)
                .resolve_image_view(resolve.view)
                .resolve_image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL);
        }
        let area =
            vk::Rect2D { offset: vk::Offset2D::default(), extent: vk::Extent2D { width, height } };
        let rendering = vk::RenderingInfo::default()
            .render_area(area)
            .layer_count(1)
            .color_attachments(&colors);
        let rendering = match view == vk::ImageView::null() {
            true => rendering,
            false => rendering.depth_attachment(&depth),
        };
        let viewport = vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: width as f32,
            height: height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        // SAFETY: recording, outside a pass; the views are borrowed for 'a.
        unsafe {
            self.device.cmd_begin_rendering(self.cmd, &rendering);
            self.device.cmd_set_viewport(self.cmd, 0, &[viewport]);
            self.device.cmd_set_scissor(self.cmd, 0, &[area]);
        }
    }

    pub fn end_rendering(&mut self) {
        // SAFETY: recording, inside the pass `begin_rendering` began.
        unsafe { self.device.cmd_end_rendering(self.cmd) };
    }

    pub fn bind_pipeline(&mut self, pipeline: &'a Pipeline) {
        // SAFETY: recording; the pipeline is borrowed for 'a.
        unsafe {
            self.device.cmd_bind_pipeline(self.cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw)
        };
    }

    /// Binds `sets` as sets 0, 1... of `layout`, with one offset for each dynamic buffer of
    /// theirs, in binding order (each within its buffer, with the range it was written with).
    pub fn bind_descriptor_sets(
        &mut self,
        layout: &'a PipelineLayout,
        sets: &[&'a DescriptorSet],
        dynamic_offsets: &[u32],
    ) {
        let raw: Vec<vk::DescriptorSet> = sets.iter().map(|s| s.raw).collect();
        // SAFETY: recording; the sets and layout are borrowed for 'a.
        unsafe {
            self.device.cmd_bind_descriptor_sets(
                self.cmd,
                vk::PipelineBindPoint::GRAPHICS,
                layout.raw,
                0,
                &raw,
                dynamic_offsets,
            )
        };
    }

    /// Binds `buffers` as vertex bindings 0, 1..., each from its first byte.
    pub fn bind_vertex_buffers(&mut self, buffers: &[&'a Buffer]) {
        let raw: Vec<vk::Buffer> = buffers.iter().map(|b| b.raw).collect();
        let offsets: Vec<u64> = buffers.iter().map(|b| b.data_offset).collect();
        // SAFETY: recording; the buffers are borrowed for 'a.
        unsafe { self.device.cmd_bind_vertex_buffers(self.cmd, 0, &raw, &offsets) };
    }

    /// Binds 32-bit indices from the buffer's first byte.
    pub fn bind_index_buffer(&mut self, buffer: &'a Buffer) {
        self.index_bytes = buffer.size;
        let offset = buffer.data_offset;
        // SAFETY: recording; the buffer is borrowed for 'a.
        unsafe {
            self.device.cmd_bind_index_buffer(self.cmd, buffer.raw, offset, vk::IndexType::UINT32)
        };
    }

    /// Pushes `value` at offset 0 for `stages` (within the layout's push range).
    pub fn push_constants<T: Pod>(
        &mut self,
        layout: &'a PipelineLayout,
        stages: vk::ShaderStageFlags,
        value: &T,
    ) {
        // SAFETY: recording; the bytes are copied into the command buffer.
        unsafe { self.device.cmd_push_constants(self.cmd, layout.raw, stages, 0, bytes_of(value)) };
    }

    /// Draws `vertices` vertices without vertex buffers (the shaders make the positions).
    pub fn draw(&mut self, vertices: u32) {
        // SAFETY: recording, inside a pass with a pipeline bound.
        unsafe { self.device.cmd_draw(self.cmd, vertices, 1, 0, 0) };
    }

    /// Draws `count` indices from `first`, offset by `vertex_offset`. An index range beyond the
    /// bound index buffer is an error; that every index, offset, names a vertex inside the bound
    /// vertex buffers is the caller's to ensure (an upload builds them so), because checking it
    /// would read every index.
    pub fn draw_indexed(&mut self, count: u32, first: u32, vertex_offset: i32) -> Result<()> {
        let end = (first as u64 + count as u64) * 4;
        if end > self.index_bytes {
            return Err(Error::internal(format!(
                "a draw of indices {first}..{} beyond the {} bound",
                first as u64 + count as u64,
                self.index_bytes / 4
            )));
        }
        // SAFETY: recording, inside a pass with a pipeline and buffers bound; the index range
        // is inside the index buffer (checked above).
        unsafe { self.device.cmd_draw_indexed(self.cmd, count, 1, first, vertex_offset, 0) };
        Ok(())
    }

    /// Draws the index ranges `runs` (first index, index count) with one vertex offset: in
    /// one command per `maxMultiDrawCount` ranges with VK_EXT_multi_draw, else (and for one
    /// range) one each.
    pub fn draw_indexed_runs(&mut self, runs: &[(u32, u32)], vertex_offset: i32) -> Result<()> {
        if let Some(&(first, count)) = runs
            .iter()
            .find(|&&(first, count)| (first as u64 + count as u64) * 4 > self.index_bytes)
        {
            return self.draw_indexed(count, first, vertex_offset);
        }
        let Some(multi) = self.multi_draw.as_ref().filter(|_| runs.len() > 1) else {
            return runs
                .iter()
                .try_for_each(|&(first, count)| self.draw_indexed(count, first, vertex_offset));
        };
        let infos: Vec<vk::MultiDrawIndexedInfoEXT> = runs
            .iter()
            .map(|&(first_index, index_count)| vk::MultiDrawIndexedInfoEXT {
                first_index,
                index_count,
                vertex_offset,
            })
            .collect();
        // drawCount must be less than maxMultiDrawCount.
        for chunk in infos.chunks(multi.max_draw_count.saturating_sub(1).max(1) as usize) {
            let stride = std::mem::size_of::<vk::MultiDrawIndexedInfoEXT>() as u32;
            // SAFETY: recording, inside a pass with a pipeline and buffers bound; every range
            // is inside the index buffer (checked above); the chunk is shorter than the
            // device's maxMultiDrawCount, and a null vertex offset reads each range's own.
            unsafe {
                (multi.functions.fp().cmd_draw_multi_indexed_ext)(
                    self.cmd,
                    chunk.len() as u32,
                    chunk.as_ptr(),
                    1,
                    0,
                    stride,
                    std::ptr::null(),
                )
            };
        }
        Ok(())
    }

    /// Resets every query of the pool (outside a pass).
    pub fn reset_queries(&mut self, pool: &'a QueryPool) {
        // SAFETY: recording; the pool is borrowed for 'a.
        unsafe { self.device.cmd_reset_query_pool(self.cmd, pool.raw, 0, pool.count) };
    }

    /// Writes timestamp `index` of the pool after `stage`.
    pub fn write_timestamp(
        &mut self,
        pool: &'a QueryPool,
        stage: vk::PipelineStageFlags2,
        index: u32,
    ) -> Result<()> {
        if index >= pool.count {
            return Err(Error::internal(format!("timestamp {index} of a pool of {}", pool.count)));
        }
        // SAFETY: recording; the query exists and was reset.
        unsafe { self.device.cmd_write_timestamp2(self.cmd, stage, pool.raw, index) };
        Ok(())
    }

    /// Begins query 0 of the pool.
    pub fn begin_query(&mut self, pool: &'a QueryPool) {
        // SAFETY: recording; the query exists and was reset.
        unsafe {
            self.device.cmd_begin_query(self.cmd, pool.raw, 0, vk::QueryControlFlags::empty())
        };
    }

    /// Ends query 0 of the pool.
    pub fn end_query(&mut self, pool: &'a QueryPool) {
        // SAFETY: recording, after `begin_query` on the pool.
        unsafe { self.device.cmd_end_query(self.cmd, pool.raw, 0) };
    }

    /// Takes a caller's image from `before` to the colour-attachment layout, for a pass that
    /// renders (or resolves) into it, or (`into_pass` false) from that layout to `after` once
    /// the pass is done.
    ///
    /// # Safety
    /// `target` is a live 2D colour image of this device, one mip level and layer, in layout
    /// `before` when the commands run (for `into_pass`), not destroyed before the frame is done.
    pub unsafe fn external_layout(
        &mut self,
        target: vk::Image,
        into_pass: bool,
        before: vk::ImageLayout,
        after: vk::ImageLayout,
    ) {
        let attachment = (
            vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT,
            vk::AccessFlags2::COLOR_ATTACHMENT_WRITE,
        );
        let everything = (
            vk::PipelineStageFlags2::ALL_COMMANDS,
            vk::AccessFlags2::MEMORY_READ | vk::AccessFlags2::MEMORY_WRITE,
        );
        let (old, new, src, dst) = match into_pass {
            true => (before, vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL, everything, attachment),
            false => (vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL, after, attachment, everything),
        };
        let barrier = [colour_barrier(target, old, new, src, dst)];
        // SAFETY: recording, outside a pass; `target` per this function's contract.
        unsafe {
            self.device.cmd_pipeline_barrier2(
                self.cmd,
                &vk::DependencyInfo::default().image_memory_barriers(&barrier),
            )
        };
    }

    /// Copies `width` x `height` texels of a single-sample colour image in the transfer-source
    /// layout into a caller's image, which goes from `before` to the transfer-destination
    /// layout, receives them, and goes to `after`.
    ///
    /// # Safety
    /// `target` is a live 2D image of this device with the format of `image` (or, with
    /// `convert`, a format whose optimal tiling has BLIT_DST, `image`'s having BLIT_SRC), at
    /// least `width` x `height`, one sample, mip level and layer, created with TRANSFER_DST
    /// usage, in layout `before` when the commands run, and not destroyed before the frame is
    /// done.
    #[allow(clippy::too_many_arguments, reason = "one copy's images, layouts and size")]
    pub unsafe fn copy_to_external(
        &mut self,
        image: &'a Image,
        target: vk::Image,
        before: vk::ImageLayout,
        after: vk::ImageLayout,
        width: u32,
        height: u32,
        convert: bool,
    ) {
        let barrier = |old, new, src, dst| colour_barrier(target, old, new, src, dst);
        let everything = (
            vk::PipelineStageFlags2::ALL_COMMANDS,
            vk::AccessFlags2::MEMORY_READ | vk::AccessFlags2::MEMORY_WRITE,
        );
        let copy = (vk::PipelineStageFlags2::COPY, vk::AccessFlags2::TRANSFER_WRITE);
        let layers = vk::ImageSubresourceLayers {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            mip_level: 0,
            base_array_layer: 0,
            layer_count: 1,
        };
        let region = vk::ImageCopy::default()
            .src_subresource(layers)
            .dst_subresource(layers)
            .extent(vk::Extent3D { width, height, depth: 1 });
        let to_dst = [barrier(before, vk::ImageLayout::TRANSFER_DST_OPTIMAL, everything, copy)];
        let to_after = [barrier(vk::ImageLayout::TRANSFER_DST_OPTIMAL, after, copy, everything)];
        // SAFETY: recording, outside a pass; `image` is borrowed for 'a, `target` is valid per
        // this function's contract.
        unsafe {
            self.device.cmd_pipeline_barrier2(
                self.cmd,
                &vk::DependencyInfo::default().image_memory_barriers(&to_dst),
            );
            if convert {
                // The same size: NEAREST takes each pixel as it is, converted to the target's
                // format (swizzled for BGRA, encoded for sRGB, rounded for half floats).
                let corner = vk::Offset3D { x: width as i32, y: height as i32, z: 1 };
                let blit = vk::ImageBlit::default()
                    .src_subresource(layers)
                    .dst_subresource(layers)
                    .src_offsets([vk::Offset3D::default(), corner])
                    .dst_offsets([vk::Offset3D::default(), corner]);
                self.device.cmd_blit_image(
                    self.cmd,
                    image.raw,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    target,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &[blit],
                    vk::Filter::NEAREST,
                );
            } else {
                self.device.cmd_copy_image(
                    self.cmd,
                    image.raw,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    target,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &[region],
                );
            }
            self.device.cmd_pipeline_barrier2(
                self.cmd,
                &vk::DependencyInfo::default().image_memory_barriers(&to_after),
            );
        }
    }

    /// Copies `size` bytes from `source_offset` of `source` to `destination_offset` of
    /// `destination` (offsets from their data's start).
    pub fn copy_buffer_region(
        &mut self,
        source: &'a Buffer,
        destination: &'a Buffer,
        (source_offset, destination_offset): (u64, u64),
        size: u64,
    ) -> Result<()> {
        let fits = |offset: u64, buffer: &Buffer| {
            offset.checked_add(size).is_some_and(|end| end <= buffer.size)
        };
        if !fits(source_offset, source) || !fits(destination_offset, destination) {
            return Err(Error::internal(format!(
                "a copy of {size} bytes from {source_offset} of {} bytes to {destination_offset} of {}",
                source.size, destination.size
            )));
        }
        let region = [vk::BufferCopy::default()
            .src_offset(source.data_offset + source_offset)
            .dst_offset(destination.data_offset + destination_offset)
            .size(size)];
        // SAFETY: recording, outside a pass; both are borrowed for 'a and the ranges lie within
        // them (checked above).
        unsafe { self.device.cmd_copy_buffer(self.cmd, source.raw, destination.raw, &region) };
        Ok(())
    }

    /// Copies the depth of a single-sample depth image in the transfer-source layout to the
    /// start of `buffer`, 4 bytes a texel.
    pub fn copy_depth_to_buffer(
        &mut self,
        image: &'a Image,
        buffer: &'a Buffer,
        width: u32,
        height: u32,
    ) {
        self.copy_aspect_to_buffer(image, buffer, vk::ImageAspectFlags::DEPTH, width, height);
    }

    /// Copies `width` x `height` texels of a single-sample colour image in the transfer-source
    /// layout to the start of `buffer`, tightly packed.
    pub fn copy_image_to_buffer(
        &mut self,
        image: &'a Image,
        buffer: &'a Buffer,
        width: u32,
        height: u32,
    ) {
        self.copy_aspect_to_buffer(image, buffer, vk::ImageAspectFlags::COLOR, width, height);
    }

    fn copy_aspect_to_buffer(
        &mut self,
        image: &'a Image,
        buffer: &'a Buffer,
        aspect: vk::ImageAspectFlags,
        width: u32,
        height: u32,
    ) {
        let region = vk::BufferImageCopy::default()
            .image_subresource(vk::ImageSubresourceLayers {
                aspect_mask: aspect,
                mip_level: 0,
                base_array_layer: 0,
                layer_count: 1,
            })
            .image_extent(vk::Extent3D { width, height, depth: 1 });
        // SAFETY: recording, outside a pass; both are borrowed for 'a.
        unsafe {
            self.device.cmd_copy_image_to_buffer(
                self.cmd,
                image.raw,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                buffer.raw,
                &[region],
            )
        };
    }
}

/// A layout transition of a caller's whole colour image (one level, one layer), from `src`'s
/// stages and accesses to `dst`'s.
fn colour_barrier(
    target: vk::Image,
    old: vk::ImageLayout,
    new: vk::ImageLayout,
    src: (vk::PipelineStageFlags2, vk::AccessFlags2),
    dst: (vk::PipelineStageFlags2, vk::AccessFlags2),
) -> vk::ImageMemoryBarrier2<'static> {
    vk::ImageMemoryBarrier2::default()
        .src_stage_mask(src.0)
        .src_access_mask(src.1)
        .dst_stage_mask(dst.0)
        .dst_access_mask(dst.1)
        .old_layout(old)
        .new_layout(new)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(target)
        .subresource_range(super::image::subresource_range(vk::ImageAspectFlags::COLOR))
}
