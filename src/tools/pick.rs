//! `vkshade render --max-error E`: measure a scene's configurations (variant x tessellation x
//! sample count at the render's size) against the exact reference, and pick the cheapest whose
//! RMSE is within E, with a sentence that says why.

use super::bench::{self, BenchSpec, Point};
use crate::error::{Error, Result, Setting};
use crate::gpu::renderer::Renderer;
use crate::model::{RenderSettings, Scene, ShadingModel};

/// The tessellations `--max-error` measures.
pub const TESSELLATIONS: [u32; 7] = [8, 16, 32, 64, 128, 256, 512];

/// Bytes `--max-error`'s measurements take beyond the render's own, whatever the size: every
/// variant's pipelines, the reference's chunk of samples (`cpu::reference`), the metrics.
/// Measured on lavapipe with the sizes' slope below (256² to 1536²: 183-315 MB against an
/// estimate of 208-354 MB).
pub const MEASUREMENT_BYTES: u64 = 64 << 20;

/// The estimate of what `pick` takes for `scene` at `settings`: the render of the scene at
/// the sweep's finest tessellation (or its own, where that has more triangles) with every
/// variant and the sweep's most samples (`samples`, else 8), and the measurements: the f64
/// reference and the truth in f32 (16 bytes a pixel each), and an image a variant.
pub fn memory_estimate(
    scene: &Scene,
    settings: &RenderSettings,
    readback: crate::gpu::options::Readback,
    samples: Option<u32>,
) -> Result<crate::gpu::budget::MemoryEstimate> {
    use crate::gpu::budget::{MemoryEstimate, MemoryPart};
    let mut swept = *settings;
    swept.samples = samples.unwrap_or(8);
    let finest = TESSELLATIONS.iter().copied().max().unwrap_or(512);
    let own = MemoryEstimate::of(scene, &swept, readback, &ShadingModel::ALL)?;
    let tessellated = MemoryEstimate::of(
        &bench::tessellate(scene, finest),
        &swept,
        readback,
        &ShadingModel::ALL,
    )?;
    let mut estimate = if tessellated.total() > own.total() { tessellated } else { own };
    let pixels = settings.width as u64 * settings.height as u64;
    let per_pixel = 32 + ShadingModel::ALL.len() as u64 * settings.format.bytes_per_pixel();
    estimate.parts.push(MemoryPart {
        name: format!(
            "the --max-error measurements ({} x {}: the reference, the truth, an image a variant)",
            settings.width, settings.height
        ),
        bytes: MEASUREMENT_BYTES.saturating_add(pixels.saturating_mul(per_pixel)),
        per_frame_slot: false,
    });
    Ok(estimate)
}

/// What `--max-error` picked: the scene as it will be rendered (tessellated as picked), its
/// settings (variant and samples as picked), and why.
#[derive(Clone, Debug)]
pub struct Picked {
    pub scene: Scene,
    pub settings: RenderSettings,
    pub why: String,
}

/// What `--max-error` is asked: the variant or sample count the flags fix (None: swept), the
/// bound, and the folder that keeps the measurements (None: measured every time).
#[derive(Clone, Copy, Debug)]
pub struct Ask<'a> {
    pub shading: Option<ShadingModel>,
    pub samples: Option<u32>,
    pub max_error: f64,
    pub cache: Option<&'a std::path::Path>,
}

