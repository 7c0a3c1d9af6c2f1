//! `#[repr(C)]` mirrors of the blocks in shaders/include/interface.glsl, built from the scene.
//! The sizes are asserted at compile time; a field added on one side only fails the build.

use glam::{DMat3, DMat4, DVec3};

use crate::model::{Light, LightKind, Material, Transform};
#[cfg(test)]
use crate::vulkan::pod::bytes_of;
use crate::vulkan::pod::Pod;

pub const LIGHT_POINT: u32 = 0;
pub const LIGHT_DIRECTIONAL: u32 = 1;
pub const LIGHT_SPOT: u32 = 2;

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GpuLight {
    pub position: [f32; 3],
    pub kind: u32,
    pub direction: [f32; 3],
    pub cos_cutoff: f32,
    pub diffuse: [f32; 3],
    pub exponent: f32,
    pub specular: [f32; 3],
    /// The light's layer in the shadow maps, -1 for a light without shadows.
    pub shadow_layer: i32,
    pub attenuation: [f32; 3],
    pub pad1: f32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GpuObject {
    pub model: [[f32; 4]; 4],
    pub normal_matrix: [[f32; 4]; 4],
}

/// An object's material, pushed with each of its draws: the lighting stage reads it as a
/// constant (per fragment, a storage-buffer load of it cost Phong about a fifth of its frame
/// on lavapipe).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GpuMaterial {
    pub ambient: [f32; 4],
    pub diffuse: [f32; 4],
    /// w: alpha.
    pub specular: [f32; 4],
    /// w: beta.
    pub emission: [f32; 4],
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GpuFrame {
    pub view_proj: [[f32; 4]; 4],
    pub eye: [f32; 4],
    pub ambient: [f32; 4],
    /// The lights are sorted by kind: directional, point, spot.
    pub directional_count: u32,
    pub point_count: u32,
    pub spot_count: u32,
    pub pad0: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DrawPush {
    pub object_index: u32,
    /// Shadow pass only: the light's layer.
    pub shadow_layer: u32,
    /// The normal map's x and y factor (`MaterialMaps::normal_scale`); 0 for a draw without
    /// a normal map, which then reads its white texel as the normal itself.
    pub normal_scale: f32,
    pub pad: u32,
    pub material: GpuMaterial,
}

/// One shadowed light's view (`shadow::ShadowView`), as shaders/include/shadows.glsl reads it.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GpuShadowView {
    pub view_proj: [[f32; 4]; 4],
    /// x: 1 for a perspective view, y: the world size of a texel (per unit distance along
    /// `axis` when perspective), z: one texel in texture coordinates, w: unused.
    pub params: [f32; 4],
    /// xyz: the view's direction.
    pub axis: [f32; 4],
}

impl GpuShadowView {
    pub fn new(view: &crate::gpu::shadow_views::ShadowView, size: u32) -> GpuShadowView {
        GpuShadowView {
            view_proj: mat4(view.view_proj),
            params: [
                f32::from(u8::from(view.perspective)),
                view.texel as f32,
                1.0 / size as f32,
                0.0,
            ],
            axis: v4(view.axis, 0.0),
        }
    }
}

const _: () = assert!(std::mem::size_of::<GpuLight>() == 80);
const _: () = assert!(std::mem::size_of::<GpuObject>() == 128);
const _: () = assert!(std::mem::size_of::<GpuMaterial>() == 64);
const _: () = assert!(std::mem::size_of::<GpuFrame>() == 112);
// Within the 128 bytes of push constants every device has.
const _: () = assert!(std::mem::size_of::<DrawPush>() == 80);
const _: () = assert!(std::mem::size_of::<GpuShadowView>() == 96);

// SAFETY: repr(C), only 4-byte fields, sizes asserted above to equal the sum of the fields.
unsafe impl Pod for GpuLight {}
unsafe impl Pod for GpuObject {}
unsafe impl Pod for GpuMaterial {}
unsafe impl Pod for GpuFrame {}
unsafe impl Pod for DrawPush {}
unsafe impl Pod for GpuShadowView {}

fn v3(v: DVec3) -> [f32; 3] {
    v.as_vec3().to_array()
}

fn v4(v: DVec3, w: f64) -> [f32; 4] {
    v.extend(w).as_vec4().to_array()
}

fn mat4(m: DMat4) -> [[f32; 4]; 4] {
    m.as_mat4().to_cols_array_2d()
}

impl GpuLight {
    /// None for ambient lights: their colour goes into the frame's ambient sum.
    pub fn new(light: &Light) -> Option<GpuLight> {
        let kind = match light.kind {
            LightKind::Ambient => return None,
            LightKind::Point => LIGHT_POINT,
            LightKind::Directional => LIGHT_DIRECTIONAL,
            LightKind::Spot => LIGHT_SPOT,
        };
        Some(GpuLight {
            position: v3(light.position),
            kind,
            direction: v3(light.direction),
            cos_cutoff: light.cutoff.to_radians().cos() as f32,
            diffuse: v3(light.diffuse),
            exponent: light.exponent as f32,
            specular: v3(light.specular),
            shadow_layer: -1,
            attenuation: v3(light.attenuation),
            pad1: 0.0,
        })
    }
}

impl GpuObject {
    pub fn new(transform: &Transform) -> GpuObject {
        let normal: DMat3 = transform.normal_matrix();
        let mut normal_matrix = mat4(DMat4::from_mat3(normal));
        // The handedness a mirroring transform turns: a tangent frame's bitangent (b = w n x t)
        // is taken after the transform, so a mirror flips its sign (maps.glsl).
        normal_matrix[3][3] = if transform.mirrors() { -1.0 } else { 1.0 };
        GpuObject { model: mat4(transform.matrix()), normal_matrix }
    }
}

impl GpuMaterial {
    pub fn new(material: &Material) -> GpuMaterial {
        GpuMaterial {
            ambient: v4(material.ambient, 0.0),
            diffuse: v4(material.diffuse, 0.0),
            specular: v4(material.specular, material.shininess),
            emission: v4(material.emission, material.blinn_exponent()),
        }
    }
}

/// How many lights of each kind, in the order the shaders loop over them.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct LightCounts {
    pub directional: u32,
    pub point: u32,
    pub spot: u32,
}

