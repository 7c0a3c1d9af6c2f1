//! Figures of the equation: its components, the three variants, Mach bands, the lost
//! highlight, shininess and Blinn, the lights and attenuation.

use glam::DVec3;
use plotters::style::RGBColor;

use super::super::sheet::{plot_profiles, Sheet, Tile};
use super::super::Figure;
use super::*;
use vkshade::error::Result;
use vkshade::model::scene::{ShadingModel, SpecularModel};

pub(super) fn components(ctx: &mut Ctx) -> Result<Figure> {
    let colour = "[0.7, 0.3, 0.2]";
    let cases = [
        ("colour only", format!("ambient = [0, 0, 0], diffuse = [0, 0, 0], specular = [0, 0, 0], emission = {colour}"), ""),
        ("ambient", format!("ambient = {colour}, diffuse = [0, 0, 0], specular = [0, 0, 0]"), "ambient"),
        ("+ diffuse", format!("ambient = {colour}, diffuse = {colour}, specular = [0, 0, 0]"), "diffuse"),
        ("+ specular", format!("ambient = {colour}, diffuse = {colour}, specular = [0.6, 0.6, 0.6], shininess = 40"), "specular"),
    ];
    let mut tiles = Vec::new();
    let mut numbers = Vec::new();
    let lights = "[[light]]\ntype = \"ambient\"\ncolor = [0.25, 0.25, 0.25]\n[[light]]\ntype = \"point\"\nposition = [2.0, 2.0, 3.0]\ndiffuse = [0.6, 0.6, 0.6]\nspecular = [0.5, 0.5, 0.5]\n";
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
    // The terms add: the full render is the ambient render plus the diffuse term alone plus
    // the specular term alone (each rendered on its own), pixel for pixel.
    let mut alone = |material: String| -> Result<RenderedImage> {
        ctx.render(&scene(&sphere_scene(64, "phong", &material, lights))?, |_| {})
    };
    let full = alone(format!(
        "ambient = {colour}, diffuse = {colour}, specular = [0.6, 0.6, 0.6], shininess = 40"
    ))?;
    let parts = [
        alone(format!("ambient = {colour}, diffuse = [0, 0, 0], specular = [0, 0, 0]"))?,
        alone(format!("ambient = [0, 0, 0], diffuse = {colour}, specular = [0, 0, 0]"))?,
        alone(
            "ambient = [0, 0, 0], diffuse = [0, 0, 0], specular = [0.6, 0.6, 0.6], shininess = 40"
                .into(),
        )?,
    ];
    let mut additivity = 0.0f64;
    for y in 0..full.height {
        for x in 0..full.width {
            let sum = parts.iter().map(|p| rgb(p, x, y)).sum::<DVec3>()
                - 2.0 * BACKGROUND * DVec3::from(covered_mask(&parts[0], x, y));
            additivity = additivity.max((rgb(&full, x, y) - sum).abs().max_element());
        }
    }
    numbers.push(n("largest difference full vs sum of terms", additivity));
    // The diffuse term alone where the sphere faces the light (n.l = 1): k_d I_d, and the
    // equation at the point the pixel shows, in f64.
    let facing = DVec3::new(2.0, 2.0, 3.0).normalize();
    let diffuse_scene = scene(&sphere_scene(
        64,
        "phong",
        &format!("ambient = [0, 0, 0], diffuse = {colour}, specular = [0, 0, 0]"),
        lights,
    ))?;
    let (measured, predicted) =
        super::predict::measured_and_predicted(ctx, &diffuse_scene, &parts[1], facing);
    let diffuse_error = (measured - predicted).abs().max_element();
    numbers.push(n("diffuse facing the light, difference from f64", diffuse_error));
    let get = |k: &str| numbers.iter().find(|x| x.name == k).map_or(f64::NAN, |x| x.value);
    Ok(Figure {
        name: "components",
        title: "Ball or plate? Adding up the components",
        text: "Colour alone gives a flat disc: nothing tells a ball from a plate. Ambient light is the same everywhere, so the disc stays flat; the diffuse term k_d I_d (n.l) shades it by the angle to the light and the ball appears; the specular term k_s I_s (v.r)^alpha adds the highlight.",
        files: vec![file],
        claims: vec![
            claim(format!("the terms add up: the full render equals ambient + diffuse + specular rendered alone, to {} in every pixel; and the diffuse term alone is k_d I_d (n.l) where the sphere faces the light (f64: largest difference {}, under 1e-3)", fmt(additivity), fmt(diffuse_error)), additivity < 1e-5 && diffuse_error < 1e-3),
            claim(format!("the diffuse term shades the disc into a ball: the peak rises from {} (ambient) to {}", fmt(get("peak luminance ambient")), fmt(get("peak luminance diffuse"))), get("peak luminance diffuse") > get("peak luminance ambient") + 0.1),
        ],
        numbers,
    })
}

