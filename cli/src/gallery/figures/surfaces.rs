//! The lecture's figures of surfaces that the others leave out: the winding that decides
//! which side of a triangle faces out, Gouraud with averaged normals on a curved mesh, and
//! the constant and linear terms of attenuation softening a point source.

use glam::DVec3;

use super::super::sheet::{Sheet, Tile};
use super::super::Figure;
use super::predict::{row_hits, shade_at};
use super::*;
use vkshade::error::Result;
use vkshade::model::scene::{FrontFace, Geometry, SharedMesh};

/// The pixels where `image` differs from its background and the geometry's `expected`
/// coverage does not agree (per pixel centre, from `row_hits` of `mesh`).
fn coverage_differences(
    ctx: &Ctx,
    scene: &Scene,
    mesh: &Mesh,
    image: &RenderedImage,
    background: DVec3,
) -> usize {
    let mut differ = 0;
    for y in 0..image.height {
        for (x, hit) in row_hits(ctx, scene, mesh, y).iter().enumerate() {
            let shown = (rgb(image, x as u32, y) - background).abs().max_element() > 1e-4;
            differ += usize::from(shown != hit.is_some());
        }
    }
    differ
}

pub(super) fn winding(ctx: &mut Ctx) -> Result<Figure> {
    // Two triangles facing the eye: the left one's vertices p0, p1, p2 run counter-clockwise
    // on the screen, the right one's clockwise.
    let p = [
        [-1.05f32, -0.5, 0.0],
        [-0.25, -0.5, 0.0],
        [-0.65, 0.5, 0.0],
        [0.25, -0.5, 0.0],
        [0.65, 0.5, 0.0],
        [1.05, -0.5, 0.0],
    ];
    let mesh = Mesh {
        positions: p.to_vec(),
        normals: vec![[0.0, 0.0, 1.0]; 6],
        indices: vec![0, 1, 2, 3, 4, 5],
        ..Mesh::default()
    };
    let mut flipped = mesh.clone();
    flipped.flip_winding();
    let shared = SharedMesh::new(mesh.clone())?;
    let base = "[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [0, 0, 3]\nfov_y = 45\n[shading]\nmodel = \"flat\"\n[[light]]\ntype = \"ambient\"\ncolor = [0.15, 0.15, 0.15]\n[[light]]\ntype = \"directional\"\ndirection = [-0.3, -0.2, -1]\ndiffuse = [0.9, 0.9, 0.9]\n[[object]]\nshape = \"plane\"\nmaterial = { ambient = [0.8, 0.6, 0.3], diffuse = [0.8, 0.6, 0.3], specular = [0, 0, 0] }\n";
    let with = |front_face: FrontFace, cull: &str| -> Result<Scene> {
        let mut s = scene(
            &base.replace("model = \"flat\"\n", &format!("model = \"flat\"\ncull = \"{cull}\"\n")),
        )?;
        s.objects[0].geometry = Geometry::Built(shared.clone());
        s.objects[0].front_face = front_face;
        Ok(s)
    };
    let vertex = |i: usize| DVec3::new(p[i][0] as f64, p[i][1] as f64, p[i][2] as f64);
    let centroid = |t: usize| (vertex(3 * t) + vertex(3 * t + 1) + vertex(3 * t + 2)) / 3.0;
    // The normals the two rules give each triangle: counter-clockwise front (vkshade's
    // default), (p1 - p0) x (p2 - p0); the lecture's (p2 - p0) x (p1 - p0), the other way.
    let ccw_normal = |t: usize| {
        let (a, b, c) = (vertex(3 * t), vertex(3 * t + 1), vertex(3 * t + 2));
        (b - a).cross(c - a).normalize()
    };
    let lecture_normal = |t: usize| -ccw_normal(t);
    let mut tiles = Vec::new();
    let mut numbers = Vec::new();
    let mut results = Vec::new();
    for (front_face, cull, label, expected, drawn, normal) in [
        (FrontFace::Ccw, "back", "front_face = ccw", &mesh, 0usize, ccw_normal(0)),
        (FrontFace::Cw, "back", "front_face = cw", &flipped, 1, lecture_normal(1)),
        (FrontFace::Ccw, "none", "ccw, culling off", &mesh, 1, ccw_normal(1)),
    ] {
        let s = with(front_face, cull)?;
        let mut image = ctx.render(&s, |_| {})?;
        // Culling back faces: exactly the front triangle's pixels; culling none: both.
        let differ = if cull == "back" {
            coverage_differences(ctx, &s, expected, &image, BACKGROUND)
        } else {
            let both = Mesh { indices: vec![0, 1, 2, 3, 5, 4], ..mesh.clone() };
            coverage_differences(ctx, &s, &both, &image, BACKGROUND)
        };
        // The drawn triangle's centre, lit as its normal by that rule says (flat: at the
        // centroid).
        let c = centroid(drawn);
        let (x, y) = ctx.pixel_of(&s, c);
        let measured = rgb(&image, x, y);
        let predicted = shade_at(ctx, &s, c, normal);
        let error = (measured - predicted).abs().max_element();
        let facing = normal.z > 0.0;
        numbers.push(n(
            format!("{label}: pixels covered otherwise than the winding says"),
            differ as f64,
        ));
        numbers.push(n(format!("{label}: lit triangle's centre, difference from f64"), error));
        results.push((differ, error, facing, luminance(measured)));
        for (k, colour) in
            [[1.0, 0.2, 0.2], [0.2, 1.0, 0.2], [0.3, 0.5, 1.0]].into_iter().enumerate()
        {
            for t in 0..2 {
                mark_with(
                    &mut image,
                    ctx.pixel_of(&s, vertex(3 * t + k)),
                    colour,
                    1 + ctx.tile / 64,
                );
            }
        }
        let note = if cull == "none" {
            "right: its back, ambient only"
        } else if drawn == 0 {
            "left drawn: p0 p1 p2 ccw"
        } else {
            "right drawn: p0 p1 p2 cw"
        };
        tiles.push(Tile::new(image, label, note));
    }
    let mut sheet = Sheet::new("Winding: p0 (red), p1 (green), p2 (blue) counter-clockwise on the left, clockwise on the right");
    sheet.row(tiles);
    let file = ctx.write(&sheet, "winding")?;
    let [ccw, cw, none] = [results[0], results[1], results[2]];
    Ok(Figure {
        name: "winding",
        title: "Winding: which side of a triangle faces out",
        text: "A triangle's vertex order decides its normal, and so which side is its front. vkshade, like OpenGL and Vulkan by default, takes the counter-clockwise order as seen from outside (front_face = \"ccw\"): the normal is (p1 - p0) x (p2 - p0). The lecture writes it (p2 - p0) x (p1 - p0), which points out of a face whose vertices run clockwise: that is front_face = \"cw\". With back faces culled only the front triangle is drawn; with culling off, the other shows its back, whose normal points away from the light and the eye: ambient light only.",
        files: vec![file],
        claims: vec![
            claim(format!("front_face = ccw draws exactly the counter-clockwise triangle's pixels ({} differ), lit as (p1 - p0) x (p2 - p0) towards the eye says (f64 at its centre: {}, under 1e-3)", ccw.0, fmt(ccw.1)), ccw.0 == 0 && ccw.1 < 1e-3 && ccw.2),
            claim(format!("front_face = cw draws exactly the clockwise one ({} differ), lit as the lecture's (p2 - p0) x (p1 - p0) towards the eye says (f64: {}, under 1e-3)", cw.0, fmt(cw.1)), cw.0 == 0 && cw.1 < 1e-3 && cw.2),
            claim(format!("with culling off the clockwise triangle shows its back: both drawn ({} pixels differ), the back lit by ambient light alone, as its normal pointing away says (f64: {}, luminance {})", none.0, fmt(none.1), fmt(none.3)), none.0 == 0 && none.1 < 1e-3 && !none.2),
        ],
        numbers,
    })
}

