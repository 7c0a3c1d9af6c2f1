//! Image metrics for `vkshade diff` and the benchmark: how far a rendering is from the truth.
//!
//! All on linear RGB as stored (8-bit images read as value / 255): RMSE and PSNR (peak 1),
//! the worst channel error and where, the fraction of pixels with a channel off by more than a
//! threshold, coverage mismatch (pixels that are background in one image and not in the
//! other), and the error of the brightest highlight, which is what Gouraud shading loses when
//! a highlight falls inside a triangle.

use glam::DVec3;

use crate::error::{Error, Result, Setting};
use crate::model::RenderedImage;

/// One 8-bit step: the default threshold.
pub const DEFAULT_THRESHOLD: f64 = 1.0 / 255.0;

/// A pixel within this of the background colour (in every channel) counts as background.
pub const BACKGROUND_TOLERANCE: f64 = 0.5 / 255.0 + 1e-6;

/// The brightest highlight: its peak luminance in the reference and in the test image.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Highlight {
    /// The brightest luminance in the reference, and where.
    pub reference_peak: f64,
    /// Where the reference's peak is.
    pub reference_at: (u32, u32),
    /// The brightest luminance anywhere in the test image.
    pub test_peak: f64,
    /// test_peak - reference_peak (negative: the highlight was lost or dimmed).
    pub error: f64,
    /// |error| / reference_peak.
    pub relative: f64,
}

/// How far an image is from its reference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Metrics {
    /// Pixels compared.
    pub pixels: usize,
    /// Root-mean-square error over every channel of every pixel.
    pub rmse: f64,
    /// 10 log10(1 / MSE); infinite for identical images.
    pub psnr: f64,
    /// The largest channel difference.
    pub worst: f64,
    /// Where it is.
    pub worst_at: (u32, u32),
    /// The threshold the share of pixels beyond is counted for.
    pub threshold: f64,
    /// Fraction of pixels with some channel off by more than `threshold`.
    pub beyond: f64,
    /// Fraction of pixels that are background in exactly one of the two images.
    pub coverage_mismatch: f64,
    /// The brightest highlight's error.
    pub highlight: Highlight,
}

fn rgb(image: &RenderedImage, x: u32, y: u32) -> DVec3 {
    let p = image.pixel(x, y);
    DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)
}

/// Rec. 709 luminance of linear RGB.
pub fn luminance(c: DVec3) -> f64 {
    0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z
}

/// `test` against `reference`, with the default threshold. `background` (None: the
/// reference's top-left pixel) decides what counts as covered.
pub fn compare(
    test: &RenderedImage,
    reference: &RenderedImage,
    background: Option<DVec3>,
) -> Result<Metrics> {
    compare_with(test, reference, background, DEFAULT_THRESHOLD)
}

/// `compare` with an explicit background (the colour that counts as uncovered) and threshold.
pub fn compare_with(
    test: &RenderedImage,
    reference: &RenderedImage,
    background: Option<DVec3>,
    threshold: f64,
) -> Result<Metrics> {
    if (test.width, test.height) != (reference.width, reference.height) {
        return Err(Error::invalid(
            Setting::ImageSize,
            format!(
                "the images differ in size: {}x{} and {}x{}",
                test.width, test.height, reference.width, reference.height
            ),
        ));
    }
    let background = background.unwrap_or_else(|| rgb(reference, 0, 0));
    // Half an 8-bit step, so that an 8-bit image's rounded background still counts as one.
    let is_background = |c: DVec3| (c - background).abs().max_element() <= BACKGROUND_TOLERANCE;
    let (mut sum, mut worst, mut worst_at, mut beyond, mut mismatch) =
        (0.0, 0.0, (0, 0), 0usize, 0usize);
    let (mut reference_peak, mut reference_at, mut test_peak) =
        (f64::NEG_INFINITY, (0, 0), f64::NEG_INFINITY);
    for y in 0..reference.height {
        for x in 0..reference.width {
            let (a, b) = (rgb(test, x, y), rgb(reference, x, y));
            let e = (a - b).abs();
            sum += e.length_squared();
            if e.max_element() > worst {
                worst = e.max_element();
                worst_at = (x, y);
            }
            if e.max_element() > threshold {
                beyond += 1;
            }
            if is_background(a) != is_background(b) {
                mismatch += 1;
            }
            if luminance(b) > reference_peak {
                reference_peak = luminance(b);
                reference_at = (x, y);
            }
            test_peak = test_peak.max(luminance(a));
        }
    }
    let pixels = reference.width as usize * reference.height as usize;
    let mse = sum / (3 * pixels) as f64;
    let error = test_peak - reference_peak;
    Ok(Metrics {
        pixels,
        rmse: mse.sqrt(),
        psnr: if mse == 0.0 { f64::INFINITY } else { 10.0 * (1.0 / mse).log10() },
        worst,
        worst_at,
        threshold,
        beyond: beyond as f64 / pixels as f64,
        coverage_mismatch: mismatch as f64 / pixels as f64,
        highlight: Highlight {
            reference_peak,
            reference_at,
            test_peak,
            error,
            relative: if reference_peak > 0.0 { error.abs() / reference_peak } else { error.abs() },
        },
    })
}

