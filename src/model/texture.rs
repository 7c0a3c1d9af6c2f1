//! Texture maps: an image as stored (8-bit RGBA, row 0 the top), its mip chain, how it wraps,
//! and its sampling in f64 exactly as Vulkan's filters define it (the reference's twin of the
//! GPU's samplers). A texel is used as stored, value / 255, unless the map is sRGB-encoded,
//! when the sRGB transfer function decodes it (as an `_SRGB` image format does).

use glam::{DVec2, DVec3};
use std::path::Path;
use std::sync::Arc;

use crate::error::{Error, Result};

/// The longest side a texture may have: Vulkan guarantees 4096, every desktop device 16384.
pub const MAX_TEXTURE_SIDE: u32 = 16384;

/// How a texture is filtered (`[shading] texture_filter`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum TextureFilter {
    /// The texel the point falls in; no mip levels.
    Nearest,
    /// The four nearest texels weighed by distance; no mip levels.
    #[default]
    Bilinear,
    /// Bilinear in the two mip levels around the level of detail, blended.
    Trilinear,
    /// Trilinear probes along the longer axis of the pixel's footprint, at most 2 of them
    /// (the device's own method; `Texture::sample` has the reference's).
    Anisotropic2,
    /// As `Anisotropic2`, at most 4 probes.
    Anisotropic4,
    /// As `Anisotropic2`, at most 8 probes.
    Anisotropic8,
    /// As `Anisotropic2`, at most 16 probes (the most Vulkan devices offer).
    Anisotropic16,
}

impl TextureFilter {
    /// Every filter, cheapest first.
    pub const ALL: [TextureFilter; 7] = [
        TextureFilter::Nearest,
        TextureFilter::Bilinear,
        TextureFilter::Trilinear,
        TextureFilter::Anisotropic2,
        TextureFilter::Anisotropic4,
        TextureFilter::Anisotropic8,
        TextureFilter::Anisotropic16,
    ];

    /// The filters a benchmark sweeps unless told: each kind once, anisotropy at its most.
    pub const SWEPT: [TextureFilter; 4] = [
        TextureFilter::Nearest,
        TextureFilter::Bilinear,
        TextureFilter::Trilinear,
        TextureFilter::Anisotropic16,
    ];

    /// As in the scene file.
    pub fn name(self) -> &'static str {
        match self {
            TextureFilter::Nearest => "nearest",
            TextureFilter::Bilinear => "bilinear",
            TextureFilter::Trilinear => "trilinear",
            TextureFilter::Anisotropic2 => "anisotropic-2",
            TextureFilter::Anisotropic4 => "anisotropic-4",
            TextureFilter::Anisotropic8 => "anisotropic-8",
            TextureFilter::Anisotropic16 => "anisotropic-16",
        }
    }

    /// The filter of that name; `anisotropic` alone is `anisotropic-16`.
    pub fn from_name(name: &str) -> Option<TextureFilter> {
        match name {
            "anisotropic" => Some(TextureFilter::Anisotropic16),
            _ => TextureFilter::ALL.into_iter().find(|f| f.name() == name),
        }
    }

    /// Whether it reads mip levels beyond level 0 (trilinear and anisotropic).
    pub fn reads_mips(self) -> bool {
        !matches!(self, TextureFilter::Nearest | TextureFilter::Bilinear)
    }

    /// The most probes an anisotropic filter takes; None for the others.
    pub fn anisotropy(self) -> Option<u32> {
        match self {
            TextureFilter::Anisotropic2 => Some(2),
            TextureFilter::Anisotropic4 => Some(4),
            TextureFilter::Anisotropic8 => Some(8),
            TextureFilter::Anisotropic16 => Some(16),
            _ => None,
        }
    }
}

/// What a texture coordinate outside [0, 1] reads.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Wrap {
    /// The image again (the fractional part).
    #[default]
    Repeat,
    /// The edge texel.
    Clamp,
    /// The image mirrored every other time.
    Mirror,
}

impl Wrap {
    /// Every mode.
    pub const ALL: [Wrap; 3] = [Wrap::Repeat, Wrap::Clamp, Wrap::Mirror];

