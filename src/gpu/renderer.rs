//! The renderer: created once for a device, it uploads scenes and renders them into images in
//! memory, as often as asked. The frame's commands are ordered in `gpu::frame` and nowhere
//! else; this module decides what a render needs (pipelines, targets) and submits it.
//!
//! Pipelines are built on first use and kept per `PipelineKey`; the render targets are kept
//! while the size, format and sample count stay the same. Drop order: pipelines, targets,
//! layouts, then the device (and with it the allocator and the instance).

use ash::vk;
use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use super::conv;
use super::explain::{Explanation, LightCulling};
use super::flight::{ExternalView, FrameSlot, Ticket};
use super::frame::{ExternalCopy, PassContent};
use super::options::{FrameSettings, RenderOptions};
use super::pipelines::{self, Layouts, PipelineKey};
use super::plan::{DeviceCaps, RenderPlan};
pub use super::stats::{FrameStats, TargetWrite};
use super::types::GpuFrame;
use super::uploaded::GpuScene;
use crate::error::{Error, Result, Setting};
use crate::model::camera;
use crate::model::{ColorFormat, RenderSettings, RenderedImage, Scene};
use crate::vulkan::device::{Device, DeviceInfo};
use crate::vulkan::instance::Instance;
use crate::vulkan::pipeline::Pipeline;
use crate::vulkan::pipeline_cache::{CacheStatus, PipelineCache};
use crate::vulkan::pod::bytes_of;

pub use super::desc::{ExternalVulkan, RendererDesc, TargetImage, MAX_FRAMES_IN_FLIGHT};

/// `FlatEvaluation::Auto` goes per fragment when triangles x this exceed the pixels.
pub use super::plan::FLAT_PER_FRAGMENT_RATIO;

/// A renderer for one Vulkan device: it uploads scenes (`upload`), keeps their pipelines and
/// render targets, brings uploads up to date (`update`) and renders them, synchronously
/// (`render`), with frames in flight (`submit`, `wait`), or into an engine's image
/// (`render_to_image`). Send and Sync: an engine may move it to its render thread.
pub struct Renderer {
    /// This renderer's number (`NEXT_RENDERER`), in every handle it gives.
    id: u64,
    pipelines: HashMap<PipelineKey, Pipeline>,
    /// Built on the first render of a scene with shadows.
    shadow_pass: Option<Pipeline>,
    /// The shadow pass of draws with a cut-out, for Gouraud's and Phong's texture stream and
    /// for flat's (`pipelines::shadow_cutout_pass`): built on the first render of a scene with
    /// shadows and a cut-out.
    shadow_cutouts: Option<[Pipeline; 2]>,
    floors: HashMap<(ColorFormat, u32), Pipeline>,
    /// One per frame in flight; first, so that their frames are waited for (in `Drop`) and
    /// they are gone before the pipelines and layouts they use.
    slots: Vec<FrameSlot>,
    next_slot: usize,
    serial: u64,
    explanation: Option<Explanation>,
    /// The pipeline `prepare_ahead` built, and whether the pipeline cache supplied it, until
    /// the next `prepare`.
    ahead: Option<(PipelineKey, Option<bool>)>,
    cache: PipelineCache,
    max_memory: Option<u64>,
    options: RenderOptions,
    /// What the render plan needs of the device, read once.
    caps: DeviceCaps,
    /// Shared with the worker threads that compile pipelines (`background_compiles`).
    layouts: Arc<Layouts>,
    compiling: Compiling,
    device: Arc<Device>,
}

mod compiles;
mod external;
mod floor;
mod uploads;

use compiles::Compiling;

/// Every renderer's own number, so that a handle it gave (`GpuScene`, `Ticket`) is known
/// for its: handles of another renderer name buffers, descriptor sets and frame slots that
/// are not this renderer's, and recording them would be undefined behaviour.
static NEXT_RENDERER: AtomicU64 = AtomicU64::new(1);

