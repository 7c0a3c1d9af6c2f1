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

/// The text the shared benchmark scenes' sphere script writes (make-sphere-obj, beside the
/// project in shared/bench-scenes): a UV sphere of
/// `segments` x `rings` quads as 2 triangles each, positions to 6 decimals.
fn sphere_obj(segments: usize, rings: usize) -> String {
    use std::f64::consts::PI;
    use std::fmt::Write;
    let mut text = String::new();
    for j in 0..=rings {
        let theta = PI * j as f64 / rings as f64;
        for i in 0..segments {
            let phi = 2.0 * PI * i as f64 / segments as f64;
            let (x, y, z) = (theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin());
            let _ = writeln!(text, "v {x:.6} {y:.6} {z:.6}");
        }
    }
    for j in 0..rings {
        for i in 0..segments {
            let a = j * segments + i + 1;
            let b = j * segments + (i + 1) % segments + 1;
            let _ = writeln!(
                text,
                "f {a} {} {}\nf {a} {} {b}",
                a + segments,
                b + segments,
                b + segments
            );
        }
    }
    text
}

/// Reading, checking and welding the 1M-triangle OBJ (39.5 MB) from memory: the part of
/// start to PNG that is the file's (`cargo bench --bench renderer -- obj_reading`).
fn obj_reading(c: &mut Criterion) {
    let text = sphere_obj(1024, 512);
    let mut group = c.benchmark_group("obj_reading");
    group.throughput(criterion::Throughput::Bytes(text.len() as u64));
    group.sample_size(10);
    let path = std::path::Path::new("sphere-1m.obj");
    group.bench_function("sphere_1m", |b| {
        b.iter(|| vkshade::model::mesh::parse_obj(text.as_bytes(), path).unwrap())
    });
    group.finish();
}

criterion_group!(benches, pipeline_creation, mesh_upload, render_and_readback, obj_reading);
criterion_main!(benches);
