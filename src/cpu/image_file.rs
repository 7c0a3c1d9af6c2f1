//! Writing images: PNG (8-bit RGBA, round(255 * clamp(I, 0, 1)), no sRGB encoding) or OpenEXR
//! (32-bit float linear RGBA, unclamped), chosen by the file's extension. The image goes to a
//! temporary file beside the target and is renamed over it only when complete, so a failure
//! never leaves a half-written image, and an existing file is untouched on failure.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::model::{ColorFormat, Pixels, RenderedImage};

/// Which file format an output path asks for, by its extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputKind {
    /// `.png`: 8-bit RGBA, clamped.
    Png,
    /// `.exr`: 32-bit float RGBA (and Z where depth was read back), unclamped.
    Exr,
}

impl OutputKind {
    /// The kind `path` names by its extension; an error naming the path for any other.
    pub fn from_path(path: &Path) -> Result<OutputKind> {
        let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
        match extension.as_deref() {
            Some("png") => Ok(OutputKind::Png),
            Some("exr") => Ok(OutputKind::Exr),
            _ => Err(Error::input(
                path.display().to_string(),
                "the output file must end in .png or .exr",
            )),
        }
    }

    /// The colour target format that serves this output without a conversion.
    pub fn color_format(self) -> ColorFormat {
        match self {
            OutputKind::Png => ColorFormat::Unorm8,
            OutputKind::Exr => ColorFormat::Float32,
        }
    }
}

