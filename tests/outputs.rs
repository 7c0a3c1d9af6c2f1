//! Depth and alpha as outputs. Depth is checked against an independent f64 evaluation (the
//! contract's camera ray through each pixel centre, intersected with the plane in f64); alpha
//! against the test oracle's coverage: 1 on every pixel whose centre and corners are covered,
//! 0 on every pixel clear of every triangle, nothing in between without MSAA; with MSAA the
//! coverage share. Without `transparent_background` alpha stays 1 and images are as before.
//! `output.alpha` picks the edges' colour: blended (the default), premultiplied or straight.

use std::path::Path;

use crate::common::reference::Reference;
use crate::common::Gpu;
use glam::{DMat3, DVec3};
use vkshade::model::mesh::scene_meshes;
use vkshade::{ColorFormat, Pixels, RenderSettings, Scene, ShadingModel};

const SCENE: &str = r#"[output]
width = 64
height = 48
background = [0.2, 0.3, 0.4]
transparent_background = true
[camera]
eye = [0.3, 1.6, 3.5]
target = [0.0, 0.0, 0.0]
near = 0.5
far = 20.0
[[light]]
type = "directional"
direction = [-0.3, -1.0, -0.5]
diffuse = [0.8, 0.8, 0.8]
[[object]]
shape = "plane"
size = 2.5
rotate = [20.0, 35.0, 0.0]
"#;

fn scene() -> Scene {
    Scene::from_toml(SCENE, Path::new("outputs.toml")).unwrap()
}

/// The view depth of the plane at pixel (i, j)'s centre in f64, if the centre's ray hits it
/// at least `margin` (in plane units) inside its edges.
fn plane_depth(scene: &Scene, i: u32, j: u32, margin: f64) -> Option<f64> {
    let c = &scene.camera;
    let (w, h) = (scene.output.width as f64, scene.output.height as f64);
    let forward = (c.target - c.eye).normalize();
    let right = forward.cross(c.up).normalize();
    let up = right.cross(forward);
    let tan = (c.fov_y.to_radians() / 2.0).tan();
    let (x, y) = (2.0 * (i as f64 + 0.5) / w - 1.0, 1.0 - 2.0 * (j as f64 + 0.5) / h);
    let dir = (forward + right * x * tan * w / h + up * y * tan).normalize();
    let t = &scene.objects[0].transform;
    let rotation = DMat3::from_rotation_z(t.rotate.z.to_radians())
        * DMat3::from_rotation_y(t.rotate.y.to_radians())
        * DMat3::from_rotation_x(t.rotate.x.to_radians());
    let normal = rotation * DVec3::Y;
    let along = dir.dot(normal);
    if along.abs() < 1e-12 {
        return None;
    }
    let s = (t.translate - c.eye).dot(normal) / along;
    let hit = c.eye + s * dir;
    let local = rotation.transpose() * (hit - t.translate);
    let half = 1.25 - margin;
    (s > 0.0 && local.x.abs() < half && local.z.abs() < half).then(|| (hit - c.eye).dot(forward))
}

