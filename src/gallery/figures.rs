//! The figures of the gallery, one function each: the scenes, the renders, the numbers
//! measured on them and the claims those numbers support.

use glam::DVec3;
use plotters::style::RGBColor;
use std::path::Path;

use super::sheet::{plot_profiles, Sheet, Tile};
use super::{Claim, Figure, Number};
use crate::error::{Error, Result};
use crate::mesh::{mesh_with_normals, Mesh, Topology};
use crate::metrics::luminance;
use crate::reference::ReferenceOptions;
use crate::renderer::{ColorFormat, RenderSettings, RenderedImage, Renderer};
use crate::scene::{Interpolation, NormalMode, Scene, ShadingModel, SpecularModel};

pub struct Ctx<'a> {
    pub renderer: &'a mut Renderer,
    pub tile: u32,
    pub dir: &'a Path,
}

type Make = fn(&mut Ctx) -> Result<Figure>;

pub fn all() -> Vec<(&'static str, Make)> {
    vec![
        ("components", components),
        ("variants", variants),
        ("mach_bands", mach_bands),
        ("lost_highlight", lost_highlight),
        ("shininess", shininess),
        ("lights", lights),
        ("normals", normals),
        ("perspective", perspective),
        ("orientation", orientation),
        ("t_junction", t_junction),
        ("silhouette", silhouette),
    ]
}

fn scene(text: &str) -> Result<Scene> {
    Scene::from_toml(text, Path::new("gallery.toml"))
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
        let meshes = crate::mesh::scene_meshes(scene)?;
        self.render_meshes(scene, &meshes, change)
    }

    fn render_meshes(
        &mut self,
        scene: &Scene,
        meshes: &[Mesh],
        change: impl FnOnce(&mut RenderSettings),
    ) -> Result<RenderedImage> {
        let mut settings = self.settings(scene);
        change(&mut settings);
        let mut uploaded =
            self.renderer.upload_meshes_for(scene, meshes, &[settings.shading.model])?;
        self.renderer.render(&mut uploaded, &settings)
    }

    /// The exact truth (procedural shapes ray cast), `n` x `n` samples a pixel.
    fn truth(&self, scene: &Scene, n: u32) -> Result<RenderedImage> {
        let settings = self.settings(scene);
        crate::reference::render(
            scene,
            &settings,
            &ReferenceOptions { samples_per_axis: n, exact_shapes: true },
        )
    }

    fn write(&self, sheet: &Sheet, name: &str) -> Result<String> {
        let file = format!("{name}.png");
        sheet.write(&self.dir.join(&file))?;
        Ok(file)
    }

    /// The pixel that shows world point p.
    fn pixel_of(&self, scene: &Scene, p: DVec3) -> (u32, u32) {
        let s = self.settings(scene);
        let q = crate::camera::view_projection(&s.camera, s.width, s.height).project_point3(p);
        let x = ((q.x + 1.0) / 2.0 * s.width as f64).clamp(0.0, s.width as f64 - 1.0);
        let y = ((q.y + 1.0) / 2.0 * s.height as f64).clamp(0.0, s.height as f64 - 1.0);
        (x as u32, y as u32)
    }
}

const BACKGROUND: DVec3 = DVec3::new(0.1, 0.1, 0.12);

fn sphere_scene(segments: u32, model: &str, material: &str, lights: &str) -> String {
    format!(
        "[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [0, 0, 3.2]\nfov_y = 40\n[shading]\nmodel = \"{model}\"\n{lights}\n[[object]]\nshape = \"sphere\"\nsegments = {segments}\nrings = {}\nmaterial = {{ {material} }}\n",
        (segments / 2).max(2)
    )
}

const POINT: &str = "[[light]]\ntype = \"ambient\"\ncolor = [0.15, 0.15, 0.15]\n[[light]]\ntype = \"point\"\nposition = [2.0, 2.0, 3.0]\ndiffuse = [0.8, 0.8, 0.8]\nspecular = [1, 1, 1]\n";

fn components(ctx: &mut Ctx) -> Result<Figure> {
    let colour = "[0.8, 0.3, 0.2]";
    let cases = [
        ("colour only", format!("ambient = [0, 0, 0], diffuse = [0, 0, 0], specular = [0, 0, 0], emission = {colour}"), ""),
        ("ambient", format!("ambient = {colour}, diffuse = [0, 0, 0], specular = [0, 0, 0]"), "ambient"),
        ("+ diffuse", format!("ambient = {colour}, diffuse = {colour}, specular = [0, 0, 0]"), "diffuse"),
        ("+ specular", format!("ambient = {colour}, diffuse = {colour}, specular = [0.6, 0.6, 0.6], shininess = 40"), "specular"),
    ];
    let mut tiles = Vec::new();
    let mut numbers = Vec::new();
    let lights = "[[light]]\ntype = \"ambient\"\ncolor = [0.35, 0.35, 0.35]\n[[light]]\ntype = \"point\"\nposition = [2.0, 2.0, 3.0]\ndiffuse = [0.7, 0.7, 0.7]\nspecular = [1, 1, 1]\n";
    for (label, material, key) in &cases {
        let lights = if label == &"colour only" { "" } else { lights };
        let s = scene(&sphere_scene(64, "phong", material, lights))?;
        let image = ctx.render(&s, |_| {})?;
        let mean = mean_luminance(&image, BACKGROUND);
        if !key.is_empty() {
            numbers.push(n(format!("mean luminance {key}"), mean));
        }
        numbers.push(n(
            format!("peak luminance {}", if key.is_empty() { "colour" } else { key }),
            peak(&image),
        ));
        tiles.push(Tile::new(image, *label, format!("mean {}", fmt(mean))));
    }
    let mut sheet = Sheet::new("The sphere: adding up the components (Phong shading)");
    sheet.row(tiles);
    let file = ctx.write(&sheet, "components")?;
    let get = |k: &str| numbers.iter().find(|x| x.name == k).map_or(f64::NAN, |x| x.value);
    let holds = get("mean luminance ambient") < get("mean luminance diffuse")
        && get("peak luminance diffuse") < get("peak luminance specular");
    Ok(Figure {
        name: "components",
        title: "Ball or plate? Adding up the components",
        text: "Colour alone gives a flat disc: nothing tells a ball from a plate. Ambient light is the same everywhere, so the disc stays flat; the diffuse term k_d I_d (n.l) shades it by the angle to the light and the ball appears; the specular term k_s I_s (v.r)^alpha adds the highlight.",
        files: vec![file],
        claims: vec![claim("each component adds light: the mean rises with diffuse, the peak with specular", holds)],
        numbers,
    })
}

