//! The shading variants as one table: for each of flat, Gouraud and Phong, its shader sources,
//! the vertex streams it reads, whether it needs vertex normals, which stage evaluates the
//! lighting equation (and so reads the shadow maps), and which compile-time permutations it
//! has. `build.rs` compiles exactly the programs this table lists (it includes this file), and
//! upload, pipeline creation and shader lookup read the same table.
//!
//! Plain `core` Rust only: `build.rs` includes this file with `#[path]`, outside the crate.

/// A shader stage.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stage {
    Vertex,
    Fragment,
}

/// The vertex streams a pipeline reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum VertexLayout {
    /// Binding 0: positions (the shadow pass).
    Positions,
    /// Binding 0: positions, binding 1: normals (Gouraud and Phong).
    PositionsNormals,
    /// Binding 0: positions, binding 1: the other two corners of the triangle the vertex
    /// starts, at locations 1 and 2 (flat, `gpu::provoking`).
    FlatCorners,
}

/// One shading variant's row of the table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VariantDesc {
    /// As in the scene file: `flat`, `gouraud`, `phong`.
    pub name: &'static str,
    pub vertex_source: &'static str,
    pub fragment_source: &'static str,
    /// The vertex streams it reads, and so what an upload for it builds
    /// (`needs_normals`, `needs_flat_buffers`).
    pub vertex_layout: VertexLayout,
    /// The stage that evaluates the equation, and so reads the shadow maps.
    pub lighting_stage: Stage,
    /// Has the screen-space interpolation permutation (`SCREEN_SPACE` 0 or 1); without it, the
    /// variant interpolates nothing that the choice would change.
    pub interpolates: bool,
    /// Has the per-fragment evaluation permutation (`FLAT_PER_FRAGMENT`), which moves the
    /// lighting stage to the fragment shader.
    pub per_fragment_option: bool,
    /// Has the permutation whose vertex stage passes the equation's per-draw terms to the
    /// fragment stage as flat inputs (`TERMS_BY_VERTEX`, shaders/include/terms.glsl): the
    /// variant that lights per fragment. Not with shadows, whose lookups read the lights.
    pub terms_option: bool,
}

pub const FLAT: VariantDesc = VariantDesc {
    name: "flat",
    vertex_source: "flat.vert",
    fragment_source: "flat.frag",
    vertex_layout: VertexLayout::FlatCorners,
    lighting_stage: Stage::Vertex,
    interpolates: false,
    per_fragment_option: true,
    terms_option: false,
};

pub const GOURAUD: VariantDesc = VariantDesc {
    name: "gouraud",
    vertex_source: "gouraud.vert",
    fragment_source: "gouraud.frag",
    vertex_layout: VertexLayout::PositionsNormals,
    lighting_stage: Stage::Vertex,
    interpolates: true,
    per_fragment_option: false,
    terms_option: false,
};

pub const PHONG: VariantDesc = VariantDesc {
    name: "phong",
    vertex_source: "phong.vert",
    fragment_source: "phong.frag",
    vertex_layout: VertexLayout::PositionsNormals,
    lighting_stage: Stage::Fragment,
    interpolates: true,
    per_fragment_option: false,
    terms_option: true,
};

/// Every variant, in the order of `model::ShadingModel`.
#[cfg_attr(not(test), allow(dead_code, reason = "build.rs and the tests read it"))]
pub const VARIANTS: [VariantDesc; 3] = [FLAT, GOURAUD, PHONG];

/// One compile-time permutation of a variant.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Permutation {
    pub screen_space: bool,
    pub shadows: bool,
    pub flat_per_fragment: bool,
    /// The slots of the equation's terms passed from the vertex stage (`TERMS_BY_VERTEX`,
    /// one of `TERM_TIERS`); 0: none, the terms read from the uniforms.
    pub term_slots: u32,
    /// Reads a colour per vertex that multiplies k_a and k_d (`VERTEX_COLORS`: a third vertex
    /// stream, binding 2). Not with the terms from the vertex stage, whose ambient slot holds
    /// k_e + k_a I_a already summed.
    pub vertex_colors: bool,
    /// Reads a texture coordinate per vertex (binding 3) and samples the materials' texture
    /// maps (`TEXTURED`, set `TEXTURE_SET`): in the fragment stage, multiplying k_a, k_d and
    /// k_s there (Phong, flat per fragment), or weighing the sums of ambient, diffuse and
    /// specular light the vertex stage passes apart (Gouraud, flat). Not with the terms from
    /// the vertex stage.
    pub textured: bool,
}

