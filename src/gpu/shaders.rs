//! The SPIR-V that build.rs compiled from the shading-variant table, embedded, and the lookup
//! of a variant's programs in a permutation by typed index (`ProgramIndex`), never by name.

use super::variant::{Permutation, Stage, VARIANTS};
use crate::error::{Error, Result};
use crate::model::ShadingModel;

/// A program's place in `PROGRAMS`; only the generated table below makes one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ProgramIndex(usize);

include!(concat!(env!("OUT_DIR"), "/programs.rs"));

/// The SPIR-V of a program.
pub fn spirv(program: ProgramIndex) -> Result<&'static [u8]> {
    PROGRAMS
        .get(program.0)
        .map(|(_, code)| *code)
        .ok_or_else(|| Error::internal(format!("no compiled program {}", program.0)))
}

/// The vertex and fragment programs of a shading model's variant in a permutation; an error
/// for a permutation the variant table does not list.
pub fn variant_programs(
    model: ShadingModel,
    permutation: Permutation,
) -> Result<(&'static [u8], &'static [u8])> {
    let permutation = VARIANTS[model as usize].own(permutation);
    let index = |stage| {
        variant_program(model as usize, stage, permutation).ok_or_else(|| {
            Error::internal(format!("no {stage:?} program of {model:?} in {permutation:?}"))
        })
    };
    Ok((spirv(index(Stage::Vertex)?)?, spirv(index(Stage::Fragment)?)?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::variant::{self, all_programs, Program};

    /// Every permutation of every variant finds the program of its own name, each fixed
    /// program too, and a permutation the table does not list finds none.
    #[test]
    fn every_program_is_found_by_its_index_and_no_other() {
        for model in ShadingModel::ALL {
            let variant = &VARIANTS[model as usize];
            for permutation in variant.permutations() {
                assert!(variant_programs(model, permutation).is_ok(), "{model:?} {permutation:?}");
                for stage in [Stage::Vertex, Stage::Fragment] {
                    let index = variant_program(model as usize, stage, permutation).unwrap();
                    let name = variant.program(stage, permutation).output_name();
                    assert_eq!(PROGRAMS[index.0].0, name, "{model:?} {stage:?} {permutation:?}");
                }
            }
        }
        for (index, source, stage) in [
            (SHADOW_PASS_VERTEX, variant::SHADOW_PASS_VERTEX, Stage::Vertex),
            (SHADOW_CUTOUT_VERTEX, variant::SHADOW_CUTOUT_VERTEX, Stage::Vertex),
            (SHADOW_CUTOUT_FRAGMENT, variant::SHADOW_CUTOUT_FRAGMENT, Stage::Fragment),
            (FLOOR_VERTEX, variant::FLOOR_VERTEX, Stage::Vertex),
            (FLOOR_FRAGMENT, variant::FLOOR_FRAGMENT, Stage::Fragment),
        ] {
            let name = Program { source, stage, defines: Vec::new() }.output_name();
            assert_eq!(PROGRAMS[index.0].0, name);
        }
        // A choice the variant does not have is no choice: Gouraud has no terms permutation,
        // flat no screen-space one. Terms in a tier that is none, or beside shadows: none.
        let plain = |model| variant_programs(model, Permutation::default()).unwrap();
        let terms = Permutation { term_slots: 8, ..Permutation::default() };
        assert_eq!(
            variant_programs(ShadingModel::Gouraud, terms).unwrap(),
            plain(ShadingModel::Gouraud)
        );
        let screen = Permutation { screen_space: true, ..Permutation::default() };
        assert_eq!(
            variant_programs(ShadingModel::Flat, screen).unwrap(),
            plain(ShadingModel::Flat)
        );
        assert_ne!(
            variant_programs(ShadingModel::Phong, screen).unwrap(),
            plain(ShadingModel::Phong)
        );
        let odd = Permutation { term_slots: 12, ..Permutation::default() };
        assert!(variant_programs(ShadingModel::Phong, odd).is_err());
        let shadowed = Permutation { shadows: true, ..terms };
        assert!(variant_programs(ShadingModel::Phong, shadowed).is_err());
        // Vertex colours: their own programs, never beside the terms from the vertex stage
        // (a key asking for both gets the colours' program without terms).
        let colors = Permutation { vertex_colors: true, ..Permutation::default() };
        for model in ShadingModel::ALL {
            assert_ne!(variant_programs(model, colors).unwrap(), plain(model), "{model:?}");
        }
        assert_eq!(
            variant_programs(ShadingModel::Phong, Permutation { vertex_colors: true, ..terms })
                .unwrap(),
            variant_programs(ShadingModel::Phong, colors).unwrap()
        );
        let gouraud = &VARIANTS[1];
        assert_eq!(gouraud.program(Stage::Vertex, colors).output_name(), "gouraud_colors.vert.spv");
        assert_eq!(gouraud.program(Stage::Fragment, colors).output_name(), "gouraud.frag.spv");
        assert_eq!(PROGRAMS.len(), all_programs().len());
        // 86, and Phong's textured terms: 2 tiers, each with and without screen space.
        assert_eq!(PROGRAMS.len(), 94);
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
