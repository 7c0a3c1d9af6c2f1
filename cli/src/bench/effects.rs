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
    pub specialized: Timing,
    pub uber: Timing,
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
    /// The scene's lights: their kind and count.
    pub kind: LightKind,
    pub lights: u32,
    pub model: ShadingModel,
    pub without: Timing,
    pub with: Timing,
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
fn timing(
    renderer: &mut Renderer,
    scene: &mut vkshade::gpu::uploaded::GpuScene,
    settings: &RenderSettings,
    frames: usize,
    warmup: usize,
) -> Result<Timing> {
    // Every frame redraws the shadow maps (they would be reused while nothing moves): this
    // measures what a frame in which the shadowed lights or objects move costs.
    let (_, wall, gpu, _) = super::measure(frames, warmup, || {
        scene.invalidate_shadows();
        renderer.render_with_stats(scene, settings)
    })?;
    Ok(gpu.unwrap_or(wall))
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
                let specialized = timing(&mut renderer, &mut uploaded, &settings, frames, warmup)?;
                let options = *renderer.options();
                renderer.set_options(vkshade::RenderOptions { uber: true, ..options });
                let uber = timing(&mut renderer, &mut uploaded, &settings, frames, warmup);
                renderer.set_options(options);
                let uber = uber?;
                points.push(EffectPoint { kind, lights: count, model, specialized, uber });
            }
        }
    }
    progress(total, total, "shadows");
    let mut shadows = Vec::new();
    for (kind, count) in [
        (LightKind::Directional, 1),
        (LightKind::Point, 1),
        (LightKind::Spot, 1),
        (LightKind::Spot, 4),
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
            let without_ms = timing(&mut renderer, &mut without, &settings, frames, warmup)?;
            let with_ms = timing(&mut renderer, &mut with, &settings, frames, warmup)?;
            shadows.push(ShadowPoint {
                kind,
                lights: count,
                model,
                without: without_ms,
                with: with_ms,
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

/// A light kind's name in the results' columns (`lights_directional`...).
fn kind_name(kind: LightKind) -> &'static str {
    match kind {
        LightKind::Directional => "directional",
        LightKind::Point => "point",
        LightKind::Spot => "spot",
        LightKind::Ambient => "ambient",
    }
}

/// The lights of a point in the Markdown and the plot: `4 spot`.
fn lights_label(kind: LightKind, count: u32) -> String {
    format!("{count} {}", kind_name(kind))
}

/// A plot's label of the lights: `16 dir.`, `4 spot`.
fn short_label(kind: LightKind, count: u32) -> String {
    let name = if kind == LightKind::Directional { "dir." } else { kind_name(kind) };
    format!("{count} {name}")
}

/// Specialized against uber: one column list for `effects.csv` and `effects.md`. The
/// columns share the vocabulary of `bench.csv` and `engine.csv`: `model`, `width`, `height`,
/// the lights as a count per kind.
const EFFECT_COLUMNS: &[Column<(EffectPoint, u32)>] = &[
    Column::csv(("lights_directional", |p| count_of(p.0.kind, p.0.lights, LightKind::Directional))),
    Column::csv(("lights_point", |p| count_of(p.0.kind, p.0.lights, LightKind::Point))),
    Column::csv(("lights_spot", |p| count_of(p.0.kind, p.0.lights, LightKind::Spot))),
    Column::markdown(("lights", |p| lights_label(p.0.kind, p.0.lights))),
    Column::both(
        ("model", |p| p.0.model.name().to_string()),
        ("variant", |p| format!("{:?}", p.0.model)),
    ),
    Column::csv(("width", |p| p.1.to_string())),
    Column::csv(("height", |p| p.1.to_string())),
    Column::both(
        ("specialized_ms", |p| format!("{:.4}", p.0.specialized.median)),
        ("specialized ms", |p| format!("{:.2}", p.0.specialized.median)),
    ),
    Column::both(
        ("uber_ms", |p| format!("{:.4}", p.0.uber.median)),
        ("uber ms", |p| format!("{:.2}", p.0.uber.median)),
    ),
    Column::csv(("specialized_ms_low", |p| format!("{:.4}", p.0.specialized.low))),
    Column::csv(("specialized_ms_high", |p| format!("{:.4}", p.0.specialized.high))),
    Column::csv(("uber_ms_low", |p| format!("{:.4}", p.0.uber.low))),
    Column::csv(("uber_ms_high", |p| format!("{:.4}", p.0.uber.high))),
    Column::both(
        ("uber_over_specialized", |p| format!("{:.3}", p.0.uber.median / p.0.specialized.median)),
        ("uber / specialized", |p| format!("{:.2}", p.0.uber.median / p.0.specialized.median)),
    ),
];

/// `count` where the point's lights are of `kind`, else 0.
fn count_of(kind: LightKind, count: u32, column: LightKind) -> String {
    if kind == column { count } else { 0 }.to_string()
}

/// What shadows cost: one column list for `effects_shadows.csv` and `effects.md`.
const SHADOW_COLUMNS: &[Column<(ShadowPoint, u32)>] = &[
    Column::csv(("lights_directional", |p| count_of(p.0.kind, p.0.lights, LightKind::Directional))),
    Column::csv(("lights_point", |p| count_of(p.0.kind, p.0.lights, LightKind::Point))),
    Column::csv(("lights_spot", |p| count_of(p.0.kind, p.0.lights, LightKind::Spot))),
    Column::markdown(("lights", |p| lights_label(p.0.kind, p.0.lights))),
    Column::both(
        ("model", |p| p.0.model.name().to_string()),
        ("variant", |p| format!("{:?}", p.0.model)),
    ),
    Column::csv(("width", |p| p.1.to_string())),
    Column::csv(("height", |p| p.1.to_string())),
    Column::both(
        ("without_ms", |p| format!("{:.4}", p.0.without.median)),
        ("without shadows ms", |p| format!("{:.2}", p.0.without.median)),
    ),
    Column::both(
        ("with_ms", |p| format!("{:.4}", p.0.with.median)),
        ("with shadows ms", |p| format!("{:.2}", p.0.with.median)),
    ),
    Column::csv(("without_ms_low", |p| format!("{:.4}", p.0.without.low))),
    Column::csv(("without_ms_high", |p| format!("{:.4}", p.0.without.high))),
    Column::csv(("with_ms_low", |p| format!("{:.4}", p.0.with.low))),
    Column::csv(("with_ms_high", |p| format!("{:.4}", p.0.with.high))),
    Column::both(
        ("with_over_without", |p| format!("{:.3}", p.0.with.median / p.0.without.median)),
        ("with / without", |p| format!("{:.2}", p.0.with.median / p.0.without.median)),
    ),
    Column::both(
        ("shadow_passes", |p| p.0.shadow_passes.to_string()),
        ("shadow passes", |p| p.0.shadow_passes.to_string()),
    ),
    Column::both(
        ("shadow_map_bytes", |p| p.0.shadow_map_bytes.to_string()),
        ("shadow-map MiB", |p| format!("{:.0}", p.0.shadow_map_bytes as f64 / (1u64 << 20) as f64)),
    ),
];

/// Each point with the report's size (its width and height).
fn sized<T: Clone>(points: &[T], size: u32) -> Vec<(T, u32)> {
    points.iter().map(|p| (p.clone(), size)).collect()
}

pub fn csv(report: &EffectsReport) -> String {
    let shared = super::report::machine_columns(&report.machine);
    table::csv_with(EFFECT_COLUMNS, &sized(&report.points, report.size), &shared)
}

pub fn shadows_csv(report: &EffectsReport) -> String {
    let shared = super::report::machine_columns(&report.machine);
    table::csv_with(SHADOW_COLUMNS, &sized(&report.shadows, report.size), &shared)
}

pub fn markdown(report: &EffectsReport) -> String {
    let m = &report.machine;
    let mut out = format!(
        "# vkshade bench --effects\n\n- Device: {} ({}), {}\n- CPU: {} ({} cores)\n{}\n- {s}x{s}, 8-bit target; GPU ms (wall where no timestamps), medians\n\n",
        m.device, m.driver, m.api, m.cpu, m.cores, super::report::run_line(m), s = report.size
    );
    out.push_str("## Specialized against uber\n\n");
    out.push_str(&table::markdown(EFFECT_COLUMNS, &sized(&report.points, report.size)));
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
    out.push_str(&table::markdown(SHADOW_COLUMNS, &sized(&report.shadows, report.size)));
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
    super::dots::plot(&panels(report), &dir.join("effects.png"))
}

/// effects.png: specialized against uber by lights, and shadows' cost by light set.
fn panels(report: &EffectsReport) -> Vec<super::dots::Panel> {
    use super::dots::Panel;
    // Each configuration: its lights, its variant, and its two timings with their names and
    // whether the marker is filled.
    type Pair = [(&'static str, Timing, bool); 2];
    let specialized: Vec<(LightKind, u32, ShadingModel, Pair)> = (report.points.iter())
        .map(|p| {
            (
                p.kind,
                p.lights,
                p.model,
                [("specialized", p.specialized, true), ("uber", p.uber, false)],
            )
        })
        .collect();
    let shadows: Vec<(LightKind, u32, ShadingModel, Pair)> = (report.shadows.iter())
        .map(|p| {
            (
                p.kind,
                p.lights,
                p.model,
                [("without", p.without, false), ("with shadows", p.with, true)],
            )
        })
        .collect();
    let panel = |title: String, x_desc: &str, rows: &[(LightKind, u32, ShadingModel, Pair)]| {
        use super::dots::{add, BLUE, GREEN, RED};
        let color = |model| match model {
            ShadingModel::Flat => RED,
            ShadingModel::Gouraud => GREEN,
            ShadingModel::Phong => BLUE,
        };
        let (mut categories, mut series): (Vec<String>, _) = (Vec::new(), Vec::new());
        for (kind, lights, model, pair) in rows {
            let label = short_label(*kind, *lights);
            let at = categories.iter().position(|c| *c == label).unwrap_or_else(|| {
                categories.push(label);
                categories.len() - 1
            });
            for (case, timing, filled) in pair {
                let name = format!("{model:?}, {case}");
                add(&mut series, name, (color(*model), *filled), (at, *timing));
            }
        }
        Panel { title, x_desc: x_desc.into(), categories, series }
    };
    vec![
        panel(
            format!("Specialized against uber pipelines, {0}x{0}", report.size),
            "the scene's lights",
            &specialized,
        ),
        panel(
            "What shadows cost (maps redrawn every frame)".into(),
            "the lights casting shadows",
            &shadows,
        ),
    ]
}
