//! The renderer: created once for a device, it uploads scenes and renders them into images in
//! memory, as often as asked. The frame is ordered here and nowhere else:
//!
//! 1. shadows only: one depth pass per shadowed light into the shadow maps, then a barrier;
//! 2. the targets go to attachment layouts (contents discarded: they are cleared);
//! 3. one dynamic-rendering pass draws every object, resolving MSAA into a single-sample image;
//! 4. the final image is copied to a host-visible buffer, made visible to the host, and read.
//!
//! Pipelines are built on first use and kept per `PipelineKey`; the render targets are kept
//! while the size, format and sample count stay the same. Drop order: pipelines, targets,
//! layout, then the device (and with it the allocator and the instance).

use ash::vk;
use glam::DVec3;
use std::collections::HashMap;
use std::sync::Arc;

use crate::camera;
use crate::error::{Error, Result};
use crate::gpu_scene::GpuScene;
use crate::gpu_types::{bytes_of, DrawPush, GpuFrame};
use crate::mesh::Mesh;
use crate::scene::{Camera, Scene, Shading, ShadingModel};
use crate::vulkan::barrier::{self, Transition};
use crate::vulkan::buffer::{Buffer, BufferDesc};
use crate::vulkan::conv;
pub use crate::vulkan::conv::ColorFormat;
use crate::vulkan::device::{Device, DeviceInfo};
use crate::vulkan::image::{Image, ImageDesc};
use crate::vulkan::instance::Instance;
use crate::vulkan::pipeline::{self, Pipeline, PipelineKey, PipelineLayout, PUSH_STAGES};
use crate::vulkan::pipeline_cache::{CacheStatus, PipelineCache};
use crate::vulkan::query::QueryPool;

/// How to create a renderer.
#[derive(Clone, Debug, Default)]
pub struct RendererDesc {
    /// A device index or part of its name (as `vkshade info` lists them); None: the best.
    pub device: Option<String>,
    /// Enable the Khronos validation layer (an error if it is not installed).
    pub validation: bool,
    /// A folder whose `pipelines.bin` persists the pipeline cache between runs (see
    /// `save_pipeline_cache`); None: pipelines are cached for this process only.
    pub pipeline_cache: Option<std::path::PathBuf>,
}

/// What one render call draws: the scene's own settings, overridable one by one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    pub width: u32,
    pub height: u32,
    pub samples: u32,
    pub background: DVec3,
    pub camera: Camera,
    pub shading: Shading,
    pub format: ColorFormat,
    /// Use the general pipeline that handles every effect from uniforms, instead of one
    /// specialized to the scene's feature key (for comparison).
    pub uber: bool,
    /// Where flat shading evaluates its one colour per triangle (the same value either way).
    pub flat_evaluation: FlatEvaluation,
}

/// Where flat shading evaluates the equation for a triangle: in its provoking vertex (once),
/// or in each of its fragments with the triangle's centroid and face normal as flat inputs
/// (the same value, evaluated as often as the triangle has fragments).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum FlatEvaluation {
    /// Per fragment only where that is cheaper: on a CPU device (llvmpipe's vertex stage
    /// evaluates the equation several times more slowly than its fragment stage) and for a
    /// mesh of more than one triangle per two pixels; per vertex everywhere else. (Measured on
    /// lavapipe at 1024 x 1024: per vertex is faster at 262k triangles, per fragment at 1M.)
    #[default]
    Auto,
    PerVertex,
    PerFragment,
}

/// `FlatEvaluation::Auto` goes per fragment when triangles x this exceed the pixels.
pub const FLAT_PER_FRAGMENT_RATIO: u64 = 2;

/// Which pipeline the last render used and why: for `vkshade render --explain`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Explanation {
    pub feature_key: crate::features::FeatureKey,
    pub pipeline: PipelineKey,
    /// False: found among the pipelines this renderer had already built.
    pub built_now: bool,
    /// When built now: whether the pipeline cache supplied it (None: the driver gave no
    /// creation feedback).
    pub from_cache: Option<bool>,
}

