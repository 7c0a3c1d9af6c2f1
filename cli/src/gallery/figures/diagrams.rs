//! The lecture's drawn figures, each tied to a render: the vectors l, n, r, v and h at a
//! marked point of a lit sphere (with the halfway relation and its "if coplanar"), and the
//! curves (cos theta)^alpha of plastic and metal beside the highlights they make.

use glam::DVec3;
use plotters::prelude::*;

use super::super::sheet::{legend_and_present, write_rgb, Sheet, Tile};
use super::super::Figure;
use super::predict::{interpolate, on_sphere, row_hits, shade_at};
use super::*;
use vkshade::error::{Error, Result};

/// The unit vectors of the equation at surface point `p` with normal `n`: to the light `l`,
/// to the eye `v`, the reflection `r = 2 (n.l) n - l` and the halfway vector `h`.
struct Vectors {
    n: DVec3,
    l: DVec3,
    v: DVec3,
    r: DVec3,
    h: DVec3,
}

impl Vectors {
    fn at(p: DVec3, n: DVec3, l: DVec3, eye: DVec3) -> Vectors {
        let v = (eye - p).normalize();
        Vectors { n, l, v, r: 2.0 * n.dot(l) * n - l, h: (l + v).normalize() }
    }

    /// Degrees between v and r, and between n and h.
    fn angles(&self) -> (f64, f64) {
        (self.v.angle_between(self.r).to_degrees(), self.n.angle_between(self.h).to_degrees())
    }
}

const TO_LIGHT: DVec3 = DVec3::new(-0.55, 0.45, 0.7);

pub(super) fn vectors(ctx: &mut Ctx) -> Result<Figure> {
    // A directional light; the eye on +z. The plane through the sphere's centre that holds
    // the direction to the light and the eye holds, at each of its surface points, n, l, v,
    // r and h: there the halfway relation is exact.
    let l = TO_LIGHT.normalize();
    let eye = DVec3::new(0.0, 0.0, 3.2);
    let text = |model: &str, material: &str| {
        format!("[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [0, 0, 3.2]\nfov_y = 40\n[shading]\nmodel = \"phong\"\nspecular = \"{model}\"\n[[light]]\ntype = \"ambient\"\ncolor = [0.1, 0.1, 0.1]\n[[light]]\ntype = \"directional\"\ndirection = [{}, {}, {}]\ndiffuse = [0.7, 0.7, 0.7]\nspecular = [1, 1, 1]\n[[object]]\nshape = \"sphere\"\nsegments = 96\nrings = 48\nmaterial = {{ {material} }}\n", -l.x, -l.y, -l.z)
    };
    let material = "ambient = [0.25, 0.3, 0.5], diffuse = [0.25, 0.3, 0.5], specular = [0.5, 0.5, 0.5], shininess = 20";
    let phong = scene(&text("phong", material))?;
    let blinn = scene(&text("blinn", material))?;
    // The marked point: in that plane, its normal 12 degrees from the halfway vector of the
    // sphere's centre, towards the eye.
    let axis = l.cross(eye.normalize()).normalize();
    let halfway = (l + eye.normalize()).normalize();
    let normal = glam::DQuat::from_axis_angle(axis, 12f64.to_radians()) * halfway;
    let pixel = ctx.pixel_of(&phong, normal);
    let q = on_sphere(ctx, &phong, pixel, DVec3::ZERO, 1.0).unwrap_or(normal);
    let mut errors = Vec::new();
    let mut images = Vec::new();
    for s in [&phong, &blinn] {
        let image = ctx.render(s, |_| {})?;
        let predicted = shade_at(ctx, s, q, q.normalize());
        errors.push((rgb(&image, pixel.0, pixel.1) - predicted).abs().max_element());
        images.push(image);
    }
    // The diagram's vectors, exactly in the plane; and a point 20 degrees out of it, where
    // the halfway angle is not half the reflection angle.
    let at = Vectors::at(normal, normal, l, eye);
    let (vr, nh) = at.angles();
    let aside =
        glam::DQuat::from_axis_angle(halfway.cross(axis).normalize(), 20f64.to_radians()) * normal;
    let (vr_aside, nh_aside) = Vectors::at(aside, aside, l, eye).angles();
    let plot = "vectors.png".to_string();
    draw_vectors(&ctx.dir.join(&plot), &at, axis, (vr, nh))?;
    let mut tiles = Vec::new();
    for (mut image, label) in images.into_iter().zip(["Phong (v.r)^20", "Blinn (n.h)^80"]) {
        mark_with(&mut image, pixel, [0.1, 1.0, 0.2], 1 + ctx.tile / 64);
        tiles.push(Tile::new(image, label, "+: the drawn point"));
    }
    let mut sheet = Sheet::new("The point the diagram draws, on the lit sphere");
    sheet.row(tiles);
    let renders = ctx.write(&sheet, "vectors_renders")?;
    let worst = errors.iter().copied().fold(0.0, f64::max);
    Ok(Figure {
        name: "vectors",
        title: "The vectors l, n, r, v and h",
        text: "At a surface point the equation needs the unit normal n, the direction to the light l, the direction to the eye v, the mirror reflection of l about n, r = 2 (n.l) n - l, and the halfway vector h = (l + v) / |l + v|. Phong's specular term compares v with r, Blinn's compares n with h. If l, n and v are coplanar, the angle between n and h is exactly half the angle between v and r, which is why beta = 4 alpha makes (n.h)^beta close to (v.r)^alpha; out of that plane the angle between n and h is more than half. The diagram draws the vectors at the marked point, in the plane of the light, the eye and the sphere's centre.",
        files: vec![plot, renders],
        claims: vec![claim(
            format!("at the marked point the renders are the equation with these vectors: Phong's (v.r)^alpha and Blinn's (n.h)^(4 alpha) (f64, largest difference {}, under 1e-3); there, coplanar, n to h is {nh:.2} degrees, half of v to r ({vr:.2}); 20 degrees out of the plane it is more than half: {nh_aside:.2} against half of {vr_aside:.2}", fmt(worst)),
            worst < 1e-3 && (2.0 * nh - vr).abs() < 1e-9 && 2.0 * nh_aside - vr_aside > 0.1,
        )],
        numbers: vec![
            n("angle v to r degrees", vr),
            n("angle n to h degrees", nh),
            n("out of the plane: angle v to r degrees", vr_aside),
            n("out of the plane: angle n to h degrees", nh_aside),
            n("phong at the point, difference from f64", errors[0]),
            n("blinn at the point, difference from f64", errors[1]),
        ],
    })
}

