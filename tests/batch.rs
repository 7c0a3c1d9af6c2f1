//! The command line for batches, sequences and clusters: job lists with good and bad jobs,
//! shards that make the union exactly once, a shard killed midway that resumes, a keyframed
//! frame equal to the still scene at that time, the GNU parallel example, `--json`,
//! `diff --fail-above`, and clap's usage errors.

use crate::common::batch::*;
use std::path::{Path, PathBuf};
use std::process::Command;

#[test]
fn a_batch_renders_the_good_jobs_and_reports_each_bad_one() {
    let dir = scratch("jobs");
    let (jobs, outputs) = job_list(&dir);
    let batch = run(&["render", "--jobs", jobs.to_str().unwrap()]);
    let text = stderr(&batch);
    assert_eq!(batch.status.code(), Some(1), "{text}");
    let errors: Vec<&str> = text.lines().filter(|l| l.starts_with("error: ")).collect();
    assert_eq!(errors.len(), 3, "{text}");
    assert!(errors[0].contains("missing.toml"), "{text}");
    assert!(errors[1].contains("jobs.jsonl:8: unknown field `widht`"), "{text}");
    assert!(errors[2].contains("jobs.jsonl:9: not a JSON object"), "{text}");
    assert!(text.contains("7 rendered, 0 skipped, 3 failed, of 10"), "{text}");
    assert!(!dir.join("out/missing.png").exists() && !dir.join("out/bad.png").exists());
    // Each good image is the one a separate `vkshade render` makes of the same job.
    let a = assets();
    let singles = [
        ("sphere_phong.toml", "phong", "64", "48"),
        ("sphere_phong.toml", "gouraud", "64", "48"),
        ("sphere_phong.toml", "flat", "80", "60"),
        ("shapes.toml", "phong", "64", "48"),
        ("shapes.toml", "flat", "64", "48"),
        ("goblet.toml", "phong", "48", "48"),
        ("roof_smooth.toml", "gouraud", "48", "32"),
    ];
    for ((scene, shading, w, h), out) in singles.iter().zip(&outputs) {
        let single = dir.join("single.png");
        let made = run(&[
            "render",
            a.join(scene).to_str().unwrap(),
            "-o",
            single.to_str().unwrap(),
            "--shading",
            shading,
            "--width",
            w,
            "--height",
            h,
            "--quiet",
        ]);
        assert!(made.status.success(), "{}", stderr(&made));
        assert_eq!(pixels(out), pixels(&single), "{}", out.display());
    }
    assert!(partials(&dir).is_empty());
}

#[test]
fn three_shards_render_the_union_exactly_once() {
    let dir = scratch("shards");
    let (jobs, outputs) = job_list(&dir);
    let mut rendered = Vec::new();
    for shard in 0..3 {
        let part = run(&[
            "render",
            "--jobs",
            jobs.to_str().unwrap(),
            "--shard",
            &format!("{shard}/3"),
            "--json",
        ]);
        for object in json_lines(&part) {
            if object["status"] == "rendered" {
                rendered.push(PathBuf::from(object["output"].as_str().unwrap()));
            }
        }
    }
    let mut sorted = rendered.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), rendered.len(), "an image rendered twice: {rendered:?}");
    let mut expected = outputs.clone();
    expected.sort();
    assert_eq!(sorted, expected);
    // A second pass over any shard skips what exists.
    let again = run(&["render", "--jobs", jobs.to_str().unwrap(), "--shard", "1/3", "--json"]);
    let objects = json_lines(&again);
    assert!(objects.iter().all(|o| o["status"] != "rendered"), "{objects:?}");
    let summary = objects.last().unwrap();
    assert_eq!(summary["summary"]["rendered"], 0);
    assert!(summary["summary"]["skipped"].as_u64().unwrap() >= 2, "{summary}");
}

