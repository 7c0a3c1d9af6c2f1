//! Light culling per object (`RenderOptions::light_culling`): each object's pipeline loops
//! only over the lights that reach its box. The image must not change: to the bit where only
//! spot cones were left out, within 1e-6 where faint attenuated lights were too, in every
//! variant, both specular models, both interpolations, with shadows, after updates that move
//! the lights and the objects, and for cones that cross the borders between objects.

use crate::common::render::scene;
use crate::common::Gpu;
use vkshade::gpu::explain::{LightCulling, NoCulling};
use vkshade::{
    ColorFormat, Interpolation, Pixels, RenderSettings, Scene, ShadingModel, SpecularModel,
};

/// A 4 x 3 grid of floor tiles (each an object) with a sphere and a cube on some, lit by
/// narrow spots whose cones cross the tiles' borders, a wide spot with exponent 0, a spot
/// that points away from everything, a shadowed spot, a directional light and an ambient.
const GRID: &str = r#"
[output]
width = 120
height = 90
background = [0.1, 0.1, 0.2]
shadow_map_size = 256

[camera]
eye = [0.0, 5.0, 4.5]
target = [0.0, 0.0, 0.0]
fov_y = 50

[[light]]
type = "ambient"
color = [0.05, 0.05, 0.05]

[[light]]
type = "directional"
direction = [-0.3, -1.0, -0.2]
diffuse = [0.1, 0.1, 0.12]
specular = [0.1, 0.1, 0.1]

[[light]]
type = "spot"
position = [-1.0, 2.0, -0.5]
direction = [0.0, -1.0, 0.0]
cutoff = 14
exponent = 4
diffuse = [0.9, 0.3, 0.2]
specular = [0.6, 0.6, 0.6]
attenuation = [1.0, 0.1, 0.02]

[[light]]
type = "spot"
position = [0.5, 2.5, 0.5]
direction = [0.25, -1.0, 0.1]
cutoff = 10
exponent = 2
diffuse = [0.2, 0.9, 0.3]
specular = [0.6, 0.6, 0.6]

[[light]]
type = "spot"
position = [1.5, 2.0, -1.0]
direction = [-0.2, -1.0, 0.3]
cutoff = 8
exponent = 0
diffuse = [0.3, 0.3, 0.9]
specular = [0.5, 0.5, 0.5]

[[light]]
type = "spot"
position = [-1.5, 1.2, 1.0]
direction = [0.0, -1.0, 0.0]
cutoff = 100
exponent = 0
diffuse = [0.2, 0.2, 0.1]
specular = [0.1, 0.1, 0.1]

[[light]]
type = "spot"
position = [0.0, 3.0, 0.0]
direction = [0.0, 1.0, 0.0]
cutoff = 30
exponent = 1
diffuse = [0.9, 0.9, 0.9]
specular = [0.9, 0.9, 0.9]

[[light]]
type = "spot"
position = [1.0, 2.2, 1.0]
direction = [0.1, -1.0, 0.0]
cutoff = 12
exponent = 3
diffuse = [0.7, 0.6, 0.2]
specular = [0.4, 0.4, 0.4]
shadows = true

[[object]]
shape = "sphere"
radius = 0.35
segments = 20
rings = 10
translate = [-1.0, 0.35, -0.5]
material = { diffuse = [0.8, 0.8, 0.8], specular = [0.6, 0.6, 0.6], shininess = 30 }

[[object]]
shape = "cube"
size = 0.5
translate = [1.1, 0.25, 1.0]
rotate = [0.0, 30.0, 0.0]
material = { diffuse = [0.8, 0.7, 0.6], specular = [0.3, 0.3, 0.3], shininess = 10 }

[[object]]
shape = "sphere"
radius = 0.3
segments = 20
rings = 10
translate = [1.5, 0.3, -1.0]
material = { diffuse = [0.7, 0.7, 0.9], specular = [0.6, 0.6, 0.6], shininess = 60 }
"#;

fn tiles() -> String {
    let mut text = String::new();
    for j in 0..3 {
        for i in 0..4 {
            let (x, z) = (i as f64 - 1.5, j as f64 - 1.0);
            text += &format!(
                "[[object]]\nshape = \"plane\"\nsize = 1.0\nsubdivisions = 3\ntranslate = [{x}, 0.0, {z}]\nmaterial = {{ diffuse = [0.6, 0.6, 0.6], specular = [0.2, 0.2, 0.2], shininess = 8 }}\n"
            );
        }
    }
    text
}

