//! Compiles every GLSL shader under `shaders/` to SPIR-V in `OUT_DIR` with shaderc (glslang).
//!
//! Each entry of `PROGRAMS` is one output file; the screen-space variants are compile-time
//! permutations of the same source (`SCREEN_SPACE` 0 or 1), because they change the
//! shaders' interfaces, which a specialization constant cannot; so are the shadowed variants
//! of the stages that light (`SHADOWS` 0 or 1), which add a descriptor set. `#include "x.glsl"` resolves
//! against the including file's folder, then `shaders/include/`. A compile error fails the
//! build with glslang's `file:line: message`. How shaderc is linked is in .cargo/config.toml.

use std::path::{Path, PathBuf};

struct Program {
    source: &'static str,
    output: &'static str,
    kind: shaderc::ShaderKind,
    defines: &'static [(&'static str, &'static str)],
}

const PERSPECTIVE: &[(&str, &str)] = &[("SCREEN_SPACE", "0")];
const SCREEN: &[(&str, &str)] = &[("SCREEN_SPACE", "1")];
// The shadow permutations of the stages that light (shaders/include/shadows.glsl).
const SHADOWS: &[(&str, &str)] = &[("SHADOWS", "1")];
const PERSPECTIVE_SHADOWS: &[(&str, &str)] = &[("SCREEN_SPACE", "0"), ("SHADOWS", "1")];
const SCREEN_SHADOWS: &[(&str, &str)] = &[("SCREEN_SPACE", "1"), ("SHADOWS", "1")];
// Flat shading evaluated per fragment (see shaders/flat.vert).
const PER_FRAGMENT: &[(&str, &str)] = &[("FLAT_PER_FRAGMENT", "1")];
const PER_FRAGMENT_SHADOWS: &[(&str, &str)] = &[("FLAT_PER_FRAGMENT", "1"), ("SHADOWS", "1")];

const PROGRAMS: &[Program] = &[
    Program {
        source: "flat.vert",
        output: "flat.vert.spv",
        kind: shaderc::ShaderKind::Vertex,
        defines: &[],
    },
    Program {
        source: "flat.frag",
        output: "flat.frag.spv",
        kind: shaderc::ShaderKind::Fragment,
        defines: &[],
    },
    Program {
        source: "gouraud.vert",
        output: "gouraud.vert.spv",
        kind: shaderc::ShaderKind::Vertex,
        defines: PERSPECTIVE,
    },
    Program {
        source: "gouraud.frag",
        output: "gouraud.frag.spv",
        kind: shaderc::ShaderKind::Fragment,
        defines: PERSPECTIVE,
    },
    Program {
        source: "gouraud.vert",
        output: "gouraud_screen.vert.spv",
        kind: shaderc::ShaderKind::Vertex,
        defines: SCREEN,
    },
    Program {
        source: "gouraud.frag",
        output: "gouraud_screen.frag.spv",
        kind: shaderc::ShaderKind::Fragment,
        defines: SCREEN,
    },
    Program {
        source: "phong.vert",
        output: "phong.vert.spv",
        kind: shaderc::ShaderKind::Vertex,
        defines: PERSPECTIVE,
    },
    Program {
        source: "phong.frag",
        output: "phong.frag.spv",
        kind: shaderc::ShaderKind::Fragment,
        defines: PERSPECTIVE,
    },
    Program {
        source: "phong.vert",
        output: "phong_screen.vert.spv",
        kind: shaderc::ShaderKind::Vertex,
        defines: SCREEN,
    },
    Program {
        source: "phong.frag",
        output: "phong_screen.frag.spv",
        kind: shaderc::ShaderKind::Fragment,
        defines: SCREEN,
    },
    Program {
        source: "flat.vert",
        output: "flat_shadows.vert.spv",
        kind: shaderc::ShaderKind::Vertex,
        defines: SHADOWS,
    },
    Program {
        source: "flat.vert",
        output: "flat_fragment.vert.spv",
        kind: shaderc::ShaderKind::Vertex,
        defines: PER_FRAGMENT,
    },
    Program {
        source: "flat.frag",
        output: "flat_fragment.frag.spv",
        kind: shaderc::ShaderKind::Fragment,
        defines: PER_FRAGMENT,
    },
    Program {
        source: "flat.frag",
        output: "flat_fragment_shadows.frag.spv",
        kind: shaderc::ShaderKind::Fragment,
        defines: PER_FRAGMENT_SHADOWS,
    },
    Program {
        source: "gouraud.vert",
        output: "gouraud_shadows.vert.spv",
        kind: shaderc::ShaderKind::Vertex,
        defines: PERSPECTIVE_SHADOWS,
    },
    Program {
        source: "gouraud.vert",
        output: "gouraud_screen_shadows.vert.spv",
        kind: shaderc::ShaderKind::Vertex,
        defines: SCREEN_SHADOWS,
    },
    Program {
        source: "phong.frag",
        output: "phong_shadows.frag.spv",
        kind: shaderc::ShaderKind::Fragment,
        defines: PERSPECTIVE_SHADOWS,
    },
    Program {
        source: "phong.frag",
        output: "phong_screen_shadows.frag.spv",
        kind: shaderc::ShaderKind::Fragment,
        defines: SCREEN_SHADOWS,
    },
    Program {
        source: "shadow.vert",
        output: "shadow.vert.spv",
        kind: shaderc::ShaderKind::Vertex,
        defines: &[],
    },
    Program {
        source: "floor.vert",
        output: "floor.vert.spv",
        kind: shaderc::ShaderKind::Vertex,
        defines: &[],
    },
    Program {
        source: "floor.frag",
        output: "floor.frag.spv",
        kind: shaderc::ShaderKind::Fragment,
        defines: &[],
    },
];

