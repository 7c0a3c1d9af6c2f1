//! Filling GPU-only buffers through a staging buffer and one copy.

use std::sync::Arc;

use super::buffer::{Buffer, BufferDesc};
use super::device::Device;
use crate::error::Result;

impl Buffer {
    /// A GPU-only buffer filled with `bytes` through a staging buffer.
    pub fn with_data(device: &Arc<Device>, desc: &BufferDesc, bytes: &[u8]) -> Result<Buffer> {
        let buffer = Buffer::new(device, desc)?;
        if bytes.is_empty() {
            return Ok(buffer);
        }
        let mut staging = Buffer::new(
            device,
            &BufferDesc::staging(&format!("{} (staging)", desc.name), bytes.len() as u64),
        )?;
        staging.write(0, bytes)?;
        let size = bytes.len() as u64;
        device.submit_and_wait(|recorder| recorder.copy_buffer(&staging, &buffer, size))?;
        Ok(buffer)
    }
}
