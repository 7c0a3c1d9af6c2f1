//! The figures of the gallery, one function each: the scenes, the renders, the numbers
//! measured on them and the claims those numbers support. The figures of the equation and
//! its lights are in `shading`, those of normals and geometry in `geometry`; the helpers they
//! share are here.

mod diagrams;
mod geometry;
mod lecture;
mod predict;
mod shading;
mod surfaces;
mod textures;

use diagrams::{shininess_curve, vectors};
use geometry::{normals, orientation, perspective, silhouette, t_junction};
use lecture::{ambient_distance, coloured_light, corrugated, lambert, viewer, weighting};
use shading::{components, lights, lost_highlight, mach_bands, shininess, variants};
use surfaces::{averaged_sphere, soften, winding};
use textures::{filters, normal_map};

use glam::DVec3;
use std::path::Path;
use std::sync::Arc;

use super::sheet::Sheet;
use super::{Claim, Figure, Number};
use vkshade::cpu::metrics::luminance;
use vkshade::cpu::reference::ReferenceOptions;
use vkshade::error::Result;
use vkshade::gpu::renderer::Renderer;
use vkshade::model::mesh::Mesh;
use vkshade::model::scene::Scene;
use vkshade::model::texture::{MaterialMaps, Texture};
use vkshade::model::{ColorFormat, RenderSettings, RenderedImage};

pub struct Ctx<'a> {
    pub renderer: &'a mut Renderer,
    pub tile: u32,
    pub dir: &'a Path,
    pub sabotage: super::Sabotage,
    /// The pixels clipped in the sheets written since the figure began (`Sheet::clipped`).
    pub clipped: usize,
}

type Make = fn(&mut Ctx) -> Result<Figure>;

pub fn all() -> Vec<(&'static str, Make)> {
    vec![
        ("components", components),
        ("lambert", lambert),
        ("variants", variants),
        ("averaged_sphere", averaged_sphere),
        ("mach_bands", mach_bands),
        ("lost_highlight", lost_highlight),
        ("vectors", vectors),
        ("shininess", shininess),
        ("shininess_curve", shininess_curve),
        ("lights", lights),
        ("soften", soften),
        ("winding", winding),
        ("normals", normals),
        ("perspective", perspective),
        ("orientation", orientation),
        ("t_junction", t_junction),
        ("silhouette", silhouette),
        ("viewer", viewer),
        ("coloured_light", coloured_light),
        ("ambient_distance", ambient_distance),
        ("weighting", weighting),
        ("corrugated", corrugated),
        ("filters", filters),
        ("normal_map", normal_map),
    ]
}

fn scene(text: &str) -> Result<Scene> {
    Scene::from_toml(text, Path::new("gallery.toml"))
}

/// The mesh of a figure's scene's first object.
fn first_mesh(scene: &Scene) -> Result<Mesh> {
    vkshade::model::mesh::scene_meshes(scene)?
        .into_iter()
        .next()
        .ok_or(vkshade::error::Error::internal("a gallery scene without an object"))
}

fn n(name: impl Into<String>, value: f64) -> Number {
    Number { name: name.into(), value }
}

fn claim(text: impl Into<String>, holds: bool) -> Claim {
    Claim { text: text.into(), holds }
}

fn rgb(image: &RenderedImage, x: u32, y: u32) -> DVec3 {
    let p = image.pixel(x, y);
    DVec3::new(p[0] as f64, p[1] as f64, p[2] as f64)
}

fn lum(image: &RenderedImage, x: u32, y: u32) -> f64 {
    luminance(rgb(image, x, y))
}

/// Root mean square difference over every pixel and channel.
fn rmse(a: &RenderedImage, b: &RenderedImage) -> f64 {
    let mut sum = 0.0;
    for y in 0..a.height {
        for x in 0..a.width {
            sum += (rgb(a, x, y) - rgb(b, x, y)).length_squared();
        }
    }
    (sum / (3.0 * a.width as f64 * a.height as f64)).sqrt()
}

