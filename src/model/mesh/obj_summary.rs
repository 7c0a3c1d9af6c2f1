//! What the memory budget needs of an OBJ before it is read as a mesh: the triangles its faces
//! make once fanned, whether its vertices have colours, the texture files its material
//! libraries name. One pass over the file through a buffer of a fixed size (a large file's
//! parts on every core, each through its own): the budget holds no copy of the file (the
//! mesh's reading makes the one copy it counts) and touches no fresh page for it.

use std::path::{Path, PathBuf};

use super::mtl::MapFiles;
use crate::error::{Error, Result};

/// An OBJ file as the budget sees it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ObjSummary {
    /// The file's size.
    pub bytes: u64,
    /// The triangles its faces make once fanned (a face of n corners makes n - 2).
    pub triangles: u64,
    /// Its first `v` line has six numbers (`v x y z r g b`: vertex colours; a file colours all
    /// its vertices or none, as the tools that write them do).
    pub colors: bool,
    /// It has a `vt` line (texture coordinates, which its maps read).
    pub uvs: bool,
    /// The `mtllib` files it names, relative to its folder, in the order named.
    pub libraries: Vec<PathBuf>,
}

impl ObjSummary {
    /// The texture files its material libraries name for their sampled maps (without decoding
    /// any), and whether one is a normal map. A library that cannot be read is left to the
    /// reading of the mesh, which names it.
    pub fn map_files(&self) -> MapFiles {
        let mut found = MapFiles::default();
        let mut seen = std::collections::HashSet::new();
        for library in &self.libraries {
            let limit = crate::files::MAX_SCENE_BYTES;
            if let Ok(text) = crate::files::read_regular(library, limit, "material library") {
                let maps = super::mtl::map_files(&text, library);
                found.normal_mapped |= maps.normal_mapped;
                found.slots |= maps.slots;
                for file in maps.files {
                    found.add(file, &mut seen);
                }
            }
        }
        found
    }
}

/// The bytes read at a time: a few hundred read calls for a large mesh, and a buffer that
/// stays in the cache.
const BLOCK: usize = 1 << 20;

/// The summary of the OBJ file at `path`, read as `files::read_regular` reads (a regular file,
/// at most `MAX_MESH_BYTES`, the same errors) but a block at a time.
pub fn summary(path: &Path) -> Result<ObjSummary> {
    let (file, len) = crate::files::open_regular(path, crate::files::MAX_MESH_BYTES, "mesh")?;
    // The budget runs before anything else is started: a large file's parts on every core.
    let parts = crate::threads::cpu_threads().min((len / PART_BYTES) as usize).max(1);
    summary_in_parts(&file, len, parts, path, BLOCK)
}

/// A part of a file scanned on its own thread takes at least this many bytes.
const PART_BYTES: u64 = 8 << 20;

/// Reading at an offset, as `pread` does (a file; bytes in memory for the tests).
pub(super) trait ReadAt: Sync {
    fn read_at(&self, buf: &mut [u8], offset: u64) -> std::io::Result<usize>;
}

impl ReadAt for std::fs::File {
    fn read_at(&self, buf: &mut [u8], offset: u64) -> std::io::Result<usize> {
        std::os::unix::fs::FileExt::read_at(self, buf, offset)
    }
}

impl ReadAt for [u8] {
    fn read_at(&self, buf: &mut [u8], offset: u64) -> std::io::Result<usize> {
        let rest = self.get(offset as usize..).unwrap_or_default();
        let n = rest.len().min(buf.len());
        buf[..n].copy_from_slice(&rest[..n]);
        Ok(n)
    }
}

/// `summary` of a source of `len` bytes in `parts` parts on as many threads, each scanning the
/// lines that start in it (the last one reads on to the end, however far the file has grown
/// since it was opened): the same summary as one scan.
pub(super) fn summary_in_parts(
    source: &(impl ReadAt + ?Sized),
    len: u64,
    parts: usize,
    path: &Path,
    block: usize,
) -> Result<ObjSummary> {
    let parts = parts.max(1) as u64;
    let bounds: Vec<u64> = (0..=parts).map(|k| len * k / parts).collect();
    let scans: Vec<std::io::Result<(Scan, u64)>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..parts as usize)
            .map(|k| {
                let (start, end) = (bounds[k], bounds[k + 1]);
                let end = (k + 1 < parts as usize).then_some(end);
                scope.spawn(move || scan_part(source, start, end, block))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|_| Err(std::io::Error::other("a scan failed"))))
            .collect()
    });
    let mut whole = Scan::default();
    let mut total = 0;
    for scan in scans {
        let (scan, reached) = scan.map_err(|e| Error::io(path, e))?;
        whole.triangles += scan.triangles;
        whole.colors = whole.colors.or(scan.colors);
        whole.uvs |= scan.uvs;
        whole.libraries.extend(scan.libraries);
        total = total.max(reached);
    }
    let limit = crate::files::MAX_MESH_BYTES;
    if total > limit {
        return Err(Error::input(
            path.display().to_string(),
            format!("grew beyond what a mesh may be ({limit} bytes) while it was read"),
        ));
    }
    Ok(whole.finish(total, path))
}