impl RenderSettings {
    pub fn new(scene: &Scene, format: ColorFormat) -> Self {
        RenderSettings {
            width: scene.output.width,
            height: scene.output.height,
            samples: scene.output.samples,
            background: scene.output.background,
            camera: scene.camera,
            shading: scene.shading,
            format,
            uber: false,
            flat_evaluation: FlatEvaluation::Auto,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum Pixels {
    /// RGBA, 8 bits a channel, as the UNORM target stored them.
    Unorm8(Vec<u8>),
    /// RGBA, linear and unclamped.
    Float32(Vec<f32>),
}

/// An image in memory, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderedImage {
    pub width: u32,
    pub height: u32,
    pub pixels: Pixels,
}

impl RenderedImage {
    /// The pixel at column x, row y as floats (8-bit values divided by 255).
    pub fn pixel(&self, x: u32, y: u32) -> [f32; 4] {
        let i = 4 * (y as usize * self.width as usize + x as usize);
        match &self.pixels {
            Pixels::Unorm8(p) => [0, 1, 2, 3].map(|c| p[i + c] as f32 / 255.0),
            Pixels::Float32(p) => [p[i], p[i + 1], p[i + 2], p[i + 3]],
        }
    }
}

struct Targets {
    key: (u32, u32, ColorFormat, u32),
    color: Image,
    resolve: Option<Image>,
    depth: Image,
    readback: Buffer,
}

/// What one frame cost. GPU time comes from timestamps around the whole command buffer
/// (shadow passes, the pass and the copy to the host buffer); wall time covers recording,
/// submission, the wait and the copy of the pixels into memory.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameStats {
    pub gpu_ms: Option<f64>,
    pub wall_ms: f64,
    /// Fragment-shader invocations (pipelineStatisticsQuery), if the device counts them.
    pub fragments: Option<u64>,
    /// Shadow-map passes recorded (one per shadowed light; 0 for a scene without).
    pub shadow_passes: u32,
}

pub struct Renderer {
    pipelines: HashMap<PipelineKey, Pipeline>,
    /// Built on the first render of a scene with shadows.
    shadow_pass: Option<Pipeline>,
    floors: HashMap<(ColorFormat, u32), Pipeline>,
    targets: Option<Targets>,
    explanation: Option<Explanation>,
    timestamps: Option<QueryPool>,
    fragments: Option<QueryPool>,
    cache: PipelineCache,
    layout: PipelineLayout,
    device: Arc<Device>,
}

impl Renderer {
    pub fn new(desc: &RendererDesc) -> Result<Renderer> {
        let instance = Instance::new(desc.validation)?;
        let device = Device::new(instance, desc.device.as_deref())?;
        let layout = PipelineLayout::new(&device)?;
        let cache = PipelineCache::open(&device, desc.pipeline_cache.as_deref())?;
        let chosen = &device.info.candidates[device.info.choice.index];
        let timestamps =
            if chosen.timestamp_bits > 0 { Some(QueryPool::timestamps(&device)?) } else { None };
        let fragments = if chosen.pipeline_statistics {
            Some(QueryPool::fragment_invocations(&device)?)
        } else {
            None
        };
        Ok(Renderer {
            pipelines: HashMap::new(),
            shadow_pass: None,
            floors: HashMap::new(),
            targets: None,
            explanation: None,
            timestamps,
            fragments,
            cache,
            layout,
            device,
        })
    }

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

    /// Builds every object's mesh on the CPU and uploads the scene, for every variant.
    pub fn upload(&self, scene: &Scene) -> Result<GpuScene> {
        let meshes = crate::mesh::scene_meshes(scene)?;
        self.upload_meshes(scene, &meshes)
    }

