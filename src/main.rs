//! The `vkshade` command line: parses arguments and calls the library. Every failure is one
//! line on stderr and a non-zero exit status; nothing is written on failure.

use anyhow::{anyhow, Context};
use clap::{Parser, Subcommand, ValueEnum};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use vkshade::output::{read_image, write_image, OutputKind};
use vkshade::{Error, RenderSettings, Renderer, RendererDesc, Scene, ShadingModel, SpecularModel};

/// Classic shading, exactly: the Phong reflection model with flat, Gouraud and Phong shading,
/// rendered headless with Vulkan (lavapipe on the CPU where there is no GPU).
#[derive(Parser)]
#[command(
    name = "vkshade",
    version,
    after_help = "Example: vkshade render assets/goblet.toml -o goblet.png --shading gouraud\n\nScene format: docs/scene-format.md. Set VKSHADE_VALIDATION=1 to run under the Vulkan validation layer (any message is then an error)."
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene file to a PNG (8-bit, clamped) or OpenEXR (32-bit float) image.
    Render {
        /// The scene, a TOML file (see docs/scene-format.md).
        scene: PathBuf,
        /// Output image; the extension picks the format: .png or .exr.
        #[arg(short, long, value_name = "OUT.png|OUT.exr")]
        output: PathBuf,
        /// Shading variant [overrides shading.model].
        #[arg(long, value_enum)]
        shading: Option<ShadingArg>,
        /// Specular term [overrides shading.specular].
        #[arg(long, value_enum)]
        specular: Option<SpecularArg>,
        /// Image width in pixels [overrides output.width].
        #[arg(long, value_name = "W")]
        width: Option<u32>,
        /// Image height in pixels [overrides output.height].
        #[arg(long, value_name = "H")]
        height: Option<u32>,
        /// MSAA samples per pixel: 1, 2, 4 or 8 [overrides output.samples].
        #[arg(long, value_name = "N")]
        samples: Option<u32>,
        /// The Vulkan device: an index or part of the name from `vkshade info`.
        #[arg(long, value_name = "NAME-OR-INDEX")]
        device: Option<String>,
        /// Pick the cheapest variant, tessellation and sample count whose RMSE against the
        /// exact reference is at most E, by measuring this scene first; say why, then render.
        #[arg(long, value_name = "E")]
        max_error: Option<f64>,
        /// Use the general pipeline that handles every effect from uniforms, instead of one
        /// specialized to what the scene calls for.
        #[arg(long)]
        uber: bool,
        /// Print the scene's feature key and which pipeline variant rendered it.
        #[arg(long)]
        explain: bool,
        /// Where flat shading evaluates its colour per triangle: once in the triangle's
        /// provoking vertex, or in each fragment (the same value); auto picks per fragment
        /// only on CPU devices for meshes of more than one triangle per two pixels.
        #[arg(long, value_enum, default_value = "auto")]
        flat_evaluation: FlatEvaluationArg,
        /// Folder of the pipeline cache [default: $VKSHADE_CACHE_DIR, else
        /// $XDG_CACHE_HOME/vkshade, else ~/.cache/vkshade].
        #[arg(long, value_name = "DIR", conflicts_with = "no_pipeline_cache")]
        pipeline_cache: Option<PathBuf>,
        /// Keep no pipeline cache file.
        #[arg(long)]
        no_pipeline_cache: bool,
    },
    /// Measure what accuracy costs in time: a sweep of variant x specular x tessellation x
    /// samples x size, timed against the physical floor and scored against the exact truth.
    /// Writes bench.csv, bench.md and bench.png.
    Bench {
        /// Scenes to sweep [default: the shipped sphere and shapes scenes].
        scenes: Vec<PathBuf>,
        /// Folder for the results.
        #[arg(long, default_value = "bench-results")]
        out: PathBuf,
        #[arg(long, value_enum, value_delimiter = ',', value_name = "LIST")]
        shading: Vec<ShadingArg>,
        #[arg(long, value_enum, value_delimiter = ',', value_name = "LIST")]
        specular: Vec<SpecularArg>,
        /// Segments of spheres, tori and cylinders, e.g. 8,16,32.
        #[arg(long, value_delimiter = ',', value_name = "LIST")]
        tessellation: Vec<u32>,
        /// MSAA sample counts, e.g. 1,4.
        #[arg(long, value_delimiter = ',', value_name = "LIST")]
        samples: Vec<u32>,
        /// Image sizes, e.g. 512x512,1024x1024.
        #[arg(long, value_delimiter = ',', value_name = "LIST", value_parser = parse_size)]
        sizes: Vec<(u32, u32)>,
        /// Timed frames per point.
        #[arg(long, default_value_t = 10)]
        frames: usize,
        #[arg(long, default_value_t = 2)]
        warmup: usize,
        /// The truth averages N x N samples per pixel.
        #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=8))]
        reference_samples: u32,
        /// Colour target: png (8-bit) or exr (float).
        #[arg(long, default_value = "png", value_parser = ["png", "exr"])]
        format: String,
        /// Instead of the sweep: what each effect costs (specialized against uber pipelines
        /// for 1-16 lights of each kind, pipeline creation with and without a cache), at the
        /// first --sizes entry (default 512x512). Writes effects.csv and effects.md.
        #[arg(long)]
        effects: bool,
        #[arg(long, value_name = "NAME-OR-INDEX")]
        device: Option<String>,
    },
    /// Render the ground truth on the CPU in f64: procedural shapes exactly (ray cast with
    /// their true normals), meshes as their triangles with per-pixel Phong shading.
    Reference {
        scene: PathBuf,
        /// Output image: .exr (float, unclamped) or .png.
        #[arg(short, long, value_name = "OUT.exr|OUT.png")]
        output: PathBuf,
        /// Average N x N samples per pixel (an anti-aliased truth); 1: the pixel centre.
        #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=16))]
        samples_per_axis: u32,
        /// Rasterise procedural shapes as tessellated instead of ray casting them exactly.
        #[arg(long)]
        tessellated: bool,
        #[arg(long, value_name = "W")]
        width: Option<u32>,
        #[arg(long, value_name = "H")]
        height: Option<u32>,
    },
    /// Compare an image with a reference: RMSE, PSNR, worst pixel, pixels beyond a threshold,
    /// coverage mismatch and the brightest highlight's error.
    Diff {
        /// The image under test (PNG or EXR).
        test: PathBuf,
        /// The reference (PNG or EXR), e.g. from `vkshade reference`.
        reference: PathBuf,
        /// Count pixels with a channel off by more than this.
        #[arg(long, default_value_t = vkshade::metrics::DEFAULT_THRESHOLD)]
        threshold: f64,
        /// The background colour "R,G,B" that counts as uncovered [default: the reference's top-left pixel].
        #[arg(long, value_name = "R,G,B", value_parser = parse_rgb)]
        background: Option<glam::DVec3>,
        /// Also write |test - reference| x 10 as a PNG.
        #[arg(long, value_name = "OUT.png")]
        difference: Option<PathBuf>,
    },
    /// Render the shading gallery: labelled contact sheets of every phenomenon of classic
    /// shading, with their numbers, index.html, gallery.md and numbers.csv.
    Gallery {
        /// Output folder (created if needed).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Width and height of each render in the sheets, in pixels (32 to 1024).
        #[arg(long, value_name = "N", default_value_t = 192)]
        tile: u32,
        /// The Vulkan device: an index or part of the name from `vkshade info`.
        #[arg(long, value_name = "NAME-OR-INDEX")]
        device: Option<String>,
    },
    /// List the Vulkan devices seen, the one chosen and why, and its limits.
    Info {
        /// The Vulkan device to choose: an index or part of its name.
        #[arg(long, value_name = "NAME-OR-INDEX")]
        device: Option<String>,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum ShadingArg {
    Flat,
    Gouraud,
    Phong,
}

#[derive(Clone, Copy, ValueEnum)]
enum FlatEvaluationArg {
    Auto,
    Vertex,
    Fragment,
}

#[derive(Clone, Copy, ValueEnum)]
enum SpecularArg {
    Phong,
    Blinn,
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(
                e.kind(),
                ErrorKind::DisplayHelp
                    | ErrorKind::DisplayVersion
                    | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                let _ = e.print();
                return if e.use_stderr() { ExitCode::from(2) } else { ExitCode::SUCCESS };
            }
            // clap's own message spans lines (usage, hints); the contract wants one.
            let text = e.to_string();
            let line = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("invalid arguments");
            eprintln!("{} (see vkshade --help)", line.trim());
            return ExitCode::from(2);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", format!("{e:#}").replace('\n', " "));
            ExitCode::FAILURE
        }
    }
}

