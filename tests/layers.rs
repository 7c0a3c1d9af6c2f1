//! The layers of `src/` (ARCHITECTURE.md): every module may import only from the layers below
//! it. This reads every `crate::`, `super::` and `vkshade::` path in every source file (comments
//! left out) and fails on an import that runs the wrong way: upwards, between `cpu` and
//! `gpu`, from `vulkan` into anything but `error`, or from `model`/`cpu` into ash; and no
//! layer into the command line's crates (`cli/`, vkshade-cli, may import anything).

use std::path::{Path, PathBuf};

/// The layer a file of `src/` belongs to.
fn layer_of(file: &Path) -> &'static str {
    let relative = file.strip_prefix(src()).unwrap_or(file);
    let first = relative.components().next().and_then(|c| c.as_os_str().to_str()).unwrap_or("");
    match first {
        "lib.rs" => "lib",
        "error.rs" | "files.rs" | "threads.rs" => "error",
        "tools" => "tools",
        "gpu" => "gpu",
        "cpu" => "cpu",
        "model" => "model",
        "vulkan" => "vulkan",
        _ => "unknown",
    }
}

/// The layers each layer may import from (itself always).
fn allowed(layer: &str) -> &'static [&'static str] {
    match layer {
        "lib" => &["tools", "gpu", "cpu", "model", "vulkan", "error"],
        "main" => &["tools", "gpu", "cpu", "model", "vulkan", "error"],
        "tools" => &["gpu", "cpu", "model", "vulkan", "error"],
        "gpu" => &["vulkan", "model", "error"],
        "cpu" => &["model", "error"],
        "model" => &["error"],
        "vulkan" => &["error"],
        _ => &[],
    }
}

/// External crates a layer must not name. No layer of the library names the command line's
/// crates: an engine that depends on vkshade compiles none of them (`tests/package.rs`
/// counts its dependency tree).
fn forbidden_crates(layer: &str) -> &'static [&'static str] {
    const COMMAND_LINE: [&str; 5] =
        ["clap::", "plotters::", "indicatif::", "anyhow::", "vkshade_cli::"];
    const NO_DEVICE: [&str; 7] = [
        "ash::",
        "gpu_allocator::",
        "clap::",
        "plotters::",
        "indicatif::",
        "anyhow::",
        "vkshade_cli::",
    ];
    match layer {
        "model" | "cpu" => &NO_DEVICE,
        _ => &COMMAND_LINE,
    }
}

fn src() -> PathBuf {
    crate::common::root().join("src")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The text without `//` comments (doc comments included) and string literals' contents.
fn code_of(text: &str) -> String {
    let mut code = String::new();
    for line in text.lines() {
        let mut in_string = false;
        let mut previous = ' ';
        let mut kept = String::new();
        let chars: Vec<char> = line.chars().collect();
        let mut i = 0;
        while i < chars.len() {
            let c = chars[i];
            if !in_string && c == '/' && chars.get(i + 1) == Some(&'/') {
                break;
            }
            if c == '"' && previous != '\\' {
                in_string = !in_string;
            }
            if !in_string {
                kept.push(c);
            }
            previous = c;
            i += 1;
        }
        code.push_str(&kept);
        code.push('\n');
    }
    code
}

/// The top-level modules a piece of code names after `prefix` (`crate::`, `vkshade::`),
/// grouped imports (`crate::{a::X, b}`) included.
fn named_after(code: &str, prefix: &str) -> Vec<String> {
    let mut names = Vec::new();
    let mut rest = code;
    while let Some(at) = rest.find(prefix) {
        let before = rest[..at].chars().last();
        rest = &rest[at + prefix.len()..];
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
            continue;
        }
        if let Some(group) = rest.strip_prefix('{') {
            let mut depth = 1;
            let mut start = true;
            let mut word = String::new();
            for c in group.chars() {
                match c {
                    '{' => depth += 1,
                    '}' => {
                        depth -= 1;
                        if depth == 0 {
                            break;
                        }
                    }
                    ',' if depth == 1 => start = true,
                    c if start && (c.is_alphanumeric() || c == '_') => word.push(c),
                    _ if start && !word.is_empty() => {
                        names.push(std::mem::take(&mut word));
                        start = false;
                    }
                    _ => {}
                }
            }
            if !word.is_empty() {
                names.push(word);
            }
        } else {
            let word: String =
                rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            names.push(word);
        }
    }
    names
}