/// |test - reference| x `gain`, as an 8-bit image, for looking at where the error is.
pub fn difference_image(
    test: &RenderedImage,
    reference: &RenderedImage,
    gain: f64,
) -> RenderedImage {
    let mut bytes = Vec::with_capacity(reference.width as usize * reference.height as usize * 4);
    for y in 0..reference.height {
        for x in 0..reference.width {
            let e = ((rgb(test, x, y) - rgb(reference, x, y)).abs() * gain).min(DVec3::ONE);
            bytes.extend([e.x, e.y, e.z].map(|v| (v * 255.0).round() as u8));
            bytes.push(255);
        }
    }
    RenderedImage {
        width: reference.width,
        height: reference.height,
        pixels: crate::model::Pixels::Unorm8(bytes),
        depth: None,
    }
}

impl std::fmt::Display for Metrics {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        let h = &self.highlight;
        writeln!(f, "pixels            {}", self.pixels)?;
        writeln!(f, "RMSE              {:.6}", self.rmse)?;
        writeln!(f, "PSNR              {:.2} dB", self.psnr)?;
        writeln!(
            f,
            "worst pixel       {:.6} at ({}, {})",
            self.worst, self.worst_at.0, self.worst_at.1
        )?;
        writeln!(f, "beyond {:.5}     {:.4}% of pixels", self.threshold, 100.0 * self.beyond)?;
        writeln!(f, "coverage mismatch {:.4}% of pixels", 100.0 * self.coverage_mismatch)?;
        write!(
            f,
            "highlight         peak {:.5} against {:.5} at ({}, {}): {:+.5} ({:.2}%)",
            h.test_peak,
            h.reference_peak,
            h.reference_at.0,
            h.reference_at.1,
            h.error,
            100.0 * h.relative
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Pixels;

    fn image(width: u32, height: u32, f: impl Fn(u32, u32) -> f32) -> RenderedImage {
        let mut pixels = Vec::new();
        for y in 0..height {
            for x in 0..width {
                let v = f(x, y);
                pixels.extend([v, v, v, 1.0]);
            }
        }
        RenderedImage { width, height, pixels: Pixels::Float32(pixels), depth: None }
    }

    #[test]
    fn identical_images() {
        let a = image(8, 8, |x, y| (x + y) as f32 / 20.0);
        let m = compare(&a, &a, Some(DVec3::ZERO)).unwrap();
        assert_eq!(
            (m.rmse, m.worst, m.beyond, m.coverage_mismatch, m.highlight.error),
            (0.0, 0.0, 0.0, 0.0, 0.0)
        );
        assert!(m.psnr.is_infinite());
    }

    #[test]
    fn one_pixel_change() {
        let a = image(10, 10, |_, _| 0.5);
        let b = image(10, 10, |x, y| if (x, y) == (3, 7) { 0.6 } else { 0.5 });
        let m = compare(&b, &a, Some(DVec3::ZERO)).unwrap();
        assert!((m.worst - 0.1).abs() < 1e-6 && m.worst_at == (3, 7));
        assert!((m.rmse - (0.01f64 / 100.0).sqrt()).abs() < 1e-6, "{}", m.rmse);
        assert!((m.psnr - 40.0).abs() < 1e-3, "{}", m.psnr);
        assert_eq!(m.beyond, 0.01);
    }

    #[test]
    fn shifted_edge_shows_as_coverage_mismatch() {
        let a = image(10, 4, |x, _| if x < 5 { 0.8 } else { 0.0 });
        let b = image(10, 4, |x, _| if x < 6 { 0.8 } else { 0.0 });
        let m = compare(&b, &a, None).unwrap();
        assert!((m.coverage_mismatch - 0.1).abs() < 1e-12);
        assert!((m.worst - 0.8).abs() < 1e-6 && m.worst_at.0 == 5);
    }

    #[test]
    fn lost_highlight() {
        let reference = image(9, 9, |x, y| if (x, y) == (4, 4) { 1.0 } else { 0.4 });
        let gouraud = image(9, 9, |_, _| 0.42);
        let m = compare(&gouraud, &reference, Some(DVec3::ZERO)).unwrap();
        assert_eq!(m.highlight.reference_at, (4, 4));
        assert!((m.highlight.error + 0.58).abs() < 1e-6, "{}", m.highlight.error);
        assert!((m.highlight.relative - 0.58).abs() < 1e-6);
        assert!(m.to_string().contains("-0.58"));
    }

    #[test]
    fn sizes_must_match() {
        assert!(compare(&image(2, 2, |_, _| 0.0), &image(3, 2, |_, _| 0.0), None).is_err());
    }
}