impl Renderer {
    /// A renderer on its own Vulkan instance and device: the best device, or the one
    /// `desc.device` names; with `desc.validation`, under the Khronos validation layer.
    pub fn new(desc: &RendererDesc) -> Result<Renderer> {
        let instance = Instance::new(desc.validation)?;
        let device = Device::new(instance, desc.device.as_deref())?;
        Self::on(device, desc)
    }

    fn on(device: Arc<Device>, desc: &RendererDesc) -> Result<Renderer> {
        let layouts = Arc::new(Layouts::new(&device)?);
        let cache = PipelineCache::open(&device, desc.pipeline_cache.as_deref())?;
        if desc.frames_in_flight > MAX_FRAMES_IN_FLIGHT {
            return Err(Error::invalid(
                Setting::FramesInFlight,
                format!("{} is more than {MAX_FRAMES_IN_FLIGHT}", desc.frames_in_flight),
            ));
        }
        let slots = (0..desc.frames_in_flight.max(1))
            .map(|_| FrameSlot::new(&device))
            .collect::<Result<Vec<_>>>()?;
        let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
        let sample_counts = [ColorFormat::Unorm8, ColorFormat::Float32]
            .into_iter()
            .map(|format| {
                let counts = device.image_sample_counts(conv::color_format(format), usage);
                (format, conv::sample_counts(counts & device.sample_counts()))
            })
            .collect();
        let cpu = device.info.device_type == vk::PhysicalDeviceType::CPU;
        let caps = DeviceCaps::new(cpu, &device.info.limits, sample_counts);
        Ok(Renderer {
            id: NEXT_RENDERER.fetch_add(1, Ordering::Relaxed),
            pipelines: HashMap::new(),
            shadow_pass: None,
            shadow_cutouts: None,
            floors: HashMap::new(),
            slots,
            next_slot: 0,
            serial: 0,
            explanation: None,
            ahead: None,
            cache,
            max_memory: desc.max_memory,
            options: desc.options,
            caps,
            layouts,
            compiling: Compiling::new(),
            device,
        })
    }

    /// The device it renders on: every candidate seen, why this one was chosen, its limits.
    pub fn info(&self) -> &DeviceInfo {
        &self.device.info
    }

    /// Validation messages of warning or error severity so far (0 without validation).
    pub fn validation_messages(&self) -> u32 {
        self.device.instance.validation_messages()
    }

    /// The validation counter, still readable after the renderer is dropped: the layer
    /// reports leaked objects when the device is destroyed.
    pub fn validation_counter(&self) -> Arc<std::sync::atomic::AtomicU32> {
        self.device.instance.validation_counter()
    }

    /// The sample counts the device can render `format` with (colour and depth together).
    pub fn sample_counts(&self, format: ColorFormat) -> Vec<u32> {
        self.caps.sample_counts(format).to_vec()
    }

    /// The largest width and height a target may have.
    pub fn max_size(&self) -> (u32, u32) {
        self.caps.max_size
    }

    /// What the render plan knows of this renderer's device (`gpu::plan`).
    pub fn caps(&self) -> &DeviceCaps {
        &self.caps
    }

    /// Whether the device can honour the settings; the error's key is `width`, `height` or
    /// `samples`.
    pub fn check(&self, settings: &RenderSettings) -> Result<()> {
        self.caps.check(settings)
    }

    /// Renders `scene` with `settings` and waits for the image (the host readback).
    pub fn render(
        &mut self,
        scene: &mut GpuScene,
        settings: &RenderSettings,
    ) -> Result<RenderedImage> {
        Ok(self.render_with_stats(scene, settings)?.0)
    }

    /// Builds (or finds) everything a render with these settings needs: its pipelines and
    /// render targets. Rendering calls it; an engine may call it ahead to move pipeline
    /// creation out of its first frame.
    pub fn prepare(&mut self, scene: &GpuScene, settings: &RenderSettings) -> Result<PipelineKey> {
        Ok(self.prepare_plan(scene, settings)?.key)
    }

