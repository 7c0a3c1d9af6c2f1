//! `vkshade bench --engine`: what an engine's frame costs. A sphere of 4k or 261k triangles
//! on a floor, a point and an ambient light:
//!
//! - at 1024 x 1024, the per-frame time (submit to pixels in memory) with only the camera
//!   moving, and with the point light and the sphere's transform also changing every frame
//!   (`Renderer::update`, no re-upload); the two are measured in alternating rounds;
//! - at 512 x 512, a loop of moving-light frames with 1, 2 and 3 frames in flight, each
//!   image read into a buffer the loop owns: frames per second and the gain over 1.
//!
//! Then what changing the objects and instancing cost (`bench::changes`).
//!
//! Writes `engine.csv`, `engine-changes.csv` and `engine.md`.

use std::collections::VecDeque;
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use glam::DVec3;

use super::table::{self, Column};
use super::{Machine, Timing};
use vkshade::error::{Error, Result};
use vkshade::gpu::renderer::{Renderer, RendererDesc};
use vkshade::gpu::uploaded::GpuScene;
use vkshade::model::{
    ColorFormat, Light, Material, Object, RenderSettings, Scene, ShadingModel, Shape,
};

/// One measured configuration.
#[derive(Clone, Debug, PartialEq)]
pub struct EnginePoint {
    pub triangles: u64,
    pub size: u32,
    /// "camera only", "lights and transforms", or "N in flight".
    pub case: String,
    pub frames_in_flight: u32,
    /// Per frame (for the loops, elapsed / frames).
    pub frame_ms: Timing,
    pub frames_per_second: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct EngineReport {
    pub machine: Machine,
    pub frames: usize,
    pub points: Vec<EnginePoint>,
    /// Changing the objects, and instances (`bench::changes`).
    pub changes: Vec<super::changes::ChangePoint>,
    /// The rounds of the object changes.
    pub change_rounds: usize,
}

/// The scene: a sphere of `segments` x `segments / 2` on a floor.
pub fn engine_scene(segments: u32, size: u32) -> Scene {
    let sphere = Object::shape(
        Shape::Sphere { radius: 1.0, segments, rings: segments / 2 },
        Material::default(),
    );
    let mut floor = Object::shape(
        Shape::Plane { size: [8.0, 8.0], subdivisions: 1 },
        Material { specular: DVec3::ZERO, ..Material::default() },
    );
    floor.transform.translate = DVec3::new(0.0, -1.2, 0.0);
    let mut scene = Scene::new(
        vec![
            Light::ambient(DVec3::splat(0.1)),
            Light::point(DVec3::new(2.0, 3.0, 2.0), DVec3::splat(0.8), DVec3::ONE),
        ],
        vec![sphere, floor],
    );
    (scene.output.width, scene.output.height) = (size, size);
    scene.camera.eye = DVec3::new(0.0, 1.5, 4.5);
    scene
}

/// Frame k's camera, light and sphere transform.
fn animate(base: &Scene, settings: &mut RenderSettings, scene: &mut Scene, k: usize, lights: bool) {
    let t = k as f64 / 30.0;
    settings.camera.eye = DVec3::new(4.5 * (0.3 * t).sin(), 1.5, 4.5 * (0.3 * t).cos());
    if lights {
        scene.lights[1].position = DVec3::new(3.0 * t.cos(), 3.0, 3.0 * t.sin());
        scene.objects[0].transform.rotate = DVec3::new(0.0, 10.0 * t, 0.0);
        scene.objects[0].transform.translate =
            base.objects[0].transform.translate + DVec3::new(0.0, 0.1 * t.sin(), 0.0);
    }
}

fn timing(values: &[f64]) -> Result<Timing> {
    Timing::of(values).ok_or(Error::internal("no frame was timed"))
}

/// Per-frame times of one synchronous frame each, the camera-only and the changing loop
/// alternating in rounds of `round` frames.
fn alternating(
    renderer: &mut Renderer,
    base: &Scene,
    uploaded: &mut GpuScene,
    frames: usize,
    warmup: usize,
) -> Result<(Vec<f64>, Vec<f64>)> {
    let mut settings = RenderSettings::new(base, ColorFormat::Unorm8);
    settings.shading.model = ShadingModel::Phong;
    let bytes = (settings.width * settings.height * 4) as usize;
    let mut pixels = vec![0u8; bytes];
    let mut scene = base.clone();
    let (mut camera_only, mut changing) = (Vec::new(), Vec::new());
    let round = 5;
    let mut k = 0;
    while camera_only.len() < frames || changing.len() < frames {
        for lights in [false, true] {
            for _ in 0..round {
                animate(base, &mut settings, &mut scene, k, lights);
                k += 1;
                let start = Instant::now();
                if lights {
                    renderer.update(uploaded, &scene)?;
                }
                let ticket = renderer.submit(uploaded, &settings)?;
                renderer.wait_into(ticket, &mut pixels)?;
                let ms = start.elapsed().as_secs_f64() * 1e3;
                if k > warmup {
                    if lights {
                        changing.push(ms)
                    } else {
                        camera_only.push(ms)
                    }
                }
            }
        }
    }
    Ok((camera_only, changing))
}

/// A loop of `frames` moving-light frames with `in_flight` frames in flight: elapsed ms.
fn in_flight_loop(
    scene: &Scene,
    frames: usize,
    in_flight: u32,
    device: Option<String>,
) -> Result<f64> {
    let desc = RendererDesc { device, frames_in_flight: in_flight, ..RendererDesc::default() };
    let mut renderer = Renderer::new(&desc)?;
    let mut uploaded = renderer.upload(scene, &[ShadingModel::Phong])?;
    let mut settings = RenderSettings::new(scene, ColorFormat::Unorm8);
    settings.shading.model = ShadingModel::Phong;
    let bytes = (settings.width * settings.height * 4) as usize;
    let mut buffers = vec![vec![0u8; bytes]; in_flight as usize];
    let mut current = scene.clone();
    let run = |renderer: &mut Renderer,
               uploaded: &mut GpuScene,
               current: &mut Scene,
               settings: &mut RenderSettings,
               buffers: &mut Vec<Vec<u8>>,
               count: usize|
     -> Result<()> {
        let mut pending = VecDeque::new();
        for k in 0..count {
            animate(scene, settings, current, k, true);
            renderer.update(uploaded, current)?;
            pending.push_back((k, renderer.submit(uploaded, settings)?));
            if pending.len() == in_flight as usize {
                if let Some((done, ticket)) = pending.pop_front() {
                    let slots = buffers.len();
                    renderer.wait_into(ticket, &mut buffers[done % slots])?;
                }
            }
        }
        while let Some((done, ticket)) = pending.pop_front() {
            let slots = buffers.len();
            renderer.wait_into(ticket, &mut buffers[done % slots])?;
        }
        Ok(())
    };
    // Warm up: pipelines and the allocator's first blocks.
    run(&mut renderer, &mut uploaded, &mut current, &mut settings, &mut buffers, 10)?;
    let start = Instant::now();
    run(&mut renderer, &mut uploaded, &mut current, &mut settings, &mut buffers, frames)?;
    Ok(start.elapsed().as_secs_f64() * 1e3)
}

pub fn run(
    device: Option<String>,
    frames: usize,
    loop_frames: usize,
    progress: &mut dyn FnMut(usize, usize, &str),
) -> Result<EngineReport> {
    let frames = frames.max(10);
    let desc = RendererDesc { device: device.clone(), ..RendererDesc::default() };
    let mut renderer = Renderer::new(&desc)?;
    let machine = Machine::of(&renderer);
    let mut points = Vec::new();
    // Progress in frames weighted by their pixels (a 1024² frame counts 4, a 512² one 1), so
    // that the time left follows the work: in steps, a 200 s step after a short one was
    // said to need 11 s.
    let (timed, looped, changing) = (2 * (frames + 5) * 4, loop_frames, 10 * frames);
    let total = 2 * (timed + 9 * looped) + changing;
    let mut done = 0;
    for segments in [64u32, 512] {
        progress(done, total, &format!("{segments} segments, 1024x1024"));
        let scene = engine_scene(segments, 1024);
        let mut uploaded = renderer.upload(&scene, &[ShadingModel::Phong])?;
        let triangles = uploaded.triangle_count;
        let (camera_only, changing) = alternating(&mut renderer, &scene, &mut uploaded, frames, 5)?;
        for (case, times) in [("camera only", camera_only), ("lights and transforms", changing)] {
            let frame_ms = timing(&times)?;
            points.push(EnginePoint {
                triangles,
                size: 1024,
                case: case.into(),
                frames_in_flight: 1,
                frames_per_second: 1e3 / frame_ms.median,
                frame_ms,
            });
        }
        drop(uploaded);
        done += timed;
        progress(done, total, &format!("{segments} segments, frames in flight"));
        let scene = engine_scene(segments, 512);
        let triangles_512 = triangles;
        // Alternate the in-flight counts over three rounds; the median of each.
        let mut elapsed: [Vec<f64>; 3] = Default::default();
        for _ in 0..3 {
            for (i, in_flight) in [1u32, 2, 3].into_iter().enumerate() {
                elapsed[i].push(in_flight_loop(&scene, loop_frames, in_flight, device.clone())?);
                done += looped;
                progress(done, total, &format!("{segments} segments, {in_flight} in flight"));
            }
        }
        for (i, in_flight) in [1u32, 2, 3].into_iter().enumerate() {
            let per_frame: Vec<f64> = elapsed[i].iter().map(|ms| ms / loop_frames as f64).collect();
            let frame_ms = timing(&per_frame)?;
            points.push(EnginePoint {
                triangles: triangles_512,
                size: 512,
                case: format!("{in_flight} in flight"),
                frames_in_flight: in_flight,
                frames_per_second: 1e3 / frame_ms.median,
                frame_ms,
            });
        }
    }
    progress(done, total, "changing the objects, instances");
    let change_rounds = 10;
    let base = engine_scene(512, 512);
    let changes = super::changes::run(
        &mut renderer,
        &device,
        (&base, &[engine_scene(64, 512), engine_scene(512, 512)]),
        change_rounds,
        frames,
    )?;
    progress(total, total, "done");
    Ok(EngineReport { machine, frames, points, changes, change_rounds })
}

const ENGINE_COLUMNS: &[Column<EnginePoint>] = &[
    Column::both(
        ("triangles", |p| p.triangles.to_string()),
        ("triangles", |p| p.triangles.to_string()),
    ),
    Column::csv(("width", |p| p.size.to_string())),
    Column::csv(("height", |p| p.size.to_string())),
    Column::markdown(("size", |p| format!("{0}x{0}", p.size))),
    Column::both(("case", |p| p.case.clone()), ("case", |p| p.case.clone())),
    Column::csv(("frames_in_flight", |p| p.frames_in_flight.to_string())),
    Column::both(
        ("frame_ms_median", |p| format!("{:.4}", p.frame_ms.median)),
        ("ms a frame", |p| {
            format!("{:.2} ({:.2}-{:.2})", p.frame_ms.median, p.frame_ms.min, p.frame_ms.max)
        }),
    ),
    Column::csv(("frame_ms_min", |p| format!("{:.4}", p.frame_ms.min))),
    Column::csv(("frame_ms_max", |p| format!("{:.4}", p.frame_ms.max))),
    Column::both(
        ("frames_per_second", |p| format!("{:.2}", p.frames_per_second)),
        ("frames/s", |p| format!("{:.1}", p.frames_per_second)),
    ),
];

/// The targets: a changing frame within 1.1x a camera-only frame at 261k triangles and
/// 1024 x 1024; two frames in flight at least 1.1x the frames per second of one at 512 x 512.
pub fn targets(report: &EngineReport) -> Vec<(String, Option<bool>, String)> {
    let find = |triangles_at_least: u64, size: u32, case: &str| {
        report
            .points
            .iter()
            .find(|p| p.triangles >= triangles_at_least && p.size == size && p.case == case)
    };
    let mut out = Vec::new();
    let (camera, changing) =
        (find(200_000, 1024, "camera only"), find(200_000, 1024, "lights and transforms"));
    out.push(match (camera, changing) {
        (Some(c), Some(l)) => {
            let ratio = l.frame_ms.median / c.frame_ms.median;
            (
                "a frame whose lights and transforms changed: at most 1.1x a camera-only frame (261k triangles, 1024x1024)".to_string(),
                Some(ratio <= 1.1),
                format!("{ratio:.3}x ({:.2} against {:.2} ms)", l.frame_ms.median, c.frame_ms.median),
            )
        }
        _ => ("lights and transforms against camera only".into(), None, "needs both the camera-only and the lights-and-transforms points".into()),
    });
    for triangles in [0u64, 200_000] {
        let (one, two) = (find(triangles, 512, "1 in flight"), find(triangles, 512, "2 in flight"));
        if let (Some(one), Some(two)) = (one, two) {
            let gain = two.frames_per_second / one.frames_per_second;
            out.push((
                format!("two frames in flight: at least 1.1x the frames/s of one ({} triangles, 512x512)", two.triangles),
                Some(gain >= 1.1),
                format!("{gain:.3}x ({:.1} against {:.1} frames/s)", two.frames_per_second, one.frames_per_second),
            ));
        }
    }
    out.extend(super::changes::targets(&report.changes));
    out
}

pub fn markdown(report: &EngineReport) -> String {
    let m = &report.machine;
    let mut out = format!(
        "# vkshade bench --engine\n\n- Device: {} ({}), {}\n- CPU: {} ({} cores)\n{}\n- Phong; a frame is submit to pixels in the caller's buffer; 1024x1024 cases: {} frames each, camera-only and changing frames in alternating rounds of 5 after a warm-up; 512x512 loops: median of three alternating runs\n\n",
        m.device, m.driver, m.api, m.cpu, m.cores, super::report::run_line(m), report.frames
    );
    out.push_str(&table::markdown(ENGINE_COLUMNS, &report.points));
    if !report.changes.is_empty() {
        let (rounds, frames) = (report.change_rounds, report.frames);
        out.push_str(&super::changes::markdown(&report.changes, rounds, frames));
    }
    out.push_str("\n## Targets\n\n");
    for (name, met, detail) in targets(report) {
        let status = match met {
            Some(true) => "met",
            Some(false) => "missed",
            None => "not measured",
        };
        let _ = writeln!(out, "- **{name}**: {status}: {detail}");
    }
    out
}

pub fn write_all(report: &EngineReport, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let shared = super::report::machine_columns(&report.machine);
    for (name, text) in [
        ("engine.csv", table::csv_with(ENGINE_COLUMNS, &report.points, &shared)),
        (
            "engine-changes.csv",
            table::csv_with(super::changes::CHANGE_COLUMNS, &report.changes, &shared),
        ),
        ("engine.md", markdown(report)),
    ] {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
    }
    super::dots::plot(&panels(report), &dir.join("engine.png"))
}

/// engine.png: the frame by case and mesh size, and what changing the objects costs.
fn panels(report: &EngineReport) -> Vec<super::dots::Panel> {
    use super::dots::{Panel, Series, BLUE, GREEN, ORANGE, PURPLE};
    let mut categories: Vec<String> = Vec::new();
    let mut series: Vec<Series> = Vec::new();
    let colors = [BLUE, ORANGE, GREEN, PURPLE];
    for p in &report.points {
        let label = format!("{0}x{0}", p.size);
        let at = categories.iter().position(|c| *c == p.case).unwrap_or_else(|| {
            categories.push(p.case.clone());
            categories.len() - 1
        });
        let name = format!("{} triangles at {label}", p.triangles);
        let next = series.iter().position(|s| s.name == name).unwrap_or(series.len());
        super::dots::add(&mut series, name, (colors[next % colors.len()], true), (at, p.frame_ms));
    }
    let frames = Panel {
        title: "An engine's frame".into(),
        x_desc: "what changes each frame, or frames in flight".into(),
        categories,
        series,
    };
    // The object changes and instances one series; the new key's cases one series per scene.
    use super::changes::{HIDDEN, STEADY, WAITED};
    let is_key = |case: &str| [STEADY, WAITED, HIDDEN].contains(&case);
    let (keyed, changed): (Vec<_>, Vec<_>) = report.changes.iter().partition(|c| is_key(&c.case));
    let categories: Vec<String> = changed.iter().map(|c| c.case.clone()).collect();
    let points = changed.iter().enumerate().map(|(k, c)| (k, c.ms)).collect();
    let changes = Panel {
        title: "Changing the objects (update) and instances".into(),
        x_desc: "the change".into(),
        categories,
        series: vec![Series {
            name: "the update, or a frame".into(),
            color: BLUE,
            filled: true,
            points,
        }],
    };
    let cases = [STEADY, WAITED, HIDDEN];
    let mut series: Vec<Series> = Vec::new();
    for c in &keyed {
        let name = format!("{} triangles at 512x512", c.triangles);
        let next = series.iter().position(|s| s.name == name).unwrap_or(series.len());
        let at = cases.iter().position(|k| *k == c.case).unwrap_or(0);
        super::dots::add(&mut series, name, (colors[next % colors.len()], true), (at, c.ms));
    }
    let key = Panel {
        title: "The first frame after a new feature key".into(),
        x_desc: "the frame (a spot light added; fresh renderers, no pipeline cache)".into(),
        categories: cases.iter().map(|c| c.to_string()).collect(),
        series,
    };
    vec![frames, changes, key]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(triangles: u64, size: u32, case: &str, ms: f64) -> EnginePoint {
        EnginePoint {
            triangles,
            size,
            case: case.into(),
            frames_in_flight: 1,
            frame_ms: Timing::single(ms),
            frames_per_second: 1e3 / ms,
        }
    }

    #[test]
    fn the_targets_read_the_right_points() {
        let machine = Machine {
            device: "d".into(),
            driver: "v".into(),
            api: "1.3".into(),
            cpu: "c".into(),
            cores: 2,
        };
        let report = EngineReport {
            machine,
            frames: 30,
            points: vec![
                point(261_122, 1024, "camera only", 40.0),
                point(261_122, 1024, "lights and transforms", 45.0),
                point(261_122, 512, "1 in flight", 30.0),
                point(261_122, 512, "2 in flight", 25.0),
            ],
            changes: Vec::new(),
            change_rounds: 0,
        };
        let targets = targets(&report);
        assert_eq!(targets[0].1, Some(false), "45/40 = 1.125 > 1.1: {:?}", targets[0]);
        assert!(targets[0].2.starts_with("1.125x"));
        assert_eq!(targets[1].1, Some(true), "30/25 = 1.2: {:?}", targets[1]);
        assert!(markdown(&report)
            .contains("| 261122 | 1024x1024 | camera only | 40.00 (40.00-40.00) | 25.0 |"));
    }
}
