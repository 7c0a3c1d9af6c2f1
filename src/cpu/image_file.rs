//! Writing images: PNG (8-bit RGBA, round(255 * clamp(I, 0, 1)), no sRGB encoding) or OpenEXR
//! (32-bit float linear RGBA, unclamped), chosen by the file's extension. The image goes to a
//! temporary file beside the target and is renamed over it only when complete, so a failure
//! never leaves a half-written image, and an existing file is untouched on failure.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicPtr, Ordering};

use crate::error::{Error, Result};
use crate::model::{ColorFormat, Pixels, RenderedImage};

/// Which file format an output path asks for, by its extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputKind {
    /// `.png`: 8-bit RGBA, clamped.
    Png,
    /// `.exr`: 32-bit float RGBA (and Z where depth was read back), unclamped.
    Exr,
}

impl OutputKind {
    /// The kind `path` names by its extension; an error naming the path for any other.
    pub fn from_path(path: &Path) -> Result<OutputKind> {
        let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match extension.as_deref() {
            Some("png") => Ok(OutputKind::Png),
            Some("exr") => Ok(OutputKind::Exr),
            _ => Err(Error::input(
                path.display().to_string(),
                "the output file must end in .png or .exr",
            )),
        }
    }

    /// The colour target format that serves this output without a conversion.
    pub fn color_format(self) -> ColorFormat {
        match self {
            OutputKind::Png => ColorFormat::Unorm8,
            OutputKind::Exr => ColorFormat::Float32,
        }
    }
}

/// round(255 * clamp(I, 0, 1)); NaN, which the renderer never writes, would become 0.
pub fn to_unorm8(value: f32) -> u8 {
    (value.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// Writes `image` to `path` (PNG or EXR by the extension): encoded in memory, written to a
/// temporary file beside the target, flushed to the disk (`sync_all`), every error checked,
/// then renamed over the target. A failure (a full disk, a short write, a signal) leaves no
/// partial file and an existing one untouched. A symlinked output is written through: the
/// link stays, its target is replaced atomically in the target's folder. A folder that may not
/// be written is an error that says so, even where the file itself may be: an image is never
/// written over in place. The temporary file's name is unique across processes, hosts and PID
/// namespaces (a random suffix, created exclusively), and it is locked while written, so that
/// a later run in the folder removes those that killed runs left (`clean_stale_partials`).
pub fn write_image(path: &Path, image: &RenderedImage) -> Result<()> {
    let kind = OutputKind::from_path(path)?;
    let bytes = encode(path, kind, image)?;
    write_atomically(path, &bytes)
}

/// `bytes` (an image `encode` made) into `path`, whole or not at all: through a temporary
/// file beside it, renamed over it (`write_image` in two steps, for a caller that times them).
pub fn write_encoded(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomically(path, bytes)
}

/// `image` encoded as `kind` in memory (what `write_image` writes; `vkshade render -o -`
/// sends it to stdout); `path` names it in errors.
pub fn encode(path: &Path, kind: OutputKind, image: &RenderedImage) -> Result<Vec<u8>> {
    let mismatch =
        || Error::input(path.display().to_string(), "pixel buffer does not match the image size");
    let mut out = std::io::Cursor::new(Vec::new());
    let encoded = match kind {
        OutputKind::Png => {
            let bytes = match &image.pixels {
                Pixels::Unorm8(bytes) => bytes.clone(),
                Pixels::Float32(values) => values.iter().map(|&v| to_unorm8(v)).collect(),
            };
            image::RgbaImage::from_raw(image.width, image.height, bytes)
                .ok_or_else(mismatch)?
                .write_to(&mut out, image::ImageFormat::Png)
        }
        OutputKind::Exr if image.depth.is_some() => return encode_exr_with_depth(path, image),
        OutputKind::Exr => {
            let values = match &image.pixels {
                Pixels::Float32(values) => values.clone(),
                Pixels::Unorm8(bytes) => bytes.iter().map(|&b| b as f32 / 255.0).collect(),
            };
            image::Rgba32FImage::from_raw(image.width, image.height, values)
                .ok_or_else(mismatch)?
                .write_to(&mut out, image::ImageFormat::OpenExr)
        }
    };
    encoded.map_err(|error| Error::Image { path: path.display().to_string(), error })?;
    Ok(out.into_inner())
}

/// An EXR with R, G, B, A and a Z channel (the view-space depth), 32-bit float, encoded in
/// memory.
fn encode_exr_with_depth(path: &Path, image: &RenderedImage) -> Result<Vec<u8>> {
    use exr::prelude::{
        AnyChannel, AnyChannels, Encoding, FlatSamples, Image, Layer, LayerAttributes, SmallVec,
        WritableImage,
    };
    let values: Vec<f32> = match &image.pixels {
        Pixels::Float32(values) => values.clone(),
        Pixels::Unorm8(bytes) => bytes.iter().map(|&b| b as f32 / 255.0).collect(),
    };
    let pixels = image.width as usize * image.height as usize;
    let depth = image.depth.clone().unwrap_or_default();
    if values.len() != 4 * pixels || depth.len() != pixels {
        return Err(Error::input(
            path.display().to_string(),
            "pixel buffer does not match the image size",
        ));
    }
    let channel = |c: usize| values.iter().skip(c).step_by(4).copied().collect::<Vec<f32>>();
    let list: SmallVec<[AnyChannel<FlatSamples>; 4]> = SmallVec::from_vec(vec![
        AnyChannel::new("R", FlatSamples::F32(channel(0))),
        AnyChannel::new("G", FlatSamples::F32(channel(1))),
        AnyChannel::new("B", FlatSamples::F32(channel(2))),
        AnyChannel::new("A", FlatSamples::F32(channel(3))),
        AnyChannel::new("Z", FlatSamples::F32(depth)),
    ]);
    let layer = Layer::new(
        (image.width as usize, image.height as usize),
        LayerAttributes::default(),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(list),
    );
    let mut out = std::io::Cursor::new(Vec::new());
    Image::from_layer(layer).write().to_buffered(&mut out).map_err(|error| {
        Error::input(path.display().to_string(), format!("cannot encode the image: {error}"))
    })?;
    Ok(out.into_inner())
}

/// Where the bytes of `path` really go: through a symlink (or a chain of them) to its target.
fn resolve_output(path: &Path) -> Result<PathBuf> {
    let mut target = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&target) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&target).map_err(|e| Error::io(&target, e))?;
                target = match target.parent() {
                    Some(folder) if link.is_relative() => folder.join(link),
                    _ => link,
                };
            }
            _ => return Ok(target),
        }
    }
    Err(Error::input(path.display().to_string(), "too many levels of symbolic links"))
}

