//! Figures of normals and geometry: averaged, creased, parametric and implicit normals,
//! perspective, orientation, T-junctions and the polygonal silhouette.

use glam::DVec3;
use std::path::Path;

use super::super::sheet::{Sheet, Tile};
use super::super::Figure;
use super::*;
use vkshade::error::{Error, Result};
use vkshade::model::mesh::{mesh_with_normals, Mesh, Topology};
use vkshade::model::scene::{Interpolation, NormalMode, ShadingModel};
use vkshade::model::{ColorFormat, RenderedImage};

fn topology(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Topology {
    Topology {
        positions: positions.iter().map(|&p| DVec3::from(p)).collect(),
        triangles: triangles.to_vec(),
        ..Topology::default()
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

pub(super) fn normals(ctx: &mut Ctx) -> Result<Figure> {
    // The roof, averaged and with crease splitting.
    // Its geometry only: the figure's materials are its own (and the MTL file is not at hand).
    let geometry: String = include_str!("../../../assets/roof.obj")
        .lines()
        .filter(|l| !l.starts_with("mtllib") && !l.starts_with("usemtl"))
        .map(|l| format!("{l}\n"))
        .collect();
    let roof = vkshade::model::mesh::parse_obj(geometry.as_bytes(), Path::new("roof.obj"))?;
    let smooth = mesh_with_normals(&roof, NormalMode::Smooth, 180.0);
    let creased = mesh_with_normals(&roof, NormalMode::Smooth, ctx.crease(60.0));
    let top = smooth.positions.iter().map(|p| p[1]).fold(f32::NEG_INFINITY, f32::max);
    let ridge = largest_angle(&smooth, &creased, |p| p[1] == top);
    // The averaged normal at a ridge vertex, against the vertical and a slope's own normal.
    let at_ridge = smooth.positions.iter().position(|p| p[1] == top).unwrap_or(0);
    let averaged = glam::Vec3::from(smooth.normals[at_ridge]).as_dvec3();
    let tilt = averaged.angle_between(DVec3::Y).to_degrees();
    let slope =
        vkshade::model::mesh::face_normal(roof.corner(0, 0), roof.corner(0, 1), roof.corner(0, 2));
    let from_slope = averaged.angle_between(slope).to_degrees();
    // The two slopes' normals, apart by the ridge's angle (the faces facing up, against the
    // first one's; the gable ends face sideways).
    let slopes_apart = (0..roof.triangles.len())
        .map(|t| {
            vkshade::model::mesh::face_normal(
                roof.corner(t, 0),
                roof.corner(t, 1),
                roof.corner(t, 2),
            )
        })
        .filter(|n| n.y > 0.1)
        .map(|n| n.angle_between(slope).to_degrees())
        .fold(0.0, f64::max);
    // The creased mesh's ridge: the vertex normal nearest the slope's own (split off from the
    // other slope and the gable, it is that slope's normal).
    let creased_from_slope = creased
        .positions
        .iter()
        .zip(&creased.normals)
        .filter(|(p, _)| p[1] == top)
        .map(|(_, n)| glam::Vec3::from(*n).as_dvec3().angle_between(slope).to_degrees())
        .fold(f64::INFINITY, f64::min);
    let roof_scene = scene("[output]\nbackground = [0.55, 0.65, 0.8]\n[camera]\neye = [1.3, 2.6, 3.3]\ntarget = [0, 0.35, 0]\nfov_y = 40\n[shading]\nmodel = \"phong\"\n[[light]]\ntype = \"ambient\"\ncolor = [0.2, 0.2, 0.2]\n[[light]]\ntype = \"directional\"\ndirection = [-1.0, -0.5, -0.4]\ndiffuse = [0.9, 0.85, 0.75]\nspecular = [0.4, 0.4, 0.4]\n[[object]]\nshape = \"cube\"\nmaterial = { ambient = [0.6, 0.25, 0.2], diffuse = [0.7, 0.3, 0.22], specular = [0.2, 0.2, 0.2], shininess = 12 }\n")?;
    let a = ctx.render_meshes(&roof_scene, std::slice::from_ref(&smooth), |_| {})?;
    let b = ctx.render_meshes(&roof_scene, std::slice::from_ref(&creased), |_| {})?;
    let roof_difference = rmse(&a, &b);
    // What the averaged roof's pixels should be: the equation with its own normals, in f64.
    let averaged_error = super::predict::phong_error(ctx, &roof_scene, &smooth, &a);
    // The roof without its gable ends, two slopes only: averaged, its ridge normal is the two
    // slopes' mean, vertical, and at the ridge the roof is lit as a horizontal plane would be.
    let slopes_only = Topology {
        triangles: (0..roof.triangles.len())
            .filter(|&t| {
                let f = vkshade::model::mesh::face_normal(
                    roof.corner(t, 0),
                    roof.corner(t, 1),
                    roof.corner(t, 2),
                );
                f.y > 0.1
            })
            .map(|t| roof.triangles[t])
            .collect(),
        ..roof.clone()
    };
    let plane_like = mesh_with_normals(&slopes_only, NormalMode::Smooth, ctx.crease(180.0));
    let ridge_from_vertical = plane_like
        .positions
        .iter()
        .zip(&plane_like.normals)
        .filter(|(p, _)| p[1] == top)
        .map(|(_, n)| glam::Vec3::from(*n).as_dvec3().angle_between(DVec3::Y).to_degrees())
        .fold(0.0, f64::max);
    let g = ctx.render_meshes(&roof_scene, std::slice::from_ref(&plane_like), |_| {})?;
    let plane_error = super::predict::phong_error(ctx, &roof_scene, &plane_like, &g);
    // The same slopes rendered as a horizontal plane through the ridge would be: its normal
    // everywhere the ridge's.
    let mut flat_roof = plane_like.clone();
    flat_roof.normals.iter_mut().for_each(|n| *n = [0.0, 1.0, 0.0]);
    let ridge_pixels = {
        let mut worst = 0.0f64;
        let h = ctx.render_meshes(&roof_scene, std::slice::from_ref(&flat_roof), |_| {})?;
        for p in &plane_like.positions {
            if p[1] == top {
                let q = glam::Vec3::from(*p).as_dvec3();
                // A step inside the roof from the ridge's end, on the ridge line.
                let inner = q + (DVec3::new(0.0, q.y, 0.0) - q) * 0.1;
                let (x, y) = ctx.pixel_of(&roof_scene, inner);
                worst = worst.max((lum(&g, x, y) - lum(&h, x, y)).abs());
            }
        }
        worst
    };

    // A sphere's parametric normals (the cross product of the partial derivatives) against
    // its implicit ones (the gradient of x^2 + y^2 + z^2 - r^2, the position normalised).
    let ball = scene(&sphere_scene(
        16,
        "phong",
        "diffuse = [0.3, 0.6, 0.3], specular = [0.5, 0.5, 0.5], shininess = 30",
        POINT,
    ))?;
    let parametric = vkshade::model::mesh::object_mesh(&ball.objects[0])?;
    let mut implicit = parametric.clone();
    for (p, normal) in implicit.positions.iter().zip(implicit.normals.iter_mut()) {
        let g = vkshade::model::mesh::sphere_implicit_normal(glam::Vec3::from(*p).as_dvec3());
        *normal = g.as_vec3().to_array();
    }
    let sphere_angle = largest_angle(&parametric, &implicit, |_| true);
    let c = ctx.render_meshes(&ball, std::slice::from_ref(&parametric), |_| {})?;
    let d = ctx.render_meshes(&ball, std::slice::from_ref(&implicit), |_| {})?;
    let sphere_difference = rmse(&c, &d);

    // A cube whose faces are wound the wrong way: face normals point inwards.
    let cube = scene("[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [1.8, 1.5, 2.4]\nfov_y = 40\n[shading]\nmodel = \"flat\"\ncull = \"none\"\n[[light]]\ntype = \"ambient\"\ncolor = [0.15, 0.15, 0.15]\n[[light]]\ntype = \"directional\"\ndirection = [-0.4, -1.0, -0.7]\ndiffuse = [0.9, 0.9, 0.9]\n[[object]]\nshape = \"cube\"\nsize = 1.2\nnormals = \"flat\"\nmaterial = { ambient = [0.9, 0.6, 0.2], diffuse = [0.9, 0.6, 0.2], specular = [0, 0, 0] }\n")?;
    let outward = vkshade::model::mesh::scene_meshes(&cube)?;
    let mut reversed =
        vkshade::model::mesh::shape_topology(&vkshade::model::scene::Shape::Cube { size: 1.2 });
    for t in &mut reversed.triangles {
        t.swap(1, 2);
    }
    let inward = mesh_with_normals(&reversed, NormalMode::Flat, 180.0);
    let e = ctx.render_meshes(&cube, &outward, |_| {})?;
    let f = ctx.render_meshes(&cube, std::slice::from_ref(&inward), |_| {})?;
    let (good, bad) = (mean_luminance(&e, BACKGROUND), mean_luminance(&f, BACKGROUND));
    // The right cube under its ambient light alone: what the inward one should show.
    let mut unlit = cube.clone();
    unlit.lights.retain(|l| l.kind == vkshade::model::scene::LightKind::Ambient);
    let ambient_alone = ctx.render_meshes(&unlit, &outward, |_| {})?;
    let inward_against_ambient = rmse(&f, &ambient_alone);

    let mut sheet = Sheet::new(
        "Normals: averaged against creased, the roof becoming a plane, parametric against implicit, outward against inward",
    );
    sheet.row(vec![
        Tile::new(a, "roof, averaged normals", "the ridge is rounded off"),
        Tile::new(b, "roof, crease angle 60", format!("slopes {slopes_apart:.1} deg apart")),
        Tile::new(g, "slopes only, averaged", "the ridge lit as a plane"),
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
        text: "Averaging the face normals at a vertex is right on a smooth surface and wrong at a sharp edge: at the roof's ridge the two slopes and the gable end are averaged into one normal (tilted towards the gable, not vertical), and the slopes blend into a rounded ridge. Crease splitting keeps a normal per side where faces meet at more than the crease angle. Without the gable ends, the two slopes alone average to a vertical normal at the ridge: there the roof is lit as a plane, and the ridge disappears into a smooth hump. On the sphere the parametric normal (the cross product of the partial derivatives) and the implicit one (the gradient) are the same vector, and render the same (the same by construction, so no claim rests on it). A face wound the wrong way has its normal pointing inwards: lit from outside it sees only ambient light.",
        files: vec![file],
        claims: vec![
            claim(format!("the averaged ridge normal is not vertical: the gable end tilts it {tilt:.1} degrees (more than 10); the render is the equation with those normals, interpolated per pixel (f64: largest difference {}, under 2e-3)", fmt(averaged_error)), tilt > 10.0 && averaged_error < 2e-3),
            claim(format!("crease splitting gives the ridge its slope's own normal back: the creased ridge normal is {} degrees from the slope's (under 0.01), the averaged one {from_slope:.1}", fmt(creased_from_slope)), creased_from_slope < 0.01 && from_slope > 10.0),
            claim(format!("without its gable ends the roof becomes a plane at its ridge: the averaged ridge normal is the slopes' mean, vertical ({:.1e} degrees off), the ridge's pixels are lit as a horizontal plane's (largest difference {}, under 0.01), and the render is the equation with those normals (f64: {}, under 2e-3)", ridge_from_vertical, fmt(ridge_pixels), fmt(plane_error)), ridge_from_vertical < 1e-3 && ridge_pixels < 0.01 && plane_error < 2e-3),
            claim(format!("a cube wound backwards sees only the ambient light: its image is the right cube's under the ambient light alone, to an RMSE of {} (under 0.02, where the same cube lit from the other side is 0.2 away; the right cube's mean {} against {})", fmt(inward_against_ambient), fmt(good), fmt(bad)), inward_against_ambient < 0.02 && bad < good),
        ],
        numbers: vec![
            n("ridge normal angle degrees", ridge),
            n("slopes apart degrees", slopes_apart),
            n("averaged ridge normal from vertical degrees", tilt),
            n("averaged ridge normal from a slope's normal degrees", from_slope),
            n("rmse roof averaged vs creased", roof_difference),
            n("averaged roof largest difference from f64", averaged_error),
            n("slopes only ridge normal from vertical degrees", ridge_from_vertical),
            n("slopes only ridge against a plane's", ridge_pixels),
            n("slopes only largest difference from f64", plane_error),
            n("largest angle parametric vs implicit degrees", sphere_angle),
            n("rmse sphere parametric vs implicit", sphere_difference),
            n("mean luminance cube outward", good),
            n("mean luminance cube inward", bad),
            n("rmse cube inward vs ambient alone", inward_against_ambient),
        ],
    })
}

pub(super) fn perspective(ctx: &mut Ctx) -> Result<Figure> {
    let text = "[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [0, 1.2, 5.5]\ntarget = [0, 0, -2]\nfov_y = 50\n[shading]\nmodel = \"gouraud\"\n[[light]]\ntype = \"ambient\"\ncolor = [0.05, 0.05, 0.05]\n[[light]]\ntype = \"point\"\nposition = [3, 1.5, 4]\ndiffuse = [1, 1, 1]\n[[object]]\nshape = \"plane\"\nsize = 8\nsubdivisions = 1\nmaterial = { ambient = [0.8, 0.8, 0.8], diffuse = [0.8, 0.8, 0.8], specular = [0, 0, 0] }\n";
    let s = scene(text)?;
    let correct = ctx.render(&s, |st| st.shading.interpolation = Interpolation::Perspective)?;
    let screen = ctx.render(&s, |st| st.shading.interpolation = Interpolation::Screen)?;
    let phong = ctx.render(&s, |st| st.shading.model = ShadingModel::Phong)?;
    let between = rmse(&correct, &screen);
    let (e_correct, e_screen) = (rmse(&correct, &phong), rmse(&screen, &phong));
    let (jump_correct, jump_screen, jump_phong) =
        (slope_jump(&correct), slope_jump(&screen), slope_jump(&phong));
    // Proportions: the equation at the four corners interpolated on the surface and on the
    // screen, in f64, along the middle row and the middle column's rows; each render against
    // both.
    let mesh = first_mesh(&s)?;
    let (mut fits, mut gap) = ([[0.0f64; 2]; 2], 0.0f64);
    for y in 0..ctx.tile {
        let hits = super::predict::row_hits(ctx, &s, &mesh, y);
        let surface = super::predict::gouraud_pixels(ctx, &s, &mesh, y, false);
        let flat = super::predict::gouraud_pixels(ctx, &s, &mesh, y, true);
        for (k, image) in [&correct, &screen].into_iter().enumerate() {
            let row: Vec<f64> = (0..ctx.tile).map(|x| lum(image, x, y)).collect();
            let on: Vec<bool> = (0..ctx.tile)
                .map(|x| (rgb(image, x, y) - BACKGROUND).abs().max_element() > 1e-4)
                .collect();
            for (j, predicted) in [&surface, &flat].into_iter().enumerate() {
                let e = super::predict::row_error(&row, &on, predicted, &hits);
                fits[k][j] = fits[k][j].max(e);
            }
        }
        for (a, b) in surface.iter().zip(&flat) {
            if let (Some(a), Some(b)) = (a, b) {
                gap = gap.max((a - b).abs());
            }
        }
    }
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
        text: "Gouraud's colours are linear on the surface of each triangle (the perspective-correct interpolation): where the plane's two triangles meet at the diagonal, the slope of the light changes at once, a crease across the floor. Interpolated linearly in screen space instead, each triangle's colours are spread evenly over its image, which perspective shrinks towards the far end: the far half of the floor gets less of the colour range than its share of the surface, the proportions are distorted, the light moves, and the break at the diagonal is smaller. Phong, evaluating the light in every pixel, has no crease at all.",
        files: vec![file],
        claims: vec![
            claim(format!("perspective-correct Gouraud breaks the light's slope at the diagonal by {} levels a pixel, more than twice screen space's {}", fmt(jump_correct), fmt(jump_screen)), jump_correct > 2.0 * jump_screen),
            claim(format!("Phong, the control, has no crease there: its slope changes by {}, under a quarter of Gouraud's", fmt(jump_phong)), jump_phong < 0.25 * jump_correct),
            claim(format!("screen space distorts the proportions: perspective-correct Gouraud is the corners' light interpolated on the surface (f64, largest difference {}), screen space's is it interpolated on the screen ({}; both under 2e-3), and the two interpolations differ by up to {} (more than 0.02)", fmt(fits[0][0]), fmt(fits[1][1]), fmt(gap)), fits[0][0] < 2e-3 && fits[1][1] < 2e-3 && gap > 0.02 && fits[0][1] > 0.01),
        ],
        numbers: vec![n("perspective render against surface interpolation", fits[0][0]), n("perspective render against screen interpolation", fits[0][1]), n("screen render against surface interpolation", fits[1][0]), n("screen render against screen interpolation", fits[1][1]), n("largest gap between the interpolations", gap),n("rmse screen vs perspective", between), n("rmse perspective vs phong", e_correct), n("rmse screen vs phong", e_screen), n("slope jump perspective (levels per pixel)", jump_correct), n("slope jump screen", jump_screen), n("slope jump phong", jump_phong)],
    })
}

/// The largest change of the luminance's slope along the image's middle row, in 8-bit levels
/// per pixel: the slopes over 3 pixels either side of each pixel, away from the plane's edges.
fn slope_jump(image: &RenderedImage) -> f64 {
    let y = image.height / 2;
    let row: Vec<f64> = (0..image.width).map(|x| 255.0 * super::lum(image, x, y)).collect();
    let covered: Vec<usize> = (0..row.len())
        .filter(|&x| (super::rgb(image, x as u32, y) - BACKGROUND).abs().max_element() > 1e-4)
        .collect();
    let (Some(&first), Some(&last)) = (covered.first(), covered.last()) else { return 0.0 };
    let mut jump = 0.0f64;
    for x in first + 4..last.saturating_sub(3) {
        let left = (row[x] - row[x - 3]) / 3.0;
        let right = (row[x + 3] - row[x]) / 3.0;
        jump = jump.max((right - left).abs());
    }
    jump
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

pub(super) fn orientation(ctx: &mut Ctx) -> Result<Figure> {
    // The light's peak on the floor (under it, 0.5 away): 0.05 x 0.8 + 0.5 x 0.8 / 0.45 = 0.93,
    // so that Phong's highlight does not clip.
    let s = scene("[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [0, 3.2, 1.2]\ntarget = [0, 0, 0]\nfov_y = 45\n[shading]\nmodel = \"gouraud\"\ncull = \"none\"\n[[light]]\ntype = \"ambient\"\ncolor = [0.05, 0.05, 0.05]\n[[light]]\ntype = \"point\"\nposition = [0.7, 0.5, 0.7]\ndiffuse = [0.5, 0.5, 0.5]\nattenuation = [0.2, 0, 1]\n[[object]]\nshape = \"plane\"\nmaterial = { ambient = [0.8, 0.8, 0.8], diffuse = [0.8, 0.8, 0.8], specular = [0, 0, 0] }\n")?;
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
    // The control: the same turning quad under Phong keeps its centre's shade.
    let mut phong_values = Vec::new();
    for angle in [0.0, 30.0, 60.0, 90.0] {
        let image = ctx
            .render_meshes(&s, &[quad(true, angle)], |st| st.shading.model = ShadingModel::Phong)?;
        phong_values.push(lum(&image, centre.0, centre.1));
    }
    let phong_spread = phong_values.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - phong_values.iter().copied().fold(f64::INFINITY, f64::min);
    let mut sheet = Sheet::new(
        "Orientation dependence: one quad, two diagonals; the same quad turned under a fixed light",
    );
    let mut it = images.into_iter();
    let (ga, gb, pa, pb) = (it.next(), it.next(), it.next(), it.next());
    let (Some(ga), Some(gb), Some(pa), Some(pb)) = (ga, gb, pa, pb) else {
        return Err(Error::internal("the orientation renders are missing"));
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
        n("centre spread rotating phong", phong_spread),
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
            claim(format!("the centre of the turning quad changes shade under Gouraud by {} (more than 0.01), and under Phong, the control, by {} (under 1e-4)", fmt(spread), fmt(phong_spread)), spread > 0.01 && phong_spread < 1e-4),
        ],
        numbers,
    })
}

