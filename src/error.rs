//! The one error type of the library and its `Result` alias.
//!
//! Input mistakes carry the file and the key or line so that the command line can print them
//! as one line; Vulkan failures carry the name of the call, with device loss and memory
//! exhaustion as their own variants.

use ash::vk;

pub type Result<T, E = Error> = std::result::Result<T, E>;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A mistake in a user's file: `where_` is `path`, `path:line` or `path:line:column`.
    #[error("{where_}: {message}")]
    Input { where_: String, message: String },

    /// A setting that the device or the library cannot honour (`key` names it).
    #[error("{key}: {message}")]
    Setting { key: String, message: String },

    // The causes are part of the message, not `source`s, so that a chain printer does not
    // repeat them.
    #[error("{path}: {error}")]
    Io { path: String, error: std::io::Error },

    #[error("{path}: cannot write the image: {error}")]
    Image { path: String, error: image::ImageError },

    #[error("cannot load the Vulkan loader (install the Debian package libvulkan1): {0}")]
    Loader(String),

    #[error("no usable Vulkan device: {0}")]
    NoDevice(String),

    #[error("{call} failed: {result}")]
    Vulkan { call: &'static str, result: vk::Result },

    #[error("the Vulkan device was lost during {call}")]
    DeviceLost { call: &'static str },

    #[error("out of {kind} memory during {call}")]
    OutOfMemory { call: &'static str, kind: &'static str },

    #[error("GPU memory for `{name}` ({size} bytes): {message}")]
    Allocation { name: String, size: u64, message: String },
}

impl Error {
    pub fn input(where_: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Input { where_: where_.into(), message: message.into() }
    }

    pub fn setting(key: impl Into<String>, message: impl Into<String>) -> Self {
        Error::Setting { key: key.into(), message: message.into() }
    }

    pub fn io(path: impl AsRef<std::path::Path>, error: std::io::Error) -> Self {
        Error::Io { path: path.as_ref().display().to_string(), error }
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
}

/// `.vk("vkCreateBuffer")?` on an ash result.
pub trait VkResultExt<T> {
    fn vk(self, call: &'static str) -> Result<T>;
}

impl<T> VkResultExt<T> for std::result::Result<T, vk::Result> {
    fn vk(self, call: &'static str) -> Result<T> {
        self.map_err(|result| Error::vulkan(call, result))
    }
}
