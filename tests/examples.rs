//! The examples build with the tests (cargo builds `examples/` for `cargo test`) and run here:
//! `headless` writes its PNG, `engine_loop` runs its loop to the end.

use std::path::PathBuf;
use std::process::Command;

/// target/<profile>/examples/NAME, beside this test binary's deps folder.
fn example(name: &str) -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let profile = exe.parent().and_then(|deps| deps.parent()).unwrap();
    profile.join("examples").join(name)
}

#[test]
fn the_headless_example_writes_its_image() {
    let out = std::env::temp_dir().join(format!("vkshade-headless-{}.png", std::process::id()));
    let run = Command::new(example("headless"))
        .arg(crate::common::root().to_path_buf().join("assets/sphere_gouraud.toml"))
        .arg(&out)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let image = image::open(&out).unwrap();
    let scene = vkshade::Scene::load(
        crate::common::root().to_path_buf().join("assets/sphere_gouraud.toml"),
    )
    .unwrap();
    assert_eq!((image.width(), image.height()), (scene.output.width, scene.output.height));
    let _ = std::fs::remove_file(&out);
}

#[test]
fn the_engine_loop_example_runs_its_frames() {
    let run = Command::new(example("engine_loop")).arg("40").output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(text.starts_with("40 frames at 512x512"), "{text}");
    assert!(text.contains("2 in flight"), "{text}");
}
