//! `vkshade bench`'s gates as CI runs them. `--against`: the binary against itself passes,
//! and against itself made slower (`VKSHADE_TEST_SLOWDOWN`, a real wait in each timed frame
//! of the candidate's processes only) fails, naming the points. `--baseline`: a renderer
//! made slower is caught by its floor multiple; a saved bench.csv of another device or driver
//! is refused, one without this version's columns too.

use crate::common::batch::{assets, scratch, stderr, vkshade};
use std::path::Path;
use std::process::Output;
use vkshade_cli::bench::table::{parse, records as csv_text};

/// Whether a `bench --baseline` run failed the gate on the sphere's point, and what it said.
fn caught(run: &Output) -> Result<(), String> {
    let message = stderr(run);
    if run.status.code() == Some(1)
        && message.contains("slower: sphere_phong flat phong 8 1 32 32:")
    {
        return Ok(());
    }
    Err(format!("{:?}\n{}{message}", run.status.code(), String::from_utf8_lossy(&run.stdout)))
}

/// `attempt` must succeed once in three tries. The baseline gate's frames are a tenth of a
/// millisecond, so a machine busy with other tests can stall enough of one run's frames to
/// widen its interval past any factor (CI saw it once); a gate that does not compare, or
/// compares the wrong way, fails all three.
fn one_of_three(what: &str, mut attempt: impl FnMut(usize) -> Result<(), String>) {
    let mut failures = Vec::new();
    for k in 0..3 {
        match attempt(k) {
            Ok(()) => return,
            Err(e) => failures.push(format!("try {k}: {e}")),
        }
    }
    panic!("{what}:\n{}", failures.join("\n"));
}

fn ab(out: &Path, slowdown: Option<&str>) -> std::process::Output {
    let mut command = vkshade();
    command
        .args(["bench", assets().join("sphere_phong.toml").to_str().unwrap()])
        .args(["--shading", "flat,phong", "--specular", "phong", "--tessellation", "16"])
        .args(["--samples", "1", "--sizes", "48x48", "--frames", "10", "--warmup", "2"])
        .args(["--max-seconds", "0.5", "--reference-samples", "1", "--rounds", "6"])
        .args(["--max-rounds", "10"])
        .arg("--against")
        .arg(env!("CARGO_BIN_EXE_vkshade"))
        .arg("-o")
        .arg(out);
    match slowdown {
        Some(factor) => command.env("VKSHADE_TEST_SLOWDOWN", factor),
        None => command.env_remove("VKSHADE_TEST_SLOWDOWN"),
    };
    command.output().unwrap()
}

/// against.csv's rows as (ratio, low, high, slower), each row's rounds and undecided checked:
/// 6 to 10 rounds, an even number.
fn ratios(dir: &Path) -> Vec<(f64, f64, f64, bool)> {
    let text = std::fs::read_to_string(dir.join("against.csv")).unwrap();
    let records = parse(&text);
    let at = |name: &str| records[0].iter().position(|h| h == name).unwrap();
    records[1..]
        .iter()
        .map(|cells| {
            let number = |name: &str| cells[at(name)].parse::<f64>().unwrap();
            let rounds = number("rounds");
            assert!([6.0, 8.0, 10.0].contains(&rounds), "{cells:?}");
            let undecided = cells[at("slower")] == "false" && number("ratio_high") > 1.1;
            assert_eq!(cells[at("undecided")] == "true", undecided, "{cells:?}");
            (
                number("ratio"),
                number("ratio_low"),
                number("ratio_high"),
                cells[at("slower")] == "true",
            )
        })
        .collect()
}

