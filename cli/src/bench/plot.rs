//! `bench.png`: per scene and size, RMSE against time on log axes, each with a labelled tick
//! at 1, 2 and 5 of every decade the data spans; each point with its time's 95 % interval
//! as an error bar and its tessellation beside it; colour the variant, a circle Phong's
//! specular and a triangle Blinn's, hollow with MSAA; the Pareto front drawn; noisy medians
//! crossed.

use std::path::Path;

use plotters::prelude::*;

use super::draw::{groups, load_font, log_ticks};
use super::{BenchReport, Point};
use vkshade::error::{Error, Result};
use vkshade::model::scene::{ShadingModel, SpecularModel};

fn color(model: ShadingModel) -> RGBColor {
    match model {
        ShadingModel::Flat => RGBColor(214, 39, 40),
        ShadingModel::Gouraud => RGBColor(44, 160, 44),
        ShadingModel::Phong => RGBColor(31, 119, 180),
    }
}

/// Widens `lo..hi` about its geometric middle to at least a factor of 10.
fn at_least_a_decade(lo: f64, hi: f64) -> (f64, f64) {
    if hi >= 10.0 * lo {
        return (lo, hi);
    }
    let middle = (lo * hi).sqrt();
    (middle / 10f64.sqrt(), middle * 10f64.sqrt())
}

/// The time a point is drawn at and its 95 % interval: GPU time where measured, else wall.
fn time(p: &Point) -> (f64, f64, f64) {
    let t = p.gpu.unwrap_or(p.wall);
    (t.median, t.low, t.high)
}

fn at(p: &Point) -> (f64, f64) {
    (time(p).0, p.rmse.max(1e-5))
}

pub fn plot(report: &BenchReport, path: &Path) -> Result<()> {
    load_font()?;
    let groups = groups(report);
    if groups.is_empty() {
        return Err(Error::tool("plot", "no points to plot"));
    }
    let cols = groups.len().min(2);
    let rows = groups.len().div_ceil(cols);
    let plot_error = |e: String| Error::tool("plot", format!("{}: {e}", path.display()));
    let (width, height) = (820 * cols as u32, 600 * rows as u32);
    // Drawn into memory and encoded with the image crate the project already uses.
    let mut buffer = vec![0u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_error(e.to_string()))?;
        for (panel, (scene, width, height)) in root.split_evenly((rows, cols)).iter().zip(&groups) {
            let points: Vec<&Point> = report
                .points
                .iter()
                .filter(|p| &p.scene == scene && (p.width, p.height) == (*width, *height))
                .collect();
            panel_of(panel, &points, &format!("{scene} at {width}x{height}: error against time"))
                .map_err(plot_error)?;
        }
        root.present().map_err(|e| plot_error(e.to_string()))?;
    }
    super::draw::save_png(buffer, (width, height), path)
}

fn panel_of<DB: DrawingBackend>(
    panel: &DrawingArea<DB, plotters::coord::Shift>,
    points: &[&Point],
    caption: &str,
) -> std::result::Result<(), String> {
    let error = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    // The key beside the chart, never over a point.
    let (area, key) = panel.split_horizontally(panel.dim_in_pixel().0.saturating_sub(180));
    draw_key(&key, points.iter().any(|p| p.wall.noisy())).map_err(error)?;
    let panel = &area;
    let (mut t0, mut t1, mut e0, mut e1) = (f64::INFINITY, 0.0f64, f64::INFINITY, 0.0f64);
    for p in points {
        let (_, low, high) = time(p);
        (t0, t1) = (t0.min(low), t1.max(high));
        (e0, e1) = (e0.min(at(p).1), e1.max(at(p).1));
    }
    let (t0, t1) = at_least_a_decade(t0 / 1.25, t1 * 1.25);
    let (e0, e1) = at_least_a_decade(e0 / 1.25, e1 * 1.25);
    let ticks = |lo, hi| log_ticks(lo, hi).into_iter().map(|t| t.0).collect::<Vec<_>>();
    let label =
        |v: &f64| log_ticks(*v * 0.999, *v * 1.001).first().map_or(String::new(), |t| t.1.clone());
    let mut chart = ChartBuilder::on(panel)
        .caption(caption, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(64)
        .build_cartesian_2d(
            (t0..t1).log_scale().with_key_points(ticks(t0, t1)),
            (e0..e1).log_scale().with_key_points(ticks(e0, e1)),
        )
        .map_err(error)?;
    chart
        .configure_mesh()
        .x_desc("time per frame, ms (log; bars: the median's 95% interval)")
        .y_desc("RMSE against the truth (log)")
        .x_label_formatter(&label)
        .y_label_formatter(&label)
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(error)?;
    let mut front: Vec<(f64, f64)> = points.iter().filter(|p| p.pareto).map(|p| at(p)).collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    chart.draw_series(LineSeries::new(front, BLACK.stroke_width(2))).map_err(error)?;
    // The intervals first, under the markers.
    chart
        .draw_series(points.iter().map(|p| {
            let (_, low, high) = time(p);
            let y = at(p).1;
            PathElement::new([(low, y), (high, y)], color(p.model).mix(0.6).stroke_width(1))
        }))
        .map_err(error)?;
    for model in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
        let c = color(model);
        for specular in [SpecularModel::Phong, SpecularModel::Blinn] {
            let mine: Vec<&&Point> =
                points.iter().filter(|p| p.model == model && p.specular == specular).collect();
            if mine.is_empty() {
                continue;
            }
            chart
                .draw_series(mine.iter().map(|p| {
                    let style = if p.samples > 1 { c.stroke_width(2) } else { c.filled() };
                    let size = if p.pareto { 6 } else { 4 };
                    let marker: DynElement<DB, (f64, f64)> = match specular {
                        SpecularModel::Phong => Circle::new(at(p), size, style).into_dyn(),
                        SpecularModel::Blinn => {
                            TriangleMarker::new(at(p), size + 1, style).into_dyn()
                        }
                    };
                    marker
                }))
                .map_err(error)?;
        }
    }
    // Each point's tessellation (segments) beside it.
    let grey = RGBColor(90, 90, 90);
    chart
        .draw_series(points.iter().map(|p| {
            let text = p.tessellation.map_or("mesh".to_string(), |t| t.to_string());
            let mut samples =
                if p.samples > 1 { format!(" x{}", p.samples) } else { String::new() };
            if let Some(filter) = p.filter {
                samples.push(' ');
                samples.push_str(filter.name());
            }
            if let Some(levels) = p.mip_levels {
                samples.push_str(&format!(" {levels} lv"));
            }
            // Blinn's below its marker, Phong's above: the two of one configuration stay apart.
            let offset = if p.specular == SpecularModel::Blinn { (7, 3) } else { (7, -13) };
            let font = ("sans-serif", 10).into_font().color(&grey);
            EmptyElement::at(at(p)) + Text::new(format!("{text}{samples}"), offset, font)
        }))
        .map_err(error)?;
    let noisy: Vec<(f64, f64)> = points.iter().filter(|p| p.wall.noisy()).map(|p| at(p)).collect();
    let orange = RGBColor(255, 127, 14);
    chart
        .draw_series(noisy.iter().map(|&at| Cross::new(at, 9, orange.stroke_width(2))))
        .map_err(error)?;
    Ok(())
}