    /// Uploads what `models` read and nothing more: for flat shading alone no vertex normals
    /// are computed and no normal buffer is made; without flat, none of flat shading's
    /// buffers (its provoking-vertex triangles and corner attributes). Rendering a variant the
    /// upload was not made for is an error.
    pub fn upload_for(&self, scene: &Scene, models: &[ShadingModel]) -> Result<GpuScene> {
        let normals = models.iter().any(|&m| m != ShadingModel::Flat);
        let meshes = crate::mesh::scene_meshes_with(scene, normals)?;
        self.upload_meshes_for(scene, &meshes, models)
    }

    /// Uploads a scene whose meshes are already built (one per object, in order), for every
    /// variant their normals allow.
    pub fn upload_meshes(&self, scene: &Scene, meshes: &[Mesh]) -> Result<GpuScene> {
        self.upload_meshes_for(scene, meshes, &[ShadingModel::Flat])
    }

    /// Uploads built meshes with flat shading's buffers only if `models` has flat (vertex
    /// normals are uploaded where the meshes have them).
    pub fn upload_meshes_for(
        &self,
        scene: &Scene,
        meshes: &[Mesh],
        models: &[ShadingModel],
    ) -> Result<GpuScene> {
        let flat = models.contains(&ShadingModel::Flat);
        if meshes.len() != scene.objects.len() {
            return Err(Error::setting(
                "meshes",
                format!("{} meshes for {} objects", meshes.len(), scene.objects.len()),
            ));
        }
        GpuScene::new(&self.device, &self.layout, scene, meshes, flat)
    }

    /// The sample counts the device can render `format` with (colour and depth together).
    pub fn sample_counts(&self, format: ColorFormat) -> Vec<u32> {
        let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC;
        // SAFETY: a query on the renderer's physical device.
        let properties = unsafe {
            self.device.instance.raw.get_physical_device_image_format_properties(
                self.device.physical,
                conv::color_format(format),
                vk::ImageType::TYPE_2D,
                vk::ImageTiling::OPTIMAL,
                usage,
                vk::ImageCreateFlags::empty(),
            )
        };
        let format_counts =
            properties.map(|p| p.sample_counts).unwrap_or(vk::SampleCountFlags::TYPE_1);
        conv::sample_counts(format_counts & self.device.sample_counts())
    }

    /// The largest width and height a target may have.
    pub fn max_size(&self) -> (u32, u32) {
        let l = &self.device.info.limits;
        (
            l.max_image_dimension2_d.min(l.max_framebuffer_width),
            l.max_image_dimension2_d.min(l.max_framebuffer_height),
        )
    }

    /// Whether the device can honour the settings; the error's key is `width`, `height` or
    /// `samples`.
    pub fn check(&self, settings: &RenderSettings) -> Result<()> {
        let (max_width, max_height) = self.max_size();
        for (key, value, max) in
            [("width", settings.width, max_width), ("height", settings.height, max_height)]
        {
            if value == 0 || value > max {
                return Err(Error::setting(
                    key,
                    format!("{value} is outside 1..={max}, the device's limit"),
                ));
            }
        }
        let counts = self.sample_counts(settings.format);
        if !counts.contains(&settings.samples) {
            let list: Vec<String> = counts.iter().map(u32::to_string).collect();
            return Err(Error::setting(
                "samples",
                format!(
                    "{} samples are not supported by this device; it has {}",
                    settings.samples,
                    list.join(", ")
                ),
            ));
        }
        Ok(())
    }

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
        self.check(settings)?;
        let shading = settings.shading;
        let features = if settings.uber { None } else { Some(scene.features) };
        let key = PipelineKey {
            model: shading.model,
            specular: shading.specular,
            interpolation: shading.interpolation,
            cull: shading.cull,
            two_sided: shading.two_sided,
            format: settings.format,
            samples: settings.samples,
            features,
            shadows: scene.features.shadows,
            flat_per_fragment: shading.model == ShadingModel::Flat
                && self.flat_per_fragment(scene, settings),
        };
        let built_now = !self.pipelines.contains_key(&key);
        let mut from_cache = None;
        if built_now {
            let pipeline = pipeline::graphics(&self.device, &self.layout, self.cache.raw, &key)?;
            from_cache = pipeline.from_cache;
            self.pipelines.insert(key, pipeline);
        }
        if key.shadows && self.shadow_pass.is_none() {
            self.shadow_pass =
                Some(pipeline::shadow_pass(&self.device, &self.layout, self.cache.raw)?);
        }
        self.ensure_targets(settings)?;
        let feature_key = crate::features::FeatureKey::new(scene.features, settings);
        self.explanation = Some(Explanation { feature_key, pipeline: key, built_now, from_cache });
        Ok(key)
    }

