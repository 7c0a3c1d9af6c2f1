//! Shadows on demand: the shadow-mapped image agrees with exact hard shadows from a CPU ray
//! test wherever the point is clearly lit or clearly occluded, and a scene without a
//! shadowed light records no shadow pass and holds no shadow-map memory.

use glam::DVec3;

use crate::common::reference::Reference;
use crate::common::Gpu;
use crate::render::scene;
use vkshade::mesh::scene_meshes;
use vkshade::scene::Light;
use vkshade::{ColorFormat, RenderSettings, Scene, ShadingModel};

/// A floor, a sphere and a box; a shadowed sun, a shadowed spot, an unshadowed point light.
fn shadow_scene(shadows: bool) -> String {
    format!(
        r#"
[output]
width = 160
height = 120
background = [0.0, 0.0, 0.0]
[camera]
eye = [0.0, 3.5, 5.0]
target = [0.0, 0.2, 0.0]
fov_y = 45
[shading]
model = "phong"
[[light]]
type = "ambient"
color = [0.1, 0.1, 0.1]
[[light]]
type = "directional"
direction = [-0.4, -1.0, -0.3]
diffuse = [0.6, 0.6, 0.6]
specular = [0.5, 0.5, 0.5]
shadows = {shadows}
[[light]]
type = "spot"
position = [1.2, 3.0, 0.8]
direction = [-0.35, -1.0, -0.25]
cutoff = 35
exponent = 1
diffuse = [0.5, 0.4, 0.3]
shadows = {shadows}
[[light]]
type = "point"
position = [-2.0, 2.0, 2.0]
diffuse = [0.2, 0.2, 0.2]
[[object]]
shape = "sphere"
radius = 0.6
segments = 32
rings = 16
translate = [-0.6, 0.9, 0.0]
material = {{ diffuse = [0.3, 0.5, 0.9], specular = [0.5, 0.5, 0.5], shininess = 40 }}
[[object]]
shape = "cube"
size = 0.7
translate = [0.8, 0.35, -0.3]
rotate = [0, 25, 0]
material = {{ diffuse = [0.9, 0.6, 0.2], specular = [0.2, 0.2, 0.2], shininess = 10 }}
[[object]]
shape = "plane"
size = 5
subdivisions = 4
material = {{ ambient = [0.8, 0.8, 0.8], diffuse = [0.8, 0.8, 0.8], specular = [0.1, 0.1, 0.1], shininess = 5 }}
"#
    )
}

#[test]
fn shadows_fall_where_a_cpu_ray_test_says_the_floor_is_occluded() {
    let mut gpu = Gpu::new();
    let scene: Scene = scene(&shadow_scene(true));
    let meshes = scene_meshes(&scene).unwrap();
    let mut uploaded = gpu.renderer.upload_meshes(&scene, &meshes).unwrap();
    let settings = RenderSettings::new(&scene, ColorFormat::Float32);
    let (image, stats) = gpu.renderer.render_with_stats(&mut uploaded, &settings).unwrap();
    assert_eq!(stats.shadow_passes, 2, "one shadow pass per shadowed light");
    assert!(uploaded.features.shadows);
    let reference = Reference::new(&scene, &meshes, &settings);

    // Away from the penumbra: the ray test gives the same answer at the point and at points
    // four shadow-map texels of the directional map (the coarser one here) around it on the
    // floor, for every shadowed light.
    let delta = 4.0 * 2.0 * 3.6 / vkshade::shadow::SHADOW_MAP_SIZE as f64;
    let floor = 2;
    let (mut lit, mut shadowed, mut compared, mut worst) = (0, 0, 0, 0.0f64);
    for j in 0..settings.height {
        for i in 0..settings.width {
            let visible = |p: DVec3, light: &Light| {
                if reference.occluded(p, light) {
                    0.0
                } else {
                    1.0
                }
            };
            let Some((expected, p, object)) = reference.phong_at(i, j, visible) else {
                continue;
            };
            if object != floor {
                continue;
            }
            let clear = scene.lights.iter().filter(|l| l.shadows).all(|light| {
                let here = reference.occluded(p, light);
                [DVec3::X, -DVec3::X, DVec3::Z, -DVec3::Z]
                    .iter()
                    .all(|&t| reference.occluded(p + delta * t, light) == here)
            });
            // The pixel must lie wholly on the floor, and its corners in the same shadow state.
            let (_, corners) = reference.pixel(i, j);
            if !clear || corners.iter().any(|c| c.is_none_or(|c| c.object != floor)) {
                continue;
            }
            let unshadowed = reference.phong_at(i, j, |_, _| 1.0).unwrap().0;
            if (unshadowed - expected).abs().max_element() > 0.05 {
                shadowed += 1;
            } else {
                lit += 1;
            }
            let px = image.pixel(i, j);
            let got = DVec3::new(px[0] as f64, px[1] as f64, px[2] as f64);
            let error = (got - expected).abs().max_element();
            assert!(
                error < 1e-4,
                "pixel ({i}, {j}) on the floor at {p}: GPU {got}, exact shadows {expected} \
                 (unshadowed {unshadowed})"
            );
            worst = worst.max(error);
            compared += 1;
        }
    }
    eprintln!(
        "shadows: {compared} floor pixels compared ({shadowed} in shadow), worst {worst:.2e}"
    );
    assert!(shadowed > 300 && lit > 2000, "{shadowed} shadowed and {lit} lit pixels compared");
    gpu.finish();
}

