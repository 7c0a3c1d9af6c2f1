//! What a frame leaves out gives the same image to the bit: the specialized pipelines against
//! the uber pipeline, a flat-only upload, pixels read in place, no depth test for one convex
//! object, clusters that face away, the vertex-cache numbering and vectors normalised plainly
//! (the pipeline built ahead and Phong's terms from the vertex stage: `pipeline_choice`).

use crate::common::render::{masked_scene, scene, ALL_LIGHTS};
use crate::common::Gpu;
use vkshade::model::mesh::scene_meshes;
use vkshade::{
    ColorFormat, Interpolation, Pixels, RenderSettings, Scene, ShadingModel, SpecularModel,
};

#[test]
fn specialized_and_uber_pipelines_give_the_same_image() {
    // Feature combinations: each light kind alone and together, with and without attenuation,
    // specular, emission and shadows, one- and two-sided, both interpolations.
    let lights = [
        "[[light]]\ntype = \"directional\"\ndirection = [-0.5, -1, -0.3]\ndiffuse = [0.8, 0.8, 0.8]\nspecular = [1, 1, 1]\n",
        "[[light]]\ntype = \"point\"\nposition = [2, 2, 2]\ndiffuse = [0.7, 0.6, 0.5]\nspecular = [1, 1, 1]\nattenuation = [1, 0.1, 0.05]\n",
        "[[light]]\ntype = \"point\"\nposition = [-2, 1, 2]\ndiffuse = [0.4, 0.5, 0.7]\n",
        "[[light]]\ntype = \"spot\"\nposition = [0, 3, 0]\ndirection = [0, -1, 0]\ncutoff = 40\nexponent = 4\ndiffuse = [1, 1, 1]\nspecular = [0.5, 0.5, 0.5]\n",
        "[[light]]\ntype = \"ambient\"\ncolor = [0.1, 0.1, 0.1]\n",
        "[[light]]\ntype = \"directional\"\ndirection = [0.3, -1, -0.2]\ndiffuse = [0.5, 0.5, 0.5]\nspecular = [1, 1, 1]\nshadows = true\n",
        "[[light]]\ntype = \"spot\"\nposition = [1, 3, 1]\ndirection = [-0.3, -1, -0.3]\ncutoff = 35\nexponent = 2\ndiffuse = [0.6, 0.6, 0.6]\nshadows = true\n",
    ];
    let materials = [
        "material = { diffuse = [0.7, 0.3, 0.2], specular = [0.5, 0.5, 0.5], shininess = 30 }",
        "material = { diffuse = [0.2, 0.6, 0.3], specular = [0, 0, 0], emission = [0.1, 0, 0] }",
    ];
    let mut gpu = Gpu::new();
    let mut shared = Vec::new();
    for (mask, material) in [
        (0b00001, 0),
        (0b00010, 0),
        (0b00100, 1),
        (0b01000, 0),
        (0b10000, 1),
        (0b11111, 0),
        (0b01011, 1),
        (0b0100000, 0),
        (0b1000000, 1),
        (0b1111111, 0),
    ] {
        for shading in
            ["", "[shading]\ntwo_sided = true\ncull = \"none\"\ninterpolation = \"screen\"\n"]
        {
            let mut text = masked_scene(&lights, mask, shading, materials[material]);
            text.push_str("[[object]]\nshape = \"plane\"\nsize = 4\ntranslate = [0, -1, 0]\n");
            let scene = scene(&text);
            let mut uploaded = gpu.renderer.upload(&scene, &vkshade::ShadingModel::ALL).unwrap();
            for model in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
                let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
                settings.shading.model = model;
                let specialized = gpu.renderer.render(&mut uploaded, &settings).unwrap();
                assert!(gpu.renderer.explanation().unwrap().pipeline.features.is_some());
                crate::common::set_options(&mut gpu.renderer, |o| o.uber = true);
                let uber = gpu.renderer.render(&mut uploaded, &settings).unwrap();
                crate::common::set_options(&mut gpu.renderer, |o| o.uber = false);
                assert!(gpu.renderer.explanation().unwrap().pipeline.features.is_none());
                let (Pixels::Float32(a), Pixels::Float32(b)) = (&specialized.pixels, &uber.pixels)
                else {
                    panic!("float")
                };
                let worst = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
                assert!(worst <= 1e-5, "lights {mask:05b}, material {material}, {model:?}: specialized and uber differ by {worst}");
            }
            shared.push(uploaded.features);
        }
    }
    // Two scenes with the same key share one pipeline: re-rendering the first scene's key
    // from a fresh upload builds nothing (two objects, so depth-tested like the first).
    let count = gpu.renderer.pipeline_count();
    let scene = scene(&format!(
        "[output]\nwidth = 64\nheight = 48\n{}[[object]]\nshape = \"cube\"\n[[object]]\nshape = \"plane\"\n",
        lights[0]
    ));
    let mut uploaded = gpu.renderer.upload(&scene, &vkshade::ShadingModel::ALL).unwrap();
    let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
    settings.shading.model = ShadingModel::Flat;
    gpu.renderer.render(&mut uploaded, &settings).unwrap();
    assert_eq!(gpu.renderer.pipeline_count(), count);
    assert!(!gpu.renderer.explanation().unwrap().built_now);
    drop(uploaded);
    gpu.finish();
}

