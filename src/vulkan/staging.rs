//! Filling GPU-only buffers: in place where their memory is host-visible, else through one
//! staging buffer of `STAGING_BYTES`, reused: the bytes of many buffers are written into it one
//! after another (a large one in pieces) and their copies submitted together when it is full
//! or the upload is done. An upload of a thousand small meshes waits a few times, not once a
//! buffer, and the staging memory is touched once, not once a buffer.

use std::sync::Arc;

use super::buffer::{Buffer, BufferDesc};
use super::device::Device;
use crate::error::{Error, Result};

/// The staging buffer's size: what staging adds to an upload's peak memory, whatever its
/// meshes' sizes.
pub const STAGING_BYTES: u64 = 16 << 20;

/// One copy out of the staging buffer: (target's index in `Uploads::buffers`, offset in the
/// staging buffer, offset in the target, bytes).
type Copy = (usize, u64, u64, u64);

/// Buffers being filled: each `add` returns its index in the list `finish` returns, in the
/// order added.
pub struct Uploads {
    device: Arc<Device>,
    /// Stage every buffer, even one whose memory the host could write (what a discrete GPU
    /// does; `RenderOptions::staged_uploads` tests that path on a CPU device).
    always_stage: bool,
    buffers: Vec<Buffer>,
    /// Made at the first staged byte.
    staging: Option<Buffer>,
    /// Its bytes written and not copied yet.
    used: u64,
    copies: Vec<Copy>,
}

impl Uploads {
    pub fn new(device: &Arc<Device>, always_stage: bool) -> Uploads {
        Uploads {
            device: device.clone(),
            always_stage,
            buffers: Vec::new(),
            staging: None,
            used: 0,
            copies: Vec::new(),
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
    /// is not forced, else through the staging buffer, its copies submitted by `finish` (or
    /// when the staging buffer is full).
    pub fn add(&mut self, desc: &BufferDesc, parts: &[&[u8]]) -> Result<usize> {
        let mut buffer = Buffer::new(&self.device, desc)?;
        if buffer.host_coherent() && !self.always_stage {
            // Host writes before a submission are visible to it (host-coherent memory).
            let mut offset = 0;
            for part in parts {
                buffer.write(offset, part)?;
                offset += part.len();
            }
            return Ok(self.ready(buffer));
        }
        let index = self.ready(buffer);
        let mut target_offset = 0u64;
        for part in parts {
            let mut rest: &[u8] = part;
            while !rest.is_empty() {
                if self.used == STAGING_BYTES {
                    self.submit()?;
                }
                let staging = match &mut self.staging {
                    Some(staging) => staging,
                    None => self.staging.insert(Buffer::new(
                        &self.device,
                        &BufferDesc::staging("mesh uploads (staging)", STAGING_BYTES),
                    )?),
                };
                let room = (STAGING_BYTES - self.used) as usize;
                let (now, later) = rest.split_at(rest.len().min(room));
                staging.write(self.used as usize, now)?;
                self.copies.push((index, self.used, target_offset, now.len() as u64));
                self.used += now.len() as u64;
                target_offset += now.len() as u64;
                rest = later;
            }
        }
        Ok(index)
    }

    /// Records every pending copy into one command buffer, submits it and waits (after which
    /// the staging buffer may be written again).
    fn submit(&mut self) -> Result<()> {
        let (Some(staging), false) = (&self.staging, self.copies.is_empty()) else {
            return Ok(());
        };
        let (copies, buffers) = (&self.copies, &self.buffers);
        self.device.submit_and_wait(|recorder| {
            for &(index, from, to, size) in copies {
                let target = buffers
                    .get(index)
                    .ok_or(Error::internal("a staged copy's target beyond the uploads"))?;
                recorder.copy_buffer_region(staging, target, (from, to), size)?;
            }
            Ok(())
        })?;
        self.copies.clear();
        self.used = 0;
        Ok(())
    }

    /// Every buffer added, filled, in the order added.
    pub fn finish(mut self) -> Result<Vec<Buffer>> {
        self.submit()?;
        Ok(std::mem::take(&mut self.buffers))
    }
}