/// The slot counts the terms' permutations declare (`TERM_SLOTS`): every slot declared costs
/// llvmpipe its set-up in every triangle, so a scene's pipeline takes the smallest that holds
/// its terms.
pub const TERM_TIERS: [u32; 3] = [8, 16, 28];

/// The tiers of the textured permutations, whose slots start 3 locations later (after the
/// texture coordinate and the tangent, shaders/include/terms.glsl): 28 would not fit.
pub const TEXTURED_TERM_TIERS: [u32; 2] = [8, 16];

/// `TERM_SLOTS`'s value for each tier of `TERM_TIERS`, as a define; a count of no tier has
/// none, so its program is never found (an error, not another tier's program).
fn tier_define(slots: u32) -> Option<&'static str> {
    const DEFINES: [&str; 3] = ["8", "16", "28"];
    TERM_TIERS.iter().position(|&tier| tier == slots).map(|i| DEFINES[i])
}

/// One SPIR-V program: a source compiled with some defines.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Program {
    pub source: &'static str,
    pub stage: Stage,
    pub defines: Vec<(&'static str, &'static str)>,
}

impl Program {
    /// The SPIR-V file's name: the source's stem, a suffix per define, the stage, `.spv`
    /// (`phong_screen_shadows.frag.spv`).
    #[cfg_attr(not(test), allow(dead_code, reason = "build.rs and the tests read it"))]
    pub fn output_name(&self) -> String {
        let (stem, extension) = self.source.split_once('.').unwrap_or((self.source, ""));
        let mut name = stem.to_string();
        for (define, value) in &self.defines {
            let suffix = match (*define, *value) {
                ("SCREEN_SPACE", "1") => "_screen",
                ("FLAT_PER_FRAGMENT", "1") => "_fragment",
                ("SHADOWS", "1") => "_shadows",
                ("TERM_SLOTS", slots) => {
                    name.push_str("_terms");
                    slots
                }
                ("VERTEX_COLORS", "1") => "_colors",
                ("TEXTURED", "1") => "_textured",
                // A fragment stage that does not read the shadow maps still counts their set.
                ("TEXTURE_SET", "2") => "_set2",
                _ => "",
            };
            name.push_str(suffix);
        }
        name.push('.');
        name.push_str(extension);
        name.push_str(".spv");
        name
    }
}

/// The programs that are not a shading variant's: the shadow pass's depth-only vertex shader,
/// the shadow pass of a draw with a cut-out (its texture coordinate, and a fragment stage that
/// drops what the cut-out removes), and the floor's (a clear and two screen-covering
/// triangles).
pub const SHADOW_PASS_VERTEX: &str = "shadow.vert";
pub const SHADOW_CUTOUT_VERTEX: &str = "shadow_cutout.vert";
pub const SHADOW_CUTOUT_FRAGMENT: &str = "shadow_cutout.frag";
pub const FLOOR_VERTEX: &str = "floor.vert";
pub const FLOOR_FRAGMENT: &str = "floor.frag";

impl VariantDesc {
    /// Reads vertex normals (an upload for this variant builds them).
    pub fn needs_normals(&self) -> bool {
        self.vertex_layout == VertexLayout::PositionsNormals
    }

    /// Reads flat shading's provoking-vertex buffers (an upload for this variant builds them).
    pub fn needs_flat_buffers(&self) -> bool {
        self.vertex_layout == VertexLayout::FlatCorners
    }

    /// Every permutation this variant has.
    #[cfg_attr(not(test), allow(dead_code, reason = "build.rs and the tests read it"))]
    pub fn permutations(&self) -> Vec<Permutation> {
        let mut all = Vec::new();
        for screen_space in [false, true] {
            for flat_per_fragment in [false, true] {
                for shadows in [false, true] {
                    for term_slots in [0, TERM_TIERS[0], TERM_TIERS[1], TERM_TIERS[2]] {
                        for (vertex_colors, textured) in
                            [(false, false), (true, false), (false, true), (true, true)]
                        {
                            if (screen_space && !self.interpolates)
                                || (flat_per_fragment && !self.per_fragment_option)
                                || (term_slots > 0
                                    && (!self.terms_option || shadows || vertex_colors))
                                || (textured
                                    && !TEXTURED_TERM_TIERS.contains(&term_slots)
                                    && term_slots > 0)
                            {
                                continue;
                            }
                            all.push(Permutation {
                                screen_space,
                                shadows,
                                flat_per_fragment,
                                term_slots,
                                vertex_colors,
                                textured,
                            });
                        }
                    }
                }
            }
        }
        all
    }