#[test]
fn the_ab_gate_passes_the_same_binary_and_fails_a_slower_one() {
    let dir = scratch("gate-ab");
    let same = ab(&dir.join("same"), None);
    assert!(same.status.success() || same.status.code() == Some(1), "{}", stderr(&same));
    assert_eq!(ratios(&dir.join("same")).len(), 2);
    // Each row says what ran: the candidate's machine and commit, the reference's commit.
    let records = parse(&std::fs::read_to_string(dir.join("same/against.csv")).unwrap());
    let at = |name: &str| records[0].iter().position(|h| h == name).expect(name);
    for row in &records[1..] {
        for name in ["version", "device", "driver", "host", "threads", "date", "reference_version"]
        {
            assert!(!row[at(name)].is_empty(), "{name}: {row:?}");
        }
        assert_eq!(row[at("commit")], row[at("reference_commit")], "{row:?}");
    }
    // The verdicts, in one of three fresh tries each: CI has seen the processes of one run
    // differ by half beside the suite's other renders, which moved a slowed run's ratio to 1.33.
    // A gate that flags the same binary, or does not compare, or compares the wrong way, or
    // reports a ratio other than the frames', fails all three.
    one_of_three("the same binary did not pass the gate", |k| {
        let out = if k == 0 { dir.join("same") } else { dir.join(format!("same-{k}")) };
        let run = if k == 0 { same.clone() } else { ab(&out, None) };
        let rows = ratios(&out);
        let passed = rows.iter().all(|&(ratio, low, high, slower)| {
            low <= ratio && ratio <= high && !slower && low <= 1.1
        });
        match run.status.success() && passed {
            true => Ok(()),
            false => Err(format!("{:?} {rows:?}\n{}", run.status.code(), stderr(&run))),
        }
    });
    // The candidate's frames take twice as long: every point is caught, its ratio near 2.
    one_of_three("a run twice as slow was not caught at about 2x", |k| {
        let out = dir.join(format!("slowed-{k}"));
        let slowed = ab(&out, Some("2"));
        let rows = ratios(&out);
        let named =
            stderr(&slowed).lines().filter(|l| l.starts_with("slower: sphere_phong")).count();
        let caught = rows.iter().all(|r| r.3 && r.1 > 1.1 && (1.4..3.0).contains(&r.0));
        match slowed.status.code() == Some(1) && caught && named == 2 {
            true => Ok(()),
            false => Err(format!("{:?} {rows:?}\n{}", slowed.status.code(), stderr(&slowed))),
        }
    });
    // A reference that fails: one line naming it, and no folder of the runs left.
    let broken = vkshade()
        .args(["bench", assets().join("sphere_phong.toml").to_str().unwrap()])
        .args(["--shading", "flat", "--specular", "phong", "--tessellation", "8", "--samples", "1"])
        .args(["--sizes", "16x16", "--reference-samples", "1", "--against", "/bin/false", "-o"])
        .arg(dir.join("broken"))
        .output()
        .unwrap();
    assert_eq!(broken.status.code(), Some(1));
    assert!(stderr(&broken).contains("--against: /bin/false failed"), "{}", stderr(&broken));
    assert_eq!(std::fs::read_dir(dir.join("broken")).unwrap().count(), 0);
    // The runs' own folders are gone.
    let left: Vec<_> =
        std::fs::read_dir(dir.join("slowed-0")).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(left, ["against.csv"], "{left:?}");
}