#[test]
fn a_flat_only_upload_computes_no_normals_and_gives_the_same_image() {
    // A cube's face normals split its 8 corners into 24 vertices; flat needs only the 8.
    let scene = scene(&format!(
        "{ALL_LIGHTS}[[object]]\nshape = \"cube\"\nsize = 0.8\ntranslate = [1.2, 0.0, 0.5]\n"
    ));
    let mut gpu = Gpu::new();
    let mut full = gpu.renderer.upload(&scene, &vkshade::ShadingModel::ALL).unwrap();
    let mut flat_only = gpu.renderer.upload(&scene, &[ShadingModel::Flat]).unwrap();
    assert!(full.has_normals && !flat_only.has_normals);
    // One vertex per position: normals no longer split vertices.
    assert!(
        flat_only.vertex_count < full.vertex_count,
        "{} vs {}",
        flat_only.vertex_count,
        full.vertex_count
    );
    assert_eq!(flat_only.triangle_count, full.triangle_count);
    let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
    settings.shading.model = ShadingModel::Flat;
    let a = gpu.renderer.render(&mut full, &settings).unwrap();
    let b = gpu.renderer.render(&mut flat_only, &settings).unwrap();
    assert!(a == b, "flat from a flat-only upload differs");
    settings.shading.model = ShadingModel::Gouraud;
    let e = gpu.renderer.render(&mut flat_only, &settings).unwrap_err().to_string();
    assert!(e.contains("needs vertex normals") && !e.contains('\n'), "{e}");
    // The converse: an upload for Gouraud alone makes none of flat's buffers (no provoking-
    // vertex copies), renders Gouraud as the full upload does, and refuses flat.
    let mut smooth_only = gpu.renderer.upload(&scene, &[ShadingModel::Gouraud]).unwrap();
    assert!(smooth_only.vertex_count < full.vertex_count);
    let c = gpu.renderer.render(&mut full, &settings).unwrap();
    let d = gpu.renderer.render(&mut smooth_only, &settings).unwrap();
    assert!(c == d, "Gouraud from a Gouraud-only upload differs");
    settings.shading.model = ShadingModel::Flat;
    let e = gpu.renderer.render(&mut smooth_only, &settings).unwrap_err().to_string();
    assert!(e.contains("without flat") && !e.contains('\n'), "{e}");
    drop((full, flat_only, smooth_only));
    gpu.finish();
}

