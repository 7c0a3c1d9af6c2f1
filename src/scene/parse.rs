//! TOML to `Scene`: serde reads the file into raw structs (unknown keys rejected, every value
//! wrapped in `Spanned` so that a later check can name its line), then `Ctx` checks ranges,
//! required keys and which keys apply to which light kind and shape.

use glam::DVec3;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::Deserialize;
use std::ops::Range;
use std::path::Path;
use toml::Spanned;

use super::*;
use crate::error::{Error, Result};

/// The most segments or rings of a procedural shape: 16384^2 quads is already 2^29 triangles.
const MAX_TESSELLATION: u32 = 16384;

/// The largest magnitude of any number in a scene. The GPU computes in f32: with every input
/// at most 1e18, a product of two (a material coefficient and a light's colour) stays finite,
/// so no term can be infinite when it is multiplied by zero (which would give NaN).
pub const MAX_MAGNITUDE: f64 = 1e18;

fn check_number<E: de::Error>(value: f64) -> std::result::Result<f64, E> {
    if !value.is_finite() {
        Err(E::custom(format!("expected a finite number, found {value}")))
    } else if value.abs() > MAX_MAGNITUDE {
        Err(E::custom(format!("expected a number within +-1e18, found {value:e}")))
    } else {
        Ok(value)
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

/// The widest spot cone that casts shadows: one perspective shadow map covers it (a wider
/// cone would need a cube map).
pub const MAX_SHADOW_CUTOFF: f64 = 80.0;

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
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOutput {
    width: Field<u32>,
    height: Field<u32>,
    background: Field<V3>,
    samples: Field<u32>,
    shadow_map_size: Field<u32>,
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
}

pub(super) fn parse(text: &str, path: &Path) -> Result<Scene> {
    let ctx = Ctx { text, path };
    let raw: RawScene = toml::from_str(text).map_err(|e| ctx.toml_error(&e))?;

    let output = ctx.output(raw.output)?;
    let camera = ctx.camera(raw.camera)?;
    let shading = raw.shading.map(shading).unwrap_or_default();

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

    Ok(Scene { output, camera, shading, lights, objects, source: path.to_path_buf() })
}

fn shading(raw: RawShading) -> Shading {
    let defaults = Shading::default();
    Shading {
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
    }
}

struct Ctx<'a> {
    text: &'a str,
    path: &'a Path,
}

fn non_negative(v: DVec3) -> bool {
    v.min_element() >= 0.0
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

    fn number(
        &self,
        field: &Field<Num>,
        key: &str,
        default: f64,
        ok: impl Fn(f64) -> bool,
        expected: &str,
    ) -> Result<f64> {
        match field {
            None => Ok(default),
            Some(spanned) => {
                let value = spanned.get_ref().0;
                if ok(value) {
                    Ok(value)
                } else {
                    Err(self.error(
                        &spanned.span(),
                        key,
                        format!("expected {expected}, found {value}"),
                    ))
                }
            }
        }
    }

    fn vector(
        &self,
        field: &Field<V3>,
        key: &str,
        default: DVec3,
        ok: impl Fn(DVec3) -> bool,
        expected: &str,
    ) -> Result<DVec3> {
        match field {
            None => Ok(default),
            Some(spanned) => {
                let value = spanned.get_ref().0;
                if ok(value) {
                    Ok(value)
                } else {
                    Err(self.error(
                        &spanned.span(),
                        key,
                        format!("expected {expected}, found {:?}", value.to_array()),
                    ))
                }
            }
        }
    }

    fn color(&self, field: &Field<V3>, key: &str, default: DVec3) -> Result<DVec3> {
        self.vector(field, key, default, non_negative, "a colour of 3 numbers, none negative")
    }

    fn count(
        &self,
        field: &Field<u32>,
        key: &str,
        default: u32,
        min: u32,
        max: u32,
    ) -> Result<u32> {
        match field {
            None => Ok(default),
            Some(spanned) => {
                let value = *spanned.get_ref();
                if (min..=max).contains(&value) {
                    Ok(value)
                } else {
                    Err(self.error(
                        &spanned.span(),
                        key,
                        format!("expected a whole number in {min}..={max}, found {value}"),
                    ))
                }
            }
        }
    }

    fn output(&self, raw: Option<RawOutput>) -> Result<Output> {
        let defaults = Output::default();
        let Some(raw) = raw else { return Ok(defaults) };
        // The device's own limit is checked when rendering; u32::MAX here only rules out 0.
        let width = self.count(&raw.width, "output.width", defaults.width, 1, u32::MAX)?;
        let height = self.count(&raw.height, "output.height", defaults.height, 1, u32::MAX)?;
        let background = self.color(&raw.background, "output.background", defaults.background)?;
        let samples = match &raw.samples {
            None => defaults.samples,
            Some(spanned) => {
                let value = *spanned.get_ref();
                if ![1, 2, 4, 8].contains(&value) {
                    return Err(self.error(
                        &spanned.span(),
                        "output.samples",
                        format!("expected 1, 2, 4 or 8, found {value}"),
                    ));
                }
                value
            }
        };
        // The device's limit is checked when a shadowed scene is uploaded.
        let shadow_map_size = self.count(
            &raw.shadow_map_size,
            "output.shadow_map_size",
            defaults.shadow_map_size,
            16,
            u32::MAX,
        )?;
        Ok(Output { width, height, background, samples, shadow_map_size })
    }

    fn camera(&self, raw: Option<RawCamera>) -> Result<Camera> {
        let d = Camera::default();
        let Some(raw) = raw else { return Ok(d) };
        let any = |_: DVec3| true;
        let eye = self.vector(&raw.eye, "camera.eye", d.eye, any, "3 numbers")?;
        let target = self.vector(&raw.target, "camera.target", d.target, any, "3 numbers")?;
        let up = self.vector(
            &raw.up,
            "camera.up",
            d.up,
            |v| v.length_squared() > 0.0,
            "a non-zero vector",
        )?;
        let fov_y = self.number(
            &raw.fov_y,
            "camera.fov_y",
            d.fov_y,
            |v| v > 0.0 && v < 180.0,
            "an angle in degrees strictly between 0 and 180",
        )?;
        let near = self.number(
            &raw.near,
            "camera.near",
            d.near,
            |v| v > 0.0,
            "a distance greater than 0",
        )?;
        let far = self.number(
            &raw.far,
            "camera.far",
            d.far,
            |v| v > near,
            "a distance greater than camera.near",
        )?;
        let forward = target - eye;
        if forward.length_squared() == 0.0 {
            let span = raw.target.as_ref().or(raw.eye.as_ref()).map(|s| s.span()).unwrap_or(0..0);
            return Err(self.error(&span, "camera.target", "must differ from camera.eye"));
        }
        if forward.normalize().cross(up.normalize()).length_squared() < 1e-12 {
            let span = raw.up.as_ref().map(|s| s.span()).unwrap_or(0..0);
            return Err(self.error(
                &span,
                "camera.up",
                "must not be parallel to the view direction (target - eye)",
            ));
        }
        Ok(Camera { eye, target, up, fov_y, near, far })
    }

    fn light(&self, index: usize, spanned: &Spanned<RawLight>) -> Result<Light> {
        let raw = spanned.get_ref();
        let (kind, name) = match raw.kind {
            RawLightKind::Ambient => (LightKind::Ambient, "ambient"),
            RawLightKind::Point => (LightKind::Point, "point"),
            RawLightKind::Directional => (LightKind::Directional, "directional"),
            RawLightKind::Spot => (LightKind::Spot, "spot"),
        };
        let key = |field: &str| format!("light[{index}] ({name}).{field}");
        let positional = matches!(kind, LightKind::Point | LightKind::Spot);
        let directed = matches!(kind, LightKind::Directional | LightKind::Spot);
        let spot = kind == LightKind::Spot;
        let ambient_only = kind == LightKind::Ambient;
        let applies: [(&str, Option<Range<usize>>, bool, &str); 9] = [
            (
                "position",
                raw.position.as_ref().map(|s| s.span()),
                positional,
                "point and spot lights",
            ),
            (
                "direction",
                raw.direction.as_ref().map(|s| s.span()),
                directed,
                "directional and spot lights",
            ),
            ("cutoff", raw.cutoff.as_ref().map(|s| s.span()), spot, "spot lights"),
            ("exponent", raw.exponent.as_ref().map(|s| s.span()), spot, "spot lights"),
            (
                "attenuation",
                raw.attenuation.as_ref().map(|s| s.span()),
                positional,
                "point and spot lights",
            ),
            (
                "shadows",
                raw.shadows.as_ref().map(|s| s.span()),
                !ambient_only,
                "point, directional and spot lights",
            ),
            (
                "color",
                raw.color.as_ref().map(|s| s.span()),
                ambient_only,
                "ambient lights (others use ambient, diffuse, specular)",
            ),
            (
                "diffuse",
                raw.diffuse.as_ref().map(|s| s.span()),
                !ambient_only,
                "point, directional and spot lights",
            ),
            (
                "specular",
                raw.specular.as_ref().map(|s| s.span()),
                !ambient_only,
                "point, directional and spot lights",
            ),
        ];
        for (field, span, allowed, which) in applies {
            if let (Some(span), false) = (span, allowed) {
                return Err(self.error(&span, &key(field), format!("applies only to {which}")));
            }
        }
        let required = |present: bool, field: &str| {
            if present {
                Ok(())
            } else {
                Err(self.error(
                    &spanned.span(),
                    &key(field),
                    format!("is required for {name} lights"),
                ))
            }
        };
        if positional {
            required(raw.position.is_some(), "position")?;
        }
        if directed {
            required(raw.direction.is_some(), "direction")?;
        }
        if spot {
            required(raw.cutoff.is_some(), "cutoff")?;
        }
        let nonzero = |v: DVec3| v.length_squared() > 0.0 && v.length_squared().is_finite();
        let position =
            self.vector(&raw.position, &key("position"), DVec3::ZERO, |_| true, "3 numbers")?;
        let direction = self.vector(
            &raw.direction,
            &key("direction"),
            DVec3::ZERO,
            nonzero,
            "a non-zero vector",
        )?;
        let cutoff = self.number(
            &raw.cutoff,
            &key("cutoff"),
            0.0,
            |v| (0.0..=180.0).contains(&v),
            "an angle in degrees in 0..=180",
        )?;
        let exponent = self.number(
            &raw.exponent,
            &key("exponent"),
            0.0,
            |v| v >= 0.0,
            "a number of at least 0",
        )?;
        let attenuation = self.vector(
            &raw.attenuation,
            &key("attenuation"),
            DVec3::X,
            |v| non_negative(v) && v.max_element() > 0.0,
            "[a, b, c], none negative and not all zero",
        )?;
        let shadows = raw.shadows.as_ref().is_some_and(|s| *s.get_ref());
        if let (true, true, Some(span)) =
            (shadows, spot && cutoff > MAX_SHADOW_CUTOFF, raw.shadows.as_ref().map(|s| s.span()))
        {
            return Err(self.error(
                &span,
                &key("shadows"),
                format!(
                    "a spot's shadow map covers cutoffs up to {MAX_SHADOW_CUTOFF} degrees; this one's is {cutoff}"
                ),
            ));
        }
        let color = self.color(&raw.color, &key("color"), DVec3::ZERO)?;
        let own_ambient = self.color(&raw.ambient, &key("ambient"), DVec3::ZERO)?;
        Ok(Light {
            kind,
            position,
            direction: if directed { direction.normalize() } else { DVec3::ZERO },
            cutoff,
            exponent,
            ambient: color + own_ambient,
            diffuse: self.color(&raw.diffuse, &key("diffuse"), DVec3::ZERO)?,
            specular: self.color(&raw.specular, &key("specular"), DVec3::ZERO)?,
            attenuation,
            shadows,
        })
    }

    fn object(&self, index: usize, spanned: &Spanned<RawObject>) -> Result<Object> {
        let raw = spanned.get_ref();
        let key = |field: &str| format!("object[{index}].{field}");
        let geometry = match (&raw.mesh, &raw.shape) {
            (Some(_), Some(shape)) => {
                return Err(self.error(
                    &shape.span(),
                    &key("shape"),
                    "an object has either `mesh` or `shape`, not both",
                ));
            }
            (None, None) => {
                return Err(self.error(&spanned.span(), &format!("object[{index}]"), "needs `mesh = \"file.obj\"` or `shape = \"sphere\"` (or plane, cube, torus, cylinder)"));
            }
            (Some(mesh), None) => {
                self.no_shape_keys(raw, index, None)?;
                let folder = self.path.parent().unwrap_or(Path::new(""));
                Geometry::Mesh(folder.join(mesh.get_ref()))
            }
            (None, Some(shape)) => {
                let built = self.shape(raw, index, *shape.get_ref())?;
                let triangles = crate::mesh::shape_triangle_count(&built);
                if triangles > crate::mesh::MAX_SHAPE_TRIANGLES {
                    return Err(self.error(
                        &shape.span(),
                        &format!("object[{index}]"),
                        format!(
                            "this tessellation makes {triangles} triangles; at most {} are allowed",
                            crate::mesh::MAX_SHAPE_TRIANGLES
                        ),
                    ));
                }
                Geometry::Shape(built)
            }
        };
        let normals = match raw.normals.unwrap_or(RawNormals::Auto) {
            RawNormals::Auto => NormalMode::Auto,
            RawNormals::Flat => NormalMode::Flat,
            RawNormals::Smooth => NormalMode::Smooth,
            RawNormals::Analytic => NormalMode::Analytic,
        };
        if normals == NormalMode::Analytic && matches!(geometry, Geometry::Mesh(_)) {
            return Err(self.error(
                &spanned.span(),
                &key("normals"),
                "\"analytic\" needs a procedural `shape`; a mesh has auto, flat or smooth",
            ));
        }
        let crease_angle = self.number(
            &raw.crease_angle,
            &key("crease_angle"),
            180.0,
            |v| (0.0..=180.0).contains(&v),
            "an angle in degrees in 0..=180",
        )?;
        let any = |_: DVec3| true;
        let translate =
            self.vector(&raw.translate, &key("translate"), DVec3::ZERO, any, "3 numbers")?;
        let rotate =
            self.vector(&raw.rotate, &key("rotate"), DVec3::ZERO, any, "3 angles in degrees")?;
        let scale = match &raw.scale {
            None => DVec3::ONE,
            Some(s) => {
                let v = match s.get_ref().0.as_slice() {
                    [k] => DVec3::splat(*k),
                    [x, y, z] => DVec3::new(*x, *y, *z),
                    other => {
                        return Err(self.error(
                            &s.span(),
                            &key("scale"),
                            format!(
                                "expected one number or 3 numbers, found {} numbers",
                                other.len()
                            ),
                        ))
                    }
                };
                if v.x == 0.0 || v.y == 0.0 || v.z == 0.0 {
                    return Err(self.error(
                        &s.span(),
                        &key("scale"),
                        "no component may be 0 (the normal matrix would not exist)",
                    ));
                }
                v
            }
        };
        let material = match &raw.material {
            None => Material::default(),
            Some(m) => self.material(m.get_ref(), index)?,
        };
        Ok(Object {
            geometry,
            normals,
            crease_angle,
            transform: Transform { translate, rotate, scale },
            material,
        })
    }

    fn material(&self, raw: &RawMaterial, index: usize) -> Result<Material> {
        let d = Material::default();
        let key = |field: &str| format!("object[{index}].material.{field}");
        let shininess = self.number(
            &raw.shininess,
            &key("shininess"),
            d.shininess,
            |v| v >= 0.0,
            "a number of at least 0",
        )?;
        Ok(Material {
            ambient: self.color(&raw.ambient, &key("ambient"), d.ambient)?,
            diffuse: self.color(&raw.diffuse, &key("diffuse"), d.diffuse)?,
            specular: self.color(&raw.specular, &key("specular"), d.specular)?,
            shininess,
            blinn_shininess: self.number(
                &raw.blinn_shininess,
                &key("blinn_shininess"),
                4.0 * shininess,
                |v| v >= 0.0,
                "a number of at least 0",
            )?,
            emission: self.color(&raw.emission, &key("emission"), DVec3::ZERO)?,
        })
    }

    /// Rejects size keys that do not belong to `shape` (all of them for a mesh).
    fn no_shape_keys(&self, raw: &RawObject, index: usize, shape: Option<RawShape>) -> Result<()> {
        use RawShape::*;
        type KeyUse<'a> = (&'a str, Option<Range<usize>>, &'a [RawShape]);
        let keys: [KeyUse; 9] = [
            ("radius", raw.radius.as_ref().map(|s| s.span()), &[Sphere, Cylinder]),
            ("major_radius", raw.major_radius.as_ref().map(|s| s.span()), &[Torus]),
            ("minor_radius", raw.minor_radius.as_ref().map(|s| s.span()), &[Torus]),
            ("height", raw.height.as_ref().map(|s| s.span()), &[Cylinder]),
            ("size", raw.size.as_ref().map(|s| s.span()), &[Plane, Cube]),
            ("segments", raw.segments.as_ref().map(|s| s.span()), &[Sphere, Torus, Cylinder]),
            ("rings", raw.rings.as_ref().map(|s| s.span()), &[Sphere, Torus]),
            ("subdivisions", raw.subdivisions.as_ref().map(|s| s.span()), &[Plane]),
            ("caps", raw.caps.as_ref().map(|s| s.span()), &[Cylinder]),
        ];
        for (field, span, shapes) in keys {
            if let Some(span) = span {
                if !shape.is_some_and(|s| shapes.contains(&s)) {
                    let owner = match shape {
                        Some(s) => format!("a {}", shape_name(s)),
                        None => "a mesh".to_string(),
                    };
                    return Err(self.error(
                        &span,
                        &format!("object[{index}].{field}"),
                        format!("does not apply to {owner}"),
                    ));
                }
            }
        }
        Ok(())
    }

    fn shape(&self, raw: &RawObject, index: usize, shape: RawShape) -> Result<Shape> {
        self.no_shape_keys(raw, index, Some(shape))?;
        let key = |field: &str| format!("object[{index}].{field}");
        let positive = |v: f64| v > 0.0;
        let length = "a length greater than 0";
        let m = MAX_TESSELLATION;
        Ok(match shape {
            RawShape::Sphere => Shape::Sphere {
                radius: self.number(&raw.radius, &key("radius"), 1.0, positive, length)?,
                segments: self.count(&raw.segments, &key("segments"), 32, 3, m)?,
                rings: self.count(&raw.rings, &key("rings"), 16, 2, m)?,
            },
            RawShape::Plane => {
                let size = match &raw.size {
                    None => [2.0, 2.0],
                    Some(s) => match s.get_ref().0.as_slice() {
                        [k] if *k > 0.0 => [*k, *k],
                        [x, z] if *x > 0.0 && *z > 0.0 => [*x, *z],
                        _ => {
                            return Err(self.error(
                                &s.span(),
                                &key("size"),
                                "expected one length or [x, z], each greater than 0",
                            ))
                        }
                    },
                };
                Shape::Plane {
                    size,
                    subdivisions: self.count(&raw.subdivisions, &key("subdivisions"), 1, 1, m)?,
                }
            }
            RawShape::Cube => {
                let size = match &raw.size {
                    None => 1.0,
                    Some(s) => match s.get_ref().0.as_slice() {
                        [k] if *k > 0.0 => *k,
                        _ => {
                            return Err(self.error(
                                &s.span(),
                                &key("size"),
                                "expected one edge length greater than 0",
                            ))
                        }
                    },
                };
                Shape::Cube { size }
            }
            RawShape::Torus => {
                let major_radius =
                    self.number(&raw.major_radius, &key("major_radius"), 1.0, positive, length)?;
                let minor_radius = self.number(
                    &raw.minor_radius,
                    &key("minor_radius"),
                    0.25,
                    |v| v > 0.0 && v < major_radius,
                    "a length greater than 0 and less than major_radius",
                )?;
                Shape::Torus {
                    major_radius,
                    minor_radius,
                    segments: self.count(&raw.segments, &key("segments"), 32, 3, m)?,
                    rings: self.count(&raw.rings, &key("rings"), 16, 3, m)?,
                }
            }
            RawShape::Cylinder => Shape::Cylinder {
                radius: self.number(&raw.radius, &key("radius"), 1.0, positive, length)?,
                height: self.number(&raw.height, &key("height"), 2.0, positive, length)?,
                segments: self.count(&raw.segments, &key("segments"), 32, 3, m)?,
                caps: raw.caps.as_ref().is_none_or(|c| *c.get_ref()),
            },
        })
    }
}

fn shape_name(shape: RawShape) -> &'static str {
    match shape {
        RawShape::Sphere => "sphere",
        RawShape::Plane => "plane",
        RawShape::Cube => "cube",
        RawShape::Torus => "torus",
        RawShape::Cylinder => "cylinder",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_str(text: &str) -> Result<Scene> {
        parse(text, Path::new("dir/scene.toml"))
    }

    const MINIMAL: &str = "[[object]]\nshape = \"sphere\"\n";

    fn message(text: &str) -> String {
        match parse_str(text) {
            Ok(_) => panic!("expected an error for:\n{text}"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn defaults_are_the_contracts() {
        let scene = parse_str(MINIMAL).unwrap();
        assert_eq!(scene.output, Output::default());
        assert_eq!((scene.output.width, scene.output.height, scene.output.samples), (640, 480, 1));
        assert_eq!(scene.camera.eye, DVec3::new(0.0, 1.0, 4.0));
        assert_eq!(scene.camera.fov_y, 45.0);
        assert_eq!(scene.shading, Shading::default());
        let object = &scene.objects[0];
        assert_eq!(
            object.geometry,
            Geometry::Shape(Shape::Sphere { radius: 1.0, segments: 32, rings: 16 })
        );
        assert_eq!(object.material.blinn_shininess, 200.0);
        assert_eq!(object.crease_angle, 180.0);
    }

    #[test]
    fn full_scene_parses() {
        let text = r#"
[output]
width = 320
height = 200
background = [0.1, 0.2, 0.3]
samples = 4
[camera]
eye = [0, 0, 5]
fov_y = 30
[shading]
model = "gouraud"
specular = "blinn"
interpolation = "screen"
cull = "none"
two_sided = true
[[light]]
type = "ambient"
color = [0.1, 0.1, 0.1]
[[light]]
type = "point"
position = [2.0, 3.0, 2.0]
diffuse = [0.8, 0.8, 0.8]
attenuation = [1.0, 0.5, 0.25]
ambient = [0.05, 0.0, 0.0]
[[light]]
type = "directional"
direction = [0, -2, 0]
specular = [1, 1, 1]
[[light]]
type = "spot"
position = [0, 4, 0]
direction = [0, -1, 0]
cutoff = 30
exponent = 8
[[object]]
mesh = "meshes/roof.obj"
normals = "smooth"
crease_angle = 60
scale = 2
rotate = [0, 90, 0]
material = { diffuse = [1, 0, 0], shininess = 10 }
"#;
        let scene = parse_str(text).unwrap();
        assert_eq!(scene.output.samples, 4);
        assert_eq!(scene.shading.model, ShadingModel::Gouraud);
        assert_eq!(scene.shading.specular, SpecularModel::Blinn);
        assert_eq!(scene.shading.interpolation, Interpolation::Screen);
        assert!(scene.shading.two_sided);
        assert_eq!(scene.lights.len(), 4);
        assert_eq!(scene.lights[2].direction, DVec3::new(0.0, -1.0, 0.0));
        assert_eq!(scene.lights[1].attenuation, DVec3::new(1.0, 0.5, 0.25));
        assert!((scene.ambient_sum() - DVec3::new(0.15, 0.1, 0.1)).length() < 1e-15);
        let object = &scene.objects[0];
        assert_eq!(object.geometry, Geometry::Mesh(Path::new("dir/meshes/roof.obj").to_path_buf()));
        assert_eq!(object.transform.scale, DVec3::splat(2.0));
        assert_eq!(object.material.diffuse, DVec3::X);
        assert_eq!(object.material.blinn_shininess, 40.0);
        assert_eq!(object.material.ambient, DVec3::splat(0.1));
    }

    #[test]
    fn errors_name_file_line_and_key() {
        let m = message("[output]\nwidht = 3\n[[object]]\nshape = \"cube\"\n");
        assert!(m.starts_with("dir/scene.toml:2:1: "), "{m}");
        assert!(m.contains("unknown field `widht`"), "{m}");
        assert!(!m.contains('\n'), "{m}");

        let m = message("[output]\nwidth = 0\n[[object]]\nshape = \"cube\"\n");
        assert!(m.starts_with("dir/scene.toml:2: output.width:"), "{m}");

        let m = message(
            "[[light]]\ntype = \"point\"\ndiffuse = [1, 1, 1]\n[[object]]\nshape = \"cube\"\n",
        );
        assert!(m.contains("light[0] (point).position: is required"), "{m}");

        let m = message("[[light]]\ntype = \"point\"\nposition = [0, 0, 0]\ncutoff = 3\n[[object]]\nshape = \"cube\"\n");
        assert!(
            m.starts_with("dir/scene.toml:4: light[0] (point).cutoff: applies only to spot"),
            "{m}"
        );
    }

    #[test]
    fn shadows_are_for_direct_lights_and_spots_a_map_can_cover() {
        let m = message("[[light]]\ntype = \"ambient\"\ncolor = [1, 1, 1]\nshadows = true\n[[object]]\nshape = \"cube\"\n");
        assert!(
            m.starts_with(
                "dir/scene.toml:4: light[0] (ambient).shadows: applies only to point, directional and spot"
            ),
            "{m}"
        );
        let point = "[[light]]\ntype = \"point\"\nposition = [0, 1, 0]\nshadows = true\n[[object]]\nshape = \"cube\"\n";
        assert!(Scene::from_toml(point, Path::new("dir/scene.toml")).unwrap().lights[0].shadows);
        let m = message("[[light]]\ntype = \"spot\"\nposition = [0, 1, 0]\ndirection = [0, -1, 0]\ncutoff = 85\nshadows = true\n[[object]]\nshape = \"cube\"\n");
        assert!(m.starts_with("dir/scene.toml:6: light[0] (spot).shadows: a spot's shadow map covers cutoffs up to 80"), "{m}");
        let text = "[[light]]\ntype = \"directional\"\ndirection = [0, -1, 0]\nshadows = true\n[[light]]\ntype = \"spot\"\nposition = [0, 1, 0]\ndirection = [0, -1, 0]\ncutoff = 80\nshadows = false\n[[object]]\nshape = \"cube\"\n";
        let scene = Scene::from_toml(text, Path::new("dir/scene.toml")).unwrap();
        assert!(scene.lights[0].shadows && !scene.lights[1].shadows);
        let m = message("[[light]]\ntype = \"directional\"\ndirection = [0, -1, 0]\nshadows = 1\n[[object]]\nshape = \"cube\"\n");
        assert!(m.starts_with("dir/scene.toml:4"), "{m}");
        let m = message("[output]\nshadow_map_size = 8\n[[object]]\nshape = \"cube\"\n");
        assert!(
            m.starts_with(
                "dir/scene.toml:2: output.shadow_map_size: expected a whole number in 16.."
            ),
            "{m}"
        );
        let sized = "[output]\nshadow_map_size = 512\n[[object]]\nshape = \"cube\"\n";
        assert_eq!(
            Scene::from_toml(sized, Path::new("dir/scene.toml")).unwrap().output.shadow_map_size,
            512
        );
    }

    #[test]
    fn rejects_bad_values() {
        let cases = [
            ("[camera]\nfov_y = nan\n", "finite"),
            ("[camera]\nnear = inf\n", "finite"),
            (
                "[[light]]\ntype = \"point\"\nposition = [0, 0, 0]\ndiffuse = [1e39, 1, 1]\n",
                "within +-1e18",
            ),
            ("[camera]\neye = [0, 0, -2e20]\n", "within +-1e18"),
            ("[output]\nbackground = [1, 2]\n", "3 numbers"),
            ("[output]\nsamples = 3\n", "expected 1, 2, 4 or 8"),
            ("[output]\nheight = -4\n", "u32"),
            ("[camera]\nup = [0, 0, 0]\n", "camera.up"),
            ("[camera]\neye = [0, 0, 0]\n", "must differ"),
            ("[camera]\nup = [0, 0, 1]\neye = [0, 0, 5]\n", "parallel"),
            ("[camera]\nnear = 2.0\nfar = 1.0\n", "camera.far"),
            ("[shading]\nmodel = \"toon\"\n", "unknown variant `toon`"),
            ("[[light]]\ntype = \"directional\"\ndirection = [0, 0, 0]\n", "non-zero"),
            (
                "[[light]]\ntype = \"spot\"\nposition = [0, 0, 0]\ndirection = [0, 1, 0]\n",
                "cutoff: is required",
            ),
            ("[[light]]\ntype = \"sun\"\n", "unknown variant `sun`"),
            (
                "[[light]]\ntype = \"point\"\nposition = [0,0,0]\nattenuation = [0, 0, 0]\n",
                "not all zero",
            ),
            (
                "[[light]]\ntype = \"point\"\nposition = [0,0,0]\ndiffuse = [-1, 0, 0]\n",
                "none negative",
            ),
        ];
        for (text, expected) in cases {
            let m = message(&format!("{text}[[object]]\nshape = \"sphere\"\n"));
            assert!(m.contains(expected), "{text:?} gave {m:?}, wanted {expected:?}");
            assert!(m.starts_with("dir/scene.toml:"), "{m}");
            assert!(!m.contains('\n'), "{m}");
        }
    }

    #[test]
    fn rejects_bad_objects() {
        let cases = [
            ("", "at least one"),
            ("[[object]]\nscale = 1\n", "needs `mesh"),
            ("[[object]]\nshape = \"sphere\"\nmesh = \"a.obj\"\n", "not both"),
            ("[[object]]\nshape = \"sphere\"\nmaterial = { shininess = -1 }\n", "shininess"),
            ("[[object]]\nshape = \"sphere\"\nsegments = 2\n", "object[0].segments"),
            ("[[object]]\nshape = \"cube\"\nsegments = 8\n", "does not apply to a cube"),
            ("[[object]]\nmesh = \"a.obj\"\nradius = 8\n", "does not apply to a mesh"),
            ("[[object]]\nmesh = \"a.obj\"\nnormals = \"analytic\"\n", "analytic"),
            ("[[object]]\nshape = \"sphere\"\nscale = [1, 0, 1]\n", "may be 0"),
            ("[[object]]\nshape = \"sphere\"\nscale = [1, 1]\n", "one number or 3"),
            ("[[object]]\nshape = \"torus\"\nminor_radius = 2\n", "less than major_radius"),
            (
                "[[object]]\nshape = \"sphere\"\nmaterial = { colour = [1, 1, 1] }\n",
                "unknown field `colour`",
            ),
            ("[[object]]\nshape = \"sphere\"\ncrease_angle = 200\n", "crease_angle"),
            ("[[object]]\nshape = \"sphere\"\nradius = \"big\"\n", "invalid type"),
            ("[[object]\n", "dir/scene.toml:1"),
            (
                "[[object]]\nshape = \"sphere\"\nsegments = 16384\nrings = 16384\n",
                "at most 33554432",
            ),
        ];
        for (text, expected) in cases {
            let m = message(text);
            assert!(m.contains(expected), "{text:?} gave {m:?}, wanted {expected:?}");
            assert!(!m.contains('\n'), "{m}");
        }
    }
}