#[test]
fn a_killed_shard_resumes_and_renders_only_what_is_missing() {
    let dir = scratch("resume");
    let pattern = dir.join("frames/orbit_###.png");
    let orbit = assets().join("orbit.toml");
    let args: Vec<String> = [
        "render",
        orbit.to_str().unwrap(),
        "-o",
        pattern.to_str().unwrap(),
        "--frames",
        "0..24",
        "--width",
        "64",
        "--height",
        "48",
        "--shard",
        "0/1",
        "--quiet",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();

    // Each write pauses 60 ms with its temporary file open: the kill lands mid-write.
    let mut child =
        vkshade().args(&args).env("VKSHADE_FAULT_WRITE_PAUSE_MS", "60").spawn().unwrap();
    let frames = dir.join("frames");
    let count = || {
        std::fs::read_dir(&frames).map_or(0, |d| {
            d.filter(|e| !e.as_ref().unwrap().file_name().to_string_lossy().starts_with('.'))
                .count()
        })
    };
    let start = std::time::Instant::now();
    while count() < 5 && start.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    std::thread::sleep(std::time::Duration::from_millis(30));
    // SAFETY: a signal to our own child.
    unsafe { libc::kill(child.id() as i32, libc::SIGTERM) };
    let status = child.wait().unwrap();
    assert!(!status.success());
    assert!(partials(&dir).is_empty(), "{:?}", partials(&dir));
    let before = count();
    assert!((5..24).contains(&before), "{before} frames before the kill");
    for entry in std::fs::read_dir(&frames).unwrap() {
        let path = entry.unwrap().path();
        assert!(image::open(&path).is_ok(), "{} is not whole", path.display());
    }
    let again = vkshade().args(&args[..args.len() - 1]).arg("--json").output().unwrap();
    assert!(again.status.success(), "{}", stderr(&again));
    let summary = json_lines(&again).pop().unwrap();
    assert_eq!(summary["summary"]["skipped"].as_u64(), Some(before as u64), "{summary}");
    assert_eq!(summary["summary"]["rendered"].as_u64(), Some(24 - before as u64), "{summary}");
    assert_eq!(count(), 24);
}

/// A scene of linear keys whose values at frame 4 of 0..10 are exact in binary: the camera,
/// a light, an object's transform and material.
const ANIMATED: &str = r#"
[output]
width = 96
height = 72
[camera]
eye = [0.0, 0.5, 4.0]
target = [0.0, 0.0, 0.0]
[[light]]
type = "ambient"
color = [0.1, 0.1, 0.1]
[[light]]
type = "point"
position = [2.0, 3.0, 3.0]
diffuse = [1.0, 1.0, 1.0]
specular = [1.0, 1.0, 1.0]
[[object]]
shape = "torus"
material = { diffuse = [0.75, 0.25, 0.25], specular = [0.5, 0.5, 0.5], shininess = 20.0 }
[[keyframe]]
frame = 0
"camera.eye" = [0.0, 0.5, 4.0]
light = [{}, { position = [2.0, 3.0, 3.0] }]
"object[0].rotate" = [0.0, 0.0, 0.0]
"object[0].material.diffuse" = [0.75, 0.25, 0.25]
[[keyframe]]
frame = 10
"camera.eye" = [2.5, 3.0, 4.0]
"light[1].position" = [-3.0, 3.0, 0.5]
"object[0].rotate" = [50.0, 25.0, 0.0]
"object[0].material.diffuse" = [0.25, 0.75, 0.25]
"#;

#[test]
fn a_keyframed_frame_equals_the_still_scene_at_its_time() {
    let dir = scratch("sequence");
    let scene = dir.join("animated.toml");
    std::fs::write(&scene, ANIMATED).unwrap();
    let made = run(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        dir.join("f_##.exr").to_str().unwrap(),
        "--frames",
        "0..=10",
        "--quiet",
    ]);
    assert!(made.status.success(), "{}", stderr(&made));
    // Frame 4 of 0..10 is 0.4 of the way: written out by hand, as a still scene.
    let still = ANIMATED
        .split("[[keyframe]]")
        .next()
        .unwrap()
        .replace("eye = [0.0, 0.5, 4.0]", "eye = [1.0, 1.5, 4.0]")
        .replace("position = [2.0, 3.0, 3.0]", "position = [0.0, 3.0, 2.0]")
        .replace("shape = \"torus\"", "shape = \"torus\"\nrotate = [20.0, 10.0, 0.0]")
        .replace("diffuse = [0.75, 0.25, 0.25]", "diffuse = [0.55, 0.45, 0.25]");
    let still_path = dir.join("still.toml");
    std::fs::write(&still_path, still).unwrap();
    let out = dir.join("still.exr");
    let made =
        run(&["render", still_path.to_str().unwrap(), "-o", out.to_str().unwrap(), "--quiet"]);
    assert!(made.status.success(), "{}", stderr(&made));
    let a = image::open(dir.join("f_04.exr")).unwrap().to_rgba32f();
    let b = image::open(&out).unwrap().to_rgba32f();
    let worst =
        a.as_raw().iter().zip(b.as_raw()).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
    assert!(worst <= 1e-6, "frame 4 differs from the still scene by {worst}");
    // And it moved: frame 4 is not frame 0.
    let first = image::open(dir.join("f_00.exr")).unwrap().to_rgba32f();
    let moved =
        first.as_raw().iter().zip(a.as_raw()).filter(|(x, y)| (*x - *y).abs() > 0.01).count();
    assert!(moved > 100, "{moved}");
    assert!(dir.join("f_10.exr").exists() && !dir.join("f_11.exr").exists());
}

