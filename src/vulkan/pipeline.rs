//! Pipeline layouts and graphics pipelines, from plain descriptions: SPIR-V, vertex streams,
//! fixed state and specialization data. Which shaders and constants make a shading variant is
//! decided above this layer (`crate::gpu::pipelines`). Each wrapper destroys its handle in
//! `Drop`; a layout must outlive the pipelines made from it (its owner drops them first).

use ash::vk;
use std::sync::Arc;

use super::descriptor::DescriptorSetLayout;
use super::device::Device;
use super::image::DEPTH_FORMAT;
use super::pod::slice_bytes;
use super::shader::ShaderModule;
use crate::error::{Error, Result, VkResultExt};

/// A pipeline layout: descriptor-set layouts in set order and one push-constant range.
pub struct PipelineLayout {
    pub raw: vk::PipelineLayout,
    device: Arc<Device>,
}

impl PipelineLayout {
    /// `push_bytes` of push constants visible to `push_stages`.
    pub fn new(
        device: &Arc<Device>,
        sets: &[&DescriptorSetLayout],
        push_stages: vk::ShaderStageFlags,
        push_bytes: u32,
    ) -> Result<PipelineLayout> {
        let ranges =
            [vk::PushConstantRange { stage_flags: push_stages, offset: 0, size: push_bytes }];
        let set_layouts: Vec<vk::DescriptorSetLayout> = sets.iter().map(|s| s.raw).collect();
        let info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&set_layouts)
            .push_constant_ranges(&ranges);
        // SAFETY: a valid create info on a live device.
        let raw = unsafe { device.raw.create_pipeline_layout(&info, None) }
            .vk("vkCreatePipelineLayout")?;
        Ok(PipelineLayout { raw, device: device.clone() })
    }
}

impl Drop for PipelineLayout {
    fn drop(&mut self) {
        // SAFETY: pipelines made with it are dropped before it.
        unsafe { self.device.raw.destroy_pipeline_layout(self.raw, None) };
    }
}

/// How a pipeline tests and writes depth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DepthMode {
    /// Reversed Z: nearer is greater, no bias.
    Reversed,
    /// Standard depth (less is nearer) with a constant and a slope-scaled bias.
    Biased { constant: f32, slope: f32 },
    /// No depth attachment and no test: for passes whose triangles never cover each other.
    None,
}

/// Everything one graphics pipeline is made from, as plain values.
pub struct GraphicsDesc<'a> {
    pub vert: &'a [u8],
    /// None: no fragment shader (a depth-only pass).
    pub frag: Option<&'a [u8]>,
    pub layout: vk::PipelineLayout,
    pub bindings: &'a [vk::VertexInputBindingDescription],
    pub attributes: &'a [vk::VertexInputAttributeDescription],
    pub cull: vk::CullModeFlags,
    /// None: no colour attachment (a depth-only pass).
    pub color_format: Option<vk::Format>,
    pub samples: vk::SampleCountFlags,
    /// Specialization constants 0, 1, 2... in order, 4 bytes each, for every stage.
    pub constants: Option<&'a [u32]>,
    pub depth: DepthMode,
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

impl Pipeline {
    /// A graphics pipeline for dynamic rendering, viewport and scissor dynamic, one triangle list.
    pub fn graphics(
        device: &Arc<Device>,
        cache: vk::PipelineCache,
        desc: &GraphicsDesc,
    ) -> Result<Pipeline> {
        let vert = ShaderModule::new(device, desc.vert)?;
        let frag = desc.frag.map(|code| ShaderModule::new(device, code)).transpose()?;
        let entries: Vec<vk::SpecializationMapEntry> = (0..desc.constants.map_or(0, <[u32]>::len))
            .map(|i| vk::SpecializationMapEntry {
                constant_id: i as u32,
                offset: 4 * i as u32,
                size: 4,
            })
            .collect();
        let specialization = desc.constants.map(|data| {
            vk::SpecializationInfo::default().map_entries(&entries).data(slice_bytes(data))
        });
        let stage = |stage, module| {
            let info = vk::PipelineShaderStageCreateInfo::default()
                .stage(stage)
                .module(module)
                .name(c"main");
            match &specialization {
                Some(s) => info.specialization_info(s),
                None => info,
            }
        };
        let mut stages = vec![stage(vk::ShaderStageFlags::VERTEX, vert.raw)];
        if let Some(frag) = &frag {
            stages.push(stage(vk::ShaderStageFlags::FRAGMENT, frag.raw));
        }
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(desc.bindings)
            .vertex_attribute_descriptions(desc.attributes);
        let input_assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
            .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
        let viewport =
            vk::PipelineViewportStateCreateInfo::default().viewport_count(1).scissor_count(1);
        let (compare, bias) = match desc.depth {
            DepthMode::Reversed | DepthMode::None => (vk::CompareOp::GREATER, None),
            DepthMode::Biased { constant, slope } => (vk::CompareOp::LESS, Some((constant, slope))),
        };
        let tested = desc.depth != DepthMode::None;
        let rasterization = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(desc.cull)
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .line_width(1.0)
            .depth_bias_enable(bias.is_some())
            .depth_bias_constant_factor(bias.map_or(0.0, |b| b.0))
            .depth_bias_slope_factor(bias.map_or(0.0, |b| b.1));
        let multisample =
            vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(desc.samples);
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(tested)
            .depth_write_enable(tested)
            .depth_compare_op(compare);
        let blend_attachments = [vk::PipelineColorBlendAttachmentState::default()
            .color_write_mask(vk::ColorComponentFlags::RGBA)];
        let attachments = if desc.color_format.is_some() { &blend_attachments[..] } else { &[] };
        let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(attachments);
        let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
        let color_formats: Vec<vk::Format> = desc.color_format.into_iter().collect();
        let mut rendering = vk::PipelineRenderingCreateInfo::default()
            .color_attachment_formats(&color_formats)
            .depth_attachment_format(if tested { DEPTH_FORMAT } else { vk::Format::UNDEFINED });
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
        let mut feedback_info = vk::PipelineCreationFeedbackCreateInfo::default()
            .pipeline_creation_feedback(&mut feedback);
        let info = info.push_next(&mut feedback_info);
        // SAFETY: all referenced state lives until the call returns; the cache is this device's.
        let raw = unsafe { device.raw.create_graphics_pipelines(cache, &[info], None) }
            .map_err(|(_, e)| Error::vulkan("vkCreateGraphicsPipelines", e))?;
        let raw = raw
            .first()
            .copied()
            .ok_or(Error::internal("vkCreateGraphicsPipelines gave no pipeline"))?;
        Ok(Pipeline { raw, from_cache: cache_hit(&feedback), device: device.clone() })
    }
}
