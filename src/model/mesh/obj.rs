//! Wavefront OBJ through `tobj`, behind a line-by-line check of our own.
//!
//! tobj 4.0.5 accepts NaN and zero normals silently, panics in debug builds on out-of-range
//! negative indices, and panics on short MTL colour lines. So every line tobj will read is
//! checked here first (numbers finite, indices in range, faces of at least three corners) and
//! reported as `file:line: what`; MTL files are never read (materials come from the scene);
//! and the tobj call runs under `catch_unwind` in case a panic we have not found remains.

use glam::DVec3;
use std::path::Path;

use super::Topology;
use crate::error::{Error, Result};

/// What the check learned that the loader needs. (The check also gives the text tobj reads:
/// comments removed, a lone texture coordinate padded, faces with absolute indices after all
/// the vertex data, so that comments at line ends, `vt u` and forward references, which tobj
/// 4.0.5 rejects or misreads, load as the OBJ format defines them.)
struct Summary {
    faces: usize,
    /// Every face corner names a normal.
    all_normals: bool,
    /// `mtllib` files, with their lines.
    libraries: Vec<(String, usize)>,
    /// Each `usemtl` name, with the line of its first use.
    material_names: Vec<(String, usize)>,
    /// Each face's triangles (corners - 2) and the `usemtl` in force (an index into
    /// `material_names`), in file order.
    faces_materials: Vec<(u32, Option<u32>)>,
}

#[cfg(test)]
pub fn load(path: &Path) -> Result<Topology> {
    load_with(path, true)
}

/// `load`; without `materials`, the `mtllib` files are not read (a scene material replaces
/// them) and the topology has none.
pub fn load_with(path: &Path, materials: bool) -> Result<Topology> {
    let bytes = crate::files::read_regular(path, crate::files::MAX_MESH_BYTES, "mesh")?;
    parse_with(&bytes, path, materials)
}

/// How many triangles the OBJ's faces make once fanned (a face of n corners makes n - 2),
/// counted from the bytes without building anything: what the memory budget charges.
pub fn count_triangles(bytes: &[u8]) -> u64 {
    let bytes = bytes.strip_prefix("\u{feff}".as_bytes()).unwrap_or(bytes);
    let mut triangles = 0u64;
    for line in bytes.split(|&b| b == b'\n') {
        // The keyword first: a line that is not a face is done with after a byte or two.
        let start = line.iter().position(|b| !b.is_ascii_whitespace()).unwrap_or(line.len());
        let Some((b'f', rest)) = line[start..].split_first() else { continue };
        if rest.first().is_some_and(|&b| !b.is_ascii_whitespace() && b != b'#') {
            continue;
        }
        // Its corners: the words up to a comment.
        let (mut corners, mut in_word) = (0u64, false);
        for &b in rest.iter().take_while(|&&b| b != b'#') {
            let word = !b.is_ascii_whitespace();
            corners += (word && !in_word) as u64;
            in_word = word;
        }
        triangles += corners.saturating_sub(2);
    }
    triangles
}

/// An OBJ file's bytes; `path` names it in messages (and its folder holds the `mtllib` files).
pub fn parse(bytes: &[u8], path: &Path) -> Result<Topology> {
    parse_with(bytes, path, true)
}

