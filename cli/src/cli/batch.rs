//! `vkshade render`: one image, many scenes, a job list (JSON Lines or TOML), a frame range
//! of a keyframed scene, or the I-th of N shards of any of these, in one process with one
//! device. Pipelines are shared by every job (the renderer keeps them); an upload is shared by
//! consecutive images of the same geometry (the frames of a sequence, one scene at several
//! sizes), which get `Renderer::update` instead of a new upload. Jobs are independent: a bad
//! one gets its error line and the rest still render; the exit status says whether all did.

use anyhow::{anyhow, Context};
use std::path::{Path, PathBuf};
use std::time::Instant;

use super::commands::{name_the_setting, validation_from_env, Overrides};
use super::jobs::{complete, expand, load_jobs, shard_range, Frames, Item, Job};
use super::progress::Progress;
use vkshade::cpu::image_file::{encode, write_image, OutputKind};
use vkshade::gpu::budget::MemoryEstimate;
use vkshade::gpu::explain::FrameFacts;
use vkshade::model::scene::{Geometry, NormalMode};
use vkshade::vulkan::CacheStatus;
use vkshade::{
    GpuScene, Readback, RenderOptions, RenderSettings, Renderer, RendererDesc, Scene, Setting,
    ShadingModel,
};

/// What every job gets unless it says otherwise.
pub struct Options {
    pub overrides: Overrides,
    pub device: Option<String>,
    pub max_error: Option<f64>,
    pub pipeline_cache: Option<PathBuf>,
    pub max_memory: Option<u64>,
    pub frames: Option<Frames>,
    pub shard: Option<(usize, usize)>,
    /// Skip an image whose output exists and is complete.
    pub skip_existing: bool,
    pub quiet: bool,
    pub json: bool,
    /// The format of `-o -` (stdout).
    pub stdout_format: OutputKind,
}

/// What an upload was made from: the same key means `update` can bring it to a new scene.
#[derive(PartialEq)]
struct GeometryKey {
    scene: PathBuf,
    objects: Vec<(Geometry, NormalMode, u64, bool)>,
    variant: ShadingModel,
}

fn geometry_key(path: &Path, scene: &Scene, variant: ShadingModel) -> GeometryKey {
    GeometryKey {
        scene: path.to_path_buf(),
        objects: scene
            .objects
            .iter()
            .map(|o| {
                (o.geometry.clone(), o.normals, o.crease_angle.to_bits(), o.transform.mirrors())
            })
            .collect(),
        variant,
    }
}

/// What one rendered image reports.
struct Rendered {
    settings: RenderSettings,
    ms: f64,
    gpu_ms: Option<f64>,
    triangles: u64,
    /// The triangles the frame drew (less the clusters facing away).
    drawn: u64,
    updated: bool,
    /// The set-up, for the image that started the device.
    setup: Option<Setup>,
}

/// When `main` started: the set-up report's "ready" counts from there.
static PROCESS_START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();

/// Marks the start of the process (call first thing in `main`).
pub fn mark_process_start() {
    PROCESS_START.get_or_init(Instant::now);
}

/// The set-up of the image that started the device, stage by stage, in milliseconds: the
/// device, the meshes (built meanwhile on another thread) and their check and analysis for
/// the upload (`PreparedMeshes`, on the same thread after them), their upload, the pipeline, and
/// from the start of the process to the first frame ready to record (`--json`'s "setup").
#[derive(Clone, Copy, Debug, Default)]
struct Setup {
    device: f64,
    meshes: f64,
    analysis: f64,
    upload: f64,
    pipeline: f64,
    ready: f64,
}

/// A scene's meshes for its upload: prepared while the device started (or the error that
/// checking them found), or built after.
enum Meshes {
    Prepared(vkshade::Result<vkshade::gpu::prepared::PreparedMeshes>),
    Built(Vec<vkshade::model::mesh::Mesh>),
}

impl Meshes {
    fn get(&self) -> &[vkshade::model::mesh::Mesh] {
        match self {
            Meshes::Prepared(Ok(prepared)) => prepared.meshes(),
            Meshes::Prepared(Err(_)) => &[],
            Meshes::Built(built) => built,
        }
    }
}

