//! One test per decision of the render plan, on made-up devices and scenes: no device.

use super::*;
use crate::model::{Geometry, Light, Material, Object, Shape};
use glam::DVec3;

fn caps(cpu: bool) -> DeviceCaps {
    let limits = ash::vk::PhysicalDeviceLimits {
        max_vertex_output_components: 128,
        max_fragment_input_components: 128,
        max_image_dimension2_d: 4096,
        max_framebuffer_width: 4096,
        max_framebuffer_height: 2048,
        ..Default::default()
    };
    DeviceCaps::new(
        cpu,
        &limits,
        vec![(ColorFormat::Unorm8, vec![1, 4]), (ColorFormat::Float32, vec![1])],
    )
}

fn sphere_scene() -> Scene {
    let sphere =
        Object::shape(Shape::Sphere { radius: 1.0, segments: 16, rings: 8 }, Material::default());
    let mut scene = Scene::new(
        vec![Light::point(DVec3::new(2.0, 2.0, 2.0), DVec3::ONE, DVec3::ONE)],
        vec![sphere],
    );
    (scene.output.width, scene.output.height) = (64, 48);
    scene
}

fn settings(scene: &Scene, model: ShadingModel) -> RenderSettings {
    let mut settings = RenderSettings::new(scene, ColorFormat::Unorm8);
    settings.shading.model = model;
    settings
}

static NO_LISTS: LightLists =
    LightLists { lists: Vec::new(), of_draw: Vec::new(), not_made: Some(NoCulling::Off) };

fn facts(scene: &Scene, triangles: u64) -> SceneFacts<'static> {
    SceneFacts {
        features: SceneFeatures::of(scene),
        triangles,
        one_convex_object: true,
        apart: Apart { lights: true, eye: true, normals: true },
        has_normals: true,
        flat_unsupported: None,
        light_lists: &NO_LISTS,
        shadow_passes: 0,
    }
}

#[test]
fn the_capability_check_names_the_setting_beyond_the_device() {
    let caps = caps(false);
    let scene = sphere_scene();
    let mut s = settings(&scene, ShadingModel::Phong);
    assert!(caps.check(&s).is_ok());
    s.height = 2049;
    let error = caps.check(&s).unwrap_err().to_string();
    assert!(error.contains("height") && error.contains("1..=2048"), "{error}");
    s.height = 48;
    s.samples = 4;
    assert!(caps.check(&s).is_ok(), "4 samples in RGBA8");
    s.format = ColorFormat::Float32;
    let error = caps.check(&s).unwrap_err().to_string();
    assert!(error.contains("samples") && error.contains("it has 1"), "{error}");
    s.samples = 1;
    s.depth = true;
    assert!(caps.check(&s).is_ok());
}

#[test]
fn a_variant_the_upload_was_not_made_for_is_refused() {
    let scene = sphere_scene();
    let mut f = facts(&scene, 100);
    f.has_normals = false;
    for model in [ShadingModel::Gouraud, ShadingModel::Phong] {
        let error = RenderPlan::new(&caps(false), &f, &settings(&scene, model)).unwrap_err();
        assert!(error.to_string().contains("needs vertex normals"), "{error}");
    }
    assert!(RenderPlan::new(&caps(false), &f, &settings(&scene, ShadingModel::Flat)).is_ok());
    f.flat_unsupported = Some("too many corners");
    let error = RenderPlan::new(&caps(false), &f, &settings(&scene, ShadingModel::Flat));
    assert!(error.unwrap_err().to_string().contains("too many corners"));
}

#[test]
fn flat_goes_per_fragment_on_a_cpu_where_triangles_outnumber_half_the_pixels() {
    let scene = sphere_scene();
    let s = settings(&scene, ShadingModel::Flat);
    let pixels = 64 * 48;
    let at = |cpu: bool, triangles: u64| {
        RenderPlan::new(&caps(cpu), &facts(&scene, triangles), &s).unwrap().key.flat_per_fragment
    };
    assert!(!at(true, pixels / FLAT_PER_FRAGMENT_RATIO));
    assert!(at(true, pixels / FLAT_PER_FRAGMENT_RATIO + 1));
    assert!(!at(false, pixels * 10), "a GPU evaluates per vertex");
    let mut forced = s;
    forced.flat_evaluation = FlatEvaluation::PerFragment;
    assert!(caps(false).flat_per_fragment(1, &forced));
}

