//! The contract's lighting equation on the CPU, in f64: the twin of
//! shaders/include/lighting.glsl, with the same choices where the equation is undefined
//! (see docs/numerics.md). The reference images of the tests are built on it, and it is
//! checked here against values worked out by hand.

use glam::DVec3;

use crate::model::mesh::unit_or_zero;
use crate::model::scene::{Light, LightKind, Material, SpecularModel};

/// The attenuation denominator is clamped below by this, as on the GPU.
pub const ATTENUATION_DENOM_MIN: f64 = 1e-30;

/// A point within this of a spot's cone (in cosine) is inside it, as on the GPU: a point
/// exactly on the cone is lit however the cosine rounds (in f64, cos 45 degrees and the
/// cosine at a point on a 45-degree cone differ in the last bit).
pub const CONE_EPSILON: f64 = 1e-6;

/// x^e with x clamped to [0, 1] and x^0 = 1 for every x (0^0 included).
pub fn safe_pow(x: f64, e: f64) -> f64 {
    if e == 0.0 {
        return 1.0;
    }
    let x = x.clamp(0.0, 1.0);
    if x == 0.0 {
        0.0
    } else {
        x.powf(e)
    }
}

/// The colour at surface point `p` with unit normal `n` (zero for "no normal") seen along
/// the unit vector `v` towards the eye. `ambient_sum` is the global ambient plus every
/// light's own ambient (`Scene::ambient_sum`).
pub fn shade(
    p: DVec3,
    n: DVec3,
    v: DVec3,
    material: &Material,
    lights: &[Light],
    ambient_sum: DVec3,
    specular: SpecularModel,
) -> DVec3 {
    shade_visible(p, n, v, material, lights, ambient_sum, specular, |_, _| 1.0)
}

