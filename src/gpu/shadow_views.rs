//! Shadow maps, the CPU half: which lights cast shadows, the bounds of the scene and each
//! shadowed light's view. Pure and unit-tested; the Vulkan half is `vulkan::shadow_maps`.
//!
//! A directional light looks at the scene's bounding sphere with an orthographic projection
//! that just holds it; a spot looks down its axis with a perspective projection whose field of
//! view is the cone plus a margin for the filter; a point light looks along the six axes (the
//! faces of a cube map, as six layers) with 92-degree perspective views, so that the 3 x 3
//! filter near a face's edge stays inside the face. Perspective views run from a near plane
//! close to the light to a far plane just past the sphere. Depth runs 0 (near) to 1 (far), cleared to 1; the shaders
//! compare with `LESS_OR_EQUAL`, so a point is lit when no recorded depth is nearer than it.

use glam::{DMat4, DVec3};

#[cfg(test)]
use crate::model::mesh::Mesh;
#[cfg(test)]
use crate::model::Scene;
use crate::model::{Light, LightKind, Transform};

/// Degrees added around a spot's cone (and to each side of a point light's 90-degree faces)
/// so that the 3 x 3 filter at its edge stays inside the map.
const SPOT_MARGIN_DEGREES: f64 = 2.0;

/// A point light's six faces in layer order: +x, -x, +y, -y, +z, -z (as the shaders pick them
/// from the major axis of the light-to-point vector).
pub const CUBE_FACES: [DVec3; 6] =
    [DVec3::X, DVec3::NEG_X, DVec3::Y, DVec3::NEG_Y, DVec3::Z, DVec3::NEG_Z];

/// One shadowed light's view of the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowView {
    /// World to the light's clip space (depth 0..1).
    pub view_proj: DMat4,
    pub perspective: bool,
    /// The world size of one texel: absolute for an orthographic view, per unit of distance
    /// along `axis` for a perspective one.
    pub texel: f64,
    /// The view's direction (unit).
    pub axis: DVec3,
}

/// The centre and radius of a sphere holding every vertex of the scene in world space.
#[cfg(test)]
pub fn bounds(scene: &Scene, meshes: &[Mesh]) -> (DVec3, f64) {
    let objects: Vec<(&Transform, &[[f32; 3]])> = scene
        .objects
        .iter()
        .zip(meshes)
        .map(|(o, m)| (&o.transform, m.positions.as_slice()))
        .collect();
    bounds_of(&objects)
}

/// `bounds` of objects given as (transform, vertices).
pub fn bounds_of(objects: &[(&Transform, &[[f32; 3]])]) -> (DVec3, f64) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    let mut points = Vec::new();
    for (transform, positions) in objects {
        let m = transform.matrix();
        for p in positions.iter() {
            let w = m.transform_point3(glam::Vec3::from(*p).as_dvec3());
            lo = lo.min(w);
            hi = hi.max(w);
            points.push(w);
        }
    }
    if points.is_empty() {
        return (DVec3::ZERO, 1.0);
    }
    let centre = (lo + hi) / 2.0;
    let radius = points.iter().map(|p| p.distance(centre)).fold(0.0, f64::max);
    // A single point still gets a sphere a map can hold.
    (centre, radius.max(1e-6 * (1.0 + centre.length())))
}

/// How many times larger than what the camera sees the scene's sphere may be before a
/// directional light's shadow map, which covers the whole sphere, earns a warning.
pub const FIT_WARNING_RATIO: f64 = 4.0;

/// One object's bounding sphere in world space (None for an empty mesh).
pub fn object_sphere(transform: &Transform, positions: &[[f32; 3]]) -> Option<(DVec3, f64)> {
    let m = transform.matrix();
    let world = || positions.iter().map(|p| m.transform_point3(glam::Vec3::from(*p).as_dvec3()));
    let (lo, hi) = world()
        .fold((DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)), |(lo, hi), w| {
            (lo.min(w), hi.max(w))
        });
    if positions.is_empty() {
        return None;
    }
    let centre = (lo + hi) / 2.0;
    Some((centre, world().map(|w| w.distance(centre)).fold(0.0, f64::max)))
}

