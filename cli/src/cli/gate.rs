//! `bench`'s CI gates. `--baseline OLD.csv`: each point's multiple of the floor measured in
//! the same run (which a change of run, a busier or a quieter machine, moves far less than a
//! raw time), with its interval, against the saved one; a baseline of another device or
//! driver is refused. `--against OTHER`: this binary and another, alternating in fresh
//! processes, each point a ratio with a bootstrap interval; a point fails only where the
//! interval's lower bound is over `--max-slowdown`.

use anyhow::anyhow;
use std::collections::HashMap;
use std::ffi::OsString;
use std::path::{Path, PathBuf};

/// A CSV row as (header, value) pairs.
pub type Row = Vec<(String, String)>;

/// The rows of a CSV as (header, value) maps.
pub fn csv_rows(text: &str) -> Vec<Row> {
    let mut records = vkshade_cli::bench::table::parse(text).into_iter();
    let header = records.next().unwrap_or_default();
    records.map(|r| header.iter().cloned().zip(r).collect()).collect()
}

fn cell<'a>(row: &'a Row, name: &str) -> Option<&'a str> {
    row.iter().find(|(h, _)| h == name).map(|(_, v)| v.as_str())
}

fn number(row: &Row, name: &str) -> Option<f64> {
    cell(row, name).and_then(|v| v.parse().ok())
}

/// The columns that name a point (the rest are its measurements).
const POINT_KEY: [&str; 9] = [
    "scene",
    "model",
    "specular",
    "tessellation",
    "samples",
    "width",
    "height",
    "filter",
    "mip_levels",
];

pub fn point_key(row: &Row) -> Vec<String> {
    POINT_KEY.iter().map(|k| cell(row, k).unwrap_or_default().to_string()).collect()
}

/// A saved bench.csv, read before the sweep (a missing or foreign one fails first).
pub fn read_baseline(path: &Path) -> anyhow::Result<Vec<Row>> {
    let bytes = vkshade::files::read_regular(path, vkshade::files::MAX_SCENE_BYTES, "baseline")?;
    let rows = csv_rows(&String::from_utf8_lossy(&bytes));
    let needed = [
        "wall_ms_median",
        "wall_ms_low",
        "wall_ms_high",
        "floor_multiple_paired",
        "floor_multiple_low",
        "floor_multiple_high",
        "device",
    ];
    if let Some(missing) = needed.iter().find(|c| rows.first().and_then(|r| cell(r, c)).is_none()) {
        return Err(anyhow!(
            "{}: not a bench.csv of this version (no {missing} column; a bench.csv from before the floor-relative gate cannot say its device): measure the baseline again",
            path.display()
        ));
    }
    Ok(rows)
}

/// The points slower than `max_slowdown` allows against the baseline, said on stderr, and
/// how many were compared. The floor multiple (each round's frame over the same round's floor
/// frame, `Point::multiple`) with its interval, now against then: slower where even its lower
/// bound, now's low over then's high, is over `max_slowdown`. With several saved runs, then's
/// high is the highest of theirs and then the median of their medians: a single run's interval
/// says nothing of how far the next run, minutes later on a shared machine, may move.
pub fn against_baseline(
    saved: &[(PathBuf, Vec<Row>)],
    rows: &[Row],
    max_slowdown: f64,
) -> anyhow::Result<(usize, usize)> {
    for (path, old) in saved {
        for column in ["device", "driver"] {
            let (then, now) = (
                old.first().and_then(|r| cell(r, column)),
                rows.first().and_then(|r| cell(r, column)),
            );
            if then != now {
                return Err(anyhow!(
                    "--baseline {}: measured with {column} {:?}, this run with {:?}: times of another {column} say nothing of this change",
                    path.display(),
                    then.unwrap_or_default(),
                    now.unwrap_or_default()
                ));
            }
        }
    }
    // The saved points by key, once: a search of them per point was quadratic. Each key's
    // (medians, highest high) over the saved runs (a run's first row of a key counts).
    let mut before_of: HashMap<Vec<String>, (Vec<f64>, f64)> = HashMap::new();
    for (_, old) in saved {
        let mut seen = std::collections::HashSet::new();
        for r in old {
            let key = point_key(r);
            let (Some(then), Some(high)) =
                (number(r, "floor_multiple_paired"), number(r, "floor_multiple_high"))
            else {
                continue;
            };
            if seen.insert(key.clone()) {
                let entry = before_of.entry(key).or_insert((Vec::new(), f64::NEG_INFINITY));
                entry.0.push(then);
                entry.1 = entry.1.max(high);
            }
        }
    }
    let (mut compared, mut slower) = (0, 0);
    for row in rows {
        let key = point_key(row);
        let Some((thens, then_high)) = before_of.get(&key) else { continue };
        let (Some(now_low), Some(now)) =
            (number(row, "floor_multiple_low"), number(row, "floor_multiple_paired"))
        else {
            continue;
        };
        compared += 1;
        let then = median(thens);
        let at_least = now_low / then_high;
        if at_least > max_slowdown {
            slower += 1;
            eprintln!(
                "slower: {}: {now:.2}x the floor against {then:.2}x (at least {at_least:.2}x, over {max_slowdown:.2}x)",
                key.join(" ").trim_end()
            );
        }
    }
    if compared == 0 {
        return Err(anyhow!("--baseline: no point of this sweep is in the baseline (same scene, variant, specular, tessellation, samples and size)"));
    }
    Ok((compared, slower))
}

