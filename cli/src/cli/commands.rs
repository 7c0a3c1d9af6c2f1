//! What each subcommand does: it calls the library and prints. Every failure returns to
//! `main`, which prints it as one line.

use anyhow::anyhow;

use super::progress::Progress;
use std::path::{Path, PathBuf};

use vkshade::cpu::image_file::{read_image, write_image, OutputKind};
use vkshade::tools::bench::BenchSpec;
use vkshade::{
    ColorFormat, Error, FlatEvaluation, RenderSettings, Renderer, RendererDesc, Scene,
    ShadingModel, SpecularModel, TermSource,
};

/// $VKSHADE_CACHE_DIR, else $XDG_CACHE_HOME/vkshade, else ~/.cache/vkshade.
pub fn default_cache_dir() -> Option<PathBuf> {
    let from = |name: &str| std::env::var_os(name).filter(|v| !v.is_empty()).map(PathBuf::from);
    from("VKSHADE_CACHE_DIR")
        .or_else(|| from("XDG_CACHE_HOME").map(|d| d.join("vkshade")))
        .or_else(|| from("HOME").map(|d| d.join(".cache").join("vkshade")))
}

pub fn validation_from_env() -> bool {
    std::env::var("VKSHADE_VALIDATION").is_ok_and(|v| v == "1")
}

/// What the command line overrides of a scene's own settings.
#[derive(Clone)]
pub struct Overrides {
    pub shading: Option<ShadingModel>,
    pub specular: Option<SpecularModel>,
    pub width: Option<u32>,
    pub height: Option<u32>,
    pub samples: Option<u32>,
    pub uber: bool,
    pub no_light_culling: bool,
    pub explain: bool,
    pub flat_evaluation: FlatEvaluation,
    pub term_source: TermSource,
    pub depth: bool,
}

/// Names the flag if one set the value, else the scene file and its key.
pub fn name_the_setting(error: Error, overrides: &Overrides, scene_path: &Path) -> anyhow::Error {
    use vkshade::Setting;
    let Some(setting) = error.setting() else { return error.into() };
    let flag = match setting {
        Setting::Width => overrides.width.is_some(),
        Setting::Height => overrides.height.is_some(),
        Setting::Samples => overrides.samples.is_some(),
        _ => false,
    };
    let message = match &error {
        Error::Invalid { message, .. } | Error::Unsupported { message, .. } => message.clone(),
        other => other.to_string(),
    };
    match setting.scene_key() {
        _ if flag => anyhow!("--{setting}: {message}"),
        Some(key) => anyhow!("{}: {key}: {message}", scene_path.display()),
        None => error.into(),
    }
}

/// What `diff` was asked for beyond the two images.
pub struct DiffOptions {
    pub threshold: f64,
    pub background: Option<glam::DVec3>,
    pub difference: Option<PathBuf>,
    pub fail_above: Vec<(String, f64)>,
    pub json: bool,
}

/// The metric `diff --fail-above` names.
fn metric(metrics: &vkshade::cpu::metrics::Metrics, name: &str) -> f64 {
    match name {
        "rmse" => metrics.rmse,
        "worst" => metrics.worst,
        "beyond" => metrics.beyond,
        "coverage" => metrics.coverage_mismatch,
        _ => metrics.highlight.relative,
    }
}

