//! TOML to `Scene`: serde reads the file into raw structs (unknown keys rejected, every value
//! wrapped in `Spanned` so that a later check can name its line), then `Ctx` checks ranges,
//! required keys and which keys apply to which light kind and shape.

use glam::DVec3;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::Deserialize;
use std::ops::Range;
use std::path::Path;
use toml::Spanned;

mod checks;
mod keyframes;
mod objects;
mod sections;
#[cfg(test)]
mod tests;

use super::*;
use crate::error::{Error, Result};
use crate::model::texture::TextureFilter;

use super::rules::MAX_SHADOW_CUTOFF;
use super::rules::{self, number_problem};

fn check_number<E: de::Error>(value: f64) -> std::result::Result<f64, E> {
    match number_problem(value) {
        Some(problem) => Err(E::custom(problem)),
        None => Ok(value),
    }
}

/// A finite number within +-1e18; TOML's `nan` and `inf` are rejected where they are read.
#[derive(Clone, Copy, Debug)]
struct Num(f64);

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        check_number(f64::deserialize(deserializer)?).map(Num)
    }
}

/// Exactly three finite numbers.
#[derive(Clone, Copy, Debug)]
struct V3(DVec3);

impl<'de> Deserialize<'de> for V3 {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        let values = Vec::<Num>::deserialize(deserializer)?;
        match values.as_slice() {
            [x, y, z] => Ok(V3(DVec3::new(x.0, y.0, z.0))),
            _ => Err(de::Error::custom(format!(
                "expected an array of 3 numbers, found {} numbers",
                values.len()
            ))),
        }
    }
}

/// One finite number or an array of them (`scale`, `size`); the length is checked per key.
#[derive(Clone, Debug)]
struct Numbers(Vec<f64>);

