//! Shadows on demand: the shadow-mapped image agrees with exact hard shadows from a CPU ray
//! test wherever the point is clearly lit or clearly occluded, and a scene without a
//! shadowed light records no shadow pass and holds no shadow-map memory.

use glam::DVec3;

use crate::common::reference::Reference;
use crate::common::render::scene;
use crate::common::Gpu;
use vkshade::model::mesh::scene_meshes;
use vkshade::model::scene::Light;
use vkshade::{ColorFormat, FlatEvaluation, RenderSettings, Scene, ShadingModel};

/// A floor, a sphere and a box; a shadowed sun, a shadowed spot, an unshadowed point light;
/// every length multiplied by `scale` (the image does not depend on it: no attenuation).
fn shadow_scene(shadows: bool, scale: f64) -> String {
    let v = |x: f64, y: f64, z: f64| format!("[{}, {}, {}]", x * scale, y * scale, z * scale);
    format!(
        r#"
[output]
width = 160
height = 120
background = [0.0, 0.0, 0.0]
[camera]
eye = {eye}
target = {target}
fov_y = 45
near = {near}
far = {far}
[shading]
model = "phong"
[[light]]
type = "ambient"
color = [0.1, 0.1, 0.1]
[[light]]
type = "directional"
direction = [-0.4, -1.0, -0.3]
diffuse = [0.6, 0.6, 0.6]
specular = [0.5, 0.5, 0.5]
shadows = {shadows}
[[light]]
type = "spot"
position = {spot}
direction = [-0.35, -1.0, -0.25]
cutoff = 35
exponent = 1
diffuse = [0.5, 0.4, 0.3]
shadows = {shadows}
[[light]]
type = "point"
position = {point}
diffuse = [0.2, 0.2, 0.2]
[[object]]
shape = "sphere"
radius = {radius}
segments = 32
rings = 16
translate = {ball}
material = {{ diffuse = [0.3, 0.5, 0.9], specular = [0.5, 0.5, 0.5], shininess = 40 }}
[[object]]
shape = "cube"
size = {cube}
translate = {box_at}
rotate = [0, 25, 0]
material = {{ diffuse = [0.9, 0.6, 0.2], specular = [0.2, 0.2, 0.2], shininess = 10 }}
[[object]]
shape = "plane"
size = {floor}
subdivisions = 4
material = {{ ambient = [0.8, 0.8, 0.8], diffuse = [0.8, 0.8, 0.8], specular = [0.1, 0.1, 0.1], shininess = 5 }}
"#,
        eye = v(0.0, 3.5, 5.0),
        target = v(0.0, 0.2, 0.0),
        near = 0.1 * scale,
        far = 100.0 * scale,
        spot = v(1.2, 3.0, 0.8),
        point = v(-2.0, 2.0, 2.0),
        radius = 0.6 * scale,
        ball = v(-0.6, 0.9, 0.0),
        cube = 0.7 * scale,
        box_at = v(0.8, 0.35, -0.3),
        floor = 5.0 * scale,
    )
}

/// Renders the shadow scene with `model` and compares every floor pixel whose lighting is
/// clearly lit or clearly occluded with exact hard shadows; returns (compared, shadowed).
/// The same scene with only the point light casting shadows, moved over the middle and made
/// brighter: six cube faces of shadow map.
fn point_shadow_scene(scale: f64) -> String {
    let p = |x: f64, y: f64, z: f64| format!("[{}, {}, {}]", x * scale, y * scale, z * scale);
    shadow_scene(false, scale).replace(
        &format!("position = {}\ndiffuse = [0.2, 0.2, 0.2]\n", p(-2.0, 2.0, 2.0)),
        &format!("position = {}\ndiffuse = [0.6, 0.6, 0.6]\nshadows = true\n", p(0.0, 2.2, 0.6)),
    )
}

fn compare_with_exact_shadows(
    gpu: &mut Gpu,
    model: ShadingModel,
    scale: f64,
    flat: FlatEvaluation,
) -> (usize, usize) {
    compare_scene_with_exact_shadows(gpu, &shadow_scene(true, scale), 2, model, scale, flat)
}