    /// Whether flat shading evaluates per fragment for this scene and these settings.
    fn flat_per_fragment(&self, scene: &GpuScene, settings: &RenderSettings) -> bool {
        match settings.flat_evaluation {
            FlatEvaluation::PerVertex => false,
            FlatEvaluation::PerFragment => true,
            FlatEvaluation::Auto => {
                let cpu = self.device.info.candidates[self.device.info.choice.index].device_type
                    == vk::PhysicalDeviceType::CPU;
                let pixels = settings.width as u64 * settings.height as u64;
                cpu && scene.triangle_count.saturating_mul(FLAT_PER_FRAGMENT_RATIO) > pixels
            }
        }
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

    /// Drops every cached pipeline (they are rebuilt on next use).
    pub fn forget_pipelines(&mut self) {
        self.pipelines.clear();
        self.shadow_pass = None;
        self.floors.clear();
    }

    /// Renders and says what the frame cost.
    pub fn render_with_stats(
        &mut self,
        scene: &mut GpuScene,
        settings: &RenderSettings,
    ) -> Result<(RenderedImage, FrameStats)> {
        let start = std::time::Instant::now();
        if let (ShadingModel::Flat, Some(why)) = (settings.shading.model, &scene.flat_unsupported) {
            return Err(Error::setting("shading", why.clone()));
        }
        if settings.shading.model != ShadingModel::Flat && !scene.has_normals {
            return Err(Error::setting(
                "shading",
                format!("{:?} shading needs vertex normals; this scene was uploaded for flat shading only", settings.shading.model),
            ));
        }
        let key = self.prepare(scene, settings)?;

        let view_proj = camera::view_projection(&settings.camera, settings.width, settings.height);
        let frame =
            GpuFrame::new(view_proj, settings.camera.eye, scene.ambient, scene.light_counts);
        scene.frame.write(0, bytes_of(&frame))?;

        let (Some(pipeline), Some(targets)) = (self.pipelines.get(&key), self.targets.as_ref())
        else {
            return Err(Error::setting("pipeline", "internal: pipeline or targets missing"));
        };
        let device = &self.device.raw;
        let layout = self.layout.get(key.shadows);
        let scene_ref = &*scene;
        let shadow_pass = match (&scene.shadows, &self.shadow_pass) {
            (Some(maps), Some(pipeline)) => Some((maps, pipeline)),
            (None, _) => None,
            (Some(_), None) => {
                return Err(Error::setting("pipeline", "internal: shadow pipeline missing"))
            }
        };
        let (image, mut stats) = self.frame(
            targets,
            settings,
            start,
            |cmd| {
                if let Some((maps, pipeline)) = shadow_pass {
                    // SAFETY: the pipeline and the scene are borrowed until the wait ends.
                    unsafe { record_shadow_passes(device, cmd, layout, pipeline, scene_ref, maps) };
                }
            },
            // SAFETY: as above.
            |cmd| unsafe { draw_scene(device, cmd, layout, pipeline, scene_ref, settings) },
        )?;
        stats.shadow_passes = scene.shadow_map_count();
        Ok((image, stats))
    }

    /// The physical floor at these settings' size, format and samples: a clear, two
    /// screen-covering triangles of one colour, and the readback, measured like a frame.
    pub fn render_floor(
        &mut self,
        settings: &RenderSettings,
    ) -> Result<(RenderedImage, FrameStats)> {
        let start = std::time::Instant::now();
        self.check(settings)?;
        let key = (settings.format, settings.samples);
        if !self.floors.contains_key(&key) {
            let pipeline = pipeline::floor(
                &self.device,
                &self.layout,
                self.cache.raw,
                settings.format,
                settings.samples,
            )?;
            self.floors.insert(key, pipeline);
        }
        self.ensure_targets(settings)?;
        let (Some(pipeline), Some(targets)) = (self.floors.get(&key), self.targets.as_ref()) else {
            return Err(Error::setting("pipeline", "internal: floor pipeline or targets missing"));
        };
        let device = &self.device.raw;
        self.frame(
            targets,
            settings,
            start,
            |_| {},
            |cmd| {
                // SAFETY: the pipeline is borrowed until the wait ends.
                unsafe {
                    device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw);
                    device.cmd_draw(cmd, 6, 1, 0, 0);
                }
            },
        )
    }

