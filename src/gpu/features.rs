//! The feature key: what effects a scene and its settings call for, so that the pipeline
//! contains only their code (specialization constants 2-8 of shaders/include/interface.glsl).
//! Pure: derived from the scene and the render settings, unit-tested here.

use glam::{DMat4, DVec3};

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
    /// Which texture maps the drawn materials have, a bit each (1 k_a's, 2 k_d's, 4 k_s's):
    /// what the textured pipelines sample (`MaterialMaps::bits`; set by the upload, which
    /// knows the draws' maps).
    pub texture_maps: u32,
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
            texture_maps: 0,
        }
    }
}

/// The slots (a vec4 each) that the TERMS_BY_VERTEX permutation of a pipeline specialized to
/// `features` passes from the vertex to the fragment stage, as shaders/include/terms.glsl lays
/// them out: 2 for the eye and the ambient term, then per directional light 2 (3 with
/// specular), per point light 2 (3 with specular or attenuation), per spot light 3 (one more
/// with specular, one more with attenuation).
pub fn term_slots(features: &SceneFeatures) -> u64 {
    term_slots_of(features, false)
}

/// The draw's coefficients' slots of a textured permutation (terms.glsl's `MATERIAL_TERMS`):
/// (k_a, k_e.r), (k_d, k_e.g), (k_s, k_e.b), after the lights'.
pub const MATERIAL_SLOTS: u64 = 3;

/// `term_slots`, and for a textured pipeline the draw's coefficients' `MATERIAL_SLOTS` after
/// them.
pub fn term_slots_of(features: &SceneFeatures, textured: bool) -> u64 {
    let specular = |bit: u32| features.specular_kinds & (1 << bit) != 0;
    let directional = 2 + u64::from(specular(0));
    let point = 2 + u64::from(specular(1) || features.attenuation);
    let spot = 3 + u64::from(specular(2)) + u64::from(features.attenuation);
    2 + u64::from(features.directional) * directional
        + u64::from(features.point) * point
        + u64::from(features.spot) * spot
        + if textured { MATERIAL_SLOTS } else { 0 }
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
    /// The meshes have vertex colours: a colour stream and the shader permutation that reads
    /// it (`VERTEX_COLORS`).
    pub vertex_colors: bool,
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
            vertex_colors: false,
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
        )?;
        // Said only where there are some: the keys of scenes without are as they were.
        if self.vertex_colors {
            write!(f, "; vertex colours yes")?;
        }
        if s.texture_maps != 0 {
            let names = ["k_a", "k_d", "k_s", "alpha", "cut-out", "normal"];
            let maps: Vec<&str> = (0..names.len())
                .filter(|k| s.texture_maps & (1 << k) != 0)
                .map(|k| names[k])
                .collect();
            write!(f, "; texture maps on {}", maps.join(", "))?;
        }
        Ok(())
    }
}

/// Which vectors from the surfaces a frame draws are known to stay well inside f32's range,
/// so that the shaders normalise them with the plain formula alone: the bits `safe_normalize`
/// gives them, without its guarded path for tiny and huge vectors, whose code a GPU runs
/// masked wherever lanes diverge (and llvmpipe always: with eight point lights it is a
/// quarter of a Phong frame). Specialization constants 11, 12 and 13.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct PlainVectors {
    /// The vector to every point and spot light.
    pub lights: bool,
    /// The vector to the eye.
    pub eye: bool,
    /// The interpolated normal: every visible object's triangles have non-zero corner normals
    /// no two of which point apart by more than a right angle (a transform that only rotates,
    /// scales uniformly or mirrors keeps that), so that an interpolated normal has a squared
    /// length of at least a third (`Mesh`'s corners, `normals_agree`); interpolated in screen
    /// space, where the normal is scaled by the clip w, only with the near plane at 1e-6 or
    /// more and the far plane at 1e12 or less.
    pub normals: bool,
}