/// Measures the scene's configurations and picks the cheapest within `max_error`. `shading`
/// and `samples` fix the variant or the sample count instead of sweeping them (the flags
/// that set them).
pub fn pick(
    renderer: &mut Renderer,
    scene: &Scene,
    settings: &RenderSettings,
    ask: &Ask,
    progress: &mut dyn FnMut(usize, usize, &str),
) -> Result<Picked> {
    let (shading, samples, max_error, cache) = (ask.shading, ask.samples, ask.max_error, ask.cache);
    if !(max_error.is_finite() && max_error > 0.0) {
        return Err(Error::invalid(
            Setting::MaxError,
            format!("expected a positive RMSE, found {max_error}"),
        ));
    }
    let mut spec = BenchSpec::defaults()?;
    spec.scenes = vec![("scene".into(), scene.clone())];
    spec.models = match shading {
        Some(model) => vec![model],
        None => ShadingModel::ALL.to_vec(),
    };
    spec.speculars = vec![settings.shading.specular];
    spec.tessellations = TESSELLATIONS.to_vec();
    spec.samples = match samples {
        Some(n) => vec![n],
        None => renderer
            .sample_counts(settings.format)
            .into_iter()
            .filter(|n| [1, 2, 4, 8].contains(n))
            .collect(),
    };
    spec.sizes = vec![(settings.width, settings.height)];
    (spec.frames, spec.warmup, spec.format) = (3, 1, settings.format);
    // The measurements do not depend on the bound: kept per scene content, settings, device
    // and version, a second call on the same scene measures nothing.
    let key = cache_key(renderer, scene, settings, shading, samples)?;
    let cached = cache.and_then(|dir| {
        read_cache(&dir.join(format!("max-error-{key:016x}.txt")), &spec, settings)
    });
    let points = match cached {
        Some(points) => points,
        None => {
            let report = bench::run(renderer, &spec, progress)?;
            if let Some(dir) = cache {
                write_cache(dir, &format!("max-error-{key:016x}.txt"), &report.points);
            }
            report.points
        }
    };
    let (best, why) = choose(&points, max_error)?;
    let mut picked = *settings;
    picked.shading.model = best.model;
    picked.samples = best.samples;
    let scene = best.tessellation.map_or_else(|| scene.clone(), |t| bench::tessellate(scene, t));
    Ok(Picked { scene, settings: picked, why })
}

/// FNV-1a over what the measurements depend on: vkshade's version, the device and driver,
/// the scene as read (every value), the bytes of its meshes, and the settings.
fn cache_key(
    renderer: &Renderer,
    scene: &Scene,
    settings: &RenderSettings,
    shading: Option<ShadingModel>,
    samples: Option<u32>,
) -> Result<u64> {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            hash = (hash ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    };
    let info = renderer.info();
    eat(env!("CARGO_PKG_VERSION").as_bytes());
    eat(format!("{}|{}|{}", info.name, info.driver_name, info.driver_info).as_bytes());
    let mut scene = scene.clone();
    scene.source = Default::default();
    eat(format!("{scene:?}|{settings:?}|{shading:?}|{samples:?}").as_bytes());
    for object in &scene.objects {
        if let crate::model::scene::Geometry::Mesh(path) = &object.geometry {
            eat(&crate::files::read_regular(path, crate::files::MAX_MESH_BYTES, "mesh")?);
        }
    }
    Ok(hash)
}

/// The first line of a `--max-error` cache file: the format, then the points' count and the
/// FNV-1a checksum of the lines after it.
const CACHE_MAGIC: &str = "vkshade-max-error-cache 1";

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| (h ^ b as u64).wrapping_mul(0x0100_0000_01b3))
}