#[test]
fn pixels_read_in_place_are_the_pixels_copied() {
    // The host reads the final image in place (a linear, host-visible target) or from a
    // buffer it was copied into: the same bytes for every variant, format and sample count,
    // through `render` and `wait_into`, with depth too. The odd width gives the linear
    // image a row pitch of its own to honour.
    let mut gpu = Gpu::new();
    let mut scene = scene(ALL_LIGHTS);
    scene.output.width = 97;
    let mut uploaded = gpu.renderer.upload(&scene, &vkshade::ShadingModel::ALL).unwrap();
    let base = RenderSettings::new(&scene, ColorFormat::Unorm8);
    crate::common::set_options(&mut gpu.renderer, |o| o.readback = vkshade::Readback::InPlace);
    if let Err(e) = gpu.renderer.reads_in_place(&base) {
        // A GPU need not render to linear images; lavapipe does, and Auto uses it there.
        eprintln!("skipped: {e}");
        drop(uploaded);
        gpu.finish();
        return;
    }
    crate::common::set_options(&mut gpu.renderer, |o| o.readback = vkshade::Readback::Auto);
    let cpu = gpu.renderer.info().device_type == vkshade::ash::vk::PhysicalDeviceType::CPU;
    assert_eq!(gpu.renderer.reads_in_place(&base).unwrap(), cpu);
    let mut cases = 0;
    for model in ShadingModel::ALL {
        for format in [ColorFormat::Unorm8, ColorFormat::Float32] {
            for (samples, depth) in [(1, false), (1, true), (4, false)] {
                let mut settings = base;
                (settings.shading.model, settings.format) = (model, format);
                (settings.samples, settings.depth) = (samples, depth);
                let mut images = Vec::new();
                for readback in [vkshade::Readback::Copy, vkshade::Readback::InPlace] {
                    crate::common::set_options(&mut gpu.renderer, |o| o.readback = readback);
                    assert_eq!(
                        gpu.renderer.reads_in_place(&settings).unwrap(),
                        readback == vkshade::Readback::InPlace
                    );
                    let image = gpu.renderer.render(&mut uploaded, &settings).unwrap();
                    let ticket = gpu.renderer.submit(&mut uploaded, &settings).unwrap();
                    let expected = pixel_bytes(&image.pixels);
                    let mut bytes = vec![0u8; expected.len()];
                    gpu.renderer.wait_into(ticket, &mut bytes).unwrap();
                    assert!(bytes == expected, "{model:?} {format:?} {readback:?}");
                    assert_eq!(image.depth.is_some(), depth);
                    images.push(image);
                }
                let same = images[0] == images[1];
                assert!(same, "{model:?} {format:?} {samples} samples, depth {depth}");
                cases += 1;
            }
        }
    }
    assert_eq!(cases, 18);
    // The comparison can fail: another light gives other bytes.
    let settings = base;
    crate::common::set_options(&mut gpu.renderer, |o| o.readback = vkshade::Readback::InPlace);
    let before = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    scene.lights[1].diffuse *= 0.5;
    gpu.renderer.update(&mut uploaded, &scene).unwrap();
    let after = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    assert!(before != after);
    drop(uploaded);
    gpu.finish();
}

/// The pixels as `wait_into` writes them: RGBA8, or RGBA f32 in the machine's byte order.
fn pixel_bytes(pixels: &Pixels) -> Vec<u8> {
    match pixels {
        Pixels::Unorm8(bytes) => bytes.clone(),
        Pixels::Float32(values) => values.iter().flat_map(|v| v.to_ne_bytes()).collect(),
    }
}

