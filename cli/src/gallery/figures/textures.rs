//! Texture maps: a checker floor receding to the horizon, sampled with the nearest texel and
//! trilinearly, each against the truth (4 x 4 samples a pixel of the nearest texel: the
//! texture averaged over each pixel's footprint), with what each took; and a normal-mapped
//! square beside its flat-normal twin.

use std::sync::Arc;

use super::super::sheet::{Sheet, Tile};
use super::super::Figure;
use super::*;
use glam::DVec3;
use vkshade::model::texture::{MaterialMaps, Texture, TextureFilter, TextureMap, Wrap};

pub(super) fn filters(ctx: &mut Ctx) -> Result<Figure> {
    let mut floor = scene(
        "[output]\nbackground = [0.55, 0.65, 0.8]\n[camera]\neye = [0.0, 1.0, 4.0]\ntarget = [0.0, 0.0, -6.0]\nfov_y = 55\n\
         [[light]]\ntype = \"ambient\"\ncolor = [0.3, 0.3, 0.3]\n[[light]]\ntype = \"directional\"\ndirection = [0.3, -1, -0.4]\ndiffuse = [0.7, 0.7, 0.7]\n\
         [[object]]\nshape = \"plane\"\nsize = 40\nmaterial = { ambient = [1, 1, 1], diffuse = [1, 1, 1], specular = [0, 0, 0] }\n",
    )?;
    // 40 squares across the floor, 32 texels each (sharp where the floor is near).
    let side = 1280u32;
    let texels = (0..side * side)
        .map(|i| match ((i % side) / 32 + (i / side) / 32) % 2 {
            0 => [40, 50, 70, 255],
            _ => [235, 230, 215, 255],
        })
        .collect();
    let texture = Arc::new(Texture::new("checker", side, side, texels, false)?);
    let map = TextureMap { texture, wrap: Wrap::Repeat };
    let maps =
        MaterialMaps { ambient: Some(map.clone()), diffuse: Some(map), ..MaterialMaps::default() };
    floor.objects[0].maps = Some(Arc::new(maps));
    floor.shading.texture_filter = TextureFilter::Nearest;
    let mut settings = ctx.settings(&floor);
    settings.shading.texture_filter = TextureFilter::Nearest;
    let options = ReferenceOptions { samples_per_axis: 4, exact_shapes: false };
    let truth = vkshade::cpu::reference::render(&floor, &settings, &options)?;
    let mut images = Vec::new();
    let mut times = Vec::new();
    for filter in [TextureFilter::Nearest, TextureFilter::Trilinear, TextureFilter::Anisotropic16] {
        // The fastest of three (an upload and a frame each).
        let mut best = f64::MAX;
        let mut image = None;
        for _ in 0..3 {
            let start = std::time::Instant::now();
            let made = ctx.render(&floor, |s| s.shading.texture_filter = filter)?;
            best = best.min(start.elapsed().as_secs_f64() * 1e3);
            image = Some(made);
        }
        let image = image.ok_or(vkshade::error::Error::internal("no render"))?;
        images.push((filter, rmse(&image, &truth), image));
        times.push(best);
    }
    let (nearest, trilinear, anisotropic) = (images[0].1, images[1].1, images[2].1);
    // The reference's own anisotropic filter (the specification's probes) beside the device's.
    settings.shading.texture_filter = TextureFilter::Anisotropic16;
    let one = ReferenceOptions { samples_per_axis: 1, exact_shapes: false };
    let probes = vkshade::cpu::reference::render(&floor, &settings, &one)?;
    let device_against_probes = rmse(&images[2].2, &probes);
    let mut sheet = Sheet::new("A receding checker: the nearest texel aliases, trilinear blurs");
    let mut row = Vec::new();
    for ((filter, error, image), ms) in images.into_iter().zip(&times) {
        let label = format!("{}: RMSE {}, {:.0} ms", filter.name(), fmt(error), ms);
        row.push(Tile::new(image, label, "against the truth at the right"));
    }
    row.push(Tile::new(truth, "the truth", "4 x 4 samples a pixel"));
    sheet.row(row);
    let file = ctx.write(&sheet, "filters")?;
    Ok(Figure {
        name: "filters",
        title: "Texture filtering: what accuracy costs",
        text: "A checker map on a floor that recedes to the horizon. Far away a pixel covers many texels: the nearest texel picks one of them, and the squares break into moire; trilinear filtering reads the mip levels whose texels are as large as the pixel's longer side, and the far floor turns to the grey the squares average to, blurred across as well as along; anisotropic filtering (at most 16 probes) reads finer levels at several points along the footprint's longer side, and keeps the squares a little further. The truth averages 16 samples of each pixel's texels. The times are an upload and a frame each, the fastest of three. The reference's own anisotropic filter is the example of the Vulkan specification (N trilinear probes along the longer derivative, N = Pmax / Pmin up to 16, at the level of Pmax / N); the device's differs in its method, by the RMSE given below.",
        files: vec![file],
        claims: vec![
            claim(
                format!("trilinear filtering is nearer the truth than the nearest texel (RMSE {} against {})", fmt(trilinear), fmt(nearest)),
                trilinear < nearest,
            ),
            claim(
                format!("anisotropic filtering is nearer the truth than trilinear (RMSE {} against {})", fmt(anisotropic), fmt(trilinear)),
                anisotropic < trilinear,
            ),
        ],
        numbers: vec![
            n("nearest RMSE", nearest),
            n("trilinear RMSE", trilinear),
            n("anisotropic-16 RMSE", anisotropic),
            n("anisotropic-16 against the reference's probes", device_against_probes),
            n("nearest ms", times[0]),
            n("trilinear ms", times[1]),
            n("anisotropic-16 ms", times[2]),
        ],
    })
}

