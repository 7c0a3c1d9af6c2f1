//! The Rust side of `shaders/include/interface.glsl` and `shadows.glsl`, named once: every
//! descriptor set and binding number, every specialization constant's id, the push-constant
//! stages, and the size of a light as the shaders read it. The unit tests of
//! `gpu::spirv_check` read the compiled SPIR-V and fail when the GLSL disagrees with any of
//! these, or with the offsets and sizes of the `#[repr(C)]` structs in `gpu::types`.

use ash::vk;

use super::types::GpuLight;
use crate::vulkan::descriptor::BindingDesc;

/// Set 0: the scene's buffers. (The layouts list the sets in this order; `spirv_check`
/// checks the shaders' `set =` against these.)
#[cfg_attr(not(test), allow(dead_code, reason = "the layouts' order; checked by spirv_check"))]
pub const SCENE_SET: u32 = 0;
/// Set 1 of the shadowed permutations: the shadow maps.
#[cfg_attr(not(test), allow(dead_code, reason = "the layouts' order; checked by spirv_check"))]
pub const SHADOW_SET: u32 = 1;

/// The frame uniform (`Frame frame`): camera, ambient sum, light counts.
pub const BINDING_FRAME: u32 = 0;
/// Every direct light, as a storage buffer (`Lights lights`).
pub const BINDING_LIGHTS: u32 = 1;
/// Every object's matrices (`Objects objects`).
pub const BINDING_OBJECTS: u32 = 2;
/// The lights again, as a uniform block (`LightBlock light_block`), for specialized pipelines
/// whose lights fit in one. A dynamic uniform buffer: each draw binds it at its own list of
/// lights (`gpu::light_lists`), the scene's full list at offset 0.
pub const BINDING_LIGHT_BLOCK: u32 = 3;
/// Set 1: the shadow maps, through a comparison sampler (`shadow_maps`).
pub const BINDING_SHADOW_MAPS: u32 = 0;
/// Set 1: each shadow layer's view (`ShadowViews shadow_views`).
pub const BINDING_SHADOW_VIEWS: u32 = 1;

/// The textured permutations' set of texture maps: k_a's, k_d's, k_s's, alpha's, the
/// cut-out's and the normal maps at bindings 0 to 5 (`map_ambient`, `map_diffuse`,
/// `map_specular`, `map_shininess`, `map_dissolve`, `map_normal`), read by the fragment stage (and alpha's by the vertex
/// stage of Gouraud and flat); the set after the scene's and the shadow maps' where a pipeline
/// has them (`TEXTURE_SET`, a define build.rs gives).
pub fn map_bindings() -> [BindingDesc; crate::model::texture::MAP_SLOTS] {
    let binding = |binding| BindingDesc {
        binding,
        kind: vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
        stages: SHADER_STAGES,
    };
    [binding(0), binding(1), binding(2), binding(3), binding(4), binding(5)]
}

/// The most slots (a vec4 each, one flat input each) of the TERMS_BY_VERTEX permutations
/// (shaders/include/terms.glsl, `variant::TERM_TIERS`), from location `TERM_LOCATION` to
/// location 30 (one of 32 left for the built-in outputs, which the validation layer counts).
pub const TERM_SLOTS: u32 = 28;
/// The first location of the terms' slots.
pub const TERM_LOCATION: u32 = 3;

/// The stages that read the push constants (`Draw draw`) and the sets.
pub const SHADER_STAGES: vk::ShaderStageFlags = vk::ShaderStageFlags::from_raw(
    vk::ShaderStageFlags::VERTEX.as_raw() | vk::ShaderStageFlags::FRAGMENT.as_raw(),
);

/// Bytes of one light in both light bindings (std430 and std140 agree for this struct).
pub const LIGHT_BYTES: u64 = std::mem::size_of::<GpuLight>() as u64;

/// Set 0's bindings.
pub fn scene_bindings() -> [BindingDesc; 4] {
    let binding = |binding, kind| BindingDesc { binding, kind, stages: SHADER_STAGES };
    [
        binding(BINDING_FRAME, vk::DescriptorType::UNIFORM_BUFFER),
        binding(BINDING_LIGHTS, vk::DescriptorType::STORAGE_BUFFER),
        binding(BINDING_OBJECTS, vk::DescriptorType::STORAGE_BUFFER),
        binding(BINDING_LIGHT_BLOCK, vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC),
    ]
}