impl<'de> Deserialize<'de> for Numbers {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> std::result::Result<Self, D::Error> {
        struct NumbersVisitor;
        impl<'de> Visitor<'de> for NumbersVisitor {
            type Value = Numbers;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number or an array of numbers")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<Numbers, E> {
                check_number(v).map(|v| Numbers(vec![v]))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<Numbers, E> {
                check_number(v as f64).map(|v| Numbers(vec![v]))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<Numbers, E> {
                check_number(v as f64).map(|v| Numbers(vec![v]))
            }
            fn visit_seq<A: SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<Numbers, A::Error> {
                let mut values = Vec::new();
                while let Some(Num(v)) = seq.next_element()? {
                    values.push(v);
                }
                Ok(Numbers(values))
            }
        }
        deserializer.deserialize_any(NumbersVisitor)
    }
}

type Field<T> = Option<Spanned<T>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScene {
    output: Option<RawOutput>,
    camera: Option<RawCamera>,
    shading: Option<RawShading>,
    #[serde(default)]
    light: Vec<Spanned<RawLight>>,
    #[serde(default)]
    object: Vec<Spanned<RawObject>>,
    animation: Option<RawAnimation>,
    #[serde(default)]
    keyframe: Vec<Spanned<toml::Table>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAnimation {
    interpolation: Option<RawEasing>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum RawEasing {
    Linear,
    Smooth,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOutput {
    width: Field<u32>,
    height: Field<u32>,
    background: Field<V3>,
    samples: Field<u32>,
    shadow_map_size: Field<u32>,
    transparent_background: Option<bool>,
    alpha: Option<RawAlpha>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum RawAlpha {
    Blended,
    Premultiplied,
    Straight,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCamera {
    eye: Field<V3>,
    target: Field<V3>,
    up: Field<V3>,
    fov_y: Field<Num>,
    near: Field<Num>,
    far: Field<Num>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum RawShadingModel {
    Flat,
    Gouraud,
    Phong,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum RawSpecular {
    Phong,
    Blinn,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum RawInterpolation {
    Perspective,
    Screen,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum RawCull {
    Back,
    None,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawShading {
    model: Option<RawShadingModel>,
    specular: Option<RawSpecular>,
    interpolation: Option<RawInterpolation>,
    cull: Option<RawCull>,
    two_sided: Option<bool>,
    texture_filter: Option<RawFilter>,
    mip_levels: Field<u32>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum RawFilter {
    Nearest,
    Bilinear,
    Trilinear,
    #[serde(rename = "anisotropic", alias = "anisotropic-16")]
    Anisotropic,
    #[serde(rename = "anisotropic-2")]
    Anisotropic2,
    #[serde(rename = "anisotropic-4")]
    Anisotropic4,
    #[serde(rename = "anisotropic-8")]
    Anisotropic8,
}

#[derive(Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "lowercase")]
enum RawLightKind {
    Ambient,
    Point,
    Directional,
    Spot,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLight {
    #[serde(rename = "type")]
    kind: RawLightKind,
    position: Field<V3>,
    direction: Field<V3>,
    cutoff: Field<Num>,
    exponent: Field<Num>,
    color: Field<V3>,
    ambient: Field<V3>,
    diffuse: Field<V3>,
    specular: Field<V3>,
    attenuation: Field<V3>,
    shadows: Field<bool>,
}

#[derive(Deserialize, Clone, Copy, PartialEq)]
#[serde(rename_all = "lowercase")]
enum RawShape {
    Sphere,
    Plane,
    Cube,
    Torus,
    Cylinder,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum RawNormals {
    Auto,
    Flat,
    Smooth,
    Analytic,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum RawWeighting {
    Angle,
    Area,
    Uniform,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum RawFrontFace {
    Ccw,
    Cw,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObject {
    mesh: Field<String>,
    shape: Field<RawShape>,
    radius: Field<Num>,
    major_radius: Field<Num>,
    minor_radius: Field<Num>,
    height: Field<Num>,
    size: Field<Numbers>,
    segments: Field<u32>,
    rings: Field<u32>,
    subdivisions: Field<u32>,
    caps: Field<bool>,
    normals: Option<RawNormals>,
    crease_angle: Field<Num>,
    normal_weighting: Option<RawWeighting>,
    front_face: Option<RawFrontFace>,
    translate: Field<V3>,
    rotate: Field<V3>,
    scale: Field<Numbers>,
    material: Field<RawMaterial>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMaterial {
    ambient: Field<V3>,
    diffuse: Field<V3>,
    specular: Field<V3>,
    shininess: Field<Num>,
    blinn_shininess: Field<Num>,
    emission: Field<V3>,
    ambient_map: Field<RawMap>,
    diffuse_map: Field<RawMap>,
    specular_map: Field<RawMap>,
    shininess_map: Field<RawMap>,
    dissolve_map: Field<RawMap>,
    normal_map: Field<RawMap>,
}

/// A texture map: its file, or a table with the file and how it is read.
#[derive(Deserialize)]
#[serde(untagged)]
enum RawMap {
    File(String),
    Table(RawMapTable),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMapTable {
    file: String,
    wrap: Option<RawWrap>,
    srgb: Option<bool>,
    /// A normal map's x and y factor (MTL `-bm`).
    scale: Option<f64>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum RawWrap {
    Repeat,
    Clamp,
    Mirror,
}

/// `path` names the text in messages; meshes resolve against `folder`.
pub(super) fn parse(text: &str, path: &Path, folder: &Path) -> Result<Scene> {
    let ctx = Ctx { text, path, folder };
    let raw: RawScene = toml::from_str(text).map_err(|e| ctx.toml_error(&e))?;

    let output = ctx.output(raw.output)?;
    let camera = ctx.camera(raw.camera)?;
    let shading = match raw.shading {
        Some(raw) => shading(&ctx, raw)?,
        None => Shading::default(),
    };

    let lights = raw
        .light
        .iter()
        .enumerate()
        .map(|(index, light)| ctx.light(index, light))
        .collect::<Result<Vec<_>>>()?;
    if raw.object.is_empty() {
        return Err(Error::input(
            path.display().to_string(),
            "the scene has no [[object]]; it needs at least one",
        ));
    }
    let objects = raw
        .object
        .iter()
        .enumerate()
        .map(|(index, object)| ctx.object(index, object))
        .collect::<Result<Vec<_>>>()?;

    let mut scene = Scene {
        output,
        camera,
        shading,
        lights,
        objects,
        animation: Default::default(),
        source: path.to_path_buf(),
    };
    let easing = match raw.animation.and_then(|a| a.interpolation) {
        Some(RawEasing::Smooth) => crate::model::animation::Easing::Smooth,
        _ => crate::model::animation::Easing::Linear,
    };
    scene.animation = ctx.keyframes(&scene, &raw.keyframe, easing)?;
    // Every rule was applied above, where each key was read; this is the same check a scene
    // built in code gets, and the net for any rule the reading above would miss.
    scene.check()?;
    Ok(scene)
}

fn shading(ctx: &Ctx, raw: RawShading) -> Result<Shading> {
    let defaults = Shading::default();
    let mip_levels = match &raw.mip_levels {
        None => None,
        Some(_) => {
            let (min, max) = rules::MIP_LEVELS;
            Some(ctx.count(&raw.mip_levels, "shading.mip_levels", max, min, max)?)
        }
    };
    Ok(Shading {
        model: raw.model.map_or(defaults.model, |m| match m {
            RawShadingModel::Flat => ShadingModel::Flat,
            RawShadingModel::Gouraud => ShadingModel::Gouraud,
            RawShadingModel::Phong => ShadingModel::Phong,
        }),
        specular: raw.specular.map_or(defaults.specular, |s| match s {
            RawSpecular::Phong => SpecularModel::Phong,
            RawSpecular::Blinn => SpecularModel::Blinn,
        }),
        interpolation: raw.interpolation.map_or(defaults.interpolation, |i| match i {
            RawInterpolation::Perspective => Interpolation::Perspective,
            RawInterpolation::Screen => Interpolation::Screen,
        }),
        cull: raw.cull.map_or(defaults.cull, |c| match c {
            RawCull::Back => CullMode::Back,
            RawCull::None => CullMode::None,
        }),
        two_sided: raw.two_sided.unwrap_or(defaults.two_sided),
        texture_filter: raw.texture_filter.map_or(defaults.texture_filter, |f| match f {
            RawFilter::Nearest => TextureFilter::Nearest,
            RawFilter::Bilinear => TextureFilter::Bilinear,
            RawFilter::Trilinear => TextureFilter::Trilinear,
            RawFilter::Anisotropic => TextureFilter::Anisotropic16,
            RawFilter::Anisotropic2 => TextureFilter::Anisotropic2,
            RawFilter::Anisotropic4 => TextureFilter::Anisotropic4,
            RawFilter::Anisotropic8 => TextureFilter::Anisotropic8,
        }),
        mip_levels,
    })
}

struct Ctx<'a> {
    text: &'a str,
    path: &'a Path,
    folder: &'a Path,
}

impl Ctx<'_> {
    fn line(&self, span: &Range<usize>) -> usize {
        let end = span.start.min(self.text.len());
        self.text.as_bytes()[..end].iter().filter(|&&b| b == b'\n').count() + 1
    }

    fn error(&self, span: &Range<usize>, key: &str, message: impl std::fmt::Display) -> Error {
        Error::input(
            format!("{}:{}", self.path.display(), self.line(span)),
            format!("{key}: {message}"),
        )
    }

    fn toml_error(&self, error: &toml::de::Error) -> Error {
        let where_ = match error.span() {
            Some(span) => {
                let line = self.line(&span);
                let line_start =
                    self.text[..span.start.min(self.text.len())].rfind('\n').map_or(0, |i| i + 1);
                format!(
                    "{}:{}:{}",
                    self.path.display(),
                    line,
                    span.start.saturating_sub(line_start) + 1
                )
            }
            None => self.path.display().to_string(),
        };
        // toml's messages can span lines; the contract wants one.
        let message = error.message().split_whitespace().collect::<Vec<_>>().join(" ");
        Error::input(where_, message)
    }
}