pub(super) fn t_junction(ctx: &mut Ctx) -> Result<Figure> {
    let s = scene("[output]\nbackground = [0.9, 0.1, 0.1]\n[camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\nfov_y = 45\n[shading]\nmodel = \"gouraud\"\n[[light]]\ntype = \"ambient\"\ncolor = [0.05, 0.05, 0.05]\n[[light]]\ntype = \"point\"\nposition = [0.15, 0, 0.4]\ndiffuse = [0.7, 0.7, 0.7]\nattenuation = [0.2, 0, 2]\n[[object]]\nshape = \"plane\"\nmaterial = { ambient = [0.7, 0.7, 0.8], diffuse = [0.7, 0.7, 0.8], specular = [0, 0, 0] }\n")?;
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
    let off_edge = build([-2.5 * world_per_pixel, 0.0, 0.0], false);
    let cracked = ctx.render_meshes(&s, std::slice::from_ref(&off_edge), |_| {})?;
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
    // Where the geometry says the crack is: the pixels of the region whose centres no
    // triangle covers, against the pixels that show the background.
    let crack_misplaced = {
        let (x0, y0) = ctx.pixel_of(&s, DVec3::new(-0.9, 0.9, 0.0));
        let (x1, y1) = ctx.pixel_of(&s, DVec3::new(0.9, -0.9, 0.0));
        let mut differ = 0.0;
        for y in y0.min(y1)..=y0.max(y1) {
            let hits = super::predict::row_hits(ctx, &s, &off_edge, y);
            for x in x0.min(x1)..=x0.max(x1) {
                let shown = (rgb(&cracked, x, y) - background).abs().max_element() < 1e-4;
                if shown != hits[x as usize].is_none() {
                    differ += 1.0;
                }
            }
        }
        differ
    };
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
            claim(format!("a T-vertex off the edge cracks the surface where its geometry says: {cracks_t} crack pixels, the pixels whose centres no triangle covers ({crack_misplaced} differ); the fixed mesh has no crack"), cracks_t > 0.0 && crack_misplaced == 0.0 && cracks_fixed == 0.0),
        ],
        numbers: vec![n("seam jump t-junction", seam_t), n("seam jump fixed", seam_fixed), n("crack pixels off the edge", cracks_t), n("crack pixels not where the geometry puts them", crack_misplaced), n("crack pixels fixed", cracks_fixed)],
    })
}