    /// One measured frame: queries, `before_pass` (outside any pass), the pass with
    /// `in_pass` recorded inside it, the readback; then the pixels and the statistics.
    fn frame(
        &self,
        targets: &Targets,
        settings: &RenderSettings,
        start: std::time::Instant,
        before_pass: impl FnOnce(vk::CommandBuffer),
        in_pass: impl FnOnce(vk::CommandBuffer),
    ) -> Result<(RenderedImage, FrameStats)> {
        let device = &self.device.raw;
        let queries =
            Queries { timestamps: self.timestamps.as_ref(), fragments: self.fragments.as_ref() };
        self.device.submit_and_wait(|cmd| {
            // SAFETY: the targets and query pools are borrowed for the duration of this call,
            // which waits for the GPU.
            unsafe {
                queries.start(device, cmd);
                // Begun before the shadow passes: they have no fragment shader, so the count
                // is the main pass's. (lavapipe 22.3 also crashes when a statistics query
                // begins after a compute dispatch; vkshade records none.)
                queries.begin_fragments(device, cmd);
                before_pass(cmd);
                begin_pass(device, cmd, targets, settings);
                in_pass(cmd);
                device.cmd_end_rendering(cmd);
                queries.end_fragments(device, cmd);
                record_readback(device, cmd, targets, settings);
                queries.end(device, cmd);
            }
        })?;
        let image = read_pixels(targets, settings)?;
        let stats = queries.stats(&self.device, start)?;
        Ok((image, stats))
    }

    fn ensure_targets(&mut self, settings: &RenderSettings) -> Result<()> {
        let key = (settings.width, settings.height, settings.format, settings.samples);
        if self.targets.as_ref().is_some_and(|t| t.key == key) {
            return Ok(());
        }
        // Free the old targets before allocating new ones.
        self.targets = None;
        let format = conv::color_format(settings.format);
        let samples = conv::sample_count(settings.samples).unwrap_or(vk::SampleCountFlags::TYPE_1);
        let (w, h) = (settings.width, settings.height);
        let single = vk::SampleCountFlags::TYPE_1;
        let color = Image::new(&self.device, &ImageDesc::color_target(format, w, h, samples))?;
        let resolve = if samples == single {
            None
        } else {
            let mut desc = ImageDesc::color_target(format, w, h, single);
            desc.name = "resolved colour target".into();
            Some(Image::new(&self.device, &desc)?)
        };
        let depth = Image::new(&self.device, &ImageDesc::depth_target(w, h, samples))?;
        let bytes = w as u64 * h as u64 * conv::bytes_per_pixel(settings.format);
        let readback = Buffer::new(&self.device, &BufferDesc::readback("readback", bytes))?;
        self.targets = Some(Targets { key, color, resolve, depth, readback });
        Ok(())
    }
}