#[test]
fn depth_matches_the_f64_plane_and_is_far_elsewhere() {
    let mut gpu = Gpu::new();
    let scene = scene();
    let mut uploaded = gpu.renderer.upload(&scene, &ShadingModel::ALL).unwrap();
    let counts = gpu.renderer.sample_counts(ColorFormat::Float32);
    // Depth is read back at one sample per pixel; with MSAA it is refused, with a reason.
    let mut msaa = RenderSettings::new(&scene, ColorFormat::Float32);
    (msaa.depth, msaa.samples) = (true, *counts.last().unwrap());
    if msaa.samples > 1 {
        let error = gpu.renderer.render(&mut uploaded, &msaa).unwrap_err();
        assert!(error.to_string().contains("single-sample"), "{error}");
    }
    for samples in [1] {
        for model in ShadingModel::ALL {
            let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
            (settings.depth, settings.samples, settings.shading.model) = (true, samples, model);
            let image = gpu.renderer.render(&mut uploaded, &settings).unwrap();
            let depth = image.depth.expect("depth was asked for");
            let (mut inside, mut outside) = (0, 0);
            for j in 0..48 {
                for i in 0..64 {
                    let got = depth[(j * 64 + i) as usize] as f64;
                    assert!(got.is_finite(), "finite everywhere");
                    if let Some(want) = plane_depth(&scene, i, j, 0.05) {
                        assert!(
                            ((got - want) / want).abs() < 1e-4,
                            "{samples} samples, {model:?}: ({i}, {j}): {got} vs {want}"
                        );
                        inside += 1;
                    } else if plane_depth(&scene, i, j, -0.05).is_none() {
                        assert_eq!(got as f32, scene.camera.far as f32, "({i}, {j}) is uncovered");
                        outside += 1;
                    }
                }
            }
            assert!(inside > 500 && outside > 300, "{inside} inside, {outside} outside");
        }
    }
    // Without asking, no depth is read back.
    let settings = RenderSettings::new(&scene, ColorFormat::Float32);
    assert!(gpu.renderer.render(&mut uploaded, &settings).unwrap().depth.is_none());
    // Into the caller's buffers (an engine's, no allocation): the depth `wait` gives, to the
    // bit, and the pixels; a frame without depth, or a buffer of another length, refused.
    let mut deep = RenderSettings::new(&scene, ColorFormat::Float32);
    deep.depth = true;
    let (image, _) = {
        let ticket = gpu.renderer.submit(&mut uploaded, &deep).unwrap();
        gpu.renderer.wait(ticket).unwrap()
    };
    let mut pixels = vec![0u8; 64 * 48 * 16];
    let mut depth = vec![0f32; 64 * 48];
    let ticket = gpu.renderer.submit(&mut uploaded, &deep).unwrap();
    gpu.renderer.wait_into_with_depth(ticket, &mut pixels, &mut depth).unwrap();
    let expected = image.depth.unwrap();
    assert!(depth.iter().zip(&expected).all(|(a, b)| a.to_bits() == b.to_bits()), "the depth");
    let Pixels::Float32(values) = &image.pixels else { unreachable!() };
    assert!(pixels.chunks_exact(4).zip(values).all(|(b, v)| b == v.to_ne_bytes()), "the pixels");
    let ticket = gpu.renderer.submit(&mut uploaded, &deep).unwrap();
    let error =
        gpu.renderer.wait_into_with_depth(ticket, &mut pixels, &mut depth[1..]).unwrap_err();
    assert!(error.to_string().contains("the depth buffer holds 3071 values"), "{error}");
    gpu.renderer.wait_into(ticket, &mut pixels).unwrap();
    let ticket = gpu.renderer.submit(&mut uploaded, &settings).unwrap();
    let error = gpu.renderer.wait_into_with_depth(ticket, &mut pixels, &mut depth).unwrap_err();
    assert!(error.to_string().contains("read back no depth"), "{error}");
    gpu.renderer.wait_into(ticket, &mut pixels).unwrap();
    gpu.finish();
}

