//! The lecture's cases that need a figure of their own: Lambert's cosine on its own, the
//! specular term moving with the eye
//! while the diffuse one stays, coloured light on a coloured material, ambient light that
//! distance does not attenuate, how vertex normals are weighted, and the corrugated surface
//! whose averaged normals are all parallel.

use glam::DVec3;

use super::super::sheet::{Sheet, Tile};
use super::super::Figure;
use super::*;
use vkshade::error::Result;
use vkshade::model::mesh::{smooth_corner_normals_weighted, Mesh, Topology};
use vkshade::model::scene::NormalWeighting;

/// The luminance of world point `p` as `scene`'s camera sees it in `image`.
fn at(ctx: &Ctx, scene: &Scene, image: &RenderedImage, p: DVec3) -> f64 {
    let (x, y) = ctx.pixel_of(scene, p);
    lum(image, x, y)
}

pub(super) fn lambert(ctx: &mut Ctx) -> Result<Figure> {
    // A white directional light from the right and front, L = (1, 0, 1) / sqrt 2, on a grey
    // sphere seen from +z, diffuse only: at the points whose normal is a degrees from L towards
    // the left, (sin(45 - a), 0, cos(45 - a)), all facing the eye, the equation gives
    // k_d I cos a.
    let s = scene("[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [0, 0, 3.2]\nfov_y = 40\n[shading]\nmodel = \"phong\"\n[[light]]\ntype = \"directional\"\ndirection = [-1, 0, -1]\ndiffuse = [1, 1, 1]\nspecular = [0, 0, 0]\n[[object]]\nshape = \"sphere\"\nsegments = 64\nrings = 32\nmaterial = { ambient = [0, 0, 0], diffuse = [0.8, 0.8, 0.8], specular = [0, 0, 0] }\n")?;
    let mut image = ctx.render(&s, |_| {})?;
    let angles = [10.0f64, 30.0, 50.0, 70.0, 85.0];
    let mut numbers = Vec::new();
    let mut worst: f64 = 0.0;
    let mut points = Vec::new();
    for a in angles {
        let b = (45.0 - a).to_radians();
        let p = DVec3::new(b.sin(), 0.0, b.cos());
        let measured = at(ctx, &s, &image, p);
        let predicted = 0.8 * a.to_radians().cos();
        worst = worst.max((measured - predicted).abs());
        numbers.push(n(format!("diffuse at {a} degrees"), measured));
        numbers.push(n(format!("0.8 cos {a} degrees"), predicted));
        points.push(p);
    }
    for &p in &points {
        mark(&mut image, ctx.pixel_of(&s, p));
    }
    numbers.push(n("largest difference from 0.8 cos a", worst));
    let mut sheet = Sheet::new("Lambert's cosine: a light from the right and front, diffuse only");
    sheet.row(vec![Tile::new(image, "k_d I cos a", "+: a = 10, 30, 50, 70, 85 deg")]);
    let file = ctx.write(&sheet, "lambert")?;
    Ok(Figure {
        name: "lambert",
        title: "Lambert's cosine",
        text: "A matte surface sends the light it receives equally in every direction; what it receives falls with the cosine of the angle a between its normal and the direction to the light, as the same beam spreads over more surface. Lit from the right and front, the sphere is brightest where it faces the light and fades to black at the terminator, 90 degrees away. The marked points have normals 10 to 85 degrees from the light.",
        files: vec![file],
        claims: vec![claim(
            format!("the diffuse term at five points is k_d I cos a (0.8 cos a) to within 0.03 (largest difference {}; a fall linear in a would be 0.16 off at 50 degrees)", fmt(worst)),
            worst < 0.03,
        )],
        numbers,
    })
}