/// Binds the scene's set 0 and, for a scene with shadows, its set 1 (`layout` is then the
/// shadowed layout).
///
/// # Safety
/// `cmd` is recording; every handle is alive until the submission completes.
unsafe fn bind_sets(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    point: vk::PipelineBindPoint,
    layout: vk::PipelineLayout,
    scene: &GpuScene,
) {
    let mut sets = vec![scene.descriptors.raw];
    if let Some(maps) = &scene.shadows {
        sets.push(maps.set);
    }
    // SAFETY: per the function's contract.
    unsafe { device.cmd_bind_descriptor_sets(cmd, point, layout, 0, &sets, &[]) };
}

/// One depth-only pass per shadowed light into its layer of the shadow maps, then the maps
/// made readable to every lighting stage.
///
/// # Safety
/// As for `bind_sets`, outside any pass; `layout` is the shadowed layout.
unsafe fn record_shadow_passes(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    layout: vk::PipelineLayout,
    pipeline: &Pipeline,
    scene: &GpuScene,
    maps: &crate::vulkan::shadow::ShadowMaps,
) {
    let Some(indices) = scene.any_indices() else { return };
    let extent = vk::Extent2D { width: maps.size, height: maps.size };
    let area = vk::Rect2D { offset: vk::Offset2D::default(), extent };
    let viewport = vk::Viewport {
        x: 0.0,
        y: 0.0,
        width: maps.size as f32,
        height: maps.size as f32,
        min_depth: 0.0,
        max_depth: 1.0,
    };
    let clear =
        vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 1.0, stencil: 0 } };
    // SAFETY: per the function's contract.
    unsafe {
        barrier::transition(
            device,
            cmd,
            &[Transition::shadow_maps_to_attachment(maps.image.raw, maps.layers)],
        );
        for (layer, &view) in maps.layer_views.iter().enumerate() {
            let depth = vk::RenderingAttachmentInfo::default()
                .image_view(view)
                .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::STORE)
                .clear_value(clear);
            let rendering = vk::RenderingInfo::default()
                .render_area(area)
                .layer_count(1)
                .depth_attachment(&depth);
            device.cmd_begin_rendering(cmd, &rendering);
            device.cmd_set_viewport(cmd, 0, &[viewport]);
            device.cmd_set_scissor(cmd, 0, &[area]);
            device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw);
            bind_sets(device, cmd, vk::PipelineBindPoint::GRAPHICS, layout, scene);
            device.cmd_bind_vertex_buffers(cmd, 0, &[scene.positions.raw], &[0]);
            draw_objects(device, cmd, layout, indices, scene, |draw| DrawPush {
                object_index: draw.object_index,
                shadow_layer: layer as u32,
                ..DrawPush::default()
            });
            device.cmd_end_rendering(cmd);
        }
        barrier::transition(
            device,
            cmd,
            &[Transition::shadow_maps_to_sampled(maps.image.raw, maps.layers)],
        );
    }
}

