//! What makes one pipeline differ from another (`PipelineKey`), the two pipeline layouts
//! (without and with the shadow set), and the pipelines themselves: a shading variant's, the
//! shadow pass's and the floor's, described from the variant table and the feature key and
//! built by `vulkan::pipeline`. Drop order: `Layouts` drops the pipeline layouts, then the set
//! layouts; its owner drops every pipeline first.

use ash::vk;
use std::sync::Arc;

use super::conv;
use super::features::{PlainVectors, SceneFeatures};
use super::interface::{self, SpecConstant, SpecValues, LIGHT_BYTES, SHADER_STAGES};
use super::shaders;
use super::types::DrawPush;
use super::variant::{Permutation, VertexLayout};
use crate::error::Result;
use crate::model::{ColorFormat, CullMode, Interpolation, ShadingModel, SpecularModel};
use crate::vulkan::descriptor::DescriptorSetLayout;
use crate::vulkan::device::Device;
use crate::vulkan::pipeline::{DepthMode, GraphicsDesc, Pipeline, PipelineLayout};

/// The set layouts and the two pipeline layouts: set 0 (the scene) alone, and set 0 plus set
/// 1 (the shadow maps) for the shadowed permutations. Set 0 is the same layout in both, so a
/// scene's set suits either.
pub(crate) struct Layouts {
    pub plain: PipelineLayout,
    pub shadowed: PipelineLayout,
    /// With the texture maps' set after the others (the textured permutations).
    pub plain_textured: PipelineLayout,
    pub shadowed_textured: PipelineLayout,
    pub scene_set: DescriptorSetLayout,
    pub shadow_set: DescriptorSetLayout,
}

impl Layouts {
    pub fn new(device: &Arc<Device>) -> Result<Layouts> {
        let scene_set = DescriptorSetLayout::new(device, &interface::scene_bindings())?;
        let shadow_set = DescriptorSetLayout::new(device, &interface::shadow_bindings())?;
        let push = std::mem::size_of::<DrawPush>() as u32;
        let plain = PipelineLayout::new(device, &[&scene_set], SHADER_STAGES, push)?;
        let shadowed =
            PipelineLayout::new(device, &[&scene_set, &shadow_set], SHADER_STAGES, push)?;
        let map_set = DescriptorSetLayout::new(device, &interface::map_bindings())?;
        let plain_textured =
            PipelineLayout::new(device, &[&scene_set, &map_set], SHADER_STAGES, push)?;
        let shadowed_textured =
            PipelineLayout::new(device, &[&scene_set, &shadow_set, &map_set], SHADER_STAGES, push)?;
        Ok(Layouts { plain, shadowed, plain_textured, shadowed_textured, scene_set, shadow_set })
    }

    /// The layout of a pipeline with (`shadows`) or without the shadow set, and with
    /// (`textured`) or without the texture maps' set after it.
    pub fn get(&self, shadows: bool, textured: bool) -> &PipelineLayout {
        match (shadows, textured) {
            (true, false) => &self.shadowed,
            (false, false) => &self.plain,
            (true, true) => &self.shadowed_textured,
            (false, true) => &self.plain_textured,
        }
    }
}

/// Everything that makes one graphics pipeline differ from another.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PipelineKey {
    /// The shading variant.
    pub model: ShadingModel,
    /// Phong or Blinn specular.
    pub specular: SpecularModel,
    /// Perspective-correct or screen-space interpolation.
    pub interpolation: Interpolation,
    /// Which faces are culled.
    pub cull: CullMode,
    /// Back faces lit with the normal flipped.
    pub two_sided: bool,
    /// The colour target's format.
    pub format: ColorFormat,
    /// MSAA samples per pixel.
    pub samples: u32,
    /// The scene's features the pipeline is specialized to; None: the uber pipeline.
    pub features: Option<SceneFeatures>,
    /// The permutation that reads shadow maps (some light casts shadows; uber too).
    pub shadows: bool,
    /// Flat only: the equation evaluated per fragment with the triangle's flat centroid and
    /// normal, instead of once in its provoking vertex (`RenderOptions::flat_evaluation`).
    pub flat_per_fragment: bool,
    /// Depth tested (and a depth attachment); false where no two drawn triangles can cover
    /// the same sample (`RenderOptions::depth_test`).
    pub depth_test: bool,
    /// The vectors to the lights and the eye, and the interpolated normal, normalised without
    /// the guarded path.
    pub plain_vectors: PlainVectors,
    /// Phong only: the fragment stage reads the equation's per-draw terms as flat inputs from
    /// the vertex stage (`RenderOptions::term_source`), in this many slots (one of
    /// `variant::TERM_TIERS`); 0: from the uniforms.
    pub term_slots: u32,
    /// Reads a colour per vertex multiplying k_a and k_d (the upload's meshes have a colour
    /// stream: `GpuScene::vertex_colors`).
    pub vertex_colors: bool,
    /// Reads a texture coordinate per vertex and samples the draws' texture maps (the
    /// upload's meshes have a coordinate stream: `GpuScene::textured`).
    pub textured: bool,
}

