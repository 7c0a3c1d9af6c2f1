//! `vkshade bench --engine`, second part: what changing a scene's objects costs, and what
//! instances cost.
//!
//! - On the 261k-triangle sphere of the engine scene (and its floor): uploading the scene with
//!   a 2k-triangle sphere added, against `Renderer::update` adding that object to the upload
//!   and removing it again, in alternating rounds on one renderer.
//! - 1000 instances of one 2k-triangle sphere (one mesh, 1000 draws) against the same
//!   triangles merged into one mesh given in code (one draw), Phong at 512 x 512, frames in
//!   alternating rounds.
//! - The first frame after a new feature key (a spot light added to the engine scene at
//!   512 x 512) against the steady frame before it, with `background_compiles` off (the
//!   frame waits for the compile) and on (drawn with the uber pipeline meanwhile), in
//!   alternating rounds, each on a fresh renderer with no pipeline cache, so that every compile
//!   is real.
//!
//! Writes `engine-changes.csv` and a section of `engine.md`.

use std::time::Instant;

use glam::DVec3;

use super::table::{self, Column};
use super::Timing;
use vkshade::error::{Error, Result};
use vkshade::gpu::options::RenderOptions;
use vkshade::gpu::renderer::{Renderer, RendererDesc};
use vkshade::model::mesh::Mesh;
use vkshade::model::{
    ColorFormat, Light, Material, Object, RenderSettings, Scene, ShadingModel, Shape,
};

/// One measured case.
#[derive(Clone, Debug, PartialEq)]
pub struct ChangePoint {
    /// "upload again", "add an object", "remove it", "1000 instances", "one merged mesh".
    pub case: String,
    /// The triangles of the scene after the change (drawn, for the frames).
    pub triangles: u64,
    pub ms: Timing,
}

/// A sphere of about 2k triangles (46 segments, 23 rings).
fn small_sphere() -> Object {
    let shape = Shape::Sphere { radius: 0.4, segments: 46, rings: 23 };
    Object::shape(shape, Material { diffuse: DVec3::new(0.2, 0.5, 0.8), ..Material::default() })
}

fn timing(values: &[f64]) -> Result<Timing> {
    Timing::of(values).ok_or(Error::internal("no change was timed"))
}

fn ms_since(start: Instant) -> f64 {
    start.elapsed().as_secs_f64() * 1e3
}

/// Upload again, add, remove on `base`: `rounds` of each, alternating.
fn object_changes(
    renderer: &mut Renderer,
    base: &Scene,
    rounds: usize,
) -> Result<Vec<ChangePoint>> {
    let base = base.clone();
    let mut added = base.clone();
    let mut extra = small_sphere();
    extra.transform.translate = DVec3::new(1.6, 0.0, 0.5);
    added.objects.push(extra);
    let variants = [ShadingModel::Phong];
    let mut uploaded = renderer.upload(&base, &variants)?;
    let (mut again, mut add, mut remove) = (Vec::new(), Vec::new(), Vec::new());
    let mut added_triangles = 0;
    // A first round unmeasured: the allocator's first blocks.
    for round in 0..=rounds {
        let start = Instant::now();
        let fresh = renderer.upload(&added, &variants)?;
        let upload_ms = ms_since(start);
        added_triangles = fresh.triangle_count;
        drop(fresh);
        let start = Instant::now();
        let report = renderer.update(&mut uploaded, &added)?;
        let add_ms = ms_since(start);
        if report.meshes_uploaded != 1 {
            return Err(Error::internal("adding an object uploaded other meshes"));
        }
        let start = Instant::now();
        renderer.update(&mut uploaded, &base)?;
        let remove_ms = ms_since(start);
        if round > 0 {
            again.push(upload_ms);
            add.push(add_ms);
            remove.push(remove_ms);
        }
    }
    let triangles = uploaded.triangle_count;
    Ok(vec![
        ChangePoint {
            case: "upload again".into(),
            triangles: added_triangles,
            ms: timing(&again)?,
        },
        ChangePoint { case: "add an object".into(), triangles: added_triangles, ms: timing(&add)? },
        ChangePoint { case: "remove it".into(), triangles, ms: timing(&remove)? },
    ])
}

