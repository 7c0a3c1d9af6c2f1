//! The SPIR-V that build.rs compiled, embedded, and shader modules made from it.

use ash::vk;
use std::sync::Arc;

use super::device::Device;
use crate::error::{Error, Result, VkResultExt};
use crate::scene::{Interpolation, ShadingModel};

macro_rules! spirv {
    ($name:literal) => {
        include_bytes!(concat!(env!("OUT_DIR"), "/", $name))
    };
}

pub const SHADOW_VERT: &[u8] = spirv!("shadow.vert.spv");
pub const FLOOR_VERT: &[u8] = spirv!("floor.vert.spv");
pub const FLOOR_FRAG: &[u8] = spirv!("floor.frag.spv");

/// The vertex and fragment programs of a variant; `shadows` picks the permutation that reads
/// the shadow maps in the stage that lights (the vertex stage for flat and Gouraud).
pub fn graphics_programs(
    model: ShadingModel,
    interpolation: Interpolation,
    shadows: bool,
    flat_per_fragment: bool,
) -> (&'static [u8], &'static [u8]) {
    use Interpolation::*;
    match (model, interpolation, shadows) {
        (ShadingModel::Flat, _, false) if flat_per_fragment => {
            (spirv!("flat_fragment.vert.spv"), spirv!("flat_fragment.frag.spv"))
        }
        (ShadingModel::Flat, _, true) if flat_per_fragment => {
            (spirv!("flat_fragment.vert.spv"), spirv!("flat_fragment_shadows.frag.spv"))
        }
        (ShadingModel::Flat, _, false) => (spirv!("flat.vert.spv"), spirv!("flat.frag.spv")),
        (ShadingModel::Flat, _, true) => (spirv!("flat_shadows.vert.spv"), spirv!("flat.frag.spv")),
        (ShadingModel::Gouraud, Perspective, false) => {
            (spirv!("gouraud.vert.spv"), spirv!("gouraud.frag.spv"))
        }
        (ShadingModel::Gouraud, Perspective, true) => {
            (spirv!("gouraud_shadows.vert.spv"), spirv!("gouraud.frag.spv"))
        }
        (ShadingModel::Gouraud, Screen, false) => {
            (spirv!("gouraud_screen.vert.spv"), spirv!("gouraud_screen.frag.spv"))
        }
        (ShadingModel::Gouraud, Screen, true) => {
            (spirv!("gouraud_screen_shadows.vert.spv"), spirv!("gouraud_screen.frag.spv"))
        }
        (ShadingModel::Phong, Perspective, false) => {
            (spirv!("phong.vert.spv"), spirv!("phong.frag.spv"))
        }
        (ShadingModel::Phong, Perspective, true) => {
            (spirv!("phong.vert.spv"), spirv!("phong_shadows.frag.spv"))
        }
        (ShadingModel::Phong, Screen, false) => {
            (spirv!("phong_screen.vert.spv"), spirv!("phong_screen.frag.spv"))
        }
        (ShadingModel::Phong, Screen, true) => {
            (spirv!("phong_screen.vert.spv"), spirv!("phong_screen_shadows.frag.spv"))
        }
    }
}

pub struct ShaderModule {
    pub raw: vk::ShaderModule,
    device: Arc<Device>,
}

impl ShaderModule {
    pub fn new(device: &Arc<Device>, spirv: &[u8]) -> Result<ShaderModule> {
        let words = ash::util::read_spv(&mut std::io::Cursor::new(spirv))
            .map_err(|e| Error::io("embedded SPIR-V", e))?;
        let info = vk::ShaderModuleCreateInfo::default().code(&words);
        // SAFETY: the words are SPIR-V produced by glslang at build time.
        let raw =
            unsafe { device.raw.create_shader_module(&info, None) }.vk("vkCreateShaderModule")?;
        Ok(ShaderModule { raw, device: device.clone() })
    }
}

impl Drop for ShaderModule {
    fn drop(&mut self) {
        // SAFETY: modules are only needed while pipelines are created.
        unsafe { self.device.raw.destroy_shader_module(self.raw, None) };
    }
}