/// What `--against` was given.
pub struct Against {
    pub other: PathBuf,
    pub rounds: usize,
    /// Rounds at most, where a point's interval still holds `max_slowdown` after `rounds`.
    pub max_rounds: usize,
    pub max_slowdown: f64,
    pub out: PathBuf,
    pub json: bool,
}

/// The options `--against` keeps to itself (with a value, or not); the rest of the command
/// line is the sweep both binaries run.
const OWN: [(&str, bool); 10] = [
    ("--against", true),
    ("--rounds", true),
    ("--max-rounds", true),
    ("--out", true),
    ("--output", true),
    ("-o", true),
    ("--baseline", true),
    ("--max-slowdown", true),
    ("--json", false),
    ("--quiet", false),
];

/// The sweep's own command line from this process's (everything but `OWN` and `-q`).
pub fn sweep_arguments(arguments: &[OsString]) -> Vec<OsString> {
    let mut kept = Vec::new();
    let mut skip = false;
    for argument in arguments {
        if std::mem::take(&mut skip) {
            continue;
        }
        let text = argument.to_string_lossy();
        let own = OWN.iter().find(|(name, _)| {
            text == *name || text.strip_prefix(name).is_some_and(|rest| rest.starts_with('='))
        });
        match own {
            Some(&(name, takes_value)) => skip = takes_value && text == name,
            None if text == "-q" => {}
            None => kept.push(argument.clone()),
        }
    }
    kept
}

