//! The command line as a user runs it: every shipped scene renders, every bad input fails
//! with one line that names the file and the key or line, and nothing is written.

use crate::common::cli::{render_at, scratch, vkshade};

use std::path::{Path, PathBuf};
use std::process::Command;

fn assets() -> PathBuf {
    crate::common::root().join("assets")
}

#[test]
fn every_shipped_scene_renders() {
    let dir = scratch("shipped");
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(assets())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 6, "{scenes:?}");
    for scene in scenes {
        let name = scene.file_stem().unwrap().to_string_lossy().into_owned();
        let out = dir.join(format!("{name}.png"));
        // Small sizes keep the run short; the scene's own size is checked below.
        let run = render_at(&scene, &out, (160, 120), &[]);
        assert!(run.status.success(), "{name}: {}", String::from_utf8_lossy(&run.stderr));
        // One line on stderr: the image rendered, its size and variant.
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(stderr.lines().count(), 1, "{name} printed: {stderr}");
        assert!(
            stderr.starts_with(&format!("rendered {} (160 x 120, ", out.display())),
            "{stderr}"
        );
        let image = image::open(&out).unwrap().to_rgba8();
        assert_eq!(image.dimensions(), (160, 120));
        // Something was drawn over the background, and alpha is 1 everywhere.
        let corner = *image.get_pixel(0, 0);
        assert!(image.pixels().any(|p| *p != corner), "{name}: a blank image");
        assert!(image.pixels().all(|p| p.0[3] == 255));
    }
}

#[test]
fn renders_exr_at_the_scene_size_with_flag_overrides() {
    let dir = scratch("exr");
    let out = dir.join("sphere.exr");
    let scene = assets().join("sphere_phong.toml");
    let run = vkshade(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--shading",
        "gouraud",
        "--specular",
        "blinn",
        "--samples",
        "1",
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let image = image::open(&out).unwrap().to_rgba32f();
    assert_eq!(image.dimensions(), (512, 384));
    assert!(image.pixels().all(|p| p.0.iter().all(|v| v.is_finite()) && p.0[3] == 1.0));
    let png = dir.join("sphere.png");
    assert!(vkshade(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
        "--shading",
        "gouraud",
        "--specular",
        "blinn"
    ])
    .status
    .success());
    // The float image, clamped and rounded, is the 8-bit one (to within one step).
    let png = image::open(&png).unwrap().to_rgba8();
    for (f, u) in image.pixels().zip(png.pixels()) {
        for c in 0..3 {
            let expected = vkshade::cpu::image_file::to_unorm8(f.0[c]) as i32;
            assert!((expected - u.0[c] as i32).abs() <= 1);
        }
    }
}

#[test]
fn info_lists_the_device_and_its_limits() {
    let run = vkshade(&["info"]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let text = String::from_utf8(run.stdout).unwrap();
    assert!(
        text.contains("<- chosen") && text.contains("Chosen: #") && text.contains("largest image:"),
        "{text}"
    );
    let help = vkshade(&["render", "--help"]);
    assert!(help.status.success());
    assert!(String::from_utf8_lossy(&help.stdout).contains("--shading"));
}

/// One failing case: the scene text (written to `scene.toml`), extra files, extra arguments,
/// and what the one-line message must contain.
struct Bad<'a> {
    name: &'a str,
    scene: Option<&'a str>,
    files: &'a [(&'a str, &'a str)],
    args: &'a [&'a str],
    expect: &'a [&'a str],
    /// The output's extension.
    extension: &'a str,
}

const SPHERE: &str = "[[object]]\nshape = \"sphere\"\n";