/// The instanced scene: 1000 small spheres on a 10 x 10 x 10 grid, a point and an ambient
/// light; and the same spheres' triangles as one mesh (its object at the origin).
fn instances() -> Result<(Scene, Scene, Mesh)> {
    let mut objects = Vec::with_capacity(1000);
    let mut offsets = Vec::with_capacity(1000);
    for k in 0..1000 {
        let at = DVec3::new((k % 10) as f64, ((k / 10) % 10) as f64, (k / 100) as f64);
        let offset = (at - DVec3::splat(4.5)) * 0.9;
        let mut object = small_sphere();
        object.transform.translate = offset;
        objects.push(object);
        offsets.push(offset.as_vec3());
    }
    let lights = vec![
        Light::ambient(DVec3::splat(0.1)),
        Light::point(DVec3::new(6.0, 8.0, 12.0), DVec3::splat(0.8), DVec3::ONE),
    ];
    let mut scene = Scene::new(lights, objects);
    (scene.output.width, scene.output.height) = (512, 512);
    scene.camera.eye = DVec3::new(9.0, 7.0, 14.0);
    let one = vkshade::model::mesh::scene_meshes(&Scene::new(Vec::new(), vec![small_sphere()]))?;
    let one = one.into_iter().next().ok_or(Error::internal("no sphere mesh"))?;
    let mut merged = Mesh::default();
    for offset in &offsets {
        let first = merged.positions.len() as u32;
        let moved = one.positions.iter().map(|p| (glam::Vec3::from(*p) + *offset).to_array());
        merged.positions.extend(moved);
        merged.normals.extend_from_slice(&one.normals);
        merged.indices.extend(one.indices.iter().map(|i| i + first));
    }
    let mut merged_scene = scene.clone();
    merged_scene.objects.truncate(1);
    merged_scene.objects[0].transform.translate = DVec3::ZERO;
    Ok((scene, merged_scene, merged))
}

/// 1000 instances against one merged mesh: `frames` of each in alternating rounds of 5.
fn instancing(renderer: &mut Renderer, frames: usize) -> Result<Vec<ChangePoint>> {
    let (scene, merged_scene, merged) = instances()?;
    let variants = [ShadingModel::Phong];
    let mut shared = renderer.upload(&scene, &variants)?;
    let mut one = renderer.upload_meshes(&merged_scene, vec![merged], &variants)?;
    if shared.mesh_count() != 1 || shared.triangle_count != one.triangle_count {
        return Err(Error::internal("the instances and the merged mesh differ"));
    }
    let mut settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
    settings.shading.model = ShadingModel::Phong;
    let mut pixels = vec![0u8; (settings.width * settings.height * 4) as usize];
    let (mut instanced, mut merged_ms) = (Vec::new(), Vec::new());
    let mut round = 0;
    while instanced.len() < frames {
        for (which, uploaded) in [(0, &mut shared), (1, &mut one)] {
            for _ in 0..5 {
                let start = Instant::now();
                let ticket = renderer.submit(uploaded, &settings)?;
                renderer.wait_into(ticket, &mut pixels)?;
                let ms = ms_since(start);
                // The first round warms up (pipelines, targets).
                if round > 0 {
                    if which == 0 {
                        instanced.push(ms)
                    } else {
                        merged_ms.push(ms)
                    }
                }
            }
        }
        round += 1;
    }
    let triangles = shared.triangle_count;
    Ok(vec![
        ChangePoint { case: "1000 instances".into(), triangles, ms: timing(&instanced)? },
        ChangePoint { case: "one merged mesh".into(), triangles, ms: timing(&merged_ms)? },
    ])
}

