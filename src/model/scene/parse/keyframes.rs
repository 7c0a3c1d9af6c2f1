//! The `[[keyframe]]` tables: `frame = N` and animated keys, written quoted
//! (`"light[1].position" = [...]`) or as nested tables (`camera = { eye = [...] }`).

use super::*;
use crate::model::animation::{Animation, Easing, Param};

/// Every `key = value` of a table, nested tables flattened into dotted keys.
fn flatten(prefix: &str, table: &toml::Table, out: &mut Vec<(String, toml::Value)>) {
    for (key, value) in table {
        let key = if prefix.is_empty() { key.clone() } else { format!("{prefix}.{key}") };
        match value {
            toml::Value::Table(inner) => flatten(&key, inner, out),
            // `light = [{}, { position = [...] }]`: light[1].position.
            toml::Value::Array(items)
                if !items.is_empty() && items.iter().all(|i| i.is_table()) =>
            {
                for (i, item) in items.iter().enumerate() {
                    if let toml::Value::Table(inner) = item {
                        flatten(&format!("{key}[{i}]"), inner, out);
                    }
                }
            }
            other => out.push((key, other.clone())),
        }
    }
}

fn number(value: &toml::Value) -> Option<f64> {
    match value {
        toml::Value::Float(v) => Some(*v),
        toml::Value::Integer(v) => Some(*v as f64),
        _ => None,
    }
}

/// Which lights a keyframe's light field applies to, where the light it names is not of them
/// (as the static keys are refused: a cutoff only on a spot, a position not on a directional
/// light...).
fn misapplied(param: &Param, scene: &Scene) -> Option<&'static str> {
    use crate::model::scene::LightKind::{Directional, Point, Spot};
    let (index, allowed, which): (usize, &[crate::model::scene::LightKind], &str) = match *param {
        Param::LightPosition(i) => (i, &[Point, Spot], "point and spot lights"),
        Param::LightDirection(i) => (i, &[Directional, Spot], "directional and spot lights"),
        Param::LightCutoff(i) | Param::LightExponent(i) => (i, &[Spot], "spot lights"),
        Param::LightAttenuation(i) => (i, &[Point, Spot], "point and spot lights"),
        Param::LightDiffuse(i) | Param::LightSpecular(i) => {
            (i, &[Point, Directional, Spot], "point, directional and spot lights")
        }
        _ => return None,
    };
    let kind = scene.lights.get(index)?.kind;
    (!allowed.contains(&kind)).then_some(which)
}

impl Ctx<'_> {
    pub(super) fn keyframes(
        &self,
        scene: &Scene,
        raw: &[Spanned<toml::Table>],
        easing: Easing,
    ) -> Result<Animation> {
        let mut animation = Animation { easing, tracks: Vec::new() };
        for (index, spanned) in raw.iter().enumerate() {
            let span = spanned.span();
            let fail = |key: &str, message: String| {
                self.error(&span, &format!("keyframe[{index}].{key}"), message)
            };
            let table = spanned.get_ref();
            let frame = match table.get("frame").map(number) {
                Some(Some(frame)) if frame.is_finite() && frame >= 0.0 => frame,
                Some(_) => return Err(fail("frame", "expected a number of at least 0".into())),
                None => return Err(fail("frame", "missing: the frame this key is at".into())),
            };
            let mut entries = Vec::new();
            flatten("", table, &mut entries);
            for (key, value) in entries.iter().filter(|(k, _)| k != "frame") {
                let param = Param::parse(key, scene.lights.len(), scene.objects.len())
                    .map_err(|e| fail(key, e))?;
                if let Some(which) = misapplied(&param, scene) {
                    return Err(fail(key, format!("applies only to {which}")));
                }
                let numbers: Option<Vec<f64>> = match value {
                    toml::Value::Array(items) => items.iter().map(number).collect(),
                    single => number(single).map(|v| vec![v]),
                };
                let value = match (numbers.as_deref(), param.is_scalar(), param) {
                    (Some(&[v]), true, _) => DVec3::splat(v),
                    (Some(&[v]), false, Param::ObjectScale(_)) => DVec3::splat(v),
                    (Some(&[x, y, z]), false, _) => DVec3::new(x, y, z),
                    (_, true, _) => return Err(fail(key, "expected a number".into())),
                    _ => return Err(fail(key, "expected an array of 3 numbers".into())),
                };
                if let Some(problem) = value.to_array().iter().find_map(|&v| number_problem(v)) {
                    return Err(fail(key, problem));
                }
                animation.add_key(param, frame, value).map_err(|_| {
                    fail(key, format!("an earlier keyframe at frame {frame} sets it too"))
                })?;
            }
        }
        // Each key's values obey the rules the static keys do: the scene at every key frame
        // is checked as a scene (between keys, linear and monotone interpolation stay
        // within the keys' range).
        let animated = Scene { animation: animation.clone(), ..scene.clone() };
        for (index, spanned) in raw.iter().enumerate() {
            let frame = spanned.get_ref().get("frame").and_then(number).unwrap_or(0.0);
            animated.at_frame(frame).check().map_err(|e| {
                let message = match &e {
                    Error::Input { message, .. } => message.clone(),
                    other => other.to_string(),
                };
                self.error(&spanned.span(), &format!("keyframe[{index}] (frame {frame})"), message)
            })?;
        }
        Ok(animation)
    }
}