pub(super) fn viewer(ctx: &mut Ctx) -> Result<Figure> {
    let light = "[[light]]\ntype = \"point\"\nposition = [2.0, 2.0, 3.0]\ndiffuse = [0.8, 0.8, 0.8]\nspecular = [1, 1, 1]\n";
    let with_eye = |eye: &str, material: &str| {
        scene(&format!("[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = {eye}\nfov_y = 40\n[shading]\nmodel = \"phong\"\n{light}[[object]]\nshape = \"sphere\"\nsegments = 64\nrings = 32\nmaterial = {{ {material} }}\n"))
    };
    let diffuse = "ambient = [0, 0, 0], diffuse = [0.6, 0.3, 0.2], specular = [0, 0, 0]";
    let specular = "ambient = [0, 0, 0], diffuse = [0, 0, 0], specular = [1, 1, 1], shininess = 60";
    let eyes = ["[0.0, 0.0, 3.2]", "[2.2, 0.8, 2.2]"];
    let mut images = Vec::new();
    for eye in eyes {
        for material in [diffuse, specular] {
            let s = with_eye(eye, material)?;
            images.push((s.clone(), ctx.render(&s, |_| {})?));
        }
    }
    // Points of the sphere both eyes see: the diffuse term must agree at each, the specular
    // term moves with the eye (its peak is where r meets v).
    // Near each eye's highlight: where the unit sphere's normal is the halfway vector of the
    // directions to the light and to the eye.
    let to_light = DVec3::new(2.0, 2.0, 3.0).normalize();
    let highlight = |eye: DVec3| (to_light + eye.normalize()).normalize();
    let (a, b) = (highlight(DVec3::new(0.0, 0.0, 3.2)), highlight(DVec3::new(2.2, 0.8, 2.2)));
    let points = [a, b, (a + b).normalize()];
    let diffuse_gap = points
        .iter()
        .map(|&p| {
            (at(ctx, &images[0].0, &images[0].1, p) - at(ctx, &images[2].0, &images[2].1, p)).abs()
        })
        .fold(0.0, f64::max);
    let specular_gap = points
        .iter()
        .map(|&p| {
            (at(ctx, &images[1].0, &images[1].1, p) - at(ctx, &images[3].0, &images[3].1, p)).abs()
        })
        .fold(0.0, f64::max);
    // The equation's diffuse term at the points each eye's pixels show, in f64.
    let diffuse_error = [0usize, 2]
        .iter()
        .flat_map(|&k| points.iter().map(move |&p| (k, p)))
        .map(|(k, p)| {
            let (measured, predicted) =
                super::predict::measured_and_predicted(ctx, &images[k].0, &images[k].1, p);
            (luminance(measured) - luminance(predicted)).abs()
        })
        .fold(0.0, f64::max);
    let mut sheet = Sheet::new(
        "One scene, two eyes: diffuse stays on the surface, specular moves with the eye",
    );
    let labels = [
        "diffuse, eye in front",
        "specular, eye in front",
        "diffuse, eye to the right",
        "specular, eye to the right",
    ];
    // The three points marked (after they were measured) with a small green cross each.
    let row: Vec<Tile> = images
        .into_iter()
        .zip(labels)
        .map(|((scene, mut image), label)| {
            for &p in &points {
                mark(&mut image, ctx.pixel_of(&scene, p));
            }
            Tile::new(image, label, "+: the three points")
        })
        .collect();
    sheet.row(row);
    let file = ctx.write(&sheet, "viewer")?;
    Ok(Figure {
        name: "viewer",
        title: "The viewer: specular moves, diffuse stays",
        text: "Lambert's diffuse term depends on the light and the surface only, so a point of the sphere is as bright from any eye. The specular term compares the reflected light direction with the direction to the eye: the highlight slides over the surface as the eye moves. Three points of the sphere seen from both eyes show it.",
        files: vec![file],
        claims: vec![
            claim(format!("the diffuse term at three points is the same from both eyes (largest difference {}, under 0.01) and is the equation's k_d I_d (n.l) there (f64 at the points the pixels show: largest difference {}, under 3e-3)", fmt(diffuse_gap), fmt(diffuse_error)), diffuse_gap < 0.01 && diffuse_error < 3e-3),
            claim(format!("the specular term at the same points changes with the eye (by {}, more than 0.1)", fmt(specular_gap)), specular_gap > 0.1),
        ],
        numbers: vec![n("diffuse difference between eyes", diffuse_gap), n("diffuse difference from f64", diffuse_error), n("specular difference between eyes", specular_gap)],
    })
}

