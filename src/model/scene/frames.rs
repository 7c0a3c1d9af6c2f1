//! A scene at a frame of its keyframes: each animated parameter read and written in the scene
//! (`crate::model::animation` holds the keys and their interpolation, and knows no scene).

use glam::DVec3;

use super::Scene;
use crate::model::animation::{sample, Param};

/// Writing an animated parameter into a scene.
pub(crate) trait Animated {
    /// Sets it (a scalar from `x`); an index beyond the scene is ignored.
    fn set(self, scene: &mut Scene, v: DVec3);
}

impl Animated for Param {
    fn set(self, scene: &mut Scene, v: DVec3) {
        match self {
            Param::CameraEye => scene.camera.eye = v,
            Param::CameraTarget => scene.camera.target = v,
            Param::CameraUp => scene.camera.up = v,
            Param::CameraFov => scene.camera.fov_y = v.x,
            Param::LightPosition(i)
            | Param::LightDirection(i)
            | Param::LightAmbient(i)
            | Param::LightDiffuse(i)
            | Param::LightSpecular(i)
            | Param::LightAttenuation(i)
            | Param::LightCutoff(i)
            | Param::LightExponent(i) => {
                let Some(l) = scene.lights.get_mut(i) else { return };
                match self {
                    Param::LightPosition(_) => l.position = v,
                    Param::LightDirection(_) => l.direction = v.normalize_or(v),
                    Param::LightAmbient(_) => l.ambient = v,
                    Param::LightDiffuse(_) => l.diffuse = v,
                    Param::LightSpecular(_) => l.specular = v,
                    Param::LightAttenuation(_) => l.attenuation = v,
                    Param::LightCutoff(_) => l.cutoff = v.x,
                    _ => l.exponent = v.x,
                }
            }
            _ => {
                let i = match self {
                    Param::ObjectTranslate(i)
                    | Param::ObjectRotate(i)
                    | Param::ObjectScale(i)
                    | Param::MaterialAmbient(i)
                    | Param::MaterialDiffuse(i)
                    | Param::MaterialSpecular(i)
                    | Param::MaterialEmission(i)
                    | Param::MaterialShininess(i) => i,
                    _ => return,
                };
                let Some(o) = scene.objects.get_mut(i) else { return };
                match self {
                    Param::ObjectTranslate(_) => o.transform.translate = v,
                    Param::ObjectRotate(_) => o.transform.rotate = v,
                    Param::ObjectScale(_) => o.transform.scale = v,
                    Param::MaterialAmbient(_) => o.material.ambient = v,
                    Param::MaterialDiffuse(_) => o.material.diffuse = v,
                    Param::MaterialSpecular(_) => o.material.specular = v,
                    Param::MaterialEmission(_) => o.material.emission = v,
                    _ => o.material.shininess = v.x,
                }
            }
        }
    }
}

impl Scene {
    /// The scene at `frame`: every animated parameter at its interpolated value, the rest as
    /// written. A scene without keyframes is the same at every frame. The still scene keeps
    /// no keyframes (a copy of every key per frame would make a check of each key, or a
    /// sequence, quadratic in the keys).
    pub fn at_frame(&self, frame: f64) -> Scene {
        let mut scene = Scene {
            output: self.output,
            camera: self.camera,
            shading: self.shading,
            lights: self.lights.clone(),
            objects: self.objects.clone(),
            animation: crate::model::animation::Animation {
                easing: self.animation.easing,
                tracks: Vec::new(),
            },
            source: self.source.clone(),
        };
        for track in &self.animation.tracks {
            track.param.set(&mut scene, sample(&track.keys, self.animation.easing, frame));
        }
        scene
    }
}
