//! One frame's commands, in order, recorded through the safe `vulkan::command::Recorder`:
//!
//! 1. the queries are reset and the start timestamp written;
//! 2. shadows only: one depth pass per shadow layer into the shadow maps, then a barrier;
//! 3. the targets go to attachment layouts (contents discarded: they are cleared);
//! 4. one dynamic-rendering pass draws every object, resolving MSAA into a single-sample image;
//! 5. the final image is copied to a host-visible buffer and made visible to the host, or,
//!    where it is itself linear and host-visible (`Readback`), only made visible;
//! 6. the end timestamp is written.
//!
//! The render targets live here too: kept by the renderer while the size, format and sample
//! count stay the same, freed before new ones are made.

use ash::vk;
use std::sync::Arc;

use super::conv;
use super::mesh_block::MeshBlock;
use super::options::{FrameSettings, Readback};
use super::pipelines::Layouts;
use super::types::DrawPush;
use super::uploaded::{Draw, GpuScene};
use crate::error::Setting;
use crate::error::{Error, Result};
use crate::model::{Alpha, ColorFormat, Pixels, RenderedImage, ShadingModel};
use crate::vulkan::barrier::{self, Transition};
use crate::vulkan::buffer::{Buffer, BufferDesc};
use crate::vulkan::device::Device;
use crate::vulkan::image::{Image, ImageDesc, MappedRows};
use crate::vulkan::pipeline::{Pipeline, PipelineLayout};
use crate::vulkan::query::QueryPool;
use crate::vulkan::recorder::{AttachmentView, ColorAttachment, DepthAttachment, Recorder};

mod draw;
use draw::{draw_objects, draw_scene, plain_parts, Streams};

/// What a frame slot's targets are made for: size, format, samples, whether depth is read
/// back, and how the colour is.
pub(crate) type TargetKey = (u32, u32, ColorFormat, u32, bool, Readback);

/// The colour (and, with MSAA, resolve) and depth targets and the host readback buffer.
pub(crate) struct Targets {
    pub key: TargetKey,
    pub color: Image,
    pub resolve: Option<Image>,
    pub depth: Image,
    /// Where the colour is copied for the host; None where the host reads the final image in
    /// place (`Readback::InPlace`: it is linear and host-visible).
    pub readback: Option<Buffer>,
    /// Where depth is read back (single-sample targets only; the depth target itself is
    /// then readable).
    pub depth_readback: Option<Buffer>,
}

/// Whether the final image of a render with `settings` is read in place (`Readback`).
pub(crate) fn reads_in_place(device: &Device, settings: &FrameSettings) -> Result<bool> {
    let format = conv::color_format(settings.format);
    let possible = || device.renders_to_linear(format, settings.width, settings.height);
    match settings.options.readback {
        Readback::Copy => Ok(false),
        Readback::Auto => Ok(device.info.device_type == vk::PhysicalDeviceType::CPU && possible()),
        Readback::InPlace if possible() => Ok(true),
        Readback::InPlace => Err(Error::unsupported(
            Setting::Readback,
            format!(
                "this device cannot render to a linear {} x {} image for the host to read in place; use Readback::Copy",
                settings.width, settings.height
            ),
        )),
    }
}

