//! The Vulkan layer: explicit Vulkan through ash, one module per concept. It knows nothing of
//! scenes, shading variants or the frame: it takes plain descriptions (formats, SPIR-V bytes,
//! binding lists, byte slices) and imports only `ash`, `gpu-allocator` and `crate::error`. The
//! frame is ordered in `crate::gpu::renderer`.

pub mod barrier;
pub mod buffer;
pub mod command;
pub mod descriptor;
pub mod device;
pub mod image;
pub mod instance;
pub mod pipeline;
pub mod pipeline_cache;
pub mod pod;
pub mod query;
pub mod recorder;
pub mod shader;
pub mod shadow_maps;
pub mod staging;