/// The diagram: the tangent line and an arc of the surface, and the five vectors from the
/// point, drawn in the plane whose normal is `axis` (n up).
fn draw_vectors(
    path: &std::path::Path,
    at: &Vectors,
    axis: DVec3,
    (vr, nh): (f64, f64),
) -> Result<()> {
    let (width, height) = (560u32, 420u32);
    let fail = |e: String| Error::tool("gallery", format!("{}: {e}", path.display()));
    let up = at.n;
    let side = up.cross(axis).normalize();
    let flat = |d: DVec3| (d.dot(side), d.dot(up));
    let mut buffer = vec![255u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (width, height)).into_drawing_area();
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("l, n, r, v, h in the plane of light and eye: v to r {vr:.1} deg, n to h {nh:.1} deg"),
                ("sans-serif", 15),
            )
            .margin(12)
            .build_cartesian_2d(-1.5..1.5, -0.35..1.3)
            .map_err(|e| fail(e.to_string()))?;
        // The surface: its tangent at the point and the sphere's arc (radius 1 about (0, -1)).
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(-1.4, 0.0), (1.4, 0.0)],
                RGBColor(150, 150, 150).stroke_width(1),
            )))
            .map_err(|e| fail(e.to_string()))?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                (0..=60)
                    .map(|k| {
                        let t = (-50.0 + 100.0 * k as f64 / 60.0).to_radians();
                        (t.sin(), t.cos() - 1.0)
                    })
                    .collect::<Vec<_>>(),
                RGBColor(60, 60, 60).stroke_width(3),
            )))
            .map_err(|e| fail(e.to_string()))?;
        for (name, d, colour) in [
            ("n", at.n, RGBColor(0, 0, 0)),
            ("l", at.l, RGBColor(230, 140, 0)),
            ("r", at.r, RGBColor(200, 30, 30)),
            ("v", at.v, RGBColor(30, 80, 220)),
            ("h", at.h, RGBColor(20, 150, 60)),
        ] {
            let (x, y) = flat(d);
            // The arrow and its head: two strokes back from the tip, 26 degrees either side.
            let head = |turn: f64| {
                let a = (-y).atan2(-x) + turn;
                (x + 0.12 * a.cos(), y + 0.12 * a.sin())
            };
            let style = colour.stroke_width(3);
            chart
                .draw_series([
                    PathElement::new(vec![(0.0, 0.0), (x, y)], style),
                    PathElement::new(vec![head(0.45), (x, y), head(-0.45)], style),
                ])
                .map_err(|e| fail(e.to_string()))?;
            chart
                .draw_series(std::iter::once(Text::new(
                    name.to_string(),
                    (x * 1.12 - 0.03, y * 1.12 + 0.06),
                    ("sans-serif", 20).into_font().color(&colour),
                )))
                .map_err(|e| fail(e.to_string()))?;
        }
        chart
            .draw_series(std::iter::once(Text::new(
                "the surface (an arc of the sphere) and its tangent at the point".to_string(),
                (-1.45, 0.1),
                ("sans-serif", 13).into_font().color(&RGBColor(90, 90, 90)),
            )))
            .map_err(|e| fail(e.to_string()))?;
        root.present().map_err(|e| fail(e.to_string()))?;
    }
    write_rgb(path, width, height, buffer)
}

