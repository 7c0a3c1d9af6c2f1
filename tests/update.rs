//! Frames that change without a new upload: after `Renderer::update`, a render equals (float,
//! within 1e-6) the render of the changed scene uploaded from scratch, for every variant;
//! hiding an object equals removing it; the shadow maps are redrawn only when something they
//! see moved; a changed feature key, more lights or shadows switched on are handled and said
//! (other objects: `reshape`).

use std::path::Path;

use crate::common::Gpu;
use glam::DVec3;
use vkshade::{ColorFormat, FlatEvaluation, Pixels, RenderSettings, Scene, ShadingModel};

const SCENE: &str = r#"[output]
width = 48
height = 36
[camera]
eye = [0.0, 2.0, 5.0]
[[light]]
type = "ambient"
color = [0.1, 0.1, 0.1]
[[light]]
type = "directional"
direction = [-0.3, -1.0, -0.2]
diffuse = [0.5, 0.5, 0.5]
specular = [0.5, 0.5, 0.5]
shadows = true
[[light]]
type = "point"
position = [2.0, 3.0, 2.0]
diffuse = [0.6, 0.5, 0.4]
specular = [1.0, 1.0, 1.0]
attenuation = [1.0, 0.05, 0.0]
[[light]]
type = "spot"
position = [0.0, 4.0, 0.0]
direction = [0.0, -1.0, 0.0]
cutoff = 40.0
exponent = 4.0
diffuse = [0.4, 0.4, 0.6]
[[object]]
shape = "sphere"
segments = 24
rings = 12
material = { diffuse = [0.7, 0.2, 0.2], specular = [0.5, 0.5, 0.5], shininess = 30.0 }
[[object]]
shape = "plane"
size = 6.0
translate = [0.0, -1.0, 0.0]
material = { diffuse = [0.5, 0.5, 0.5], specular = [0.0, 0.0, 0.0] }
[[object]]
shape = "cube"
size = 0.6
translate = [1.4, -0.5, 0.6]
material = { diffuse = [0.2, 0.6, 0.3], emission = [0.0, 0.05, 0.0] }
"#;

fn scene() -> Scene {
    Scene::from_toml(SCENE, Path::new("update.toml")).unwrap()
}

fn pixels(
    gpu: &mut Gpu,
    uploaded: &mut vkshade::GpuScene,
    scene: &Scene,
    model: ShadingModel,
) -> Vec<f32> {
    shaded(gpu, uploaded, scene, model, FlatEvaluation::Auto)
}

/// `pixels`, flat evaluated per vertex (from each vertex's corners) or per fragment as asked.
fn shaded(
    gpu: &mut Gpu,
    uploaded: &mut vkshade::GpuScene,
    scene: &Scene,
    model: ShadingModel,
    evaluation: FlatEvaluation,
) -> Vec<f32> {
    let mut settings = RenderSettings::new(scene, ColorFormat::Float32);
    settings.shading.model = model;
    crate::common::set_options(&mut gpu.renderer, |o| o.flat_evaluation = evaluation);
    let image = gpu.renderer.render(uploaded, &settings).unwrap();
    let Pixels::Float32(values) = image.pixels else { unreachable!() };
    values
}

/// Renders `scene` from a fresh upload.
fn fresh(gpu: &mut Gpu, scene: &Scene, model: ShadingModel) -> Vec<f32> {
    let mut uploaded = gpu.renderer.upload(scene, &ShadingModel::ALL).unwrap();
    pixels(gpu, &mut uploaded, scene, model)
}

fn worst(a: &[f32], b: &[f32]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max)
}