/// Ok(false): a --fail-above limit was exceeded.
pub fn diff(test: &Path, reference: &Path, options: &DiffOptions) -> anyhow::Result<bool> {
    let threshold = options.threshold;
    if !(threshold.is_finite() && threshold >= 0.0) {
        return Err(anyhow!(
            "--threshold: expected a finite number of at least 0, found {threshold}"
        ));
    }
    let test_image = read_image(test)?;
    let reference_image = read_image(reference)?;
    for (path, image) in [(test, &test_image), (reference, &reference_image)] {
        if let vkshade::Pixels::Float32(values) = &image.pixels {
            if let Some(at) = values.iter().position(|v| !v.is_finite()) {
                let pixel = at / 4;
                return Err(anyhow!(
                    "{}: pixel ({}, {}) holds {}: diff compares finite images only",
                    path.display(),
                    pixel % image.width.max(1) as usize,
                    pixel / image.width.max(1) as usize,
                    values[at]
                ));
            }
        }
    }
    let metrics = vkshade::cpu::metrics::compare_with(
        &test_image,
        &reference_image,
        options.background,
        threshold,
    )
    .map_err(|e| anyhow!("{} and {}: {e}", test.display(), reference.display()))?;
    let exceeded: Vec<String> = options
        .fail_above
        .iter()
        .filter(|(name, limit)| metric(&metrics, name) > *limit)
        .map(|(name, limit)| format!("{name} {:.6} is above {limit}", metric(&metrics, name)))
        .collect();
    if options.json {
        let h = &metrics.highlight;
        // PSNR is infinite for identical images: JSON has no infinity, so null.
        let psnr = metrics.psnr.is_finite().then_some(metrics.psnr);
        println!(
            "{}",
            serde_json::json!({
                "test": test.display().to_string(),
                "reference": reference.display().to_string(),
                "pixels": metrics.pixels, "rmse": metrics.rmse, "psnr": psnr,
                "worst": metrics.worst, "worst_at": [metrics.worst_at.0, metrics.worst_at.1],
                "threshold": metrics.threshold, "beyond": metrics.beyond,
                "coverage": metrics.coverage_mismatch,
                "highlight": {
                    "test_peak": h.test_peak, "reference_peak": h.reference_peak,
                    "at": [h.reference_at.0, h.reference_at.1], "error": h.error,
                    "relative": h.relative,
                },
                "exceeded": exceeded,
                "run": super::records::run_record(None),
            })
        );
    } else {
        println!("{} against {}", test.display(), reference.display());
        println!("{metrics}");
    }
    if let Some(path) = &options.difference {
        OutputKind::from_path(path)?;
        write_image(
            path,
            &vkshade::cpu::metrics::difference_image(&test_image, &reference_image, 10.0),
        )?;
    }
    for line in &exceeded {
        eprintln!("diff: {line} (--fail-above)");
    }
    Ok(exceeded.is_empty())
}

/// What `bench` was given beyond the sweep's defaults.
pub struct BenchArgs {
    pub scenes: Vec<PathBuf>,
    pub shading: Vec<ShadingModel>,
    pub specular: Vec<SpecularModel>,
    pub tessellation: Vec<u32>,
    pub samples: Vec<u32>,
    pub filters: Vec<String>,
    pub mip_levels: Vec<Option<u32>>,
    pub sizes: Vec<(u32, u32)>,
    pub frames: usize,
    pub max_seconds: f64,
    pub warmup: usize,
    pub reference_samples: u32,
    pub exr: bool,
}

/// The sweep's specification: the defaults with what was given.
pub fn bench_spec(args: BenchArgs) -> anyhow::Result<BenchSpec> {
    let mut spec = BenchSpec::defaults()?;
    if !args.scenes.is_empty() {
        spec.scenes = args
            .scenes
            .iter()
            .map(|p| {
                let name =
                    p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
                Ok((name, Scene::load(p)?))
            })
            .collect::<vkshade::Result<Vec<_>>>()?;
    }
    if !args.shading.is_empty() {
        spec.models = args.shading;
    }
    if !args.specular.is_empty() {
        spec.speculars = args.specular;
    }
    if !args.tessellation.is_empty() {
        if let Some(bad) = args.tessellation.iter().find(|&&t| !(3..=16384).contains(&t)) {
            return Err(anyhow!("--tessellation: {bad} is outside 3..=16384"));
        }
        spec.tessellations = args.tessellation;
    }
    if !args.samples.is_empty() {
        spec.samples = args.samples;
    }
    if !args.filters.is_empty() {
        spec.filters =
            args.filters.iter().filter_map(|n| vkshade::TextureFilter::from_name(n)).collect();
    }
    if !args.mip_levels.is_empty() {
        spec.mip_levels = args.mip_levels;
    }
    if !args.sizes.is_empty() {
        spec.sizes = args.sizes;
    }
    (spec.frames, spec.warmup, spec.reference_samples_per_axis) =
        (args.frames.max(1), args.warmup, args.reference_samples);
    spec.max_seconds = args.max_seconds;
    // The gates' own test: a candidate made slower (docs/testing.md).
    if let Some(text) = std::env::var_os("VKSHADE_TEST_SLOWDOWN") {
        let text = text.to_string_lossy();
        spec.slowdown =
            text.parse::<f64>().ok().filter(|f| f.is_finite() && *f >= 1.0).ok_or_else(|| {
                anyhow!("VKSHADE_TEST_SLOWDOWN: expected a ratio of at least 1, found `{text}`")
            })?;
    }
    spec.format = if args.exr { ColorFormat::Float32 } else { ColorFormat::Unorm8 };
    Ok(spec)
}