fn parse_rgb(text: &str) -> Result<glam::DVec3, String> {
    let values: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;
    match values.as_slice() {
        [r, g, b] if values.iter().all(|v| v.is_finite()) => Ok(glam::DVec3::new(*r, *g, *b)),
        _ => Err("expected three finite numbers R,G,B".into()),
    }
}

fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text.split_once('x').ok_or("expected WIDTHxHEIGHT, e.g. 512x512")?;
    let parse = |v: &str| {
        v.trim()
            .parse::<u32>()
            .ok()
            .filter(|&v| v > 0)
            .ok_or(format!("`{v}` is not a size of at least 1"))
    };
    Ok((parse(w)?, parse(h)?))
}

/// $VKSHADE_CACHE_DIR, else $XDG_CACHE_HOME/vkshade, else ~/.cache/vkshade.
fn default_cache_dir() -> Option<PathBuf> {
    let from = |name: &str| std::env::var_os(name).filter(|v| !v.is_empty()).map(PathBuf::from);
    from("VKSHADE_CACHE_DIR")
        .or_else(|| from("XDG_CACHE_HOME").map(|d| d.join("vkshade")))
        .or_else(|| from("HOME").map(|d| d.join(".cache").join("vkshade")))
}

fn validation_from_env() -> bool {
    std::env::var("VKSHADE_VALIDATION").is_ok_and(|v| v == "1")
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Info { device } => info(device),
        Command::Gallery { out, tile, device } => gallery(&out, tile, device),
        Command::Reference { scene, output, samples_per_axis, tessellated, width, height } => {
            reference(&scene, &output, samples_per_axis, tessellated, width, height)
        }
        Command::Diff { test, reference, threshold, background, difference } => {
            let test_image = read_image(&test)?;
            let reference_image = read_image(&reference)?;
            let metrics = vkshade::metrics::compare_with(
                &test_image,
                &reference_image,
                background,
                threshold,
            )
            .map_err(|e| anyhow!("{} and {}: {e}", test.display(), reference.display()))?;
            println!("{} against {}", test.display(), reference.display());
            println!("{metrics}");
            if let Some(path) = difference {
                OutputKind::from_path(&path)?;
                write_image(
                    &path,
                    &vkshade::metrics::difference_image(&test_image, &reference_image, 10.0),
                )?;
            }
            Ok(())
        }
        Command::Render {
            scene,
            output,
            shading,
            specular,
            width,
            height,
            samples,
            device,
            max_error,
            uber,
            explain,
            flat_evaluation,
            pipeline_cache,
            no_pipeline_cache,
        } => {
            let flat_evaluation = match flat_evaluation {
                FlatEvaluationArg::Auto => vkshade::FlatEvaluation::Auto,
                FlatEvaluationArg::Vertex => vkshade::FlatEvaluation::PerVertex,
                FlatEvaluationArg::Fragment => vkshade::FlatEvaluation::PerFragment,
            };
            let overrides = Overrides {
                shading,
                specular,
                width,
                height,
                samples,
                uber,
                explain,
                flat_evaluation,
            };
            let cache =
                if no_pipeline_cache { None } else { pipeline_cache.or_else(default_cache_dir) };
            render(&scene, &output, &overrides, device, max_error, cache)
        }
        Command::Bench {
            scenes,
            out,
            shading,
            specular,
            tessellation,
            samples,
            sizes,
            frames,
            warmup,
            reference_samples,
            format,
            device,
            effects,
        } => {
            if effects {
                let desc = RendererDesc {
                    device,
                    validation: validation_from_env(),
                    pipeline_cache: None,
                };
                let size = sizes.first().map_or(512, |s| s.0);
                let report = vkshade::bench::effects::run(
                    &desc,
                    &[1, 2, 4, 8, 16],
                    size,
                    frames.max(1),
                    warmup,
                    &out.join("pipeline-cache"),
                    &mut progress(),
                )?;
                vkshade::bench::effects::write_all(&report, &out)?;
                println!(
                    "{} points on {}; results in {}",
                    report.points.len(),
                    report.machine.device,
                    out.display()
                );
                return Ok(());
            }
            let mut spec = vkshade::bench::BenchSpec::defaults()?;
            if !scenes.is_empty() {
                spec.scenes = scenes
                    .iter()
                    .map(|p| {
                        Ok((
                            p.file_stem()
                                .map(|s| s.to_string_lossy().into_owned())
                                .unwrap_or_default(),
                            Scene::load(p)?,
                        ))
                    })
                    .collect::<vkshade::Result<Vec<_>>>()?;
            }
            if !shading.is_empty() {
                spec.models = shading.iter().map(|&s| shading_model(s)).collect();
            }
            if !specular.is_empty() {
                spec.speculars = specular.iter().map(|&s| specular_model(s)).collect();
            }
            if !tessellation.is_empty() {
                if let Some(bad) = tessellation.iter().find(|&&t| !(3..=16384).contains(&t)) {
                    return Err(anyhow!("--tessellation: {bad} is outside 3..=16384"));
                }
                spec.tessellations = tessellation;
            }
            if !samples.is_empty() {
                spec.samples = samples;
            }
            if !sizes.is_empty() {
                spec.sizes = sizes;
            }
            (spec.frames, spec.warmup, spec.reference_samples_per_axis) =
                (frames.max(1), warmup, reference_samples);
            spec.format = if format == "exr" {
                vkshade::ColorFormat::Float32
            } else {
                vkshade::ColorFormat::Unorm8
            };
            bench(&spec, &out, device)
        }
    }
}

