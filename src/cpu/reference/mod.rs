//! The ground truth: a CPU renderer in f64 that every shading variant is measured against.
//!
//! Procedural shapes are exact: each sample's ray is intersected with the true surface (the
//! implicit sphere, the box, the cylinder, the plane, and the torus by sphere tracing its exact
//! distance function) and lit with the surface's exact normal. Meshes are rasterised as the
//! given triangles with per-pixel Phong shading (interpolated, renormalised vertex normals;
//! perspective-correct barycentrics from the exact ray-plane intersection), because for a
//! mesh the triangles are the truth. Every sample is lit by the contract's equation
//! (`crate::cpu::lighting`). With `samples_per_axis = n` each pixel is the mean of an n x n grid of
//! samples (an anti-aliased truth); with 1 it is the sample at the pixel centre.

mod surfaces;

pub use surfaces::{crossings, Crossing};

use glam::{DMat3, DMat4, DVec3};

use crate::cpu::lighting;
use crate::error::{Error, Result, Setting};
use crate::model::mesh::{object_mesh, unit_or_zero};
use crate::model::scene::{Alpha, CullMode, Geometry, Light, LightKind, Scene, Shape};
use crate::model::{Pixels, RenderSettings, RenderedImage};

/// How the reference renders: samples per axis per pixel, and whether shapes are ray cast exactly.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceOptions {
    /// n: each pixel averages n x n samples.
    pub samples_per_axis: u32,
    /// Ray-cast procedural shapes exactly (true) or rasterise their tessellation (false).
    pub exact_shapes: bool,
}

impl Default for ReferenceOptions {
    fn default() -> Self {
        ReferenceOptions { samples_per_axis: 1, exact_shapes: true }
    }
}

struct Exact {
    object: usize,
    shape: Shape,
    inverse: DMat4,
    normal_matrix: DMat3,
}

struct Triangle {
    p: [DVec3; 3],
    n: [DVec3; 3],
    face: DVec3,
    object: usize,
    /// Its face group's own material (an OBJ's `usemtl`); None: the object's.
    material: Option<crate::model::Material>,
    /// Its corners' vertex colours, where the mesh has them.
    colors: Option<[DVec3; 3]>,
    /// Its corners' texture coordinates and the maps they read (its group's, else its
    /// object's), where the mesh has coordinates and there are maps; with its corners'
    /// tangents in world space (w: the handedness, turned by a mirroring transform).
    maps: Option<TriangleMaps>,
}

type TriangleMaps =
    ([glam::DVec2; 3], std::sync::Arc<crate::model::MaterialMaps>, [glam::DVec4; 3]);

#[derive(Clone, Copy)]
struct Hit<'a> {
    t: f64,
    object: usize,
    /// The triangle's own material, borrowed (a copy a sample made a hit six times larger).
    material: Option<&'a crate::model::Material>,
    normal: DVec3,
    front: bool,
    /// The vertex colours interpolated here (perspective-correctly), multiplying k_a and k_d.
    tint: Option<DVec3>,
    /// The maps' texels here: k_a's, k_d's, k_s's and alpha's factors (the cut-out and the
    /// normal map are done with before a hit is kept; each slot more is 24 bytes on every
    /// sample of a chunk, 50 MB across two threads' chunks).
    texels: Option<[DVec3; 4]>,
}

struct Camera {
    eye: DVec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    tan_x: f64,
    tan_y: f64,
    near: f64,
    far: f64,
}

impl Camera {
    fn new(settings: &RenderSettings) -> Camera {
        let c = settings.camera;
        let forward = (c.target - c.eye).normalize();
        let right = forward.cross(c.up).normalize();
        let up = right.cross(forward);
        let tan_y = (c.fov_y.to_radians() / 2.0).tan();
        Camera {
            eye: c.eye,
            forward,
            right,
            up,
            tan_x: tan_y * settings.width as f64 / settings.height as f64,
            tan_y,
            near: c.near,
            far: c.far,
        }
    }

    fn ray(&self, x: f64, y: f64) -> DVec3 {
        (self.forward + x * self.tan_x * self.right + y * self.tan_y * self.up).normalize()
    }

