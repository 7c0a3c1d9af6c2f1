//! `vkshade bench`: what accuracy costs in time.
//!
//! Sweeps shading variant x specular model x tessellation x MSAA samples x image size over a
//! set of scenes. For each point it times repeated frames after a warm-up (GPU time from
//! timestamps, wall time for render plus readback; the median and its interval, `timing`),
//! counts triangles and fragments, and measures the error against the exact, anti-aliased
//! truth of `crate::cpu::reference`. On the same device, size, format and sample count it
//! times the physical floor (clear, two screen-covering triangles, readback), and every point
//! is also reported as a multiple of it. vkshade-cli's `bench::report` writes the CSV,
//! Markdown and plot.

use std::collections::HashMap;

mod timing;
pub use timing::{Timing, MIN_FRAMES, MIN_WARMUP, SETTLED};

use crate::cpu::metrics;
use crate::cpu::reference::{self, ReferenceOptions};
use crate::error::{Error, Result};
use crate::gpu::options::RenderOptions;
use crate::gpu::renderer::Renderer;
use crate::model::scene::{Geometry, Scene, ShadingModel, Shape, SpecularModel};
use crate::model::texture::TextureFilter;
use crate::model::{ColorFormat, Pixels, RenderSettings, RenderedImage};

#[derive(Clone, Debug)]
pub struct BenchSpec {
    /// (name, scene)
    pub scenes: Vec<(String, Scene)>,
    pub models: Vec<ShadingModel>,
    pub speculars: Vec<SpecularModel>,
    /// Segments of every sphere, torus and cylinder (rings: half as many). Ignored for
    /// scenes without procedural shapes.
    pub tessellations: Vec<u32>,
    pub samples: Vec<u32>,
    pub sizes: Vec<(u32, u32)>,
    /// Texture filters, for scenes with texture maps (ignored for scenes without).
    pub filters: Vec<TextureFilter>,
    /// The mip levels trilinear and anisotropic filters read (`Shading::mip_levels`; None:
    /// the whole chain), each swept with each of those filters (nearest and bilinear read
    /// level 0, once).
    pub mip_levels: Vec<Option<u32>>,
    /// Timed frames a point has at least.
    pub frames: usize,
    /// How long a group of points (a scene at one tessellation, size and sample count) may
    /// go on past `frames` for its medians to settle (`SETTLED`).
    pub max_seconds: f64,
    pub warmup: usize,
    /// Each timed frame of the configurations (not the floor's) made this many times as
    /// long, by waiting after it (1: as it is): a slower candidate for testing the gates,
    /// never a measurement's own setting.
    pub slowdown: f64,
    /// The truth averages n x n samples per pixel.
    pub reference_samples_per_axis: u32,
    pub format: ColorFormat,
}

impl BenchSpec {
    /// The shipped defaults: the two procedural scenes, every variant and model, 8 to 1024
    /// segments, 1 and 4 samples, 512 and 1024 square.
    pub fn defaults() -> Result<BenchSpec> {
        let base = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets");
        let scenes = vec![
            (
                "sphere".to_string(),
                Scene::from_toml(
                    include_str!("../../assets/sphere_phong.toml"),
                    &base.join("sphere_phong.toml"),
                )?,
            ),
            (
                "shapes".to_string(),
                Scene::from_toml(
                    include_str!("../../assets/shapes.toml"),
                    &base.join("shapes.toml"),
                )?,
            ),
        ];
        Ok(BenchSpec {
            scenes,
            models: vec![ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong],
            speculars: vec![SpecularModel::Phong, SpecularModel::Blinn],
            tessellations: vec![8, 16, 32, 64, 128, 256, 512, 1024],
            samples: vec![1, 4],
            sizes: vec![(512, 512), (1024, 1024)],
            filters: TextureFilter::SWEPT.to_vec(),
            mip_levels: vec![None],
            frames: 10,
            max_seconds: 5.0,
            warmup: 2,
            slowdown: 1.0,
            reference_samples_per_axis: 4,
            format: ColorFormat::Unorm8,
        })
    }

    /// Each filter of the sweep with the mip levels it reads: a filter with mip levels once
    /// for each of `mip_levels`, the others once.
    pub fn filterings(&self) -> Vec<(TextureFilter, Option<u32>)> {
        let mut out = Vec::new();
        for &filter in &self.filters {
            match filter.reads_mips() {
                true => out.extend(self.mip_levels.iter().map(|&m| (filter, m))),
                false => out.push((filter, None)),
            }
        }
        out
    }