/// Whether a sphere can show in the camera's view: it lies within the cone around the view
/// axis that holds the frustum (the half-diagonal field of view), between near and far.
fn seen(camera: &crate::model::Camera, aspect: f64, (centre, radius): (DVec3, f64)) -> bool {
    let axis = (camera.target - camera.eye).normalize_or_zero();
    let to = centre - camera.eye;
    let distance = to.length();
    if distance <= radius {
        return true;
    }
    let along = to.dot(axis);
    if along + radius < camera.near || along - radius > camera.far {
        return false;
    }
    let half_y = (camera.fov_y.to_radians() / 2.0).tan();
    let half_diagonal = (half_y * half_y * (1.0 + aspect * aspect)).sqrt().atan();
    let angle = (along / distance).clamp(-1.0, 1.0).acos();
    angle - (radius / distance).asin() <= half_diagonal
}

/// The warning for directional lights whose map, fitted to the whole scene's sphere
/// (`scene_radius`), spends most of its texels outside what the camera sees: when the sphere
/// holding the objects in view is `FIT_WARNING_RATIO` times smaller. None otherwise.
pub fn fit_warning(
    lights: &[&Light],
    spheres: &[(DVec3, f64)],
    scene_radius: f64,
    camera: &crate::model::Camera,
    aspect: f64,
    size: u32,
) -> Option<String> {
    if !lights.iter().any(|l| l.kind == LightKind::Directional) {
        return None;
    }
    let in_view: Vec<(DVec3, f64)> =
        spheres.iter().copied().filter(|&s| seen(camera, aspect, s)).collect();
    let (lo, hi) = in_view.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), &(c, r)| (lo.min(c - r), hi.max(c + r)),
    );
    if in_view.is_empty() {
        return None;
    }
    let centre = (lo + hi) / 2.0;
    let radius = in_view.iter().map(|&(c, r)| c.distance(centre) + r).fold(0.0, f64::max);
    (scene_radius > FIT_WARNING_RATIO * radius).then(|| {
        format!(
            "a directional light's shadow map covers the whole scene (a sphere of radius {scene_radius:.3e}), \
             {} times what the camera sees (radius {radius:.3}): each texel is {:.3e} units wide, so its shadows are coarse; \
             move far objects out of the scene or hide them (docs/scene-format.md, shadows)",
            {
                let ratio = scene_radius / radius.max(f64::MIN_POSITIVE);
                if ratio < 1e6 { format!("{ratio:.0}") } else { format!("{ratio:.1e}") }
            },
            2.0 * scene_radius / size as f64,
        )
    })
}

/// The lights that cast shadows, in the order of their shadow-map layers: the GPU's light
/// order (directional, point, spot), each kind in scene order.
pub fn shadowed(lights: &[Light]) -> Vec<&Light> {
    let rank = |l: &&Light| match l.kind {
        LightKind::Directional => 0,
        LightKind::Point => 1,
        _ => 2,
    };
    let mut list: Vec<&Light> =
        lights.iter().filter(|l| l.shadows && l.kind != LightKind::Ambient).collect();
    list.sort_by_key(rank);
    list
}

/// Shadow-map layers a light takes: six for a point light (a cube), one for the others.
#[cfg(test)]
pub fn layers(light: &Light) -> u32 {
    if light.kind == LightKind::Point {
        6
    } else {
        1
    }
}

/// Any vector not parallel to `d`, for a look-at.
fn up_for(d: DVec3) -> DVec3 {
    if d.y.abs() < 0.99 {
        DVec3::Y
    } else {
        DVec3::X
    }
}

/// A perspective view from `eye` along `axis` with half-angle `half` (radians) of a scene
/// bounded by (centre, radius).
fn perspective(
    eye: DVec3,
    axis: DVec3,
    half: f64,
    centre: DVec3,
    radius: f64,
    size: u32,
) -> ShadowView {
    let far = 1.01 * (eye.distance(centre) + radius);
    let near = (eye.distance(centre) - radius).max(far * 1e-3);
    let view = DMat4::look_at_rh(eye, eye + axis, up_for(axis));
    let proj = DMat4::perspective_rh(2.0 * half, 1.0, near, far);
    ShadowView {
        view_proj: proj * view,
        perspective: true,
        texel: 2.0 * half.tan() / size as f64,
        axis,
    }
}

