//! A render session: what `vkshade render` does for each image of a run, as library API. One
//! renderer, started on the first render (while that scene's meshes are built and prepared on
//! a second thread, and its likeliest pipeline is built ahead); the memory budget checked
//! before anything is built; consecutive images of the same geometry share one upload, which
//! `Renderer::update` brings to each new scene; with `max_error`, the cheapest configuration
//! within an RMSE bound picked first (`tools::pick`). The caller loads scenes, words errors
//! and writes images.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::error::{Error, Result, Setting};
use crate::gpu::available::available;
use crate::gpu::budget::MemoryEstimate;
use crate::gpu::explain::Explanation;
use crate::gpu::options::Readback;
use crate::gpu::prepared::PreparedMeshes;
use crate::gpu::renderer::{FrameStats, Renderer, RendererDesc};
use crate::gpu::uploaded::GpuScene;
use crate::model::mesh::{distinct_meshes, Mesh};
use crate::model::scene::MeshKey;
use crate::model::{RenderSettings, RenderedImage, Scene, ShadingModel};
use crate::vulkan::CacheStatus;

/// How to make a session.
#[derive(Clone, Debug, Default)]
pub struct SessionDesc {
    /// The renderer it starts on its first render.
    pub renderer: RendererDesc,
    /// The memory budget in bytes; None: the memory the system has available
    /// (`gpu::available::default_limit`).
    pub max_memory: Option<u64>,
    /// Pick, for every image, the cheapest shading model and sample count whose RMSE against
    /// the reference stays within this (`tools::pick`); None: render as asked.
    pub max_error: Option<f64>,
    /// Where `Setup::ready` counts from (the start of the process); None: not measured.
    pub process_start: Option<Instant>,
}

/// One image to render.
pub struct Request<'a> {
    /// The scene, at its frame.
    pub scene: &'a Scene,
    /// The file it was read from: with the objects' geometry, what decides that two images
    /// share an upload.
    pub source: &'a Path,
    /// How to render it.
    pub settings: RenderSettings,
    /// With `max_error`: the shading model the caller fixed (None: swept).
    pub fixed_shading: Option<ShadingModel>,
    /// With `max_error`: the sample count the caller fixed (None: swept).
    pub fixed_samples: Option<u32>,
}

/// What a session says while it renders, as it happens.
#[derive(Debug)]
pub enum Note<'a> {
    /// A warning of one of the scene's meshes (`Mesh::warnings`).
    Mesh(&'a str),
    /// A warning of the upload (`GpuScene::warnings`).
    Upload(&'a str),
    /// Why `max_error` picked the configuration it did.
    Picked(&'a str),
    /// The renderer started, and its pipeline cache file was ignored (it will be rewritten):
    /// why (`CacheStatus::Ignored`).
    CacheIgnored(&'a str),
    /// `max_error`'s measurements: done of total, the next being what.
    Progress(usize, usize, &'a str),
}

/// The step of a render that failed, for a caller that words each its own way.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// The memory estimate is over the budget (or cannot be made).
    Budget,
    /// The renderer could not start.
    Device,
    /// The device cannot honour the settings (`Renderer::check`).
    Check,
    /// The scene's meshes could not be read or built.
    Meshes,
    /// `max_error`'s pick failed.
    MaxError,
    /// Bringing the shared upload to the scene failed.
    Update,
    /// Uploading the scene failed.
    Upload,
    /// Building the render's pipelines failed.
    Prepare,
    /// The render failed.
    Render,
}

/// A failed render: the step and the library's error.
#[derive(Debug)]
pub struct SessionError {
    /// Where it failed.
    pub step: Step,
    /// Why.
    pub error: Error,
}

impl std::fmt::Display for SessionError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.error.fmt(f)
    }
}

impl std::error::Error for SessionError {}

impl From<SessionError> for Error {
    fn from(error: SessionError) -> Error {
        error.error
    }
}

/// The set-up of the image that started the device, stage by stage, in milliseconds: the
/// device, the meshes (built meanwhile on another thread) and their check and analysis for
/// the upload (`PreparedMeshes`, on the same thread after them), their upload, the pipeline,
/// and from `SessionDesc::process_start` to the first frame ready to record.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Setup {
    /// The renderer's start.
    pub device: f64,
    /// Building (or reading) the meshes, on the second thread.
    pub meshes: f64,
    /// Their check and analysis (`PreparedMeshes::new`), after them on that thread.
    pub analysis: f64,
    /// The upload.
    pub upload: f64,
    /// The render's pipeline (found, where it was built ahead while the meshes were built).
    pub pipeline: f64,
    /// From `SessionDesc::process_start` to the first frame ready to record; 0 without it.
    pub ready: f64,
}