pub(super) fn averaged_sphere(ctx: &mut Ctx) -> Result<Figure> {
    let material = "diffuse = [0.7, 0.3, 0.2], specular = [0.6, 0.6, 0.6], shininess = 30";
    let with = |normals: &str| {
        scene(
            &sphere_scene(12, "gouraud", material, POINT)
                .replace("shape = \"sphere\"\n", &format!("shape = \"sphere\"\n{normals}")),
        )
    };
    let exact = with("")?;
    let truth = ctx.truth(&exact, 1)?;
    let mut tiles = Vec::new();
    let mut errors = Vec::new();
    let mut numbers = Vec::new();
    let mut renders: Vec<RenderedImage> = Vec::new();
    for (label, normals) in [
        ("exact normals", ""),
        ("averaged, by angle", "normals = \"smooth\"\nnormal_weighting = \"angle\"\n"),
        ("averaged, plain sum", "normals = \"smooth\"\nnormal_weighting = \"uniform\"\n"),
    ] {
        let s = with(normals)?;
        let image = ctx.render(&s, |_| {})?;
        let e = rmse(&image, &truth);
        // Against Gouraud with the exact normals: the normals' own share of the error.
        let from_exact = renders.first().map_or(0.0, |first| rmse(&image, first));
        renders.push(image.clone());
        let between = if renders.len() == 3 { rmse(&renders[1], &renders[2]) } else { 0.0 };
        numbers.push(n(format!("rmse against the previous tile, {label}"), between));
        // How far the mesh's normals are from the sphere's (the position's direction).
        let mesh = first_mesh(&ctx.sabotaged(&s))?;
        let angles: Vec<f64> = mesh
            .positions
            .iter()
            .zip(&mesh.normals)
            .map(|(p, q)| {
                let (p, q) = (glam::Vec3::from(*p).as_dvec3(), glam::Vec3::from(*q).as_dvec3());
                p.angle_between(q).to_degrees()
            })
            .collect();
        let off = angles.iter().copied().fold(0.0, f64::max);
        let mean_off = angles.iter().sum::<f64>() / angles.len().max(1) as f64;
        numbers.push(n(format!("mean normal error degrees, {label}"), mean_off));
        numbers.push(n(format!("rmse gouraud 12 segments, {label}"), e));
        numbers.push(n(format!("largest normal error degrees, {label}"), off));
        numbers.push(n(format!("rmse against exact normals, {label}"), from_exact));
        errors.push((from_exact, off, mean_off));
        let note = if from_exact > 0.0 {
            format!("{} from exact normals", fmt(from_exact))
        } else {
            format!("RMSE {} to the truth", fmt(e))
        };
        tiles.push(Tile::new(image, format!("Gouraud, {label}"), note));
    }
    tiles.push(Tile::new(truth, "exact (ray cast)", "the truth"));
    let mut sheet = Sheet::new(
        "Gouraud on a 12-segment sphere: exact normals, and normals averaged from the faces",
    );
    sheet.row(tiles);
    let file = ctx.write(&sheet, "averaged_sphere")?;
    let [(angle_e, angle_off, angle_mean), (sum_e, sum_off, sum_mean)] = [errors[1], errors[2]];
    let between = rmse(&renders[1], &renders[2]);
    Ok(Figure {
        name: "averaged_sphere",
        title: "Gouraud with averaged normals on a curved mesh",
        text: "The other spheres of the gallery use the sphere's exact normals. A mesh read from a file has only its faces: its vertex normals are averaged from them, and on a coarse mesh they are off the surface's. Averaged by the corners' angles (vkshade's default) they stay closer to the exact ones; the plain sum counts each triangle, and a UV sphere's quads are cut into two triangles that meet some vertices twice and others once, so the plain sum tilts those normals further. Rendered with Gouraud, each averaged tile differs from the exact normals' (which of the two errors shows more in the image depends on where the tilted vertices are seen; here the plain sum's lie mostly near the poles, at the image's edge).",
        files: vec![file],
        claims: vec![
            claim(format!("averaged normals are off the sphere's, by angle less than by the plain sum: {angle_mean:.2} against {sum_mean:.2} degrees on average, up to {angle_off:.1} and {sum_off:.1}"), angle_off > 0.5 && angle_mean < sum_mean && angle_off < sum_off),
            claim(format!("Gouraud shows the weighting: the two averaged tiles differ by an RMSE of {} (more than 2e-4), and each differs from the exact normals' ({} by angle, {} by the plain sum)", fmt(between), fmt(angle_e), fmt(sum_e)), between > 2e-4 && angle_e > 2e-4 && sum_e > 2e-4),
        ],
        numbers,
    })
}