/// `bytes` into `path` through a temporary file in the same folder, complete or not at all.
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<()> {
    use std::io::Write;
    let target = resolve_output(path)?;
    let folder = match target.parent() {
        Some(f) if !f.as_os_str().is_empty() => f.to_path_buf(),
        _ => PathBuf::from("."),
    };
    clean_stale_partials(&folder);
    let failed = |e: std::io::Error| Error::Io {
        path: path.display().to_string(),
        error: std::io::Error::new(e.kind(), format!("writing: {e}")),
    };
    let (temporary, mut file) = create_temporary(&target).map_err(|e| {
        match e.kind() {
            std::io::ErrorKind::PermissionDenied | std::io::ErrorKind::ReadOnlyFilesystem => {
                Error::Io {
                    path: path.display().to_string(),
                    error: std::io::Error::new(
                        e.kind(),
                        format!(
                            "the folder {} may not be written (an image is written beside its name, then renamed over it): {e}",
                            folder.display()
                        ),
                    ),
                }
            }
            _ => failed(e),
        }
    })?;
    let _guard = TemporaryGuard::register(&temporary);
    let written = (|| -> std::io::Result<()> {
        // Fault injection for the tests: a pause with the temporary file open, so that a
        // signal can be sent during the write.
        if let Some(ms) =
            std::env::var("VKSHADE_FAULT_WRITE_PAUSE_MS").ok().and_then(|v| v.parse().ok())
        {
            std::thread::sleep(std::time::Duration::from_millis(ms));
        }
        file.write_all(bytes)?;
        file.flush()?;
        file.sync_all()
    })();
    if let Err(e) = written {
        let _ = std::fs::remove_file(&temporary);
        return Err(failed(e));
    }
    // Renamed while still open and locked: a cleaner never sees it unlocked under its name.
    let renamed = std::fs::rename(&temporary, &target);
    drop(file);
    renamed.map_err(|e| {
        let _ = std::fs::remove_file(&temporary);
        Error::io(path, e)
    })
}

