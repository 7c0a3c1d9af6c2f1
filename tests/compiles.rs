//! Pipeline compiles hidden from the frames (`RenderOptions::background_compiles`): after a
//! new feature key, the frame is drawn with the uber pipeline while its own compiles on a
//! worker, the same image to the bit as a fresh renderer's specialized one; once compiled, the
//! specialized pipeline draws the same image again. Off, the frame waits and uses its own.

use std::path::Path;

use crate::common::{set_options, Gpu};
use vkshade::{ColorFormat, Light, RenderSettings, Scene, ShadingModel};

const SCENE: &str = r#"[output]
width = 40
height = 30
[camera]
eye = [0.0, 1.0, 4.0]
[[light]]
type = "point"
position = [2.0, 3.0, 2.0]
diffuse = [0.8, 0.7, 0.6]
specular = [1.0, 1.0, 1.0]
[[object]]
shape = "sphere"
segments = 24
rings = 12
material = { diffuse = [0.7, 0.2, 0.2], specular = [0.5, 0.5, 0.5], shininess = 30.0 }
"#;

/// The base scene, the same with a spot light (a new feature key), and Phong settings.
fn scenes() -> (Scene, Scene, RenderSettings) {
    let base = Scene::from_toml(SCENE, Path::new("compiles.toml")).unwrap();
    let mut spotlit = base.clone();
    let mut spot =
        Light::point(glam::DVec3::new(0.0, 3.0, 0.0), glam::DVec3::ONE, glam::DVec3::ONE);
    (spot.kind, spot.direction, spot.cutoff) = (vkshade::LightKind::Spot, glam::DVec3::NEG_Y, 30.0);
    spotlit.lights.push(spot);
    let mut settings = RenderSettings::new(&base, ColorFormat::Float32);
    settings.shading.model = ShadingModel::Phong;
    (base, spotlit, settings)
}

#[test]
fn a_new_feature_key_is_drawn_with_the_uber_pipeline_while_its_own_compiles() {
    let (base, spotlit, settings) = scenes();
    // The image a renderer of its own gives the spot-lit scene, with its specialized pipeline.
    let mut fresh = Gpu::new();
    let mut upload = fresh.renderer.upload(&spotlit, &[ShadingModel::Phong]).unwrap();
    let expected = fresh.renderer.render(&mut upload, &settings).unwrap();
    assert!(fresh.renderer.explanation().unwrap().pipeline.features.is_some());
    drop(upload);
    fresh.finish();

    let mut gpu = Gpu::new();
    set_options(&mut gpu.renderer, |o| o.background_compiles = true);
    let mut uploaded = gpu.renderer.upload(&base, &[ShadingModel::Phong]).unwrap();
    // The first frame builds its own pipeline (there is no other yet), and the uber one after.
    gpu.renderer.render(&mut uploaded, &settings).unwrap();
    assert!(gpu.renderer.explanation().unwrap().pipeline.features.is_some(), "its own");
    gpu.renderer.wait_for_compiles();
    // A spot light: a new feature key, drawn at once with the uber pipeline.
    assert!(gpu.renderer.update(&mut uploaded, &spotlit).unwrap().feature_key_changed);
    let meanwhile = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    let drawn_by = gpu.renderer.explanation().unwrap().pipeline;
    assert!(drawn_by.features.is_none(), "the uber pipeline drew it: {drawn_by:?}");
    assert!(meanwhile == expected, "the uber pipeline's image is the specialized one's");
    // Once compiled, its own pipeline draws it.
    gpu.renderer.wait_for_compiles();
    let after = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    assert!(gpu.renderer.explanation().unwrap().pipeline.features.is_some(), "its own again");
    assert!(after == expected);
    // Off: the frame after a new key waits for its own pipeline.
    set_options(&mut gpu.renderer, |o| o.background_compiles = false);
    gpu.renderer.update(&mut uploaded, &base).unwrap();
    let mut dimmer = spotlit.clone();
    dimmer.lights[0].kind = vkshade::LightKind::Directional;
    dimmer.lights[0].direction = glam::DVec3::NEG_Y;
    gpu.renderer.update(&mut uploaded, &dimmer).unwrap();
    gpu.renderer.render(&mut uploaded, &settings).unwrap();
    assert!(gpu.renderer.explanation().unwrap().pipeline.features.is_some());
    drop(uploaded);
    gpu.finish();
}

/// `prepare_ahead_all`: the pipelines of several scenes (a light added, another specular
/// model) built at once, side by side; each later frame uses its own, built before it (not in
/// the frame), with the image of a fresh renderer. A setting a device cannot honour anywhere
/// in the list is refused before anything is built.
#[test]
fn prepare_ahead_all_builds_every_scenes_pipeline_before_its_frame() {
    let (base, spotlit, settings) = scenes();
    let mut blinn = settings;
    blinn.shading.specular = vkshade::SpecularModel::Blinn;

    let mut fresh = Gpu::new();
    let mut upload = fresh.renderer.upload(&spotlit, &[ShadingModel::Phong]).unwrap();
    let expected = fresh.renderer.render(&mut upload, &settings).unwrap();
    drop(upload);
    fresh.finish();

    let mut gpu = Gpu::new();
    let mut impossible = settings;
    impossible.samples = 3;
    let refused =
        gpu.renderer.prepare_ahead_all(&[(&base, &settings), (&spotlit, &impossible)]).unwrap_err();
    assert!(refused.to_string().contains("samples"), "{refused}");
    let mut uploaded = gpu.renderer.upload(&base, &[ShadingModel::Phong]).unwrap();
    gpu.renderer.render(&mut uploaded, &settings).unwrap();
    assert!(gpu.renderer.explanation().unwrap().built_now, "the refused list built nothing");

    let keys = gpu
        .renderer
        .prepare_ahead_all(&[(&spotlit, &settings), (&base, &blinn), (&spotlit, &settings)])
        .unwrap();
    let keys: Vec<_> = keys.into_iter().map(Option::unwrap).collect();
    assert_eq!(keys[0], keys[2], "one scene, one key");
    assert_ne!(keys[0], keys[1]);
    gpu.renderer.update(&mut uploaded, &spotlit).unwrap();
    let image = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    let explanation = gpu.renderer.explanation().unwrap();
    assert_eq!(explanation.pipeline, keys[0], "the spot-lit scene's key");
    assert!(!explanation.built_now, "built by prepare_ahead_all, not in the frame");
    assert!(image == expected, "the image of a fresh renderer");
    gpu.renderer.update(&mut uploaded, &base).unwrap();
    gpu.renderer.render(&mut uploaded, &blinn).unwrap();
    let explanation = gpu.renderer.explanation().unwrap();
    assert_eq!((explanation.pipeline, explanation.built_now), (keys[1], false));
    drop(uploaded);
    gpu.finish();
}
