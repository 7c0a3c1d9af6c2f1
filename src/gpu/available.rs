//! How much memory a render may take when no budget is given: the memory the system has
//! available, or less where the process's control group (a container, a Kubernetes pod, a
//! Slurm job's cgroup) allows less. Without the cgroup's limit a pod of 6 GiB on a host of
//! 64 GiB would take a 20 GiB scene and be killed by the kernel, with no message.
//!
//! Read from /proc and the cgroup file systems: version 2 (`memory.max`, `memory.high`,
//! `memory.current`) and version 1 (`memory.limit_in_bytes`, `memory.usage_in_bytes`), each
//! limit of the process's cgroup and of every ancestor up to the mount's root (a parent's
//! limit binds its children). What the cgroup has already used counts against it, less its
//! inactive file cache, which the kernel gives back first.

use std::path::{Path, PathBuf};

/// The default budget and where it came from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Available {
    /// The bytes a render may take.
    pub bytes: u64,
    /// "the memory available (MemAvailable)" or "the cgroup's memory limit (PATH: LIMIT,
    /// USED in use)", for the messages.
    pub source: String,
}

/// The default budget: the least of the system's available memory and what the process's
/// cgroup has left; `None` where neither can be read.
pub fn available() -> Option<Available> {
    let system = std::fs::read_to_string("/proc/meminfo").ok().and_then(|t| mem_available(&t));
    let cgroup = (|| {
        let cgroups = std::fs::read_to_string("/proc/self/cgroup").ok()?;
        let mounts = std::fs::read_to_string("/proc/self/mountinfo").ok()?;
        cgroup_left(&cgroups, &mounts, Path::new("/"))
    })();
    let system = system.map(|bytes| Available {
        bytes,
        source: "the memory available (MemAvailable in /proc/meminfo)".into(),
    });
    match (system, cgroup) {
        (Some(s), Some(c)) if c.bytes < s.bytes => Some(c),
        (Some(s), _) => Some(s),
        (None, c) => c,
    }
}

/// The default limit in bytes (`available`'s): the memory available, or what the cgroup has
/// left where that is less; none where neither can be read.
pub fn default_limit() -> Option<u64> {
    available().map(|a| a.bytes)
}

/// `MemAvailable` of /proc/meminfo, in bytes.
fn mem_available(meminfo: &str) -> Option<u64> {
    let line = meminfo.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib.saturating_mul(1024))
}

/// A limit file's value: a number of bytes, or `None` for no limit ("max" in version 2, a
/// page-rounded 2^63 in version 1).
fn limit_value(text: &str) -> Option<u64> {
    let value: u64 = text.trim().parse().ok()?;
    (value < 1 << 62).then_some(value)
}

/// Where the process's memory cgroup lies (its folder under `root`, and the mount's own
/// folder, where the walk up stops) and which version it is, from /proc/self/cgroup and
/// /proc/self/mountinfo.
fn cgroup_folder(cgroups: &str, mounts: &str, root: &Path) -> Option<(PathBuf, PathBuf, u8)> {
    // Version 1's memory controller where it is mounted (it then holds the limits), else
    // version 2's single hierarchy.
    let v1 = cgroups.lines().find_map(|line| {
        let mut fields = line.splitn(3, ':');
        let (_, controllers, path) = (fields.next()?, fields.next()?, fields.next()?);
        controllers.split(',').any(|c| c == "memory").then_some(path)
    });
    let v2 = cgroups.lines().find_map(|line| line.strip_prefix("0::"));
    for (version, path) in [(1u8, v1), (2, v2)] {
        let Some(path) = path else { continue };
        for mount in mounts.lines() {
            // ID PARENT MAJOR:MINOR ROOT MOUNT-POINT OPTIONS [OPTIONAL...] - TYPE SOURCE SUPER
            let Some((left, right)) = mount.split_once(" - ") else { continue };
            let left: Vec<&str> = left.split(' ').collect();
            let right: Vec<&str> = right.split(' ').collect();
            let (Some(mount_root), Some(point)) = (left.get(3), left.get(4)) else { continue };
            let fits = match (version, right.first()) {
                (1, Some(&"cgroup")) => {
                    right.get(2).is_some_and(|o| o.split(',').any(|c| c == "memory"))
                }
                (2, Some(&"cgroup2")) => true,
                _ => false,
            };
            if !fits {
                continue;
            }
            // The cgroup's path is from the hierarchy's root; the mount shows `mount_root`
            // of it (a container sees its own cgroup as "/").
            let relative = match *mount_root {
                "/" => path,
                r => path.strip_prefix(r).unwrap_or(path),
            };
            let point = root.join(point.trim_start_matches('/'));
            let folder = point.join(relative.trim_start_matches('/'));
            if folder.is_dir() {
                return Some((folder, point, version));
            }
        }
    }
    None
}