/// Every light's parameters, two transforms and two materials changed.
fn changed(mut s: Scene) -> Scene {
    s.lights[1].direction = DVec3::new(0.4, -1.0, 0.1).normalize();
    s.lights[1].diffuse = DVec3::new(0.3, 0.6, 0.3);
    s.lights[2].position = DVec3::new(-2.0, 2.5, 1.5);
    s.lights[2].specular = DVec3::new(0.2, 0.2, 1.0);
    s.lights[2].attenuation = DVec3::new(1.0, 0.0, 0.02);
    s.lights[3].cutoff = 25.0;
    s.lights[3].exponent = 1.0;
    s.lights[3].position = DVec3::new(0.5, 3.5, 0.0);
    s.lights[0].ambient = DVec3::splat(0.2);
    s.objects[0].transform.translate = DVec3::new(-0.4, 0.2, 0.0);
    s.objects[0].transform.rotate = DVec3::new(10.0, 30.0, 0.0);
    s.objects[2].transform.scale = DVec3::new(1.0, 2.0, 1.0);
    s.objects[0].material.diffuse = DVec3::new(0.2, 0.2, 0.8);
    s.objects[1].material.shininess = 5.0;
    s.objects[1].material.specular = DVec3::splat(0.3);
    s
}

#[test]
fn an_update_renders_what_a_fresh_upload_of_the_changed_scene_renders() {
    let mut gpu = Gpu::new();
    let base = scene();
    let after = changed(base.clone());
    for model in ShadingModel::ALL {
        let mut uploaded = gpu.renderer.upload(&base, &ShadingModel::ALL).unwrap();
        let before = pixels(&mut gpu, &mut uploaded, &base, model);
        let report = gpu.renderer.update(&mut uploaded, &after).unwrap();
        assert!(report.shadows_redrawn && !report.shadow_maps_reallocated, "{report:?}");
        let updated = pixels(&mut gpu, &mut uploaded, &after, model);
        let expected = fresh(&mut gpu, &after, model);
        assert!(worst(&updated, &expected) <= 1e-6, "{model:?}: {}", worst(&updated, &expected));
        assert!(worst(&before, &expected) > 0.05, "{model:?}: the change is visible");
        // `upload` gives its meshes by value (the upload keeps their positions for the
        // shadow maps' fitting); borrowed meshes (copied) give the same frames.
        let meshes = vkshade::model::mesh::scene_meshes(&base).unwrap();
        let mut borrowed = gpu.renderer.upload_meshes(&base, &meshes, &ShadingModel::ALL).unwrap();
        assert_eq!(pixels(&mut gpu, &mut borrowed, &base, model), before, "{model:?}");
        gpu.renderer.update(&mut borrowed, &after).unwrap();
        assert_eq!(pixels(&mut gpu, &mut borrowed, &after, model), updated, "{model:?}");
    }
    gpu.finish();
}

#[test]
fn hiding_an_object_equals_removing_it() {
    let mut gpu = Gpu::new();
    let base = scene();
    let mut hidden = base.clone();
    hidden.objects[2].visible = false;
    let mut removed = base.clone();
    removed.objects.remove(2);
    for model in ShadingModel::ALL {
        let mut uploaded = gpu.renderer.upload(&base, &ShadingModel::ALL).unwrap();
        let shown = pixels(&mut gpu, &mut uploaded, &base, model);
        // The cube's emission was the only emission: hiding it changes the feature key.
        let report = gpu.renderer.update(&mut uploaded, &hidden).unwrap();
        assert!(report.feature_key_changed && report.shadows_redrawn, "{report:?}");
        let without = pixels(&mut gpu, &mut uploaded, &hidden, model);
        let expected = fresh(&mut gpu, &removed, model);
        assert!(worst(&without, &expected) <= 1e-6, "{model:?}: {}", worst(&without, &expected));
        assert!(worst(&shown, &expected) > 0.05, "{model:?}: the cube was visible");
        // Shown again, it is back (and so is its shadow).
        gpu.renderer.update(&mut uploaded, &base).unwrap();
        let again = pixels(&mut gpu, &mut uploaded, &base, model);
        assert!(worst(&again, &shown) <= 1e-6, "{model:?}");
    }
    gpu.finish();
}

