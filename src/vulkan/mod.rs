//! The Vulkan layer: explicit Vulkan through ash, one module per concept. It knows nothing of
//! scenes, shading variants or the frame: it takes plain descriptions (formats, SPIR-V bytes,
//! binding lists, byte slices) and imports only `ash`, `gpu-allocator` and `crate::error`. The
//! frame is ordered in `crate::gpu::renderer`.

pub(crate) mod barrier;
pub(crate) mod buffer;
pub(crate) mod command;
pub(crate) mod descriptor;
pub mod device;
pub(crate) mod image;
pub mod instance;
pub(crate) mod pipeline;
pub mod pipeline_cache;
pub(crate) mod pod;
pub(crate) mod query;
pub(crate) mod recorder;
pub(crate) mod shader;
pub(crate) mod shadow_maps;
pub(crate) mod staging;
