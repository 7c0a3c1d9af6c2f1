//! Pipelines compiled on worker threads (`RenderOptions::background_compiles`), so that a
//! frame whose own pipelines are not built yet is drawn with the uber pipeline meanwhile.

use super::{PipelineKey, RenderPlan, Renderer, Result};
use crate::gpu::pipelines;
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
