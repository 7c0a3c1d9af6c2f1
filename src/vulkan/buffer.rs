//! Buffers described by purpose (`BufferDesc::vertex`, `::readback`, ...), each with a named
//! gpu-allocator allocation that it frees in `Drop` before destroying the buffer.

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

use super::device::Device;
use crate::error::{Error, Result, VkResultExt};

#[derive(Clone, Debug)]
pub struct BufferDesc {
    pub name: String,
    pub size: u64,
    pub usage: vk::BufferUsageFlags,
    pub location: MemoryLocation,
}

impl BufferDesc {
    fn new(name: &str, size: u64, usage: vk::BufferUsageFlags, location: MemoryLocation) -> Self {
        // Zero-sized buffers are invalid in Vulkan; an empty array still gets one element.
        BufferDesc { name: name.to_string(), size: size.max(16), usage, location }
    }

    /// Vertex data, uploaded through staging.
    pub fn vertex(name: &str, size: u64) -> Self {
        let usage = vk::BufferUsageFlags::VERTEX_BUFFER | vk::BufferUsageFlags::TRANSFER_DST;
        Self::new(name, size, usage, MemoryLocation::GpuOnly)
    }

    pub fn index(name: &str, size: u64) -> Self {
        let usage = vk::BufferUsageFlags::INDEX_BUFFER | vk::BufferUsageFlags::TRANSFER_DST;
        Self::new(name, size, usage, MemoryLocation::GpuOnly)
    }

    /// Read both as a storage buffer and as a uniform block, and written by the host between
    /// frames (the lights, which change without a new upload).
    pub fn dynamic_storage_and_uniform(name: &str, size: u64) -> Self {
        let usage = vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::UNIFORM_BUFFER;
        Self::new(name, size, usage, MemoryLocation::CpuToGpu)
    }

    /// A storage buffer written by the host between frames (the objects' matrices).
    pub fn dynamic_storage(name: &str, size: u64) -> Self {
        Self::new(name, size, vk::BufferUsageFlags::STORAGE_BUFFER, MemoryLocation::CpuToGpu)
    }

    /// Written by the host every frame.
    pub fn uniform(name: &str, size: u64) -> Self {
        Self::new(name, size, vk::BufferUsageFlags::UNIFORM_BUFFER, MemoryLocation::CpuToGpu)
    }

    pub fn staging(name: &str, size: u64) -> Self {
        Self::new(name, size, vk::BufferUsageFlags::TRANSFER_SRC, MemoryLocation::CpuToGpu)
    }

    pub fn readback(name: &str, size: u64) -> Self {
        Self::new(name, size, vk::BufferUsageFlags::TRANSFER_DST, MemoryLocation::GpuToCpu)
    }
}

pub struct Buffer {
    pub raw: vk::Buffer,
    pub size: u64,
    allocation: Option<Allocation>,
    device: Arc<Device>,
}

impl Buffer {
    pub fn new(device: &Arc<Device>, desc: &BufferDesc) -> Result<Buffer> {
        let info = vk::BufferCreateInfo::default()
            .size(desc.size)
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: a valid create info on a live device.
        let raw = unsafe { device.raw.create_buffer(&info, None) }.vk("vkCreateBuffer")?;
        // SAFETY: raw was just created on this device.
        let requirements = unsafe { device.raw.get_buffer_memory_requirements(raw) };
        let allocation = device.allocator().allocate(&AllocationCreateDesc {
            name: &desc.name,
            requirements,
            location: desc.location,
            linear: true,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        });
        let allocation = match allocation {
            Ok(a) => a,
            Err(e) => {
                // SAFETY: the buffer is unused and unbound.
                unsafe { device.raw.destroy_buffer(raw, None) };
                return Err(Error::Allocation {
                    name: desc.name.clone(),
                    size: desc.size,
                    message: e.to_string(),
                });
            }
        };
        let buffer =
            Buffer { raw, size: desc.size, allocation: Some(allocation), device: device.clone() };
        // SAFETY: memory and offset come from an allocation made for these requirements.
        unsafe {
            let a = buffer.allocation.as_ref().map(|a| (a.memory(), a.offset()));
            if let Some((memory, offset)) = a {
                device.raw.bind_buffer_memory(raw, memory, offset).vk("vkBindBufferMemory")?;
            }
        }
        Ok(buffer)
    }

    /// Whether the buffer's memory is mapped and host-coherent: the host may write it
    /// directly, with no flush.
    pub fn host_coherent(&self) -> bool {
        let wanted = vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT;
        self.allocation
            .as_ref()
            .is_some_and(|a| a.memory_properties().contains(wanted) && a.mapped_ptr().is_some())
    }

    /// Writes into a host-visible buffer.
    pub fn write(&mut self, offset: usize, bytes: &[u8]) -> Result<()> {
        let name = "host write";
        let slice =
            self.allocation.as_mut().and_then(|a| a.mapped_slice_mut()).ok_or_else(|| {
                Error::Allocation {
                    name: name.into(),
                    size: bytes.len() as u64,
                    message: "buffer is not host visible".into(),
                }
            })?;
        let end = offset + bytes.len();
        if end > slice.len() {
            return Err(Error::Allocation {
                name: name.into(),
                size: end as u64,
                message: "write past the end of the buffer".into(),
            });
        }
        slice[offset..end].copy_from_slice(bytes);
        Ok(())
    }

    /// The contents of a host-visible buffer.
    pub fn read(&self) -> Result<&[u8]> {
        self.allocation.as_ref().and_then(|a| a.mapped_slice()).ok_or_else(|| Error::Allocation {
            name: "host read".into(),
            size: self.size,
            message: "buffer is not host visible".into(),
        })
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        if let Some(allocation) = self.allocation.take() {
            let _ = self.device.allocator().free(allocation);
        }
        // SAFETY: callers only drop buffers that no pending GPU work uses (every submission
        // is waited for).
        unsafe { self.device.raw.destroy_buffer(self.raw, None) };
    }
}