pub(super) fn shininess_curve(ctx: &mut Ctx) -> Result<Figure> {
    let l = TO_LIGHT.normalize();
    let alphas = [5.0f64, 10.0, 100.0, 200.0];
    let colours = [
        RGBColor(230, 120, 0),
        RGBColor(200, 30, 30),
        RGBColor(30, 80, 220),
        RGBColor(20, 140, 60),
    ];
    let mut tiles = Vec::new();
    let mut numbers = Vec::new();
    let mut measured_points = Vec::new();
    let (mut worst, mut worst_half) = (0.0f64, 0.0f64);
    for &alpha in &alphas {
        let s = scene(&format!("[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [0, 0, 3.2]\nfov_y = 40\n[shading]\nmodel = \"phong\"\nspecular = \"phong\"\n[[light]]\ntype = \"directional\"\ndirection = [{}, {}, {}]\nspecular = [1, 1, 1]\n[[object]]\nshape = \"sphere\"\nsegments = 96\nrings = 48\nmaterial = {{ ambient = [0, 0, 0], diffuse = [0, 0, 0], specular = [1, 1, 1], shininess = {alpha} }}\n", -l.x, -l.y, -l.z))?;
        let image = ctx.render(&s, |_| {})?;
        let eye = ctx.settings(&s).camera.eye;
        // The row through the highlight as the equation puts it: where n is the halfway
        // vector of l and the direction to the eye.
        let peak_point = (l + eye.normalize()).normalize();
        let (_, row) = ctx.pixel_of(&s, peak_point);
        // Each pixel's point and normal as Phong shading has them: on the mesh's triangle,
        // the vertex normals interpolated and renormalised.
        let mesh = first_mesh(&s)?;
        let mut points = Vec::new();
        for (x, hit) in row_hits(ctx, &s, &mesh, row).into_iter().enumerate() {
            let Some(hit) = hit else { continue };
            let (q, normal) = interpolate(&mesh, &hit);
            let at = Vectors::at(q, normal, l, eye);
            if at.n.dot(l) <= 0.0 {
                continue;
            }
            let (theta, _) = at.angles();
            let predicted = at.v.dot(at.r).max(0.0).powf(alpha);
            let measured = lum(&image, x as u32, row);
            worst = worst.max((measured - predicted).abs());
            points.push((theta, measured));
        }
        // Half the peak: at theta = acos(0.5^(1/alpha)); measured, the widest angle of the
        // row still at half its brightest or more, within the angle one pixel spans there.
        let half = 0.5f64.powf(1.0 / alpha).acos().to_degrees();
        let top = points.iter().map(|p| p.1).fold(0.0, f64::max);
        let measured_half =
            points.iter().filter(|p| p.1 >= 0.5 * top).map(|p| p.0).fold(0.0, f64::max);
        let mut sorted: Vec<f64> = points.iter().map(|p| p.0).collect();
        sorted.sort_by(f64::total_cmp);
        let step = sorted.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max);
        worst_half = worst_half.max((measured_half - half).abs() / step.max(1e-9));
        numbers.push(n(format!("half-peak angle alpha {alpha}, predicted degrees"), half));
        numbers.push(n(format!("half-peak angle alpha {alpha}, measured degrees"), measured_half));
        measured_points.push(points);
        let kind = if alpha <= 10.0 { "plastic" } else { "metal" };
        tiles.push(Tile::new(
            image,
            format!("alpha {alpha} ({kind})"),
            format!("half at {half:.1} deg"),
        ));
    }
    numbers.push(n("largest difference from (v.r)^alpha", worst));
    numbers.push(n("largest half-angle miss in pixels", worst_half));
    let plot = "shininess_curve.png".to_string();
    draw_curves(&ctx.dir.join(&plot), &alphas, &colours, &measured_points)?;
    let mut sheet =
        Sheet::new("Phong highlights of plastic (alpha 5, 10) and metal (alpha 100, 200)");
    sheet.row(tiles);
    let renders = ctx.write(&sheet, "shininess_curve_renders")?;
    Ok(Figure {
        name: "shininess_curve",
        title: "The cosine power: plastic and metal",
        text: "The specular term falls with (cos theta)^alpha, theta the angle between the reflected light r and the direction to the eye v. The lecture's plastic has alpha 5 to 10: a wide, soft highlight; its metal 100 to 200: a small, sharp one. The curves are (cos theta)^alpha; the dots are the rendered highlights' pixels along the row through the highlight, each at the angle theta of the point it shows (on the 96-segment mesh, with the normal Phong shading interpolates there).",
        files: vec![plot, renders],
        claims: vec![
            claim(format!("the rendered highlights follow (cos theta)^alpha: largest difference {} over the rows (under 1e-3; each pixel at the angle of its point and interpolated normal) for alpha 5, 10, 100 and 200", fmt(worst)), worst < 1e-3 && measured_points.iter().all(|p| p.len() > 4)),
            claim(format!("plastic's highlight is wide and metal's small: half the peak at {} degrees, measured on the images within {:.1} pixels' angle (at most 1.5)", alphas.iter().map(|a| format!("{:.1}", 0.5f64.powf(1.0 / a).acos().to_degrees())).collect::<Vec<_>>().join(", "), worst_half), worst_half <= 1.5),
        ],
        numbers,
    })
}

