//! What one render asks for: the size, samples, camera and shading of a render (the scene's
//! own, overridable one by one), the colour format of its target, and what it reads back.
//! Plain data, shared by the GPU renderer and the CPU reference; how the GPU renders it is
//! `gpu::options::RenderOptions`.

use glam::DVec3;

use super::scene::{Alpha, Camera, Scene, Shading};

/// The colour target's format follows the output: 8-bit UNORM for PNG, 32-bit float for EXR.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ColorFormat {
    /// 8-bit UNORM RGBA (PNG).
    Unorm8,
    /// 32-bit float RGBA (EXR).
    Float32,
}

impl ColorFormat {
    /// Bytes of one RGBA pixel.
    pub fn bytes_per_pixel(self) -> u64 {
        match self {
            ColorFormat::Unorm8 => 4,
            ColorFormat::Float32 => 16,
        }
    }
}

/// What one render call draws: the scene's own settings, overridable one by one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// MSAA samples per pixel.
    pub samples: u32,
    /// The colour where nothing covers a pixel.
    pub background: DVec3,
    /// The view.
    pub camera: Camera,
    /// The variant, specular model, interpolation, culling and two-sidedness.
    pub shading: Shading,
    /// The colour target's format.
    pub format: ColorFormat,
    /// Alpha 0 where no object covers the pixel (with MSAA, the covered share of its
    /// samples), 1 where one does; false: alpha 1 everywhere. From `output.transparent_background`.
    pub transparent_background: bool,
    /// With a transparent background, the colour of a partly covered pixel (`Alpha`). From
    /// `output.alpha`.
    pub alpha: Alpha,
    /// Also read back each pixel's depth (`RenderedImage::depth`): the view-space distance
    /// along the camera's axis to the nearest surface, `camera.far` where none covers it.
    pub depth: bool,
}

impl RenderSettings {
    /// The scene's own settings, with the colour target `format`.
    pub fn new(scene: &Scene, format: ColorFormat) -> Self {
        RenderSettings {
            width: scene.output.width,
            height: scene.output.height,
            samples: scene.output.samples,
            background: scene.output.background,
            camera: scene.camera,
            shading: scene.shading,
            format,
            transparent_background: scene.output.transparent_background,
            alpha: scene.output.alpha,
            depth: false,
        }
    }
}