fn compare_scene_with_exact_shadows(
    gpu: &mut Gpu,
    text: &str,
    passes: u32,
    model: ShadingModel,
    scale: f64,
    flat: FlatEvaluation,
) -> (usize, usize) {
    let scene: Scene = scene(text);
    let meshes = scene_meshes(&scene).unwrap();
    let mut uploaded =
        gpu.renderer.upload_meshes(&scene, &meshes, &vkshade::ShadingModel::ALL).unwrap();
    let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
    settings.shading.model = model;
    crate::common::set_options(&mut gpu.renderer, |o| o.flat_evaluation = flat);
    let (image, stats) = gpu.renderer.render_with_stats(&mut uploaded, &settings).unwrap();
    assert_eq!(stats.shadow_passes, passes, "one shadow pass per layer");
    assert!(uploaded.features.shadows);
    let reference = Reference::new(&scene, &meshes, &settings);

    // Away from the penumbra: the ray test gives the same answer at each point where the
    // variant evaluates the equation (the centroid, the vertices, the pixel's point) and at
    // points four shadow-map texels around it on the floor, for every shadowed light. A
    // texel's footprint on the floor: its size where p is, over the cosine of the light's
    // incidence (a grazing light stretches it).
    let size = vkshade::model::scene::SHADOW_MAP_SIZE as f64;
    let delta = |p: DVec3, light: &Light| {
        use vkshade::model::scene::LightKind;
        let (texel, l) = match light.kind {
            LightKind::Directional => (2.0 * 3.6 * scale / size, -light.direction),
            LightKind::Spot => (
                2.0 * 37f64.to_radians().tan() * p.distance(light.position) / size,
                (light.position - p).normalize(),
            ),
            _ => (
                2.0 * 46f64.to_radians().tan() * p.distance(light.position) / size,
                (light.position - p).normalize(),
            ),
        };
        4.0 * texel / l.y.abs().max(0.2)
    };
    let floor = 2;
    let visible = |p: DVec3, light: &Light| if reference.occluded(p, light) { 0.0 } else { 1.0 };
    let (mut lit, mut shadowed, mut worst) = (0, 0, 0.0f64);
    for j in 0..settings.height {
        for i in 0..settings.width {
            let Some((expected, points, object)) = reference.shaded_at(i, j, &visible) else {
                continue;
            };
            if object != floor {
                continue;
            }
            let clear = points.iter().all(|&p| {
                scene.lights.iter().filter(|l| l.shadows).all(|light| {
                    let here = reference.occluded(p, light);
                    [DVec3::X, -DVec3::X, DVec3::Z, -DVec3::Z]
                        .iter()
                        .all(|&t| reference.occluded(p + delta(p, light) * t, light) == here)
                })
            });
            // The pixel must lie wholly inside one triangle (flat shading is discontinuous
            // across edges, and a pixel centre on an edge may go either way).
            let (Some(centre), corners) = reference.pixel(i, j) else { continue };
            if !clear || corners.iter().any(|c| c.is_none_or(|c| c.triangle != centre.triangle)) {
                continue;
            }
            let unshadowed = reference.shaded_at(i, j, &|_, _| 1.0).unwrap().0;
            if (unshadowed - expected).abs().max_element() > 0.05 {
                shadowed += 1;
            } else {
                lit += 1;
            }
            let px = image.pixel(i, j);
            let got = DVec3::new(px[0] as f64, px[1] as f64, px[2] as f64);
            let error = (got - expected).abs().max_element();
            assert!(
                error < 1e-4,
                "{model:?} at scale {scale}, pixel ({i}, {j}): GPU {got}, exact shadows \
                 {expected} (unshadowed {unshadowed})"
            );
            worst = worst.max(error);
        }
    }
    eprintln!(
        "shadows, {model:?} at scale {scale}: {} floor pixels compared ({shadowed} in shadow), worst {worst:.2e}",
        lit + shadowed
    );
    (lit + shadowed, shadowed)
}

