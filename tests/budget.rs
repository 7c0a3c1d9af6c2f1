//! The memory budget: the estimate against the measured peak resident set size of real
//! renders, and a scene over the budget refused before anything large is allocated.

use std::path::Path;
use std::process::Command;

use vkshade::gpu::budget::MemoryEstimate;
use vkshade::{ColorFormat, RenderSettings, Scene, ShadingModel};

/// Runs `vkshade render` and returns its peak resident set size in bytes, as it reports it
/// (`--json`'s `peak_rss`, VmHWM: the process's own memory since it started, which a parent's
/// `wait4` cannot give, since a spawned child counts its parent's pages until it execs).
fn peak_rss(args: &[&str]) -> u64 {
    let run = Command::new(env!("CARGO_BIN_EXE_vkshade"))
        .arg("render")
        .args(args)
        // Every run compiles its pipelines (a cached one would lower the peak by LLVM's share).
        .args(["--force", "--json", "--no-pipeline-cache"])
        .env_remove("VKSHADE_VALIDATION")
        .output()
        .unwrap();
    assert!(run.status.success(), "render {args:?}: {}", String::from_utf8_lossy(&run.stderr));
    let first = String::from_utf8_lossy(&run.stdout).lines().next().unwrap_or_default().to_string();
    let object: serde_json::Value = serde_json::from_str(&first).unwrap();
    object["peak_rss"].as_u64().unwrap()
}

/// The least peak of `runs` runs: a process's peak has noise that mostly adds (threads of the
/// driver's shader compiler that overlap on a busy machine).
fn least_rss(args: &[&str], runs: usize) -> u64 {
    rss_range(args, runs).0
}

/// The least and the greatest peak of `runs` runs. The peak can also come out lower: where a
/// second thread's arrays (flat's, built beside the mesh's check) are freed before the
/// device's memory grows, 70 MB against the usual 78 for the flat case below.
fn rss_range(args: &[&str], runs: usize) -> (u64, u64) {
    let peaks: Vec<u64> = (0..runs).map(|_| peak_rss(args)).collect();
    let least = peaks.iter().copied().min().unwrap_or(0);
    (least, peaks.into_iter().max().unwrap_or(0))
}

