//! Straight alpha (`Alpha::Straight`), made on the host from a frame rendered premultiplied:
//! each colour divided by its pixel's alpha after the readback.

use super::options::FrameSettings;
use crate::model::{Alpha, ColorFormat, Pixels};

/// Whether the frame's pixels are to be made straight from premultiplied.
pub(crate) fn straight(settings: &FrameSettings) -> bool {
    settings.transparent_background && settings.alpha == Alpha::Straight
}

/// `straighten` on pixels as bytes in `format` (RGBA8, or RGBA f32 little-endian).
pub(crate) fn straighten_bytes(format: ColorFormat, bytes: &mut [u8]) {
    match format {
        ColorFormat::Unorm8 => unpremultiply_unorm8(bytes),
        ColorFormat::Float32 => {
            for pixel in bytes.chunks_exact_mut(16) {
                let mut values = [0f32; 4];
                for (value, b) in values.iter_mut().zip(pixel.chunks_exact(4)) {
                    *value = f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
                }
                unpremultiply_f32(&mut values);
                for (value, b) in values.iter().zip(pixel.chunks_exact_mut(4)) {
                    b.copy_from_slice(&value.to_le_bytes());
                }
            }
        }
    }
}

/// Premultiplied to straight alpha, in place.
pub(crate) fn straighten(pixels: &mut Pixels) {
    match pixels {
        Pixels::Unorm8(bytes) => unpremultiply_unorm8(bytes),
        Pixels::Float32(values) => values.chunks_exact_mut(4).for_each(unpremultiply_f32),
    }
}

/// Premultiplied to straight alpha, 8-bit RGBA: each colour over alpha, rounded (a pixel with
/// alpha 0 or 255 stays as it is: (0, 0, 0, 0), or opaque).
fn unpremultiply_unorm8(pixels: &mut [u8]) {
    for pixel in pixels.chunks_exact_mut(4) {
        let alpha = u32::from(pixel[3]);
        if alpha == 0 || alpha == 255 {
            continue;
        }
        for value in &mut pixel[..3] {
            *value = ((u32::from(*value) * 255 + alpha / 2) / alpha).min(255) as u8;
        }
    }
}

/// Premultiplied to straight alpha, one float RGBA pixel (not clamped: a float target keeps
/// values over 1); alpha 0 stays (0, 0, 0, 0).
fn unpremultiply_f32(pixel: &mut [f32]) {
    let alpha = pixel[3];
    if alpha > 0.0 && alpha < 1.0 {
        for value in &mut pixel[..3] {
            *value /= alpha;
        }
    }
}