#[test]
fn shadow_maps_are_redrawn_only_when_what_they_see_moves() {
    let mut gpu = Gpu::new();
    let base = scene();
    let mut uploaded = gpu.renderer.upload(&base, &ShadingModel::ALL).unwrap();
    let settings = RenderSettings::new(&base, ColorFormat::Float32);
    let passes = |gpu: &mut Gpu, uploaded: &mut vkshade::GpuScene| {
        gpu.renderer.render_with_stats(uploaded, &settings).unwrap().1.shadow_passes
    };
    assert_eq!(passes(&mut gpu, &mut uploaded), 1, "the first frame draws the map");
    assert_eq!(passes(&mut gpu, &mut uploaded), 0, "nothing moved");
    // A material and an unshadowed light's colour: the map still holds.
    let mut recoloured = base.clone();
    recoloured.objects[0].material.diffuse = DVec3::new(0.1, 0.9, 0.1);
    recoloured.lights[2].diffuse = DVec3::splat(0.9);
    let report = gpu.renderer.update(&mut uploaded, &recoloured).unwrap();
    assert!(!report.shadows_redrawn, "{report:?}");
    assert_eq!(passes(&mut gpu, &mut uploaded), 0);
    // The shadowed light turns: redrawn once.
    let mut turned = recoloured.clone();
    turned.lights[1].direction = DVec3::new(0.2, -1.0, 0.0).normalize();
    assert!(gpu.renderer.update(&mut uploaded, &turned).unwrap().shadows_redrawn);
    assert_eq!(passes(&mut gpu, &mut uploaded), 1);
    assert_eq!(passes(&mut gpu, &mut uploaded), 0);
    // An object moves: redrawn.
    let mut moved = turned.clone();
    moved.objects[2].transform.translate.x = -1.0;
    assert!(gpu.renderer.update(&mut uploaded, &moved).unwrap().shadows_redrawn);
    assert_eq!(passes(&mut gpu, &mut uploaded), 1);
    gpu.finish();
}

#[test]
fn more_lights_and_shadows_switched_on_are_rebuilt_and_said() {
    let mut gpu = Gpu::new();
    let mut base = scene();
    base.lights[1].shadows = false;
    let mut uploaded = gpu.renderer.upload(&base, &ShadingModel::ALL).unwrap();
    assert_eq!(uploaded.shadow_map_count(), 0);
    let mut more = base.clone();
    for i in 0..5 {
        more.lights.push(vkshade::Light::point(
            DVec3::new(i as f64 - 2.0, 2.0, 3.0),
            DVec3::splat(0.1),
            DVec3::splat(0.1),
        ));
    }
    more.lights[3].shadows = true;
    let report = gpu.renderer.update(&mut uploaded, &more).unwrap();
    assert!(report.feature_key_changed && report.lights_reallocated, "{report:?}");
    assert!(report.shadow_maps_reallocated && report.shadows_redrawn, "{report:?}");
    assert_eq!(uploaded.shadow_map_count(), 1);
    for model in ShadingModel::ALL {
        let updated = pixels(&mut gpu, &mut uploaded, &more, model);
        uploaded.invalidate_shadows();
        let expected = fresh(&mut gpu, &more, model);
        assert!(worst(&updated, &expected) <= 1e-6, "{model:?}: {}", worst(&updated, &expected));
    }
    // Back to no shadows: the maps go.
    let report = gpu.renderer.update(&mut uploaded, &base).unwrap();
    assert!(report.shadow_maps_reallocated && uploaded.shadow_map_count() == 0, "{report:?}");
    // Other objects are taken too (tests/reshape.rs), and said.
    let mut fewer = base.clone();
    fewer.objects.pop();
    assert!(gpu.renderer.update(&mut uploaded, &fewer).unwrap().objects_changed);
    // A bad value in an update is refused like one in an upload.
    let mut bad = base.clone();
    bad.lights[2].position.y = f64::NAN;
    assert!(gpu.renderer.update(&mut uploaded, &bad).is_err());
    gpu.finish();
}