#[test]
fn alpha_marks_exactly_the_covered_pixels() {
    let mut gpu = Gpu::new();
    let scene = scene();
    let meshes = scene_meshes(&scene).unwrap();
    let mut uploaded = gpu.renderer.upload_meshes(&scene, &meshes, &ShadingModel::ALL).unwrap();
    for model in ShadingModel::ALL {
        let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
        settings.shading.model = model;
        let image = gpu.renderer.render(&mut uploaded, &settings).unwrap();
        let Pixels::Float32(values) = &image.pixels else { unreachable!() };
        let oracle = Reference::new(&scene, &meshes, &settings);
        let (mut covered, mut clear) = (0, 0);
        for j in 0..48u32 {
            for i in 0..64u32 {
                let alpha = values[4 * (j * 64 + i) as usize + 3];
                assert!(alpha == 0.0 || alpha == 1.0, "({i}, {j}): alpha {alpha} without MSAA");
                let (centre, corners) = oracle.pixel(i, j);
                if centre.is_some() && corners.iter().all(Option::is_some) {
                    assert_eq!(alpha, 1.0, "({i}, {j}) is covered");
                    covered += 1;
                } else if oracle.clear_around_centre(i, j, 1.0 / 16.0) {
                    assert_eq!(alpha, 0.0, "({i}, {j}) is not covered");
                    clear += 1;
                }
            }
        }
        assert!(covered > 500 && clear > 300, "{covered} covered, {clear} clear");
        // The colour is the background where nothing covers, as before.
        assert_eq!(&values[0..3], &[0.2, 0.3, 0.4]);
    }
    // With MSAA, edge pixels get the covered share of their samples.
    let counts = gpu.renderer.sample_counts(ColorFormat::Float32);
    let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
    settings.samples = *counts.last().unwrap();
    if settings.samples > 1 {
        let image = gpu.renderer.render(&mut uploaded, &settings).unwrap();
        let Pixels::Float32(values) = &image.pixels else { unreachable!() };
        let partial = values.chunks_exact(4).filter(|p| p[3] > 0.0 && p[3] < 1.0).count();
        assert!(partial > 20, "{partial} edge pixels with partial coverage");
    }
    // Without transparent_background, alpha is 1 everywhere.
    let mut opaque = scene.clone();
    opaque.output.transparent_background = false;
    let settings = RenderSettings::new(&opaque, ColorFormat::Float32);
    let image = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    let Pixels::Float32(values) = &image.pixels else { unreachable!() };
    assert!(values.chunks_exact(4).all(|p| p[3] == 1.0));
    gpu.finish();
}

#[test]
fn the_reference_gives_the_same_alpha() {
    let scene = scene();
    let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
    settings.shading.model = ShadingModel::Phong;
    let options =
        vkshade::cpu::reference::ReferenceOptions { samples_per_axis: 2, exact_shapes: true };
    let truth = vkshade::cpu::reference::render(&scene, &settings, &options).unwrap();
    let Pixels::Float32(values) = &truth.pixels else { unreachable!() };
    let alphas: Vec<f32> = values.chunks_exact(4).map(|p| p[3]).collect();
    assert!(alphas.iter().all(|&a| [0.0, 0.25, 0.5, 0.75, 1.0].contains(&a)));
    assert!(alphas.contains(&0.0) && alphas.contains(&1.0) && alphas.contains(&0.5));
}

#[test]
fn the_command_line_writes_depth_as_the_exrs_z_channel() {
    let dir = crate::common::output_dir("outputs");
    let scene_path = dir.join("plane.toml");
    std::fs::write(&scene_path, SCENE).unwrap();
    let exr = dir.join("plane_depth.exr");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_vkshade"))
        .args([
            "render",
            scene_path.to_str().unwrap(),
            "-o",
            exr.to_str().unwrap(),
            "--depth",
            "--no-pipeline-cache",
        ])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let image = exr::prelude::read_all_flat_layers_from_file(&exr).unwrap();
    let layer = &image.layer_data[0];
    let names: Vec<String> = layer.channel_data.list.iter().map(|c| c.name.to_string()).collect();
    assert_eq!(names, ["A", "B", "G", "R", "Z"]);
    let z: Vec<f32> = layer.channel_data.list[4].sample_data.values_as_f32().collect();
    let scene = scene();
    let (i, j) = (32u32, 30u32);
    let want = plane_depth(&scene, i, j, 0.05).expect("the centre-bottom pixel is on the plane");
    assert!(((z[(j * 64 + i) as usize] as f64 - want) / want).abs() < 1e-4);
    assert_eq!(z[0], 20.0, "uncovered: camera.far");
    // A PNG cannot hold depth: a one-line error, no file.
    let png = dir.join("plane_depth.png");
    let _ = std::fs::remove_file(&png);
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_vkshade"))
        .args(["render", scene_path.to_str().unwrap(), "-o", png.to_str().unwrap(), "--depth"])
        .output()
        .unwrap();
    assert!(!run.status.success() && !png.exists());
    assert!(String::from_utf8_lossy(&run.stderr).contains("--depth: "));
}

