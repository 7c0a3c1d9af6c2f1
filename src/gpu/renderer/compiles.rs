//! Pipelines compiled on worker threads (`RenderOptions::background_compiles`), so that a
//! frame whose own pipelines are not built yet is drawn with the uber pipeline meanwhile.

use super::{PipelineKey, RenderPlan, RenderSettings, Renderer, Result};
use crate::gpu::pipelines;
use crate::model::scene::Scene;
use crate::vulkan::pipeline::Pipeline;

/// A compiled pipeline on its way from a worker thread.
type Compiled = (PipelineKey, Result<Pipeline>);

/// Pipelines compiling on worker threads (`RenderOptions::background_compiles`).
pub(super) struct Compiling {
    sender: std::sync::mpsc::Sender<Compiled>,
    receiver: std::sync::Mutex<std::sync::mpsc::Receiver<Compiled>>,
    pending: std::collections::HashSet<PipelineKey>,
    /// Joined before the pipeline cache and the layouts they use go (`Drop`).
    threads: Vec<std::thread::JoinHandle<()>>,
}

impl Compiling {
    /// Waits for every worker.
    pub(super) fn join(&mut self) {
        for thread in self.threads.drain(..) {
            let _ = thread.join();
        }
    }

    pub(super) fn new() -> Compiling {
        let (sender, receiver) = std::sync::mpsc::channel();
        Compiling {
            sender,
            receiver: std::sync::Mutex::new(receiver),
            pending: Default::default(),
            threads: Vec::new(),
        }
    }
}

impl Renderer {
    /// Whether `plan`'s pipelines are all built.
    pub(super) fn built(&self, plan: &RenderPlan) -> bool {
        self.pipelines.contains_key(&plan.key)
            && plan.list_keys.iter().flatten().all(|k| self.pipelines.contains_key(k))
    }

    /// Compiles `key` on a worker thread, unless it is built or on its way.
    pub(super) fn compile_in_background(&mut self, key: PipelineKey) {
        self.compiling.threads.retain(|t| !t.is_finished());
        if self.pipelines.contains_key(&key) || !self.compiling.pending.insert(key) {
            return;
        }
        let (device, layouts, sender) =
            (self.device.clone(), self.layouts.clone(), self.compiling.sender.clone());
        let cache = self.cache.raw;
        let spawned = std::thread::Builder::new().name("vkshade-compile".into()).spawn(move || {
            // The cache is internally synchronized (made without EXTERNALLY_SYNCHRONIZED) and
            // outlives the thread (the renderer joins it first).
            let pipeline = pipelines::graphics(&device, &layouts, cache, &key);
            sender.send((key, pipeline)).ok();
        });
        match spawned {
            Ok(thread) => self.compiling.threads.push(thread),
            // No thread: the frame that needs it builds it.
            Err(_) => {
                self.compiling.pending.remove(&key);
            }
        }
    }

    /// `prepare_ahead` for several scenes at once, for an engine's loading screen: the scenes
    /// (or the variants of one scene: a light added, an effect on) that the coming frames will
    /// draw, each with its settings. The pipelines not built yet are compiled side by side, on
    /// as many worker threads as vkshade's CPU threads allow (`threads::cpu_threads`), and
    /// kept; returns when all are built, each scene's key in order (None where
    /// `prepare_ahead` builds nothing). Every scene and setting is checked as
    /// `prepare_ahead` checks it, before anything is compiled.
    pub fn prepare_ahead_all(
        &mut self,
        scenes: &[(&Scene, &RenderSettings)],
    ) -> Result<Vec<Option<PipelineKey>>> {
        let mut keys = Vec::with_capacity(scenes.len());
        for (scene, settings) in scenes {
            keys.push(RenderPlan::ahead(
                &self.caps,
                scene,
                settings,
                &self.options,
                crate::gpu::plan::Known::default(),
            )?);
        }
        let mut missing = Vec::new();
        for key in keys.iter().flatten() {
            if !self.pipelines.contains_key(key) && !missing.contains(key) {
                missing.push(*key);
            }
        }
        let workers = crate::threads::cpu_threads().clamp(1, missing.len().max(1));
        let (device, layouts, cache) = (&self.device, &self.layouts, self.cache.raw);
        let built: Vec<Compiled> = std::thread::scope(|scope| {
            // Worker w takes keys w, w + workers, ...: each compile is one thread's.
            let handles: Vec<_> = (0..workers)
                .map(|w| {
                    let mine: Vec<PipelineKey> =
                        missing.iter().skip(w).step_by(workers).copied().collect();
                    scope.spawn(move || {
                        mine.into_iter()
                            .map(|key| (key, pipelines::graphics(device, layouts, cache, &key)))
                            .collect::<Vec<Compiled>>()
                    })
                })
                .collect();
            handles.into_iter().flat_map(|h| h.join().unwrap_or_default()).collect()
        });
        if built.len() != missing.len() {
            return Err(crate::error::Error::internal("a pipeline compile's thread panicked"));
        }
        for (key, pipeline) in built {
            let pipeline = pipeline?;
            self.pipelines.entry(key).or_insert(pipeline);
        }
        Ok(keys)
    }

    /// Waits for every pipeline compiling on a worker thread (`background_compiles`) and takes
    /// them: the next frame that needs one uses it (an engine's loading screen may call it).
    pub fn wait_for_compiles(&mut self) {
        self.compiling.join();
        self.collect_compiled();
    }

    /// Takes the pipelines the workers finished (a failed one is built, and its error said,
    /// by the frame that needs it).
    pub(super) fn collect_compiled(&mut self) {
        let Ok(receiver) = self.compiling.receiver.lock() else { return };
        while let Ok((key, pipeline)) = receiver.try_recv() {
            self.compiling.pending.remove(&key);
            if let Ok(pipeline) = pipeline {
                self.pipelines.entry(key).or_insert(pipeline);
            }
        }
    }
}