/// Where `image` shows the background: each of the three parts shows it there, and the sum
/// would count it three times; this gives the two extra counts to take away.
fn covered_mask(image: &RenderedImage, x: u32, y: u32) -> [f64; 3] {
    let background = (rgb(image, x, y) - BACKGROUND).abs().max_element() < 1e-6;
    [if background { 1.0 } else { 0.0 }; 3]
}

pub(super) fn variants(ctx: &mut Ctx) -> Result<Figure> {
    let material = "diffuse = [0.7, 0.3, 0.2], specular = [0.6, 0.6, 0.6], shininess = 30";
    let base = scene(&sphere_scene(64, "phong", material, POINT))?;
    let truth = ctx.truth(&base, 1)?;
    let exact_peak = peak(&truth);
    let segments = [6u32, 12, 24];
    let mut sheet = Sheet::new(
        "Flat, Gouraud and Phong shading at 6, 12 and 24 segments; RMSE against the exact sphere",
    );
    let mut numbers = Vec::new();
    for model in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
        let mut row = Vec::new();
        for &seg in &segments {
            let s = vkshade::tools::bench::tessellate(&base, seg);
            let image = ctx.render(&s, |st| st.shading.model = model)?;
            let e = rmse(&image, &truth);
            numbers.push(n(format!("rmse {model:?} {seg}").to_lowercase(), e));
            numbers.push(n(format!("peak {model:?} {seg}").to_lowercase(), peak(&image)));
            row.push(Tile::new(
                image,
                format!("{model:?}, {seg} segments"),
                format!("RMSE {}", fmt(e)),
            ));
        }
        sheet.row(row);
    }
    numbers.push(n("peak exact", exact_peak));
    sheet.row(vec![Tile::new(truth, "exact (ray cast)", "the truth")]);
    let file = ctx.write(&sheet, "variants")?;
    let get = |m: &str, s: u32| {
        numbers.iter().find(|x| x.name == format!("rmse {m} {s}")).map_or(f64::NAN, |x| x.value)
    };
    let flat_worst = segments.iter().all(|&s| get("flat", s) > get("phong", s));
    let phong_best = segments.iter().all(|&s| get("gouraud", s) > get("phong", s));
    let peak_of = |m: &str, s: u32| {
        numbers.iter().find(|x| x.name == format!("peak {m} {s}")).map_or(f64::NAN, |x| x.value)
    };
    // "Lost": Gouraud's brightest pixel at 6 and 12 segments well below the exact highlight's,
    // where Phong's reaches it.
    let lost = [6, 12].iter().all(|&s| {
        peak_of("gouraud", s) < exact_peak - 0.1 && peak_of("phong", s) > exact_peak - 0.05
    });
    Ok(Figure {
        name: "variants",
        title: "Flat, Gouraud and Phong shading against the exact sphere",
        text: "Each variant at three tessellations, with its RMSE against the exact, ray-cast sphere. Flat shading shows every facet; Gouraud smooths the facets but loses the highlight at 6 and 12 segments (it falls between vertices, and the equation is evaluated only at them) and bends it with the mesh at 24; Phong, evaluating the equation per pixel with interpolated normals, approaches the exact image as the tessellation grows (what remains is the polygonal outline).",
        files: vec![file],
        claims: vec![
            claim("Phong's error falls as the tessellation grows (6 to 24 segments)", get("phong", 24) < get("phong", 6)),
            claim("flat is further from the truth than Phong at every tessellation", flat_worst),
            claim("Phong is closer to the truth than Gouraud at every tessellation", phong_best),
            claim(format!("Gouraud loses the highlight at 6 and 12 segments: its brightest pixel is {} and {} against the exact {} (more than 0.1 below), where Phong's is {} and {} (within 0.05)", fmt(peak_of("gouraud", 6)), fmt(peak_of("gouraud", 12)), fmt(exact_peak), fmt(peak_of("phong", 6)), fmt(peak_of("phong", 12))), lost),
        ],
        numbers,
    })
}

