//! Wavefront OBJ: the lines read and checked by `obj_lines` (on every core), the faces'
//! vertices welded, the `usemtl` groups' materials found in their `mtllib` files (read by
//! `mtl`, never by a general reader: tobj 4.0.5, used before, panicked on short MTL colour
//! lines, accepted NaN and zero normals and read at about 30 MB/s).

use glam::DVec3;
use std::path::Path;

use super::obj_lines::Lines;
use super::Topology;
use crate::error::{Error, Result};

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
    from_lines(super::obj_lines::read(text, path)?, path, read_materials)
}

/// The topology of the lines read (`obj_lines`).
fn from_lines(lines: Lines, path: &Path, read_materials: bool) -> Result<Topology> {
    if lines.faces == 0 {
        return Err(Error::input(path.display().to_string(), "the OBJ has no faces (f lines)"));
    }
    let mut topology = weld(&lines);
    if let Some(normals) = &lines.triangle_normals {
        topology.corner_normals = Some(corner_normals(&lines.normals, normals));
    }
    if let Some(colors) = &lines.colors {
        // Each corner its vertex line's colour (welding joins positions, not colours).
        let corner = |t: &[u32; 3]| t.map(|v| colors[v as usize]);
        topology.corner_colors = Some(lines.triangles.iter().flatten().map(corner).collect());
    }
    if let Some(uvs) = &lines.triangle_uvs {
        let corner = |t: &[u32; 3]| t.map(|k| lines.uvs[k as usize]);
        topology.corner_uvs = Some(uvs.iter().flatten().map(corner).collect());
    }
    if read_materials {
        materials(&mut topology, &lines, path)?;
    }
    Ok(topology)
}

/// The vertices a shard of the weld's search takes, about: its table (4 bytes a slot, under
/// half full) then fits in a core's second-level cache.
const SHARD_VERTICES: usize = 1 << 15;

/// The faces' vertices joined: a file may write one point twice (`-0.000000` and
/// `0.000000`, a sphere's pole once per segment) and its `o`/`g` groups share vertices (a
/// roof's slope and gable), so positions equal in value are one vertex, numbered in the order
/// the faces first use them; vertices no face uses are left out.
fn weld(lines: &Lines) -> Topology {
    weld_in(lines, SHARD_VERTICES)
}

/// `weld` with shards of about `per_shard` vertices (the same topology for any size).
fn weld_in(lines: &Lines, per_shard: usize) -> Topology {
    const UNSEEN: u32 = u32::MAX;
    // Used by a face, not yet numbered (a file of at most 2 GiB has fewer than 2^31 vertices).
    const USED: u32 = u32::MAX - 1;
    let mut remap = vec![UNSEEN; lines.positions.len()];
    // The vertex lines in the order the faces first use them: their ranks.
    let mut first_use = Vec::with_capacity(lines.positions.len());
    for &raw in lines.triangles.iter().flatten().flatten() {
        let slot = &mut remap[raw as usize];
        if *slot == UNSEEN {
            *slot = USED;
            first_use.push(raw);
        }
    }
    // Adding +0.0 turns -0.0 into +0.0 and changes nothing else.
    let key_of = |raw: u32| lines.positions[raw as usize].map(|v| (v + 0.0).to_bits());
    // Each rank whose value an earlier rank has, with that rank: the values split among the
    // threads by their hash, each thread's found through a table of its ranks (open
    // addressing, under half full). A table larger than the caches costs a miss a vertex;
    // the threads take theirs side by side.
    // The hash is keyed afresh in each process (SipHash): a file whose coordinates were chosen
    // to collide in a fixed hash would make the search quadratic in its vertices.
    let keyed = std::collections::hash_map::RandomState::new();
    let mut hashes = vec![0u64; first_use.len()];
    crate::threads::fill(&mut hashes, 1 << 14, |rank| {
        std::hash::BuildHasher::hash_one(&keyed, key_of(first_use[rank]))
    });
    // The ranks in shards by their hash, a shard's table small enough for a core's cache
    // (a table of all the vertices costs a memory miss a vertex), each shard's ranks in
    // rank order; the shards on every core.
    let shards = (first_use.len() / per_shard.max(1)).next_power_of_two().max(1);
    let shard_of = |h: u64| (h as usize) & (shards - 1);
    let mut starts = vec![0usize; shards + 1];
    for &h in &hashes {
        starts[shard_of(h) + 1] += 1;
    }
    for k in 0..shards {
        starts[k + 1] += starts[k];
    }
    let mut next = starts.clone();
    let mut by_shard = vec![0u32; first_use.len()];
    for (rank, &h) in hashes.iter().enumerate() {
        let at = &mut next[shard_of(h)];
        by_shard[*at] = rank as u32;
        *at += 1;
    }
    let mut earlier = vec![Vec::new(); shards];
    let find = |shard: usize| {
        let mine = &by_shard[starts[shard]..starts[shard + 1]];
        let size = (2 * mine.len()).next_power_of_two().max(16);
        let (mut table, mask) = (vec![UNSEEN; size], size - 1);
        let mut found = Vec::new();
        for &rank in mine {
            let key = key_of(first_use[rank as usize]);
            let mut at = (hashes[rank as usize] >> 32) as usize & mask;
            loop {
                match table[at] {
                    UNSEEN => {
                        table[at] = rank;
                        break;
                    }
                    other if key_of(first_use[other as usize]) == key => {
                        found.push((rank, other));
                        break;
                    }
                    _ => at = (at + 1) & mask,
                }
            }
        }
        found
    };
    crate::threads::fill(&mut earlier, 1, find);
    let mut first_of = vec![UNSEEN; first_use.len()];
    for &(rank, other) in earlier.iter().flatten() {
        first_of[rank as usize] = other;
    }
    // Numbered by rank: a new value gets the next index (its first point is the one kept,
    // `-0.0` where it came first), a repeated one its first rank's.
    let mut kept = Vec::new();
    for (rank, &raw) in first_use.iter().enumerate() {
        remap[raw as usize] = match first_of[rank] {
            UNSEEN => {
                kept.push(raw);
                (kept.len() - 1) as u32
            }
            other => remap[first_use[other as usize] as usize],
        };
    }
    let mut positions = vec![DVec3::ZERO; kept.len()];
    crate::threads::fill(&mut positions, 1 << 14, |i| {
        let p = lines.positions[kept[i] as usize];
        DVec3::new(p[0].into(), p[1].into(), p[2].into())
    });
    let count: usize = lines.triangles.iter().map(Vec::len).sum();
    let mut triangles = vec![[0u32; 3]; count];
    let mut parts = Vec::with_capacity(lines.triangles.len());
    let mut rest = triangles.as_mut_slice();
    for chunk in &lines.triangles {
        let (part, after) = rest.split_at_mut(chunk.len());
        parts.push((part, chunk));
        rest = after;
    }
    std::thread::scope(|scope| {
        for (part, chunk) in parts {
            let remap = &remap;
            scope.spawn(move || {
                for (out, t) in part.iter_mut().zip(chunk) {
                    *out = t.map(|raw| remap[raw as usize]);
                }
            });
        }
    });
    Topology { positions, triangles, ..Topology::default() }
}