/// The lines that start at or after `start` and before `end` (to the end of the source
/// without one), `block` bytes read at a time, and how far it read. A part after the first
/// begins after the first line end at or after `start - 1`: a line that runs into it from the
/// part before is that part's.
fn scan_part(
    source: &(impl ReadAt + ?Sized),
    start: u64,
    end: Option<u64>,
    block: usize,
) -> std::io::Result<(Scan, u64)> {
    let mut scan = Scan { started: start > 0, ..Scan::default() };
    let mut buffer = vec![0u8; block.max(1)];
    let mut pos = start.saturating_sub(1);
    let mut skipping = start > 0;
    // The start of a line that runs past the block read so far, and where that line starts.
    let (mut carry, mut line_start) = (Vec::new(), start);
    let past = |at: u64| end.is_some_and(|e| at >= e);
    loop {
        if !skipping && past(line_start) {
            return Ok((scan, pos));
        }
        let limit = crate::files::MAX_MESH_BYTES;
        let n = match source.read_at(&mut buffer, pos) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        let (bytes, at) = (&buffer[..n], pos);
        pos += n as u64;
        if pos > limit.saturating_add(1) {
            return Ok((scan, pos));
        }
        let mut i = 0;
        if skipping {
            let Some(k) = memchr::memchr(b'\n', bytes) else { continue };
            (i, skipping, line_start) = (k + 1, false, at + k as u64 + 1);
        }
        let first = i;
        for k in memchr::memchr_iter(b'\n', &bytes[first..]) {
            if past(line_start) {
                return Ok((scan, pos));
            }
            let line = &bytes[i..first + k];
            if carry.is_empty() {
                scan.line(line);
            } else {
                carry.extend_from_slice(line);
                scan.line(&carry);
                carry.clear();
            }
            i = first + k + 1;
            line_start = at + i as u64;
        }
        carry.extend_from_slice(&bytes[i..]);
    }
    // The last line, without its end.
    if !skipping && !past(line_start) {
        scan.line(&carry);
    }
    Ok((scan, pos))
}

/// The summary of bytes in memory (`path` names their folder).
pub fn summary_of_bytes(bytes: &[u8], path: &Path) -> ObjSummary {
    let mut scan = Scan::default();
    lines(bytes, &mut scan);
    scan.finish(bytes.len() as u64, path)
}

/// Each line of `bytes` (split at `\n`, the last one without its end) into `scan`.
fn lines(bytes: &[u8], scan: &mut Scan) {
    let mut start = 0;
    for end in memchr::memchr_iter(b'\n', bytes) {
        scan.line(&bytes[start..end]);
        start = end + 1;
    }
    scan.line(&bytes[start.min(bytes.len())..]);
}

/// The lines seen so far.
#[derive(Default)]
struct Scan {
    /// Past the first line (whose byte-order mark is not part of it).
    started: bool,
    triangles: u64,
    /// Whether the first `v` line had six numbers, once one was seen.
    colors: Option<bool>,
    /// A `vt` line was seen.
    uvs: bool,
    libraries: Vec<Vec<u8>>,
}

impl Scan {
    fn line(&mut self, line: &[u8]) {
        let line = match std::mem::replace(&mut self.started, true) {
            false => line.strip_prefix("\u{feff}".as_bytes()).unwrap_or(line),
            true => line,
        };
        // The keyword first: most lines are done with after a byte or two.
        let start = line.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(line.len());
        let blank = |b: &u8| b.is_ascii_whitespace();
        match line[start..].split_first() {
            Some((b'f', rest)) => self.triangles += face_triangles(rest),
            Some((b'v', rest)) if self.colors.is_none() && rest.first().is_some_and(blank) => {
                let rest = rest.split(|&b| b == b'#').next().unwrap_or(rest);
                self.colors = Some(rest.split(blank).filter(|w| !w.is_empty()).count() == 6);
            }
            Some((b'v', [b't', next, ..])) if blank(next) => self.uvs = true,
            Some((b'm', _)) => {
                let Some(names) = line[start..].trim_ascii_end().strip_prefix(b"mtllib") else {
                    return;
                };
                if names.first().is_some_and(blank) {
                    let names = names.split(blank).filter(|w| !w.is_empty());
                    self.libraries.extend(names.map(<[u8]>::to_vec));
                }
            }
            _ => {}
        }
    }