    /// As in the scene file.
    pub fn name(self) -> &'static str {
        match self {
            Wrap::Repeat => "repeat",
            Wrap::Clamp => "clamp",
            Wrap::Mirror => "mirror",
        }
    }

    /// Texel index `i` of a row of `size` as this mode reads it (Vulkan's rules for integer
    /// texel coordinates).
    fn texel(self, i: i64, size: u32) -> usize {
        let size = i64::from(size);
        let at = match self {
            Wrap::Repeat => i.rem_euclid(size),
            Wrap::Clamp => i.clamp(0, size - 1),
            Wrap::Mirror => {
                let m = i.rem_euclid(2 * size) - size;
                let mirrored = if m >= 0 { m } else { -(1 + m) };
                size - 1 - mirrored
            }
        };
        at as usize
    }
}

/// One level of a mip chain.
#[derive(Clone, Debug, PartialEq)]
pub struct Level {
    /// Texels across.
    pub width: u32,
    /// Texels down.
    pub height: u32,
    /// Row by row from the top, RGBA.
    pub texels: Vec<[u8; 4]>,
}

/// A texture image and its mip chain (built once, when it is made: the GPU's copy and the
/// reference's sampling read the same levels).
#[derive(Debug, PartialEq)]
pub struct Texture {
    /// Where it came from, for messages (a file's path, or a name given in code).
    pub name: String,
    /// Whether texels are sRGB-encoded (decoded to linear when sampled).
    pub srgb: bool,
    /// Level 0 (the image) first, each level half the one before (rounded down, at least 1),
    /// down to 1 x 1.
    pub levels: Vec<Level>,
}