fn floats(image: &vkshade::RenderedImage) -> &[f32] {
    match &image.pixels {
        Pixels::Float32(p) => p,
        Pixels::Unorm8(_) => panic!("a float target"),
    }
}

/// Renders `settings` with and without culling; returns both images and what was culled.
fn both(
    gpu: &mut Gpu,
    uploaded: &mut vkshade::GpuScene,
    settings: &RenderSettings,
) -> (vkshade::RenderedImage, vkshade::RenderedImage, Result<LightCulling, NoCulling>) {
    let culled = gpu.renderer.render(uploaded, settings).unwrap();
    let culling = gpu.renderer.explanation().unwrap().light_culling;
    crate::common::set_options(&mut gpu.renderer, |o| o.light_culling = false);
    let full = gpu.renderer.render(uploaded, settings).unwrap();
    crate::common::set_options(&mut gpu.renderer, |o| o.light_culling = true);
    let off_said = gpu.renderer.explanation().unwrap().light_culling;
    assert_eq!(off_said, Err(NoCulling::Off), "culling off");
    (culled, full, culling)
}

fn every_variant(scene: &Scene) -> Vec<RenderSettings> {
    let mut all = Vec::new();
    for model in ShadingModel::ALL {
        for specular in [SpecularModel::Phong, SpecularModel::Blinn] {
            for interpolation in [Interpolation::Perspective, Interpolation::Screen] {
                let mut settings = RenderSettings::new(scene, ColorFormat::Float32);
                (settings.shading.model, settings.shading.specular) = (model, specular);
                settings.shading.interpolation = interpolation;
                all.push(settings);
            }
        }
    }
    all
}

#[test]
fn cones_that_miss_an_object_are_left_out_of_it_and_the_image_is_the_same_to_the_bit() {
    let mut gpu = Gpu::new();
    let mut scene = scene(&format!("{GRID}{}", tiles()));
    let mut uploaded = gpu.renderer.upload(&scene, &ShadingModel::ALL).unwrap();
    for settings in every_variant(&scene) {
        let (culled, full, culling) = both(&mut gpu, &mut uploaded, &settings);
        let c = culling.expect("the cones miss most tiles");
        // Six spots and a directional light; the spot pointing up reaches nothing, so no
        // object keeps all seven, and a far tile keeps the directional light and the
        // wide spot at most.
        assert_eq!(c.lights, 7);
        assert!(c.most < 7 && c.fewest <= 2 && c.lists >= 4, "{c:?}");
        let (m, s, i) =
            (settings.shading.model, settings.shading.specular, settings.shading.interpolation);
        assert!(culled == full, "{m:?} {s:?} {i:?}: culling changed the image");
    }
    // After updates: a spot swung onto another tile, an object moved under a cone, a tile
    // hidden; the lists follow and the image stays the same.
    let spot = scene.lights.iter().position(|l| l.kind == vkshade::LightKind::Spot).unwrap();
    scene.lights[spot].direction = glam::DVec3::new(0.6, -1.0, 0.4).normalize();
    scene.objects[2].transform.translate = glam::DVec3::new(0.3, 0.3, 0.4);
    let last = scene.objects.len() - 1;
    scene.objects[last].visible = false;
    gpu.renderer.update(&mut uploaded, &scene).unwrap();
    for settings in every_variant(&scene).into_iter().step_by(3) {
        let (culled, full, culling) = both(&mut gpu, &mut uploaded, &settings);
        assert!(culling.is_ok());
        assert!(culled == full, "{:?}: after the update", settings.shading.model);
    }
    // A crowd of spots over the middle of the grid: lists of five or more spots, padded with
    // lights that add nothing to a count its pipeline shares with others.
    let mut crowd = format!("{GRID}{}", tiles());
    for k in 0..10 {
        let angle = k as f64 * 0.628;
        let (x, z) = (0.6 * angle.cos(), 0.5 * angle.sin());
        crowd += &format!(
            "[[light]]\ntype = \"spot\"\nposition = [{x}, 2.0, {z}]\ndirection = [{}, -1.0, {}]\ncutoff = {}\nexponent = 2\ndiffuse = [0.1, 0.1, 0.{k}]\nspecular = [0.2, 0.2, 0.2]\n",
            0.3 * angle.cos(),
            0.3 * angle.sin(),
            6 + 2 * k,
        );
    }
    let crowd = crate::common::render::scene(&crowd);
    let mut crowded = gpu.renderer.upload(&crowd, &ShadingModel::ALL).unwrap();
    for settings in every_variant(&crowd).into_iter().step_by(2) {
        let (culled, full, culling) = both(&mut gpu, &mut crowded, &settings);
        let c = culling.expect("the crowd misses the far tiles");
        assert!(c.most > 5 && c.most < c.lights && c.pipelines < c.lists, "{c:?}");
        assert!(culled == full, "{:?}: a crowd of spots", settings.shading.model);
    }
    // MSAA's pixel centres may lie off the triangle, outside its object's box: no culling.
    let mut msaa = RenderSettings::new(&scene, ColorFormat::Float32);
    msaa.samples = 4;
    assert_eq!(both(&mut gpu, &mut uploaded, &msaa).2, Err(NoCulling::Msaa), "MSAA");
    let plain = RenderSettings::new(&scene, ColorFormat::Float32);
    crate::common::set_options(&mut gpu.renderer, |o| o.uber = true);
    assert_eq!(both(&mut gpu, &mut uploaded, &plain).2, Err(NoCulling::Uber), "uber");
    crate::common::set_options(&mut gpu.renderer, |o| o.uber = false);
    // One object under every light: nothing to leave out.
    let lights = GRID[..GRID.find("[[object]]").unwrap()].replace(
        "position = [0.0, 3.0, 0.0]\ndirection = [0.0, 1.0, 0.0]",
        "position = [0.0, 3.0, 0.0]\ndirection = [0.0, -1.0, 0.0]",
    );
    let lone = crate::common::render::scene(&format!(
        "{lights}[[object]]\nshape = \"plane\"\nsize = 8.0\n"
    ));
    let mut lone_upload = gpu.renderer.upload(&lone, &ShadingModel::ALL).unwrap();
    let settings = RenderSettings::new(&lone, ColorFormat::Float32);
    let lone_said = both(&mut gpu, &mut lone_upload, &settings).2;
    assert_eq!(lone_said, Err(NoCulling::NothingToLeaveOut), "one floor under every light");
    gpu.finish();
}

