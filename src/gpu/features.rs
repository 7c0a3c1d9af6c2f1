//! The feature key: what effects a scene and its settings call for, so that the pipeline
//! contains only their code (specialization constants 2-8 of shaders/include/interface.glsl).
//! Pure: derived from the scene and the render settings, unit-tested here.

use crate::model::{Interpolation, LightKind, RenderSettings, Scene};

/// What the scene itself calls for (fixed at upload).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct SceneFeatures {
    /// Directional lights.
    pub directional: u32,
    /// Point lights.
    pub point: u32,
    /// Spot lights.
    pub spot: u32,
    /// Some point or spot light's attenuation is not (1, 0, 0).
    pub attenuation: bool,
    /// Some object has a non-zero k_s and some direct light a non-zero I_s.
    pub specular: bool,
    /// Per kind of light (bit 0 directional, 1 point, 2 spot): some object has a non-zero
    /// k_s and some light of that kind a non-zero I_s.
    pub specular_kinds: u32,
    /// Some object has a non-zero k_e.
    pub emission: bool,
    /// Some directional or spot light casts shadows.
    pub shadows: bool,
}

impl SceneFeatures {
    /// What `scene` calls for.
    pub fn of(scene: &Scene) -> SceneFeatures {
        Self::of_with(scene, &[])
    }

    /// `of`, with `more` materials in the scene beside its objects' (a mesh's own groups).
    pub fn of_with(scene: &Scene, more: &[crate::model::Material]) -> SceneFeatures {
        let count = |kind| scene.lights.iter().filter(|l| l.kind == kind).count() as u32;
        let direct = || scene.lights.iter().filter(|l| l.kind != LightKind::Ambient);
        let materials = || scene.objects.iter().map(|o| &o.material).chain(more);
        let any_k_s = materials().any(|m| m.specular.max_element() > 0.0);
        let specular_kinds = [LightKind::Directional, LightKind::Point, LightKind::Spot]
            .iter()
            .enumerate()
            .filter(|&(_, &kind)| {
                any_k_s && direct().any(|l| l.kind == kind && l.specular.max_element() > 0.0)
            })
            .fold(0, |mask, (bit, _)| mask | 1 << bit);
        SceneFeatures {
            directional: count(LightKind::Directional),
            point: count(LightKind::Point),
            spot: count(LightKind::Spot),
            attenuation: direct().any(|l| {
                matches!(l.kind, LightKind::Point | LightKind::Spot)
                    && l.attenuation != glam::DVec3::X
            }),
            specular: specular_kinds != 0,
            specular_kinds,
            emission: materials().any(|m| m.emission.max_element() > 0.0),
            shadows: !crate::gpu::shadow_views::shadowed(&scene.lights).is_empty(),
        }
    }
}

/// The whole key: the scene's features and the settings' effects.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct FeatureKey {
    /// What the scene calls for.
    pub scene: SceneFeatures,
    /// Back faces lit with the normal flipped.
    pub two_sided: bool,
    /// Screen-space (not perspective-correct) interpolation.
    pub screen_space: bool,
    /// More than one sample per pixel.
    pub msaa: bool,
    /// Some light casts shadows: shadow passes and the shadowed shader permutation.
    pub shadows: bool,
}

impl FeatureKey {
    /// The key of a render of a scene with these features and these settings.
    pub fn new(scene: SceneFeatures, settings: &RenderSettings) -> FeatureKey {
        FeatureKey {
            scene,
            two_sided: settings.shading.two_sided,
            screen_space: settings.shading.interpolation == Interpolation::Screen,
            msaa: settings.samples > 1,
            shadows: scene.shadows,
        }
    }
}

impl std::fmt::Display for FeatureKey {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        let yes = |b: bool| if b { "yes" } else { "no" };
        let s = &self.scene;
        write!(
            f,
            "{} directional, {} point, {} spot lights; attenuation {}; specular {}; emission {}; two-sided {}; screen-space {}; MSAA {}; shadows {}",
            s.directional,
            s.point,
            s.spot,
            yes(s.attenuation),
            yes(s.specular),
            yes(s.emission),
            yes(self.two_sided),
            yes(self.screen_space),
            yes(self.msaa),
            yes(self.shadows)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{ColorFormat, Light, Material, Object, Shape};
    use glam::DVec3;

    fn sphere(material: Material) -> Object {
        Object::shape(Shape::Sphere { radius: 1.0, segments: 8, rings: 4 }, material)
    }

    #[test]
    fn one_directional_light_calls_for_nothing_else() {
        let material = Material { specular: DVec3::ZERO, ..Material::default() };
        let scene = Scene::new(
            vec![Light::directional(-DVec3::Y, DVec3::ONE, DVec3::ONE)],
            vec![sphere(material)],
        );
        let f = SceneFeatures::of(&scene);
        assert_eq!(f, SceneFeatures { directional: 1, ..SceneFeatures::default() });
        let key = FeatureKey::new(f, &RenderSettings::new(&scene, ColorFormat::Unorm8));
        assert!(!key.two_sided && !key.screen_space && !key.msaa && !key.shadows);
        assert!(key
            .to_string()
            .starts_with("1 directional, 0 point, 0 spot lights; attenuation no; specular no"));
    }

    #[test]
    fn each_effect_is_detected() {
        let mut point = Light::point(DVec3::Y, DVec3::ONE, DVec3::ZERO);
        let spot = Light::spot(DVec3::Y, -DVec3::Y, 30.0, 2.0);
        let lights = vec![Light::ambient(DVec3::ONE), point, spot, spot];
        let emissive = Material { emission: DVec3::new(0.0, 0.1, 0.0), ..Material::default() };
        let scene = Scene::new(lights.clone(), vec![sphere(Material::default()), sphere(emissive)]);
        let f = SceneFeatures::of(&scene);
        assert_eq!((f.directional, f.point, f.spot), (0, 1, 2));
        // The spots have specular colour and the default material has k_s; the point light
        // has none, so only the spot loop computes specular.
        assert!(f.specular && f.emission && !f.attenuation);
        assert_eq!(f.specular_kinds, 0b100);
        point.attenuation = DVec3::new(1.0, 0.1, 0.0);
        let attenuated = Scene::new(vec![point], vec![sphere(Material::default())]);
        let f = SceneFeatures::of(&attenuated);
        assert!(f.attenuation);
        // k_s without any light's I_s is no specular.
        assert!(!f.specular);
        // Ambient lights never count as attenuated, whatever their attenuation field says.
        let mut ambient = Light::ambient(DVec3::ONE);
        ambient.attenuation = DVec3::ZERO;
        assert!(
            !SceneFeatures::of(&Scene::new(vec![ambient], vec![sphere(Material::default())]))
                .attenuation
        );
    }
}