impl Targets {
    pub fn new(device: &Arc<Device>, settings: &FrameSettings) -> Result<Targets> {
        let key = Self::key_of(settings);
        let format = conv::color_format(settings.format);
        let samples = conv::sample_flags(settings.samples);
        let (w, h) = (settings.width, settings.height);
        let single = vk::SampleCountFlags::TYPE_1;
        let in_place = reads_in_place(device, settings)?;
        let mut color_desc = ImageDesc::color_target(format, w, h, samples);
        color_desc.host_readable = in_place && samples == single;
        let color = Image::new(device, &color_desc)?;
        let resolve = if samples == single {
            None
        } else {
            let mut desc = ImageDesc::color_target(format, w, h, single);
            desc.name = "resolved colour target".into();
            desc.host_readable = in_place;
            Some(Image::new(device, &desc)?)
        };
        let readable = settings.depth && samples == single;
        let depth_desc = if readable {
            ImageDesc::readable_depth(w, h)
        } else {
            ImageDesc::depth_target(w, h, samples)
        };
        let depth = Image::new(device, &depth_desc)?;
        let depth_readback = if readable {
            Some(Buffer::new(
                device,
                &BufferDesc::readback("depth readback", w as u64 * h as u64 * 4),
            )?)
        } else {
            None
        };
        let bytes = w as u64 * h as u64 * settings.format.bytes_per_pixel();
        let readback = match in_place {
            true => None,
            false => Some(Buffer::new(device, &BufferDesc::readback("readback", bytes))?),
        };
        Ok(Targets { key, color, resolve, depth, readback, depth_readback })
    }

    /// What the targets are made for: size, format, samples, whether depth is read back, and
    /// how the colour is.
    pub fn key_of(settings: &FrameSettings) -> TargetKey {
        let s = settings;
        (s.width, s.height, s.format, s.samples, s.depth, s.options.readback)
    }