fn parse_with(bytes: &[u8], path: &Path, read_materials: bool) -> Result<Topology> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count() + 1;
        Error::input(format!("{}:{line}", path.display()), "not UTF-8 text")
    })?;
    // A byte-order mark is not part of the first line.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let (summary, sanitized) = check(text, path)?;
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let loaded = std::panic::catch_unwind(|| {
        let mut reader = std::io::BufReader::new(sanitized.as_bytes());
        tobj::load_obj_buf(&mut reader, &options, |_| Err(tobj::LoadError::OpenFileFailed))
    });
    let models = match loaded {
        Ok(Ok((models, _materials))) => models,
        Ok(Err(e)) => {
            return Err(Error::input(
                path.display().to_string(),
                format!("cannot read the OBJ: {e}"),
            ))
        }
        Err(_) => {
            return Err(Error::input(
                path.display().to_string(),
                "the OBJ reader failed on this file",
            ))
        }
    };
    let mut topology = Topology::default();
    let mut corner_normals = Vec::new();
    for model in &models {
        let mesh = &model.mesh;
        let base = topology.positions.len() as u32;
        topology.positions.extend(
            mesh.positions
                .chunks_exact(3)
                .map(|p| DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)),
        );
        let vertex_count = mesh.positions.len() / 3;
        let normal_count = mesh.normals.len() / 3;
        for (t, corners) in mesh.indices.chunks_exact(3).enumerate() {
            if corners.iter().any(|&i| i as usize >= vertex_count) {
                return Err(Error::input(
                    path.display().to_string(),
                    "a face refers to a vertex that is not defined",
                ));
            }
            topology.triangles.push([corners[0] + base, corners[1] + base, corners[2] + base]);
            if summary.all_normals {
                let normal = |k: usize| -> Result<DVec3> {
                    let i = *mesh.normal_indices.get(3 * t + k).unwrap_or(&u32::MAX) as usize;
                    if i >= normal_count {
                        return Err(Error::input(
                            path.display().to_string(),
                            "a face refers to a normal that is not defined",
                        ));
                    }
                    let n = &mesh.normals[3 * i..3 * i + 3];
                    Ok(super::normals::unit_or_zero(DVec3::new(
                        n[0] as f64,
                        n[1] as f64,
                        n[2] as f64,
                    )))
                };
                corner_normals.push([normal(0)?, normal(1)?, normal(2)?]);
            }
        }
    }
    if topology.triangles.is_empty() || summary.faces == 0 {
        return Err(Error::input(path.display().to_string(), "the OBJ has no faces (f lines)"));
    }
    if summary.all_normals {
        topology.corner_normals = Some(corner_normals);
    }
    if read_materials {
        materials(&mut topology, &summary, path)?;
    }
    Ok(weld_positions(topology))
}

/// The `usemtl` groups' materials from the `mtllib` files (relative to the OBJ's folder):
/// `topology.materials` and a material per triangle. Nothing for an OBJ without `usemtl`.
fn materials(topology: &mut Topology, summary: &Summary, path: &Path) -> Result<()> {
    let folder = path.parent().unwrap_or(Path::new("."));
    if summary.material_names.is_empty() {
        // Nothing uses the libraries, so they are not read; one that is missing is said.
        for (name, line) in &summary.libraries {
            if !folder.join(name).is_file() {
                topology.warnings.push(format!(
                    "{}:{line}: mtllib {name}: no such file (no `usemtl` uses it)",
                    path.display()
                ));
            }
        }
        return Ok(());
    }
    let mut library: Vec<super::mtl::MtlMaterial> = Vec::new();
    for (name, line) in &summary.libraries {
        let file = folder.join(name);
        let bytes =
            crate::files::read_regular(&file, crate::files::MAX_SCENE_BYTES, "material library")
                .map_err(|e| {
                    Error::input(
                        format!("{}:{line}", path.display()),
                        format!("mtllib {name}: {e}"),
                    )
                })?;
        let (materials, warnings) = super::mtl::parse(&bytes, &file)?;
        topology.warnings.extend(warnings);
        library.extend(materials);
    }
    // By name, the first definition of each (no pass over the library per `usemtl`).
    let mut by_name: std::collections::HashMap<&str, usize> = Default::default();
    for (index, m) in library.iter().enumerate() {
        by_name.entry(m.name.as_str()).or_insert(index);
    }
    for (name, line) in &summary.material_names {
        let Some(found) = by_name.get(name.as_str()).and_then(|&i| library.get(i)) else {
            let libraries: Vec<&str> = summary.libraries.iter().map(|(n, _)| n.as_str()).collect();
            return Err(Error::input(
                format!("{}:{line}", path.display()),
                match libraries.is_empty() {
                    true => format!("usemtl {name}: no `mtllib` names a material library"),
                    false => format!("usemtl {name}: no such material in {}", libraries.join(", ")),
                },
            ));
        };
        topology.materials.push(found.material);
    }
    let mut per_triangle = Vec::with_capacity(topology.triangles.len());
    for &(triangles, material) in &summary.faces_materials {
        per_triangle.extend(std::iter::repeat_n(material.unwrap_or(u32::MAX), triangles as usize));
    }
    if per_triangle.len() != topology.triangles.len() {
        return Err(Error::input(
            path.display().to_string(),
            format!(
                "the faces make {} triangles, but the OBJ reader gave {}: cannot assign their materials",
                per_triangle.len(),
                topology.triangles.len()
            ),
        ));
    }
    topology.triangle_materials = per_triangle;
    Ok(())
}

