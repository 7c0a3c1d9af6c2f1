//! GPU images against the f64 reference, for every shading variant, both specular models,
//! every light kind, both interpolations, two-sided lighting, transforms, MSAA and OBJ meshes.

use crate::common::reference::{
    assert_matches, compare, standard_sample_positions, Interior, Reference,
};
use crate::common::render::{check, scene, ALL_LIGHTS, EVERY_VARIANT, TOLERANCE};
use crate::common::Gpu;
use vkshade::model::mesh::scene_meshes;
use vkshade::{
    ColorFormat, FlatEvaluation, Interpolation, Pixels, RenderSettings, ShadingModel, SpecularModel,
};

#[test]
fn every_variant_and_specular_model_with_every_light_kind() {
    check("all-lights", &scene(ALL_LIGHTS), &EVERY_VARIANT, Interior::SameObject, 2500);
}

#[test]
fn flat_evaluated_per_fragment_gives_the_per_vertex_image() {
    // Flat's colour per triangle, evaluated once in the provoking vertex or in every fragment
    // from the triangle's flat centroid and normal: both are the contract's flat colour, so
    // both match the reference, and each other to float rounding; also two-sided, under
    // shadows and with the uber pipeline.
    let mut gpu = Gpu::new();
    let two_sided = format!("{ALL_LIGHTS}\n[shading]\ntwo_sided = true\ncull = \"none\"\n");
    for (name, text) in [("all-lights", ALL_LIGHTS.to_string()), ("two-sided", two_sided)] {
        let scene = scene(&text);
        let meshes = scene_meshes(&scene).unwrap();
        let mut uploaded =
            gpu.renderer.upload_meshes(&scene, &meshes, &vkshade::ShadingModel::ALL).unwrap();
        for (specular, uber) in [(SpecularModel::Phong, false), (SpecularModel::Blinn, true)] {
            let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
            (settings.shading.model, settings.shading.specular) = (ShadingModel::Flat, specular);
            let mut images = Vec::new();
            for evaluation in [FlatEvaluation::PerVertex, FlatEvaluation::PerFragment] {
                crate::common::set_options(&mut gpu.renderer, |o| {
                    (o.uber, o.flat_evaluation) = (uber, evaluation)
                });
                let image = gpu.renderer.render(&mut uploaded, &settings).unwrap();
                let used = gpu.renderer.explanation().unwrap().pipeline.flat_per_fragment;
                assert_eq!(used, evaluation == FlatEvaluation::PerFragment);
                let reference = Reference::new(&scene, &meshes, &settings);
                assert_matches(
                    &format!("flat-{name}-{evaluation:?}-{specular:?}"),
                    &reference,
                    &image,
                    Interior::SameTriangle,
                    TOLERANCE,
                    2000,
                );
                images.push(image);
            }
            let (Pixels::Float32(a), Pixels::Float32(b)) = (&images[0].pixels, &images[1].pixels)
            else {
                panic!("float")
            };
            let worst = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
            assert!(
                worst <= 1e-5,
                "{name} {specular:?}: per vertex and per fragment differ by {worst}"
            );
        }
    }
    // Auto evaluates per vertex for a mesh much coarser than the pixels.
    crate::common::set_options(&mut gpu.renderer, |o| o.flat_evaluation = FlatEvaluation::Auto);
    let scene = scene(ALL_LIGHTS);
    let mut uploaded = gpu.renderer.upload(&scene, &vkshade::ShadingModel::ALL).unwrap();
    let mut settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
    settings.shading.model = ShadingModel::Flat;
    gpu.renderer.render(&mut uploaded, &settings).unwrap();
    assert!(!gpu.renderer.explanation().unwrap().pipeline.flat_per_fragment);
    drop(uploaded);
    gpu.finish();
}