#[test]
fn a_baseline_of_another_device_or_an_older_file_is_refused() {
    let dir = scratch("gate-baseline");
    let sweep_slowed = |out: &Path, baselines: &[&Path], slowdown: Option<&str>| {
        let mut command = vkshade();
        command.env_remove("VKSHADE_TEST_SLOWDOWN");
        if let Some(factor) = slowdown {
            command.env("VKSHADE_TEST_SLOWDOWN", factor);
        }
        command
            .args(["bench", assets().join("sphere_phong.toml").to_str().unwrap()])
            .args(["--shading", "flat", "--specular", "phong", "--tessellation", "8"])
            // 20 frames: the intervals leave out the slowest and fastest few (at 5 they are the
            // ranges, which one stalled frame of a loaded machine widens past any slowdown).
            .args(["--samples", "1", "--sizes", "32x32", "--frames", "20", "--max-seconds", "0"])
            .args(["--reference-samples", "1", "-o"])
            .arg(out);
        for path in baselines {
            command.arg("--baseline").arg(path);
        }
        command.output().unwrap()
    };
    let sweep = |out: &Path, baseline: Option<&Path>| sweep_slowed(out, baseline.as_slice(), None);
    let first = sweep(&dir.join("first"), None);
    assert!(first.status.success(), "{}", stderr(&first));
    let csv = std::fs::read_to_string(dir.join("first/bench.csv")).unwrap();
    let records = parse(&csv);
    let header = &records[0];
    for column in ["version", "commit", "device", "driver", "host", "threads", "date"] {
        assert!(header.iter().any(|h| h == column), "{column}: {header:?}");
    }
    // Itself: compared (whether noise made a point slower is not this test's question).
    let same = sweep(&dir.join("same"), Some(&dir.join("first/bench.csv")));
    assert!(
        stderr(&same).is_empty() || !stderr(&same).contains("measured with"),
        "{}",
        stderr(&same)
    );
    assert!(String::from_utf8_lossy(&same.stdout).contains("baseline: 1 point(s) compared with 1"));
    // A renderer five times slower (its frames, not the floor's): caught by the multiple.
    one_of_three("a five times slower run passed the gate", |k| {
        let base = dir.join(format!("base-{k}"));
        let baseline = sweep(&base, None);
        assert!(baseline.status.success(), "{}", stderr(&baseline));
        let slowed =
            sweep_slowed(&dir.join(format!("slowed-{k}")), &[&base.join("bench.csv")], Some("5"));
        caught(&slowed)
    });
    let device = header.iter().position(|c| c == "device").unwrap();
    let write = |name: &str, records: &[Vec<String>]| {
        let path = dir.join(name);
        std::fs::write(&path, csv_text(records)).unwrap();
        path
    };
    let edit = |name: &str, change: &dyn Fn(&mut Vec<String>)| {
        let mut records = records.clone();
        records[1..].iter_mut().for_each(change);
        write(name, &records)
    };
    // Several saved runs: the highest bound of theirs is the baseline's. A run saved five times
    // faster alone makes this one slower; beside a run saved ten times slower, it does not.
    let scaled = |name: &str, factor: f64| {
        let columns = ["floor_multiple_paired", "floor_multiple_low", "floor_multiple_high"];
        let at: Vec<usize> =
            columns.iter().map(|c| header.iter().position(|h| h == c).unwrap()).collect();
        edit(name, &|cells| {
            for &i in &at {
                cells[i] = (cells[i].parse::<f64>().unwrap() * factor).to_string();
            }
        })
    };
    let (fast, slow) = (scaled("fast.csv", 0.2), scaled("slow.csv", 10.0));
    one_of_three("a run against one saved five times faster passed the gate", |k| {
        let alone = sweep(&dir.join(format!("fast-{k}")), Some(&fast));
        caught(&alone)
    });
    let both = sweep_slowed(&dir.join("both"), &[&fast, &slow], None);
    assert!(both.status.success(), "{}", stderr(&both));
    assert!(
        String::from_utf8_lossy(&both.stdout).contains("compared with 2 saved run(s), 0 slower"),
        "{}",
        String::from_utf8_lossy(&both.stdout)
    );
    let other = edit("other-device.csv", &|cells| cells[device] = "Some Other GPU".into());
    let refused = sweep(&dir.join("other"), Some(&other));
    assert_eq!(refused.status.code(), Some(1), "{}", stderr(&refused));
    let message = stderr(&refused);
    assert!(message.contains("measured with device \"Some Other GPU\""), "{message}");
    // A bench.csv without this version's columns (an older one) is refused before the sweep.
    let older: Vec<Vec<String>> = records.iter().map(|r| r[..device].to_vec()).collect();
    let old_path = write("old.csv", &older);
    let refused = sweep(&dir.join("old"), Some(&old_path));
    assert!(!refused.status.success());
    assert!(stderr(&refused).contains("not a bench.csv of this version"), "{}", stderr(&refused));
    assert!(!dir.join("old/bench.csv").exists());
}
