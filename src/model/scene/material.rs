//! An object's material: the coefficients of the Phong reflection model (apart from the rest
//! of the scene: the meshes' groups name it without reading the scene).

use glam::DVec3;

/// An object's material: the coefficients of the Phong reflection model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// k_a, the ambient coefficient per channel.
    pub ambient: DVec3,
    /// k_d, the diffuse coefficient per channel.
    pub diffuse: DVec3,
    /// k_s, the specular coefficient per channel.
    pub specular: DVec3,
    /// alpha, the Phong exponent.
    pub shininess: f64,
    /// beta, the Blinn exponent; None: 4 alpha, as in a scene file that leaves it out (see
    /// `blinn_exponent`).
    pub blinn_shininess: Option<f64>,
    /// k_e, light the surface emits itself.
    pub emission: DVec3,
}

impl Material {
    /// beta, the Blinn exponent: `blinn_shininess`, else 4 alpha.
    pub fn blinn_exponent(&self) -> f64 {
        self.blinn_shininess.unwrap_or(4.0 * self.shininess)
    }
}

impl Default for Material {
    fn default() -> Self {
        Material {
            ambient: DVec3::splat(0.1),
            diffuse: DVec3::new(0.7, 0.2, 0.2),
            specular: DVec3::splat(0.5),
            shininess: 50.0,
            blinn_shininess: None,
            emission: DVec3::ZERO,
        }
    }
}
