//! What the contract's equation predicts for a figure, in f64 and apart from the renderer:
//! the claims compare the rendered images with these, so that a wrong renderer fails them
//! (the predictions are made from the scene as asked, never the sabotaged one).

use glam::DVec3;

use super::Ctx;
use vkshade::cpu::lighting;
use vkshade::model::mesh::Mesh;
use vkshade::model::scene::Scene;

/// Where a pixel's central ray meets a mesh (object space = world space: the figures that use
/// this place their object at the origin, unscaled).
#[derive(Clone, Copy, Debug)]
pub struct RowHit {
    pub triangle: usize,
    /// The hit's barycentrics: weights of the triangle's vertices 0, 1, 2 (the 3D ones, which
    /// are perspective-correct interpolation's).
    pub weights: [f64; 3],
}

/// The nearest front-facing triangle each pixel of row `y` shows, if any.
pub fn row_hits(ctx: &Ctx, scene: &Scene, mesh: &Mesh, y: u32) -> Vec<Option<RowHit>> {
    let s = ctx.settings(scene);
    let eye = s.camera.eye;
    let vertex = |i: u32| {
        let p = mesh.positions[i as usize];
        DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)
    };
    let triangles: Vec<[DVec3; 3]> =
        mesh.indices.chunks_exact(3).map(|t| [vertex(t[0]), vertex(t[1]), vertex(t[2])]).collect();
    (0..s.width)
        .map(|x| {
            let d = (ctx.ray_point(scene, (x, y)) - eye).normalize();
            let mut best: Option<(f64, RowHit)> = None;
            for (k, p) in triangles.iter().enumerate() {
                let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
                let q = d.cross(e2);
                let det = e1.dot(q);
                // Front-facing (counter-clockwise seen from the eye) only: det < 0 is a back face.
                if det <= 1e-15 {
                    continue;
                }
                let o = eye - p[0];
                let u = o.dot(q) / det;
                let r = o.cross(e1);
                let v = d.dot(r) / det;
                let t = e2.dot(r) / det;
                if u < 0.0 || v < 0.0 || u + v > 1.0 || t <= 0.0 {
                    continue;
                }
                if best.is_none_or(|(bt, _)| t < bt) {
                    best = Some((t, RowHit { triangle: k, weights: [1.0 - u - v, u, v] }));
                }
            }
            best.map(|(_, h)| h)
        })
        .collect()
}

/// The equation at world point `p` with unit normal `normal`, seen from the scene's eye.
pub fn shade_at(ctx: &Ctx, scene: &Scene, p: DVec3, normal: DVec3) -> DVec3 {
    let s = ctx.settings(scene);
    let v = (s.camera.eye - p).normalize();
    let material = scene.objects.first().map(|o| o.material).unwrap_or_default();
    lighting::shade(
        p,
        normal,
        v,
        &material,
        &scene.lights,
        scene.ambient_sum(),
        scene.shading.specular,
    )
}

/// Gouraud's prediction along row `y`: the equation at the three vertices of the triangle
/// each pixel shows, interpolated with the hit's barycentrics (luminance; None: background).
pub fn gouraud_row(ctx: &Ctx, scene: &Scene, mesh: &Mesh, y: u32) -> Vec<Option<f64>> {
    gouraud_pixels(ctx, scene, mesh, y, false)
}

/// Gouraud's prediction at the pixels of row `y`, interpolated on the surface (the hit's own
/// barycentrics, perspective-correct) or, with `screen`, linearly on the screen (the
/// barycentrics of the pixel's centre in the triangle's projection).
pub fn gouraud_pixels(
    ctx: &Ctx,
    scene: &Scene,
    mesh: &Mesh,
    y: u32,
    screen: bool,
) -> Vec<Option<f64>> {
    let s = ctx.settings(scene);
    let view_projection = vkshade::model::camera::view_projection(&s.camera, s.width, s.height);
    let to_pixel = |i: u32| {
        let p = glam::Vec3::from(mesh.positions[i as usize]).as_dvec3();
        let q = view_projection.project_point3(p);
        glam::DVec2::new((q.x + 1.0) / 2.0 * s.width as f64, (q.y + 1.0) / 2.0 * s.height as f64)
    };
    let on_screen = |t: &[u32], x: usize| {
        let [a, b, c] = [to_pixel(t[0]), to_pixel(t[1]), to_pixel(t[2])];
        let p = glam::DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
        let area = (b - a).perp_dot(c - a);
        let (wb, wc) = ((p - a).perp_dot(c - a) / area, (b - a).perp_dot(p - a) / area);
        [1.0 - wb - wc, wb, wc]
    };
    let at = |i: u32| {
        let (p, n) = (mesh.positions[i as usize], mesh.normals[i as usize]);
        let p = DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
        let n = DVec3::new(n[0] as f64, n[1] as f64, n[2] as f64).normalize_or_zero();
        vkshade::cpu::metrics::luminance(shade_at(ctx, scene, p, n))
    };
    row_hits(ctx, scene, mesh, y)
        .into_iter()
        .enumerate()
        .map(|(x, hit)| {
            let h = hit?;
            let t = &mesh.indices[3 * h.triangle..3 * h.triangle + 3];
            let weights = if screen { on_screen(t, x) } else { h.weights };
            Some((0..3).map(|k| weights[k] * at(t[k])).sum())
        })
        .collect()
}