/// A dense sphere lit by a point light (the test moves the light and turns the sphere).
const DENSE: &str = r#"[output]
width = 64
height = 48
[camera]
eye = [0.0, 0.5, 3.0]
[[light]]
type = "ambient"
color = [0.1, 0.1, 0.1]
[[light]]
type = "point"
position = [2.0, 2.0, 2.0]
diffuse = [0.8, 0.7, 0.6]
specular = [1.0, 1.0, 1.0]
[[object]]
shape = "sphere"
segments = 512
rings = 256
material = { diffuse = [0.7, 0.2, 0.2], specular = [0.5, 0.5, 0.5], shininess = 60.0 }
"#;

/// The two frames are the same to the bit (said as a count, not as two long arrays).
fn same(got: &[f32], expected: &[f32], model: ShadingModel) {
    let differ = got.iter().zip(expected).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
    assert!(got.len() == expected.len() && differ == 0, "{model:?}: {differ} values differ");
}

#[test]
fn a_dense_mesh_given_by_value_and_flat_arrays_are_read_in_place_and_render_as_copies_do() {
    let mut gpu = Gpu::new();
    let base = Scene::from_toml(DENSE, Path::new("dense.toml")).unwrap();
    let mut after = base.clone();
    after.lights[1].position = DVec3::new(-2.0, 1.0, 2.5);
    after.objects[0].transform.rotate = DVec3::new(0.0, 40.0, 20.0);
    // The same scenes with a hidden cube besides (hidden is the same as absent, above),
    // uploaded with every stream copied (`RenderOptions::meshes_in_place` off).
    let with_cube = |scene: &Scene| {
        let mut scene = scene.clone();
        let shape = vkshade::Shape::Cube { size: 0.5 };
        let mut cube = vkshade::Object::shape(shape, vkshade::Material::default());
        cube.visible = false;
        scene.objects.push(cube);
        scene
    };
    let (base_two, after_two) = (with_cube(&base), with_cube(&after));
    let meshes = vkshade::model::mesh::scene_meshes(&base).unwrap();
    let bytes = |m: &vkshade::model::mesh::Mesh| {
        (12 * m.positions.len() + 12 * m.normals.len() + 4 * m.indices.len()) as u64
    };
    let (all, indices) = (bytes(&meshes[0]), 4 * meshes[0].indices.len() as u64);
    let vertices = meshes[0].positions.len() as u64;
    assert!(indices > 1 << 20, "dense enough to be read in place");
    let options = *gpu.renderer.options();
    gpu.renderer.set_options(vkshade::RenderOptions { meshes_in_place: false, ..options });
    let mut copied = gpu.renderer.upload(&base_two, &ShadingModel::ALL).unwrap();
    gpu.renderer.set_options(options);
    assert_eq!((copied.host_bytes_in_place(), copied.flat_bytes_in_place()), (0, 0));
    // A CPU device (lavapipe) reads the three streams where the mesh holds them; a GPU with
    // memory of its own copies them. Borrowed, they are copied.
    let cpu = gpu.renderer.info().device_type == vkshade::ash::vk::PhysicalDeviceType::CPU;
    let smooth = [ShadingModel::Gouraud, ShadingModel::Phong];
    let mut borrowed = gpu.renderer.upload_meshes(&base, &meshes, &smooth).unwrap();
    let mut in_place = gpu.renderer.upload_meshes(&base, meshes.clone(), &smooth).unwrap();
    assert_eq!(borrowed.host_bytes_in_place(), 0, "borrowed meshes are copied");
    assert_eq!(in_place.host_bytes_in_place(), if cpu { all } else { 0 });
    assert_eq!(in_place.flat_bytes_in_place(), 0, "no flat buffers");
    // With flat shading's buffers, only the indices are one of the mesh's arrays as they are
    // (flat appends its copies to the positions and normals); flat's own triangles and
    // corners, made by the upload, are read where it made them.
    let mut with_flat = gpu.renderer.upload_meshes(&base, meshes, &ShadingModel::ALL).unwrap();
    assert_eq!(with_flat.host_bytes_in_place(), if cpu { indices } else { 0 });
    let flat_made = with_flat.flat_bytes_in_place();
    assert!(if cpu { flat_made >= indices + 24 * vertices } else { flat_made == 0 }, "{flat_made}");
    let check = |gpu: &mut Gpu, uploads: [&mut vkshade::GpuScene; 4], scenes: [&Scene; 2]| {
        let [copied, borrowed, in_place, with_flat] = uploads;
        let [two, one] = scenes;
        for evaluation in [FlatEvaluation::PerVertex, FlatEvaluation::PerFragment] {
            let expected = shaded(gpu, copied, two, ShadingModel::Flat, evaluation);
            assert!(expected.iter().any(|&v| v > 0.3), "flat: the sphere is lit");
            let got = shaded(gpu, with_flat, one, ShadingModel::Flat, evaluation);
            same(&got, &expected, ShadingModel::Flat);
        }
        for model in smooth {
            let expected = pixels(gpu, copied, two, model);
            assert!(expected.iter().any(|&v| v > 0.3), "{model:?}: the sphere is lit");
            for uploaded in [&mut *borrowed, &mut *in_place, &mut *with_flat] {
                same(&pixels(gpu, uploaded, one, model), &expected, model);
            }
        }
    };
    let uploads = [&mut copied, &mut borrowed, &mut in_place, &mut with_flat];
    check(&mut gpu, uploads, [&base_two, &base]);
    gpu.renderer.update(&mut copied, &after_two).unwrap();
    for uploaded in [&mut borrowed, &mut in_place, &mut with_flat] {
        gpu.renderer.update(uploaded, &after).unwrap();
    }
    let uploads = [&mut copied, &mut borrowed, &mut in_place, &mut with_flat];
    check(&mut gpu, uploads, [&after_two, &after]);
    // Dropped with a frame in flight: it waits for the frame before the arrays go.
    let settings = RenderSettings::new(&after, ColorFormat::Float32);
    let _pending = gpu.renderer.submit(&mut with_flat, &settings).unwrap();
    drop(with_flat);
    drop((copied, borrowed, in_place));
    gpu.finish();
}