struct Overrides {
    shading: Option<ShadingArg>,
    specular: Option<SpecularArg>,
    width: Option<u32>,
    height: Option<u32>,
    samples: Option<u32>,
    uber: bool,
    explain: bool,
    flat_evaluation: vkshade::FlatEvaluation,
}

fn shading_model(arg: ShadingArg) -> ShadingModel {
    match arg {
        ShadingArg::Flat => ShadingModel::Flat,
        ShadingArg::Gouraud => ShadingModel::Gouraud,
        ShadingArg::Phong => ShadingModel::Phong,
    }
}

fn specular_model(arg: SpecularArg) -> SpecularModel {
    match arg {
        SpecularArg::Phong => SpecularModel::Phong,
        SpecularArg::Blinn => SpecularModel::Blinn,
    }
}

/// A progress bar on a terminal; on anything else a line at every tenth.
fn progress() -> impl FnMut(usize, usize, &str) {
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

fn bench(
    spec: &vkshade::bench::BenchSpec,
    out: &Path,
    device: Option<String>,
) -> anyhow::Result<()> {
    let desc = RendererDesc {
        device,
        validation: validation_from_env(),
        pipeline_cache: default_cache_dir(),
    };
    let mut renderer = Renderer::new(&desc)?;
    let report = vkshade::bench::run(&mut renderer, spec, &mut progress())?;
    let _ = renderer.save_pipeline_cache();
    let plotted = vkshade::bench::report::write_all(&report, out);
    println!(
        "{} points on {}; results in {}",
        report.points.len(),
        report.machine.device,
        out.display()
    );
    for target in vkshade::bench::report::targets(&report) {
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

/// Measures the scene's configurations and returns the cheapest within `max_error`, with
/// a sentence that says why.
fn pick(
    renderer: &mut Renderer,
    scene: &Scene,
    settings: &RenderSettings,
    overrides: &Overrides,
    max_error: f64,
) -> anyhow::Result<(Scene, RenderSettings, String)> {
    let mut spec = vkshade::bench::BenchSpec::defaults()?;
    spec.scenes = vec![("scene".into(), scene.clone())];
    spec.models = match overrides.shading {
        Some(s) => vec![shading_model(s)],
        None => vec![ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong],
    };
    spec.speculars = vec![settings.shading.specular];
    spec.tessellations = vec![8, 16, 32, 64, 128, 256, 512];
    spec.samples = match overrides.samples {
        Some(n) => vec![n],
        None => renderer
            .sample_counts(settings.format)
            .into_iter()
            .filter(|n| [1, 2, 4, 8].contains(n))
            .collect(),
    };
    spec.sizes = vec![(settings.width, settings.height)];
    (spec.frames, spec.warmup, spec.format) = (3, 1, settings.format);
    let report = vkshade::bench::run(renderer, &spec, &mut progress())?;
    let label = |p: &vkshade::bench::Point| {
        format!(
            "{:?} shading, {} segments, {} sample(s)",
            p.model,
            p.tessellation.map_or("the file's".into(), |t| t.to_string()),
            p.samples
        )
    };
    let Some(best) = vkshade::bench::cheapest_within(&report.points, max_error) else {
        let closest = report.points.iter().min_by(|a, b| a.rmse.total_cmp(&b.rmse));
        return Err(anyhow!(
            "--max-error: none of the {} configurations measured reaches RMSE {max_error}; the most accurate, {}, has RMSE {:.5}",
            report.points.len(),
            closest.map_or(String::new(), label),
            closest.map_or(f64::NAN, |p| p.rmse)
        ));
    };
    let mut picked = *settings;
    picked.shading.model = best.model;
    picked.samples = best.samples;
    let scene =
        best.tessellation.map_or_else(|| scene.clone(), |t| vkshade::bench::tessellate(scene, t));
    let faster = report
        .points
        .iter()
        .filter(|p| p.time_ms() < best.time_ms())
        .min_by(|a, b| a.rmse.total_cmp(&b.rmse));
    let why = format!(
        "--max-error {max_error}: picked {}: RMSE {:.5} in {:.2} ms, the cheapest of {} measured configurations within {max_error}{}",
        label(best),
        best.rmse,
        best.time_ms(),
        report.points.len(),
        faster.map_or(String::new(), |f| format!(
            "; the most accurate faster one, {}, has RMSE {:.5}",
            label(f),
            f.rmse
        ))
    );
    Ok((scene, picked, why))
}

fn render(
    scene_path: &Path,
    output: &Path,
    overrides: &Overrides,
    device: Option<String>,
    max_error: Option<f64>,
    pipeline_cache: Option<PathBuf>,
) -> anyhow::Result<()> {
    // Everything that can be checked without a device is checked before one is opened.
    let kind = OutputKind::from_path(output)?;
    if let Some(e) = max_error {
        if !(e.is_finite() && e > 0.0) {
            return Err(anyhow!("--max-error: expected a positive RMSE, found {e}"));
        }
    }
    let scene = Scene::load(scene_path)?;
    let mut settings = RenderSettings::new(&scene, kind.color_format());
    if let Some(model) = overrides.shading {
        settings.shading.model = shading_model(model);
    }
    // One variant is rendered: build only what it reads (flat needs no vertex normals).
    // --max-error may pick another variant, so it builds everything.
    let normals = settings.shading.model != ShadingModel::Flat || max_error.is_some();
    let mut meshes = vkshade::mesh::scene_meshes_with(&scene, normals)?;
    if let Some(specular) = overrides.specular {
        settings.shading.specular = specular_model(specular);
    }
    settings.width = overrides.width.unwrap_or(settings.width);
    settings.height = overrides.height.unwrap_or(settings.height);
    settings.samples = overrides.samples.unwrap_or(settings.samples);
    settings.uber = overrides.uber;
    settings.flat_evaluation = overrides.flat_evaluation;

    let validation = validation_from_env();
    let mut renderer = Renderer::new(&RendererDesc { device, validation, pipeline_cache })?;
    if let vkshade::vulkan::pipeline_cache::CacheStatus::Ignored { reason } =
        renderer.pipeline_cache_status()
    {
        eprintln!("warning: the pipeline cache is ignored and will be rewritten: {reason}");
    }
    // Name the flag if one set the value, else the scene file and its key.
    renderer.check(&settings).map_err(|e| match e {
        Error::Setting { key, message } => {
            let flag = match key.as_str() {
                "width" => overrides.width.is_some(),
                "height" => overrides.height.is_some(),
                "samples" => overrides.samples.is_some(),
                _ => false,
            };
            if flag {
                anyhow!("--{key}: {message}")
            } else {
                anyhow!("{}: output.{key}: {message}", scene_path.display())
            }
        }
        other => other.into(),
    })?;
    let mut scene = scene;
    if let Some(max_error) = max_error {
        let (picked_scene, picked, why) =
            pick(&mut renderer, &scene, &settings, overrides, max_error)?;
        eprintln!("{why}");
        meshes = vkshade::mesh::scene_meshes(&picked_scene)?;
        (scene, settings) = (picked_scene, picked);
    }
    // Only the rendered variant's buffers (no flat layout for Gouraud or Phong).
    let mut uploaded = renderer
        .upload_meshes_for(&scene, &meshes, &[settings.shading.model])
        .context(format!("uploading {}", scene_path.display()))?;
    let (image, stats) = renderer
        .render_with_stats(&mut uploaded, &settings)
        .context(format!("rendering {}", scene_path.display()))?;
    let shadow_bytes = uploaded.shadow_map_bytes();
    drop(uploaded);
    if overrides.explain {
        if let Some(e) = renderer.explanation() {
            let p = e.pipeline;
            println!("feature key: {}", e.feature_key);
            println!(
                "pipeline: {:?} shading, {:?} specular, {:?} interpolation, {} sample(s), {}",
                p.model,
                p.specular,
                p.interpolation,
                p.samples,
                if p.features.is_some() {
                    "specialized to the feature key"
                } else {
                    "uber (every effect from uniforms)"
                }
            );
            if p.model == ShadingModel::Flat {
                println!(
                    "flat: one colour per triangle, evaluated {}",
                    if p.flat_per_fragment {
                        "in each fragment from the triangle's centroid and face normal"
                    } else {
                        "once, in the triangle's provoking vertex"
                    }
                );
            }
            use vkshade::vulkan::pipeline_cache::CacheStatus;
            let file = match renderer.pipeline_cache_status() {
                CacheStatus::Disabled => "no cache file".to_string(),
                CacheStatus::New => "no cache file yet (written now)".to_string(),
                CacheStatus::Loaded { bytes } => format!("cache file loaded ({bytes} bytes)"),
                CacheStatus::Ignored { .. } => "cache file ignored (rewritten now)".to_string(),
            };
            let this = match (e.built_now, e.from_cache) {
                (false, _) => "reused within this process",
                (true, Some(true)) => "built from the pipeline cache",
                (true, Some(false)) => "compiled (not in the pipeline cache)",
                (true, None) => "built (the driver does not say whether from the cache)",
            };
            println!("pipeline cache: {file}; this pipeline: {this}");
            if stats.shadow_passes == 0 {
                println!("shadows: none (no shadow pass, no shadow map, no shadow code)");
            } else {
                let size = scene.output.shadow_map_size;
                println!(
                    "shadows: {} shadow pass(es) of {size}x{size} (depth bias, 3x3 PCF); {:.1} MiB of shadow maps",
                    stats.shadow_passes,
                    shadow_bytes as f64 / (1u64 << 20) as f64
                );
            }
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

fn reference(
    scene_path: &Path,
    output: &Path,
    samples_per_axis: u32,
    tessellated: bool,
    width: Option<u32>,
    height: Option<u32>,
) -> anyhow::Result<()> {
    OutputKind::from_path(output)?;
    let scene = Scene::load(scene_path)?;
    let mut settings = RenderSettings::new(&scene, vkshade::ColorFormat::Float32);
    settings.width = width.unwrap_or(settings.width);
    settings.height = height.unwrap_or(settings.height);
    for (flag, value) in [("--width", settings.width), ("--height", settings.height)] {
        if value == 0 {
            return Err(anyhow!("{flag}: expected at least 1"));
        }
    }
    let options =
        vkshade::reference::ReferenceOptions { samples_per_axis, exact_shapes: !tessellated };
    let image = vkshade::reference::render(&scene, &settings, &options)?;
    write_image(output, &image)?;
    Ok(())
}

fn gallery(out: &Path, tile: u32, device: Option<String>) -> anyhow::Result<()> {
    let desc = RendererDesc {
        device,
        validation: validation_from_env(),
        pipeline_cache: default_cache_dir(),
    };
    let mut renderer = Renderer::new(&desc)?;
    let gallery = vkshade::gallery::run(&mut renderer, out, tile, &mut progress_named("gallery"))?;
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

fn info(device: Option<String>) -> anyhow::Result<()> {
    let renderer = Renderer::new(&RendererDesc {
        device,
        validation: validation_from_env(),
        pipeline_cache: None,
    })?;
    let info = renderer.info();
    println!("Vulkan devices seen:");
    for c in &info.candidates {
        let chosen = if c.index == info.choice.index { "  <- chosen" } else { "" };
        println!(
            "  #{} {} ({}, Vulkan {}.{}.{}){chosen}",
            c.index,
            c.name,
            vkshade::vulkan::device::type_name(c.device_type),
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
    println!("  MSAA samples (PNG, 8-bit target): {}", counts(vkshade::ColorFormat::Unorm8));
    println!("  MSAA samples (EXR, float target): {}", counts(vkshade::ColorFormat::Float32));
    println!("  maxStorageBufferRange: {} bytes", l.max_storage_buffer_range);
    println!("  maxPushConstantsSize: {} bytes", l.max_push_constants_size);
    println!("  maxComputeWorkGroupCount: {:?}", l.max_compute_work_group_count);
    println!("  timestampPeriod: {} ns", l.timestamp_period);
    Ok(())
}
