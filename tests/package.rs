//! The library is what an engine compiles, and it can be published: its normal dependency
//! tree stays small and holds none of the command line's crates, its package leaves out the
//! figures and the test suite, and `cargo package --workspace` makes every crate of the
//! workspace (the library, vkshade-cli, vkshade-glslang-link), each built from its package
//! alone.

use std::collections::BTreeSet;
use std::process::Command;

/// The most crates the library's normal dependency tree may hold, itself included.
const MAX_LIBRARY_CRATES: usize = 75;
/// The command line's crates, which an engine depending on vkshade must not compile.
const COMMAND_LINE_CRATES: [&str; 6] =
    ["clap", "clap_complete", "clap_mangen", "plotters", "indicatif", "anyhow"];

fn cargo() -> Command {
    let mut command = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    command.current_dir(crate::common::root());
    command
}

/// The distinct crates (name and version) of a `cargo tree --prefix none` listing.
fn crates_of(tree: &str) -> BTreeSet<(String, String)> {
    tree.lines()
        .filter_map(|line| {
            let mut words = line.split_whitespace();
            Some((words.next()?.to_string(), words.next()?.to_string()))
        })
        .collect()
}

/// Cargo unpacks the packages it verifies against (the library, for vkshade-cli) into its home
/// under a folder named for the temporary registry, and reuses an unpacked copy of the same
/// version without looking at it again; and it takes the build of a registry package of the
/// same version in the target folder as fresh without looking at its sources: the last run's
/// library would be built, or reused, instead of today's. Those copies (in the folders of
/// local registries, whose names start with `-`) and the builds made from them (those whose
/// dependency files name such a folder) are removed first.
fn forget_unpacked_packages(target: &std::path::Path) {
    let debug = target.join("debug");
    let from_registry = |file: &std::path::Path| {
        std::fs::read_to_string(file).is_ok_and(|text| text.contains("/registry/src/-"))
    };
    // deps/NAME-HASH.d for the libraries, build/NAME-HASH/ for the build scripts: the unit's
    // fingerprint is .fingerprint/NAME-HASH (dashes for a library's underscores).
    let mut stale: Vec<String> = Vec::new();
    for entry in std::fs::read_dir(debug.join("deps")).into_iter().flatten().flatten() {
        let name = entry.file_name().to_string_lossy().to_string();
        if let Some(unit) = name.strip_suffix(".d").filter(|n| n.starts_with("vkshade")) {
            if from_registry(&entry.path()) {
                stale.push(unit.replace('_', "-"));
            }
        }
    }
    for entry in std::fs::read_dir(debug.join("build")).into_iter().flatten().flatten() {
        let unit = entry.file_name().to_string_lossy().to_string();
        // A run's `output` names its sources (rerun-if-changed), a build script's own
        // build its `.d` file.
        let files = std::fs::read_dir(entry.path()).into_iter().flatten().flatten();
        let named = files.map(|f| f.path()).filter(|f| {
            f.file_name().is_some_and(|n| n == "output") || f.extension().is_some_and(|e| e == "d")
        });
        if unit.starts_with("vkshade") && named.into_iter().any(|f| from_registry(&f)) {
            std::fs::remove_dir_all(entry.path()).unwrap();
            stale.push(unit);
        }
    }
    for unit in stale {
        let fingerprint = debug.join(".fingerprint").join(unit);
        if fingerprint.is_dir() {
            std::fs::remove_dir_all(&fingerprint).unwrap();
        }
    }
    let home = std::env::var_os("CARGO_HOME")
        .map(std::path::PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| std::path::Path::new(&h).join(".cargo")));
    let Some(sources) = home.map(|h| h.join("registry/src")) else { return };
    let Ok(registries) = std::fs::read_dir(&sources) else { return };
    let version = env!("CARGO_PKG_VERSION");
    for registry in registries.flatten() {
        if !registry.file_name().to_string_lossy().starts_with('-') {
            continue;
        }
        for name in ["vkshade", "vkshade-glslang-link", "vkshade-cli"] {
            let unpacked = registry.path().join(format!("{name}-{version}"));
            if unpacked.is_dir() {
                std::fs::remove_dir_all(&unpacked).unwrap();
            }
        }
    }
}

