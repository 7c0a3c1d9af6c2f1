//! Frames in flight: each frame slot of a renderer has its own command buffer and fence, render
//! targets, readback buffer and queries (and each upload has, per slot, its own frame uniform,
//! lights and objects), so that while the GPU renders one frame the host records, submits and
//! reads back another. `Renderer::submit` gives a `Ticket`; `Renderer::wait` and `wait_into`
//! collect the image through its slot (`wait_into` into the caller's buffer, with no
//! allocation), `is_done` polls.

use std::time::Instant;

use super::frame::{self, ExternalCopy, PassContent, Queries, Targets};
use super::options::FrameSettings;
use super::stats::FrameStats;
use crate::error::{Error, Result, Setting};
use crate::model::RenderedImage;
use crate::vulkan::device::Device;
use crate::vulkan::query::QueryPool;
use crate::vulkan::recorder::FrameCommands;

/// A submitted frame, to collect with `Renderer::wait` or `wait_into` of the renderer that
/// gave it (another renderer refuses it: `ErrorKind::Misuse`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[must_use = "a submitted frame's image is collected with Renderer::wait"]
pub struct Ticket {
    pub(crate) renderer: u64,
    pub(crate) slot: usize,
    pub(crate) serial: u64,
}

/// What a slot's submitted frame needs to be collected.
struct Pending {
    serial: u64,
    settings: FrameSettings,
    start: Instant,
    shadow_passes: u32,
    triangles: u64,
    /// Rendered into a caller's image (`Renderer::submit_to_image`): nothing to read back.
    into_image: bool,
    target: super::stats::TargetWrite,
}

/// One frame in flight's own resources. Dropping it waits for its frame.
pub(crate) struct FrameSlot {
    commands: FrameCommands,
    targets: Option<Targets>,
    timestamps: Option<QueryPool>,
    invocations: Option<QueryPool>,
    pending: Option<Pending>,
    /// The meshes the slot's frame draws, held until it is retired: an update may let them go
    /// while the frame is in flight.
    kept: Vec<std::sync::Arc<super::mesh_block::MeshBlock>>,
    /// The texture maps the slot's frame binds, held as the meshes are.
    kept_maps: Vec<std::sync::Arc<super::textures::GpuMaps>>,
    /// The view of the engine's image the slot's frame renders into (`TargetWrite::Direct`),
    /// destroyed once the frame is done (after `commands`, which waits for it on drop).
    external_view: Option<ExternalView>,
}

/// A view of an engine's image, made for a frame that renders into it; destroyed on drop.
pub(crate) struct ExternalView {
    device: std::sync::Arc<Device>,
    pub view: ash::vk::ImageView,
}

impl ExternalView {
    /// A 2D colour view of `image` (one level, one layer, as `TargetImage` promises).
    ///
    /// # Safety
    /// `image` is a valid image of `device` of `format`.
    pub unsafe fn new(
        device: &std::sync::Arc<Device>,
        image: ash::vk::Image,
        format: ash::vk::Format,
    ) -> Result<ExternalView> {
        use crate::error::VkResultExt;
        let info = ash::vk::ImageViewCreateInfo::default()
            .image(image)
            .view_type(ash::vk::ImageViewType::TYPE_2D)
            .format(format)
            .subresource_range(crate::vulkan::image::subresource_range(
                ash::vk::ImageAspectFlags::COLOR,
            ));
        // SAFETY: per this function's contract.
        let view = unsafe { device.raw.create_image_view(&info, None) }.vk("vkCreateImageView")?;
        Ok(ExternalView { device: device.clone(), view })
    }
}

impl Drop for ExternalView {
    fn drop(&mut self) {
        // SAFETY: the frame that used the view is done (its slot waited before dropping it).
        unsafe { self.device.raw.destroy_image_view(self.view, None) };
    }
}

impl FrameSlot {
    pub fn new(device: &std::sync::Arc<Device>) -> Result<FrameSlot> {
        let chosen = device.info.chosen();
        let timestamps = match chosen.is_some_and(|c| c.timestamp_bits > 0) {
            true => Some(QueryPool::timestamps(device)?),
            false => None,
        };
        let invocations = match chosen.is_some_and(|c| c.pipeline_statistics) {
            true => Some(QueryPool::invocations(device)?),
            false => None,
        };
        Ok(FrameSlot {
            commands: FrameCommands::new(device)?,
            targets: None,
            timestamps,
            invocations,
            pending: None,
            kept: Vec::new(),
            kept_maps: Vec::new(),
            external_view: None,
        })
    }