    fn depth(&self, p: DVec3) -> f64 {
        (p - self.eye).dot(self.forward)
    }
}

struct Grid {
    width: usize,
    height: usize,
}

impl Grid {
    fn ndc(&self, x: usize, y: usize) -> (f64, f64) {
        (
            2.0 * (x as f64 + 0.5) / self.width as f64 - 1.0,
            1.0 - 2.0 * (y as f64 + 0.5) / self.height as f64,
        )
    }
}

/// Renders the truth at the settings' size and camera (the settings' shading variant is not
/// used: the truth is per sample; specular model, culling and two-sided lighting are).
pub fn render(
    scene: &Scene,
    settings: &RenderSettings,
    options: &ReferenceOptions,
) -> Result<RenderedImage> {
    render_with_progress(scene, settings, options, &mut |_, _, _| {})
}

/// `render`, calling `progress(done, total, what)` as it goes: once when the samples are
/// found, then at every twentieth of the rows shaded.
pub fn render_with_progress(
    scene: &Scene,
    settings: &RenderSettings,
    options: &ReferenceOptions,
    progress: &mut dyn FnMut(usize, usize, &str),
) -> Result<RenderedImage> {
    let n = options.samples_per_axis.max(1) as usize;
    let (width, height) = (settings.width as usize, settings.height as usize);
    if width == 0 || height == 0 || width.saturating_mul(height).saturating_mul(n * n) > 1 << 30 {
        return Err(Error::invalid(
            Setting::ReferenceSize,
            format!("{width} x {height} with {n} x {n} samples is too large"),
        ));
    }
    settings.shading.check()?;
    let mut exact = Vec::new();
    let mut triangles = Vec::new();
    for (index, object) in scene.objects.iter().enumerate().filter(|(_, o)| o.visible) {
        let m = object.transform.matrix();
        let normal_matrix = object.transform.normal_matrix();
        // A textured shape is traced as its triangles, which carry the texture coordinates
        // (and tangents) the maps are read at: its exact surface has none.
        match (&object.geometry, options.exact_shapes && object.maps.is_none()) {
            (Geometry::Shape(shape), true) => exact.push(Exact {
                object: index,
                shape: *shape,
                inverse: m.inverse(),
                normal_matrix,
            }),
            _ => {
                let mut mesh = object_mesh(object)?;
                if object.transform.mirrors() {
                    mesh.flip_winding();
                }
                let world = |p: [f32; 3]| m.transform_point3(glam::Vec3::from(p).as_dvec3());
                for (number, t) in mesh.indices.chunks_exact(3).enumerate() {
                    let p = [0, 1, 2].map(|k| world(mesh.positions[t[k] as usize]));
                    let material = Some(*mesh.material_of(number, &object.material))
                        .filter(|m| *m != object.material);
                    let n = [0, 1, 2].map(|k| {
                        unit_or_zero(
                            normal_matrix
                                * glam::Vec3::from(mesh.normals[t[k] as usize]).as_dvec3(),
                        )
                    });
                    let face = crate::model::mesh::face_normal(p[0], p[1], p[2]);
                    let colors = mesh.has_colors().then(|| {
                        [0, 1, 2].map(|k| glam::Vec3::from(mesh.colors[t[k] as usize]).as_dvec3())
                    });
                    let group = mesh.groups.iter().find(|g| {
                        (g.first_triangle as usize..(g.first_triangle + g.triangle_count) as usize)
                            .contains(&number)
                    });
                    let maps = group.and_then(|g| g.maps.clone()).or_else(|| object.maps.clone());
                    let handedness = if object.transform.mirrors() { -1.0 } else { 1.0 };
                    let maps = maps.filter(|_| mesh.has_uvs()).map(|maps| {
                        let uv =
                            [0, 1, 2].map(|k| glam::Vec2::from(mesh.uvs[t[k] as usize]).as_dvec2());
                        let tangent = |k: usize| {
                            let t = mesh.tangents.get(t[k] as usize).copied().unwrap_or_default();
                            let t = glam::Vec4::from(t).as_dvec4();
                            (m.transform_vector3(t.truncate())).extend(t.w * handedness)
                        };
                        (uv, maps, [0, 1, 2].map(tangent))
                    });
                    triangles.push(Triangle { p, n, face, object: index, material, colors, maps });
                }
            }
        }
    }
    let camera = Camera::new(settings);
    let grid = Grid { width: width * n, height: height * n };
    let threads = crate::threads::cpu_threads().min(16);
    // The samples are found and shaded a chunk of pixel rows at a time, so that their memory
    // is bounded (about `CHUNK_SAMPLES` hits) whatever the size and the samples per pixel: all
    // of a 1024 x 1024 image's 4 x 4 samples at once took 2.8 GB. Each sample is independent
    // of the others: the image is the same to the bit for any chunking.
    const CHUNK_SAMPLES: usize = 1 << 20;
    let chunk_rows = (CHUNK_SAMPLES / (grid.width * n)).clamp(1, height);
    let mut samples: Vec<Option<Hit>> = vec![None; chunk_rows * n * grid.width];
    let ambient = scene.ambient_sum();
    // What a sample that misses every surface adds: the background, or with premultiplied and
    // straight alpha over a transparent background, nothing (`Alpha`).
    let clear = settings.transparent_background && settings.alpha != Alpha::Blended;
    let miss = if clear { DVec3::ZERO } else { settings.background };
    let straight = settings.transparent_background && settings.alpha == Alpha::Straight;
    let mut pixels = vec![0.0f32; width * height * 4];
    let step = height.div_ceil(20).max(1);
    progress(0, height, "shading");
    for first in (0..height).step_by(chunk_rows) {
        let rows_here = chunk_rows.min(height - first);
        let chunk = &mut samples[..rows_here * n * grid.width];
        chunk.fill(None);
        let band = (rows_here * n).div_ceil(threads).max(1);
        std::thread::scope(|scope| {
            for (b, rows) in chunk.chunks_mut(band * grid.width).enumerate() {
                let (exact, triangles, camera, grid) = (&exact, &triangles, &camera, &grid);
                let cull = settings.shading.cull;
                scope.spawn(move || {
                    let first_row = first * n + b * band;
                    trace_exact(rows, first_row, grid, camera, exact, cull);
                    let filter = (settings.shading.texture_filter, settings.shading.mip_levels);
                    rasterise(rows, first_row, (grid, n), camera, triangles, (cull, filter));
                });
            }
        });
        // Shade every sample and average each pixel's samples.
        for y in first..first + rows_here {
            if y % step == 0 && y > 0 {
                progress(y, height, "shading");
            }
            for x in 0..width {
                let mut sum = DVec3::ZERO;
                let mut covered = 0usize;
                for sy in 0..n {
                    for sx in 0..n {
                        let (gx, gy) = (x * n + sx, y * n + sy);
                        let sample = chunk[(gy - first * n) * grid.width + gx];
                        covered += usize::from(sample.is_some());
                        sum += match sample {
                            None => miss,
                            Some(hit) => {
                                let (nx, ny) = grid.ndc(gx, gy);
                                let d = camera.ray(nx, ny);
                                let p = camera.eye + hit.t * d;
                                let flip = if settings.shading.two_sided && !hit.front {
                                    -1.0
                                } else {
                                    1.0
                                };
                                let material =
                                    hit.material.unwrap_or(&scene.objects[hit.object].material);
                                let tinted = hit.tint.map(|c| crate::model::Material {
                                    ambient: material.ambient * c,
                                    diffuse: material.diffuse * c,
                                    ..*material
                                });
                                let material = tinted.as_ref().unwrap_or(material);
                                let mapped =
                                    hit.texels.map(|[a, d, s, ns]| crate::model::Material {
                                        ambient: material.ambient * a,
                                        diffuse: material.diffuse * d,
                                        specular: material.specular * s,
                                        shininess: material.shininess * ns.x,
                                        blinn_shininess: Some(material.blinn_exponent() * ns.x),
                                        ..*material
                                    });
                                let material = mapped.as_ref().unwrap_or(material);
                                let n = flip * hit.normal;
                                lighting::shade_visible(
                                    p,
                                    n,
                                    -d,
                                    material,
                                    &scene.lights,
                                    ambient,
                                    settings.shading.specular,
                                    |_, light| {
                                        let filter = settings.shading.texture_filter;
                                        if occluded(p, light, &exact, (&triangles, filter)) {
                                            0.0
                                        } else {
                                            1.0
                                        }
                                    },
                                )
                            }
                        };
                    }
                }
                // Straight alpha: the covered samples' mean colour; otherwise every sample's.
                let c = match (straight, covered) {
                    (true, 0) => DVec3::ZERO,
                    (true, _) => sum / covered as f64,
                    (false, _) => sum / (n * n) as f64,
                };
                let i = 4 * (y * width + x);
                // Alpha: 1, or with a transparent background the covered share of the samples.
                let alpha = if settings.transparent_background {
                    covered as f64 / (n * n) as f64
                } else {
                    1.0
                };
                pixels[i..i + 4].copy_from_slice(&[
                    c.x as f32,
                    c.y as f32,
                    c.z as f32,
                    alpha as f32,
                ]);
            }
        }
    }
    Ok(RenderedImage {
        width: settings.width,
        height: settings.height,
        pixels: Pixels::Float32(pixels),
        depth: None,
    })
}