/// Pixels that differ from `background`.
fn covered(image: &RenderedImage, background: DVec3) -> Vec<(u32, u32)> {
    let mut out = Vec::new();
    for y in 0..image.height {
        for x in 0..image.width {
            if (rgb(image, x, y) - background).abs().max_element() > 1e-4 {
                out.push((x, y));
            }
        }
    }
    out
}

fn mean_luminance(image: &RenderedImage, background: DVec3) -> f64 {
    let pixels = covered(image, background);
    pixels.iter().map(|&(x, y)| lum(image, x, y)).sum::<f64>() / pixels.len().max(1) as f64
}

fn peak(image: &RenderedImage) -> f64 {
    let mut best = 0.0f64;
    for y in 0..image.height {
        for x in 0..image.width {
            best = best.max(lum(image, x, y));
        }
    }
    best
}

fn fmt(v: f64) -> String {
    if v.abs() >= 0.01 || v == 0.0 {
        format!("{v:.3}")
    } else {
        format!("{v:.2e}")
    }
}

impl Ctx<'_> {
    fn settings(&self, scene: &Scene) -> RenderSettings {
        let mut s = RenderSettings::new(scene, ColorFormat::Float32);
        (s.width, s.height, s.samples) = (self.tile, self.tile, 1);
        s
    }

    fn render(
        &mut self,
        scene: &Scene,
        change: impl FnOnce(&mut RenderSettings),
    ) -> Result<RenderedImage> {
        // The objects' own normals (weighting, crease) are built under the sabotage too.
        let meshes = vkshade::model::mesh::scene_meshes(&self.sabotaged(scene))?;
        self.render_meshes(scene, &meshes, change)
    }

    fn render_meshes(
        &mut self,
        scene: &Scene,
        meshes: &[Mesh],
        change: impl FnOnce(&mut RenderSettings),
    ) -> Result<RenderedImage> {
        use super::Sabotage as S;
        use vkshade::model::scene::{Interpolation, ShadingModel, SpecularModel};
        let mut settings = self.settings(scene);
        change(&mut settings);
        let scene = self.sabotaged(scene);
        match self.sabotage {
            S::ScreenSpace => settings.shading.interpolation = Interpolation::Screen,
            S::GouraudForPhong if settings.shading.model == ShadingModel::Phong => {
                settings.shading.model = ShadingModel::Gouraud
            }
            S::PhongForBlinn => settings.shading.specular = SpecularModel::Phong,
            S::NoMsaa => settings.samples = 1,
            S::NearestTexels => {
                settings.shading.texture_filter = vkshade::model::TextureFilter::Nearest
            }
            S::CornerSampling => {
                let c = &mut settings.camera;
                let forward = c.target - c.eye;
                let right = forward.cross(c.up).normalize();
                let down = -right.cross(forward).normalize();
                let pixel = 2.0 * forward.length() * (c.fov_y.to_radians() / 2.0).tan()
                    / settings.height as f64;
                c.target += 0.5 * pixel * (right + down);
            }
            _ => {}
        }
        let reversed: Vec<Mesh>;
        let meshes = match self.sabotage {
            S::ReversedNormals => {
                reversed = meshes
                    .iter()
                    .map(|m| {
                        let mut m = m.clone();
                        m.normals.iter_mut().for_each(|n| *n = n.map(|c| -c));
                        m
                    })
                    .collect();
                &reversed[..]
            }
            _ => meshes,
        };
        let mut uploaded =
            self.renderer.upload_meshes(&scene, meshes, &[settings.shading.model])?;
        self.renderer.render(&mut uploaded, &settings)
    }

    /// `scene` as the sabotage changes it (lights, materials, the objects' normal options).
    fn sabotaged(&self, scene: &Scene) -> Scene {
        use super::Sabotage as S;
        let mut scene = scene.clone();
        match self.sabotage {
            S::SwappedSign => {
                for light in &mut scene.lights {
                    light.position = -light.position;
                    light.direction = -light.direction;
                }
            }
            S::NoSpecular => scene.lights.iter_mut().for_each(|l| l.specular = DVec3::ZERO),
            S::NoAttenuation => scene.lights.iter_mut().for_each(|l| l.attenuation = DVec3::X),
            S::AttenuatedAmbient => attenuate_ambient(&mut scene),
            S::NoSpotExponent => scene.lights.iter_mut().for_each(|l| l.exponent = 0.0),
            S::BetaEqualsAlpha => {
                for object in &mut scene.objects {
                    object.material.blinn_shininess = Some(object.material.shininess);
                }
            }
            S::UniformWeighting => {
                for object in &mut scene.objects {
                    object.normal_weighting = vkshade::model::scene::NormalWeighting::Uniform;
                }
            }
            S::NoCrease => scene.objects.iter_mut().for_each(|o| o.crease_angle = 180.0),
            S::FlippedGreen => {
                for object in &mut scene.objects {
                    object.maps = object.maps.as_ref().map(|maps| Arc::new(flip_green(maps)));
                }
            }
            S::ReversedWinding => {
                use vkshade::model::scene::FrontFace;
                for object in &mut scene.objects {
                    object.front_face = match object.front_face {
                        FrontFace::Ccw => FrontFace::Cw,
                        FrontFace::Cw => FrontFace::Ccw,
                    };
                }
            }
            _ => {}
        }
        scene
    }

    /// The weighting a figure's own vertex normals use: `asked`, or the plain sum under
    /// `Sabotage::UniformWeighting`.
    fn weighting(
        &self,
        asked: vkshade::model::scene::NormalWeighting,
    ) -> vkshade::model::scene::NormalWeighting {
        match self.sabotage {
            super::Sabotage::UniformWeighting => vkshade::model::scene::NormalWeighting::Uniform,
            _ => asked,
        }
    }

    /// The crease angle a figure's own vertex normals use: `asked`, or none (180 degrees)
    /// under `Sabotage::NoCrease`.
    fn crease(&self, asked: f64) -> f64 {
        match self.sabotage {
            super::Sabotage::NoCrease => 180.0,
            _ => asked,
        }
    }

    /// The exact truth (procedural shapes ray cast), `n` x `n` samples a pixel.
    fn truth(&self, scene: &Scene, n: u32) -> Result<RenderedImage> {
        let settings = self.settings(scene);
        vkshade::cpu::reference::render(
            scene,
            &settings,
            &ReferenceOptions { samples_per_axis: n, exact_shapes: true },
        )
    }

    fn write(&mut self, sheet: &Sheet, name: &str) -> Result<String> {
        let file = format!("{name}.png");
        self.clipped += sheet.clipped();
        sheet.write(&self.dir.join(&file))?;
        Ok(file)
    }

    /// The point of the plane y = 0 that pixel (x, y)'s centre shows.
    fn floor_point(&self, scene: &Scene, pixel: (u32, u32)) -> DVec3 {
        let near = self.pixel_at_depth(scene, pixel, 1.0);
        let far = self.ray_point(scene, pixel);
        let t = near.y / (near.y - far.y);
        near + t * (far - near)
    }

    /// A world point on the ray through pixel (x, y)'s centre from the eye (beyond the near
    /// plane).
    fn ray_point(&self, scene: &Scene, pixel: (u32, u32)) -> DVec3 {
        self.pixel_at_depth(scene, pixel, 0.5)
    }

    /// The world point of pixel (x, y)'s centre at depth `z` (reversed: 1 on the near plane).
    fn pixel_at_depth(&self, scene: &Scene, (x, y): (u32, u32), z: f64) -> DVec3 {
        let s = self.settings(scene);
        let inverse =
            vkshade::model::camera::view_projection(&s.camera, s.width, s.height).inverse();
        let ndc_x = 2.0 * (x as f64 + 0.5) / s.width as f64 - 1.0;
        let ndc_y = 2.0 * (y as f64 + 0.5) / s.height as f64 - 1.0;
        inverse.project_point3(DVec3::new(ndc_x, ndc_y, z))
    }

    /// The pixel that shows world point p.
    fn pixel_of(&self, scene: &Scene, p: DVec3) -> (u32, u32) {
        let s = self.settings(scene);
        let q =
            vkshade::model::camera::view_projection(&s.camera, s.width, s.height).project_point3(p);
        let x = ((q.x + 1.0) / 2.0 * s.width as f64).clamp(0.0, s.width as f64 - 1.0);
        let y = ((q.y + 1.0) / 2.0 * s.height as f64).clamp(0.0, s.height as f64 - 1.0);
        (x as u32, y as u32)
    }
}

