//! The one error type of the library and its `Result` alias.
//!
//! Every error falls in a category a caller can act on ([`ErrorKind`]): bad input (a file and
//! its line or key, or a value given in code, named by [`Setting`]), something this device
//! does not support, the environment (no Vulkan loader, no validation layer, no device), a
//! Vulkan failure (with the call's name; device loss and memory exhaustion are their own
//! variants), file-system failures, and internal invariants, which are bugs and say so.

use ash::vk;

/// The library's result: `Error` unless said otherwise.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// A setting of a render or an upload that an error concerns, as data: the command line names
/// the flag that set it, or the scene's key.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Setting {
    /// The image width (`output.width`, `--width`).
    Width,
    /// The image height (`output.height`, `--height`).
    Height,
    /// MSAA samples per pixel (`output.samples`, `--samples`).
    Samples,
    /// The shading variant, or what an upload holds for it.
    Shading,
    /// `output.shadow_map_size`.
    ShadowMapSize,
    /// The lights that cast shadows.
    Shadows,
    /// The meshes given with a scene.
    Meshes,
    /// The scene as a whole (its size).
    Scene,
    /// The error bound a configuration is picked within (`tools::pick::Ask::max_error`).
    MaxError,
    /// The benchmark's sweep or frame counts.
    Bench,
    /// Frames in flight (a renderer's count, a frame's ticket).
    FramesInFlight,
    /// The sizes of two images compared.
    ImageSize,
    /// The size of a reference render.
    ReferenceSize,
    /// The memory budget (`RendererDesc::max_memory`).
    MaxMemory,
    /// How the pixels reach the host (`RenderOptions::readback`).
    Readback,
    /// The mip levels trilinear and anisotropic filtering read (`shading.mip_levels`).
    MipLevels,
}

impl Setting {
    /// The name it is printed with: the scene key where there is one (`output.shadow_map_size`),
    /// else the setting's own name (`width`, `samples`...).
    pub fn name(self) -> &'static str {
        match self {
            Setting::Width => "width",
            Setting::Height => "height",
            Setting::Samples => "samples",
            Setting::Shading => "shading",
            Setting::ShadowMapSize => "output.shadow_map_size",
            Setting::Shadows => "shadows",
            Setting::Meshes => "meshes",
            Setting::Scene => "scene",
            Setting::MaxError => "max_error",
            Setting::Bench => "bench",
            Setting::FramesInFlight => "frames_in_flight",
            Setting::ImageSize => "size",
            Setting::ReferenceSize => "reference",
            Setting::MaxMemory => "max_memory",
            Setting::Readback => "readback",
            Setting::MipLevels => "shading.mip_levels",
        }
    }

    /// The key in a scene file that holds it, if one does.
    pub fn scene_key(self) -> Option<&'static str> {
        match self {
            Setting::Width => Some("output.width"),
            Setting::Height => Some("output.height"),
            Setting::Samples => Some("output.samples"),
            Setting::Shading => Some("shading.model"),
            Setting::ShadowMapSize => Some("output.shadow_map_size"),
            Setting::MipLevels => Some("shading.mip_levels"),
            _ => None,
        }
    }
}

impl std::fmt::Display for Setting {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What kind of failure an [`Error`] is, for a caller deciding what to do.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// The input is wrong: fix the file or the value.
    Input,
    /// The device (or this build) cannot do what was asked: ask for less, or another device.
    Unsupported,
    /// The machine lacks something: a Vulkan loader, a device, the validation layer.
    Environment,
    /// A Vulkan call failed or memory ran out.
    Device,
    /// The device was lost (a GPU reset, a driver crash, a hung submission): nothing made on
    /// it can be used again. Recovery: drop every `GpuScene` and the `Renderer`, make a new
    /// renderer and upload the scenes again (their `Ticket`s are gone with it). An engine's own device (`from_external`) is the engine's
    /// to recreate first.
    DeviceLost,
    /// Reading or writing a file failed.
    FileSystem,
    /// The API was used wrongly: a handle passed to a renderer it does not belong to, an
    /// engine's image that does not fit. Fix the calling code.
    Misuse,
    /// An invariant of vkshade broke: a bug, to be reported.
    Internal,
}

