//! The benchmark's outputs: `bench.csv` (one row per point), `bench.md` (the machine, the
//! floors, a table per scene and size, and the performance targets checked against the
//! measurements) and `bench.png` (RMSE against time per scene and size, the Pareto front
//! drawn through the configurations nothing beats).

use std::fmt::Write as _;
use std::path::Path;

use super::table::{self, Column};
use super::{BenchReport, Point};
use vkshade::error::{Error, Result};
use vkshade::model::scene::ShadingModel;
use vkshade::model::ColorFormat;

fn opt<T: std::fmt::Display>(v: Option<T>) -> String {
    v.map_or(String::new(), |v| v.to_string())
}

/// The markdown's mip levels: `-` without a filter that reads them, `all` for the chain.
fn mip_levels_cell(p: &Point) -> String {
    match (p.filter.is_some_and(|f| f.reads_mips()), p.mip_levels) {
        (false, _) => "-".to_string(),
        (true, None) => "all".to_string(),
        (true, Some(l)) => l.to_string(),
    }
}

fn gpu_cell(p: &Point, f: fn(&super::Timing) -> f64) -> String {
    opt(p.gpu.map(|g| format!("{:.4}", f(&g))))
}

/// The columns of the sweep's tables: every one in `bench.csv`, the most telling in `bench.md`.
const POINT_COLUMNS: &[Column<Point>] = &[
    Column::csv(("scene", |p| p.scene.clone())),
    Column::both(
        ("model", |p| p.model.name().to_string()),
        ("variant", |p| format!("{:?}", p.model)),
    ),
    Column::both(
        ("specular", |p| p.specular.name().to_string()),
        ("specular", |p| format!("{:?}", p.specular)),
    ),
    Column::both(
        ("tessellation", |p| opt(p.tessellation)),
        ("segments", |p| p.tessellation.map_or("mesh".into(), |t| t.to_string())),
    ),
    Column::both(("samples", |p| p.samples.to_string()), ("samples", |p| p.samples.to_string())),
    Column::csv(("width", |p| p.width.to_string())),
    Column::csv(("height", |p| p.height.to_string())),
    Column::both(
        ("filter", |p| p.filter.map_or(String::new(), |f| f.name().to_string())),
        ("filter", |p| p.filter.map_or("-".to_string(), |f| f.name().to_string())),
    ),
    // Empty where the whole chain is read (or no mip level at all): a baseline written before
    // the column names the same points.
    Column::both(("mip_levels", |p| opt(p.mip_levels)), ("mip levels", mip_levels_cell)),
    Column::both(
        ("triangles", |p| p.triangles.to_string()),
        ("triangles", |p| p.triangles.to_string()),
    ),
    Column::both(("fragments", |p| opt(p.fragments)), ("fragments", |p| opt(p.fragments))),
    Column::csv(("vertex_invocations", |p| opt(p.vertices))),
    Column::both(
        ("gpu_ms_median", |p| gpu_cell(p, |g| g.median)),
        ("GPU ms", |p| p.gpu.map_or("-".into(), |g| format!("{:.2}", g.median))),
    ),
    Column::csv(("gpu_ms_min", |p| gpu_cell(p, |g| g.min))),
    Column::csv(("gpu_ms_max", |p| gpu_cell(p, |g| g.max))),
    Column::both(
        ("wall_ms_median", |p| format!("{:.4}", p.wall.median)),
        ("wall ms", |p| {
            let flag = if p.wall.noisy() { " **noisy**" } else { "" };
            format!("{:.2} [{:.2}, {:.2}]{flag}", p.wall.median, p.wall.low, p.wall.high)
        }),
    ),
    Column::csv(("wall_ms_low", |p| format!("{:.4}", p.wall.low))),
    Column::csv(("wall_ms_high", |p| format!("{:.4}", p.wall.high))),
    Column::csv(("frames", |p| p.wall_samples.len().to_string())),
    Column::csv(("capped", |p| p.capped.to_string())),
    Column::csv(("wall_spread", |p| format!("{:.4}", p.wall.spread()))),
    Column::csv(("noisy", |p| p.wall.noisy().to_string())),
    Column::csv(("wall_ms_min", |p| format!("{:.4}", p.wall.min))),
    Column::csv(("wall_ms_max", |p| format!("{:.4}", p.wall.max))),
    Column::csv(("floor_wall_ms", |p| format!("{:.4}", p.floor_wall_ms))),
    Column::csv(("floor_multiple_paired", |p| format!("{:.4}", p.multiple.median))),
    Column::csv(("floor_multiple_low", |p| format!("{:.4}", p.multiple.low))),
    Column::csv(("floor_multiple_high", |p| format!("{:.4}", p.multiple.high))),
    Column::csv(("floor_gpu_ms", |p| opt(p.floor_gpu_ms.map(|g| format!("{g:.4}"))))),
    Column::both(
        ("floor_multiple", |p| format!("{:.3}", p.floor_multiple())),
        ("x floor", |p| format!("{:.2}", p.floor_multiple())),
    ),
    Column::both(("rmse", |p| format!("{:.6}", p.rmse)), ("RMSE", |p| format!("{:.5}", p.rmse))),
    Column::both(("psnr", |p| format!("{:.3}", p.psnr)), ("PSNR dB", |p| format!("{:.1}", p.psnr))),
    Column::both(
        ("highlight_error", |p| format!("{:.6}", p.highlight_error)),
        ("highlight", |p| format!("{:+.3}", p.highlight_error)),
    ),
    Column::csv(("coverage_mismatch", |p| format!("{:.6}", p.coverage_mismatch))),
    Column::both(
        ("pareto", |p| p.pareto.to_string()),
        ("front", |p| if p.pareto { "*".into() } else { String::new() }),
    ),
];