    /// A permutation with the choices this variant does not have cleared (flat has no
    /// screen-space one, only Phong term slots...): a pipeline key names every choice, and
    /// its program is the one of the choices the variant has.
    pub fn own(&self, permutation: Permutation) -> Permutation {
        Permutation {
            screen_space: permutation.screen_space && self.interpolates,
            shadows: permutation.shadows,
            flat_per_fragment: permutation.flat_per_fragment && self.per_fragment_option,
            term_slots: if self.terms_option && !permutation.vertex_colors {
                permutation.term_slots
            } else {
                0
            },
            vertex_colors: permutation.vertex_colors,
            textured: permutation.textured,
        }
    }

    /// The stage that lights in a permutation.
    pub fn lighting_stage_of(&self, permutation: Permutation) -> Stage {
        if permutation.flat_per_fragment && self.per_fragment_option {
            Stage::Fragment
        } else {
            self.lighting_stage
        }
    }

    /// The program of one stage in one permutation. Defines are given only where they mean
    /// something: `SCREEN_SPACE` for a variant that interpolates, `FLAT_PER_FRAGMENT`,
    /// `SHADOWS` and `TERMS_BY_VERTEX` when on (`SHADOWS` only to the stage that lights);
    /// `VERTEX_COLORS` to the vertex stage, which reads the stream, and to a fragment stage
    /// that lights (Phong, flat per fragment).
    pub fn program(&self, stage: Stage, permutation: Permutation) -> Program {
        let source = match stage {
            Stage::Vertex => self.vertex_source,
            Stage::Fragment => self.fragment_source,
        };
        let mut defines = Vec::new();
        if self.interpolates {
            defines.push(("SCREEN_SPACE", if permutation.screen_space { "1" } else { "0" }));
        }
        if self.per_fragment_option && permutation.flat_per_fragment {
            defines.push(("FLAT_PER_FRAGMENT", "1"));
        }
        if permutation.shadows && self.lighting_stage_of(permutation) == stage {
            defines.push(("SHADOWS", "1"));
        }
        if permutation.vertex_colors
            && (stage == Stage::Vertex || self.lighting_stage_of(permutation) == stage)
        {
            defines.push(("VERTEX_COLORS", "1"));
        }
        if permutation.textured {
            defines.push(("TEXTURED", "1"));
            // The fragment stage samples; a vertex stage that lights reads alpha's map.
            if stage == Stage::Fragment || self.lighting_stage_of(permutation) == stage {
                defines.push(("TEXTURE_SET", if permutation.shadows { "2" } else { "1" }));
            }
        }
        if self.terms_option && permutation.term_slots > 0 && !permutation.vertex_colors {
            defines.push(("TERMS_BY_VERTEX", "1"));
            if let Some(slots) = tier_define(permutation.term_slots) {
                defines.push(("TERM_SLOTS", slots));
            }
        }
        Program { source, stage, defines }
    }
}

/// Every program to compile, each once: every variant's stages in every permutation, then the
/// shadow pass and the floor.
#[cfg_attr(not(test), allow(dead_code, reason = "build.rs and the tests read it"))]
pub fn all_programs() -> Vec<Program> {
    let mut programs: Vec<Program> = Vec::new();
    for variant in VARIANTS {
        for permutation in variant.permutations() {
            for stage in [Stage::Vertex, Stage::Fragment] {
                let program = variant.program(stage, permutation);
                if !programs.contains(&program) {
                    programs.push(program);
                }
            }
        }
    }
    for (source, stage) in [
        (SHADOW_PASS_VERTEX, Stage::Vertex),
        (SHADOW_CUTOUT_VERTEX, Stage::Vertex),
        (SHADOW_CUTOUT_FRAGMENT, Stage::Fragment),
        (FLOOR_VERTEX, Stage::Vertex),
        (FLOOR_FRAGMENT, Stage::Fragment),
    ] {
        programs.push(Program { source, stage, defines: Vec::new() });
    }
    programs
}
