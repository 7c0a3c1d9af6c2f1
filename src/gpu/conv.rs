//! Pure mappings from the model's settings to Vulkan values (the only place that knows both).

use ash::vk;

use crate::model::{ColorFormat, CullMode, SpecularModel};

pub fn color_format(format: ColorFormat) -> vk::Format {
    match format {
        ColorFormat::Unorm8 => vk::Format::R8G8B8A8_UNORM,
        ColorFormat::Float32 => vk::Format::R32G32B32A32_SFLOAT,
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

/// The flag of a sample count the settings checked (1 where it is not one).
pub fn sample_flags(samples: u32) -> vk::SampleCountFlags {
    sample_count(samples).unwrap_or(vk::SampleCountFlags::TYPE_1)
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
        assert_eq!(ColorFormat::Float32.bytes_per_pixel(), 16);
        assert_eq!(cull_mode(CullMode::None), vk::CullModeFlags::NONE);
        assert_eq!(specular_constant(SpecularModel::Blinn), 1);
        assert_eq!(sample_count(4), Some(vk::SampleCountFlags::TYPE_4));
        assert_eq!(sample_count(3), None);
        let flags = vk::SampleCountFlags::TYPE_1 | vk::SampleCountFlags::TYPE_4;
        assert_eq!(sample_counts(flags), vec![1, 4]);
    }
}