    pub fn point_count(&self) -> usize {
        let tessellations: usize = self
            .scenes
            .iter()
            .map(|(_, s)| {
                let filters = if textured(s) { self.filterings().len() } else { 1 };
                filters * if tessellable(s) { self.tessellations.len() } else { 1 }
            })
            .sum();
        tessellations
            * self.sizes.len()
            * self.samples.len()
            * self.speculars.len()
            * self.models.len()
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Floor {
    pub width: u32,
    pub height: u32,
    pub samples: u32,
    pub wall: Timing,
    pub gpu: Option<Timing>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Point {
    pub scene: String,
    pub model: ShadingModel,
    pub specular: SpecularModel,
    pub tessellation: Option<u32>,
    /// The texture filter, for a scene with texture maps.
    pub filter: Option<TextureFilter>,
    /// The mip levels it reads (`Shading::mip_levels`; None: all, or a filter without).
    pub mip_levels: Option<u32>,
    pub samples: u32,
    pub width: u32,
    pub height: u32,
    pub triangles: u64,
    pub fragments: Option<u64>,
    /// Vertex-shader invocations of a frame (shadow passes included), where counted.
    pub vertices: Option<u64>,
    pub wall: Timing,
    /// Every timed frame's wall time, in order.
    pub wall_samples: Vec<f64>,
    /// The group's time ran out before this point's median settled (`SETTLED`).
    pub capped: bool,
    pub gpu: Option<Timing>,
    pub floor_wall_ms: f64,
    /// Each timed round's wall time over the floor's of the same round: the median and its
    /// interval (what `--baseline` compares across runs).
    pub multiple: Timing,
    pub floor_gpu_ms: Option<f64>,
    pub rmse: f64,
    pub psnr: f64,
    /// Peak luminance error of the brightest highlight (negative: lost).
    pub highlight_error: f64,
    pub coverage_mismatch: f64,
    /// On the Pareto front of (time, RMSE) among the points of its scene and size.
    pub pareto: bool,
}

impl Point {
    /// The time a point is ranked by: GPU time where the device has timestamps, else wall.
    pub fn time_ms(&self) -> f64 {
        self.gpu.map_or(self.wall.median, |g| g.median)
    }

    pub fn floor_multiple(&self) -> f64 {
        self.wall.median / self.floor_wall_ms
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Machine {
    pub device: String,
    pub driver: String,
    pub api: String,
    pub cpu: String,
    pub cores: usize,
}

impl Machine {
    pub fn of(renderer: &Renderer) -> Machine {
        let info = renderer.info();
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|t| {
                t.lines()
                    .find(|l| l.starts_with("model name"))
                    .and_then(|l| l.split(':').nth(1))
                    .map(|s| s.trim().to_string())
            })
            .unwrap_or_else(|| std::env::consts::ARCH.to_string());
        Machine {
            device: info.name.clone(),
            driver: format!("{} ({})", info.driver_name, info.driver_info),
            api: format!(
                "Vulkan {}.{}.{}",
                ash::vk::api_version_major(info.api_version),
                ash::vk::api_version_minor(info.api_version),
                ash::vk::api_version_patch(info.api_version)
            ),
            cpu,
            cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct BenchReport {
    pub machine: Machine,
    pub format: ColorFormat,
    pub frames: usize,
    pub warmup: usize,
    pub floors: Vec<Floor>,
    pub points: Vec<Point>,
}

fn tessellable(scene: &Scene) -> bool {
    scene.objects.iter().any(|o| {
        matches!(
            o.geometry,
            Geometry::Shape(Shape::Sphere { .. } | Shape::Torus { .. } | Shape::Cylinder { .. })
        )
    })
}

/// The scene with every sphere, torus and cylinder at `segments` (rings half as many).
pub fn tessellate(scene: &Scene, segments: u32) -> Scene {
    let mut scene = scene.clone();
    for object in &mut scene.objects {
        if let Geometry::Shape(shape) = &mut object.geometry {
            match shape {
                Shape::Sphere { segments: s, rings, .. } => {
                    *s = segments.max(3);
                    *rings = (segments / 2).max(2);
                }
                Shape::Torus { segments: s, rings, .. } => {
                    *s = segments.max(3);
                    *rings = (segments / 2).max(3);
                }
                Shape::Cylinder { segments: s, .. } => *s = segments.max(3),
                Shape::Plane { .. } | Shape::Cube { .. } => {}
            }
        }
    }
    scene
}

/// What a user sees: the truth clamped to [0, 1] when the output is 8-bit.
fn as_output(truth: &RenderedImage, format: ColorFormat) -> RenderedImage {
    match (&truth.pixels, format) {
        (Pixels::Float32(values), ColorFormat::Unorm8) => RenderedImage {
            width: truth.width,
            height: truth.height,
            pixels: Pixels::Float32(values.iter().map(|v| v.clamp(0.0, 1.0)).collect()),
            depth: None,
        },
        _ => truth.clone(),
    }
}

/// Times `frame` after `warmup` untimed runs; the last image, wall and GPU timings,
/// invocations.
pub fn measure(
    frames: usize,
    warmup: usize,
    mut frame: impl FnMut() -> Result<(RenderedImage, crate::gpu::renderer::FrameStats)>,
) -> Result<Measured> {
    for _ in 0..warmup {
        frame()?;
    }
    let (mut wall, mut gpu, mut last, mut counts) =
        (Vec::new(), Vec::new(), None, Invocations::default());
    for _ in 0..frames.max(1) {
        let (image, stats) = frame()?;
        wall.push(stats.wall_ms);
        gpu.extend(stats.gpu_ms);
        counts = Invocations::of(&stats);
        last = Some(image);
    }
    let image = last.ok_or_else(|| Error::internal("no frame was rendered"))?;
    let wall = Timing::of(&wall).ok_or_else(|| Error::internal("no timing"))?;
    Ok((image, wall, Timing::of(&gpu), counts))
}

/// A frame's shader invocations, where the device counts them.
#[derive(Clone, Copy, Debug, Default)]
pub struct Invocations {
    pub fragments: Option<u64>,
    pub vertices: Option<u64>,
}

impl Invocations {
    fn of(stats: &crate::gpu::renderer::FrameStats) -> Invocations {
        Invocations { fragments: stats.fragments, vertices: stats.vertices }
    }
}

/// One configuration's frames in a round-robin measurement.
#[derive(Default)]
struct Frames {
    wall: Vec<f64>,
    gpu: Vec<f64>,
    counts: Invocations,
    last: Option<RenderedImage>,
}

impl Frames {
    /// A timed frame: its wall time (recorded without queries) and its image.
    fn record(&mut self, image: RenderedImage, stats: crate::gpu::renderer::FrameStats) {
        self.wall.push(stats.wall_ms);
        self.last = Some(image);
    }

    /// A frame with statistics: its GPU time and fragment count (its wall time, which the
    /// queries lengthen, is not used).
    fn record_statistics(&mut self, stats: crate::gpu::renderer::FrameStats) {
        self.gpu.extend(stats.gpu_ms);
        self.counts.fragments = stats.fragments.or(self.counts.fragments);
        self.counts.vertices = stats.vertices.or(self.counts.vertices);
    }

    fn finish(self) -> Result<Measured> {
        let image = self.last.ok_or_else(|| Error::internal("no frame was rendered"))?;
        let wall = Timing::of(&self.wall).ok_or_else(|| Error::internal("no timing"))?;
        Ok((image, wall, Timing::of(&self.gpu), self.counts))
    }

    fn settled(&self) -> bool {
        Timing::of(&self.wall).is_some_and(|t| t.settled())
    }
}

/// Frames with GPU timestamps and the fragment count after the timed ones, per configuration.
pub const STATISTICS_FRAMES: usize = 5;

/// Times the floor and every configuration of one group (one scene, tessellation, size and
/// sample count) round-robin: after `warmup` untimed rounds, each of `frames` rounds renders
/// the floor and each configuration once, starting one further along each round. On a
/// shared machine whose speed drifts, every configuration and its floor then see the same
/// conditions, so their ratios can be trusted more than their absolute times. The timed
/// frames record no queries (they would lengthen the frame); `STATISTICS_FRAMES` more rounds
/// with timestamps and the fragment count give the GPU times.
fn measure_group(
    renderer: &mut Renderer,
    scene: &mut crate::gpu::uploaded::GpuScene,
    floor: &RenderSettings,
    configs: &[RenderSettings],
    spec: &BenchSpec,
) -> Result<(FloorTiming, Vec<Group>)> {
    let count = configs.len() + 1;
    let mut all: Vec<Frames> = (0..count).map(|_| Frames::default()).collect();
    let options = *renderer.options();
    let (warmup, frames) = (spec.warmup, spec.frames.max(1));
    let mut started = None;
    let mut round = 0;
    // Timed rounds until each has `frames` and every median has settled, or the time is up;
    // then the statistics rounds.
    let mut statistics_left = STATISTICS_FRAMES;
    while statistics_left > 0 {
        let timed = round >= warmup;
        let enough = round >= warmup + frames;
        let time_up = started
            .is_some_and(|t: std::time::Instant| t.elapsed().as_secs_f64() >= spec.max_seconds);
        let statistics = enough && (time_up || all.iter().all(Frames::settled));
        if timed && started.is_none() {
            started = Some(std::time::Instant::now());
        }
        for k in 0..count {
            let which = (round + k) % count;
            let settings = if which == 0 { *floor } else { configs[which - 1] };
            renderer.set_options(RenderOptions { statistics, ..options });
            let (image, stats) = match which {
                0 => renderer.render_floor(&settings)?,
                _ => renderer.render_with_stats(scene, &settings)?,
            };
            if statistics {
                all[which].record_statistics(stats);
            } else if timed {
                // The floor is the device's, which a slower renderer does not slow.
                let slowdown = if which == 0 { 1.0 } else { spec.slowdown };
                all[which].record(image, slowed(stats, slowdown));
            }
        }
        statistics_left -= statistics as usize;
        round += 1;
    }
    renderer.set_options(options);
    // Each round's frame over the same round's floor frame: the multiple with its interval,
    // paired, so that a slow moment of the machine falls on both of a pair.
    let floor_frames = all[0].wall.clone();
    let mut results = all.into_iter().map(|frames| {
        let (samples, capped) = (frames.wall.clone(), !frames.settled());
        let ratios: Vec<f64> = samples.iter().zip(&floor_frames).map(|(w, f)| w / f).collect();
        let multiple = Timing::of(&ratios).ok_or_else(|| Error::internal("no floor frames"))?;
        frames.finish().map(|measured| (measured, samples, capped, multiple))
    });
    let ((_, wall, gpu, _), _, _, _) =
        results.next().ok_or_else(|| Error::internal("no floor frames"))??;
    Ok((FloorTiming { wall, gpu }, results.collect::<Result<Vec<_>>>()?))
}

/// `stats` of a frame made `slowdown` times as long: the wait is spent here, after the frame,
/// and its wall time is the frame's and the wait's as they took.
fn slowed(
    mut stats: crate::gpu::renderer::FrameStats,
    slowdown: f64,
) -> crate::gpu::renderer::FrameStats {
    if slowdown > 1.0 {
        let start = std::time::Instant::now();
        let wait = stats.wall_ms * (slowdown - 1.0) / 1e3;
        while start.elapsed().as_secs_f64() < wait {
            std::hint::spin_loop();
        }
        stats.wall_ms += start.elapsed().as_secs_f64() * 1e3;
    }
    stats
}

/// A configuration's measurement, its frames' wall times, whether its time ran out, and its
/// multiple of the floor round by round.
type Group = (Measured, Vec<f64>, bool, Timing);

/// A configuration's last image, wall and GPU timings, and fragment count.
pub type Measured = (RenderedImage, Timing, Option<Timing>, Invocations);

struct FloorTiming {
    wall: Timing,
    gpu: Option<Timing>,
}

/// Whether some object of the scene has texture maps (its own, or its OBJ's MTL's, which only
/// reading it tells: an OBJ with a material library counts).
fn textured(scene: &Scene) -> bool {
    scene.objects.iter().any(|o| {
        o.maps.is_some()
            || match &o.geometry {
                Geometry::Mesh(path) if o.use_file_materials => {
                    crate::model::mesh::obj_summary(path)
                        .is_ok_and(|s| !s.map_files().files.is_empty())
                }
                _ => false,
            }
    })
}

/// Runs the sweep. `progress(done, total, what)` is called before each group of points (a
/// scene at one tessellation, size and sample count, measured together: `measure_group`).
pub fn run(
    renderer: &mut Renderer,
    spec: &BenchSpec,
    progress: &mut dyn FnMut(usize, usize, &str),
) -> Result<BenchReport> {
    let total = spec.point_count();
    let mut done = 0;
    let mut floors: HashMap<(u32, u32, u32), Floor> = HashMap::new();
    let mut truths: HashMap<(String, u32, u32, SpecularModel), RenderedImage> = HashMap::new();
    let mut points = Vec::with_capacity(total);
    for (name, base) in &spec.scenes {
        let tessellations: Vec<Option<u32>> = if tessellable(base) {
            spec.tessellations.iter().map(|&t| Some(t)).collect()
        } else {
            vec![None]
        };
        for tessellation in tessellations {
            let scene = tessellation.map_or_else(|| base.clone(), |t| tessellate(base, t));
            let mut uploaded = renderer.upload(&scene, &crate::model::ShadingModel::ALL)?;
            let label = tessellation.map_or("mesh".to_string(), |t| format!("{t} segments"));
            for &(width, height) in &spec.sizes {
                for &samples in &spec.samples {
                    let mut settings = RenderSettings::new(&scene, spec.format);
                    (settings.width, settings.height, settings.samples) = (width, height, samples);
                    renderer.check(&settings)?;
                    let mut configs = Vec::new();
                    // A scene with maps: each filter, against one truth (the nearest texel
                    // at every sample: the texture averaged over each pixel).
                    let maps = textured(base);
                    let filters: Vec<Option<(TextureFilter, Option<u32>)>> = match maps {
                        true => spec.filterings().into_iter().map(Some).collect(),
                        false => vec![None],
                    };
                    for &specular in &spec.speculars {
                        settings.shading.specular = specular;
                        let key = (name.clone(), width, height, specular);
                        if let std::collections::hash_map::Entry::Vacant(slot) = truths.entry(key) {
                            progress(
                                done,
                                total,
                                &format!("{name}: the truth at {width}x{height} ({specular:?})"),
                            );
                            // The exact shapes carry no texture coordinates: a textured
                            // scene's truth is its tessellation's.
                            let options = ReferenceOptions {
                                samples_per_axis: spec.reference_samples_per_axis,
                                exact_shapes: !maps,
                            };
                            let mut truth_settings = settings;
                            truth_settings.shading.texture_filter = TextureFilter::Nearest;
                            let truth = reference::render(base, &truth_settings, &options)?;
                            slot.insert(as_output(&truth, spec.format));
                        }
                        for &model in &spec.models {
                            settings.shading.model = model;
                            for filter in &filters {
                                if let Some((filter, mip_levels)) = filter {
                                    settings.shading.texture_filter = *filter;
                                    settings.shading.mip_levels = *mip_levels;
                                }
                                configs.push(settings);
                            }
                        }
                    }
                    progress(done, total, &format!("{name} {label} x{samples} {width}x{height}"));
                    let (floor, measured) =
                        measure_group(renderer, &mut uploaded, &settings, &configs, spec)?;
                    floors.entry((width, height, samples)).or_insert_with(|| Floor {
                        width,
                        height,
                        samples,
                        wall: floor.wall,
                        gpu: floor.gpu,
                    });
                    for (config, measured) in configs.iter().zip(measured) {
                        let ((image, wall, gpu, counts), wall_samples, capped, multiple) = measured;
                        let key = (name.clone(), width, height, config.shading.specular);
                        let m = metrics::compare(&image, &truths[&key], Some(config.background))?;
                        points.push(Point {
                            scene: name.clone(),
                            model: config.shading.model,
                            specular: config.shading.specular,
                            tessellation,
                            filter: maps.then_some(config.shading.texture_filter),
                            mip_levels: config.shading.mip_levels.filter(|_| maps),
                            samples,
                            width,
                            height,
                            triangles: uploaded.triangle_count,
                            fragments: counts.fragments,
                            vertices: counts.vertices,
                            wall,
                            wall_samples,
                            capped,
                            gpu,
                            floor_wall_ms: floor.wall.median,
                            multiple,
                            floor_gpu_ms: floor.gpu.map(|g| g.median),
                            rmse: m.rmse,
                            psnr: m.psnr,
                            highlight_error: m.highlight.error,
                            coverage_mismatch: m.coverage_mismatch,
                            pareto: false,
                        });
                        done += 1;
                    }
                }
            }
        }
    }
    mark_pareto(&mut points);
    progress(done, total, "done");
    let mut floors: Vec<Floor> = floors.into_values().collect();
    floors.sort_by_key(|f| (f.width, f.height, f.samples));
    Ok(BenchReport {
        machine: Machine::of(renderer),
        format: spec.format,
        frames: spec.frames,
        warmup: spec.warmup,
        floors,
        points,
    })
}

/// Marks, per scene and size, the points no other point beats in both time and error.
pub fn mark_pareto(points: &mut [Point]) {
    let mut groups: HashMap<(String, u32, u32), Vec<usize>> = HashMap::new();
    for (i, p) in points.iter().enumerate() {
        groups.entry((p.scene.clone(), p.width, p.height)).or_default().push(i);
    }
    for indices in groups.values() {
        let mut order = indices.clone();
        order.sort_by(|&a, &b| {
            points[a]
                .time_ms()
                .total_cmp(&points[b].time_ms())
                .then(points[a].rmse.total_cmp(&points[b].rmse))
        });
        let mut best = f64::INFINITY;
        for i in order {
            if points[i].rmse < best {
                best = points[i].rmse;
                points[i].pareto = true;
            }
        }
    }
}

/// The cheapest measured configuration of `scene` whose RMSE is at most `max_error`.
pub fn cheapest_within(points: &[Point], max_error: f64) -> Option<&Point> {
    points.iter().filter(|p| p.rmse <= max_error).min_by(|a, b| a.time_ms().total_cmp(&b.time_ms()))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    fn point(time: f64, rmse: f64) -> Point {
        test_point(ShadingModel::Phong, 8, time, rmse)
    }

    /// A measured point with the given variant, tessellation, time and error (wall time only).
    pub(crate) fn test_point(
        model: ShadingModel,
        tessellation: u32,
        time: f64,
        rmse: f64,
    ) -> Point {
        Point {
            scene: "s".into(),
            model,
            specular: SpecularModel::Phong,
            tessellation: Some(tessellation),
            filter: None,
            mip_levels: None,
            samples: 1,
            width: 8,
            height: 8,
            triangles: 1,
            fragments: None,
            vertices: None,
            wall: Timing::single(time),
            wall_samples: vec![time],
            capped: false,
            gpu: None,
            floor_wall_ms: 1.0,
            multiple: Timing::single(time),
            floor_gpu_ms: None,
            rmse,
            psnr: 0.0,
            highlight_error: 0.0,
            coverage_mismatch: 0.0,
            pareto: false,
        }
    }

    #[test]
    fn pareto_front_and_cheapest() {
        let mut points = vec![
            point(1.0, 0.5),
            point(2.0, 0.2),
            point(3.0, 0.3),
            point(4.0, 0.1),
            point(5.0, 0.1),
        ];
        mark_pareto(&mut points);
        let front: Vec<bool> = points.iter().map(|p| p.pareto).collect();
        assert_eq!(front, [true, true, false, true, false]);
        assert_eq!(cheapest_within(&points, 0.25).map(|p| p.wall.median), Some(2.0));
        assert_eq!(cheapest_within(&points, 0.05), None);
    }

    #[test]
    fn timing_statistics() {
        let t = Timing::of(&[3.0, 1.0, 2.0, 10.0]).unwrap();
        assert_eq!((t.median, t.min, t.max), (2.5, 1.0, 10.0));
        assert_eq!(Timing::of(&[]), None);
    }

    #[test]
    fn tessellation_reaches_every_curved_shape() {
        let spec = BenchSpec::defaults().unwrap();
        let shapes = tessellate(&spec.scenes[1].1, 12);
        for object in &shapes.objects {
            match object.geometry {
                Geometry::Shape(Shape::Sphere { segments, rings, .. }) => {
                    assert_eq!((segments, rings), (12, 6))
                }
                Geometry::Shape(Shape::Torus { segments, rings, .. }) => {
                    assert_eq!((segments, rings), (12, 6))
                }
                Geometry::Shape(Shape::Cylinder { segments, .. }) => assert_eq!(segments, 12),
                _ => {}
            }
        }
        assert_eq!(spec.point_count(), 2 * 8 * 2 * 2 * 2 * 3);
    }
}