pub fn csv(report: &BenchReport) -> String {
    table::csv_with(POINT_COLUMNS, &report.points, &machine_columns(&report.machine))
}

/// What every row of a results file carries of the run: vkshade's version and commit, the
/// device and driver, the host, vkshade's CPU threads, and when (UTC). A baseline from
/// another device or driver is refused by these.
pub fn machine_columns(machine: &vkshade::tools::bench::Machine) -> Vec<(&'static str, String)> {
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_default();
    vec![
        ("version", env!("CARGO_PKG_VERSION").to_string()),
        ("commit", option_env!("VKSHADE_GIT_COMMIT").unwrap_or_default().to_string()),
        ("device", machine.device.clone()),
        ("driver", machine.driver.clone()),
        ("host", host.trim().to_string()),
        ("threads", vkshade::threads::cpu_threads().to_string()),
        ("date", utc_now()),
    ]
}

/// The Markdown reports' line of what ran, beside the device's: `- Run: version 0.1.0,
/// commit ..., host ..., threads 2, date ...`.
pub fn run_line(machine: &vkshade::tools::bench::Machine) -> String {
    let run: Vec<String> = machine_columns(machine)
        .into_iter()
        .filter(|(k, _)| !matches!(*k, "device" | "driver"))
        .map(|(k, v)| format!("{k} {v}"))
        .collect();
    format!("- Run: {}", run.join(", "))
}

/// Now, as `2026-12-24T06:30:00Z`.
pub fn utc_now() -> String {
    let seconds = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (days, time) = ((seconds / 86400) as i64, seconds % 86400);
    // Days to a civil date (Howard Hinnant's algorithm, proleptic Gregorian).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    let (h, m, sec) = (time / 3600, time / 60 % 60, time % 60);
    format!("{year:04}-{month:02}-{day:02}T{h:02}:{m:02}:{sec:02}Z")
}

/// One performance target and where the measurements leave it.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    pub name: String,
    /// None: the sweep did not measure what the target needs.
    pub met: Option<bool>,
    pub detail: String,
}