fn ms_since(start: Instant) -> f64 {
    start.elapsed().as_secs_f64() * 1e3
}

struct Session<'a> {
    options: &'a Options,
    /// The set-up being measured, until the first image reports it.
    setup: Option<Setup>,
    renderer: Option<Renderer>,
    upload: Option<(GeometryKey, GpuScene)>,
    scene: Option<(usize, Scene)>,
}

impl Session<'_> {
    /// How the GPU renders every job of the run: the command line's flags.
    fn render_options(&self) -> RenderOptions {
        let o = &self.options.overrides;
        RenderOptions {
            uber: o.uber,
            light_culling: !o.no_light_culling,
            flat_evaluation: o.flat_evaluation,
            term_source: o.term_source,
            // The GPU time and fragment count cost a little: recorded only when printed.
            statistics: o.explain || self.options.json,
            ..RenderOptions::default()
        }
    }

    fn renderer(&mut self) -> anyhow::Result<&mut Renderer> {
        if self.renderer.is_none() {
            let renderer = Renderer::new(&RendererDesc {
                device: self.options.device.clone(),
                validation: validation_from_env(),
                pipeline_cache: self.options.pipeline_cache.clone(),
                options: self.render_options(),
                ..RendererDesc::default()
            })?;
            if let CacheStatus::Ignored { reason } = renderer.pipeline_cache_status() {
                eprintln!("warning: the pipeline cache is ignored and will be rewritten: {reason}");
            }
            self.renderer = Some(renderer);
        }
        self.renderer.as_mut().ok_or_else(|| anyhow!("no renderer"))
    }

    fn render(
        &mut self,
        job: &Job,
        index: usize,
        item: &Item,
        progress: &Progress,
    ) -> anyhow::Result<Rendered> {
        let started = Instant::now();
        let options = self.options;
        let o = &options.overrides;
        let kind = match &item.output {
            Some(path) => OutputKind::from_path(path)?,
            None => options.stdout_format,
        };
        if o.depth && kind != OutputKind::Exr {
            return Err(anyhow!(
                "--depth: the depth is written as an EXR's Z channel; the output must end in .exr"
            ));
        }
        if self.scene.as_ref().is_none_or(|(j, _)| *j != index) {
            self.scene = Some((index, Scene::load(&job.scene)?));
        }
        let Some((_, base)) = &self.scene else { return Err(anyhow!("no scene")) };
        let scene = base.at_frame(item.frame.unwrap_or(0) as f64);
        let mut settings = RenderSettings::new(&scene, kind.color_format());
        if let Some(model) = job.shading.or(o.shading) {
            settings.shading.model = model;
        }
        if let Some(specular) = job.specular.or(o.specular) {
            settings.shading.specular = specular;
        }
        settings.width = job.width.or(o.width).unwrap_or(settings.width);
        settings.height = job.height.or(o.height).unwrap_or(settings.height);
        settings.samples = job.samples.or(o.samples).unwrap_or(settings.samples);
        settings.depth = o.depth;
        let flagged = Overrides {
            width: job.width.or(o.width),
            height: job.height.or(o.height),
            samples: job.samples.or(o.samples),
            ..o.clone()
        };
        let scene_path = job.scene.clone();
        let variants: &[ShadingModel] = if options.max_error.is_some() {
            &ShadingModel::ALL
        } else {
            &[settings.shading.model]
        };
        let key = geometry_key(&scene_path, &scene, settings.shading.model);
        let shared =
            options.max_error.is_none() && self.upload.as_ref().is_some_and(|(k, _)| *k == key);
        let limit = options.max_memory.or_else(vkshade::gpu::budget::default_limit);
        // The scene's triangles, where the estimate counted them.
        let budget = |readback: Readback| -> anyhow::Result<Option<u64>> {
            let Some(limit) = limit else { return Ok(None) };
            let estimate = MemoryEstimate::of(&scene, &settings, readback, variants)?;
            estimate
                .check(limit)
                .map_err(|e| anyhow!("{}: {}", scene_path.display(), said_with_flags(&e)))?;
            Ok(Some(estimate.triangles))
        };
        let normals = ShadingModel::any_needs_normals(variants);
        let mut early_meshes = None;
        let mut prepared = None;
        if !shared {
            self.upload = None;
            // What the render needs at the least (no readback buffer), before anything is built.
            let triangles = budget(Readback::InPlace)?;
            if self.renderer.is_none() && options.max_error.is_none() {
                // The first scene's meshes are built (or read) while the device starts: each
                // takes tens of milliseconds for a dense mesh, and neither needs the other.
                // (The binary's one malloc arena keeps what an OBJ's reading frees on the
                // second thread from staying resident.) Then checked and analysed for the
                // upload (`PreparedMeshes`), which needs no device either: the upload is left
                // the writing of its buffers. A bad mesh's error waits for the upload, where
                // it would have come; one that cannot be read or built, for the step before.
                let build = || {
                    let start = Instant::now();
                    let meshes = vkshade::model::mesh::scene_meshes_with(&scene, normals);
                    let built = ms_since(start);
                    let start = Instant::now();
                    let prepared =
                        meshes.map(|m| vkshade::gpu::prepared::PreparedMeshes::new(m, variants));
                    (prepared, built, ms_since(start))
                };
                let (meshes, started) = std::thread::scope(|scope| {
                    // The device's start begins once the thread runs: a thread started while
                    // the Vulkan loader opens lavapipe (`dlopen`, 25-30 ms) waits for the
                    // loader's lock until it is done, to set up its thread-local storage.
                    let (entered, running) = std::sync::mpsc::channel::<()>();
                    let thread = std::thread::Builder::new().spawn_scoped(scope, move || {
                        entered.send(()).ok();
                        build()
                    });
                    running.recv().ok();
                    let start = Instant::now();
                    let started = self.renderer().map(|_| ms_since(start));
                    // While the meshes are still being built: the pipeline the render most
                    // likely needs (a wrong guess, or a failure, leaves it to `prepare`,
                    // which reports its own errors).
                    if let Ok(renderer) = self.renderer() {
                        renderer.prepare_ahead_counted(&scene, &settings, triangles).ok();
                    }
                    // Where no thread could be made, the meshes are built here, after.
                    let meshes = match thread {
                        Ok(handle) => handle.join().map_err(|_| ()),
                        Err(_) => Ok(build()),
                    };
                    (meshes, started)
                });
                let device = started?;
                let (prepared, meshes, analysis) =
                    meshes.map_err(|_| anyhow!("building the meshes failed"))?;
                self.setup = Some(Setup { device, meshes, analysis, ..Setup::default() });
                // A mesh that cannot be read or built is said where it would have been.
                early_meshes = Some(prepared);
            }
        }
        let renderer = self.renderer()?;
        // The budget counts the readback buffer only where the device copies into one (where
        // it reads the target in place, the check above was this one: an OBJ is not read and
        // counted again).
        if !shared && !matches!(renderer.reads_in_place(&settings), Ok(true)) {
            budget(Readback::Copy)?;
        }
        renderer.check(&settings).map_err(|e| name_the_setting(e, &flagged, &scene_path))?;
        let messages_before = renderer.validation_messages();
        let (scene, settings, mut uploaded) = if shared {
            let Some((_, mut uploaded)) = self.upload.take() else {
                return Err(anyhow!("no upload"));
            };
            let renderer = self.renderer()?;
            renderer
                .update(&mut uploaded, &scene)
                .context(format!("updating {}", scene_path.display()))?;
            (scene, settings, uploaded)
        } else {
            let mut meshes = match early_meshes {
                Some(prepared) => Meshes::Prepared(prepared?),
                None => Meshes::Built(vkshade::model::mesh::scene_meshes_with(&scene, normals)?),
            };
            for warning in meshes.get().iter().flat_map(|m| &m.warnings) {
                progress.println(&format!("warning: {warning}"));
            }
            let (mut scene, mut settings) = (scene, settings);
            if let Some(max_error) = options.max_error {
                let picked = vkshade::tools::pick::pick(
                    renderer,
                    &scene,
                    &settings,
                    &vkshade::tools::pick::Ask {
                        shading: job.shading.or(o.shading),
                        samples: job.samples.or(o.samples),
                        max_error,
                        cache: options.pipeline_cache.as_deref(),
                    },
                    &mut Progress::new("max-error", options.quiet).callback(),
                )
                .map_err(|e| anyhow!(said_with_flags(&e)))?;
                progress.println(&picked.why);
                meshes = Meshes::Built(vkshade::model::mesh::scene_meshes(&picked.scene)?);
                (scene, settings) = (picked.scene, picked.settings);
            }
            let renderer = self.renderer()?;
            let start = Instant::now();
            let variants = [settings.shading.model];
            let uploaded = match meshes {
                Meshes::Prepared(prepared) => {
                    prepared.and_then(|p| renderer.upload_prepared(&scene, p, &variants))
                }
                Meshes::Built(built) => renderer.upload_meshes(&scene, built, &variants),
            }
            .context(format!("uploading {}", scene_path.display()))?;
            if let Some(mut setup) = self.setup {
                setup.upload = ms_since(start);
                let start = Instant::now();
                let renderer = self.renderer()?;
                renderer
                    .prepare(&uploaded, &settings)
                    .context(format!("preparing {}", scene_path.display()))?;
                setup.pipeline = ms_since(start);
                // What --explain says of the pipeline is what this preparation did (the
                // render then finds it built).
                prepared = renderer.explanation();
                setup.ready = PROCESS_START.get().map_or(0.0, |t| ms_since(*t));
                self.setup = Some(setup);
            }
            for warning in uploaded.warnings() {
                progress.println(&format!("warning: {}: {warning}", scene_path.display()));
            }
            (scene, settings, uploaded)
        };
        let renderer = self.renderer()?;
        let (image, stats) = renderer
            .render_with_stats(&mut uploaded, &settings)
            .context(format!("rendering {}", scene_path.display()))?;
        let explanation = match (prepared, renderer.explanation()) {
            (Some(p), Some(e)) if p.pipeline == e.pipeline => Some(p),
            (_, e) => e,
        };
        if let (true, false, Some(explanation)) = (o.explain, options.json, explanation) {
            let facts = FrameFacts {
                cache: renderer.pipeline_cache_status(),
                stats: &stats,
                shadow_map_size: scene.output.shadow_map_size,
                shadow_map_bytes: uploaded.shadow_map_bytes(),
            };
            for line in explanation.lines(&facts) {
                println!("{line}");
            }
        }
        let messages = renderer.validation_messages() - messages_before;
        if messages > 0 {
            return Err(anyhow!("the Vulkan validation layer reported {messages} message(s) (printed above); no image written"));
        }
        let triangles = uploaded.triangle_count;
        if options.max_error.is_none() {
            self.upload = Some((key, uploaded));
        }
        match &item.output {
            Some(path) => {
                // A numbered sequence or a pattern names folders that may not exist yet.
                if let Some(folder) = path.parent().filter(|f| !f.as_os_str().is_empty()) {
                    std::fs::create_dir_all(folder)
                        .with_context(|| format!("{}: creating the folder", path.display()))?;
                }
                write_image(path, &image)?
            }
            None => {
                use std::io::Write;
                let bytes = encode(Path::new("-"), kind, &image)?;
                let mut stdout = std::io::stdout().lock();
                stdout
                    .write_all(&bytes)
                    .and_then(|()| stdout.flush())
                    .context("writing the image to stdout")?;
            }
        }
        Ok(Rendered {
            settings,
            ms: started.elapsed().as_secs_f64() * 1e3,
            gpu_ms: stats.gpu_ms,
            triangles,
            drawn: stats.triangles,
            updated: shared,
            setup: self.setup.take().filter(|s| s.ready > 0.0),
        })
    }
}

