//! The pipeline a frame chooses keeps the image: the one `prepare_ahead` builds from the scene
//! alone is the one its render uses, and Phong's terms passed from the vertex stage are the
//! uniforms' own bits.

use crate::common::render::{masked_scene, scene};
use crate::common::Gpu;
use vkshade::{
    ColorFormat, Pixels, RenderSettings, Scene, ShadingModel, SpecularModel, TermSource,
};

/// `Renderer::prepare_ahead` guesses, from the scene alone, the pipeline its upload will need
/// (so that `render` compiles it while the meshes are built): for the shipped shape scenes, in
/// every shading model (flat evaluated per vertex or, at a size with fewer pixels than twice
/// the triangles, per fragment), the guess is the pipeline the render then uses, and the
/// explanation still says it was built for this render; Phong on both sides of its terms'
/// rule. Flat for a mesh file: no guess, unless told the file's triangles.
/// The memory estimate of a render of `scene` with `settings`: what it reads of the mesh files
/// (their triangles, their vertex colours) is what the render session tells `prepare_ahead`.
fn estimated(scene: &Scene, settings: &RenderSettings) -> vkshade::gpu::budget::MemoryEstimate {
    let model = [settings.shading.model];
    vkshade::gpu::budget::MemoryEstimate::of(scene, settings, vkshade::Readback::Auto, &model)
        .unwrap()
}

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
        let counted = estimated(&scene, &settings).triangles;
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
        let plain_vectors = vkshade::gpu::features::PlainVectors {
            normals: used.plain_vectors.normals,
            ..ahead.plain_vectors
        };
        assert_eq!(
            vkshade::gpu::pipelines::PipelineKey { plain_vectors, ..ahead },
            used,
            "{model:?}"
        );
    }
    // A mesh file with vertex colours: told so, as the memory estimate reads it from the
    // file, the guess reads the colour stream, and is the pipeline the render uses; untold,
    // it is not.
    let scene = Scene::load(root.join("assets/painted_torus.toml")).unwrap();
    for model in ShadingModel::ALL {
        gpu.renderer.forget_pipelines();
        let mut settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
        settings.shading.model = model;
        let estimate = estimated(&scene, &settings);
        assert!(estimate.vertex_colors);
        let untold =
            gpu.renderer.prepare_ahead_counted(&scene, &settings, Some(estimate.triangles));
        assert!(!untold.unwrap().unwrap().vertex_colors);
        let known = (Some(estimate.triangles), estimate.vertex_colors);
        let ahead = gpu.renderer.prepare_ahead_known(&scene, &settings, known.0, known.1).unwrap();
        let mut uploaded = gpu.renderer.upload(&scene, &[model]).unwrap();
        gpu.renderer.render(&mut uploaded, &settings).unwrap();
        let used = gpu.renderer.explanation().unwrap().pipeline;
        assert!(used.vertex_colors, "{model:?}");
        assert_eq!(ahead, Some(used), "{model:?}: the guess");
    }
    // Texture maps: the globe's file has `vt` lines and its MTL maps, the floor (a shape)
    // the scene's maps; told what the estimate read of the file, the guess is the textured
    // pipeline the render uses (the same scene told nothing of its files guesses it too, from
    // the floor's maps). A file without `vt` lines under the object's maps: not textured.
    let scene = Scene::load(root.join("assets/textured.toml")).unwrap();
    for model in ShadingModel::ALL {
        gpu.renderer.forget_pipelines();
        let mut settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
        settings.shading.model = model;
        let estimate = estimated(&scene, &settings);
        assert!(estimate.textured);
        let ahead = gpu.renderer.prepare_ahead_estimated(&scene, &settings, &estimate).unwrap();
        let mut uploaded = gpu.renderer.upload(&scene, &[model]).unwrap();
        gpu.renderer.render(&mut uploaded, &settings).unwrap();
        let used = gpu.renderer.explanation().unwrap().pipeline;
        assert!(used.textured, "{model:?}");
        assert_eq!(ahead, Some(used), "{model:?}: the guess");
    }
    let globe_alone =
        "[[light]]\ntype = \"point\"\nposition = [2, 2, 2]\n[[object]]\nmesh = \"globe.obj\"\n";
    let globe = Scene::from_toml(globe_alone, &root.join("assets/globe.toml")).unwrap();
    let settings = RenderSettings::new(&globe, ColorFormat::Unorm8);
    assert!(estimated(&globe, &settings).textured, "the globe's own maps");
    let untold = gpu.renderer.prepare_ahead_counted(&globe, &settings, Some(1)).unwrap();
    assert!(!untold.unwrap().textured, "a file's coordinates are its reading's to tell");
    let unmapped =
        "[[light]]\ntype = \"point\"\nposition = [2, 2, 2]\n[[object]]\nmesh = \"roof.obj\"\n\
                    material = { diffuse_map = \"checker.png\" }\n";
    let roof = Scene::from_toml(unmapped, &root.join("assets/roof.toml")).unwrap();
    let settings = RenderSettings::new(&roof, ColorFormat::Unorm8);
    let estimate = estimated(&roof, &settings);
    assert!(!estimate.textured, "roof.obj has no vt lines");
    let ahead = gpu.renderer.prepare_ahead_estimated(&roof, &settings, &estimate).unwrap();
    let mut uploaded = gpu.renderer.upload(&roof, &[settings.shading.model]).unwrap();
    gpu.renderer.render(&mut uploaded, &settings).unwrap();
    let used = gpu.renderer.explanation().unwrap().pipeline;
    assert!(!used.textured);
    assert_eq!(ahead.map(|k| k.textured), Some(false));
    drop(uploaded);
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
    crate::common::set_options(&mut gpu.renderer, |o| o.term_source = TermSource::Uniforms);
    let uniforms = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    assert_eq!(gpu.renderer.explanation().unwrap().pipeline.term_slots, 0);
    crate::common::set_options(&mut gpu.renderer, |o| o.term_source = TermSource::Vertex);
    let vertex = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    crate::common::set_options(&mut gpu.renderer, |o| o.term_source = TermSource::Auto);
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
    // Textured: every colour map and alpha's, emission, beside an object without maps (white
    // texels, its own coefficients). The texels multiply the coefficients before the lights
    // do, so the coefficients take 3 slots of their own after the lights', in the tiers of 8
    // and 16 (the texture coordinate and the tangent come first): 2 + 3 (the point) + 3; 2 +
    // 3 (directional) + 4 (spot) + 3; 2 + 3 + 5 + 5 + 3 = 18 is too many.
    let mapped = "material = { ambient = [0.3, 0.3, 0.3], diffuse = [0.2, 0.6, 0.3], specular = [0.8, 0.8, 0.8], shininess = 120, emission = [0.1, 0, 0.05], ambient_map = \"globe.png\", diffuse_map = \"checker.png\", specular_map = \"globe_shine.png\", shininess_map = \"checker.png\" }";
    for (mask, slots) in [(0b0000010, 8), (0b0001001, 16), (0b0011010, 0)] {
        let mut text = masked_scene(&lights, mask, "", mapped);
        text.push_str(&format!(
            "[[object]]\nshape = \"cube\"\nsize = 0.6\ntranslate = [-1.2, -0.5, 0.5]\n{}\n",
            materials[0]
        ));
        for specular in [SpecularModel::Phong, SpecularModel::Blinn] {
            let used = terms_both_ways(&mut gpu, &scene(&text), specular, 1);
            assert_eq!(used, slots, "textured, lights {mask:07b}");
            assert!(gpu.renderer.explanation().unwrap().pipeline.textured);
        }
    }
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