/// Each triangle's corners' normals from the file, of unit length (zero where a normal is too
/// small or large to scale).
fn corner_normals(normals: &[[f32; 3]], triangles: &[Vec<[u32; 3]>]) -> Vec<[DVec3; 3]> {
    let unit = |i: u32| {
        let n = normals[i as usize];
        super::normals::unit_or_zero(DVec3::new(n[0] as f64, n[1] as f64, n[2] as f64))
    };
    triangles.iter().flatten().map(|t| t.map(unit)).collect()
}

/// The `usemtl` groups' materials from the `mtllib` files (relative to the OBJ's folder):
/// `topology.materials` and a material per triangle. Nothing for an OBJ without `usemtl`.
fn materials(topology: &mut Topology, lines: &Lines, path: &Path) -> Result<()> {
    let folder = path.parent().unwrap_or(Path::new("."));
    if lines.material_names.is_empty() {
        // Nothing uses the libraries, so they are not read; one that is missing is said.
        for (name, line) in &lines.libraries {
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
    for (name, line) in &lines.libraries {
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
    for (name, line) in &lines.material_names {
        let Some(found) = by_name.get(name.as_str()).and_then(|&i| library.get(i)) else {
            let libraries: Vec<&str> = lines.libraries.iter().map(|(n, _)| n.as_str()).collect();
            return Err(Error::input(
                format!("{}:{line}", path.display()),
                match libraries.is_empty() {
                    true => format!("usemtl {name}: no `mtllib` names a material library"),
                    false => format!("usemtl {name}: no such material in {}", libraries.join(", ")),
                },
            ));
        };
        topology.materials.push(found.material);
        topology.material_maps.push(found.maps.clone());
    }
    // Each run of triangles the material in force; before the first `usemtl`, the default.
    let count = topology.triangles.len();
    let mut per_triangle = vec![u32::MAX; count];
    for (k, &(start, material)) in lines.material_runs.iter().enumerate() {
        let end = lines.material_runs.get(k + 1).map_or(count, |next| next.0);
        per_triangle[start..end].fill(material.unwrap_or(u32::MAX));
    }
    topology.triangle_materials = per_triangle;
    Ok(())
}

#[cfg(test)]
#[path = "obj_tests.rs"]
mod compared;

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
            let counted = |block| super::super::obj_summary::summary_in_parts(text.as_slice(), text.len() as u64, 1, Path::new("x"), block).unwrap().triangles;
            prop_assert_eq!(counted(1 << 20), by_words(&text), "{:?}", String::from_utf8_lossy(&text));
            prop_assert_eq!(counted(3), by_words(&text), "{:?}", String::from_utf8_lossy(&text));
        });
        let text = b"\xef\xbb\xbff 1 2 3 4\n  f\t1 2 3#4 5\nf#\nfo 1 2 3\n";
        assert_eq!(super::super::obj_summary::summary_of_bytes(text, Path::new("x")).triangles, 3);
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
    fn vertex_colours_go_to_the_corners_and_a_point_of_two_colours_is_one_position() {
        // A quad of two triangles whose diagonal's ends are written twice, the second time in
        // another colour (a colour seam), and a vertex line without a colour (white).
        let text = "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 1 1 0 0 0 1\nv 0 1 0\n\
                    v 0 0 0 0.5 0.5 0.5\nv 1 1 0 0.25 0.25 0.25\nf 1 2 3\nf 5 6 4\n";
        let t = load(&write("colors.obj", text)).unwrap();
        assert_eq!(t.positions.len(), 4, "the seam's points are welded for the normals");
        let colors = t.corner_colors.as_ref().unwrap();
        assert_eq!(colors[0], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
        assert_eq!(colors[1], [[0.5; 3], [0.25; 3], [1.0; 3]]);
        // The mesh: the two points of two colours each two vertices, one smooth normal.
        let mesh =
            super::super::mesh_with_normals(&t, crate::model::scene::NormalMode::Smooth, 180.0);
        assert_eq!(mesh.positions.len(), 6);
        assert_eq!(mesh.colors.len(), 6);
        assert!(mesh.normals.iter().all(|n| *n == [0.0, 0.0, 1.0]));
        let corner = |t: usize, k: usize| mesh.colors[mesh.indices[3 * t + k] as usize];
        assert_eq!([corner(1, 0), corner(1, 1), corner(1, 2)], [[0.5; 3], [0.25; 3], [1.0; 3]]);
        mesh.check(0).unwrap();
        // Flat alone (no normals): still a vertex per (position, colour).
        let flat = super::super::positions_only(&t);
        assert_eq!((flat.positions.len(), flat.colors.len(), flat.normals.len()), (6, 6, 0));
        // A file without colours has none.
        let plain = load(&write("plain.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")).unwrap();
        assert!(plain.corner_colors.is_none());
        assert!(
            super::super::obj_summary::summary_of_bytes(text.as_bytes(), Path::new("x")).colors
        );
    }

    #[test]
    fn bad_lines_name_the_line() {
        let cases = [
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", ":4:", "vertex 4, but 3"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", ":4:", "before this line"),
            ("v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", ":1:", "finite"),
            ("v 0 0 1e999\nf 1 1 1\n", ":1:", "finite"),
            ("v 0 0\n", ":1:", "needs 3 to 4"),
            ("v 0 0 0\nv 1 0 0 1 -0.5 0\nv 0 1 0\nf 1 2 3\n", ":2:", "`-0.5` is not a colour"),
            ("v 0 0 0\nv 1 0 0 1 nan 0\nv 0 1 0\nf 1 2 3\n", ":2:", "`nan` is not a colour"),
            ("v 0 0 0 1 0 0\nv 1 0 x 1 1 0\nf 1 2 2\n", ":2:", "`x` is not a finite number"),
            ("v 0 0 0 1 0 0 1\nf 1 1 1\n", ":1:", "needs 3 to 4 numbers (or 6: x y z r g b)"),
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

    /// Welded in shards of 4 vertices or in one, a mesh of many repeated values (zeros of
    /// both signs among them) is the same: the same points to the bit, kept where each value
    /// came first, and the same triangles.
    #[test]
    fn the_weld_is_the_same_in_any_number_of_shards() {
        let values = ["0", "-0", "1", "0.5", "-0.25", "2"];
        let mut text = String::new();
        let mut state = 7u64;
        let mut next = |n: usize| {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 33) as usize % n
        };
        for _ in 0..3000 {
            let [x, y, z] = [0; 3].map(|_| values[next(values.len())]);
            text += &format!("v {x} {y} {z}\n");
        }
        for _ in 0..4000 {
            let [a, b, c] = [0; 3].map(|_| 1 + next(3000));
            text += &format!("f {a} {b} {c}\n");
        }
        let lines = super::super::obj_lines::read(&text, Path::new("repeats.obj")).unwrap();
        let (one, many) = (weld_in(&lines, usize::MAX), weld_in(&lines, 4));
        let bits = |t: &Topology| -> Vec<[u64; 3]> {
            t.positions.iter().map(|p| p.to_array().map(f64::to_bits)).collect()
        };
        // Five values a coordinate once the zeros are one: at most 125 points, nearly all used.
        assert!(one.positions.len() <= 125 && one.positions.len() > 100, "{}", one.positions.len());
        assert_eq!(bits(&one), bits(&many));
        assert_eq!(one.triangles, many.triangles);
    }
}