impl PipelineKey {
    /// The shader permutation the key selects.
    pub fn permutation(&self) -> Permutation {
        Permutation {
            screen_space: self.interpolation == Interpolation::Screen,
            shadows: self.shadows,
            flat_per_fragment: self.flat_per_fragment,
            term_slots: self.term_slots,
            vertex_colors: self.vertex_colors,
            textured: self.textured,
        }
    }
}

/// The specialization constants of a pipeline. `features` None is the uber pipeline;
/// `max_block_bytes` is the device's maxUniformBufferRange.
pub(crate) fn spec_values(
    specular: SpecularModel,
    two_sided: bool,
    features: Option<SceneFeatures>,
    plain_vectors: PlainVectors,
    max_block_bytes: u32,
) -> SpecValues {
    let f = features.unwrap_or(SceneFeatures {
        attenuation: true,
        specular: true,
        specular_kinds: 0b111,
        emission: true,
        // Every map (the uber pipeline samples whatever a draw binds).
        texture_maps: 0b11_1111,
        ..SceneFeatures::default()
    });
    let mut values = SpecValues::new();
    values.set(SpecConstant::SpecularModel, conv::specular_constant(specular));
    values.set(SpecConstant::TwoSided, u32::from(two_sided));
    values.set(SpecConstant::Specialized, u32::from(features.is_some()));
    values.set(SpecConstant::DirectionalCount, f.directional);
    values.set(SpecConstant::PointCount, f.point);
    values.set(SpecConstant::SpotCount, f.spot);
    values.set(SpecConstant::HasAttenuation, u32::from(f.attenuation));
    values.set(SpecConstant::SpecularKinds, f.specular_kinds);
    values.set(SpecConstant::HasEmission, u32::from(f.emission));
    values.set(SpecConstant::LightBlockCount, 1);
    values.set(SpecConstant::TextureMaps, f.texture_maps);
    // Specialized only: the uber pipeline keeps every guard.
    values.set(SpecConstant::PlainLights, u32::from(features.is_some() && plain_vectors.lights));
    values.set(SpecConstant::PlainEye, u32::from(features.is_some() && plain_vectors.eye));
    values.set(SpecConstant::PlainNormals, u32::from(features.is_some() && plain_vectors.normals));
    let lights = f.directional + f.point + f.spot;
    if features.is_some() && lights > 0 && lights as u64 * LIGHT_BYTES <= max_block_bytes as u64 {
        values.set(SpecConstant::LightsInBlock, 1);
        values.set(SpecConstant::LightBlockCount, lights);
    }
    values
}