/// Every failure of the library; `kind()` sorts it (see `ErrorKind`).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A mistake in a user's file: `where_` is `path`, `path:line` or `path:line:column`.
    #[error("{where_}: {message}")]
    Input {
        /// `path`, `path:line` or `path:line:column` (or `scene` for a scene built in code).
        where_: String,
        /// What is wrong and what was expected.
        message: String,
    },

    /// A value given in code or on the command line that is not valid.
    #[error("{setting}: {message}")]
    Invalid {
        /// The setting.
        setting: Setting,
        /// What is wrong and what was expected.
        message: String,
    },

    /// A setting that this device cannot honour.
    #[error("{setting}: {message}")]
    Unsupported {
        /// The setting.
        setting: Setting,
        /// What the device has instead.
        message: String,
    },

    // The causes are part of the message, not `source`s, so that a chain printer does not
    // repeat them.
    /// Reading or writing a file failed.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's error.
        error: std::io::Error,
    },

    /// An image file could not be written.
    #[error("{path}: cannot write the image: {error}")]
    Image {
        /// The file.
        path: String,
        /// The image codec's error.
        error: image::ImageError,
    },

    /// The Vulkan loader could not be loaded (the message says why).
    #[error("cannot load the Vulkan loader (install the Debian package libvulkan1): {0}")]
    Loader(String),

    /// No Vulkan device fits (the message lists what each lacked).
    #[error("no usable Vulkan device: {0}")]
    NoDevice(String),

    /// The Khronos validation layer was asked for and is not installed.
    #[error("the Vulkan validation layer VK_LAYER_KHRONOS_validation is not installed (Debian package vulkan-validationlayers)")]
    NoValidationLayer,

    /// A Vulkan call failed.
    #[error("{call} failed: {result}")]
    Vulkan {
        /// The Vulkan call.
        call: &'static str,
        /// What it returned.
        result: vk::Result,
    },

    /// The device was lost.
    #[error("the Vulkan device was lost during {call}")]
    DeviceLost {
        /// The Vulkan call that saw it.
        call: &'static str,
    },

    /// Host or device memory ran out.
    #[error("out of {kind} memory during {call}")]
    OutOfMemory {
        /// The Vulkan call.
        call: &'static str,
        /// "host" or "device".
        kind: &'static str,
    },

    /// gpu-allocator could not place a resource.
    #[error("GPU memory for `{name}` ({size} bytes): {message}")]
    Allocation {
        /// The resource's name.
        name: String,
        /// The bytes asked for.
        size: u64,
        /// The allocator's reason.
        message: String,
    },

    /// A failure of a tool's own output (a plot, a report), named by `what`.
    #[error("{what}: {message}")]
    Tool {
        /// The output: "plot", "gallery"...
        what: &'static str,
        /// What failed.
        message: String,
    },

    /// A call given a handle of another renderer, or an engine's Vulkan object that does not
    /// fit what the call documents (the call refused it before any Vulkan command).
    #[error("{what}: {message}")]
    Misuse {
        /// The argument: "scene", "ticket", "target image"...
        what: &'static str,
        /// What is wrong with it.
        message: String,
    },

    /// An invariant of vkshade broke: a bug.
    #[error("internal error (a bug in vkshade, please report it): {0}")]
    Internal(String),
}

impl Error {
    /// A mistake in a user's file, at `path`, `path:line` or `path:line:column`.
    pub fn input(where_: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Input { where_: where_.into(), message: message.into() }
    }

    /// A value given in code or on the command line is not valid.
    pub fn invalid(setting: Setting, message: impl Into<String>) -> Self {
        Error::Invalid { setting, message: message.into() }
    }

    /// The device cannot honour a setting.
    pub fn unsupported(setting: Setting, message: impl Into<String>) -> Self {
        Error::Unsupported { setting, message: message.into() }
    }