/// The targets on lavapipe at 1024x1024, from the points measured. The sphere scene is
/// the one whose name contains "sphere" (the default is named so; a file by its stem).
pub fn targets(report: &BenchReport) -> Vec<Target> {
    let at = |p: &&Point| {
        p.scene.contains("sphere") && (p.width, p.height) == (1024, 1024) && p.samples == 1
    };
    let mut out = Vec::new();
    for (models, limit, name) in [
        (
            &[ShadingModel::Flat, ShadingModel::Gouraud][..],
            1.2,
            "flat and Gouraud, sphere of up to 64 segments, within 1.2x the floor",
        ),
        (
            &[ShadingModel::Phong][..],
            3.0,
            "Phong, sphere of up to 64 segments, within 3x the floor",
        ),
    ] {
        let points: Vec<&Point> = report
            .points
            .iter()
            .filter(at)
            .filter(|p| models.contains(&p.model) && p.tessellation.is_some_and(|t| t <= 64))
            .collect();
        let worst = points.iter().max_by(|a, b| a.floor_multiple().total_cmp(&b.floor_multiple()));
        out.push(match worst {
            None => Target {
                name: name.into(),
                met: None,
                detail: "needs the sphere scene at 1024x1024, 1 sample, <= 64 segments".into(),
            },
            Some(w) => Target {
                name: name.into(),
                met: Some(w.floor_multiple() <= limit),
                detail: format!(
                    "worst {:.2}x ({:?}/{:?}, {} segments: {:.2} ms against a floor of {:.2} ms)",
                    w.floor_multiple(),
                    w.model,
                    w.specular,
                    opt(w.tessellation),
                    w.wall.median,
                    w.floor_wall_ms
                ),
            },
        });
    }
    let big: Vec<&Point> =
        report.points.iter().filter(at).filter(|p| p.triangles >= 1_000_000).collect();
    let name = "a 1M-triangle mesh: flat no slower than Phong";
    let pairs: Vec<(&Point, &Point)> = big
        .iter()
        .filter(|p| p.model == ShadingModel::Flat)
        .filter_map(|f| {
            big.iter()
                .find(|p| {
                    p.model == ShadingModel::Phong
                        && p.specular == f.specular
                        && p.tessellation == f.tessellation
                })
                .map(|p| (*f, *p))
        })
        .collect();
    out.push(if pairs.is_empty() {
        Target {
            name: name.into(),
            met: None,
            detail: "needs the sphere at 1024 segments, 1024x1024".into(),
        }
    } else {
        let met = pairs.iter().all(|(f, p)| f.time_ms() <= p.time_ms());
        let detail = pairs
            .iter()
            .map(|(f, p)| {
                format!(
                    "{:?}: flat {:.2} ms, Phong {:.2} ms ({} triangles)",
                    f.specular,
                    f.time_ms(),
                    p.time_ms(),
                    f.triangles
                )
            })
            .collect::<Vec<_>>()
            .join("; ");
        Target { name: name.into(), met: Some(met), detail }
    });
    out
}