    /// `prepare`, returning the frame's plan. The pipelines of the runs' light lists
    /// (`LightLists::of_cluster`) pay for themselves over frames, not in one (on lavapipe a
    /// pipeline is 15-20 ms, a run's light a fraction of a millisecond): a scene's first frame
    /// draws every run with its draw's list (the same image), and the next one builds them;
    /// with background compiles they are built there.
    fn prepare_plan(&mut self, scene: &GpuScene, settings: &RenderSettings) -> Result<RenderPlan> {
        self.owns(scene)?;
        let facts = scene.facts(settings.camera.eye, self.next_slot);
        let mut plan = RenderPlan::new(&self.caps, &facts, settings, &self.options)?;
        if let Ok(keys) = &mut plan.list_keys {
            let draws = scene.light_lists.draw_lists.min(keys.len());
            let missing: Vec<PipelineKey> =
                keys[draws..].iter().filter(|k| !self.pipelines.contains_key(k)).copied().collect();
            let later = self.options.background_compiles || scene.frames == 0;
            if !missing.is_empty() && later {
                if self.options.background_compiles {
                    missing.into_iter().for_each(|k| self.compile_in_background(k));
                }
                keys.truncate(draws);
            }
        }
        if self.options.background_compiles && !self.options.uber {
            self.collect_compiled();
            let uber = RenderOptions { uber: true, ..self.options };
            let general = RenderPlan::new(&self.caps, &facts, settings, &uber)?;
            if !self.built(&plan) && self.built(&general) {
                // Drawn with the uber pipeline (the same image) while the frame's own compile.
                for key in std::iter::once(plan.key).chain(plan.list_keys.iter().flatten().copied())
                {
                    self.compile_in_background(key);
                }
                plan = general;
            } else {
                for key in
                    std::iter::once(general.key).chain(general.list_keys.iter().flatten().copied())
                {
                    self.compile_in_background(key);
                }
            }
        }
        let key = plan.key;
        // Built ahead (`prepare_ahead`) counts as built now.
        let ahead = self.ahead.take().filter(|(k, _)| *k == key);
        let built_now = ahead.is_some() || !self.pipelines.contains_key(&key);
        let mut from_cache = ahead.and_then(|(_, from_cache)| from_cache);
        if !self.pipelines.contains_key(&key) {
            let pipeline = pipelines::graphics(&self.device, &self.layouts, self.cache.raw, &key)?;
            from_cache = pipeline.from_cache;
            self.pipelines.insert(key, pipeline);
        }
        for list_key in plan.list_keys.iter().flatten() {
            if !self.pipelines.contains_key(list_key) {
                let pipeline =
                    pipelines::graphics(&self.device, &self.layouts, self.cache.raw, list_key)?;
                self.pipelines.insert(*list_key, pipeline);
            }
        }
        if key.shadows && self.shadow_pass.is_none() {
            self.shadow_pass =
                Some(pipelines::shadow_pass(&self.device, &self.layouts, self.cache.raw)?);
        }
        let cut_outs = key.shadows && key.textured && scene.textures.any_cut_out();
        if cut_outs && self.shadow_cutouts.is_none() {
            let stride = crate::gpu::mesh_block::UV_STREAM_STRIDE as u32;
            let (device, layouts, cache) = (&self.device, &self.layouts, self.cache.raw);
            self.shadow_cutouts = Some([
                pipelines::shadow_cutout_pass(device, layouts, cache, stride)?,
                pipelines::shadow_cutout_pass(device, layouts, cache, 8)?,
            ]);
        }
        let slot = self.next_slot;
        let frame = self.frame_settings(settings);
        self.slots[slot].ensure_targets(&self.device, &frame)?;
        let light_culling = plan.list_keys.as_ref().map(|keys| LightCulling::of(scene, keys));
        self.explanation = Some(Explanation {
            feature_key: plan.feature_key,
            pipeline: key,
            built_now,
            from_cache,
            light_culling: light_culling.map_err(|why| *why),
        });
        Ok(plan)
    }

    /// Builds, from the scene alone (before its meshes exist), the pipeline that rendering
    /// its upload with `settings` most likely needs (`RenderPlan::ahead`), so that the set-up
    /// can compile it while the meshes are still being built (`render` does, for its first
    /// scene). Where the upload turns out otherwise, `prepare` builds its own pipeline and
    /// this one was time spent for nothing. A scene with a mesh file builds nothing for flat.
    /// Returns the pipeline's key.
    pub fn prepare_ahead(
        &mut self,
        scene: &Scene,
        settings: &RenderSettings,
    ) -> Result<Option<PipelineKey>> {
        self.prepare_ahead_counted(scene, settings, None)
    }

