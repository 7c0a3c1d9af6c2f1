//! Which Vulkan drivers the loader opens. At the instance's creation the loader opens every
//! driver installed, whether or not its hardware is there: on a machine without a GPU, Mesa's
//! Intel and AMD drivers (tens of megabytes of code, relocated at every start) cost 8-15 ms
//! of a start of 40, to find no device. Each of Mesa's hardware drivers drives its device
//! through a DRM render node only, so where `/dev/dri` has none, the command line asks the
//! loader (`VK_LOADER_DRIVERS_DISABLE`, Vulkan loader 1.3.234 and later; older loaders ignore
//! it) to leave them closed. Software drivers (lavapipe, SwiftShader), drivers of other
//! vendors and drivers for other kinds of device nodes (NVIDIA's, Microsoft's dozen) stay
//! open: the devices found are the same.
//!
//! Where the user names drivers (any of the loader's variables below is set, even empty),
//! nothing is changed; nor under validation (`VKSHADE_VALIDATION=1`), where the loader would
//! warn of each driver left closed, and every warning fails a validated run.

use std::path::Path;

/// The manifests of Mesa's drivers for devices behind a DRM render node.
const RENDER_NODE_DRIVERS: &[&str] = &[
    "intel_icd",
    "intel_hasvk_icd",
    "radeon_icd",
    "nouveau_icd",
    "freedreno_icd",
    "panfrost_icd",
    "broadcom_icd",
    "asahi_icd",
    "powervr_mesa_icd",
    "virtio_icd",
];

/// The loader's variables that choose drivers: any of them set leaves the choice to the user.
const USER_CHOICE: &[&str] = &[
    "VK_ICD_FILENAMES",
    "VK_DRIVER_FILES",
    "VK_ADD_DRIVER_FILES",
    "VK_LOADER_DRIVERS_SELECT",
    "VK_LOADER_DRIVERS_DISABLE",
];

/// The value for `VK_LOADER_DRIVERS_DISABLE`, or None where it should stay unset: the user
/// chose (`is_set` says which variables are set) or a render node exists in `dri`.
fn drivers_to_disable(is_set: impl Fn(&str) -> bool, dri: &Path) -> Option<String> {
    if USER_CHOICE.iter().any(|v| is_set(v)) || has_render_node(dri) {
        return None;
    }
    Some(RENDER_NODE_DRIVERS.iter().map(|d| format!("{d}.*")).collect::<Vec<_>>().join(","))
}

/// Whether `dri` holds a render node (`renderD128`...); an unreadable directory counts as
/// one (nothing is left closed on a doubt).
fn has_render_node(dri: &Path) -> bool {
    match std::fs::read_dir(dri) {
        Ok(entries) => {
            entries.flatten().any(|e| e.file_name().to_string_lossy().starts_with("renderD"))
        }
        Err(e) => e.kind() != std::io::ErrorKind::NotFound,
    }
}

/// Leaves Mesa's render-node drivers closed where no render node exists (see the module).
///
/// # Safety
/// Sets an environment variable: call before any other thread exists.
pub unsafe fn skip_absent_hardware() {
    if super::commands::validation_from_env() {
        return;
    }
    let dri = Path::new("/dev/dri");
    if let Some(value) = drivers_to_disable(|v| std::env::var_os(v).is_some(), dri) {
        // SAFETY: per this function's contract, no other thread reads the environment.
        unsafe { std::env::set_var("VK_LOADER_DRIVERS_DISABLE", value) };
    }
}

/// `--threads N`, or the process's CPU allowance where it is less than the machine's: what
/// vkshade's own work takes (`vkshade::threads`) and, where `LP_NUM_THREADS` is not set,
/// what lavapipe takes. lavapipe counts the machine's cores, not the process's affinity or
/// cgroup quota: without this, two shards under `parallel -j2` (or a Slurm task of 2 CPUs
/// on a 64-core node) each start a thread per core.
pub fn limit_threads(threads: Option<u32>) {
    let allowance = std::thread::available_parallelism().map_or(1, |n| n.get());
    // SAFETY: sysconf reads a number and touches no memory of ours.
    let online = usize::try_from(unsafe { libc::sysconf(libc::_SC_NPROCESSORS_ONLN) }).unwrap_or(0);
    let threads = match threads {
        Some(n) => n as usize,
        None if allowance < online => allowance,
        None => return,
    };
    vkshade::threads::set_cpu_threads(threads);
    if std::env::var_os("LP_NUM_THREADS").is_none() {
        // Called from `main` before any thread exists (the environment is not yet shared).
        std::env::set_var("LP_NUM_THREADS", threads.to_string());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_without_a_render_node_and_without_the_users_choice() {
        let nowhere = Path::new("/nonexistent/dri");
        let value = drivers_to_disable(|_| false, nowhere).unwrap();
        assert!(value.contains("intel_icd.*") && value.contains("radeon_icd.*"), "{value}");
        assert!(!value.contains("lvp") && !value.contains("nvidia"), "{value}");
        for chosen in USER_CHOICE {
            assert_eq!(drivers_to_disable(|v| v == *chosen, nowhere), None, "{chosen}");
        }
        let dir = std::env::temp_dir().join(format!("vkshade-dri-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("card0"), b"").unwrap();
        assert!(drivers_to_disable(|_| false, &dir).is_some(), "a card node alone");
        std::fs::write(dir.join("renderD128"), b"").unwrap();
        assert_eq!(drivers_to_disable(|_| false, &dir), None, "a render node");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
