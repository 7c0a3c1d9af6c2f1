//! The independent f64 evaluation of the contract that the GPU images are compared with.
//!
//! Nothing here uses the GPU path or its matrices: each pixel centre is turned into a ray
//! from the contract's camera definition (eye, target, up, fov_y; NDC x = 2(i + 0.5)/W - 1,
//! y = 1 - 2(j + 0.5)/H), intersected in f64 with the same triangles the GPU draws (the
//! library's meshes, moved to world space here), and shaded by the contract's rule for each
//! variant with `vkshade::cpu::lighting::shade`, the f64 equation that its unit tests check
//! against hand-computed values. Ray barycentrics are the perspective-correct ones; for
//! `interpolation = "screen"` the barycentrics are taken in NDC instead.
//!
//! It stays independent of the library's own reference renderer (`src/cpu/reference/`) on
//! purpose: that one is what `vkshade reference` and the benchmark measure against, and a bug
//! shared by the renderer and its judge would pass unseen. Where the contract fixes a number
//! both use it, written here again rather than imported: the shadow ray starts `1e-7 * (1 +
//! |p|)` from the shaded point (as `cpu::reference::occluded` does), and the lighting
//! equation's own guards (the cone's epsilon, the attenuation floor) are the contract's, in
//! `cpu::lighting`.

use glam::{DMat3, DVec2, DVec3};
use vkshade::model::mesh::Mesh;
use vkshade::{CullMode, Interpolation, RenderSettings, RenderedImage, Scene, ShadingModel};

struct Triangle {
    p: [DVec3; 3],
    /// World-space unit vertex normals.
    n: [DVec3; 3],
    face: DVec3,
    object: usize,
    /// The corners' vertex colours (white where the mesh has none): they multiply k_a and k_d.
    c: [DVec3; 3],
}

/// What the reference found at one pixel.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    pub color: DVec3,
    pub triangle: usize,
    pub object: usize,
}

pub struct Reference<'a> {
    scene: &'a Scene,
    settings: RenderSettings,
    triangles: Vec<Triangle>,
    eye: DVec3,
    forward: DVec3,
    right: DVec3,
    up: DVec3,
    tan_y: f64,
    tan_x: f64,
    /// Each triangle's vertices in pixel coordinates and their bounding box (None where it
    /// reaches behind the near plane).
    projected: Vec<Option<(DVec2, DVec2, [DVec2; 3])>>,
}

fn to_world(m: &glam::DMat4, p: [f32; 3]) -> DVec3 {
    m.transform_point3(DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64))
}