#[test]
fn shadows_fall_where_a_cpu_ray_test_says_the_floor_is_occluded() {
    let mut gpu = Gpu::new();
    // Each variant evaluates the visibility where it evaluates the equation: flat at the
    // centroid, Gouraud at the vertices, Phong per pixel; the floor's 32 triangles leave
    // fewer clear pixels to flat and Gouraud.
    // Flat's visibility at the centroid is the same whether its colour is evaluated in the
    // provoking vertex or per fragment.
    let auto = FlatEvaluation::Auto;
    for (model, flat, min_shadowed, min_compared) in [
        (ShadingModel::Phong, auto, 300, 2300),
        (ShadingModel::Gouraud, auto, 100, 1000),
        (ShadingModel::Flat, FlatEvaluation::PerVertex, 100, 1000),
        (ShadingModel::Flat, FlatEvaluation::PerFragment, 100, 1000),
    ] {
        let (compared, shadowed) = compare_with_exact_shadows(&mut gpu, model, 1.0, flat);
        assert!(
            shadowed >= min_shadowed && compared >= min_compared,
            "{model:?}: {shadowed} shadowed of {compared} compared"
        );
    }
    gpu.finish();
}

#[test]
fn a_point_light_casts_shadows_through_six_cube_faces() {
    let mut gpu = Gpu::new();
    let text = point_shadow_scene(1.0);
    assert!(text.contains("diffuse = [0.6, 0.6, 0.6]\nshadows = true\n"), "{text}");
    for (model, min_shadowed, min_compared) in
        [(ShadingModel::Phong, 300, 2300), (ShadingModel::Gouraud, 100, 1000)]
    {
        let (compared, shadowed) =
            compare_scene_with_exact_shadows(&mut gpu, &text, 6, model, 1.0, FlatEvaluation::Auto);
        assert!(
            shadowed >= min_shadowed && compared >= min_compared,
            "{model:?}: {shadowed} shadowed of {compared} compared"
        );
    }
    gpu.finish();
}

#[test]
fn shadows_hold_at_very_small_and_very_large_scene_scales() {
    let mut gpu = Gpu::new();
    for scale in [1e-4, 1e5] {
        let (compared, shadowed) =
            compare_with_exact_shadows(&mut gpu, ShadingModel::Phong, scale, FlatEvaluation::Auto);
        assert!(shadowed >= 300 && compared >= 2300, "scale {scale}: {shadowed} of {compared}");
    }
    gpu.finish();
}

#[test]
fn no_shadow_pass_and_no_shadow_memory_without_a_shadowed_light() {
    let mut gpu = Gpu::new();
    let plain: Scene = scene(&shadow_scene(false, 1.0));
    let mut uploaded = gpu.renderer.upload(&plain, &vkshade::ShadingModel::ALL).unwrap();
    assert!(!uploaded.features.shadows);
    assert_eq!((uploaded.shadow_map_count(), uploaded.shadow_map_bytes()), (0, 0));
    for model in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
        let mut settings = RenderSettings::new(&plain, ColorFormat::Unorm8);
        settings.shading.model = model;
        let (_, stats) = gpu.renderer.render_with_stats(&mut uploaded, &settings).unwrap();
        assert_eq!(stats.shadow_passes, 0, "{model:?}");
        let explanation = gpu.renderer.explanation().unwrap();
        assert!(!explanation.pipeline.shadows && !explanation.feature_key.shadows);
    }
    let shadowed: Scene = scene(&shadow_scene(true, 1.0));
    let mut uploaded = gpu.renderer.upload(&shadowed, &vkshade::ShadingModel::ALL).unwrap();
    let size = vkshade::model::scene::SHADOW_MAP_SIZE as u64;
    assert_eq!(uploaded.shadow_map_count(), 2);
    assert_eq!(uploaded.shadow_map_bytes(), 2 * size * size * 4);
    // The scene may size its maps.
    let small =
        shadow_scene(true, 1.0).replacen("[output]\n", "[output]\nshadow_map_size = 512\n", 1);
    let small = gpu.renderer.upload(&scene(&small), &vkshade::ShadingModel::ALL).unwrap();
    assert_eq!(small.shadow_map_bytes(), 2 * 512 * 512 * 4);
    drop(small);
    // The first frame draws both maps; later frames reuse them while nothing moves, and a
    // frame after `invalidate_shadows` draws them again.
    for (frame, model) in
        [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong].into_iter().enumerate()
    {
        let mut settings = RenderSettings::new(&shadowed, ColorFormat::Unorm8);
        settings.shading.model = model;
        let (_, stats) = gpu.renderer.render_with_stats(&mut uploaded, &settings).unwrap();
        assert_eq!(stats.shadow_passes, if frame == 0 { 2 } else { 0 }, "{model:?}");
        assert!(gpu.renderer.explanation().unwrap().pipeline.shadows);
        uploaded.invalidate_shadows();
        let (_, stats) = gpu.renderer.render_with_stats(&mut uploaded, &settings).unwrap();
        assert_eq!(stats.shadow_passes, 2, "{model:?} after invalidate_shadows");
    }
    gpu.finish();
}

