//! What a frame leaves out gives the same image to the bit: the specialized pipelines against
//! the uber pipeline, a flat-only upload, pixels read in place, no depth test for one convex
//! object, clusters that face away, the vertex-cache numbering, vectors normalised plainly,
//! the pipeline built ahead, and Phong's terms from the vertex stage.

use crate::common::render::{scene, ALL_LIGHTS};
use crate::common::Gpu;
use vkshade::model::mesh::scene_meshes;
use vkshade::{
    ColorFormat, Interpolation, Pixels, RenderSettings, Scene, ShadingModel, SpecularModel,
    TermSource,
};

/// The text of a 64 x 48 scene: the `lights` that `mask` picks (bit i, light i), the `shading`
/// section, and a 16 x 8 sphere of `material`; the caller adds what else it needs.
fn masked_scene(lights: &[&str], mask: u32, shading: &str, material: &str) -> String {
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
                settings.uber = true;
                let uber = gpu.renderer.render(&mut uploaded, &settings).unwrap();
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
    let mut base = RenderSettings::new(&scene, ColorFormat::Unorm8);
    base.readback = vkshade::Readback::InPlace;
    if let Err(e) = gpu.renderer.reads_in_place(&base) {
        // A GPU need not render to linear images; lavapipe does, and Auto uses it there.
        eprintln!("skipped: {e}");
        drop(uploaded);
        gpu.finish();
        return;
    }
    base.readback = vkshade::Readback::Auto;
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
                    settings.readback = readback;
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
    let mut settings = base;
    settings.readback = vkshade::Readback::InPlace;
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
                settings.depth_test = vkshade::DepthTest::Always;
                let tested = gpu.renderer.render(&mut uploaded, &settings).unwrap();
                assert!(gpu.renderer.explanation().unwrap().pipeline.depth_test);
                settings.depth_test = vkshade::DepthTest::Auto;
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
            settings.cluster_culling = false;
            let (all, all_stats) =
                gpu.renderer.render_with_stats(&mut uploaded, &settings).unwrap();
            settings.cluster_culling = true;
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
        (settings.shading.model, settings.samples, settings.statistics) = (model, samples, true);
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
/// formula alone (`RenderSettings::plain_normalisation`): the same bytes as the guarded
/// path, in every variant and both specular models; and nothing is taken as apart where a
/// light or the eye lies in an object's bounds, after an update moves a light into one, or
/// with MSAA (whose pixel centres may lie off the triangle).
#[test]
fn lights_and_an_eye_apart_from_the_surfaces_are_normalised_plainly_and_the_image_is_the_same() {
    use vkshade::gpu::features::Apart;
    let mut gpu = Gpu::new();
    let floor = "[[object]]\nshape = \"plane\"\nsize = 4\ntranslate = [0.0, -1.0, 0.0]\n";
    let text = format!("{ALL_LIGHTS}{floor}");
    let mut scene = scene(&text);
    let mut uploaded = gpu.renderer.upload(&scene, &ShadingModel::ALL).unwrap();
    let used = |gpu: &mut Gpu, uploaded: &mut vkshade::GpuScene, settings: &RenderSettings| {
        let image = gpu.renderer.render(uploaded, settings).unwrap();
        (image, gpu.renderer.explanation().unwrap().pipeline.apart)
    };
    let interpolations = [Interpolation::Perspective, Interpolation::Screen];
    let variants = ShadingModel::ALL.into_iter().flat_map(|m| interpolations.map(|i| (m, i)));
    for (model, interpolation) in variants {
        for specular in [SpecularModel::Phong, SpecularModel::Blinn] {
            let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
            (settings.shading.model, settings.shading.specular) = (model, specular);
            settings.shading.interpolation = interpolation;
            let (plain, apart) = used(&mut gpu, &mut uploaded, &settings);
            assert_eq!(apart, Apart { lights: true, eye: true, normals: true }, "{model:?}");
            settings.plain_normalisation = false;
            let (guarded, apart) = used(&mut gpu, &mut uploaded, &settings);
            assert_eq!(apart, Apart::default(), "{model:?}: turned off");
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
    let expected = Apart { lights: true, eye: false, normals: true };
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
    assert_eq!(used(&mut gpu, &mut uploaded, &msaa).1, Apart::default());
    // The point light moved onto the floor by an update: the lights are no longer apart.
    let point = scene.lights.iter().position(|l| l.kind == vkshade::LightKind::Point).unwrap();
    scene.lights[point].position = glam::DVec3::new(1.0, -1.0, 0.5);
    gpu.renderer.update(&mut uploaded, &scene).unwrap();
    let (image, apart) = used(&mut gpu, &mut uploaded, &settings);
    assert_eq!(apart, Apart { lights: false, eye: true, normals: true });
    if let Pixels::Float32(pixels) = &image.pixels {
        assert!(pixels.iter().all(|v| v.is_finite()), "a light on the floor stays finite");
    }
    // A scale that is not uniform can turn normals more than a right angle apart; a tiny
    // uniform one makes a transformed normal's squared length 1e14.
    for scale in [glam::DVec3::new(1.0, 0.3, 1.0), glam::DVec3::splat(1e-7)] {
        scene.objects[0].transform.scale = scale;
        gpu.renderer.update(&mut uploaded, &scene).unwrap();
        let apart = used(&mut gpu, &mut uploaded, &settings).1;
        assert_eq!(apart, Apart { eye: true, ..Apart::default() }, "{scale}");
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

/// `Renderer::prepare_ahead` guesses, from the scene alone, the pipeline its upload will need
/// (so that `render` compiles it while the meshes are built): for the shipped shape scenes, in
/// every shading model (flat evaluated per vertex or, at a size with fewer pixels than twice
/// the triangles, per fragment), the guess is the pipeline the render then uses, and the
/// explanation still says it was built for this render; Phong on both sides of its terms'
/// rule. Flat for a mesh file: no guess, unless told the file's triangles.
#[test]
fn a_pipeline_built_ahead_from_the_scene_alone_is_the_one_its_render_uses() {
    let root = crate::common::root();
    let mut gpu = Gpu::new();
    let cpu = gpu.renderer.info().device_type == vkshade::ash::vk::PhysicalDeviceType::CPU;
    let (mut per_fragment, mut terms) = (0, 0);
    for name in ["sphere_phong", "sphere_flat", "shapes", "orbit", "shadows"] {
        let scene = Scene::load(root.join("assets").join(format!("{name}.toml"))).unwrap();
        let triangles = vkshade::model::mesh::scene_meshes(&scene)
            .unwrap()
            .iter()
            .map(|m| m.triangle_count() as u64)
            .sum::<u64>();
        // Phong's rule: the slots its terms read and the tier that declares them.
        let features = vkshade::gpu::features::SceneFeatures::of(&scene);
        let read = vkshade::gpu::features::term_slots(&features);
        let tier = [8, 16, 28].into_iter().find(|&tier| read <= tier).unwrap_or(28);
        let least = (vkshade::TERMS_PIXELS_PER_TRIANGLE * triangles * tier).div_ceil(read);
        for (model, size) in [
            (ShadingModel::Phong, None),
            (ShadingModel::Gouraud, None),
            (ShadingModel::Flat, None),
            // Within 2 and 16 pixels of the rules' two sides (flat's evaluation, Phong's terms).
            (ShadingModel::Flat, Some((triangles - 1, 2))),
            (ShadingModel::Flat, Some((triangles, 2))),
            (ShadingModel::Phong, Some((triangles, 2))),
            (ShadingModel::Phong, Some((least.div_ceil(16) - 1, 16))),
            (ShadingModel::Phong, Some((least.div_ceil(16), 16))),
        ] {
            gpu.renderer.forget_pipelines();
            let mut settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
            settings.shading.model = model;
            if let Some((width, height)) = size {
                (settings.width, settings.height) = (width as u32, height);
            }
            let ahead = gpu.renderer.prepare_ahead(&scene, &settings).unwrap();
            assert_eq!(gpu.renderer.pipeline_count(), 1, "{name}: built ahead");
            let mut uploaded = gpu.renderer.upload(&scene, &[model]).unwrap();
            gpu.renderer.render(&mut uploaded, &settings).unwrap();
            let explanation = gpu.renderer.explanation().unwrap();
            assert_eq!(ahead, Some(explanation.pipeline), "{name} {model:?}: the guess");
            assert!(explanation.built_now, "{name} {model:?}: built for this render, ahead");
            per_fragment += explanation.pipeline.flat_per_fragment as u32;
            if model == ShadingModel::Phong && size.is_some_and(|(w, h)| w * u64::from(h) < least) {
                assert_eq!(explanation.pipeline.term_slots, 0, "{name} {size:?}: too few pixels");
            }
            terms += (explanation.pipeline.term_slots > 0) as u32;
        }
    }
    // Each scene's flat at its smaller size is evaluated per fragment (on a CPU device), and
    // Phong takes its terms from the vertex stage at the larger sizes of the scenes without
    // shadows.
    assert_eq!(per_fragment, if cpu { 5 } else { 0 });
    assert!(if cpu { terms >= 4 } else { terms == 0 }, "{terms} renders with the terms by vertex");
    let scene = Scene::load(root.join("assets/roof_smooth.toml")).unwrap();
    let mut settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
    settings.shading.model = ShadingModel::Flat;
    let guess = gpu.renderer.prepare_ahead(&scene, &settings).unwrap();
    assert_eq!(guess, None, "flat for a mesh file: its triangles are not known");
    // Told the triangles, as the memory estimate counts them from the file, the guess holds
    // for a mesh file too: flat, and Phong (whose terms depend on them).
    for model in [ShadingModel::Flat, ShadingModel::Phong] {
        gpu.renderer.forget_pipelines();
        settings.shading.model = model;
        let counted = vkshade::model::budget::MemoryEstimate::of(&scene, &settings, &[model])
            .unwrap()
            .triangles;
        let ahead = gpu.renderer.prepare_ahead_counted(&scene, &settings, Some(counted)).unwrap();
        let mut uploaded = gpu.renderer.upload(&scene, &[model]).unwrap();
        assert_eq!(counted, uploaded.triangle_count, "the file's triangles");
        gpu.renderer.render(&mut uploaded, &settings).unwrap();
        let used = gpu.renderer.explanation().unwrap().pipeline;
        let ahead = ahead.unwrap();
        assert_eq!(ahead.flat_per_fragment, used.flat_per_fragment, "{model:?}");
        assert_eq!(ahead.term_slots, used.term_slots, "{model:?}");
        // All the rest, but for Phong the normals: the roof's crease has smooth normals more
        // than a right angle apart, which the scene alone does not tell (the guess takes every
        // vector apart).
        let apart = vkshade::gpu::features::Apart { normals: used.apart.normals, ..ahead.apart };
        assert_eq!(vkshade::gpu::pipelines::PipelineKey { apart, ..ahead }, used, "{model:?}");
    }
    gpu.finish();
}

/// Renders `scene` in Phong with the terms read from the uniforms and from the vertex stage;
/// asserts the two float images are the same to the bit and returns the vertex stage's slots
/// (0 where the pipeline could not take them so).
fn terms_both_ways(gpu: &mut Gpu, scene: &Scene, specular: SpecularModel, samples: u32) -> u32 {
    let mut uploaded = gpu.renderer.upload(scene, &[ShadingModel::Phong]).unwrap();
    let mut settings = RenderSettings::new(scene, ColorFormat::Float32);
    (settings.shading.model, settings.shading.specular, settings.samples) =
        (ShadingModel::Phong, specular, samples);
    settings.term_source = TermSource::Uniforms;
    let uniforms = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    assert_eq!(gpu.renderer.explanation().unwrap().pipeline.term_slots, 0);
    settings.term_source = TermSource::Vertex;
    let vertex = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    let slots = gpu.renderer.explanation().unwrap().pipeline.term_slots;
    let (Pixels::Float32(a), Pixels::Float32(b)) = (&uniforms.pixels, &vertex.pixels) else {
        panic!("float")
    };
    let differ = a.iter().zip(b).filter(|(x, y)| x.to_bits() != y.to_bits()).count();
    assert_eq!(differ, 0, "{specular:?}, {samples} samples, {slots} slots: {differ} values differ");
    // Not an empty picture: the lights reach the objects.
    assert!(a.iter().any(|&v| v > 0.3), "nothing lit");
    slots
}

#[test]
fn phong_terms_from_the_vertex_stage_are_the_uniforms_own_bits() {
    // Every kind of light alone and together, with and without attenuation, specular on some
    // kinds only, emission, a second object (its own material, and its own light list where a
    // spot misses it), two-sided and screen-space, MSAA; both specular models. The slots are
    // those `features::term_slots` counts, in the smallest tier that holds them.
    let lights = [
        "[[light]]\ntype = \"directional\"\ndirection = [-0.5, -1, -0.3]\ndiffuse = [0.8, 0.8, 0.8]\nspecular = [1, 1, 1]\n",
        "[[light]]\ntype = \"point\"\nposition = [2, 2, 2]\ndiffuse = [0.7, 0.6, 0.5]\nspecular = [1, 1, 1]\nattenuation = [1, 0.1, 0.05]\n",
        "[[light]]\ntype = \"point\"\nposition = [-2, 1, 2]\ndiffuse = [0.4, 0.5, 0.7]\nspecular = [0, 0, 0]\n",
        "[[light]]\ntype = \"spot\"\nposition = [0, 3, 0]\ndirection = [0, -1, 0]\ncutoff = 40\nexponent = 4\ndiffuse = [1, 1, 1]\nspecular = [0.5, 0.5, 0.5]\n",
        "[[light]]\ntype = \"spot\"\nposition = [3, 0.5, 0]\ndirection = [-1, 0, 0]\ncutoff = 20\nexponent = 1\ndiffuse = [0.9, 0.2, 0.2]\nspecular = [0, 0, 0]\nattenuation = [0.5, 0.2, 0]\n",
        "[[light]]\ntype = \"directional\"\ndirection = [0.3, -1, 0.5]\ndiffuse = [0.2, 0.3, 0.2]\nspecular = [0, 0, 0]\n",
        "[[light]]\ntype = \"ambient\"\ncolor = [0.1, 0.1, 0.1]\n",
    ];
    let materials = [
        "material = { diffuse = [0.7, 0.3, 0.2], specular = [0.5, 0.5, 0.5], shininess = 30 }",
        "material = { ambient = [0.3, 0.3, 0.3], diffuse = [0.2, 0.6, 0.3], specular = [0.8, 0.8, 0.8], shininess = 120, emission = [0.1, 0, 0.05] }",
    ];
    let mut gpu = Gpu::new();
    // (lights, material, the slots: 2, then per light as terms.glsl lays them out)
    for (mask, material, slots) in [
        (0b0000001, 0, 8),  // 2 + directional with specular 3
        (0b0100000, 1, 8),  // 2 + directional without specular 2
        (0b0000010, 0, 8),  // 2 + point with attenuation 3
        (0b0000100, 1, 8),  // 2 + point, no specular, no attenuation 2
        (0b0001000, 0, 8),  // 2 + spot with specular 4
        (0b0010000, 1, 8),  // 2 + spot with attenuation 4 (the scene's attenuation)
        (0b0011000, 0, 16), // 2 + two spots with specular and attenuation, 5 each
        (0b1111111, 1, 28), // 2 + 3 + 3 + 3 + 3 + 5 + 5 = 24
    ] {
        for shading in
            ["", "[shading]\ntwo_sided = true\ncull = \"none\"\ninterpolation = \"screen\"\n"]
        {
            let mut text = masked_scene(&lights, mask, shading, materials[material]);
            text.push_str(&format!(
                "[[object]]\nshape = \"cube\"\nsize = 0.6\ntranslate = [-1.2, -0.5, 0.5]\n{}\n",
                materials[1 - material]
            ));
            let scene = scene(&text);
            for specular in [SpecularModel::Phong, SpecularModel::Blinn] {
                let used = terms_both_ways(&mut gpu, &scene, specular, 1);
                assert_eq!(used, slots, "lights {mask:07b}, material {material}");
            }
        }
    }
    // MSAA, where no light list is made.
    let msaa = scene(&format!(
        "[output]\nwidth = 48\nheight = 48\n{}{}[[object]]\nshape = \"sphere\"\n{}\n",
        lights[1], lights[3], materials[0]
    ));
    assert_eq!(terms_both_ways(&mut gpu, &msaa, SpecularModel::Phong, 4), 16);
    // Eight point lights with attenuation and specular take 26 of the 28 slots; a ninth does
    // not fit, and the terms come from the uniforms.
    let points = |n: usize| {
        let mut text = String::from("[output]\nwidth = 48\nheight = 48\n");
        for i in 0..n {
            let a = i as f64 * 0.7;
            text.push_str(&format!(
                "[[light]]\ntype = \"point\"\nposition = [{:.3}, 1, {:.3}]\ndiffuse = [0.2, 0.2, 0.2]\nspecular = [0.3, 0.3, 0.3]\nattenuation = [1, 0.05, 0.01]\n",
                3.0 * a.cos(),
                3.0 * a.sin()
            ));
        }
        text.push_str(&format!("[[object]]\nshape = \"sphere\"\n{}\n", materials[0]));
        scene(&text)
    };
    assert_eq!(terms_both_ways(&mut gpu, &points(8), SpecularModel::Phong, 1), 28);
    assert_eq!(terms_both_ways(&mut gpu, &points(9), SpecularModel::Phong, 1), 0);
    // Auto: from the vertex stage on a CPU device for a scene of at least
    // TERMS_PIXELS_PER_TRIANGLE pixels a triangle times the slots declared (8) over the slots
    // read (5: the eye, the ambient term, a point light's 3), from the uniforms for one of
    // fewer: each side of that line, 4 pixels apart.
    let cpu = gpu.renderer.info().device_type == vkshade::ash::vk::PhysicalDeviceType::CPU;
    let scene = scene(&format!(
        "[output]\nwidth = 48\nheight = 48\n{}[[object]]\nshape = \"sphere\"\n[[object]]\nshape = \"cube\"\ntranslate = [2, 0, 0]\n",
        lights[1]
    ));
    let mut uploaded = gpu.renderer.upload(&scene, &[ShadingModel::Phong]).unwrap();
    let least = (vkshade::TERMS_PIXELS_PER_TRIANGLE * uploaded.triangle_count * 8).div_ceil(5);
    let width = least.div_ceil(4) as u32;
    let mut settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
    settings.shading.model = ShadingModel::Phong;
    for (width, by_vertex) in [(width, cpu), (width - 1, false), (16, false)] {
        (settings.width, settings.height) = (width, 4);
        gpu.renderer.render(&mut uploaded, &settings).unwrap();
        let slots = gpu.renderer.explanation().unwrap().pipeline.term_slots;
        assert_eq!(slots, if by_vertex { 8 } else { 0 }, "{width} x 4");
    }
    drop(uploaded);
    gpu.finish();
}