impl<'a> Reference<'a> {
    pub fn new(scene: &'a Scene, meshes: &[Mesh], settings: &RenderSettings) -> Reference<'a> {
        let mut triangles = Vec::new();
        for (object, (o, mesh)) in scene.objects.iter().zip(meshes).enumerate() {
            let m = o.transform.matrix();
            let normal_matrix: DMat3 = DMat3::from_mat4(m).inverse().transpose();
            for t in mesh.indices.chunks_exact(3) {
                let p = [0, 1, 2].map(|k| to_world(&m, mesh.positions[t[k] as usize]));
                let n = [0, 1, 2].map(|k| {
                    let v = mesh.normals[t[k] as usize];
                    (normal_matrix * DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64))
                        .normalize_or_zero()
                });
                let face = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
                let c = [0, 1, 2].map(|k| {
                    mesh.colors
                        .get(t[k] as usize)
                        .map_or(DVec3::ONE, |v| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64))
                });
                triangles.push(Triangle { p, n, face, object, c });
            }
        }
        let c = settings.camera;
        let forward = (c.target - c.eye).normalize();
        let right = forward.cross(c.up).normalize();
        let up = right.cross(forward);
        let tan_y = (c.fov_y.to_radians() / 2.0).tan();
        let tan_x = tan_y * settings.width as f64 / settings.height as f64;
        let (w, h) = (settings.width as f64, settings.height as f64);
        let projected = triangles
            .iter()
            .map(|tri: &Triangle| {
                let v = tri.p.map(|p| {
                    let d = p - c.eye;
                    let z = d.dot(forward);
                    let x = d.dot(right) / (z * tan_x);
                    let y = d.dot(up) / (z * tan_y);
                    (z, DVec2::new((x + 1.0) / 2.0 * w, (1.0 - y) / 2.0 * h))
                });
                if v.iter().any(|(z, _)| *z < c.near) {
                    return None;
                }
                let p = v.map(|(_, p)| p);
                Some((p[0].min(p[1]).min(p[2]), p[0].max(p[1]).max(p[2]), p))
            })
            .collect();
        Reference {
            projected,
            scene,
            settings: *settings,
            triangles,
            eye: c.eye,
            forward,
            right,
            up,
            tan_y,
            tan_x,
        }
    }

    fn ray(&self, x: f64, y: f64) -> DVec3 {
        (self.forward + x * self.tan_x * self.right + y * self.tan_y * self.up).normalize()
    }

    /// Where the ray d meets the triangle's plane: (t, perspective-correct barycentrics),
    /// barycentrics outside [0, 1] when the point is outside the triangle.
    fn plane_hit(&self, tri: &Triangle, d: DVec3) -> Option<(f64, [f64; 3])> {
        Self::plane_hit_from(tri, self.eye, d)
    }

    /// As `plane_hit`, for the ray from `origin`.
    fn plane_hit_from(tri: &Triangle, origin: DVec3, d: DVec3) -> Option<(f64, [f64; 3])> {
        // Moller-Trumbore without the bounds test.
        let e1 = tri.p[1] - tri.p[0];
        let e2 = tri.p[2] - tri.p[0];
        let pv = d.cross(e2);
        let det = e1.dot(pv);
        if det.abs() < 1e-300 {
            return None;
        }
        let tv = origin - tri.p[0];
        let u = tv.dot(pv) / det;
        let qv = tv.cross(e1);
        let v = d.dot(qv) / det;
        let t = e2.dot(qv) / det;
        Some((t, [1.0 - u - v, u, v]))
    }

    /// The nearest visible triangle along the ray through NDC (x, y), and whether the eye
    /// sees its front.
    fn hit(&self, x: f64, y: f64) -> Option<(usize, bool)> {
        let d = self.ray(x, y);
        let (near, far) = (self.settings.camera.near, self.settings.camera.far);
        let mut best: Option<(f64, usize, bool)> = None;
        for (index, tri) in self.triangles.iter().enumerate() {
            let front = tri.face.dot(d) < 0.0;
            if !front && self.settings.shading.cull == CullMode::Back {
                continue;
            }
            let Some((t, [a, b, c])) = self.plane_hit(tri, d) else { continue };
            if a < 0.0 || b < 0.0 || c < 0.0 || t <= 0.0 {
                continue;
            }
            let depth = t * d.dot(self.forward);
            if depth < near || depth > far {
                continue;
            }
            if best.is_none_or(|best| t < best.0) {
                best = Some((t, index, front));
            }
        }
        best.map(|(_, index, front)| (index, front))
    }

    /// Triangle `index`'s colour at NDC (x, y), extrapolated if (x, y) is outside it.
    fn color_at(&self, index: usize, front: bool, x: f64, y: f64) -> DVec3 {
        self.color_at_visible(index, front, x, y, &|_, _| 1.0).0
    }

    /// `color_at` with each shadowed light's term scaled by `visibility(p, light)` at the
    /// points p where the variant evaluates the equation; also returns those points (the
    /// centroid, the three vertices, or the interpolated point).
    fn color_at_visible(
        &self,
        index: usize,
        front: bool,
        x: f64,
        y: f64,
        visibility: &dyn Fn(DVec3, &vkshade::model::scene::Light) -> f64,
    ) -> (DVec3, Vec<DVec3>) {
        let tri = &self.triangles[index];
        let shading = self.settings.shading;
        let flip = if shading.two_sided && !front { -1.0 } else { 1.0 };
        let beta = self.plane_hit(tri, self.ray(x, y)).map_or([1.0 / 3.0; 3], |(_, b)| b);
        let bary = match shading.interpolation {
            Interpolation::Perspective => beta,
            Interpolation::Screen => {
                // Screen-space barycentrics from the perspective ones and each vertex's depth
                // w: lambda_i = beta_i w_i / sum(beta_j w_j). For a triangle wholly in front
                // of the eye these are the 2D barycentrics of the projected vertices; unlike
                // those they stay defined when a vertex lies behind the eye.
                let w = tri.p.map(|p| (p - self.eye).dot(self.forward));
                let sum = beta[0] * w[0] + beta[1] * w[1] + beta[2] * w[2];
                [0, 1, 2].map(|k| beta[k] * w[k] / sum)
            }
        };
        let mix = |v: [DVec3; 3]| v[0] * bary[0] + v[1] * bary[1] + v[2] * bary[2];
        // The contract: the vertex colour multiplies k_a and k_d where the equation is
        // evaluated (the centroid's, a vertex's own, the interpolated one).
        let shade = |p: DVec3, n: DVec3, c: DVec3| self.shade(tri.object, p, n, c, visibility);
        match shading.model {
            ShadingModel::Flat => {
                let centroid = (tri.p[0] + tri.p[1] + tri.p[2]) / 3.0;
                let c = (tri.c[0] + tri.c[1] + tri.c[2]) / 3.0;
                (shade(centroid, flip * tri.face, c), vec![centroid])
            }
            ShadingModel::Gouraud => {
                (mix([0, 1, 2].map(|k| shade(tri.p[k], flip * tri.n[k], tri.c[k]))), tri.p.to_vec())
            }
            ShadingModel::Phong => {
                let p = mix(tri.p);
                (shade(p, flip * mix(tri.n).normalize_or_zero(), mix(tri.c)), vec![p])
            }
        }
    }

    fn shade(
        &self,
        object: usize,
        p: DVec3,
        n: DVec3,
        c: DVec3,
        visibility: &dyn Fn(DVec3, &vkshade::model::scene::Light) -> f64,
    ) -> DVec3 {
        let v = (self.eye - p).normalize();
        let object = &self.scene.objects[object].material;
        let material = vkshade::model::Material {
            ambient: object.ambient * c,
            diffuse: object.diffuse * c,
            ..*object
        };
        vkshade::cpu::lighting::shade_visible(
            p,
            n,
            v,
            &material,
            &self.scene.lights,
            self.scene.ambient_sum(),
            self.settings.shading.specular,
            |_, light| visibility(p, light),
        )
    }

    /// Whether a triangle lies between p and the light (exact hard shadows; towards a
    /// directional light, anything along -direction).
    pub fn occluded(&self, p: DVec3, light: &vkshade::model::scene::Light) -> bool {
        use vkshade::model::scene::LightKind;
        let (d, t_max) = match light.kind {
            LightKind::Directional => (-light.direction, f64::INFINITY),
            _ => ((light.position - p).normalize(), (light.position - p).length()),
        };
        let t_min = 1e-7 * (1.0 + p.length());
        self.triangles.iter().any(|tri| {
            Self::plane_hit_from(tri, p, d)
                .is_some_and(|(t, b)| b.iter().all(|&x| x >= 0.0) && t > t_min && t < t_max)
        })
    }

    /// The variant's colour at pixel (i, j)'s centre with each shadowed light's term scaled
    /// by `visibility(p, light)`: (colour, the points where the equation was evaluated,
    /// object), or None where nothing is hit.
    pub fn shaded_at(
        &self,
        i: u32,
        j: u32,
        visibility: &dyn Fn(DVec3, &vkshade::model::scene::Light) -> f64,
    ) -> Option<(DVec3, Vec<DVec3>, usize)> {
        let (x, y) = self.ndc_of(i as f64 + 0.5, j as f64 + 0.5);
        let (index, front) = self.hit(x, y)?;
        let (color, points) = self.color_at_visible(index, front, x, y, visibility);
        Some((color, points, self.triangles[index].object))
    }

    /// The colour at NDC (x, y), or None where no triangle is hit.
    pub fn sample(&self, x: f64, y: f64) -> Option<Sample> {
        let (index, front) = self.hit(x, y)?;
        Some(Sample {
            color: self.color_at(index, front, x, y),
            triangle: index,
            object: self.triangles[index].object,
        })
    }

    fn ndc_of(&self, i: f64, j: f64) -> (f64, f64) {
        let (w, h) = (self.settings.width as f64, self.settings.height as f64);
        (2.0 * i / w - 1.0, 1.0 - 2.0 * j / h)
    }

    /// The contract's MSAA pixel: coverage per sample (at `positions` inside the pixel, y
    /// down), each covering triangle shaded once at the pixel centre, the mean resolved.
    pub fn msaa_pixel(&self, i: u32, j: u32, positions: &[(f64, f64)]) -> DVec3 {
        let (cx, cy) = self.ndc_of(i as f64 + 0.5, j as f64 + 0.5);
        let sum: DVec3 = positions
            .iter()
            .map(|&(sx, sy)| {
                let (x, y) = self.ndc_of(i as f64 + sx, j as f64 + sy);
                match self.hit(x, y) {
                    Some((index, front)) => self.color_at(index, front, cx, cy),
                    None => self.settings.background,
                }
            })
            .sum();
        sum / positions.len() as f64
    }

    /// Whether pixel (i, j)'s centre is at least `radius` pixels from every triangle's
    /// projection (triangles reaching behind the near plane are not considered).
    pub fn clear_around_centre(&self, i: u32, j: u32, radius: f64) -> bool {
        let c = DVec2::new(i as f64 + 0.5, j as f64 + 0.5);
        let segment = |a: DVec2, b: DVec2| {
            let ab = b - a;
            let t = if ab.length_squared() > 0.0 {
                ((c - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0)
            } else {
                0.0
            };
            c.distance(a + t * ab)
        };
        self.projected.iter().flatten().all(|&(lo, hi, [a, b, q])| {
            if c.cmplt(lo - radius).any() || c.cmpgt(hi + radius).any() {
                return true;
            }
            let side = |o: DVec2, x: DVec2| (x - o).perp_dot(c - o);
            let (d0, d1, d2) = (side(a, b), side(b, q), side(q, a));
            let inside =
                (d0 >= 0.0 && d1 >= 0.0 && d2 >= 0.0) || (d0 <= 0.0 && d1 <= 0.0 && d2 <= 0.0);
            !inside && segment(a, b).min(segment(b, q)).min(segment(q, a)) >= radius
        })
    }

    /// Pixel (i, j): the sample at its centre, and the samples at four points near its
    /// corners, used to tell interior pixels from edge pixels.
    pub fn pixel(&self, i: u32, j: u32) -> (Option<Sample>, [Option<Sample>; 4]) {
        let at = |dx: f64, dy: f64| {
            let (x, y) = self.ndc_of(i as f64 + 0.5 + dx, j as f64 + 0.5 + dy);
            self.sample(x, y)
        };
        let corner = 0.499;
        (
            at(0.0, 0.0),
            [at(-corner, -corner), at(corner, -corner), at(-corner, corner), at(corner, corner)],
        )
    }
}