/// This process's peak resident set size so far (VmHWM of /proc/self/status), in bytes.
fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse::<u64>().ok().map(|kib| kib * 1024)
}

fn display(output: &Option<PathBuf>) -> String {
    output.as_ref().map_or("-".to_string(), |p| p.display().to_string())
}

/// Renders every job's images (this shard's), one line or JSON object each; Ok(false) when
/// any failed.
pub fn run(jobs: &[Result<Job, String>], options: &Options) -> anyhow::Result<bool> {
    let mut items = expand(jobs, options.frames);
    if let Some((i, n)) = options.shard {
        items = items.drain(shard_range(items.len(), i, n)).collect();
    }
    let to_stdout = items.iter().filter(|i| matches!(i, Ok(Item { output: None, .. }))).count();
    if to_stdout > 0 && (items.len() > 1 || options.json) {
        return Err(anyhow!("-o -: stdout takes one image, and not with --json"));
    }
    let total = items.len();
    let started = Instant::now();
    let mut session = Session { options, setup: None, renderer: None, upload: None, scene: None };
    let mut progress = Progress::bar_only("render", options.quiet || total < 2);
    let (mut rendered, mut skipped, mut failed) = (0usize, 0usize, 0usize);
    // A job whose scene cannot be read fails once, not once per frame.
    let mut unreadable: Option<usize> = None;
    let single = total == 1;
    for (n, item) in items.iter().enumerate() {
        let label = match item {
            Ok(item) => display(&item.output),
            Err(_) => "a bad job".to_string(),
        };
        progress.step(n, total, &label);
        let count = if single { String::new() } else { format!("[{}/{total}] ", n + 1) };
        let item = match item {
            Ok(item) => item,
            Err(e) => {
                failed += 1;
                report_failure(options, &progress, None, None, e);
                continue;
            }
        };
        let Ok(job) = &jobs[item.job] else { continue };
        if unreadable == Some(item.job) {
            failed += 1;
            continue;
        }
        if let Some(path) = &item.output {
            if options.skip_existing && complete(path) {
                skipped += 1;
                if options.json {
                    println!(
                        "{}",
                        serde_json::json!({
                            "status": "skipped", "scene": job.scene.display().to_string(),
                            "output": path.display().to_string(), "frame": item.frame,
                        })
                    );
                } else if !options.quiet {
                    progress.println(&format!(
                        "{count}skipped {} (it exists; --force renders it)",
                        path.display()
                    ));
                }
                continue;
            }
        }
        match session.render(job, item.job, item, &progress) {
            Ok(r) => {
                rendered += 1;
                let s = &r.settings;
                if options.json {
                    println!(
                        "{}",
                        serde_json::json!({
                            "status": "rendered", "scene": job.scene.display().to_string(),
                            "output": display(&item.output), "frame": item.frame,
                            "width": s.width, "height": s.height, "samples": s.samples,
                            "shading": s.shading.model.name(), "specular": s.shading.specular.name(),
                            "triangles": r.triangles, "triangles_drawn": r.drawn, "ms": r.ms, "gpu_ms": r.gpu_ms, "updated": r.updated,
                            "setup": r.setup.map(|s| serde_json::json!({
                                "device_ms": s.device, "meshes_ms": s.meshes, "analysis_ms": s.analysis, "upload_ms": s.upload,
                                "pipeline_ms": s.pipeline, "ready_ms": s.ready,
                            })),
                        "peak_rss": peak_rss(),
                        })
                    );
                } else if !options.quiet {
                    let frame = item.frame.map_or(String::new(), |f| format!(", frame {f}"));
                    progress.println(&format!(
                        "{count}rendered {} ({} x {}, {}{frame}, {:.1} ms)",
                        display(&item.output),
                        s.width,
                        s.height,
                        s.shading.model.name(),
                        r.ms
                    ));
                }
            }
            Err(e) => {
                failed += 1;
                let message = format!("{e:#}").replace('\n', " ");
                report_failure(options, &progress, Some(job), item.frame, &message);
                // A failed job leaves nothing to share.
                session.upload = None;
                if session.scene.as_ref().is_none_or(|(j, _)| *j != item.job) {
                    unreadable = Some(item.job);
                }
            }
        }
    }
    progress.step(total, total, "done");
    if let Some(renderer) = &session.renderer {
        if let Err(e) = renderer.save_pipeline_cache() {
            eprintln!("warning: the pipeline cache was not saved: {e}");
        }
    }
    let seconds = started.elapsed().as_secs_f64();
    if options.json {
        println!(
            "{}",
            serde_json::json!({"summary": {
                "rendered": rendered, "skipped": skipped, "failed": failed, "seconds": seconds,
            }})
        );
    } else if !options.quiet && !single {
        eprintln!("{rendered} rendered, {skipped} skipped, {failed} failed, of {total}, in {seconds:.2} s");
    }
    Ok(failed == 0)
}