/// Flat's prediction along row `y`: the equation at the centroid of the triangle each pixel
/// shows, with its face normal.
pub fn flat_row(ctx: &Ctx, scene: &Scene, mesh: &Mesh, y: u32) -> Vec<Option<f64>> {
    let vertex = |i: u32| {
        let p = mesh.positions[i as usize];
        DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)
    };
    row_hits(ctx, scene, mesh, y)
        .into_iter()
        .map(|hit| {
            let h = hit?;
            let t = &mesh.indices[3 * h.triangle..3 * h.triangle + 3];
            let p = [vertex(t[0]), vertex(t[1]), vertex(t[2])];
            let normal = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
            let centroid = (p[0] + p[1] + p[2]) / 3.0;
            Some(vkshade::cpu::metrics::luminance(shade_at(ctx, scene, centroid, normal)))
        })
        .collect()
}

/// The largest difference between a rendered row and a predicted one over the pixels both
/// cover, leaving out the pixels beside an edge of the prediction's triangles (where which
/// triangle a pixel shows is decided by its centre to within rounding).
pub fn row_error(
    rendered: &[f64],
    covered: &[bool],
    predicted: &[Option<f64>],
    hits: &[Option<RowHit>],
) -> f64 {
    let mut worst = 0.0f64;
    for x in 1..rendered.len().saturating_sub(1) {
        let same = |a: usize, b: usize| match (hits[a], hits[b]) {
            (Some(p), Some(q)) => p.triangle == q.triangle,
            _ => false,
        };
        if !(covered[x] && same(x - 1, x) && same(x, x + 1)) {
            continue;
        }
        if let Some(p) = predicted[x] {
            worst = worst.max((rendered[x] - p).abs());
        }
    }
    worst
}

/// Where the central ray of pixel `(x, y)` meets the sphere of `radius` about `centre` (the
/// exact surface a finely tessellated sphere's pixel shows), if it does.
pub fn on_sphere(
    ctx: &Ctx,
    scene: &Scene,
    pixel: (u32, u32),
    centre: DVec3,
    radius: f64,
) -> Option<DVec3> {
    let eye = ctx.settings(scene).camera.eye;
    let d = (ctx.ray_point(scene, pixel) - eye).normalize();
    let o = eye - centre;
    let b = o.dot(d);
    let disc = b * b - (o.length_squared() - radius * radius);
    (disc >= 0.0).then(|| eye + (-b - disc.sqrt()) * d)
}

/// The rendered colour of the pixel showing unit-sphere point `p` (the sphere at the origin),
/// and the equation's colour at the point that pixel's centre shows.
pub fn measured_and_predicted(
    ctx: &Ctx,
    scene: &Scene,
    image: &vkshade::model::RenderedImage,
    p: DVec3,
) -> (DVec3, DVec3) {
    let pixel = ctx.pixel_of(scene, p);
    let measured = super::rgb(image, pixel.0, pixel.1);
    let q = on_sphere(ctx, scene, pixel, DVec3::ZERO, 1.0).unwrap_or(p);
    (measured, shade_at(ctx, scene, q, q.normalize()))
}

/// The point a hit shows and Phong's normal there: the vertex normals interpolated with the
/// hit's barycentrics and renormalised.
pub fn interpolate(mesh: &Mesh, hit: &RowHit) -> (DVec3, DVec3) {
    let t = &mesh.indices[3 * hit.triangle..3 * hit.triangle + 3];
    let (mut p, mut normal) = (DVec3::ZERO, DVec3::ZERO);
    for (&i, w) in t.iter().zip(hit.weights) {
        let (q, m) = (mesh.positions[i as usize], mesh.normals[i as usize]);
        p += w * glam::Vec3::from(q).as_dvec3();
        normal += w * glam::Vec3::from(m).as_dvec3();
    }
    (p, normal.normalize_or_zero())
}

/// Phong's prediction for a whole image of one mesh, compared with the render: at every pixel
/// whose neighbours in its row show the same triangle, the equation with the vertex normals
/// interpolated (barycentrically, renormalised) at the point the pixel's centre shows; the
/// largest difference of a channel. The mesh stands in world space (an identity transform).
pub fn phong_error(
    ctx: &Ctx,
    scene: &Scene,
    mesh: &Mesh,
    image: &vkshade::model::RenderedImage,
) -> f64 {
    let mut worst = 0.0f64;
    for y in 0..image.height {
        let hits = row_hits(ctx, scene, mesh, y);
        for x in 1..(image.width as usize).saturating_sub(1) {
            let (Some(a), Some(h), Some(b)) = (hits[x - 1], hits[x], hits[x + 1]) else {
                continue;
            };
            if a.triangle != h.triangle || b.triangle != h.triangle {
                continue;
            }
            let (p, normal) = interpolate(mesh, &h);
            let predicted = shade_at(ctx, scene, p, normal);
            let measured = super::rgb(image, x as u32, y);
            worst = worst.max((measured - predicted).abs().max_element());
        }
    }
    worst
}