pub(super) fn mach_bands(ctx: &mut Ctx) -> Result<Figure> {
    let material = "ambient = [0.9, 0.9, 0.9], diffuse = [0.9, 0.9, 0.9], specular = [0, 0, 0]";
    let lights = "[[light]]\ntype = \"ambient\"\ncolor = [0.05, 0.05, 0.05]\n[[light]]\ntype = \"directional\"\ndirection = [1.0, -0.3, -0.6]\ndiffuse = [0.9, 0.9, 0.9]\n";
    let s = scene(&sphere_scene(10, "flat", material, lights))?;
    let row = ctx.tile / 2;
    // The equation's own profiles, in f64 from the mesh as asked: flat's at each facet's
    // centroid, Gouraud's at the vertices interpolated across the facet.
    let mesh = first_mesh(&s)?;
    let hits = super::predict::row_hits(ctx, &s, &mesh, row);
    let predicted_flat = super::predict::flat_row(ctx, &s, &mesh, row);
    let predicted_gouraud = super::predict::gouraud_row(ctx, &s, &mesh, row);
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
        // Where the row's luminance changes between neighbours by more than 1e-4 (a step), and
        // the largest change between the others (zero where the profile is flat).
        let (mut steps, mut still) = (0usize, 0.0f64);
        for x in 1..profile.len() {
            if on[x - 1] && on[x] {
                let d = (profile[x] - profile[x - 1]).abs();
                if d > 1e-4 {
                    steps += 1;
                } else {
                    still = still.max(d);
                }
            }
        }
        numbers.push(n(format!("steps {name}"), steps as f64));
        let predicted =
            if model == ShadingModel::Flat { &predicted_flat } else { &predicted_gouraud };
        let error = super::predict::row_error(&profile, &on, predicted, &hits);
        numbers.push(n(format!("largest difference from the f64 profile {name}"), error));
        if model == ShadingModel::Gouraud {
            // The kinks: the slope's change where the row crosses from one facet to the next,
            // against its change inside a facet (perspective's small curvature).
            let same = |a: usize, b: usize| match (hits[a], hits[b]) {
                (Some(p), Some(q)) => p.triangle == q.triangle,
                _ => false,
            };
            let (mut at_edges, mut inside) = (0.0f64, 0.0f64);
            for x in 1..profile.len().saturating_sub(1) {
                if !(on[x - 1] && on[x] && on[x + 1])
                    || hits[x - 1].is_none()
                    || hits[x + 1].is_none()
                {
                    continue;
                }
                let bend_here = (profile[x + 1] - 2.0 * profile[x] + profile[x - 1]).abs();
                if same(x - 1, x) && same(x, x + 1) {
                    inside = inside.max(bend_here);
                } else {
                    at_edges = at_edges.max(bend_here);
                }
            }
            numbers.push(n("largest slope change at facet edges gouraud", at_edges));
            numbers.push(n("largest slope change inside facets gouraud", inside));
        }
        numbers.push(n(format!("largest change between steps {name}"), still));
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
        text: "Flat shading changes intensity in steps at every edge; the eye exaggerates each step into a light and a dark band beside it (Mach bands). Gouraud shading removes the steps but not the kinks: its intensity is continuous with a discontinuous slope at each edge, where the eye sees bands again, fainter. The plot is the luminance along the middle row.",
        files: vec![file, plot],
        claims: vec![
            claim("flat's largest step between neighbouring pixels is several times Gouraud's", get("largest step flat") > 3.0 * get("largest step gouraud")),
            claim(format!("flat's profile is the equation at each facet's centroid (f64, largest difference {}, under 2e-3), constant between its {} steps (no change above {})", fmt(get("largest difference from the f64 profile flat")), get("steps flat"), fmt(get("largest change between steps flat"))), get("largest difference from the f64 profile flat") < 2e-3 && (2.0..=16.0).contains(&get("steps flat")) && get("largest change between steps flat") < 1e-6),
            claim(format!("Gouraud's profile is the equation at the vertices interpolated (f64, largest difference {}, under 2e-3), continuous with kinks at the facet edges: its slope changes there by up to {} levels a pixel, inside a facet by {} at most", fmt(get("largest difference from the f64 profile gouraud")), fmt(get("largest slope change at facet edges gouraud")), fmt(get("largest slope change inside facets gouraud"))), get("largest difference from the f64 profile gouraud") < 2e-3 && get("largest slope change at facet edges gouraud") > 4.0 * get("largest slope change inside facets gouraud")),
        ],
        numbers,
    })
}

