//! The GPU layer: the renderer and everything it uploads and records. A `Renderer` holds one
//! device; `upload` turns a model `Scene` into GPU buffers (`GpuScene`), `render` orders the
//! frame and reads the image back. The shading variants are one table (`variant`), the
//! shader interface is named once (`interface`), and the feature key (`features`) decides
//! what each pipeline contains. Imports `vulkan`, `model` and `error`; never `cpu` or `tools`.

pub(crate) mod clusters;
pub(crate) mod conv;
pub mod explain;
pub mod features;
pub mod flight;
mod frame;
pub(crate) mod interface;
pub(crate) mod light_lists;
pub mod pipelines;
pub mod prepared;
pub(crate) mod provoking;
pub mod renderer;
pub(crate) mod shaders;
pub(crate) mod shadow_views;
#[cfg(test)]
mod spirv_check;
pub mod stats;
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