    /// The last frame's colour as the host sees it: `row(y)` for each row, or all of them at
    /// once where they are packed.
    fn with_pixels<T>(
        &self,
        settings: &FrameSettings,
        read: impl FnOnce(Rows<'_>) -> Result<T>,
    ) -> Result<T> {
        let row_bytes = settings.width as usize * settings.format.bytes_per_pixel() as usize;
        let count = row_bytes * settings.height as usize;
        match &self.readback {
            Some(buffer) => {
                let bytes = buffer.read()?.get(..count).ok_or_else(|| {
                    Error::internal("the readback buffer is smaller than the image")
                })?;
                read(Rows::Packed(bytes))
            }
            None => {
                let rows = self.final_image().mapped_rows(settings.format.bytes_per_pixel())?;
                match rows.packed() {
                    Some(bytes) if bytes.len() == count => read(Rows::Packed(bytes)),
                    _ => read(Rows::Pitched(rows)),
                }
            }
        }
    }

    /// The single-sample depth image that is read back, when depth is.
    fn readable_depth(&self) -> Option<&Image> {
        self.depth_readback.as_ref().map(|_| &self.depth)
    }

    /// The last frame's depth as view-space distances (see `RenderedImage::depth`): the
    /// reversed-Z depth d of `model::camera::projection` is z = b / (d + a).
    pub fn read_depth(&self, settings: &FrameSettings) -> Result<Option<Vec<f32>>> {
        if self.depth_readback.is_none() {
            return Ok(None);
        }
        let mut depth = vec![0.0; settings.width as usize * settings.height as usize];
        self.copy_depth(settings, &mut depth)?;
        Ok(Some(depth))
    }

    /// `read_depth` into `out` (exactly one value per pixel); false where depth was not read
    /// back (`out` untouched).
    pub fn copy_depth(&self, settings: &FrameSettings, out: &mut [f32]) -> Result<bool> {
        let Some(buffer) = &self.depth_readback else { return Ok(false) };
        let bytes = buffer.read()?;
        let bytes = bytes.get(..out.len() * 4).ok_or_else(|| {
            Error::internal("the depth readback buffer is smaller than the image")
        })?;
        let (n, f) = (settings.camera.near, settings.camera.far);
        let (a, b) = (n / (f - n), n * f / (f - n));
        for (z, d) in out.iter_mut().zip(bytes.chunks_exact(4)) {
            let d = f32::from_le_bytes([d[0], d[1], d[2], d[3]]) as f64;
            *z = (b / (d.max(0.0) + a)) as f32;
        }
        Ok(true)
    }

    /// The single-sample image the frame ends in.
    fn final_image(&self) -> &Image {
        self.resolve.as_ref().unwrap_or(&self.color)
    }

    /// Copies the last frame's pixels into `out` (exactly as long as the image).
    pub fn copy_pixels(&self, settings: &FrameSettings, out: &mut [u8]) -> Result<()> {
        self.with_pixels(settings, |rows| rows.copy_to(out))?;
        if super::alpha::straight(settings) {
            super::alpha::straighten_bytes(settings.format, out);
        }
        Ok(())
    }

    /// The pixels of the last frame.
    pub fn read_pixels(&self, settings: &FrameSettings) -> Result<RenderedImage> {
        let count = settings.width as usize
            * settings.height as usize
            * settings.format.bytes_per_pixel() as usize;
        let mut pixels = match settings.format {
            ColorFormat::Unorm8 => {
                Pixels::Unorm8(self.with_pixels(settings, |rows| rows.to_vec(count))?)
            }
            // Straight from the mapped rows into the floats: through a byte vector first, the
            // RGBA32F floor at 1024² spent 22 ms on the host after the device's 10.
            ColorFormat::Float32 => {
                Pixels::Float32(self.with_pixels(settings, |rows| rows.to_f32_vec(count / 4))?)
            }
        };
        if super::alpha::straight(settings) {
            super::alpha::straighten(&mut pixels);
        }
        let depth = self.read_depth(settings)?;
        Ok(RenderedImage { width: settings.width, height: settings.height, pixels, depth })
    }
}

/// A frame's pixels where the host reads them: packed rows, or a linear image's rows with
/// their pitch.
enum Rows<'a> {
    Packed(&'a [u8]),
    Pitched(MappedRows<'a>),
}

impl Rows<'_> {
    /// The first `count` bytes, rows packed, in a new vector (no zeroing first).
    fn to_vec(&self, count: usize) -> Result<Vec<u8>> {
        let short = || Error::internal("the pixels read back are fewer than the image's");
        match self {
            Rows::Packed(bytes) => Ok(bytes.get(..count).ok_or_else(short)?.to_vec()),
            Rows::Pitched(rows) => {
                let mut out = Vec::with_capacity(count);
                let mut y = 0;
                while out.len() < count {
                    out.extend_from_slice(rows.row(y).ok_or_else(short)?);
                    y += 1;
                }
                Ok(out)
            }
        }
    }

    /// The first `count` floats (little-endian, as the device stores them), rows packed.
    fn to_f32_vec(&self, count: usize) -> Result<Vec<f32>> {
        let short = || Error::internal("the pixels read back are fewer than the image's");
        fn floats(bytes: &[u8]) -> impl Iterator<Item = f32> + '_ {
            bytes.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        }
        let mut out = Vec::with_capacity(count);
        match self {
            Rows::Packed(bytes) => out.extend(floats(bytes.get(..count * 4).ok_or_else(short)?)),
            Rows::Pitched(rows) => {
                let mut y = 0;
                while out.len() < count {
                    let row = rows.row(y).ok_or_else(short)?;
                    let take = (count - out.len()).min(row.len() / 4);
                    out.extend(floats(&row[..take * 4]));
                    y += 1;
                }
            }
        }
        Ok(out)
    }

    fn copy_to(&self, out: &mut [u8]) -> Result<()> {
        let short = || Error::internal("the pixels read back are fewer than the image's");
        match self {
            Rows::Packed(bytes) => {
                out.copy_from_slice(bytes.get(..out.len()).ok_or_else(short)?);
            }
            Rows::Pitched(rows) => {
                let width = rows.row(0).map_or(0, <[u8]>::len).max(1);
                for (y, line) in out.chunks_exact_mut(width).enumerate() {
                    line.copy_from_slice(rows.row(y).ok_or_else(short)?);
                }
            }
        }
        Ok(())
    }
}

/// The frame's query pools, where the device has them.
pub(crate) struct Queries<'a> {
    pub timestamps: Option<&'a QueryPool>,
    pub invocations: Option<&'a QueryPool>,
}

