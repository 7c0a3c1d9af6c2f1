//! How many CPU threads vkshade's own work may take (the reference's rasterising, the
//! clusters' analysis): the process's allowance (`available_parallelism`, which follows its
//! CPU affinity and its cgroup's CPU quota: a Slurm `--cpus-per-task`, a Kubernetes CPU
//! limit), or fewer where `set_cpu_threads` says so. The base of the house beside `error`:
//! every layer may use it. The driver's own threads (lavapipe's `LP_NUM_THREADS`) are the
//! driver's; the command line's `--threads` sets both.

use std::sync::atomic::{AtomicUsize, Ordering};

/// 0: not set, the allowance.
static LIMIT: AtomicUsize = AtomicUsize::new(0);

/// Limits vkshade's own CPU threads to `threads` (at least 1); 0 gives the allowance back.
pub fn set_cpu_threads(threads: usize) {
    LIMIT.store(threads, Ordering::Relaxed);
}

/// The threads vkshade's own work may take: the limit set, else the process's allowance.
pub fn cpu_threads() -> usize {
    match LIMIT.load(Ordering::Relaxed) {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        n => n,
    }
}