/// Draws one marker of the key at a pixel.
type Marker<DB> = dyn Fn((i32, i32)) -> DynElement<'static, DB, (i32, i32)>;

/// The key: colours for the variants, shapes for the specular terms, hollow for MSAA, the
/// front, the noisy cross, and what the numbers are.
fn draw_key<DB: DrawingBackend>(
    key: &DrawingArea<DB, plotters::coord::Shift>,
    noisy: bool,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let font = ("sans-serif", 13).into_font();
    let orange = RGBColor(255, 127, 14);
    let mut entries: Vec<(&Marker<DB>, String)> = Vec::new();
    let flat = |at| Circle::new(at, 5, color(ShadingModel::Flat).filled()).into_dyn();
    let gouraud = |at| Circle::new(at, 5, color(ShadingModel::Gouraud).filled()).into_dyn();
    let phong = |at| Circle::new(at, 5, color(ShadingModel::Phong).filled()).into_dyn();
    let circle = |at| Circle::new(at, 5, BLACK.filled()).into_dyn();
    let triangle = |at| TriangleMarker::new(at, 6, BLACK.filled()).into_dyn();
    let hollow = |at| Circle::new(at, 5, BLACK.stroke_width(2)).into_dyn();
    let large = |at| Circle::new(at, 7, BLACK.stroke_width(1)).into_dyn();
    let front =
        |(x, y)| PathElement::new([(x - 10, y), (x + 10, y)], BLACK.stroke_width(2)).into_dyn();
    let bar = |(x, y)| {
        PathElement::new([(x - 10, y), (x + 10, y)], BLACK.mix(0.6).stroke_width(1)).into_dyn()
    };
    let cross = move |at| Cross::new(at, 6, orange.stroke_width(2)).into_dyn();
    entries.push((&flat, "Flat".into()));
    entries.push((&gouraud, "Gouraud".into()));
    entries.push((&phong, "Phong".into()));
    entries.push((&circle, "Phong specular".into()));
    entries.push((&triangle, "Blinn specular".into()));
    entries.push((&hollow, "hollow: MSAA".into()));
    entries.push((&large, "large: on the front".into()));
    entries.push((&front, "Pareto front".into()));
    entries.push((&bar, "95% interval".into()));
    if noisy {
        entries.push((&cross, "noisy (over +-5%)".into()));
    }
    let mut y = 60;
    for (marker, text) in &entries {
        key.draw(&marker((16, y)))?;
        key.draw(&Text::new(text.clone(), (34, y - 7), font.clone()))?;
        y += 22;
    }
    let small = ("sans-serif", 11).into_font();
    key.draw(&Text::new("numbers: segments", (8, y), small.clone()))?;
    key.draw(&Text::new("(x N: N MSAA samples;", (8, y + 15), small.clone()))?;
    key.draw(&Text::new("a filter: its texture filter;", (8, y + 30), small.clone()))?;
    key.draw(&Text::new("N lv: it reads N mip levels)", (8, y + 45), small))
}