impl<'a> Queries<'a> {
    /// Outside any pass, first in the command buffer.
    pub fn start(&self, recorder: &mut Recorder<'a>) -> Result<()> {
        for pool in [self.timestamps, self.invocations].into_iter().flatten() {
            recorder.reset_queries(pool);
        }
        if let Some(pool) = self.timestamps {
            recorder.write_timestamp(pool, vk::PipelineStageFlags2::TOP_OF_PIPE, 0)?;
        }
        Ok(())
    }

    /// Begun before the shadow passes: they have no fragment shader, so the fragment count is
    /// the main pass's (their vertices are counted too).
    pub fn begin_invocations(&self, recorder: &mut Recorder<'a>) {
        if let Some(pool) = self.invocations {
            recorder.begin_query(pool);
        }
    }

    pub fn end_invocations(&self, recorder: &mut Recorder<'a>) {
        if let Some(pool) = self.invocations {
            recorder.end_query(pool);
        }
    }

    /// Last in the command buffer.
    pub fn end(&self, recorder: &mut Recorder<'a>) -> Result<()> {
        if let Some(pool) = self.timestamps {
            recorder.write_timestamp(pool, vk::PipelineStageFlags2::ALL_COMMANDS, 1)?;
        }
        Ok(())
    }

    /// The frame's GPU time and its vertex- and fragment-shader invocations, waiting for them.
    pub fn results(&self, device: &Device) -> Result<(Option<f64>, Option<[u64; 2]>)> {
        let gpu_ms = match self.timestamps {
            Some(pool) => {
                let t = pool.results()?;
                let bits = device.info.chosen().map_or(64, |c| c.timestamp_bits);
                let mask = if bits >= 64 { u64::MAX } else { (1u64 << bits) - 1 };
                let ticks = t[1].wrapping_sub(t[0]) & mask;
                Some(ticks as f64 * device.info.limits.timestamp_period as f64 / 1e6)
            }
            None => None,
        };
        let invocations = match self.invocations {
            Some(pool) => match pool.results()?[..] {
                [vertices, fragments, ..] => Some([vertices, fragments]),
                _ => None,
            },
            None => None,
        };
        Ok((gpu_ms, invocations))
    }
}

/// What the main pass draws.
pub(crate) enum PassContent<'a> {
    /// A scene with its variant's pipeline (and the shadow pass where it has shadows).
    Scene {
        scene: &'a GpuScene,
        /// The frame slot whose scene buffers (frame uniform, lights, objects) it reads.
        slot: usize,
        pipeline: &'a Pipeline,
        /// With light culling, each light list's pipeline (`GpuScene::light_lists`, list 0's
        /// is `pipeline`): each draw is drawn with its list's, the light block bound at its
        /// list. None: every draw with `pipeline` and the full list.
        list_pipelines: Option<Vec<&'a Pipeline>>,
        shadow_pass: Option<&'a Pipeline>,
        /// The shadow pass of draws with a cut-out (for Gouraud's and Phong's texture stream,
        /// and for flat's), where the scene has shadows and a cut-out.
        shadow_cutouts: Option<&'a [Pipeline; 2]>,
        /// The filter whose texture sets the cut-out shadow pass binds.
        texture_filter: crate::model::TextureFilter,
        layouts: &'a Layouts,
        model: ShadingModel,
        /// Whether the pass has a depth attachment and tests it (`PipelineKey::depth_test`).
        depth_test: bool,
    },
    /// The floor: two screen-covering triangles.
    Floor { pipeline: &'a Pipeline },
}

/// A caller's image that receives the frame instead of the host readback.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ExternalCopy {
    pub image: ash::vk::Image,
    pub before: ash::vk::ImageLayout,
    pub after: ash::vk::ImageLayout,
    /// The target's format is not the render's: blitted (converted), not copied.
    pub convert: bool,
    /// Rendered straight into the target (its format the render's, COLOR_ATTACHMENT usage):
    /// no copy at all.
    pub direct: bool,
    /// The target's format.
    pub format: ash::vk::Format,
}

