//! Texture filtering: a checker floor receding to the horizon, sampled with the nearest texel
//! and trilinearly, each against the truth (4 x 4 samples a pixel of the nearest texel: the
//! texture averaged over each pixel's footprint), with what each took.

use std::sync::Arc;

use super::super::sheet::{Sheet, Tile};
use super::super::Figure;
use super::*;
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
    for filter in [TextureFilter::Nearest, TextureFilter::Trilinear] {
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
    let (nearest, trilinear) = (images[0].1, images[1].1);
    let mut sheet = Sheet::new("A receding checker: the nearest texel aliases, trilinear averages");
    let mut row = Vec::new();
    for ((filter, error, image), ms) in images.into_iter().zip(&times) {
        let label = format!("{}: RMSE {}, {:.0} ms", filter.name(), fmt(error), ms);
        row.push(Tile::new(image, &label, "against the truth at the right"));
    }
    row.push(Tile::new(truth, "the truth", "4 x 4 samples a pixel"));
    sheet.row(row);
    let file = ctx.write(&sheet, "filters")?;
    Ok(Figure {
        name: "filters",
        title: "Texture filtering: what accuracy costs",
        text: "A checker map on a floor that recedes to the horizon. Far away a pixel covers many texels: the nearest texel picks one of them, and the squares break into moire; trilinear filtering reads the mip levels whose texels are as large as the pixel, and the far floor turns to the grey the squares average to. The truth averages 16 samples of each pixel's texels. The times are an upload and a frame each, the fastest of three.",
        files: vec![file],
        claims: vec![claim(
            format!("trilinear filtering is nearer the truth than the nearest texel (RMSE {} against {})", fmt(trilinear), fmt(nearest)),
            trilinear < nearest,
        )],
        numbers: vec![
            n("nearest RMSE", nearest),
            n("trilinear RMSE", trilinear),
            n("nearest ms", times[0]),
            n("trilinear ms", times[1]),
        ],
    })
}