/// One round of the new key: a fresh renderer, the steady frame (median of 5 after the
/// pipelines, the uber one too, are built), then the frame after a spot light is added.
fn new_key_round(
    device: &Option<String>,
    base: &Scene,
    background: bool,
) -> Result<(f64, f64, u64)> {
    let options = RenderOptions { background_compiles: background, ..RenderOptions::default() };
    let desc = RendererDesc { device: device.clone(), options, ..RendererDesc::default() };
    let mut renderer = Renderer::new(&desc)?;
    let mut uploaded = renderer.upload(base, &[ShadingModel::Phong])?;
    let mut settings = RenderSettings::new(base, ColorFormat::Unorm8);
    settings.shading.model = ShadingModel::Phong;
    let mut pixels = vec![0u8; (settings.width * settings.height * 4) as usize];
    let mut frame = |renderer: &mut Renderer, uploaded: &mut vkshade::gpu::uploaded::GpuScene| {
        let start = Instant::now();
        let ticket = renderer.submit(uploaded, &settings)?;
        renderer.wait_into(ticket, &mut pixels)?;
        Ok::<f64, Error>(ms_since(start))
    };
    frame(&mut renderer, &mut uploaded)?;
    renderer.wait_for_compiles();
    let mut steady = Vec::new();
    for _ in 0..6 {
        steady.push(frame(&mut renderer, &mut uploaded)?);
    }
    let mut spotlit = base.clone();
    let spot = Light::spot(DVec3::new(-2.0, 3.0, 1.0), DVec3::new(0.6, -1.0, -0.3), 30.0, 8.0);
    spotlit.lights.push(spot);
    renderer.update(&mut uploaded, &spotlit)?;
    let first = frame(&mut renderer, &mut uploaded)?;
    // The first of the steady frames warms the targets up: left out.
    Ok((timing(&steady[1..])?.median, first, uploaded.triangle_count))
}

/// The first frame after a new feature key, compiled in the frame and in the background:
/// `rounds` of each, alternating, and the steady frame of all of them, on each of `scenes`
/// (a small and a dense engine scene: where the steady frame is short, a compile in the frame
/// shows most).
fn new_key(device: &Option<String>, scenes: &[Scene], rounds: usize) -> Result<Vec<ChangePoint>> {
    let mut points = Vec::new();
    for base in scenes {
        let (mut steady, mut waited, mut hidden) = (Vec::new(), Vec::new(), Vec::new());
        let mut triangles = 0;
        // Off, on, on, off, ...: neither gets the machine's drift alone.
        for round in 0..2 * rounds {
            let background = round % 4 == 1 || round % 4 == 2;
            let (steady_ms, first_ms, drawn) = new_key_round(device, base, background)?;
            triangles = drawn;
            steady.push(steady_ms);
            if background {
                hidden.push(first_ms)
            } else {
                waited.push(first_ms)
            }
        }
        points.extend([
            ChangePoint { case: STEADY.into(), triangles, ms: timing(&steady)? },
            ChangePoint { case: WAITED.into(), triangles, ms: timing(&waited)? },
            ChangePoint { case: HIDDEN.into(), triangles, ms: timing(&hidden)? },
        ]);
    }
    Ok(points)
}

pub(super) const STEADY: &str = "steady frame";
pub(super) const WAITED: &str = "new key, compiled in the frame";
pub(super) const HIDDEN: &str = "new key, background compiles";

/// Every part: the object changes on `base` (the engine scene) and the instances on
/// `renderer`, the new key on `key_scenes` on fresh renderers of `device`.
pub fn run(
    renderer: &mut Renderer,
    device: &Option<String>,
    (base, key_scenes): (&Scene, &[Scene]),
    rounds: usize,
    frames: usize,
) -> Result<Vec<ChangePoint>> {
    let mut points = object_changes(renderer, base, rounds)?;
    points.extend(instancing(renderer, frames)?);
    points.extend(new_key(device, key_scenes, rounds)?);
    Ok(points)
}

pub const CHANGE_COLUMNS: &[Column<ChangePoint>] = &[
    Column::both(("case", |p| p.case.clone()), ("case", |p| p.case.clone())),
    Column::both(
        ("triangles", |p| p.triangles.to_string()),
        ("triangles", |p| p.triangles.to_string()),
    ),
    Column::both(
        ("ms_median", |p| format!("{:.4}", p.ms.median)),
        ("ms", |p| format!("{:.2} ({:.2}-{:.2})", p.ms.median, p.ms.min, p.ms.max)),
    ),
    Column::csv(("ms_min", |p| format!("{:.4}", p.ms.min))),
    Column::csv(("ms_max", |p| format!("{:.4}", p.ms.max))),
];