/// Records the whole frame into `recorder` (steps 1 to 6 of the module's list); with
/// `external`, step 5 copies into the caller's image instead of the host buffer.
///
/// # Safety
/// `external`, if given, satisfies `Recorder::copy_to_external`'s contract.
pub(crate) unsafe fn record<'a>(
    recorder: &mut Recorder<'a>,
    queries: &Queries<'a>,
    targets: &'a Targets,
    settings: &FrameSettings,
    content: &PassContent<'a>,
    external: Option<(ExternalCopy, Option<ash::vk::ImageView>)>,
) -> Result<u64> {
    queries.start(recorder)?;
    queries.begin_invocations(recorder);
    if let PassContent::Scene {
        scene,
        shadow_pass: Some(pipeline),
        shadow_cutouts,
        texture_filter,
        layouts,
        ..
    } = content
    {
        let slot = content_slot(content);
        if scene.shadow_redraw(slot) {
            let cutouts = shadow_cutouts.map(|p| (p, *texture_filter));
            record_shadow_passes(recorder, layouts, (pipeline, cutouts), scene, slot)?;
        }
    }
    let depth_test = matches!(content, PassContent::Scene { depth_test: true, .. });
    // Rendering straight into the engine's image: its view is the pass's colour attachment,
    // or with MSAA its resolve attachment.
    let direct = external.and_then(|(e, view)| view.map(|v| (e, v)));
    if let Some((e, _)) = direct {
        // SAFETY: per this function's contract (`external` as `copy_to_external` requires).
        unsafe { recorder.external_layout(e.image, true, e.before, e.after) };
    }
    begin_main_pass(recorder, targets, settings, depth_test, direct.map(|(_, view)| view));
    let triangles = match content {
        PassContent::Scene { scene, slot, pipeline, list_pipelines, layouts, model, .. } => {
            let pipelines = (*pipeline, list_pipelines.as_deref());
            draw_scene(recorder, layouts, pipelines, scene, *slot, *model, settings)?
        }
        PassContent::Floor { pipeline } => {
            recorder.bind_pipeline(pipeline);
            recorder.draw(6);
            2
        }
    };
    recorder.end_rendering();
    queries.end_invocations(recorder);
    let image = targets.final_image();
    if let Some((e, _)) = direct {
        // SAFETY: as above.
        unsafe { recorder.external_layout(e.image, false, e.before, e.after) };
        queries.end(recorder)?;
        return Ok(triangles);
    }
    if let Some((e, _)) = external {
        recorder.transition(&[Transition::color_to_transfer_src(image)]);
        // SAFETY: per this function's contract.
        unsafe {
            recorder.copy_to_external(
                image,
                e.image,
                e.before,
                e.after,
                settings.width,
                settings.height,
                e.convert,
            )
        };
        queries.end(recorder)?;
        return Ok(triangles);
    }
    match &targets.readback {
        // The host reads the linear target itself once the frame's fence has signalled.
        None => recorder.transition(&[Transition::color_to_host_read(image)]),
        Some(readback) => {
            recorder.transition(&[Transition::color_to_transfer_src(image)]);
            recorder.copy_image_to_buffer(image, readback, settings.width, settings.height);
        }
    }
    if let (Some(depth), Some(buffer), true) =
        (targets.readable_depth(), &targets.depth_readback, depth_test)
    {
        recorder.transition(&[Transition::depth_to_transfer_src(depth)]);
        recorder.copy_depth_to_buffer(depth, buffer, settings.width, settings.height);
    }
    recorder.memory_barrier(barrier::TRANSFER_WRITE, barrier::HOST_READ);
    queries.end(recorder)?;
    Ok(triangles)
}

/// The frame slot whose scene buffers a pass reads.
fn content_slot(content: &PassContent) -> usize {
    match content {
        PassContent::Scene { slot, .. } => *slot,
        PassContent::Floor { .. } => 0,
    }
}