/// Vulkan's standard sample locations (the spec's table), for devices that report
/// standardSampleLocations.
pub fn standard_sample_positions(samples: u32) -> Vec<(f64, f64)> {
    match samples {
        1 => vec![(0.5, 0.5)],
        2 => vec![(0.75, 0.75), (0.25, 0.25)],
        4 => vec![(0.375, 0.125), (0.875, 0.375), (0.125, 0.625), (0.625, 0.875)],
        8 => vec![
            (0.5625, 0.3125),
            (0.4375, 0.6875),
            (0.8125, 0.5625),
            (0.3125, 0.1875),
            (0.1875, 0.8125),
            (0.0625, 0.4375),
            (0.6875, 0.9375),
            (0.9375, 0.0625),
        ],
        _ => panic!("no standard locations for {samples} samples"),
    }
}

/// Which pixels are compared: those whose centre and corners all hit the same triangle (any
/// shading with discontinuities between triangles: flat, creases), or the same object
/// (smooth Gouraud and Phong, continuous across shared edges).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Interior {
    SameTriangle,
    SameObject,
}

/// A change of the exact colour across one pixel larger than this marks a discontinuity.
pub const STEEP: f64 = 0.25;

#[derive(Clone, Copy, Debug)]
pub struct Tolerance {
    /// Largest mean absolute error over compared pixels and channels.
    pub mean: f64,
    /// Largest absolute error of any compared channel.
    pub max: f64,
}