    /// `prepare_ahead`, told the scene's triangles where they are known, its mesh files'
    /// included (`MemoryEstimate::triangles` counts them from the files' face lines): flat's
    /// evaluation and Phong's terms depend on them, and without them a scene with a mesh file
    /// builds nothing for flat and guesses a dense mesh for Phong.
    pub fn prepare_ahead_counted(
        &mut self,
        scene: &Scene,
        settings: &RenderSettings,
        triangles: Option<u64>,
    ) -> Result<Option<PipelineKey>> {
        self.prepare_ahead_known(scene, settings, triangles, false)
    }

    /// `prepare_ahead_counted`, also told whether some mesh file of the scene has vertex
    /// colours (`MemoryEstimate::vertex_colors` says it from the files): their pipeline reads a
    /// colour stream, another pipeline than the scene's without (a mesh built in code says its
    /// own).
    pub fn prepare_ahead_known(
        &mut self,
        scene: &Scene,
        settings: &RenderSettings,
        triangles: Option<u64>,
        file_colors: bool,
    ) -> Result<Option<PipelineKey>> {
        let known = crate::gpu::plan::Known { triangles, file_colors, ..Default::default() };
        self.prepare_ahead_with(scene, settings, known)
    }

    /// `prepare_ahead_known` with what the memory estimate read from the mesh files: their
    /// triangles, whether one has vertex colours, and whether one's texture coordinates will
    /// be read by maps (`MemoryEstimate::textured`): a textured upload's pipelines are others.
    pub fn prepare_ahead_estimated(
        &mut self,
        scene: &Scene,
        settings: &RenderSettings,
        estimate: &crate::gpu::budget::MemoryEstimate,
    ) -> Result<Option<PipelineKey>> {
        let known = crate::gpu::plan::Known {
            triangles: Some(estimate.triangles),
            file_colors: estimate.vertex_colors,
            file_uvs: estimate.textured,
            file_maps: estimate.file_maps,
        };
        self.prepare_ahead_with(scene, settings, known)
    }

    fn prepare_ahead_with(
        &mut self,
        scene: &Scene,
        settings: &RenderSettings,
        known: crate::gpu::plan::Known,
    ) -> Result<Option<PipelineKey>> {
        let Some(key) = RenderPlan::ahead(&self.caps, scene, settings, &self.options, known)?
        else {
            return Ok(None);
        };
        if !self.pipelines.contains_key(&key) {
            let pipeline = pipelines::graphics(&self.device, &self.layouts, self.cache.raw, &key)?;
            self.ahead = Some((key, pipeline.from_cache));
            self.pipelines.insert(key, pipeline);
        }
        Ok(Some(key))
    }

    /// Whether a render with `settings` has the host read its pixels in place from a linear,
    /// host-visible target instead of copying them into a readback buffer
    /// (`RenderOptions::readback`); an error where `Readback::InPlace` cannot be honoured.
    pub fn reads_in_place(&self, settings: &RenderSettings) -> Result<bool> {
        super::frame::reads_in_place(&self.device, &self.frame_settings(settings))
    }

    /// How this renderer renders (`RenderOptions`).
    pub fn options(&self) -> &RenderOptions {
        &self.options
    }

    /// Renders from now on as `options` say; pipelines and targets already built are kept
    /// for when they are asked for again. Frames in flight are not affected.
    pub fn set_options(&mut self, options: RenderOptions) {
        self.options = options;
    }

    fn frame_settings(&self, settings: &RenderSettings) -> FrameSettings {
        FrameSettings { settings: *settings, options: self.options }
    }

    /// Which pipeline the last render (or `prepare`) used, and whether it was built for it.
    pub fn explanation(&self) -> Option<Explanation> {
        self.explanation
    }

    /// What became of the pipeline cache file when the renderer started.
    pub fn pipeline_cache_status(&self) -> &CacheStatus {
        &self.cache.status
    }