fn assert_fails(case: &Bad) {
    let dir = scratch(&format!("bad-{}", case.name));
    let scene = dir.join("scene.toml");
    if let Some(text) = case.scene {
        std::fs::write(&scene, text).unwrap();
    }
    for (file, text) in case.files {
        std::fs::write(dir.join(file), text).unwrap();
    }
    let fresh = dir.join(format!("fresh.{}", case.extension));
    let existing = dir.join(format!("existing.{}", case.extension));
    std::fs::write(&existing, b"keep me").unwrap();
    for out in [&fresh, &existing] {
        let mut args = vec!["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap()];
        args.extend_from_slice(case.args);
        let run = vkshade(&args);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert!(!run.status.success(), "{}: succeeded", case.name);
        assert_eq!(stderr.trim_end().lines().count(), 1, "{}: not one line:\n{stderr}", case.name);
        for expected in case.expect {
            assert!(stderr.contains(expected), "{}: {stderr:?} lacks {expected:?}", case.name);
        }
        assert!(!stderr.contains("panicked"), "{}: {stderr}", case.name);
    }
    assert!(!fresh.exists(), "{}: wrote an image", case.name);
    assert_eq!(
        std::fs::read(&existing).unwrap(),
        b"keep me",
        "{}: touched an existing file",
        case.name
    );
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n.to_string_lossy().contains("partial"))
        .collect();
    assert!(leftovers.is_empty(), "{}: left {leftovers:?}", case.name);
}

#[test]
fn bad_input_fails_with_one_line_and_writes_nothing() {
    let cases = [
        Bad { name: "missing", scene: None, files: &[], args: &[], expect: &["scene.toml", "No such file"], extension: "png" },
        Bad { name: "malformed", scene: Some("[output\nwidth = 3\n"), files: &[], args: &[], expect: &["scene.toml:1:"], extension: "png" },
        Bad { name: "unknown-key", scene: Some("[camera]\nfov = 30\n[[object]]\nshape = \"sphere\"\n"), files: &[], args: &[], expect: &["scene.toml:2:", "unknown field `fov`"], extension: "png" },
        Bad { name: "wrong-type", scene: Some("[output]\nwidth = \"wide\"\n[[object]]\nshape = \"sphere\"\n"), files: &[], args: &[], expect: &["scene.toml:2:", "invalid type"], extension: "png" },
        Bad { name: "nan", scene: Some("[camera]\nfov_y = nan\n[[object]]\nshape = \"sphere\"\n"), files: &[], args: &[], expect: &["scene.toml:2:", "finite"], extension: "png" },
        Bad { name: "inf", scene: Some("[[light]]\ntype = \"point\"\nposition = [0, inf, 0]\n[[object]]\nshape = \"sphere\"\n"), files: &[], args: &[], expect: &["scene.toml:3:", "finite"], extension: "png" },
        Bad { name: "zero-size", scene: Some("[output]\nheight = 0\n[[object]]\nshape = \"sphere\"\n"), files: &[], args: &[], expect: &["scene.toml:2:", "output.height"], extension: "png" },
        Bad { name: "huge-size", scene: Some("[output]\nwidth = 1000000\n[[object]]\nshape = \"sphere\"\n"), files: &[], args: &[], expect: &["scene.toml", "output.width", "device's limit"], extension: "png" },
        Bad { name: "huge-flag", scene: Some(SPHERE), files: &[], args: &["--height", "1000000"], expect: &["--height", "device's limit"], extension: "png" },
        Bad { name: "zero-flag", scene: Some(SPHERE), files: &[], args: &["--width", "0"], expect: &["--width"], extension: "png" },
        Bad { name: "zero-direction", scene: Some("[[light]]\ntype = \"directional\"\ndirection = [0, 0, 0]\n[[object]]\nshape = \"sphere\"\n"), files: &[], args: &[], expect: &["scene.toml:3:", "light[0] (directional).direction"], extension: "png" },
        Bad { name: "zero-up", scene: Some("[camera]\nup = [0.0, 0.0, 0.0]\n[[object]]\nshape = \"sphere\"\n"), files: &[], args: &[], expect: &["scene.toml:2:", "camera.up"], extension: "png" },
        Bad { name: "negative-shininess", scene: Some("[[object]]\nshape = \"sphere\"\nmaterial = { shininess = -5 }\n"), files: &[], args: &[], expect: &["scene.toml:3:", "shininess"], extension: "png" },
        Bad { name: "samples", scene: Some(SPHERE), files: &[], args: &["--samples", "3"], expect: &["samples"], extension: "png" },
        Bad { name: "no-object", scene: Some("[output]\nwidth = 8\n"), files: &[], args: &[], expect: &["scene.toml", "at least one"], extension: "png" },
        Bad { name: "obj-missing", scene: Some("[[object]]\nmesh = \"none.obj\"\n"), files: &[], args: &[], expect: &["none.obj"], extension: "png" },
        Bad { name: "obj-range", scene: Some("[[object]]\nmesh = \"m.obj\"\n"), files: &[("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n")], args: &[], expect: &["m.obj:4:", "vertex 7"], extension: "png" },
        Bad { name: "obj-negative", scene: Some("[[object]]\nmesh = \"m.obj\"\n"), files: &[("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//-3 3//1\n")], args: &[], expect: &["m.obj:5:", "normal -3"], extension: "png" },
        Bad { name: "obj-no-faces", scene: Some("[[object]]\nmesh = \"m.obj\"\n"), files: &[("m.obj", "v 0 0 0\nv 1 0 0\n")], args: &[], expect: &["m.obj", "no faces"], extension: "png" },
        Bad { name: "obj-binary", scene: Some("[[object]]\nmesh = \"m.obj\"\n"), files: &[("m.obj", "\u{0}\u{1}garbage\u{7f}")], args: &[], expect: &["m.obj"], extension: "png" },
        Bad { name: "extension", scene: Some(SPHERE), files: &[], args: &[], expect: &[".jpg: the output file must end in .png or .exr"], extension: "jpg" },
    ];
    for case in &cases {
        assert_fails(case);
    }
}

