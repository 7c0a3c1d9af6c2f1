//! Scenes that change shape: an upload of a scene's own meshes takes any scene through
//! `update`, objects added, removed or reordered, another geometry, normal mode, winding or
//! mirror; only the meshes it holds none of are built and uploaded, those no object uses are
//! let go (both counted in the report), and every variant's image is a fresh upload's to the
//! bit, frames in flight keeping theirs. Objects of one mesh key share one mesh. An upload of
//! meshes given in code refuses another count of objects in words.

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

pub(crate) fn scene() -> Scene {
    Scene::from_toml(SCENE, Path::new("reshape.toml")).unwrap()
}

pub(crate) fn image(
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

pub(crate) fn same(got: &[f32], expected: &[f32], what: &str) {
    let differ = got.iter().zip(expected).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
    assert!(got.len() == expected.len() && differ == 0, "{what}: {differ} values differ");
}

/// The meshes an update uploads and lets go (None: the objects stay).
type Counts = Option<(usize, usize)>;

/// `scene` with a torus of tube `minor` and `segments` added, made from its first object.
fn with_torus(scene: &Scene, minor: f64, segments: u32) -> Scene {
    let mut added = scene.clone();
    let mut torus = added.objects[0].clone();
    let rings = segments / 2;
    torus.geometry = vkshade::Geometry::Shape(Shape::Torus {
        major_radius: 0.5,
        minor_radius: minor,
        segments,
        rings,
    });
    torus.transform.translate = DVec3::new(0.0, 1.0, -0.5);
    added.objects.push(torus);
    added
}

/// The changes, each with its counts.
fn changes() -> Vec<(&'static str, Scene, Counts)> {
    let base = scene();
    let added = with_torus(&base, 0.15, 24);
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
        ("an object added", added, Some((1, 0))),
        ("an object removed", removed, Some((0, 1))),
        ("objects reordered", reordered, Some((0, 0))),
        ("a coarser sphere", coarser, Some((1, 1))),
        ("flat normals", faceted, Some((1, 1))),
        ("the other winding", inside_out, Some((1, 1))),
        ("a mirror", mirrored, Some((1, 1))),
        ("a light and an object moved", moved, None),
    ]
}

/// What a report says of the objects: None where they stayed, else the meshes uploaded and
/// let go.
fn reshaped(report: &vkshade::UpdateReport) -> Counts {
    assert_eq!(report.bytes_uploaded > 0, report.meshes_uploaded > 0, "{report:?}");
    report.objects_changed.then_some((report.meshes_uploaded, report.meshes_released))
}

#[test]
fn an_update_with_other_meshes_uploads_only_those_and_renders_what_a_fresh_upload_does() {
    let mut gpu = Gpu::new();
    for (what, changed, counts) in changes() {
        // From the scene, to the change.
        let mut uploaded = gpu.renderer.upload(&scene(), &ShadingModel::ALL).unwrap();
        let report = gpu.renderer.update(&mut uploaded, &changed).unwrap();
        assert_eq!(reshaped(&report), counts, "{what}: {report:?}");
        let mut fresh = gpu.renderer.upload(&changed, &ShadingModel::ALL).unwrap();
        for model in ShadingModel::ALL {
            let got = image(&mut gpu.renderer, &mut uploaded, &changed, model);
            let expected = image(&mut gpu.renderer, &mut fresh, &changed, model);
            same(&got, &expected, &format!("{what}, {model:?}"));
        }
        // And back: the image of the scene again.
        let back = reshaped(&gpu.renderer.update(&mut uploaded, &scene()).unwrap());
        assert_eq!(back, counts.map(|(uploads, releases)| (releases, uploads)), "back: {what}");
        let mut start = gpu.renderer.upload(&scene(), &[ShadingModel::Phong]).unwrap();
        let got = image(&mut gpu.renderer, &mut uploaded, &scene(), ShadingModel::Phong);
        let expected = image(&mut gpu.renderer, &mut start, &scene(), ShadingModel::Phong);
        same(&got, &expected, &format!("back from {what}"));
    }
    gpu.finish();
}