pub(super) fn coloured_light(ctx: &mut Ctx) -> Result<Figure> {
    let material = "ambient = [0, 0, 0], diffuse = [0.8, 0.1, 0.1], specular = [0, 0, 0]";
    let lights = [
        ("white light", [1.0, 1.0, 1.0]),
        ("green light", [0.0, 1.0, 0.0]),
        ("magenta light", [1.0, 0.0, 1.0]),
        ("orange light", [1.0, 0.5, 0.0]),
    ];
    let centre = DVec3::new(0.3, 0.3, 0.9).normalize();
    let mut tiles = Vec::new();
    let mut colours = Vec::new();
    let mut s0 = None;
    let mut from_f64 = 0.0f64;
    for (label, c) in lights {
        let s = scene(&sphere_scene(64, "phong", material, &format!("[[light]]\ntype = \"directional\"\ndirection = [-0.3, -0.3, -1]\ndiffuse = [{}, {}, {}]\n", c[0], c[1], c[2])))?;
        let image = ctx.render(&s, |_| {})?;
        let (rgb, predicted) = super::predict::measured_and_predicted(ctx, &s, &image, centre);
        colours.push((DVec3::from(c), rgb));
        from_f64 = from_f64.max((rgb - predicted).abs().max_element());
        tiles.push(Tile::new(image, label, format!("rgb {:.2} {:.2} {:.2}", rgb.x, rgb.y, rgb.z)));
        s0.get_or_insert(s);
    }
    // Per channel, coloured over white is the light's own channel: k_d (x) I_d.
    let white = colours[0].1;
    let worst = colours
        .iter()
        .skip(1)
        .flat_map(|(light, got)| (0..3).map(move |c| (got[c] - light[c] * white[c]).abs()))
        .fold(0.0, f64::max);
    let mut sheet =
        Sheet::new("A red material (k_d = 0.8, 0.1, 0.1) under white and coloured light");
    sheet.row(tiles);
    let file = ctx.write(&sheet, "coloured_light")?;
    Ok(Figure {
        name: "coloured_light",
        title: "Coloured light on a coloured material",
        text: "The equation works per channel: the reflected colour is the product of the material's coefficient and the light's colour, channel by channel. A red material under green light reflects only its small green part and looks nearly black; under magenta it keeps its red; under orange, red and half its green.",
        files: vec![file],
        claims: vec![claim(format!("each channel is the equation's k_d I_d (n.l), channel by channel (f64 at the point the pixel shows: largest difference {}, under 3e-3), so coloured over white is the light's own channel (largest difference {})", fmt(from_f64), fmt(worst)), from_f64 < 3e-3 && worst < 2e-3)],
        numbers: vec![n("largest per-channel product error", worst), n("largest per-channel difference from f64", from_f64)],
    })
}

pub(super) fn ambient_distance(ctx: &mut Ctx) -> Result<Figure> {
    // Two equal spheres, near and far from a point light with strong attenuation; the light
    // also has an ambient colour, which the equation does not attenuate.
    let objects = |material: &str| {
        format!("[[object]]\nshape = \"sphere\"\nradius = 0.5\ntranslate = [-1.2, 0, 0]\nmaterial = {{ {material} }}\n[[object]]\nshape = \"sphere\"\nradius = 0.5\ntranslate = [1.2, 0, 0]\nmaterial = {{ {material} }}\n")
    };
    let head = "[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [0, 0, 4.5]\nfov_y = 45\n[shading]\nmodel = \"phong\"\n[[light]]\ntype = \"point\"\nposition = [-2.2, 0, 1.0]\nambient = [0.3, 0.3, 0.3]\ndiffuse = [0.9, 0.9, 0.9]\nattenuation = [0.2, 0, 1]\n";
    let ambient_only = scene(&format!(
        "{head}{}",
        objects("ambient = [0.8, 0.6, 0.3], diffuse = [0, 0, 0], specular = [0, 0, 0]")
    ))?;
    let with_diffuse = scene(&format!(
        "{head}{}",
        objects("ambient = [0.8, 0.6, 0.3], diffuse = [0.8, 0.6, 0.3], specular = [0, 0, 0]")
    ))?;
    let a = ctx.render(&ambient_only, |_| {})?;
    let d = ctx.render(&with_diffuse, |_| {})?;
    let near = DVec3::new(-1.2, 0.0, 0.5);
    let far = DVec3::new(1.2, 0.0, 0.5);
    let (a_near, a_far) = (at(ctx, &ambient_only, &a, near), at(ctx, &ambient_only, &a, far));
    let (d_near, d_far) = (at(ctx, &with_diffuse, &d, near), at(ctx, &with_diffuse, &d, far));
    // The equation's prediction of the diffuse ratio, in f64, at the points the two pixels'
    // centres show (a pixel's width moves n.l near the light by several per cent): each gets
    // cos = n.l over a + b d + c d^2 (a, b, c = 0.2, 0, 1).
    let light = DVec3::new(-2.2, 0.0, 1.0);
    let lit = |nominal: DVec3| {
        let centre = DVec3::new(nominal.x, 0.0, 0.0);
        let pixel = ctx.pixel_of(&with_diffuse, nominal);
        let p =
            super::predict::on_sphere(ctx, &with_diffuse, pixel, centre, 0.5).unwrap_or(nominal);
        let to = light - p;
        ((p - centre).normalize().dot(to.normalize()), 0.2 + to.length_squared())
    };
    let ((cos_near, att_near), (cos_far, att_far)) = (lit(near), lit(far));
    let predicted = (cos_near / att_near) / (cos_far / att_far);
    let cosines_alone = cos_near / cos_far;
    let measured = (d_near - a_near) / (d_far - a_far).max(1e-9);
    let mut sheet = Sheet::new("A light's ambient part is not attenuated; its diffuse part is");
    sheet.row(vec![
        Tile::new(a, "ambient part only", format!("near {} far {}", fmt(a_near), fmt(a_far))),
        Tile::new(d, "ambient + diffuse", format!("near {} far {}", fmt(d_near), fmt(d_far))),
    ]);
    let file = ctx.write(&sheet, "ambient_distance")?;
    Ok(Figure {
        name: "ambient_distance",
        title: "Ambient light and distance",
        text: "In the equation the ambient term k_a I_a stands outside the attenuation: ambient light stands for light scattered everywhere and has no distance. Two equal spheres, one near a strongly attenuated point light and one far from it, get the same ambient light from it; its diffuse light reaches the near one many times more strongly.",
        files: vec![file],
        claims: vec![
            claim(format!("the ambient part is the same near and far ({} and {})", fmt(a_near), fmt(a_far)), (a_near - a_far).abs() < 1e-4 && a_near > 0.05),
            claim(format!("the diffuse part is attenuated: near over far {}, the cosines over the attenuation predict {} at the points the pixels show (within 5 %), the cosines alone {}", fmt(measured), fmt(predicted), fmt(cosines_alone)), (measured / predicted - 1.0).abs() < 0.05),
        ],
        numbers: vec![n("ambient near", a_near), n("ambient far", a_far), n("with diffuse near", d_near), n("with diffuse far", d_far), n("diffuse near over far, predicted", predicted)],
    })
}