/// round(255 * clamp(I, 0, 1)); NaN, which the renderer never writes, would become 0.
pub fn to_unorm8(value: f32) -> u8 {
    (value.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// Writes `image` to `path` (PNG or EXR by the extension) through a temporary file renamed over
/// it only when complete: a failure leaves no partial file and an existing one untouched.
pub fn write_image(path: &Path, image: &RenderedImage) -> Result<()> {
    let kind = OutputKind::from_path(path)?;
    let temporary = temporary_path(path);
    let written = match kind {
        OutputKind::Png => {
            let bytes = match &image.pixels {
                Pixels::Unorm8(bytes) => bytes.clone(),
                Pixels::Float32(values) => values.iter().map(|&v| to_unorm8(v)).collect(),
            };
            image::RgbaImage::from_raw(image.width, image.height, bytes)
                .ok_or_else(|| {
                    Error::input(
                        path.display().to_string(),
                        "pixel buffer does not match the image size",
                    )
                })?
                .save_with_format(&temporary, image::ImageFormat::Png)
        }
        OutputKind::Exr if image.depth.is_some() => {
            return write_exr_with_depth(path, &temporary, image);
        }
        OutputKind::Exr => {
            let values = match &image.pixels {
                Pixels::Float32(values) => values.clone(),
                Pixels::Unorm8(bytes) => bytes.iter().map(|&b| b as f32 / 255.0).collect(),
            };
            image::Rgba32FImage::from_raw(image.width, image.height, values)
                .ok_or_else(|| {
                    Error::input(
                        path.display().to_string(),
                        "pixel buffer does not match the image size",
                    )
                })?
                .save_with_format(&temporary, image::ImageFormat::OpenExr)
        }
    };
    if let Err(error) = written {
        let _ = std::fs::remove_file(&temporary);
        return Err(Error::Image { path: path.display().to_string(), error });
    }
    std::fs::rename(&temporary, path).map_err(|e| {
        let _ = std::fs::remove_file(&temporary);
        Error::io(path, e)
    })
}

/// An EXR with R, G, B, A and a Z channel (the view-space depth), 32-bit float, through the
/// temporary file like every image.
fn write_exr_with_depth(path: &Path, temporary: &Path, image: &RenderedImage) -> Result<()> {
    use exr::prelude::{
        AnyChannel, AnyChannels, Encoding, FlatSamples, Image, Layer, LayerAttributes, SmallVec,
        WritableImage,
    };
    let values: Vec<f32> = match &image.pixels {
        Pixels::Float32(values) => values.clone(),
        Pixels::Unorm8(bytes) => bytes.iter().map(|&b| b as f32 / 255.0).collect(),
    };
    let pixels = image.width as usize * image.height as usize;
    let depth = image.depth.clone().unwrap_or_default();
    if values.len() != 4 * pixels || depth.len() != pixels {
        return Err(Error::input(
            path.display().to_string(),
            "pixel buffer does not match the image size",
        ));
    }
    let channel = |c: usize| values.iter().skip(c).step_by(4).copied().collect::<Vec<f32>>();
    let list: SmallVec<[AnyChannel<FlatSamples>; 4]> = SmallVec::from_vec(vec![
        AnyChannel::new("R", FlatSamples::F32(channel(0))),
        AnyChannel::new("G", FlatSamples::F32(channel(1))),
        AnyChannel::new("B", FlatSamples::F32(channel(2))),
        AnyChannel::new("A", FlatSamples::F32(channel(3))),
        AnyChannel::new("Z", FlatSamples::F32(depth)),
    ]);
    let layer = Layer::new(
        (image.width as usize, image.height as usize),
        LayerAttributes::default(),
        Encoding::SMALL_LOSSLESS,
        AnyChannels::sort(list),
    );
    let written = Image::from_layer(layer).write().to_file(temporary);
    if let Err(error) = written {
        let _ = std::fs::remove_file(temporary);
        return Err(Error::input(
            path.display().to_string(),
            format!("cannot write the image: {error}"),
        ));
    }
    std::fs::rename(temporary, path).map_err(|e| {
        let _ = std::fs::remove_file(temporary);
        Error::io(path, e)
    })
}

/// Reads a PNG or EXR (any format the image crate knows) as linear float RGBA; 8-bit
/// values become value / 255.
pub fn read_image(path: &Path) -> Result<RenderedImage> {
    let image = image::open(path).map_err(|source| match source {
        image::ImageError::IoError(e) => Error::io(path, e),
        other => {
            Error::input(path.display().to_string(), format!("cannot read the image: {other}"))
        }
    })?;
    let image = image.to_rgba32f();
    Ok(RenderedImage {
        width: image.width(),
        height: image.height(),
        pixels: Pixels::Float32(image.into_raw()),
        depth: None,
    })
}

fn temporary_path(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!(".{name}.{}.partial", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unorm_conversion_is_the_contracts() {
        assert_eq!(to_unorm8(-1.0), 0);
        assert_eq!(to_unorm8(0.5), 128);
        assert_eq!(to_unorm8(0.5 / 255.0), 1);
        assert_eq!(to_unorm8(7.0), 255);
        assert_eq!(to_unorm8(f32::NAN), 0);
    }

    #[test]
    fn kind_follows_the_extension() {
        assert_eq!(OutputKind::from_path(Path::new("a/b.PNG")).unwrap(), OutputKind::Png);
        assert_eq!(
            OutputKind::from_path(Path::new("b.exr")).unwrap().color_format(),
            ColorFormat::Float32
        );
        assert!(OutputKind::from_path(Path::new("b.jpg"))
            .unwrap_err()
            .to_string()
            .contains(".png or .exr"));
    }

    #[test]
    fn writes_and_reads_back_both_formats() {
        let dir = std::env::temp_dir().join(format!("vkshade-output-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let image = RenderedImage {
            width: 2,
            height: 1,
            pixels: Pixels::Float32(vec![0.25, 2.0, -1.0, 1.0, 0.0, 0.5, 1.0, 1.0]),
            depth: None,
        };
        let png = dir.join("t.png");
        write_image(&png, &image).unwrap();
        let read = image::open(&png).unwrap().to_rgba8();
        assert_eq!(read.get_pixel(0, 0).0, [64, 255, 0, 255]);
        let exr = dir.join("t.exr");
        write_image(&exr, &image).unwrap();
        let read = image::open(&exr).unwrap().to_rgba32f();
        assert_eq!(read.get_pixel(0, 0).0, [0.25, 2.0, -1.0, 1.0]);
        // Nothing partial is left behind.
        let leftovers = std::fs::read_dir(&dir)
            .unwrap()
            .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().ends_with(".partial"))
            .count();
        assert_eq!(leftovers, 0);
    }
}
