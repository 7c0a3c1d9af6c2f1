//! Bad input never costs anything: every numeric field poisoned with NaN and infinities, huge
//! and deeply nested values, a corpus of broken files through the command line, and a bounded
//! mutation fuzz of both parsers (the entry points the `cargo fuzz` targets in fuzz/ use).

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use crate::common::cli::{render_at, scratch, vkshade};
use vkshade::Scene;

fn parse(text: &str) -> Result<Scene, String> {
    Scene::from_toml(text, Path::new("poison.toml")).map_err(|e| e.to_string())
}

/// A scene with every numeric key the format has.
const EVERY_NUMBER: &str = r#"[output]
width = 64
height = 48
background = [0.1, 0.2, 0.3]
samples = 1
[camera]
eye = [0.0, 1.0, 4.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fov_y = 45.0
near = 0.1
far = 100.0
[[light]]
type = "ambient"
color = [0.1, 0.1, 0.1]
[[light]]
type = "point"
position = [2.0, 3.0, 2.0]
ambient = [0.0, 0.0, 0.0]
diffuse = [0.8, 0.8, 0.8]
specular = [1.0, 1.0, 1.0]
attenuation = [1.0, 0.0, 0.0]
[[light]]
type = "directional"
direction = [-1.0, -1.0, -1.0]
diffuse = [0.5, 0.5, 0.5]
specular = [0.5, 0.5, 0.5]
[[light]]
type = "spot"
position = [0.0, 4.0, 0.0]
direction = [0.0, -1.0, 0.0]
cutoff = 30.0
exponent = 8.0
diffuse = [1.0, 1.0, 1.0]
specular = [1.0, 1.0, 1.0]
attenuation = [1.0, 0.0, 0.0]
[[object]]
shape = "torus"
major_radius = 1.0
minor_radius = 0.25
segments = 16
rings = 8
crease_angle = 180.0
translate = [0.0, 0.0, 0.0]
rotate = [10.0, 20.0, 30.0]
scale = [1.0, 2.0, 1.0]
material = { ambient = [0.1, 0.1, 0.1], diffuse = [0.7, 0.2, 0.2], specular = [0.5, 0.5, 0.5], shininess = 50.0, blinn_shininess = 100.0, emission = [0.0, 0.0, 0.0] }
[[object]]
shape = "plane"
size = [4.0, 4.0]
subdivisions = 2
"#;

/// Byte ranges of the numbers in `text`.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts = bytes[i].is_ascii_digit()
            || (bytes[i] == b'-' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit));
        let in_word = i > 0 && (bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_');
        if starts && !in_word {
            let start = i;
            i += 1;
            while i < bytes.len() && (bytes[i].is_ascii_digit() || bytes[i] == b'.') {
                i += 1;
            }
            out.push((start, i));
        } else {
            i += 1;
        }
    }
    out
}

#[test]
fn nan_and_infinity_in_every_numeric_field_are_refused_on_their_line() {
    assert!(parse(EVERY_NUMBER).is_ok(), "{:?}", parse(EVERY_NUMBER).err());
    let spots = numbers(EVERY_NUMBER);
    assert!(spots.len() > 80, "{}", spots.len());
    for &(start, end) in &spots {
        let line = EVERY_NUMBER[..start].matches('\n').count() + 1;
        for poison in ["nan", "inf", "-inf", "+nan"] {
            let text = format!("{}{poison}{}", &EVERY_NUMBER[..start], &EVERY_NUMBER[end..]);
            let message = match parse(&text) {
                Ok(_) => panic!(
                    "{poison} accepted on line {line}: {}",
                    text.lines().nth(line - 1).unwrap()
                ),
                Err(m) => m,
            };
            assert!(!message.contains('\n'), "{message}");
            assert!(
                message.starts_with(&format!("poison.toml:{line}")),
                "line {line}, {poison}: {message}"
            );
        }
    }
}

#[test]
fn nan_and_infinity_in_every_obj_number_are_refused_on_their_line() {
    let obj = "v 0.0 0.0 0.0\nv 1.0 0.0 0.0\nv 0.0 1.0 0.0\nvt 0.5 0.5\nvn 0.0 0.0 1.0\nf 1/1/1 2/1/1 3/1/1\n";
    assert!(vkshade::model::mesh::parse_obj(obj.as_bytes(), Path::new("p.obj")).is_ok());
    for (start, end) in numbers(obj) {
        let line = obj[..start].matches('\n').count() + 1;
        if obj.lines().nth(line - 1).unwrap().starts_with('f') {
            continue;
        }
        for poison in ["nan", "inf", "-inf", "1e999"] {
            let text = format!("{}{poison}{}", &obj[..start], &obj[end..]);
            let message = vkshade::model::mesh::parse_obj(text.as_bytes(), Path::new("p.obj"))
                .unwrap_err()
                .to_string();
            assert!(
                message.starts_with(&format!("p.obj:{line}:")),
                "{poison} on line {line}: {message}"
            );
        }
    }
}

