//! Running the `vkshade` binary as a user would: `vkshade` runs it with the validation layer
//! on and the pipeline cache in the test output, `render_at` renders a scene at a size, and
//! `scratch` gives a test an empty folder of its own.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn vkshade(args: &[&str]) -> Output {
    // The pipeline cache goes to the test output, not the user's cache folder.
    let cache = crate::common::output_dir("pipeline-cache");
    Command::new(env!("CARGO_BIN_EXE_vkshade"))
        .args(args)
        .env("VKSHADE_CACHE_DIR", cache)
        .env("VKSHADE_VALIDATION", "1")
        .output()
        .expect("run vkshade")
}

/// `vkshade render SCENE -o OUT --width W --height H [extra...]`.
pub fn render_at(scene: &Path, out: &Path, (width, height): (u32, u32), extra: &[&str]) -> Output {
    let (width, height) = (width.to_string(), height.to_string());
    let mut args = vec![
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--width",
        &width,
        "--height",
        &height,
    ];
    args.extend_from_slice(extra);
    vkshade(&args)
}

pub fn scratch(name: &str) -> PathBuf {
    let dir = crate::common::output_dir("cli").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