fn variants(ctx: &mut Ctx) -> Result<Figure> {
    let material = "diffuse = [0.7, 0.3, 0.2], specular = [0.6, 0.6, 0.6], shininess = 30";
    let base = scene(&sphere_scene(64, "phong", material, POINT))?;
    let truth = ctx.truth(&base, 1)?;
    let segments = [6u32, 12, 24];
    let mut sheet = Sheet::new(
        "Flat, Gouraud and Phong shading at 6, 12 and 24 segments; RMSE against the exact sphere",
    );
    let mut numbers = Vec::new();
    for model in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
        let mut row = Vec::new();
        for &seg in &segments {
            let s = crate::bench::tessellate(&base, seg);
            let image = ctx.render(&s, |st| st.shading.model = model)?;
            let e = rmse(&image, &truth);
            numbers.push(n(format!("rmse {model:?} {seg}").to_lowercase(), e));
            row.push(Tile::new(
                image,
                format!("{model:?}, {seg} segments"),
                format!("RMSE {}", fmt(e)),
            ));
        }
        sheet.row(row);
    }
    sheet.row(vec![Tile::new(truth, "exact (ray cast)", "the truth")]);
    let file = ctx.write(&sheet, "variants")?;
    let get = |m: &str, s: u32| {
        numbers.iter().find(|x| x.name == format!("rmse {m} {s}")).map_or(f64::NAN, |x| x.value)
    };
    let flat_worst = segments.iter().all(|&s| get("flat", s) > get("phong", s));
    Ok(Figure {
        name: "variants",
        title: "Flat, Gouraud and Phong shading against the exact sphere",
        text: "Each variant at three tessellations, with its RMSE against the exact, ray-cast sphere. Flat shading shows every facet; Gouraud smooths the facets but bends the highlight with the mesh; Phong, evaluating the equation per pixel with interpolated normals, approaches the exact image as the tessellation grows (what remains is the polygonal outline).",
        files: vec![file],
        claims: vec![
            claim("Phong's error falls as the tessellation grows (6 to 24 segments)", get("phong", 24) < get("phong", 6)),
            claim("flat is further from the truth than Phong at every tessellation", flat_worst),
        ],
        numbers,
    })
}

fn mach_bands(ctx: &mut Ctx) -> Result<Figure> {
    let material = "ambient = [0.9, 0.9, 0.9], diffuse = [0.9, 0.9, 0.9], specular = [0, 0, 0]";
    let lights = "[[light]]\ntype = \"ambient\"\ncolor = [0.05, 0.05, 0.05]\n[[light]]\ntype = \"directional\"\ndirection = [1.0, -0.3, -0.6]\ndiffuse = [0.9, 0.9, 0.9]\n";
    let s = scene(&sphere_scene(10, "flat", material, lights))?;
    let row = ctx.tile / 2;
    let mut tiles = Vec::new();
    let mut profiles = Vec::new();
    let mut numbers = Vec::new();
    for (model, color) in [
        (ShadingModel::Flat, RGBColor(214, 39, 40)),
        (ShadingModel::Gouraud, RGBColor(44, 160, 44)),
    ] {
        let image = ctx.render(&s, |st| st.shading.model = model)?;
        let on: Vec<bool> = (0..image.width)
            .map(|x| (rgb(&image, x, row) - BACKGROUND).abs().max_element() > 1e-4)
            .collect();
        let profile: Vec<f64> = (0..image.width).map(|x| lum(&image, x, row)).collect();
        let (mut step, mut bend) = (0.0f64, 0.0f64);
        for x in 1..profile.len().saturating_sub(1) {
            if on[x - 1] && on[x] && on[x + 1] {
                step = step.max((profile[x + 1] - profile[x]).abs());
                bend = bend.max((profile[x + 1] - 2.0 * profile[x] + profile[x - 1]).abs());
            }
        }
        let name = format!("{model:?}").to_lowercase();
        numbers.push(n(format!("largest step {name}"), step));
        numbers.push(n(format!("largest slope change {name}"), bend));
        tiles.push(Tile::new(
            image,
            format!("{model:?}, 10 segments"),
            format!("largest step {}", fmt(step)),
        ));
        profiles.push((
            if model == ShadingModel::Flat { "flat" } else { "Gouraud" },
            color,
            profile,
        ));
    }
    let mut sheet = Sheet::new(
        "Mach bands: a low-polygon sphere, flat and Gouraud (profile along the middle row)",
    );
    sheet.row(tiles);
    let file = ctx.write(&sheet, "mach_bands")?;
    let plot = "mach_bands_profile.png".to_string();
    plot_profiles(
        &ctx.dir.join(&plot),
        "Luminance along the middle row",
        "pixel column",
        &profiles,
    )?;
    let get = |k: &str| numbers.iter().find(|x| x.name == k).map_or(f64::NAN, |x| x.value);
    Ok(Figure {
        name: "mach_bands",
        title: "Mach bands",
        text: "Flat shading changes intensity in steps at every edge; the eye exaggerates each step into a light and a dark band beside it (Mach bands). Gouraud shading removes the steps but not the kinks: its intensity is continuous with a discontinuous slope at each edge, and the bands remain, fainter. The plot is the luminance along the middle row.",
        files: vec![file, plot],
        claims: vec![
            claim("flat's largest step between neighbouring pixels is several times Gouraud's", get("largest step flat") > 3.0 * get("largest step gouraud")),
            claim("Gouraud's profile still bends at edges (its slope changes)", get("largest slope change gouraud") > 0.0),
        ],
        numbers,
    })
}