/// One convex shape alone, back faces culled: `DepthTest::Auto` draws it without a depth
/// buffer, and the image is the depth-tested one, byte for byte, from views all around it,
/// close enough for the near plane to cut it, and from inside; with every variant, MSAA,
/// mirrored and sheared transforms. A torus, two objects, `cull = "none"` and a depth
/// readback keep the test; and a torus marked convex against the truth does change the image,
/// so the comparison can fail.
#[test]
fn one_convex_object_needs_no_depth_test_and_gives_the_same_image() {
    let mut gpu = Gpu::new();
    // The lights and camera of ALL_LIGHTS, without its objects.
    let lights = &ALL_LIGHTS[..ALL_LIGHTS.find("[[object]]").unwrap()];
    let shapes = [
        "shape = \"sphere\"\nsegments = 24\nrings = 12",
        "shape = \"sphere\"\nsegments = 5\nrings = 3",
        "shape = \"cube\"\nsize = 1.4",
        "shape = \"cylinder\"\nradius = 0.6\nheight = 1.5\nsegments = 16\ncaps = true",
        "shape = \"cylinder\"\nradius = 0.6\nheight = 1.5\nsegments = 16\ncaps = false",
        "shape = \"plane\"\nsize = [2.0, 2.0]\nsubdivisions = 4",
    ];
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut random = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut compared = 0;
    for (index, shape) in shapes.iter().enumerate() {
        for view in 0..6 {
            // Distances from inside (0.3) through the near plane's reach to well outside.
            let distance = [0.3, 0.75, 1.05, 2.0, 3.5, 6.0][view];
            let direction =
                glam::DVec3::new(random(), random(), random()).normalize_or(glam::DVec3::Z);
            let eye = direction * distance;
            let transform = match view % 3 {
                0 => String::new(),
                1 => "scale = [1.3, -0.7, 1.0]\nrotate = [20.0, 35.0, -10.0]\n".to_string(),
                _ => format!(
                    "scale = [0.6, 1.4, 0.9]\nrotate = [{:.1}, {:.1}, 0.0]\n",
                    90.0 * random(),
                    90.0 * random()
                ),
            };
            let camera = format!(
                "eye = [{:.4}, {:.4}, {:.4}]\ntarget = [0.0, 0.0, 0.0]\nnear = 0.3",
                eye.x, eye.y, eye.z
            );
            let text = lights.replace("eye = [0.0, 1.5, 4.0]\ntarget = [0.0, 0.2, 0.0]", &camera)
                + &format!("[[object]]\n{shape}\n{transform}");
            let scene =
                match Scene::from_toml(&text, &crate::common::root().join("assets/test.toml")) {
                    Ok(scene) => scene,
                    Err(e) => panic!("{e}\n{text}"),
                };
            assert_eq!(scene.objects.len(), 1, "{text}");
            let mut uploaded = gpu.renderer.upload(&scene, &ShadingModel::ALL).unwrap();
            for model in ShadingModel::ALL {
                let samples = if (index + view) % 2 == 0 { 1 } else { 4 };
                let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
                (settings.shading.model, settings.samples) = (model, samples);
                crate::common::set_options(&mut gpu.renderer, |o| {
                    o.depth_test = vkshade::DepthTest::Always
                });
                let tested = gpu.renderer.render(&mut uploaded, &settings).unwrap();
                assert!(gpu.renderer.explanation().unwrap().pipeline.depth_test);
                crate::common::set_options(&mut gpu.renderer, |o| {
                    o.depth_test = vkshade::DepthTest::Auto
                });
                let untested = gpu.renderer.render(&mut uploaded, &settings).unwrap();
                assert!(!gpu.renderer.explanation().unwrap().pipeline.depth_test, "{shape}");
                assert!(tested == untested, "{shape}, eye {eye}, {model:?}, {samples} samples");
                compared += 1;
            }
        }
    }
    assert_eq!(compared, 6 * 6 * 3);
    // What keeps the depth test under Auto.
    let torus = "[[object]]\nshape = \"torus\"\nmajor_radius = 0.8\nminor_radius = 0.3\nsegments = 24\nrings = 12\n";
    let sphere = "[[object]]\nshape = \"sphere\"\nsegments = 24\nrings = 12\n";
    let two = format!(
        "{lights}{sphere}[[object]]\nshape = \"cube\"\nsize = 0.5\ntranslate = [0.8, 0.0, 0.0]\n"
    );
    let with_torus = format!("{lights}{torus}");
    for (what, text, change) in [
        ("a torus", with_torus.clone(), None),
        ("two objects", two.clone(), None),
        ("no culling", format!("{lights}[shading]\ncull = \"none\"\n{sphere}"), None),
        ("a depth readback", format!("{lights}{sphere}"), Some(())),
    ] {
        let scene = scene(&text);
        let mut uploaded = gpu.renderer.upload(&scene, &ShadingModel::ALL).unwrap();
        let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
        settings.depth = change.is_some();
        gpu.renderer.render(&mut uploaded, &settings).unwrap();
        assert!(gpu.renderer.explanation().unwrap().pipeline.depth_test, "{what}");
    }
    // The second object hidden: one convex object is left.
    let mut hidden = scene(&two);
    hidden.objects[1].visible = false;
    let mut uploaded = gpu.renderer.upload(&hidden, &ShadingModel::ALL).unwrap();
    let settings = RenderSettings::new(&hidden, ColorFormat::Float32);
    gpu.renderer.render(&mut uploaded, &settings).unwrap();
    assert!(!gpu.renderer.explanation().unwrap().pipeline.depth_test);
    // A torus claimed convex: drawn without the test, its far side shows through.
    let scene = scene(&with_torus);
    let mut meshes = scene_meshes(&scene).unwrap();
    let mut uploaded = gpu.renderer.upload_meshes(&scene, &meshes, &ShadingModel::ALL).unwrap();
    let settings = RenderSettings::new(&scene, ColorFormat::Float32);
    let right = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    meshes[0].convex = true;
    let mut lied = gpu.renderer.upload_meshes(&scene, &meshes, &ShadingModel::ALL).unwrap();
    let wrong = gpu.renderer.render(&mut lied, &settings).unwrap();
    assert!(!gpu.renderer.explanation().unwrap().pipeline.depth_test);
    assert!(right != wrong, "a torus without the depth test should show its far side");
    drop((uploaded, lied));
    gpu.finish();
}

