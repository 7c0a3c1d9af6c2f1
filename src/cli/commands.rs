//! What each subcommand does: it calls the library and prints. Every failure returns to
//! `main`, which prints it as one line.

use anyhow::{anyhow, Context};
use std::path::{Path, PathBuf};

use vkshade::cpu::image_file::{read_image, write_image, OutputKind};
use vkshade::gpu::explain::FrameFacts;
use vkshade::tools::bench::BenchSpec;
use vkshade::vulkan::CacheStatus;
use vkshade::{
    ColorFormat, Error, FlatEvaluation, RenderSettings, Renderer, RendererDesc, Scene,
    ShadingModel, SpecularModel,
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
pub struct Overrides {
    pub shading: Option<ShadingModel>,
    pub specular: Option<SpecularModel>,
    pub width: Option<u32>,
    pub height: Option<u32>,
    pub samples: Option<u32>,
    pub uber: bool,
    pub explain: bool,
    pub flat_evaluation: FlatEvaluation,
    pub depth: bool,
}

/// Names the flag if one set the value, else the scene file and its key.
fn name_the_setting(error: Error, overrides: &Overrides, scene_path: &Path) -> anyhow::Error {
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

pub fn render(
    scene_path: &Path,
    output: &Path,
    overrides: &Overrides,
    device: Option<String>,
    max_error: Option<f64>,
    pipeline_cache: Option<PathBuf>,
    max_memory: Option<u64>,
) -> anyhow::Result<()> {
    // Everything that can be checked without a device is checked before one is opened.
    let kind = OutputKind::from_path(output)?;
    if overrides.depth && kind != OutputKind::Exr {
        return Err(anyhow!(
            "--depth: the depth is written as an EXR's Z channel; the output must end in .exr"
        ));
    }
    if let Some(e) = max_error {
        if !(e.is_finite() && e > 0.0) {
            return Err(anyhow!("--max-error: expected a positive RMSE, found {e}"));
        }
    }
    let scene = Scene::load(scene_path)?;
    let mut settings = RenderSettings::new(&scene, kind.color_format());
    if let Some(model) = overrides.shading {
        settings.shading.model = model;
    }
    if let Some(specular) = overrides.specular {
        settings.shading.specular = specular;
    }
    settings.width = overrides.width.unwrap_or(settings.width);
    settings.height = overrides.height.unwrap_or(settings.height);
    settings.samples = overrides.samples.unwrap_or(settings.samples);
    settings.uber = overrides.uber;
    settings.flat_evaluation = overrides.flat_evaluation;
    settings.depth = overrides.depth;
    // One variant is rendered: build only what it reads (flat needs no vertex normals).
    // --max-error may pick another variant, so it builds everything.
    let variants: &[ShadingModel] =
        if max_error.is_some() { &ShadingModel::ALL } else { &[settings.shading.model] };
    if let Some(limit) = max_memory.or_else(vkshade::model::budget::default_limit) {
        vkshade::model::budget::MemoryEstimate::of(&scene, &settings, variants)?
            .check(limit)
            .map_err(|e| anyhow!("{}: {e}", scene_path.display()))?;
    }
    let normals = variants.iter().any(|&m| m != ShadingModel::Flat);
    let mut meshes = vkshade::model::mesh::scene_meshes_with(&scene, normals)?;

    let validation = validation_from_env();
    let mut renderer = Renderer::new(&RendererDesc {
        device,
        validation,
        pipeline_cache,
        ..RendererDesc::default()
    })?;
    if let CacheStatus::Ignored { reason } = renderer.pipeline_cache_status() {
        eprintln!("warning: the pipeline cache is ignored and will be rewritten: {reason}");
    }
    renderer.check(&settings).map_err(|e| name_the_setting(e, overrides, scene_path))?;
    let mut scene = scene;
    if let Some(max_error) = max_error {
        let picked = vkshade::tools::pick::pick(
            &mut renderer,
            &scene,
            &settings,
            overrides.shading,
            overrides.samples,
            max_error,
            &mut progress(),
        )?;
        eprintln!("{}", picked.why);
        meshes = vkshade::model::mesh::scene_meshes(&picked.scene)?;
        (scene, settings) = (picked.scene, picked.settings);
    }
    // Only the rendered variant's buffers (no flat layout for Gouraud or Phong).
    let mut uploaded = renderer
        .upload_meshes(&scene, &meshes, &[settings.shading.model])
        .context(format!("uploading {}", scene_path.display()))?;
    let (image, stats) = renderer
        .render_with_stats(&mut uploaded, &settings)
        .context(format!("rendering {}", scene_path.display()))?;
    let shadow_map_bytes = uploaded.shadow_map_bytes();
    for warning in uploaded.warnings() {
        eprintln!("warning: {}: {warning}", scene_path.display());
    }
    drop(uploaded);
    if let (true, Some(explanation)) = (overrides.explain, renderer.explanation()) {
        let facts = FrameFacts {
            cache: renderer.pipeline_cache_status(),
            stats: &stats,
            shadow_map_size: scene.output.shadow_map_size,
            shadow_map_bytes,
        };
        for line in explanation.lines(&facts) {
            println!("{line}");
        }
    }
    let messages = renderer.validation_messages();
    if messages > 0 {
        return Err(anyhow!("the Vulkan validation layer reported {messages} message(s) (printed above); no image written"));
    }
    write_image(output, &image)?;
    if let Err(e) = renderer.save_pipeline_cache() {
        eprintln!("warning: the pipeline cache was not saved: {e}");
    }
    Ok(())
}

pub fn diff(
    test: &Path,
    reference: &Path,
    threshold: f64,
    background: Option<glam::DVec3>,
    difference: Option<PathBuf>,
) -> anyhow::Result<()> {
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
    let metrics =
        vkshade::cpu::metrics::compare_with(&test_image, &reference_image, background, threshold)
            .map_err(|e| anyhow!("{} and {}: {e}", test.display(), reference.display()))?;
    println!("{} against {}", test.display(), reference.display());
    println!("{metrics}");
    if let Some(path) = difference {
        OutputKind::from_path(&path)?;
        write_image(
            &path,
            &vkshade::cpu::metrics::difference_image(&test_image, &reference_image, 10.0),
        )?;
    }
    Ok(())
}

/// What `bench` was given beyond the sweep's defaults.
pub struct BenchArgs {
    pub scenes: Vec<PathBuf>,
    pub shading: Vec<ShadingModel>,
    pub specular: Vec<SpecularModel>,
    pub tessellation: Vec<u32>,
    pub samples: Vec<u32>,
    pub sizes: Vec<(u32, u32)>,
    pub frames: usize,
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
    if !args.sizes.is_empty() {
        spec.sizes = args.sizes;
    }
    (spec.frames, spec.warmup, spec.reference_samples_per_axis) =
        (args.frames.max(1), args.warmup, args.reference_samples);
    spec.format = if args.exr { ColorFormat::Float32 } else { ColorFormat::Unorm8 };
    Ok(spec)
}

pub fn bench_engine(device: Option<String>, out: &Path, frames: usize) -> anyhow::Result<()> {
    let report = vkshade::tools::bench::engine::run(device, frames.max(30), 300, &mut progress())?;
    vkshade::tools::bench::engine::write_all(&report, out)?;
    println!(
        "{} points on {}; results in {}",
        report.points.len(),
        report.machine.device,
        out.display()
    );
    for (name, met, detail) in vkshade::tools::bench::engine::targets(&report) {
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
    let report = vkshade::tools::bench::effects::run(
        &desc,
        &[1, 2, 4, 8, 16],
        size,
        frames.max(1),
        warmup,
        &out.join("pipeline-cache"),
        &mut progress(),
    )?;
    vkshade::tools::bench::effects::write_all(&report, out)?;
    println!(
        "{} points on {}; results in {}",
        report.points.len(),
        report.machine.device,
        out.display()
    );
    Ok(())
}

/// A progress bar on a terminal; on anything else a line at every tenth.
pub fn progress() -> impl FnMut(usize, usize, &str) {
    progress_named("bench")
}

fn progress_named(name: &'static str) -> impl FnMut(usize, usize, &str) {
    use std::io::{IsTerminal, Write};
    let terminal = std::io::stderr().is_terminal();
    let mut last_tenth = usize::MAX;
    move |done, total, what| {
        let total = total.max(1);
        if terminal {
            let filled = 30 * done / total;
            eprint!(
                "\r\x1b[2K[{}{}] {done}/{total} {what}",
                "#".repeat(filled),
                "-".repeat(30 - filled)
            );
            if done == total {
                eprintln!();
            }
            let _ = std::io::stderr().flush();
        } else if 10 * done / total != last_tenth {
            last_tenth = 10 * done / total;
            eprintln!("{name}: {done}/{total} {what}");
        }
    }
}

pub fn bench(spec: &BenchSpec, out: &Path, device: Option<String>) -> anyhow::Result<()> {
    let desc = RendererDesc {
        device,
        validation: validation_from_env(),
        pipeline_cache: default_cache_dir(),
        ..RendererDesc::default()
    };
    let mut renderer = Renderer::new(&desc)?;
    let report = vkshade::tools::bench::run(&mut renderer, spec, &mut progress())?;
    let _ = renderer.save_pipeline_cache();
    let plotted = vkshade::tools::bench::report::write_all(&report, out);
    println!(
        "{} points on {}; results in {}",
        report.points.len(),
        report.machine.device,
        out.display()
    );
    for target in vkshade::tools::bench::report::targets(&report) {
        let status = match target.met {
            Some(true) => "met",
            Some(false) => "missed",
            None => "not measured",
        };
        println!("target {status}: {}: {}", target.name, target.detail);
    }
    plotted?;
    Ok(())
}

pub fn reference(
    scene_path: &Path,
    output: &Path,
    samples_per_axis: u32,
    tessellated: bool,
    width: Option<u32>,
    height: Option<u32>,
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
    let image = vkshade::cpu::reference::render(&scene, &settings, &options)?;
    write_image(output, &image)?;
    Ok(())
}

pub fn gallery(out: &Path, tile: u32, device: Option<String>) -> anyhow::Result<()> {
    let desc = RendererDesc {
        device,
        validation: validation_from_env(),
        pipeline_cache: default_cache_dir(),
        ..RendererDesc::default()
    };
    let mut renderer = Renderer::new(&desc)?;
    let gallery =
        vkshade::tools::gallery::run(&mut renderer, out, tile, &mut progress_named("gallery"))?;
    let _ = renderer.save_pipeline_cache();
    let messages = renderer.validation_messages();
    if messages > 0 {
        return Err(anyhow!("the Vulkan validation layer reported {messages} message(s)"));
    }
    let claims: Vec<_> = gallery.figures.iter().flat_map(|f| &f.claims).collect();
    let holding = claims.iter().filter(|c| c.holds).count();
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
    Ok(())
}

pub fn info(device: Option<String>) -> anyhow::Result<()> {
    let renderer = Renderer::new(&RendererDesc {
        device,
        validation: validation_from_env(),
        pipeline_cache: None,
        ..RendererDesc::default()
    })?;
    let info = renderer.info();
    println!("Vulkan devices seen:");
    for c in &info.candidates {
        let chosen = if c.index == info.choice.index { "  <- chosen" } else { "" };
        println!(
            "  #{} {} ({}, Vulkan {}.{}.{}){chosen}",
            c.index,
            c.name,
            vkshade::vulkan::type_name(c.device_type),
            ash::vk::api_version_major(c.api_version),
            ash::vk::api_version_minor(c.api_version),
            ash::vk::api_version_patch(c.api_version),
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