#[test]
fn every_variant_darkens_the_floor_under_the_sphere() {
    // Flat (visibility at the centroid) and Gouraud (at the vertices) too: a pixel deep in
    // the sun's shadow of the sphere is darker with shadows than without, in every variant.
    let mut gpu = Gpu::new();
    let with: Scene = scene(&shadow_scene(true, 1.0));
    let without: Scene = scene(&shadow_scene(false, 1.0));
    let mut a = gpu.renderer.upload(&with, &vkshade::ShadingModel::ALL).unwrap();
    let mut b = gpu.renderer.upload(&without, &vkshade::ShadingModel::ALL).unwrap();
    // The sun's shadow of the sphere's centre on the floor, and the pixel that shows it.
    let centre = DVec3::new(-0.6, 0.9, 0.0);
    let d = DVec3::new(-0.4, -1.0, -0.3).normalize();
    let on_floor = centre + d * (centre.y / -d.y);
    let settings = RenderSettings::new(&with, ColorFormat::Float32);
    let clip =
        vkshade::model::camera::view_projection(&settings.camera, settings.width, settings.height)
            .project_point3(on_floor);
    let (x, y) = (
        ((clip.x + 1.0) / 2.0 * settings.width as f64) as u32,
        ((clip.y + 1.0) / 2.0 * settings.height as f64) as u32,
    );
    for model in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
        let mut s = settings;
        s.shading.model = model;
        let dark = gpu.renderer.render(&mut a, &s).unwrap().pixel(x, y);
        let bright = gpu.renderer.render(&mut b, &s).unwrap().pixel(x, y);
        assert!(
            dark[0] < bright[0] - 0.1,
            "{model:?} at ({x}, {y}): {dark:?} with shadows, {bright:?} without"
        );
    }
    gpu.finish();
}

/// A directional light's map holds the whole scene's bounding sphere: one far object makes
/// its texels huge. That limit is not fixed but said: the upload carries a warning (and
/// `render` prints it), naming the scene's radius, and none without the far object.
#[test]
fn a_far_object_under_a_directional_shadow_earns_a_warning() {
    let mut gpu = Gpu::new();
    let near = Scene::from_toml_str(&shadow_scene(true, 1.0), std::path::Path::new(".")).unwrap();
    let mut far = near.clone();
    let mut cube = vkshade::model::scene::Object::shape(
        vkshade::model::scene::Shape::Cube { size: 1.0 },
        Default::default(),
    );
    cube.transform.translate = DVec3::new(1e18, 0.0, 0.0);
    far.objects.push(cube);
    let quiet = gpu.renderer.upload(&near, &ShadingModel::ALL).unwrap();
    assert!(quiet.warnings().is_empty(), "{:?}", quiet.warnings());
    let warned = gpu.renderer.upload(&far, &ShadingModel::ALL).unwrap();
    let warnings = warned.warnings();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].contains("directional") && warnings[0].contains("e17"), "{warnings:?}");
    // Hiding the far object (an update, no upload) takes the warning away.
    let mut warned = warned;
    let mut hidden = far.clone();
    hidden.objects.last_mut().unwrap().visible = false;
    gpu.renderer.update(&mut warned, &hidden).unwrap();
    assert!(warned.warnings().is_empty(), "{:?}", warned.warnings());
    drop((quiet, warned));
    gpu.finish();
}