    /// Waits for the slot's frame, if one is in flight, and forgets it (its ticket expires).
    pub fn retire(&mut self) -> Result<()> {
        self.commands.wait()?;
        self.pending = None;
        self.kept.clear();
        self.kept_maps.clear();
        self.external_view = None;
        Ok(())
    }

    /// Targets of this size, format and samples (the old ones freed first). The slot's frame
    /// must be retired.
    pub fn ensure_targets(
        &mut self,
        device: &std::sync::Arc<Device>,
        settings: &FrameSettings,
    ) -> Result<()> {
        let key = Targets::key_of(settings);
        if self.targets.as_ref().is_some_and(|t| t.key == key) {
            return Ok(());
        }
        self.commands.wait()?;
        self.targets = None;
        self.targets = Some(Targets::new(device, settings)?);
        Ok(())
    }

    /// Records and submits a frame into this slot.
    ///
    /// # Safety
    /// As `FrameCommands::submit`: what `content` names outlives the frame's use by the GPU.
    pub unsafe fn submit(
        &mut self,
        device: &std::sync::Arc<Device>,
        settings: &FrameSettings,
        content: &PassContent,
        start: Instant,
        serial: u64,
        shadow_passes: u32,
    ) -> Result<()> {
        // SAFETY: per this function's contract, with no external image.
        unsafe {
            self.submit_to(
                device,
                settings,
                content,
                (start, serial, shadow_passes),
                None,
                &[],
                &[],
            )
        }
    }

    /// `submit`, into a caller's image instead of the host readback, with semaphores.
    ///
    /// # Safety
    /// As `submit`, and `external` as `Recorder::copy_to_external` requires, the semaphores as
    /// `FrameCommands::submit_with` requires.
    #[allow(clippy::too_many_arguments, reason = "a frame's parts, each needed once")]
    pub unsafe fn submit_to(
        &mut self,
        device: &std::sync::Arc<Device>,
        settings: &FrameSettings,
        content: &PassContent,
        (start, serial, shadow_passes): (Instant, u64, u32),
        external: Option<(ExternalCopy, Option<ExternalView>)>,
        wait: &[ash::vk::Semaphore],
        signal: &[ash::vk::Semaphore],
    ) -> Result<()> {
        self.ensure_targets(device, settings)?;
        // The slot's last frame is done (retired by the caller): its view can go.
        let (external, view) = match external {
            Some((copy, view)) => (Some(copy), view),
            None => (None, None),
        };
        self.external_view = view;
        let direct = self.external_view.as_ref().map(|v| v.view);
        let Some(targets) = self.targets.as_ref() else {
            return Err(Error::internal("a frame slot has no targets"));
        };
        let queries = match settings.options.statistics {
            true => Queries {
                timestamps: self.timestamps.as_ref(),
                invocations: self.invocations.as_ref(),
            },
            false => Queries { timestamps: None, invocations: None },
        };
        // SAFETY: per this function's contract; the targets and queries are the slot's, kept
        // until it is retired.
        let mut triangles = 0;
        unsafe {
            self.commands.submit_with(
                |recorder| {
                    let into = external.map(|e| (e, direct));
                    triangles =
                        frame::record(recorder, &queries, targets, settings, content, into)?;
                    Ok(())
                },
                wait,
                signal,
            )?
        };
        let into_image = external.is_some();
        let target = match external {
            None => super::stats::TargetWrite::Host,
            Some(_) if direct.is_some() => super::stats::TargetWrite::Direct,
            Some(e) if e.convert => super::stats::TargetWrite::Converted,
            Some(_) => super::stats::TargetWrite::Copied,
        };
        self.pending = Some(Pending {
            serial,
            settings: *settings,
            start,
            shadow_passes,
            triangles,
            into_image,
            target,
        });
        self.kept.clear();
        self.kept_maps.clear();
        if let PassContent::Scene { scene, .. } = content {
            self.kept.extend(scene.blocks.iter().cloned());
            self.kept_maps.extend(scene.textures.maps.iter().map(|(_, m)| m.clone()));
        }
        Ok(())
    }

    /// Waits for the frame of `serial` and returns its settings, start and shadow passes;
    /// `into_image`: the caller collects a frame rendered into its image (else one read back).
    fn finish(
        &mut self,
        serial: u64,
        into_image: bool,
    ) -> Result<(FrameSettings, FrameStatsParts)> {
        match &self.pending {
            Some(p) if p.serial == serial && p.into_image != into_image => {
                return Err(Error::misuse(
                    "ticket",
                    match p.into_image {
                        true => "a frame rendered into the engine's image has no pixels to read back (collect it with wait_image)",
                        false => "a frame rendered for the host is collected with wait or wait_into, not wait_image",
                    },
                ));
            }
            Some(p) if p.serial == serial => {}
            _ => {
                return Err(Error::invalid(
                    Setting::FramesInFlight,
                    "this frame's ticket expired: its slot was reused (collect each frame before submitting frames_in_flight more)",
                ))
            }
        }
        self.commands.wait()?;
        let pending = self.pending.take().ok_or(Error::internal("the pending frame vanished"))?;
        let statistics = pending.settings.options.statistics;
        let parts = FrameStatsParts(
            pending.start,
            pending.shadow_passes,
            statistics,
            pending.triangles,
            pending.target,
        );
        Ok((pending.settings, parts))
    }