/// A unit cube's corner at the origin: three faces, the +x face cut into `cuts` triangles fanned
/// from the corner (the others two each), every triangle counter-clockwise from outside.
fn corner(cuts: u32) -> Topology {
    let mut positions = vec![DVec3::ZERO];
    let mut triangles = Vec::new();
    let add = |p: DVec3, positions: &mut Vec<DVec3>| {
        positions.push(p);
        (positions.len() - 1) as u32
    };
    // The y = 0 face (normal -y), the z = 0 face (normal -z): two triangles each.
    let (a, b, c) = (
        add(DVec3::X, &mut positions),
        add(DVec3::new(1.0, 0.0, 1.0), &mut positions),
        add(DVec3::Z, &mut positions),
    );
    triangles.extend([[0, a, b], [0, b, c]]);
    let (d, e) = (add(DVec3::new(1.0, 1.0, 0.0), &mut positions), add(DVec3::Y, &mut positions));
    triangles.extend([[0, e, d], [0, d, a]]);
    // The x = 0 face (normal -x), fanned from the corner over its far edges.
    let mut rim = vec![c];
    for k in 1..cuts {
        let t = k as f64 / cuts as f64 * 2.0;
        let p = if t <= 1.0 { DVec3::new(0.0, t, 1.0) } else { DVec3::new(0.0, 1.0, 2.0 - t) };
        rim.push(add(p, &mut positions));
    }
    rim.push(e);
    for w in rim.windows(2) {
        triangles.push([0, w[0], w[1]]);
    }
    Topology { positions, triangles, ..Topology::default() }
}