/// Runs the sweep with this binary (the candidate) and `against.other` (the reference) in
/// turn, `rounds` times each (A B B A A B ...: neither always first), each a fresh process;
/// for each point the ratio of the candidate's median to the reference's in each round, and
/// a bootstrap interval of the median ratio. Where no point is slower and a point's interval
/// still holds `max_slowdown` after `rounds` (the data cannot yet say slower or not), two more
/// rounds at a time, up to `max_rounds`: a disturbed process or two then weigh less in the
/// median instead of deciding the verdict. Ok(false): a point is slower. The candidate's
/// processes keep `VKSHADE_TEST_SLOWDOWN` (the gate's own test), the reference's do not.
pub fn run(against: &Against, sweep: &[OsString]) -> anyhow::Result<bool> {
    if !(against.max_slowdown.is_finite() && against.max_slowdown > 0.0) {
        return Err(anyhow!(
            "--max-slowdown: expected a positive ratio, found {}",
            against.max_slowdown
        ));
    }
    if against.rounds < 2 {
        return Err(anyhow!("--rounds: expected at least 2, found {}", against.rounds));
    }
    if against.max_rounds < against.rounds {
        return Err(anyhow!(
            "--max-rounds: expected at least --rounds ({}), found {}",
            against.rounds,
            against.max_rounds
        ));
    }
    let candidate = std::env::current_exe()?;
    std::fs::create_dir_all(&against.out).map_err(|e| anyhow!("{}: {e}", against.out.display()))?;
    let work = Work(tempdir(&against.out)?);
    let mut runs = Runs::default();
    let run_round = |round: usize, runs: &mut Runs| {
        let sides = if round % 2 == 0 { [1, 0] } else { [0, 1] };
        for side in sides {
            let binary = if side == 0 { &candidate } else { &against.other };
            let dir = work.0.join(format!("{}-{round}", ["candidate", "reference"][side]));
            let rows = sweep_once(binary, sweep, &dir, side == 1)?;
            // Each run's files are read; keeping them would grow the folder with the rounds.
            let _ = std::fs::remove_dir_all(&dir);
            if runs.machine[side].is_empty() {
                runs.machine[side] = rows.first().cloned().unwrap_or_default();
            }
            for row in rows {
                let key = point_key(&row);
                let Some(ms) = number(&row, "wall_ms_median") else { continue };
                let entry = runs.medians.entry(key.clone()).or_insert_with(|| {
                    runs.order.push(key);
                    [Vec::new(), Vec::new()]
                });
                entry[side].push(ms);
            }
        }
        anyhow::Ok(())
    };
    for round in 0..against.rounds {
        run_round(round, &mut runs)?;
    }
    let mut rounds = against.rounds;
    // Until the exit status is known: a point slower, or every point shown not to be.
    while rounds + 2 <= against.max_rounds && {
        let points = verdicts(&runs.medians, &runs.order, rounds, against.max_slowdown);
        !points.iter().any(|v| v.slower) && points.iter().any(|v| v.undecided())
    } {
        run_round(rounds, &mut runs)?;
        run_round(rounds + 1, &mut runs)?;
        rounds += 2;
    }
    drop(work);
    let points = verdicts(&runs.medians, &runs.order, rounds, against.max_slowdown);
    let measured = "rounds,candidate_ms,reference_ms,ratio,ratio_low,ratio_high,slower,undecided";
    let mut table = vec![POINT_KEY
        .iter()
        .copied()
        .chain(measured.split(','))
        .map(String::from)
        .collect::<Vec<_>>()];
    // What ran: the candidate's version, commit, machine and date, the reference's version and
    // commit, the same on every row (as every bench CSV carries its run).
    let date = vkshade_cli::bench::report::utc_now();
    let mut run: Vec<(String, String)> = MACHINE
        .iter()
        .map(|&c| (c.to_string(), cell(&runs.machine[0], c).unwrap_or_default().to_string()))
        .collect();
    run.push(("date".to_string(), date));
    for c in ["version", "commit"] {
        run.push((format!("reference_{c}"), cell(&runs.machine[1], c).unwrap_or_default().into()));
    }
    table[0].extend(run.iter().map(|(name, _)| name.clone()));
    let slower = points.iter().filter(|p| p.slower).count();
    for point in &points {
        let Verdict { ratio, low, high, slower: is_slower, .. } = *point;
        let mut record = point.key.to_vec();
        record.push(rounds.to_string());
        for value in [point.candidate_ms, point.reference_ms, ratio, low, high] {
            record.push(format!("{value:.4}"));
        }
        record.extend([is_slower, point.undecided()].map(|b| b.to_string()));
        record.extend(run.iter().map(|(_, value)| value.clone()));
        table.push(record);
        if is_slower {
            eprintln!(
                "slower: {}: {ratio:.2}x the reference (95% interval {low:.2}-{high:.2}x, over {:.2}x)",
                point.key.join(" ").trim_end(),
                against.max_slowdown
            );
        } else if point.undecided() {
            eprintln!(
                "warning: undecided after {rounds} rounds: {}: {ratio:.2}x the reference (95% interval {low:.2}-{high:.2}x holds {:.2}x); not counted as slower",
                point.key.join(" ").trim_end(),
                against.max_slowdown
            );
        }
    }
    let compared = points.len();
    if compared == 0 {
        return Err(anyhow!(
            "--against {}: no point measured by both binaries in every round",
            against.other.display()
        ));
    }
    let path = against.out.join("against.csv");
    std::fs::write(&path, vkshade_cli::bench::table::records(table))
        .map_err(|e| anyhow!("{}: {e}", path.display()))?;
    if against.json {
        println!(
            "{}",
            serde_json::json!({"against": against.other.display().to_string(), "rounds": rounds, "compared": compared, "slower": slower, "max_slowdown": against.max_slowdown, "run": run.iter().map(|(k, v)| (k.clone(), serde_json::Value::from(v.as_str()))).collect::<serde_json::Map<_, _>>()})
        );
    } else {
        println!(
            "against {}: {compared} point(s) compared over {rounds} rounds, {slower} slower than {:.2}x; ratios in {}",
            against.other.display(),
            against.max_slowdown,
            path.display()
        );
    }
    Ok(slower == 0)
}

/// The columns of a bench.csv that say what ran it and where.
const MACHINE: [&str; 6] = ["version", "commit", "device", "driver", "host", "threads"];

/// Each point's medians of the rounds so far: the candidate's, the reference's.
type Medians = HashMap<Vec<String>, [Vec<f64>; 2]>;

/// What the rounds so far measured: each point's medians (the candidate's, the reference's) in
/// the order the sweep first gave them, and each side's first row (its machine columns).
#[derive(Default)]
struct Runs {
    medians: Medians,
    order: Vec<Vec<String>>,
    machine: [Row; 2],
}

/// One point's ratio over the rounds so far.
struct Verdict<'a> {
    key: &'a [String],
    candidate_ms: f64,
    reference_ms: f64,
    ratio: f64,
    low: f64,
    high: f64,
    slower: bool,
    max_slowdown: f64,
}

impl Verdict<'_> {
    /// The interval holds the limit: neither slower nor shown not to be.
    fn undecided(&self) -> bool {
        !self.slower && self.high > self.max_slowdown
    }
}

