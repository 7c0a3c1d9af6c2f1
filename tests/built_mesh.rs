//! Meshes built in code as objects of their own (`Geometry::Built`, `SharedMesh`): checked
//! once when made, rendered by every variant and by the reference as the shape they were built
//! from renders, shared by the objects holding clones of one, and swapped through `update`.

use crate::common::Gpu;
use crate::reshape::{image, same, scene};
use vkshade::cpu::reference::{self, ReferenceOptions};
use vkshade::{ColorFormat, Geometry, RenderSettings, Scene, ShadingModel, SharedMesh};

/// The scene with each object's shape replaced by its own mesh, built in code.
fn built(scene: &Scene) -> Scene {
    let meshes = vkshade::model::mesh::scene_meshes(scene).unwrap();
    let mut built = scene.clone();
    for (object, mesh) in built.objects.iter_mut().zip(meshes) {
        object.geometry = Geometry::Built(SharedMesh::new(mesh).unwrap());
    }
    built
}

#[test]
fn a_built_mesh_renders_as_the_shape_it_was_built_from_on_the_gpu_and_in_the_reference() {
    let mut gpu = Gpu::new();
    let (shapes, meshes) = (scene(), built(&scene()));
    let mut from_shapes = gpu.renderer.upload(&shapes, &ShadingModel::ALL).unwrap();
    let mut from_meshes = gpu.renderer.upload(&meshes, &ShadingModel::ALL).unwrap();
    for model in ShadingModel::ALL {
        let expected = image(&mut gpu.renderer, &mut from_shapes, &shapes, model);
        assert!(expected.iter().any(|&v| v > 0.3), "{model:?}: lit");
        let got = image(&mut gpu.renderer, &mut from_meshes, &meshes, model);
        same(&got, &expected, &format!("{model:?}: the built meshes render as their shapes"));
    }
    // The reference rasterises a built mesh as it does the shape's tessellation.
    let settings = RenderSettings::new(&shapes, ColorFormat::Float32);
    let options = ReferenceOptions { samples_per_axis: 1, exact_shapes: false };
    let truth = reference::render(&shapes, &settings, &options).unwrap();
    assert!(reference::render(&meshes, &settings, &options).unwrap() == truth, "the reference");
    drop((from_shapes, from_meshes));
    gpu.finish();
}

#[test]
fn clones_of_one_built_mesh_share_its_upload_and_a_new_one_is_uploaded_by_update() {
    let mut gpu = Gpu::new();
    let mut scene = built(&scene());
    // The sphere twice more, clones of its mesh: one mesh for the three.
    for x in [0.0, 0.8] {
        let mut copy = scene.objects[0].clone();
        copy.transform.translate = glam::DVec3::new(x, 0.9, -0.5);
        scene.objects.push(copy);
    }
    let mut uploaded = gpu.renderer.upload(&scene, &ShadingModel::ALL).unwrap();
    assert_eq!(uploaded.mesh_count(), 2, "the sphere's and the cube's");
    // An equal mesh in a new SharedMesh is another mesh (handles compare, not vertices); a
    // clone is the same one.
    let mut swapped = scene.clone();
    let Geometry::Built(sphere) = &scene.objects[0].geometry else { unreachable!() };
    swapped.objects[3].geometry = Geometry::Built(SharedMesh::new(sphere.mesh().clone()).unwrap());
    let report = gpu.renderer.update(&mut uploaded, &swapped).unwrap();
    assert_eq!((report.meshes_uploaded, report.meshes_released), (1, 0), "{report:?}");
    assert_eq!(uploaded.mesh_count(), 3);
    let report = gpu.renderer.update(&mut uploaded, &scene).unwrap();
    assert_eq!((report.meshes_uploaded, report.meshes_released), (0, 1), "{report:?}");
    let mut fresh = gpu.renderer.upload(&swapped, &ShadingModel::ALL).unwrap();
    gpu.renderer.update(&mut uploaded, &swapped).unwrap();
    for model in ShadingModel::ALL {
        let got = image(&mut gpu.renderer, &mut uploaded, &swapped, model);
        same(&got, &image(&mut gpu.renderer, &mut fresh, &swapped, model), &format!("{model:?}"));
    }
    drop((uploaded, fresh));
    gpu.finish();
}

#[test]
fn a_bad_built_mesh_is_refused_when_made_and_analytic_normals_on_one_in_words() {
    let good = vkshade::model::mesh::scene_meshes(&scene()).unwrap().remove(0);
    let mut bad = good.clone();
    bad.indices[4] = bad.positions.len() as u32;
    let error = SharedMesh::new(bad).unwrap_err().to_string();
    assert!(error.starts_with("scene: a built mesh (SharedMesh::new): "), "{error}");
    let mut scene = scene();
    scene.objects[0].geometry = Geometry::Built(SharedMesh::new(good.clone()).unwrap());
    scene.objects[0].normals = vkshade::NormalMode::Analytic;
    let error = scene.check().unwrap_err().to_string();
    assert!(error.contains("object[0].normals") && error.contains("analytic"), "{error}");
    // Without normals: Phong is refused with the reason, flat renders.
    let gpu = Gpu::new();
    let mut bare = good;
    bare.normals.clear();
    let mut scene = self::scene();
    scene.objects[0].geometry = Geometry::Built(SharedMesh::new(bare).unwrap());
    let error = gpu.renderer.upload(&scene, &[ShadingModel::Phong]).unwrap_err().to_string();
    assert!(error.contains("object[0]'s mesh has no vertex normals"), "{error}");
    assert!(gpu.renderer.upload(&scene, &[ShadingModel::Flat]).is_ok());
    gpu.finish();
}
