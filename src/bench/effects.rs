//! `vkshade bench --effects`: what each effect costs. For 1 to 16 lights of each kind, the
//! pipeline specialized to the scene's feature key against the uber pipeline; and pipeline
//! creation cold (compiled), reused within the process, and from a loaded pipeline-cache
//! file; and a scene with and without shadows (directional, point and spot lights, each
//! variant).

use std::fmt::Write as _;
use std::path::Path;

use super::{Machine, Timing};
use crate::error::{Error, Result};
use crate::renderer::{ColorFormat, RenderSettings, Renderer, RendererDesc};
use crate::scene::{Light, LightKind, Material, Object, Scene, ShadingModel, Shape};
use glam::DVec3;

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
    scene: &mut crate::GpuScene,
    settings: &RenderSettings,
    frames: usize,
    warmup: usize,
) -> Result<f64> {
    let (_, wall, gpu, _) =
        super::measure(frames, warmup, || renderer.render_with_stats(scene, settings))?;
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
            let mut uploaded = renderer.upload(&scene)?;
            for &model in &models {
                progress(points.len(), total, &format!("{count} {kind:?} lights, {model:?}"));
                let mut settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
                (settings.width, settings.height, settings.shading.model) = (size, size, model);
                let specialized_ms =
                    median_ms(&mut renderer, &mut uploaded, &settings, frames, warmup)?;
                settings.uber = true;
                let uber_ms = median_ms(&mut renderer, &mut uploaded, &settings, frames, warmup)?;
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
        let mut without = renderer.upload(&plain)?;
        let mut with = renderer.upload(&shadowed)?;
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
    let uploaded = renderer.upload(&scene)?;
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
        Timing::of(&times).map(|t| t.median).ok_or_else(|| Error::setting("frames", "no timing"))
    };
    let cold = time(&mut renderer, true)?;
    let reused = time(&mut renderer, false)?;
    drop(uploaded);
    let _ = std::fs::remove_file(cache_folder.join("pipelines.bin"));
    let mut writer = Renderer::new(&RendererDesc {
        pipeline_cache: Some(cache_folder.to_path_buf()),
        ..desc.clone()
    })?;
    let up = writer.upload(&scene)?;
    writer.prepare(&up, &settings)?;
    drop(up);
    writer.save_pipeline_cache()?;
    drop(writer);
    let mut reader = Renderer::new(&RendererDesc {
        pipeline_cache: Some(cache_folder.to_path_buf()),
        ..desc.clone()
    })?;
    let up = reader.upload(&scene)?;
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

pub fn csv(report: &EffectsReport) -> String {
    let mut out = String::from("kind,lights,model,specialized_ms,uber_ms,uber_over_specialized\n");
    for p in &report.points {
        let _ = writeln!(
            out,
            "{:?},{},{:?},{:.4},{:.4},{:.3}",
            p.kind,
            p.lights,
            p.model,
            p.specialized_ms,
            p.uber_ms,
            p.uber_ms / p.specialized_ms
        );
    }
    out
}

pub fn shadows_csv(report: &EffectsReport) -> String {
    let mut out = String::from(
        "lights,model,without_ms,with_ms,with_over_without,shadow_passes,shadow_map_bytes\n",
    );
    for p in &report.shadows {
        let _ = writeln!(
            out,
            "{},{:?},{:.4},{:.4},{:.3},{},{}",
            p.lights,
            p.model,
            p.without_ms,
            p.with_ms,
            p.with_ms / p.without_ms,
            p.shadow_passes,
            p.shadow_map_bytes
        );
    }
    out
}

pub fn markdown(report: &EffectsReport) -> String {
    let m = &report.machine;
    let mut out = format!(
        "# vkshade bench --effects\n\n- Device: {} ({}), {}\n- CPU: {} ({} cores)\n- {s}x{s}, 8-bit target; GPU ms (wall where no timestamps), medians\n\n",
        m.device, m.driver, m.api, m.cpu, m.cores, s = report.size
    );
    out.push_str("## Specialized against uber\n\n| lights | variant | specialized ms | uber ms | uber / specialized |\n|---|---|---|---|---|\n");
    for p in &report.points {
        let _ = writeln!(
            out,
            "| {} {:?} | {:?} | {:.2} | {:.2} | {:.2} |",
            p.lights,
            p.kind,
            p.model,
            p.specialized_ms,
            p.uber_ms,
            p.uber_ms / p.specialized_ms
        );
    }
    out.push_str("\n## Pipeline creation (Phong, 4 point lights)\n\n| case | ms |\n|---|---|\n");
    for (what, ms) in &report.creation.rows {
        let _ = writeln!(out, "| {what} | {ms:.2} |");
    }
    if let Some(bytes) = report.creation.cache_file_bytes {
        let _ = writeln!(out, "\nThe cache file holds {bytes} bytes (a header is 32).");
    }
    let size = crate::shadow::SHADOW_MAP_SIZE;
    let _ = write!(
        out,
        "\n## Shadows ({size}x{size} maps, one depth pass per layer per frame: six for a point light)\n\n| lights | variant | without shadows ms | with shadows ms | with / without | shadow passes | shadow-map MiB |\n|---|---|---|---|---|---|---|\n"
    );
    for p in &report.shadows {
        let _ = writeln!(
            out,
            "| {} | {:?} | {:.2} | {:.2} | {:.2} | {} | {:.0} |",
            p.lights,
            p.model,
            p.without_ms,
            p.with_ms,
            p.with_ms / p.without_ms,
            p.shadow_passes,
            p.shadow_map_bytes as f64 / (1u64 << 20) as f64
        );
    }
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