/// Cluster back-face culling leaves out only what the rasteriser would cull: with it and
/// without, the same bytes, for a dense sphere alone (drawn without depth), beside a floor,
/// mirrored, from inside, near and far, for a dense torus (not convex, depth-tested), every
/// variant and MSAA; and it does leave out triangles (`FrameStats::triangles`), none with
/// `cull = "none"`.
#[test]
fn clusters_that_face_away_are_skipped_and_the_image_is_the_same() {
    let mut gpu = Gpu::new();
    // The triangles drawn counted here are the clusters' alone.
    crate::common::set_options(&mut gpu.renderer, |o| o.small_triangle_culling = false);
    let lights = &ALL_LIGHTS[..ALL_LIGHTS.find("[[object]]").unwrap()];
    let sphere = "[[object]]\nshape = \"sphere\"\nsegments = 256\nrings = 128\n";
    let torus = "[[object]]\nshape = \"torus\"\nmajor_radius = 0.8\nminor_radius = 0.3\nsegments = 256\nrings = 128\nrotate = [30.0, 0.0, 10.0]\n";
    let floor = "[[object]]\nshape = \"plane\"\nsize = 4\ntranslate = [0.0, -1.2, 0.0]\n";
    let mirrored = "[[object]]\nshape = \"sphere\"\nsegments = 256\nrings = 128\nscale = [1.0, -0.8, 1.2]\nrotate = [10.0, 40.0, 0.0]\n";
    let cases = [
        ("sphere", format!("{lights}{sphere}"), [0.0, 1.5, 4.0]),
        ("sphere near", format!("{lights}{sphere}"), [0.3, 0.6, 1.25]),
        ("sphere inside", format!("{lights}{sphere}"), [0.1, 0.2, 0.3]),
        ("sphere and floor", format!("{lights}{sphere}{floor}"), [2.0, 1.0, 3.0]),
        ("mirrored", format!("{lights}{mirrored}"), [-2.0, 0.5, 3.0]),
        ("torus", format!("{lights}{torus}"), [0.0, 1.5, 4.0]),
    ];
    for (what, text, eye) in cases {
        let camera = format!(
            "eye = [{}, {}, {}]\ntarget = [0.0, 0.0, 0.0]\nnear = 0.05",
            eye[0], eye[1], eye[2]
        );
        let text = text.replace("eye = [0.0, 1.5, 4.0]\ntarget = [0.0, 0.2, 0.0]", &camera);
        let scene = scene(&text);
        let mut uploaded = gpu.renderer.upload(&scene, &ShadingModel::ALL).unwrap();
        let total = uploaded.triangle_count;
        for (model, samples) in
            [(ShadingModel::Flat, 1), (ShadingModel::Gouraud, 4), (ShadingModel::Phong, 1)]
        {
            let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
            (settings.shading.model, settings.samples) = (model, samples);
            crate::common::set_options(&mut gpu.renderer, |o| o.cluster_culling = false);
            let (all, all_stats) =
                gpu.renderer.render_with_stats(&mut uploaded, &settings).unwrap();
            crate::common::set_options(&mut gpu.renderer, |o| o.cluster_culling = true);
            let (some, stats) = gpu.renderer.render_with_stats(&mut uploaded, &settings).unwrap();
            assert_eq!(all_stats.triangles, total, "{what}");
            assert!(
                stats.triangles < total * 9 / 10,
                "{what}: {} of {total} drawn",
                stats.triangles
            );
            assert!(all == some, "{what}, {model:?}: culling clusters changed the image");
        }
        let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
        settings.shading.cull = vkshade::CullMode::None;
        let (_, stats) = gpu.renderer.render_with_stats(&mut uploaded, &settings).unwrap();
        assert_eq!(stats.triangles, total, "{what}: nothing is left out without back-face culling");
    }
    gpu.finish();
}