/// Each point measured by both binaries in every one of `rounds`, in the sweep's order.
fn verdicts<'a>(
    medians: &Medians,
    order: &'a [Vec<String>],
    rounds: usize,
    max_slowdown: f64,
) -> Vec<Verdict<'a>> {
    let mut out = Vec::new();
    for key in order {
        let [ours, theirs] = &medians[key];
        if ours.len() != rounds || theirs.len() != rounds {
            continue;
        }
        let ratios: Vec<f64> = ours.iter().zip(theirs).map(|(a, b)| a / b).collect();
        let (ratio, low, high) = bootstrap_median(&ratios);
        out.push(Verdict {
            key,
            candidate_ms: median(ours),
            reference_ms: median(theirs),
            ratio,
            low,
            high,
            slower: low > max_slowdown,
            max_slowdown,
        });
    }
    out
}

/// The runs' folder, removed however the gate ends (a run that failed included).
struct Work(PathBuf);

impl Drop for Work {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A folder of our own under `out` for the runs' files.
fn tempdir(out: &Path) -> anyhow::Result<PathBuf> {
    for attempt in 0..100u32 {
        let dir = out.join(format!(".against-{}-{attempt}", std::process::id()));
        match std::fs::create_dir(&dir) {
            Ok(()) => return Ok(dir),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(anyhow!("{}: {e}", dir.display())),
        }
    }
    Err(anyhow!("{}: no free folder for the runs", out.display()))
}

/// One sweep by `binary` into `dir`: its bench.csv's rows.
fn sweep_once(
    binary: &Path,
    sweep: &[OsString],
    dir: &Path,
    reference: bool,
) -> anyhow::Result<Vec<Row>> {
    let mut command = std::process::Command::new(binary);
    command.args(sweep).arg("--out").arg(dir);
    if reference {
        command.env_remove("VKSHADE_TEST_SLOWDOWN");
    }
    let output = command
        .stdin(std::process::Stdio::null())
        .output()
        .map_err(|e| anyhow!("--against: cannot run {}: {e}", binary.display()))?;
    if !output.status.success() {
        let stderr = String::from_utf8_lossy(&output.stderr);
        let last = stderr.lines().last().unwrap_or("no message");
        return Err(anyhow!("--against: {} failed ({}): {last}", binary.display(), output.status));
    }
    let path = dir.join("bench.csv");
    let text = std::fs::read_to_string(&path).map_err(|e| anyhow!("{}: {e}", path.display()))?;
    Ok(csv_rows(&text))
}

fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    0.5 * (sorted[(n - 1) / 2] + sorted[n / 2])
}

/// The median of `values` and its 95 % percentile-bootstrap interval (4000 resamples from a
/// fixed seed: the same numbers give the same verdict).
pub fn bootstrap_median(values: &[f64]) -> (f64, f64, f64) {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move |n: usize| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state % n as u64) as usize
    };
    const RESAMPLES: usize = 4000;
    let mut medians = Vec::with_capacity(RESAMPLES);
    let mut sample = vec![0.0; values.len()];
    for _ in 0..RESAMPLES {
        for slot in &mut sample {
            *slot = values[next(values.len())];
        }
        medians.push(median(&sample));
    }
    medians.sort_by(f64::total_cmp);
    let at = |q: f64| medians[((q * RESAMPLES as f64) as usize).min(RESAMPLES - 1)];
    (median(values), at(0.025), at(0.975))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(candidate: &[f64], reference: &[f64]) -> Medians {
        HashMap::from([(vec!["p".to_string()], [candidate.to_vec(), reference.to_vec()])])
    }

    #[test]
    fn an_interval_that_holds_the_limit_is_undecided_and_more_rounds_decide_it() {
        let order = vec![vec!["p".to_string()]];
        // Ratios of 1.3 with three rounds disturbed to 0.9: the interval reaches under 1.1.
        let (mut ours, mut theirs) = (vec![1.3; 7], vec![1.0; 7]);
        ours.extend([0.9; 3]);
        theirs.extend([1.0; 3]);
        let v = verdicts(&point(&ours, &theirs), &order, 10, 1.1);
        assert!(!v[0].slower && v[0].undecided(), "{} {}", v[0].low, v[0].high);
        // Ten more undisturbed rounds: the three weigh less and the point is slower.
        ours.extend([1.3; 10]);
        theirs.extend([1.0; 10]);
        let v = verdicts(&point(&ours, &theirs), &order, 20, 1.1);
        assert!(v[0].slower && !v[0].undecided(), "{} {}", v[0].low, v[0].high);
        // The same binary: decided, not slower, at once.
        let v = verdicts(&point(&[1.0, 1.02, 0.98, 1.01], &[1.0; 4]), &order, 4, 1.1);
        assert!(!v[0].slower && !v[0].undecided());
        // A point missing a round is not compared.
        assert!(verdicts(&point(&[1.0; 3], &[1.0; 4]), &order, 4, 1.1).is_empty());
    }
}
