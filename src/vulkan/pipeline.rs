//! The pipeline layout shared by every variant, and the graphics and compute pipelines.
//! Each wrapper destroys its handle in `Drop`; the layout outlives the pipelines made from it
//! because the renderer drops its pipeline map first.

use ash::vk;
use std::sync::Arc;

use super::conv::{self, ColorFormat};
use super::descriptor::DescriptorSetLayout;
use super::device::Device;
use super::image::DEPTH_FORMAT;
use super::shader::{self, ShaderModule};
use crate::error::{Result, VkResultExt};
use crate::features::SceneFeatures;
use crate::gpu_types::DrawPush;
use crate::scene::{CullMode, Interpolation, ShadingModel, SpecularModel};

pub const PUSH_STAGES: vk::ShaderStageFlags = vk::ShaderStageFlags::from_raw(
    vk::ShaderStageFlags::VERTEX.as_raw() | vk::ShaderStageFlags::FRAGMENT.as_raw(),
);

/// The two pipeline layouts: set 0 (the scene) alone, and set 0 plus set 1 (the shadow maps)
/// for the shadowed permutations. Set 0 is the same layout in both, so a scene's set suits
/// either.
pub struct PipelineLayout {
    pub raw: vk::PipelineLayout,
    pub shadow_raw: vk::PipelineLayout,
    pub set_layout: DescriptorSetLayout,
    pub shadow_set_layout: DescriptorSetLayout,
    device: Arc<Device>,
}

fn create_layout(
    device: &Arc<Device>,
    set_layouts: &[vk::DescriptorSetLayout],
) -> Result<vk::PipelineLayout> {
    let ranges = [vk::PushConstantRange {
        stage_flags: PUSH_STAGES,
        offset: 0,
        size: std::mem::size_of::<DrawPush>() as u32,
    }];
    let info = vk::PipelineLayoutCreateInfo::default()
        .set_layouts(set_layouts)
        .push_constant_ranges(&ranges);
    // SAFETY: a valid create info on a live device.
    unsafe { device.raw.create_pipeline_layout(&info, None) }.vk("vkCreatePipelineLayout")
}

impl PipelineLayout {
    pub fn new(device: &Arc<Device>) -> Result<PipelineLayout> {
        let set_layout = DescriptorSetLayout::new(device)?;
        let shadow_set_layout = DescriptorSetLayout::shadows(device)?;
        let raw = create_layout(device, &[set_layout.raw])?;
        let shadow_raw = match create_layout(device, &[set_layout.raw, shadow_set_layout.raw]) {
            Ok(layout) => layout,
            Err(e) => {
                // SAFETY: unused.
                unsafe { device.raw.destroy_pipeline_layout(raw, None) };
                return Err(e);
            }
        };
        Ok(PipelineLayout {
            raw,
            shadow_raw,
            set_layout,
            shadow_set_layout,
            device: device.clone(),
        })
    }

    /// The layout of a pipeline with (`shadows`) or without the shadow set.
    pub fn get(&self, shadows: bool) -> vk::PipelineLayout {
        if shadows {
            self.shadow_raw
        } else {
            self.raw
        }
    }
}

impl Drop for PipelineLayout {
    fn drop(&mut self) {
        // SAFETY: pipelines made with them are dropped before them.
        unsafe {
            self.device.raw.destroy_pipeline_layout(self.shadow_raw, None);
            self.device.raw.destroy_pipeline_layout(self.raw, None);
        }
    }
}

/// Everything that makes one graphics pipeline differ from another.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct PipelineKey {
    pub model: ShadingModel,
    pub specular: SpecularModel,
    pub interpolation: Interpolation,
    pub cull: CullMode,
    pub two_sided: bool,
    pub format: ColorFormat,
    pub samples: u32,
    /// The scene's features the pipeline is specialized to; None: the uber pipeline.
    pub features: Option<SceneFeatures>,
    /// The permutation that reads shadow maps (some light casts shadows; uber too).
    pub shadows: bool,
    /// Flat only: the equation evaluated per fragment with the triangle's flat centroid and
    /// normal, instead of once in its provoking vertex (`RenderSettings::flat_evaluation`).
    pub flat_per_fragment: bool,
}