pub(super) fn soften(ctx: &mut Ctx) -> Result<Figure> {
    // A point light 0.5 above a floor, seen from above: 1 / (a + b d + c d^2) with the
    // quadratic term alone, then a constant term, then a linear one too. Each tile's light is
    // as bright as makes the floor under it 0.9 (no tile clips).
    let h = 0.5;
    let cases = [
        ("quadratic alone [0, 0, 1]", [0.0, 0.0, 1.0]),
        ("linear alone [0, 1, 0]", [0.0, 1.0, 0.0]),
        ("constant + quadratic [1, 0, 1]", [1.0, 0.0, 1.0]),
        ("all three [1, 1, 1]", [1.0, 1.0, 1.0]),
    ];
    let mut tiles = Vec::new();
    let mut numbers = Vec::new();
    let mut measured_radii = Vec::new();
    let mut worst_miss = 0.0f64;
    for (label, [a, b, c]) in cases {
        let intensity = 0.9 * (a + b * h + c * h * h) / 0.8;
        let text = format!("[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [0, 1.8, 1.8]\ntarget = [0, 0, 0]\nfov_y = 45\n[shading]\nmodel = \"phong\"\n[[light]]\ntype = \"point\"\nposition = [0, {h}, 0]\ndiffuse = [{intensity}, {intensity}, {intensity}]\nattenuation = [{a}, {b}, {c}]\n[[object]]\nshape = \"plane\"\nsize = 4\nmaterial = {{ ambient = [0, 0, 0], diffuse = [0.8, 0.8, 0.8], specular = [0, 0, 0] }}\n");
        let s = scene(&text)?;
        let image = ctx.render(&s, |_| {})?;
        // The floor's light at distance r from the foot of the light, in f64: k_d I cos / att.
        let f = |r: f64| {
            let d = (h * h + r * r).sqrt();
            0.8 * intensity * (h / d) / (a + b * d + c * d * d)
        };
        let (mut lo, mut hi) = (0.0, 10.0);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if f(mid) > 0.5 * f(0.0) {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let predicted = 0.5 * (lo + hi);
        // Measured: the farthest floor point along +x still at half the peak or more.
        let peak = lum(&image, ctx.pixel_of(&s, DVec3::ZERO).0, ctx.pixel_of(&s, DVec3::ZERO).1);
        let mut radius = 0.0f64;
        for step in 0..800 {
            let (px, py) = ctx.pixel_of(&s, DVec3::new(0.002 * step as f64, 0.0, 0.0));
            if lum(&image, px, py) >= 0.5 * peak {
                radius = radius.max(ctx.floor_point(&s, (px, py)).x);
            }
        }
        let at = ctx.pixel_of(&s, DVec3::new(predicted, 0.0, 0.0));
        let pixel = (ctx.floor_point(&s, (at.0 + 1, at.1)) - ctx.floor_point(&s, at)).length();
        worst_miss = worst_miss.max((radius - predicted).abs() / pixel);
        numbers.push(n(format!("half-light radius {label}"), radius));
        numbers.push(n(format!("half-light radius predicted {label}"), predicted));
        measured_radii.push(radius);
        tiles.push(Tile::new(image, label, format!("half at r = {}", fmt(radius))));
    }
    numbers.push(n("largest miss in pixels", worst_miss));
    let mut sheet =
        Sheet::new("A point light 0.5 above the floor: the constant and linear terms soften it");
    sheet.row(tiles);
    let file = ctx.write(&sheet, "soften")?;
    let wider = measured_radii.iter().skip(1).all(|r| *r > measured_radii[0]);
    Ok(Figure {
        name: "soften",
        title: "The constant and linear terms soften the point source",
        text: "Light from a point falls off as 1/d^2, so a light close to a surface makes a small, harsh hot spot: the floor right under it is far brighter than a little way off. A constant term a caps 1/(a + c d^2) at 1/a near the light, and a linear term b d falls more slowly than the square: either spreads the hot spot. Each tile is scaled so the floor under the light is equally bright; the radius at which the floor has half that light is smallest under the quadratic term alone (with a constant term alone it would be the cosine's, 0.87).",
        files: vec![file],
        claims: vec![
            claim(format!("every mix with a constant or a linear term spreads the hot spot wider than the quadratic term alone: half-light radii {} (each where the equation puts it, within {:.1} pixels, at most 2)", measured_radii.iter().map(|r| fmt(*r)).collect::<Vec<_>>().join(", "), worst_miss), wider && worst_miss <= 2.0),
        ],
        numbers,
    })
}
