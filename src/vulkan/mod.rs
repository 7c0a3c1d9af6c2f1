//! Explicit Vulkan through ash, one module per concept. Nothing here knows about scenes
//! beyond the settings that select a pipeline; the frame is ordered in `crate::renderer`.

pub mod barrier;
pub mod buffer;
pub mod command;
pub mod conv;
pub mod descriptor;
pub mod device;
pub mod image;
pub mod instance;
pub mod pipeline;
pub mod pipeline_cache;
pub mod query;
pub mod shader;
pub mod shadow;
