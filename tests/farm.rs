//! Nothing lost on a render farm: resume keeps only the job's whole images, frame ranges and
//! shard counts of any size are counted and never listed, `{name}` and job-file folders never
//! make a name escape or collide, and outputs that would collide are refused before anything
//! renders.

use crate::common::batch::{assets, job_list, json_lines, run, scratch, stderr};
use std::path::Path;

/// Resume keeps only whole images of the job: every broken or foreign output under an
/// output's name (a PNG cut to half and to 100 bytes, a PNG with one compressed byte flipped,
/// an EXR cut to half, a whole PNG of another size, an RGB PNG, an EXR named .png) is rendered
/// again by `--skip-existing`, and only the whole image of the job's size is skipped.
#[test]
fn resume_renders_again_every_output_that_is_not_the_jobs_whole_image() {
    let dir = scratch("whole");
    let scene = assets().join("sphere_phong.toml");
    let (w, h) = (40u32, 30u32);
    let render = |out: &Path, extra: &[&str]| {
        let mut args = vec!["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap()];
        args.extend(["--height", "30", "--json"]);
        args.extend(extra);
        if !extra.contains(&"--width") {
            args.extend(["--width", "40"]);
        }
        let output = run(&args);
        assert!(output.status.success(), "{}", stderr(&output));
        json_lines(&output).into_iter().find(|o| o.get("status").is_some()).unwrap()
    };
    let png = dir.join("whole.png");
    let exr = dir.join("whole.exr");
    render(&png, &[]);
    render(&exr, &[]);
    let (png_bytes, exr_bytes) = (std::fs::read(&png).unwrap(), std::fs::read(&exr).unwrap());
    let mut flipped = png_bytes.clone();
    // A byte inside the image data (past the header chunks, before IEND).
    let at = png_bytes.windows(4).position(|w| w == b"IDAT").unwrap() + 12;
    flipped[at] ^= 0x40;
    let mut other_size = Vec::new();
    image::RgbaImage::new(w + 1, h)
        .write_to(&mut std::io::Cursor::new(&mut other_size), image::ImageFormat::Png)
        .unwrap();
    let mut rgb = Vec::new();
    image::RgbImage::new(w, h)
        .write_to(&mut std::io::Cursor::new(&mut rgb), image::ImageFormat::Png)
        .unwrap();
    let broken: Vec<(&str, Vec<u8>)> = vec![
        ("half.png", png_bytes[..png_bytes.len() / 2].to_vec()),
        ("hundred.png", png_bytes[..100].to_vec()),
        ("flipped.png", flipped),
        ("half.exr", exr_bytes[..exr_bytes.len() / 2].to_vec()),
        ("wide.png", other_size),
        ("rgb.png", rgb),
        ("exr.png", exr_bytes.clone()),
    ];
    for (name, bytes) in broken {
        let out = dir.join(name);
        std::fs::write(&out, &bytes).unwrap();
        let said = render(&out, &["--skip-existing"]);
        assert_eq!(said["status"], "rendered", "{name}: {said}");
        let image = image::open(&out).unwrap();
        assert_eq!((image.width(), image.height()), (w, h), "{name}");
    }
    for whole in [&png, &exr] {
        let said = render(whole, &["--skip-existing"]);
        assert_eq!(said["status"], "skipped", "{}: {said}", whole.display());
    }
    // The same whole image is not this job's at another size.
    let said = render(&png, &["--skip-existing", "--width", "41"]);
    assert_eq!(said["status"], "rendered", "{said}");
}

/// The bounds of a run are real: a range of four billion frames split into two billion
/// shards renders its shard's two frames (counted, never listed: no memory for the rest), and
/// shard indices near 2^64 on a ten-image job list pick their parts exactly (no overflow, no
/// panic).
#[test]
fn huge_frame_ranges_and_shard_counts_are_counted_not_listed() {
    let dir = scratch("huge");
    let orbit = assets().join("orbit.toml");
    let pattern = dir.join("f_##########.png");
    let started = std::time::Instant::now();
    let two = run(&[
        "render",
        orbit.to_str().unwrap(),
        "-o",
        pattern.to_str().unwrap(),
        "--frames",
        "0..4294967294",
        "--shard",
        "0/2147483647",
        "--width",
        "16",
        "--height",
        "12",
        "--json",
    ]);
    assert!(two.status.success(), "{}", stderr(&two));
    let summary = json_lines(&two).pop().unwrap();
    assert_eq!(summary["summary"]["rendered"], 2, "{summary}");
    assert!(dir.join("f_0000000001.png").is_file());
    assert!(started.elapsed().as_secs() < 60, "the frames were listed");
    // Ten images, shard i of n = 2^64 - 1: part i is i * 10 / n .. (i + 1) * 10 / n, without
    // overflow: empty for n / 3 and 2n / 3 + 1, the last image for n - 1.
    let (jobs, _) = job_list(&dir);
    let n = u64::MAX;
    for (i, expected) in [(n / 3, 0), (n / 3 * 2 + 1, 0), (n - 1, 1)] {
        let out = run(&[
            "render",
            "--jobs",
            jobs.to_str().unwrap(),
            "--shard",
            &format!("{i}/{n}"),
            "--json",
        ]);
        assert!(!stderr(&out).contains("panicked"), "{}", stderr(&out));
        let summary = json_lines(&out).pop().unwrap();
        let seen = summary["summary"]["rendered"].as_u64().unwrap()
            + summary["summary"]["failed"].as_u64().unwrap()
            + summary["summary"]["skipped"].as_u64().unwrap();
        assert_eq!(seen, expected, "shard {i}/{n}: {summary}");
    }
}

/// `{name}` is the scene's stem made safe (a scene named `...toml` does not make `..`), and
/// a job file's folder is joined to its outputs after they are filled in: a `#` or `{name}`
/// in the folder's name stays as it is.
#[test]
fn names_fill_in_only_what_the_user_wrote_and_never_escape_the_folder() {
    let dir = scratch("names").join("run#1 {name}");
    std::fs::create_dir_all(&dir).unwrap();
    let dots = dir.join("...toml");
    std::fs::copy(assets().join("sphere_phong.toml"), &dots).unwrap();
    let jobs = dir.join("jobs.jsonl");
    std::fs::write(
        &jobs,
        format!(
            "{{\"scene\": \"{}\", \"output\": \"out/{{name}}/img.png\", \"width\": 16, \"height\": 12}}\n",
            dots.display()
        ),
    )
    .unwrap();
    let out = run(&["render", "--jobs", jobs.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(dir.join("out/%2E%2E/img.png").is_file(), "{}", stderr(&out));
    assert!(!dir.join("img.png").exists(), "`..` escaped out/");
}

/// Two images of one run never share a name: scenes of one stem in two folders under
/// `out/{name}.png`, two jobs of one output (`./` or not), and two jobs whose frame ranges
/// overlap under one pattern are refused before anything renders, naming both; frame ranges
/// that do not overlap share a pattern.
#[test]
fn outputs_that_collide_are_refused_before_anything_renders() {
    let dir = scratch("collide");
    for colour in ["red", "green"] {
        std::fs::create_dir_all(dir.join(colour)).unwrap();
        std::fs::copy(assets().join("sphere_phong.toml"), dir.join(colour).join("s.toml")).unwrap();
    }
    let pattern = dir.join("out/{name}.png");
    let (red, green) = (dir.join("red/s.toml"), dir.join("green/s.toml"));
    let out = run(&[
        "render",
        red.to_str().unwrap(),
        green.to_str().unwrap(),
        "-o",
        pattern.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stderr(&out));
    let said = stderr(&out);
    assert!(
        said.contains("red/s.toml") && said.contains("green/s.toml") && said.contains("both write"),
        "{said}"
    );
    assert!(!dir.join("out").exists(), "something rendered");
    let scene = assets().join("orbit.toml");
    let scene = scene.display();
    let lists = [
        (format!("{{\"scene\": \"{scene}\", \"output\": \"a.png\"}}\n{{\"scene\": \"{scene}\", \"output\": \"./a.png\"}}\n"), true),
        (format!("{{\"scene\": \"{scene}\", \"output\": \"f_##.png\", \"frames\": \"0..4\"}}\n{{\"scene\": \"{scene}\", \"output\": \"f_##.png\", \"frames\": \"3..6\"}}\n"), true),
        (format!("{{\"scene\": \"{scene}\", \"output\": \"g_##.png\", \"frames\": \"0..2\", \"width\": 8, \"height\": 8}}\n{{\"scene\": \"{scene}\", \"output\": \"g_##.png\", \"frames\": \"2..4\", \"width\": 8, \"height\": 8}}\n"), false),
    ];
    for (n, (text, collides)) in lists.iter().enumerate() {
        let jobs = dir.join(format!("jobs{n}.jsonl"));
        std::fs::write(&jobs, text).unwrap();
        let out = run(&["render", "--jobs", jobs.to_str().unwrap(), "--quiet"]);
        match collides {
            true => {
                assert_eq!(out.status.code(), Some(1), "list {n}: {}", stderr(&out));
                assert!(
                    stderr(&out).contains("job[0]") && stderr(&out).contains("job[1]"),
                    "{}",
                    stderr(&out)
                );
            }
            false => assert!(out.status.success(), "list {n}: {}", stderr(&out)),
        }
    }
    assert_eq!(
        std::fs::read_dir(&dir)
            .unwrap()
            .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().ends_with(".png"))
            .count(),
        4,
        "the four frames of the list that does not collide"
    );
}

/// One bad job is its own error, led by its job file's line and, mid-sequence, its frame, and
/// the others render: a TOML list with a misspelt key, a mistyped value, a width the device
/// refuses (named as the job's, not as a `--width` never given), a job writing to stdout
/// beside others, and a sequence whose second frame cannot be written. With --json each
/// failure is a record with its output, job and kind, and a failure of the whole run too.
#[test]
fn each_bad_job_fails_alone_at_its_line_and_frame() {
    let dir = scratch("job-errors");
    let scene = assets().join("sphere_phong.toml");
    let scene = scene.display();
    let jobs = dir.join("jobs.toml");
    let text = format!(
        "# jobs\n\n[[job]]\nscene = \"{scene}\"\noutput = \"a.png\"\nwidth = 16\nheight = 12\n\n\
         [[job]]\nscene = \"{scene}\"\noutput = \"b.png\"\n\nwidht = 16\n\n\
         [[job]]\nscene = \"{scene}\"\noutput = \"c.png\"\nwidth = \"wide\"\n\n\
         [[job]]\nscene = \"{scene}\"\noutput = \"d.png\"\nwidth = 0\n\n\
         [[job]]\nscene = \"{scene}\"\noutput = \"-\"\n\n\
         [[job]]\nscene = \"{scene}\"\noutput = \"e_#.png\"\nframes = \"0..3\"\nwidth = 16\nheight = 12\n"
    );
    std::fs::write(&jobs, text).unwrap();
    // Frame 1's output is a folder: that frame fails, frames 0 and 2 are written.
    std::fs::create_dir_all(dir.join("e_1.png")).unwrap();
    let out = run(&["render", "--jobs", jobs.to_str().unwrap(), "--force"]);
    let text = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{text}");
    let errors: Vec<&str> = text.lines().filter(|l| l.starts_with("error: ")).collect();
    let at = |line: usize, job: usize| format!("error: {}:{line}: job[{job}]: ", jobs.display());
    assert_eq!(errors.len(), 5, "{text}");
    assert!(errors[0].starts_with(&at(13, 1)) && errors[0].contains("`widht`"), "{text}");
    assert!(errors[1].starts_with(&at(18, 2)), "{text}");
    assert!(
        errors[1].contains("`width`: expected a whole number") && errors[1].contains("\"wide\""),
        "{text}"
    );
    assert!(errors[2].starts_with(&at(20, 3)) && errors[2].contains("the job's `width`"), "{text}");
    assert!(!errors[2].contains("--width"), "{text}");
    assert!(errors[3].starts_with(&at(25, 4)) && errors[3].contains("stdout"), "{text}");
    assert!(errors[4].starts_with(&format!("{}frame 1: ", at(29, 5))), "{text}");
    for name in ["a.png", "e_0.png", "e_2.png"] {
        assert!(dir.join(name).is_file(), "{name}: {text}");
    }
    assert!(text.contains("3 rendered, 0 skipped, 5 failed, of 8"), "{text}");

    let out = run(&["render", "--jobs", jobs.to_str().unwrap(), "--force", "--json"]);
    let records = json_lines(&out);
    let failed: Vec<_> = records.iter().filter(|r| r["status"] == "failed").collect();
    assert_eq!(failed.len(), 5, "{records:?}");
    let d = dir.join("d.png").display().to_string();
    let width = failed.iter().find(|r| r["output"] == d.as_str()).expect("the width's record");
    assert_eq!(width["job"], format!("{}:20: job[3]", jobs.display()));
    assert_eq!(width["kind"], "input");
    // Every record names its job's place: one that could not be read, and one rendered.
    let misspelt = failed.iter().find(|r| r["error"].as_str().unwrap().contains("widht")).unwrap();
    assert_eq!(misspelt["job"], format!("{}:13: job[1]", jobs.display()), "{misspelt}");
    let rendered = records.iter().find(|r| r["status"] == "rendered").unwrap();
    assert_eq!(rendered["job"], format!("{}:3: job[0]", jobs.display()), "{rendered}");
    let frame = failed.iter().find(|r| r["frame"] == 1).expect("frame 1's record");
    assert_eq!(frame["output"], dir.join("e_1.png").display().to_string());
    assert_eq!(frame["kind"], "file_system", "{frame}");
    // A failure of the whole run is a record too.
    let out = run(&["render", "--jobs", jobs.to_str().unwrap(), "-o", "x.png", "--json"]);
    let records = json_lines(&out);
    assert_eq!(records.len(), 1, "{records:?}");
    assert_eq!(records[0]["status"], "failed");
    assert_eq!(records[0]["run"], true);
    assert!(records[0]["error"].as_str().unwrap().contains("--jobs gives each job its own output"));
}