/// Small-triangle culling (`gpu::small_triangles`) leaves out only triangles that cover no
/// pixel centre: with it and without, the same bytes (colour and depth) for dense meshes
/// whose triangles are a fraction of a pixel, in every variant: a sphere alone, from near (its
/// triangles crossing the near plane), beside a floor, mirrored, a dense torus (depth-tested),
/// with back faces drawn (`cull = "none"`), with MSAA (where it culls nothing); and it leaves out
/// most of the small triangles (`FrameStats::triangles`).
#[test]
fn small_triangles_that_cover_no_pixel_centre_are_left_out_and_the_image_is_the_same() {
    let mut gpu = Gpu::new();
    let lights = &ALL_LIGHTS[..ALL_LIGHTS.find("[[object]]").unwrap()];
    let lights = lights.replace("width = 96\nheight = 72", "width = 40\nheight = 30");
    let sphere = "[[object]]\nshape = \"sphere\"\nsegments = 512\nrings = 256\n";
    let torus = "[[object]]\nshape = \"torus\"\nmajor_radius = 0.8\nminor_radius = 0.3\nsegments = 512\nrings = 256\nrotate = [30.0, 0.0, 10.0]\n";
    let floor = "[[object]]\nshape = \"plane\"\nsize = 4\ntranslate = [0.0, -1.2, 0.0]\n";
    let mirrored = "[[object]]\nshape = \"sphere\"\nsegments = 512\nrings = 256\nscale = [1.0, -0.8, 1.2]\nrotate = [10.0, 40.0, 0.0]\n";
    let cases = [
        ("sphere", format!("{lights}{sphere}"), [0.0, 1.5, 4.0], true),
        ("sphere near", format!("{lights}{sphere}"), [0.3, 0.6, 1.05], false),
        ("sphere and floor", format!("{lights}{sphere}{floor}"), [2.0, 1.0, 3.0], true),
        ("mirrored", format!("{lights}{mirrored}"), [-2.0, 0.5, 3.0], true),
        ("torus", format!("{lights}{torus}"), [0.0, 1.5, 4.0], true),
    ];
    for (what, text, eye, mostly_small) in cases {
        let camera = format!(
            "eye = [{}, {}, {}]\ntarget = [0.0, 0.0, 0.0]\nnear = 0.05",
            eye[0], eye[1], eye[2]
        );
        let text = text.replace("eye = [0.0, 1.5, 4.0]\ntarget = [0.0, 0.2, 0.0]", &camera);
        let scene = scene(&text);
        assert_eq!(scene.output.width, 40, "{what}: the small image");
        let mut uploaded = gpu.renderer.upload(&scene, &ShadingModel::ALL).unwrap();
        for (model, samples, cull) in [
            (ShadingModel::Flat, 1, vkshade::CullMode::Back),
            (ShadingModel::Gouraud, 1, vkshade::CullMode::Back),
            (ShadingModel::Phong, 1, vkshade::CullMode::Back),
            (ShadingModel::Phong, 1, vkshade::CullMode::None),
            (ShadingModel::Gouraud, 4, vkshade::CullMode::Back),
        ] {
            let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
            (settings.shading.model, settings.samples) = (model, samples);
            (settings.shading.cull, settings.depth) = (cull, samples == 1);
            let at = format!("{what}, {model:?}, {samples} samples, {cull:?}");
            crate::common::set_options(&mut gpu.renderer, |o| o.small_triangle_culling = false);
            let (all, all_stats) =
                gpu.renderer.render_with_stats(&mut uploaded, &settings).unwrap();
            crate::common::set_options(&mut gpu.renderer, |o| o.small_triangle_culling = true);
            let (some, stats) = gpu.renderer.render_with_stats(&mut uploaded, &settings).unwrap();
            assert_eq!(all.depth.is_some(), samples == 1, "{at}: the depth read back");
            assert!(all == some, "{at}: culling small triangles changed the image or its depth");
            match (samples, mostly_small) {
                (1, true) => assert!(
                    stats.triangles * 4 < all_stats.triangles,
                    "{at}: {} of {} drawn",
                    stats.triangles,
                    all_stats.triangles
                ),
                (1, false) => assert!(stats.triangles <= all_stats.triangles, "{at}"),
                _ => assert_eq!(stats.triangles, all_stats.triangles, "{at}: nothing with MSAA"),
            }
        }
    }
    gpu.finish();
}