#[test]
fn the_gnu_parallel_example_renders_every_file_with_three_shards() {
    assert!(
        Command::new("parallel").arg("--version").output().is_ok_and(|o| o.status.success()),
        "GNU parallel is not installed (scripts/setup.sh installs the Debian package parallel)"
    );
    let dir = scratch("parallel");
    let (jobs, outputs) = job_list(&dir);
    // The three bad jobs fail in their shards: the script's status says so.
    let script = crate::common::root().join("examples/cluster/parallel.sh");
    let ran = Command::new("bash")
        .arg(&script)
        .args(["3", "--jobs", jobs.to_str().unwrap()])
        .env("VKSHADE", env!("CARGO_BIN_EXE_vkshade"))
        .env_remove("VKSHADE_VALIDATION")
        .output()
        .unwrap();
    assert!(!ran.status.success(), "the bad jobs must fail the run");
    for out in &outputs {
        assert!(image::open(out).is_ok(), "{} missing", out.display());
    }
    // A frame range too, and every frame once.
    let pattern = dir.join("seq/orbit_###.png");
    let ran = Command::new("bash")
        .arg(&script)
        .args(["3", assets().join("orbit.toml").to_str().unwrap(), "-o", pattern.to_str().unwrap()])
        .args(["--frames", "0..10", "--width", "48", "--height", "32"])
        .env("VKSHADE", env!("CARGO_BIN_EXE_vkshade"))
        .env_remove("VKSHADE_VALIDATION")
        .output()
        .unwrap();
    assert!(ran.status.success(), "{}", stderr(&ran));
    let files = std::fs::read_dir(dir.join("seq")).unwrap().count();
    assert_eq!(files, 10);
    assert!(partials(&dir).is_empty());
}

#[test]
fn json_carries_the_numbers_of_the_text_and_fail_above_gates_on_them() {
    let dir = scratch("json");
    let a = dir.join("a.png");
    let b = dir.join("b.png");
    let scene = assets().join("sphere_phong.toml");
    for (out, shading) in [(&a, "flat"), (&b, "phong")] {
        let made = run(&[
            "render",
            scene.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--shading",
            shading,
            "--width",
            "64",
            "--height",
            "48",
            "--json",
        ]);
        let objects = json_lines(&made);
        assert_eq!(objects[0]["status"], "rendered");
        assert_eq!(objects[0]["width"], 64);
        assert_eq!(objects[0]["shading"], shading);
        assert_eq!(objects[1]["run"]["version"], env!("CARGO_PKG_VERSION"));
        assert_eq!(objects[2]["summary"]["rendered"], 1);
        // The split timings add up to no more than the image's whole time.
        let t = &objects[0]["timings"];
        let parts: f64 = ["setup_ms", "render_ms", "encode_ms", "write_ms"]
            .iter()
            .map(|k| t[*k].as_f64().unwrap_or(0.0))
            .sum();
        let ms = objects[0]["ms"].as_f64().unwrap();
        assert!(parts > 0.0 && parts <= ms * 1.01 + 1.0, "{t} for {ms} ms");
    }
    let text = run(&["diff", a.to_str().unwrap(), b.to_str().unwrap()]);
    let json = run(&["diff", a.to_str().unwrap(), b.to_str().unwrap(), "--json"]);
    let object = &json_lines(&json)[0];
    let text = String::from_utf8_lossy(&text.stdout);
    let rmse_line = text.lines().find(|l| l.starts_with("RMSE")).unwrap();
    let rmse_text: f64 = rmse_line.split_whitespace().nth(1).unwrap().parse().unwrap();
    let rmse = object["rmse"].as_f64().unwrap();
    assert!((rmse - rmse_text).abs() < 1e-6, "{rmse} against {rmse_text}");
    assert!(rmse > 0.0);
    // --fail-above: status 1 exactly when the metric is above the value.
    let gate = |value: f64| {
        run(&[
            "diff",
            a.to_str().unwrap(),
            b.to_str().unwrap(),
            "--fail-above",
            &format!("rmse={value}"),
        ])
        .status
        .code()
    };
    assert_eq!(gate(rmse * 1.001), Some(0));
    assert_eq!(gate(rmse * 0.999), Some(1));
    let beyond = object["beyond"].as_f64().unwrap();
    let both = run(&[
        "diff",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--fail-above",
        &format!("rmse={}", rmse * 2.0),
        "--fail-above",
        &format!("beyond={}", beyond * 0.5),
    ]);
    assert_eq!(both.status.code(), Some(1));
    assert!(stderr(&both).contains("beyond"), "{}", stderr(&both));
    // info --json parses and names the chosen device.
    let info = json_lines(&run(&["info", "--json"]));
    assert!(info[0]["chosen"]["name"].as_str().is_some_and(|n| !n.is_empty()));
}

