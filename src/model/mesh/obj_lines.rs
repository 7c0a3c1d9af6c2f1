//! The lines of an OBJ, read and checked in one pass per chunk, the chunks on every core
//! vkshade may take (`crate::threads`): numbers finite, indices in range, faces of three or
//! more corners, each problem said as `file:line: what`, the first in the file.
//!
//! Two passes over the bytes: the first counts each chunk's lines and `v`, `vt`, `vn`
//! statements (a byte or two a line), so that the second knows, in every chunk, the line
//! numbers, the vertices before it (negative indices) and the vertices in the file (positive
//! indices may point forwards). Values are kept as tobj keeps them (f32, a homogeneous vertex
//! divided by its w in f32), faces fanned as tobj fans them ((0, 1, 2), (0, 2, 3) ...), so
//! that reading a file gives the mesh that reading it through tobj gave (a property test
//! compares the two on random files).

use std::path::Path;

use super::obj_fast::{self, is_blank, Fast};
use crate::error::{Error, Result};

/// The colour of a `v` line without one in a file where others have one: k_a and k_d as
/// they are.
const WHITE: [f32; 3] = [1.0; 3];

/// Below this, one chunk: threads cost more than they save.
const MIN_CHUNK_BYTES: usize = 1 << 20;

/// What the lines hold, in file order, indices 0-based into the whole file's lists.
#[derive(Default)]
pub(super) struct Lines {
    pub positions: Vec<[f32; 3]>,
    /// A colour per position where some `v` line has one (`v x y z r g b`; white for the
    /// lines without); `None` where none has.
    pub colors: Option<Vec<[f32; 3]>>,
    pub normals: Vec<[f32; 3]>,
    /// `vt` lines' u and v (0 where a line gives only u).
    pub uvs: Vec<[f32; 2]>,
    /// Per chunk, each triangle's position indices.
    pub triangles: Vec<Vec<[u32; 3]>>,
    /// Per chunk, each triangle's normal indices; `None` where some face names no normal.
    pub triangle_normals: Option<Vec<Vec<[u32; 3]>>>,
    /// Per chunk, each triangle's texture coordinate indices; `None` where some face corner
    /// names none.
    pub triangle_uvs: Option<Vec<Vec<[u32; 3]>>>,
    pub faces: usize,
    /// `mtllib` files, with their lines.
    pub libraries: Vec<(String, usize)>,
    /// Each `usemtl` name, with the line of its first use.
    pub material_names: Vec<(String, usize)>,
    /// Where the material in force changes: (first triangle, index into `material_names`, or
    /// `None` for the default); the first run starts at 0.
    pub material_runs: Vec<(usize, Option<u32>)>,
}

/// The counts the first pass takes of a chunk.
#[derive(Clone, Copy, Default)]
struct Counts {
    lines: usize,
    /// `v`, `vt`, `vn` statements.
    vertices: [usize; 3],
}

/// One chunk's part of `Lines`, its `usemtl` statements by name.
#[derive(Default)]
struct Chunk {
    positions: Vec<[f32; 3]>,
    /// A colour per position from the chunk's first coloured `v` on (white before it);
    /// empty while it has none.
    colors: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    uvs: Vec<[f32; 2]>,
    triangles: Vec<[u32; 3]>,
    triangle_normals: Vec<[u32; 3]>,
    all_normals: bool,
    triangle_uvs: Vec<[u32; 3]>,
    all_uvs: bool,
    faces: usize,
    libraries: Vec<(String, usize)>,
    /// (the chunk's triangles before it, the name or `None`, its 1-based line).
    usemtl: Vec<(usize, Option<String>, usize)>,
}

/// Reads `text` (no byte-order mark); `path` names it in messages.
pub(super) fn read(text: &str, path: &Path) -> Result<Lines> {
    let parts = crate::threads::cpu_threads().min(text.len() / MIN_CHUNK_BYTES).max(1);
    read_in(text, path, Way { parts, fast: true })
}

/// How `read_in` reads: in how many chunks, and whether through the fast reader where it can
/// (the tests read each file every way and compare).
#[derive(Clone, Copy)]
pub(super) struct Way {
    pub parts: usize,
    pub fast: bool,
}