fn lost_highlight(ctx: &mut Ctx) -> Result<Figure> {
    let text = "[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [0, 3, 3]\ntarget = [0, 0, 0.3]\nfov_y = 50\n[shading]\nmodel = \"phong\"\n[[light]]\ntype = \"ambient\"\ncolor = [0.1, 0.1, 0.1]\n[[light]]\ntype = \"point\"\nposition = [0, 1.5, 0]\ndiffuse = [0.5, 0.5, 0.5]\nspecular = [1, 1, 1]\n[[object]]\nshape = \"plane\"\nsize = 4\nsubdivisions = 1\nmaterial = { ambient = [0.4, 0.4, 0.6], diffuse = [0.4, 0.4, 0.6], specular = [0.8, 0.8, 0.8], shininess = 100 }\n";
    let s = scene(text)?;
    let gouraud = ctx.render(&s, |st| st.shading.model = ShadingModel::Gouraud)?;
    let phong = ctx.render(&s, |st| st.shading.model = ShadingModel::Phong)?;
    let truth = ctx.truth(&s, 1)?;
    let (g, p, t) = (peak(&gouraud), peak(&phong), peak(&truth));
    let mut sheet = Sheet::new(
        "The lost highlight: a plane of two triangles, the highlight inside one of them",
    );
    sheet.row(vec![
        Tile::new(gouraud, "Gouraud", format!("peak {}", fmt(g))),
        Tile::new(phong, "Phong", format!("peak {}", fmt(p))),
        Tile::new(truth, "exact", format!("peak {}", fmt(t))),
    ]);
    let file = ctx.write(&sheet, "lost_highlight")?;
    Ok(Figure {
        name: "lost_highlight",
        title: "The lost highlight",
        text: "The highlight falls in the middle of a large triangle. Gouraud shading evaluates the equation only at the four corners, where the specular term is nearly zero, and interpolates: the highlight is gone. Phong shading evaluates it at every pixel and finds it, at the exact peak.",
        files: vec![file],
        claims: vec![
            claim("Gouraud's peak is below Phong's", g < p),
            claim("Phong's peak is within 0.02 of the exact peak", (p - t).abs() < 0.02),
        ],
        numbers: vec![n("peak gouraud", g), n("peak phong", p), n("peak exact", t)],
    })
}

fn shininess(ctx: &mut Ctx) -> Result<Figure> {
    let alphas = [1.0, 5.0, 10.0, 50.0, 100.0, 200.0];
    let mut sheet = Sheet::new(
        "Shininess from 1 to 200: Phong (v.r)^alpha, Blinn (n.h)^alpha and Blinn (n.h)^(4 alpha)",
    );
    let mut numbers = Vec::new();
    let (mut same, mut four) = (0.0, 0.0);
    let mut rows: [Vec<Tile>; 3] = Default::default();
    let mut areas = Vec::new();
    for &a in &alphas {
        let material = |beta: f64| {
            format!("diffuse = [0.6, 0.15, 0.1], specular = [0.7, 0.7, 0.7], shininess = {a}, blinn_shininess = {beta}")
        };
        let phong = scene(&sphere_scene(64, "phong", &material(4.0 * a), POINT))?;
        let p = ctx.render(&phong, |st| st.shading.specular = SpecularModel::Phong)?;
        let b1 = ctx.render(&scene(&sphere_scene(64, "phong", &material(a), POINT))?, |st| {
            st.shading.specular = SpecularModel::Blinn
        })?;
        let b4 = ctx.render(&phong, |st| st.shading.specular = SpecularModel::Blinn)?;
        // The highlight alone: k_d = 0 and no ambient.
        let spec = scene(&sphere_scene(
            64,
            "phong",
            &format!(
                "ambient = [0, 0, 0], diffuse = [0, 0, 0], specular = [1, 1, 1], shininess = {a}"
            ),
            "[[light]]\ntype = \"point\"\nposition = [2.0, 2.0, 3.0]\nspecular = [1, 1, 1]\n",
        ))?;
        let only = ctx.render(&spec, |st| st.shading.specular = SpecularModel::Phong)?;
        let area =
            covered(&only, BACKGROUND).iter().filter(|&&(x, y)| lum(&only, x, y) > 0.25).count()
                as f64;
        let area = area / (ctx.tile as f64 * ctx.tile as f64);
        areas.push(area);
        numbers.push(n(format!("highlight area phong alpha {a}"), area));
        let (e1, e4) = (rmse(&b1, &p), rmse(&b4, &p));
        same += e1 / alphas.len() as f64;
        four += e4 / alphas.len() as f64;
        let kind = if a <= 10.0 {
            " (plastic)"
        } else if a >= 100.0 {
            " (metal)"
        } else {
            ""
        };
        rows[0].push(Tile::new(
            p,
            format!("Phong alpha {a}{kind}"),
            format!("highlight {:.1}%", 100.0 * area),
        ));
        rows[1].push(Tile::new(b1, format!("Blinn beta {a}"), format!("vs Phong {}", fmt(e1))));
        rows[2].push(Tile::new(
            b4,
            format!("Blinn beta {}", 4.0 * a),
            format!("vs Phong {}", fmt(e4)),
        ));
    }
    for row in rows {
        sheet.row(row);
    }
    numbers.push(n("mean rmse blinn beta=alpha vs phong", same));
    numbers.push(n("mean rmse blinn beta=4alpha vs phong", four));
    let file = ctx.write(&sheet, "shininess")?;
    Ok(Figure {
        name: "shininess",
        title: "Shininess, and Blinn against Phong",
        text: "The exponent sets the size of the highlight: broad and soft near 5-10 (plastic), small and sharp near 100-200 (metal). The halfway vector h is half as far from n as r is from v, so (n.h)^beta with beta = alpha gives a much broader highlight than Phong's (v.r)^alpha; with beta = 4 alpha the two nearly agree, which is why vkshade's default blinn_shininess is 4 alpha.",
        files: vec![file],
        claims: vec![
            claim("the highlight shrinks as the shininess grows", areas.windows(2).all(|w| w[1] <= w[0]) && areas[0] > areas[areas.len() - 1]),
            claim("Blinn with beta = 4 alpha is closer to Phong than Blinn with beta = alpha", four < same),
        ],
        numbers,
    })
}