/// Transitions the targets and begins dynamic rendering with the background and far depth
/// cleared, the viewport and scissor set.
///
/// # Safety
/// As for `bind_sets`.
unsafe fn begin_pass(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    targets: &Targets,
    settings: &RenderSettings,
) {
    let mut transitions = vec![
        Transition::to_color_attachment(targets.color.raw),
        Transition::to_depth_attachment(targets.depth.raw),
    ];
    if let Some(resolve) = &targets.resolve {
        transitions.push(Transition::to_color_attachment(resolve.raw));
    }
    let bg = settings.background.as_vec3();
    let clear_color =
        vk::ClearValue { color: vk::ClearColorValue { float32: [bg.x, bg.y, bg.z, 1.0] } };
    // Reversed Z: the far plane is 0.
    let clear_depth =
        vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 0.0, stencil: 0 } };
    let mut color = vk::RenderingAttachmentInfo::default()
        .image_view(targets.color.view)
        .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(vk::AttachmentStoreOp::STORE)
        .clear_value(clear_color);
    if let Some(resolve) = &targets.resolve {
        color = color
            .store_op(vk::AttachmentStoreOp::DONT_CARE)
            .resolve_mode(vk::ResolveModeFlags::AVERAGE)
            .resolve_image_view(resolve.view)
            .resolve_image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL);
    }
    let colors = [color];
    let depth = vk::RenderingAttachmentInfo::default()
        .image_view(targets.depth.view)
        .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
        .load_op(vk::AttachmentLoadOp::CLEAR)
        .store_op(vk::AttachmentStoreOp::DONT_CARE)
        .clear_value(clear_depth);
    let extent = vk::Extent2D { width: settings.width, height: settings.height };
    let area = vk::Rect2D { offset: vk::Offset2D::default(), extent };
    let rendering = vk::RenderingInfo::default()
        .render_area(area)
        .layer_count(1)
        .color_attachments(&colors)
        .depth_attachment(&depth);
    let viewport = vk::Viewport {
        x: 0.0,
        y: 0.0,
        width: extent.width as f32,
        height: extent.height as f32,
        min_depth: 0.0,
        max_depth: 1.0,
    };
    // SAFETY: per the function's contract.
    unsafe {
        barrier::transition(device, cmd, &transitions);
        device.cmd_begin_rendering(cmd, &rendering);
        device.cmd_set_viewport(cmd, 0, &[viewport]);
        device.cmd_set_scissor(cmd, 0, &[area]);
    }
}

/// # Safety
/// As for `bind_sets`, between `begin_pass` and the end of rendering.
unsafe fn draw_scene(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    layout: vk::PipelineLayout,
    pipeline: &Pipeline,
    scene: &GpuScene,
    settings: &RenderSettings,
) {
    let flat = settings.shading.model == ShadingModel::Flat;
    // The variant's vertex streams and triangles (render_with_stats checked that the upload
    // has them).
    let (streams, indices) = match (flat, &scene.flat, &scene.normals, &scene.indices) {
        (true, Some(f), _, _) => ([scene.positions.raw, f.corners.raw], &f.indices),
        (false, _, Some(normals), Some(indices)) => ([scene.positions.raw, normals.raw], indices),
        _ => return,
    };
    // SAFETY: per the function's contract.
    unsafe {
        device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw);
        bind_sets(device, cmd, vk::PipelineBindPoint::GRAPHICS, layout, scene);
        device.cmd_bind_vertex_buffers(cmd, 0, &streams, &[0, 0]);
        draw_objects(device, cmd, layout, indices, scene, |draw| DrawPush {
            object_index: draw.object_index,
            material: draw.material,
            ..DrawPush::default()
        });
    }
}

/// Binds the index buffer and draws every object with the push constants `push` gives it.
///
/// # Safety
/// As for `draw_scene`, with a graphics pipeline and the vertex buffers bound.
unsafe fn draw_objects(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    layout: vk::PipelineLayout,
    indices: &Buffer,
    scene: &GpuScene,
    push: impl Fn(&crate::gpu_scene::Draw) -> DrawPush,
) {
    // SAFETY: per the function's contract.
    unsafe {
        device.cmd_bind_index_buffer(cmd, indices.raw, 0, vk::IndexType::UINT32);
        for draw in scene.draws.iter().filter(|d| d.index_count > 0) {
            device.cmd_push_constants(cmd, layout, PUSH_STAGES, 0, bytes_of(&push(draw)));
            device.cmd_draw_indexed(
                cmd,
                draw.index_count,
                1,
                draw.first_index,
                draw.vertex_offset,
                0,
            );
        }
    }
}

/// The frame's query pools, where the device has them.
struct Queries<'a> {
    timestamps: Option<&'a QueryPool>,
    fragments: Option<&'a QueryPool>,
}