/// The Vulkan description of a vertex layout, with (`colors`) a colour stream at binding 2
/// after the layout's locations, and (`uvs`) the texture coordinates' stream, its tangents
/// read where `tangents` (Phong's vertex stage; the others declare none, and an attribute no
/// stage reads is a validation warning): bindings and attributes.
pub(crate) fn vertex_input(
    layout: VertexLayout,
    (colors, uvs, tangents): (bool, bool, bool),
) -> (Vec<vk::VertexInputBindingDescription>, Vec<vk::VertexInputAttributeDescription>) {
    let binding = |binding, stride| vk::VertexInputBindingDescription {
        binding,
        stride,
        input_rate: vk::VertexInputRate::VERTEX,
    };
    let attribute = |location, binding, format, offset| vk::VertexInputAttributeDescription {
        location,
        binding,
        format,
        offset,
    };
    let vec3 = vk::Format::R32G32B32_SFLOAT;
    let (mut bindings, mut attributes) = match layout {
        VertexLayout::Positions => (vec![binding(0, 12)], vec![attribute(0, 0, vec3, 0)]),
        VertexLayout::PositionsNormals => (
            vec![binding(0, 12), binding(1, 12)],
            vec![attribute(0, 0, vec3, 0), attribute(1, 1, vec3, 0)],
        ),
        VertexLayout::FlatCorners => (
            vec![binding(0, 12), binding(1, 24)],
            vec![attribute(0, 0, vec3, 0), attribute(1, 1, vec3, 0), attribute(2, 1, vec3, 12)],
        ),
    };
    if colors {
        bindings.push(binding(2, 12));
        attributes.push(attribute(attributes.len() as u32, 2, vec3, 0));
    }
    // Texture coordinates: the binding after the others (the streams are bound in order),
    // location 4 in every layout (the shaders' `in_uv`); Gouraud's and Phong's stream has each
    // vertex's tangent after it, location 5 (Phong's `in_tangent`; Gouraud reads none).
    if uvs {
        let next = bindings.len() as u32;
        match layout {
            VertexLayout::FlatCorners => bindings.push(binding(next, 8)),
            _ => {
                bindings.push(binding(next, crate::gpu::mesh_block::UV_STREAM_STRIDE as u32));
                if tangents {
                    attributes.push(attribute(5, next, vk::Format::R32G32B32A32_SFLOAT, 8));
                }
            }
        }
        attributes.push(attribute(4, next, vk::Format::R32G32_SFLOAT, 0));
    }
    (bindings, attributes)
}

/// A shading variant's pipeline.
pub(crate) fn graphics(
    device: &Arc<Device>,
    layouts: &Layouts,
    cache: vk::PipelineCache,
    key: &PipelineKey,
) -> Result<Pipeline> {
    let variant = super::variant_of(key.model);
    let (vert, frag) = shaders::variant_programs(key.model, key.permutation())?;
    let (bindings, attributes) = vertex_input(
        variant.vertex_layout,
        (key.vertex_colors, key.textured, key.model == ShadingModel::Phong),
    );
    let constants = spec_values(
        key.specular,
        key.two_sided,
        key.features,
        key.plain_vectors,
        device.info.limits.max_uniform_buffer_range,
    );
    let desc = GraphicsDesc {
        vert,
        frag: Some(frag),
        layout: layouts.get(key.shadows, key.textured).raw,
        bindings: &bindings,
        attributes: &attributes,
        cull: conv::cull_mode(key.cull),
        color_format: Some(conv::color_format(key.format)),
        samples: conv::sample_flags(key.samples),
        constants: Some(constants.as_slice()),
        depth: if key.depth_test { DepthMode::Reversed } else { DepthMode::None },
    };
    Pipeline::graphics(device, cache, &desc)
}

/// The physical floor: two screen-covering triangles of one colour, same colour target, no
/// depth (two triangles that do not overlap need none).
pub(crate) fn floor(
    device: &Arc<Device>,
    layouts: &Layouts,
    cache: vk::PipelineCache,
    format: ColorFormat,
    samples: u32,
) -> Result<Pipeline> {
    let desc = GraphicsDesc {
        vert: shaders::spirv(shaders::FLOOR_VERTEX)?,
        frag: Some(shaders::spirv(shaders::FLOOR_FRAGMENT)?),
        layout: layouts.plain.raw,
        bindings: &[],
        attributes: &[],
        cull: vk::CullModeFlags::NONE,
        color_format: Some(conv::color_format(format)),
        samples: conv::sample_flags(samples),
        constants: None,
        depth: DepthMode::None,
    };
    Pipeline::graphics(device, cache, &desc)
}

/// Slope-scaled depth bias of the shadow pass (in units of the depth slope per texel), with
/// the shaders' normal offset what keeps a lit surface from shadowing itself.
pub(crate) const SHADOW_SLOPE_BIAS: f32 = 2.0;
pub(crate) const SHADOW_CONSTANT_BIAS: f32 = 4.0;