    /// Waits for a frame rendered into a caller's image (nothing to read back).
    pub fn finish_external(&mut self, device: &Device, serial: u64) -> Result<FrameStats> {
        let (_, parts) = self.finish(serial, true)?;
        self.stats(device, parts)
    }

    /// Waits for the frame of `serial` and reads its image back.
    pub fn collect(&mut self, device: &Device, serial: u64) -> Result<(RenderedImage, FrameStats)> {
        let (settings, parts) = self.finish(serial, false)?;
        let targets = self.targets.as_ref().ok_or(Error::internal("a frame without targets"))?;
        let image = targets.read_pixels(&settings)?;
        Ok((image, self.stats(device, parts)?))
    }

    /// Waits for the frame of `serial` and copies its pixels into `pixels`, which must be
    /// exactly as long as the image.
    pub fn collect_into(
        &mut self,
        device: &Device,
        serial: u64,
        pixels: &mut [u8],
        depth: Option<&mut [f32]>,
    ) -> Result<FrameStats> {
        if let Some(p) = self.pending.as_ref().filter(|p| p.serial == serial) {
            let s = &p.settings;
            let needed = s.width as u64 * s.height as u64 * s.format.bytes_per_pixel();
            if pixels.len() as u64 != needed {
                return Err(Error::invalid(
                    Setting::Width,
                    format!(
                        "the pixel buffer holds {} bytes; this frame has {needed}",
                        pixels.len()
                    ),
                ));
            }
            if let Some(depth) = &depth {
                let needed = s.width as u64 * s.height as u64;
                if !s.depth || s.samples > 1 {
                    return Err(Error::invalid(
                        Setting::Readback,
                        "this frame read back no depth (RenderSettings::depth, one sample)",
                    ));
                }
                if depth.len() as u64 != needed {
                    return Err(Error::invalid(
                        Setting::Width,
                        format!(
                            "the depth buffer holds {} values; this frame has {needed}",
                            depth.len()
                        ),
                    ));
                }
            }
        }
        let (settings, parts) = self.finish(serial, false)?;
        let targets = self.targets.as_ref().ok_or(Error::internal("a frame without targets"))?;
        targets.copy_pixels(&settings, pixels)?;
        if let Some(depth) = depth {
            if !targets.copy_depth(&settings, depth)? {
                return Err(Error::invalid(
                    Setting::Readback,
                    "this frame read back no depth (with MSAA, depth is not read back)",
                ));
            }
        }
        self.stats(device, parts)
    }

    /// Whether the frame of `serial` has finished on the GPU.
    pub fn is_done(&self, serial: u64) -> Result<bool> {
        match &self.pending {
            Some(p) if p.serial == serial => self.commands.is_done(),
            _ => Err(Error::invalid(Setting::FramesInFlight, "this frame's ticket expired")),
        }
    }

    /// Waits for the slot's frame, if one is in flight (its image stays collectable).
    pub fn wait(&mut self) -> Result<()> {
        self.commands.wait()
    }

    /// The slot's query pools if the frame records statistics, else none.
    fn queries(&self, statistics: bool) -> Queries<'_> {
        match statistics {
            true => Queries {
                timestamps: self.timestamps.as_ref(),
                invocations: self.invocations.as_ref(),
            },
            false => Queries { timestamps: None, invocations: None },
        }
    }

    fn stats(&self, device: &Device, parts: FrameStatsParts) -> Result<FrameStats> {
        let queries = self.queries(parts.2);
        let (gpu_ms, invocations) = queries.results(device)?;
        Ok(FrameStats {
            gpu_ms,
            wall_ms: parts.0.elapsed().as_secs_f64() * 1e3,
            fragments: invocations.map(|[_, fragments]| fragments),
            vertices: invocations.map(|[vertices, _]| vertices),
            shadow_passes: parts.1,
            triangles: parts.3,
            target: parts.4,
        })
    }
}

/// A frame's start, shadow passes, whether it recorded queries and the triangles it drew,
/// carried to its statistics.
struct FrameStatsParts(Instant, u32, bool, u64, super::stats::TargetWrite);