    /// Writes the pipeline cache to its folder (nothing without one).
    pub fn save_pipeline_cache(&self) -> Result<()> {
        self.cache.save()
    }

    /// How many graphics pipelines this renderer holds.
    pub fn pipeline_count(&self) -> usize {
        self.pipelines.len()
    }

    /// Drops every cached pipeline (they are rebuilt on next use), once no frame in flight
    /// uses them.
    pub fn forget_pipelines(&mut self) {
        let _ = self.wait_all();
        self.pipelines.clear();
        self.shadow_pass = None;
        self.shadow_cutouts = None;
        self.floors.clear();
    }

    /// Renders, waits for the frame and says what it cost.
    pub fn render_with_stats(
        &mut self,
        scene: &mut GpuScene,
        settings: &RenderSettings,
    ) -> Result<(RenderedImage, FrameStats)> {
        let ticket = self.submit(scene, settings)?;
        self.wait(ticket)
    }

    /// Submits a frame of `scene` and returns at once with its ticket: `wait` or `wait_into`
    /// collects the image, `is_done` polls. With `frames_in_flight` of N, N frames may be in
    /// flight; submitting another first waits for the oldest (whose image, if not collected,
    /// is lost: its ticket expires). `scene` may be updated and submitted again meanwhile.
    ///
    /// ```
    /// use vkshade::glam::DVec3;
    /// use vkshade::{ColorFormat, Light, Material, Object, RenderSettings, Renderer, RendererDesc, Scene, ShadingModel, Shape};
    ///
    /// # fn main() -> vkshade::Result<()> {
    /// let sphere = Object::shape(Shape::Sphere { radius: 1.0, segments: 16, rings: 8 }, Material::default());
    /// let mut scene = Scene::new(vec![Light::point(DVec3::new(2.0, 2.0, 2.0), DVec3::ONE, DVec3::ONE)], vec![sphere]);
    /// (scene.output.width, scene.output.height) = (32, 24);
    /// let mut renderer = Renderer::new(&RendererDesc { frames_in_flight: 2, ..RendererDesc::default() })?;
    /// let mut uploaded = renderer.upload(&scene, &[ShadingModel::Phong])?;
    /// let mut settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
    /// settings.shading.model = ShadingModel::Phong;
    /// let mut pixels = vec![0u8; 32 * 24 * 4];
    /// let first = renderer.submit(&mut uploaded, &settings)?;
    /// scene.lights[0].position.x = -2.0; // the next frame's light, without a new upload
    /// renderer.update(&mut uploaded, &scene)?;
    /// let second = renderer.submit(&mut uploaded, &settings)?;
    /// renderer.wait_into(first, &mut pixels)?;
    /// let lit_right = pixels.clone();
    /// renderer.wait_into(second, &mut pixels)?;
    /// assert_ne!(lit_right, pixels, "the light moved between the two frames");
    /// # Ok(())
    /// # }
    /// ```
    pub fn submit(&mut self, scene: &mut GpuScene, settings: &RenderSettings) -> Result<Ticket> {
        // SAFETY: no external image or semaphore.
        let submitted = unsafe { self.submit_frame(scene, settings, None) };
        self.device.note(submitted)
    }