/// Exact hard shadows: whether anything lies between p and the light (towards a directional
/// light, anything along -direction). Crossings nearer than a relative 1e-7 of p's scale are
/// p's own surface. A triangle's cut-out (`map_d`) lets the ray through where it removes the
/// surface, read at level 0 with the nearest texel or bilinearly (the shadow pass's
/// `textureLod(map, st, 0)` through the filter's sampler).
fn occluded(
    p: DVec3,
    light: &Light,
    exact: &[Exact],
    (triangles, filter): (&[Triangle], crate::model::TextureFilter),
) -> bool {
    let (d, t_max) = match light.kind {
        LightKind::Directional => (-light.direction, f64::INFINITY),
        LightKind::Spot | LightKind::Point => {
            let to_light = light.position - p;
            (unit_or_zero(to_light), to_light.length())
        }
        LightKind::Ambient => return false,
    };
    let t_min = 1e-7 * (1.0 + p.length());
    let blocks = |t: f64| t > t_min && t < t_max;
    exact.iter().any(|surface| {
        let o = surface.inverse.transform_point3(p);
        let od = surface.inverse.transform_vector3(d);
        crossings(&surface.shape, o, od).iter().any(|c| blocks(c.t))
    }) || triangles.iter().any(|tri| {
        plane_hit(tri, p, d).is_some_and(|(t, b)| {
            b.iter().all(|&x| x >= 0.0) && blocks(t) && !cut_away(tri, b, filter)
        })
    })
}