/// Binds the scene's set 0, its light block at light list `list`, and, for a scene with
/// shadows, its set 1 (`layout` is then the shadowed layout).
fn bind_sets<'a>(
    recorder: &mut Recorder<'a>,
    layout: &'a PipelineLayout,
    scene: &'a GpuScene,
    slot: usize,
    list: usize,
) -> Result<()> {
    let state = scene.slots.get(slot).ok_or(Error::internal("a frame slot the scene lacks"))?;
    let offset = scene.light_lists.lists.get(list).map_or(0, |l| l.offset);
    let offset = u32::try_from(offset)
        .map_err(|_| Error::internal("a light list beyond 4 GiB into its buffer"))?;
    let mut sets = vec![&state.descriptors];
    if let Some(shadows) = &state.shadows {
        sets.push(&shadows.set);
    }
    recorder.bind_descriptor_sets(layout, &sets, &[offset]);
    Ok(())
}

/// One depth-only pass per shadow layer, then the maps made readable to every lighting stage.
/// With `cutouts`, the draws whose material has a cut-out are drawn by its pipelines (the
/// texture stream's, then flat's, whichever the mesh has), their maps' set for the filter
/// bound: what the cut-out removes casts no shadow.
fn record_shadow_passes<'a>(
    recorder: &mut Recorder<'a>,
    layouts: &'a Layouts,
    (pipeline, cutouts): (&'a Pipeline, Option<(&'a [Pipeline; 2], crate::model::TextureFilter)>),
    scene: &'a GpuScene,
    slot: usize,
) -> Result<()> {
    let state = scene.slots.get(slot).ok_or(Error::internal("a frame slot the scene lacks"))?;
    let Some(shadows) = &state.shadows else {
        return Ok(());
    };
    let maps = &shadows.maps;
    let layout = &layouts.shadowed;
    recorder.transition(&[Transition::shadow_maps_to_attachment(&maps.image, maps.layers)]);
    for layer in 0..maps.layer_views.len() as u32 {
        let depth = DepthAttachment::ShadowLayer { maps, layer, clear: 1.0 };
        recorder.begin_rendering(maps.size, maps.size, None, depth);
        recorder.bind_pipeline(pipeline);
        bind_sets(recorder, layout, scene, slot, 0)?;
        let push = |draw: &Draw| DrawPush {
            object_index: draw.object_index,
            shadow_layer: layer,
            ..DrawPush::default()
        };
        let streams = |block: &'a MeshBlock| {
            block.any_indices().map(|indices| Streams {
                first: &block.positions,
                second: None,
                third: None,
                fourth: None,
                indices,
            })
        };
        let cut_out = |draw: &Draw| {
            cutouts.is_some()
                && scene.textures.cut_out(draw.maps)
                && scene.blocks.get(draw.block as usize).is_some_and(|b| b.has_uvs)
        };
        let solid = |draw: &Draw| !cut_out(draw);
        let parts = plain_parts(solid, |_: &mut Recorder<'a>, _, _| Ok(()), &push);
        draw_objects(recorder, layout, streams, scene, None, parts)?;
        if let Some((pipelines, filter)) = cutouts {
            record_cut_outs(recorder, layouts, pipelines, filter, scene, slot, (&cut_out, &push))?;
        }
        recorder.end_rendering();
    }
    recorder.transition(&[Transition::shadow_maps_to_sampled(&maps.image, maps.layers)]);
    Ok(())
}

/// What gives a draw its push constants.
type PushOf<'p> = dyn Fn(&Draw) -> DrawPush + 'p;