pub fn markdown(report: &BenchReport) -> String {
    let m = &report.machine;
    let mut out = String::new();
    let _ = writeln!(out, "# vkshade bench\n");
    let _ = writeln!(out, "- Device: {} ({}), {}", m.device, m.driver, m.api);
    let _ = writeln!(out, "- CPU: {} ({} cores)", m.cpu, m.cores);
    let _ = writeln!(out, "{}", run_line(&report.machine));
    let target = match report.format {
        ColorFormat::Unorm8 => "8-bit UNORM (as for PNG output)",
        ColorFormat::Float32 => "32-bit float (as for EXR output)",
    };
    let _ = writeln!(out, "- Colour target: {target}; at least {} frames per point after {} warm-up frames, more until the median's 95% interval is within {:.0}% of it or --max-seconds runs out (`samples.csv` has every frame); times are medians [95% interval]; **noisy**: the interval still wider (do not trust that median)", report.frames, report.warmup, 100.0 * vkshade::tools::bench::SETTLED);
    let _ = writeln!(out, "- x floor: wall time (render + readback) over the floor's wall time at the same size, format and samples");
    let _ = writeln!(out, "- Error: RMSE against the exact, anti-aliased truth (`vkshade reference`); highlight: peak luminance error (negative: lost)\n");
    let _ = writeln!(out, "## Floor: clear, two screen-covering triangles, readback\n");
    let _ = writeln!(out, "| size | samples | wall ms | GPU ms |\n|---|---|---|---|");
    for f in &report.floors {
        let _ = writeln!(
            out,
            "| {}x{} | {} | {:.2} ({:.2}-{:.2}) | {} |",
            f.width,
            f.height,
            f.samples,
            f.wall.median,
            f.wall.min,
            f.wall.max,
            f.gpu.map_or("-".into(), |g| format!("{:.2}", g.median))
        );
    }
    let _ = writeln!(out, "\n## Targets\n");
    for t in targets(report) {
        let status = match t.met {
            Some(true) => "met",
            Some(false) => "missed",
            None => "not measured",
        };
        let _ = writeln!(out, "- **{}**: {status}: {}", t.name, t.detail);
    }
    for (scene, width, height) in super::draw::groups(report) {
        let mut points: Vec<&Point> = report
            .points
            .iter()
            .filter(|p| p.scene == scene && (p.width, p.height) == (width, height))
            .collect();
        points.sort_by(|a, b| a.time_ms().total_cmp(&b.time_ms()));
        let _ = writeln!(out, "\n## {scene} at {width}x{height}\n");
        out.push_str(&table::markdown(POINT_COLUMNS, points.iter().copied()));
    }
    out
}

/// Every timed frame's wall time: a row a frame, the point named by the columns `bench.csv`
/// names it by.
fn samples_csv(report: &BenchReport) -> String {
    let mut rows = Vec::new();
    for p in &report.points {
        for (frame, ms) in p.wall_samples.iter().enumerate() {
            rows.push((p, frame, *ms));
        }
    }
    type Row<'a> = (&'a vkshade::tools::bench::Point, usize, f64);
    let columns: [super::table::Column<Row>; 11] = [
        Column::csv(("scene", |r| r.0.scene.clone())),
        Column::csv(("model", |r| r.0.model.name().to_string())),
        Column::csv(("specular", |r| r.0.specular.name().to_string())),
        Column::csv(("tessellation", |r| opt(r.0.tessellation))),
        Column::csv(("samples", |r| r.0.samples.to_string())),
        Column::csv(("width", |r| r.0.width.to_string())),
        Column::csv(("height", |r| r.0.height.to_string())),
        Column::csv(("frame", |r| r.1.to_string())),
        Column::csv(("wall_ms", |r| format!("{:.4}", r.2))),
        Column::csv(("filter", |r| r.0.filter.map_or(String::new(), |f| f.name().to_string()))),
        Column::csv(("mip_levels", |r| opt(r.0.mip_levels))),
    ];
    super::table::csv_with(&columns, &rows, &machine_columns(&report.machine))
}

/// Writes bench.csv, samples.csv, bench.md and bench.png into `dir`; the plot's failure (no font) is
/// returned after the other two are written.
pub fn write_all(report: &BenchReport, dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let csv_path = dir.join("bench.csv");
    std::fs::write(&csv_path, csv(report)).map_err(|e| Error::io(&csv_path, e))?;
    let samples_path = dir.join("samples.csv");
    std::fs::write(&samples_path, samples_csv(report)).map_err(|e| Error::io(&samples_path, e))?;
    let md_path = dir.join("bench.md");
    std::fs::write(&md_path, markdown(report)).map_err(|e| Error::io(&md_path, e))?;
    super::plot::plot(report, &dir.join("bench.png"))
}
