//! Vertex colours (`v x y z r g b`, `Mesh::colors`): they multiply k_a and k_d where each
//! variant evaluates the equation, checked against the independent f64 evaluation (which takes
//! the colour at the centroid for flat, at each vertex for Gouraud, interpolated for Phong),
//! beside an object without colours in the same upload; a scene without them keeps its
//! pipeline; an update that brings the first colours gives a fresh upload's image; bad colours
//! are one-line errors.

use crate::common::reference::{assert_matches, Interior, Reference};
use crate::common::render::{check, scene, ALL_LIGHTS, EVERY_VARIANT, TOLERANCE};
use crate::common::Gpu;
use vkshade::model::mesh::{scene_meshes, Mesh};
use vkshade::model::scene::{Geometry, SharedMesh};
use vkshade::{ColorFormat, Interpolation, RenderSettings, ShadingModel};

/// The shipped painted torus (its colour seam in view) in place of the render tests' sphere,
/// above their plane without colours, under their ambient, point, directional and spot
/// lights with specular and attenuation: the colour must multiply k_a and k_d and leave k_s
/// and k_e alone.
fn painted() -> String {
    let mut parts = ALL_LIGHTS.split("[[object]]");
    let (lights, plane) = (parts.next().unwrap_or(""), parts.nth(1).unwrap_or(""));
    format!(
        "{lights}[[object]]\nmesh = \"painted_torus.obj\"\nrotate = [0.0, 200.0, 0.0]\n\
         translate = [0.0, 0.1, 0.0]\nmaterial = {{ ambient = [0.9, 0.8, 0.9], diffuse = [0.9, 0.9, 0.8], \
         specular = [0.5, 0.5, 0.5], shininess = 30, emission = [0.02, 0.0, 0.01] }}\n\
         [[object]]{plane}"
    )
}

#[test]
fn vertex_colours_multiply_ambient_and_diffuse_in_every_variant() {
    let scene = scene(&painted());
    let meshes = scene_meshes(&scene).unwrap();
    assert!(meshes[0].has_colors() && !meshes[1].has_colors());
    // The colours are the file's: red at the seam's first column, white bands, never black.
    assert!(meshes[0].colors.iter().any(|c| c[0] == 1.0 && c[1] < 0.2 && c[2] < 0.2));
    assert!(meshes[0].colors.contains(&[1.0; 3]));
    check("colours", &scene, &EVERY_VARIANT, Interior::SameObject, 1500);
    let mut screen = scene.clone();
    screen.shading.interpolation = Interpolation::Screen;
    check("colours-screen", &screen, &EVERY_VARIANT[2..], Interior::SameObject, 1500);
}

#[test]
fn colours_hold_through_the_uber_pipeline_flat_per_fragment_and_the_scenes_own_upload() {
    let scene = scene(&painted());
    let meshes = scene_meshes(&scene).unwrap();
    let mut gpu = Gpu::new();
    let mut uploaded = gpu.renderer.upload(&scene, &ShadingModel::ALL).unwrap();
    for (uber, flat_evaluation) in
        [(true, vkshade::FlatEvaluation::PerVertex), (false, vkshade::FlatEvaluation::PerFragment)]
    {
        crate::common::set_options(&mut gpu.renderer, |o| {
            (o.uber, o.flat_evaluation) = (uber, flat_evaluation)
        });
        for model in ShadingModel::ALL {
            let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
            settings.shading.model = model;
            let image = gpu.renderer.render(&mut uploaded, &settings).unwrap();
            let explained = gpu.renderer.explanation().unwrap();
            assert!(explained.pipeline.vertex_colors && explained.feature_key.vertex_colors);
            assert_eq!(explained.pipeline.features.is_none(), uber);
            let interior = if model == ShadingModel::Flat {
                Interior::SameTriangle
            } else {
                Interior::SameObject
            };
            assert_matches(
                &format!("colours-{model:?}-uber-{uber}"),
                &Reference::new(&scene, &meshes, &settings),
                &image,
                interior,
                TOLERANCE,
                1500,
            );
        }
    }
    drop(uploaded);
    gpu.finish();
}