/// Renumbering the vertices for the vertex cache (`Mesh::order_for_cache`, done for every
/// scene's meshes) gives the same bytes as the mesh numbered as it was built, in every
/// variant; and on lavapipe, whose draw module looks vertices up at `index % 256`, a sphere of
/// 256 segments (a ring of 256 vertices puts each vertex beside its neighbour in the next ring
/// in the table) is shaded about once a triangle drawn, not twice.
#[test]
fn vertices_numbered_for_the_cache_are_shaded_once_and_the_image_is_the_same() {
    let mut gpu = Gpu::new();
    let lights = &ALL_LIGHTS[..ALL_LIGHTS.find("[[object]]").unwrap()];
    let text = format!(
        "{lights}[[object]]\nshape = \"sphere\"\nsegments = 256\nrings = 128\nrotate = [20.0, 30.0, 0.0]\n"
    );
    let scene = scene(&text);
    let ordered = scene_meshes(&scene).unwrap();
    // The mesh numbered ring by ring, as its topology is: what the renumbering starts from.
    let topology = vkshade::model::mesh::shape_topology(match &scene.objects[0].geometry {
        vkshade::model::Geometry::Shape(shape) => shape,
        _ => unreachable!(),
    });
    let as_built = vkshade::model::mesh::Mesh::from_corners(
        &topology,
        &topology.given_corner_normals().unwrap(),
    );
    assert_ne!(as_built.indices, ordered[0].indices, "the scene's mesh is renumbered");
    let lavapipe = gpu.renderer.info().name.contains("llvmpipe");
    for (model, samples) in
        [(ShadingModel::Flat, 1), (ShadingModel::Gouraud, 4), (ShadingModel::Phong, 1)]
    {
        let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
        (settings.shading.model, settings.samples) = (model, samples);
        // Every triangle drawn (none left out as small), for the count of invocations.
        crate::common::set_options(&mut gpu.renderer, |o| {
            (o.statistics, o.small_triangle_culling) = (true, false)
        });
        let mut images = Vec::new();
        let mut per_triangle = Vec::new();
        for meshes in [std::slice::from_ref(&as_built), &ordered[..]] {
            let mut uploaded = gpu.renderer.upload_meshes(&scene, meshes, &[model]).unwrap();
            let (image, stats) = gpu.renderer.render_with_stats(&mut uploaded, &settings).unwrap();
            images.push(image);
            if let Some(vertices) = stats.vertices {
                per_triangle.push(vertices as f64 / stats.triangles as f64);
            }
        }
        assert!(images[0] == images[1], "{model:?}: the numbering changed the image");
        // Flat shading's own layout gives each triangle a vertex of its own where it can.
        if lavapipe && model != ShadingModel::Flat {
            let [before, after] = per_triangle[..] else { panic!("lavapipe counts invocations") };
            assert!(before > 1.8, "{model:?}: {before:.2} vertices a triangle as built");
            assert!(after < 1.1, "{model:?}: {after:.2} vertices a triangle renumbered");
        }
    }
    gpu.finish();
}