/// The light's views of a scene bounded by (centre, radius), one per layer it takes; none for
/// an ambient light.
pub fn views(light: &Light, centre: DVec3, radius: f64, size: u32) -> Vec<ShadowView> {
    match light.kind {
        LightKind::Point => {
            let half = (45.0 + SPOT_MARGIN_DEGREES / 2.0).to_radians();
            CUBE_FACES
                .iter()
                .map(|&axis| perspective(light.position, axis, half, centre, radius, size))
                .collect()
        }
        _ => view(light, centre, radius, size).into_iter().collect(),
    }
}

/// The view of a directional light or a spot; None for the others (see `views`).
pub fn view(light: &Light, centre: DVec3, radius: f64, size: u32) -> Option<ShadowView> {
    let d = light.direction;
    match light.kind {
        LightKind::Directional => {
            let eye = centre - 2.0 * radius * d;
            let view = DMat4::look_at_rh(eye, centre, up_for(d));
            // Near and far a little beyond the sphere so that its own surface is not clipped.
            let proj = DMat4::orthographic_rh(
                -radius,
                radius,
                -radius,
                radius,
                0.9 * radius,
                3.1 * radius,
            );
            Some(ShadowView {
                view_proj: proj * view,
                perspective: false,
                texel: 2.0 * radius / size as f64,
                axis: d,
            })
        }
        LightKind::Spot => {
            let half = (light.cutoff + SPOT_MARGIN_DEGREES).min(89.0).to_radians();
            Some(perspective(light.position, d, half, centre, radius, size))
        }
        LightKind::Point | LightKind::Ambient => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::mesh::scene_meshes;
    use crate::model::scene::{Material, Object, Shape, Transform};

    fn project(v: &ShadowView, p: DVec3) -> DVec3 {
        v.view_proj.project_point3(p)
    }

    fn scene() -> Scene {
        let mut ball = Object::shape(
            Shape::Sphere { radius: 1.0, segments: 16, rings: 8 },
            Material::default(),
        );
        ball.transform = Transform { translate: DVec3::new(0.0, 1.0, 0.0), ..Transform::default() };
        Scene::new(vec![], vec![ball])
    }

    #[test]
    fn bounds_hold_every_vertex() {
        let s = scene();
        let meshes = scene_meshes(&s).unwrap();
        let (c, r) = bounds(&s, &meshes);
        assert!((c - DVec3::Y).length() < 1e-6);
        assert!((r - 1.0).abs() < 1e-6, "{r}");
    }

    #[test]
    fn a_directional_view_holds_the_sphere_and_orders_depth_along_the_light() {
        let light = Light::directional(DVec3::new(0.3, -1.0, 0.2), DVec3::ONE, DVec3::ONE);
        let (c, r) = (DVec3::new(1.0, 2.0, 3.0), 2.0);
        let v = view(&light, c, r, 1024).unwrap();
        for p in [c, c + r * DVec3::X, c - r * DVec3::Y, c + r * DVec3::Z] {
            let q = project(&v, p);
            assert!(q.x.abs() <= 1.0 + 1e-9 && q.y.abs() <= 1.0 + 1e-9, "{q}");
            assert!((0.0..=1.0).contains(&q.z), "{q}");
        }
        // Nearer the light is smaller depth.
        let near = project(&v, c - 0.5 * r * light.direction).z;
        let far = project(&v, c + 0.5 * r * light.direction).z;
        assert!(near < far);
        assert!((v.texel - 4.0 / 1024.0).abs() < 1e-12);
    }

    #[test]
    fn a_spot_view_looks_down_its_axis_and_holds_its_cone() {
        let light = Light::spot(DVec3::new(0.0, 4.0, 0.0), -DVec3::Y, 40.0, 1.0);
        let v = view(&light, DVec3::ZERO, 1.5, 512).unwrap();
        let axis = project(&v, DVec3::ZERO);
        assert!(axis.x.abs() < 1e-9 && axis.y.abs() < 1e-9);
        // A point on the cone at the ground is inside the map, though near its edge.
        let edge = DVec3::new(4.0 * 40f64.to_radians().tan(), 0.0, 0.0);
        let q = project(&v, edge);
        let r = q.x.abs().max(q.y.abs());
        assert!(r < 1.0 && r > 0.8, "{q}");
        assert!((0.0..1.0).contains(&q.z));
        assert!(
            view(&Light::point(DVec3::ZERO, DVec3::ONE, DVec3::ONE), DVec3::ZERO, 1.0, 8).is_none()
        );
    }

    #[test]
    fn a_point_light_has_six_faces_that_cover_every_direction() {
        let mut light = Light::point(DVec3::new(0.0, 2.0, 0.0), DVec3::ONE, DVec3::ONE);
        light.shadows = true;
        let faces = views(&light, DVec3::ZERO, 3.0, 1024);
        assert_eq!((faces.len(), layers(&light)), (6, 6));
        for (face, axis) in faces.iter().zip(CUBE_FACES) {
            assert_eq!(face.axis, axis);
            let centre = project(face, light.position + axis);
            assert!(centre.x.abs() < 1e-9 && centre.y.abs() < 1e-9, "{centre}");
        }
        // Any direction lies inside the face of its major axis, with a margin for the filter.
        for d in [DVec3::new(1.0, 0.99, -0.98), DVec3::new(-0.3, -1.0, 0.999), DVec3::Z] {
            let a = d.abs();
            let face = if a.x >= a.y && a.x >= a.z {
                usize::from(d.x < 0.0)
            } else if a.y >= a.z {
                2 + usize::from(d.y < 0.0)
            } else {
                4 + usize::from(d.z < 0.0)
            };
            let q = project(&faces[face], light.position + d.normalize());
            assert!(q.x.abs() < 0.98 && q.y.abs() < 0.98 && (0.0..1.0).contains(&q.z), "{d}: {q}");
        }
    }

    #[test]
    fn shadowed_lights_come_directional_first() {
        let mut spot = Light::spot(DVec3::Y, -DVec3::Y, 30.0, 1.0);
        spot.shadows = true;
        let mut sun = Light::directional(-DVec3::Y, DVec3::ONE, DVec3::ONE);
        sun.shadows = true;
        let plain = Light::directional(-DVec3::X, DVec3::ONE, DVec3::ONE);
        let lights = [spot, plain, sun];
        let list = shadowed(&lights);
        assert_eq!(list.len(), 2);
        assert_eq!(list[0].kind, LightKind::Directional);
        assert_eq!(list[1].kind, LightKind::Spot);
    }

    #[test]
    fn a_far_object_earns_the_fit_warning() {
        let camera = crate::model::Camera {
            eye: DVec3::new(0.0, 0.0, 5.0),
            target: DVec3::ZERO,
            up: DVec3::Y,
            fov_y: 45.0,
            near: 0.1,
            far: 100.0,
        };
        let sun = Light::directional(DVec3::new(0.0, -1.0, 0.0), DVec3::ONE, DVec3::ONE);
        let near = (DVec3::ZERO, 1.0);
        let far = (DVec3::new(1e18, 0.0, 0.0), 0.5);
        let warn = |spheres: &[(DVec3, f64)], radius, lights: &[&Light]| {
            fit_warning(lights, spheres, radius, &camera, 1.0, 2048)
        };
        let text = warn(&[near, far], 5e17, &[&sun]).unwrap();
        assert!(text.contains("radius 5.000e17") && text.contains("radius 1.000"), "{text}");
        // Without the far object, or with it in view, or for a spot light: no warning.
        assert_eq!(warn(&[near], 1.0, &[&sun]), None);
        let seen_far = (DVec3::new(0.0, 0.0, -80.0), 10.0);
        assert_eq!(warn(&[near, seen_far], 45.0, &[&sun]), None);
        let spot = Light::spot(DVec3::Y, DVec3::NEG_Y, 30.0, 0.0);
        assert_eq!(warn(&[near, far], 5e17, &[&spot]), None);
        // An object behind the camera is not seen.
        let behind = (DVec3::new(0.0, 0.0, 50.0), 1.0);
        assert!(warn(&[near, behind], 25.0, &[&sun]).is_some());
    }
}