pub(super) fn read_in(text: &str, path: &Path, way: Way) -> Result<Lines> {
    let chunks = split(text, way.parts);
    let counts: Vec<Counts> = on_threads(&chunks, path, |_, chunk| Ok(count(chunk)))?;
    let mut totals = [0usize; 3];
    for c in &counts {
        (0..3).for_each(|k| totals[k] += c.vertices[k]);
    }
    // Each chunk's first line and the vertices before it.
    let mut starts = Vec::with_capacity(chunks.len());
    let (mut line, mut before) = (0usize, [0usize; 3]);
    for c in &counts {
        starts.push((line, before));
        line += c.lines;
        (0..3).for_each(|k| before[k] += c.vertices[k]);
    }
    let read = on_threads(&chunks, path, |i, chunk| {
        let (first_line, before) = starts[i];
        // Sized from the counts (a face a line that is not a vertex's: a triangle at least),
        // so that no list is copied as it grows.
        let c = counts[i];
        let lists = Chunk {
            positions: Vec::with_capacity(c.vertices[0]),
            normals: Vec::with_capacity(c.vertices[2]),
            uvs: Vec::with_capacity(c.vertices[1]),
            triangles: Vec::with_capacity(c.lines - c.vertices.iter().sum::<usize>()),
            all_normals: true,
            all_uvs: true,
            ..Chunk::default()
        };
        let mut reader = Reader { path, totals, seen: before, chunk: lists, fast: way.fast };
        reader.read(chunk, first_line)?;
        Ok(reader.chunk)
    })?;
    Ok(merge(read))
}

/// `text` cut into about `parts` pieces at line ends (each piece whole lines).
fn split(text: &str, parts: usize) -> Vec<&str> {
    let parts = parts.max(1);
    let mut pieces = Vec::with_capacity(parts);
    let mut rest = text;
    for k in (1..parts).rev() {
        let target = rest.len() - rest.len() * k / (k + 1);
        let Some(end) = rest.as_bytes()[target..].iter().position(|&b| b == b'\n') else {
            break;
        };
        let (piece, after) = rest.split_at(target + end + 1);
        pieces.push(piece);
        rest = after;
    }
    pieces.push(rest);
    pieces
}

/// `work` on each chunk, on threads where there are several; the first error in chunk order.
fn on_threads<T: Send>(
    chunks: &[&str],
    path: &Path,
    work: impl Fn(usize, &str) -> Result<T> + Sync,
) -> Result<Vec<T>> {
    if chunks.len() == 1 {
        return Ok(vec![work(0, chunks[0])?]);
    }
    std::thread::scope(|scope| {
        let handles: Vec<_> = chunks
            .iter()
            .enumerate()
            .map(|(i, &chunk)| {
                let work = &work;
                scope.spawn(move || work(i, chunk))
            })
            .collect();
        handles
            .into_iter()
            .map(|handle| {
                handle.join().unwrap_or_else(|_| {
                    Err(Error::input(
                        path.display().to_string(),
                        "the OBJ reader failed on this file",
                    ))
                })
            })
            .collect()
    })
}

/// The slot (`v`, `vt`, `vn`) a keyword counts in.
fn slot(keyword: &str) -> Option<usize> {
    match keyword {
        "v" => Some(0),
        "vt" => Some(1),
        "vn" => Some(2),
        _ => None,
    }
}

/// Where the line that goes on at `at` ends (its `\n`, or the end of the text).
fn line_end(bytes: &[u8], at: usize) -> usize {
    memchr::memchr(b'\n', &bytes[at..]).map_or(bytes.len(), |k| at + k)
}

/// The words of the line at `start`, up to its comment, into `words`, and where the next line
/// starts. Byte by byte while the line is ASCII (whose whitespace is `is_blank`); a line with
/// another byte before its comment is read again as `statements` reads it (Unicode
/// whitespace), so that both give the same words.
fn words<'a>(text: &'a str, start: usize, words: &mut Vec<&'a str>) -> usize {
    let bytes = text.as_bytes();
    let mut i = start;
    loop {
        while i < bytes.len() && is_blank(bytes[i]) {
            i += 1;
        }
        if i == bytes.len() || bytes[i] == b'\n' {
            return i + 1;
        }
        if bytes[i] == b'#' {
            return line_end(bytes, i) + 1;
        }
        let first = i;
        while i < bytes.len() {
            match bytes[i] {
                b'\n' | b'#' => break,
                b if is_blank(b) => break,
                b if b >= 0x80 => {
                    let end = line_end(bytes, i);
                    let line = &text[start..end];
                    let line = line.split_once('#').map_or(line, |(before, _)| before);
                    words.clear();
                    words.extend(line.split_whitespace());
                    return end + 1;
                }
                _ => i += 1,
            }
        }
        // The word ends at an ASCII byte or the text's end: a character boundary.
        words.push(&text[first..i]);
    }
}

