//! The `[[object]]` sections: geometry (a mesh file or a procedural shape with its own keys),
//! normals, transform and material.

use super::*;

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
                let folder = self.path.parent().unwrap_or(Path::new(""));
                Geometry::Mesh(folder.join(mesh.get_ref()))
            }
            (None, Some(shape)) => {
                let built = self.shape(raw, index, *shape.get_ref())?;
                let triangles = super::shape_triangle_count(&built);
                if triangles > super::MAX_SHAPE_TRIANGLES {
                    return Err(self.error(
                        &shape.span(),
                        &format!("object[{index}]"),
                        format!(
                            "this tessellation makes {triangles} triangles; at most {} are allowed",
                            super::MAX_SHAPE_TRIANGLES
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

    pub(super) fn material(&self, raw: &RawMaterial, index: usize) -> Result<Material> {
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