fn lights(ctx: &mut Ctx) -> Result<Figure> {
    let objects = "[[object]]\nshape = \"plane\"\nsize = 4\nsubdivisions = 16\nmaterial = { ambient = [0.7, 0.7, 0.7], diffuse = [0.7, 0.7, 0.7], specular = [0.2, 0.2, 0.2], shininess = 20 }\n[[object]]\nshape = \"sphere\"\nradius = 0.5\ntranslate = [0, 0.5, 0]\nmaterial = { ambient = [0.3, 0.5, 0.9], diffuse = [0.3, 0.5, 0.9], specular = [0.5, 0.5, 0.5], shininess = 40 }\n";
    let head = "[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [0, 3.2, 3.2]\ntarget = [0, 0, 0]\nfov_y = 45\n[shading]\nmodel = \"phong\"\n[[light]]\ntype = \"ambient\"\ncolor = [0.08, 0.08, 0.08]\n";
    let spot = |cutoff: f64, exponent: f64| {
        format!("[[light]]\ntype = \"spot\"\nposition = [0, 3, 0]\ndirection = [0, -1, 0]\ncutoff = {cutoff}\nexponent = {exponent}\ndiffuse = [1, 1, 1]\nspecular = [1, 1, 1]\n")
    };
    let cases: Vec<(String, String)> = vec![
        ("ambient only".into(), String::new()),
        ("point".into(), "[[light]]\ntype = \"point\"\nposition = [1.5, 1.5, 1.0]\ndiffuse = [0.9, 0.9, 0.9]\nspecular = [1, 1, 1]\n".into()),
        ("directional".into(), "[[light]]\ntype = \"directional\"\ndirection = [-1, -1, -0.5]\ndiffuse = [0.9, 0.9, 0.9]\nspecular = [1, 1, 1]\n".into()),
        ("spot 15 deg, exp 2".into(), spot(15.0, 2.0)),
        ("spot 30 deg, exp 2".into(), spot(30.0, 2.0)),
        ("spot 45 deg, exp 2".into(), spot(45.0, 2.0)),
        ("spot 45 deg, exp 0".into(), spot(45.0, 0.0)),
        ("spot 45 deg, exp 8".into(), spot(45.0, 8.0)),
        ("spot 45 deg, exp 32".into(), spot(45.0, 32.0)),
    ];
    let ambient = ctx.render(&scene(&format!("{head}{objects}"))?, |_| {})?;
    let mut sheet = Sheet::new(
        "Light sources: ambient, point, directional, and spots of several cutoffs and exponents",
    );
    let mut numbers = Vec::new();
    let mut tiles = Vec::new();
    for (label, light) in &cases {
        let image = ctx.render(&scene(&format!("{head}{light}{objects}"))?, |_| {})?;
        let mut lit = 0usize;
        let mut added = 0.0;
        for y in 0..image.height {
            for x in 0..image.width {
                let extra = lum(&image, x, y) - lum(&ambient, x, y);
                if extra > 0.02 {
                    lit += 1;
                }
                added += extra.max(0.0);
            }
        }
        let share = lit as f64 / (image.width * image.height) as f64;
        numbers.push(n(format!("lit share {label}"), share));
        numbers
            .push(n(format!("light added {label}"), added / (image.width * image.height) as f64));
        tiles.push(Tile::new(image, label.clone(), format!("lit {:.1}%", 100.0 * share)));
    }
    let rest = tiles.split_off(3);
    sheet.row(tiles);
    let mut rest = rest;
    let last = rest.split_off(3);
    sheet.row(rest);
    sheet.row(last);
    let file = ctx.write(&sheet, "lights")?;

    // Attenuation: a plane lit by a low point light, 1 / (a + b d + c d^2).
    let mut att = Sheet::new(
        "Distance attenuation 1 / (a + b d + c d^2): near and far luminance on the floor",
    );
    let mut row = Vec::new();
    let mut falloffs = Vec::new();
    for (label, coefficients) in [
        ("constant [1, 0, 0]", "[1, 0, 0]"),
        ("linear [0, 1, 0]", "[0, 1, 0]"),
        ("quadratic [0, 0, 1]", "[0, 0, 1]"),
        ("all [1, 0.5, 0.25]", "[1, 0.5, 0.25]"),
    ] {
        let text = format!("[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [0, 3.2, 3.2]\ntarget = [0, 0, 0]\nfov_y = 45\n[shading]\nmodel = \"phong\"\n[[light]]\ntype = \"point\"\nposition = [-1.5, 0.4, 0]\ndiffuse = [1, 1, 1]\nattenuation = {coefficients}\n[[object]]\nshape = \"plane\"\nsize = 4\nmaterial = {{ ambient = [0, 0, 0], diffuse = [0.8, 0.8, 0.8], specular = [0, 0, 0] }}\n");
        let s = scene(&text)?;
        let image = ctx.render(&s, |_| {})?;
        let near = ctx.pixel_of(&s, DVec3::new(-1.2, 0.0, 0.0));
        let far = ctx.pixel_of(&s, DVec3::new(1.6, 0.0, 0.0));
        let ratio = lum(&image, near.0, near.1) / lum(&image, far.0, far.1).max(1e-9);
        falloffs.push(ratio);
        numbers.push(n(format!("near over far {label}"), ratio));
        row.push(Tile::new(image, label, format!("near / far {}", fmt(ratio))));
    }
    att.row(row);
    let att_file = ctx.write(&att, "attenuation")?;
    let get = |k: &str| numbers.iter().find(|x| x.name == k).map_or(f64::NAN, |x| x.value);
    Ok(Figure {
        name: "lights",
        title: "Light sources and attenuation",
        text: "Ambient light is uniform and shows no shape. A point light's direction changes across the scene; a directional light's does not. A spot lights a cone: the cutoff sets its width and the exponent concentrates the light towards the axis. Distance attenuation 1/(a + b d + c d^2) makes the floor fall off with distance from the light: not at all with a constant term, as 1/d with a linear one, as 1/d^2 with a quadratic one.",
        files: vec![file, att_file],
        claims: vec![
            claim("a wider spot cutoff lights more of the scene (15, 30, 45 degrees)", get("lit share spot 15 deg, exp 2") < get("lit share spot 30 deg, exp 2") && get("lit share spot 30 deg, exp 2") < get("lit share spot 45 deg, exp 2")),
            claim("a larger spot exponent adds less light (0, 8, 32)", get("light added spot 45 deg, exp 0") > get("light added spot 45 deg, exp 8") && get("light added spot 45 deg, exp 8") > get("light added spot 45 deg, exp 32")),
            claim("the fall-off grows from constant to linear to quadratic attenuation", falloffs[0] < falloffs[1] && falloffs[1] < falloffs[2]),
        ],
        numbers,
    })
}