#[test]
fn the_library_compiles_a_lean_tree_without_the_command_lines_crates() {
    let out = cargo()
        .args(["tree", "-p", "vkshade", "-e", "normal", "--prefix", "none", "--offline"])
        .output()
        .unwrap();
    assert!(out.status.success(), "cargo tree: {}", String::from_utf8_lossy(&out.stderr));
    let crates = crates_of(&String::from_utf8_lossy(&out.stdout));
    let names: BTreeSet<&str> = crates.iter().map(|(name, _)| name.as_str()).collect();
    assert!(names.contains("vkshade") && names.contains("ash"), "the listing was read: {names:?}");
    for name in COMMAND_LINE_CRATES {
        assert!(!names.contains(name), "the library depends on {name}");
    }
    assert!(
        crates.len() <= MAX_LIBRARY_CRATES,
        "the library's normal tree holds {} crates (at most {MAX_LIBRARY_CRATES}): {crates:?}",
        crates.len()
    );
    // The vkshade-cli's tree has them: the check above reads a real listing.
    let cli = cargo()
        .args(["tree", "-p", "vkshade-cli", "-e", "normal", "--prefix", "none", "--offline"])
        .output()
        .unwrap();
    let cli_crates = crates_of(&String::from_utf8_lossy(&cli.stdout));
    assert!(cli_crates.iter().any(|(name, _)| name == "clap"), "vkshade-cli names clap");
}

#[test]
fn the_workspace_packages_and_each_package_builds_alone() {
    // The library's files: the sources, shaders and scenes, not the figures or the tests.
    let listed = cargo()
        .args(["package", "-p", "vkshade", "--list", "--offline", "--allow-dirty"])
        .output()
        .unwrap();
    assert!(listed.status.success(), "{}", String::from_utf8_lossy(&listed.stderr));
    let files = String::from_utf8_lossy(&listed.stdout).to_string();
    for needed in ["LICENSE-MIT", "LICENSE-APACHE", "build.rs", "shaders/phong.frag", "src/lib.rs"]
    {
        assert!(files.lines().any(|f| f == needed), "the package lacks {needed}:\n{files}");
    }
    // The shipped scenes' texture maps are the package's (assets/); no other image is.
    let unwanted: Vec<&str> = files
        .lines()
        .filter(|f| {
            (f.ends_with(".png") && !f.starts_with("assets/"))
                || f.starts_with("tests/")
                || f.starts_with("cli/")
        })
        .collect();
    assert!(unwanted.is_empty(), "the library's package holds {unwanted:?}");

    // Every crate, verified: unpacked and built from its package, the path dependencies
    // replaced by the packages just made. The workspace's target folder is reused.
    let target = std::env::current_exe().unwrap().ancestors().nth(3).unwrap().to_path_buf();
    forget_unpacked_packages(&target);
    let packaged = cargo()
        .args(["package", "--workspace", "--offline", "--allow-dirty", "--quiet"])
        .env("CARGO_TARGET_DIR", &target)
        .output()
        .unwrap();
    assert!(
        packaged.status.success(),
        "cargo package --workspace failed:\n{}",
        String::from_utf8_lossy(&packaged.stderr)
    );
    // One version for the workspace: vkshade-cli's is everyone's.
    let version = env!("CARGO_PKG_VERSION");
    for name in ["vkshade", "vkshade-cli", "vkshade-glslang-link"] {
        let crate_file = target.join("package").join(format!("{name}-{version}.crate"));
        assert!(crate_file.is_file(), "{} was not written", crate_file.display());
    }
}
