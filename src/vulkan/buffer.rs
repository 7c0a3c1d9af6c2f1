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

    /// Triangles written by the host every frame (the kept small triangles,
    /// `gpu::small_triangles`).
    pub fn dynamic_index(name: &str, size: u64) -> Self {
        Self::new(name, size, vk::BufferUsageFlags::INDEX_BUFFER, MemoryLocation::CpuToGpu)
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
    /// The bytes it holds, from `data_offset`.
    pub size: u64,
    /// Where its bytes start in `raw`: 0 but for host memory imported from a pointer that is
    /// not aligned as the device asks (`import_host`), whose buffer starts below it.
    pub data_offset: u64,
    allocation: Option<Allocation>,
    /// The memory of an imported buffer (freed in Drop), else null.
    imported: vk::DeviceMemory,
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
        let buffer = Buffer {
            raw,
            size: desc.size,
            data_offset: 0,
            allocation: Some(allocation),
            imported: vk::DeviceMemory::null(),
            device: device.clone(),
        };
        // SAFETY: memory and offset come from an allocation made for these requirements.
        unsafe {
            let a = buffer.allocation.as_ref().map(|a| (a.memory(), a.offset()));
            if let Some((memory, offset)) = a {
                device.raw.bind_buffer_memory(raw, memory, offset).vk("vkBindBufferMemory")?;
            }
        }
        Ok(buffer)
    }

    /// A buffer that reads `bytes` where they are, with no copy (VK_EXT_external_memory_host):
    /// None where the device cannot import them into device-local memory (no such extension,
    /// a device with memory of its own, or the driver declining), for the caller to copy them
    /// instead (`with_parts`). Memory is imported in whole pages of the device's alignment
    /// around `bytes`, and the buffer starts at the first of them: its bytes are at
    /// `data_offset`. `desc`'s usage is kept (so a transfer destination can be asked for, not
    /// used); its location is not used.
    ///
    /// # Safety
    /// `bytes` stay allocated, unwritten and unmoved until the buffer is dropped, and the
    /// device only reads the buffer.
    pub unsafe fn import_host(
        device: &Arc<Device>,
        desc: &BufferDesc,
        bytes: &[u8],
    ) -> Result<Option<Buffer>> {
        let Some(import) = device.host_import.as_ref().filter(|_| !bytes.is_empty()) else {
            return Ok(None);
        };
        let handle = vk::ExternalMemoryHandleTypeFlags::HOST_ALLOCATION_EXT;
        let address = bytes.as_ptr() as u64;
        let start = address & !(import.alignment - 1);
        let data_offset = address - start;
        let Some(size) =
            (data_offset + bytes.len() as u64).checked_next_multiple_of(import.alignment)
        else {
            return Ok(None);
        };
        let base = start as *mut std::ffi::c_void;
        let mut host = vk::MemoryHostPointerPropertiesEXT::default();
        // SAFETY: `base` begins the host pages that hold `bytes`, mapped while they live.
        let found = unsafe {
            (import.functions.fp().get_memory_host_pointer_properties_ext)(
                device.raw.handle(),
                handle,
                base,
                &mut host,
            )
        };
        if found != vk::Result::SUCCESS {
            return Ok(None);
        }
        // SAFETY: a query on the device's physical device.
        let types =
            unsafe { device.instance.raw.get_physical_device_memory_properties(device.physical) };
        let local = |index: u32| {
            host.memory_type_bits & (1 << index) != 0
                && types.memory_types_as_slice().get(index as usize).is_some_and(|t| {
                    t.property_flags.contains(vk::MemoryPropertyFlags::DEVICE_LOCAL)
                })
        };
        let Some(memory_type) = (0..types.memory_type_count).find(|&i| local(i)) else {
            return Ok(None);
        };
        let mut external = vk::ExternalMemoryBufferCreateInfo::default().handle_types(handle);
        let info = vk::BufferCreateInfo::default()
            .size(data_offset + bytes.len() as u64)
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .push_next(&mut external);
        // SAFETY: a valid create info on a live device.
        let raw = unsafe { device.raw.create_buffer(&info, None) }.vk("vkCreateBuffer")?;
        // SAFETY: raw was just created on this device.
        let requirements = unsafe { device.raw.get_buffer_memory_requirements(raw) };
        let fits =
            requirements.size <= size && requirements.memory_type_bits & (1 << memory_type) != 0;
        let mut from =
            vk::ImportMemoryHostPointerInfoEXT::default().handle_type(handle).host_pointer(base);
        let allocate = vk::MemoryAllocateInfo::default()
            .allocation_size(size)
            .memory_type_index(memory_type)
            .push_next(&mut from);
        // SAFETY: `base` is aligned as the device asks and `size` bytes from it are the
        // caller's host pages (this function's contract), of a type the device reported for
        // them; the buffer's requirements fit in them.
        let memory = match fits {
            true => unsafe { device.raw.allocate_memory(&allocate, None) }.ok(),
            false => None,
        };
        let Some(memory) = memory else {
            // SAFETY: the buffer is unused and unbound.
            unsafe { device.raw.destroy_buffer(raw, None) };
            return Ok(None);
        };
        let buffer = Buffer {
            raw,
            size: bytes.len() as u64,
            data_offset,
            allocation: None,
            imported: memory,
            device: device.clone(),
        };
        // SAFETY: the memory fits the buffer's requirements at offset 0 (checked above); on
        // failure the buffer's Drop destroys both.
        unsafe { device.raw.bind_buffer_memory(raw, memory, 0) }.vk("vkBindBufferMemory")?;
        Ok(Some(buffer))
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
        // is waited for); imported memory is this buffer's alone.
        unsafe {
            self.device.raw.destroy_buffer(self.raw, None);
            if self.imported != vk::DeviceMemory::null() {
                self.device.raw.free_memory(self.imported, None);
            }
        }
    }
}
