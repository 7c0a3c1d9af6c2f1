//! Contact sheets: a title, then rows of tiles, each a render with a label and a line of
//! numbers under it. Pixels are copied into an RGB buffer and the text drawn over it with
//! plotters (the font comes from `bench::draw::load_font`).

use plotters::prelude::*;
use std::path::Path;

use vkshade::cpu::image_file::to_unorm8;
use vkshade::error::{Error, Result};
use vkshade::model::RenderedImage;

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
const LABEL: u32 = 36;

impl Sheet {
    pub fn new(title: impl Into<String>) -> Sheet {
        Sheet { title: title.into(), rows: Vec::new() }
    }

    pub fn row(&mut self, tiles: Vec<Tile>) {
        self.rows.push(tiles);
    }

    /// Where everything goes: the sheet is as wide as its tiles (a title too long for them is
    /// wrapped onto more lines), and each label and note is measured against its cell and cut
    /// with an ellipsis where it would run into the next one.
    pub fn layout(&self) -> Result<Layout> {
        let tile_w = self.rows.iter().flatten().map(|t| t.image.width).max().unwrap_or(1);
        let tile_h = self.rows.iter().flatten().map(|t| t.image.height).max().unwrap_or(1);
        let cols = self.rows.iter().map(Vec::len).max().unwrap_or(1) as u32;
        let content = PAD + cols * (tile_w + PAD);
        // At least room for a short title line on a sheet of one small tile.
        let width = content.max(240);
        let title_lines = wrap(&self.title, ("sans-serif", 18), width - 2 * PAD)?;
        let title_h = TITLE_LINE * title_lines.len() as u32 + 8;
        let height = title_h + self.rows.len() as u32 * (tile_h + LABEL + PAD) + PAD;
        let cell = tile_w + PAD / 2;
        let mut texts = Vec::new();
        for (r, row) in self.rows.iter().enumerate() {
            for (c, tile) in row.iter().enumerate() {
                let x = PAD + c as u32 * (tile_w + PAD);
                let y = title_h + r as u32 * (tile_h + LABEL + PAD) + tile_h;
                texts.push(Placed::fit(&tile.label, LABEL_FONT, x, y + 3, cell)?);
                texts.push(Placed::fit(&tile.note, NOTE_FONT, x, y + 19, cell)?);
            }
        }
        Ok(Layout { width, height, tile_w, tile_h, title_lines, title_h, texts })
    }

    /// The pixels of its tiles that the 8-bit sheet clips: a channel above 1 (the markers
    /// drawn over them are at most 1).
    pub fn clipped(&self) -> usize {
        let mut count = 0;
        for tile in self.rows.iter().flatten() {
            if let vkshade::model::Pixels::Float32(values) = &tile.image.pixels {
                count += values.chunks_exact(4).filter(|p| p[..3].iter().any(|&c| c > 1.0)).count();
            }
        }
        count
    }

