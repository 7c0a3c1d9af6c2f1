//! The `[output]`, `[camera]` and `[[light]]` sections: each key checked, defaults filled in,
//! the keys of other light kinds refused.

use super::*;

impl Ctx<'_> {
    pub(super) fn output(&self, raw: Option<RawOutput>) -> Result<Output> {
        let defaults = Output::default();
        let Some(raw) = raw else { return Ok(defaults) };
        // The device's own limit is checked when rendering; u32::MAX here only rules out 0.
        let (min, max) = rules::OUTPUT_SIZE;
        let width = self.count(&raw.width, "output.width", defaults.width, min, max)?;
        let height = self.count(&raw.height, "output.height", defaults.height, min, max)?;
        let background = self.color(&raw.background, "output.background", defaults.background)?;
        let samples = match &raw.samples {
            None => defaults.samples,
            Some(spanned) => {
                let value = *spanned.get_ref();
                if !(rules::SAMPLES.ok)(value) {
                    return Err(self.error(
                        &spanned.span(),
                        "output.samples",
                        format!("expected {}, found {value}", rules::SAMPLES.expected),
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
            rules::SHADOW_MAP_SIZE.0,
            rules::SHADOW_MAP_SIZE.1,
        )?;
        let transparent_background =
            raw.transparent_background.unwrap_or(defaults.transparent_background);
        let alpha = match raw.alpha {
            None => defaults.alpha,
            Some(RawAlpha::Blended) => Alpha::Blended,
            Some(RawAlpha::Premultiplied) => Alpha::Premultiplied,
            Some(RawAlpha::Straight) => Alpha::Straight,
        };
        Ok(Output {
            width,
            height,
            background,
            samples,
            shadow_map_size,
            transparent_background,
            alpha,
        })
    }

    pub(super) fn camera(&self, raw: Option<RawCamera>) -> Result<Camera> {
        let d = Camera::default();
        let Some(raw) = raw else { return Ok(d) };
        let eye = self.vector_rule(&raw.eye, "camera.eye", d.eye, rules::ANY_VECTOR)?;
        let target = self.vector_rule(&raw.target, "camera.target", d.target, rules::ANY_VECTOR)?;
        let up = self.vector_rule(&raw.up, "camera.up", d.up, rules::NON_ZERO_VECTOR)?;
        let fov_y = self.number_rule(&raw.fov_y, "camera.fov_y", d.fov_y, rules::FIELD_OF_VIEW)?;
        let near = self.number_rule(&raw.near, "camera.near", d.near, rules::NEAR)?;
        let far = self.number(
            &raw.far,
            "camera.far",
            d.far,
            |v| rules::far_ok(v, near),
            rules::FAR_EXPECTED,
        )?;
        let forward = target - eye;
        if forward.length_squared() == 0.0 {
            let span = raw.target.as_ref().or(raw.eye.as_ref()).map(|s| s.span()).unwrap_or(0..0);
            return Err(self.error(&span, "camera.target", rules::EYE_IS_TARGET));
        }
        if rules::up_parallel(eye, target, up) {
            let span = raw.up.as_ref().map(|s| s.span()).unwrap_or(0..0);
            return Err(self.error(&span, "camera.up", rules::UP_PARALLEL));
        }
        Ok(Camera { eye, target, up, fov_y, near, far })
    }

    pub(super) fn light(&self, index: usize, spanned: &Spanned<RawLight>) -> Result<Light> {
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
        let position =
            self.vector_rule(&raw.position, &key("position"), DVec3::ZERO, rules::ANY_VECTOR)?;
        let direction = self.vector_rule(
            &raw.direction,
            &key("direction"),
            DVec3::ZERO,
            rules::NON_ZERO_VECTOR,
        )?;
        let cutoff = self.number_rule(&raw.cutoff, &key("cutoff"), 0.0, rules::ANGLE_0_180)?;
        let exponent = self.number_rule(&raw.exponent, &key("exponent"), 0.0, rules::AT_LEAST_0)?;
        let attenuation =
            self.vector_rule(&raw.attenuation, &key("attenuation"), DVec3::X, rules::ATTENUATION)?;
        let shadows = raw.shadows.as_ref().is_some_and(|s| *s.get_ref());
        if let (true, true, Some(span)) =
            (shadows, spot && cutoff > MAX_SHADOW_CUTOFF, raw.shadows.as_ref().map(|s| s.span()))
        {
            return Err(self.error(&span, &key("shadows"), rules::wide_shadowed_spot(cutoff)));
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
}