/// The layer a top-level module name is in.
fn layer_named(module: &str) -> Option<&'static str> {
    Some(match module {
        "tools" => "tools",
        "gpu" => "gpu",
        "cpu" => "cpu",
        "model" => "model",
        "vulkan" => "vulkan",
        "error" | "files" | "threads" => "error",
        // Items the crate root re-exports: their layer, as lib.rs defines them.
        "Error" | "ErrorKind" | "Result" | "Setting" => "error",
        "Renderer" | "RendererDesc" | "FrameStats" | "GpuScene" => "gpu",
        "Camera" | "ColorFormat" | "CullMode" | "FlatEvaluation" | "Geometry" | "Interpolation"
        | "Light" | "LightKind" | "Material" | "NormalMode" | "Object" | "Pixels"
        | "RenderSettings" | "RenderedImage" | "Scene" | "Shading" | "ShadingModel" | "Shape"
        | "SpecularModel" | "Transform" => "model",
        _ => return None,
    })
}

/// Every import of one file that runs the wrong way, as a line of text.
fn violations(file_name: &str, layer: &str, text: &str) -> Vec<String> {
    let code = code_of(text);
    let mut wrong = Vec::new();
    let prefixes: &[&str] = if layer == "main" { &["vkshade::", "crate::"] } else { &["crate::"] };
    for prefix in prefixes {
        for name in named_after(&code, prefix) {
            match layer_named(&name) {
                Some(target) if target == layer || allowed(layer).contains(&target) => {}
                Some(target) => {
                    wrong.push(format!("{file_name} ({layer}) imports {prefix}{name} ({target})"))
                }
                None => {
                    wrong.push(format!("{file_name} ({layer}) names {prefix}{name}, of no layer"))
                }
            }
        }
    }
    // `super::` at the top of a layer's folder would reach the crate root.
    if file_name.ends_with("/mod.rs")
        && file_name.matches('/').count() == 1
        && code.contains("super::")
    {
        wrong.push(format!("{file_name} ({layer}) reaches the crate root through super::"));
    }
    for krate in forbidden_crates(layer) {
        // The crate's name as a path's first segment: not the end of another name
        // (`FastHash::` does not name ash).
        let named = code.match_indices(krate).any(|(at, _)| {
            !code[..at].chars().next_back().is_some_and(|c| c.is_alphanumeric() || c == '_')
        });
        if named {
            wrong.push(format!("{file_name} ({layer}) uses {krate}"));
        }
    }
    wrong
}

#[test]
fn every_import_runs_down_the_layers() {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    assert!(files.len() > 40, "src/ has its files");
    let mut wrong = Vec::new();
    for file in &files {
        let layer = layer_of(file);
        let name = file.strip_prefix(src()).unwrap().display().to_string();
        assert_ne!(
            layer, "unknown",
            "{name} is in no layer: add it to ARCHITECTURE.md and this test"
        );
        wrong.extend(violations(&name, layer, &std::fs::read_to_string(file).unwrap()));
    }
    assert!(wrong.is_empty(), "imports that run the wrong way:\n{}", wrong.join("\n"));
}

#[test]
fn a_wrong_import_is_caught() {
    // The checker itself, against imports that break the rule in each way it names.
    let cases = [
        ("cpu/metrics.rs", "cpu", "use crate::gpu::renderer::Renderer;"),
        ("model/scene/mod.rs", "model", "use crate::{error::Result, gpu::shadow_views};"),
        ("vulkan/pipeline.rs", "vulkan", "    let f = crate::model::ShadingModel::Flat;"),
        ("vulkan/shader.rs", "vulkan", "use crate::Scene;"),
        ("gpu/frame.rs", "gpu", "use crate::tools::bench::run;"),
        ("gpu/frame.rs", "gpu", "use crate::cpu::lighting::shade;"),
        ("model/camera.rs", "model", "fn f(_: ash::vk::Format) {}"),
        ("tools/pick.rs", "tools", "use vkshade_cli::gallery::Sabotage;"),
        ("gpu/explain.rs", "gpu", "fn f() -> anyhow::Result<()> { Ok(()) }"),
    ];
    for (file, layer, line) in cases {
        assert!(!violations(file, layer, line).is_empty(), "{file}: `{line}` was not caught");
    }
    // And what the rule allows is not flagged, nor what a comment or a string says.
    let fine = [
        (
            "gpu/frame.rs",
            "gpu",
            "use crate::vulkan::command::Recorder;\nuse crate::model::{Scene, ShadingModel};",
        ),
        ("cpu/metrics.rs", "cpu", "// crate::gpu is not imported here\nlet s = \"crate::gpu\";"),
        ("main.rs", "main", "use vkshade::tools::pick;"),
    ];
    for (file, layer, text) in fine {
        assert!(
            violations(file, layer, text).is_empty(),
            "{file}: {:?}",
            violations(file, layer, text)
        );
    }
}
