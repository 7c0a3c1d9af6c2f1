//! Scenes that change shape: an upload of a scene's own meshes takes any scene through
//! `update`, objects added, removed or reordered, another geometry, normal mode, winding or
//! mirror; the scene is then uploaded again (said in the report), and every variant's image is
//! a fresh upload's to the bit, frames in flight keeping theirs. An upload of meshes given in
//! code refuses another count of objects in words.

use std::path::Path;

use crate::common::Gpu;
use glam::DVec3;
use vkshade::model::scene::{FrontFace, NormalMode};
use vkshade::{
    ColorFormat, Pixels, RenderSettings, Renderer, RendererDesc, Scene, ShadingModel, Shape,
};

const SCENE: &str = r#"[output]
width = 40
height = 30
[camera]
eye = [0.0, 1.5, 4.5]
[[light]]
type = "ambient"
color = [0.1, 0.1, 0.1]
[[light]]
type = "point"
position = [2.0, 3.0, 2.0]
diffuse = [0.8, 0.7, 0.6]
specular = [1.0, 1.0, 1.0]
[[object]]
shape = "sphere"
segments = 24
rings = 12
translate = [-0.8, 0.0, 0.0]
material = { diffuse = [0.7, 0.2, 0.2], specular = [0.5, 0.5, 0.5], shininess = 30.0 }
[[object]]
shape = "cube"
size = 0.8
translate = [0.9, 0.0, 0.0]
rotate = [20.0, 30.0, 0.0]
material = { diffuse = [0.2, 0.6, 0.3] }
"#;

fn scene() -> Scene {
    Scene::from_toml(SCENE, Path::new("reshape.toml")).unwrap()
}

fn image(
    renderer: &mut Renderer,
    uploaded: &mut vkshade::GpuScene,
    scene: &Scene,
    model: ShadingModel,
) -> Vec<f32> {
    let mut settings = RenderSettings::new(scene, ColorFormat::Float32);
    settings.shading.model = model;
    let Pixels::Float32(values) = renderer.render(uploaded, &settings).unwrap().pixels else {
        unreachable!()
    };
    values
}

fn same(got: &[f32], expected: &[f32], what: &str) {
    let differ = got.iter().zip(expected).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
    assert!(got.len() == expected.len() && differ == 0, "{what}: {differ} values differ");
}

/// The changes, each with whether it changes a mesh.
fn changes() -> Vec<(&'static str, Scene, bool)> {
    let base = scene();
    let mut added = base.clone();
    let mut torus = added.objects[0].clone();
    torus.geometry = vkshade::Geometry::Shape(Shape::Torus {
        major_radius: 0.5,
        minor_radius: 0.15,
        segments: 24,
        rings: 12,
    });
    torus.transform.translate = DVec3::new(0.0, 1.0, -0.5);
    added.objects.push(torus);
    let mut removed = base.clone();
    removed.objects.remove(0);
    let mut reordered = base.clone();
    reordered.objects.swap(0, 1);
    let mut coarser = base.clone();
    coarser.objects[0].geometry =
        vkshade::Geometry::Shape(Shape::Sphere { radius: 1.0, segments: 8, rings: 4 });
    let mut faceted = base.clone();
    faceted.objects[0].normals = NormalMode::Flat;
    let mut inside_out = base.clone();
    inside_out.objects[1].front_face = FrontFace::Cw;
    let mut mirrored = base.clone();
    mirrored.objects[0].transform.scale.x = -1.0;
    let mut moved = base.clone();
    moved.lights[1].position = DVec3::new(-2.0, 2.0, 2.0);
    moved.objects[1].transform.translate.y = 0.4;
    vec![
        ("an object added", added, true),
        ("an object removed", removed, true),
        ("objects reordered", reordered, true),
        ("a coarser sphere", coarser, true),
        ("flat normals", faceted, true),
        ("the other winding", inside_out, true),
        ("a mirror", mirrored, true),
        ("a light and an object moved", moved, false),
    ]
}