fn count(chunk: &str) -> Counts {
    let bytes = chunk.as_bytes();
    let (mut counts, mut at) = (Counts::default(), 0);
    let mut list = Vec::new();
    while at < bytes.len() {
        counts.lines += 1;
        let slot = match obj_fast::keyword_slot(bytes, at) {
            Some((slot, next)) => {
                at = next;
                slot
            }
            None => {
                list.clear();
                at = words(chunk, at, &mut list);
                list.first().and_then(|w| slot(w))
            }
        };
        if let Some(k) = slot {
            counts.vertices[k] += 1;
        }
    }
    counts
}

struct Reader<'p> {
    path: &'p Path,
    /// `v`, `vt`, `vn` in the file.
    totals: [usize; 3],
    /// `v`, `vt`, `vn` before the line being read.
    seen: [usize; 3],
    chunk: Chunk,
    fast: bool,
}

impl Reader<'_> {
    fn read(&mut self, text: &str, first_line: usize) -> Result<()> {
        let bytes = text.as_bytes();
        // One list of words for every line the general reader reads.
        let mut list: Vec<&str> = Vec::with_capacity(8);
        let (mut at, mut number) = (0, first_line);
        while at < bytes.len() {
            number += 1;
            if let Some((line, next)) =
                obj_fast::line(bytes, at, &self.totals).filter(|_| self.fast)
            {
                self.fast(line);
                at = next;
                continue;
            }
            list.clear();
            at = words(text, at, &mut list);
            if let Some((keyword, rest)) = list.split_first() {
                self.statement(keyword, rest, number)?;
            }
        }
        Ok(())
    }

    /// A line the fast reader read: what `statement` does with it.
    fn fast(&mut self, line: Fast) {
        match line {
            Fast::Position(p) => {
                self.chunk.positions.push(p);
                if !self.chunk.colors.is_empty() {
                    self.chunk.colors.push(WHITE);
                }
                self.seen[0] += 1;
            }
            Fast::Colored(p, color) => self.push_colored(p, color),
            Fast::Texture(t) => {
                self.chunk.uvs.push(t);
                self.seen[1] += 1;
            }
            Fast::Normal(n) => {
                self.chunk.normals.push(n);
                self.seen[2] += 1;
            }
            Fast::Face(corners, count) => {
                for k in 2..count {
                    self.chunk.triangles.push([corners[0][0], corners[k - 1][0], corners[k][0]]);
                }
                self.normals_of(&corners[..count]);
                self.chunk.faces += 1;
            }
        }
    }

    /// The face's triangles' normal and texture coordinate indices, each while every face
    /// has them.
    fn normals_of(&mut self, corners: &[[u32; 3]]) {
        if self.chunk.all_normals && corners.iter().any(|c| c[2] == u32::MAX) {
            self.chunk.all_normals = false;
            self.chunk.triangle_normals = Vec::new();
        }
        if self.chunk.all_normals {
            for k in 2..corners.len() {
                let normals = [corners[0][2], corners[k - 1][2], corners[k][2]];
                self.chunk.triangle_normals.push(normals);
            }
        }
        if self.chunk.all_uvs && corners.iter().any(|c| c[1] == u32::MAX) {
            self.chunk.all_uvs = false;
            self.chunk.triangle_uvs = Vec::new();
        }
        if self.chunk.all_uvs {
            for k in 2..corners.len() {
                self.chunk.triangle_uvs.push([corners[0][1], corners[k - 1][1], corners[k][1]]);
            }
        }
    }

    fn at(&self, number: usize, message: String) -> Error {
        Error::input(format!("{}:{number}", self.path.display()), message)
    }

    fn statement(&mut self, keyword: &str, words: &[&str], number: usize) -> Result<()> {
        match keyword {
            "v" | "vt" | "vn" => self.vertex(keyword, words, number),
            "f" => self.face(words, number),
            // Read here, not by tobj; a bare `usemtl` names nothing (the default material).
            "mtllib" => {
                let libraries = &mut self.chunk.libraries;
                libraries.extend(words.iter().map(|name| (name.to_string(), number)));
                Ok(())
            }
            "usemtl" => {
                let name = Some(words.join(" ")).filter(|n| !n.is_empty());
                self.chunk.usemtl.push((self.chunk.triangles.len(), name, number));
                Ok(())
            }
            // Groups, smoothing groups, points, lines and what no reader knows: nothing to draw.
            _ => Ok(()),
        }
    }

    fn vertex(&mut self, keyword: &str, words: &[&str], number: usize) -> Result<()> {
        let (slot, min, max) = match keyword {
            "v" => (0, 3, 4),
            "vt" => (1, 1, 3),
            _ => (2, 3, 3),
        };
        if keyword == "v" && words.len() == 6 {
            return self.colored_vertex(words, number);
        }
        if words.len() < min || words.len() > max {
            let colours = if keyword == "v" { " (or 6: x y z r g b)" } else { "" };
            return Err(self.at(
                number,
                format!("`{keyword}` needs {min} to {max} numbers{colours}, found {}", words.len()),
            ));
        }
        let mut values = [0.0f32; 4];
        for (value, word) in values.iter_mut().zip(words) {
            *value = finite(word).ok_or_else(|| {
                self.at(number, format!("`{keyword}`: `{word}` is not a finite number"))
            })?;
        }
        self.seen[slot] += 1;
        match slot {
            0 if words.len() == 4 => {
                let point = self.homogeneous(words, values, number)?;
                self.chunk.positions.push(point);
            }
            0 => self.chunk.positions.push([values[0], values[1], values[2]]),
            2 => {
                // A tiny normal may read as zero in f32 and not in f64: f64 decides, as the
                // check before this reader did.
                if values[..3].iter().all(|&v| v == 0.0) && words.iter().all(|w| parse64(w) == 0.0)
                {
                    return Err(self.at(number, "`vn` has zero length".to_string()));
                }
                self.chunk.normals.push([values[0], values[1], values[2]]);
            }
            _ => self.chunk.uvs.push([values[0], values[1]]),
        }
        if slot == 0 && !self.chunk.colors.is_empty() {
            self.chunk.colors.push(WHITE);
        }
        Ok(())
    }

    /// `v x y z r g b`, as MeshLab and others write vertex colours: the colour linear RGB,
    /// each value finite and at least 0, as a material's coefficients.
    fn colored_vertex(&mut self, words: &[&str], number: usize) -> Result<()> {
        let mut values = [0.0f32; 6];
        for (k, (value, word)) in values.iter_mut().zip(words).enumerate() {
            *value = finite(word).filter(|&v| k < 3 || v >= 0.0).ok_or_else(|| {
                let what = if k < 3 { "a finite number" } else { "a colour (finite, at least 0)" };
                self.at(number, format!("`v`: `{word}` is not {what}"))
            })?;
        }
        self.push_colored([values[0], values[1], values[2]], [values[3], values[4], values[5]]);
        Ok(())
    }

    /// A position with its colour (the chunk's earlier positions white, where it is the first).
    fn push_colored(&mut self, position: [f32; 3], color: [f32; 3]) {
        if self.chunk.colors.is_empty() {
            self.chunk.colors.resize(self.chunk.positions.len(), WHITE);
        }
        self.seen[0] += 1;
        self.chunk.positions.push(position);
        self.chunk.colors.push(color);
    }

    /// `v x y z w`: x/w, y/w, z/w in f32 as tobj divides, each finite (in f64, as the check
    /// before this reader said, and in f32).
    fn homogeneous(&self, words: &[&str], values: [f32; 4], number: usize) -> Result<[f32; 3]> {
        let w = values[3];
        if parse64(words[3]) == 0.0 {
            return Err(self.at(number, "`v` has w = 0 (a point at infinity)".to_string()));
        }
        let wide: Vec<f64> = words.iter().map(|w| parse64(w)).collect();
        let quotients = [wide[0] / wide[3], wide[1] / wide[3], wide[2] / wide[3]];
        let point = [values[0] / w, values[1] / w, values[2] / w];
        if quotients.iter().any(|q| !(q.is_finite() && q.abs() <= f32::MAX as f64))
            || point.iter().any(|p| !p.is_finite())
        {
            return Err(self.at(
                number,
                format!(
                    "`v`: x/w, y/w, z/w = {}, {}, {} is not finite",
                    quotients[0], quotients[1], quotients[2]
                ),
            ));
        }
        Ok(point)
    }

    fn face(&mut self, words: &[&str], number: usize) -> Result<()> {
        if words.len() < 3 {
            return Err(
                self.at(number, format!("a face needs at least 3 corners, found {}", words.len()))
            );
        }
        let corners =
            words.iter().map(|word| self.corner(word, number)).collect::<Result<Vec<_>>>()?;
        for k in 2..corners.len() {
            self.chunk.triangles.push([corners[0][0], corners[k - 1][0], corners[k][0]]);
        }
        self.normals_of(&corners);
        self.chunk.faces += 1;
        Ok(())
    }

    /// A corner's position, texture coordinate and normal indices (0-based; `u32::MAX` where
    /// it names none).
    fn corner(&mut self, word: &str, number: usize) -> Result<[u32; 3]> {
        let not_corner = || format!("`{word}` is not a face corner (v, v/t, v//n or v/t/n)");
        if word.bytes().filter(|&b| b == b'/').count() > 2 || word.starts_with('/') {
            return Err(self.at(number, not_corner()));
        }
        let names = ["vertex", "texture coordinate", "normal"];
        let mut corner = [u32::MAX; 3];
        for (slot, part) in word.split('/').enumerate() {
            if part.is_empty() {
                continue;
            }
            let index = index(part)
                .ok_or_else(|| self.at(number, format!("`{word}`: `{part}` is not an index")))?;
            let absolute = match index > 0 {
                true => (index as usize <= self.totals[slot]).then(|| index as usize - 1),
                false => (index != 0 && index.unsigned_abs() as usize <= self.seen[slot])
                    .then(|| (self.seen[slot] as i64 + index) as usize),
            };
            let Some(absolute) = absolute else {
                let count = if index > 0 { self.totals[slot] } else { self.seen[slot] };
                return Err(self.at(
                    number,
                    format!(
                        "`{word}` refers to {} {index}, but {count} are defined{}",
                        names[slot],
                        if index > 0 { "" } else { " before this line" }
                    ),
                ));
            };
            corner[slot] = absolute as u32;
        }
        Ok(corner)
    }
}