#[test]
fn frames_in_flight_keep_their_images_across_updates_that_add_and_let_go_of_meshes() {
    let desc = RendererDesc { validation: true, frames_in_flight: 2, ..RendererDesc::default() };
    let mut renderer = Renderer::new(&desc).unwrap();
    let counter = renderer.validation_counter();
    let base = scene();
    let mut changes = changes().into_iter();
    let (_, added, _) = changes.next().unwrap();
    let (_, removed, _) = changes.next().unwrap();
    // The sphere's mesh is let go while the frame that draws it is in flight: the frame keeps
    // it (the validation layer would report a buffer destroyed in use, and the image differ).
    for (what, changed) in [("added", added), ("removed", removed)] {
        let mut uploaded = renderer.upload(&base, &[ShadingModel::Phong]).unwrap();
        let mut settings = RenderSettings::new(&base, ColorFormat::Float32);
        settings.shading.model = ShadingModel::Phong;
        let before = renderer.submit(&mut uploaded, &settings).unwrap();
        assert!(renderer.update(&mut uploaded, &changed).unwrap().objects_changed);
        let after = renderer.submit(&mut uploaded, &settings).unwrap();
        let (first, _) = renderer.wait(before).unwrap();
        let (second, _) = renderer.wait(after).unwrap();
        let mut fresh = renderer.upload(&base, &[ShadingModel::Phong]).unwrap();
        assert!(first == renderer.render(&mut fresh, &settings).unwrap(), "{what}: before");
        let mut fresh = renderer.upload(&changed, &[ShadingModel::Phong]).unwrap();
        assert!(second == renderer.render(&mut fresh, &settings).unwrap(), "{what}: after");
        assert!(first != second, "{what}: the change shows");
    }
    drop(renderer);
    assert_eq!(counter.load(std::sync::atomic::Ordering::SeqCst), 0, "validation messages");
}

/// A hundred objects: two shapes of two sizes each, placed on a grid.
fn crowd() -> Scene {
    let mut scene = scene();
    let (sphere, cube) = (scene.objects[0].clone(), scene.objects[1].clone());
    scene.objects.clear();
    for k in 0..100 {
        let mut object = if k % 2 == 0 { sphere.clone() } else { cube.clone() };
        let small = k % 4 >= 2;
        if let (true, vkshade::Geometry::Shape(Shape::Sphere { radius, .. })) =
            (small, &mut object.geometry)
        {
            *radius = 0.5;
        }
        if let (true, vkshade::Geometry::Shape(Shape::Cube { size })) =
            (small, &mut object.geometry)
        {
            *size = 0.4;
        }
        object.transform.scale = DVec3::splat(0.15);
        object.transform.translate =
            DVec3::new(-1.6 + 0.32 * (k % 10) as f64, -1.2 + 0.27 * (k / 10) as f64, 0.0);
        scene.objects.push(object);
    }
    scene
}

#[test]
fn instances_share_one_mesh_and_a_hundred_objects_change_without_uploading_the_rest() {
    let mut gpu = Gpu::new();
    let base = crowd();
    let mut uploaded = gpu.renderer.upload(&base, &ShadingModel::ALL).unwrap();
    assert_eq!(uploaded.mesh_count(), 4, "two shapes of two sizes");
    // The same objects, each with a mesh of its own (given in code), draw the same image.
    let meshes = vkshade::model::mesh::scene_meshes(&base).unwrap();
    let mut apart = gpu.renderer.upload_meshes(&base, meshes, &ShadingModel::ALL).unwrap();
    assert_eq!(apart.mesh_count(), 100);
    assert_eq!(uploaded.triangle_count, apart.triangle_count, "every instance is drawn");
    for model in ShadingModel::ALL {
        let shared = image(&mut gpu.renderer, &mut uploaded, &base, model);
        let own = image(&mut gpu.renderer, &mut apart, &base, model);
        same(&shared, &own, &format!("instances, {model:?}"));
    }
    // One object of a hundred removed: nothing uploaded, nothing let go (its mesh has other
    // users); then one added of a new mesh: only it.
    let mut fewer = base.clone();
    fewer.objects.remove(37);
    let report = gpu.renderer.update(&mut uploaded, &fewer).unwrap();
    assert_eq!(reshaped(&report), Some((0, 0)), "{report:?}");
    let more = with_torus(&fewer, 0.2, 16);
    let report = gpu.renderer.update(&mut uploaded, &more).unwrap();
    assert_eq!(reshaped(&report), Some((1, 0)), "{report:?}");
    let torus_bytes = report.bytes_uploaded;
    let mut fresh = gpu.renderer.upload(&more, &ShadingModel::ALL).unwrap();
    assert!(torus_bytes < fresh.mesh_bytes() / 2, "{torus_bytes} of {}", fresh.mesh_bytes());
    for model in ShadingModel::ALL {
        let got = image(&mut gpu.renderer, &mut uploaded, &more, model);
        let expected = image(&mut gpu.renderer, &mut fresh, &more, model);
        same(&got, &expected, &format!("{model:?} after the changes"));
    }
    drop((uploaded, apart, fresh));
    gpu.finish();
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
    assert!(!gpu.renderer.update(&mut uploaded, &moved).unwrap().objects_changed);
    drop(uploaded);
    gpu.finish();
}