fn report_failure(
    options: &Options,
    progress: &Progress,
    job: Option<&Job>,
    frame: Option<u32>,
    message: &str,
) {
    if options.json {
        println!(
            "{}",
            serde_json::json!({
                "status": "failed", "scene": job.map(|j| j.scene.display().to_string()),
                "frame": frame, "error": message,
            })
        );
    }
    // The error line is printed even with --quiet: it is what went wrong.
    progress.println(&format!("error: {message}"));
}

/// `vkshade render` from its arguments; Ok(false) when some image failed (each said why).
pub fn render(args: super::args::RenderArgs) -> anyhow::Result<bool> {
    let super::args::RenderArgs {
        scenes,
        output,
        jobs,
        frames,
        shard,
        skip_existing,
        force,
        quiet,
        json,
        format,
        shading,
        specular,
        width,
        height,
        samples,
        device,
        max_error,
        uber,
        no_light_culling,
        explain,
        depth,
        flat_evaluation,
        term_source,
        pipeline_cache,
        no_pipeline_cache,
        max_memory,
    } = args;

    let overrides = super::commands::Overrides {
        shading,
        specular,
        width,
        height,
        samples,
        uber,
        no_light_culling,
        explain,
        flat_evaluation,
        term_source,
        depth,
    };
    let pipeline_cache = if no_pipeline_cache {
        None
    } else {
        pipeline_cache.or_else(super::commands::default_cache_dir)
    };
    if let Some(e) = max_error {
        if !(e.is_finite() && e > 0.0) {
            return Err(anyhow::anyhow!("--max-error: expected a positive RMSE, found {e}"));
        }
    }
    let job_list = match (&jobs, output) {
        (Some(path), _) => load_jobs(path)?,
        (None, Some(output)) => {
            if scenes.len() > 1 && !output.contains("{name}") && output != "-" {
                return Err(anyhow::anyhow!(
                    "-o {output}: several scenes need `{{name}}` in the output name (out/{{name}}.png)"
                ));
            }
            scenes
                .iter()
                .map(|scene| {
                    Ok(Job { scene: scene.clone(), output: output.clone(), ..Default::default() })
                })
                .collect()
        }
        (None, None) => return Err(anyhow::anyhow!("-o: give an output (or --jobs FILE)")),
    };
    let options = Options {
        overrides,
        device,
        max_error,
        pipeline_cache,
        max_memory,
        frames,
        shard,
        skip_existing: (skip_existing || shard.is_some()) && !force,
        quiet,
        json,
        stdout_format: if format == "exr" {
            vkshade::cpu::image_file::OutputKind::Exr
        } else {
            vkshade::cpu::image_file::OutputKind::Png
        },
    };
    run(&job_list, &options)
}

/// A library error as the command line says it: a setting that one of its flags sets is named
/// by the flag (`--max-memory`), the library's own name otherwise.
fn said_with_flags(error: &vkshade::Error) -> String {
    let text = error.to_string();
    let flag = match error.setting() {
        Some(Setting::MaxMemory) => "--max-memory",
        Some(Setting::MaxError) => "--max-error",
        _ => return text,
    };
    match error.setting().and_then(|s| text.strip_prefix(s.name())) {
        Some(rest) => format!("{flag}{rest}"),
        None => text,
    }
}