/// `Sabotage::AttenuatedAmbient`: each object's k_a scaled, channel by channel, by what its
/// ambient light would be with every point and spot light's ambient part attenuated at the
/// object's origin, over what it is.
fn attenuate_ambient(scene: &mut Scene) {
    use vkshade::model::scene::LightKind;
    let lights = scene.lights.clone();
    for object in &mut scene.objects {
        let at = object.transform.translate;
        let (mut asked, mut attenuated) = (DVec3::ZERO, DVec3::ZERO);
        for light in &lights {
            let d = (light.position - at).length();
            let a = light.attenuation;
            let factor = match light.kind {
                LightKind::Point | LightKind::Spot => 1.0 / (a.x + a.y * d + a.z * d * d).max(1e-6),
                _ => 1.0,
            };
            asked += light.ambient;
            attenuated += light.ambient * factor;
        }
        let ratio = DVec3::select(asked.cmpgt(DVec3::ZERO), attenuated / asked, DVec3::ONE);
        object.material.ambient *= ratio;
    }
}

/// `Sabotage::FlippedGreen`: `maps` with its normal map's green channel (the tangent frame's
/// y, along v) read the other way, every level's texels g = 255 - g: the map of a tool that
/// writes v down the image (DirectX's convention) read as one that writes it up.
fn flip_green(maps: &MaterialMaps) -> MaterialMaps {
    let mut maps = maps.clone();
    if let Some(normal) = &mut maps.normal {
        let mut texture = Texture {
            name: normal.texture.name.clone(),
            srgb: normal.texture.srgb,
            levels: normal.texture.levels.clone(),
        };
        for level in &mut texture.levels {
            level.texels.iter_mut().for_each(|t| t[1] = 255 - t[1]);
        }
        normal.texture = Arc::new(texture);
    }
    maps
}

