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
use super::jobs::{
    collision, complete, load_jobs, pattern_error, shard_range, Frames, Item, Items, Job, JobError,
};
use super::progress::Progress;
use vkshade::cpu::image_file::{encode, write_encoded, OutputKind};
use vkshade::gpu::explain::FrameFacts;
use vkshade::session::{Note, Request, Session, SessionDesc, Setup, Step};
use vkshade::{RenderOptions, RenderSettings, Renderer, RendererDesc, Scene, Setting};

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
    /// Where the image's time went (`--json`'s `timings`).
    timings: Timings,
}

/// An image's time by step, in milliseconds: the device's start and first upload (the image
/// that started them), `--max-error`'s measurements, the render (recording, the device's work,
/// the readback), the encoding, the write.
#[derive(Clone, Copy, Debug, Default)]
struct Timings {
    setup: Option<f64>,
    max_error: Option<f64>,
    render: f64,
    encode: f64,
    write: f64,
}

/// Descriptor 1 was closed when the process started (`guard_standard_descriptors`).
static STDOUT_CLOSED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Notes whether stdout was closed when the process started, which `-o -` then refuses:
/// Rust's runtime gives a closed descriptor 0, 1 or 2 /dev/null, opened read-write, before
/// `main`, so the image would vanish and "rendered" be said. A descriptor 1 that is /dev/null
/// open for reading and writing is taken as closed (a shell's `>/dev/null` opens it for
/// writing only). Call first thing in `main`.
pub fn guard_standard_descriptors() {
    // SAFETY: fcntl(F_GETFL) and fstat only read the descriptor's flags and status.
    let closed = unsafe {
        let flags = libc::fcntl(1, libc::F_GETFL);
        let mut status: libc::stat = std::mem::zeroed();
        let null = libc::fstat(1, &mut status) == 0
            && status.st_mode & libc::S_IFMT == libc::S_IFCHR
            && status.st_rdev == libc::makedev(1, 3);
        flags == -1 || (null && flags & libc::O_ACCMODE == libc::O_RDWR)
    };
    STDOUT_CLOSED.store(closed, std::sync::atomic::Ordering::SeqCst);
}

/// When `main` started: the set-up report's "ready" counts from there.
static PROCESS_START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();

/// Marks the start of the process (call first thing in `main`).
pub fn mark_process_start() {
    PROCESS_START.get_or_init(Instant::now);
}

/// The library's render session, with the scene last read (a job's frames read it once).
struct Batch<'a> {
    options: &'a Options,
    session: Session,
    scene: Option<(usize, Scene)>,
}

/// How the GPU renders every job of the run: the command line's flags.
fn render_options(options: &Options) -> RenderOptions {
    let o = &options.overrides;
    RenderOptions {
        uber: o.uber,
        light_culling: !o.no_light_culling,
        flat_evaluation: o.flat_evaluation,
        term_source: o.term_source,
        // The GPU time and fragment count cost a little: recorded only when printed.
        statistics: o.explain || options.json,
        ..RenderOptions::default()
    }
}