    /// `submit`, into the host readback or, with `external`, into a caller's image with
    /// semaphores.
    ///
    /// # Safety
    /// `external`, if given, is as `render_to_image` requires.
    unsafe fn submit_frame(
        &mut self,
        scene: &mut GpuScene,
        settings: &RenderSettings,
        external: Option<(ExternalCopy, &[vk::Semaphore], &[vk::Semaphore])>,
    ) -> Result<Ticket> {
        let start = std::time::Instant::now();
        let slot = self.next_slot;
        // The slot's last frame is finished before anything of it is reused.
        self.slots[slot].retire()?;
        let plan = self.prepare_plan(scene, settings)?;
        let key = plan.key;
        let view_proj = camera::view_projection(&settings.camera, settings.width, settings.height);
        let frame =
            GpuFrame::new(view_proj, settings.camera.eye, scene.ambient, scene.light_counts);
        scene.slot(&self.device, &self.layouts, slot)?.frame.write(0, bytes_of(&frame))?;
        let frame = self.frame_settings(settings);
        let flat = crate::gpu::variant_of(settings.shading.model).needs_flat_buffers();
        crate::gpu::small_triangles::prepare(scene, &self.device, slot, &frame, view_proj, flat)?;
        let Some(pipeline) = self.pipelines.get(&key) else {
            return Err(Error::internal("the pipeline of a render is missing"));
        };
        let list_pipelines = match &plan.list_keys {
            Ok(keys) => Some(
                keys.iter()
                    .map(|k| self.pipelines.get(k))
                    .collect::<Option<Vec<&Pipeline>>>()
                    .ok_or(Error::internal("the pipeline of a light list is missing"))?,
            ),
            Err(_) => None,
        };
        let shadow_pass = match (&scene.shadow_desc, &self.shadow_pass) {
            (Some(_), Some(pipeline)) => Some(pipeline),
            (None, _) => None,
            (Some(_), None) => return Err(Error::internal("the shadow pipeline is missing")),
        };
        let shadow_passes = plan.shadow_passes;
        let shadow_cutouts = match (shadow_pass, key.textured && scene.textures.any_cut_out()) {
            (Some(_), true) => Some(
                self.shadow_cutouts
                    .as_ref()
                    .ok_or(Error::internal("the cut-out shadow pipelines are missing"))?,
            ),
            _ => None,
        };
        let content = PassContent::Scene {
            scene,
            slot,
            pipeline,
            list_pipelines,
            shadow_pass,
            shadow_cutouts,
            texture_filter: settings.shading.texture_filter,
            layouts: &self.layouts,
            model: settings.shading.model,
            depth_test: key.depth_test,
        };
        self.serial += 1;
        let serial = self.serial;
        // SAFETY: what the frame names outlives its use by the GPU: the slot's targets and
        // queries are replaced only after `retire` waits; pipelines go only after `wait_all`
        // (forget_pipelines, Drop); the scene's slot buffers are rewritten only when this slot
        // is reused (after `retire`), and so are its shadow maps (one set per slot),
        // the meshes it draws are held by the slot until it is retired (an update may let
        // them go), and a scene submitted here waits for the device when dropped; `external`
        // per this function's contract.
        let (copy, wait, signal) = match external {
            Some((copy, wait, signal)) => (Some(copy), wait, signal),
            None => (None, &[][..], &[][..]),
        };
        // A frame rendered straight into the engine's image renders through a view of it, kept
        // by the slot until the frame is done.
        let copy = match copy {
            Some(c) if c.direct => {
                // SAFETY: the image is valid, of this device and `format`, per this function's
                // contract.
                let view = unsafe { ExternalView::new(&self.device, c.image, c.format)? };
                Some((c, Some(view)))
            }
            Some(c) => Some((c, None)),
            None => None,
        };
        unsafe {
            self.slots[slot].submit_to(
                &self.device,
                &frame,
                &content,
                (start, serial, shadow_passes),
                copy,
                wait,
                signal,
            )?
        };
        scene.shadows_drawn(slot);
        scene.submitted_async = true;
        scene.frames += 1;
        self.next_slot = (slot + 1) % self.slots.len();
        Ok(Ticket { renderer: self.id, slot, serial })
    }

    /// Waits for a submitted frame and returns its image and what it cost.
    pub fn wait(&mut self, ticket: Ticket) -> Result<(RenderedImage, FrameStats)> {
        let device = self.device.clone();
        let collected = self.slot_of(ticket).and_then(|s| s.collect(&device, ticket.serial));
        device.note(collected)
    }

    /// Waits for a submitted frame and copies its pixels into `pixels`, which must hold
    /// exactly width x height x the format's bytes per pixel (RGBA8, or RGBA f32 in the
    /// machine's byte order): no allocation per frame.
    pub fn wait_into(&mut self, ticket: Ticket, pixels: &mut [u8]) -> Result<FrameStats> {
        let device = self.device.clone();
        let collected =
            self.slot_of(ticket).and_then(|s| s.collect_into(&device, ticket.serial, pixels, None));
        device.note(collected)
    }