/// A green cross of five pixels at (x, y) of a float image (clipped at its edges).
fn mark(image: &mut RenderedImage, at: (u32, u32)) {
    mark_with(image, at, [0.1, 1.0, 0.2], 1);
}

/// A cross of `colour` with arms `arm` pixels long at (x, y) of a float image (clipped at
/// its edges).
fn mark_with(image: &mut RenderedImage, (x, y): (u32, u32), colour: [f32; 3], arm: u32) {
    let (w, h) = (image.width as i64, image.height as i64);
    let vkshade::model::Pixels::Float32(values) = &mut image.pixels else { return };
    let arm = arm as i64;
    let offsets = (-arm..=arm).flat_map(|d| [(d, 0), (0, d)]);
    for (dx, dy) in offsets {
        let (px, py) = (x as i64 + dx, y as i64 + dy);
        if (0..w).contains(&px) && (0..h).contains(&py) {
            let i = 4 * (py * w + px) as usize;
            if let Some(pixel) = values.get_mut(i..i + 3) {
                pixel.copy_from_slice(&colour);
            }
        }
    }
}

const BACKGROUND: DVec3 = DVec3::new(0.1, 0.1, 0.12);

fn sphere_scene(segments: u32, model: &str, material: &str, lights: &str) -> String {
    format!(
        "[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [0, 0, 3.2]\nfov_y = 40\n[shading]\nmodel = \"{model}\"\n{lights}\n[[object]]\nshape = \"sphere\"\nsegments = {segments}\nrings = {}\nmaterial = {{ {material} }}\n",
        (segments / 2).max(2)
    )
}

// Bright enough to show the shape, and no tile of a material below 0.7 diffuse and 0.5
// specular clips (ambient 0.15 k_a + 0.7 k_d + 0.6 k_s stays under 1).
const POINT: &str = "[[light]]\ntype = \"ambient\"\ncolor = [0.15, 0.15, 0.15]\n[[light]]\ntype = \"point\"\nposition = [2.0, 2.0, 3.0]\ndiffuse = [0.7, 0.7, 0.7]\nspecular = [0.6, 0.6, 0.6]\n";
