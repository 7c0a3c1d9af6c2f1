//! The device's physical floor, measured like a frame: a clear, two screen-covering
//! triangles of one colour and the readback, at a render's size, format and samples (what
//! `vkshade bench` sets every configuration against).

use super::{FrameStats, RenderSettings, RenderedImage, Renderer, Result, Ticket};
use crate::error::Error;
use crate::gpu::frame::PassContent;
use crate::gpu::pipelines;

impl Renderer {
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
            let pipeline = pipelines::floor(
                &self.device,
                &self.layouts,
                self.cache.raw,
                settings.format,
                settings.samples,
            )?;
            self.floors.insert(key, pipeline);
        }
        let slot = self.next_slot;
        self.slots[slot].retire()?;
        let frame = self.frame_settings(settings);
        self.slots[slot].ensure_targets(&self.device, &frame)?;
        let Some(pipeline) = self.floors.get(&key) else {
            return Err(Error::internal("the floor pipeline is missing"));
        };
        self.serial += 1;
        let serial = self.serial;
        let content = PassContent::Floor { pipeline };
        // SAFETY: as in `submit`; the floor names only the slot's targets and a pipeline.
        unsafe { self.slots[slot].submit(&self.device, &frame, &content, start, serial, 0)? };
        self.next_slot = (slot + 1) % self.slots.len();
        self.wait(Ticket { renderer: self.id, slot, serial })
    }
}