fn topology(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Topology {
    Topology {
        positions: positions.iter().map(|&p| DVec3::from(p)).collect(),
        triangles: triangles.to_vec(),
        corner_normals: None,
    }
}

/// The largest angle, in degrees, between normals of vertices at the same position.
fn largest_angle(a: &Mesh, b: &Mesh, at: impl Fn([f32; 3]) -> bool) -> f64 {
    let mut worst = 0.0f64;
    for (pa, na) in a.positions.iter().zip(&a.normals) {
        if !at(*pa) {
            continue;
        }
        for (pb, nb) in b.positions.iter().zip(&b.normals) {
            if pa == pb {
                let (u, v) = (glam::Vec3::from(*na).as_dvec3(), glam::Vec3::from(*nb).as_dvec3());
                worst = worst.max(u.angle_between(v).to_degrees());
            }
        }
    }
    worst
}

fn normals(ctx: &mut Ctx) -> Result<Figure> {
    // The roof, averaged and with crease splitting.
    let roof =
        crate::mesh::parse_obj(include_bytes!("../../assets/roof.obj"), Path::new("roof.obj"))?;
    let smooth = mesh_with_normals(&roof, NormalMode::Smooth, 180.0);
    let creased = mesh_with_normals(&roof, NormalMode::Smooth, 60.0);
    let top = smooth.positions.iter().map(|p| p[1]).fold(f32::NEG_INFINITY, f32::max);
    let ridge = largest_angle(&smooth, &creased, |p| p[1] == top);
    let roof_scene = scene("[output]\nbackground = [0.55, 0.65, 0.8]\n[camera]\neye = [1.3, 2.6, 3.3]\ntarget = [0, 0.35, 0]\nfov_y = 40\n[shading]\nmodel = \"phong\"\n[[light]]\ntype = \"ambient\"\ncolor = [0.2, 0.2, 0.2]\n[[light]]\ntype = \"directional\"\ndirection = [-1.0, -0.5, -0.4]\ndiffuse = [0.9, 0.85, 0.75]\nspecular = [0.4, 0.4, 0.4]\n[[object]]\nshape = \"cube\"\nmaterial = { ambient = [0.6, 0.25, 0.2], diffuse = [0.7, 0.3, 0.22], specular = [0.2, 0.2, 0.2], shininess = 12 }\n")?;
    let a = ctx.render_meshes(&roof_scene, std::slice::from_ref(&smooth), |_| {})?;
    let b = ctx.render_meshes(&roof_scene, std::slice::from_ref(&creased), |_| {})?;
    let roof_difference = rmse(&a, &b);

    // A sphere's parametric normals (the cross product of the partial derivatives) against
    // its implicit ones (the gradient of x^2 + y^2 + z^2 - r^2, the position normalised).
    let ball = scene(&sphere_scene(
        16,
        "phong",
        "diffuse = [0.3, 0.6, 0.3], specular = [0.5, 0.5, 0.5], shininess = 30",
        POINT,
    ))?;
    let parametric = crate::mesh::object_mesh(&ball.objects[0])?;
    let mut implicit = parametric.clone();
    for (p, normal) in implicit.positions.iter().zip(implicit.normals.iter_mut()) {
        let g = crate::mesh::sphere_implicit_normal(glam::Vec3::from(*p).as_dvec3());
        *normal = g.as_vec3().to_array();
    }
    let sphere_angle = largest_angle(&parametric, &implicit, |_| true);
    let c = ctx.render_meshes(&ball, std::slice::from_ref(&parametric), |_| {})?;
    let d = ctx.render_meshes(&ball, std::slice::from_ref(&implicit), |_| {})?;
    let sphere_difference = rmse(&c, &d);

    // A cube whose faces are wound the wrong way: face normals point inwards.
    let cube = scene("[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [1.8, 1.5, 2.4]\nfov_y = 40\n[shading]\nmodel = \"flat\"\ncull = \"none\"\n[[light]]\ntype = \"ambient\"\ncolor = [0.15, 0.15, 0.15]\n[[light]]\ntype = \"directional\"\ndirection = [-0.4, -1.0, -0.7]\ndiffuse = [0.9, 0.9, 0.9]\n[[object]]\nshape = \"cube\"\nsize = 1.2\nnormals = \"flat\"\nmaterial = { ambient = [0.9, 0.6, 0.2], diffuse = [0.9, 0.6, 0.2], specular = [0, 0, 0] }\n")?;
    let outward = crate::mesh::scene_meshes(&cube)?;
    let mut reversed = crate::mesh::shape_topology(&crate::scene::Shape::Cube { size: 1.2 });
    for t in &mut reversed.triangles {
        t.swap(1, 2);
    }
    let inward = mesh_with_normals(&reversed, NormalMode::Flat, 180.0);
    let e = ctx.render_meshes(&cube, &outward, |_| {})?;
    let f = ctx.render_meshes(&cube, std::slice::from_ref(&inward), |_| {})?;
    let (good, bad) = (mean_luminance(&e, BACKGROUND), mean_luminance(&f, BACKGROUND));

    let mut sheet = Sheet::new(
        "Normals: averaged against creased, parametric against implicit, outward against inward",
    );
    sheet.row(vec![
        Tile::new(a, "roof, averaged normals", "the ridge is rounded off"),
        Tile::new(b, "roof, crease angle 60", format!("ridge normals {:.1} deg apart", ridge)),
    ]);
    sheet.row(vec![
        Tile::new(c, "sphere, parametric normals", "dp/dtheta x dp/dphi"),
        Tile::new(d, "sphere, implicit normals", format!("largest angle {sphere_angle:.1e} deg")),
    ]);
    sheet.row(vec![
        Tile::new(e, "cube, normals outward", format!("mean {}", fmt(good))),
        Tile::new(f, "cube, wound backwards", format!("mean {}", fmt(bad))),
    ]);
    let file = ctx.write(&sheet, "normals")?;
    Ok(Figure {
        name: "normals",
        title: "Unrepresentative and wrong normals",
        text: "Averaging the face normals at a vertex is right on a smooth surface and wrong at a sharp edge: the roof's ridge gets one vertical normal and the two slopes blend into a rounded ridge. Crease splitting keeps a normal per side where faces meet at more than the crease angle. On the sphere the parametric normal (the cross product of the partial derivatives) and the implicit one (the gradient) are the same vector, and render the same. A face wound the wrong way has its normal pointing inwards: lit from outside it sees only ambient light.",
        files: vec![file],
        claims: vec![
            claim("the roof's ridge normals differ with and without crease splitting (by more than 10 degrees)", ridge > 10.0),
            claim("parametric and implicit sphere normals agree within 0.001 degrees", sphere_angle < 1e-3),
            claim("a cube wound backwards is darker than the right one", bad < good),
        ],
        numbers: vec![
            n("ridge normal angle degrees", ridge),
            n("rmse roof averaged vs creased", roof_difference),
            n("largest angle parametric vs implicit degrees", sphere_angle),
            n("rmse sphere parametric vs implicit", sphere_difference),
            n("mean luminance cube outward", good),
            n("mean luminance cube inward", bad),
        ],
    })
}

fn perspective(ctx: &mut Ctx) -> Result<Figure> {
    let text = "[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [0, 1.2, 5.5]\ntarget = [0, 0, -2]\nfov_y = 50\n[shading]\nmodel = \"gouraud\"\n[[light]]\ntype = \"ambient\"\ncolor = [0.05, 0.05, 0.05]\n[[light]]\ntype = \"point\"\nposition = [3, 1.5, 4]\ndiffuse = [1, 1, 1]\n[[object]]\nshape = \"plane\"\nsize = 8\nsubdivisions = 1\nmaterial = { ambient = [0.8, 0.8, 0.8], diffuse = [0.8, 0.8, 0.8], specular = [0, 0, 0] }\n";
    let s = scene(text)?;
    let correct = ctx.render(&s, |st| st.shading.interpolation = Interpolation::Perspective)?;
    let screen = ctx.render(&s, |st| st.shading.interpolation = Interpolation::Screen)?;
    let phong = ctx.render(&s, |st| st.shading.model = ShadingModel::Phong)?;
    let between = rmse(&correct, &screen);
    let (e_correct, e_screen) = (rmse(&correct, &phong), rmse(&screen, &phong));
    let mut sheet = Sheet::new(
        "Perspective distortion: a plane of two triangles receding, Gouraud under a point light",
    );
    sheet.row(vec![
        Tile::new(correct, "Gouraud, perspective", format!("vs Phong {}", fmt(e_correct))),
        Tile::new(screen, "Gouraud, screen space", format!("vs Phong {}", fmt(e_screen))),
        Tile::new(phong, "Phong (per pixel)", "for comparison"),
    ]);
    let file = ctx.write(&sheet, "perspective")?;
    Ok(Figure {
        name: "perspective",
        title: "Perspective distortion",
        text: "Interpolating linearly in screen space is not interpolating linearly on the surface: a triangle receding from the camera is squeezed towards its far end, and its colours with it. Two large triangles make it plain: the screen-space image bends the light along the diagonal, the perspective-correct one does not (both are still Gouraud: the light's fall-off inside each triangle is lost either way).",
        files: vec![file],
        claims: vec![claim("the screen-space and perspective-correct renders differ", between > 0.005)],
        numbers: vec![n("rmse screen vs perspective", between), n("rmse perspective vs phong", e_correct), n("rmse screen vs phong", e_screen)],
    })
}

/// A unit quad in the xz plane facing +y, split along v0-v2 (a) or v1-v3 (b), rotated by
/// `angle` degrees about y.
fn quad(split_a: bool, angle: f64) -> Mesh {
    let r = angle.to_radians();
    let corners = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]]
        .map(|[x, z]: [f64; 2]| [x * r.cos() + z * r.sin(), 0.0, -x * r.sin() + z * r.cos()]);
    let triangles: &[[u32; 3]] =
        if split_a { &[[0, 3, 2], [0, 2, 1]] } else { &[[0, 3, 1], [1, 3, 2]] };
    mesh_with_normals(&topology(&corners, triangles), NormalMode::Smooth, 180.0)
}