/// Whether every triangle's corner normals are of about unit length and pairwise at most a
/// right angle apart: then any convex combination of them has a squared length of at least
/// a third (the sum of the squared weights), far inside `safe_normalize`'s plain case. A
/// mesh without normals (flat only) has nothing to interpolate: true.
pub fn normals_agree(normals: &[[f32; 3]], indices: &[u32]) -> bool {
    let unit = |i: u32| {
        let n = glam::Vec3::from(*normals.get(i as usize)?);
        (0.25..=4.0).contains(&n.length_squared()).then_some(n)
    };
    if normals.is_empty() {
        return true;
    }
    // Where every normal is of about unit length (one pass over the vertices, not three over
    // the corners), a triangle only needs its corners in range and its dot products.
    let all_unit = normals.iter().fold(true, |all, n| {
        let l = glam::Vec3::from(*n).length_squared();
        all & (0.25..=4.0).contains(&l)
    });
    let normal = |i: u32| normals.get(i as usize).map(|&n| glam::Vec3::from(n));
    let agree = |triangles: &[u32]| {
        let corners = |t: &[u32]| match all_unit {
            true => (normal(t[0]), normal(t[1]), normal(t[2])),
            false => (unit(t[0]), unit(t[1]), unit(t[2])),
        };
        triangles.chunks_exact(3).all(|t| match corners(t) {
            (Some(a), Some(b), Some(c)) => a.dot(b) >= 0.0 && b.dot(c) >= 0.0 && a.dot(c) >= 0.0,
            _ => false,
        })
    };
    // A dense mesh (256k triangles or more) in two halves on two threads (a 1M-triangle
    // mesh: about 7 ms on one).
    const SPLIT_INDICES: usize = 3 << 18;
    if indices.len() < SPLIT_INDICES {
        return agree(indices);
    }
    let (head, tail) = indices.split_at(indices.len() / 6 * 3);
    std::thread::scope(|scope| {
        let second = std::thread::Builder::new().spawn_scoped(scope, || agree(tail));
        let first = agree(head);
        match second.map(|handle| handle.join()) {
            Ok(Ok(rest)) => first && rest,
            // Where no thread could be made, this one checks the second half too.
            Err(_) => first && agree(tail),
            // A panicked thread (it cannot: every index is checked) claims nothing.
            Ok(Err(_)) => false,
        }
    })
}

/// Relative room in `apart_from` for the f32 arithmetic that places a surface point: far
/// over the few ulps of a transform and an interpolation.
const APART_MARGIN: f64 = 1e-3;
/// Under this distance to every corner of every box, the squared length of a vector from a
/// surface to the point stays below 1e24, inside `safe_normalize`'s plain case (under 1e30).
const APART_RANGE: f64 = 1e12;

/// Whether every vector from a point of these boxes (lowest and highest corner, world space)
/// to `point` has a length between a margin (at least 1e-12, so a squared length over 1e-24)
/// and `APART_RANGE`: what `safe_normalize` takes its plain case for (1e-30 to 1e30).
///
/// It holds for a surface point only where it lies in its object's box: a fragment's
/// interpolated position does, up to rounding, as a convex combination of its triangle's
/// corners; with MSAA a pixel centre outside the triangle extrapolates, and the caller asks
/// nothing apart there.
pub fn apart_from(point: DVec3, boxes: &[(DVec3, DVec3)]) -> bool {
    point.is_finite()
        && boxes.iter().all(|&(lo, hi)| {
            let nearest = (lo - point).max(point - hi).max(DVec3::ZERO).length();
            let farthest = (point - lo).abs().max((hi - point).abs()).length();
            let scale = point.length() + lo.length() + hi.length();
            nearest > APART_MARGIN * scale + 1e-12 && farthest < APART_RANGE
        })
}

