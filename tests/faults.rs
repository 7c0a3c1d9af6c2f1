//! Writes are complete or absent, through the file system's faults: a full disk (a 64 KiB
//! tmpfs, where this machine lets the tests mount one), a signal during the write, a name at
//! the file system's limit, a symlinked output. After every fault: an error naming the path, a
//! non-zero exit, no partial file, an existing output byte-identical.

use std::path::{Path, PathBuf};
use std::process::Command;

fn vkshade() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_vkshade"));
    command.env_remove("VKSHADE_VALIDATION");
    command
}

fn sphere() -> PathBuf {
    crate::common::root().join("assets/sphere_phong.toml")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vkshade-faults-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn partials(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("partial"))
        .collect()
}

fn render(out: &Path) -> std::process::Output {
    vkshade()
        .args(["render", sphere().to_str().unwrap(), "-o", out.to_str().unwrap()])
        .args(["--width", "64", "--height", "48", "--no-pipeline-cache"])
        .output()
        .unwrap()
}

#[test]
fn a_full_disk_is_an_error_and_the_old_file_stays() {
    let dir = scratch("full");
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs", dir.to_str().unwrap()])
        .output()
        .is_ok_and(|o| o.status.success());
    if !mounted {
        eprintln!("skipped: mounting a small tmpfs is not allowed here (needs root)");
        return;
    }
    let out = dir.join("out.png");
    let made = render(&out);
    assert!(made.status.success(), "{}", String::from_utf8_lossy(&made.stderr));
    let before = std::fs::read(&out).unwrap();
    // Fill the disk.
    let filler = dir.join("filler");
    let mut size = 64 * 1024;
    while size >= 1 {
        let _ = std::fs::OpenOptions::new()
            .append(true)
            .create(true)
            .open(&filler)
            .and_then(|mut f| std::io::Write::write_all(&mut f, &vec![0u8; size]));
        size /= 2;
    }
    for target in [out.clone(), dir.join("new.png"), dir.join("new.exr")] {
        let failed = render(&target);
        let stderr = String::from_utf8_lossy(&failed.stderr);
        assert!(!failed.status.success(), "{}: a full disk must fail", target.display());
        assert!(
            stderr.contains(target.to_str().unwrap()) && stderr.contains("writing"),
            "{stderr}"
        );
        assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
        assert!(partials(&dir).is_empty(), "{:?}", partials(&dir));
    }
    assert_eq!(std::fs::read(&out).unwrap(), before, "the old output is byte-identical");
    assert!(!dir.join("new.png").exists() && !dir.join("new.exr").exists());
    let _ = Command::new("umount").arg(&dir).output();
    let _ = std::fs::remove_dir_all(&dir);
}