#[test]
fn meshes_prepared_on_another_thread_upload_as_given_ones_do() {
    let mut gpu = Gpu::new();
    // The dense sphere beside a cube, and a second sphere whose triangles are two material
    // groups (each dense enough for clusters of its own): three meshes, four draws.
    let mut scene = Scene::from_toml(DENSE, Path::new("dense.toml")).unwrap();
    let mut two_groups = scene.objects[0].clone();
    two_groups.transform.translate = DVec3::new(0.9, -0.4, -1.0);
    two_groups.transform.rotate = DVec3::new(30.0, 0.0, 10.0);
    let cube = vkshade::Object::shape(vkshade::Shape::Cube { size: 0.4 }, Default::default());
    scene.objects.push(cube);
    scene.objects.push(two_groups);
    scene.objects[1].transform.translate = DVec3::new(-1.0, 0.3, 0.5);
    // A narrow spot on the grouped sphere's right side, which the light culling keeps for
    // that sphere alone (by its box: it misses the others').
    let (at, down) = (DVec3::new(1.414, 2.5, -0.165), DVec3::new(0.0, -1.0, 0.0));
    let mut spot = vkshade::Light::spot(at, down, 6.0, 2.0);
    (spot.diffuse, spot.specular) = (DVec3::ONE, DVec3::ONE);
    scene.lights.push(spot);
    let mut meshes = vkshade::model::mesh::scene_meshes(&scene).unwrap();
    let triangles = (meshes[2].indices.len() / 3) as u32;
    let (first, second) = (triangles / 3, triangles - triangles / 3);
    assert!(first >= 16 * 1024, "each group is clustered");
    let group = |first_triangle, triangle_count, diffuse| vkshade::model::mesh::FaceGroup {
        first_triangle,
        triangle_count,
        material: Some(vkshade::Material { diffuse, ..Default::default() }),
        maps: None,
    };
    meshes[2].groups = vec![
        group(0, first, DVec3::new(0.2, 0.3, 0.8)),
        group(first, second, DVec3::new(0.9, 0.8, 0.1)),
    ];
    let given = meshes.clone();
    let variants = &ShadingModel::ALL;
    let prepare = |meshes, variants: &'static [ShadingModel]| {
        std::thread::spawn(move || vkshade::PreparedMeshes::new(meshes, variants))
            .join()
            .unwrap()
            .unwrap()
    };
    let prepared = prepare(meshes, variants);
    assert_eq!(prepared.meshes().len(), 3);
    let mut by_value = gpu.renderer.upload_meshes(&scene, given.clone(), variants).unwrap();
    let mut ahead = gpu.renderer.upload_prepared(&scene, prepared, variants).unwrap();
    // Prepared for Phong alone and uploaded for every variant: flat's arrays are the
    // upload's to make.
    let smooth = prepare(given.clone(), &[ShadingModel::Phong]);
    let mut smooth_ahead = gpu.renderer.upload_prepared(&scene, smooth, variants).unwrap();
    let mut after = scene.clone();
    after.lights[1].position = DVec3::new(-2.0, 1.0, 2.5);
    after.objects[2].transform.rotate = DVec3::new(-20.0, 70.0, 0.0);
    for (moved, scene) in [&scene, &after].into_iter().enumerate() {
        for uploaded in [&mut by_value, &mut ahead, &mut smooth_ahead] {
            gpu.renderer.update(uploaded, scene).unwrap();
        }
        let flat = ShadingModel::Flat;
        for (model, evaluation) in [
            (flat, FlatEvaluation::PerVertex),
            (flat, FlatEvaluation::PerFragment),
            (ShadingModel::Gouraud, FlatEvaluation::Auto),
            (ShadingModel::Phong, FlatEvaluation::Auto),
        ] {
            let mut settings = RenderSettings::new(scene, ColorFormat::Float32);
            settings.shading.model = model;
            crate::common::set_options(&mut gpu.renderer, |o| o.flat_evaluation = evaluation);
            let mut frame = |uploaded: &mut vkshade::GpuScene| {
                let (image, stats) = gpu.renderer.render_with_stats(uploaded, &settings).unwrap();
                let Pixels::Float32(values) = image.pixels else { unreachable!() };
                (values, stats.triangles)
            };
            let (expected, drawn) = frame(&mut by_value);
            let (got, drawn_ahead) = frame(&mut ahead);
            same(&got, &expected, model);
            same(&frame(&mut smooth_ahead).0, &expected, model);
            // The clusters are the same: the same triangles are left out, and some are.
            let all = given.iter().map(|m| m.indices.len() as u64 / 3).sum::<u64>();
            assert_eq!(drawn_ahead, drawn, "{model:?}");
            assert!(drawn < all * 3 / 4, "{model:?}: {drawn} of {all} drawn");
            // Both groups' colours show (lit from the right: before the light moves).
            let blue = expected.chunks(4).any(|p| p[2] > 2.0 * p[0] && p[2] > 0.2);
            let yellow = expected.chunks(4).any(|p| p[1] > 3.0 * p[2] && p[0] > 0.3);
            assert!(moved > 0 || blue && yellow, "{model:?}: both groups are seen");
        }
    }
    // A bad mesh is refused when it is prepared, as its upload would refuse it.
    let mut bad = given.clone();
    bad[1].indices[4] = bad[1].positions.len() as u32;
    let refused = gpu.renderer.upload_meshes(&scene, bad.clone(), variants).unwrap_err();
    let refused_ahead = vkshade::PreparedMeshes::new(bad, variants).unwrap_err();
    assert_eq!(refused_ahead.to_string(), refused.to_string());
    assert!(refused.to_string().contains("object[1]"), "{refused}");
    // Meshes for another scene are refused at the upload.
    let prepared = vkshade::PreparedMeshes::new(given[..2].to_vec(), variants).unwrap();
    let error = gpu.renderer.upload_prepared(&scene, prepared, variants).unwrap_err();
    assert!(error.to_string().contains("2 meshes for 3 objects"), "{error}");
    drop((by_value, ahead, smooth_ahead));
    gpu.finish();
}

