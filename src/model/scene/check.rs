//! `Scene::check`: the rules of `scene::rules` applied to a scene however it was made. The
//! TOML parser applies the same rules as it reads (naming lines) and this at the end; a scene
//! built in code is checked here when it is uploaded. The keys and words are the parser's,
//! so a code-built scene gets the scene file's errors, located at its `source` (or "scene").

use glam::DVec3;

use super::rules::{self, number_problem, Rule};
use super::*;
use crate::error::{Error, Result};

struct Check<'a> {
    scene: &'a Scene,
}

impl Check<'_> {
    fn fail(&self, key: &str, message: impl std::fmt::Display) -> Error {
        let where_ = if self.scene.source.as_os_str().is_empty() {
            "scene".to_string()
        } else {
            self.scene.source.display().to_string()
        };
        Error::input(where_, format!("{key}: {message}"))
    }

    fn finite(&self, key: &str, values: &[f64]) -> Result<()> {
        match values.iter().find_map(|&v| number_problem(v)) {
            Some(problem) => Err(self.fail(key, problem)),
            None => Ok(()),
        }
    }

    fn number(&self, key: &str, value: f64, rule: Rule<f64>) -> Result<()> {
        self.finite(key, &[value])?;
        if (rule.ok)(value) {
            Ok(())
        } else {
            Err(self.fail(key, format!("expected {}, found {value}", rule.expected)))
        }
    }

    fn vector(&self, key: &str, value: DVec3, rule: Rule<DVec3>) -> Result<()> {
        self.finite(key, &value.to_array())?;
        if (rule.ok)(value) {
            Ok(())
        } else {
            Err(self.fail(key, format!("expected {}, found {:?}", rule.expected, value.to_array())))
        }
    }

    fn count(&self, key: &str, value: u32, (min, max): (u32, u32)) -> Result<()> {
        if (min..=max).contains(&value) {
            Ok(())
        } else {
            Err(self
                .fail(key, format!("expected {}, found {value}", rules::count_expected(min, max))))
        }
    }

    fn output(&self) -> Result<()> {
        let o = &self.scene.output;
        self.count("output.width", o.width, rules::OUTPUT_SIZE)?;
        self.count("output.height", o.height, rules::OUTPUT_SIZE)?;
        self.vector("output.background", o.background, rules::COLOUR)?;
        if !(rules::SAMPLES.ok)(o.samples) {
            return Err(self.fail(
                "output.samples",
                format!("expected {}, found {}", rules::SAMPLES.expected, o.samples),
            ));
        }
        self.count("output.shadow_map_size", o.shadow_map_size, rules::SHADOW_MAP_SIZE)
    }

    fn camera(&self) -> Result<()> {
        let c = &self.scene.camera;
        self.vector("camera.eye", c.eye, rules::ANY_VECTOR)?;
        self.vector("camera.target", c.target, rules::ANY_VECTOR)?;
        self.vector("camera.up", c.up, rules::NON_ZERO_VECTOR)?;
        self.number("camera.fov_y", c.fov_y, rules::FIELD_OF_VIEW)?;
        self.number("camera.near", c.near, rules::NEAR)?;
        self.finite("camera.far", &[c.far])?;
        if !rules::far_ok(c.far, c.near) {
            return Err(self
                .fail("camera.far", format!("expected {}, found {}", rules::FAR_EXPECTED, c.far)));
        }
        if (c.target - c.eye).length_squared() == 0.0 {
            return Err(self.fail("camera.target", rules::EYE_IS_TARGET));
        }
        if rules::up_parallel(c.eye, c.target, c.up) {
            return Err(self.fail("camera.up", rules::UP_PARALLEL));
        }
        Ok(())
    }

    fn light(&self, index: usize, light: &Light) -> Result<()> {
        let name = match light.kind {
            LightKind::Ambient => "ambient",
            LightKind::Point => "point",
            LightKind::Directional => "directional",
            LightKind::Spot => "spot",
        };
        let key = |field: &str| format!("light[{index}] ({name}).{field}");
        let positional = matches!(light.kind, LightKind::Point | LightKind::Spot);
        let directed = matches!(light.kind, LightKind::Directional | LightKind::Spot);
        self.vector(&key("ambient"), light.ambient, rules::COLOUR)?;
        if light.kind == LightKind::Ambient {
            if light.shadows {
                return Err(self
                    .fail(&key("shadows"), "applies only to point, directional and spot lights"));
            }
            return Ok(());
        }
        if positional {
            self.vector(&key("position"), light.position, rules::ANY_VECTOR)?;
            self.vector(&key("attenuation"), light.attenuation, rules::ATTENUATION)?;
        }
        if directed {
            self.vector(&key("direction"), light.direction, rules::NON_ZERO_VECTOR)?;
        }
        if light.kind == LightKind::Spot {
            self.number(&key("cutoff"), light.cutoff, rules::ANGLE_0_180)?;
            self.number(&key("exponent"), light.exponent, rules::AT_LEAST_0)?;
            if light.shadows && light.cutoff > rules::MAX_SHADOW_CUTOFF {
                return Err(self.fail(&key("shadows"), rules::wide_shadowed_spot(light.cutoff)));
            }
        }
        self.vector(&key("diffuse"), light.diffuse, rules::COLOUR)?;
        self.vector(&key("specular"), light.specular, rules::COLOUR)
    }

    fn object(&self, index: usize, object: &Object) -> Result<()> {
        let key = |field: &str| format!("object[{index}].{field}");
        match &object.geometry {
            Geometry::Mesh(_) | Geometry::Built(_) if object.normals == NormalMode::Analytic => {
                return Err(self.fail(&key("normals"), rules::ANALYTIC_MESH));
            }
            Geometry::Mesh(_) | Geometry::Built(_) => {}
            Geometry::Shape(shape) => self.shape(index, shape)?,
        }
        self.number(&key("crease_angle"), object.crease_angle, rules::ANGLE_0_180)?;
        let t = &object.transform;
        self.vector(&key("translate"), t.translate, rules::ANY_VECTOR)?;
        self.vector(&key("rotate"), t.rotate, rules::ANGLES)?;
        self.finite(&key("scale"), &t.scale.to_array())?;
        if t.scale.x == 0.0 || t.scale.y == 0.0 || t.scale.z == 0.0 {
            return Err(self.fail(&key("scale"), rules::SCALE_ZERO));
        }
        let m = &object.material;
        let key = |field: &str| format!("object[{index}].material.{field}");
        self.vector(&key("ambient"), m.ambient, rules::COLOUR)?;
        self.vector(&key("diffuse"), m.diffuse, rules::COLOUR)?;
        self.vector(&key("specular"), m.specular, rules::COLOUR)?;
        self.number(&key("shininess"), m.shininess, rules::AT_LEAST_0)?;
        if let Some(beta) = m.blinn_shininess {
            self.number(&key("blinn_shininess"), beta, rules::AT_LEAST_0)?;
        }
        // 4 alpha within +-1e18 too, where it is Blinn's exponent: said with the number the
        // user wrote, not the one derived from it.
        if m.blinn_shininess.is_none() && number_problem(m.blinn_exponent()).is_some() {
            return Err(self.fail(
                &key("shininess"),
                format!(
                    "expected at most 2.5e17 (without blinn_shininess, Blinn's exponent is 4 x shininess, which must stay within 1e18), found {:e}",
                    m.shininess
                ),
            ));
        }
        self.vector(&key("emission"), m.emission, rules::COLOUR)
    }

    fn shape(&self, index: usize, shape: &Shape) -> Result<()> {
        let key = |field: &str| format!("object[{index}].{field}");
        match *shape {
            Shape::Sphere { radius, segments, rings } => {
                self.number(&key("radius"), radius, rules::LENGTH)?;
                self.count(&key("segments"), segments, rules::SEGMENTS)?;
                self.count(&key("rings"), rings, rules::SPHERE_RINGS)?;
            }
            Shape::Plane { size, subdivisions } => {
                self.finite(&key("size"), &size)?;
                if !(size[0] > 0.0 && size[1] > 0.0) {
                    return Err(self.fail(&key("size"), rules::PLANE_SIZE));
                }
                self.count(&key("subdivisions"), subdivisions, rules::SUBDIVISIONS)?;
            }
            Shape::Cube { size } => {
                self.finite(&key("size"), &[size])?;
                if size.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                    return Err(self.fail(&key("size"), rules::CUBE_SIZE));
                }
            }
            Shape::Torus { major_radius, minor_radius, segments, rings } => {
                self.number(&key("major_radius"), major_radius, rules::LENGTH)?;
                self.finite(&key("minor_radius"), &[minor_radius])?;
                if !rules::minor_radius_ok(minor_radius, major_radius) {
                    return Err(self.fail(
                        &key("minor_radius"),
                        format!("expected {}, found {minor_radius}", rules::MINOR_RADIUS_EXPECTED),
                    ));
                }
                self.count(&key("segments"), segments, rules::SEGMENTS)?;
                self.count(&key("rings"), rings, rules::TORUS_RINGS)?;
            }
            Shape::Cylinder { radius, height, segments, .. } => {
                self.number(&key("radius"), radius, rules::LENGTH)?;
                self.number(&key("height"), height, rules::LENGTH)?;
                self.count(&key("segments"), segments, rules::SEGMENTS)?;
            }
        }
        let triangles = shape_triangle_count(shape);
        if triangles > MAX_SHAPE_TRIANGLES {
            return Err(
                self.fail(&format!("object[{index}]"), rules::too_many_triangles(triangles))
            );
        }
        Ok(())
    }
}

impl Scene {
    /// Checks every value against the rules a scene file is read with (`scene::rules`): the
    /// same keys and the same words as the parser's errors, located at `source` (or "scene"
    /// for a scene built in code). `Renderer::upload` calls it, so nothing reaches the GPU that
    /// would panic, give NaN or silently drop a term.
    pub fn check(&self) -> Result<()> {
        let check = Check { scene: self };
        check.output()?;
        check.camera()?;
        if let Some(m) = self.shading.mip_levels {
            check.count("shading.mip_levels", m, rules::MIP_LEVELS)?;
        }
        for (index, light) in self.lights.iter().enumerate() {
            check.light(index, light)?;
        }
        for (index, object) in self.objects.iter().enumerate() {
            check.object(index, object)?;
        }
        Ok(())
    }
}