pub(super) fn weighting(ctx: &mut Ctx) -> Result<Figure> {
    let topology = corner(6);
    let diagonal = DVec3::splat(-1.0).normalize();
    let mut numbers = Vec::new();
    let mut angles = Vec::new();
    for weighting in [NormalWeighting::Uniform, NormalWeighting::Area, NormalWeighting::Angle] {
        let normal =
            smooth_corner_normals_weighted(&topology, 180.0, ctx.weighting(weighting))[0][0];
        let angle = normal.angle_between(diagonal).to_degrees();
        numbers.push(n(format!("corner normal from the diagonal, {weighting:?}, degrees"), angle));
        angles.push(angle);
    }
    // Rendered: a cube with smooth normals whose front face is cut finer (uniform weighting
    // tilts the normals of its corners toward it).
    let mut tiles = Vec::new();
    let mut rendered = Vec::new();
    for (label, weighting) in [
        ("uniform", NormalWeighting::Uniform),
        ("area", NormalWeighting::Area),
        ("angle", NormalWeighting::Angle),
    ] {
        let mut topology =
            vkshade::model::mesh::shape_topology(&vkshade::model::scene::Shape::Cube { size: 1.2 });
        // Cut one face's triangles again so that its corners count more in a plain sum.
        split_first_face(&mut topology);
        let corners = smooth_corner_normals_weighted(&topology, 180.0, ctx.weighting(weighting));
        let mesh = Mesh::from_corners(&topology, &corners);
        let cube = scene(&s_cube())?;
        let image = ctx.render_meshes(&cube, &[mesh], |_| {})?;
        rendered.push(image.clone());
        tiles.push(Tile::new(image, format!("{label} weighting"), ""));
    }
    let shown = rmse(&rendered[0], &rendered[2]);
    numbers.push(n("rmse uniform vs angle rendered", shown));
    let mut sheet = Sheet::new("Vertex normals weighted uniformly, by area and by angle: a cube whose front face is cut finer");
    sheet.row(tiles);
    let file = ctx.write(&sheet, "weighting")?;
    Ok(Figure {
        name: "weighting",
        title: "How vertex normals are weighted",
        text: "A vertex normal is a weighted mean of the face normals around it. The lecture's plain sum counts the polygons around a vertex; a mesh of triangles has one polygon a triangle, so a face cut into many triangles pulls the normal toward itself (the lecture itself suggests weighting by area); weighting by area or by the corner's angle counts the face itself, however it is cut. At a cube's corner whose one face is cut into six triangles, the angle-weighted (and here also the area-weighted) normal is the corner's diagonal; the plain sum is not. vkshade's default is angle (normal_weighting = \"angle\").",
        files: vec![file],
        claims: vec![
            claim(format!("angle weighting gives the corner's diagonal ({:.2e} degrees off)", angles[2]), angles[2] < 1e-9),
            claim(format!("area weighting does too on equal faces ({:.2e} degrees)", angles[1]), angles[1] < 1e-9),
            claim(format!("the plain sum tilts toward the cut face by {:.1} degrees (more than 5), and it shows: the uniform tile is {} from the angle tile (RMSE, more than 0.003)", angles[0], fmt(shown)), angles[0] > 5.0 && shown > 3e-3),
        ],
        numbers,
    })
}

fn s_cube() -> String {
    "[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [1.6, 1.4, 2.4]\nfov_y = 40\n[shading]\nmodel = \"gouraud\"\n[[light]]\ntype = \"ambient\"\ncolor = [0.1, 0.1, 0.1]\n[[light]]\ntype = \"point\"\nposition = [2.0, 2.5, 3.0]\ndiffuse = [0.9, 0.9, 0.9]\nspecular = [0.6, 0.6, 0.6]\n[[object]]\nshape = \"cube\"\nsize = 1.2\nmaterial = { ambient = [0.7, 0.5, 0.3], diffuse = [0.7, 0.5, 0.3], specular = [0.4, 0.4, 0.4], shininess = 20 }\n".into()
}

/// Splits the +z face's triangles of a cube topology into three each at their centroids.
fn split_first_face(topology: &mut Topology) {
    let mut out = Vec::new();
    for t in std::mem::take(&mut topology.triangles) {
        let p = t.map(|i| topology.positions[i as usize]);
        let face = vkshade::model::mesh::face_normal(p[0], p[1], p[2]);
        if face.z > 0.9 {
            topology.positions.push((p[0] + p[1] + p[2]) / 3.0);
            let m = (topology.positions.len() - 1) as u32;
            out.extend([[t[0], t[1], m], [t[1], t[2], m], [t[2], t[0], m]]);
        } else {
            out.push(t);
        }
    }
    topology.triangles = out;
    topology.corner_normals = None;
}

