//! Keyframed parameters: a scene's `[[keyframe]]` tables set camera, light and object
//! parameters at given frames, and `Scene::at_frame` gives the scene at any frame, each
//! parameter interpolated between the keys that set it (held before the first and after the
//! last).
//!
//! Interpolation is `linear`, or `smooth`: a monotone cubic (Fritsch-Carlson) through the keys,
//! per component, with continuous first derivatives and no overshoot, so that an interpolated
//! colour stays non-negative and an interpolated angle stays between its keys.

use glam::DVec3;

use crate::error::{Error, Result};

/// How values between keys are made.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Easing {
    /// Straight lines between keys.
    #[default]
    Linear,
    /// A monotone cubic through the keys (C1, no overshoot).
    Smooth,
}

/// One parameter a key may set; lights and objects by their 0-based index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Param {
    /// `camera.eye`.
    CameraEye,
    /// `camera.target`.
    CameraTarget,
    /// `camera.up`.
    CameraUp,
    /// `camera.fov_y`.
    CameraFov,
    /// `light[i].position`.
    LightPosition(usize),
    /// `light[i].direction`.
    LightDirection(usize),
    /// `light[i].ambient` (also what `color` sets on an ambient light).
    LightAmbient(usize),
    /// `light[i].diffuse`.
    LightDiffuse(usize),
    /// `light[i].specular`.
    LightSpecular(usize),
    /// `light[i].attenuation`.
    LightAttenuation(usize),
    /// `light[i].cutoff`.
    LightCutoff(usize),
    /// `light[i].exponent`.
    LightExponent(usize),
    /// `object[i].translate`.
    ObjectTranslate(usize),
    /// `object[i].rotate`.
    ObjectRotate(usize),
    /// `object[i].scale`.
    ObjectScale(usize),
    /// `object[i].material.ambient`.
    MaterialAmbient(usize),
    /// `object[i].material.diffuse`.
    MaterialDiffuse(usize),
    /// `object[i].material.specular`.
    MaterialSpecular(usize),
    /// `object[i].material.emission`.
    MaterialEmission(usize),
    /// `object[i].material.shininess`.
    MaterialShininess(usize),
}

/// The keys that may be animated, as a keyframe writes them (`light[2].position`).
pub const ANIMATABLE: &str = "camera.eye, camera.target, camera.up, camera.fov_y, \
    light[i].position, direction, color, ambient, diffuse, specular, attenuation, cutoff, exponent, \
    object[i].translate, rotate, scale, material.ambient, material.diffuse, material.specular, \
    material.emission, material.shininess";

impl Param {
    /// Reads a key as a keyframe writes it; `lights` and `objects` bound the indices.
    pub fn parse(key: &str, lights: usize, objects: usize) -> std::result::Result<Param, String> {
        let indexed = |prefix: &str,
                       count: usize|
         -> std::result::Result<Option<(usize, &str)>, String> {
            let Some(rest) = key.strip_prefix(prefix).and_then(|r| r.strip_prefix('[')) else {
                return Ok(None);
            };
            let (index, field) =
                rest.split_once("].").ok_or(format!("expected {prefix}[INDEX].KEY"))?;
            let index: usize = index.parse().map_err(|_| format!("`{index}` is not an index"))?;
            if index >= count {
                return Err(format!("there is no {prefix}[{index}] (the scene has {count})"));
            }
            Ok(Some((index, field)))
        };
        let unknown = || format!("`{key}` cannot be animated; these can: {ANIMATABLE}");
        if let Some(field) = key.strip_prefix("camera.") {
            return match field {
                "eye" => Ok(Param::CameraEye),
                "target" => Ok(Param::CameraTarget),
                "up" => Ok(Param::CameraUp),
                "fov_y" => Ok(Param::CameraFov),
                _ => Err(unknown()),
            };
        }
        if let Some((i, field)) = indexed("light", lights)? {
            return match field {
                "position" => Ok(Param::LightPosition(i)),
                "direction" => Ok(Param::LightDirection(i)),
                "color" | "ambient" => Ok(Param::LightAmbient(i)),
                "diffuse" => Ok(Param::LightDiffuse(i)),
                "specular" => Ok(Param::LightSpecular(i)),
                "attenuation" => Ok(Param::LightAttenuation(i)),
                "cutoff" => Ok(Param::LightCutoff(i)),
                "exponent" => Ok(Param::LightExponent(i)),
                _ => Err(unknown()),
            };
        }
        if let Some((i, field)) = indexed("object", objects)? {
            return match field {
                "translate" => Ok(Param::ObjectTranslate(i)),
                "rotate" => Ok(Param::ObjectRotate(i)),
                "scale" => Ok(Param::ObjectScale(i)),
                "material.ambient" => Ok(Param::MaterialAmbient(i)),
                "material.diffuse" => Ok(Param::MaterialDiffuse(i)),
                "material.specular" => Ok(Param::MaterialSpecular(i)),
                "material.emission" => Ok(Param::MaterialEmission(i)),
                "material.shininess" => Ok(Param::MaterialShininess(i)),
                _ => Err(unknown()),
            };
        }
        Err(unknown())
    }

    /// Whether its value is one number (else three; `scale` takes either).
    pub fn is_scalar(self) -> bool {
        matches!(
            self,
            Param::CameraFov
                | Param::LightCutoff(_)
                | Param::LightExponent(_)
                | Param::MaterialShininess(_)
        )
    }
}

/// One parameter's keys, sorted by frame, no frame twice.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// What the keys set.
    pub param: Param,
    /// (frame, value), the frames strictly increasing.
    pub keys: Vec<(f64, DVec3)>,
}

