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

/// vkshade's own prefix before the driver's data: a magic, the body's length and its FNV-1a
/// 64 checksum, so that a truncated, padded or corrupted body is caught before the driver sees
/// it (a driver need not check what it is given).
const MAGIC: &[u8; 8] = b"VKSHPC01";
const PREFIX_BYTES: usize = 24;

fn fnv1a64(data: &[u8]) -> u64 {
    data.iter()
        .fold(0xcbf2_9ce4_8422_2325, |hash, &b| (hash ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

/// The file's bytes for the driver's `body`.
fn wrap(body: &[u8]) -> Vec<u8> {
    let mut file = Vec::with_capacity(PREFIX_BYTES + body.len());
    file.extend_from_slice(MAGIC);
    file.extend_from_slice(&(body.len() as u64).to_le_bytes());
    file.extend_from_slice(&fnv1a64(body).to_le_bytes());
    file.extend_from_slice(body);
    file
}

/// The driver's body in a cache file, or why the file is not a whole, intact one.
fn unwrap(file: &[u8]) -> std::result::Result<&[u8], String> {
    if file.len() < PREFIX_BYTES {
        return Err(format!(
            "truncated: {} bytes, vkshade's prefix alone is {PREFIX_BYTES}",
            file.len()
        ));
    }
    if &file[..8] != MAGIC {
        return Err("not a vkshade pipeline cache (no VKSHPC01 prefix)".into());
    }
    let long = |at: usize| {
        let mut b = [0u8; 8];
        b.copy_from_slice(&file[at..at + 8]);
        u64::from_le_bytes(b)
    };
    let (length, checksum) = (long(8), long(16));
    let body = &file[PREFIX_BYTES..];
    if length != body.len() as u64 {
        return Err(format!("its length field says {length} bytes; the body has {}", body.len()));
    }
    if checksum != fnv1a64(body) {
        return Err("its checksum does not match its body (corrupt)".into());
    }
    Ok(body)
}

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
                Ok(bytes) => match unwrap(&bytes)
                    .and_then(|body| check_header(body, &identity).map(|()| body.to_vec()))
                {
                    Ok(body) => {
                        let n = body.len();
                        (body, CacheStatus::Loaded { bytes: n })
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
        let written = (|| -> std::io::Result<()> {
            use std::io::Write;
            let mut file = std::fs::File::create(&temporary)?;
            file.write_all(&wrap(&data))?;
            file.sync_all()
        })();
        if let Err(e) = written {
            let _ = std::fs::remove_file(&temporary);
            return Err(Error::io(path, e));
        }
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

    #[test]
    fn a_cache_file_is_whole_and_intact_or_ignored() {
        let body = header(32, 1, 0x10005, 0, [7; 16]);
        let file = wrap(&body);
        assert_eq!(unwrap(&file), Ok(&body[..]));
        // A valid Vulkan header followed by random bytes, without vkshade's prefix.
        assert!(unwrap(&body).unwrap_err().contains("not a vkshade pipeline cache"));
        // A length field that lies: the body padded, or cut.
        let mut padded = file.clone();
        padded.extend([0u8; 100]);
        assert!(unwrap(&padded)
            .unwrap_err()
            .contains("length field says 96 bytes; the body has 196"));
        assert!(unwrap(&file[..50]).unwrap_err().contains("length field"));
        // One flipped bit in the body.
        let mut flipped = file.clone();
        flipped[40] ^= 1;
        assert!(unwrap(&flipped).unwrap_err().contains("checksum"));
        assert!(unwrap(&file[..10]).unwrap_err().contains("truncated"));
    }
}