/// sRGB-encoded `c` (0..=1) as linear, the standard's transfer function.
pub fn srgb_to_linear(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

fn linear_to_srgb(c: f64) -> f64 {
    if c <= 0.0031308 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

impl Texture {
    /// A texture of `width` x `height` texels (row by row from the top); `name` names it in
    /// errors. Each side from 1 to `MAX_TEXTURE_SIDE`, one texel for each place.
    pub fn new(
        name: &str,
        width: u32,
        height: u32,
        texels: Vec<[u8; 4]>,
        srgb: bool,
    ) -> Result<Texture> {
        if !(1..=MAX_TEXTURE_SIDE).contains(&width) || !(1..=MAX_TEXTURE_SIDE).contains(&height) {
            return Err(Error::input(
                name,
                format!("a texture is 1 to {MAX_TEXTURE_SIDE} texels a side, this one {width} x {height}"),
            ));
        }
        if texels.len() as u64 != u64::from(width) * u64::from(height) {
            return Err(Error::input(
                name,
                format!(
                    "{width} x {height} texels need {} values, found {}",
                    u64::from(width) * u64::from(height),
                    texels.len()
                ),
            ));
        }
        let mut levels = vec![Level { width, height, texels }];
        while let Some(last) = levels.last().filter(|l| l.width > 1 || l.height > 1) {
            let next = half(last, srgb);
            levels.push(next);
        }
        Ok(Texture { name: name.to_string(), srgb, levels })
    }

    /// The image file at `path` (PNG, or JPEG), its size checked before it is decoded; only a
    /// regular file. Errors name the file.
    pub fn read(path: &Path, srgb: bool) -> Result<Texture> {
        let bytes = crate::files::read_regular(path, crate::files::MAX_IMAGE_BYTES, "texture")?;
        let name = path.display().to_string();
        let bad = |e: image::ImageError| match e {
            image::ImageError::IoError(e) => Error::io(path, e),
            other => Error::input(&name, format!("cannot read the texture: {other}")),
        };
        let reader = image::ImageReader::new(std::io::Cursor::new(&bytes))
            .with_guessed_format()
            .map_err(|e| Error::io(path, e))?;
        let (width, height) = reader.into_dimensions().map_err(bad)?;
        if width.max(height) > MAX_TEXTURE_SIDE || width.min(height) == 0 {
            return Err(Error::input(
                &name,
                format!("a texture is 1 to {MAX_TEXTURE_SIDE} texels a side, this one {width} x {height}"),
            ));
        }
        let mut reader = image::ImageReader::new(std::io::Cursor::new(&bytes))
            .with_guessed_format()
            .map_err(|e| Error::io(path, e))?;
        reader.no_limits();
        let image = reader.decode().map_err(bad)?.to_rgba8();
        let texels = image.pixels().map(|p| p.0).collect();
        Texture::new(&name, width, height, texels, srgb)
    }

    /// The cut-out `map_d` reads of this image: its alpha where some texel's alpha is below
    /// 255 (an image with an alpha channel), else its red value, as every channel.
    pub fn cut_out(&self) -> Result<Texture> {
        let level =
            self.levels.first().ok_or_else(|| Error::internal("a texture without levels"))?;
        let alpha = level.texels.iter().any(|t| t[3] < 255);
        let texels = level
            .texels
            .iter()
            .map(|t| {
                let c = if alpha { t[3] } else { t[0] };
                [c, c, c, 255]
            })
            .collect();
        Texture::new(&self.name, level.width, level.height, texels, false)
    }

    /// Whether every texel of level 0 is grey (red, green and blue equal): a height map,
    /// where a normal map is expected.
    pub fn is_grey(&self) -> bool {
        self.levels.first().is_some_and(|l| l.texels.iter().all(|t| t[0] == t[1] && t[1] == t[2]))
    }

    /// The width and height an image file's header gives, without decoding it (None where it
    /// is not a regular file or not an image): what the memory budget charges a texture.
    pub fn header_size(path: &Path) -> Option<(u32, u32)> {
        if !std::fs::metadata(path).is_ok_and(|m| m.is_file()) {
            return None;
        }
        image::ImageReader::open(path).ok()?.with_guessed_format().ok()?.into_dimensions().ok()
    }

    /// Level 0's width and height.
    pub fn size(&self) -> (u32, u32) {
        self.levels.first().map_or((1, 1), |l| (l.width, l.height))
    }

    /// Bytes of every level.
    pub fn bytes(&self) -> u64 {
        self.levels.iter().map(|l| 4 * l.texels.len() as u64).sum()
    }

    /// Texel `(x, y)` of `level`, wrapped, as linear RGB in [0, 1].
    fn texel(&self, level: &Level, x: i64, y: i64, wrap: Wrap) -> DVec3 {
        let (x, y) = (wrap.texel(x, level.width), wrap.texel(y, level.height));
        let t = level.texels.get(y * level.width as usize + x).copied().unwrap_or([255; 4]);
        let c = DVec3::new(t[0].into(), t[1].into(), t[2].into()) / 255.0;
        match self.srgb {
            true => DVec3::new(srgb_to_linear(c.x), srgb_to_linear(c.y), srgb_to_linear(c.z)),
            false => c,
        }
    }

    /// Level `level` (clamped to the chain) at image coordinates `st` (0..1 across, s to the
    /// right, t downwards), nearest or bilinear.
    fn sample_level(&self, level: usize, st: DVec2, linear: bool, wrap: Wrap) -> DVec3 {
        let Some(l) = self.levels.get(level.min(self.levels.len().saturating_sub(1))) else {
            return DVec3::ONE;
        };
        let (u, v) = (st.x * f64::from(l.width), st.y * f64::from(l.height));
        if !linear {
            return self.texel(l, u.floor() as i64, v.floor() as i64, wrap);
        }
        let (u, v) = (u - 0.5, v - 0.5);
        let (i, j) = (u.floor(), v.floor());
        let (a, b) = (u - i, v - j);
        let (i, j) = (i as i64, j as i64);
        let top = self.texel(l, i, j, wrap) * (1.0 - a) + self.texel(l, i + 1, j, wrap) * a;
        let bottom =
            self.texel(l, i, j + 1, wrap) * (1.0 - a) + self.texel(l, i + 1, j + 1, wrap) * a;
        top * (1.0 - b) + bottom * b
    }

    /// The texture at texture coordinate `uv` (OBJ's: v = 0 at the bottom of the image) with
    /// `filter`; `footprint` is the change of `uv` from one pixel to the next across and down
    /// (the level of detail of trilinear filtering, as Vulkan computes it from the derivatives:
    /// the longer of the two in texels, its log2, clamped to the chain; and the axis and count
    /// of anisotropic filtering's probes).
    pub fn sample(
        &self,
        uv: DVec2,
        filter: TextureFilter,
        wrap: Wrap,
        footprint: [DVec2; 2],
    ) -> DVec3 {
        self.sample_within(uv, (filter, None), wrap, footprint)
    }

    /// As `sample`, with trilinear and anisotropic filtering reading at most `mip_levels`
    /// levels of the chain (None: all of it): the level of detail clamped to `mip_levels - 1`,
    /// as a sampler's `maxLod` clamps it (`[shading] mip_levels`).
    pub fn sample_within(
        &self,
        uv: DVec2,
        (filter, mip_levels): (TextureFilter, Option<u32>),
        wrap: Wrap,
        footprint: [DVec2; 2],
    ) -> DVec3 {
        let chain = self.levels.len().max(1);
        let levels = mip_levels.map_or(chain, |m| chain.min(m.max(1) as usize));
        let st = DVec2::new(uv.x, 1.0 - uv.y);
        match filter {
            TextureFilter::Nearest => self.sample_level(0, st, false, wrap),
            TextureFilter::Bilinear => self.sample_level(0, st, true, wrap),
            TextureFilter::Trilinear => {
                let (w, h) = self.size();
                let scale = DVec2::new(w.into(), h.into());
                let rho = (footprint[0] * scale).length().max((footprint[1] * scale).length());
                self.trilinear(st, rho, levels, wrap)
            }
            _ => {
                // The specification's example of anisotropic filtering (Vulkan, "Texel
                // Anisotropic Filtering"): N = min(ceil(Pmax / Pmin), max) trilinear probes
                // spread evenly along the longer derivative, at the level of Pmax / N.
                let most = f64::from(filter.anisotropy().unwrap_or(1));
                let (w, h) = self.size();
                let scale = DVec2::new(w.into(), h.into());
                let (px, py) = ((footprint[0] * scale).length(), (footprint[1] * scale).length());
                let (major, p_max, p_min) = match px > py {
                    true => (footprint[0], px, py),
                    false => (footprint[1], py, px),
                };
                let ratio = p_max / p_min;
                let n = match ratio.is_finite() {
                    true => ratio.ceil().clamp(1.0, most),
                    // A footprint of no width (or none at all): as long as it may be.
                    false => most,
                };
                let step = DVec2::new(major.x, -major.y);
                let mut sum = DVec3::ZERO;
                for i in 1..=n as u32 {
                    let offset = f64::from(i) / (n + 1.0) - 0.5;
                    sum += self.trilinear(st + step * offset, p_max / n, levels, wrap);
                }
                sum / n
            }
        }
    }

    /// Trilinear filtering at image coordinates `st` for a footprint of `rho` texels: the
    /// level of detail log2 rho, clamped to the first `levels` of the chain (1 or more),
    /// between the two levels around it.
    fn trilinear(&self, st: DVec2, rho: f64, levels: usize, wrap: Wrap) -> DVec3 {
        let lambda = if rho > 0.0 && rho.is_finite() { rho.log2() } else { 0.0 };
        let top = levels.saturating_sub(1) as f64;
        let lambda = lambda.clamp(0.0, top);
        let (low, blend) = (lambda.floor(), lambda - lambda.floor());
        let a = self.sample_level(low as usize, st, true, wrap);
        if blend == 0.0 {
            return a;
        }
        let b = self.sample_level(low as usize + 1, st, true, wrap);
        a * (1.0 - blend) + b * blend
    }
}

/// The next level of a mip chain: each texel the mean of the (up to) 2 x 2 it covers, in
/// linear light for an sRGB texture, rounded to the nearest step.
fn half(level: &Level, srgb: bool) -> Level {
    let (width, height) = ((level.width / 2).max(1), (level.height / 2).max(1));
    let mut texels = Vec::with_capacity(width as usize * height as usize);
    let at = |x: u32, y: u32| {
        let (x, y) = (x.min(level.width - 1), y.min(level.height - 1));
        level.texels.get((y * level.width + x) as usize).copied().unwrap_or([0; 4])
    };
    for y in 0..height {
        for x in 0..width {
            let four = [
                at(2 * x, 2 * y),
                at(2 * x + 1, 2 * y),
                at(2 * x, 2 * y + 1),
                at(2 * x + 1, 2 * y + 1),
            ];
            let mut texel = [0u8; 4];
            for (c, out) in texel.iter_mut().enumerate() {
                let values = four.map(|t| f64::from(t[c]) / 255.0);
                let mean = match (srgb, c < 3) {
                    (true, true) => {
                        linear_to_srgb(values.iter().map(|&v| srgb_to_linear(v)).sum::<f64>() / 4.0)
                    }
                    _ => values.iter().sum::<f64>() / 4.0,
                };
                *out = (mean * 255.0).round().clamp(0.0, 255.0) as u8;
            }
            texels.push(texel);
        }
    }
    Level { width, height, texels }
}

/// One map of a material: its texture and how it wraps.
#[derive(Clone, Debug)]
pub struct TextureMap {
    /// The image (shared: a texture named by several maps is read and uploaded once).
    pub texture: Arc<Texture>,
    /// What coordinates outside [0, 1] read.
    pub wrap: Wrap,
}

/// The same texture (one shared image, not two equal ones: comparing texels would cost a
/// scene update a pass over every image) wrapped the same way.
impl PartialEq for TextureMap {
    fn eq(&self, other: &TextureMap) -> bool {
        Arc::ptr_eq(&self.texture, &other.texture) && self.wrap == other.wrap
    }
}

/// The maps of a material, each multiplying the coefficient it names texel by texel, and a
/// tangent-space normal map.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialMaps {
    /// `map_Ka`: k_a.
    pub ambient: Option<TextureMap>,
    /// `map_Kd`: k_d.
    pub diffuse: Option<TextureMap>,
    /// `map_Ks`: k_s.
    pub specular: Option<TextureMap>,
    /// `map_Ns`: alpha (and beta), by the texel's red value.
    pub shininess: Option<TextureMap>,
    /// `map_d`: a cut-out, drawn where the texel's red value is at least 0.5 (made from the
    /// image's alpha where it has one: `Texture::cut_out`).
    pub dissolve: Option<TextureMap>,
    /// `norm` (or `bump` / `map_bump`): the shading normal in the tangent frame, a texel's
    /// (r, g, b) read as 2 x value - 1 (docs/scene-format.md, "Normal maps"). Phong shading
    /// reads it per fragment; Gouraud and flat light the mesh's normals.
    pub normal: Option<TextureMap>,
    /// What the normal map's x and y are multiplied by (MTL `-bm`; 1 as it is, 0 flat).
    pub normal_scale: f64,
}

impl Default for MaterialMaps {
    fn default() -> MaterialMaps {
        MaterialMaps {
            ambient: None,
            diffuse: None,
            specular: None,
            shininess: None,
            dissolve: None,
            normal: None,
            normal_scale: 1.0,
        }
    }
}

/// How many maps a material has slots for (`MaterialMaps::each`).
pub const MAP_SLOTS: usize = 6;

impl MaterialMaps {
    /// Whether it has no map at all.
    pub fn is_empty(&self) -> bool {
        self.each().iter().all(Option::is_none)
    }

    /// The maps in order: ambient, diffuse, specular, shininess, dissolve, normal.
    pub fn each(&self) -> [Option<&TextureMap>; MAP_SLOTS] {
        [
            self.ambient.as_ref(),
            self.diffuse.as_ref(),
            self.specular.as_ref(),
            self.shininess.as_ref(),
            self.dissolve.as_ref(),
            self.normal.as_ref(),
        ]
    }

    /// Which maps there are, a bit each: 1 ambient, 2 diffuse, 4 specular, 8 shininess, 16
    /// dissolve, 32 normal.
    pub fn bits(&self) -> u32 {
        self.each().iter().enumerate().map(|(k, m)| (m.is_some() as u32) << k).sum()
    }

    /// Bytes of every distinct texture's levels.
    pub fn bytes(&self) -> u64 {
        let mut seen: Vec<*const Texture> = Vec::new();
        let mut sum = 0;
        for map in self.each().into_iter().flatten() {
            let p = Arc::as_ptr(&map.texture);
            if !seen.contains(&p) {
                seen.push(p);
                sum += map.texture.bytes();
            }
        }
        sum
    }

    /// The factors at `uv`, in `each`'s order (white where there is no map; the normal map's
    /// texel as it is, not yet a direction).
    pub fn sample(
        &self,
        uv: DVec2,
        filter: (TextureFilter, Option<u32>),
        footprint: [DVec2; 2],
    ) -> [DVec3; MAP_SLOTS] {
        self.each().map(|m| {
            m.map_or(DVec3::ONE, |m| m.texture.sample_within(uv, filter, m.wrap, footprint))
        })
    }

    /// The shading normal a normal-map `texel` gives in the frame of the unit normal `n`, the
    /// tangent `t` (xyz, interpolated) and its handedness (w): (2 texel - 1) with x and y
    /// scaled, on t, b = w (n x t) and n, normalized; `n` itself without a normal map, or where
    /// that sum has no direction.
    pub fn shading_normal(&self, texel: DVec3, n: DVec3, t: glam::DVec4) -> DVec3 {
        if self.normal.is_none() {
            return n;
        }
        let s = self.normal_scale;
        let m = texel * 2.0 - DVec3::ONE;
        let tangent = t.truncate();
        let b = t.w.signum() * n.cross(tangent);
        let sum = tangent * (s * m.x) + b * (s * m.y) + n * m.z;
        let length = sum.length();
        if length > 1e-10 && length.is_finite() {
            sum / length
        } else {
            n
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker() -> Texture {
        // 4 x 2: row 0 (top) red, green, blue, white; row 1 black, grey 128, grey 64, 255.
        let texels = vec![
            [255, 0, 0, 255],
            [0, 255, 0, 255],
            [0, 0, 255, 255],
            [255, 255, 255, 255],
            [0, 0, 0, 255],
            [128, 128, 128, 255],
            [64, 64, 64, 255],
            [255, 255, 255, 255],
        ];
        Texture::new("checker", 4, 2, texels, false).unwrap()
    }

    #[test]
    fn texel_centres_give_the_texel_with_every_filter() {
        let t = checker();
        let none = [DVec2::ZERO; 2];
        for filter in TextureFilter::ALL {
            // Texel (1, 0): u = 1.5 / 4, v = 1 - 0.5 / 2 (v = 0 at the bottom).
            let c = t.sample(DVec2::new(0.375, 0.75), filter, Wrap::Repeat, none);
            assert_eq!(c, DVec3::new(0.0, 1.0, 0.0), "{filter:?}");
            let c = t.sample(DVec2::new(0.625, 0.25), filter, Wrap::Clamp, none);
            assert_eq!(c, DVec3::splat(64.0 / 255.0), "{filter:?}");
        }
    }

    #[test]
    fn bilinear_weighs_the_four_texels_and_wraps() {
        let t = checker();
        let none = [DVec2::ZERO; 2];
        // Half way between texels (0, 0) and (1, 0).
        let c = t.sample(DVec2::new(0.25, 0.75), TextureFilter::Bilinear, Wrap::Clamp, none);
        assert_eq!(c, DVec3::new(0.5, 0.5, 0.0));
        // At u = 0 the left edge: repeat blends red with the row's last (white), clamp is red.
        let repeat = t.sample(DVec2::new(0.0, 0.75), TextureFilter::Bilinear, Wrap::Repeat, none);
        assert_eq!(repeat, DVec3::new(1.0, 0.5, 0.5));
        let clamp = t.sample(DVec2::new(0.0, 0.75), TextureFilter::Bilinear, Wrap::Clamp, none);
        assert_eq!(clamp, DVec3::new(1.0, 0.0, 0.0));
        // Mirror: just past u = 1 reads the last texel again, repeat the first.
        let mirror = t.sample(DVec2::new(1.1, 0.75), TextureFilter::Nearest, Wrap::Mirror, none);
        assert_eq!(mirror, DVec3::ONE);
        let repeat = t.sample(DVec2::new(1.1, 0.75), TextureFilter::Nearest, Wrap::Repeat, none);
        assert_eq!(repeat, DVec3::new(1.0, 0.0, 0.0));
        let before = t.sample(DVec2::new(-0.1, 0.75), TextureFilter::Nearest, Wrap::Mirror, none);
        assert_eq!(before, DVec3::new(1.0, 0.0, 0.0));
        let far = t.sample(DVec2::new(-0.9, 0.75), TextureFilter::Nearest, Wrap::Mirror, none);
        assert_eq!(far, DVec3::ONE);
    }

    #[test]
    fn mips_halve_to_one_texel_and_trilinear_reads_them_by_footprint() {
        let t = checker();
        let sizes: Vec<(u32, u32)> = t.levels.iter().map(|l| (l.width, l.height)).collect();
        assert_eq!(sizes, [(4, 2), (2, 1), (1, 1)]);
        // Level 1, texel 0: the mean of red, green, black and grey 128.
        assert_eq!(t.levels[1].texels[0], [96, 96, 32, 255]);
        // A footprint of two texels across: level 1 exactly.
        let two = [DVec2::new(0.5, 0.0), DVec2::ZERO];
        let c = t.sample(DVec2::new(0.25, 0.5), TextureFilter::Trilinear, Wrap::Clamp, two);
        assert_eq!(c, DVec3::new(96.0, 96.0, 32.0) / 255.0);
        // Far beyond the chain: the last level.
        let huge = [DVec2::new(100.0, 0.0), DVec2::ZERO];
        let last = t.levels[2].texels[0].map(|c| f64::from(c) / 255.0);
        let c = t.sample(DVec2::new(0.3, 0.3), TextureFilter::Trilinear, Wrap::Repeat, huge);
        assert_eq!(c, DVec3::new(last[0], last[1], last[2]));
    }

    #[test]
    fn mip_levels_clamp_the_level_of_detail() {
        let t = checker();
        // As long as it is wide in texels (the image is 4 x 2): anisotropic filtering takes one
        // probe, trilinear's.
        let huge = [DVec2::new(100.0, 0.0), DVec2::new(0.0, 200.0)];
        let at = DVec2::new(0.3, 0.3);
        let level = |i: usize| {
            let l = t.levels[i].texels[0].map(|c| f64::from(c) / 255.0);
            DVec3::new(l[0], l[1], l[2])
        };
        for filter in [TextureFilter::Trilinear, TextureFilter::Anisotropic4] {
            // Two levels: level 1 (2 x 1) read bilinearly, not the 1 x 1 level 2.
            let two = t.sample_within(at, (filter, Some(2)), Wrap::Clamp, huge);
            let bilinear_1 = t.sample_level(1, DVec2::new(at.x, 1.0 - at.y), true, Wrap::Clamp);
            assert_eq!(two, bilinear_1, "{filter:?}");
            assert_ne!(two, level(2), "{filter:?}");
            // One level: bilinear in level 0, whatever the footprint; more than the chain: all.
            let one = t.sample_within(at, (filter, Some(1)), Wrap::Clamp, huge);
            let bilinear = t.sample(at, TextureFilter::Bilinear, Wrap::Clamp, huge);
            assert_eq!(one, bilinear, "{filter:?}");
            let all = t.sample_within(at, (filter, Some(15)), Wrap::Clamp, huge);
            assert_eq!(all, level(2), "{filter:?}");
        }
        // Nearest and bilinear read level 0 in any case.
        let one = t.sample_within(at, (TextureFilter::Nearest, Some(1)), Wrap::Clamp, huge);
        assert_eq!(one, t.sample(at, TextureFilter::Nearest, Wrap::Clamp, huge));
    }

    #[test]
    fn srgb_texels_decode_and_bad_sizes_are_refused() {
        let t = Texture::new("s", 1, 1, vec![[255, 128, 0, 255]], true).unwrap();
        let c = t.sample(DVec2::splat(0.5), TextureFilter::Nearest, Wrap::Repeat, [DVec2::ZERO; 2]);
        assert_eq!(c.x, 1.0);
        assert!((c.y - 0.2158605).abs() < 1e-6, "{c}");
        assert!(Texture::new("z", 0, 1, vec![], false)
            .unwrap_err()
            .to_string()
            .contains("z: a texture is 1 to 16384"));
        let short = Texture::new("s", 2, 2, vec![[0; 4]; 3], false).unwrap_err().to_string();
        assert!(short.contains("2 x 2 texels need 4 values, found 3"), "{short}");
    }
}
