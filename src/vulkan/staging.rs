//! Filling GPU-only buffers: in place where their memory is host-visible, else through a
//! staging buffer and one copy.

use std::sync::Arc;

use super::buffer::{Buffer, BufferDesc};
use super::device::Device;
use crate::error::Result;

impl Buffer {
    /// A GPU-only buffer filled with the bytes of `parts`, one after another (no array of
    /// them all is built on the host first): written in place where its memory is also
    /// host-visible and coherent (a CPU device such as lavapipe, or a GPU with unified memory),
    /// else through a staging buffer and one copy.
    pub fn with_parts(device: &Arc<Device>, desc: &BufferDesc, parts: &[&[u8]]) -> Result<Buffer> {
        let mut buffer = Buffer::new(device, desc)?;
        let size: usize = parts.iter().map(|p| p.len()).sum();
        if size == 0 {
            return Ok(buffer);
        }
        let fill = |target: &mut Buffer| {
            let mut offset = 0;
            for part in parts {
                target.write(offset, part)?;
                offset += part.len();
            }
            Ok::<(), crate::error::Error>(())
        };
        if buffer.host_coherent() {
            // Host writes before a submission are visible to it (host-coherent memory).
            fill(&mut buffer)?;
            return Ok(buffer);
        }
        let mut staging = Buffer::new(
            device,
            &BufferDesc::staging(&format!("{} (staging)", desc.name), size as u64),
        )?;
        fill(&mut staging)?;
        device.submit_and_wait(|recorder| recorder.copy_buffer(&staging, &buffer, size as u64))?;
        Ok(buffer)
    }
}