/// (cos theta)^alpha for each alpha, with the measured points over them.
fn draw_curves(
    path: &std::path::Path,
    alphas: &[f64],
    colours: &[RGBColor],
    points: &[Vec<(f64, f64)>],
) -> Result<()> {
    let (width, height) = (720u32, 400u32);
    let fail = |e: String| Error::tool("gallery", format!("{}: {e}", path.display()));
    let mut buffer = vec![255u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (width, height)).into_drawing_area();
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "(cos theta)^alpha: curves, and the rendered pixels as dots",
                ("sans-serif", 16),
            )
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(56)
            .build_cartesian_2d(0.0..60.0, 0.0..1.05)
            .map_err(|e| fail(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc("theta, the angle between r and v (degrees)")
            .y_desc("(v.r)^alpha, specular luminance")
            .label_style(("sans-serif", 12))
            .draw()
            .map_err(|e| fail(e.to_string()))?;
        for ((&alpha, &colour), measured) in alphas.iter().zip(colours).zip(points) {
            let kind = if alpha <= 10.0 { "plastic" } else { "metal" };
            chart
                .draw_series(LineSeries::new(
                    (0..=600).map(|k| {
                        let t = k as f64 / 10.0;
                        (t, t.to_radians().cos().powf(alpha))
                    }),
                    colour.stroke_width(2),
                ))
                .map_err(|e| fail(e.to_string()))?
                .label(format!("alpha {alpha} ({kind})"))
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 16, y)], colour.stroke_width(2))
                });
            chart
                .draw_series(
                    measured
                        .iter()
                        .filter(|p| p.0 <= 60.0)
                        .map(|&(t, v)| Circle::new((t, v), 2, colour.filled())),
                )
                .map_err(|e| fail(e.to_string()))?;
        }
        legend_and_present(&mut chart, &root).map_err(fail)?;
    }
    write_rgb(path, width, height, buffer)
}