impl Batch<'_> {
    /// The size the job's images are rendered at, where its scene can be read (it is kept
    /// for the render).
    fn size_of(&mut self, job: &Job, index: usize) -> Option<(u32, u32)> {
        if self.scene.as_ref().is_none_or(|(j, _)| *j != index) {
            self.scene = Some((index, Scene::load(&job.scene).ok()?));
        }
        let (_, scene) = self.scene.as_ref()?;
        let o = &self.options.overrides;
        let width = job.width.or(o.width).unwrap_or(scene.output.width);
        let height = job.height.or(o.height).unwrap_or(scene.output.height);
        Some((width, height))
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
        // A value the job set is the job's to name (its line starts the error), not a flag's.
        let flagged = Overrides {
            width: o.width.filter(|_| job.width.is_none()),
            height: o.height.filter(|_| job.height.is_none()),
            samples: o.samples.filter(|_| job.samples.is_none()),
            ..o.clone()
        };
        let by_job = |setting: Option<Setting>| match setting {
            Some(Setting::Width) => job.width.is_some(),
            Some(Setting::Height) => job.height.is_some(),
            Some(Setting::Samples) => job.samples.is_some(),
            _ => false,
        };
        let scene_path = &job.scene;
        let request = Request {
            scene: &scene,
            source: scene_path,
            settings,
            fixed_shading: job.shading.or(o.shading),
            fixed_samples: job.samples.or(o.samples),
        };
        let messages_before = self.session.started().map_or(0, Renderer::validation_messages);
        let mut sweep = options.max_error.map(|_| Progress::new("max-error", options.quiet));
        let mut notes = |note: Note| match note {
            // --quiet: no warnings and no reasons; errors alone.
            Note::Mesh(_) | Note::Upload(_) | Note::Picked(_) if options.quiet => {}
            Note::Mesh(warning) => progress.println(&format!("warning: {warning}")),
            Note::Upload(warning) => {
                progress.println(&format!("warning: {}: {warning}", scene_path.display()))
            }
            Note::Picked(why) => progress.println(why),
            Note::CacheIgnored(reason) => {
                eprintln!("warning: the pipeline cache is ignored and will be rewritten: {reason}")
            }
            Note::Progress(done, total, what) => {
                if let Some(sweep) = &mut sweep {
                    sweep.step(done, total, what);
                }
            }
        };
        let frame = self.session.render(request, &mut notes).map_err(|e| {
            let path = scene_path.display();
            match e.step {
                Step::Budget => anyhow!("{path}: {}", said_with_flags(&e.error)),
                Step::Check if by_job(e.error.setting()) => {
                    let setting = e.error.setting().map_or(String::new(), |s| s.to_string());
                    let message = match &e.error {
                        vkshade::Error::Invalid { message, .. }
                        | vkshade::Error::Unsupported { message, .. } => message.clone(),
                        other => other.to_string(),
                    };
                    anyhow!("the job's `{setting}`: {message}")
                }
                Step::Check => name_the_setting(e.error, &flagged, scene_path),
                Step::MaxError => anyhow!(said_with_flags(&e.error)),
                Step::Update => anyhow::Error::new(e.error).context(format!("updating {path}")),
                Step::Upload => anyhow::Error::new(e.error).context(format!("uploading {path}")),
                Step::Prepare => anyhow::Error::new(e.error).context(format!("preparing {path}")),
                Step::Render => anyhow::Error::new(e.error).context(format!("rendering {path}")),
                Step::Device | Step::Meshes => e.error.into(),
            }
        })?;
        let renderer = self.session.renderer()?;
        if let (true, false, Some(explanation)) = (o.explain, options.json, &frame.explanation) {
            let facts = FrameFacts {
                cache: renderer.pipeline_cache_status(),
                stats: &frame.stats,
                shadow_map_size: frame.scene.output.shadow_map_size,
                shadow_map_bytes: frame.shadow_map_bytes,
            };
            // With the image on stdout, the explanation goes to stderr: never into the image.
            for line in explanation.lines(&facts) {
                match item.output {
                    Some(_) => println!("{line}"),
                    None => eprintln!("{line}"),
                }
            }
        }
        let messages = renderer.validation_messages() - messages_before;
        if messages > 0 {
            return Err(anyhow!("the Vulkan validation layer reported {messages} message(s) (printed above); no image written"));
        }
        let ms = |since: Instant| since.elapsed().as_secs_f64() * 1e3;
        let encoding = Instant::now();
        let bytes = encode(item.output.as_deref().unwrap_or(Path::new("-")), kind, &frame.image)?;
        let (encode_ms, writing) = (ms(encoding), Instant::now());
        match &item.output {
            Some(path) => {
                // A numbered sequence or a pattern names folders that may not exist yet.
                if let Some(folder) = path.parent().filter(|f| !f.as_os_str().is_empty()) {
                    std::fs::create_dir_all(folder)
                        .with_context(|| format!("{}: creating the folder", path.display()))?;
                }
                write_encoded(path, &bytes)?
            }
            None => {
                use std::io::Write;
                if STDOUT_CLOSED.load(std::sync::atomic::Ordering::SeqCst) {
                    return Err(anyhow!("-o -: stdout is closed; the image was not written"));
                }
                let mut stdout = std::io::stdout().lock();
                stdout
                    .write_all(&bytes)
                    .and_then(|()| stdout.flush())
                    .context("writing the image to stdout")?;
            }
        }
        // `ready` counts from the process's start, the image's `ms` from `started`: the image's
        // share of the set-up is what came after `started` (the timings split `ms`).
        let before = PROCESS_START
            .get()
            .map_or(0.0, |p| started.saturating_duration_since(*p).as_secs_f64() * 1e3);
        let timings = Timings {
            setup: frame.setup.filter(|s| s.ready > 0.0).map(|s| (s.ready - before).max(0.0)),
            max_error: frame.max_error_ms,
            render: frame.render_ms,
            encode: encode_ms,
            write: ms(writing),
        };
        Ok(Rendered {
            settings: frame.settings,
            ms: started.elapsed().as_secs_f64() * 1e3,
            gpu_ms: frame.stats.gpu_ms,
            triangles: frame.triangles,
            drawn: frame.stats.triangles,
            updated: frame.updated,
            setup: frame.setup.filter(|s| s.ready > 0.0),
            timings,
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
pub fn run(jobs: &[Result<Job, JobError>], options: &Options) -> anyhow::Result<bool> {
    if let Some(words) = collision(jobs, options.frames) {
        return Err(anyhow!(words));
    }
    // Scenes on the command line share one -o: a pattern that does not fit --frames is a
    // mistake of the command, said once with the usage status (2), before anything renders.
    let from_command_line = jobs.iter().all(|j| j.as_ref().is_ok_and(|j| j.origin.is_none()));
    if from_command_line {
        if let Some(words) = jobs.iter().flatten().find_map(|j| pattern_error(j, options.frames)) {
            return Err(super::UsageError(words).into());
        }
    }
    let all = Items::new(jobs, options.frames);
    let range = match options.shard {
        Some((i, n)) => shard_range(all.len(), i as u64, n as u64),
        None => 0..all.len(),
    };
    // stdout takes one image, and not beside --json: a run that writes only there is refused
    // whole; in a list, each job that names it fails on its own and the others render.
    let stdout_refused = range.end - range.start > 1 || options.json;
    let mut in_range = all.jobs_in(range.clone()).peekable();
    let any = in_range.peek().is_some();
    if stdout_refused && any && in_range.all(|job| job.output == "-") {
        return Err(anyhow!("-o -: stdout takes one image, and not with --json"));
    }
    let total = usize::try_from(range.end - range.start)?;
    let started = Instant::now();
    let renderer = RendererDesc {
        device: options.device.clone(),
        validation: validation_from_env(),
        pipeline_cache: options.pipeline_cache.clone(),
        options: render_options(options),
        ..RendererDesc::default()
    };
    let session = Session::new(SessionDesc {
        renderer,
        max_memory: options.max_memory,
        max_error: options.max_error,
        process_start: PROCESS_START.get().copied(),
    });
    let mut session = Batch { options, session, scene: None };
    let mut progress = Progress::bar_only("render", options.quiet || total < 2);
    let (mut rendered, mut skipped, mut failed) = (0usize, 0usize, 0usize);
    // A job whose scene cannot be read fails once, not once per frame.
    let mut unreadable: Option<usize> = None;
    let single = total == 1;
    // A job whose every image fails alike (its pattern does not fit its frames) says so on
    // stderr once, for all its frames; --json still has a record per image.
    let mut said_for: Option<usize> = None;
    for (n, index) in range.enumerate() {
        let Some((job_index, frame, item)) = all.get(index) else { break };
        let item = &item;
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
                let job = jobs.get(job_index).and_then(|j| j.as_ref().ok());
                let frames = job.and_then(|j| j.frames.or(options.frames));
                let message = match frames {
                    Some(r) if r.end - r.start > 1 => {
                        format!("{e} (each of its {} frames)", r.end - r.start)
                    }
                    _ => e.clone(),
                };
                // A job that could not be read still has its place in the file.
                let origin = jobs.get(job_index).and_then(|j| j.as_ref().err());
                let failure = Failure {
                    job,
                    origin: origin.map(|e| e.origin.as_str()),
                    output: None,
                    frame,
                    message: &message,
                    kind: "input",
                };
                if options.json {
                    report_json(&failure);
                }
                if said_for != Some(job_index) {
                    // The line is for every frame of the job: it names none.
                    let frame = frame.filter(|_| frames.is_none());
                    let line = failure_line(job, frame, &message);
                    progress.println(&format!("error: {line}"));
                }
                said_for = Some(job_index);
                continue;
            }
        };
        let Ok(job) = &jobs[item.job] else { continue };
        if item.output.is_none() && stdout_refused {
            failed += 1;
            let message = "output \"-\": stdout takes one image of one run, and not with --json; give this job a file";
            let failure = Failure {
                job: Some(job),
                origin: None,
                output: Some(&item.output),
                frame: item.frame,
                message,
                kind: "input",
            };
            report_failure(options, &progress, failure);
            continue;
        }
        if unreadable == Some(item.job) {
            failed += 1;
            continue;
        }
        if let Some(path) = &item.output {
            // A job whose scene cannot be read renders, to say why.
            let size = options.skip_existing.then(|| session.size_of(job, item.job)).flatten();
            if size.is_some_and(|size| complete(path, size)) {
                skipped += 1;
                if options.json {
                    println!(
                        "{}",
                        serde_json::json!({
                            "status": "skipped", "scene": job.scene.display().to_string(),
                            "job": job.origin,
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
                            "job": job.origin,
                            "output": display(&item.output), "frame": item.frame,
                            "width": s.width, "height": s.height, "samples": s.samples,
                            "shading": s.shading.model.name(), "specular": s.shading.specular.name(),
                            "triangles": r.triangles, "triangles_drawn": r.drawn, "ms": r.ms, "gpu_ms": r.gpu_ms, "updated": r.updated,
                            "setup": r.setup.map(|s| serde_json::json!({
                                "device_ms": s.device, "meshes_ms": s.meshes, "analysis_ms": s.analysis, "upload_ms": s.upload,
                                "pipeline_ms": s.pipeline, "ready_ms": s.ready,
                            })),
                        "peak_rss": peak_rss(),
                        "timings": {
                            "setup_ms": r.timings.setup, "max_error_ms": r.timings.max_error,
                            "render_ms": r.timings.render, "encode_ms": r.timings.encode,
                            "write_ms": r.timings.write,
                        },
                        })
                    );
                } else if !options.quiet {
                    let frame = item.frame.map_or(String::new(), |f| format!(", frame {f}"));
                    // In a log (no bar to show it), each line says the time left.
                    let eta =
                        if single { String::new() } else { progress.eta_without_bar(n + 1, total) };
                    progress.println(&format!(
                        "{count}rendered {} ({} x {}, {}{frame}, {:.1} ms){eta}",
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
                let failure = Failure {
                    job: Some(job),
                    origin: None,
                    output: Some(&item.output),
                    frame: item.frame,
                    message: &message,
                    kind: super::records::kind_of(&e),
                };
                report_failure(options, &progress, failure);
                // A failed job leaves nothing to share.
                session.session.forget_upload();
                if session.scene.as_ref().is_none_or(|(j, _)| *j != item.job) {
                    unreadable = Some(item.job);
                }
            }
        }
    }
    progress.step(total, total, "done");
    if let Some(renderer) = session.session.started() {
        if let Err(e) = renderer.save_pipeline_cache() {
            eprintln!("warning: the pipeline cache was not saved: {e}");
        }
    }
    let seconds = started.elapsed().as_secs_f64();
    if options.json {
        println!(
            "{}",
            serde_json::json!({"run": super::records::run_record(session.session.started())})
        );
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

/// Says one image's failure: on stderr, led by where its job was given (the job file's line)
/// and its frame; with --json, a record with the scene, the output, the frame, the job and
/// the error's kind.
fn report_failure(options: &Options, progress: &Progress, failure: Failure) {
    let line = failure_line(failure.job, failure.frame, failure.message);
    if options.json {
        report_json(&failure);
    }
    // The error line is printed even with --quiet: it is what went wrong.
    progress.println(&format!("error: {line}"));
}

/// The failure's words: where its job was given, its frame, what went wrong.
fn failure_line(job: Option<&Job>, frame: Option<u32>, message: &str) -> String {
    let mut line = String::new();
    if let Some(origin) = job.and_then(|j| j.origin.as_deref()) {
        line += &format!("{origin}: ");
    }
    if let Some(frame) = frame {
        line += &format!("frame {frame}: ");
    }
    line + message
}

/// The failure's --json record.
fn report_json(failure: &Failure) {
    let Failure { job, origin, output, frame, message, kind } = *failure;
    println!(
        "{}",
        serde_json::json!({
            "status": "failed", "scene": job.map(|j| j.scene.display().to_string()),
            "output": output.map(display), "frame": frame,
            "job": origin.or(job.and_then(|j| j.origin.as_deref())),
            "error": failure_line(job, frame, message), "kind": kind,
        })
    );
}

/// One image's failure, for `report_failure`.
#[derive(Clone, Copy)]
struct Failure<'a> {
    job: Option<&'a Job>,
    /// Where a job that could not be read is in its file (`job` is None for it).
    origin: Option<&'a str>,
    output: Option<&'a Option<PathBuf>>,
    frame: Option<u32>,
    message: &'a str,
    /// `Error::kind` of the library's error, in its words ("input", "device"...).
    kind: &'static str,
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
        (Some(_), Some(output)) => {
            return Err(super::UsageError(format!(
                "-o {output}: --jobs gives each job its own output; -o is not taken beside it"
            ))
            .into())
        }
        (Some(path), None) => load_jobs(path)?,
        (None, Some(output)) => {
            if scenes.len() > 1 && !output.contains("{name}") && output != "-" {
                return Err(super::UsageError(format!(
                    "-o {output}: several scenes need `{{name}}` in the output name (out/{{name}}.png)"
                ))
                .into());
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