/// The shadow layer's draws with a cut-out: with Gouraud's and Phong's texture stream where
/// the upload has it, else flat's (an upload has one or both for every mesh), each draw's maps
/// bound. Anisotropic filters read the trilinear set: the cut-out is read at level 0, where a
/// sampler's anisotropy has no footprint to follow.
fn record_cut_outs<'a>(
    recorder: &mut Recorder<'a>,
    layouts: &'a Layouts,
    pipelines: &'a [Pipeline; 2],
    filter: crate::model::TextureFilter,
    scene: &'a GpuScene,
    slot: usize,
    (keep, push): (&dyn Fn(&Draw) -> bool, &PushOf),
) -> Result<()> {
    let filter = match filter.anisotropy() {
        Some(_) => crate::model::TextureFilter::Trilinear,
        None => filter,
    };
    let layout = &layouts.shadowed_textured;
    let own = scene.blocks.iter().all(|b| b.uvs.is_some() && b.indices.is_some());
    let stream = move |block: &'a MeshBlock| match (own, &block.flat) {
        (true, _) => Some((block.uvs.as_ref()?, block.indices.as_ref()?)),
        (false, Some(flat)) => Some((flat.uvs.as_ref()?, &flat.indices)),
        (false, None) => None,
    };
    let streams = |block: &'a MeshBlock| {
        stream(block).map(|(uvs, indices)| Streams {
            first: &block.positions,
            second: Some(uvs),
            third: None,
            fourth: None,
            indices,
        })
    };
    recorder.bind_pipeline(&pipelines[usize::from(!own)]);
    bind_sets(recorder, layout, scene, slot, 0)?;
    let mut bound = None;
    let maps = |recorder: &mut Recorder<'a>, index: usize, _: Option<u32>| {
        let at = scene.draws.get(index).map_or(0, |d| d.maps);
        if bound != Some(at) {
            let maps = scene.textures.maps.get(at as usize);
            let maps = maps.ok_or(Error::internal("a draw's texture maps are not uploaded"))?;
            let set = maps.1.set(filter, None)?;
            recorder.bind_set_at(layout, 2, set);
            bound = Some(at);
        }
        Ok(())
    };
    draw_objects(recorder, layout, streams, scene, None, plain_parts(keep, maps, push))?;
    Ok(())
}

/// Transitions the targets and begins the pass with the background and far depth cleared.
fn begin_main_pass<'a>(
    recorder: &mut Recorder<'a>,
    targets: &'a Targets,
    settings: &FrameSettings,
    depth_test: bool,
    direct: Option<ash::vk::ImageView>,
) {
    let multisampled = targets.resolve.is_some();
    let mut transitions = Vec::with_capacity(3);
    if direct.is_none() || multisampled {
        transitions.push(Transition::to_color_attachment(&targets.color));
    }
    if depth_test {
        transitions.push(Transition::to_depth_attachment(&targets.depth));
    }
    if let (Some(resolve), None) = (&targets.resolve, direct) {
        transitions.push(Transition::to_color_attachment(resolve));
    }
    recorder.transition(&transitions);
    // Premultiplied and straight alpha clear to (0, 0, 0, 0): a resolved edge is then a c
    // exactly, the covered samples' colours summed over all (straight divides by a later).
    let clear = match (settings.transparent_background, settings.alpha) {
        (false, _) => settings.background.as_vec3().extend(1.0),
        (true, Alpha::Blended) => settings.background.as_vec3().extend(0.0),
        (true, Alpha::Premultiplied | Alpha::Straight) => glam::Vec4::ZERO,
    };
    let own = |image| AttachmentView::Own(image);
    let (image, resolve) = match (direct, multisampled) {
        (None, _) => (own(&targets.color), targets.resolve.as_ref().map(own)),
        (Some(view), false) => (AttachmentView::External(view), None),
        (Some(view), true) => (own(&targets.color), Some(AttachmentView::External(view))),
    };
    let color = ColorAttachment { image, clear: clear.to_array(), resolve };
    // Reversed Z: the far plane is 0.
    let depth = match depth_test {
        true => DepthAttachment::Image {
            image: &targets.depth,
            clear: 0.0,
            keep: targets.depth_readback.is_some(),
            resolve: None,
        },
        false => DepthAttachment::None,
    };
    recorder.begin_rendering(settings.width, settings.height, Some(color), depth);
}