pub struct Pipeline {
    pub raw: vk::Pipeline,
    /// The driver reported that the pipeline cache supplied it (creation feedback); None
    /// where the driver says nothing.
    pub from_cache: Option<bool>,
    device: Arc<Device>,
}

fn cache_hit(feedback: &vk::PipelineCreationFeedback) -> Option<bool> {
    feedback.flags.contains(vk::PipelineCreationFeedbackFlags::VALID).then(|| {
        feedback.flags.contains(vk::PipelineCreationFeedbackFlags::APPLICATION_PIPELINE_CACHE_HIT)
    })
}

impl Drop for Pipeline {
    fn drop(&mut self) {
        // SAFETY: no pending GPU work uses the pipeline.
        unsafe { self.device.raw.destroy_pipeline(self.raw, None) };
    }
}

/// Specialization data, ids as in shaders/include/interface.glsl: 0 SPECULAR_MODEL,
/// 1 TWO_SIDED, 2 SPECIALIZED, 3-5 the light counts per kind, 6 HAS_ATTENUATION,
/// 7 SPECULAR_KINDS, 8 HAS_EMISSION, 9 LIGHTS_IN_BLOCK, 10 LIGHT_BLOCK_COUNT. `features`
/// None is the uber pipeline; `max_block_bytes` is the device's maxUniformBufferRange.
struct Constants {
    data: [u32; 11],
    entries: [vk::SpecializationMapEntry; 11],
}

impl Constants {
    fn new(
        specular: SpecularModel,
        two_sided: bool,
        features: Option<SceneFeatures>,
        max_block_bytes: u32,
    ) -> Self {
        let f = features.unwrap_or(SceneFeatures {
            attenuation: true,
            specular: true,
            specular_kinds: 0b111,
            emission: true,
            ..SceneFeatures::default()
        });
        let mut data = [
            conv::specular_constant(specular),
            u32::from(two_sided),
            u32::from(features.is_some()),
            f.directional,
            f.point,
            f.spot,
            u32::from(f.attenuation),
            f.specular_kinds,
            u32::from(f.emission),
            0,
            1,
        ];
        let lights = f.directional + f.point + f.spot;
        if features.is_some() && lights > 0 && lights as u64 * 80 <= max_block_bytes as u64 {
            (data[9], data[10]) = (1, lights);
        }
        let entries = std::array::from_fn(|i| vk::SpecializationMapEntry {
            constant_id: i as u32,
            offset: 4 * i as u32,
            size: 4,
        });
        Constants { data, entries }
    }

    fn info(&self) -> vk::SpecializationInfo<'_> {
        let bytes = crate::gpu_types::slice_bytes(&self.data);
        vk::SpecializationInfo::default().map_entries(&self.entries).data(bytes)
    }
}

/// The vertex streams a pipeline reads.
#[derive(Clone, Copy, Debug, PartialEq)]
enum VertexInput {
    None,
    /// Binding 0: positions (the shadow pass).
    Positions,
    /// Binding 0: positions, binding 1: normals (Gouraud and Phong).
    PositionsNormals,
    /// Binding 0: positions, binding 1: the other two corners of the triangle the vertex
    /// starts, at locations 1 and 2 (flat).
    FlatCorners,
}

impl VertexInput {
    fn describe(
        self,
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
        match self {
            VertexInput::None => (vec![], vec![]),
            VertexInput::Positions => (vec![binding(0, 12)], vec![attribute(0, 0, vec3, 0)]),
            VertexInput::PositionsNormals => (
                vec![binding(0, 12), binding(1, 12)],
                vec![attribute(0, 0, vec3, 0), attribute(1, 1, vec3, 0)],
            ),
            VertexInput::FlatCorners => (
                vec![binding(0, 12), binding(1, 24)],
                vec![attribute(0, 0, vec3, 0), attribute(1, 1, vec3, 0), attribute(2, 1, vec3, 12)],
            ),
        }
    }
}