impl Queries<'_> {
    /// # Safety
    /// `cmd` is recording, outside a render pass; the pools live until the submission ends.
    unsafe fn start(&self, device: &ash::Device, cmd: vk::CommandBuffer) {
        // SAFETY: per the function's contract.
        unsafe {
            for pool in [self.timestamps, self.fragments].into_iter().flatten() {
                device.cmd_reset_query_pool(cmd, pool.raw, 0, pool.count);
            }
            if let Some(pool) = self.timestamps {
                device.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::TOP_OF_PIPE, pool.raw, 0);
            }
        }
    }

    /// # Safety
    /// As for `start`.
    unsafe fn begin_fragments(&self, device: &ash::Device, cmd: vk::CommandBuffer) {
        if let Some(pool) = self.fragments {
            // SAFETY: per the function's contract.
            unsafe { device.cmd_begin_query(cmd, pool.raw, 0, vk::QueryControlFlags::empty()) };
        }
    }

    /// # Safety
    /// After `begin_fragments`, outside the pass.
    unsafe fn end_fragments(&self, device: &ash::Device, cmd: vk::CommandBuffer) {
        if let Some(pool) = self.fragments {
            // SAFETY: per the function's contract.
            unsafe { device.cmd_end_query(cmd, pool.raw, 0) };
        }
    }

    /// # Safety
    /// As for `start`, last in the command buffer.
    unsafe fn end(&self, device: &ash::Device, cmd: vk::CommandBuffer) {
        if let Some(pool) = self.timestamps {
            // SAFETY: per the function's contract.
            unsafe {
                device.cmd_write_timestamp2(cmd, vk::PipelineStageFlags2::ALL_COMMANDS, pool.raw, 1)
            };
        }
    }

    fn stats(&self, device: &Device, start: std::time::Instant) -> Result<FrameStats> {
        let gpu_ms = match self.timestamps {
            Some(pool) => {
                let t = pool.results()?;
                let bits = device.info.candidates[device.info.choice.index].timestamp_bits;
                let mask = if bits >= 64 { u64::MAX } else { (1u64 << bits) - 1 };
                let ticks = t[1].wrapping_sub(t[0]) & mask;
                Some(ticks as f64 * device.info.limits.timestamp_period as f64 / 1e6)
            }
            None => None,
        };
        let fragments = match self.fragments {
            Some(pool) => Some(pool.results()?[0]),
            None => None,
        };
        Ok(FrameStats {
            gpu_ms,
            wall_ms: start.elapsed().as_secs_f64() * 1e3,
            fragments,
            shadow_passes: 0,
        })
    }
}

/// # Safety
/// As for `bind_sets`.
unsafe fn record_readback(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    targets: &Targets,
    settings: &RenderSettings,
) {
    let image = targets.resolve.as_ref().unwrap_or(&targets.color);
    let region = vk::BufferImageCopy::default()
        .image_subresource(vk::ImageSubresourceLayers {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            mip_level: 0,
            base_array_layer: 0,
            layer_count: 1,
        })
        .image_extent(vk::Extent3D { width: settings.width, height: settings.height, depth: 1 });
    // SAFETY: per the function's contract.
    unsafe {
        barrier::transition(device, cmd, &[Transition::color_to_transfer_src(image.raw)]);
        device.cmd_copy_image_to_buffer(
            cmd,
            image.raw,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            targets.readback.raw,
            &[region],
        );
        barrier::memory(device, cmd, barrier::TRANSFER_WRITE, barrier::HOST_READ);
    }
}

fn read_pixels(targets: &Targets, settings: &RenderSettings) -> Result<RenderedImage> {
    let count = settings.width as usize
        * settings.height as usize
        * conv::bytes_per_pixel(settings.format) as usize;
    let bytes = targets.readback.read()?;
    let bytes = bytes
        .get(..count)
        .ok_or_else(|| Error::setting("readback", "buffer smaller than the image"))?;
    let pixels = match settings.format {
        ColorFormat::Unorm8 => Pixels::Unorm8(bytes.to_vec()),
        ColorFormat::Float32 => Pixels::Float32(
            bytes.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect(),
        ),
    };
    Ok(RenderedImage { width: settings.width, height: settings.height, pixels })
}