#[test]
fn screen_space_interpolation_matches_a_screen_space_reference() {
    // A large plane of two triangles receding from the camera, lit close up: the case where
    // perspective correction matters most.
    let text = r#"
[output]
width = 96
height = 64
[camera]
eye = [0.0, 0.6, 3.0]
target = [0.0, 0.0, -2.0]
fov_y = 50
[shading]
interpolation = "screen"
[[light]]
type = "point"
position = [0.3, 0.5, 1.0]
diffuse = [1.0, 1.0, 1.0]
specular = [1.0, 1.0, 1.0]
attenuation = [0.2, 0.5, 0.5]
[[object]]
shape = "plane"
size = [4.0, 10.0]
translate = [0.0, 0.0, -2.0]
normals = "analytic"
material = { ambient = [0.0, 0.0, 0.0], diffuse = [0.6, 0.6, 0.6], specular = [0.4, 0.4, 0.4], shininess = 10 }
"#;
    let screen = scene(text);
    let variants = [
        (ShadingModel::Gouraud, SpecularModel::Phong),
        (ShadingModel::Phong, SpecularModel::Blinn),
    ];
    check("screen", &screen, &variants, Interior::SameObject, 2000);
    let perspective = scene(&text.replace("\"screen\"", "\"perspective\""));
    check("perspective", &perspective, &variants, Interior::SameObject, 2000);
    // The plane reaching behind the eye: the rasteriser clips it at the near plane, where
    // lavapipe's `noperspective` gives NaN. Screen-space interpolation must stay finite and
    // right (the comparison asserts every pixel finite).
    let clipped = scene(&text.replace(
        "size = [4.0, 10.0]\ntranslate = [0.0, 0.0, -2.0]",
        "size = [4.0, 14.0]\ntranslate = [0.0, 0.0, 0.0]",
    ));
    assert_ne!(clipped, screen);
    check("screen-clipped", &clipped, &variants, Interior::SameObject, 2000);

    // The two interpolations must visibly differ on this scene, or the test shows nothing.
    let mut gpu = Gpu::new();
    let mut uploaded = gpu.renderer.upload(&screen, &vkshade::ShadingModel::ALL).unwrap();
    let mut settings = RenderSettings::new(&screen, ColorFormat::Float32);
    settings.shading.model = ShadingModel::Phong;
    let a = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    settings.shading.interpolation = Interpolation::Perspective;
    let b = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    let (Pixels::Float32(a), Pixels::Float32(b)) = (&a.pixels, &b.pixels) else {
        panic!("float target")
    };
    let worst = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
    assert!(worst > 0.05, "screen and perspective interpolation differ by only {worst}");
    drop(uploaded);
    gpu.finish();
}

#[test]
fn two_sided_lighting_lights_back_faces_with_the_normal_flipped() {
    // An open cylinder seen from above: its inside is made of back faces.
    let text = r#"
[output]
width = 80
height = 80
[camera]
eye = [0.0, 3.0, 1.6]
target = [0.0, 0.0, 0.0]
fov_y = 45
[shading]
cull = "none"
two_sided = true
[[light]]
type = "point"
position = [0.6, 2.5, -0.3]
diffuse = [0.9, 0.9, 0.9]
specular = [0.8, 0.8, 0.8]
[[light]]
type = "ambient"
color = [0.05, 0.05, 0.05]
[[object]]
shape = "cylinder"
radius = 0.8
height = 1.2
segments = 20
caps = false
material = { diffuse = [0.3, 0.6, 0.9], specular = [0.5, 0.5, 0.5], shininess = 15 }
"#;
    let variants = [
        (ShadingModel::Flat, SpecularModel::Phong),
        (ShadingModel::Gouraud, SpecularModel::Blinn),
        (ShadingModel::Phong, SpecularModel::Phong),
    ];
    check("two-sided", &scene(text), &variants, Interior::SameObject, 700);
    check(
        "one-sided",
        &scene(&text.replace("two_sided = true", "two_sided = false")),
        &variants,
        Interior::SameObject,
        700,
    );
}

#[test]
fn transforms_move_normals_with_the_inverse_transpose_and_mirrors_keep_front_faces() {
    let text = r#"
[output]
width = 96
height = 72
[camera]
eye = [0.0, 2.0, 5.0]
fov_y = 40
[[light]]
type = "directional"
direction = [-0.5, -1.0, -0.7]
diffuse = [0.9, 0.9, 0.9]
specular = [0.6, 0.6, 0.6]
[[light]]
type = "ambient"
color = [0.1, 0.1, 0.1]
[[object]]
shape = "torus"
major_radius = 0.8
minor_radius = 0.3
segments = 24
rings = 12
translate = [-0.9, 0.0, 0.0]
rotate = [60.0, 20.0, 10.0]
scale = [1.0, 1.6, 0.7]
[[object]]
shape = "cube"
size = 1.0
normals = "flat"
translate = [1.2, 0.0, 0.0]
rotate = [25.0, 40.0, 0.0]
scale = [-1.0, 1.0, 1.0]
"#;
    let variants = [
        (ShadingModel::Gouraud, SpecularModel::Phong),
        (ShadingModel::Phong, SpecularModel::Phong),
        (ShadingModel::Flat, SpecularModel::Blinn),
    ];
    check("transforms", &scene(text), &variants, Interior::SameTriangle, 400);
}