/// The measured points a cache file holds: "model tessellation samples time_ms rmse" a line,
/// under a header with their count and checksum. `None` (measured again) unless the file is
/// whole and every point one `spec` could have measured: a known model and sample count, a
/// tessellation of the sweep, a positive finite time, a finite RMSE of at least 0, no
/// configuration twice. A cut, edited or damaged file is never trusted.
fn read_cache(
    path: &std::path::Path,
    spec: &BenchSpec,
    settings: &RenderSettings,
) -> Option<Vec<Point>> {
    let bytes = crate::files::read_regular(path, 1 << 20, "cache").ok()?;
    let text = String::from_utf8(bytes).ok()?;
    let (header, body) = text.split_once('\n')?;
    let rest = header.strip_prefix(CACHE_MAGIC)?;
    let [count, checksum] = rest.split_whitespace().collect::<Vec<_>>()[..] else { return None };
    if u64::from_str_radix(checksum, 16).ok()? != fnv1a(body.as_bytes()) {
        return None;
    }
    let mut seen = std::collections::HashSet::new();
    let points: Option<Vec<Point>> = body
        .lines()
        .map(|line| {
            let w: Vec<&str> = line.split_whitespace().collect();
            let [model, tessellation, samples, time, rmse] = w.as_slice() else { return None };
            let model: ShadingModel = model.parse().ok()?;
            let tessellation = match *tessellation {
                "file" => None,
                t => Some(t.parse::<u32>().ok().filter(|t| spec.tessellations.contains(t))?),
            };
            let samples: u32 = samples.parse().ok()?;
            let (time, rmse): (f64, f64) = (time.parse().ok()?, rmse.parse().ok()?);
            let valid = spec.models.contains(&model)
                && spec.samples.contains(&samples)
                && time.is_finite()
                && time > 0.0
                && rmse.is_finite()
                && rmse >= 0.0
                && seen.insert((model, tessellation, samples));
            valid.then(|| Point {
                scene: "scene".into(),
                model,
                specular: settings.shading.specular,
                tessellation,
                filter: None,
                mip_levels: None,
                samples,
                width: settings.width,
                height: settings.height,
                triangles: 0,
                fragments: None,
                vertices: None,
                wall: bench::Timing::single(time),
                wall_samples: vec![time],
                capped: false,
                gpu: None,
                floor_wall_ms: 1.0,
                multiple: bench::Timing::single(time),
                floor_gpu_ms: None,
                rmse,
                psnr: 0.0,
                highlight_error: 0.0,
                coverage_mismatch: 0.0,
                pareto: false,
            })
        })
        .collect();
    points.filter(|p| !p.is_empty() && count.parse() == Ok(p.len()))
}

/// The cache file's text for `points`: the header, then a line a point.
fn cache_text(points: &[Point]) -> String {
    let body: String = points
        .iter()
        .map(|p| {
            let tessellation = p.tessellation.map_or("file".to_string(), |t| t.to_string());
            format!(
                "{} {tessellation} {} {:e} {:e}\n",
                p.model.name(),
                p.samples,
                p.time_ms(),
                p.rmse
            )
        })
        .collect();
    format!("{CACHE_MAGIC} {} {:016x}\n{body}", points.len(), fnv1a(body.as_bytes()))
}

/// Keeps the points for the next call, whole or not at all (a temporary file renamed over
/// it); a cache that cannot be written is skipped.
fn write_cache(dir: &std::path::Path, name: &str, points: &[Point]) {
    if std::fs::create_dir_all(dir).is_ok() {
        let _ = crate::cpu::image_file::write_atomically(
            &dir.join(name),
            cache_text(points).as_bytes(),
        );
    }
}

fn label(p: &Point) -> String {
    format!(
        "{:?} shading, {} segments, {} sample(s)",
        p.model,
        p.tessellation.map_or("the file's".into(), |t| t.to_string()),
        p.samples
    )
}

