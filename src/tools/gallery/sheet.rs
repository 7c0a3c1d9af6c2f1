//! Contact sheets: a title, then rows of tiles, each a render with a label and a line of
//! numbers under it. Pixels are copied into an RGB buffer and the text drawn over it with
//! plotters (the font comes from `bench::report::load_font`).

use plotters::prelude::*;
use std::path::Path;

use crate::cpu::image_file::to_unorm8;
use crate::error::{Error, Result};
use crate::model::RenderedImage;

pub struct Tile {
    pub image: RenderedImage,
    pub label: String,
    pub note: String,
}

impl Tile {
    pub fn new(image: RenderedImage, label: impl Into<String>, note: impl Into<String>) -> Tile {
        Tile { image, label: label.into(), note: note.into() }
    }
}

pub struct Sheet {
    pub title: String,
    pub rows: Vec<Vec<Tile>>,
}

const PAD: u32 = 8;
const TITLE: u32 = 30;
const LABEL: u32 = 36;

impl Sheet {
    pub fn new(title: impl Into<String>) -> Sheet {
        Sheet { title: title.into(), rows: Vec::new() }
    }

    pub fn row(&mut self, tiles: Vec<Tile>) {
        self.rows.push(tiles);
    }

    /// Writes the sheet as a PNG (atomically: a partial file is renamed into place).
    pub fn write(&self, path: &Path) -> Result<()> {
        let tile_w = self.rows.iter().flatten().map(|t| t.image.width).max().unwrap_or(1);
        let tile_h = self.rows.iter().flatten().map(|t| t.image.height).max().unwrap_or(1);
        let cols = self.rows.iter().map(Vec::len).max().unwrap_or(1) as u32;
        // Wide enough for the title (about 10 pixels a character at 18 points).
        let title_width = 2 * PAD + 10 * self.title.chars().count() as u32;
        let width = (PAD + cols * (tile_w + PAD)).max(title_width);
        let height = TITLE + self.rows.len() as u32 * (tile_h + LABEL + PAD) + PAD;
        let mut buffer = vec![255u8; width as usize * height as usize * 3];
        for (r, row) in self.rows.iter().enumerate() {
            for (c, tile) in row.iter().enumerate() {
                let x0 = PAD + c as u32 * (tile_w + PAD);
                let y0 = TITLE + r as u32 * (tile_h + LABEL + PAD);
                for y in 0..tile.image.height {
                    for x in 0..tile.image.width {
                        let p = tile.image.pixel(x, y);
                        let i = 3 * ((y0 + y) as usize * width as usize + (x0 + x) as usize);
                        for k in 0..3 {
                            buffer[i + k] = to_unorm8(p[k]);
                        }
                    }
                }
            }
        }
        let fail = |e: String| Error::tool("gallery", format!("{}: {e}", path.display()));
        {
            let root = BitMapBackend::with_buffer(&mut buffer, (width, height)).into_drawing_area();
            let title = ("sans-serif", 18).into_font().color(&BLACK);
            root.draw(&Text::new(self.title.clone(), (PAD as i32, 6), title))
                .map_err(|e| fail(e.to_string()))?;
            let label = ("sans-serif", 13).into_font().color(&BLACK);
            let note = ("sans-serif", 12).into_font().color(&RGBColor(60, 60, 60));
            for (r, row) in self.rows.iter().enumerate() {
                for (c, tile) in row.iter().enumerate() {
                    let x = (PAD + c as u32 * (tile_w + PAD)) as i32;
                    let y = (TITLE + r as u32 * (tile_h + LABEL + PAD) + tile_h) as i32;
                    root.draw(&Text::new(tile.label.clone(), (x, y + 3), label.clone()))
                        .map_err(|e| fail(e.to_string()))?;
                    root.draw(&Text::new(tile.note.clone(), (x, y + 19), note.clone()))
                        .map_err(|e| fail(e.to_string()))?;
                }
            }
            root.present().map_err(|e| fail(e.to_string()))?;
        }
        write_rgb(path, width, height, buffer)
    }
}

pub(crate) fn write_rgb(path: &Path, width: u32, height: u32, buffer: Vec<u8>) -> Result<()> {
    let fail = |e: String| Error::tool("gallery", format!("{}: {e}", path.display()));
    let image = image::RgbImage::from_raw(width, height, buffer)
        .ok_or_else(|| fail("buffer size".into()))?;
    let temporary = path.with_extension("png.partial");
    image.save_with_format(&temporary, image::ImageFormat::Png).map_err(|e| fail(e.to_string()))?;
    std::fs::rename(&temporary, path).map_err(|e| Error::io(path, e))
}

/// A line plot of profiles (name, colour, values along x) into `path`.
pub fn plot_profiles(
    path: &Path,
    title: &str,
    x_label: &str,
    series: &[(&str, RGBColor, Vec<f64>)],
) -> Result<()> {
    let (width, height) = (720u32, 360u32);
    let fail = |e: String| Error::tool("gallery", format!("{}: {e}", path.display()));
    let mut buffer = vec![255u8; width as usize * height as usize * 3];
    let n = series.iter().map(|s| s.2.len()).max().unwrap_or(1).max(2);
    let top = series.iter().flat_map(|s| s.2.iter().copied()).fold(0.0f64, f64::max).max(1e-3);
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (width, height)).into_drawing_area();
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(52)
            .build_cartesian_2d(0.0..(n - 1) as f64, 0.0..top * 1.1)
            .map_err(|e| fail(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc("luminance")
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| fail(e.to_string()))?;
        for (name, color, values) in series {
            let c = *color;
            chart
                .draw_series(LineSeries::new(
                    values.iter().enumerate().map(|(i, &v)| (i as f64, v)),
                    c.stroke_width(2),
                ))
                .map_err(|e| fail(e.to_string()))?
                .label(*name)
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 16, y)], c.stroke_width(2)));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 12))
            .draw()
            .map_err(|e| fail(e.to_string()))?;
        root.present().map_err(|e| fail(e.to_string()))?;
    }
    write_rgb(path, width, height, buffer)
}