/// A render into `out` whose write pauses `ms` with its temporary file open, returned once
/// that file exists (the write has begun).
fn paused_in_its_write(out: &Path, ms: u32) -> std::process::Child {
    let child = vkshade()
        .args(["render", sphere().to_str().unwrap(), "-o", out.to_str().unwrap()])
        .args(["--width", "32", "--height", "24", "--no-pipeline-cache"])
        .env("VKSHADE_FAULT_WRITE_PAUSE_MS", ms.to_string())
        .spawn()
        .unwrap();
    let dir = out.parent().unwrap();
    let start = std::time::Instant::now();
    while partials(dir).is_empty() {
        assert!(start.elapsed().as_secs() < 60, "the write never began");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child
}

#[test]
fn a_signal_during_the_write_leaves_no_partial_file() {
    let dir = scratch("signal");
    let out = dir.join("out.png");
    assert!(render(&out).status.success());
    let before = std::fs::read(&out).unwrap();
    let signals = [
        ("-TERM", 128 + 15),
        ("-INT", 128 + 2),
        ("-HUP", 128 + 1),
        ("-PIPE", 128 + 13),
        ("-ALRM", 128 + 14),
        ("-USR1", 128 + 10),
        ("-USR2", 128 + 12),
    ];
    for (signal, status) in signals {
        let mut child = paused_in_its_write(&out, 5000);
        let killed = Command::new("kill").arg(signal).arg(child.id().to_string()).status().unwrap();
        assert!(killed.success());
        let exit = child.wait().unwrap();
        assert_eq!(exit.code(), Some(status), "{signal}: the conventional status");
        assert!(partials(&dir).is_empty(), "{signal}: {:?}", partials(&dir));
        assert_eq!(std::fs::read(&out).unwrap(), before, "{signal}: the old output is untouched");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_name_at_the_limit_and_a_symlinked_output_are_written() {
    let dir = scratch("names");
    // 249 characters: the temporary name must still fit in 255.
    let long = dir.join(format!("{}.png", "n".repeat(245)));
    let made = render(&long);
    assert!(made.status.success(), "{}", String::from_utf8_lossy(&made.stderr));
    assert!(image::open(&long).is_ok());
    // Through a symlink: the link stays a link, its target gets the image.
    let target = dir.join("real.png");
    std::fs::write(&target, b"old").unwrap();
    let link = dir.join("link.png");
    std::os::unix::fs::symlink("real.png", &link).unwrap();
    let made = render(&link);
    assert!(made.status.success(), "{}", String::from_utf8_lossy(&made.stderr));
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    assert!(image::open(&target).is_ok(), "the link's target holds the image");
    assert!(partials(&dir).is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A folder the renderer may not write to, holding an output it may: the output is written
/// in place. As root (who may write anywhere) the render runs as `nobody` in a root-owned
/// folder; otherwise the folder is made read-only.
#[test]
fn a_read_only_folder_is_an_error_and_its_writable_output_stays_as_it_was() {
    use std::os::unix::fs::PermissionsExt;
    use std::os::unix::process::CommandExt;
    let dir = scratch("read-only");
    let out = dir.join("out.png");
    let other = dir.join("other.png");
    // A whole image the folder's owner made: the run may write the file, not the folder.
    assert!(render(&out).status.success());
    let before = std::fs::read(&out).unwrap();
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o666)).unwrap();
    let root = unsafe { libc::geteuid() } == 0;
    std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o555)).unwrap();
    let run = |target: &Path| {
        let mut command = vkshade();
        command
            .args(["render", sphere().to_str().unwrap(), "-o", target.to_str().unwrap()])
            .args(["--width", "32", "--height", "24", "--no-pipeline-cache"]);
        if root {
            command.uid(65534).gid(65534).env("HOME", "/");
        }
        command.output().unwrap()
    };
    // Never written over in place (a full disk would leave it cut): an error that names the
    // folder, the file byte for byte as it was; a new name likewise.
    for target in [&out, &other] {
        let refused = run(target);
        let stderr = String::from_utf8_lossy(&refused.stderr);
        assert_eq!(refused.status.code(), Some(1), "{stderr}");
        assert!(stderr.contains("may not be written") && stderr.contains("read-only"), "{stderr}");
        assert_eq!(stderr.lines().count(), 1, "{stderr}");
    }
    assert_eq!(std::fs::read(&out).unwrap(), before, "the output is untouched");
    assert!(!other.exists());
    std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o755)).unwrap();
    assert!(partials(&dir).is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Sets a file's modification time `seconds` into the past.
fn age(path: &Path, seconds: i64) {
    use std::os::unix::ffi::OsStrExt;
    let c = std::ffi::CString::new(path.as_os_str().as_bytes()).unwrap();
    let mut now: libc::timespec = unsafe { std::mem::zeroed() };
    unsafe { libc::clock_gettime(libc::CLOCK_REALTIME, &mut now) };
    let then = libc::timespec { tv_sec: now.tv_sec - seconds, tv_nsec: 0 };
    let times = [then, then];
    assert_eq!(unsafe { libc::utimensat(libc::AT_FDCWD, c.as_ptr(), times.as_ptr(), 0) }, 0);
}

/// A temporary file that a killed run left (SIGKILL: no handler runs) is removed by the next
/// run in that folder; one that a live writer holds locked, and one just made, are not.
#[test]
fn a_killed_runs_temporary_file_is_removed_by_the_next_run_in_its_folder() {
    use std::os::unix::io::AsRawFd;
    let dir = scratch("stale");
    let out = dir.join("out.png");
    let mut child = paused_in_its_write(&out, 20000);
    child.kill().unwrap();
    child.wait().unwrap();
    let killed = partials(&dir);
    assert_eq!(killed.len(), 1, "SIGKILL leaves its file: {killed:?}");
    age(&dir.join(&killed[0]), 60);
    // A writer alive (this test holds the lock), and a file too new to judge.
    let held = dir.join(".held.png.0123456789abcdef.partial");
    let held_file = std::fs::File::create(&held).unwrap();
    assert_eq!(unsafe { libc::flock(held_file.as_raw_fd(), libc::LOCK_EX) }, 0);
    age(&held, 60);
    let young = dir.join(".young.png.fedcba9876543210.partial");
    std::fs::write(&young, b"").unwrap();
    assert!(render(&dir.join("next.png")).status.success());
    let mut left = partials(&dir);
    left.sort();
    assert_eq!(left, [".held.png.0123456789abcdef.partial", ".young.png.fedcba9876543210.partial"]);
    drop(held_file);
    let _ = std::fs::remove_dir_all(&dir);
}

/// Two renders of one output at once, each in a PID namespace of its own (two containers:
/// both are PID 1): each writes its own temporary file, both succeed, and the output is one
/// of the two images whole.
#[test]
fn two_pid_namespaces_writing_one_output_each_write_their_own_file() {
    let probe = Command::new("unshare").args(["--pid", "--fork", "true"]).status();
    if !probe.is_ok_and(|s| s.success()) {
        eprintln!("skipped: `unshare --pid --fork` is not allowed here");
        return;
    }
    let dir = scratch("namespaces");
    let out = dir.join("out.png");
    let sizes = [(64u32, 48u32), (40, 20)];
    let children: Vec<_> = sizes
        .iter()
        .map(|(w, h)| {
            Command::new("unshare")
                .args(["--pid", "--fork", env!("CARGO_BIN_EXE_vkshade"), "render"])
                .args([sphere().to_str().unwrap(), "-o", out.to_str().unwrap()])
                .args(["--width", &w.to_string(), "--height", &h.to_string()])
                .arg("--no-pipeline-cache")
                .env_remove("VKSHADE_VALIDATION")
                .env("VKSHADE_FAULT_WRITE_PAUSE_MS", "1500")
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for child in children {
        let done = child.wait_with_output().unwrap();
        assert!(done.status.success(), "{}", String::from_utf8_lossy(&done.stderr));
    }
    let image = image::open(&out).unwrap();
    let size = (image.width(), image.height());
    assert!(sizes.contains(&size), "{size:?}");
    assert!(partials(&dir).is_empty(), "{:?}", partials(&dir));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Runs `command`, failing the test if it has not finished within 30 s (a hang).
fn within_30_s(mut command: Command) -> std::process::Output {
    let mut child = command
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed().as_secs() > 30 {
            let _ = child.kill();
            panic!("hung: {command:?}");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn mkfifo(path: &Path) {
    let made = Command::new("mkfifo").arg(path).status().unwrap();
    assert!(made.success());
}

#[test]
fn fifos_and_special_files_are_refused_before_any_read_blocks() {
    let dir = scratch("fifo");
    let out = dir.join("out.png");
    // The scene itself, and special files named as the scene.
    let fifo_scene = dir.join("scene.toml");
    mkfifo(&fifo_scene);
    for scene in [fifo_scene.clone(), PathBuf::from("/dev/zero"), dir.clone()] {
        let mut command = vkshade();
        command.args(["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap()]);
        let run = within_30_s(command);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(!run.status.success() && !out.exists(), "{}", scene.display());
        assert!(
            stderr.contains("is not a regular file") && stderr.contains(scene.to_str().unwrap()),
            "{stderr}"
        );
        assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    }
    // `diff` of a FIFO, either side.
    assert!(render(&out).status.success());
    for (test, reference) in [(&fifo_scene, &out), (&out, &fifo_scene)] {
        let mut command = vkshade();
        command.args(["diff", test.to_str().unwrap(), reference.to_str().unwrap()]);
        let run = within_30_s(command);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(!run.status.success() && stderr.contains("is not a regular file"), "{stderr}");
    }
    std::fs::remove_file(&out).unwrap();
    // A mesh that is a FIFO.
    let mesh = dir.join("mesh.obj");
    mkfifo(&mesh);
    let scene = dir.join("mesh_scene.toml");
    std::fs::write(&scene, "[[object]]\nmesh = \"mesh.obj\"\n").unwrap();
    let mut command = vkshade();
    command.args(["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    let run = within_30_s(command);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        !run.status.success() && stderr.contains("mesh.obj: is not a regular file"),
        "{stderr}"
    );
    // A pipeline cache that is a FIFO: ignored with a warning, the render goes on.
    let cache = dir.join("cache");
    std::fs::create_dir_all(&cache).unwrap();
    mkfifo(&cache.join("pipelines.bin"));
    let mut command = vkshade();
    command.args(["render", sphere().to_str().unwrap(), "-o", out.to_str().unwrap()]).args([
        "--width",
        "32",
        "--height",
        "24",
        "--pipeline-cache",
        cache.to_str().unwrap(),
    ]);
    let run = within_30_s(command);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("warning: the pipeline cache is ignored")
            && stderr.contains("not a regular file"),
        "{stderr}"
    );
    assert!(run.status.success() && out.exists(), "{stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn homogeneous_vertices_are_divided_before_the_finiteness_check() {
    let dir = scratch("homogeneous");
    let out = dir.join("out.png");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, "[[object]]\nmesh = \"m.obj\"\n").unwrap();
    for (vertex, expected) in [
        ("v 1 0 0 1e-40", "m.obj:1: `v`: x/w, y/w, z/w"),
        ("v 1e38 0 0 0.01", "m.obj:1: `v`: x/w, y/w, z/w"),
        ("v 1 0 0 0", "m.obj:1: `v` has w = 0"),
    ] {
        std::fs::write(dir.join("m.obj"), format!("{vertex}\nv 0 1 0\nv 0 0 1\nf 1 2 3\n"))
            .unwrap();
        let run = render_scene(&scene, &out);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(!run.status.success() && !out.exists(), "{vertex}");
        assert!(stderr.contains(expected), "{vertex}: {stderr}");
    }
    // A proper w divides: this renders.
    std::fs::write(dir.join("m.obj"), "v 2 0 0 2\nv 0 2 0 2\nv 0 0 2 2\nf 1 2 3\n").unwrap();
    assert!(render_scene(&scene, &out).status.success());
    let _ = std::fs::remove_dir_all(&dir);
}

fn render_scene(scene: &Path, out: &Path) -> std::process::Output {
    vkshade()
        .args(["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap()])
        .args(["--width", "16", "--height", "12", "--no-pipeline-cache"])
        .output()
        .unwrap()
}

#[test]
fn diff_refuses_non_finite_images_and_thresholds() {
    let dir = scratch("diff");
    let good = dir.join("good.exr");
    let image = |value: f32| vkshade::RenderedImage {
        width: 2,
        height: 1,
        pixels: vkshade::Pixels::Float32(vec![0.5, 0.5, 0.5, 1.0, value, 0.2, 0.3, 1.0]),
        depth: None,
    };
    vkshade::cpu::image_file::write_image(&good, &image(0.1)).unwrap();
    for (name, value) in [("nan.exr", f32::NAN), ("inf.exr", f32::INFINITY)] {
        let bad = dir.join(name);
        vkshade::cpu::image_file::write_image(&bad, &image(value)).unwrap();
        let run = vkshade()
            .args(["diff", bad.to_str().unwrap(), good.to_str().unwrap()])
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(!run.status.success(), "{name}");
        assert!(stderr.contains(&format!("{name}: pixel (1, 0) holds")), "{stderr}");
    }
    for threshold in ["nan", "-1", "inf"] {
        let run = vkshade()
            .args(["diff", good.to_str().unwrap(), good.to_str().unwrap()])
            .arg(format!("--threshold={threshold}"))
            .output()
            .unwrap();
        assert!(!run.status.success(), "--threshold {threshold}");
        assert!(String::from_utf8_lossy(&run.stderr).contains("--threshold"), "{threshold}");
    }
    let run =
        vkshade().args(["diff", good.to_str().unwrap(), good.to_str().unwrap()]).output().unwrap();
    assert!(run.status.success());
    let _ = std::fs::remove_dir_all(&dir);
}