/// Whether triangle `tri`'s cut-out removes it at barycentrics `b`, read at level 0.
fn cut_away(tri: &Triangle, b: [f64; 3], filter: crate::model::TextureFilter) -> bool {
    use crate::model::TextureFilter;
    let Some((uv, maps, _)) = &tri.maps else { return false };
    let Some(map) = &maps.dissolve else { return false };
    let level_0 = match filter {
        TextureFilter::Nearest => TextureFilter::Nearest,
        _ => TextureFilter::Bilinear,
    };
    let at = uv[0] * b[0] + uv[1] * b[1] + uv[2] * b[2];
    map.texture.sample(at, level_0, map.wrap, [glam::DVec2::ZERO; 2]).x < 0.5
}

fn keep<'a>(slot: &mut Option<Hit<'a>>, hit: Hit<'a>) {
    if slot.is_none_or(|old| hit.t < old.t) {
        *slot = Some(hit);
    }
}

fn trace_exact(
    rows: &mut [Option<Hit>],
    first_row: usize,
    grid: &Grid,
    camera: &Camera,
    exact: &[Exact],
    cull: CullMode,
) {
    if exact.is_empty() {
        return;
    }
    for (i, slot) in rows.iter_mut().enumerate() {
        let (x, y) = (i % grid.width, first_row + i / grid.width);
        let (nx, ny) = grid.ndc(x, y);
        let d = camera.ray(nx, ny);
        for surface in exact {
            let o = surface.inverse.transform_point3(camera.eye);
            let od = surface.inverse.transform_vector3(d);
            for crossing in crossings(&surface.shape, o, od) {
                let normal = unit_or_zero(surface.normal_matrix * crossing.normal);
                let front = normal.dot(d) < 0.0;
                let depth = crossing.t * d.dot(camera.forward);
                if (cull == CullMode::Back && !front) || depth < camera.near || depth > camera.far {
                    continue;
                }
                keep(
                    slot,
                    Hit {
                        t: crossing.t,
                        object: surface.object,
                        material: None,
                        normal,
                        front,
                        tint: None,
                        texels: None,
                    },
                );
                break;
            }
        }
    }
}

