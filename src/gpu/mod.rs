//! The GPU layer: the renderer and everything it uploads and records. A `Renderer` holds one
//! device; `upload` turns a model `Scene` into GPU buffers (`GpuScene`), `render` orders the
//! frame and reads the image back. The shading variants are one table (`variant`), the
//! shader interface is named once (`interface`), and the feature key (`features`) decides
//! what each pipeline contains. Imports `vulkan`, `model` and `error`; never `cpu` or `tools`.

pub mod conv;
pub mod explain;
pub mod features;
pub mod flight;
mod frame;
pub mod interface;
pub mod pipelines;
pub mod provoking;
pub mod renderer;
pub mod shaders;
pub mod shadow_views;
#[cfg(test)]
mod spirv_check;
pub mod stats;
pub mod types;
pub mod update;
pub mod uploaded;
pub mod variant;

use crate::model::ShadingModel;
use variant::VariantDesc;

/// The row of the variant table for a shading model.
pub fn variant_of(model: ShadingModel) -> &'static VariantDesc {
    match model {
        ShadingModel::Flat => &variant::FLAT,
        ShadingModel::Gouraud => &variant::GOURAUD,
        ShadingModel::Phong => &variant::PHONG,
    }
}