pub(super) fn lost_highlight(ctx: &mut Ctx) -> Result<Figure> {
    let text = "[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [0, 3, 3]\ntarget = [0, 0, 0.3]\nfov_y = 50\n[shading]\nmodel = \"phong\"\n[[light]]\ntype = \"ambient\"\ncolor = [0.1, 0.1, 0.1]\n[[light]]\ntype = \"point\"\nposition = [0, 1.5, 0]\ndiffuse = [0.5, 0.5, 0.5]\nspecular = [1, 1, 1]\n[[object]]\nshape = \"plane\"\nsize = 4\nsubdivisions = 1\nmaterial = { ambient = [0.4, 0.4, 0.6], diffuse = [0.4, 0.4, 0.6], specular = [0.55, 0.55, 0.55], shininess = 100 }\n";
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

pub(super) fn shininess(ctx: &mut Ctx) -> Result<Figure> {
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
        // The lecture's ranges: 5 to 10 for plastic, 100 to 200 for metal.
        let kind = if (5.0..=10.0).contains(&a) {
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
        text: "The exponent sets the size of the highlight: broad and soft near 5-10 (plastic), small and sharp near 100-200 (metal). Where l, n and v are coplanar, the halfway vector h is half as far from n as r is from v (the angle between n and h is half that between r and v; out of that plane it is more than half), so (n.h)^beta with beta = alpha gives a much broader highlight than Phong's (v.r)^alpha; with beta = 4 alpha the two nearly agree, which is why vkshade's default blinn_shininess is 4 alpha.",
        files: vec![file],
        claims: vec![
            claim("the highlight shrinks as the shininess grows", areas.windows(2).all(|w| w[1] <= w[0]) && areas[0] > areas[areas.len() - 1]),
            claim("Blinn with beta = 4 alpha is closer to Phong than Blinn with beta = alpha", four < same),
        ],
        numbers,
    })
}