#[test]
fn huge_and_deeply_nested_values_are_refused() {
    let cases = [
        format!("[camera]\nfov_y = 1{}\n[[object]]\nshape = \"sphere\"\n", "0".repeat(1_000_000)),
        format!("[output]\nwidth = {}1\n[[object]]\nshape = \"sphere\"\n", "9".repeat(100_000)),
        format!("a = {}{}\n", "[".repeat(100_000), "]".repeat(100_000)),
        format!("x = {}1{}\n", "{a = ".repeat(20_000), "}".repeat(20_000)),
        format!("{}\n", "[a.".repeat(50_000)),
    ];
    for text in &cases {
        let message = parse(text).unwrap_err();
        assert!(message.starts_with("poison.toml"), "{}", &message[..message.len().min(200)]);
        assert!(!message.contains('\n'));
    }
    // A million-digit decimal is a valid number (1.555... degrees): no error, no hang.
    let fine =
        format!("[camera]\nfov_y = 1.{}\n[[object]]\nshape = \"sphere\"\n", "5".repeat(1_000_000));
    assert!((parse(&fine).unwrap().camera.fov_y - 1.5555555).abs() < 1e-6);
}

fn corpus() -> PathBuf {
    crate::common::root().join("tests/corpus")
}

#[test]
fn the_bad_input_corpus_fails_cleanly_from_the_command_line() {
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(corpus())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 8);
    let dir = scratch("corpus");
    for scene in scenes {
        let name = scene.file_stem().unwrap().to_string_lossy().into_owned();
        let existing = dir.join(format!("{name}-existing.png"));
        std::fs::write(&existing, b"keep me").unwrap();
        for out in [dir.join(format!("{name}.png")), existing.clone()] {
            let run = vkshade(&["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap()]);
            let stderr = String::from_utf8_lossy(&run.stderr);
            assert!(!run.status.success(), "{name} rendered");
            assert_eq!(run.status.code(), Some(1), "{name}: {stderr}");
            assert_eq!(stderr.trim_end().lines().count(), 1, "{name}:\n{stderr}");
            assert!(
                stderr.contains(".toml") || stderr.contains(".obj"),
                "{name} names no file: {stderr}"
            );
            assert!(!stderr.contains("panicked"), "{name}: {stderr}");
        }
        assert!(!dir.join(format!("{name}.png")).exists(), "{name} wrote an image");
        assert_eq!(
            std::fs::read(&existing).unwrap(),
            b"keep me",
            "{name} touched an existing file"
        );
    }
}

/// `Kd 1 2` panics tobj 4.0.5: vkshade reads MTL files itself and says where the line is.
#[test]
fn an_mtl_file_that_crashes_tobj_is_a_one_line_error() {
    let dir = scratch("mtl");
    let out = dir.join("mtl.png");
    let scene = crate::common::root().join("tests/mtl/scene.toml");
    let run = render_at(&scene, &out, (32, 32), &[]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("bad.mtl:2: `Kd` needs 3 numbers, found 2"), "{stderr}");
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(!out.exists());
}

/// xorshift64*: a fixed sequence, so a failure reproduces.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

fn mutate(rng: &mut Rng, seed: &[u8]) -> Vec<u8> {
    let mut data = seed.to_vec();
    let interesting: [&[u8]; 10] =
        [b"nan", b"inf", b"-1", b"0", b"1e999", b"[", b"]", b"=", b"\"", b"99999999999999999999"];
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(data.len() + 1);
        match rng.below(6) {
            0 if !data.is_empty() => {
                let i = at.min(data.len() - 1);
                data[i] = rng.next() as u8;
            }
            1 => data.truncate(at),
            2 => {
                let end = (at + rng.below(16)).min(data.len());
                data.drain(at..end);
            }
            3 => {
                let token = interesting[rng.below(interesting.len())];
                data.splice(at..at, token.iter().copied());
            }
            4 => {
                let end = (at + rng.below(32)).min(data.len());
                let copy = data[at..end].to_vec();
                data.splice(at..at, copy);
            }
            _ => {
                let noise: Vec<u8> = (0..rng.below(8)).map(|_| rng.next() as u8).collect();
                data.splice(at..at, noise);
            }
        }
    }
    data
}

fn fuzz(name: &str, seeds: &[Vec<u8>], iterations: usize, check: fn(&[u8]) -> Option<String>) {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    for i in 0..iterations {
        let input = mutate(&mut rng, &seeds[i % seeds.len()]);
        match catch_unwind(AssertUnwindSafe(|| check(&input))) {
            Ok(None) => {}
            Ok(Some(problem)) => {
                panic!("{name} input {i}: {problem}\n{}", String::from_utf8_lossy(&input))
            }
            Err(_) => panic!("{name} input {i} panicked:\n{}", String::from_utf8_lossy(&input)),
        }
    }
}

fn files(dir: &Path, extension: &str) -> Vec<Vec<u8>> {
    let mut out: Vec<Vec<u8>> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == extension))
        .map(|p| std::fs::read(p).unwrap())
        .collect();
    out.sort();
    out
}

#[test]
fn bounded_mutation_fuzz_of_the_scene_parser() {
    let mut seeds = files(&crate::common::root().join("assets"), "toml");
    seeds.extend(files(&corpus(), "toml"));
    seeds.push(EVERY_NUMBER.as_bytes().to_vec());
    fuzz("scene", &seeds, 4000, vkshade::tools::fuzzing::scene);
}

#[test]
fn bounded_mutation_fuzz_of_the_obj_loader() {
    let mut seeds = files(&crate::common::root().join("assets"), "obj");
    seeds.extend(files(&corpus(), "obj"));
    seeds.push(
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1\nf -3 -2 -1\n".to_vec(),
    );
    // Vertex colours, one point in two colours, a vertex without one.
    seeds
        .push(b"v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0\nv 0 0 0 0 0 1\nf 1 2 3\nf 4 2 3\n".to_vec());
    // The goblet is large; fuzz mostly the small seeds.
    seeds.retain(|s| s.len() < 20_000);
    fuzz("obj", &seeds, 4000, vkshade::tools::fuzzing::obj);
}