/// A sphere and, behind it, a small cube: two objects, so that the pass tests depth (a lone
/// convex object needs no depth buffer, and its memory would go untouched).
fn scene_file(dir: &Path, name: &str, model: &str, segments: u32, size: u32) -> String {
    let text = format!(
        "[output]\nwidth = {size}\nheight = {size}\n[camera]\neye = [0.0, 0.5, 3.5]\n\
         target = [0.0, 0.0, 0.0]\n[shading]\nmodel = \"{model}\"\n[[light]]\ntype = \"point\"\n\
         position = [2.0, 3.0, 3.0]\n[[object]]\nshape = \"sphere\"\nsegments = {segments}\n\
         rings = {}\n[[object]]\nshape = \"cube\"\nsize = 0.1\ntranslate = [0.0, 0.0, -5.0]\n",
        segments / 2
    );
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

/// `scene_file`'s Phong scene with the sphere's material given the map `key` (`diffuse_map`,
/// `normal_map`) of the shipped studs: texture coordinates, and for a normal map tangents.
fn mapped_scene_file(dir: &Path, name: &str, key: &str, segments: u32) -> String {
    let path = scene_file(dir, name, "phong", segments, 64);
    let studs = assets_scene("bumps.png").replace('\\', "/");
    let text = std::fs::read_to_string(&path).unwrap().replacen(
        &format!("rings = {}\n", segments / 2),
        &format!("rings = {}\nmaterial = {{ {key} = \"{studs}\" }}\n", segments / 2),
        1,
    );
    std::fs::write(&path, text).unwrap();
    path
}

/// A scene of one OBJ: a rippled grid of `n` x `n` quads (2 n² triangles), written as text
/// the way exporters write it, so that the file's own size counts as it does for real meshes.
fn obj_scene_file(dir: &Path, name: &str, model: &str, n: usize) -> String {
    obj_scene_file_with(dir, name, model, n, Colors::None)
}

/// How `obj_scene_file_with` colours the grid's vertices.
#[derive(Clone, Copy, PartialEq)]
enum Colors {
    None,
    /// A colour a vertex line, one vertex line a point: no seam.
    Smooth,
    /// Each triangle its own three vertex lines in a colour of its own: every point a seam
    /// (the corners' path, the most a colour costs).
    Faceted,
}

/// `obj_scene_file`, its vertices coloured as `colors` says.
fn obj_scene_file_with(dir: &Path, name: &str, model: &str, n: usize, colors: Colors) -> String {
    use std::fmt::Write;
    let mut obj = String::new();
    let point = |i: usize, j: usize| {
        let (x, y) = (i as f64 / n as f64 * 2.0 - 1.0, j as f64 / n as f64 * 2.0 - 1.0);
        (x, y, 0.1 * (5.0 * x).sin() * (4.0 * y).cos())
    };
    if colors == Colors::Faceted {
        let mut t = 0;
        for i in 0..n {
            for j in 0..n {
                let corners = [point(i, j), point(i + 1, j), point(i + 1, j + 1), point(i, j + 1)];
                for triangle in [[0, 2, 3], [0, 3, 1]] {
                    let (r, g) = ((t * 7 % 10) as f64 / 10.0, (t * 3 % 10) as f64 / 10.0);
                    for k in triangle {
                        let (x, y, z) = corners[k];
                        let _ = writeln!(obj, "v {x:.6} {y:.6} {z:.6} {r:.1} {g:.1} 0.5");
                    }
                    t += 1;
                }
            }
        }
        for t in 0..t {
            let _ = writeln!(obj, "f {} {} {}", 3 * t + 1, 3 * t + 2, 3 * t + 3);
        }
    } else {
        for i in 0..=n {
            for j in 0..=n {
                let (x, y, z) = point(i, j);
                let color = match colors {
                    Colors::Smooth => format!(" {:.4} 0.5 {:.4}", x.abs(), y.abs()),
                    _ => String::new(),
                };
                let _ = writeln!(obj, "v {x:.6} {y:.6} {z:.6}{color}");
            }
        }
        for i in 0..n {
            for j in 0..n {
                let a = i * (n + 1) + j + 1;
                let (b, c, d) = (a + 1, a + n + 1, a + n + 2);
                let _ = writeln!(obj, "f {a} {c} {d}\nf {a} {d} {b}");
            }
        }
    }
    let mesh = dir.join(format!("{name}.obj"));
    std::fs::write(&mesh, obj).unwrap();
    // At 1024 x 1024 a triangle covers about a pixel (none is culled as covering no pixel
    // centre: the driver holds them all, as the estimate counts).
    let text = format!(
        "[output]\nwidth = 1024\nheight = 1024\n[camera]\neye = [0.0, 0.5, 3.5]\n\
         target = [0.0, 0.0, 0.0]\n[shading]\nmodel = \"{model}\"\n[[light]]\ntype = \"point\"\n\
         position = [2.0, 3.0, 3.0]\n[[object]]\nmesh = \"{name}.obj\"\n"
    );
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

/// `n` x `n` small cubes of one mesh key in a grid: what objects cost beyond their one mesh.
fn cubes_file(dir: &Path, name: &str, n: usize) -> String {
    let mut text = String::from(
        "[output]\nwidth = 64\nheight = 64\n[camera]\neye = [0.0, 0.0, 200.0]\nfar = 500.0\n\
         [[light]]\ntype = \"point\"\nposition = [10.0, 20.0, 250.0]\n",
    );
    for k in 0..n * n {
        let (x, y) = ((k % n) as f64 - n as f64 / 2.0, (k / n) as f64 - n as f64 / 2.0);
        text += &format!(
            "[[object]]\nshape = \"cube\"\nsize = 0.3\ntranslate = [{}, {}, 0.0]\n",
            0.5 * x,
            0.5 * y
        );
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

fn estimate(path: &str, format: ColorFormat, samples: u32, depth: bool) -> u64 {
    let scene = Scene::load(path).unwrap();
    let mut settings = RenderSettings::new(&scene, format);
    settings.samples = samples;
    settings.depth = depth;
    // As `render` resolves it on the device at hand (lavapipe reads its target in place).
    let renderer = vkshade::Renderer::new(&vkshade::RendererDesc::default()).unwrap();
    let readback = match renderer.reads_in_place(&settings).unwrap_or(false) {
        true => vkshade::Readback::InPlace,
        false => vkshade::Readback::Copy,
    };
    MemoryEstimate::of(&scene, &settings, readback, &[settings.shading.model]).unwrap().total()
}

/// What a render takes beyond a small one, measured and estimated: the estimate may be
/// generous (at most 1.6 times the most that a run took) but not short (at least 0.9 times
/// the least).
#[test]
fn the_estimate_follows_the_measured_memory() {
    let dir = crate::common::output_dir("budget");
    let out_png = dir.join("out.png").display().to_string();
    let out_exr = dir.join("out.exr").display().to_string();
    let small = scene_file(&dir, "small.toml", "phong", 32, 64);
    let base_rss = least_rss(&[&small, "-o", &out_png], 3);
    let base_estimate = estimate(&small, ColorFormat::Unorm8, 1, false);
    // The dense spheres at 1024 x 1024, where a triangle covers about a pixel: at 64 x 64
    // nearly all of them are culled as covering no pixel centre (`gpu::small_triangles`), so
    // the driver never holds them and the estimate, which counts them, is generous there.
    let cases = [
        ("geometry, Phong", scene_file(&dir, "dense.toml", "phong", 768, 1024), "png", 1, false),
        ("geometry, flat", scene_file(&dir, "flat.toml", "flat", 768, 1024), "png", 1, false),
        ("OBJ, Phong", obj_scene_file(&dir, "grid", "phong", 448), "png", 1, false),
        ("OBJ, flat", obj_scene_file(&dir, "flatgrid", "flat", 448), "png", 1, false),
        (
            "coloured OBJ, Phong",
            obj_scene_file_with(&dir, "cgrid", "phong", 448, Colors::Smooth),
            "png",
            1,
            false,
        ),
        (
            "coloured OBJ, flat",
            obj_scene_file_with(&dir, "cflat", "flat", 448, Colors::Smooth),
            "png",
            1,
            false,
        ),
        ("pixels, PNG", scene_file(&dir, "big.toml", "phong", 32, 2048), "png", 1, false),
        ("pixels, PNG, MSAA", scene_file(&dir, "msaa.toml", "phong", 32, 1536), "png", 4, false),
        ("pixels, EXR", scene_file(&dir, "exr.toml", "phong", 32, 2048), "exr", 1, false),
        ("pixels, EXR + depth", scene_file(&dir, "z.toml", "phong", 32, 1536), "exr", 1, true),
        ("objects, 40k cubes of one mesh", cubes_file(&dir, "cubes.toml", 200), "png", 1, false),
        (
            "textured geometry, Phong",
            mapped_scene_file(&dir, "uv.toml", "diffuse_map", 768),
            "png",
            1,
            false,
        ),
        (
            "normal-mapped geometry, Phong",
            mapped_scene_file(&dir, "nm.toml", "normal_map", 768),
            "png",
            1,
            false,
        ),
    ];
    for (what, scene, format, samples, depth) in cases {
        let output = if format == "png" { &out_png } else { &out_exr };
        let samples_text = samples.to_string();
        let mut args = vec![scene.as_str(), "-o", output, "--samples", &samples_text];
        if depth {
            args.push("--depth");
        }
        let color = if format == "png" { ColorFormat::Unorm8 } else { ColorFormat::Float32 };
        let estimated = (estimate(&scene, color, samples, depth) - base_estimate) as f64;
        let (least, mut most) = rss_range(&args, 3);
        // The peak is the sum of what the process's two threads hold only where they overlap
        // (a mesh file's reading beside the device's start and its compile), which the
        // estimate counts as a sum; in a full test run's load they can miss each other in
        // every run (an OBJ's 86 MB peaked at 48 MB in all three). So the generous side takes
        // the best of three tries of 3 runs; the short side keeps the first try's.
        for _ in 0..2 {
            if estimated / (most.saturating_sub(base_rss) as f64) <= 1.6 {
                break;
            }
            eprintln!("{what}: peaks of at most {most} bytes, measured again");
            most = most.max(rss_range(&args, 3).1);
        }
        let measured = least.saturating_sub(base_rss) as f64;
        let measured_most = most.saturating_sub(base_rss) as f64;
        let (ratio, ratio_most) = (estimated / measured, estimated / measured_most);
        eprintln!("{what}: measured {measured:.0}-{measured_most:.0}, estimated {estimated:.0}, ratio {ratio_most:.2}-{ratio:.2}");
        assert!(ratio >= 0.9, "{what}: estimated {estimated:.0} bytes for a measured {measured:.0} (ratio {ratio:.2})");
        assert!(ratio_most <= 1.6, "{what}: estimated {estimated:.0} bytes for a measured {measured_most:.0} (ratio {ratio_most:.2})");
    }
    // Vertex colours at their most (every corner a seam, the corners' path): never short.
    // (Generous by 1.7: such a file's text is three times as long, counted twice.)
    let faceted = obj_scene_file_with(&dir, "fgrid", "phong", 448, Colors::Faceted);
    let measured = least_rss(&[&faceted, "-o", &out_png], 2).saturating_sub(base_rss) as f64;
    let estimated = (estimate(&faceted, ColorFormat::Unorm8, 1, false) - base_estimate) as f64;
    assert!(estimated >= measured, "faceted colours: estimated {estimated:.0} for {measured:.0}");
    // The base itself: the device and driver measured against the constant.
    let base = vkshade::gpu::budget::BASE_BYTES as f64;
    assert!((0.9..=1.6).contains(&(base / base_rss as f64)), "base: {base_rss} measured");
}

/// `--max-error` measures every variant at its finest tessellation against an f64 reference
/// of the render's size: its estimate counts that (it took 2.8 GB at 1024² under a 300M
/// budget, the reference's samples all held at once), within the same bounds as a render's,
/// and a budget that holds the render but not the measurements refuses it.
#[test]
fn a_max_error_render_is_counted_with_its_measurements() {
    let dir = crate::common::output_dir("budget-max-error");
    let scene = assets_scene("sphere_phong.toml");
    let out = dir.join("picked.png").display().to_string();
    let size = ["--width", "768", "--height", "768"];
    let measured =
        peak_rss(&[&scene, "-o", &out, "--max-error", "0.05", size[0], size[1], size[2], size[3]]);
    let parsed = Scene::load(&scene).unwrap();
    let mut settings = RenderSettings::new(&parsed, ColorFormat::Unorm8);
    (settings.width, settings.height) = (768, 768);
    let readback = vkshade::Readback::InPlace;
    let estimated =
        vkshade::tools::pick::memory_estimate(&parsed, &settings, readback, None).unwrap().total();
    let ratio = estimated as f64 / measured as f64;
    eprintln!("--max-error at 768²: measured {measured}, estimated {estimated}, ratio {ratio:.2}");
    assert!((0.9..=1.6).contains(&ratio), "estimated {estimated} for a measured {measured}");
    let plain = MemoryEstimate::of(&parsed, &settings, readback, &[ShadingModel::Phong]).unwrap();
    let between = (plain.total() + estimated) / 2;
    let run = Command::new(env!("CARGO_BIN_EXE_vkshade"))
        .args(["render", &scene, "-o", &out, "--force", "--max-error", "0.05"])
        .args(size)
        .args(["--max-memory", &between.to_string()])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("--max-memory: the render needs about"), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    // Without --max-error the same budget holds the render.
    let run = Command::new(env!("CARGO_BIN_EXE_vkshade"))
        .args(["render", &scene, "-o", &out, "--force"])
        .args(size)
        .args(["--max-memory", &between.to_string()])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
}

fn assets_scene(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets").join(name).display().to_string()
}

/// The issue's scene: four spheres of 2^25 triangles each, 415 bytes of TOML that used
/// 10.8 GB. Refused at once, naming the first of the biggest parts; with a budget that holds
/// it, the same check passes (shown on the estimate, not by rendering 134M triangles).
#[test]
fn a_scene_over_the_budget_is_refused_before_it_is_built() {
    let dir = crate::common::output_dir("budget-refused");
    // Four spheres of their own (equal ones would share one mesh).
    let spheres: String = (0..4)
        .map(|k| {
            let radius = 1.0 + 0.01 * f64::from(k);
            format!("[[object]]\nshape = \"sphere\"\nradius = {radius}\nsegments = 4096\nrings = 4097\n")
        })
        .collect();
    let text = format!(
        "[camera]\neye = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n[[light]]\ntype = \"point\"\n\
         position = [2.0, 2.0, 2.0]\n{spheres}"
    );
    let scene = dir.join("huge.toml");
    std::fs::write(&scene, text).unwrap();
    let out = dir.join("huge.png");
    std::fs::write(&out, b"existing").unwrap();
    let run = |limit: &str| {
        Command::new(env!("CARGO_BIN_EXE_vkshade"))
            .args(["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap()])
            .args(["--max-memory", limit])
            .output()
            .unwrap()
    };
    let refused = run("16G");
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert_eq!(refused.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("huge.toml: --max-memory"), "{stderr}");
    assert!(stderr.contains("object[0] (sphere, 33554432 triangles): 4.2 GiB"), "{stderr}");
    assert_eq!(std::fs::read(&out).unwrap(), b"existing");
    let parsed = Scene::load(&scene).unwrap();
    let settings = RenderSettings::new(&parsed, ColorFormat::Unorm8);
    let estimate =
        MemoryEstimate::of(&parsed, &settings, vkshade::Readback::Auto, &[ShadingModel::Phong])
            .unwrap();
    assert!(estimate.check(40 << 30).is_ok());
    assert!(estimate.check(16 << 30).is_err());
    // A bad size is a usage error naming the flag.
    let bad = run("lots");
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--max-memory"));
}

/// An OBJ larger than the budget by its size alone is refused before it is read: a sparse
/// 1.5 GiB file under `--max-memory 100M` leaves the process far below the file's size (the
/// peak measured by `wait4` on that child alone).
#[test]
fn an_obj_too_large_for_the_budget_is_refused_before_it_is_read() {
    let dir = crate::common::output_dir("budget-obj-size");
    let obj = dir.join("huge.obj");
    std::fs::File::create(&obj).unwrap().set_len(3 << 29).unwrap();
    let scene = dir.join("huge.toml");
    std::fs::write(
        &scene,
        "[camera]\neye = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n[[light]]\ntype = \"point\"\n\
         position = [2.0, 2.0, 2.0]\n[[object]]\nmesh = \"huge.obj\"\n",
    )
    .unwrap();
    let out = dir.join("huge.png");
    #[allow(clippy::zombie_processes, reason = "reaped by the wait4 below, for its rusage")]
    let mut child = Command::new(env!("CARGO_BIN_EXE_vkshade"))
        .args(["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap()])
        .args(["--max-memory", "100M"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
    let (mut status, mut usage) = (0, unsafe { std::mem::zeroed::<libc::rusage>() });
    // SAFETY: waits for this test's own child, writing into locals.
    let waited = unsafe { libc::wait4(child.id() as i32, &mut status, 0, &mut usage) };
    assert_eq!(waited, child.id() as i32);
    assert_eq!(libc::WEXITSTATUS(status), 1, "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("huge.toml: --max-memory"), "{stderr}");
    assert!(stderr.contains("object[0] ("), "{stderr}");
    assert!(
        stderr.contains("huge.obj): 3.0 GiB of OBJ text, refused before it is read"),
        "{stderr}"
    );
    let peak = usage.ru_maxrss as u64 * 1024;
    assert!(peak < 400 << 20, "peak {peak} bytes: the file was read");
    assert!(!out.exists());
    std::fs::remove_file(&obj).unwrap();
}

/// A memory cgroup of `limit` bytes beside this process's own (version 1 or 2, where this
/// process may make one), or why not.
fn memory_cgroup(limit: u64) -> Result<std::path::PathBuf, String> {
    let cgroups = std::fs::read_to_string("/proc/self/cgroup").map_err(|e| e.to_string())?;
    let line = |f: &dyn Fn(&str) -> Option<String>| cgroups.lines().find_map(f);
    let v1 = line(&|l| {
        let mut parts = l.splitn(3, ':');
        let (_, controllers, path) = (parts.next()?, parts.next()?, parts.next()?);
        controllers.split(',').any(|c| c == "memory").then(|| path.to_string())
    });
    let (folder, file) = match v1 {
        Some(path) => (
            Path::new("/sys/fs/cgroup/memory").join(path.trim_start_matches('/')),
            "memory.limit_in_bytes",
        ),
        None => {
            let path =
                line(&|l| l.strip_prefix("0::").map(str::to_string)).ok_or("no memory cgroup")?;
            let parent = Path::new("/sys/fs/cgroup").join(path.trim_start_matches('/'));
            // Version 2 lends the memory controller to children only where the parent says so.
            std::fs::write(parent.join("cgroup.subtree_control"), "+memory").map_err(|e| {
                format!("cannot enable the memory controller in {}: {e}", parent.display())
            })?;
            (parent, "memory.max")
        }
    };
    let child = folder.join(format!("vkshade-test-{}", std::process::id()));
    std::fs::create_dir(&child).map_err(|e| format!("cannot make {}: {e}", child.display()))?;
    if let Err(e) = std::fs::write(child.join(file), limit.to_string()) {
        let _ = std::fs::remove_dir(&child);
        return Err(format!("cannot limit {}: {e}", child.display()));
    }
    Ok(child)
}

/// No `--max-memory` in a cgroup of 256 MiB (a pod, a Slurm job): the default is the cgroup's
/// limit, not the host's free memory, and a scene that peaks at about 580 MB is refused with
/// one line that says where the limit came from (with the host's free memory as the default
/// it was OOM-killed, with no message).
#[test]
fn the_default_budget_is_the_cgroups_limit() {
    let cgroup = match memory_cgroup(256 << 20) {
        Ok(cgroup) => cgroup,
        Err(why) => {
            eprintln!("SKIPPED the_default_budget_is_the_cgroups_limit: {why}");
            return;
        }
    };
    let dir = crate::common::output_dir("budget-cgroup");
    let spheres: String = (0..4)
        .map(|k| {
            let radius = 1.0 + 0.01 * f64::from(k);
            format!("[[object]]\nshape = \"sphere\"\nradius = {radius}\nsegments = 2048\nrings = 1025\n")
        })
        .collect();
    let scene = dir.join("pod.toml");
    std::fs::write(
        &scene,
        format!(
            "[camera]\neye = [0.0, 0.0, 5.0]\ntarget = [0.0, 0.0, 0.0]\n[[light]]\ntype = \"point\"\n\
             position = [2.0, 2.0, 2.0]\n{spheres}"
        ),
    )
    .unwrap();
    let out = dir.join("pod.png");
    let _ = std::fs::remove_file(&out);
    let run = Command::new("sh")
        .arg("-c")
        .arg(r#"echo $$ > "$1/cgroup.procs" && exec "$2" render "$3" -o "$4""#)
        .args(["sh", cgroup.to_str().unwrap(), env!("CARGO_BIN_EXE_vkshade")])
        .args([scene.to_str().unwrap(), out.to_str().unwrap()])
        .output()
        .unwrap();
    let _ = std::fs::remove_dir(&cgroup);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(stderr.contains("pod.toml: --max-memory: the render needs about"), "{stderr}");
    assert!(
        stderr.contains("no --max-memory was given: the limit is the cgroup's memory limit ("),
        "{stderr}"
    );
    assert!(!out.exists());
}

/// The library's own budget: an upload over `RendererDesc::max_memory` is refused.
#[test]
fn an_upload_over_the_renderers_budget_is_refused() {
    let renderer = vkshade::Renderer::new(&vkshade::RendererDesc {
        validation: true,
        max_memory: Some(64 << 20),
        ..vkshade::RendererDesc::default()
    })
    .unwrap();
    let scene = Scene::from_toml_str(
        "[[light]]\ntype = \"ambient\"\n[[object]]\nshape = \"sphere\"\nsegments = 16\nrings = 8\n",
        Path::new("."),
    )
    .unwrap();
    let error = renderer.upload(&scene, &[ShadingModel::Phong]).unwrap_err();
    assert_eq!(error.setting(), Some(vkshade::Setting::MaxMemory), "{error}");
    assert!(error.to_string().contains("the Vulkan device and driver"), "{error}");
    let counter = renderer.validation_counter();
    drop(renderer);
    assert_eq!(counter.load(std::sync::atomic::Ordering::SeqCst), 0);
}
