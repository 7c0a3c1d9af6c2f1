//! What `--json` says of a run as a whole, on every subcommand: the run record (what ran,
//! where) and an error's kind. Apart from `batch` and `commands`, which both use it.

use vkshade::Renderer;

/// What a run ran on, for its `--json` record: vkshade's version and git commit (where the
/// build knew it), the device and driver (None before one started), the host, and the CPU
/// threads (vkshade's own, and lavapipe's where `LP_NUM_THREADS` says).
pub fn run_record(renderer: Option<&Renderer>) -> serde_json::Value {
    let host =
        std::fs::read_to_string("/proc/sys/kernel/hostname").ok().map(|h| h.trim().to_string());
    let lavapipe = std::env::var("LP_NUM_THREADS").ok().and_then(|t| t.parse::<u32>().ok());
    serde_json::json!({
        "version": env!("CARGO_PKG_VERSION"),
        "commit": option_env!("VKSHADE_GIT_COMMIT"),
        "device": renderer.map(|r| r.info().name.clone()),
        "driver": renderer.map(|r| format!("{} {}", r.info().driver_name, r.info().driver_info)),
        "host": host,
        "threads": vkshade::threads::cpu_threads(),
        "lavapipe_threads": lavapipe,
    })
}

/// The kind of a failure: the library error's (`ErrorKind`), a file system's, or input.
pub fn kind_of(error: &anyhow::Error) -> &'static str {
    if let Some(e) = error.chain().find_map(|c| c.downcast_ref::<vkshade::Error>()) {
        return kind_name(e.kind());
    }
    if error.chain().any(|c| c.downcast_ref::<std::io::Error>().is_some()) {
        return "file_system";
    }
    "input"
}

/// `ErrorKind` as the JSON records write it.
pub fn kind_name(kind: vkshade::ErrorKind) -> &'static str {
    use vkshade::ErrorKind as K;
    match kind {
        K::Input => "input",
        K::Unsupported => "unsupported",
        K::Environment => "environment",
        K::Device => "device",
        K::DeviceLost => "device_lost",
        K::FileSystem => "file_system",
        K::Misuse => "misuse",
        K::Internal => "internal",
        _ => "other",
    }
}