/// tobj gives each `o`/`g` group its own copy of the vertices it uses, so a vertex shared by
/// two groups (a roof's slope and gable) would never be averaged; and a file may write one
/// point twice (`-0.000000` and `0.000000`). Positions equal in value are merged into one
/// vertex; triangles and corner normals are unchanged.
fn weld_positions(topology: Topology) -> Topology {
    let mut seen: std::collections::HashMap<[u64; 3], u32, super::FastHash> =
        std::collections::HashMap::with_capacity_and_hasher(
            topology.positions.len(),
            super::FastHash::default(),
        );
    let mut positions = Vec::with_capacity(topology.positions.len());
    let remap: Vec<u32> = topology
        .positions
        .iter()
        .map(|p| {
            *seen.entry(super::value_bits(*p)).or_insert_with(|| {
                positions.push(*p);
                (positions.len() - 1) as u32
            })
        })
        .collect();
    let triangles = topology.triangles.iter().map(|t| t.map(|i| remap[i as usize])).collect();
    Topology { positions, triangles, ..topology }
}

/// Checks every line tobj reads; returns the first problem as `file:line: message`, or the
/// summary and the text for tobj (see `Summary`).
fn check(text: &str, path: &Path) -> Result<(Summary, String)> {
    let mut vertex_lines = String::new();
    let mut other_lines = String::new();
    // Forward references are legal for positive indices, so count first.
    let mut totals = [0usize; 3];
    for line in text.lines() {
        match super::statements::first_word(line).0 {
            "v" => totals[0] += 1,
            "vt" => totals[1] += 1,
            "vn" => totals[2] += 1,
            _ => {}
        }
    }
    let mut seen = [0usize; 3];
    let mut summary = Summary {
        faces: 0,
        all_normals: true,
        libraries: Vec::new(),
        material_names: Vec::new(),
        faces_materials: Vec::new(),
    };
    let mut current_material: Option<u32> = None;
    // One list of words for every line (a dense OBJ has millions of lines).
    let mut words: Vec<&str> = Vec::new();
    for (number, line, keyword, rest) in super::statements::statements(text) {
        words.clear();
        words.extend(rest.split_whitespace());
        let at =
            |message: String| Error::input(format!("{}:{}", path.display(), number + 1), message);
        match keyword {
            "vt" if words.len() == 1 => {
                vertex_lines.push_str(&format!("vt {} 0\n", words[0]));
            }
            "v" | "vt" | "vn" => {
                vertex_lines.push_str(keyword);
                for w in &words {
                    vertex_lines.push(' ');
                    vertex_lines.push_str(w);
                }
                vertex_lines.push('\n');
            }
            // Read here, not by tobj; a bare `usemtl` names nothing (the default material).
            "mtllib" => {
                for name in &words {
                    summary.libraries.push((name.to_string(), number + 1));
                }
            }
            "usemtl" => {
                let name = words.join(" ");
                current_material = if name.is_empty() {
                    None
                } else {
                    let found = summary.material_names.iter().position(|(n, _)| *n == name);
                    Some(found.unwrap_or_else(|| {
                        summary.material_names.push((name, number + 1));
                        summary.material_names.len() - 1
                    }) as u32)
                };
            }
            "f" => {}
            _ => {
                other_lines.push_str(line.trim());
                other_lines.push('\n');
            }
        }
        match keyword {
            "v" | "vt" | "vn" => {
                let (slot, min, max) = match keyword {
                    "v" => (0, 3, 4),
                    "vt" => (1, 1, 3),
                    _ => (2, 3, 3),
                };
                if words.len() < min || words.len() > max {
                    return Err(at(format!(
                        "`{keyword}` needs {min} to {max} numbers, found {}",
                        words.len()
                    )));
                }
                let mut values = [0.0f64; 4];
                for (value, word) in values.iter_mut().zip(&words) {
                    *value = word
                        .parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite() && v.abs() <= f32::MAX as f64)
                        .ok_or_else(|| {
                            at(format!("`{keyword}`: `{word}` is not a finite number"))
                        })?;
                }
                // A homogeneous vertex: tobj divides by w; what it gets must be finite too.
                if keyword == "v" && words.len() == 4 {
                    let w = values[3];
                    if w == 0.0 {
                        return Err(at("`v` has w = 0 (a point at infinity)".to_string()));
                    }
                    if values[..3]
                        .iter()
                        .any(|&v| !((v / w).is_finite() && (v / w).abs() <= f32::MAX as f64))
                    {
                        return Err(at(format!(
                            "`v`: x/w, y/w, z/w = {}, {}, {} is not finite",
                            values[0] / w,
                            values[1] / w,
                            values[2] / w
                        )));
                    }
                }
                if keyword == "vn" && values[..3].iter().all(|&v| v == 0.0) {
                    return Err(at("`vn` has zero length".to_string()));
                }
                seen[slot] += 1;
            }
            "f" => {
                if words.len() < 3 {
                    return Err(at(format!(
                        "a face needs at least 3 corners, found {}",
                        words.len()
                    )));
                }
                // Each corner checked and written again with absolute indices, in one pass
                // and without an allocation (a dense OBJ has millions of corners).
                other_lines.push('f');
                for word in &words {
                    let count = word.bytes().filter(|&b| b == b'/').count() + 1;
                    if count > 3 || word.starts_with('/') {
                        return Err(at(format!(
                            "`{word}` is not a face corner (v, v/t, v//n or v/t/n)"
                        )));
                    }
                    let names = ["vertex", "texture coordinate", "normal"];
                    other_lines.push(' ');
                    let mut has_normal = false;
                    for (slot, part) in word.split('/').enumerate() {
                        if slot > 0 {
                            other_lines.push('/');
                        }
                        if part.is_empty() {
                            continue;
                        }
                        let index: i64 = part
                            .parse()
                            .map_err(|_| at(format!("`{word}`: `{part}` is not an index")))?;
                        let valid = if index > 0 {
                            index as usize <= totals[slot]
                        } else {
                            index != 0 && index.unsigned_abs() as usize <= seen[slot]
                        };
                        if !valid {
                            let count = if index > 0 { totals[slot] } else { seen[slot] };
                            return Err(at(format!(
                                "`{word}` refers to {} {index}, but {count} are defined{}",
                                names[slot],
                                if index > 0 { "" } else { " before this line" }
                            )));
                        }
                        has_normal |= slot == 2;
                        if index < 0 {
                            use std::fmt::Write;
                            let _ = write!(other_lines, "{}", seen[slot] as i64 + index + 1);
                        } else {
                            other_lines.push_str(part);
                        }
                    }
                    if !has_normal {
                        summary.all_normals = false;
                    }
                }
                other_lines.push('\n');
                summary.faces += 1;
                summary.faces_materials.push(((words.len() - 2) as u32, current_material));
            }
            _ => {}
        }
    }
    if summary.faces == 0 {
        return Err(Error::input(path.display().to_string(), "the OBJ has no faces (f lines)"));
    }
    vertex_lines.push_str(&other_lines);
    Ok((summary, vertex_lines))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(name: &str, text: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("vkshade-obj-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn valid_obj_that_tobj_mishandles_loads() {
        let plain = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        let expected = load(&write("plain.obj", plain)).unwrap();
        for (name, text) in [
            ("comments.obj", "v 0 0 0 # c\nv 1 0 0 # c\nv 0 1 0\nf 1 2 3 # c\n"),
            ("vt.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.5\nf 1/1 2/1 3/1\n"),
            ("forward.obj", "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"),
            ("bom.obj", "\u{feff}v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
            ("usemtl.obj", "usemtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
            ("relative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 5 5 5\n"),
            // Indented with spaces and tabs, words apart by tabs, CRLF line ends.
            ("indented.obj", "  v 0 0 0\r\n\tv\t1 0 0\r\n \t v 0\t1 0 \r\n\t f 1 2\t3\r\n"),
        ] {
            let got = load(&write(name, text)).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert_eq!(got.triangles.len(), 1, "{name}");
            let corners = |t: &Topology| t.triangles[0].map(|i| t.positions[i as usize]);
            assert_eq!(corners(&got), corners(&expected), "{name}");
        }
    }

    /// A missing `mtllib` that no `usemtl` uses is said (file and line), not read; many
    /// materials each find their own definition (the first of a name, across libraries).
    #[test]
    fn missing_libraries_are_said_and_materials_found_by_name() {
        let text = "mtllib nowhere.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
        let path = write("unused-lib.obj", text);
        let topology = load_with(&path, true).unwrap();
        let said = format!("{}:1: mtllib nowhere.mtl: no such file", path.display());
        assert!(topology.warnings.iter().any(|w| w.starts_with(&said)), "{:?}", topology.warnings);
        let mut mtl = String::new();
        let mut obj = String::from("mtllib many.mtl\nmtllib more.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n");
        for k in 0..300 {
            mtl += &format!("newmtl m{k}\nKd {} 0 0\n", f64::from(k) / 300.0);
            obj += &format!("usemtl m{}\nf 1 2 3\n", 299 - k);
        }
        write("many.mtl", &mtl);
        write("more.mtl", "newmtl m7\nKd 0 1 0\n");
        let topology = load_with(&write("many.obj", &obj), true).unwrap();
        assert_eq!(topology.materials.len(), 300);
        for (k, m) in topology.materials.iter().enumerate() {
            assert_eq!(m.diffuse.x, (299 - k) as f64 / 300.0, "usemtl m{}", 299 - k);
        }
    }

    /// The budget's count as it was first written (words split, the first compared), for
    /// any bytes: the same as the count that reads only a face's line through.
    #[test]
    fn triangles_are_counted_as_the_words_say() {
        use proptest::prelude::*;
        fn by_words(bytes: &[u8]) -> u64 {
            let bytes = bytes.strip_prefix("\u{feff}".as_bytes()).unwrap_or(bytes);
            bytes
                .split(|&b| b == b'\n')
                .filter_map(|line| {
                    let line = line.split(|&b| b == b'#').next().unwrap_or_default();
                    let mut words =
                        line.split(|b| b.is_ascii_whitespace()).filter(|w| !w.is_empty());
                    (words.next() == Some(b"f".as_slice())).then(|| words.count() as u64)
                })
                .map(|corners| corners.saturating_sub(2))
                .sum()
        }
        let alphabet = b"fv 1/#\t\r\n\x0b\x0co\xef\xbb\xbf".to_vec();
        let bytes = proptest::collection::vec(proptest::sample::select(alphabet), 0..200);
        proptest!(ProptestConfig::with_cases(2000), |(text in bytes)| {
            prop_assert_eq!(count_triangles(&text), by_words(&text), "{:?}", String::from_utf8_lossy(&text));
        });
        assert_eq!(count_triangles(b"\xef\xbb\xbff 1 2 3 4\n  f\t1 2 3#4 5\nf#\nfo 1 2 3\n"), 3);
    }

    #[test]
    fn loads_quads_as_triangles_with_normals() {
        let path = write(
            "quad.obj",
            "o quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 2\nf 1//1 2//1 3//1 4//1\n",
        );
        let t = load(&path).unwrap();
        assert_eq!(t.positions.len(), 4);
        assert_eq!(t.triangles.len(), 2);
        assert_eq!(t.corner_normals.unwrap()[1], [DVec3::Z; 3]);
    }

    #[test]
    fn groups_are_merged_and_negative_indices_resolve() {
        let path = write(
            "groups.obj",
            "g a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\ng b\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf 4 5 6\n",
        );
        let t = load(&path).unwrap();
        assert_eq!(t.triangles.len(), 2);
        assert!(t.corner_normals.is_none());
        assert_eq!(t.positions.len(), 6);
        let p = t.triangles[1].map(|i| t.positions[i as usize].z);
        assert_eq!(p, [1.0; 3]);
    }

    #[test]
    fn vertices_shared_by_groups_are_welded() {
        let path =
            write("shared.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\ng a\nf 1 2 3\ng b\nf 1 3 4\n");
        let t = load(&path).unwrap();
        assert_eq!(t.positions.len(), 4);
        assert_eq!(t.triangles[0][0], t.triangles[1][0]);
        assert_eq!(t.triangles[0][2], t.triangles[1][1]);
    }

    #[test]
    fn bad_lines_name_the_line() {
        let cases = [
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", ":4:", "vertex 4, but 3"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", ":4:", "before this line"),
            ("v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", ":1:", "finite"),
            ("v 0 0 1e999\nf 1 1 1\n", ":1:", "finite"),
            ("v 0 0\n", ":1:", "needs 3 to 4"),
            ("v 0 0 0\nv 1 0 0\nf 1 2\n", ":3:", "at least 3"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nf 1//1 2//1 3//1\n", ":4:", "zero length"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//2 2//1 3//1\n", ":4:", "normal 2"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", ":4:", "not an index"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", ":4:", "vertex 0"),
            ("v 0 0 0\n", "", "no faces"),
            ("", "", "no faces"),
        ];
        for (i, (text, line, expected)) in cases.iter().enumerate() {
            let path = write(&format!("bad{i}.obj"), text);
            let message = load(&path).unwrap_err().to_string();
            assert!(message.contains(expected), "{text:?}: {message}");
            assert!(message.contains(&format!("bad{i}.obj{line}")), "{text:?}: {message}");
        }
        let binary = write("binary.obj", "");
        std::fs::write(&binary, [0xff, 0xfe, 0x00, 0x41]).unwrap();
        assert!(load(&binary).unwrap_err().to_string().contains("not UTF-8"));
        let missing = load(Path::new("/nonexistent/none.obj")).unwrap_err().to_string();
        assert!(missing.starts_with("/nonexistent/none.obj: "), "{missing}");
    }
}