/// A new temporary file beside `target`, created exclusively (`O_EXCL`) under a random name
/// and locked (`flock`) until it is closed.
fn create_temporary(target: &Path) -> std::io::Result<(PathBuf, std::fs::File)> {
    use std::os::unix::io::AsRawFd;
    let mut last = None;
    for _ in 0..8 {
        let temporary = temporary_path(target, random_suffix()?);
        match std::fs::OpenOptions::new().write(true).create_new(true).open(&temporary) {
            Ok(file) => {
                // SAFETY: flock on a descriptor this function owns.
                if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } != 0 {
                    let error = std::io::Error::last_os_error();
                    let _ = std::fs::remove_file(&temporary);
                    return Err(error);
                }
                return Ok((temporary, file));
            }
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last.unwrap_or_else(|| std::io::Error::other("no temporary name was free")))
}

/// 64 random bits from the kernel, as 16 hex digits.
fn random_suffix() -> std::io::Result<String> {
    let mut bytes = [0u8; 8];
    // SAFETY: getrandom writes at most `bytes.len()` bytes into the buffer.
    let got = unsafe { libc::getrandom(bytes.as_mut_ptr().cast(), bytes.len(), 0) };
    if got != bytes.len() as isize {
        return Err(std::io::Error::last_os_error());
    }
    Ok(bytes.iter().map(|b| format!("{b:02x}")).collect())
}

/// How old an unlocked temporary file must be before it is taken as a killed run's: older
/// than any gap between a writer's creating its file and locking it.
const STALE_AFTER: std::time::Duration = std::time::Duration::from_secs(10);

/// Removes the temporary files (`.NAME.RANDOM.partial`) in `folder` that no process holds
/// locked and that are older than `STALE_AFTER`: those of runs killed by a signal no handler
/// sees (SIGKILL, the OOM killer, a lost host). Once per folder per process, so that a run
/// of many images in one folder reads it once.
pub fn clean_stale_partials(folder: &Path) {
    use std::os::unix::io::AsRawFd;
    static CLEANED: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());
    {
        let Ok(mut cleaned) = CLEANED.lock() else { return };
        if cleaned.iter().any(|f| f == folder) {
            return;
        }
        cleaned.push(folder.to_path_buf());
    }
    let Ok(entries) = std::fs::read_dir(folder) else { return };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if !(name.starts_with('.') && name.ends_with(".partial")) {
            continue;
        }
        let Ok(metadata) = entry.metadata() else { continue };
        let old = metadata.modified().ok().and_then(|m| m.elapsed().ok());
        if !metadata.is_file() || old.is_none_or(|age| age < STALE_AFTER) {
            continue;
        }
        let Ok(file) = std::fs::File::open(entry.path()) else { continue };
        // SAFETY: flock on a descriptor this function owns; the lock goes with `file`.
        if unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) } == 0 {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

/// Reads a PNG or EXR (any format the image crate knows) as linear float RGBA; 8-bit
/// values become value / 255. Only from a regular file (a FIFO is an error before any read
/// could block) of at most `files::MAX_IMAGE_BYTES`.
pub fn read_image(path: &Path) -> Result<RenderedImage> {
    let bytes = crate::files::read_regular(path, crate::files::MAX_IMAGE_BYTES, "image")?;
    let image = image::ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| Error::io(path, e))?
        .decode()
        .map_err(|source| match source {
            image::ImageError::IoError(e) => Error::io(path, e),
            other => {
                Error::input(path.display().to_string(), format!("cannot read the image: {other}"))
            }
        })?;
    let image = image.to_rgba32f();
    Ok(RenderedImage {
        width: image.width(),
        height: image.height(),
        pixels: Pixels::Float32(image.into_raw()),
        depth: None,
    })
}

/// A temporary name beside `path` that fits any file system's 255-byte name limit: the
/// target's name shortened if need be, the random suffix, `.partial`.
fn temporary_path(path: &Path, random: String) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let suffix = format!(".{random}.partial");
    let mut stem = String::new();
    for c in name.chars() {
        if 1 + stem.len() + c.len_utf8() + suffix.len() > 255 {
            break;
        }
        stem.push(c);
    }
    path.with_file_name(format!(".{stem}{suffix}"))
}

/// The temporary file being written, removed if the process is ended by a signal
/// while it exists, by the handler `install_interrupt_cleanup` installs. The path is held as a
/// C string behind an atomic pointer, which is all an async-signal-safe handler may read.
struct TemporaryGuard;

static PENDING: AtomicPtr<libc::c_char> = AtomicPtr::new(std::ptr::null_mut());