pub fn bench_engine(device: Option<String>, out: &Path, frames: usize) -> anyhow::Result<()> {
    let report =
        vkshade_cli::bench::engine::run(device, frames.max(30), 300, &mut progress().callback())?;
    vkshade_cli::bench::engine::write_all(&report, out)?;
    println!(
        "{} points on {}; results in {}",
        report.points.len(),
        report.machine.device,
        out.display()
    );
    for (name, met, detail) in vkshade_cli::bench::engine::targets(&report) {
        let status = match met {
            Some(true) => "met",
            Some(false) => "missed",
            None => "not measured",
        };
        println!("target {status}: {name}: {detail}");
    }
    Ok(())
}

pub fn bench_effects(
    device: Option<String>,
    out: &Path,
    size: u32,
    frames: usize,
    warmup: usize,
) -> anyhow::Result<()> {
    let desc = RendererDesc {
        device,
        validation: validation_from_env(),
        pipeline_cache: None,
        ..RendererDesc::default()
    };
    // The pipeline-cache file the cache's cost is measured with: a scratch folder beside the
    // results, removed after (it is no result).
    let cache_folder = out.join("pipeline-cache");
    let report = vkshade_cli::bench::effects::run(
        &desc,
        &[1, 2, 4, 8, 16],
        size,
        frames.max(1),
        warmup,
        &cache_folder,
        &mut progress().callback(),
    );
    let _ = std::fs::remove_dir_all(&cache_folder);
    let report = report?;
    vkshade_cli::bench::effects::write_all(&report, out)?;
    println!(
        "{} points on {}; results in {}",
        report.points.len(),
        report.machine.device,
        out.display()
    );
    Ok(())
}

/// The bench's progress.
fn progress() -> Progress {
    Progress::new("bench", false)
}

/// What `bench` does with the report beyond writing it.
pub struct BenchOptions {
    /// Saved runs to compare with (none: no comparison).
    pub baseline: Vec<PathBuf>,
    pub max_slowdown: f64,
    pub json: bool,
}

/// A CSV cell as JSON: a number where it reads as one, true/false, null for an empty cell.
fn json_cell(value: &str) -> serde_json::Value {
    if value.is_empty() {
        serde_json::Value::Null
    } else if let Ok(n) = value.parse::<i64>() {
        serde_json::json!(n)
    } else if let Ok(n) = value.parse::<f64>() {
        serde_json::json!(n)
    } else if let Ok(b) = value.parse::<bool>() {
        serde_json::json!(b)
    } else {
        serde_json::json!(value)
    }
}

/// Ok(false): a point is slower than the baseline allows.
pub fn bench(
    spec: &BenchSpec,
    out: &Path,
    device: Option<String>,
    options: &BenchOptions,
) -> anyhow::Result<bool> {
    // The baseline is read first: a missing one fails before the sweep, not after.
    let baseline: Vec<_> = options
        .baseline
        .iter()
        .map(|path| super::gate::read_baseline(path).map(|rows| (path.clone(), rows)))
        .collect::<anyhow::Result<_>>()?;
    if !(options.max_slowdown.is_finite() && options.max_slowdown > 0.0) {
        return Err(anyhow!(
            "--max-slowdown: expected a positive ratio, found {}",
            options.max_slowdown
        ));
    }
    let desc = RendererDesc {
        device,
        validation: validation_from_env(),
        pipeline_cache: default_cache_dir(),
        ..RendererDesc::default()
    };
    let mut renderer = Renderer::new(&desc)?;
    let report = vkshade::tools::bench::run(&mut renderer, spec, &mut progress().callback())?;
    let _ = renderer.save_pipeline_cache();
    let plotted = vkshade_cli::bench::report::write_all(&report, out);
    let rows = super::gate::csv_rows(&vkshade_cli::bench::report::csv(&report));
    let targets = vkshade_cli::bench::report::targets(&report);
    let status = |met: Option<bool>| match met {
        Some(true) => "met",
        Some(false) => "missed",
        None => "not measured",
    };
    if options.json {
        for row in &rows {
            let object: serde_json::Map<String, serde_json::Value> =
                row.iter().map(|(h, v)| (h.clone(), json_cell(v))).collect();
            println!("{}", serde_json::Value::Object(object));
        }
        for t in &targets {
            println!(
                "{}",
                serde_json::json!({"target": t.name, "status": status(t.met), "detail": t.detail})
            );
        }
        println!("{}", serde_json::json!({"run": super::records::run_record(Some(&renderer))}));
    } else {
        println!(
            "{} points on {}; results in {}",
            report.points.len(),
            report.machine.device,
            out.display()
        );
        for t in &targets {
            // "not measured" once: the detail says what the target needs.
            println!("target {}: {}: {}", status(t.met), t.name, t.detail);
        }
        let noisy = report.points.iter().filter(|p| p.wall.noisy()).count();
        if noisy > 0 {
            println!("{noisy} point(s) flagged noisy (the median's 95% interval wider than {:.0}% of it when --max-seconds ran out); measure them again on a quieter machine or with a larger --max-seconds", 100.0 * vkshade::tools::bench::SETTLED);
        }
    }
    let mut slower = 0;
    if !baseline.is_empty() {
        let compared;
        (compared, slower) = super::gate::against_baseline(&baseline, &rows, options.max_slowdown)?;
        if !options.json {
            println!(
                "baseline: {compared} point(s) compared with {} saved run(s), {slower} slower than {:.2}x",
                baseline.len(),
                options.max_slowdown
            );
        }
    }
    plotted?;
    Ok(slower == 0)
}