#[derive(Debug)]
pub struct Comparison {
    pub compared: usize,
    pub mean: f64,
    pub max: f64,
    pub worst: (u32, u32),
    /// Pixels where every sample missed but the GPU drew something, or where every sample
    /// hit but the GPU left the background.
    pub coverage_errors: usize,
    /// The first pixel with a coverage error.
    pub coverage_error_at: Option<(u32, u32)>,
    /// The reference colour per pixel (None: background).
    pub expected: Vec<Option<DVec3>>,
}

pub fn compare(reference: &Reference, image: &RenderedImage, interior: Interior) -> Comparison {
    let (w, h) = (image.width, image.height);
    let background = reference.settings.background;
    let mut sum = 0.0;
    let mut result = Comparison {
        compared: 0,
        mean: 0.0,
        max: 0.0,
        worst: (0, 0),
        coverage_errors: 0,
        coverage_error_at: None,
        expected: Vec::new(),
    };
    for j in 0..h {
        for i in 0..w {
            let (centre, corners) = reference.pixel(i, j);
            let px = image.pixel(i, j);
            let got = DVec3::new(px[0] as f64, px[1] as f64, px[2] as f64);
            result.expected.push(centre.map(|s| s.color));
            assert_eq!(px[3], 1.0, "alpha must be 1 at ({i}, {j})");
            assert!(got.is_finite(), "non-finite pixel at ({i}, {j}): {got}");
            // A pixel counts as missed only if no triangle comes within the coarsest
            // sub-pixel grid Vulkan allows (4 bits, 1/16 pixel) of its centre: a sliver
            // thinner than a pixel can pass between the corners and graze the centre, and
            // the rasteriser's snapped vertices then decide the centre either way.
            let all_miss = centre.is_none()
                && corners.iter().all(Option::is_none)
                && reference.clear_around_centre(i, j, 1.0 / 16.0);
            if all_miss {
                if (got - background).abs().max_element() > 1e-6 {
                    result.coverage_errors += 1;
                    result.coverage_error_at.get_or_insert((i, j));
                }
                continue;
            }
            let Some(centre) = centre else { continue };
            let same = corners.iter().all(|c| {
                c.is_some_and(|c| match interior {
                    Interior::SameTriangle => c.triangle == centre.triangle,
                    Interior::SameObject => c.object == centre.object,
                })
            });
            // Where the exact colour jumps inside the pixel (the edge of a spot cone under
            // per-pixel shading), a sub-pixel difference in position decides the pixel
            // entirely; those pixels are not compared.
            let jump = corners
                .iter()
                .flatten()
                .map(|c| (c.color - centre.color).abs().max_element())
                .fold(0.0, f64::max);
            if !same || jump > STEEP {
                continue;
            }
            if (got - background).abs().max_element() < 1e-7
                && (centre.color - background).abs().max_element() > 1e-3
            {
                result.coverage_errors += 1;
                result.coverage_error_at.get_or_insert((i, j));
            }
            // Absolute below 1, relative above: colours far beyond 1 are compared in their
            // own scale.
            let error = (got - centre.color).abs() / centre.color.abs().max(DVec3::ONE);
            sum += error.x + error.y + error.z;
            result.compared += 1;
            if error.max_element() > result.max {
                result.max = error.max_element();
                result.worst = (i, j);
            }
        }
    }
    result.mean = if result.compared > 0 { sum / (3 * result.compared) as f64 } else { 0.0 };
    result
}