#[test]
fn obj_roof_with_and_without_crease_splitting() {
    let text =
        std::fs::read_to_string(crate::common::root().join("assets/roof_creased.toml")).unwrap();
    let creased = scene(&text);
    let variants = [
        (ShadingModel::Gouraud, SpecularModel::Phong),
        (ShadingModel::Phong, SpecularModel::Blinn),
    ];
    check("roof-creased", &creased, &variants, Interior::SameTriangle, 500);
    let mut averaged = creased.clone();
    averaged.objects[0].crease_angle = 180.0;
    check("roof-averaged", &averaged, &variants, Interior::SameTriangle, 500);
}

#[test]
fn msaa_shades_at_the_pixel_centre_and_resolves_the_mean() {
    let scene = scene(ALL_LIGHTS);
    let mut gpu = Gpu::new();
    let counts = gpu.renderer.sample_counts(ColorFormat::Float32);
    let meshes = scene_meshes(&scene).unwrap();
    let mut uploaded =
        gpu.renderer.upload_meshes(&scene, &meshes, &vkshade::ShadingModel::ALL).unwrap();
    for &samples in counts.iter().filter(|&&n| n > 1) {
        let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
        settings.samples = samples;
        for model in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
            settings.shading.model = model;
            let image = gpu.renderer.render(&mut uploaded, &settings).unwrap();
            let reference = Reference::new(&scene, &meshes, &settings);
            let positions = standard_sample_positions(samples);
            // Every pixel, edges included. Interior pixels agree as without MSAA; a pixel on
            // an edge can differ by a whole sample where the GPU's fixed-point coverage and
            // the f64 test disagree about a sample within ~1/256 pixel of the edge, so edge
            // pixels are held to a mean, and almost all of them to the tight bound.
            let (mut edge, mut edge_off, mut edge_sum, mut blended) = (0usize, 0usize, 0.0, 0usize);
            let background = scene.output.background;
            for j in 0..image.height {
                for i in 0..image.width {
                    let p = image.pixel(i, j);
                    let got = glam::DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
                    let expected = reference.msaa_pixel(i, j, &positions);
                    let error = (got - expected).abs().max_element();
                    let (centre, corners) = reference.pixel(i, j);
                    let pure = centre.is_some_and(|c| {
                        corners.iter().all(|k| k.is_some_and(|k| k.triangle == c.triangle))
                    });
                    if pure {
                        assert!(
                            error <= TOLERANCE.max,
                            "{model:?} x{samples}: interior ({i}, {j}) off by {error}"
                        );
                        continue;
                    }
                    edge += 1;
                    edge_sum += error;
                    if error > TOLERANCE.max {
                        edge_off += 1;
                    }
                    let on_background = centre.is_none() || corners.iter().any(Option::is_none);
                    if on_background
                        && (got - background).abs().max_element() > 1e-3
                        && (expected - got).abs().max_element() < 1e-3
                        && centre.is_some_and(|c| (c.color - got).abs().max_element() > 1e-3)
                    {
                        blended += 1;
                    }
                }
            }
            let mean = edge_sum / edge as f64;
            eprintln!("msaa x{samples} {model:?}: {edge} edge pixels, mean error {mean:.2e}, {edge_off} beyond {:.0e}, {blended} blended", TOLERANCE.max);
            assert!(mean < 5e-4, "{model:?} x{samples}: edge pixels off by {mean} on average");
            assert!(
                (edge_off as f64) < 0.01 * edge as f64,
                "{model:?} x{samples}: {edge_off} of {edge} edge pixels off"
            );
            assert!(blended > 10, "{model:?} x{samples}: only {blended} silhouette pixels blended");
        }
    }
    drop(uploaded);
    gpu.finish();
}

#[test]
fn the_8_bit_target_rounds_the_float_image() {
    let scene = scene(ALL_LIGHTS);
    let mut gpu = Gpu::new();
    let mut uploaded = gpu.renderer.upload(&scene, &vkshade::ShadingModel::ALL).unwrap();
    for model in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
        let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
        settings.shading.model = model;
        let float = gpu.renderer.render(&mut uploaded, &settings).unwrap();
        settings.format = ColorFormat::Unorm8;
        let unorm = gpu.renderer.render(&mut uploaded, &settings).unwrap();
        let (Pixels::Float32(f), Pixels::Unorm8(u)) = (&float.pixels, &unorm.pixels) else {
            panic!("formats")
        };
        let worst = f
            .iter()
            .zip(u)
            .map(|(&f, &u)| (vkshade::cpu::image_file::to_unorm8(f) as i32 - u as i32).abs())
            .max()
            .unwrap();
        assert!(worst <= 1, "{model:?}: 8-bit target differs from round(255 clamp(I)) by {worst}");
    }
    drop(uploaded);
    gpu.finish();
}