#[test]
fn one_convex_object_culled_at_the_back_needs_no_depth_test() {
    let scene = sphere_scene();
    let mut s = settings(&scene, ShadingModel::Phong);
    assert!(!needs_depth_test(true, &s));
    assert!(needs_depth_test(false, &s));
    s.depth = true;
    assert!(needs_depth_test(true, &s), "depth read back");
    s.depth = false;
    s.shading.cull = CullMode::None;
    assert!(needs_depth_test(true, &s), "back faces drawn");
    s.shading.cull = CullMode::Back;
    s.depth_test = DepthTest::Always;
    assert!(needs_depth_test(true, &s));
}

#[test]
fn vectors_apart_are_normalised_plainly_only_when_specialized_with_one_sample() {
    let scene = sphere_scene();
    let all = Apart { lights: true, eye: true, normals: true };
    let mut s = settings(&scene, ShadingModel::Phong);
    assert_eq!(apart(&s, all), all);
    assert_eq!(apart(&s, Apart { eye: false, ..all }), Apart { eye: false, ..all });
    s.samples = 4;
    assert_eq!(apart(&s, all), Apart::default(), "MSAA");
    s.samples = 1;
    s.uber = true;
    assert_eq!(apart(&s, all), Apart::default(), "uber");
    s.uber = false;
    s.shading.interpolation = Interpolation::Screen;
    s.camera.near = 1e-7;
    assert_eq!(apart(&s, all), Apart { normals: false, ..all }, "clip w may be tiny");
}

#[test]
fn phong_terms_come_from_the_vertex_stage_where_they_pay_on_a_cpu() {
    let scene = sphere_scene();
    let mut s = settings(&scene, ShadingModel::Phong);
    let slots = |caps: &DeviceCaps, s: &RenderSettings, triangles: u64| {
        RenderPlan::new(caps, &facts(&scene, triangles), s).unwrap().key.term_slots
    };
    // A few large triangles: the vertex stage forms the terms, in the smallest tier.
    assert_eq!(slots(&caps(true), &s, 16), 8);
    // A triangle a pixel: the uniforms.
    assert_eq!(slots(&caps(true), &s, 64 * 48), 0);
    assert_eq!(slots(&caps(false), &s, 16), 0, "a GPU reads the uniforms");
    s.term_source = TermSource::Vertex;
    assert_eq!(slots(&caps(false), &s, 64 * 48), 8);
    let mut tight = caps(true);
    tight.term_inputs_fit = false;
    assert_eq!(slots(&tight, &s, 16), 0, "no room for the slots");
    s.uber = true;
    assert_eq!(slots(&caps(true), &s, 16), 0, "the uber pipeline reads the uniforms");
    let gouraud = settings(&scene, ShadingModel::Gouraud);
    assert_eq!(slots(&caps(true), &gouraud, 16), 0, "only Phong's variant takes them");
}

#[test]
fn light_lists_are_used_only_specialized_single_sampled_and_where_they_cull() {
    let scene = sphere_scene();
    let s = settings(&scene, ShadingModel::Phong);
    let key = RenderPlan::new(&caps(false), &facts(&scene, 16), &s).unwrap().key;
    let mut off = s;
    off.light_culling = false;
    assert_eq!(list_keys(&NO_LISTS, &off, &key), Err(NoCulling::Off));
    let uber = PipelineKey { features: None, ..key };
    assert_eq!(list_keys(&NO_LISTS, &s, &uber), Err(NoCulling::Uber));
    let mut msaa = s;
    msaa.samples = 4;
    assert_eq!(list_keys(&NO_LISTS, &msaa, &key), Err(NoCulling::Msaa));
    assert_eq!(list_keys(&NO_LISTS, &s, &key), Err(NoCulling::Off), "the upload's reason");
}

#[test]
fn the_guess_ahead_is_the_plan_of_the_upload_for_one_convex_shape() {
    let scene = sphere_scene();
    for model in ShadingModel::ALL {
        let s = settings(&scene, model);
        let triangles = crate::model::scene::shape_triangle_count(&Shape::Sphere {
            radius: 1.0,
            segments: 16,
            rings: 8,
        });
        let ahead = RenderPlan::ahead(&caps(true), &scene, &s, None).unwrap();
        let plan = RenderPlan::new(&caps(true), &facts(&scene, triangles), &s).unwrap();
        assert_eq!(ahead, Some(plan.key), "{model:?}");
    }
    // A mesh's triangles are unknown: no guess for flat, unless the caller counted them.
    let mut meshed = scene.clone();
    meshed.objects[0].geometry = Geometry::Mesh("model.obj".into());
    let flat = settings(&meshed, ShadingModel::Flat);
    assert_eq!(RenderPlan::ahead(&caps(true), &meshed, &flat, None).unwrap(), None);
    assert!(RenderPlan::ahead(&caps(true), &meshed, &flat, Some(10)).unwrap().is_some());
}