#[test]
fn unsupported_sample_count_lists_the_devices_counts() {
    // lavapipe offers 1 and 4; whatever the device, some count of 2, 4, 8 may be missing.
    let dir = scratch("samples");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, SPHERE).unwrap();
    for n in ["2", "4", "8"] {
        let out = dir.join(format!("s{n}.png"));
        let run = vkshade(&[
            "render",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--samples",
            n,
            "--width",
            "32",
            "--height",
            "32",
        ]);
        if !run.status.success() {
            let stderr = String::from_utf8_lossy(&run.stderr);
            assert!(stderr.contains("--samples") && stderr.contains("it has 1"), "{stderr}");
            assert_eq!(stderr.trim_end().lines().count(), 1);
            assert!(!out.exists());
        }
    }
}

#[test]
fn bench_writes_a_well_formed_csv_table_and_plot() {
    let dir = scratch("bench");
    let scene = assets().join("sphere_phong.toml");
    let args = [
        "bench",
        scene.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
        "--sizes",
        "48x32",
        "--tessellation",
        "8,16",
        "--samples",
        "1",
        "--specular",
        "phong,blinn",
        "--frames",
        "2",
        "--max-seconds",
        "1",
        "--warmup",
        "1",
        "--reference-samples",
        "2",
    ];
    let run = vkshade(&args);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let csv = std::fs::read_to_string(dir.join("bench.csv")).unwrap();
    // Parsed as RFC 4180 (the device's name, in every row, holds a comma).
    let records = vkshade_cli::bench::table::parse(&csv);
    let header: Vec<&str> = records[0].iter().map(String::as_str).collect();
    assert!(
        header.contains(&"rmse")
            && header.contains(&"floor_multiple")
            && header.contains(&"pareto"),
        "{header:?}"
    );
    let rows: Vec<Vec<&str>> =
        records[1..].iter().map(|r| r.iter().map(String::as_str).collect()).collect();
    // 3 variants x 2 specular models x 2 tessellations.
    assert_eq!(rows.len(), 12);
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for row in &rows {
        assert_eq!(row.len(), header.len(), "{row:?}");
        let rmse: f64 = row[column("rmse")].parse().unwrap();
        assert!(rmse.is_finite() && rmse > 0.0);
        let wall: f64 = row[column("wall_ms_median")].parse().unwrap();
        assert!(wall > 0.0);
        assert_eq!(row[column("width")], "48");
    }
    assert!(rows.iter().any(|r| r[column("pareto")] == "true"));
    // samples.csv has every timed frame of each point: as many as its `frames`, their median
    // its median, inside its interval (`wall_ms_low`, `wall_ms_high`), more frames than the
    // minimum where the minimum did not settle it.
    let samples = std::fs::read_to_string(dir.join("samples.csv")).unwrap();
    let mut frames: std::collections::HashMap<String, Vec<f64>> = Default::default();
    for cells in vkshade_cli::bench::table::parse(&samples).iter().skip(1) {
        frames.entry(cells[..7].join(",")).or_default().push(cells[8].parse().unwrap());
    }
    for row in &rows {
        let key = [0, 1, 2, 3, 4, 5, 6].map(|k| row[k]).join(",");
        let mut times = frames.remove(&key).unwrap_or_else(|| panic!("{key} in samples.csv"));
        assert_eq!(times.len().to_string(), row[column("frames")], "{key}");
        times.sort_by(f64::total_cmp);
        let n = times.len();
        let median = 0.5 * (times[(n - 1) / 2] + times[n / 2]);
        let cell = |name: &str| row[column(name)].parse::<f64>().unwrap();
        assert!((median - cell("wall_ms_median")).abs() <= 1e-4, "{key}: {median}");
        assert!(cell("wall_ms_low") <= median + 1e-4 && median <= cell("wall_ms_high") + 1e-4);
        let settled = (cell("wall_ms_high") - cell("wall_ms_low")) / 2.0 <= 0.05 * median + 1e-4;
        assert!(settled || row[column("capped")] == "true", "{key}: not settled, not capped");
        assert!(n > 2 || settled || row[column("capped")] == "true", "{key}: {n} frames");
    }
    assert!(frames.is_empty(), "samples of no point: {:?}", frames.keys());
    let md = std::fs::read_to_string(dir.join("bench.md")).unwrap();
    assert!(
        md.contains("## Floor")
            && md.contains("## Targets")
            && md.contains("| variant |")
            && md.contains("- Run: version "),
        "{md}"
    );
    assert!(md.contains("llvmpipe") || md.contains("Device:"));
    let plot = image::open(dir.join("bench.png")).unwrap();
    assert!(plot.width() >= 600 && plot.height() >= 400);
}