fn orientation(ctx: &mut Ctx) -> Result<Figure> {
    let s = scene("[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [0, 3.2, 1.2]\ntarget = [0, 0, 0]\nfov_y = 45\n[shading]\nmodel = \"gouraud\"\ncull = \"none\"\n[[light]]\ntype = \"ambient\"\ncolor = [0.05, 0.05, 0.05]\n[[light]]\ntype = \"point\"\nposition = [0.7, 0.5, 0.7]\ndiffuse = [1, 1, 1]\nattenuation = [0.2, 0, 1]\n[[object]]\nshape = \"plane\"\nmaterial = { ambient = [0.8, 0.8, 0.8], diffuse = [0.8, 0.8, 0.8], specular = [0, 0, 0] }\n")?;
    let mut images = Vec::new();
    for model in [ShadingModel::Gouraud, ShadingModel::Phong] {
        for split in [true, false] {
            images.push(ctx.render_meshes(&s, &[quad(split, 0.0)], |st| st.shading.model = model)?);
        }
    }
    let gouraud = rmse(&images[0], &images[1]);
    let phong = rmse(&images[2], &images[3]);
    let centre = ctx.pixel_of(&s, DVec3::ZERO);
    let mut rotating = Vec::new();
    let mut values = Vec::new();
    for angle in [0.0, 30.0, 60.0, 90.0] {
        let image = ctx.render_meshes(&s, &[quad(true, angle)], |_| {})?;
        let v = lum(&image, centre.0, centre.1);
        values.push(v);
        rotating.push(Tile::new(
            image,
            format!("Gouraud, turned {angle} deg"),
            format!("centre {}", fmt(v)),
        ));
    }
    let spread = values.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - values.iter().copied().fold(f64::INFINITY, f64::min);
    let mut sheet = Sheet::new(
        "Orientation dependence: one quad, two diagonals; the same quad turned under a fixed light",
    );
    let mut it = images.into_iter();
    let (ga, gb, pa, pb) = (it.next(), it.next(), it.next(), it.next());
    let (Some(ga), Some(gb), Some(pa), Some(pb)) = (ga, gb, pa, pb) else {
        return Err(Error::setting("gallery", "internal: orientation renders missing"));
    };
    sheet.row(vec![
        Tile::new(ga, "Gouraud, diagonal v0-v2", "through the bright corner"),
        Tile::new(gb, "Gouraud, diagonal v1-v3", format!("differs by {}", fmt(gouraud))),
        Tile::new(pa, "Phong, diagonal v0-v2", ""),
        Tile::new(pb, "Phong, diagonal v1-v3", format!("differs by {}", fmt(phong))),
    ]);
    sheet.row(rotating);
    let file = ctx.write(&sheet, "orientation")?;
    let mut numbers = vec![
        n("rmse gouraud diagonals", gouraud),
        n("rmse phong diagonals", phong),
        n("centre spread rotating", spread),
    ];
    for (angle, v) in [0, 30, 60, 90].iter().zip(&values) {
        numbers.push(n(format!("centre luminance turned {angle}"), *v));
    }
    Ok(Figure {
        name: "orientation",
        title: "Orientation dependence",
        text: "Gouraud interpolation inside a quad depends on how it is split into triangles: the diagonal through the bright corner spreads its light along the diagonal, the other diagonal confines it. Turning the same quad under a fixed light changes the shade at its centre, which should not happen to a flat square. Phong shading interpolates normals and positions, which are linear on the plane whatever the split, and gives the same image for both.",
        files: vec![file],
        claims: vec![
            claim("the two splits differ under Gouraud", gouraud > 0.01),
            claim("the two splits agree under Phong (RMSE below 1e-4)", phong < 1e-4),
            claim("the centre of the turning quad changes shade", spread > 0.01),
        ],
        numbers,
    })
}

