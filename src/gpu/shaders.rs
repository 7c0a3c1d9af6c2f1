//! The SPIR-V that build.rs compiled from the shading-variant table, embedded, and the lookup
//! of a variant's programs in a permutation.

use super::variant::{Permutation, Program, Stage, VariantDesc};
use crate::error::{Error, Result};

include!(concat!(env!("OUT_DIR"), "/programs.rs"));

/// The SPIR-V of a program.
pub fn spirv(program: &Program) -> Result<&'static [u8]> {
    let name = program.output_name();
    PROGRAMS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, code)| *code)
        .ok_or_else(|| Error::internal(format!("no compiled program {name}")))
}

/// The SPIR-V of a program that is not a variant's (the shadow pass, the floor).
pub fn fixed(source: &'static str, stage: Stage) -> Result<&'static [u8]> {
    spirv(&Program { source, stage, defines: Vec::new() })
}

/// The vertex and fragment programs of a variant in a permutation.
pub fn variant_programs(
    variant: &VariantDesc,
    permutation: Permutation,
) -> Result<(&'static [u8], &'static [u8])> {
    Ok((
        spirv(&variant.program(Stage::Vertex, permutation))?,
        spirv(&variant.program(Stage::Fragment, permutation))?,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::variant::{all_programs, VARIANTS};

    #[test]
    fn every_permutation_of_every_variant_was_compiled() {
        for variant in VARIANTS {
            for permutation in variant.permutations() {
                assert!(
                    variant_programs(&variant, permutation).is_ok(),
                    "{variant:?} {permutation:?}"
                );
            }
        }
        assert_eq!(PROGRAMS.len(), all_programs().len());
        assert_eq!(PROGRAMS.len(), 33);
    }

    #[test]
    fn shadows_go_to_the_stage_that_lights() {
        let shadows = Permutation { shadows: true, ..Permutation::default() };
        let phong = &VARIANTS[2];
        assert_eq!(phong.program(Stage::Fragment, shadows).output_name(), "phong_shadows.frag.spv");
        assert_eq!(phong.program(Stage::Vertex, shadows).output_name(), "phong.vert.spv");
        let flat = &VARIANTS[0];
        let per_fragment = Permutation { flat_per_fragment: true, ..shadows };
        assert_eq!(flat.program(Stage::Vertex, shadows).output_name(), "flat_shadows.vert.spv");
        assert_eq!(
            flat.program(Stage::Fragment, per_fragment).output_name(),
            "flat_fragment_shadows.frag.spv"
        );
        assert_eq!(
            flat.program(Stage::Vertex, per_fragment).output_name(),
            "flat_fragment.vert.spv"
        );
    }
}
