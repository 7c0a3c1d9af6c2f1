//! View and projection matrices for the GPU. The projection is reversed-Z (near maps to depth
//! 1, far to 0, compared with GREATER) for depth precision, and flips y so that row 0 of the
//! image is the `up` side of the view, as the contract says.

use glam::{DMat4, DVec4};

use crate::model::scene::Camera;

/// World to view space (right-handed, looking down -z).
pub fn view(camera: &Camera) -> DMat4 {
    DMat4::look_at_rh(camera.eye, camera.target, camera.up)
}

/// Vulkan clip space: x right, y down, depth in [0, 1], reversed.
pub fn projection(camera: &Camera, aspect: f64) -> DMat4 {
    let f = 1.0 / (camera.fov_y.to_radians() / 2.0).tan();
    let (n, far) = (camera.near, camera.far);
    let a = n / (far - n);
    let b = n * far / (far - n);
    DMat4::from_cols(
        DVec4::new(f / aspect, 0.0, 0.0, 0.0),
        DVec4::new(0.0, -f, 0.0, 0.0),
        DVec4::new(0.0, 0.0, a, -1.0),
        DVec4::new(0.0, 0.0, b, 0.0),
    )
}

/// World to Vulkan clip space for an image of `width` x `height` (reversed Z).
pub fn view_projection(camera: &Camera, width: u32, height: u32) -> DMat4 {
    projection(camera, width as f64 / height as f64) * view(camera)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    #[test]
    fn near_far_and_orientation() {
        let camera = Camera {
            eye: DVec3::new(0.0, 0.0, 5.0),
            target: DVec3::ZERO,
            up: DVec3::Y,
            fov_y: 90.0,
            near: 1.0,
            far: 10.0,
        };
        let m = view_projection(&camera, 200, 100);
        let ndc = |p: DVec3| {
            let c = m * p.extend(1.0);
            c.truncate() / c.w
        };
        assert!((ndc(DVec3::new(0.0, 0.0, 4.0)).z - 1.0).abs() < 1e-12);
        assert!(ndc(DVec3::new(0.0, 0.0, -5.0)).z.abs() < 1e-12);
        // Up is the top of the image (negative Vulkan y), right is right.
        let top = ndc(DVec3::new(0.0, 1.0, 0.0));
        assert!((top.y + 0.2).abs() < 1e-12, "{top}");
        let right = ndc(DVec3::new(1.0, 0.0, 0.0));
        assert!((right.x - 0.1).abs() < 1e-12, "{right}");
    }
}