fn t_junction(ctx: &mut Ctx) -> Result<Figure> {
    let s = scene("[output]\nbackground = [0.9, 0.1, 0.1]\n[camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\nfov_y = 45\n[shading]\nmodel = \"gouraud\"\n[[light]]\ntype = \"ambient\"\ncolor = [0.05, 0.05, 0.05]\n[[light]]\ntype = \"point\"\nposition = [0.15, 0, 0.4]\ndiffuse = [1, 1, 1]\nattenuation = [0.2, 0, 2]\n[[object]]\nshape = \"plane\"\nmaterial = { ambient = [0.7, 0.7, 0.8], diffuse = [0.7, 0.7, 0.8], specular = [0, 0, 0] }\n")?;
    // Left: two quads meeting the right quad's edge at a vertex (0, 0) that the right side
    // does not have. Vertices: 0..5 left, 6, 7 right corners.
    let world_per_pixel = 2.0 * 3.0 * 22.5f64.to_radians().tan() / ctx.tile as f64;
    let build = |t: [f64; 3], fixed: bool| {
        let p = [
            [-1.0, -1.0, 0.0],
            [0.0, -1.0, 0.0],
            t,
            [-1.0, 0.0, 0.0],
            [-1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, -1.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 0.0, 0.0],
        ];
        let mut tris = vec![[0, 1, 2], [0, 2, 3], [3, 2, 5], [3, 5, 4]];
        if fixed {
            tris.extend([[8, 1, 6], [8, 6, 7], [8, 7, 5]]);
        } else {
            tris.extend([[1, 6, 7], [1, 7, 5]]);
        }
        mesh_with_normals(&topology(&p, &tris), NormalMode::Flat, 180.0)
    };
    let with_t = ctx.render_meshes(&s, &[build([0.0, 0.0, 0.0], false)], |_| {})?;
    let fixed = ctx.render_meshes(&s, &[build([0.0, 0.0, 0.0], true)], |_| {})?;
    let cracked =
        ctx.render_meshes(&s, &[build([-2.5 * world_per_pixel, 0.0, 0.0], false)], |_| {})?;
    // The seam: the largest jump between the two columns beside x = 0.
    let seam = |image: &RenderedImage| {
        let (x, _) = ctx.pixel_of(&s, DVec3::ZERO);
        let (_, y0) = ctx.pixel_of(&s, DVec3::new(0.0, 0.6, 0.0));
        let (_, y1) = ctx.pixel_of(&s, DVec3::new(0.0, -0.6, 0.0));
        (y0.min(y1)..=y0.max(y1))
            .map(|y| (lum(image, x.saturating_sub(2), y) - lum(image, x + 1, y)).abs())
            .fold(0.0f64, f64::max)
    };
    let background = DVec3::new(0.9, 0.1, 0.1);
    let cracks = |image: &RenderedImage| {
        let (x0, y0) = ctx.pixel_of(&s, DVec3::new(-0.9, 0.9, 0.0));
        let (x1, y1) = ctx.pixel_of(&s, DVec3::new(0.9, -0.9, 0.0));
        let mut count = 0.0;
        for y in y0.min(y1)..=y0.max(y1) {
            for x in x0.min(x1)..=x0.max(x1) {
                if (rgb(image, x, y) - background).abs().max_element() < 1e-4 {
                    count += 1.0;
                }
            }
        }
        count
    };
    let (seam_t, seam_fixed) = (seam(&with_t), seam(&fixed));
    let (cracks_t, cracks_fixed) = (cracks(&cracked), cracks(&fixed));
    let mut sheet =
        Sheet::new("T-junctions: a vertex on an edge that the other side does not share");
    sheet.row(vec![
        Tile::new(with_t, "T-junction, Gouraud", format!("seam {}", fmt(seam_t))),
        Tile::new(fixed, "fixed: the vertex shared", format!("seam {}", fmt(seam_fixed))),
        Tile::new(cracked, "T-vertex off the edge", format!("{cracks_t} crack pixels")),
    ]);
    let file = ctx.write(&sheet, "t_junction")?;
    Ok(Figure {
        name: "t_junction",
        title: "T-junctions",
        text: "Two small quads on the left meet one large quad on the right; the left side has a vertex in the middle of the shared edge that the right side lacks (a T-junction). Under Gouraud shading the T-vertex gets its own colour, lit brightly by the light beside it, while the right side interpolates along the edge between its two far corners: a shading seam. If the T-vertex is a hair off the edge (here 2.5 pixels, as a transform or a simplification may leave it) the surface cracks open and the background shows through. Splitting the large quad so that it shares the vertex fixes both.",
        files: vec![file],
        claims: vec![
            claim("the T-junction leaves a shading seam that the fixed mesh does not have", seam_t > seam_fixed + 0.02),
            claim("a T-vertex off the edge cracks the surface; the fixed mesh has no crack", cracks_t > 0.0 && cracks_fixed == 0.0),
        ],
        numbers: vec![n("seam jump t-junction", seam_t), n("seam jump fixed", seam_fixed), n("crack pixels off the edge", cracks_t), n("crack pixels fixed", cracks_fixed)],
    })
}

