//! The command line as the batch and render-farm tests run it: the binary without the
//! validation layer (`vkshade`, `run`), a scratch folder per test, stdout's JSON lines, the
//! temporary files left in a folder, and a job list of good and bad jobs (`job_list`).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn vkshade() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_vkshade"));
    command.env_remove("VKSHADE_VALIDATION");
    command
}

pub fn run(args: &[&str]) -> Output {
    vkshade().args(args).output().unwrap()
}

pub fn assets() -> PathBuf {
    crate::common::root().join("assets")
}

pub fn scratch(name: &str) -> PathBuf {
    let dir = crate::common::output_dir(&format!("batch-{name}"));
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            std::fs::remove_dir_all(&path).unwrap();
        } else {
            std::fs::remove_file(&path).unwrap();
        }
    }
    dir
}

pub fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

pub fn json_lines(output: &Output) -> Vec<serde_json::Value> {
    String::from_utf8_lossy(&output.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect()
}

pub fn partials(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            found.extend(partials(&path));
        } else if path.to_string_lossy().contains("partial") {
            found.push(path);
        }
    }
    found
}

pub fn pixels(path: &Path) -> Vec<u8> {
    image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgba8().into_raw()
}

/// Seven good jobs over three scenes and three bad ones (a missing scene, an unknown key, a
/// line that is not JSON).
pub fn job_list(dir: &Path) -> (PathBuf, Vec<PathBuf>) {
    let a = assets();
    let good = [
        ("sphere_phong.toml", "phong", 64, 48),
        ("sphere_phong.toml", "gouraud", 64, 48),
        ("sphere_phong.toml", "flat", 80, 60),
        ("shapes.toml", "phong", 64, 48),
        ("shapes.toml", "flat", 64, 48),
        ("goblet.toml", "phong", 48, 48),
        ("roof_smooth.toml", "gouraud", 48, 32),
    ];
    let mut lines = Vec::new();
    let mut outputs = Vec::new();
    for (i, (scene, shading, w, h)) in good.iter().enumerate() {
        let out = format!("out/{i}-{shading}.png");
        lines.push(format!(
            r#"{{"scene": "{}", "output": "{out}", "shading": "{shading}", "width": {w}, "height": {h}}}"#,
            a.join(scene).display()
        ));
        outputs.push(dir.join(out));
        if i == 2 {
            lines.push(r#"{"scene": "missing.toml", "output": "out/missing.png"}"#.into());
            lines.push(String::new());
        }
        if i == 4 {
            lines.push(format!(
                r#"{{"scene": "{}", "output": "out/bad.png", "widht": 64}}"#,
                a.join(scene).display()
            ));
            lines.push("this is not JSON".into());
        }
    }
    let path = dir.join("jobs.jsonl");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    (path, outputs)
}