#[test]
fn max_error_picks_a_configuration_and_says_why() {
    let dir = scratch("max-error");
    let scene = assets().join("sphere_phong.toml");
    let out = dir.join("picked.png");
    let run = render_at(&scene, &out, (64, 48), &["--max-error", "0.05"]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    let why = stderr
        .lines()
        .find(|l| l.starts_with("--max-error 0.05: picked"))
        .unwrap_or_else(|| panic!("{stderr}"));
    assert!(why.contains("RMSE") && why.contains("segments"), "{why}");
    // The RMSE it reports is within the bound.
    let rmse: f64 =
        why.split("RMSE ").nth(1).unwrap().split_whitespace().next().unwrap().parse().unwrap();
    assert!(rmse <= 0.05, "{why}");
    assert_eq!(image::open(&out).unwrap().width(), 64);
    // An unreachable bound fails with one line and no image.
    let none = dir.join("none.png");
    let run = render_at(&scene, &none, (32, 24), &["--max-error", "1e-9"]);
    assert!(!run.status.success());
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.lines().last().unwrap().contains("none of the"), "{stderr}");
    assert!(!none.exists());
}

#[test]
fn reference_and_diff_report_what_gouraud_loses() {
    let dir = scratch("diff");
    let scene = assets().join("sphere_phong.toml");
    let truth = dir.join("truth.exr");
    let run = vkshade(&[
        "reference",
        scene.to_str().unwrap(),
        "-o",
        truth.to_str().unwrap(),
        "--width",
        "128",
        "--height",
        "96",
        "--samples-per-axis",
        "2",
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let mut peaks = Vec::new();
    for model in ["gouraud", "phong"] {
        let image = dir.join(format!("{model}.exr"));
        let run = render_at(&scene, &image, (128, 96), &["--shading", model]);
        assert!(run.status.success());
        let diff = dir.join(format!("{model}-difference.png"));
        let run = vkshade(&[
            "diff",
            image.to_str().unwrap(),
            truth.to_str().unwrap(),
            "--difference",
            diff.to_str().unwrap(),
        ]);
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        let report = String::from_utf8(run.stdout).unwrap();
        for field in ["RMSE", "PSNR", "worst pixel", "beyond", "coverage mismatch", "highlight"] {
            assert!(report.contains(field), "{report}");
        }
        let highlight = report.lines().find(|l| l.starts_with("highlight")).unwrap();
        let error: f64 = highlight
            .split(": ")
            .nth(1)
            .unwrap()
            .split_whitespace()
            .next()
            .unwrap()
            .parse()
            .unwrap();
        peaks.push(error);
        assert!(image::open(&diff).is_ok());
    }
    assert!(
        peaks[0] < -0.1 && peaks[1].abs() < 0.05,
        "highlight errors: Gouraud {}, Phong {}",
        peaks[0],
        peaks[1]
    );
    let run =
        vkshade(&["diff", truth.to_str().unwrap(), assets().join("roof.obj").to_str().unwrap()]);
    assert!(!run.status.success());
    assert_eq!(String::from_utf8_lossy(&run.stderr).trim_end().lines().count(), 1);
}

#[test]
fn the_pipeline_cache_persists_and_a_corrupt_one_is_ignored_with_a_warning() {
    let dir = scratch("cache");
    let cache = dir.join("cache");
    let scene = assets().join("sphere_phong.toml");
    let out = dir.join("a.png");
    let explain = |extra: &[&str]| {
        let mut args = vec!["--explain", "--quiet", "--pipeline-cache", cache.to_str().unwrap()];
        args.extend_from_slice(extra);
        let run = render_at(&scene, &out, (48, 32), &args);
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        (String::from_utf8(run.stdout).unwrap(), String::from_utf8(run.stderr).unwrap())
    };
    let (first, _) = explain(&[]);
    assert!(first.contains("feature key: 1 directional, 1 point, 0 spot lights"), "{first}");
    assert!(first.contains("specialized to the feature key"), "{first}");
    assert!(first.contains("no cache file yet"), "{first}");
    // The one image of the process built its pipeline (the set-up report's preparation of it
    // does not make it "reused").
    assert!(
        first.contains("this pipeline: compiled") || first.contains("this pipeline: built"),
        "{first}"
    );
    let file = cache.join("pipelines.bin");
    let saved = std::fs::read(&file).unwrap();
    assert!(saved.len() >= 32, "{} bytes", saved.len());
    // A second run loads the file.
    let (second, stderr) = explain(&[]);
    assert!(second.contains("cache file loaded"), "{second}");
    assert!(stderr.is_empty(), "{stderr}");
    // Truncated, corrupt, foreign: each ignored with a one-line warning, the image still right.
    let reference = image::open(&out).unwrap().to_rgba8();
    let mut foreign = saved.clone();
    foreign[16] ^= 0xff;
    for (what, bytes) in [
        ("truncated", saved[..20].to_vec()),
        ("corrupt", b"not a pipeline cache at all, no".to_vec()),
        ("foreign", foreign),
    ] {
        std::fs::write(&file, &bytes).unwrap();
        let (stdout, stderr) = explain(&[]);
        assert!(stdout.contains("cache file ignored"), "{what}: {stdout}");
        assert_eq!(stderr.lines().count(), 1, "{what}: {stderr}");
        assert!(stderr.starts_with("warning: the pipeline cache is ignored"), "{what}: {stderr}");
        assert_eq!(image::open(&out).unwrap().to_rgba8(), reference, "{what}: the image changed");
        // It was rewritten, valid again.
        assert!(std::fs::read(&file).unwrap().len() >= 32);
    }
    // --uber and --no-pipeline-cache.
    let run = render_at(&scene, &out, (48, 32), &["--explain", "--uber", "--no-pipeline-cache"]);
    let stdout = String::from_utf8(run.stdout).unwrap();
    assert!(
        stdout.contains("uber (every effect from uniforms)") && stdout.contains("no cache file;"),
        "{stdout}"
    );
    assert_eq!(image::open(&out).unwrap().to_rgba8(), reference, "uber differs from specialized");
    // Flat shading says where it evaluates, and both places give the same 8-bit image.
    let mut flat = Vec::new();
    for (evaluation, said) in [("vertex", "provoking vertex"), ("fragment", "in each fragment")] {
        let args = ["--explain", "--shading", "flat", "--flat-evaluation", evaluation];
        let run = render_at(&scene, &out, (48, 32), &args);
        let stdout = String::from_utf8(run.stdout).unwrap();
        assert!(stdout.contains(said), "{stdout}");
        flat.push(image::open(&out).unwrap().to_rgba8());
    }
    assert_eq!(flat[0], flat[1], "flat per vertex and per fragment differ");
    // Phong says where its terms come from, and both give the same image.
    let mut phong = Vec::new();
    for (source, said) in [("uniforms", "read from the uniforms"), ("vertex", "flat input slots")] {
        let args = ["--explain", "--shading", "phong", "--term-source", source];
        let run = render_at(&scene, &out, (48, 32), &args);
        let stdout = String::from_utf8(run.stdout).unwrap();
        assert!(stdout.contains(said), "{stdout}");
        phong.push(image::open(&out).unwrap().to_rgba8());
    }
    assert_eq!(phong[0], phong[1], "Phong's terms from the uniforms and the vertex stage differ");
}

#[test]
fn bench_effects_writes_a_well_formed_report() {
    let dir = scratch("effects");
    let run = vkshade(&[
        "bench",
        "--effects",
        "--sizes",
        "32x32",
        "--frames",
        "1",
        "--warmup",
        "0",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    // By column name: effects.csv and effects_shadows.csv share bench.csv's vocabulary
    // (lower-case `model`, `width`, `height`, the lights counted per kind, the machine).
    let table = |name: &str| {
        let records =
            vkshade_cli::bench::table::parse(&std::fs::read_to_string(dir.join(name)).unwrap());
        let header = records[0].clone();
        let rows: Vec<std::collections::HashMap<String, String>> = records[1..]
            .iter()
            .map(|r| header.iter().cloned().zip(r.iter().cloned()).collect())
            .collect();
        for column in [
            "model",
            "width",
            "height",
            "lights_directional",
            "lights_point",
            "lights_spot",
            "device",
            "driver",
            "version",
            "date",
        ] {
            assert!(header.iter().any(|h| h == column), "{name}: {column} in {header:?}");
        }
        rows
    };
    let number = |row: &std::collections::HashMap<String, String>, column: &str| -> f64 {
        row[column].parse().unwrap()
    };
    let rows = table("effects.csv");
    // 3 kinds x 5 counts x 2 variants.
    assert_eq!(rows.len(), 30);
    for row in &rows {
        assert!(number(row, "specialized_ms") > 0.0 && number(row, "uber_ms") > 0.0);
        assert!(["gouraud", "phong"].contains(&row["model"].as_str()), "{row:?}");
        assert_eq!(row["width"], "32");
        let kinds = ["lights_directional", "lights_point", "lights_spot"];
        assert_eq!(kinds.iter().filter(|k| row[**k] != "0").count(), 1, "{row:?}");
    }
    // With and without shadows: 4 light sets x 3 variants, each with its shadow passes and
    // the shadow maps' memory (16 MiB per layer at 2048 x 2048 x 4 bytes; a point light has
    // six layers).
    let rows = table("effects_shadows.csv");
    assert_eq!(rows.len(), 12);
    for row in &rows {
        let passes = number(row, "shadow_passes") as u64;
        assert!([1, 4, 6].contains(&passes), "{row:?}");
        assert_eq!(number(row, "shadow_map_bytes") as u64, passes * 2048 * 2048 * 4);
        assert!(number(row, "without_ms") > 0.0 && number(row, "with_ms") > 0.0);
        assert_eq!(passes == 6, row["lights_point"] == "1", "{row:?}");
    }
    let plot = image::open(dir.join("effects.png")).unwrap();
    assert!(plot.width() >= 1200 && plot.height() >= 500);
    let md = std::fs::read_to_string(dir.join("effects.md")).unwrap();
    for section in [
        "## Specialized against uber",
        "## Pipeline creation",
        "cold: compiled",
        "## Shadows",
        "- Run: version ",
    ] {
        assert!(md.contains(section), "{md}");
    }
}

/// Without a DRM render node, the command line leaves Mesa's hardware drivers closed (the
/// loader says so under `VK_LOADER_DEBUG`), and sees the same devices and renders the same
/// image as with every driver open (the user's own `VK_LOADER_DRIVERS_DISABLE`, even empty,
/// wins).
#[test]
fn mesa_hardware_drivers_stay_closed_without_a_render_node() {
    let render_node = std::fs::read_dir("/dev/dri").is_ok_and(|entries| {
        entries.flatten().any(|e| e.file_name().to_string_lossy().starts_with("renderD"))
    });
    if render_node {
        eprintln!("skipped: this machine has a DRM render node, so every driver stays open");
        return;
    }
    let dir = crate::common::output_dir("cli/drivers");
    let scene = crate::common::root().join("assets/sphere_phong.toml");
    let run = |args: &[&str], user: Option<&str>| {
        let mut command = Command::new(env!("CARGO_BIN_EXE_vkshade"));
        command
            .args(args)
            .env("VKSHADE_CACHE_DIR", crate::common::output_dir("pipeline-cache"))
            .env_remove("VKSHADE_VALIDATION")
            .env_remove("VK_LOADER_DRIVERS_DISABLE")
            .env("VK_LOADER_DEBUG", "driver");
        if let Some(value) = user {
            command.env("VK_LOADER_DRIVERS_DISABLE", value);
        }
        let output = command.output().expect("run vkshade");
        let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
        assert!(output.status.success(), "{args:?}: {stderr}");
        (String::from_utf8_lossy(&output.stdout).into_owned(), stderr)
    };
    let closed_note = |driver: &str| {
        format!("\"{driver}.x86_64.json\" ignored because it was disabled by env var")
    };
    let installed =
        |driver: &str| Path::new(&format!("/usr/share/vulkan/icd.d/{driver}.x86_64.json")).exists();
    let mut images = Vec::new();
    let mut devices = Vec::new();
    for (name, user) in [("closed.png", None), ("open.png", Some(""))] {
        let out = dir.join(name);
        let (_, log) = run(
            &["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--width", "48"],
            user,
        );
        for driver in ["intel_icd", "radeon_icd"].into_iter().filter(|d| installed(d)) {
            let closed = log.contains(&closed_note(driver));
            assert_eq!(closed, user.is_none(), "{name}: {driver} closed: {closed}\n{log}");
        }
        assert!(!log.contains(&closed_note("lvp_icd")), "{name}: lavapipe was closed");
        images.push(std::fs::read(&out).unwrap());
        devices.push(run(&["info"], user).0);
    }
    assert_eq!(images[0], images[1], "the same image");
    assert_eq!(devices[0], devices[1], "the same devices seen and chosen");
    assert!(devices[0].contains("<- chosen"), "{}", devices[0]);
}

/// `--mip-levels` sweeps the levels trilinear reads beside the filters (bilinear once): one
/// row each, named in the `mip_levels` column; trilinear in one level scores as bilinear does
/// (the same image), in the whole chain otherwise. A count outside 1..=15 is refused.
#[test]
fn bench_sweeps_mip_levels_with_the_filters_that_read_them() {
    let dir = scratch("bench-mips");
    let scene = assets().join("textured.toml");
    let mut args: Vec<&str> = vec!["bench", scene.to_str().unwrap(), "--out"];
    args.extend([dir.to_str().unwrap(), "--sizes", "64x48", "--samples", "1", "--shading"]);
    args.extend(["phong", "--specular", "blinn", "--filters", "bilinear,trilinear"]);
    args.extend(["--mip-levels", "1,all", "--frames", "2", "--max-seconds", "0.2", "-q"]);
    args.extend(["--reference-samples", "1"]);
    let run = vkshade(&args);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let csv = std::fs::read_to_string(dir.join("bench.csv")).unwrap();
    let records = vkshade_cli::bench::table::parse(&csv);
    let column = |name: &str| records[0].iter().position(|h| h == name).unwrap();
    let rows: Vec<(String, String, f64)> = records[1..]
        .iter()
        .map(|r| {
            let rmse = r[column("rmse")].parse().unwrap();
            (r[column("filter")].clone(), r[column("mip_levels")].clone(), rmse)
        })
        .collect();
    let named: Vec<(&str, &str)> = rows.iter().map(|r| (r.0.as_str(), r.1.as_str())).collect();
    assert_eq!(named, [("bilinear", ""), ("trilinear", "1"), ("trilinear", "")]);
    assert_eq!(rows[1].2, rows[0].2, "trilinear in one level is bilinear");
    assert_ne!(rows[2].2, rows[0].2, "trilinear in the whole chain is not");
    let md = std::fs::read_to_string(dir.join("bench.md")).unwrap();
    assert!(md.contains("| mip levels |"), "{md}");
    let bad = args.iter().map(|a| if *a == "1,all" { "0,all" } else { a }).collect::<Vec<_>>();
    let run = vkshade(&bad);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success() && stderr.contains("--mip-levels"), "{stderr}");
}
