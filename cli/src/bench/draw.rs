//! What every plot of the benchmark and the gallery draws with: the font, the PNG writer,
//! the log axes' ticks, and the sweep's panels (a scene at a size each). Below `report`,
//! `plot` and `dots`, which all take from it.

use std::path::Path;

use plotters::prelude::*;

use super::BenchReport;
use vkshade::error::{Error, Result};

/// Makes a system sans-serif font available to plotters (text needs one); Debian's
/// fonts-dejavu-core provides it.
pub(crate) fn load_font() -> Result<()> {
    static LOADED: std::sync::OnceLock<std::result::Result<(), String>> =
        std::sync::OnceLock::new();
    LOADED
        .get_or_init(|| {
            let candidates = [
                "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                "/usr/share/fonts/TTF/DejaVuSans.ttf",
                "/usr/share/fonts/dejavu/DejaVuSans.ttf",
                "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
            ];
            let bytes = candidates.iter().find_map(|p| std::fs::read(p).ok()).ok_or(
                "no DejaVu Sans font found (install the Debian package fonts-dejavu-core)",
            )?;
            let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
            plotters::style::register_font("sans-serif", FontStyle::Normal, bytes)
                .map_err(|_| "the font file is not a usable TrueType font".to_string())
        })
        .clone()
        .map_err(|e| Error::tool("plot", e))
}

/// An RGB buffer drawn in memory, encoded with the image crate the project already uses,
/// through a temporary file: a plot is written whole or not at all.
pub fn save_png(buffer: Vec<u8>, (width, height): (u32, u32), path: &Path) -> Result<()> {
    let plot_error = |e: String| Error::tool("plot", format!("{}: {e}", path.display()));
    let image = image::RgbImage::from_raw(width, height, buffer)
        .ok_or_else(|| plot_error("buffer size".into()))?;
    let temporary = path.with_extension("png.partial");
    image
        .save_with_format(&temporary, image::ImageFormat::Png)
        .map_err(|e| plot_error(e.to_string()))?;
    std::fs::rename(&temporary, path).map_err(|e| Error::io(path, e))
}

/// The ticks 1, 2 and 5 times every power of ten within `lo..=hi`, each with its label
/// written from its digits (`0.002`, `50`), never from a rounded float.
pub fn log_ticks(lo: f64, hi: f64) -> Vec<(f64, String)> {
    let mut ticks = Vec::new();
    if !(lo > 0.0 && hi >= lo && hi.is_finite()) {
        return ticks;
    }
    let (first, last) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    for k in first..=last {
        for m in [1u32, 2, 5] {
            let value = f64::from(m) * 10f64.powi(k);
            if value >= lo && value <= hi {
                let label = match k {
                    k if k >= 0 => format!("{m}{}", "0".repeat(k as usize)),
                    k => format!("0.{}{m}", "0".repeat((-k - 1) as usize)),
                };
                ticks.push((value, label));
            }
        }
    }
    ticks
}

pub(crate) fn groups(report: &BenchReport) -> Vec<(String, u32, u32)> {
    let mut groups: Vec<(String, u32, u32)> = Vec::new();
    for p in &report.points {
        let key = (p.scene.clone(), p.width, p.height);
        if !groups.contains(&key) {
            groups.push(key);
        }
    }
    groups
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_cover_every_decade_with_exact_labels() {
        let ticks = log_ticks(0.0015, 30.0);
        let labels: Vec<&str> = ticks.iter().map(|t| t.1.as_str()).collect();
        assert_eq!(
            labels,
            [
                "0.002", "0.005", "0.01", "0.02", "0.05", "0.1", "0.2", "0.5", "1", "2", "5", "10",
                "20"
            ]
        );
        assert!(log_ticks(0.0, 1.0).is_empty() && log_ticks(2.0, 1.0).is_empty());
    }
}