/// One rendered image and what it took.
pub struct Frame {
    /// The image.
    pub image: RenderedImage,
    /// What the frame took and drew.
    pub stats: FrameStats,
    /// The scene rendered (with `max_error`, the picked one).
    pub scene: Scene,
    /// The settings rendered with (with `max_error`, the picked ones).
    pub settings: RenderSettings,
    /// What the render plan decided (`--explain`): of the preparation that built the pipeline
    /// where the first image's set-up built it.
    pub explanation: Option<Explanation>,
    /// The upload's shadow maps, in bytes.
    pub shadow_map_bytes: u64,
    /// The scene's triangles.
    pub triangles: u64,
    /// The image came from the previous image's upload, updated.
    pub updated: bool,
    /// The set-up, for the image that started the device.
    pub setup: Option<Setup>,
    /// With `max_error`: the milliseconds its measurements took (and its cache's reading).
    pub max_error_ms: Option<f64>,
    /// The milliseconds of the render itself: recording, the device's work, the readback.
    pub render_ms: f64,
}

/// What an upload was made from: the same key means `update` can bring it to a new scene
/// without building a mesh.
#[derive(PartialEq)]
struct GeometryKey {
    source: PathBuf,
    objects: Vec<MeshKey>,
    variant: ShadingModel,
}

impl GeometryKey {
    fn of(source: &Path, scene: &Scene, variant: ShadingModel) -> GeometryKey {
        let objects = scene.objects.iter().map(|o| o.mesh_key()).collect();
        GeometryKey { source: source.to_path_buf(), objects, variant }
    }
}

/// A scene's meshes built (one per distinct mesh key), then checked and analysed for `model`
/// (the error of the second part is the upload's).
fn prepared_meshes(scene: &Scene, model: ShadingModel) -> Result<Result<PreparedMeshes>> {
    let normals = ShadingModel::any_needs_normals(&[model]);
    let (meshes, objects, keys) = distinct_meshes(scene, normals)?;
    Ok(PreparedMeshes::shared(meshes, objects, keys, &[model]))
}

/// The renderer in `slot`, started now if it has not been.
fn start<'r>(slot: &'r mut Option<Renderer>, desc: &RendererDesc) -> Result<&'r mut Renderer> {
    match slot {
        Some(renderer) => Ok(renderer),
        empty => Ok(empty.insert(Renderer::new(desc)?)),
    }
}

fn ms_since(start: Instant) -> f64 {
    start.elapsed().as_secs_f64() * 1e3
}

/// The first scene's meshes as the second thread left them: prepared (or the error that
/// building them found), with the milliseconds the building and the preparing took.
type Built = (Result<Result<PreparedMeshes>>, f64, f64);

/// A run of renders on one renderer (see the module).
pub struct Session {
    desc: SessionDesc,
    renderer: Option<Renderer>,
    upload: Option<(GeometryKey, GpuScene)>,
    /// The set-up being measured, until the first image reports it.
    setup: Option<Setup>,
    /// The started renderer's pipeline cache status was said.
    cache_said: bool,
}

impl Session {
    /// A session; its renderer starts on the first render.
    pub fn new(desc: SessionDesc) -> Session {
        Session { desc, renderer: None, upload: None, setup: None, cache_said: false }
    }

    /// The renderer, where one has started.
    pub fn started(&self) -> Option<&Renderer> {
        self.renderer.as_ref()
    }

    /// The renderer, started now if it has not been.
    pub fn renderer(&mut self) -> Result<&mut Renderer> {
        start(&mut self.renderer, &self.desc.renderer)
    }

    /// Drops the shared upload: the next image uploads its scene afresh.
    pub fn forget_upload(&mut self) {
        self.upload = None;
    }

    /// Renders one image; a failure drops the shared upload.
    pub fn render(
        &mut self,
        request: Request,
        notes: &mut dyn FnMut(Note),
    ) -> std::result::Result<Frame, SessionError> {
        let frame = self.render_steps(request, notes);
        if frame.is_err() {
            self.upload = None;
        }
        frame
    }