/// Compares and asserts; on failure writes actual, expected and a difference image (x10) to
/// tests/output/NAME/.
pub fn assert_matches(
    name: &str,
    reference: &Reference,
    image: &RenderedImage,
    interior: Interior,
    tolerance: Tolerance,
    min_compared: usize,
) -> Comparison {
    let c = compare(reference, image, interior);
    let ok = c.compared >= min_compared
        && c.mean <= tolerance.mean
        && c.max <= tolerance.max
        && c.coverage_errors == 0;
    if !ok {
        write_failure(name, image, &c.expected);
        panic!(
            "{name}: compared {} pixels (need {min_compared}), mean error {:.3e} (allowed {:.1e}), worst {:.3e} at {:?} (allowed {:.1e}), {} coverage errors (first at {:?}); images in tests/output/{name}/",
            c.compared, c.mean, tolerance.mean, c.max, c.worst, tolerance.max, c.coverage_errors, c.coverage_error_at
        );
    }
    c
}

fn write_failure(name: &str, image: &RenderedImage, expected: &[Option<DVec3>]) {
    let dir = super::output_dir(name);
    let (w, h) = (image.width, image.height);
    let to8 = |v: f64| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    let mut actual = image::RgbaImage::new(w, h);
    let mut wanted = image::RgbaImage::new(w, h);
    let mut diff = image::RgbaImage::new(w, h);
    for j in 0..h {
        for i in 0..w {
            let p = image.pixel(i, j);
            let a = DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64);
            let e = expected[(j * w + i) as usize].unwrap_or(DVec3::ZERO);
            actual.put_pixel(i, j, image::Rgba([to8(a.x), to8(a.y), to8(a.z), 255]));
            wanted.put_pixel(i, j, image::Rgba([to8(e.x), to8(e.y), to8(e.z), 255]));
            let d = ((a - e).abs() * 10.0).min(DVec3::ONE);
            diff.put_pixel(i, j, image::Rgba([to8(d.x), to8(d.y), to8(d.z), 255]));
        }
    }
    let _ = actual.save(dir.join("actual.png"));
    let _ = wanted.save(dir.join("expected.png"));
    let _ = diff.save(dir.join("difference.png"));
}
