//! The OBJ reader against tobj 4.0.5 (the reader vkshade used before its own) on random
//! valid files, and against itself read every way (one chunk or many, with or without the
//! fast reader) on random files, valid or not: the same mesh, or the same first error.

use glam::DVec3;
use proptest::prelude::*;
use std::path::Path;

use super::super::obj_lines::{read_in, Way};
use super::super::Topology;
use crate::error::Result;

/// The mesh as reading through tobj gave it: each group's vertices (f32, divided by w), its
/// triangles fanned, the corners' normals where every corner has one, then positions equal in
/// value merged (the first kept).
fn through_tobj(text: &str) -> Topology {
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = std::io::BufReader::new(text.as_bytes());
    let (models, _) =
        tobj::load_obj_buf(&mut reader, &options, |_| Err(tobj::LoadError::OpenFileFailed))
            .unwrap();
    let (mut positions, mut triangles, mut normals) = (Vec::new(), Vec::new(), Vec::new());
    let mut colors = Vec::new();
    // Where every corner names a normal (tobj makes up indices for those that do not).
    let all_normals = text.lines().filter(|l| l.starts_with("f ")).all(|face| {
        face.split_whitespace().skip(1).all(|c| c.split('/').nth(2).is_some_and(|n| !n.is_empty()))
    });
    for model in &models {
        let mesh = &model.mesh;
        let base = positions.len() as u32;
        positions.extend(
            mesh.positions
                .chunks_exact(3)
                .map(|p| DVec3::new(p[0].into(), p[1].into(), p[2].into())),
        );
        for (t, corners) in mesh.indices.chunks_exact(3).enumerate() {
            triangles.push([corners[0] + base, corners[1] + base, corners[2] + base]);
            if !mesh.vertex_color.is_empty() {
                let color = |k: usize| {
                    let c = &mesh.vertex_color[3 * mesh.indices[3 * t + k] as usize..];
                    [c[0], c[1], c[2]]
                };
                colors.push([color(0), color(1), color(2)]);
            }
            if all_normals {
                let normal = |k: usize| {
                    let n = &mesh.normals[3 * mesh.normal_indices[3 * t + k] as usize..][..3];
                    super::super::normals::unit_or_zero(DVec3::new(
                        n[0].into(),
                        n[1].into(),
                        n[2].into(),
                    ))
                };
                normals.push([normal(0), normal(1), normal(2)]);
            }
        }
    }
    let mut seen = std::collections::HashMap::new();
    let mut welded = Vec::new();
    let remap: Vec<u32> = positions
        .iter()
        .map(|&p| {
            *seen.entry(super::super::value_bits(p)).or_insert_with(|| {
                welded.push(p);
                welded.len() as u32 - 1
            })
        })
        .collect();
    Topology {
        positions: welded,
        triangles: triangles.iter().map(|t| t.map(|i| remap[i as usize])).collect(),
        corner_normals: all_normals.then_some(normals),
        corner_colors: (!colors.is_empty()).then_some(colors),
        ..Topology::default()
    }
}

fn read(text: &str, way: Way) -> Result<Topology> {
    let path = Path::new("random.obj");
    super::from_lines(read_in(text, path, way)?, path, false)
}

/// Every way of reading (chunks, fast reader) gives what one chunk without it gives.
fn every_way(text: &str) -> Result<Topology> {
    let plain = read(text, Way { parts: 1, fast: false });
    for way in [(1, true), (3, true), (7, false), (7, true)] {
        let got = read(text, Way { parts: way.0, fast: way.1 });
        match (&plain, &got) {
            (Ok(a), Ok(b)) => assert!(same(a, b), "{way:?}: {text:?}"),
            (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{way:?}: {text:?}"),
            _ => panic!("{way:?}: {:?} against {:?} on {text:?}", plain.is_ok(), got.is_ok()),
        }
    }
    plain
}

/// Equal to the bit (a `-0.0` is not a `0.0`).
fn same(a: &Topology, b: &Topology) -> bool {
    let bits = |v: &[DVec3]| v.iter().map(|p| p.to_array().map(f64::to_bits)).collect::<Vec<_>>();
    let normals = |t: &Topology| {
        t.corner_normals.as_ref().map(|n| bits(&n.iter().flatten().copied().collect::<Vec<_>>()))
    };
    let colors = |t: &Topology| {
        t.corner_colors
            .as_ref()
            .map(|c| c.iter().flatten().flat_map(|c| c.map(f32::to_bits)).collect::<Vec<_>>())
    };
    colors(a) == colors(b)
        && bits(&a.positions) == bits(&b.positions)
        && a.triangles == b.triangles
        && normals(a) == normals(b)
}

/// A number as files write them: fixed decimals of any precision, exponents, signs, long
/// mantissas, negative zero.
fn number() -> impl Strategy<Value = String> {
    (-3.0f64..3.0, 0usize..12, 0u8..8).prop_map(|(x, decimals, style)| match style {
        0 => format!("{x:e}"),
        1 => format!("{:.6}", -0.0 * x.abs()),
        2 => format!("+{:.3}", x.abs()),
        3 => format!("{}", (x * 4.0).round() as i64),
        4 => format!("{:.1$}", x * 1e4, decimals),
        _ => format!("{x:.decimals$}"),
    })
}

/// Between words: spaces, tabs, several.
fn gap() -> impl Strategy<Value = &'static str> {
    prop::sample::select(vec![" ", " ", " ", "\t", "  ", " \t "])
}