#[test]
fn no_shadow_pass_and_no_shadow_memory_without_a_shadowed_light() {
    let mut gpu = Gpu::new();
    let plain: Scene = scene(&shadow_scene(false));
    let mut uploaded = gpu.renderer.upload(&plain).unwrap();
    assert!(!uploaded.features.shadows);
    assert_eq!((uploaded.shadow_map_count(), uploaded.shadow_map_bytes()), (0, 0));
    for model in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
        let mut settings = RenderSettings::new(&plain, ColorFormat::Unorm8);
        settings.shading.model = model;
        let (_, stats) = gpu.renderer.render_with_stats(&mut uploaded, &settings).unwrap();
        assert_eq!(stats.shadow_passes, 0, "{model:?}");
        let explanation = gpu.renderer.explanation().unwrap();
        assert!(!explanation.pipeline.shadows && !explanation.feature_key.shadows);
    }
    let shadowed: Scene = scene(&shadow_scene(true));
    let mut uploaded = gpu.renderer.upload(&shadowed).unwrap();
    let size = vkshade::shadow::SHADOW_MAP_SIZE as u64;
    assert_eq!(uploaded.shadow_map_count(), 2);
    assert_eq!(uploaded.shadow_map_bytes(), 2 * size * size * 4);
    for model in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
        let mut settings = RenderSettings::new(&shadowed, ColorFormat::Unorm8);
        settings.shading.model = model;
        let (_, stats) = gpu.renderer.render_with_stats(&mut uploaded, &settings).unwrap();
        assert_eq!(stats.shadow_passes, 2, "{model:?}");
        assert!(gpu.renderer.explanation().unwrap().pipeline.shadows);
    }
    gpu.finish();
}

#[test]
fn every_variant_darkens_the_floor_under_the_sphere() {
    // Flat (visibility at the centroid) and Gouraud (at the vertices) too: a pixel deep in
    // the sun's shadow of the sphere is darker with shadows than without, in every variant.
    let mut gpu = Gpu::new();
    let with: Scene = scene(&shadow_scene(true));
    let without: Scene = scene(&shadow_scene(false));
    let mut a = gpu.renderer.upload(&with).unwrap();
    let mut b = gpu.renderer.upload(&without).unwrap();
    // The sun's shadow of the sphere's centre on the floor, and the pixel that shows it.
    let centre = DVec3::new(-0.6, 0.9, 0.0);
    let d = DVec3::new(-0.4, -1.0, -0.3).normalize();
    let on_floor = centre + d * (centre.y / -d.y);
    let settings = RenderSettings::new(&with, ColorFormat::Float32);
    let clip = vkshade::camera::view_projection(&settings.camera, settings.width, settings.height)
        .project_point3(on_floor);
    let (x, y) = (
        ((clip.x + 1.0) / 2.0 * settings.width as f64) as u32,
        ((clip.y + 1.0) / 2.0 * settings.height as f64) as u32,
    );
    for model in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
        let mut s = settings;
        s.shading.model = model;
        let dark = gpu.renderer.render(&mut a, &s).unwrap().pixel(x, y);
        let bright = gpu.renderer.render(&mut b, &s).unwrap().pixel(x, y);
        assert!(
            dark[0] < bright[0] - 0.1,
            "{model:?} at ({x}, {y}): {dark:?} with shadows, {bright:?} without"
        );
    }
    gpu.finish();
}