/// What differs between graphics pipelines beyond the fixed state they all share.
struct GraphicsDesc<'a> {
    vert: &'a [u8],
    /// None: no fragment shader (the shadow pass writes depth only).
    frag: Option<&'a [u8]>,
    layout: vk::PipelineLayout,
    input: VertexInput,
    cull: vk::CullModeFlags,
    /// None: no colour attachment (the shadow pass).
    format: Option<ColorFormat>,
    samples: u32,
    constants: Option<Constants>,
    /// The shadow pass: standard depth (less is nearer) with slope-scaled bias; otherwise
    /// reversed Z.
    shadow_pass: bool,
}

/// A shading variant's pipeline.
pub fn graphics(
    device: &Arc<Device>,
    layout: &PipelineLayout,
    cache: vk::PipelineCache,
    key: &PipelineKey,
) -> Result<Pipeline> {
    let (vert, frag) =
        shader::graphics_programs(key.model, key.interpolation, key.shadows, key.flat_per_fragment);
    build(
        device,
        cache,
        &GraphicsDesc {
            vert,
            frag: Some(frag),
            layout: layout.get(key.shadows),
            // Flat reads positions and the corners of the triangle each vertex starts.
            input: if key.model == ShadingModel::Flat {
                VertexInput::FlatCorners
            } else {
                VertexInput::PositionsNormals
            },
            cull: conv::cull_mode(key.cull),
            format: Some(key.format),
            samples: key.samples,
            constants: Some(Constants::new(
                key.specular,
                key.two_sided,
                key.features,
                device.info.limits.max_uniform_buffer_range,
            )),
            shadow_pass: false,
        },
    )
}

/// The physical floor: two screen-covering triangles of one colour, same targets.
pub fn floor(
    device: &Arc<Device>,
    layout: &PipelineLayout,
    cache: vk::PipelineCache,
    format: ColorFormat,
    samples: u32,
) -> Result<Pipeline> {
    let desc = GraphicsDesc {
        vert: shader::FLOOR_VERT,
        frag: Some(shader::FLOOR_FRAG),
        layout: layout.raw,
        input: VertexInput::None,
        cull: vk::CullModeFlags::NONE,
        format: Some(format),
        samples,
        constants: None,
        shadow_pass: false,
    };
    build(device, cache, &desc)
}

/// The shadow pass: every object's depth from one light, into one layer of the shadow maps.
/// Both faces are drawn (a mirrored object's winding does not matter).
pub fn shadow_pass(
    device: &Arc<Device>,
    layout: &PipelineLayout,
    cache: vk::PipelineCache,
) -> Result<Pipeline> {
    let desc = GraphicsDesc {
        vert: shader::SHADOW_VERT,
        frag: None,
        layout: layout.shadow_raw,
        input: VertexInput::Positions,
        cull: vk::CullModeFlags::NONE,
        format: None,
        samples: 1,
        constants: None,
        shadow_pass: true,
    };
    build(device, cache, &desc)
}

/// Slope-scaled depth bias of the shadow pass (in units of the depth slope per texel), with
/// the shaders' normal offset what keeps a lit surface from shadowing itself.
pub const SHADOW_SLOPE_BIAS: f32 = 2.0;
pub const SHADOW_CONSTANT_BIAS: f32 = 4.0;

