//! Pure mappings from vkshade's settings to Vulkan values.

use ash::vk;

use crate::scene::{CullMode, SpecularModel};

/// The colour target's format follows the output: 8-bit UNORM for PNG, 32-bit float for EXR.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ColorFormat {
    Unorm8,
    Float32,
}

pub fn color_format(format: ColorFormat) -> vk::Format {
    match format {
        ColorFormat::Unorm8 => vk::Format::R8G8B8A8_UNORM,
        ColorFormat::Float32 => vk::Format::R32G32B32A32_SFLOAT,
    }
}

pub fn bytes_per_pixel(format: ColorFormat) -> u64 {
    match format {
        ColorFormat::Unorm8 => 4,
        ColorFormat::Float32 => 16,
    }
}

pub fn cull_mode(cull: CullMode) -> vk::CullModeFlags {
    match cull {
        CullMode::Back => vk::CullModeFlags::BACK,
        CullMode::None => vk::CullModeFlags::NONE,
    }
}

/// The value of the SPECULAR_MODEL specialization constant.
pub fn specular_constant(model: SpecularModel) -> u32 {
    match model {
        SpecularModel::Phong => 0,
        SpecularModel::Blinn => 1,
    }
}

pub fn sample_count(samples: u32) -> Option<vk::SampleCountFlags> {
    match samples {
        1 => Some(vk::SampleCountFlags::TYPE_1),
        2 => Some(vk::SampleCountFlags::TYPE_2),
        4 => Some(vk::SampleCountFlags::TYPE_4),
        8 => Some(vk::SampleCountFlags::TYPE_8),
        16 => Some(vk::SampleCountFlags::TYPE_16),
        32 => Some(vk::SampleCountFlags::TYPE_32),
        64 => Some(vk::SampleCountFlags::TYPE_64),
        _ => None,
    }
}

/// The counts in a set of flags, ascending.
pub fn sample_counts(flags: vk::SampleCountFlags) -> Vec<u32> {
    [1, 2, 4, 8, 16, 32, 64]
        .into_iter()
        .filter(|&n| sample_count(n).is_some_and(|f| flags.contains(f)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mappings() {
        assert_eq!(color_format(ColorFormat::Unorm8), vk::Format::R8G8B8A8_UNORM);
        assert_eq!(bytes_per_pixel(ColorFormat::Float32), 16);
        assert_eq!(cull_mode(CullMode::None), vk::CullModeFlags::NONE);
        assert_eq!(specular_constant(SpecularModel::Blinn), 1);
        assert_eq!(sample_count(4), Some(vk::SampleCountFlags::TYPE_4));
        assert_eq!(sample_count(3), None);
        let flags = vk::SampleCountFlags::TYPE_1 | vk::SampleCountFlags::TYPE_4;
        assert_eq!(sample_counts(flags), vec![1, 4]);
    }
}