    /// Writes the sheet as a PNG (atomically: a partial file is renamed into place).
    pub fn write(&self, path: &Path) -> Result<()> {
        let layout = self.layout()?;
        let (width, height) = (layout.width, layout.height);
        let mut buffer = vec![255u8; width as usize * height as usize * 3];
        for (r, row) in self.rows.iter().enumerate() {
            for (c, tile) in row.iter().enumerate() {
                let x0 = PAD + c as u32 * (layout.tile_w + PAD);
                let y0 = layout.title_h + r as u32 * (layout.tile_h + LABEL + PAD);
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
            for (i, line) in layout.title_lines.iter().enumerate() {
                let y = 6 + (i as u32 * TITLE_LINE) as i32;
                root.draw(&Text::new(line.clone(), (PAD as i32, y), title.clone()))
                    .map_err(|e| fail(e.to_string()))?;
            }
            for placed in &layout.texts {
                let colour = if placed.font == LABEL_FONT { BLACK } else { RGBColor(60, 60, 60) };
                let font = ("sans-serif", placed.font).into_font().color(&colour);
                root.draw(&Text::new(
                    placed.text.clone(),
                    (placed.x as i32, placed.y as i32),
                    font,
                ))
                .map_err(|e| fail(e.to_string()))?;
            }
            root.present().map_err(|e| fail(e.to_string()))?;
        }
        write_rgb(path, width, height, buffer)
    }
}

const TITLE_LINE: u32 = 22;
const LABEL_FONT: u32 = 13;
const NOTE_FONT: u32 = 12;

/// Where a sheet's parts go (`Sheet::layout`).
#[derive(Clone, Debug)]
pub struct Layout {
    pub width: u32,
    pub height: u32,
    pub tile_w: u32,
    pub tile_h: u32,
    pub title_lines: Vec<String>,
    pub title_h: u32,
    /// Every label and note, placed and fitted.
    pub texts: Vec<Placed>,
}

/// A line of text at (x, y), fitted to `room` pixels.
#[derive(Clone, Debug)]
pub struct Placed {
    pub text: String,
    pub font: u32,
    pub x: u32,
    pub y: u32,
    /// Its measured width.
    pub width: u32,
    /// The width it had to fit.
    pub room: u32,
}

fn measure(text: &str, size: u32) -> Result<u32> {
    ("sans-serif", size)
        .into_font()
        .box_size(text)
        .map(|(w, _)| w)
        .map_err(|e| Error::tool("gallery", format!("measuring text: {e:?}")))
}

impl Placed {
    /// `text` at (x, y), cut with an ellipsis to fit `room` pixels.
    fn fit(text: &str, font: u32, x: u32, y: u32, room: u32) -> Result<Placed> {
        let mut fitted = text.to_string();
        let mut width = measure(&fitted, font)?;
        if width > room {
            let mut chars: Vec<char> = text.chars().collect();
            loop {
                chars.pop();
                fitted = chars.iter().collect::<String>().trim_end().to_string() + "…";
                width = measure(&fitted, font)?;
                if width <= room || chars.is_empty() {
                    break;
                }
            }
        }
        Ok(Placed { text: fitted, font, x, y, width, room })
    }
}

/// `text` in lines no wider than `room` pixels, broken between words.
fn wrap(text: &str, (_, size): (&str, u32), room: u32) -> Result<Vec<String>> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        let candidate = if line.is_empty() { word.to_string() } else { format!("{line} {word}") };
        if !line.is_empty() && measure(&candidate, size)? > room {
            lines.push(std::mem::take(&mut line));
            line = word.to_string();
        } else {
            line = candidate;
        }
    }
    if !line.is_empty() {
        lines.push(line);
    }
    Ok(lines)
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
        legend_and_present(&mut chart, &root).map_err(fail)?;
    }
    write_rgb(path, width, height, buffer)
}

/// A chart's last steps: the key of its labelled series, boxed, and the drawing finished.
pub(crate) fn legend_and_present<'a, 'b: 'a>(
    chart: &mut ChartContext<
        'a,
        BitMapBackend<'b>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    root: &DrawingArea<BitMapBackend<'b>, plotters::coord::Shift>,
) -> std::result::Result<(), String> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 12))
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use vkshade::model::Pixels;

    fn tile(size: u32, label: &str) -> Tile {
        let image = RenderedImage {
            width: size,
            height: size,
            pixels: Pixels::Float32(vec![0.5; (4 * size * size) as usize]),
            depth: None,
        };
        Tile::new(image, label, "a note that is long enough to be cut at small tiles")
    }

    /// At three tile sizes: no label or note wider than its cell, the sheet as wide as its
    /// tiles (the title wrapped to them), every title line within the sheet.
    #[test]
    fn labels_fit_their_cells_and_sheets_fit_their_content() {
        crate::bench::draw::load_font().unwrap();
        for size in [32, 64, 192] {
            let mut sheet = Sheet::new(
                "A title long enough to need more than one line on a sheet of small tiles, surely",
            );
            sheet.row(vec![
                tile(size, "Flat, 12 segments"),
                tile(size, "Flat, 24 segments"),
                tile(size, "Gouraud, 48 segments"),
            ]);
            let layout = sheet.layout().unwrap();
            let content = PAD + 3 * (size + PAD);
            assert_eq!(layout.width, content.max(240), "tile {size}");
            for placed in &layout.texts {
                assert!(placed.width <= placed.room, "tile {size}: {placed:?}");
                assert!(placed.x + placed.width <= layout.width, "tile {size}: {placed:?}");
            }
            for line in &layout.title_lines {
                assert!(measure(line, 18).unwrap() <= layout.width - 2 * PAD, "{line}");
            }
            // Cut where needed, whole where there is room.
            let cut =
                layout.texts.iter().filter(|p| p.font == LABEL_FONT).any(|p| p.text.ends_with('…'));
            assert_eq!(cut, size < 192, "tile {size}: labels {:?}", layout.texts);
        }
    }
}