#[test]
fn faint_attenuated_lights_are_left_out_within_a_tenth_of_a_millionth() {
    let mut gpu = Gpu::new();
    // Point lights just above the floor whose steep attenuation, 1 / (1e6 d^2), lights a
    // patch around their foot and adds 1e-8 to 1e-6 a tile or more away, where they are left
    // out while their bounds sum to at most 1e-7; an ambient and a directional light.
    let mut text = GRID[..GRID.find("[[light]]\ntype = \"spot\"").unwrap()].to_string();
    for (k, (x, z)) in [(-1.5, -1.0), (1.5, 1.0), (0.5, -1.0), (-0.5, 1.0)].iter().enumerate() {
        text += &format!(
            "[[light]]\ntype = \"point\"\nposition = [{x}, 0.3, {z}]\ndiffuse = [1.0, 0.{k}, 0.5]\nspecular = [0.3, 0.3, 0.3]\nattenuation = [0.0, 0.0, 1e6]\n"
        );
    }
    text += &GRID[GRID.find("[[object]]").unwrap()..];
    let scene = scene(&format!("{text}{}", tiles()));
    let mut uploaded = gpu.renderer.upload(&scene, &ShadingModel::ALL).unwrap();
    let mut differ = 0;
    for settings in every_variant(&scene) {
        let (culled, full, culling) = both(&mut gpu, &mut uploaded, &settings);
        let c = culling.expect("the faint lights are left out of far tiles");
        assert!(c.fewest < c.lights, "{c:?}");
        let worst = floats(&culled)
            .iter()
            .zip(floats(&full))
            .map(|(a, b)| (a - b).abs())
            .fold(0.0f32, f32::max);
        assert!(worst <= 1e-6, "{:?}: {worst:e}", settings.shading.model);
        differ += usize::from(worst > 0.0);
    }
    // Each left-out light adds 1e-8 or so: the images differ, by that little.
    assert!(differ > 0, "the faint lights were culled, and they add something");
    gpu.finish();
}