pub(super) fn corrugated(ctx: &mut Ctx) -> Result<Figure> {
    // A strip folded up and down along x: every inner vertex is a ridge or a valley between two
    // faces tilted equally either way, so their mean normal is vertical at every vertex.
    let folds = 8;
    let mut positions = Vec::new();
    for i in 0..=folds {
        let x = -1.2 + 2.4 * i as f64 / folds as f64;
        let y = if i % 2 == 0 { 0.0 } else { 0.25 };
        positions.push(DVec3::new(x, y, 1.0));
        positions.push(DVec3::new(x, y, -1.0));
    }
    let mut triangles = Vec::new();
    for i in 0..folds as u32 {
        let (a, b, c, d) = (2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3);
        triangles.extend([[a, c, b], [b, c, d]]);
    }
    let topology = Topology { positions, triangles, ..Topology::default() };
    let smooth =
        smooth_corner_normals_weighted(&topology, 180.0, ctx.weighting(NormalWeighting::Angle));
    let smooth_mesh = Mesh::from_corners(&topology, &smooth);
    let flat_mesh =
        Mesh::from_corners(&topology, &vkshade::model::mesh::flat_corner_normals(&topology));
    // A light blue background: the flat tile's unlit faces (ambient only, 0.06) stand out.
    let s = scene("[output]\nbackground = [0.35, 0.45, 0.6]\n[camera]\neye = [0, 2.2, 2.4]\ntarget = [0, 0, 0]\nfov_y = 45\n[shading]\nmodel = \"gouraud\"\ncull = \"none\"\n[[light]]\ntype = \"ambient\"\ncolor = [0.1, 0.1, 0.1]\n[[light]]\ntype = \"directional\"\ndirection = [-1, -1, -0.3]\ndiffuse = [0.9, 0.9, 0.9]\n[[object]]\nshape = \"plane\"\nmaterial = { ambient = [0.6, 0.6, 0.7], diffuse = [0.6, 0.6, 0.7], specular = [0, 0, 0] }\n")?;
    let g = ctx.render_meshes(&s, std::slice::from_ref(&smooth_mesh), |_| {})?;
    let p = ctx.render_meshes(&s, std::slice::from_ref(&smooth_mesh), |st| {
        st.shading.model = vkshade::model::scene::ShadingModel::Phong
    })?;
    let f = ctx.render_meshes(&s, std::slice::from_ref(&flat_mesh), |_| {})?;
    // The inner vertices' normals, against the vertical.
    let tilt = smooth_mesh
        .positions
        .iter()
        .zip(&smooth_mesh.normals)
        .filter(|(q, _)| q[0].abs() < 1.0)
        .map(|(_, nrm)| glam::Vec3::from(*nrm).as_dvec3().angle_between(DVec3::Y).to_degrees())
        .fold(0.0, f64::max);
    // How much the shading varies over the strip's middle.
    let spread = |image: &RenderedImage| {
        let values: Vec<f64> = (-6..=6)
            .map(|k| at(ctx, &s, image, DVec3::new(0.8 * k as f64 / 6.0, 0.125, 0.0)))
            .collect();
        values.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - values.iter().copied().fold(f64::INFINITY, f64::min)
    };
    let (sg, sp, sf) = (spread(&g), spread(&p), spread(&f));
    let mut sheet = Sheet::new(
        "A corrugated strip: averaged normals are all vertical, and smooth shading shows it flat",
    );
    sheet.row(vec![
        Tile::new(f, "flat shading", format!("spread {}", fmt(sf))),
        Tile::new(g, "Gouraud, averaged normals", format!("spread {}", fmt(sg))),
        Tile::new(p, "Phong, averaged normals", format!("spread {}", fmt(sp))),
    ]);
    let file = ctx.write(&sheet, "corrugated")?;
    Ok(Figure {
        name: "corrugated",
        title: "Unrepresentative vertex normals: the corrugated surface",
        text: "Averaged vertex normals can all be parallel on a surface that is not flat: on a strip folded up and down, every inner vertex sits on a ridge or in a valley between two faces tilted equally either way, and its mean normal is vertical. Gouraud and Phong shading with those normals light the strip as if it were flat; only flat shading, with the faces' own normals, shows the folds.",
        files: vec![file],
        claims: vec![
            claim(format!("every inner vertex normal is vertical ({:.1e} degrees off at most)", tilt), tilt < 1e-6),
            claim(format!("smooth shading is flat across the folds: Gouraud varies by {}, Phong by {} (under 0.01)", fmt(sg), fmt(sp)), sg < 0.01 && sp < 0.01),
            claim(format!("flat shading shows them: it varies by {} (more than 0.1)", fmt(sf)), sf > 0.1),
        ],
        numbers: vec![n("largest inner normal tilt degrees", tilt), n("spread gouraud", sg), n("spread phong", sp), n("spread flat", sf)],
    })
}
