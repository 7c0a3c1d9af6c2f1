//! Filling GPU-only buffers: in place where their memory is host-visible, else through staging
//! buffers whose copies are gathered and submitted together, one submission and one wait for
//! many buffers (an upload of a thousand small meshes would otherwise wait a thousand times).

use std::sync::Arc;

use super::buffer::{Buffer, BufferDesc};
use super::device::Device;
use crate::error::{Error, Result};

/// The staging bytes an `Uploads` holds before it submits their copies: a bound on what the
/// batching adds to an upload's peak memory (a buffer larger than this is staged on its own).
pub const STAGING_BATCH_BYTES: u64 = 64 << 20;

/// Buffers being filled: each `add` returns its index in the list `finish` returns, in the
/// order added. Copies from staging buffers are recorded together, in submissions of at most
/// `STAGING_BATCH_BYTES` of staging each (one where they fit), each waited for before its
/// staging buffers are freed.
pub struct Uploads {
    device: Arc<Device>,
    /// Stage every buffer, even one whose memory the host could write (what a discrete GPU
    /// does; `RenderOptions::staged_uploads` tests that path on a CPU device).
    always_stage: bool,
    buffers: Vec<Buffer>,
    /// (staging buffer, index of its target in `buffers`, bytes) not submitted yet.
    pending: Vec<(Buffer, usize, u64)>,
    pending_bytes: u64,
}

impl Uploads {
    pub fn new(device: &Arc<Device>, always_stage: bool) -> Uploads {
        Uploads {
            device: device.clone(),
            always_stage,
            buffers: Vec::new(),
            pending: Vec::new(),
            pending_bytes: 0,
        }
    }

    /// A buffer already made and filled (one that reads host memory in place).
    pub fn ready(&mut self, buffer: Buffer) -> usize {
        self.buffers.push(buffer);
        self.buffers.len() - 1
    }

    /// A GPU-only buffer to be filled with the bytes of `parts`, one after another (no array
    /// of them all is built on the host first): written now where its memory is host-visible
    /// and coherent (a CPU device such as lavapipe, or a GPU with unified memory) and staging
    /// is not forced, else into a staging buffer whose copy `finish` (or a full batch) submits.
    pub fn add(&mut self, desc: &BufferDesc, parts: &[&[u8]]) -> Result<usize> {
        let mut buffer = Buffer::new(&self.device, desc)?;
        let size: usize = parts.iter().map(|p| p.len()).sum();
        let fill = |target: &mut Buffer| {
            let mut offset = 0;
            for part in parts {
                target.write(offset, part)?;
                offset += part.len();
            }
            Ok::<(), Error>(())
        };
        if size == 0 || (buffer.host_coherent() && !self.always_stage) {
            // Host writes before a submission are visible to it (host-coherent memory).
            fill(&mut buffer)?;
            return Ok(self.ready(buffer));
        }
        let size = size as u64;
        if self.pending_bytes + size > STAGING_BATCH_BYTES {
            self.submit()?;
        }
        let mut staging = Buffer::new(
            &self.device,
            &BufferDesc::staging(&format!("{} (staging)", desc.name), size),
        )?;
        fill(&mut staging)?;
        let index = self.ready(buffer);
        self.pending.push((staging, index, size));
        self.pending_bytes += size;
        Ok(index)
    }

    /// Records every pending copy into one command buffer, submits it and waits; then frees
    /// the staging buffers.
    fn submit(&mut self) -> Result<()> {
        if self.pending.is_empty() {
            return Ok(());
        }
        let (pending, buffers) = (&self.pending, &self.buffers);
        self.device.submit_and_wait(|recorder| {
            for (staging, index, size) in pending {
                let target = buffers
                    .get(*index)
                    .ok_or(Error::internal("a staged copy's target beyond the uploads"))?;
                recorder.copy_buffer(staging, target, *size)?;
            }
            Ok(())
        })?;
        self.pending.clear();
        self.pending_bytes = 0;
        Ok(())
    }

    /// Every buffer added, filled, in the order added.
    pub fn finish(mut self) -> Result<Vec<Buffer>> {
        self.submit()?;
        Ok(std::mem::take(&mut self.buffers))
    }
}