    fn render_steps(
        &mut self,
        request: Request,
        notes: &mut dyn FnMut(Note),
    ) -> std::result::Result<Frame, SessionError> {
        let at = |step| move |error| SessionError { step, error };
        let Request { scene, source, settings, fixed_shading, fixed_samples } = request;
        let max_error = self.desc.max_error;
        let variants: &[ShadingModel] = match max_error {
            Some(_) => &ShadingModel::ALL,
            None => std::slice::from_ref(&settings.shading.model),
        };
        let key = GeometryKey::of(source, scene, settings.shading.model);
        let shared = max_error.is_none() && self.upload.as_ref().is_some_and(|(k, _)| *k == key);
        // The budget given, or the default with where it came from (said where it refuses: a
        // pod's cgroup limit, not a flag the user never gave).
        let (limit, source) = match self.desc.max_memory {
            Some(limit) => (Some(limit), None),
            None => match available() {
                Some(a) => (Some(a.bytes), Some(a.source)),
                None => (None, None),
            },
        };
        let said = |error: Error| match (&source, error) {
            (Some(source), Error::Invalid { setting: Setting::MaxMemory, message }) => {
                Error::Invalid {
                    setting: Setting::MaxMemory,
                    message: format!(
                        "{message} (no --max-memory was given: the limit is {source})"
                    ),
                }
            }
            (_, error) => error,
        };
        // The scene's triangles and whether some mesh has colours, where the estimate counted
        // them.
        let budget = |readback: Readback| -> Result<Option<MemoryEstimate>> {
            let Some(limit) = limit else { return Ok(None) };
            MemoryEstimate::check_files(scene, limit).map_err(said)?;
            let estimate = match max_error {
                None => MemoryEstimate::of(scene, &settings, readback, variants)?,
                Some(_) => {
                    crate::tools::pick::memory_estimate(scene, &settings, readback, fixed_samples)?
                }
            };
            estimate.check(limit).map_err(said)?;
            Ok(Some(estimate))
        };
        let mut early_meshes = None;
        let mut max_error_ms = None;
        let mut prepared = None;
        if !shared {
            self.upload = None;
            // What the render needs at the least (no readback buffer), before anything is built.
            let estimate = budget(Readback::InPlace).map_err(at(Step::Budget))?;
            if self.renderer.is_none() && max_error.is_none() {
                let (device, built) = self.start_beside_meshes(scene, &settings, estimate.as_ref());
                let device = device.map_err(at(Step::Device))?;
                let (prepared, meshes, analysis) = built.map_err(at(Step::Meshes))?;
                self.setup = Some(Setup { device, meshes, analysis, ..Setup::default() });
                // A mesh that cannot be read or built is said where it would have been.
                early_meshes = Some(prepared);
            }
        }
        let renderer = start(&mut self.renderer, &self.desc.renderer).map_err(at(Step::Device))?;
        if !std::mem::replace(&mut self.cache_said, true) {
            if let CacheStatus::Ignored { reason } = renderer.pipeline_cache_status() {
                notes(Note::CacheIgnored(reason));
            }
        }
        // The budget counts the readback buffer only where the device copies into one (where
        // it reads the target in place, the check above was this one: an OBJ is not read and
        // counted again).
        if !shared && !matches!(renderer.reads_in_place(&settings), Ok(true)) {
            budget(Readback::Copy).map_err(at(Step::Budget))?;
        }
        renderer.check(&settings).map_err(at(Step::Check))?;
        let (scene, settings, mut uploaded) = match self.upload.take() {
            Some((_, mut uploaded)) if shared => {
                renderer.update(&mut uploaded, scene).map_err(at(Step::Update))?;
                (scene.clone(), settings, uploaded)
            }
            _ => {
                let mut meshes = match early_meshes {
                    Some(prepared) => prepared,
                    None => prepared_meshes(scene, settings.shading.model),
                }
                .map_err(at(Step::Meshes))?;
                let built: &[Mesh] = meshes.as_ref().map_or(&[], |p| p.meshes());
                for warning in built.iter().flat_map(|m| &m.warnings) {
                    notes(Note::Mesh(warning));
                }
                let (mut scene, mut settings) = (scene.clone(), settings);
                if let Some(max_error) = max_error {
                    let searching = Instant::now();
                    let ask = crate::tools::pick::Ask {
                        shading: fixed_shading,
                        samples: fixed_samples,
                        max_error,
                        cache: self.desc.renderer.pipeline_cache.as_deref(),
                    };
                    let mut progress =
                        |done, total, what: &str| notes(Note::Progress(done, total, what));
                    let picked =
                        crate::tools::pick::pick(renderer, &scene, &settings, &ask, &mut progress)
                            .map_err(at(Step::MaxError))?;
                    notes(Note::Picked(&picked.why));
                    let model = picked.settings.shading.model;
                    meshes = prepared_meshes(&picked.scene, model).map_err(at(Step::Meshes))?;
                    (scene, settings) = (picked.scene, picked.settings);
                    max_error_ms = Some(searching.elapsed().as_secs_f64() * 1e3);
                }
                let start = Instant::now();
                let variants = [settings.shading.model];
                let uploaded = meshes
                    .and_then(|p| renderer.upload_prepared(&scene, p, &variants))
                    .map_err(at(Step::Upload))?;
                if let Some(mut setup) = self.setup {
                    setup.upload = ms_since(start);
                    let start = Instant::now();
                    renderer.prepare(&uploaded, &settings).map_err(at(Step::Prepare))?;
                    setup.pipeline = ms_since(start);
                    // What --explain says of the pipeline is what this preparation did (the
                    // render then finds it built).
                    prepared = renderer.explanation();
                    setup.ready = self.desc.process_start.map_or(0.0, ms_since);
                    self.setup = Some(setup);
                }
                for warning in uploaded.warnings() {
                    notes(Note::Upload(&warning));
                }
                (scene, settings, uploaded)
            }
        };
        let rendering = Instant::now();
        let (image, stats) =
            renderer.render_with_stats(&mut uploaded, &settings).map_err(at(Step::Render))?;
        let render_ms = rendering.elapsed().as_secs_f64() * 1e3;
        let explanation = match (prepared, renderer.explanation()) {
            (Some(p), Some(e)) if p.pipeline == e.pipeline => Some(p),
            (_, e) => e,
        };
        let (triangles, shadow_map_bytes) = (uploaded.triangle_count, uploaded.shadow_map_bytes());
        if max_error.is_none() {
            self.upload = Some((key, uploaded));
        }
        Ok(Frame {
            image,
            stats,
            scene,
            settings,
            explanation,
            shadow_map_bytes,
            triangles,
            updated: shared,
            setup: self.setup.take(),
            max_error_ms,
            render_ms,
        })
    }