#[test]
fn an_update_that_brings_the_first_colours_gives_a_fresh_uploads_image() {
    let painted = scene(&painted());
    let mut plain = painted.clone();
    plain.objects.remove(0);
    let mut gpu = Gpu::new();
    let mut uploaded = gpu.renderer.upload(&plain, &ShadingModel::ALL).unwrap();
    let mut settings = RenderSettings::new(&plain, ColorFormat::Float32);
    settings.shading.model = ShadingModel::Phong;
    let before = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    // Without colours the pipeline reads none: the scene's images are as they were.
    let explained = gpu.renderer.explanation().unwrap();
    assert!(!explained.pipeline.vertex_colors);
    assert!(!explained.feature_key.to_string().contains("colour"));
    let report = gpu.renderer.update(&mut uploaded, &painted).unwrap();
    // The plane kept no colour stream, so both meshes are built again (once).
    assert_eq!((report.meshes_uploaded, report.meshes_released), (2, 1), "{report:?}");
    for model in ShadingModel::ALL {
        let mut settings = settings;
        settings.shading.model = model;
        let updated = gpu.renderer.render(&mut uploaded, &settings).unwrap();
        let mut fresh = gpu.renderer.upload(&painted, &ShadingModel::ALL).unwrap();
        let expected = gpu.renderer.render(&mut fresh, &settings).unwrap();
        assert!(updated == expected, "{model:?}: the update's image is not a fresh upload's");
        drop(fresh);
    }
    // Back to the plane alone: the upload keeps its streams (white for the plane), and the
    // plane's image is the reference's as before.
    gpu.renderer.update(&mut uploaded, &plain).unwrap();
    let reference = Reference::new(&plain, &scene_meshes(&plain).unwrap(), &settings);
    for (name, image) in
        [("before", before), ("after", gpu.renderer.render(&mut uploaded, &settings).unwrap())]
    {
        let name = format!("colours-gone-{name}");
        assert_matches(&name, &reference, &image, Interior::SameObject, TOLERANCE, 1000);
    }
    assert!(gpu.renderer.explanation().unwrap().pipeline.vertex_colors);
    drop(uploaded);
    gpu.finish();
}

#[test]
fn a_built_mesh_with_colours_is_checked_and_rendered() {
    let scene = scene(&painted());
    let good: Mesh = scene_meshes(&scene).unwrap().remove(0);
    for (change, expected) in [
        (
            Box::new(|m: &mut Mesh| {
                m.colors.pop();
            }) as Box<dyn Fn(&mut Mesh)>,
            "colours for",
        ),
        (Box::new(|m: &mut Mesh| m.colors[7] = [0.5, -0.25, 0.0]), "colour 7 is [0.5, -0.25, 0.0]"),
        (Box::new(|m: &mut Mesh| m.colors[3][1] = f32::NAN), "colour 3"),
        (Box::new(|m: &mut Mesh| m.colors[2][2] = f32::INFINITY), "colour 2"),
    ] {
        let mut bad = good.clone();
        change(&mut bad);
        let error = SharedMesh::new(bad).unwrap_err().to_string();
        assert!(error.contains(expected), "{error}");
    }
    // Built in code, the painted mesh renders as the file does.
    let mut built = scene.clone();
    built.objects[0].geometry = Geometry::Built(SharedMesh::new(good).unwrap());
    let mut gpu = Gpu::new();
    let settings = RenderSettings::new(&scene, ColorFormat::Float32);
    let mut a = gpu.renderer.upload(&scene, &[ShadingModel::Phong]).unwrap();
    let mut b = gpu.renderer.upload(&built, &[ShadingModel::Phong]).unwrap();
    let from_file = gpu.renderer.render(&mut a, &settings).unwrap();
    let from_code = gpu.renderer.render(&mut b, &settings).unwrap();
    assert!(from_file == from_code);
    drop((a, b));
    gpu.finish();
}