/// A dense sphere (25k triangles, runs of 64) lit from all round by eight point lights, and a
/// cube beside it (so that depth is tested): each run of the sphere is drawn without the
/// lights its vertex normals all face away from, in Gouraud and Phong shading, and the image
/// is the same to the bit; moved, turned, scaled unevenly and mirrored, and after the lights
/// move. Flat shading, two-sided lighting and the scene's first frame draw every run with its
/// object's list.
#[test]
fn runs_that_face_away_from_a_light_are_drawn_without_it_and_the_image_is_the_same() {
    let mut gpu = Gpu::new();
    let mut text = String::from(
        "[output]\nwidth = 96\nheight = 80\nbackground = [0.05, 0.05, 0.08]\n\n[camera]\neye = [0.0, 0.5, 3.4]\ntarget = [0.2, 0.0, 0.0]\nfov_y = 50\n\n[[light]]\ntype = \"ambient\"\ncolor = [0.05, 0.05, 0.05]\n",
    );
    for k in 0..8 {
        let angle = k as f64 * std::f64::consts::TAU / 8.0;
        let (x, y, z) = (3.0 * angle.cos(), if k % 2 == 0 { 1.5 } else { -0.5 }, 3.0 * angle.sin());
        text += &format!(
            "[[light]]\ntype = \"point\"\nposition = [{x}, {y}, {z}]\ndiffuse = [0.{k}, 0.3, 0.5]\nspecular = [0.6, 0.6, 0.6]\nattenuation = [1.0, 0.05, 0.01]\n"
        );
    }
    text += "[[object]]\nshape = \"sphere\"\nsegments = 160\nrings = 80\nmaterial = { diffuse = [0.7, 0.6, 0.5], specular = [0.5, 0.5, 0.5], shininess = 30 }\n";
    text += "[[object]]\nshape = \"cube\"\nsize = 0.5\ntranslate = [1.4, -0.6, 0.3]\n";
    let mut scene = scene(&text);
    let mut uploaded = gpu.renderer.upload(&scene, &ShadingModel::ALL).unwrap();
    let check = |gpu: &mut Gpu, uploaded: &mut vkshade::GpuScene, scene: &Scene, what: &str| {
        for settings in every_variant(scene) {
            let (culled, full, culling) = both(gpu, uploaded, &settings);
            let model = settings.shading.model;
            let c = culling.expect("the runs face away from some lights");
            match model {
                ShadingModel::Flat => assert_eq!(c.runs, 0, "{what}: flat"),
                _ => assert!(c.runs > 300 && c.pipelines > 2, "{what}: {model:?} {c:?}"),
            }
            assert!(culled == full, "{what}: {model:?} {:?}", settings.shading.interpolation);
        }
    };
    // The scene's first frame draws every run with its object's list (a pipeline a list is
    // more than one frame gains); the next ones with the runs'.
    let phong = RenderSettings::new(&scene, ColorFormat::Float32);
    gpu.renderer.render(&mut uploaded, &phong).unwrap();
    let first = gpu.renderer.explanation().unwrap().light_culling.unwrap();
    assert_eq!(first.runs, 0, "{first:?}");
    check(&mut gpu, &mut uploaded, &scene, "as placed");
    // Moved, turned, scaled unevenly and mirrored; then the lights moved.
    let sphere = &mut scene.objects[0].transform;
    sphere.translate = glam::DVec3::new(0.2, -0.1, 0.1);
    sphere.rotate = glam::DVec3::new(20.0, 35.0, -10.0);
    sphere.scale = glam::DVec3::new(-1.1, 0.8, 0.9);
    gpu.renderer.update(&mut uploaded, &scene).unwrap();
    check(&mut gpu, &mut uploaded, &scene, "transformed");
    for light in scene.lights.iter_mut().filter(|l| l.kind == vkshade::LightKind::Point) {
        light.position =
            glam::DVec3::new(light.position.z, light.position.y + 0.5, -light.position.x);
    }
    gpu.renderer.update(&mut uploaded, &scene).unwrap();
    check(&mut gpu, &mut uploaded, &scene, "lights moved");
    // Lit on both sides, a back face's normal is turned round: no run leaves a light out.
    scene.shading.two_sided = true;
    gpu.renderer.update(&mut uploaded, &scene).unwrap();
    let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
    settings.shading.cull = vkshade::CullMode::None;
    let (culled, full, culling) = both(&mut gpu, &mut uploaded, &settings);
    assert_eq!(culling.map(|c| c.runs), Ok(0), "two-sided");
    assert!(culled == full, "two-sided");
    gpu.finish();
}