/// What the process's cgroup has left: its least limit (its own or an ancestor's) less what
/// the cgroup uses now beyond its inactive file cache; `None` without a limit.
fn cgroup_left(cgroups: &str, mounts: &str, root: &Path) -> Option<Available> {
    let (folder, top, version) = cgroup_folder(cgroups, mounts, root)?;
    let names: &[&str] =
        if version == 2 { &["memory.max", "memory.high"] } else { &["memory.limit_in_bytes"] };
    let mut least: Option<(u64, PathBuf)> = None;
    let mut at = folder.clone();
    loop {
        for name in names {
            let file = at.join(name);
            if let Some(v) = std::fs::read_to_string(&file).ok().and_then(|t| limit_value(&t)) {
                if least.as_ref().is_none_or(|(l, _)| v < *l) {
                    least = Some((v, file));
                }
            }
        }
        if at == top || !at.pop() || !at.starts_with(&top) {
            break;
        }
    }
    let (limit, file) = least?;
    let read = |name: &str| std::fs::read_to_string(folder.join(name)).ok();
    let usage_file = if version == 2 { "memory.current" } else { "memory.usage_in_bytes" };
    let usage = read(usage_file).and_then(|t| t.trim().parse::<u64>().ok()).unwrap_or(0);
    let inactive_key = if version == 2 { "inactive_file" } else { "total_inactive_file" };
    let inactive = read("memory.stat")
        .and_then(|t| {
            t.lines().find_map(|l| {
                let (key, value) = l.split_once(' ')?;
                (key == inactive_key).then(|| value.trim().parse::<u64>().ok())?
            })
        })
        .unwrap_or(0);
    let used = usage.saturating_sub(inactive);
    Some(Available {
        bytes: limit.saturating_sub(used),
        source: format!(
            "the cgroup's memory limit ({}: {}, {} in use)",
            file.display(),
            super::budget::format_bytes(limit),
            super::budget::format_bytes(used)
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tree(files: &[(&str, &str)]) -> PathBuf {
        use std::sync::atomic::{AtomicU32, Ordering};
        static NEXT: AtomicU32 = AtomicU32::new(0);
        let root = std::env::temp_dir().join(format!(
            "vkshade-available-{}-{}",
            std::process::id(),
            NEXT.fetch_add(1, Ordering::Relaxed)
        ));
        for (path, text) in files {
            let file = root.join(path);
            std::fs::create_dir_all(file.parent().unwrap()).unwrap();
            std::fs::write(file, text).unwrap();
        }
        root
    }

    const V2_MOUNTS: &str =
        "30 24 0:26 / /sys/fs/cgroup rw,nosuid,nodev,noexec,relatime shared:4 - cgroup2 cgroup2 rw\n";
    const V1_MOUNTS: &str =
        "36 32 0:33 / /sys/fs/cgroup/memory rw,relatime - cgroup cgroup rw,memory\n\
         37 32 0:34 / /sys/fs/cgroup/cpu rw,relatime - cgroup cgroup rw,cpu\n";

    #[test]
    fn a_version_2_limit_binds_from_any_ancestor_less_what_is_used() {
        let root = tree(&[
            ("sys/fs/cgroup/pod/memory.max", "6442450944\n"),
            ("sys/fs/cgroup/pod/job/memory.max", "max\n"),
            ("sys/fs/cgroup/pod/job/memory.high", "max\n"),
            ("sys/fs/cgroup/pod/job/memory.current", "1073741824\n"),
            ("sys/fs/cgroup/pod/job/memory.stat", "anon 1\ninactive_file 536870912\nfile 9\n"),
        ]);
        let left = cgroup_left("0::/pod/job\n", V2_MOUNTS, &root).unwrap();
        assert_eq!(left.bytes, 6442450944 - 536870912);
        assert!(
            left.source.contains("pod/memory.max: 6.0 GiB, 512.0 MiB in use"),
            "{}",
            left.source
        );
        // memory.high binds too, where it is lower.
        std::fs::write(root.join("sys/fs/cgroup/pod/job/memory.high"), "2147483648").unwrap();
        assert_eq!(cgroup_left("0::/pod/job\n", V2_MOUNTS, &root).unwrap().bytes, 1610612736);
        // No limit anywhere: none.
        let free = tree(&[("sys/fs/cgroup/a/memory.max", "max\n")]);
        assert_eq!(cgroup_left("0::/a\n", V2_MOUNTS, &free), None);
    }

    #[test]
    fn a_version_1_memory_controller_is_found_beside_others() {
        let root = tree(&[
            ("sys/fs/cgroup/memory/memory.limit_in_bytes", "9223372036854771712\n"),
            ("sys/fs/cgroup/memory/slurm/job_7/memory.limit_in_bytes", "1073741824\n"),
            ("sys/fs/cgroup/memory/slurm/job_7/memory.usage_in_bytes", "104857600\n"),
            (
                "sys/fs/cgroup/memory/slurm/job_7/memory.stat",
                "cache 1\ntotal_inactive_file 4857600\n",
            ),
        ]);
        let cgroups = "9:name=systemd:/\n5:cpu,cpuacct:/\n4:memory:/slurm/job_7\n0::/\n";
        let left = cgroup_left(cgroups, V1_MOUNTS, &root).unwrap();
        assert_eq!(left.bytes, 1073741824 - 100000000);
        // A container that sees its own cgroup as the mount's root.
        let inside = tree(&[("sys/fs/cgroup/memory/memory.limit_in_bytes", "536870912\n")]);
        let mounts = "36 32 0:33 /slurm/job_7 /sys/fs/cgroup/memory rw - cgroup cgroup rw,memory\n";
        let left = cgroup_left("4:memory:/slurm/job_7\n", mounts, &inside).unwrap();
        assert_eq!(left.bytes, 536870912);
    }

    #[test]
    fn meminfo_and_limits_parse() {
        assert_eq!(mem_available("MemTotal: 10 kB\nMemAvailable:    2048 kB\n"), Some(2 << 20));
        assert_eq!(mem_available("MemTotal: 10 kB\n"), None);
        assert_eq!(limit_value("max\n"), None);
        assert_eq!(limit_value("9223372036854771712"), None);
        assert_eq!(limit_value("4096\n"), Some(4096));
    }
}