/// The shadow pass: every object's depth from one light, into one layer of the shadow maps.
/// Both faces are drawn (a mirrored object's winding does not matter).
pub(crate) fn shadow_pass(
    device: &Arc<Device>,
    layouts: &Layouts,
    cache: vk::PipelineCache,
) -> Result<Pipeline> {
    let (bindings, attributes) = vertex_input(VertexLayout::Positions, (false, false, false));
    let vert = shaders::spirv(shaders::SHADOW_PASS_VERTEX)?;
    let desc = shadow_desc((vert, None), layouts.shadowed.raw, (&bindings, &attributes));
    Pipeline::graphics(device, cache, &desc)
}

/// A shadow pass's pipeline: depth only, biased, both faces, one sample.
fn shadow_desc<'a>(
    (vert, frag): (&'a [u8], Option<&'a [u8]>),
    layout: vk::PipelineLayout,
    (bindings, attributes): (
        &'a [vk::VertexInputBindingDescription],
        &'a [vk::VertexInputAttributeDescription],
    ),
) -> GraphicsDesc<'a> {
    GraphicsDesc {
        vert,
        frag,
        layout,
        bindings,
        attributes,
        cull: vk::CullModeFlags::NONE,
        color_format: None,
        samples: vk::SampleCountFlags::TYPE_1,
        constants: None,
        depth: DepthMode::Biased { constant: SHADOW_CONSTANT_BIAS, slope: SHADOW_SLOPE_BIAS },
    }
}

/// The shadow pass of the draws whose material has a cut-out: positions and the texture
/// coordinates (a stream of `uv_stride` bytes a vertex, the coordinate first: Gouraud's and
/// Phong's, or flat's), the texture maps' set after the shadow set, and a fragment stage that
/// drops what the cut-out removes.
pub(crate) fn shadow_cutout_pass(
    device: &Arc<Device>,
    layouts: &Layouts,
    cache: vk::PipelineCache,
    uv_stride: u32,
) -> Result<Pipeline> {
    let bindings = [
        vk::VertexInputBindingDescription {
            binding: 0,
            stride: 12,
            input_rate: vk::VertexInputRate::VERTEX,
        },
        vk::VertexInputBindingDescription {
            binding: 1,
            stride: uv_stride,
            input_rate: vk::VertexInputRate::VERTEX,
        },
    ];
    let attributes = [
        vk::VertexInputAttributeDescription {
            location: 0,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: 0,
        },
        vk::VertexInputAttributeDescription {
            location: 4,
            binding: 1,
            format: vk::Format::R32G32_SFLOAT,
            offset: 0,
        },
    ];
    let programs = (
        shaders::spirv(shaders::SHADOW_CUTOUT_VERTEX)?,
        Some(shaders::spirv(shaders::SHADOW_CUTOUT_FRAGMENT)?),
    );
    let layout = layouts.shadowed_textured.raw;
    let desc = shadow_desc(programs, layout, (&bindings, &attributes));
    Pipeline::graphics(device, cache, &desc)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lights_go_in_a_uniform_block_only_when_specialized_and_they_fit() {
        use SpecConstant::{LightBlockCount, LightsInBlock, Specialized, SpecularKinds};
        let f = SceneFeatures { directional: 2, point: 3, spot: 1, ..SceneFeatures::default() };
        let fits =
            spec_values(SpecularModel::Phong, false, Some(f), PlainVectors::default(), 65536);
        assert_eq!((fits.get(LightsInBlock), fits.get(LightBlockCount)), (1, 6));
        // 6 lights are 480 bytes.
        let too_many =
            spec_values(SpecularModel::Phong, false, Some(f), PlainVectors::default(), 479);
        assert_eq!((too_many.get(LightsInBlock), too_many.get(LightBlockCount)), (0, 1));
        let uber = spec_values(
            SpecularModel::Blinn,
            true,
            None,
            PlainVectors { lights: true, eye: true, normals: true },
            65536,
        );
        assert_eq!(
            (uber.get(Specialized), uber.get(LightsInBlock), uber.get(SpecularKinds)),
            (0, 0, 0b111)
        );
        assert_eq!(
            (
                uber.get(SpecConstant::PlainLights),
                uber.get(SpecConstant::PlainEye),
                uber.get(SpecConstant::PlainNormals)
            ),
            (0, 0, 0),
            "the uber pipeline keeps the guards"
        );
        let none = spec_values(
            SpecularModel::Phong,
            false,
            Some(SceneFeatures::default()),
            PlainVectors::default(),
            1,
        );
        assert_eq!((none.get(LightsInBlock), none.get(LightBlockCount)), (0, 1));
    }
}
