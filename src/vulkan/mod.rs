//! The Vulkan layer: explicit Vulkan through ash, one module per concept. It knows nothing of
//! scenes, shading variants or the frame: it takes plain descriptions (formats, SPIR-V bytes,
//! binding lists, byte slices) and imports only `ash`, `gpu-allocator` and `crate::error`. The
//! frame is ordered in `crate::gpu::renderer`.

pub(crate) mod barrier;
pub(crate) mod buffer;
pub(crate) mod command;
pub(crate) mod descriptor;
pub(crate) mod device;
pub(crate) mod image;
pub(crate) mod instance;
pub(crate) mod pipeline;
pub(crate) mod pipeline_cache;
pub(crate) mod pod;
pub(crate) mod query;
pub(crate) mod recorder;
pub(crate) mod sampled;
pub(crate) mod shader;
pub(crate) mod shadow_maps;
pub(crate) mod staging;

pub use device::{type_name, Candidate, Choice, DeviceInfo};
pub use pipeline_cache::CacheStatus;
