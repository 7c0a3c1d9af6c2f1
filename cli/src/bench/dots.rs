//! The plots of `bench --effects` and `bench --engine`: per panel, named categories along x
//! (a configuration each), milliseconds on a log axis with a labelled tick at 1, 2 and 5 of
//! every decade the data spans, and per series a marker at each category's median with its
//! 95 % interval as a bar; the key beside the panels.

use std::path::Path;

use plotters::prelude::*;

use super::Timing;
use vkshade::error::{Error, Result};

/// One series: its name in the key, its colour, whether its marker is filled, and its
/// medians (with intervals) by category index.
pub struct Series {
    pub name: String,
    pub color: RGBColor,
    pub filled: bool,
    pub points: Vec<(usize, Timing)>,
}

/// One panel: its title, its categories' labels, its series.
pub struct Panel {
    pub title: String,
    /// What the categories are.
    pub x_desc: String,
    pub categories: Vec<String>,
    pub series: Vec<Series>,
}

pub const BLUE: RGBColor = RGBColor(31, 119, 180);
pub const ORANGE: RGBColor = RGBColor(255, 127, 14);
pub const GREEN: RGBColor = RGBColor(44, 160, 44);
pub const RED: RGBColor = RGBColor(214, 39, 40);
pub const PURPLE: RGBColor = RGBColor(148, 103, 189);

/// Draws `panels` side by side into the PNG `path` (through a temporary file).
pub fn plot(panels: &[Panel], path: &Path) -> Result<()> {
    super::draw::load_font()?;
    let plot_error = |e: String| Error::tool("plot", format!("{}: {e}", path.display()));
    if panels.iter().all(|p| p.series.iter().all(|s| s.points.is_empty())) {
        return Err(plot_error("nothing to plot".into()));
    }
    // Each panel as wide as its categories' labels need (about 7 pixels a character), and
    // its key.
    let widths: Vec<u32> = panels
        .iter()
        .map(|p| {
            let longest = p.categories.iter().map(|c| c.chars().count()).max().unwrap_or(0);
            let each = (7 * longest as u32 + 14).max(46);
            (300 + each * p.categories.len() as u32).max(600)
        })
        .collect();
    let (width, height) = (widths.iter().sum::<u32>(), 560u32);
    let mut buffer = vec![0u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_error(e.to_string()))?;
        let mut rest = root;
        for (panel, &w) in panels.iter().zip(&widths) {
            let (area, right) = rest.split_horizontally(w);
            draw(&area, panel).map_err(plot_error)?;
            rest = right;
        }
        rest.present().map_err(|e| plot_error(e.to_string()))?;
    }
    super::draw::save_png(buffer, (width, height), path)
}

/// Adds `point` to the series named `name`, made (with `color` and `filled`) where there is
/// none yet.
pub fn add(
    series: &mut Vec<Series>,
    name: String,
    (color, filled): (RGBColor, bool),
    point: (usize, Timing),
) {
    match series.iter_mut().find(|s| s.name == name) {
        Some(s) => s.points.push(point),
        None => series.push(Series { name, color, filled, points: vec![point] }),
    }
}

fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &Panel,
) -> std::result::Result<(), String> {
    let error = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (chart_area, key) = area.split_horizontally(area.dim_in_pixel().0.saturating_sub(200));
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for t in panel.series.iter().flat_map(|s| s.points.iter().map(|p| p.1)) {
        (lo, hi) = (lo.min(t.low.max(1e-4)), hi.max(t.high.max(1e-4)));
    }
    if !(lo.is_finite() && hi > 0.0) {
        (lo, hi) = (0.1, 10.0);
    }
    let (lo, hi) = widen(lo / 1.3, hi * 1.3);
    let ticks: Vec<f64> = super::draw::log_ticks(lo, hi).into_iter().map(|t| t.0).collect();
    let label = |v: &f64| {
        super::draw::log_ticks(*v * 0.999, *v * 1.001)
            .first()
            .map_or(String::new(), |t| t.1.clone())
    };
    let n = panel.categories.len().max(1);
    let categories = panel.categories.clone();
    let mut chart = ChartBuilder::on(&chart_area)
        .caption(&panel.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(48)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5..n as f64 - 0.5, (lo..hi).log_scale().with_key_points(ticks))
        .map_err(error)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(n)
        .x_label_formatter(&|x| {
            let k = x.round();
            match (k - x).abs() < 1e-6 && k >= 0.0 {
                true => categories.get(k as usize).cloned().unwrap_or_default(),
                false => String::new(),
            }
        })
        .x_label_style(("sans-serif", 11))
        .x_desc(&panel.x_desc)
        .y_desc("ms a frame (log; bars: the median's 95% interval)")
        .y_label_formatter(&label)
        .label_style(("sans-serif", 12))
        .draw()
        .map_err(error)?;
    let count = panel.series.len().max(1) as f64;
    for (k, series) in panel.series.iter().enumerate() {
        // Side by side within a category, so that the bars do not cover each other.
        let shift = (k as f64 - (count - 1.0) / 2.0) * 0.6 / count;
        let style =
            if series.filled { series.color.filled() } else { series.color.stroke_width(2) };
        chart
            .draw_series(series.points.iter().map(|&(c, t)| {
                let x = c as f64 + shift;
                PathElement::new([(x, t.low), (x, t.high)], series.color.stroke_width(1))
            }))
            .map_err(error)?;
        chart
            .draw_series(
                series
                    .points
                    .iter()
                    .map(|&(c, t)| Circle::new((c as f64 + shift, t.median), 5, style)),
            )
            .map_err(error)?;
    }
    let font = ("sans-serif", 12).into_font();
    for (k, series) in panel.series.iter().enumerate() {
        let y = 50 + 22 * k as i32;
        let style =
            if series.filled { series.color.filled() } else { series.color.stroke_width(2) };
        key.draw(&Circle::new((14, y), 5, style)).map_err(error)?;
        key.draw(&Text::new(series.name.clone(), (28, y - 7), font.clone())).map_err(error)?;
    }
    Ok(())
}

/// At least a decade, about the geometric middle.
fn widen(lo: f64, hi: f64) -> (f64, f64) {
    if hi >= 10.0 * lo {
        return (lo, hi);
    }
    let middle = (lo * hi).sqrt();
    (middle / 10f64.sqrt(), middle * 10f64.sqrt())
}