/// A scene's keyframes, as tracks per parameter.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Animation {
    /// Linear or smooth.
    pub easing: Easing,
    /// One per animated parameter.
    pub tracks: Vec<Track>,
}

impl Animation {
    /// Whether nothing is animated.
    pub fn is_empty(&self) -> bool {
        self.tracks.is_empty()
    }

    /// Adds a key; a second key for the same parameter at the same frame is an error.
    pub fn add_key(&mut self, param: Param, frame: f64, value: DVec3) -> Result<()> {
        if !frame.is_finite() {
            return Err(Error::input("keyframe", format!("frame {frame} is not a finite number")));
        }
        let track = match self.tracks.iter_mut().position(|t| t.param == param) {
            Some(i) => &mut self.tracks[i],
            None => {
                self.tracks.push(Track { param, keys: Vec::new() });
                let last = self.tracks.len() - 1;
                &mut self.tracks[last]
            }
        };
        match track.keys.binary_search_by(|(f, _)| f.total_cmp(&frame)) {
            Ok(_) => Err(Error::input("keyframe", format!("frame {frame} sets {param:?} twice"))),
            Err(at) => {
                track.keys.insert(at, (frame, value));
                Ok(())
            }
        }
    }

    /// The frames any key is at, in order.
    pub fn key_frames(&self) -> Vec<f64> {
        let mut frames: Vec<f64> =
            self.tracks.iter().flat_map(|t| t.keys.iter().map(|k| k.0)).collect();
        frames.sort_by(f64::total_cmp);
        frames.dedup();
        frames
    }
}

/// A track's value at `frame`.
pub(crate) fn sample(keys: &[(f64, DVec3)], easing: Easing, frame: f64) -> DVec3 {
    let (Some(first), Some(last)) = (keys.first(), keys.last()) else { return DVec3::ZERO };
    if frame <= first.0 {
        return first.1;
    }
    if frame >= last.0 {
        return last.1;
    }
    // keys[k].0 < frame < keys[k + 1].0
    let k = keys.partition_point(|(f, _)| *f <= frame) - 1;
    let (f0, v0) = keys[k];
    let (f1, v1) = keys[k + 1];
    let h = f1 - f0;
    let t = (frame - f0) / h;
    match easing {
        Easing::Linear => v0 + (v1 - v0) * t,
        Easing::Smooth => {
            let slope = |i: usize| (keys[i + 1].1 - keys[i].1) / (keys[i + 1].0 - keys[i].0);
            // Fritsch-Carlson tangents, per component: zero at a local extremum and at the
            // ends' flat extension, the harmonic mean of the neighbouring slopes elsewhere.
            let tangent = |i: usize| -> DVec3 {
                if i == 0 || i + 1 == keys.len() {
                    return DVec3::ZERO;
                }
                let (a, b) = (slope(i - 1), slope(i));
                let c = |a: f64, b: f64| if a * b <= 0.0 { 0.0 } else { 2.0 * a * b / (a + b) };
                DVec3::new(c(a.x, b.x), c(a.y, b.y), c(a.z, b.z))
            };
            let (m0, m1) = (tangent(k), tangent(k + 1));
            let (t2, t3) = (t * t, t * t * t);
            let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
            let h10 = t3 - 2.0 * t2 + t;
            let h01 = -2.0 * t3 + 3.0 * t2;
            let h11 = t3 - t2;
            let v = v0 * h00 + m0 * (h10 * h) + v1 * h01 + m1 * (h11 * h);
            // Rounding never leaves the keys' range.
            v.clamp(v0.min(v1), v0.max(v1))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_and_smooth_pass_through_the_keys_and_never_overshoot() {
        let keys = vec![
            (0.0, DVec3::splat(0.0)),
            (10.0, DVec3::splat(1.0)),
            (20.0, DVec3::splat(1.0)),
            (30.0, DVec3::splat(0.0)),
        ];
        for easing in [Easing::Linear, Easing::Smooth] {
            for (f, v) in &keys {
                assert_eq!(sample(&keys, easing, *f), *v);
            }
            for i in 0..=300 {
                let v = sample(&keys, easing, i as f64 / 10.0).x;
                assert!((0.0..=1.0).contains(&v), "{easing:?} {i}: {v}");
            }
            assert_eq!(sample(&keys, easing, -5.0).x, 0.0);
            assert_eq!(sample(&keys, easing, 99.0).x, 0.0);
        }
        assert_eq!(sample(&keys, Easing::Linear, 5.0).x, 0.5);
        // Smooth eases in: slower than linear near a flat key, symmetric in the middle.
        assert!(sample(&keys, Easing::Smooth, 2.0).x < 0.2);
        assert_eq!(sample(&keys, Easing::Smooth, 5.0).x, 0.5);
        // A monotone run stays monotone.
        let rising = vec![(0.0, DVec3::ZERO), (1.0, DVec3::ONE), (5.0, DVec3::splat(1.5))];
        let mut last = -1.0;
        for i in 0..=50 {
            let v = sample(&rising, Easing::Smooth, i as f64 / 10.0).x;
            assert!(v >= last, "{i}");
            last = v;
        }
    }

    #[test]
    fn keys_parse_with_their_indices_checked() {
        assert_eq!(Param::parse("camera.eye", 0, 0), Ok(Param::CameraEye));
        assert_eq!(Param::parse("light[1].position", 2, 0), Ok(Param::LightPosition(1)));
        assert_eq!(Param::parse("object[0].material.diffuse", 0, 1), Ok(Param::MaterialDiffuse(0)));
        assert!(Param::parse("light[2].position", 2, 0).unwrap_err().contains("no light[2]"));
        assert!(Param::parse("camera.near", 0, 0).unwrap_err().contains("cannot be animated"));
        assert!(Param::parse("object[x].rotate", 0, 3).is_err());
    }
}
