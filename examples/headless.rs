//! A headless render with the library: a scene file to a PNG, as `vkshade render` does.
//!
//! `cargo run --release --example headless [SCENE.toml] [OUT.png]` (defaults: the shipped
//! sphere, `headless.png` in the system's temporary folder).

use std::path::PathBuf;

use vkshade::cpu::image_file::write_image;
use vkshade::{ColorFormat, RenderSettings, Renderer, RendererDesc, Scene};

fn main() -> vkshade::Result<()> {
    let mut args = std::env::args().skip(1);
    let scene_path = args.next().map(PathBuf::from).unwrap_or_else(|| {
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/sphere_phong.toml")
    });
    let out =
        args.next().map(PathBuf::from).unwrap_or_else(|| std::env::temp_dir().join("headless.png"));
    let scene = Scene::load(&scene_path)?;
    let mut renderer = Renderer::new(&RendererDesc::default())?;
    // Only the variant the scene asks for is uploaded.
    let mut uploaded = renderer.upload(&scene, &[scene.shading.model])?;
    let settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
    let image = renderer.render(&mut uploaded, &settings)?;
    write_image(&out, &image)?;
    println!("{} -> {} ({}x{})", scene_path.display(), out.display(), image.width, image.height);
    Ok(())
}
