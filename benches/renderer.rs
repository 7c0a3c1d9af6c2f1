//! Criterion benches for what a backend user pays: pipeline creation, mesh upload, and
//! render plus readback at a few sizes. `cargo bench`; on lavapipe unless a GPU is present.
//! (The accuracy/time sweep is `vkshade bench`.)
#![allow(clippy::unwrap_used, clippy::expect_used, reason = "benches fail by panicking")]

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::path::Path;
use vkshade::{ColorFormat, RenderSettings, Renderer, RendererDesc, Scene, ShadingModel};

fn sphere_scene() -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/sphere_phong.toml");
    Scene::load(path).expect("the shipped sphere scene")
}

fn renderer() -> Renderer {
    Renderer::new(&RendererDesc::default())
        .expect("a Vulkan device (lavapipe: mesa-vulkan-drivers)")
}

fn pipeline_creation(c: &mut Criterion) {
    let scene = sphere_scene();
    let mut renderer = renderer();
    let uploaded = renderer.upload(&scene, &vkshade::ShadingModel::ALL).unwrap();
    let mut group = c.benchmark_group("pipeline creation");
    for model in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
        let mut settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
        settings.shading.model = model;
        renderer.prepare(&uploaded, &settings).unwrap();
        group.bench_function(format!("{model:?}"), |b| {
            b.iter(|| {
                renderer.forget_pipelines();
                renderer.prepare(&uploaded, &settings).unwrap()
            })
        });
    }
    group.finish();
}

fn mesh_upload(c: &mut Criterion) {
    let renderer = renderer();
    let mut group = c.benchmark_group("mesh upload");
    group.sample_size(20);
    for segments in [64, 256, 1024] {
        let scene = vkshade::tools::bench::tessellate(&sphere_scene(), segments);
        let meshes = vkshade::model::mesh::scene_meshes(&scene).unwrap();
        let triangles = meshes[0].triangle_count();
        group.bench_with_input(
            BenchmarkId::new("sphere triangles", triangles),
            &meshes,
            |b, meshes| {
                b.iter(|| {
                    renderer.upload_meshes(&scene, meshes, &vkshade::ShadingModel::ALL).unwrap()
                })
            },
        );
    }
    group.finish();
}

fn render_and_readback(c: &mut Criterion) {
    let scene = vkshade::tools::bench::tessellate(&sphere_scene(), 64);
    let mut renderer = renderer();
    let mut uploaded = renderer.upload(&scene, &vkshade::ShadingModel::ALL).unwrap();
    let mut group = c.benchmark_group("render + readback");
    group.sample_size(20);
    for size in [256, 512, 1024] {
        for model in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
            let mut settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
            (settings.width, settings.height, settings.shading.model) = (size, size, model);
            renderer.prepare(&uploaded, &settings).unwrap();
            group.bench_function(
                BenchmarkId::new(format!("{model:?}"), format!("{size}x{size}")),
                |b| b.iter(|| renderer.render(&mut uploaded, &settings).unwrap()),
            );
        }
        let mut settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
        (settings.width, settings.height) = (size, size);
        group.bench_function(BenchmarkId::new("floor", format!("{size}x{size}")), |b| {
            b.iter(|| renderer.render_floor(&settings).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, pipeline_creation, mesh_upload, render_and_readback);
criterion_main!(benches);