fn main() {
    if let Err(message) = run() {
        // One message per failing shader, each `file:line: error: ...` as glslang prints it.
        eprintln!("{message}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let manifest =
        std::env::var("CARGO_MANIFEST_DIR").map_err(|e| format!("CARGO_MANIFEST_DIR: {e}"))?;
    let out_dir = PathBuf::from(std::env::var("OUT_DIR").map_err(|e| format!("OUT_DIR: {e}"))?);
    let shader_dir = Path::new(&manifest).join("shaders");
    let include_dir = shader_dir.join("include");

    watch(&shader_dir)?;

    let compiler = shaderc::Compiler::new().map_err(|e| format!("cannot start shaderc: {e}"))?;
    let mut failures = Vec::new();
    for program in PROGRAMS {
        let path = shader_dir.join(program.source);
        let text =
            std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut options = shaderc::CompileOptions::new()
            .map_err(|e| format!("cannot create shaderc options: {e}"))?;
        // SPIR-V 1.5 (Vulkan 1.2 environment): nothing here needs 1.6 (with which glslang
        // would declare compute work-group sizes with LocalSizeId, needing maintenance4).
        options.set_target_env(shaderc::TargetEnv::Vulkan, shaderc::EnvVersion::Vulkan1_2 as u32);
        options.set_optimization_level(shaderc::OptimizationLevel::Performance);
        options.set_generate_debug_info();
        for (name, value) in program.defines {
            options.add_macro_definition(name, Some(value));
        }
        let include_dir = include_dir.clone();
        options.set_include_callback(move |requested, _kind, requester, _depth| {
            let here = Path::new(requester).parent().map(Path::to_path_buf).unwrap_or_default();
            let candidates = [here.join(requested), include_dir.join(requested)];
            for candidate in candidates {
                if let Ok(content) = std::fs::read_to_string(&candidate) {
                    return Ok(shaderc::ResolvedInclude {
                        resolved_name: candidate.display().to_string(),
                        content,
                    });
                }
            }
            Err(format!("cannot find include \"{requested}\" (looked beside {requester} and in shaders/include)"))
        });
        let name = path.display().to_string();
        match compiler.compile_into_spirv(&text, program.kind, &name, "main", Some(&options)) {
            Ok(artifact) => {
                if artifact.get_num_warnings() > 0 {
                    println!(
                        "cargo:warning={}",
                        artifact.get_warning_messages().replace('\n', " ")
                    );
                }
                let output = out_dir.join(program.output);
                std::fs::write(&output, artifact.as_binary_u8())
                    .map_err(|e| format!("{}: {e}", output.display()))?;
            }
            Err(error) => {
                failures.push(format!("shader {} ({}): {error}", program.output, program.source))
            }
        }
    }
    if failures.is_empty() {
        Ok(())
    } else {
        Err(failures.join("\n"))
    }
}

/// `rerun-if-changed` for the folder (new files) and every file in it, includes too.
fn watch(dir: &Path) -> Result<(), String> {
    println!("cargo:rerun-if-changed={}", dir.display());
    let entries = std::fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    for entry in entries {
        let path = entry.map_err(|e| format!("{}: {e}", dir.display()))?.path();
        if path.is_dir() {
            watch(&path)?;
        } else {
            println!("cargo:rerun-if-changed={}", path.display());
        }
    }
    Ok(())
}