/// A valid OBJ: vertices (some with w, some repeated), normals, texture coordinates, faces of
/// 3 to 6 corners in one corner form, by positive or negative indices to what came before,
/// groups, materials, smoothing groups, comments, blank lines, CRLF line ends.
fn valid_obj() -> impl Strategy<Value = String> {
    let vertex = (number(), number(), number(), prop::option::weighted(0.1, 1u8..4), gap());
    let normal = (number(), number(), 0.1f64..2.0);
    let corners = prop::collection::vec((any::<prop::sample::Index>(), any::<bool>()), 3..7);
    let item = prop_oneof![
        6 => vertex.prop_map(|(x, y, z, w, g)| match w {
            Some(w) => format!("v{g}{x}{g}{y}{g}{z} {}", f64::from(w) * 0.5),
            None => format!("v{g}{x}{g}{y}{g}{z}"),
        }),
        1 => Just("v 0.5 0.5 0.5".to_string()),
        2 => normal.prop_map(|(x, y, z)| format!("vn {x} {y} {z:.4}")),
        1 => Just("vt 0.25 0.75".to_string()),
        6 => corners.prop_map(|c| format!("f {}", c.iter().map(|(i, neg)| format!("{}:{}", i.index(1 << 20), neg)).collect::<Vec<_>>().join(" "))),
        1 => prop::sample::select(vec!["g a", "o b", "usemtl m", "s 1", "# comment", "", "  "])
            .prop_map(str::to_string),
    ];
    let files = (prop::collection::vec(item, 1..60), 0u8..3, 0u8..4, 0u8..4);
    files.prop_map(|(items, ends, form, colored)| {
        let text = resolve(&items, if ends == 0 { "\r\n" } else { "\n" }, form);
        if colored == 0 {
            with_colors(&text)
        } else {
            text
        }
    })
}

/// `text` with a colour on every `v` line (`v x y z r g b`; a homogeneous w dropped, as the
/// two cannot go together), as files with vertex colours colour every vertex.
fn with_colors(text: &str) -> String {
    let mut out = String::new();
    for (k, line) in text.split_inclusive('\n').enumerate() {
        let words: Vec<&str> = line.split_whitespace().collect();
        if words.first() == Some(&"v") {
            let end = if line.ends_with("\r\n") { "\r\n" } else { "\n" };
            let c = [k % 5, k % 3, k % 7].map(|i| i as f32 * 0.25);
            let xyz = words[1..4].join(" ");
            out += &format!("v {xyz} {} {} {}{end}", c[0], c[1], c[2]);
        } else {
            out += line;
        }
    }
    out
}

/// The faces' placeholder corners (`RANDOM:NEGATIVE`) made indices to what is defined before
/// them (positive or negative), in one corner form; faces before enough vertices dropped.
fn resolve(items: &[String], end: &str, form: u8) -> String {
    let items = items.iter().map(String::as_str).chain(["f 0:false 1:false 2:false"]);
    let mut counts = [0usize; 3];
    let mut out = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvt 0 0\n");
    counts = [counts[0] + 3, counts[1] + 1, counts[2] + 1];
    for item in items {
        let item = item.to_string();
        if let Some(corners) = item.strip_prefix("f ") {
            let mut face = String::from("f");
            for corner in corners.split(' ') {
                let (random, negative) = corner.split_once(':').unwrap();
                let random: usize = random.parse().unwrap();
                let index = |slot: usize| {
                    let k = random % counts[slot];
                    match negative == "true" {
                        true => format!("-{}", counts[slot] - k),
                        false => format!("{}", k + 1),
                    }
                };
                face += &match form {
                    0 => format!(" {}", index(0)),
                    1 => format!(" {}/{}", index(0), index(1)),
                    2 => format!(" {}//{}", index(0), index(2)),
                    _ => format!(" {}/{}/{}", index(0), index(1), index(2)),
                };
            }
            out += &face;
        } else {
            out += &item;
            for (k, key) in ["v ", "vt ", "vn "].iter().enumerate() {
                counts[k] += item.starts_with(key) as usize;
            }
            counts[0] += item.starts_with("v\t") as usize;
        }
        out += end;
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn valid_files_read_as_tobj_read_them(text in valid_obj()) {
        let got = every_way(&text).unwrap();
        let expected = through_tobj(&text);
        prop_assert!(same(&got, &expected), "{text:?}\n{:?} {:?} {:?}\n{:?} {:?} {:?}", got.positions, got.triangles, got.corner_normals, expected.positions, expected.triangles, expected.corner_normals);
    }

    /// A valid file with a byte changed, a word added or a line cut: the same mesh or the same
    /// error every way.
    #[test]
    fn any_file_reads_the_same_every_way(
        text in valid_obj(),
        at in any::<prop::sample::Index>(),
        what in prop::sample::select(vec!["x", "-", "/", "1e9", "nan", " ", "\n", "#", "é", "\u{a0}", "0", "-9", "1/1/1/1", "."]),
    ) {
        let mut text = text;
        let mut at = at.index(text.len() + 1);
        while !text.is_char_boundary(at) {
            at -= 1;
        }
        text.insert_str(at, what);
        let _ = every_way(&text);
    }
}
