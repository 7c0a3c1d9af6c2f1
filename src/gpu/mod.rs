//! The GPU layer: the renderer and everything it uploads and records. A `Renderer` holds one
//! device; `upload` turns a model `Scene` into GPU buffers (`GpuScene`), `render` orders the
//! frame and reads the image back. The shading variants are one table (`variant`), the
//! shader interface is named once (`interface`), and the feature key (`features`) decides
//! what each pipeline contains; the render plan (`plan`) makes every decision of a frame
//! from plain facts. Imports `vulkan`, `model` and `error`; never `cpu` or `tools`.

pub(crate) mod alpha;
pub mod available;
pub mod budget;
pub(crate) mod clusters;
pub(crate) mod conv;
pub mod desc;
pub mod explain;
pub mod features;
pub mod flight;
mod frame;
pub(crate) mod interface;
pub(crate) mod kept;
pub(crate) mod light_lists;
pub(crate) mod mesh_block;
pub mod options;
pub mod pipelines;
pub mod plan;
pub mod prepared;
pub(crate) mod provoking;
pub mod renderer;
pub(crate) mod scene_state;
pub(crate) mod shaders;
pub(crate) mod shadow_views;
pub(crate) mod small_triangles;
#[cfg(test)]
mod spirv_check;
pub mod stats;
pub(crate) mod textures;
pub(crate) mod types;
pub(crate) mod update;
pub mod uploaded;
pub(crate) mod variant;

use crate::model::ShadingModel;
use variant::VariantDesc;

/// The row of the variant table for a shading model.
pub(crate) fn variant_of(model: ShadingModel) -> &'static VariantDesc {
    match model {
        ShadingModel::Flat => &variant::FLAT,
        ShadingModel::Gouraud => &variant::GOURAUD,
        ShadingModel::Phong => &variant::PHONG,
    }
}

/// Whether an upload for `variants` needs flat shading's buffers.
pub(crate) fn any_needs_flat_buffers(variants: &[ShadingModel]) -> bool {
    variants.iter().any(|&m| variant_of(m).needs_flat_buffers())
}

#[cfg(test)]
mod tests {
    use crate::gpu::{variant, variant_of};
    use crate::model::ShadingModel;

    #[test]
    fn the_model_and_the_variant_table_agree_on_what_a_variant_reads() {
        for model in ShadingModel::ALL {
            let variant = variant_of(model);
            assert_eq!(model.needs_normals(), variant.needs_normals(), "{model:?}");
            assert_eq!(variant.name, format!("{model:?}").to_lowercase());
            assert_eq!(variant, &variant::VARIANTS[model as usize], "{model:?} in table order");
        }
        assert!(variant_of(ShadingModel::Flat).needs_flat_buffers());
        assert!(!variant_of(ShadingModel::Phong).needs_flat_buffers());
    }
}