fn silhouette(ctx: &mut Ctx) -> Result<Figure> {
    let material = "diffuse = [0.3, 0.5, 0.9], specular = [0.5, 0.5, 0.5], shininess = 30";
    let s = scene(&sphere_scene(10, "phong", material, POINT))?;
    let exact = ctx.truth(&s, 1)?;
    let smooth = ctx.truth(&s, 8)?;
    let supported = ctx.renderer.sample_counts(ColorFormat::Float32);
    let mut tiles = Vec::new();
    let mut numbers = Vec::new();
    let mut errors = Vec::new();
    for samples in [1u32, 4, 8].into_iter().filter(|c| supported.contains(c)) {
        let image = ctx.render(&s, |st| st.samples = samples)?;
        let e = rmse(&image, &smooth);
        if samples == 1 {
            let m = crate::metrics::compare(&image, &exact, Some(BACKGROUND))?;
            numbers.push(n("coverage mismatch 10 segments", m.coverage_mismatch));
        }
        numbers.push(n(format!("rmse msaa {samples}"), e));
        errors.push(e);
        tiles.push(Tile::new(
            image,
            format!("10 segments, MSAA {samples}"),
            format!("vs exact AA {}", fmt(e)),
        ));
    }
    tiles.push(Tile::new(smooth, "exact, 64 samples a pixel", "the truth"));
    let mut sheet =
        Sheet::new("The polygonal silhouette: a 10-segment sphere against the exact outline");
    sheet.row(tiles);
    let file = ctx.write(&sheet, "silhouette")?;
    let mismatch = numbers.first().map_or(0.0, |x| x.value);
    Ok(Figure {
        name: "silhouette",
        title: "The polygonal silhouette",
        text: "Interpolated normals make the inside of a coarse sphere look round, but nothing can round its outline: the silhouette is the polygon the mesh is. MSAA smooths the staircase of each edge (errors against an anti-aliased exact image fall with the sample count) but the corners of the polygon stay; only more triangles remove them. The sheet has MSAA 1, 4 and 8 where the device offers them (lavapipe offers 1 and 4).",
        files: vec![file],
        claims: vec![
            claim("the coarse sphere's outline covers other pixels than the exact one", mismatch > 0.0),
            claim("MSAA brings the image closer to the anti-aliased truth", errors.len() < 2 || errors[errors.len() - 1] < errors[0]),
        ],
        numbers,
    })
}