/// A mesh's box in world space, from its object-space box (lowest and highest corner) and
/// the object's matrix: the box around the eight corners moved (it holds the whole moved
/// box, a parallelepiped).
pub fn world_box(matrix: &DMat4, (lo, hi): (DVec3, DVec3)) -> (DVec3, DVec3) {
    (0..8).fold((DVec3::INFINITY, DVec3::NEG_INFINITY), |(a, b), i| {
        let corner = DVec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        );
        let world = matrix.transform_point3(corner);
        (a.min(world), b.max(world))
    })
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
    fn the_terms_slots_are_counted_per_kind_and_the_largest_tier_is_the_interfaces() {
        let none = SceneFeatures::default();
        assert_eq!(term_slots(&none), 2);
        // The bench scenes' eight point lights with attenuation and specular.
        let lights8 = SceneFeatures {
            point: 8,
            attenuation: true,
            specular: true,
            specular_kinds: 0b010,
            ..none
        };
        assert_eq!(term_slots(&lights8), 2 + 8 * 3);
        let plain_points = SceneFeatures { point: 4, ..none };
        assert_eq!(term_slots(&plain_points), 2 + 4 * 2);
        let mixed = SceneFeatures {
            directional: 2,
            spot: 3,
            attenuation: true,
            specular: true,
            specular_kinds: 0b101,
            ..none
        };
        assert_eq!(term_slots(&mixed), 2 + 2 * 3 + 3 * 5);
        let largest = crate::gpu::variant::TERM_TIERS.into_iter().max();
        assert_eq!(largest, Some(crate::gpu::interface::TERM_SLOTS));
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

    #[test]
    fn a_point_is_apart_only_outside_every_box_by_a_margin_and_within_range() {
        let ground = (DVec3::new(-3.0, -1.0, -3.0), DVec3::new(3.0, -1.0, 3.0));
        let ball = (DVec3::new(4.0, -1.0, -1.0), DVec3::new(6.0, 1.0, 1.0));
        let boxes = [ground, ball];
        // Above the ground (inside any sphere around it), and beside the ball.
        assert!(apart_from(DVec3::new(0.0, 0.5, 0.0), &boxes));
        assert!(apart_from(DVec3::new(7.0, 0.0, 0.0), &boxes));
        // On the ground, in the ball, and just off the ground within the margin.
        assert!(!apart_from(DVec3::new(1.0, -1.0, 1.0), &boxes));
        assert!(!apart_from(DVec3::new(5.0, 0.5, 0.0), &boxes));
        assert!(!apart_from(DVec3::new(1.0, -0.999, 1.0), &boxes));
        // Too far from a box, and not a point.
        assert!(!apart_from(DVec3::new(0.0, 2e12, 0.0), &boxes));
        assert!(!apart_from(DVec3::new(f64::NAN, 3.0, 0.0), &boxes));
        // Apart from nothing.
        assert!(apart_from(DVec3::ZERO, &[]));
    }

    #[test]
    fn a_world_box_holds_every_transformed_point_of_the_box() {
        let t = crate::model::Transform {
            translate: DVec3::new(1.0, -2.0, 3.0),
            rotate: DVec3::new(30.0, 45.0, 60.0),
            scale: DVec3::new(2.0, 0.5, -3.0),
        };
        let (lo, hi) = (DVec3::new(-1.0, -2.0, 0.0), DVec3::new(1.0, 0.5, 4.0));
        let (a, b) = world_box(&t.matrix(), (lo, hi));
        for i in 0..=10 {
            let f = i as f64 / 10.0;
            let inside = lo + (hi - lo) * DVec3::new(f, 1.0 - f, (f * 7.0).fract());
            let world = t.matrix().transform_point3(inside);
            assert!(world.cmpge(a - 1e-12).all() && world.cmple(b + 1e-12).all(), "{i}");
        }
    }

    #[test]
    fn normals_agree_only_within_a_right_angle_and_of_unit_length() {
        let normals = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [0.0, 0.6, 0.8], [0.0, -0.1, -1.0]];
        assert!(normals_agree(&normals, &[0, 1, 2]), "a right angle at most");
        assert!(!normals_agree(&normals, &[0, 2, 3]), "opposite corners");
        assert!(!normals_agree(&[[0.0; 3], [0.0, 0.0, 1.0]], &[0, 1, 1]), "a zero normal");
        assert!(!normals_agree(&normals, &[0, 1, 9]), "an index out of range");
        assert!(normals_agree(&[], &[0, 1, 2]), "no normals to interpolate");
        // Every normal of unit length (the one-pass case), or one that no triangle uses.
        let unit = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [0.0, 0.6, 0.8]];
        assert!(normals_agree(&unit, &[0, 1, 2]));
        assert!(!normals_agree(&unit, &[0, 1, 3]), "an index out of range, all of unit length");
        assert!(normals_agree(&[unit[0], unit[1], unit[2], [0.0; 3]], &[0, 1, 2]), "unused");
        assert!(!normals_agree(&[unit[0], unit[1], [0.0, 0.0, 3.0]], &[0, 1, 2]), "too long");
        // Halves on two threads: a bad triangle in either is found.
        let many: Vec<u32> = [0u32, 1, 2].repeat(300_000);
        assert!(normals_agree(&normals, &many));
        for at in [3, many.len() - 3] {
            let mut bad = many.clone();
            bad[at..at + 3].copy_from_slice(&[0, 2, 3]);
            assert!(!normals_agree(&normals, &bad), "a bad triangle at {at}");
        }
    }
}
