//! An engine's textured scene on vkshade: a downloaded-style textured OBJ (the shipped globe,
//! its MTL's `map_Ka`/`map_Kd`/`map_Ks` read with it) over a floor whose checker texture is made
//! in code (`Texture::new`) and shared by the floor's maps; frames in which the globe turns
//! (`Renderer::update`, nothing uploaded again), with the texture filter changed on the way
//! (a render setting: no upload either). The last frame goes to a PNG.
//!
//! `cargo run --release --example textured [FRAMES] [OUT.png]`

use std::path::PathBuf;
use std::sync::Arc;

use vkshade::cpu::image_file::write_image;
use vkshade::glam::DVec3;
use vkshade::{
    ColorFormat, Light, Material, MaterialMaps, Object, RenderSettings, Renderer, RendererDesc,
    Scene, ShadingModel, Shape, Texture, TextureFilter, TextureMap, Wrap,
};

fn main() -> vkshade::Result<()> {
    let mut args = std::env::args().skip(1);
    let frames: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(60);
    let out =
        args.next().map(PathBuf::from).unwrap_or_else(|| std::env::temp_dir().join("textured.png"));
    // A 64 x 64 checker of 8-texel squares, made in code.
    let texels = (0..64 * 64)
        .map(|i| {
            if ((i % 64) / 8 + (i / 64) / 8) % 2 == 0 {
                [60, 70, 90, 255]
            } else {
                [225, 220, 205, 255]
            }
        })
        .collect();
    let checker = Arc::new(Texture::new("checker", 64, 64, texels, false)?);
    let map = TextureMap { texture: checker, wrap: Wrap::Repeat };
    let maps =
        MaterialMaps { ambient: Some(map.clone()), diffuse: Some(map), ..MaterialMaps::default() };
    let mut floor = Object::shape(
        Shape::Plane { size: [12.0, 12.0], subdivisions: 1 },
        Material {
            specular: DVec3::splat(0.1),
            ..Material { diffuse: DVec3::splat(0.8), ..Material::default() }
        },
    );
    floor.maps = Some(Arc::new(maps));
    let globe_path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/globe.obj");
    let mut globe = Object::mesh(globe_path, Material::default());
    // The OBJ's own materials (and so its maps) apply.
    globe.use_file_materials = true;
    globe.transform.translate = DVec3::new(0.0, 1.0, 0.0);
    let mut scene = Scene::new(
        vec![
            Light::ambient(DVec3::splat(0.15)),
            Light::point(DVec3::new(3.0, 4.0, 3.0), DVec3::splat(0.9), DVec3::ONE),
        ],
        vec![globe, floor],
    );
    (scene.output.width, scene.output.height) = (384, 288);
    scene.camera.eye = DVec3::new(0.0, 2.0, 5.5);
    scene.camera.target = DVec3::new(0.0, 0.6, 0.0);
    let mut renderer = Renderer::new(&RendererDesc::default())?;
    let mut uploaded = renderer.upload(&scene, &[ShadingModel::Phong])?;
    let mut settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
    let mut image = None;
    for frame in 0..frames {
        scene.objects[0].transform.rotate.y = 360.0 * frame as f64 / frames.max(1) as f64;
        renderer.update(&mut uploaded, &scene)?;
        // Nearest for the first half, trilinear after: the far checker stops shimmering.
        settings.shading.texture_filter =
            if frame < frames / 2 { TextureFilter::Nearest } else { TextureFilter::Trilinear };
        image = Some(renderer.render(&mut uploaded, &settings)?);
    }
    if let Some(image) = image {
        write_image(&out, &image)?;
    }
    println!(
        "{frames} textured frames at {}x{} -> {}",
        settings.width,
        settings.height,
        out.display()
    );
    Ok(())
}