#[test]
fn an_update_with_other_meshes_uploads_again_and_renders_what_a_fresh_upload_does() {
    let mut gpu = Gpu::new();
    for (what, changed, uploads) in changes() {
        // From the scene, to the change.
        let mut uploaded = gpu.renderer.upload(&scene(), &ShadingModel::ALL).unwrap();
        let report = gpu.renderer.update(&mut uploaded, &changed).unwrap();
        assert_eq!(report.uploaded_again, uploads, "{what}: {report:?}");
        let mut fresh = gpu.renderer.upload(&changed, &ShadingModel::ALL).unwrap();
        for model in ShadingModel::ALL {
            let got = image(&mut gpu.renderer, &mut uploaded, &changed, model);
            let expected = image(&mut gpu.renderer, &mut fresh, &changed, model);
            same(&got, &expected, &format!("{what}, {model:?}"));
        }
        // And back: the image of the scene again.
        assert_eq!(gpu.renderer.update(&mut uploaded, &scene()).unwrap().uploaded_again, uploads);
        let mut start = gpu.renderer.upload(&scene(), &[ShadingModel::Phong]).unwrap();
        let got = image(&mut gpu.renderer, &mut uploaded, &scene(), ShadingModel::Phong);
        let expected = image(&mut gpu.renderer, &mut start, &scene(), ShadingModel::Phong);
        same(&got, &expected, &format!("back from {what}"));
    }
    gpu.finish();
}

#[test]
fn frames_in_flight_keep_their_images_across_an_update_that_uploads_again() {
    let desc = RendererDesc { validation: true, frames_in_flight: 2, ..RendererDesc::default() };
    let mut renderer = Renderer::new(&desc).unwrap();
    let counter = renderer.validation_counter();
    let base = scene();
    let (_, added, _) = changes().into_iter().next().unwrap();
    let mut uploaded = renderer.upload(&base, &[ShadingModel::Phong]).unwrap();
    let mut settings = RenderSettings::new(&base, ColorFormat::Float32);
    settings.shading.model = ShadingModel::Phong;
    let before = renderer.submit(&mut uploaded, &settings).unwrap();
    assert!(renderer.update(&mut uploaded, &added).unwrap().uploaded_again);
    let after = renderer.submit(&mut uploaded, &settings).unwrap();
    let (first, _) = renderer.wait(before).unwrap();
    let (second, _) = renderer.wait(after).unwrap();
    let mut fresh = renderer.upload(&base, &[ShadingModel::Phong]).unwrap();
    assert!(first == renderer.render(&mut fresh, &settings).unwrap(), "the frame before");
    let mut fresh = renderer.upload(&added, &[ShadingModel::Phong]).unwrap();
    assert!(second == renderer.render(&mut fresh, &settings).unwrap(), "the frame after");
    assert!(first != second, "the added object shows");
    drop((uploaded, fresh, renderer));
    assert_eq!(counter.load(std::sync::atomic::Ordering::SeqCst), 0, "validation messages");
}

#[test]
fn meshes_given_in_code_keep_their_objects_and_another_count_is_refused_in_words() {
    let mut gpu = Gpu::new();
    let base = scene();
    let meshes = vkshade::model::mesh::scene_meshes(&base).unwrap();
    let mut uploaded = gpu.renderer.upload_meshes(&base, meshes, &ShadingModel::ALL).unwrap();
    let mut fewer = base.clone();
    fewer.objects.pop();
    let error = gpu.renderer.update(&mut uploaded, &fewer).unwrap_err().to_string();
    assert!(error.contains("1 objects for an upload of 2 meshes given in code"), "{error}");
    // The same objects update as before.
    let mut moved = base.clone();
    moved.objects[0].transform.translate.x = -1.0;
    assert!(!gpu.renderer.update(&mut uploaded, &moved).unwrap().uploaded_again);
    drop(uploaded);
    gpu.finish();
}
