//! The engine's own Vulkan: a renderer on its instance, device and queue (`from_external`)
//! and a frame into its image (`render_to_image`), the two entry points that take raw
//! handles, with what can be checked of them checked first.

use ash::vk;

use super::{
    ExternalVulkan, FrameStats, GpuScene, RenderSettings, Renderer, RendererDesc, Result,
    TargetImage, Ticket,
};
use crate::error::Error;
use crate::gpu::conv;
use crate::gpu::frame::ExternalCopy;
use crate::gpu::stats::TargetWrite;
use crate::vulkan::device::Device;
use crate::vulkan::instance::Instance;

/// The formats an engine's image may have beside the render's own, reached by a blit that
/// converts each pixel (a swapchain's BGRA, sRGB encoding, half floats).
const CONVERTED: [vk::Format; 6] = [
    vk::Format::R8G8B8A8_UNORM,
    vk::Format::R8G8B8A8_SRGB,
    vk::Format::B8G8R8A8_UNORM,
    vk::Format::B8G8R8A8_SRGB,
    vk::Format::R16G16B16A16_SFLOAT,
    vk::Format::R32G32B32A32_SFLOAT,
];

/// Refuses a target image that does not fit the render (see `TargetImage`); how the frame
/// reaches it: rendered into, copied or blitted.
fn check_target(
    device: &Device,
    target: &TargetImage,
    settings: &RenderSettings,
) -> Result<TargetWrite> {
    let refuse = |message: String| Err(Error::misuse("target image", message));
    let vk::Extent2D { width, height } = target.extent;
    if width < settings.width || height < settings.height {
        return refuse(format!(
            "the image is {width} x {height}, smaller than the render's {} x {}",
            settings.width, settings.height
        ));
    }
    let attachment = target.usage.contains(vk::ImageUsageFlags::COLOR_ATTACHMENT);
    let transfer = target.usage.contains(vk::ImageUsageFlags::TRANSFER_DST);
    if settings.transparent_background && settings.alpha == crate::model::Alpha::Straight {
        return refuse(
            "straight alpha is divided out on the host after a readback; an engine's image gets premultiplied alpha (Alpha::Premultiplied), or blended".into(),
        );
    }
    if target.samples != vk::SampleCountFlags::TYPE_1 {
        return refuse(format!("the image has {:?} samples; it needs one", target.samples));
    }
    let format = conv::color_format(settings.format);
    if target.format == format && attachment {
        return Ok(TargetWrite::Direct);
    }
    if !transfer {
        return refuse(format!(
            "the image's usage {:?} lacks TRANSFER_DST (to be copied into) and, with the render's format {format:?}, COLOR_ATTACHMENT (to be rendered into)",
            target.usage
        ));
    }
    if target.format == format {
        return Ok(TargetWrite::Copied);
    }
    let blits = device.optimal_features(format).contains(vk::FormatFeatureFlags::BLIT_SRC)
        && device.optimal_features(target.format).contains(vk::FormatFeatureFlags::BLIT_DST);
    if !CONVERTED.contains(&target.format) || !blits {
        return refuse(format!(
            "the image is {:?}: neither this render's colour format {format:?} nor one it is converted to (RGBA8 or BGRA8, UNORM or sRGB, RGBA16F, RGBA32F, where the device blits to it)",
            target.format
        ));
    }
    Ok(TargetWrite::Converted)
}

impl Renderer {
    /// A renderer on the engine's own instance, device and queue (see `ExternalVulkan` for
    /// what they need); vkshade destroys none of them. `desc.device` and `desc.validation`
    /// are not used (validation is the engine's).
    ///
    /// # Safety
    /// As `ExternalVulkan` documents: the handles are valid, made for each other, with the
    /// features enabled, outlive the renderer and everything it made, and the queue is not
    /// used by others during vkshade's calls.
    pub unsafe fn from_external(vulkan: ExternalVulkan, desc: &RendererDesc) -> Result<Renderer> {
        // SAFETY: per this function's contract.
        let device = unsafe {
            let instance = Instance::from_raw(vulkan.entry, vulkan.instance);
            Device::from_raw(
                instance,
                vulkan.physical_device,
                vulkan.device,
                vulkan.queue_family,
                vulkan.queue_index,
                vulkan.sampler_anisotropy,
            )?
        };
        Self::on(device, desc)
    }

    /// Renders into the caller's image (`TargetImage`) instead of the host: the same frame,
    /// rendered straight into `target` where its format is the render's and its usage has
    /// COLOR_ATTACHMENT, else copied (or blitted, converting) into it, rather than read back
    /// (`FrameStats::target` says which). Returns when the frame
    /// is done on the GPU (`submit_to_image` returns at once).
    ///
    /// # Safety
    /// `target` is as `TargetImage` documents: a valid image of this renderer's device in
    /// `layout_before` when the frame runs, kept alive until this returns; the semaphores are
    /// binary semaphores of the device, each `wait` one with a signal pending.
    pub unsafe fn render_to_image(
        &mut self,
        scene: &mut GpuScene,
        settings: &RenderSettings,
        target: &TargetImage,
    ) -> Result<FrameStats> {
        // SAFETY: per this function's contract; the frame is waited for before returning.
        let ticket = unsafe { self.submit_to_image(scene, settings, target)? };
        self.wait_image(ticket)
    }

    /// `render_to_image` without waiting: submits the frame into `target` and returns its
    /// ticket, so that frames into an engine's images are in flight as `submit`'s are (the
    /// engine orders its own use of the image with `target.signal`); `wait_image` collects the
    /// frame's statistics. The slot's next frame waits for this one first.
    ///
    /// # Safety
    /// As `render_to_image`, but `target.image` is kept alive until the frame is known
    /// finished: `wait_image(ticket)` or `wait_all` returned, `is_done(ticket)` said true, or
    /// the renderer was dropped.
    pub unsafe fn submit_to_image(
        &mut self,
        scene: &mut GpuScene,
        settings: &RenderSettings,
        target: &TargetImage,
    ) -> Result<Ticket> {
        let write = check_target(&self.device, target, settings)?;
        let external = ExternalCopy {
            image: target.image,
            before: target.layout_before,
            after: target.layout_after,
            convert: write == TargetWrite::Converted,
            direct: write == TargetWrite::Direct,
            format: target.format,
        };
        // SAFETY: the target and the semaphores per this function's contract.
        let submitted = unsafe {
            self.submit_frame(scene, settings, Some((external, target.wait, target.signal)))
        };
        self.device.note(submitted)
    }

    /// Waits for a frame submitted into an engine's image (`submit_to_image`) and returns
    /// what it cost. A ticket of a frame read back by the host is refused (`wait` takes it).
    pub fn wait_image(&mut self, ticket: Ticket) -> Result<FrameStats> {
        let device = self.device.clone();
        let finished = self.slot_of(ticket).and_then(|s| s.finish_external(&device, ticket.serial));
        device.note(finished)
    }
}