pub(super) fn lights(ctx: &mut Ctx) -> Result<Figure> {
    let objects = "[[object]]\nshape = \"plane\"\nsize = 4\nsubdivisions = 16\nmaterial = { ambient = [0.7, 0.7, 0.7], diffuse = [0.7, 0.7, 0.7], specular = [0.2, 0.2, 0.2], shininess = 20 }\n[[object]]\nshape = \"sphere\"\nradius = 0.5\ntranslate = [0, 0.5, 0]\nmaterial = { ambient = [0.3, 0.5, 0.7], diffuse = [0.3, 0.5, 0.7], specular = [0.4, 0.4, 0.4], shininess = 40 }\n";
    let head = "[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [0, 3.2, 3.2]\ntarget = [0, 0, 0]\nfov_y = 45\n[shading]\nmodel = \"phong\"\n[[light]]\ntype = \"ambient\"\ncolor = [0.08, 0.08, 0.08]\n";
    let spot = |cutoff: f64, exponent: f64| {
        format!("[[light]]\ntype = \"spot\"\nposition = [0, 3, 0]\ndirection = [0, -1, 0]\ncutoff = {cutoff}\nexponent = {exponent}\ndiffuse = [1, 1, 1]\nspecular = [0.6, 0.6, 0.6]\n")
    };
    let cases: Vec<(String, String)> = vec![
        ("ambient only".into(), String::new()),
        ("point".into(), "[[light]]\ntype = \"point\"\nposition = [1.5, 1.5, 1.0]\ndiffuse = [0.9, 0.9, 0.9]\nspecular = [0.6, 0.6, 0.6]\n".into()),
        ("directional".into(), "[[light]]\ntype = \"directional\"\ndirection = [-1, -1, -0.5]\ndiffuse = [0.9, 0.9, 0.9]\nspecular = [0.6, 0.6, 0.6]\n".into()),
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
        // Where the cone ends on the floor, along +x from the sphere: the farthest point lit.
        if let Some(cutoff) = label
            .strip_prefix("spot ")
            .and_then(|l| l.split(' ').next())
            .and_then(|c| c.parse::<f64>().ok())
            .filter(|c| *c < 40.0)
        {
            let s = scene(&format!("{head}{light}{objects}"))?;
            let mut edge = 0.0f64;
            for step in 0..700 {
                let x = 0.55 + 0.002 * step as f64;
                let (px, py) = ctx.pixel_of(&s, DVec3::new(x, 0.0, 0.0));
                if lum(&image, px, py) - lum(&ambient, px, py) > 0.01 {
                    edge = edge.max(ctx.floor_point(&s, (px, py)).x);
                }
            }
            let expected = 3.0 * cutoff.to_radians().tan();
            let at = ctx.pixel_of(&s, DVec3::new(expected, 0.0, 0.0));
            let pixel = (ctx.floor_point(&s, (at.0 + 1, at.1)) - ctx.floor_point(&s, at)).length();
            numbers.push(n(format!("cone edge {cutoff} deg, measured x"), edge));
            numbers.push(n(format!("cone edge {cutoff} deg, 3 tan cutoff"), expected));
            numbers.push(n(format!("cone edge {cutoff} deg, pixel width"), pixel));
        }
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
    let light = DVec3::new(-1.5, 0.4, 0.0);
    let mut distances = (0.0, 0.0);
    for (label, [a, b, c]) in [
        ("constant [1, 0, 0]", [1.0, 0.0, 0.0]),
        ("linear [0, 1, 0]", [0.0, 1.0, 0.0]),
        ("quadratic [0, 0, 1]", [0.0, 0.0, 1.0]),
        ("all [1, 0.5, 0.25]", [1.0, 0.5, 0.25]),
    ] {
        // Each tile's light as bright as makes the floor right under it (0.4 away, lit head
        // on) 0.95: no tile clips (the sheet clamps at 1), the far floor shows, and the
        // near/far ratios do not depend on it.
        let d = light.y;
        let intensity = 0.95 * (a + b * d + c * d * d) / 0.8;
        let coefficients = format!("[{a}, {b}, {c}]");
        let text = format!("[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [0, 3.2, 3.2]\ntarget = [0, 0, 0]\nfov_y = 45\n[shading]\nmodel = \"phong\"\n[[light]]\ntype = \"point\"\nposition = [-1.5, 0.4, 0]\ndiffuse = [{intensity}, {intensity}, {intensity}]\nattenuation = {coefficients}\n[[object]]\nshape = \"plane\"\nsize = 4\nmaterial = {{ ambient = [0, 0, 0], diffuse = [0.8, 0.8, 0.8], specular = [0, 0, 0] }}\n");
        let s = scene(&text)?;
        let image = ctx.render(&s, |_| {})?;
        let near = ctx.pixel_of(&s, DVec3::new(-1.2, 0.0, 0.0));
        let far = ctx.pixel_of(&s, DVec3::new(1.6, 0.0, 0.0));
        distances =
            (ctx.floor_point(&s, near).distance(light), ctx.floor_point(&s, far).distance(light));
        let ratio = lum(&image, near.0, near.1) / lum(&image, far.0, far.1).max(1e-9);
        falloffs.push(ratio);
        numbers.push(n(format!("near over far {label}"), ratio));
        row.push(Tile::new(image, label, format!("near / far {}", fmt(ratio))));
    }
    // The same two pixels in every tile: the cosine's share of the ratio is the constant
    // tile's, and what the terms add is the distance ratio to the power 1 and 2.
    let d_ratio = distances.1 / distances.0;
    numbers.push(n("far over near distance", d_ratio));
    let linear_law = falloffs[1] / falloffs[0];
    let quadratic_law = falloffs[2] / falloffs[0];
    numbers.push(n("linear over constant", linear_law));
    numbers.push(n("quadratic over constant", quadratic_law));
    att.row(row);
    let att_file = ctx.write(&att, "attenuation")?;
    let get = |k: &str| numbers.iter().find(|x| x.name == k).map_or(f64::NAN, |x| x.value);
    Ok(Figure {
        name: "lights",
        title: "Light sources and attenuation",
        text: "Ambient light is uniform and shows no shape. A point light's direction changes across the scene; a directional light's does not. A spot lights a cone: the cutoff sets its width (on the floor 3 units below, a circle of radius 3 tan cutoff) and the exponent concentrates the light towards the axis. Distance attenuation 1/(a + b d + c d^2) on a floor lit from low on one side: with a constant term the near/far ratio is the cosine's alone (the light grazes the far floor); a linear term multiplies it by the ratio of the distances, a quadratic one by its square, not its cube.",
        files: vec![file, att_file],
        claims: vec![
            claim("a wider spot cutoff lights more of the scene (15, 30, 45 degrees)", get("lit share spot 15 deg, exp 2") < get("lit share spot 30 deg, exp 2") && get("lit share spot 30 deg, exp 2") < get("lit share spot 45 deg, exp 2")),
            claim("a larger spot exponent adds less light (0, 8, 32)", get("light added spot 45 deg, exp 0") > get("light added spot 45 deg, exp 8") && get("light added spot 45 deg, exp 8") > get("light added spot 45 deg, exp 32")),
            claim(format!("a linear term divides by d: (near/far) over the constant's is {} against a distance ratio of {} (within 3%)", fmt(linear_law), fmt(d_ratio)), (linear_law / d_ratio - 1.0).abs() < 0.03),
            claim(format!("a quadratic term divides by d^2: {} against {} (within 3%), not d^3 ({})", fmt(quadratic_law), fmt(d_ratio * d_ratio), fmt(d_ratio.powi(3))), (quadratic_law / (d_ratio * d_ratio) - 1.0).abs() < 0.03 && (quadratic_law / d_ratio.powi(3) - 1.0).abs() > 0.1),
            claim(format!("the 15-degree cone ends where 3 tan 15 = {} puts it, within 1.5 pixels (at {})", fmt(get("cone edge 15 deg, 3 tan cutoff")), fmt(get("cone edge 15 deg, measured x"))), (get("cone edge 15 deg, measured x") - get("cone edge 15 deg, 3 tan cutoff")).abs() <= 1.5 * get("cone edge 15 deg, pixel width")),
            claim(format!("the 30-degree cone ends where 3 tan 30 = {} puts it, within 1.5 pixels (at {})", fmt(get("cone edge 30 deg, 3 tan cutoff")), fmt(get("cone edge 30 deg, measured x"))), (get("cone edge 30 deg, measured x") - get("cone edge 30 deg, 3 tan cutoff")).abs() <= 1.5 * get("cone edge 30 deg, pixel width")),
        ],
        numbers,
    })
}
