//! What a renderer is made from and what it renders into: `RendererDesc` (its own device),
//! `ExternalVulkan` (an engine's), `TargetImage` (an engine's image to render into).

use ash::vk;

use super::options::RenderOptions;

/// How to create a renderer.
#[derive(Clone, Debug, Default)]
pub struct RendererDesc {
    /// A device index or part of its name (as `vkshade info` lists them); None: the best.
    pub device: Option<String>,
    /// Enable the Khronos validation layer (an error if it is not installed).
    pub validation: bool,
    /// A folder whose `pipelines.bin` persists the pipeline cache between runs (see
    /// `save_pipeline_cache`); None: pipelines are cached for this process only.
    pub pipeline_cache: Option<std::path::PathBuf>,
    /// How many frames may be in flight at once (`Renderer::submit`), each with its own
    /// command buffer, targets, readback buffer, queries and per-frame scene buffers; 0 or 1:
    /// one. At most `MAX_FRAMES_IN_FLIGHT`.
    pub frames_in_flight: u32,
    /// A memory budget in bytes: `upload` estimates what the scene takes
    /// (`gpu::budget::MemoryEstimate`, with the scene's own image settings) before building
    /// any mesh and refuses a scene over it. None: no budget.
    pub max_memory: Option<u64>,
    /// How the GPU renders (`Renderer::set_options` changes it later).
    pub options: RenderOptions,
}

/// The engine's own Vulkan, for `Renderer::from_external`. Requirements: an instance of
/// Vulkan 1.3; a device of `physical_device` made with the Vulkan 1.3 features
/// `dynamicRendering` and `synchronization2` enabled (no extension is needed); a queue of
/// `queue_family` with graphics at `queue_index`, which vkshade submits to during its calls
/// (render, upload) and so must not be used by another thread meanwhile.
pub struct ExternalVulkan {
    /// The loader the instance was made with.
    pub entry: ash::Entry,
    /// The engine's instance (Vulkan 1.3).
    pub instance: ash::Instance,
    /// The physical device the device was made from.
    pub physical_device: vk::PhysicalDevice,
    /// The engine's device, with dynamicRendering and synchronization2 enabled.
    pub device: ash::Device,
    /// A queue family with graphics.
    pub queue_family: u32,
    /// The queue of that family vkshade submits to.
    pub queue_index: u32,
    /// Whether the device was made with the `samplerAnisotropy` feature enabled: anisotropic
    /// texture filters then use it (up to the device's limit); without, they read trilinearly.
    pub sampler_anisotropy: bool,
}

/// A caller's image to render into instead of reading back to the host: a 2D image of the
/// render's colour format (`ColorFormat::Unorm8`: R8G8B8A8_UNORM, `Float32`:
/// R32G32B32A32_SFLOAT), rendered straight into where its usage has COLOR_ATTACHMENT (with
/// MSAA, resolved into; no copy) and copied into otherwise, or of one it is converted to by a
/// blit where the device blits to it (R8G8B8A8 or B8G8R8A8, UNORM or SRGB: a swapchain's image;
/// R16G16B16A16_SFLOAT; an sRGB image gets the linear values encoded, so render Float32 for it
/// to keep the precision), at least the render's size (the frame lands at the top left), one
/// sample, one mip level and layer, with TRANSFER_DST usage where it is copied or blitted into.
/// `FrameStats::target` says which it was. It is in `layout_before` when the frame's commands run (after `wait`
/// is signalled) and in `layout_after` when they are done (`signal` is signalled then, and
/// `render_to_image` returns after that). `format`, `extent`, `usage` and `samples` are those
/// the image was created with: `render_to_image` refuses a target whose values do not fit
/// the render (`ErrorKind::Misuse`) before recording anything.
pub struct TargetImage<'a> {
    /// The image that receives the frame.
    pub image: vk::Image,
    /// Its format: the render's colour format, or one it is converted to (checked).
    pub format: vk::Format,
    /// Its width and height: at least the render's (checked; the frame lands at the top left).
    pub extent: vk::Extent2D,
    /// The usage it was created with: COLOR_ATTACHMENT (rendered into, where the format is the
    /// render's) or TRANSFER_DST (copied or blitted into) at least (checked).
    pub usage: vk::ImageUsageFlags,
    /// Its sample count: one (checked; a multisampled frame is resolved into it, or before it
    /// is copied).
    pub samples: vk::SampleCountFlags,
    /// Its layout when the frame's commands run (UNDEFINED: contents discarded).
    pub layout_before: vk::ImageLayout,
    /// The layout it is left in.
    pub layout_after: vk::ImageLayout,
    /// Binary semaphores the frame waits for before any of its commands.
    pub wait: &'a [vk::Semaphore],
    /// Binary semaphores signalled when the frame is done.
    pub signal: &'a [vk::Semaphore],
}

/// The most frames a renderer keeps in flight.
pub const MAX_FRAMES_IN_FLIGHT: u32 = 8;