    fn finish(self, bytes: u64, path: &Path) -> ObjSummary {
        let folder = path.parent().unwrap_or(Path::new("."));
        let libraries = self
            .libraries
            .iter()
            .filter_map(|name| std::str::from_utf8(name).ok())
            .map(|name| folder.join(name))
            .collect();
        ObjSummary {
            bytes,
            triangles: self.triangles,
            colors: self.colors.unwrap_or(false),
            uvs: self.uvs,
            libraries,
        }
    }
}

/// The triangles of a face line, given what follows its `f` (none where the keyword goes on:
/// `fo` is not a face).
fn face_triangles(rest: &[u8]) -> u64 {
    if rest.first().is_some_and(|&b| !b.is_ascii_whitespace() && b != b'#') {
        return 0;
    }
    // Its corners: the words up to a comment.
    let (mut corners, mut in_word) = (0u64, false);
    for &b in rest.iter().take_while(|&&b| b != b'#') {
        let word = !b.is_ascii_whitespace();
        corners += (word && !in_word) as u64;
        in_word = word;
    }
    corners.saturating_sub(2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Lines a summary reads, and some it must pass over, joined by `\n` or `\r\n`.
    fn obj_text() -> impl Strategy<Value = Vec<u8>> {
        let line = prop_oneof![
            Just("f 1 2 3".to_string()),
            Just("f 1/1 2/2 3/3 4/4 # four".to_string()),
            Just("  f\t1 2 3 4 5".to_string()),
            Just("fo 1 2 3".to_string()),
            Just("f#".to_string()),
            Just("v 0 0 0".to_string()),
            Just("v 0 0 0 1 1 1".to_string()),
            Just("vt 0.5 0.5".to_string()),
            Just("mtllib a.mtl b.mtl".to_string()),
            Just("mtllibx.mtl".to_string()),
            Just("# mtllib c.mtl".to_string()),
            Just(String::new()),
            "[a-z0-9 /#\t]{0,40}",
        ];
        (proptest::collection::vec(line, 0..60), any::<bool>(), any::<bool>()).prop_map(
            |(lines, crlf, bom)| {
                let end = if crlf { "\r\n" } else { "\n" };
                let text = format!("{}{}", if bom { "\u{feff}" } else { "" }, lines.join(end));
                text.into_bytes()
            },
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]
        /// Read a block at a time, whatever the block's size, the file gives what it gives whole.
        #[test]
        fn any_block_size_gives_the_whole_files_summary(text in obj_text(), block in 1usize..64) {
            let path = Path::new("dir/x.obj");
            let whole = summary_of_bytes(&text, path);
            let blocks = summary_in_parts(text.as_slice(), text.len() as u64, 1, path, block);
            let blocks = blocks.unwrap();
            prop_assert_eq!(&blocks, &whole);
            prop_assert_eq!(whole.bytes, text.len() as u64);
        }

        /// In parts on threads, each scanning the lines that start in it, the file gives what
        /// it gives whole, whatever the parts and the block size.
        #[test]
        fn any_parts_give_the_whole_files_summary(
            text in obj_text(), parts in 1usize..6, block in 1usize..40
        ) {
            let path = Path::new("dir/x.obj");
            let whole = summary_of_bytes(&text, path);
            let len = text.len() as u64;
            let split = summary_in_parts(text.as_slice(), len, parts, path, block).unwrap();
            prop_assert_eq!(&split, &whole);
        }
    }

    #[test]
    fn faces_colours_and_libraries_are_counted_from_their_lines() {
        let text = "\u{feff}v 0 0 0 1 1 1\nv 1 0 0\nmtllib a.mtl  b.mtl\r\n# mtllib no.mtl\nf 1 2 3 4\r\nfo 1 2 3\nf#1 2 3\n  f 1 2 3";
        let s = summary_of_bytes(text.as_bytes(), Path::new("d/m.obj"));
        assert_eq!(s.triangles, 3);
        assert!(s.colors);
        assert_eq!(s.libraries, [PathBuf::from("d/a.mtl"), PathBuf::from("d/b.mtl")]);
        // Only the first v line says whether the file has colours.
        assert!(!summary_of_bytes(b"v 0 0 0\nv 1 0 0 1 1 1\n", Path::new("m.obj")).colors);
        // Texture coordinates: a `vt` line, not `vn`, nor `vtx` or `vt` in a comment.
        assert!(!s.uvs);
        let uvs = |text: &str| summary_of_bytes(text.as_bytes(), Path::new("m.obj")).uvs;
        assert!(uvs("v 0 0 0\n  vt 0.5 0.5\n") && uvs("vt\t0 0"));
        assert!(!uvs("vn 0 0 1\nvtx 1\n# vt 0 0\nvt\n"));
    }
}
