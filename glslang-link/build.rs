//! Links glslang and SPIRV-Tools into whatever depends on this crate.
//!
//! Debian 12's and Ubuntu's `libshaderc_combined.a` is not combined: it lacks glslang and
//! SPIRV-Tools, which the distributions ship as separate static archives. The `shaderc`
//! crate (with `prefer-static-linking`) links `libshaderc_combined.a` alone, so its symbols
//! into glslang stay undefined. Each archive is linked here as `+whole-archive`, so that the
//! order in which the linker meets them and shaderc no longer matters, then libstdc++.
//!
//! Because this is a dependency of vkshade's build script and not a configuration file, it
//! applies wherever vkshade is built: in its own repository and in any crate that depends on
//! it. Where the archives are not found (another distribution, or shaderc's
//! `build-from-source`, which builds them itself), it links nothing and says so.

use std::path::{Path, PathBuf};

/// In the order glslang's own CMake export lists them.
const ARCHIVES: [&str; 8] = [
    "glslang",
    "MachineIndependent",
    "GenericCodeGen",
    "OSDependent",
    "OGLCompiler",
    "SPIRV",
    "SPIRV-Tools-opt",
    "SPIRV-Tools",
];

fn main() {
    println!("cargo:rerun-if-env-changed=VKSHADE_GLSLANG_LIB_DIR");
    let Some(dir) = search_dir() else {
        println!(
            "cargo:warning=vkshade-glslang-link: glslang's static libraries were not found (set VKSHADE_GLSLANG_LIB_DIR, install glslang-dev and spirv-tools, or use shaderc's build-from-source feature)"
        );
        return;
    };
    println!("cargo:rustc-link-search=native={}", dir.display());
    for archive in ARCHIVES {
        println!("cargo:rustc-link-lib=static:+whole-archive={archive}");
    }
    println!("cargo:rustc-link-lib=dylib=stdc++");
}

/// `VKSHADE_GLSLANG_LIB_DIR`, else the Debian multiarch folder, else /usr/lib64 or /usr/lib:
/// the first that holds every archive.
fn search_dir() -> Option<PathBuf> {
    let arch = std::env::var("CARGO_CFG_TARGET_ARCH").unwrap_or_default();
    let debian_arch = if arch == "x86" { "i386".to_string() } else { arch };
    let mut candidates: Vec<PathBuf> = Vec::new();
    if let Some(dir) = std::env::var_os("VKSHADE_GLSLANG_LIB_DIR") {
        candidates.push(dir.into());
    }
    candidates.push(format!("/usr/lib/{debian_arch}-linux-gnu").into());
    candidates.push("/usr/lib64".into());
    candidates.push("/usr/lib".into());
    candidates.into_iter().find(|dir| has_all(dir))
}

fn has_all(dir: &Path) -> bool {
    ARCHIVES.iter().all(|name| dir.join(format!("lib{name}.a")).is_file())
}