/// `output.alpha` with a transparent background and 4x MSAA: premultiplied is the blended
/// image less the background's share, (1 - a) b, with uncovered pixels (0, 0, 0, 0); straight
/// times alpha is premultiplied; covered pixels are the same in all three; in floats to
/// rounding, in 8 bits to a step. The reference gives the same relations.
#[test]
fn premultiplied_and_straight_alpha_follow_from_the_blended_edges() {
    let mut gpu = Gpu::new();
    let base = scene();
    let bg = base.output.background.as_vec3().to_array();
    let mut uploaded = gpu.renderer.upload(&base, &[ShadingModel::Phong]).unwrap();
    for format in [ColorFormat::Float32, ColorFormat::Unorm8] {
        let mut images = Vec::new();
        for alpha in
            [vkshade::Alpha::Blended, vkshade::Alpha::Premultiplied, vkshade::Alpha::Straight]
        {
            let mut settings = RenderSettings::new(&base, format);
            (settings.shading.model, settings.samples, settings.alpha) =
                (ShadingModel::Phong, 4, alpha);
            let image = gpu.renderer.render(&mut uploaded, &settings).unwrap();
            images.push(match image.pixels {
                Pixels::Float32(values) => values,
                Pixels::Unorm8(bytes) => bytes.iter().map(|&b| b as f32 / 255.0).collect(),
            });
        }
        // A float is within rounding; an 8-bit value within a step (two roundings apart).
        let step = if format == ColorFormat::Float32 { 1e-5 } else { 1.01 / 255.0 };
        let (mut partial, mut lit_edges) = (0, 0);
        for ((blended, premultiplied), straight) in
            images[0].chunks_exact(4).zip(images[1].chunks_exact(4)).zip(images[2].chunks_exact(4))
        {
            let a = blended[3];
            assert!(premultiplied[3] == a && straight[3] == a, "one alpha in all three");
            if a == 1.0 {
                assert!(blended == premultiplied && blended == straight, "covered: the same");
                continue;
            }
            if a == 0.0 {
                assert_eq!(premultiplied, &[0.0; 4], "uncovered: (0, 0, 0, 0)");
                assert_eq!(straight, &[0.0; 4], "uncovered: (0, 0, 0, 0)");
                continue;
            }
            partial += 1;
            for c in 0..3 {
                let expected = blended[c] - (1.0 - a) * bg[c];
                assert!(
                    (premultiplied[c] - expected).abs() <= step,
                    "{format:?} premultiplied {premultiplied:?} from blended {blended:?}"
                );
                let back = straight[c] * a;
                assert!(
                    (back - premultiplied[c]).abs() <= step,
                    "{format:?} straight {straight:?} times {a} against {premultiplied:?}"
                );
            }
            lit_edges +=
                usize::from(premultiplied[0] > 0.05 && straight[0] > premultiplied[0] + 2.0 * step);
        }
        assert!(
            partial > 20 && lit_edges > 10,
            "{format:?}: {partial} edge pixels, {lit_edges} lit ones straight made brighter"
        );
    }
    drop(uploaded);
    gpu.finish();
    // The reference: the same relations, in f64 made f32.
    let options =
        vkshade::cpu::reference::ReferenceOptions { samples_per_axis: 2, exact_shapes: true };
    let truth = |alpha| {
        let mut settings = RenderSettings::new(&base, ColorFormat::Float32);
        (settings.shading.model, settings.alpha) = (ShadingModel::Phong, alpha);
        let image = vkshade::cpu::reference::render(&base, &settings, &options).unwrap();
        let Pixels::Float32(values) = image.pixels else { unreachable!() };
        values
    };
    let blended = truth(vkshade::Alpha::Blended);
    let premultiplied = truth(vkshade::Alpha::Premultiplied);
    let straight = truth(vkshade::Alpha::Straight);
    let mut partial = 0;
    for i in (0..blended.len()).step_by(4) {
        let a = blended[i + 3];
        partial += usize::from(a > 0.0 && a < 1.0);
        for c in 0..3 {
            let expected = blended[i + c] - (1.0 - a) * bg[c];
            assert!(
                (premultiplied[i + c] - expected).abs() < 1e-5,
                "reference premultiplied at {}",
                i / 4
            );
            assert!(
                (straight[i + c] * a - premultiplied[i + c]).abs() < 1e-5,
                "reference straight at {}",
                i / 4
            );
        }
    }
    assert!(partial > 20, "{partial} edge pixels in the reference");
}
