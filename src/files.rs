//! Reading input files safely: only regular files (a FIFO, a device or a directory is a
//! one-line error before any read could block), opened without blocking, and never more than
//! a stated size. The base of the house beside `error`: every layer may use it.

use std::io::{Read, Seek};
use std::os::unix::fs::OpenOptionsExt;
use std::path::Path;

use crate::error::{Error, Result};

/// The largest scene file read: 64 MiB (a scene is text that names its meshes).
pub const MAX_SCENE_BYTES: u64 = 64 << 20;
/// The largest OBJ file read: 2 GiB.
pub const MAX_MESH_BYTES: u64 = 2 << 30;
/// The largest image file read (`vkshade diff`, a resume's check): 1 GiB.
pub const MAX_IMAGE_BYTES: u64 = 1 << 30;
/// The largest pipeline cache file read: 256 MiB.
pub const MAX_CACHE_BYTES: u64 = 256 << 20;

/// The bytes of the regular file at `path`, at most `limit` of them; `what` names the kind of
/// file in the errors ("scene", "mesh"...).
pub fn read_regular(path: &Path, limit: u64, what: &str) -> Result<Vec<u8>> {
    let (mut file, len) = open_regular(path, limit, what)?;
    let mut bytes = read_in_parts(&file, len).map_err(|e| Error::io(path, e))?;
    // What was written past the size it had when opened (or all of it, for a small file).
    file.seek(std::io::SeekFrom::Start(bytes.len() as u64)).map_err(|e| Error::io(path, e))?;
    let rest = limit.saturating_add(1).saturating_sub(bytes.len() as u64);
    file.take(rest).read_to_end(&mut bytes).map_err(|e| Error::io(path, e))?;
    if bytes.len() as u64 > limit {
        return Err(Error::input(
            path.display().to_string(),
            format!("grew beyond what a {what} may be ({limit} bytes) while it was read"),
        ));
    }
    Ok(bytes)
}

/// Files from this size on are read in parts on several threads.
const PARTS_FROM: u64 = 16 << 20;

/// The first `len` bytes of a large file, read in parts on `cpu_threads()` threads; nothing
/// for a small one. The buffer's pages are new (a large zeroed allocation is mapped, not
/// written), and where the system charges microseconds for a page's first touch (2.3 us a
/// page on the 2-core machine of docs/results.md), the threads share the faults as they
/// share the copy.
fn read_in_parts(file: &std::fs::File, len: u64) -> std::io::Result<Vec<u8>> {
    use std::os::unix::fs::FileExt;
    let threads = crate::threads::cpu_threads().min((len / (PARTS_FROM / 2)) as usize);
    if len < PARTS_FROM || threads < 2 {
        return Ok(Vec::new());
    }
    let mut bytes = vec![0u8; len as usize];
    let run = bytes.len().div_ceil(threads);
    std::thread::scope(|scope| {
        let parts: Vec<_> = bytes
            .chunks_mut(run)
            .enumerate()
            .map(|(k, part)| scope.spawn(move || file.read_exact_at(part, (k * run) as u64)))
            .collect();
        parts.into_iter().try_for_each(|part| {
            part.join().unwrap_or_else(|_| Err(std::io::Error::other("a reading thread failed")))
        })
    })?;
    Ok(bytes)
}

/// The regular file at `path` opened for reading, and its size, checked as `read_regular`
/// checks it (for a reader that reads it a block at a time, and stops after `limit` bytes).
pub fn open_regular(path: &Path, limit: u64, what: &str) -> Result<(std::fs::File, u64)> {
    let not_regular = || {
        Error::input(
            path.display().to_string(),
            format!("is not a regular file (a FIFO, device or directory); a {what} must be a file"),
        )
    };
    let metadata = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
    if !metadata.is_file() {
        return Err(not_regular());
    }
    // Opened without blocking, and checked again once open: the path may have changed since.
    let file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(|e| Error::io(path, e))?;
    let metadata = file.metadata().map_err(|e| Error::io(path, e))?;
    if !metadata.is_file() {
        return Err(not_regular());
    }
    if metadata.len() > limit {
        return Err(Error::input(
            path.display().to_string(),
            format!("{} bytes is larger than a {what} may be ({limit} bytes)", metadata.len()),
        ));
    }
    Ok((file, metadata.len()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_large_file_read_in_parts_is_its_bytes() {
        let dir = std::env::temp_dir().join(format!("vkshade-parts-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("large.obj");
        // Each 4-byte word its own offset: a part read at the wrong place changes some.
        let len = PARTS_FROM as usize + 4 * 1001;
        let bytes: Vec<u8> = (0..len / 4).flat_map(|w| (w as u32).to_le_bytes()).collect();
        std::fs::write(&file, &bytes).unwrap();
        crate::threads::set_cpu_threads(3);
        let read = read_regular(&file, MAX_MESH_BYTES, "mesh");
        crate::threads::set_cpu_threads(0);
        assert!(read.unwrap() == bytes);
        let small = read_regular(&file, len as u64 - 1, "mesh").unwrap_err().to_string();
        assert!(small.contains("is larger than a mesh may be"), "{small}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn only_regular_files_within_the_limit_are_read() {
        let dir = std::env::temp_dir().join(format!("vkshade-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("a.toml");
        std::fs::write(&file, b"0123456789").unwrap();
        assert_eq!(read_regular(&file, 10, "scene").unwrap(), b"0123456789");
        let big = read_regular(&file, 9, "scene").unwrap_err().to_string();
        assert!(big.contains("10 bytes is larger than a scene may be (9 bytes)"), "{big}");
        let folder = read_regular(&dir, 100, "scene").unwrap_err().to_string();
        assert!(folder.contains("is not a regular file"), "{folder}");
        let fifo = dir.join("fifo");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        // SAFETY: a valid C string.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let error = read_regular(&fifo, 100, "mesh").unwrap_err().to_string();
        assert!(error.contains("is not a regular file") && error.contains("fifo"), "{error}");
        let device = read_regular(Path::new("/dev/zero"), 100, "mesh").unwrap_err().to_string();
        assert!(device.contains("is not a regular file"), "{device}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