/// The part of a triangle in front of the near plane, as a polygon (Sutherland-Hodgman on
/// one plane), so that triangles reaching behind the eye still rasterise correctly.
fn clip_near(p: &[DVec3; 3], camera: &Camera) -> Vec<DVec3> {
    let mut out = Vec::with_capacity(4);
    for k in 0..3 {
        let (a, b) = (p[k], p[(k + 1) % 3]);
        let (da, db) = (camera.depth(a) - camera.near, camera.depth(b) - camera.near);
        if da >= 0.0 {
            out.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            out.push(a + (b - a) * (da / (da - db)));
        }
    }
    out
}

fn rasterise<'a>(
    rows: &mut [Option<Hit<'a>>],
    first_row: usize,
    (grid, per_pixel): (&Grid, usize),
    camera: &Camera,
    triangles: &'a [Triangle],
    (cull, filter): (CullMode, (crate::model::TextureFilter, Option<u32>)),
) {
    let band_rows = rows.len() / grid.width;
    let (gw, gh) = (grid.width as f64, grid.height as f64);
    // Continuous sample coordinates: sample (x, y) has its centre at (x + 0.5, y + 0.5).
    let to_grid = |p: DVec3| {
        let q = p - camera.eye;
        let z = q.dot(camera.forward);
        let nx = q.dot(camera.right) / (z * camera.tan_x);
        let ny = q.dot(camera.up) / (z * camera.tan_y);
        glam::DVec2::new((nx + 1.0) / 2.0 * gw, (1.0 - ny) / 2.0 * gh)
    };
    for tri in triangles {
        let front_facing = tri.face.dot(tri.p[0] - camera.eye) < 0.0;
        if cull == CullMode::Back && !front_facing {
            continue;
        }
        let polygon = clip_near(&tri.p, camera);
        if polygon.len() < 3 {
            continue;
        }
        let projected: Vec<glam::DVec2> = polygon.iter().map(|&p| to_grid(p)).collect();
        let (mut lo, mut hi) = (projected[0], projected[0]);
        for p in &projected {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let x0 = (lo.x - 0.5).ceil().max(0.0) as usize;
        let x1 = ((hi.x - 0.5).floor().min(gw - 1.0)).max(-1.0);
        let y0 = ((lo.y - 0.5).ceil().max(first_row as f64)) as usize;
        let y1 = (hi.y - 0.5).floor().min((first_row + band_rows) as f64 - 1.0);
        if x1 < 0.0 || y1 < y0 as f64 {
            continue;
        }
        let (x1, y1) = (x1 as usize, y1 as usize);
        // Fan of the clipped polygon; each sample inside one of its triangles is tested
        // against the exact original plane.
        for y in y0..=y1 {
            for x in x0..=x1 {
                let s = glam::DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                let inside = (1..projected.len() - 1)
                    .any(|k| in_triangle(s, projected[0], projected[k], projected[k + 1]));
                if !inside {
                    continue;
                }
                let (nx, ny) = grid.ndc(x, y);
                let d = camera.ray(nx, ny);
                let Some((t, bary)) = plane_hit(tri, camera.eye, d) else { continue };
                let depth = t * d.dot(camera.forward);
                if t <= 0.0 || depth < camera.near || depth > camera.far {
                    continue;
                }
                let mut n =
                    unit_or_zero(tri.n[0] * bary[0] + tri.n[1] * bary[1] + tri.n[2] * bary[2]);
                let tint = tri.colors.map(|c| c[0] * bary[0] + c[1] * bary[1] + c[2] * bary[2]);
                // The maps at the perspective-correct coordinate; the footprint (trilinear's
                // level of detail) from the rays one pixel across and down meeting the
                // triangle's plane: the derivatives the GPU takes across a pixel quad.
                let texels = tri.maps.as_ref().map(|(uv, maps, _)| {
                    let at = |b: [f64; 3]| uv[0] * b[0] + uv[1] * b[1] + uv[2] * b[2];
                    let here = at(bary);
                    let step = |dx: usize, dy: usize| {
                        let (nx, ny) = grid.ndc(x + dx, y + dy);
                        plane_hit(tri, camera.eye, camera.ray(nx, ny))
                            .map_or(glam::DVec2::ZERO, |(_, b)| at(b) - here)
                    };
                    let footprint = [step(per_pixel, 0), step(0, per_pixel)];
                    maps.sample(here, filter, footprint)
                });
                // A cut-out (`map_d` below a half) lets the ray go on to what is behind.
                if texels.is_some_and(|t| t[4].x < 0.5) {
                    continue;
                }
                // The normal map, in the tangent frame interpolated as the normal is.
                if let (Some((_, maps, tangents)), Some(texels)) = (&tri.maps, &texels) {
                    let t = tangents[0] * bary[0] + tangents[1] * bary[1] + tangents[2] * bary[2];
                    n = maps.shading_normal(texels[5], n, t);
                }
                let slot = &mut rows[(y - first_row) * grid.width + x];
                keep(
                    slot,
                    Hit {
                        t,
                        object: tri.object,
                        material: tri.material.as_ref(),
                        normal: n,
                        front: front_facing,
                        tint,
                        texels: texels.map(|t| [t[0], t[1], t[2], t[3]]),
                    },
                );
            }
        }
    }
}

fn in_triangle(p: glam::DVec2, a: glam::DVec2, b: glam::DVec2, c: glam::DVec2) -> bool {
    let e = |u: glam::DVec2, v: glam::DVec2| (v - u).perp_dot(p - u);
    let (w0, w1, w2) = (e(a, b), e(b, c), e(c, a));
    (w0 >= 0.0 && w1 >= 0.0 && w2 >= 0.0) || (w0 <= 0.0 && w1 <= 0.0 && w2 <= 0.0)
}

/// Ray-plane intersection: t along the unit ray and the perspective-correct barycentrics.
fn plane_hit(tri: &Triangle, eye: DVec3, d: DVec3) -> Option<(f64, [f64; 3])> {
    let e1 = tri.p[1] - tri.p[0];
    let e2 = tri.p[2] - tri.p[0];
    let pv = d.cross(e2);
    let det = e1.dot(pv);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let tv = eye - tri.p[0];
    let u = tv.dot(pv) / det;
    let qv = tv.cross(e1);
    let v = d.dot(qv) / det;
    Some((e2.dot(qv) / det, [1.0 - u - v, u, v]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::scene::{Light, Material, Object};
    use crate::model::ColorFormat;

    fn head_on() -> (Scene, RenderSettings) {
        let material = Material {
            ambient: DVec3::new(0.2, 0.1, 0.0),
            diffuse: DVec3::new(0.5, 0.25, 0.125),
            specular: DVec3::splat(0.25),
            shininess: 10.0,
            blinn_shininess: Some(40.0),
            emission: DVec3::ZERO,
        };
        let sphere = Object::shape(Shape::Sphere { radius: 1.0, segments: 8, rings: 4 }, material);
        let lights = vec![
            Light::ambient(DVec3::splat(0.5)),
            Light::directional(-DVec3::Z, DVec3::ONE, DVec3::ONE),
        ];
        let mut scene = Scene::new(lights, vec![sphere]);
        scene.camera.eye = DVec3::new(0.0, 0.0, 5.0);
        scene.camera.target = DVec3::ZERO;
        scene.camera.fov_y = 30.0;
        let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
        settings.width = 33;
        settings.height = 33;
        (scene, settings)
    }

    fn pixel(image: &RenderedImage, x: u32, y: u32) -> DVec3 {
        let p = image.pixel(x, y);
        DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)
    }

    #[test]
    fn sphere_lit_head_on_matches_hand_computed_values() {
        let (scene, settings) = head_on();
        let image = render(&scene, &settings, &ReferenceOptions::default()).unwrap();
        // Centre: n = v = l = +z, so n.l = 1 and v.r = 1: I = k_a I_a + k_d + k_s.
        let centre = pixel(&image, 16, 16);
        let expected =
            DVec3::new(0.1, 0.05, 0.0) + DVec3::new(0.5, 0.25, 0.125) + DVec3::splat(0.25);
        assert!((centre - expected).abs().max_element() < 1e-6, "{centre}");
        // Pixel (20, 16): NDC x = 2 * 20.5 / 33 - 1 = 8/33, ray (x tan 15deg, 0, -1) from z = 5.
        let x = 8.0 / 33.0 * (15f64).to_radians().tan();
        let d = DVec3::new(x, 0.0, -1.0).normalize();
        let o = DVec3::new(0.0, 0.0, 5.0);
        let b = o.dot(d);
        let t = -b - (b * b - (o.dot(o) - 1.0)).sqrt();
        let n = o + t * d; // on the unit sphere, the point is its normal
        let r = 2.0 * n.z * n - DVec3::Z;
        let expected = DVec3::new(0.1, 0.05, 0.0)
            + DVec3::new(0.5, 0.25, 0.125) * n.z
            + DVec3::splat(0.25) * (-d).dot(r).powi(10);
        let got = pixel(&image, 20, 16);
        assert!((got - expected).abs().max_element() < 1e-6, "{got} vs {expected}");
        // Outside the sphere: the background.
        assert_eq!(pixel(&image, 0, 0), DVec3::ZERO);
    }

    #[test]
    fn tessellated_truth_approaches_the_exact_one() {
        let (mut scene, settings) = head_on();
        let exact = render(&scene, &settings, &ReferenceOptions::default()).unwrap();
        let mut previous = f64::INFINITY;
        for segments in [8, 32, 128] {
            scene.objects[0].geometry =
                Geometry::Shape(Shape::Sphere { radius: 1.0, segments, rings: segments / 2 });
            let mesh = render(
                &scene,
                &settings,
                &ReferenceOptions { exact_shapes: false, ..Default::default() },
            )
            .unwrap();
            let error = crate::cpu::metrics::compare(&mesh, &exact, None).unwrap().rmse;
            assert!(error < previous, "{segments}: {error} after {previous}");
            previous = error;
        }
        assert!(previous < 0.01, "{previous}");
    }

    #[test]
    fn supersampling_blends_the_silhouette() {
        let (scene, settings) = head_on();
        let single = render(&scene, &settings, &ReferenceOptions::default()).unwrap();
        let aa = render(
            &scene,
            &settings,
            &ReferenceOptions { samples_per_axis: 4, ..Default::default() },
        )
        .unwrap();
        // Inside, the shading is smooth, so averaging 16 samples changes little (the centre
        // pixel holds the highlight, whose curvature across one pixel is about 0.4%); on the
        // silhouette a pixel is partly covered and lies between the background and the sphere.
        assert!((pixel(&aa, 16, 16) - pixel(&single, 16, 16)).abs().max_element() < 1e-2);
        let partial = (0..33 * 33)
            .filter(|i| {
                let (a, s) = (pixel(&aa, i % 33, i / 33), pixel(&single, i % 33, i / 33));
                a.x > 0.0 && (a.x - s.x).abs() > 0.02
            })
            .count();
        assert!(partial >= 8, "{partial}");
    }
}