/// Set 1's bindings (read by whichever stage lights).
pub fn shadow_bindings() -> [BindingDesc; 2] {
    let binding = |binding, kind| BindingDesc { binding, kind, stages: SHADER_STAGES };
    [
        binding(BINDING_SHADOW_MAPS, vk::DescriptorType::COMBINED_IMAGE_SAMPLER),
        binding(BINDING_SHADOW_VIEWS, vk::DescriptorType::STORAGE_BUFFER),
    ]
}

/// The specialization constants, by id (`layout(constant_id = N)`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpecConstant {
    /// 0: Phong `(v.r)^alpha`, 1: Blinn `(n.h)^beta`.
    SpecularModel = 0,
    TwoSided = 1,
    /// False: the uber pipeline.
    Specialized = 2,
    DirectionalCount = 3,
    PointCount = 4,
    SpotCount = 5,
    HasAttenuation = 6,
    SpecularKinds = 7,
    HasEmission = 8,
    LightsInBlock = 9,
    LightBlockCount = 10,
    /// `features::PlainVectors::lights`.
    PlainLights = 11,
    /// `features::PlainVectors::eye`.
    PlainEye = 12,
    /// `features::PlainVectors::normals`.
    PlainNormals = 13,
    /// Which texture maps some material has (`SceneFeatures::texture_maps`).
    TextureMaps = 14,
}

impl SpecConstant {
    /// Every constant, in id order.
    pub const ALL: [SpecConstant; 15] = [
        SpecConstant::SpecularModel,
        SpecConstant::TwoSided,
        SpecConstant::Specialized,
        SpecConstant::DirectionalCount,
        SpecConstant::PointCount,
        SpecConstant::SpotCount,
        SpecConstant::HasAttenuation,
        SpecConstant::SpecularKinds,
        SpecConstant::HasEmission,
        SpecConstant::LightsInBlock,
        SpecConstant::LightBlockCount,
        SpecConstant::PlainLights,
        SpecConstant::PlainEye,
        SpecConstant::PlainNormals,
        SpecConstant::TextureMaps,
    ];

    /// Its name in the GLSL.
    #[cfg(test)]
    pub fn glsl_name(self) -> &'static str {
        match self {
            SpecConstant::SpecularModel => "SPECULAR_MODEL",
            SpecConstant::TwoSided => "TWO_SIDED",
            SpecConstant::Specialized => "SPECIALIZED",
            SpecConstant::DirectionalCount => "DIRECTIONAL_COUNT",
            SpecConstant::PointCount => "POINT_COUNT",
            SpecConstant::SpotCount => "SPOT_COUNT",
            SpecConstant::HasAttenuation => "HAS_ATTENUATION",
            SpecConstant::SpecularKinds => "SPECULAR_KINDS",
            SpecConstant::HasEmission => "HAS_EMISSION",
            SpecConstant::LightsInBlock => "LIGHTS_IN_BLOCK",
            SpecConstant::LightBlockCount => "LIGHT_BLOCK_COUNT",
            SpecConstant::PlainLights => "PLAIN_LIGHTS",
            SpecConstant::PlainEye => "PLAIN_EYE",
            SpecConstant::PlainNormals => "PLAIN_NORMALS",
            SpecConstant::TextureMaps => "TEXTURE_MAPS",
        }
    }
}

/// The values of every specialization constant, indexed by `SpecConstant`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SpecValues([u32; SpecConstant::ALL.len()]);

impl SpecValues {
    pub fn new() -> Self {
        SpecValues([0; SpecConstant::ALL.len()])
    }

    pub fn set(&mut self, constant: SpecConstant, value: u32) {
        self.0[constant as usize] = value;
    }

    #[cfg(test)]
    pub fn get(&self, constant: SpecConstant) -> u32 {
        self.0[constant as usize]
    }

    /// Constant 0, 1, 2... in order, as the pipeline takes them.
    pub fn as_slice(&self) -> &[u32] {
        &self.0
    }
}

impl Default for SpecValues {
    fn default() -> Self {
        Self::new()
    }
}
