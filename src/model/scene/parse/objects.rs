//! The `[[object]]` sections: geometry (a mesh file or a procedural shape with its own keys),
//! normals, transform and material.

use super::*;
use crate::model::texture::{MaterialMaps, Texture, TextureMap, Wrap};
use std::sync::Arc;

impl Ctx<'_> {
    pub(super) fn object(&self, index: usize, spanned: &Spanned<RawObject>) -> Result<Object> {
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
                Geometry::Mesh(self.folder.join(mesh.get_ref()))
            }
            (None, Some(shape)) => {
                let built = self.shape(raw, index, *shape.get_ref())?;
                let triangles = super::shape_triangle_count(&built);
                if triangles > super::MAX_SHAPE_TRIANGLES {
                    return Err(self.error(
                        &shape.span(),
                        &format!("object[{index}]"),
                        rules::too_many_triangles(triangles),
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
            return Err(self.error(&spanned.span(), &key("normals"), rules::ANALYTIC_MESH));
        }
        let crease_angle =
            self.number_rule(&raw.crease_angle, &key("crease_angle"), 180.0, rules::ANGLE_0_180)?;
        let translate =
            self.vector_rule(&raw.translate, &key("translate"), DVec3::ZERO, rules::ANY_VECTOR)?;
        let rotate = self.vector_rule(&raw.rotate, &key("rotate"), DVec3::ZERO, rules::ANGLES)?;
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
                    return Err(self.error(&s.span(), &key("scale"), rules::SCALE_ZERO));
                }
                v
            }
        };
        let material = match &raw.material {
            None => Material::default(),
            Some(m) => self.material(m.get_ref(), index)?,
        };
        let normal_weighting = match raw.normal_weighting {
            None | Some(RawWeighting::Angle) => NormalWeighting::Angle,
            Some(RawWeighting::Area) => NormalWeighting::Area,
            Some(RawWeighting::Uniform) => NormalWeighting::Uniform,
        };
        let front_face = match raw.front_face {
            None | Some(RawFrontFace::Ccw) => FrontFace::Ccw,
            Some(RawFrontFace::Cw) => FrontFace::Cw,
        };
        let maps = match &raw.material {
            None => None,
            Some(m) => self.maps(m.get_ref(), index)?,
        };
        Ok(Object {
            geometry,
            normals,
            crease_angle,
            normal_weighting,
            front_face,
            transform: Transform { translate, rotate, scale },
            material,
            use_file_materials: raw.material.is_none(),
            maps,
            visible: true,
        })
    }

    pub(super) fn material(&self, raw: &RawMaterial, index: usize) -> Result<Material> {
        let d = Material::default();
        let key = |field: &str| format!("object[{index}].material.{field}");
        let shininess =
            self.number_rule(&raw.shininess, &key("shininess"), d.shininess, rules::AT_LEAST_0)?;
        Ok(Material {
            ambient: self.color(&raw.ambient, &key("ambient"), d.ambient)?,
            diffuse: self.color(&raw.diffuse, &key("diffuse"), d.diffuse)?,
            specular: self.color(&raw.specular, &key("specular"), d.specular)?,
            shininess,
            blinn_shininess: match raw.blinn_shininess {
                None => None,
                Some(_) => Some(self.number_rule(
                    &raw.blinn_shininess,
                    &key("blinn_shininess"),
                    0.0,
                    rules::AT_LEAST_0,
                )?),
            },
            emission: self.color(&raw.emission, &key("emission"), DVec3::ZERO)?,
        })
    }

    /// The material's texture maps (`diffuse_map = "wood.png"`, or a table with `file`, `wrap`
    /// and `srgb`; a `normal_map`'s with `scale`, never sRGB), each file read once, relative to the scene's folder; None without any.
    fn maps(&self, raw: &RawMaterial, index: usize) -> Result<Option<Arc<MaterialMaps>>> {
        let mut read: Vec<((std::path::PathBuf, bool), Arc<Texture>)> = Vec::new();
        let mut maps = MaterialMaps::default();
        let fields = [
            ("ambient_map", &raw.ambient_map, &mut maps.ambient),
            ("diffuse_map", &raw.diffuse_map, &mut maps.diffuse),
            ("specular_map", &raw.specular_map, &mut maps.specular),
            ("shininess_map", &raw.shininess_map, &mut maps.shininess),
            ("dissolve_map", &raw.dissolve_map, &mut maps.dissolve),
            ("normal_map", &raw.normal_map, &mut maps.normal),
        ];
        let mut normal_scale = 1.0;
        for (name, field, slot) in fields {
            let Some(spanned) = field else { continue };
            let (file, wrap, srgb, scale) = match spanned.get_ref() {
                RawMap::File(file) => (file, None, None, None),
                RawMap::Table(t) => (&t.file, t.wrap, t.srgb, t.scale),
            };
            let problem = match (name, srgb, scale) {
                ("normal_map", Some(true), _) => {
                    Some("srgb = true: a normal map's texels are directions, read as stored")
                }
                ("normal_map", _, Some(s)) if !(s.is_finite() && s.abs() <= 1e6) => {
                    Some("scale: expected a finite number of at most 1e6 in size")
                }
                ("normal_map", _, Some(s)) => {
                    normal_scale = s;
                    None
                }
                (_, _, Some(_)) => Some("scale is a normal map's key"),
                _ => None,
            };
            if let Some(problem) = problem {
                let key = format!("object[{index}].material.{name}");
                return Err(self.error(&spanned.span(), &key, problem));
            }
            let wrap = match wrap {
                None | Some(RawWrap::Repeat) => Wrap::Repeat,
                Some(RawWrap::Clamp) => Wrap::Clamp,
                Some(RawWrap::Mirror) => Wrap::Mirror,
            };
            let key = (self.folder.join(file), srgb.unwrap_or(false));
            let texture = match read.iter().find(|(k, _)| *k == key) {
                Some((_, texture)) => texture.clone(),
                None => {
                    let texture = Texture::read(&key.0, key.1).map_err(|e| {
                        self.error(&spanned.span(), &format!("object[{index}].material.{name}"), e)
                    })?;
                    let texture = Arc::new(texture);
                    read.push((key, texture.clone()));
                    texture
                }
            };
            let texture = match name {
                "dissolve_map" => Arc::new(texture.cut_out().map_err(|e| {
                    self.error(&spanned.span(), &format!("object[{index}].material.{name}"), e)
                })?),
                _ => texture,
            };
            *slot = Some(TextureMap { texture, wrap });
        }
        maps.normal_scale = normal_scale;
        Ok((!maps.is_empty()).then(|| Arc::new(maps)))
    }

    /// Rejects size keys that do not belong to `shape` (all of them for a mesh).
    pub(super) fn no_shape_keys(
        &self,
        raw: &RawObject,
        index: usize,
        shape: Option<RawShape>,
    ) -> Result<()> {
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

    pub(super) fn shape(&self, raw: &RawObject, index: usize, shape: RawShape) -> Result<Shape> {
        self.no_shape_keys(raw, index, Some(shape))?;
        let key = |field: &str| format!("object[{index}].{field}");
        let positive = rules::LENGTH.ok;
        let length = rules::LENGTH.expected;
        let count = |field: &Field<u32>, name: &str, default: u32, (min, max): (u32, u32)| {
            self.count(field, &key(name), default, min, max)
        };
        Ok(match shape {
            RawShape::Sphere => Shape::Sphere {
                radius: self.number(&raw.radius, &key("radius"), 1.0, positive, length)?,
                segments: count(&raw.segments, "segments", 32, rules::SEGMENTS)?,
                rings: count(&raw.rings, "rings", 16, rules::SPHERE_RINGS)?,
            },
            RawShape::Plane => {
                let size = match &raw.size {
                    None => [2.0, 2.0],
                    Some(s) => match s.get_ref().0.as_slice() {
                        [k] if *k > 0.0 => [*k, *k],
                        [x, z] if *x > 0.0 && *z > 0.0 => [*x, *z],
                        _ => return Err(self.error(&s.span(), &key("size"), rules::PLANE_SIZE)),
                    },
                };
                Shape::Plane {
                    size,
                    subdivisions: count(&raw.subdivisions, "subdivisions", 1, rules::SUBDIVISIONS)?,
                }
            }
            RawShape::Cube => {
                let size = match &raw.size {
                    None => 1.0,
                    Some(s) => match s.get_ref().0.as_slice() {
                        [k] if *k > 0.0 => *k,
                        _ => return Err(self.error(&s.span(), &key("size"), rules::CUBE_SIZE)),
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
                    |v| rules::minor_radius_ok(v, major_radius),
                    rules::MINOR_RADIUS_EXPECTED,
                )?;
                Shape::Torus {
                    major_radius,
                    minor_radius,
                    segments: count(&raw.segments, "segments", 32, rules::SEGMENTS)?,
                    rings: count(&raw.rings, "rings", 16, rules::TORUS_RINGS)?,
                }
            }
            RawShape::Cylinder => Shape::Cylinder {
                radius: self.number(&raw.radius, &key("radius"), 1.0, positive, length)?,
                height: self.number(&raw.height, &key("height"), 2.0, positive, length)?,
                segments: count(&raw.segments, "segments", 32, rules::SEGMENTS)?,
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
