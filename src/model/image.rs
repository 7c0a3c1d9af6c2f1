//! An image in memory, as a render or the reference produced it.

/// An image's pixels, RGBA, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub enum Pixels {
    /// RGBA, 8 bits a channel, as the UNORM target stored them.
    Unorm8(Vec<u8>),
    /// RGBA, linear and unclamped.
    Float32(Vec<f32>),
}

/// An image in memory, row 0 at the top.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderedImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// The colour, as the render's target stored it.
    pub pixels: Pixels,
    /// Per pixel, row 0 at the top: the view-space depth (distance along the camera's axis)
    /// of the nearest surface, `camera.far` where none covers it; only where asked for
    /// (`RenderSettings::depth`).
    pub depth: Option<Vec<f32>>,
}

impl RenderedImage {
    /// The pixel at column x, row y as floats (8-bit values divided by 255).
    pub fn pixel(&self, x: u32, y: u32) -> [f32; 4] {
        let i = 4 * (y as usize * self.width as usize + x as usize);
        match &self.pixels {
            Pixels::Unorm8(p) => [0, 1, 2, 3].map(|c| p[i + c] as f32 / 255.0),
            Pixels::Float32(p) => [p[i], p[i + 1], p[i + 2], p[i + 3]],
        }
    }
}
