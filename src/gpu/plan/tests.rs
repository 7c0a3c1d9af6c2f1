//! One test per decision of the render plan, on made-up devices and scenes: no device.

use super::*;
use crate::model::{Geometry, Light, Material, Object, ShadingModel, Shape};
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

const DEFAULT: RenderOptions = RenderOptions::DEFAULT;

fn settings(scene: &Scene, model: ShadingModel) -> RenderSettings {
    let mut settings = RenderSettings::new(scene, ColorFormat::Unorm8);
    settings.shading.model = model;
    settings
}

static NO_LISTS: LightLists = LightLists {
    lists: Vec::new(),
    of_draw: Vec::new(),
    of_cluster: Vec::new(),
    draw_lists: 0,
    not_made: Some(NoCulling::Off),
};

fn facts(scene: &Scene, triangles: u64) -> SceneFacts<'static> {
    SceneFacts {
        features: SceneFeatures::of(scene),
        triangles,
        one_convex_object: true,
        plain_vectors: PlainVectors { lights: true, eye: true, normals: true },
        has_normals: true,
        vertex_colors: false,
        textured: false,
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
        let error =
            RenderPlan::new(&caps(false), &f, &settings(&scene, model), &DEFAULT).unwrap_err();
        assert!(error.to_string().contains("needs vertex normals"), "{error}");
    }
    let flat = settings(&scene, ShadingModel::Flat);
    assert!(RenderPlan::new(&caps(false), &f, &flat, &DEFAULT).is_ok());
    f.flat_unsupported = Some("too many corners");
    let error = RenderPlan::new(&caps(false), &f, &flat, &DEFAULT);
    assert!(error.unwrap_err().to_string().contains("too many corners"));
}

#[test]
fn flat_goes_per_fragment_on_a_cpu_where_triangles_outnumber_half_the_pixels() {
    let scene = sphere_scene();
    let s = settings(&scene, ShadingModel::Flat);
    let pixels = 64 * 48;
    let at = |cpu: bool, triangles: u64| {
        let plan = RenderPlan::new(&caps(cpu), &facts(&scene, triangles), &s, &DEFAULT);
        plan.unwrap().key.flat_per_fragment
    };
    assert!(!at(true, pixels / FLAT_PER_FRAGMENT_RATIO));
    assert!(at(true, pixels / FLAT_PER_FRAGMENT_RATIO + 1));
    assert!(!at(false, pixels * 10), "a GPU evaluates per vertex");
    let forced = RenderOptions { flat_evaluation: FlatEvaluation::PerFragment, ..DEFAULT };
    assert!(caps(false).flat_per_fragment(1, &s, &forced));
    let never = RenderOptions { flat_evaluation: FlatEvaluation::PerVertex, ..DEFAULT };
    assert!(!caps(true).flat_per_fragment(pixels * 10, &s, &never));
}

#[test]
fn one_convex_object_culled_at_the_back_needs_no_depth_test() {
    let scene = sphere_scene();
    let mut s = settings(&scene, ShadingModel::Phong);
    assert!(!needs_depth_test(true, &s, &DEFAULT));
    assert!(needs_depth_test(false, &s, &DEFAULT));
    s.depth = true;
    assert!(needs_depth_test(true, &s, &DEFAULT), "depth read back");
    s.depth = false;
    s.shading.cull = CullMode::None;
    assert!(needs_depth_test(true, &s, &DEFAULT), "back faces drawn");
    s.shading.cull = CullMode::Back;
    let always = RenderOptions { depth_test: DepthTest::Always, ..DEFAULT };
    assert!(needs_depth_test(true, &s, &always));
}

#[test]
fn vectors_apart_are_normalised_plainly_only_when_specialized_with_one_sample() {
    let scene = sphere_scene();
    let all = PlainVectors { lights: true, eye: true, normals: true };
    let mut s = settings(&scene, ShadingModel::Phong);
    assert_eq!(plain_vectors(&s, &DEFAULT, all), all);
    assert_eq!(
        plain_vectors(&s, &DEFAULT, PlainVectors { eye: false, ..all }),
        PlainVectors { eye: false, ..all }
    );
    s.samples = 4;
    assert_eq!(plain_vectors(&s, &DEFAULT, all), PlainVectors::default(), "MSAA");
    s.samples = 1;
    let uber = RenderOptions { uber: true, ..DEFAULT };
    assert_eq!(plain_vectors(&s, &uber, all), PlainVectors::default(), "uber");
    let guarded = RenderOptions { plain_normalisation: false, ..DEFAULT };
    assert_eq!(
        plain_vectors(&s, &guarded, all),
        PlainVectors::default(),
        "plain normalisation off"
    );
    s.shading.interpolation = Interpolation::Screen;
    s.camera.near = 1e-7;
    assert_eq!(
        plain_vectors(&s, &DEFAULT, all),
        PlainVectors { normals: false, ..all },
        "clip w may be tiny"
    );
}

