//! The CPU layer: the contract's lighting equation in f64, the reference renderer built on
//! it, the metrics that compare images, and image files (PNG and OpenEXR). Nothing here knows
//! about a GPU: this layer imports `crate::model` and `crate::error` only, so that the truth
//! the GPU is measured against does not depend on the GPU code.

pub mod image_file;
pub mod lighting;
pub mod metrics;
pub mod reference;
