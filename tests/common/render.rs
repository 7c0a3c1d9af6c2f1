//! The render tests' shared scenes and their comparison with the f64 reference: `scene` parses
//! a scene's text (relative to `assets/`), `check` renders every variant asked for twice, under
//! the validation layer, and compares each image with `reference::Reference`.

use super::reference::{assert_matches, Interior, Reference, Tolerance};
use super::Gpu;
use vkshade::model::mesh::scene_meshes;
use vkshade::{ColorFormat, RenderSettings, Scene, ShadingModel, SpecularModel};

/// Float images from a float target against the f64 reference. The differences are f32
/// arithmetic and the rasteriser's fixed-point vertex snapping; on lavapipe the worst seen is
/// about 5e-6 and the mean about 1e-7. The bounds leave room for GPUs whose pow, exp2 and
/// inversesqrt are as loose as the Vulkan precision rules allow, and are still 40 times
/// finer than one 8-bit step (0.0039).
pub const TOLERANCE: Tolerance = Tolerance { mean: 5e-6, max: 1e-4 };

pub const ALL_LIGHTS: &str = r#"
[output]
width = 96
height = 72
background = [0.1, 0.1, 0.2]
[camera]
eye = [0.0, 1.5, 4.0]
target = [0.0, 0.2, 0.0]
fov_y = 40
[[light]]
type = "ambient"
color = [0.1, 0.1, 0.1]
[[light]]
type = "point"
position = [2.0, 3.0, 2.0]
ambient = [0.02, 0.02, 0.02]
diffuse = [0.7, 0.7, 0.6]
specular = [1.0, 1.0, 1.0]
attenuation = [1.0, 0.05, 0.02]
[[light]]
type = "directional"
direction = [-1.0, -0.5, -0.3]
diffuse = [0.2, 0.25, 0.4]
specular = [0.3, 0.3, 0.3]
[[light]]
type = "spot"
position = [-1.5, 3.0, 1.0]
direction = [0.5, -1.0, -0.3]
cutoff = 25
exponent = 4
diffuse = [0.8, 0.5, 0.3]
specular = [0.5, 0.5, 0.5]
attenuation = [1.0, 0.0, 0.01]
[[object]]
shape = "sphere"
segments = 24
rings = 12
translate = [0.0, 0.3, 0.0]
material = { ambient = [0.3, 0.1, 0.1], diffuse = [0.8, 0.3, 0.2], specular = [0.6, 0.6, 0.6], shininess = 20 }
[[object]]
shape = "plane"
size = 6
subdivisions = 6
translate = [0.0, -0.7, 0.0]
material = { diffuse = [0.5, 0.6, 0.5], specular = [0.2, 0.2, 0.2], shininess = 8, emission = [0.02, 0.0, 0.0] }
"#;

pub fn scene(text: &str) -> Scene {
    Scene::from_toml(text, &crate::common::root().join("assets/test.toml")).unwrap()
}

/// Renders into a float target and compares every variant given with the reference.
pub fn check(
    name: &str,
    scene: &Scene,
    variants: &[(ShadingModel, SpecularModel)],
    interior: Interior,
    min_compared: usize,
) {
    check_with(name, scene, variants, interior, min_compared, TOLERANCE);
}

/// As `check`, with a stated tolerance; every variant is rendered twice and the two images
/// must be bit-identical.
pub fn check_with(
    name: &str,
    scene: &Scene,
    variants: &[(ShadingModel, SpecularModel)],
    interior: Interior,
    min_compared: usize,
    tolerance: Tolerance,
) {
    let mut gpu = Gpu::new();
    let meshes = scene_meshes(scene).unwrap();
    let mut uploaded =
        gpu.renderer.upload_meshes(scene, &meshes, &vkshade::ShadingModel::ALL).unwrap();
    for &(model, specular) in variants {
        let mut settings = RenderSettings::new(scene, ColorFormat::Float32);
        settings.shading.model = model;
        settings.shading.specular = specular;
        let image = gpu.renderer.render(&mut uploaded, &settings).unwrap();
        let again = gpu.renderer.render(&mut uploaded, &settings).unwrap();
        assert!(image == again, "{name} {model:?} {specular:?}: two renders differ");
        let reference = Reference::new(scene, &meshes, &settings);
        let interior = if model == ShadingModel::Flat { Interior::SameTriangle } else { interior };
        let c = assert_matches(
            &format!("{name}-{model:?}-{specular:?}"),
            &reference,
            &image,
            interior,
            tolerance,
            min_compared,
        );
        eprintln!(
            "{name} {model:?} {specular:?}: {} pixels, mean {:.2e}, max {:.2e}",
            c.compared, c.mean, c.max
        );
    }
    drop(uploaded);
    gpu.finish();
}

pub const EVERY_VARIANT: [(ShadingModel, SpecularModel); 6] = [
    (ShadingModel::Flat, SpecularModel::Phong),
    (ShadingModel::Flat, SpecularModel::Blinn),
    (ShadingModel::Gouraud, SpecularModel::Phong),
    (ShadingModel::Gouraud, SpecularModel::Blinn),
    (ShadingModel::Phong, SpecularModel::Phong),
    (ShadingModel::Phong, SpecularModel::Blinn),
];

/// The text of a 64 x 48 scene: the `lights` that `mask` picks (bit i, light i), the `shading`
/// section, and a 16 x 8 sphere of `material`; the caller adds what else it needs.
pub fn masked_scene(lights: &[&str], mask: u32, shading: &str, material: &str) -> String {
    let mut text =
        format!("[output]\nwidth = 64\nheight = 48\n[camera]\neye = [0, 1.5, 3.5]\n{shading}");
    for (i, light) in lights.iter().enumerate() {
        if mask & (1 << i) != 0 {
            text.push_str(light);
        }
    }
    text.push_str(&format!(
        "[[object]]\nshape = \"sphere\"\nsegments = 16\nrings = 8\n{material}\n"
    ));
    text
}