/// The scene's direct lights for the GPU, sorted by kind as `shade` in lighting.glsl reads
/// them (directional, point, spot); ambient lights stay in the ambient sum.
pub fn sorted_lights(lights: &[Light]) -> (Vec<GpuLight>, LightCounts) {
    let mut pairs: Vec<(GpuLight, bool)> =
        lights.iter().filter_map(|l| GpuLight::new(l).map(|g| (g, l.shadows))).collect();
    pairs.sort_by_key(|(l, _)| match l.kind {
        LIGHT_DIRECTIONAL => 0,
        LIGHT_POINT => 1,
        _ => 2,
    });
    // Shadow layers in this order, as `shadow::shadowed` lists them: a point light's six
    // faces from its first.
    let mut layer = 0;
    for (light, shadows) in &mut pairs {
        if *shadows {
            light.shadow_layer = layer;
            layer += if light.kind == LIGHT_POINT { 6 } else { 1 };
        }
    }
    let gpu: Vec<GpuLight> = pairs.into_iter().map(|(l, _)| l).collect();
    let count = |kind| gpu.iter().filter(|l| l.kind == kind).count() as u32;
    let counts = LightCounts {
        directional: count(LIGHT_DIRECTIONAL),
        point: count(LIGHT_POINT),
        spot: count(LIGHT_SPOT),
    };
    (gpu, counts)
}

impl GpuFrame {
    pub fn new(view_proj: DMat4, eye: DVec3, ambient: DVec3, lights: LightCounts) -> GpuFrame {
        GpuFrame {
            view_proj: mat4(view_proj),
            eye: v4(eye, 1.0),
            ambient: v4(ambient, 0.0),
            directional_count: lights.directional,
            point_count: lights.point,
            spot_count: lights.spot,
            pad0: 0,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ambient_lights_stay_on_the_cpu() {
        assert!(GpuLight::new(&Light::ambient(DVec3::ONE)).is_none());
        let spot = GpuLight::new(&Light::spot(DVec3::Y, -DVec3::Y * 4.0, 60.0, 2.0)).unwrap();
        assert_eq!(spot.kind, LIGHT_SPOT);
        assert_eq!(spot.direction, [0.0, -1.0, 0.0]);
        assert!((spot.cos_cutoff - 0.5).abs() < 1e-7);
    }

    #[test]
    fn lights_are_sorted_by_kind_and_counted() {
        let lights = [
            Light::spot(DVec3::Y, -DVec3::Y, 30.0, 1.0),
            Light::point(DVec3::X, DVec3::ONE, DVec3::ONE),
            Light::ambient(DVec3::ONE),
            Light::directional(-DVec3::Y, DVec3::ONE, DVec3::ONE),
            Light::point(DVec3::Z, DVec3::ONE, DVec3::ONE),
        ];
        let (gpu, counts) = sorted_lights(&lights);
        let kinds: Vec<u32> = gpu.iter().map(|l| l.kind).collect();
        assert_eq!(kinds, [LIGHT_DIRECTIONAL, LIGHT_POINT, LIGHT_POINT, LIGHT_SPOT]);
        assert_eq!(counts, LightCounts { directional: 1, point: 2, spot: 1 });
        // The sort is stable: points keep their order.
        assert_eq!(gpu[1].position, [1.0, 0.0, 0.0]);
        assert!(gpu.iter().all(|l| l.shadow_layer == -1));
        // Shadow layers in GPU order: a point light takes six.
        let mut shadowed = lights;
        for light in &mut shadowed {
            light.shadows = true;
        }
        let (gpu, _) = sorted_lights(&shadowed);
        let layers: Vec<i32> = gpu.iter().map(|l| l.shadow_layer).collect();
        assert_eq!(layers, [0, 1, 7, 13]);
    }

    #[test]
    fn material_packs_shininess_into_w() {
        let m = GpuMaterial::new(&Material::default());
        assert_eq!(m.specular[3], 50.0);
        assert_eq!(m.emission[3], 200.0);
        let o = GpuObject::new(&Transform::default());
        assert_eq!(o.model, glam::Mat4::IDENTITY.to_cols_array_2d());
        assert_eq!(bytes_of(&o).len(), 128);
    }
}