/// The last registered path's C string, freed when the next is registered: by then the
/// guard that held it has taken it out of `PENDING`, so no handler can be reading it.
static LAST: AtomicPtr<libc::c_char> = AtomicPtr::new(std::ptr::null_mut());

impl TemporaryGuard {
    fn register(path: &Path) -> TemporaryGuard {
        use std::os::unix::ffi::OsStrExt;
        if let Ok(c) = std::ffi::CString::new(path.as_os_str().as_bytes()) {
            let raw = c.into_raw();
            PENDING.store(raw, Ordering::SeqCst);
            let previous = LAST.swap(raw, Ordering::SeqCst);
            if !previous.is_null() {
                // SAFETY: made by `CString::into_raw` above, in an earlier call, and no longer
                // in `PENDING` (its guard was dropped before this write began).
                drop(unsafe { std::ffi::CString::from_raw(previous) });
            }
        }
        TemporaryGuard
    }
}

impl Drop for TemporaryGuard {
    fn drop(&mut self) {
        PENDING.store(std::ptr::null_mut(), Ordering::SeqCst);
    }
}

extern "C" fn remove_and_exit(signal: libc::c_int) {
    let path = PENDING.load(Ordering::SeqCst);
    // SAFETY: unlink and _exit are async-signal-safe; `path` is null or the C string of the
    // write in progress, freed only after that write's guard is gone.
    unsafe {
        if !path.is_null() {
            libc::unlink(path);
        }
        libc::_exit(128 + signal);
    }
}

/// The signals whose default action ends the process and which a handler may catch: each
/// removes the temporary file of a write in progress first.
const ENDING_SIGNALS: [libc::c_int; 7] = [
    libc::SIGINT,
    libc::SIGTERM,
    libc::SIGHUP,
    libc::SIGPIPE,
    libc::SIGALRM,
    libc::SIGUSR1,
    libc::SIGUSR2,
];

/// Installs handlers for the signals that end a process (SIGINT, SIGTERM, SIGHUP, SIGPIPE,
/// SIGALRM, SIGUSR1, SIGUSR2) that remove the temporary file of a write in progress and exit
/// with the conventional status (128 + the signal). For programs (the command line); a
/// library user with handlers of its own may leave it alone. SIGKILL cannot be caught: its
/// temporary file is removed by a later write in that folder (`clean_stale_partials`).
pub fn install_interrupt_cleanup() {
    for signal in ENDING_SIGNALS {
        // SAFETY: a plain handler that only calls async-signal-safe functions.
        unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = remove_and_exit as *const () as libc::sighandler_t;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(signal, &action, std::ptr::null_mut());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unorm_conversion_is_the_contracts() {
        assert_eq!(to_unorm8(-1.0), 0);
        assert_eq!(to_unorm8(0.5), 128);
        assert_eq!(to_unorm8(0.5 / 255.0), 1);
        assert_eq!(to_unorm8(7.0), 255);
        assert_eq!(to_unorm8(f32::NAN), 0);
    }

    #[test]
    fn kind_follows_the_extension() {
        assert_eq!(OutputKind::from_path(Path::new("a/b.PNG")).unwrap(), OutputKind::Png);
        assert_eq!(
            OutputKind::from_path(Path::new("b.exr")).unwrap().color_format(),
            ColorFormat::Float32
        );
        assert!(OutputKind::from_path(Path::new("b.jpg"))
            .unwrap_err()
            .to_string()
            .contains(".png or .exr"));
    }

    #[test]
    fn writes_and_reads_back_both_formats() {
        let dir = std::env::temp_dir().join(format!("vkshade-output-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let image = RenderedImage {
            width: 2,
            height: 1,
            pixels: Pixels::Float32(vec![0.25, 2.0, -1.0, 1.0, 0.0, 0.5, 1.0, 1.0]),
            depth: None,
        };
        let png = dir.join("t.png");
        write_image(&png, &image).unwrap();
        let read = image::open(&png).unwrap().to_rgba8();
        assert_eq!(read.get_pixel(0, 0).0, [64, 255, 0, 255]);
        let exr = dir.join("t.exr");
        write_image(&exr, &image).unwrap();
        let read = image::open(&exr).unwrap().to_rgba32f();
        assert_eq!(read.get_pixel(0, 0).0, [0.25, 2.0, -1.0, 1.0]);
        // Nothing partial is left behind.
        let leftovers = std::fs::read_dir(&dir)
            .unwrap()
            .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().ends_with(".partial"))
            .count();
        assert_eq!(leftovers, 0);
    }
}