pub fn reference(
    scene_path: &Path,
    output: &Path,
    samples_per_axis: u32,
    tessellated: bool,
    width: Option<u32>,
    height: Option<u32>,
    json: bool,
) -> anyhow::Result<()> {
    OutputKind::from_path(output)?;
    let scene = Scene::load(scene_path)?;
    let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
    settings.width = width.unwrap_or(settings.width);
    settings.height = height.unwrap_or(settings.height);
    for (flag, value) in [("--width", settings.width), ("--height", settings.height)] {
        if value == 0 {
            return Err(anyhow!("{flag}: expected at least 1"));
        }
    }
    let options =
        vkshade::cpu::reference::ReferenceOptions { samples_per_axis, exact_shapes: !tessellated };
    let started = std::time::Instant::now();
    let mut progress = Progress::new("reference", false);
    let image = vkshade::cpu::reference::render_with_progress(
        &scene,
        &settings,
        &options,
        &mut progress.callback(),
    )?;
    progress.step(settings.height as usize, settings.height as usize, "done");
    write_image(output, &image)?;
    if json {
        println!(
            "{}",
            serde_json::json!({
                "status": "written", "scene": scene_path.display().to_string(),
                "output": output.display().to_string(), "width": settings.width,
                "height": settings.height, "samples_per_axis": samples_per_axis,
                "ms": started.elapsed().as_secs_f64() * 1e3,
                "run": super::records::run_record(None),
            })
        );
    }
    Ok(())
}

pub fn gallery(
    out: &Path,
    tile: u32,
    device: Option<String>,
    json: bool,
    sabotage: Option<&str>,
) -> anyhow::Result<()> {
    use vkshade_cli::gallery::Sabotage;
    let sabotage = match sabotage {
        None => Sabotage::None,
        Some(name) => Sabotage::from_name(name)
            .ok_or_else(|| anyhow!("--sabotage: no sabotage is called {name:?}"))?,
    };
    let started = std::time::Instant::now();
    let desc = RendererDesc {
        device,
        validation: validation_from_env(),
        pipeline_cache: default_cache_dir(),
        ..RendererDesc::default()
    };
    let mut renderer = Renderer::new(&desc)?;
    let mut progress = Progress::new("gallery", false);
    let gallery = match sabotage {
        Sabotage::None => {
            vkshade_cli::gallery::run(&mut renderer, out, tile, &mut progress.callback())?
        }
        _ => vkshade_cli::gallery::run_with(
            &mut renderer,
            out,
            tile,
            sabotage,
            &mut progress.callback(),
        )?,
    };
    let _ = renderer.save_pipeline_cache();
    let messages = renderer.validation_messages();
    if messages > 0 {
        return Err(anyhow!("the Vulkan validation layer reported {messages} message(s)"));
    }
    let claims: Vec<_> = gallery.figures.iter().flat_map(|f| &f.claims).collect();
    let holding = claims.iter().filter(|c| c.holds).count();
    if json {
        let failing: Vec<serde_json::Value> = gallery
            .figures
            .iter()
            .flat_map(|f| f.claims.iter().filter(|c| !c.holds).map(move |c| (f, c)))
            .map(|(f, c)| serde_json::json!({"figure": f.name, "claim": c.text}))
            .collect();
        println!(
            "{}",
            serde_json::json!({
                "status": "written", "output": out.display().to_string(),
                "figures": gallery.figures.len(), "claims": claims.len(), "claims_held": holding,
                "not_holding": failing, "ms": started.elapsed().as_secs_f64() * 1e3,
                "run": super::records::run_record(Some(&renderer)),
            })
        );
        if sabotage != Sabotage::None && holding < claims.len() {
            return Err(anyhow!("--sabotage {}: claims do not hold", sabotage.name()));
        }
        return Ok(());
    }
    println!(
        "{} figures, {holding} of {} claims hold; {}",
        gallery.figures.len(),
        claims.len(),
        out.join("index.html").display()
    );
    for f in &gallery.figures {
        for c in f.claims.iter().filter(|c| !c.holds) {
            println!("does not hold: {}: {}", f.name, c.text);
        }
    }
    if sabotage != Sabotage::None && holding < claims.len() {
        return Err(anyhow!(
            "--sabotage {}: {} of {} claims do not hold (listed above)",
            sabotage.name(),
            claims.len() - holding,
            claims.len()
        ));
    }
    Ok(())
}