/// The studs of `assets/bumps.png` (scripts/make-textures.py makes the same texels): 4 x 4
/// domes over 128 x 128 texels, each of radius 0.4 of its cell and height sqrt(r^2 - d^2) / 2,
/// its normal (-dh/du, -dh/dv, 1) normalized and stored as 127.5 (n + 1) rounded, v up the
/// image.
fn studs() -> Result<Texture> {
    let (size, cells) = (128u32, 4u32);
    let cell = f64::from(size / cells);
    let texels = (0..size * size)
        .map(|i| {
            let (x, y) = (f64::from(i % size), f64::from(i / size));
            let du = (x % cell + 0.5) / cell - 0.5;
            let dv = -((y % cell + 0.5) / cell - 0.5);
            let (r2, d2) = (0.16, du * du + dv * dv);
            let normal = match d2 < r2 {
                true => {
                    let h = (r2 - d2).sqrt();
                    DVec3::new(du / h / 2.0, dv / h / 2.0, 1.0).normalize()
                }
                false => DVec3::Z,
            };
            let stored = |c: f64| (127.5 * (c + 1.0)).round() as u8;
            [stored(normal.x), stored(normal.y), stored(normal.z), 255]
        })
        .collect();
    Texture::new("studs", size, size, texels, false)
}

