//! A crate that depends on vkshade builds and renders with no configuration of its own: this
//! writes one in a temporary folder (a manifest that names vkshade by path and nothing else,
//! no `.cargo/config.toml`, no RUSTFLAGS), builds it with cargo into the workspace's target
//! folder (the dependencies this suite built are reused; only the probe and the crates whose
//! features differ outside the workspace are compiled), runs it, and compares its pixels, bit
//! for bit, with the same render made here through the library.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::common::Gpu;
use vkshade::{ColorFormat, Pixels, RenderSettings, Scene, ShadingModel};

const SCENE: &str = r#"
[output]
width = 24
height = 16
[camera]
eye = [0.0, 0.5, 3.0]
[[light]]
type = "ambient"
color = [0.1, 0.1, 0.1]
[[light]]
type = "point"
position = [2.0, 2.0, 2.0]
diffuse = [0.9, 0.8, 0.7]
specular = [1.0, 1.0, 1.0]
[[object]]
shape = "sphere"
segments = 24
rings = 12
material = { diffuse = [0.7, 0.2, 0.2], specular = [0.5, 0.5, 0.5], shininess = 30.0 }
"#;

const MAIN: &str = r#"
// Renders the scene in SCENE_TEXT with each shading variant and prints every float's bits.
fn main() -> vkshade::Result<()> {
    let text = std::env::var("SCENE_TEXT").expect("SCENE_TEXT");
    let scene = vkshade::Scene::from_toml(&text, std::path::Path::new("probe.toml"))?;
    let mut renderer = vkshade::Renderer::new(&vkshade::RendererDesc::default())?;
    let mut uploaded = renderer.upload(&scene, &vkshade::ShadingModel::ALL)?;
    let mut settings = vkshade::RenderSettings::new(&scene, vkshade::ColorFormat::Float32);
    for model in vkshade::ShadingModel::ALL {
        settings.shading.model = model;
        let image = renderer.render(&mut uploaded, &settings)?;
        let vkshade::Pixels::Float32(values) = image.pixels else { panic!("float target") };
        let line: Vec<String> = values.iter().map(|v| format!("{:08x}", v.to_bits())).collect();
        println!("{}", line.join(" "));
    }
    Ok(())
}
"#;

fn library_lines() -> Vec<String> {
    let scene = Scene::from_toml(SCENE, Path::new("probe.toml")).unwrap();
    let gpu = Gpu::new();
    let mut renderer = gpu;
    let mut uploaded = renderer.renderer.upload(&scene, &ShadingModel::ALL).unwrap();
    let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
    let mut lines = Vec::new();
    for model in ShadingModel::ALL {
        settings.shading.model = model;
        let image = renderer.renderer.render(&mut uploaded, &settings).unwrap();
        let Pixels::Float32(values) = image.pixels else { panic!("float target") };
        let line: Vec<String> = values.iter().map(|v| format!("{:08x}", v.to_bits())).collect();
        lines.push(line.join(" "));
    }
    drop(uploaded);
    renderer.finish();
    lines
}

/// The workspace's target folder: this test binary lies in `TARGET/PROFILE/deps/`.
fn workspace_target() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    exe.ancestors().nth(3).unwrap().to_path_buf()
}

#[test]
fn a_crate_that_depends_on_vkshade_builds_and_renders_the_same_pixels() {
    let repo = crate::common::root();
    let dir = std::env::temp_dir().join(format!("vkshade-dependent-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("src")).unwrap();
    // Only vkshade, by path; `[workspace]` keeps the crate out of any workspace above it. The
    // profile is the workspace's own, so that the dependencies this suite built are reused.
    let manifest = format!(
        "[package]\nname = \"engine-probe\"\nversion = \"0.1.0\"\nedition = \"2021\"\n\n\
         [dependencies]\nvkshade = {{ path = {:?} }}\n\n[workspace]\n\n\
         [profile.dev]\nopt-level = 1\n\n[profile.dev.package.\"*\"]\nopt-level = 2\n",
        repo.display().to_string()
    );
    std::fs::write(dir.join("Cargo.toml"), manifest).unwrap();
    std::fs::write(dir.join("src/main.rs"), MAIN).unwrap();
    // The same dependency versions as vkshade's own build (they are already downloaded).
    std::fs::copy(repo.join("Cargo.lock"), dir.join("Cargo.lock")).unwrap();

    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let target = workspace_target();
    // Nothing of the environment that configures a build is passed on.
    let built = Command::new(&cargo)
        .args(["build", "--quiet", "--offline"])
        .current_dir(&dir)
        .env("CARGO_TARGET_DIR", &target)
        .env_remove("RUSTFLAGS")
        .env_remove("CARGO_ENCODED_RUSTFLAGS")
        .env_remove("SHADERC_NO_PKG_CONFIG")
        .env_remove("SHADERC_LIB_DIR")
        .output()
        .unwrap();
    assert!(
        built.status.success(),
        "the dependent crate did not build:\n{}",
        String::from_utf8_lossy(&built.stderr)
    );
    let run =
        Command::new(target.join("debug/engine-probe")).env("SCENE_TEXT", SCENE).output().unwrap();
    assert!(run.status.success(), "engine-probe failed: {}", String::from_utf8_lossy(&run.stderr));
    let theirs: Vec<String> =
        String::from_utf8_lossy(&run.stdout).lines().map(str::to_string).collect();
    let ours = library_lines();
    assert_eq!(theirs.len(), 3, "one line per variant");
    for (model, (a, b)) in ShadingModel::ALL.iter().zip(theirs.iter().zip(&ours)) {
        assert_eq!(a, b, "{model:?}: the dependent crate's pixels differ from the library's");
    }
    // Flat, Gouraud and Phong differ: the comparison saw real images.
    assert!(ours[0] != ours[2] && ours[1] != ours[2]);
    let _ = std::fs::remove_dir_all(&dir);
}
