//! Every repository path a comment names exists: a comment that points a reader at
//! `gpu/frame.rs` or `shaders/include/lighting.glsl` after the file moved sends them nowhere.
//! This reads the comments of every tracked source file (Rust, GLSL, shell, Python, the
//! manifests), takes each word that looks like a path into the repository, and looks for it
//! where such a comment means it: from the top, from the file's own folder, under `src/`,
//! `cli/src/` or `shaders/`; a bare file name (`frame.rs`) must be some file's name.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// File endings of the files a comment points at by a bare name.
const CODE: [&str; 7] = ["rs", "glsl", "vert", "frag", "sh", "py", "toml"];
/// First folders of a path that is the repository's (a comment's `out/{name}.png` is not).
const FOLDERS: [&str; 26] = [
    "src",
    "cli",
    "tests",
    "docs",
    "shaders",
    "assets",
    "scripts",
    "examples",
    "benches",
    "fuzz",
    "glslang-link",
    ".ci",
    "gpu",
    "cpu",
    "model",
    "vulkan",
    "tools",
    "include",
    "common",
    "bench",
    "gallery",
    "figures",
    "scene",
    "mesh",
    "parse",
    "reference",
];

fn tracked(root: &Path) -> Vec<PathBuf> {
    let out = std::process::Command::new("git")
        .args(["ls-files", "-co", "--exclude-standard"])
        .current_dir(root)
        .output()
        .unwrap();
    assert!(out.status.success(), "git ls-files failed");
    String::from_utf8_lossy(&out.stdout).lines().map(PathBuf::from).collect()
}

/// The comments of a file's text: what follows `//` (Rust, GLSL) or `#` (shell, Python, TOML),
/// outside string literals and not the `//` of a URL.
fn comments(text: &str, hash: bool) -> Vec<String> {
    let mut found = Vec::new();
    for line in text.lines() {
        let chars: Vec<char> = line.chars().collect();
        let mut in_string = false;
        for i in 0..chars.len() {
            let c = chars[i];
            if c == '"' && (i == 0 || chars[i - 1] != '\\') {
                in_string = !in_string;
            }
            if in_string {
                continue;
            }
            let slash = !hash && c == '/' && chars.get(i + 1) == Some(&'/');
            let url = i > 0 && chars[i - 1] == ':';
            let pound = hash && c == '#' && (i == 0 || chars[i - 1].is_whitespace());
            if (slash && !url) || pound {
                found.push(chars[i..].iter().collect());
                break;
            }
        }
    }
    found
}

/// The words of a comment that name a repository path or a source file.
fn paths_named(comment: &str) -> Vec<String> {
    let mut named = Vec::new();
    let is_path_char = |c: char| c.is_alphanumeric() || matches!(c, '_' | '-' | '.' | '/');
    for word in comment.split(|c: char| !is_path_char(c)) {
        let word = word.trim_matches(|c| c == '.' || c == '/');
        let Some((_, ending)) = word.rsplit_once('.') else { continue };
        if word.contains("..") || word.starts_with("target/") || word.contains("tests/output") {
            continue;
        }
        let first = word.split('/').next().unwrap_or("");
        let repository_path = word.contains('/') && FOLDERS.contains(&first);
        // `SCENE.toml`, `NAME.glsl`: a placeholder, not a file.
        let stem = word.rsplit('/').next().unwrap_or(word).split('.').next().unwrap_or("");
        let placeholder =
            !stem.is_empty() && stem.chars().all(|c| c.is_ascii_uppercase() || c == '_');
        let source_file = !word.contains('/') && CODE.contains(&ending) && !placeholder;
        if repository_path || source_file {
            named.push(word.to_string());
        }
    }
    named
}

/// Whether a path named in `file` exists where a reader would look for it.
fn exists(root: &Path, file: &Path, named: &str, names: &HashSet<String>) -> bool {
    if !named.contains('/') {
        return names.contains(named);
    }
    let here = file.parent().unwrap_or(Path::new(""));
    [Path::new(""), here, Path::new("src"), Path::new("cli/src"), Path::new("shaders")]
        .iter()
        .any(|base| root.join(base).join(named).exists())
}

/// Every path named in a comment of the tracked files that does not exist, as `file: path`.
fn missing(root: &Path) -> Vec<String> {
    let files = tracked(root);
    let names: HashSet<String> = files
        .iter()
        .filter_map(|f| f.file_name().and_then(|n| n.to_str()).map(str::to_string))
        .collect();
    let mut wrong = Vec::new();
    for file in &files {
        let ending = file.extension().and_then(|e| e.to_str()).unwrap_or("");
        let hash = match ending {
            "rs" | "glsl" | "vert" | "frag" => false,
            "sh" | "py" | "toml" => true,
            _ => continue,
        };
        let Ok(text) = std::fs::read_to_string(root.join(file)) else { continue };
        for comment in comments(&text, hash) {
            for named in paths_named(&comment) {
                if !exists(root, file, &named, &names) {
                    wrong.push(format!("{}: {named}", file.display()));
                }
            }
        }
    }
    wrong
}

#[test]
fn every_path_a_comment_names_exists() {
    let wrong = missing(crate::common::root());
    assert!(wrong.is_empty(), "comments name paths that do not exist:\n{}", wrong.join("\n"));
}

#[test]
fn a_stale_path_in_a_comment_is_caught() {
    let names: HashSet<String> = ["frame.rs".to_string()].into();
    let root = crate::common::root();
    let file = Path::new("src/gpu/renderer.rs");
    let named = |text: &str| {
        comments(text, false)
            .iter()
            .flat_map(|c| paths_named(c))
            .filter(|n| !exists(root, file, n, &names))
            .collect::<Vec<_>>()
    };
    // A moved file, a file that never was, and a folder that is gone are caught...
    assert_eq!(named("// see `src/frame.rs`"), ["src/frame.rs"]);
    assert_eq!(named("/// as uploaded.rs does"), ["uploaded.rs"]);
    assert_eq!(named("//! in shaders/lighting.glsl"), ["shaders/lighting.glsl"]);
    // ...what exists is not, nor a user's file, a URL or a string.
    assert!(named("// gpu/frame.rs and frame.rs, include/lighting.glsl").is_empty());
    assert!(named("// writes out/{name}.png and OUT.exr; https://example.org/a.rs").is_empty());
    assert!(named("// vkshade render SCENE.toml").is_empty());
    assert!(named("let s = \"// src/none.rs\";").is_empty());
}