#[test]
fn usage_errors_keep_clap_s_message() {
    let missing = run(&["render", "scene.toml"]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(stderr(&missing).contains("--output"), "{}", stderr(&missing));
    let misspelled = run(&["rendr"]);
    assert_eq!(misspelled.status.code(), Some(2));
    assert!(
        stderr(&misspelled).contains("similar subcommand exists: 'render'"),
        "{}",
        stderr(&misspelled)
    );
    let bad = run(&["render", "a.toml", "-o", "a.png", "--shading", "phongg"]);
    assert!(stderr(&bad).contains("[possible values: flat, gouraud, phong]"), "{}", stderr(&bad));
    let bad = run(&["diff", "a.png", "b.png", "--fail-above", "psnr=3"]);
    assert!(stderr(&bad).contains("unknown metric `psnr`"), "{}", stderr(&bad));
    // The default threshold is shown as written.
    let help = String::from_utf8_lossy(&run(&["diff", "--help"]).stdout).into_owned();
    assert!(help.contains("[default: 1/255]"), "{help}");
    // Completions and the man page come from the same definition.
    let bash = String::from_utf8_lossy(&run(&["completions", "bash"]).stdout).into_owned();
    assert!(bash.contains("--max-memory") && bash.contains("--shard"));
    let man = String::from_utf8_lossy(&run(&["man"]).stdout).into_owned();
    assert!(man.contains(".TH vkshade 1") && man.contains("render"));
    // Several scenes need {name}; stdout takes one image.
    let several = run(&["render", "a.toml", "b.toml", "-o", "x.png"]);
    assert!(stderr(&several).contains("{name}"), "{}", stderr(&several));
    assert_eq!(several.status.code(), Some(2), "a usage error");
    // A frame range without `#` in -o: one line, the usage status, nothing rendered.
    let dir = scratch("conventions");
    let orbit = assets().join("orbit.toml");
    let one = dir.join("one.png");
    let frames = run(&[
        "render",
        orbit.to_str().unwrap(),
        "-o",
        one.to_str().unwrap(),
        "--frames",
        "0..240",
    ]);
    assert_eq!(frames.status.code(), Some(2), "{}", stderr(&frames));
    assert_eq!(stderr(&frames).lines().count(), 1, "{}", stderr(&frames));
    assert!(stderr(&frames).contains("needs `#`") && !one.exists());
    // Each subcommand has its own man page, as the top page's list names it.
    let page = String::from_utf8_lossy(&run(&["man", "render"]).stdout).into_owned();
    assert!(page.contains(".TH vkshade-render 1") && page.contains("\\-\\-frames"), "{page}");
    // One convention: -o/--output for every output, -q/--quiet wherever there is progress.
    for sub in ["bench", "gallery", "reference", "render"] {
        let help = String::from_utf8_lossy(&run(&[sub, "--help"]).stdout).into_owned();
        assert!(help.contains("-o, --output"), "{sub}: {help}");
        assert!(help.contains("-q, --quiet"), "{sub}: {help}");
    }
    // --threads: the reference is the same to the bit on one thread as on all.
    let scene = assets().join("sphere_phong.toml");
    let mut images = Vec::new();
    for threads in [None, Some("1")] {
        let out = dir.join(format!("truth-{}.exr", threads.unwrap_or("all")));
        let mut args = vec!["reference", scene.to_str().unwrap(), "-o", out.to_str().unwrap()];
        args.extend(["--width", "64", "--height", "48", "--samples-per-axis", "3", "-q"]);
        if let Some(n) = threads {
            args.extend(["--threads", n]);
        }
        let made = run(&args);
        assert!(made.status.success(), "{}", stderr(&made));
        assert_eq!(stderr(&made), "", "-q printed something");
        images.push(std::fs::read(&out).unwrap());
    }
    assert_eq!(images[0], images[1]);
    // `reference` and `gallery` say what they wrote as JSON too, with the run.
    let out = dir.join("truth.exr");
    let made = run(&[
        "reference",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--width",
        "16",
        "--height",
        "12",
        "--json",
        "-q",
    ]);
    let record = &json_lines(&made)[0];
    assert_eq!(record["status"], "written", "{record}");
    assert_eq!(record["output"], out.display().to_string());
    assert_eq!(record["run"]["version"], env!("CARGO_PKG_VERSION"));
    let sheets = dir.join("sheets");
    let made = run(&["gallery", "-o", sheets.to_str().unwrap(), "--tile", "32", "--json", "-q"]);
    assert!(made.status.success(), "{}", stderr(&made));
    let record = &json_lines(&made)[0];
    assert_eq!(record["figures"], 24, "{record}");
    assert!(record["run"]["device"].is_string(), "{record}");
    let (claims, held) =
        (record["claims"].as_u64().unwrap(), record["claims_held"].as_u64().unwrap());
    assert_eq!(claims - held, record["not_holding"].as_array().unwrap().len() as u64, "{record}");
}

/// `--quiet` leaves errors alone on stderr: an upload's warning (a shadowed directional light
/// over an object 1e18 away) is said without it and not with it.
#[test]
fn quiet_says_no_warnings() {
    let dir = scratch("quiet");
    let scene = dir.join("far.toml");
    std::fs::write(
        &scene,
        "[output]\nwidth = 16\nheight = 12\n[[light]]\ntype = \"directional\"\n\
         direction = [0, -1, 0]\ndiffuse = [1, 1, 1]\nshadows = true\n\
         [[object]]\nshape = \"sphere\"\n[[object]]\nshape = \"cube\"\ntranslate = [1e18, 0, 0]\n",
    )
    .unwrap();
    let out = dir.join("far.png");
    let (scene, out) = (scene.to_str().unwrap(), out.to_str().unwrap());
    let loud = run(&["render", scene, "-o", out]);
    assert!(loud.status.success() && stderr(&loud).contains("warning:"), "{}", stderr(&loud));
    let quiet = run(&["render", scene, "-o", out, "--quiet"]);
    assert!(quiet.status.success(), "{}", stderr(&quiet));
    assert_eq!(stderr(&quiet), "", "--quiet printed something");
}

#[test]
fn minus_o_writes_the_image_to_stdout() {
    let made = run(&[
        "render",
        assets().join("sphere_phong.toml").to_str().unwrap(),
        "-o",
        "-",
        "--width",
        "32",
        "--height",
        "24",
        "--quiet",
    ]);
    assert!(made.status.success(), "{}", stderr(&made));
    let image = image::load_from_memory(&made.stdout).unwrap();
    assert_eq!((image.width(), image.height()), (32, 24));
    let exr = run(&[
        "render",
        assets().join("sphere_phong.toml").to_str().unwrap(),
        "-o",
        "-",
        "--format",
        "exr",
        "--width",
        "32",
        "--height",
        "24",
        "--quiet",
    ]);
    assert!(image::load_from_memory(&exr.stdout).unwrap().as_rgba32f().is_some());
    // --explain beside -o -: the explanation on stderr, the stream the image alone.
    let sphere = assets().join("sphere_phong.toml");
    let sphere = sphere.to_str().unwrap();
    let explained =
        run(&["render", sphere, "-o", "-", "--width", "32", "--height", "24", "--explain"]);
    assert!(explained.status.success(), "{}", stderr(&explained));
    assert_eq!(image::load_from_memory(&explained.stdout).unwrap().width(), 32);
    assert!(stderr(&explained).contains("pipeline"), "{}", stderr(&explained));
    // A closed stdout is an error, not "rendered".
    let closed = Command::new("sh")
        .args(["-c", "exec \"$0\" render \"$1\" -o - --width 8 --height 8 >&-"])
        .args([env!("CARGO_BIN_EXE_vkshade"), sphere])
        .env_remove("VKSHADE_VALIDATION")
        .output()
        .unwrap();
    assert_eq!(closed.status.code(), Some(1), "{}", stderr(&closed));
    assert!(stderr(&closed).contains("stdout is closed"), "{}", stderr(&closed));
    // --jobs beside -o: said, not ignored.
    let dir = scratch("jobs-and-o");
    let (jobs, _) = job_list(&dir);
    let both = run(&["render", "--jobs", jobs.to_str().unwrap(), "-o", "x.png"]);
    assert_eq!(both.status.code(), Some(2), "a usage error: {}", stderr(&both));
    assert!(
        stderr(&both).contains("-o x.png: --jobs gives each job its own output"),
        "{}",
        stderr(&both)
    );
}

#[test]
fn bench_json_matches_its_csv_and_a_baseline_gates_on_slowdowns() {
    let dir = scratch("bench");
    let sweep = |out: &Path, extra: &[&str]| {
        let mut command = vkshade();
        command
            .args(["bench", assets().join("sphere_phong.toml").to_str().unwrap()])
            .args(["--shading", "flat,phong", "--specular", "phong", "--tessellation", "8"])
            .args(["--samples", "1", "--sizes", "32x32", "--frames", "5", "--warmup", "1"])
            .args(["--max-seconds", "0.5"])
            .args(["--reference-samples", "1", "--out", out.to_str().unwrap()])
            .args(extra);
        command.output().unwrap()
    };
    let first = dir.join("first");
    let ran = sweep(&first, &["--json"]);
    assert!(ran.status.success(), "{}", stderr(&ran));
    let objects = json_lines(&ran);
    let csv = std::fs::read_to_string(first.join("bench.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let median_column = header.iter().position(|&c| c == "wall_ms_median").unwrap();
    let points: Vec<&serde_json::Value> =
        objects.iter().filter(|o| o.get("model").is_some()).collect();
    assert_eq!(points.len(), rows.len());
    for (point, row) in points.iter().zip(&rows) {
        let median: f64 = row.split(',').nth(median_column).unwrap().parse().unwrap();
        assert_eq!(point["wall_ms_median"].as_f64().unwrap(), median);
        assert_eq!(point["width"], 32);
    }
    // A baseline 100 times faster than this run: every point is a slowdown, status 1 (frames
    // of 32 x 32 pixels vary by over 10x between runs on a shared machine).
    let scaled = |factor: f64| {
        let mut lines = csv.lines();
        let mut text = lines.next().unwrap().to_string() + "\n";
        for line in lines {
            let mut cells: Vec<String> = line.split(',').map(String::from).collect();
            for name in [
                "wall_ms_median",
                "floor_multiple_paired",
                "floor_multiple_low",
                "floor_multiple_high",
            ] {
                let column = header.iter().position(|&c| c == name).unwrap();
                let ms: f64 = cells[column].parse().unwrap();
                cells[column] = format!("{:.6}", ms * factor);
            }
            text += &(cells.join(",") + "\n");
        }
        let path = dir.join(format!("baseline-{factor}.csv"));
        std::fs::write(&path, text).unwrap();
        path
    };
    let fast = scaled(0.01);
    let gated = sweep(&dir.join("second"), &["--baseline", fast.to_str().unwrap()]);
    assert_eq!(gated.status.code(), Some(1), "{}", stderr(&gated));
    assert!(
        stderr(&gated).contains("slower: sphere_phong flat phong 8 1 32 32"),
        "{}",
        stderr(&gated)
    );
    // And 100 times slower: none is.
    let slow = scaled(100.0);
    let passed = sweep(&dir.join("third"), &["--baseline", slow.to_str().unwrap()]);
    assert!(passed.status.success(), "{}", stderr(&passed));
    assert!(String::from_utf8_lossy(&passed.stdout)
        .contains("baseline: 2 point(s) compared with 1 saved run(s), 0 slower"));
    // Too few frames earn a warning.
    let few = vkshade()
        .args(["bench", "--frames", "1", "--warmup", "0", "--sizes", "8x8", "--out"])
        .arg(dir.join("few"))
        .args([
            "--shading",
            "flat",
            "--specular",
            "phong",
            "--tessellation",
            "8",
            "--samples",
            "1",
            "--reference-samples",
            "1",
        ])
        .arg(assets().join("sphere_phong.toml"))
        .output()
        .unwrap();
    assert!(stderr(&few).contains("warning: --frames 1 is below 5"), "{}", stderr(&few));
    assert!(stderr(&few).contains("warning: --warmup 0"), "{}", stderr(&few));
}

/// The set-up report: the image that started the device says what each stage took, and the
/// stages fit in the time to the first frame ready (the meshes were built while the device
/// started, so those two overlap); a later image of the same process reports none. The
/// triangles drawn are the scene's, less the clusters of a dense sphere that face away.
#[test]
fn the_first_image_reports_its_set_up_by_stage() {
    let dir = scratch("setup");
    let dense = dir.join("dense.toml");
    std::fs::write(
        &dense,
        "[output]\nwidth = 64\nheight = 48\n[camera]\neye = [0.0, 0.0, 3.0]\n[[light]]\n\
         type = \"point\"\nposition = [2.0, 2.0, 2.0]\n[[object]]\nshape = \"sphere\"\n\
         segments = 256\nrings = 128\n",
    )
    .unwrap();
    let scene = assets().join("sphere_phong.toml");
    let out = dir.join("{name}.png");
    let made = run(&[
        "render",
        dense.to_str().unwrap(),
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--json",
        "--force",
    ]);
    assert!(made.status.success(), "{}", stderr(&made));
    let objects = json_lines(&made);
    let setup = &objects[0]["setup"];
    let stage = |name: &str| setup[name].as_f64().unwrap_or_else(|| panic!("{name}: {setup}"));
    let (device, meshes, analysis, upload, pipeline, ready) = (
        stage("device_ms"),
        stage("meshes_ms"),
        stage("analysis_ms"),
        stage("upload_ms"),
        stage("pipeline_ms"),
        stage("ready_ms"),
    );
    let stages = [
        ("device", device),
        ("meshes", meshes),
        ("analysis", analysis),
        ("upload", upload),
        ("pipeline", pipeline),
    ];
    for (name, value) in stages {
        assert!(value > 0.0, "{name}: {setup}");
    }
    // The meshes' check and analysis follow them on their thread, beside the device.
    assert!(ready >= device.max(meshes + analysis) + upload + pipeline, "{setup}");
    assert!(objects[1]["setup"].is_null(), "{}", objects[1]);
    let (all, drawn) = (
        objects[0]["triangles"].as_u64().unwrap(),
        objects[0]["triangles_drawn"].as_u64().unwrap(),
    );
    assert!(drawn > 0 && drawn < all * 3 / 4, "{drawn} of {all} drawn");
}

/// A real Slurm job array: `examples/cluster/slurm-local.sh` starts a private one-node
/// cluster (munged, slurmctld, slurmd) and submits `examples/cluster/slurm.sh` as
/// `sbatch --array=0-3` over a job list; every image equals a single process's, byte for
/// byte, and each is rendered by one task only. Then a task is cancelled mid-write (as a
/// preemption), an image lost and another cut in half: submitting again renders those three
/// and skips the rest. Skipped, saying why, where Slurm is not installed
/// or its cluster cannot start (not root, or the script says status 3, with why); scripts/test.sh
/// installs it.
#[test]
fn a_slurm_job_array_renders_every_shard_and_resumes() {
    let missing: Vec<&str> = ["munged", "slurmctld", "slurmd", "sbatch"]
        .into_iter()
        .filter(|tool| {
            !Command::new("sh")
                .args(["-c", &format!("command -v {tool}")])
                .output()
                .is_ok_and(|o| o.status.success())
        })
        .collect();
    // SAFETY: reads this process's user id.
    let root = unsafe { libc::geteuid() } == 0;
    if !missing.is_empty() || !root {
        eprintln!(
            "SKIPPED a_slurm_job_array_renders_every_shard_and_resumes: {}",
            match root {
                true => format!(
                    "{} not installed (apt-get install slurm-wlm munge)",
                    missing.join(", ")
                ),
                false => "the private cluster's daemons run as root".to_string(),
            }
        );
        return;
    }
    let dir = scratch("slurm");
    let a = assets();
    let scenes = ["sphere_phong.toml", "shapes.toml", "goblet.toml", "roof_smooth.toml"];
    let jobs: String = (0..8)
        .map(|i| {
            let scene = a.join(scenes[i % 4]);
            let shading = ["phong", "gouraud"][i / 4];
            format!(
                "{{\"scene\": \"{}\", \"output\": \"out/{i}.png\", \"shading\": \"{shading}\", \"width\": 40, \"height\": 30}}\n",
                scene.display()
            )
        })
        .collect();
    for folder in ["array", "single"] {
        std::fs::create_dir_all(dir.join(folder)).unwrap();
        std::fs::write(dir.join(folder).join("jobs.jsonl"), &jobs).unwrap();
    }
    let single =
        run(&["render", "--jobs", dir.join("single/jobs.jsonl").to_str().unwrap(), "--quiet"]);
    assert!(single.status.success(), "{}", stderr(&single));
    let script = crate::common::root().join("examples/cluster/slurm-local.sh");
    let submit = || {
        Command::new("bash")
            .arg(&script)
            .args(["4", "--jobs", "jobs.jsonl", "--json"])
            .current_dir(dir.join("array"))
            .env("VKSHADE", env!("CARGO_BIN_EXE_vkshade"))
            .env_remove("VKSHADE_VALIDATION")
            .output()
            .unwrap()
    };
    // Each task's records, as the script prints them: "task K: {json}".
    let records = |out: &std::process::Output| -> Vec<(usize, serde_json::Value)> {
        stderr(out)
            .lines()
            .filter_map(|l| {
                let (task, json) = l.strip_prefix("task ")?.split_once(": ")?;
                Some((task.parse().ok()?, serde_json::from_str(json).ok()?))
            })
            .collect()
    };
    let ran = submit();
    if ran.status.code() == Some(3) {
        eprintln!("SKIPPED a_slurm_job_array_renders_every_shard_and_resumes: {}", stderr(&ran));
        return;
    }
    assert!(ran.status.success(), "{}", stderr(&ran));
    let first = records(&ran);
    let rendered: Vec<&(usize, serde_json::Value)> =
        first.iter().filter(|(_, r)| r["status"] == "rendered").collect();
    assert_eq!(rendered.len(), 8, "every image once: {}", stderr(&ran));
    let tasks: std::collections::HashSet<usize> = rendered.iter().map(|(t, _)| *t).collect();
    assert_eq!(tasks.len(), 4, "four tasks, each its shard: {}", stderr(&ran));
    for i in 0..8 {
        let name = format!("out/{i}.png");
        assert_eq!(
            std::fs::read(dir.join("array").join(&name)).unwrap(),
            std::fs::read(dir.join("single").join(&name)).unwrap(),
            "{name}"
        );
    }
    // A task preempted mid-way: every write pauses 1.5 s with its temporary file open, and
    // task 1 is cancelled (SIGTERM) after its first image, while it writes its second. Its
    // temporary file is removed, its second image is missing; the others are whole.
    for i in 0..8 {
        std::fs::remove_file(dir.join("array").join(format!("out/{i}.png"))).unwrap();
    }
    let cancelled = Command::new("bash")
        .arg(&script)
        .args(["4", "--jobs", "jobs.jsonl", "--json"])
        .current_dir(dir.join("array"))
        .env("VKSHADE", env!("CARGO_BIN_EXE_vkshade"))
        .env("VKSHADE_SLURM_CANCEL", "1")
        .env("VKSHADE_FAULT_WRITE_PAUSE_MS", "1500")
        .env_remove("VKSHADE_VALIDATION")
        .output()
        .unwrap();
    assert_eq!(cancelled.status.code(), Some(1), "{}", stderr(&cancelled));
    let task_1: Vec<String> = records(&cancelled)
        .iter()
        .filter(|(t, r)| *t == 1 && r["status"] == "rendered")
        .map(|(_, r)| r["output"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(task_1, ["out/2.png"], "task 1 wrote its first image only: {}", stderr(&cancelled));
    assert!(!dir.join("array/out/3.png").exists(), "{}", stderr(&cancelled));
    assert!(partials(&dir.join("array")).is_empty(), "the cancelled write left its temporary file");
    // Also a lost and a broken output: only these three are rendered again.
    std::fs::remove_file(dir.join("array/out/1.png")).unwrap();
    let cut = dir.join("array/out/6.png");
    let bytes = std::fs::read(&cut).unwrap();
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let again = submit();
    assert!(again.status.success(), "{}", stderr(&again));
    let second = records(&again);
    let mut made: Vec<String> = second
        .iter()
        .filter(|(_, r)| r["status"] == "rendered")
        .map(|(_, r)| r["output"].as_str().unwrap().to_string())
        .collect();
    made.sort();
    assert_eq!(made, ["out/1.png", "out/3.png", "out/6.png"], "{}", stderr(&again));
    assert_eq!(second.iter().filter(|(_, r)| r["status"] == "skipped").count(), 5);
    for i in [1, 3, 6] {
        let name = format!("out/{i}.png");
        assert_eq!(
            std::fs::read(dir.join("array").join(&name)).unwrap(),
            std::fs::read(dir.join("single").join(&name)).unwrap(),
            "{name}"
        );
    }
}

/// `--json`'s records have exactly the keys docs/command-line.md lists for their kind: a
/// rendered image, a skipped one, a failed one, the run and the summary.
#[test]
fn json_records_follow_the_documented_schema() {
    let doc = std::fs::read_to_string(crate::common::root().join("docs/command-line.md")).unwrap();
    let block = doc
        .split("<!-- json-schema -->")
        .nth(1)
        .unwrap()
        .split("<!-- /json-schema -->")
        .next()
        .unwrap();
    let schema: std::collections::HashMap<String, Vec<String>> = block
        .lines()
        .filter_map(|l| {
            let (kind, keys) = l.trim().split_once(": ")?;
            let mut keys: Vec<String> = keys.split_whitespace().map(str::to_string).collect();
            keys.sort();
            Some((kind.to_string(), keys))
        })
        .collect();
    assert_eq!(schema.len(), 5, "{block}");
    let dir = scratch("json-schema");
    let scene = assets().join("sphere_phong.toml");
    let jobs = dir.join("jobs.jsonl");
    std::fs::write(
        &jobs,
        format!(
            "{{\"scene\": \"{0}\", \"output\": \"a.png\", \"width\": 16, \"height\": 12}}\n\
             {{\"scene\": \"{0}\", \"output\": \"b.png\", \"width\": 0}}\n",
            scene.display()
        ),
    )
    .unwrap();
    let mut seen = std::collections::HashSet::new();
    for extra in [&["--force"][..], &["--skip-existing"]] {
        let mut args = vec!["render", "--jobs", jobs.to_str().unwrap(), "--json"];
        args.extend(extra);
        for record in json_lines(&run(&args)) {
            let object = record.as_object().unwrap();
            let kind = match object.get("status").and_then(|s| s.as_str()) {
                Some(status) => status.to_string(),
                None => object.keys().next().unwrap().clone(),
            };
            let fields = match kind.as_str() {
                "run" | "summary" => record[&kind].as_object().unwrap().clone(),
                _ => object.clone(),
            };
            let mut keys: Vec<String> = fields.keys().cloned().collect();
            keys.sort();
            assert_eq!(Some(&keys), schema.get(&kind), "{kind}: {record}");
            seen.insert(kind);
        }
    }
    assert_eq!(seen.len(), 5, "every kind of record was made: {seen:?}");
}