/// A number as tobj reads it (f32), where it is finite and, in f64, within f32's range (the
/// check before this reader: a number just over f32::MAX rounds down to it in f32).
fn finite(word: &str) -> Option<f32> {
    let value = word.parse::<f32>().ok().filter(|v| v.is_finite())?;
    (value.abs() < f32::MAX || parse64(word).abs() <= f32::MAX as f64).then_some(value)
}

fn parse64(word: &str) -> f64 {
    word.parse::<f64>().unwrap_or(f64::NAN)
}

/// An index as `i64` reads it (an optional sign, decimal digits), without its general path
/// for the common unsigned case.
fn index(part: &str) -> Option<i64> {
    let bytes = part.as_bytes();
    if bytes.len() <= 18 && bytes.iter().all(u8::is_ascii_digit) {
        return Some(bytes.iter().fold(0i64, |n, &b| n * 10 + i64::from(b - b'0')));
    }
    part.parse().ok()
}

/// The chunks joined: their vertices in order, their `usemtl` names numbered by first use.
fn merge(chunks: Vec<Chunk>) -> Lines {
    let mut lines = Lines::default();
    let all_normals = chunks.iter().all(|c| c.all_normals);
    let all_uvs = chunks.iter().all(|c| c.all_uvs);
    let mut triangle_uvs = Vec::new();
    let colored = chunks.iter().any(|c| !c.colors.is_empty());
    let mut colors = Vec::new();
    let mut triangle_normals = Vec::new();
    let mut names: std::collections::HashMap<String, u32> = Default::default();
    let mut base = 0usize;
    for chunk in chunks {
        lines.positions.extend_from_slice(&chunk.positions);
        if colored {
            match chunk.colors.is_empty() {
                true => colors.resize(lines.positions.len(), WHITE),
                false => colors.extend_from_slice(&chunk.colors),
            }
        }
        lines.normals.extend_from_slice(&chunk.normals);
        lines.uvs.extend_from_slice(&chunk.uvs);
        lines.faces += chunk.faces;
        lines.libraries.extend(chunk.libraries);
        for (at, name, number) in chunk.usemtl {
            let material = name.map(|name| {
                let next = lines.material_names.len() as u32;
                *names.entry(name.clone()).or_insert_with(|| {
                    lines.material_names.push((name, number));
                    next
                })
            });
            lines.material_runs.push((base + at, material));
        }
        base += chunk.triangles.len();
        lines.triangles.push(chunk.triangles);
        if all_normals {
            triangle_normals.push(chunk.triangle_normals);
        }
        if all_uvs {
            triangle_uvs.push(chunk.triangle_uvs);
        }
    }
    lines.triangle_uvs = all_uvs.then_some(triangle_uvs);
    lines.triangle_normals = all_normals.then_some(triangle_normals);
    lines.colors = colored.then_some(colors);
    lines
}