#[test]
fn phong_terms_come_from_the_vertex_stage_where_they_pay_on_a_cpu() {
    let scene = sphere_scene();
    let s = settings(&scene, ShadingModel::Phong);
    let slots = |caps: &DeviceCaps, s: &RenderSettings, o: &RenderOptions, triangles: u64| {
        RenderPlan::new(caps, &facts(&scene, triangles), s, o).unwrap().key.term_slots
    };
    // A few large triangles: the vertex stage forms the terms, in the smallest tier.
    assert_eq!(slots(&caps(true), &s, &DEFAULT, 16), 8);
    // A triangle a pixel: the uniforms.
    assert_eq!(slots(&caps(true), &s, &DEFAULT, 64 * 48), 0);
    assert_eq!(slots(&caps(false), &s, &DEFAULT, 16), 0, "a GPU reads the uniforms");
    let vertex = RenderOptions { term_source: TermSource::Vertex, ..DEFAULT };
    assert_eq!(slots(&caps(false), &s, &vertex, 64 * 48), 8);
    let uniforms = RenderOptions { term_source: TermSource::Uniforms, ..DEFAULT };
    assert_eq!(slots(&caps(true), &s, &uniforms, 16), 0);
    let mut tight = caps(true);
    tight.term_inputs_fit = false;
    assert_eq!(slots(&tight, &s, &vertex, 16), 0, "no room for the slots");
    let uber = RenderOptions { uber: true, ..vertex };
    assert_eq!(slots(&caps(true), &s, &uber, 16), 0, "the uber pipeline reads the uniforms");
    let gouraud = settings(&scene, ShadingModel::Gouraud);
    assert_eq!(slots(&caps(true), &gouraud, &vertex, 16), 0, "only Phong's variant takes them");
}

#[test]
fn light_lists_are_used_only_specialized_single_sampled_and_where_they_cull() {
    let scene = sphere_scene();
    let s = settings(&scene, ShadingModel::Phong);
    let key = RenderPlan::new(&caps(false), &facts(&scene, 16), &s, &DEFAULT).unwrap().key;
    let off = RenderOptions { light_culling: false, ..DEFAULT };
    assert_eq!(list_keys(&NO_LISTS, (&s, 0), &off, &key), Err(NoCulling::Off));
    let uber = PipelineKey { features: None, ..key };
    assert_eq!(list_keys(&NO_LISTS, (&s, 0), &DEFAULT, &uber), Err(NoCulling::Uber));
    let mut msaa = s;
    msaa.samples = 4;
    assert_eq!(list_keys(&NO_LISTS, (&msaa, 0), &DEFAULT, &key), Err(NoCulling::Msaa));
    let upload_said =
        LightLists { not_made: Some(NoCulling::NothingToLeaveOut), ..NO_LISTS.clone() };
    let reason = list_keys(&upload_said, (&s, 0), &DEFAULT, &key);
    assert_eq!(reason, Err(NoCulling::NothingToLeaveOut), "the upload's reason");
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
        let ahead = RenderPlan::ahead(&caps(true), &scene, &s, &DEFAULT, Known::default()).unwrap();
        let plan = RenderPlan::new(&caps(true), &facts(&scene, triangles), &s, &DEFAULT);
        let plan = plan.unwrap();
        assert_eq!(ahead, Some(plan.key), "{model:?}");
    }
    // A mesh's triangles are unknown: no guess for flat, unless the caller counted them.
    let mut meshed = scene.clone();
    meshed.objects[0].geometry = Geometry::Mesh("model.obj".into());
    let flat = settings(&meshed, ShadingModel::Flat);
    assert_eq!(
        RenderPlan::ahead(&caps(true), &meshed, &flat, &DEFAULT, Known::default()).unwrap(),
        None
    );
    assert!(RenderPlan::ahead(
        &caps(true),
        &meshed,
        &flat,
        &DEFAULT,
        Known { triangles: Some(10), ..Known::default() }
    )
    .unwrap()
    .is_some());
}