#[test]
fn rendering_again_gives_the_same_bits_and_the_comparison_can_fail() {
    let scene = scene(ALL_LIGHTS);
    let mut gpu = Gpu::new();
    let meshes = scene_meshes(&scene).unwrap();
    let mut uploaded =
        gpu.renderer.upload_meshes(&scene, &meshes, &vkshade::ShadingModel::ALL).unwrap();
    let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
    settings.shading.model = ShadingModel::Gouraud;
    let first = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    settings.width = 64;
    let _other_size = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    settings.width = 96;
    let again = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    assert_eq!(first, again, "two renders of the same scene differ");
    // The Gouraud image measured against the Phong reference must fail: the check can see
    // the difference between variants.
    let mut phong = settings;
    phong.shading.model = ShadingModel::Phong;
    let reference = Reference::new(&scene, &meshes, &phong);
    let c = compare(&reference, &first, Interior::SameObject);
    assert!(c.max > 10.0 * TOLERANCE.max, "Gouraud passed as Phong: worst error {}", c.max);
    drop(uploaded);
    gpu.finish();
}

#[test]
fn settings_beyond_the_device_are_refused() {
    let scene = scene(ALL_LIGHTS);
    let gpu = Gpu::new();
    let mut settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
    let (max_width, _) = gpu.renderer.max_size();
    settings.width = max_width + 1;
    let e = gpu.renderer.check(&settings).unwrap_err().to_string();
    assert!(e.starts_with("width: ") && e.contains(&max_width.to_string()), "{e}");
    settings.width = 64;
    let counts = gpu.renderer.sample_counts(ColorFormat::Unorm8);
    assert!(counts.contains(&1));
    if let Some(missing) = [2, 4, 8].into_iter().find(|n| !counts.contains(n)) {
        settings.samples = missing;
        let e = gpu.renderer.check(&settings).unwrap_err().to_string();
        let listed: Vec<String> = counts.iter().map(u32::to_string).collect();
        assert!(e.starts_with("samples: ") && e.contains(&listed.join(", ")), "{e}");
    }
    gpu.finish();
}

#[test]
fn lights_beyond_one_uniform_block_are_read_from_the_storage_buffer() {
    // Specialized pipelines read their lights from a uniform block when they fit in one
    // (maxUniformBufferRange), else from the storage buffer; both must give the uber image.
    let mut gpu = Gpu::new();
    let fit = gpu.renderer.info().limits.max_uniform_buffer_range as usize / 80;
    for count in [3, fit + 1] {
        let mut text =
            String::from("[output]\nwidth = 24\nheight = 24\n[camera]\neye = [0, 0, 3]\n");
        for i in 0..count {
            let a = i as f64 * 2.399;
            text.push_str(&format!(
                "[[light]]\ntype = \"point\"\nposition = [{:.3}, {:.3}, 2]\ndiffuse = [{d}, {d}, {d}]\nspecular = [{d}, {d}, {d}]\n",
                2.0 * a.cos(),
                2.0 * a.sin(),
                d = 1.5 / count as f64
            ));
        }
        text.push_str("[[object]]\nshape = \"sphere\"\nsegments = 12\nrings = 6\n");
        let scene = scene(&text);
        let mut uploaded = gpu.renderer.upload(&scene, &vkshade::ShadingModel::ALL).unwrap();
        let settings = RenderSettings::new(&scene, ColorFormat::Float32);
        let specialized = gpu.renderer.render(&mut uploaded, &settings).unwrap();
        crate::common::set_options(&mut gpu.renderer, |o| o.uber = true);
        let uber = gpu.renderer.render(&mut uploaded, &settings).unwrap();
        crate::common::set_options(&mut gpu.renderer, |o| o.uber = false);
        let (Pixels::Float32(a), Pixels::Float32(b)) = (&specialized.pixels, &uber.pixels) else {
            panic!("float")
        };
        let worst = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
        assert!(worst <= 1e-5, "{count} lights: specialized and uber differ by {worst}");
        // Lit at all: the sphere's centre is brighter than the background.
        assert!(specialized.pixel(12, 12)[0] > 0.1, "{count} lights");
    }
    gpu.finish();
}
