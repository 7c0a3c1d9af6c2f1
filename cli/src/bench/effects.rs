//! `vkshade bench --effects`: what each effect costs. For 1 to 16 lights of each kind, the
//! pipeline specialized to the scene's feature key against the uber pipeline; and pipeline
//! creation cold (compiled), reused within the process, and from a loaded pipeline-cache
//! file; and a scene with and without shadows (directional, point and spot lights, each
//! variant).

use std::fmt::Write as _;
use std::path::Path;

use super::table::{self, Column};
use super::{Machine, Timing};
use glam::DVec3;
use vkshade::error::{Error, Result};
use vkshade::gpu::renderer::{Renderer, RendererDesc};
use vkshade::model::scene::{Light, LightKind, Material, Object, Scene, ShadingModel, Shape};
use vkshade::model::{ColorFormat, RenderSettings};

#[derive(Clone, Debug, PartialEq)]
pub struct EffectPoint {
    pub kind: LightKind,
    pub lights: u32,
    pub model: ShadingModel,
    pub specialized_ms: f64,
    pub uber_ms: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Creation {
    /// (what, milliseconds)
    pub rows: Vec<(String, f64)>,
    pub cache_file_bytes: Option<u64>,
}

/// One variant's frame with the scene's lights casting shadows or not.
#[derive(Clone, Debug, PartialEq)]
pub struct ShadowPoint {
    pub lights: &'static str,
    pub model: ShadingModel,
    pub without_ms: f64,
    pub with_ms: f64,
    pub shadow_passes: u32,
    pub shadow_map_bytes: u64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct EffectsReport {
    pub machine: Machine,
    pub size: u32,
    pub points: Vec<EffectPoint>,
    pub creation: Creation,
    pub shadows: Vec<ShadowPoint>,
}

/// A sphere over a floor lit by `count` lights of `kind`, spread around it.
pub fn light_scene(kind: LightKind, count: u32) -> Scene {
    let lights = (0..count)
        .map(|i| {
            let a = std::f64::consts::TAU * i as f64 / count as f64;
            let at = DVec3::new(2.5 * a.cos(), 2.5, 2.5 * a.sin());
            let color = DVec3::splat(0.8 / count as f64);
            let mut light = match kind {
                LightKind::Directional => Light::directional(-at, color, color),
                LightKind::Spot => Light::spot(at, -at, 35.0, 4.0),
                _ => Light::point(at, color, color),
            };
            if kind == LightKind::Spot {
                (light.diffuse, light.specular) = (color, color);
            }
            if kind != LightKind::Directional {
                light.attenuation = DVec3::new(1.0, 0.05, 0.02);
            }
            light
        })
        .collect();
    let sphere =
        Object::shape(Shape::Sphere { radius: 1.0, segments: 64, rings: 32 }, Material::default());
    let mut floor = Object::shape(
        Shape::Plane { size: [6.0, 6.0], subdivisions: 8 },
        Material { specular: DVec3::splat(0.1), ..Material::default() },
    );
    floor.transform.translate = DVec3::new(0.0, -1.0, 0.0);
    Scene::new(lights, vec![sphere, floor])
}

/// The frame's median time: GPU where the device has timestamps, else wall.
fn median_ms(
    renderer: &mut Renderer,
    scene: &mut vkshade::gpu::uploaded::GpuScene,
    settings: &RenderSettings,
    frames: usize,
    warmup: usize,
) -> Result<f64> {
    // Every frame redraws the shadow maps (they would be reused while nothing moves): this
    // measures what a frame in which the shadowed lights or objects move costs.
    let (_, wall, gpu, _) = super::measure(frames, warmup, || {
        scene.invalidate_shadows();
        renderer.render_with_stats(scene, settings)
    })?;
    Ok(gpu.map_or(wall.median, |g| g.median))
}

pub fn run(
    desc: &RendererDesc,
    counts: &[u32],
    size: u32,
    frames: usize,
    warmup: usize,
    cache_folder: &Path,
    progress: &mut dyn FnMut(usize, usize, &str),
) -> Result<EffectsReport> {
    let mut renderer = Renderer::new(&RendererDesc { pipeline_cache: None, ..desc.clone() })?;
    let kinds = [LightKind::Directional, LightKind::Point, LightKind::Spot];
    let models = [ShadingModel::Gouraud, ShadingModel::Phong];
    let total = kinds.len() * counts.len() * models.len();
    let mut points = Vec::new();
    for &kind in &kinds {
        for &count in counts {
            let scene = light_scene(kind, count);
            let mut uploaded = renderer.upload(&scene, &vkshade::model::ShadingModel::ALL)?;
            for &model in &models {
                progress(points.len(), total, &format!("{count} {kind:?} lights, {model:?}"));
                let mut settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
                (settings.width, settings.height, settings.shading.model) = (size, size, model);
                let specialized_ms =
                    median_ms(&mut renderer, &mut uploaded, &settings, frames, warmup)?;
                let specialized = *renderer.options();
                renderer.set_options(vkshade::RenderOptions { uber: true, ..specialized });
                let uber_ms = median_ms(&mut renderer, &mut uploaded, &settings, frames, warmup);
                renderer.set_options(specialized);
                let uber_ms = uber_ms?;
                points.push(EffectPoint { kind, lights: count, model, specialized_ms, uber_ms });
            }
        }
    }
    progress(total, total, "shadows");
    let mut shadows = Vec::new();
    for (lights, kind, count) in [
        ("1 directional", LightKind::Directional, 1),
        ("1 point (6 faces)", LightKind::Point, 1),
        ("1 spot", LightKind::Spot, 1),
        ("4 spots", LightKind::Spot, 4),
    ] {
        let plain = light_scene(kind, count);
        let mut shadowed = plain.clone();
        for light in &mut shadowed.lights {
            light.shadows = true;
        }
        let mut without = renderer.upload(&plain, &vkshade::model::ShadingModel::ALL)?;
        let mut with = renderer.upload(&shadowed, &vkshade::model::ShadingModel::ALL)?;
        for model in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
            let mut settings = RenderSettings::new(&plain, ColorFormat::Unorm8);
            (settings.width, settings.height, settings.shading.model) = (size, size, model);
            let without_ms = median_ms(&mut renderer, &mut without, &settings, frames, warmup)?;
            let with_ms = median_ms(&mut renderer, &mut with, &settings, frames, warmup)?;
            shadows.push(ShadowPoint {
                lights,
                model,
                without_ms,
                with_ms,
                shadow_passes: with.shadow_map_count(),
                shadow_map_bytes: with.shadow_map_bytes(),
            });
        }
    }
    progress(total, total, "pipeline creation");
    // Pipeline creation: cold, reused in this process, and from a cache file a first
    // renderer saved (a second renderer loads it).
    let scene = light_scene(LightKind::Point, 4);
    let mut settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
    (settings.width, settings.height, settings.shading.model) = (size, size, ShadingModel::Phong);
    let uploaded = renderer.upload(&scene, &vkshade::model::ShadingModel::ALL)?;
    let time = |renderer: &mut Renderer, forget: bool| -> Result<f64> {
        let mut times = Vec::new();
        for _ in 0..5 {
            if forget {
                renderer.forget_pipelines();
            }
            let start = std::time::Instant::now();
            renderer.prepare(&uploaded, &settings)?;
            times.push(start.elapsed().as_secs_f64() * 1e3);
        }
        Timing::of(&times).map(|t| t.median).ok_or_else(|| Error::internal("no timing"))
    };
    let cold = time(&mut renderer, true)?;
    let reused = time(&mut renderer, false)?;
    drop(uploaded);
    let _ = std::fs::remove_file(cache_folder.join("pipelines.bin"));
    let mut writer = Renderer::new(&RendererDesc {
        pipeline_cache: Some(cache_folder.to_path_buf()),
        ..desc.clone()
    })?;
    let up = writer.upload(&scene, &vkshade::model::ShadingModel::ALL)?;
    writer.prepare(&up, &settings)?;
    drop(up);
    writer.save_pipeline_cache()?;
    drop(writer);
    let mut reader = Renderer::new(&RendererDesc {
        pipeline_cache: Some(cache_folder.to_path_buf()),
        ..desc.clone()
    })?;
    let up = reader.upload(&scene, &vkshade::model::ShadingModel::ALL)?;
    let start = std::time::Instant::now();
    reader.prepare(&up, &settings)?;
    let from_file = start.elapsed().as_secs_f64() * 1e3;
    let hit = reader.explanation().and_then(|e| e.from_cache);
    drop(up);
    let cache_file_bytes =
        std::fs::metadata(cache_folder.join("pipelines.bin")).ok().map(|m| m.len());
    let rows = vec![
        ("cold: compiled, nothing cached".to_string(), cold),
        ("reused: the same key again in this process".to_string(), reused),
        (
            format!(
                "first use after loading a cache file ({})",
                match hit {
                    Some(true) => "the driver reports a cache hit",
                    Some(false) => "the driver reports no hit",
                    None => "the driver gives no feedback",
                }
            ),
            from_file,
        ),
    ];
    Ok(EffectsReport {
        machine: Machine::of(&renderer),
        size,
        points,
        creation: Creation { rows, cache_file_bytes },
        shadows,
    })
}

/// Specialized against uber: one column list for `effects.csv` and `effects.md`.
const EFFECT_COLUMNS: &[Column<EffectPoint>] = &[
    Column::csv(("kind", |p| format!("{:?}", p.kind))),
    Column::both(
        ("lights", |p| p.lights.to_string()),
        ("lights", |p| format!("{} {:?}", p.lights, p.kind)),
    ),
    Column::both(
        ("model", |p| format!("{:?}", p.model)),
        ("variant", |p| format!("{:?}", p.model)),
    ),
    Column::both(
        ("specialized_ms", |p| format!("{:.4}", p.specialized_ms)),
        ("specialized ms", |p| format!("{:.2}", p.specialized_ms)),
    ),
    Column::both(
        ("uber_ms", |p| format!("{:.4}", p.uber_ms)),
        ("uber ms", |p| format!("{:.2}", p.uber_ms)),
    ),
    Column::both(
        ("uber_over_specialized", |p| format!("{:.3}", p.uber_ms / p.specialized_ms)),
        ("uber / specialized", |p| format!("{:.2}", p.uber_ms / p.specialized_ms)),
    ),
];

/// What shadows cost: one column list for `effects_shadows.csv` and `effects.md`.
const SHADOW_COLUMNS: &[Column<ShadowPoint>] = &[
    Column::both(("lights", |p| p.lights.to_string()), ("lights", |p| p.lights.to_string())),
    Column::both(
        ("model", |p| format!("{:?}", p.model)),
        ("variant", |p| format!("{:?}", p.model)),
    ),
    Column::both(
        ("without_ms", |p| format!("{:.4}", p.without_ms)),
        ("without shadows ms", |p| format!("{:.2}", p.without_ms)),
    ),
    Column::both(
        ("with_ms", |p| format!("{:.4}", p.with_ms)),
        ("with shadows ms", |p| format!("{:.2}", p.with_ms)),
    ),
    Column::both(
        ("with_over_without", |p| format!("{:.3}", p.with_ms / p.without_ms)),
        ("with / without", |p| format!("{:.2}", p.with_ms / p.without_ms)),
    ),
    Column::both(
        ("shadow_passes", |p| p.shadow_passes.to_string()),
        ("shadow passes", |p| p.shadow_passes.to_string()),
    ),
    Column::both(
        ("shadow_map_bytes", |p| p.shadow_map_bytes.to_string()),
        ("shadow-map MiB", |p| format!("{:.0}", p.shadow_map_bytes as f64 / (1u64 << 20) as f64)),
    ),
];

pub fn csv(report: &EffectsReport) -> String {
    table::csv(EFFECT_COLUMNS, &report.points)
}

pub fn shadows_csv(report: &EffectsReport) -> String {
    table::csv(SHADOW_COLUMNS, &report.shadows)
}

pub fn markdown(report: &EffectsReport) -> String {
    let m = &report.machine;
    let mut out = format!(
        "# vkshade bench --effects\n\n- Device: {} ({}), {}\n- CPU: {} ({} cores)\n- {s}x{s}, 8-bit target; GPU ms (wall where no timestamps), medians\n\n",
        m.device, m.driver, m.api, m.cpu, m.cores, s = report.size
    );
    out.push_str("## Specialized against uber\n\n");
    out.push_str(&table::markdown(EFFECT_COLUMNS, &report.points));
    out.push_str("\n## Pipeline creation (Phong, 4 point lights)\n\n| case | ms |\n|---|---|\n");
    for (what, ms) in &report.creation.rows {
        let _ = writeln!(out, "| {what} | {ms:.2} |");
    }
    if let Some(bytes) = report.creation.cache_file_bytes {
        let _ = writeln!(out, "\nThe cache file holds {bytes} bytes (a header is 32).");
    }
    let size = vkshade::model::scene::SHADOW_MAP_SIZE;
    let _ = write!(
        out,
        "\n## Shadows ({size}x{size} maps, one depth pass per layer per frame: six for a point light)\n\n"
    );
    out.push_str(&table::markdown(SHADOW_COLUMNS, &report.shadows));
    out
}

pub fn write_all(report: &EffectsReport, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    for (name, text) in [
        ("effects.csv", csv(report)),
        ("effects_shadows.csv", shadows_csv(report)),
        ("effects.md", markdown(report)),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
    }
    Ok(())
}