/// The targets: adding and removing one object at most 0.2x uploading the scene again; 1000
/// instances at most 1.2x the merged mesh's frame; the first frame after a new key, with
/// background compiles, at most 3x the steady frame.
pub fn targets(points: &[ChangePoint]) -> Vec<(String, Option<bool>, String)> {
    let find = |case: &str, triangles: Option<u64>| {
        points.iter().find(|p| p.case == case && triangles.is_none_or(|t| p.triangles == t))
    };
    let mut pairs = vec![
        ("add an object", "upload again", None, 0.2, "adding a 2k-triangle object to the 261k-triangle scene through update: at most 0.2x uploading the scene again".to_string()),
        ("remove it", "upload again", None, 0.2, "removing it: at most 0.2x uploading the scene again".into()),
        ("1000 instances", "one merged mesh", None, 1.2, "1000 instances of one 2k-triangle mesh: at most 1.2x the frame of one merged mesh (512x512)".into()),
    ];
    let mut dense =
        points.iter().filter(|p| p.case == HIDDEN).map(|p| p.triangles).collect::<Vec<_>>();
    dense.dedup();
    if dense.is_empty() {
        dense.push(0);
    }
    for triangles in dense {
        pairs.push((HIDDEN, STEADY, Some(triangles), 3.0, format!("the first frame after a new feature key (a spot light added), with background compiles: at most 3x the steady frame ({triangles} triangles, 512x512)")));
    }
    let mut out = Vec::new();
    for (case, against, triangles, limit, name) in pairs {
        out.push(match (find(case, triangles), find(against, triangles)) {
            (Some(a), Some(b)) => {
                let ratio = a.ms.median / b.ms.median;
                (
                    name,
                    Some(ratio <= limit),
                    format!("{ratio:.3}x ({:.2} against {:.2} ms)", a.ms.median, b.ms.median),
                )
            }
            _ => (name, None, format!("needs the {case} and {against} points")),
        });
    }
    out
}

/// The section of `engine.md`.
pub fn markdown(points: &[ChangePoint], rounds: usize, frames: usize) -> String {
    let mut out = format!(
        "\n## Changing the objects, and instances\n\nMedians (min-max) of {rounds} alternating rounds of: uploading the scene with a 2k-triangle sphere added, adding it through `update`, removing it through `update`; and of {frames} frames each (alternating rounds of 5, Phong, 512x512) of 1000 instances of that sphere against one merged mesh of the same triangles; and of {rounds} rounds each, alternating, of the first frame after a spot light is added (a new feature key) to the engine scene of 64 and of 512 segments at 512x512, with the compile in the frame and with background compiles (the uber pipeline drawing it), each on a fresh renderer with no pipeline cache, beside the steady frame before it (the median of all {double} rounds).\n\n",
        double = 2 * rounds
    );
    out.push_str(&table::markdown(CHANGE_COLUMNS, points));
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(case: &str, ms: f64) -> ChangePoint {
        ChangePoint { case: case.into(), triangles: 1, ms: Timing::single(ms) }
    }

    #[test]
    fn the_targets_read_the_right_points() {
        let points = [
            point("upload again", 100.0),
            point("add an object", 10.0),
            point("remove it", 30.0),
            point("1000 instances", 12.0),
            point("one merged mesh", 10.0),
        ];
        let targets = targets(&points);
        assert_eq!(targets[0].1, Some(true), "10/100: {:?}", targets[0]);
        assert_eq!(targets[1].1, Some(false), "30/100 > 0.2: {:?}", targets[1]);
        assert!(targets[1].2.starts_with("0.300x"), "{:?}", targets[1]);
        assert_eq!(targets[2].1, Some(true), "12/10 = 1.2: {:?}", targets[2]);
        assert_eq!(super::targets(&points[..1])[0].1, None, "a missing point");
        // The new key's pairs, per scene: each against its own steady frame.
        let mut keyed = points.to_vec();
        for (triangles, steady, hidden) in [(10, 5.0, 14.0), (20, 50.0, 160.0)] {
            keyed.push(ChangePoint { triangles, ..point(STEADY, steady) });
            keyed.push(ChangePoint { triangles, ..point(HIDDEN, hidden) });
        }
        let targets = super::targets(&keyed);
        assert_eq!(targets.len(), 5, "{targets:?}");
        assert_eq!(targets[3].1, Some(true), "14/5 = 2.8: {:?}", targets[3]);
        assert!(targets[3].0.contains("(10 triangles"), "{:?}", targets[3]);
        assert_eq!(targets[4].1, Some(false), "160/50 = 3.2: {:?}", targets[4]);
        assert_eq!(super::targets(&points)[3].1, None, "no new-key points");
    }
}