    /// Starts the renderer while the first scene's meshes are built (or read) on a second
    /// thread: each takes tens of milliseconds for a dense mesh, and neither needs the other.
    /// Then the meshes are checked and analysed for the upload (`PreparedMeshes`), which needs
    /// no device either: the upload is left the writing of its buffers. Meanwhile the
    /// pipeline the render most likely needs is built ahead (a wrong guess, or a failure,
    /// leaves it to `prepare`, which reports its own errors). Returns the device's start in
    /// milliseconds, and the prepared meshes (or the error that building them found) with the
    /// milliseconds the building and the preparing took.
    fn start_beside_meshes(
        &mut self,
        scene: &Scene,
        settings: &RenderSettings,
        known: Option<&MemoryEstimate>,
    ) -> (Result<f64>, Result<Built>) {
        let variants = [settings.shading.model];
        let normals = ShadingModel::any_needs_normals(&variants);
        let build = || {
            let start = Instant::now();
            let meshes = distinct_meshes(scene, normals);
            let built = ms_since(start);
            let start = Instant::now();
            let prepared = meshes.map(|(meshes, objects, keys)| {
                PreparedMeshes::shared(meshes, objects, keys, &variants)
            });
            (prepared, built, ms_since(start))
        };
        std::thread::scope(|scope| {
            // The device's start begins once the thread runs: a thread started while the
            // Vulkan loader opens lavapipe (`dlopen`, 25-30 ms) waits for the loader's lock
            // until it is done, to set up its thread-local storage.
            let (entered, running) = std::sync::mpsc::channel::<()>();
            let thread = std::thread::Builder::new().spawn_scoped(scope, move || {
                entered.send(()).ok();
                build()
            });
            running.recv().ok();
            let start = Instant::now();
            let started = self.renderer().map(|_| ms_since(start));
            if let Ok(renderer) = self.renderer() {
                match known {
                    Some(estimate) => renderer.prepare_ahead_estimated(scene, settings, estimate),
                    None => renderer.prepare_ahead(scene, settings),
                }
                .ok();
            }
            // Where no thread could be made, the meshes are built here, after.
            let meshes = match thread {
                Ok(handle) => {
                    handle.join().map_err(|_| Error::internal("building the meshes panicked"))
                }
                Err(_) => Ok(build()),
            };
            (started, meshes)
        })
    }
}