/// Each frame slot has shadow maps of its own: with two frames in flight, a shadowed light
/// moving between frames (the update waits for nothing), every frame's image is the
/// synchronous render of its scene (a slot that skipped drawing its own maps would sample
/// another frame's, or none).
#[test]
fn frames_in_flight_each_draw_their_own_shadow_maps() {
    let desc = vkshade::RendererDesc {
        validation: true,
        frames_in_flight: 2,
        ..vkshade::RendererDesc::default()
    };
    let mut renderer = vkshade::Renderer::new(&desc).unwrap();
    let counter = renderer.validation_counter();
    let base = Scene::from_toml(&shadow_scene(true, 1.0), std::path::Path::new("s.toml")).unwrap();
    let scenes: Vec<Scene> = (0..5)
        .map(|k| {
            let mut scene = base.clone();
            scene.lights[1].direction = DVec3::new(-0.4 + 0.2 * f64::from(k / 2), -1.0, -0.3);
            scene
        })
        .collect();
    let settings = RenderSettings::new(&base, ColorFormat::Float32);
    let mut uploaded = renderer.upload(&base, &[ShadingModel::Phong]).unwrap();
    let mut tickets = std::collections::VecDeque::new();
    let mut images = Vec::new();
    for scene in &scenes {
        renderer.update(&mut uploaded, scene).unwrap();
        tickets.push_back(renderer.submit(&mut uploaded, &settings).unwrap());
        if tickets.len() == 2 {
            images.push(renderer.wait(tickets.pop_front().unwrap()).unwrap().0);
        }
    }
    while let Some(ticket) = tickets.pop_front() {
        images.push(renderer.wait(ticket).unwrap().0);
    }
    assert_eq!(uploaded.shadow_map_bytes(), 2 * 2 * 4 * 2048 * 2048, "two slots, two layers");
    let mut seen = Vec::new();
    for (k, (scene, image)) in scenes.iter().zip(&images).enumerate() {
        let mut fresh = renderer.upload(scene, &[ShadingModel::Phong]).unwrap();
        let expected = renderer.render(&mut fresh, &settings).unwrap();
        assert!(*image == expected, "frame {k}: its own scene's shadows");
        seen.push(expected);
    }
    assert!(seen[0] != seen[4], "the light's move shows");
    drop((uploaded, renderer));
    assert_eq!(counter.load(std::sync::atomic::Ordering::SeqCst), 0, "validation messages");
}