pub fn info(device: Option<String>, json: bool) -> anyhow::Result<()> {
    let renderer = Renderer::new(&RendererDesc {
        device,
        validation: validation_from_env(),
        pipeline_cache: None,
        ..RendererDesc::default()
    })?;
    let info = renderer.info();
    if json {
        let (max_w, max_h) = renderer.max_size();
        let l = &info.limits;
        let counts = |f| renderer.sample_counts(f);
        let version = |v: u32| {
            format!(
                "{}.{}.{}",
                vkshade::ash::vk::api_version_major(v),
                vkshade::ash::vk::api_version_minor(v),
                vkshade::ash::vk::api_version_patch(v)
            )
        };
        let candidates: Vec<serde_json::Value> = info
            .candidates
            .iter()
            .map(|c| {
                serde_json::json!({
                    "index": c.index, "name": c.name,
                    "type": vkshade::vulkan::type_name(c.device_type),
                    "vulkan": version(c.api_version),
                })
            })
            .collect();
        println!(
            "{}",
            serde_json::json!({
                "devices": candidates,
                "chosen": {"index": info.choice.index, "name": info.name, "reason": info.choice.reason},
                "passed_over": info.choice.rejected,
                "run": super::records::run_record(Some(&renderer)),
                "driver": {"name": info.driver_name, "info": info.driver_info},
                "limits": {
                    "largest_image": [max_w, max_h],
                    "samples_png": counts(ColorFormat::Unorm8),
                    "samples_exr": counts(ColorFormat::Float32),
                    "max_storage_buffer_range": l.max_storage_buffer_range,
                    "max_push_constants_size": l.max_push_constants_size,
                    "timestamp_period_ns": l.timestamp_period,
                },
            })
        );
        return Ok(());
    }
    println!("Vulkan devices seen:");
    for c in &info.candidates {
        let chosen = if c.index == info.choice.index { "  <- chosen" } else { "" };
        println!(
            "  #{} {} ({}, Vulkan {}.{}.{}){chosen}",
            c.index,
            c.name,
            vkshade::vulkan::type_name(c.device_type),
            vkshade::ash::vk::api_version_major(c.api_version),
            vkshade::ash::vk::api_version_minor(c.api_version),
            vkshade::ash::vk::api_version_patch(c.api_version),
        );
    }
    println!("Chosen: #{} {}, because it is {}", info.choice.index, info.name, info.choice.reason);
    for rejected in &info.choice.rejected {
        println!("Passed over: {rejected}");
    }
    println!("Driver: {} ({})", info.driver_name, info.driver_info);
    let l = &info.limits;
    let (max_w, max_h) = renderer.max_size();
    println!("Limits:");
    println!("  largest image: {max_w} x {max_h}");
    let counts =
        |f| renderer.sample_counts(f).iter().map(u32::to_string).collect::<Vec<_>>().join(", ");
    println!("  MSAA samples (PNG, 8-bit target): {}", counts(ColorFormat::Unorm8));
    println!("  MSAA samples (EXR, float target): {}", counts(ColorFormat::Float32));
    println!("  maxStorageBufferRange: {} bytes", l.max_storage_buffer_range);
    println!("  maxPushConstantsSize: {} bytes", l.max_push_constants_size);
    println!("  maxComputeWorkGroupCount: {:?}", l.max_compute_work_group_count);
    println!("  timestampPeriod: {} ns", l.timestamp_period);
    Ok(())
}