fn build(device: &Arc<Device>, cache: vk::PipelineCache, desc: &GraphicsDesc) -> Result<Pipeline> {
    let vert = ShaderModule::new(device, desc.vert)?;
    let frag = desc.frag.map(|code| ShaderModule::new(device, code)).transpose()?;
    let specialization = desc.constants.as_ref().map(Constants::info);
    let stage = |stage, module| {
        let info =
            vk::PipelineShaderStageCreateInfo::default().stage(stage).module(module).name(c"main");
        match &specialization {
            Some(s) => info.specialization_info(s),
            None => info,
        }
    };
    let mut stages = vec![stage(vk::ShaderStageFlags::VERTEX, vert.raw)];
    if let Some(frag) = &frag {
        stages.push(stage(vk::ShaderStageFlags::FRAGMENT, frag.raw));
    }
    let (bindings, attributes) = desc.input.describe();
    let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
        .vertex_binding_descriptions(&bindings)
        .vertex_attribute_descriptions(&attributes);
    let input_assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
        .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
    let viewport =
        vk::PipelineViewportStateCreateInfo::default().viewport_count(1).scissor_count(1);
    let rasterization = vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(vk::PolygonMode::FILL)
        .cull_mode(desc.cull)
        .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
        .line_width(1.0)
        .depth_bias_enable(desc.shadow_pass)
        .depth_bias_constant_factor(if desc.shadow_pass { SHADOW_CONSTANT_BIAS } else { 0.0 })
        .depth_bias_slope_factor(if desc.shadow_pass { SHADOW_SLOPE_BIAS } else { 0.0 });
    let samples = conv::sample_count(desc.samples).unwrap_or(vk::SampleCountFlags::TYPE_1);
    let multisample =
        vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(samples);
    // Reversed Z in the frame (nearer is greater); standard depth in the shadow maps.
    let compare = if desc.shadow_pass { vk::CompareOp::LESS } else { vk::CompareOp::GREATER };
    let depth = vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(true)
        .depth_write_enable(true)
        .depth_compare_op(compare);
    let blend_attachments = [vk::PipelineColorBlendAttachmentState::default()
        .color_write_mask(vk::ColorComponentFlags::RGBA)];
    let attachments = if desc.format.is_some() { &blend_attachments[..] } else { &[] };
    let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(attachments);
    let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let color_formats: Vec<vk::Format> = desc.format.map(conv::color_format).into_iter().collect();
    let mut rendering = vk::PipelineRenderingCreateInfo::default()
        .color_attachment_formats(&color_formats)
        .depth_attachment_format(DEPTH_FORMAT);
    let info = vk::GraphicsPipelineCreateInfo::default()
        .stages(&stages)
        .vertex_input_state(&vertex_input)
        .input_assembly_state(&input_assembly)
        .viewport_state(&viewport)
        .rasterization_state(&rasterization)
        .multisample_state(&multisample)
        .depth_stencil_state(&depth)
        .color_blend_state(&blend)
        .dynamic_state(&dynamic)
        .layout(desc.layout)
        .push_next(&mut rendering);
    let mut feedback = vk::PipelineCreationFeedback::default();
    let mut feedback_info =
        vk::PipelineCreationFeedbackCreateInfo::default().pipeline_creation_feedback(&mut feedback);
    let info = info.push_next(&mut feedback_info);
    // SAFETY: all referenced state lives until the call returns; the cache is this device's.
    let raw = unsafe { device.raw.create_graphics_pipelines(cache, &[info], None) }
        .map_err(|(_, e)| crate::Error::vulkan("vkCreateGraphicsPipelines", e))?;
    Ok(Pipeline { raw: raw[0], from_cache: cache_hit(&feedback), device: device.clone() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lights_go_in_a_uniform_block_only_when_specialized_and_they_fit() {
        let f = SceneFeatures { directional: 2, point: 3, spot: 1, ..SceneFeatures::default() };
        let fits = Constants::new(SpecularModel::Phong, false, Some(f), 65536);
        assert_eq!((fits.data[9], fits.data[10]), (1, 6));
        // 6 lights are 480 bytes.
        let too_many = Constants::new(SpecularModel::Phong, false, Some(f), 479);
        assert_eq!((too_many.data[9], too_many.data[10]), (0, 1));
        let uber = Constants::new(SpecularModel::Blinn, true, None, 65536);
        assert_eq!((uber.data[2], uber.data[9], uber.data[7]), (0, 0, 0b111));
        let none = Constants::new(SpecularModel::Phong, false, Some(SceneFeatures::default()), 1);
        assert_eq!((none.data[9], none.data[10]), (0, 1));
    }
}
