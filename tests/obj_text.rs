//! A property test over OBJ text: random valid OBJ files, written the ways the format allows
//! and tobj 4.0.5 mishandles (comments at line ends, faces before the vertices they name,
//! relative indices, homogeneous `w`, `vt` with one to three values, a byte-order mark, blank
//! lines, polygons of up to six corners), read by vkshade and by the small independent parser
//! below; the triangles' corner positions (and normals, where every corner names one) agree.

use glam::DVec3;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use std::path::Path;

/// One random OBJ: its vertices (x, y, z, w), normals, texture coordinates' arity, and faces
/// as corner vertex indices (0-based), plus how each is written.
#[derive(Clone, Debug)]
struct Obj {
    vertices: Vec<([i32; 3], Option<u8>)>,
    normals: Vec<[i32; 3]>,
    faces: Vec<Vec<usize>>,
    /// Where the face lines go: after every vertex, or each before the vertex lines.
    faces_first: bool,
    bom: bool,
    comments: bool,
    relative: bool,
    uv_arity: usize,
    with_normals: bool,
}

fn obj() -> impl Strategy<Value = Obj> {
    let vertex = ([-16i32..16, -16..16, -16..16], proptest::option::of(0u8..3));
    (
        proptest::collection::vec(vertex, 6..16),
        proptest::collection::vec([-8i32..8, -8..8, 1..8], 1..4),
        proptest::collection::vec(
            proptest::collection::vec(any::<prop::sample::Index>(), 3..7),
            1..10,
        ),
        (any::<bool>(), any::<bool>(), any::<bool>(), any::<bool>()),
        (0usize..4, any::<bool>()),
    )
        .prop_map(
            |(
                vertices,
                normals,
                faces,
                (faces_first, bom, comments, relative),
                (uv_arity, with_normals),
            )| {
                let n = vertices.len();
                // Distinct corners in each face (a repeated corner is a degenerate polygon).
                let faces = faces
                    .into_iter()
                    .map(|corners| {
                        let mut picked: Vec<usize> = Vec::new();
                        for index in corners {
                            let mut i = index.index(n);
                            while picked.contains(&i) {
                                i = (i + 1) % n;
                            }
                            picked.push(i);
                        }
                        picked
                    })
                    .collect();
                Obj {
                    vertices,
                    normals,
                    faces,
                    faces_first,
                    bom,
                    comments,
                    relative,
                    uv_arity,
                    with_normals,
                }
            },
        )
}

/// A vertex's position: the file writes it as (x w, y w, z w, w), which the OBJ format reads
/// as (x w / w, ...), this point again.
fn position(([x, y, z], _w): &([i32; 3], Option<u8>)) -> DVec3 {
    DVec3::new(*x as f64 / 8.0, *y as f64 / 8.0, *z as f64 / 8.0)
}

/// The file's text.
fn text(obj: &Obj) -> String {
    let comment = |text: &str| {
        if obj.comments {
            format!("{text} # note {}\n", text.len())
        } else {
            format!("{text}\n")
        }
    };
    let mut vertex_lines = String::new();
    for ([x, y, z], w) in &obj.vertices {
        let (x, y, z) = (*x as f64 / 8.0, *y as f64 / 8.0, *z as f64 / 8.0);
        let line = match w {
            // The homogeneous form: the coordinates multiplied by w, w written.
            Some(k) => {
                let w = [1.0, 2.0, 0.5][*k as usize];
                format!("v {} {} {} {}", x * w, y * w, z * w, w)
            }
            None => format!("v {x} {y} {z}"),
        };
        vertex_lines += &comment(&line);
    }
    let mut extra = String::new();
    for [x, y, z] in &obj.normals {
        extra += &comment(&format!("vn {x} {y} {z}"));
    }
    if obj.uv_arity > 0 {
        extra += &comment(&["vt", "0.25", "0.5", "0"][..=obj.uv_arity].join(" "));
    }
    let n = obj.vertices.len();
    let mut face_lines = String::new();
    for (f, corners) in obj.faces.iter().enumerate() {
        let words: Vec<String> = corners
            .iter()
            .map(|&i| {
                // Relative indices count back from the vertices defined before the line: only
                // where the faces follow every vertex.
                let v = if obj.relative && !obj.faces_first {
                    format!("-{}", n - i)
                } else {
                    (i + 1).to_string()
                };
                let vn = (f % obj.normals.len()) + 1;
                match (obj.uv_arity > 0, obj.with_normals) {
                    (false, false) => v,
                    (true, false) => format!("{v}/1"),
                    (false, true) => format!("{v}//{vn}"),
                    (true, true) => format!("{v}/1/{vn}"),
                }
            })
            .collect();
        face_lines += &comment(&format!("f {}", words.join(" ")));
    }
    let mut text = String::new();
    if obj.bom {
        // The mark, then at once a line that counts.
        text.push('\u{feff}');
    } else {
        text += "# a random OBJ\n\n";
    }
    if obj.faces_first {
        text += &face_lines;
        text += "\n";
        text += &extra;
        text += &vertex_lines;
    } else {
        text += &vertex_lines;
        text += &extra;
        text += "\n";
        text += &face_lines;
    }
    text
}