/// A grate: a square whose cut-out (`dissolve_map`, a 4 x 4 checker of holes) removes every
/// other square, above a floor, lit by a shadowed sun from the side so that its shadow falls
/// clear of it. The floor in its shadow is lit through the holes (half of it), as the
/// reference's exact shadow rays, which read the cut-out, say; a shadow pass that drew the
/// grate whole would leave all of it dark.
#[test]
fn a_cut_out_casts_the_shadow_of_what_it_keeps() {
    let dir = crate::common::output_dir("shadows-cut-out");
    let holes = image::RgbaImage::from_fn(4, 4, |x, y| {
        image::Rgba([255, 255, 255, if (x + y) % 2 == 0 { 0 } else { 255 }])
    });
    holes.save(dir.join("holes.png")).unwrap();
    let text = "[output]\nwidth = 192\nheight = 144\nbackground = [0, 0, 0]\n[camera]\n\
         eye = [0.0, 6.0, 2.5]\ntarget = [0.0, 0.0, 0.0]\nfov_y = 45\n[shading]\nmodel = \"phong\"\n\
         texture_filter = \"nearest\"\n[[light]]\ntype = \"ambient\"\ncolor = [0.2, 0.2, 0.2]\n\
         [[light]]\ntype = \"directional\"\ndirection = [1.0, -1.0, 0.0]\ndiffuse = [0.8, 0.8, 0.8]\n\
         specular = [0, 0, 0]\nshadows = true\n\
         [[object]]\nshape = \"plane\"\nsize = 6\nsubdivisions = 48\nmaterial = { ambient = [1, 1, 1], diffuse = [1, 1, 1], specular = [0, 0, 0] }\n\
         [[object]]\nshape = \"plane\"\nsize = 1\ntranslate = [-1.0, 1.5, 0.0]\n\
         material = { ambient = [0.2, 0.4, 1], diffuse = [0.2, 0.4, 1], specular = [0, 0, 0], dissolve_map = \"holes.png\" }\n";
    let parsed = Scene::from_toml(text, &dir.join("grate.toml")).unwrap();
    let mut gpu = Gpu::new();
    let options =
        vkshade::cpu::reference::ReferenceOptions { samples_per_axis: 1, exact_shapes: false };
    // Phong's upload (the texture stream with tangents) and flat's alone (its own stream).
    // Flat reads the shadow at each triangle's centroid: the floor's 48 x 48 squares of
    // 1/8 lie inside the shadow's squares of 1/4, so that is the shadow's value there too.
    for (model, variants) in [
        (ShadingModel::Phong, &[ShadingModel::Phong][..]),
        (ShadingModel::Flat, &[ShadingModel::Flat][..]),
    ] {
        let mut settings = RenderSettings::new(&parsed, ColorFormat::Float32);
        settings.shading.model = model;
        crate::common::set_options(&mut gpu.renderer, |o| {
            o.flat_evaluation = FlatEvaluation::PerFragment
        });
        let truth = vkshade::cpu::reference::render(&parsed, &settings, &options).unwrap();
        let mut uploaded = gpu.renderer.upload(&parsed, variants).unwrap();
        let image = gpu.renderer.render(&mut uploaded, &settings).unwrap();
        // The floor in the grate's shadow: x in [0, 1], z in [-0.5, 0.5], y = 0 (the sun's
        // direction carries the grate at x -1.5 to -0.5, y 1.5, by 1.5 along x).
        let (mut lit, mut dark, mut differ) = (0, 0, 0);
        for y in 0..settings.height {
            for x in 0..settings.width {
                let (got, want) = (image.pixel(x, y)[0], truth.pixel(x, y)[0]);
                let Some(p) = floor_point(&settings, x, y) else { continue };
                if (0.05..0.95).contains(&p.x) && (-0.45..0.45).contains(&p.z) {
                    lit += usize::from(want > 0.5);
                    dark += usize::from(want < 0.5);
                    differ += usize::from((got - want).abs() > 0.05);
                }
            }
        }
        let (count, share) = (lit + dark, lit as f64 / (lit + dark).max(1) as f64);
        eprintln!("cut-out shadow, {model:?}: {lit} lit of {count}, {differ} differ");
        assert!(count > 500, "{model:?}: the shadow's floor is in view");
        assert!((0.35..0.65).contains(&share), "{model:?}: the reference lights {share} of it");
        // Shadow-map texels and their 3 x 3 filter soften the squares' edges only.
        assert!((differ as f64) < 0.15 * count as f64, "{model:?}: {differ} of {count} differ");
    }
    gpu.finish();
}

/// The point of the floor y = 0 that pixel (x, y)'s centre shows, if it looks down.
fn floor_point(settings: &RenderSettings, x: u32, y: u32) -> Option<DVec3> {
    let c = &settings.camera;
    let inverse =
        vkshade::model::camera::view_projection(c, settings.width, settings.height).inverse();
    let ndc = |z: f64| {
        let nx = 2.0 * (f64::from(x) + 0.5) / f64::from(settings.width) - 1.0;
        let ny = 2.0 * (f64::from(y) + 0.5) / f64::from(settings.height) - 1.0;
        inverse.project_point3(DVec3::new(nx, ny, z))
    };
    let (near, far) = (ndc(1.0), ndc(0.5));
    (near.y > far.y).then(|| near + (far - near) * (near.y / (near.y - far.y)))
}