    /// `wait_into`, and the frame's depth (`RenderedImage::depth`: view-space distances, one
    /// per pixel) into `depth`, which must hold exactly width x height values: a frame
    /// rendered with `RenderSettings::depth` and one sample, else an error. No allocation.
    pub fn wait_into_with_depth(
        &mut self,
        ticket: Ticket,
        pixels: &mut [u8],
        depth: &mut [f32],
    ) -> Result<FrameStats> {
        let device = self.device.clone();
        let collected = self
            .slot_of(ticket)
            .and_then(|s| s.collect_into(&device, ticket.serial, pixels, Some(depth)));
        device.note(collected)
    }

    /// Whether a submitted frame has finished on the GPU (its `wait` will not block).
    pub fn is_done(&self, ticket: Ticket) -> Result<bool> {
        self.owns_ticket(ticket)?;
        let slot = self
            .slots
            .get(ticket.slot)
            .ok_or(Error::internal("a ticket beyond the frame slots"))?;
        self.device.note(slot.is_done(ticket.serial))
    }

    /// Makes this renderer behave as after a lost device, for testing an engine's recovery
    /// (lavapipe cannot lose its device): waits for the device to be idle, then every later
    /// call that would use it returns `ErrorKind::DeviceLost`, as after a real loss.
    #[doc(hidden)]
    pub fn simulate_device_loss(&self) {
        // SAFETY: a valid device; idle, nothing of it is in use when its objects are dropped.
        let _ = unsafe { self.device.raw.device_wait_idle() };
        self.device.mark_lost();
    }

    /// How many times this renderer has submitted work and waited for it on the calling
    /// thread: the staged copies of its uploads and updates (one submission for every 16 MiB
    /// of staging, whatever the number of meshes; none where the host writes the device's
    /// memory in place). Frames go through their frame slots and add none.
    pub fn blocking_submissions(&self) -> u64 {
        self.device.blocking_submissions()
    }

    /// How many frames this renderer keeps in flight.
    pub fn frames_in_flight(&self) -> usize {
        self.slots.len()
    }

    /// Waits for every frame in flight (their images stay collectable).
    pub fn wait_all(&mut self) -> Result<()> {
        self.device.alive()?;
        let waited = self.slots.iter_mut().try_for_each(FrameSlot::wait);
        self.device.note(waited)
    }

    fn slot_of(&mut self, ticket: Ticket) -> Result<&mut FrameSlot> {
        self.owns_ticket(ticket)?;
        self.slots.get_mut(ticket.slot).ok_or(Error::internal("a ticket beyond the frame slots"))
    }

    /// An error unless this renderer gave `ticket`.
    fn owns_ticket(&self, ticket: Ticket) -> Result<()> {
        self.device.alive()?;
        match ticket.renderer == self.id {
            true => Ok(()),
            false => Err(Error::misuse("ticket", "a ticket of another renderer")),
        }
    }

    /// An error unless this renderer uploaded `scene`: its buffers and descriptor sets are
    /// another renderer's (perhaps of another device) otherwise.
    fn owns(&self, scene: &GpuScene) -> Result<()> {
        self.device.alive()?;
        match scene.renderer == self.id {
            true => Ok(()),
            false => Err(Error::misuse(
                "scene",
                "a GpuScene uploaded by another renderer (upload the scene with this one)",
            )),
        }
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        // Frames in flight use the pipelines and layouts dropped after this; the workers use
        // the pipeline cache.
        let _ = self.wait_all();
        self.compiling.join();
    }
}

// A renderer and its uploads may move to another thread (an engine's render thread): they
// are Send. Their methods take `&mut self` for anything that records or submits; sharing one
// between threads needs the caller's own lock (a `Renderer` is Sync too: its `&self` methods
// only read).
const _: () = {
    const fn send_and_sync<T: Send + Sync>() {}
    send_and_sync::<Renderer>();
    send_and_sync::<GpuScene>();
    send_and_sync::<crate::model::Scene>();
    send_and_sync::<crate::model::RenderedImage>();
};