/// The independent reading: each face fanned from its first corner, in file order.
fn expected(obj: &Obj) -> Vec<([DVec3; 3], Option<DVec3>)> {
    let mut triangles = Vec::new();
    for (f, corners) in obj.faces.iter().enumerate() {
        let normal = obj.with_normals.then(|| {
            let [x, y, z] = obj.normals[f % obj.normals.len()];
            DVec3::new(x as f64, y as f64, z as f64).normalize()
        });
        for k in 1..corners.len() - 1 {
            let p = |i: usize| position(&obj.vertices[corners[i]]);
            triangles.push(([p(0), p(k), p(k + 1)], normal));
        }
    }
    triangles
}

fn agree(obj: &Obj) -> Result<(), TestCaseError> {
    let text = text(obj);
    let topology = vkshade::model::mesh::parse_obj(text.as_bytes(), Path::new("random.obj"))
        .map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
    let want = expected(obj);
    prop_assert_eq!(topology.triangles.len(), want.len(), "{}", text);
    // What the memory budget counts without reading the file as a mesh.
    let counted =
        vkshade::model::mesh::obj_summary_of_bytes(text.as_bytes(), Path::new("random.obj"))
            .triangles;
    prop_assert_eq!(counted, want.len() as u64, "{}", text);
    for (t, (corners, normal)) in want.iter().enumerate() {
        for (k, corner) in corners.iter().enumerate() {
            prop_assert_eq!(
                topology.corner(t, k),
                *corner,
                "triangle {} corner {}\n{}",
                t,
                k,
                text
            );
        }
        match (normal, &topology.corner_normals) {
            (Some(n), Some(given)) => {
                for corner in &given[t] {
                    prop_assert!((*corner - *n).length() < 1e-6, "normal of {t}\n{text}");
                }
            }
            (None, None) => {}
            (n, given) => {
                prop_assert!(false, "normals {:?} against {:?}\n{}", n, given.is_some(), text)
            }
        }
    }
    Ok(())
}

#[test]
fn random_obj_text_reads_as_an_independent_parser_reads_it() {
    let defaults = Config::default();
    let cases = if std::env::var_os("PROPTEST_CASES").is_some() { defaults.cases } else { 300 };
    let rng_seed = match defaults.rng_seed {
        RngSeed::Random => RngSeed::Fixed(0x0b1_7e47),
        seed => seed,
    };
    let mut runner =
        TestRunner::new(Config { cases, rng_seed, failure_persistence: None, ..defaults });
    runner.run(&obj(), |obj| agree(&obj)).unwrap();
}

/// The test's parser is not the one under test: a deliberately wrong reading (w ignored)
/// disagrees with vkshade on a homogeneous vertex.
#[test]
fn the_independent_parser_would_catch_an_ignored_w() {
    let text = "v 2 0 0 2\nv 0 1 0\nv 0 0 1\nf 1 2 3\n";
    let topology = vkshade::model::mesh::parse_obj(text.as_bytes(), Path::new("w.obj")).unwrap();
    assert_eq!(topology.corner(0, 0), DVec3::X);
    assert_ne!(topology.corner(0, 0), DVec3::new(2.0, 0.0, 0.0));
}