/// A light or an eye apart from every surface has the vector to it normalised with the plain
/// formula alone (`RenderOptions::plain_normalisation`): the same bytes as the guarded
/// path, in every variant and both specular models; and nothing is taken as apart where a
/// light or the eye lies in an object's bounds, after an update moves a light into one, or
/// with MSAA (whose pixel centres may lie off the triangle).
#[test]
fn lights_and_an_eye_apart_from_the_surfaces_are_normalised_plainly_and_the_image_is_the_same() {
    use vkshade::gpu::features::PlainVectors;
    let mut gpu = Gpu::new();
    let floor = "[[object]]\nshape = \"plane\"\nsize = 4\ntranslate = [0.0, -1.0, 0.0]\n";
    let text = format!("{ALL_LIGHTS}{floor}");
    let mut scene = scene(&text);
    let mut uploaded = gpu.renderer.upload(&scene, &ShadingModel::ALL).unwrap();
    let used = |gpu: &mut Gpu, uploaded: &mut vkshade::GpuScene, settings: &RenderSettings| {
        let image = gpu.renderer.render(uploaded, settings).unwrap();
        (image, gpu.renderer.explanation().unwrap().pipeline.plain_vectors)
    };
    let interpolations = [Interpolation::Perspective, Interpolation::Screen];
    let variants = ShadingModel::ALL.into_iter().flat_map(|m| interpolations.map(|i| (m, i)));
    for (model, interpolation) in variants {
        for specular in [SpecularModel::Phong, SpecularModel::Blinn] {
            let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
            (settings.shading.model, settings.shading.specular) = (model, specular);
            settings.shading.interpolation = interpolation;
            let (plain, plain_vectors) = used(&mut gpu, &mut uploaded, &settings);
            assert_eq!(
                plain_vectors,
                PlainVectors { lights: true, eye: true, normals: true },
                "{model:?}"
            );
            crate::common::set_options(&mut gpu.renderer, |o| o.plain_normalisation = false);
            let (guarded, plain_vectors) = used(&mut gpu, &mut uploaded, &settings);
            crate::common::set_options(&mut gpu.renderer, |o| o.plain_normalisation = true);
            assert_eq!(plain_vectors, PlainVectors::default(), "{model:?}: turned off");
            assert!(
                plain == guarded,
                "{model:?}, {specular:?}, {interpolation:?}: the plain path changed the image"
            );
        }
    }
    let settings = RenderSettings::new(&scene, ColorFormat::Float32);
    // The eye inside the sphere's bounds (but outside the sphere: it still sees the floor).
    let mut inside = settings;
    inside.camera.eye = glam::DVec3::new(0.0, 1.2, 0.9);
    let expected = PlainVectors { lights: true, eye: false, normals: true };
    assert_eq!(used(&mut gpu, &mut uploaded, &inside).1, expected);
    // Interpolated in screen space, the normal's length follows the clip w: not with a near
    // plane at 1e-9, which lets it shrink out of range.
    let mut screen = settings;
    screen.shading.interpolation = Interpolation::Screen;
    assert!(used(&mut gpu, &mut uploaded, &screen).1.normals, "screen space, near 0.1");
    screen.camera.near = 1e-9;
    assert!(!used(&mut gpu, &mut uploaded, &screen).1.normals, "screen space, near 1e-9");
    // With MSAA, nothing.
    let mut msaa = settings;
    msaa.samples = 4;
    assert_eq!(used(&mut gpu, &mut uploaded, &msaa).1, PlainVectors::default());
    // The point light moved onto the floor by an update: the lights are no longer apart.
    let point = scene.lights.iter().position(|l| l.kind == vkshade::LightKind::Point).unwrap();
    scene.lights[point].position = glam::DVec3::new(1.0, -1.0, 0.5);
    gpu.renderer.update(&mut uploaded, &scene).unwrap();
    let (image, plain_vectors) = used(&mut gpu, &mut uploaded, &settings);
    assert_eq!(plain_vectors, PlainVectors { lights: false, eye: true, normals: true });
    if let Pixels::Float32(pixels) = &image.pixels {
        assert!(pixels.iter().all(|v| v.is_finite()), "a light on the floor stays finite");
    }
    // A scale that is not uniform can turn normals more than a right angle apart; a tiny
    // uniform one makes a transformed normal's squared length 1e14.
    for scale in [glam::DVec3::new(1.0, 0.3, 1.0), glam::DVec3::splat(1e-7)] {
        scene.objects[0].transform.scale = scale;
        gpu.renderer.update(&mut uploaded, &scene).unwrap();
        let plain_vectors = used(&mut gpu, &mut uploaded, &settings).1;
        assert_eq!(plain_vectors, PlainVectors { eye: true, ..PlainVectors::default() }, "{scale}");
    }
    // Corner normals more than a right angle apart: a three-segment torus.
    let torus =
        "[[object]]\nshape = \"torus\"\nsegments = 3\nrings = 3\ntranslate = [0.0, 0.3, 0.0]\n";
    let coarse = crate::common::render::scene(&format!(
        "{}{torus}",
        &ALL_LIGHTS[..ALL_LIGHTS.find("[[object]]").unwrap()]
    ));
    let mut uploaded = gpu.renderer.upload(&coarse, &ShadingModel::ALL).unwrap();
    let settings = RenderSettings::new(&coarse, ColorFormat::Float32);
    assert!(!used(&mut gpu, &mut uploaded, &settings).1.normals, "a coarse torus");
    gpu.finish();
}
