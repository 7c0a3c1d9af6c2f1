//! Shader modules from SPIR-V bytes (which programs exist is `crate::gpu::shaders`'s).

use ash::vk;
use std::sync::Arc;

use super::device::Device;
use crate::error::{Error, Result, VkResultExt};

pub struct ShaderModule {
    pub raw: vk::ShaderModule,
    device: Arc<Device>,
}

impl ShaderModule {
    pub fn new(device: &Arc<Device>, spirv: &[u8]) -> Result<ShaderModule> {
        let words = ash::util::read_spv(&mut std::io::Cursor::new(spirv))
            .map_err(|e| Error::internal(format!("embedded SPIR-V: {e}")))?;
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