/// Uploads through staging (`RenderOptions::staged_uploads`, what a GPU whose memory the host
/// cannot write does): an upload of 25 distinct meshes (flat's buffers and the smooth
/// variants', five buffers a mesh), one of them larger than the staging buffer, waits once for
/// every 16 MiB staged, not once a buffer; an update that adds six small meshes once; and
/// every variant renders what the in-place upload renders, to the bit.
#[test]
fn staged_uploads_of_many_meshes_wait_once_and_render_what_in_place_ones_do() {
    let mut gpu = Gpu::new();
    let mut text = String::from(
        "[output]\nwidth = 48\nheight = 36\n[camera]\neye = [0.0, 0.0, 6.0]\n[[light]]\ntype = \"point\"\nposition = [2.0, 3.0, 4.0]\ndiffuse = [0.8, 0.8, 0.8]\nspecular = [0.5, 0.5, 0.5]\n",
    );
    for k in 0..30 {
        let (x, y) = ((k % 6) as f64 - 2.5, (k / 6) as f64 - 2.0);
        text.push_str(&format!(
            "[[object]]\nshape = \"sphere\"\nradius = 0.4\nsegments = {}\nrings = 6\ntranslate = [{x}, {y}, 0.0]\n",
            6 + k
        ));
    }
    // And a dense sphere, whose buffers outgrow the staging buffer: copied in pieces.
    text.push_str("[[object]]\nshape = \"sphere\"\nradius = 0.3\nsegments = 512\nrings = 256\ntranslate = [0.0, 0.0, 2.0]\n");
    let all = Scene::from_toml(&text, Path::new("many.toml")).unwrap();
    let mut first = all.clone();
    first.objects.drain(24..30);
    let options = *gpu.renderer.options();
    let cpu = gpu.renderer.info().device_type == vkshade::ash::vk::PhysicalDeviceType::CPU;
    let before = gpu.renderer.blocking_submissions();
    let mut in_place = gpu.renderer.upload(&first, &ShadingModel::ALL).unwrap();
    let in_place_waits = gpu.renderer.blocking_submissions() - before;
    // On a CPU device every buffer is written where it is: no copy to wait for.
    assert!(if cpu { in_place_waits == 0 } else { in_place_waits <= 1 }, "{in_place_waits}");
    gpu.renderer.set_options(vkshade::RenderOptions { staged_uploads: true, ..options });
    let before = gpu.renderer.blocking_submissions();
    let mut staged = gpu.renderer.upload(&first, &ShadingModel::ALL).unwrap();
    // One wait for every 16 MiB of staging (vulkan::staging::STAGING_BYTES).
    let expected = staged.mesh_bytes().div_ceil(16 << 20);
    assert!(expected >= 2, "the dense sphere outgrows one staging buffer");
    let waits = gpu.renderer.blocking_submissions() - before;
    assert_eq!(waits, expected, "{} bytes staged", staged.mesh_bytes());
    let before = gpu.renderer.blocking_submissions();
    gpu.renderer.update(&mut staged, &all).unwrap();
    assert_eq!(gpu.renderer.blocking_submissions() - before, 1, "one wait for the update");
    gpu.renderer.set_options(options);
    gpu.renderer.update(&mut in_place, &all).unwrap();
    for model in ShadingModel::ALL {
        let expected = pixels(&mut gpu, &mut in_place, &all, model);
        assert!(expected.iter().any(|&v| v > 0.3), "{model:?}: the spheres are lit");
        same(&pixels(&mut gpu, &mut staged, &all, model), &expected, model);
    }
}