pub(super) fn normal_map(ctx: &mut Ctx) -> Result<Figure> {
    // A square of side 2 facing the eye (the plane turned up about x: u along world x, v along
    // world y), lit by a directional light from the upper left and front, L = (-1, 1, 1) / sqrt
    // 3: the flat twin is one colour, and each stud of the map is lit on its upper-left side
    // and shaded on its lower-right.
    let flat = scene(
        "[output]\nbackground = [0.1, 0.1, 0.12]\n[camera]\neye = [0, 0, 3.2]\nfov_y = 40\n[shading]\nmodel = \"phong\"\nspecular = \"blinn\"\n\
         [[light]]\ntype = \"ambient\"\ncolor = [0.1, 0.1, 0.1]\n[[light]]\ntype = \"directional\"\ndirection = [1, -1, -1]\ndiffuse = [0.7, 0.7, 0.7]\nspecular = [0.4, 0.4, 0.4]\n\
         [[object]]\nshape = \"plane\"\nsize = 2\nrotate = [90, 0, 0]\nmaterial = { ambient = [0.85, 0.6, 0.35], diffuse = [0.85, 0.6, 0.35], specular = [0.3, 0.3, 0.3], shininess = 30 }\n",
    )?;
    let mut mapped = flat.clone();
    let map = TextureMap { texture: Arc::new(studs()?), wrap: Wrap::Repeat };
    mapped.objects[0].maps =
        Some(Arc::new(MaterialMaps { normal: Some(map), ..MaterialMaps::default() }));
    let image = ctx.render(&mapped, |_| {})?;
    let twin = ctx.render(&flat, |_| {})?;
    let settings = ctx.settings(&mapped);
    // One sample at each pixel's centre, as the GPU draws it: what is left is the arithmetic.
    let options = ReferenceOptions { samples_per_axis: 1, exact_shapes: false };
    let truth = vkshade::cpu::reference::render(&mapped, &settings, &options)?;
    let (error, twin_error) = (rmse(&image, &truth), rmse(&twin, &truth));
    // The four middle studs, centred at (+-0.25, +-0.25) with radius 0.2: the point 0.12 from
    // the centre towards the light's side of the square, and the one 0.12 away from it.
    let towards = DVec3::new(-1.0, 1.0, 0.0).normalize() * 0.12;
    let at = |image: &RenderedImage, p: DVec3| {
        let (x, y) = ctx.pixel_of(&mapped, p);
        lum(image, x, y)
    };
    let rims = |image: &RenderedImage| {
        let mut least = f64::MAX;
        let mut most = 0.0f64;
        for (x, y) in [(-0.25, 0.25), (0.25, 0.25), (-0.25, -0.25), (0.25, -0.25)] {
            let centre = DVec3::new(x, y, 0.0);
            let difference = at(image, centre + towards) - at(image, centre - towards);
            least = least.min(difference);
            most = most.max(difference.abs());
        }
        (least, most)
    };
    let (stud_least, _) = rims(&image);
    let (_, twin_most) = rims(&twin);
    let mut sheet = Sheet::new("A normal map: studs on a flat square, lit from the upper left");
    sheet.row(vec![
        Tile::new(
            image,
            format!("normal-mapped: RMSE {}", fmt(error)),
            "Phong, the map per fragment",
        ),
        Tile::new(twin, format!("flat twin: RMSE {}", fmt(twin_error)), "the same square, no map"),
        Tile::new(truth, "the truth", "f64, the same texels"),
    ]);
    let file = ctx.write(&sheet, "normal_map")?;
    Ok(Figure {
        name: "normal_map",
        title: "A normal map on a flat square",
        text: "A tangent-space normal map stores a shading normal for each texel, relative to the surface's tangent (along u), bitangent (along v) and normal: here studs, domes whose normals lean outwards. The square is two triangles with one normal, yet Phong shading, reading the map at each fragment in the frame MikkTSpace builds from the UVs, lights each stud on the side facing the light (upper left) and shades the other; its flat twin, the same square without the map, is one colour, a directional light meeting its one normal at one angle everywhere (and too far from the mirror direction for a highlight). The truth samples the same texels in f64, at the same pixel centres. A map whose green channel is read the other way (the DirectX convention, v down) lights the studs from the lower left instead.",
        files: vec![file],
        claims: vec![
            claim(
                format!("the normal-mapped square is the truth to within an RMSE of 0.01 ({}), where its flat twin is {} from it", fmt(error), fmt(twin_error)),
                error < 0.01 && twin_error > 0.05,
            ),
            claim(
                format!("at each of the four middle studs the side facing the light is brighter than the side away from it by at least 0.1 (least {}), where the flat twin's differ by at most 0.02 ({})", fmt(stud_least), fmt(twin_most)),
                stud_least > 0.1 && twin_most < 0.02,
            ),
        ],
        numbers: vec![
            n("normal-mapped RMSE", error),
            n("flat twin RMSE", twin_error),
            n("least stud rim difference", stud_least),
            n("largest flat twin rim difference", twin_most),
        ],
    })
}