pub(super) fn silhouette(ctx: &mut Ctx) -> Result<Figure> {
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
            let m = vkshade::cpu::metrics::compare(&image, &exact, Some(BACKGROUND))?;
            numbers.push(n("coverage mismatch 10 segments", m.coverage_mismatch));
            // The pixels the polygons cover, from the geometry: those whose centres a
            // triangle of the mesh covers.
            let mesh = first_mesh(&s)?;
            let mut differ = 0.0;
            for y in 0..image.height {
                let hits = super::predict::row_hits(ctx, &s, &mesh, y);
                for (x, hit) in hits.iter().enumerate() {
                    let shown = (rgb(&image, x as u32, y) - BACKGROUND).abs().max_element() > 1e-4;
                    if shown != hit.is_some() {
                        differ += 1.0;
                    }
                }
            }
            numbers.push(n("pixels covered otherwise than the polygons say", differ));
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
    let polygon_differ = numbers
        .iter()
        .find(|x| x.name == "pixels covered otherwise than the polygons say")
        .map_or(f64::INFINITY, |x| x.value);
    Ok(Figure {
        name: "silhouette",
        title: "The polygonal silhouette",
        text: "Interpolated normals make the inside of a coarse sphere look round, but nothing can round its outline: the silhouette is the polygon the mesh is. MSAA smooths the staircase of each edge (errors against an anti-aliased exact image fall with the sample count) but the corners of the polygon stay; only more triangles remove them. The sheet has MSAA 1, 4 and 8 where the device offers them (lavapipe offers 1 and 4).",
        files: vec![file],
        claims: vec![
            claim(format!("the coarse sphere covers the pixels whose centres its polygons cover ({} of {} differ, at most 1 in 1000) and so other pixels than the exact sphere: {:.2}% of the image (more than 1%)", polygon_differ, ctx.tile * ctx.tile, 100.0 * mismatch), mismatch > 0.01 && polygon_differ <= (ctx.tile * ctx.tile / 1000) as f64),
            claim(format!("MSAA smooths the staircase but not the polygon: the error against the anti-aliased truth falls from {} to {}, and stays above half", fmt(errors[0]), fmt(errors[errors.len() - 1])), errors.len() >= 2 && errors[errors.len() - 1] < errors[0] && errors[errors.len() - 1] > 0.5 * errors[0]),
        ],
        numbers,
    })
}