/// The cheapest measured point within `max_error`, and the sentence that says why (and what
/// the most accurate faster point would have cost in error). An error where none is within.
pub fn choose(points: &[Point], max_error: f64) -> Result<(&Point, String)> {
    let Some(best) = bench::cheapest_within(points, max_error) else {
        let closest = points.iter().min_by(|a, b| a.rmse.total_cmp(&b.rmse));
        return Err(Error::invalid(
            Setting::MaxError,
            format!(
                "none of the {} configurations measured reaches RMSE {max_error}; the most accurate, {}, has RMSE {:.5}",
                points.len(),
                closest.map_or(String::new(), label),
                closest.map_or(f64::NAN, |p| p.rmse)
            ),
        ));
    };
    let faster = points
        .iter()
        .filter(|p| p.time_ms() < best.time_ms())
        .min_by(|a, b| a.rmse.total_cmp(&b.rmse));
    let why = format!(
        "--max-error {max_error}: picked {}: RMSE {:.5} in {:.2} ms, the cheapest of {} measured configurations within {max_error}{}",
        label(best),
        best.rmse,
        best.time_ms(),
        points.len(),
        faster.map_or(String::new(), |f| format!(
            "; the most accurate faster one, {}, has RMSE {:.5}",
            label(f),
            f.rmse
        ))
    );
    Ok((best, why))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tools::bench::tests::test_point as point;

    #[test]
    fn a_cache_is_trusted_only_whole_and_within_the_sweep() {
        let dir = std::env::temp_dir().join(format!("vkshade-pick-cache-{}", std::process::id()));
        let mut spec = BenchSpec::defaults().unwrap();
        (spec.tessellations, spec.samples) = (TESSELLATIONS.to_vec(), vec![1, 2, 4]);
        let settings = RenderSettings::new(&spec.scenes[0].1, crate::model::ColorFormat::Unorm8);
        let points = [
            point(ShadingModel::Flat, 8, 1.5, 0.05),
            point(ShadingModel::Gouraud, 32, 2.25, 0.009),
            point(ShadingModel::Phong, 64, 3.0, 0.002),
        ];
        write_cache(&dir, "c.txt", &points);
        let path = dir.join("c.txt");
        let read = read_cache(&path, &spec, &settings).expect("a whole cache is read");
        let key = |p: &Point| (p.model, p.tessellation, p.samples, p.time_ms(), p.rmse);
        assert_eq!(
            read.iter().map(key).collect::<Vec<_>>(),
            points.iter().map(key).collect::<Vec<_>>()
        );
        let text = std::fs::read_to_string(&path).unwrap();
        let (header, body) = text.split_once('\n').unwrap();
        let damaged = |body: &str| format!("{header}\n{body}");
        let resealed = |body: &str| cache_text_of_body(body, 3);
        for (what, bad) in [
            ("cut", text[..text.len() - 9].to_string()),
            ("cut to its header", format!("{header}\n")),
            ("an RMSE edited", damaged(&body.replacen("5e-2", "-1e0", 1))),
            ("a byte changed", damaged(&body.replacen("32", "33", 1))),
            ("no header", body.to_string()),
            ("a negative RMSE, resealed", resealed(&body.replacen("5e-2", "-1e0", 1))),
            ("an infinite time, resealed", resealed(&body.replacen("1.5e0", "inf", 1))),
            ("a tessellation outside the sweep, resealed", resealed(&body.replacen("32", "33", 1))),
            (
                "a sample count outside the sweep, resealed",
                resealed(&body.replacen("32 1", "32 3", 1)),
            ),
            (
                "a configuration twice, resealed",
                resealed(&body.replacen("gouraud 32", "flat 8", 1)),
            ),
        ] {
            std::fs::write(&path, &bad).unwrap();
            assert!(read_cache(&path, &spec, &settings).is_none(), "{what}: {bad}");
        }
        // The count is part of the seal: a line left out with the checksum redone is refused.
        let short: String = body.lines().skip(1).map(|l| format!("{l}\n")).collect();
        std::fs::write(&path, cache_text_of_body(&short, 3)).unwrap();
        assert!(read_cache(&path, &spec, &settings).is_none());
        std::fs::write(&path, cache_text_of_body(&short, 2)).unwrap();
        assert_eq!(read_cache(&path, &spec, &settings).unwrap().len(), 2);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    fn cache_text_of_body(body: &str, count: usize) -> String {
        format!("{CACHE_MAGIC} {count} {:016x}\n{body}", fnv1a(body.as_bytes()))
    }

    #[test]
    fn the_cheapest_point_within_the_bound_is_chosen_and_explained() {
        let points = [
            point(ShadingModel::Flat, 8, 1.0, 0.05),
            point(ShadingModel::Gouraud, 32, 2.0, 0.009),
            point(ShadingModel::Phong, 64, 3.0, 0.002),
            point(ShadingModel::Phong, 512, 9.0, 0.0001),
        ];
        let (best, why) = choose(&points, 0.01).unwrap();
        assert_eq!((best.model, best.tessellation), (ShadingModel::Gouraud, Some(32)));
        assert!(why.starts_with("--max-error 0.01: picked Gouraud shading, 32 segments, 1 sample(s): RMSE 0.00900 in 2.00 ms"));
        assert!(why.ends_with(
            "the most accurate faster one, Flat shading, 8 segments, 1 sample(s), has RMSE 0.05000"
        ));
        let (best, _) = choose(&points, 0.001).unwrap();
        assert_eq!(best.tessellation, Some(512));
        let error = choose(&points, 0.00001).unwrap_err();
        assert_eq!(error.setting(), Some(Setting::MaxError));
        assert!(error.to_string().contains("the most accurate, Phong shading, 512 segments"));
    }
}
