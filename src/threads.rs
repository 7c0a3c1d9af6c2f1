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

/// Fills `out[i]` with `value(i)` for every i, in contiguous runs on up to `cpu_threads()`
/// threads (one where `out` is shorter than `min_run` a thread): the same values as a loop,
/// each computed once, whatever the thread count.
pub(crate) fn fill<T: Send>(out: &mut [T], min_run: usize, value: impl Fn(usize) -> T + Sync) {
    let threads = cpu_threads().min(out.len() / min_run.max(1)).max(1);
    if threads == 1 {
        out.iter_mut().enumerate().for_each(|(i, slot)| *slot = value(i));
        return;
    }
    let run = out.len().div_ceil(threads);
    let value = &value;
    std::thread::scope(|scope| {
        for (k, part) in out.chunks_mut(run).enumerate() {
            scope.spawn(move || {
                for (i, slot) in part.iter_mut().enumerate() {
                    *slot = value(k * run + i);
                }
            });
        }
    });
}

/// `fill` for two arrays of one length at once: `(a[i], b[i]) = value(i)` (what one
/// computation gives two of, without an array of pairs to split afterwards).
pub(crate) fn fill_pair<A: Send, B: Send>(
    a: &mut [A],
    b: &mut [B],
    min_run: usize,
    value: impl Fn(usize) -> (A, B) + Sync,
) {
    let len = a.len().min(b.len());
    let threads = cpu_threads().min(len / min_run.max(1)).max(1);
    let run = len.div_ceil(threads).max(1);
    let value = &value;
    let fill_run = move |k: usize, a: &mut [A], b: &mut [B]| {
        for (i, (x, y)) in a.iter_mut().zip(b.iter_mut()).enumerate() {
            (*x, *y) = value(k * run + i);
        }
    };
    if threads == 1 {
        fill_run(0, &mut a[..len], &mut b[..len]);
        return;
    }
    std::thread::scope(|scope| {
        for (k, (a, b)) in a[..len].chunks_mut(run).zip(b[..len].chunks_mut(run)).enumerate() {
            scope.spawn(move || fill_run(k, a, b));
        }
    });
}

/// `values[i] = change(values[i])` for every i, in contiguous runs as `fill` makes them.
pub(crate) fn map_in_place<T: Send + Copy>(
    values: &mut [T],
    min_run: usize,
    change: impl Fn(T) -> T + Sync,
) {
    let threads = cpu_threads().min(values.len() / min_run.max(1)).max(1);
    if threads == 1 {
        values.iter_mut().for_each(|v| *v = change(*v));
        return;
    }
    let run = values.len().div_ceil(threads);
    let change = &change;
    std::thread::scope(|scope| {
        for part in values.chunks_mut(run) {
            scope.spawn(move || part.iter_mut().for_each(|v| *v = change(*v)));
        }
    });
}