    /// The API used wrongly: a handle of another renderer, an engine's object that does not fit.
    pub fn misuse(what: &'static str, message: impl Into<String>) -> Self {
        Error::Misuse { what, message: message.into() }
    }

    /// A file-system failure on `path`.
    pub fn io(path: impl AsRef<std::path::Path>, error: std::io::Error) -> Self {
        Error::Io { path: path.as_ref().display().to_string(), error }
    }

    /// A failure of a tool's own output (`what`: "plot", "gallery"...).
    pub fn tool(what: &'static str, message: impl Into<String>) -> Self {
        Error::Tool { what, message: message.into() }
    }

    /// A broken invariant: a bug in vkshade.
    pub fn internal(message: impl Into<String>) -> Self {
        Error::Internal(message.into())
    }

    /// Maps a failed Vulkan call, naming device loss and memory exhaustion.
    pub fn vulkan(call: &'static str, result: vk::Result) -> Self {
        match result {
            vk::Result::ERROR_DEVICE_LOST => Error::DeviceLost { call },
            vk::Result::ERROR_OUT_OF_HOST_MEMORY => Error::OutOfMemory { call, kind: "host" },
            vk::Result::ERROR_OUT_OF_DEVICE_MEMORY => Error::OutOfMemory { call, kind: "device" },
            result => Error::Vulkan { call, result },
        }
    }

    /// The category of the failure.
    pub fn kind(&self) -> ErrorKind {
        match self {
            Error::Input { .. } | Error::Invalid { .. } => ErrorKind::Input,
            Error::Unsupported { .. } => ErrorKind::Unsupported,
            Error::Loader(_) | Error::NoDevice(_) | Error::NoValidationLayer => {
                ErrorKind::Environment
            }
            Error::DeviceLost { .. } => ErrorKind::DeviceLost,
            Error::Vulkan { .. } | Error::OutOfMemory { .. } | Error::Allocation { .. } => {
                ErrorKind::Device
            }
            Error::Io { .. } | Error::Image { .. } | Error::Tool { .. } => ErrorKind::FileSystem,
            Error::Misuse { .. } => ErrorKind::Misuse,
            Error::Internal(_) => ErrorKind::Internal,
        }
    }

    /// The setting an `Invalid` or `Unsupported` error concerns.
    pub fn setting(&self) -> Option<Setting> {
        match self {
            Error::Invalid { setting, .. } | Error::Unsupported { setting, .. } => Some(*setting),
            _ => None,
        }
    }
}

/// `.vk("vkCreateBuffer")?` on an ash result.
pub trait VkResultExt<T> {
    /// The result with a failure named by the Vulkan call that gave it.
    fn vk(self, call: &'static str) -> Result<T>;
}

impl<T> VkResultExt<T> for std::result::Result<T, vk::Result> {
    fn vk(self, call: &'static str) -> Result<T> {
        self.map_err(|result| Error::vulkan(call, result))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_error_has_a_category_and_settings_are_data() {
        let e = Error::unsupported(Setting::Samples, "8 samples are not supported");
        assert_eq!(e.kind(), ErrorKind::Unsupported);
        assert_eq!(e.setting(), Some(Setting::Samples));
        assert_eq!(e.to_string(), "samples: 8 samples are not supported");
        assert_eq!(Setting::Samples.scene_key(), Some("output.samples"));
        assert_eq!(Error::NoValidationLayer.kind(), ErrorKind::Environment);
        assert!(Error::internal("x").to_string().contains("a bug"));
        assert_eq!(
            Error::vulkan("vkQueueSubmit2", vk::Result::ERROR_DEVICE_LOST).kind(),
            ErrorKind::DeviceLost
        );
        assert_eq!(
            Error::vulkan("vkAllocateMemory", vk::Result::ERROR_OUT_OF_DEVICE_MEMORY).kind(),
            ErrorKind::Device
        );
        assert_eq!(Error::misuse("ticket", "another renderer's").kind(), ErrorKind::Misuse);
        assert_eq!(Error::input("a.toml:3", "bad").kind(), ErrorKind::Input);
    }
}
