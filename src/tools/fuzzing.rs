//! Entry points for fuzzing the two parsers that read users' files: the scene (TOML) and
//! OBJ meshes. `fuzz/` has `cargo fuzz` targets that call them; `tests/robustness.rs` runs a
//! bounded, deterministic mutation fuzz over the same entry points on every test run.
//!
//! Each returns a description of what is wrong with the *handling* of the input (None when it
//! was parsed, or refused with a proper message); a panic is a failure in itself.

use std::path::Path;

/// The contract's rule for messages: one line that names the file.
fn problem_with(message: &str, file: &str) -> Option<String> {
    if message.contains('\n') {
        Some(format!("message spans lines: {message:?}"))
    } else if !message.starts_with(file) {
        Some(format!("message does not name {file}: {message:?}"))
    } else {
        None
    }
}

pub fn scene(bytes: &[u8]) -> Option<String> {
    match crate::model::Scene::from_bytes(bytes, Path::new("fuzz.toml")) {
        Ok(scene) => {
            // What parsed must be what the renderer can trust.
            let finite = scene.lights.iter().all(|l| {
                [l.position, l.direction, l.ambient, l.diffuse, l.specular, l.attenuation]
                    .iter()
                    .all(|v| v.is_finite())
            });
            if !finite {
                return Some("a non-finite light value was accepted".into());
            }
            None
        }
        Err(e) => problem_with(&e.to_string(), "fuzz.toml"),
    }
}

pub fn obj(bytes: &[u8]) -> Option<String> {
    match crate::model::mesh::parse_obj(bytes, Path::new("fuzz.obj")) {
        Ok(topology) => {
            let count = topology.positions.len();
            if topology.triangles.iter().flatten().any(|&i| i as usize >= count) {
                return Some("a triangle refers past the vertices".into());
            }
            if !topology.positions.iter().all(|p| p.is_finite()) {
                return Some("a non-finite position was accepted".into());
            }
            if let Some(colors) = &topology.corner_colors {
                if colors.len() != topology.triangles.len() {
                    return Some("corner colours for another count of triangles".into());
                }
                let colour = |c: &f32| c.is_finite() && *c >= 0.0;
                if !colors.iter().flatten().flatten().all(colour) {
                    return Some("a colour below 0 or not finite was accepted".into());
                }
            }
            None
        }
        Err(e) => problem_with(&e.to_string(), "fuzz.obj"),
    }
}