/// `shade` with each direct light's term scaled by `visibility(index, light)` in [0, 1]
/// (shadows: 0 where the light is hidden from p). It is asked only where n.l > 0.
#[allow(clippy::too_many_arguments)]
pub fn shade_visible(
    p: DVec3,
    n: DVec3,
    v: DVec3,
    material: &Material,
    lights: &[Light],
    ambient_sum: DVec3,
    specular: SpecularModel,
    mut visibility: impl FnMut(usize, &Light) -> f64,
) -> DVec3 {
    let mut color = material.emission + material.ambient * ambient_sum;
    for (index, light) in lights.iter().enumerate() {
        let (l, factor) = match light.kind {
            LightKind::Ambient => continue,
            LightKind::Directional => (-light.direction, 1.0),
            LightKind::Point | LightKind::Spot => {
                let to_light = light.position - p;
                let d = to_light.length();
                let l = unit_or_zero(to_light);
                let a = light.attenuation;
                let mut factor = 1.0 / (a.x + a.y * d + a.z * d * d).max(ATTENUATION_DENOM_MIN);
                if light.kind == LightKind::Spot {
                    let c = -l.dot(light.direction);
                    factor *= if c >= light.cutoff.to_radians().cos() - CONE_EPSILON {
                        safe_pow(c, light.exponent)
                    } else {
                        0.0
                    };
                }
                (l, factor)
            }
        };
        let n_dot_l = n.dot(l);
        // NaN-safe: only a strictly positive n.l lights the point.
        if n_dot_l.is_nan() || n_dot_l <= 0.0 {
            continue;
        }
        let factor = if light.shadows { factor * visibility(index, light) } else { factor };
        let s = match specular {
            SpecularModel::Phong => {
                let r = 2.0 * n_dot_l * n - l;
                safe_pow(v.dot(r), material.shininess)
            }
            SpecularModel::Blinn => safe_pow(n.dot(unit_or_zero(l + v)), material.blinn_exponent()),
        };
        color += factor
            * (material.diffuse * light.diffuse * n_dot_l + material.specular * light.specular * s);
    }
    color.min(DVec3::splat(f32::MAX as f64))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_1_SQRT_2, PI};

    fn material() -> Material {
        Material {
            ambient: DVec3::splat(0.2),
            diffuse: DVec3::new(0.5, 0.25, 1.0),
            specular: DVec3::splat(0.5),
            shininess: 10.0,
            blinn_shininess: Some(40.0),
            emission: DVec3::ZERO,
        }
    }

    fn close(a: DVec3, b: DVec3) {
        assert!((a - b).abs().max_element() < 1e-12, "{a} != {b}");
    }

    /// Light from straight above, eye at 45 degrees: r = n, v.r = cos 45, h at 22.5 degrees.
    #[test]
    fn directional_light_both_specular_models() {
        let light = Light::directional(DVec3::new(0.0, -3.0, 0.0), DVec3::splat(0.8), DVec3::ONE);
        let v = DVec3::new(0.0, 1.0, 1.0).normalize();
        let m = material();
        let diffuse = DVec3::new(0.4, 0.2, 0.8);
        let phong =
            shade(DVec3::ZERO, DVec3::Y, v, &m, &[light], DVec3::ZERO, SpecularModel::Phong);
        close(phong, diffuse + DVec3::splat(0.5 * FRAC_1_SQRT_2.powi(10)));
        assert!((FRAC_1_SQRT_2.powi(10) - 1.0 / 32.0).abs() < 1e-15);
        let blinn =
            shade(DVec3::ZERO, DVec3::Y, v, &m, &[light], DVec3::ZERO, SpecularModel::Blinn);
        close(blinn, diffuse + DVec3::splat(0.5 * (PI / 8.0).cos().powi(40)));
    }

    #[test]
    fn ambient_and_emission() {
        let mut m = material();
        m.emission = DVec3::new(0.1, 0.0, 0.0);
        let lights = [
            Light::ambient(DVec3::splat(0.5)),
            Light {
                ambient: DVec3::splat(0.25),
                ..Light::point(DVec3::Y, DVec3::ZERO, DVec3::ZERO)
            },
        ];
        let ambient_sum: DVec3 = lights.iter().map(|l| l.ambient).sum();
        let c =
            shade(DVec3::ZERO, DVec3::Y, DVec3::Y, &m, &lights, ambient_sum, SpecularModel::Phong);
        close(c, DVec3::new(0.1 + 0.15, 0.15, 0.15));
    }

    #[test]
    fn point_light_attenuation() {
        let mut light = Light::point(DVec3::new(0.0, 2.0, 0.0), DVec3::splat(0.9), DVec3::ZERO);
        light.attenuation = DVec3::new(1.0, 0.5, 0.25);
        // d = 2: 1 / (1 + 0.5 * 2 + 0.25 * 4) = 1/3.
        let c = shade(
            DVec3::ZERO,
            DVec3::Y,
            DVec3::Y,
            &material(),
            &[light],
            DVec3::ZERO,
            SpecularModel::Phong,
        );
        close(c, DVec3::new(0.5, 0.25, 1.0) * 0.9 / 3.0);
        // The light's own ambient is not attenuated.
        light.ambient = DVec3::ONE;
        let below = shade(
            DVec3::ZERO,
            -DVec3::Y,
            DVec3::Y,
            &material(),
            &[light],
            light.ambient,
            SpecularModel::Phong,
        );
        close(below, DVec3::splat(0.2));
    }

    #[test]
    fn spot_light_cone_and_falloff() {
        let mut light = Light::spot(DVec3::new(0.0, 2.0, 0.0), -DVec3::Y, 30.0, 2.0);
        light.specular = DVec3::ZERO;
        let m = material();
        let at = |x: f64| {
            shade(
                DVec3::new(x, 0.0, 0.0),
                DVec3::Y,
                DVec3::Y,
                &m,
                &[light],
                DVec3::ZERO,
                SpecularModel::Phong,
            )
        };
        close(at(0.0), m.diffuse);
        // At x = 1: l = (-1, 2, 0)/sqrt 5, c = 2/sqrt 5 (26.6 degrees, inside), c^2 = 0.8.
        close(at(1.0), m.diffuse * 0.8 * (2.0 / 5f64.sqrt()));
        // At x = 2: 45 degrees, outside the cone.
        close(at(2.0), DVec3::ZERO);
        // Exactly on a 45-degree cone (cos 45 and c differ in the last bit): lit.
        let mut wide = light;
        wide.cutoff = 45.0;
        let on_cone = shade(
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::Y,
            DVec3::Y,
            &m,
            &[wide],
            DVec3::ZERO,
            SpecularModel::Phong,
        );
        assert!(on_cone.x > 0.0, "{on_cone}");
        // Exponent 0 inside the cone: no falloff (c^0 = 1).
        light.exponent = 0.0;
        let flat = shade(
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::Y,
            DVec3::Y,
            &m,
            &[light],
            DVec3::ZERO,
            SpecularModel::Phong,
        );
        close(flat, m.diffuse * (2.0 / 5f64.sqrt()));
    }

    #[test]
    fn no_highlight_on_the_unlit_side() {
        let light = Light::directional(DVec3::Y, DVec3::ONE, DVec3::ONE);
        for model in [SpecularModel::Phong, SpecularModel::Blinn] {
            let c =
                shade(DVec3::ZERO, DVec3::Y, DVec3::Y, &material(), &[light], DVec3::ZERO, model);
            close(c, DVec3::ZERO);
        }
    }

    #[test]
    fn undefined_cases_give_the_documented_finite_values() {
        let m = Material { shininess: 0.0, blinn_shininess: Some(0.0), ..material() };
        let light = Light::point(DVec3::ZERO, DVec3::ONE, DVec3::ONE);
        // Zero normal: ambient and emission only.
        close(
            shade(DVec3::Y, DVec3::ZERO, DVec3::Y, &m, &[light], DVec3::ONE, SpecularModel::Phong),
            DVec3::splat(0.2),
        );
        // Light at the shaded point (d = 0, l undefined): no direct light.
        close(
            shade(DVec3::ZERO, DVec3::Y, DVec3::Y, &m, &[light], DVec3::ZERO, SpecularModel::Blinn),
            DVec3::ZERO,
        );
        // l = -v: h undefined, S = 0^0 = 1 with beta = 0 and 0 with beta > 0.
        let above = Light::point(DVec3::Y, DVec3::ZERO, DVec3::ONE);
        close(
            shade(
                DVec3::ZERO,
                DVec3::Y,
                -DVec3::Y,
                &m,
                &[above],
                DVec3::ZERO,
                SpecularModel::Blinn,
            ),
            DVec3::splat(0.5),
        );
        close(
            shade(
                DVec3::ZERO,
                DVec3::Y,
                -DVec3::Y,
                &material(),
                &[above],
                DVec3::ZERO,
                SpecularModel::Blinn,
            ),
            DVec3::ZERO,
        );
        // Zero attenuation denominator is clamped, and the sum stays finite.
        let mut hot = Light::point(DVec3::new(0.0, 1e-20, 0.0), DVec3::ONE, DVec3::ZERO);
        hot.attenuation = DVec3::new(0.0, 0.0, 1.0);
        let c =
            shade(DVec3::ZERO, DVec3::Y, DVec3::Y, &m, &[hot], DVec3::ZERO, SpecularModel::Phong);
        close(c / 1e30, m.diffuse);
        assert_eq!(safe_pow(0.0, 0.0), 1.0);
        assert_eq!(safe_pow(1.0 + 1e-7, 1e6), 1.0);
        assert_eq!(safe_pow(-0.5, 3.0), 0.0);
    }
}
