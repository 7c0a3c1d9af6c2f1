//! A `VkPipelineCache` that persists between runs in a cache folder (`pipelines.bin`).
//!
//! A file is used only if its header says it was written by this driver for this device:
//! header length, version one, vendor and device IDs, and the device's pipelineCacheUUID.
//! A corrupt, truncated or foreign file is ignored (with the reason in `CacheStatus`) and
//! replaced on save. Saving writes a temporary file and renames it, so a reader never sees a
//! half-written cache. Dropped before the device.

use ash::vk;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::device::Device;
use crate::error::{Error, Result, VkResultExt};

/// What became of the cache file when the renderer started.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CacheStatus {
    /// No cache folder: pipelines are cached for this process only.
    Disabled,
    /// No file yet; one is written on save.
    New,
    /// The file was valid and loaded.
    /// The file was read and its header matched this device.
    Loaded {
        /// Bytes read.
        bytes: usize,
    },
    /// The file was unusable and is ignored; `reason` says why (one line).
    /// The file was not usable (the reason says why); it is rewritten.
    Ignored {
        /// Why.
        reason: String,
    },
}

/// The identity a cache file must carry (VkPipelineCacheHeaderVersionOne).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CacheIdentity {
    pub vendor_id: u32,
    pub device_id: u32,
    pub uuid: [u8; vk::UUID_SIZE],
}

const HEADER_BYTES: usize = 16 + vk::UUID_SIZE;

fn word(data: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([data[at], data[at + 1], data[at + 2], data[at + 3]])
}

/// Why `data` is not a cache this device can use, if it is not.
pub fn check_header(data: &[u8], identity: &CacheIdentity) -> std::result::Result<(), String> {
    if data.len() < HEADER_BYTES {
        return Err(format!("truncated: {} bytes, a header alone is {HEADER_BYTES}", data.len()));
    }
    let (length, version) = (word(data, 0) as usize, word(data, 4));
    if length < HEADER_BYTES || length > data.len() {
        return Err(format!("corrupt: header length {length}"));
    }
    if version != vk::PipelineCacheHeaderVersion::ONE.as_raw() as u32 {
        return Err(format!("corrupt: header version {version}"));
    }
    let (vendor, device) = (word(data, 8), word(data, 12));
    if vendor != identity.vendor_id || device != identity.device_id {
        return Err(format!("written for another device (vendor {vendor:#x}, device {device:#x})"));
    }
    if data[16..16 + vk::UUID_SIZE] != identity.uuid {
        return Err(
            "written by another driver or driver version (pipelineCacheUUID differs)".into()
        );
    }
    Ok(())
}

pub struct PipelineCache {
    pub raw: vk::PipelineCache,
    pub status: CacheStatus,
    file: Option<PathBuf>,
    device: Arc<Device>,
}

impl PipelineCache {
    /// Opens the cache in `folder` (None: in memory only).
    pub fn open(device: &Arc<Device>, folder: Option<&Path>) -> Result<PipelineCache> {
        let file = folder.map(|f| f.join("pipelines.bin"));
        let identity = CacheIdentity {
            vendor_id: device.info.vendor_id,
            device_id: device.info.device_id,
            uuid: device.info.pipeline_cache_uuid,
        };
        let (initial, status) = match &file {
            None => (Vec::new(), CacheStatus::Disabled),
            Some(path) if !path.exists() && std::fs::symlink_metadata(path).is_err() => {
                (Vec::new(), CacheStatus::New)
            }
            // Only a regular file of at most 256 MiB: a FIFO there does not hang the start.
            Some(path) => match crate::files::read_regular(
                path,
                crate::files::MAX_CACHE_BYTES,
                "pipeline cache",
            ) {
                Err(e) => (Vec::new(), CacheStatus::Ignored { reason: e.to_string() }),
                Ok(bytes) => match check_header(&bytes, &identity) {
                    Ok(()) => {
                        let n = bytes.len();
                        (bytes, CacheStatus::Loaded { bytes: n })
                    }
                    Err(why) => (
                        Vec::new(),
                        CacheStatus::Ignored { reason: format!("{}: {why}", path.display()) },
                    ),
                },
            },
        };
        let create = |data: &[u8]| {
            let info = vk::PipelineCacheCreateInfo::default().initial_data(data);
            // SAFETY: the data passed the header check (or is empty); the driver validates
            // the rest and may still reject it, which is handled below.
            unsafe { device.raw.create_pipeline_cache(&info, None) }
        };
        let (raw, status) = match create(&initial) {
            Ok(raw) => (raw, status),
            Err(result) if !initial.is_empty() => {
                let raw = create(&[]).vk("vkCreatePipelineCache")?;
                let reason = format!(
                    "{}: the driver rejected it ({result})",
                    file.as_ref().map_or(String::new(), |p| p.display().to_string())
                );
                (raw, CacheStatus::Ignored { reason })
            }
            Err(result) => return Err(Error::vulkan("vkCreatePipelineCache", result)),
        };
        Ok(PipelineCache { raw, status, file, device: device.clone() })
    }

    /// Writes the cache to its file (nothing without a folder).
    pub fn save(&self) -> Result<()> {
        let Some(path) = &self.file else { return Ok(()) };
        // SAFETY: a live cache of this device.
        let data = unsafe { self.device.raw.get_pipeline_cache_data(self.raw) }
            .vk("vkGetPipelineCacheData")?;
        if let Some(folder) = path.parent() {
            std::fs::create_dir_all(folder).map_err(|e| Error::io(folder, e))?;
        }
        let temporary = path.with_extension(format!("{}.partial", std::process::id()));
        std::fs::write(&temporary, &data).map_err(|e| Error::io(&temporary, e))?;
        std::fs::rename(&temporary, path).map_err(|e| {
            let _ = std::fs::remove_file(&temporary);
            Error::io(path, e)
        })
    }
}

impl Drop for PipelineCache {
    fn drop(&mut self) {
        // SAFETY: pipelines created with the cache do not need it afterwards.
        unsafe { self.device.raw.destroy_pipeline_cache(self.raw, None) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn identity() -> CacheIdentity {
        CacheIdentity { vendor_id: 0x10005, device_id: 0, uuid: [7; 16] }
    }

    fn header(length: u32, version: u32, vendor: u32, device: u32, uuid: [u8; 16]) -> Vec<u8> {
        let mut data = Vec::new();
        for w in [length, version, vendor, device] {
            data.extend(w.to_le_bytes());
        }
        data.extend(uuid);
        data.extend([0u8; 64]);
        data
    }

    #[test]
    fn accepts_only_this_devices_header() {
        let id = identity();
        assert_eq!(check_header(&header(32, 1, 0x10005, 0, [7; 16]), &id), Ok(()));
        assert!(check_header(&header(32, 1, 0x10005, 0, [7; 16])[..20], &id)
            .unwrap_err()
            .contains("truncated"));
        assert!(check_header(&header(32, 2, 0x10005, 0, [7; 16]), &id)
            .unwrap_err()
            .contains("version"));
        assert!(check_header(&header(8, 1, 0x10005, 0, [7; 16]), &id)
            .unwrap_err()
            .contains("length"));
        assert!(check_header(&header(32, 1, 0x10de, 0x2330, [7; 16]), &id)
            .unwrap_err()
            .contains("another device"));
        assert!(check_header(&header(32, 1, 0x10005, 0, [8; 16]), &id)
            .unwrap_err()
            .contains("pipelineCacheUUID"));
        assert!(check_header(b"garbage", &id).is_err());
    }
}
