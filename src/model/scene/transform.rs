//! An object's placement, `Transform`: M = T * Rz * Ry * Rx * S, as a scene file gives it
//! (a translation, Euler degrees, a scale), or made from a quaternion or a matrix, as an
//! engine holds it.

use glam::{DMat3, DMat4, DQuat, DVec3, EulerRot};

use crate::error::{Error, Result, Setting};

/// An object's placement: M = T * Rz * Ry * Rx * S.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// T, the translation.
    pub translate: DVec3,
    /// Euler angles in degrees, applied X, then Y, then Z.
    pub rotate: DVec3,
    /// S, the scale per axis (no component zero).
    pub scale: DVec3,
}

impl Default for Transform {
    fn default() -> Self {
        Transform { translate: DVec3::ZERO, rotate: DVec3::ZERO, scale: DVec3::ONE }
    }
}

impl Transform {
    /// M = T * Rz * Ry * Rx * S.
    pub fn matrix(&self) -> DMat4 {
        DMat4::from_translation(self.translate)
            * DMat4::from_rotation_z(self.rotate.z.to_radians())
            * DMat4::from_rotation_y(self.rotate.y.to_radians())
            * DMat4::from_rotation_x(self.rotate.x.to_radians())
            * DMat4::from_scale(self.scale)
    }

    /// The inverse transpose of M's linear part. Scale components are never zero (validated),
    /// so it exists.
    pub fn normal_matrix(&self) -> DMat3 {
        DMat3::from_mat4(self.matrix()).inverse().transpose()
    }

    /// A mirroring transform turns counter-clockwise triangles clockwise; the renderer
    /// reverses their winding so that front faces stay front faces.
    pub fn mirrors(&self) -> bool {
        self.scale.x * self.scale.y * self.scale.z < 0.0
    }
}

impl Transform {
    /// T * R * S with the rotation `rotation` (normalised here), as an engine holds it: kept
    /// as the Euler angles of the same rotation (X, then Y, then Z, in degrees), so that its
    /// matrix is the quaternion's to rounding.
    pub fn from_rotation(translate: DVec3, rotation: DQuat, scale: DVec3) -> Transform {
        let (z, y, x) = rotation.normalize().to_euler(EulerRot::ZYX);
        let rotate = DVec3::new(x.to_degrees(), y.to_degrees(), z.to_degrees());
        Transform { translate, rotate, scale }
    }

    /// The transform whose matrix is `m`: an affine matrix without shear (a translation, a
    /// rotation and a scale per axis, a mirror included), within 1e-9 of `m`'s largest entry;
    /// an error for a projective row, a shear, a zero scale or a value that is not finite.
    pub fn from_matrix(m: DMat4) -> Result<Transform> {
        Transform::from_matrix_within(m, 1e-9)
    }

    /// `from_matrix` of an f32 matrix, as engines hold them: a shear is one beyond 1e-5 of
    /// the largest entry (f32's rounding of a rotation is some 1e-7).
    pub fn from_matrix_f32(m: glam::Mat4) -> Result<Transform> {
        Transform::from_matrix_within(m.as_dmat4(), 1e-5)
    }

    fn from_matrix_within(m: DMat4, tolerance: f64) -> Result<Transform> {
        let refuse =
            |why: &str| Err(Error::invalid(Setting::Scene, format!("transform matrix: {why}")));
        if !m.is_finite() {
            return refuse("a value is not finite");
        }
        if m.row(3) != glam::DVec4::new(0.0, 0.0, 0.0, 1.0) {
            return refuse("its last row is not (0, 0, 0, 1): a projection, not a placement");
        }
        let (scale, rotation, translate) = m.to_scale_rotation_translation();
        if scale.abs().min_element() <= f64::MIN_POSITIVE || !rotation.is_finite() {
            return refuse("it scales an axis to nothing");
        }
        let transform = Transform::from_rotation(translate, rotation, scale);
        let largest = m.to_cols_array().iter().fold(1.0f64, |a, v| a.max(v.abs()));
        let error =
            (transform.matrix() - m).to_cols_array().iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if error > tolerance * largest {
            return refuse("it shears (it is not a translation, a rotation and a scale per axis)");
        }
        Ok(transform)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DMat4, b: DMat4, tolerance: f64) -> bool {
        (a - b).to_cols_array().iter().all(|v| v.abs() <= tolerance)
    }

    #[test]
    fn a_quaternion_gives_its_own_rotation() {
        let q = DQuat::from_axis_angle(DVec3::new(1.0, 2.0, -0.5).normalize(), 1.1);
        let (t, s) = (DVec3::new(1.0, -2.0, 3.0), DVec3::new(2.0, 0.5, -1.5));
        let transform = Transform::from_rotation(t, q, s);
        let expected = DMat4::from_scale_rotation_translation(s, q, t);
        assert!(close(transform.matrix(), expected, 1e-12), "{:?}", transform);
        // Euler angles as a scene file gives them, through the quaternion and back.
        let euler = Transform { rotate: DVec3::new(10.0, 20.0, 30.0), ..Transform::default() };
        let q = DQuat::from_mat4(&euler.matrix());
        let back = Transform::from_rotation(DVec3::ZERO, q, DVec3::ONE);
        assert!((back.rotate - euler.rotate).abs().max_element() < 1e-9, "{back:?}");
    }

    #[test]
    fn a_matrix_without_shear_is_a_transform_and_others_are_refused() {
        for transform in [
            Transform {
                translate: DVec3::new(3.0, 1.0, -2.0),
                rotate: DVec3::new(15.0, -40.0, 70.0),
                scale: DVec3::new(2.0, 0.25, 3.0),
            },
            Transform {
                rotate: DVec3::new(0.0, 90.0, 0.0),
                scale: DVec3::new(-1.0, 1.0, 1.0),
                ..Transform::default()
            },
            Transform { scale: DVec3::splat(1e-4), ..Transform::default() },
        ] {
            let m = transform.matrix();
            let made = Transform::from_matrix(m).unwrap();
            assert!(close(made.matrix(), m, 1e-12), "{transform:?} gave {made:?}");
            assert_eq!(made.mirrors(), transform.mirrors(), "{transform:?}");
            let f32_made = Transform::from_matrix_f32(m.as_mat4()).unwrap();
            assert!(close(f32_made.matrix(), m, 1e-5), "{f32_made:?}");
        }
        let shear = DMat4::from_cols_array(&[
            1.0, 0.0, 0.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ]);
        let mut projective = DMat4::IDENTITY;
        projective.x_axis.w = 0.1;
        let mut nan = DMat4::IDENTITY;
        nan.w_axis.x = f64::NAN;
        let flat = DMat4::from_scale(DVec3::new(1.0, 0.0, 1.0));
        for (m, words) in
            [(shear, "shears"), (projective, "last row"), (nan, "not finite"), (flat, "nothing")]
        {
            let error = Transform::from_matrix(m).unwrap_err().to_string();
            assert!(error.contains(words), "{words}: {error}");
        }
    }
}
