//! Texture maps (`vt` kept through the weld, MTL `map_Ka`/`map_Kd`/`map_Ks`, the scene's
//! `material.diffuse_map`): an 8 x 8 map on a quad that fills the image reproduces its texels
//! in every variant (the texels are the independent truth); on a receding lit floor the GPU's
//! nearest and bilinear filters match the f64 sampling of `vkshade reference`; bad textures are
//! one-line errors naming the MTL file and line.

use crate::common::Gpu;
use std::path::{Path, PathBuf};
use vkshade::{ColorFormat, RenderSettings, Scene, ShadingModel, TextureFilter};

/// A folder of its own with an OBJ quad (two triangles, UVs at its corners), its MTL naming
/// `map_line`, and the texture `tex.png` (an 8 x 8 pattern of distinct texels).
fn quad_folder(name: &str, map_line: &str) -> PathBuf {
    let dir = crate::common::output_dir(&format!("textures-{name}"));
    let texture = image::RgbaImage::from_fn(8, 8, |x, y| {
        image::Rgba([(31 * x + 7) as u8, (29 * y + 11) as u8, ((x * y * 13) % 256) as u8, 255])
    });
    texture.save(dir.join("tex.png")).unwrap();
    std::fs::write(
        dir.join("quad.obj"),
        "mtllib quad.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
         vn 0 0 1\nusemtl tex\nf 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("quad.mtl"),
        format!("newmtl tex\nKa 0 0 0\nKd 1 1 1\nKs 0 0 0\n{map_line}\n"),
    )
    .unwrap();
    dir
}

/// The quad head-on, filling the image exactly, under a white light along the view.
fn quad_scene(dir: &Path, size: u32, filter: &str) -> Scene {
    let text = format!(
        "[output]\nwidth = {size}\nheight = {size}\n[camera]\neye = [0.0, 0.0, 3.0]\n\
         target = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\nfov_y = 36.86989764584402\n\
         [shading]\ntexture_filter = \"{filter}\"\n[[light]]\ntype = \"directional\"\n\
         direction = [0.0, 0.0, -1.0]\ndiffuse = [1.0, 1.0, 1.0]\n[[object]]\nmesh = \"quad.obj\"\n"
    );
    Scene::from_toml(&text, &dir.join("scene.toml")).unwrap()
}

/// `dir/checker.png`: `size` x `size` texels in squares of `square`, the two colours given.
fn checker(dir: &Path, size: u32, square: u32, [dark, light]: [[u8; 3]; 2]) {
    let image = image::RgbaImage::from_fn(size, size, |x, y| {
        let [r, g, b] = if ((x / square) + (y / square)) % 2 == 0 { dark } else { light };
        image::Rgba([r, g, b, 255])
    });
    image.save(dir.join("checker.png")).unwrap();
}

/// The rendered 8-bit pixels, RGBA.
fn pixels(image: &vkshade::RenderedImage) -> Vec<u8> {
    match &image.pixels {
        vkshade::Pixels::Unorm8(p) => p.clone(),
        other => panic!("not 8-bit: {other:?}"),
    }
}

#[test]
fn a_map_kd_on_a_quad_filling_the_image_gives_its_texels_in_every_variant() {
    let dir = quad_folder("quad", "map_Kd tex.png");
    let texels = image::open(dir.join("tex.png")).unwrap().to_rgba8();
    let mut gpu = Gpu::new();
    // Magnified 8 times with the nearest texel, and 1:1 (each pixel a texel's centre) with
    // every filter: the texel itself.
    for (size, filters) in [(64, &["nearest"][..]), (8, &["nearest", "bilinear", "trilinear"][..])]
    {
        for filter in filters {
            let scene = quad_scene(&dir, size, filter);
            let mut uploaded = gpu.renderer.upload(&scene, &ShadingModel::ALL).unwrap();
            for model in ShadingModel::ALL {
                let mut settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
                settings.shading.model = model;
                let image = gpu.renderer.render(&mut uploaded, &settings).unwrap();
                let explained = gpu.renderer.explanation().unwrap();
                let key = explained.feature_key.to_string();
                assert!(
                    explained.pipeline.textured && key.contains("texture maps on k_d"),
                    "{key}"
                );
                let got = pixels(&image);
                let scale = size / 8;
                for y in 0..size {
                    for x in 0..size {
                        let want = texels.get_pixel(x / scale, y / scale).0;
                        let at = 4 * (y * size + x) as usize;
                        let here = &got[at..at + 3];
                        let off = here.iter().zip(&want).map(|(a, b)| a.abs_diff(*b)).max();
                        assert!(
                            off <= Some(1),
                            "{model:?} {filter} {size}: pixel ({x}, {y}) is {here:?}, the texel {want:?}"
                        );
                    }
                }
            }
        }
    }
    gpu.finish();
}

/// `map_Kd -colorspace sRGB` decodes each texel with the sRGB transfer function (computed
/// here from the standard's formula), on the device and in the reference; without the option
/// the same file gives its texels as stored (the test above).
#[test]
fn an_mtl_colorspace_srgb_map_gives_its_decoded_texels() {
    let dir = quad_folder("srgb", "map_Kd -colorspace sRGB tex.png");
    let texels = image::open(dir.join("tex.png")).unwrap().to_rgba8();
    let decode = |c: u8| {
        let c = f64::from(c) / 255.0;
        let linear = if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) };
        (linear * 255.0).round() as u8
    };
    let scene = quad_scene(&dir, 8, "nearest");
    let settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
    let mut gpu = Gpu::new();
    let mut uploaded = gpu.renderer.upload(&scene, &[ShadingModel::Phong]).unwrap();
    let device = pixels(&gpu.renderer.render(&mut uploaded, &settings).unwrap());
    let truth = vkshade::cpu::reference::render(&scene, &settings, &Default::default()).unwrap();
    let truth: Vec<u8> = match &truth.pixels {
        vkshade::Pixels::Float32(p) => p.iter().map(|v| (v * 255.0).round() as u8).collect(),
        other => panic!("not float: {other:?}"),
    };
    let mut changed = 0;
    for (i, texel) in texels.pixels().enumerate() {
        for c in 0..3 {
            let want = decode(texel.0[c]);
            changed += usize::from(want != texel.0[c]);
            for (name, image) in [("device", &device), ("reference", &truth)] {
                let got = image[4 * i + c];
                assert!(
                    got.abs_diff(want) <= 1,
                    "{name}: texel {i} channel {c}: {got}, decoded {want}"
                );
            }
        }
    }
    assert!(changed > 150, "the decoding changes most values ({changed} of 192)");
    gpu.finish();
}

#[test]
fn a_lit_receding_floor_matches_the_reference_sampling_with_each_filter() {
    let dir = crate::common::output_dir("textures-floor");
    checker(&dir, 64, 8, [[30, 60, 140], [230, 220, 200]]);
    std::fs::write(
        dir.join("floor.obj"),
        "mtllib floor.mtl\nv -8 0 4\nv 8 0 4\nv 8 0 -28\nv -8 0 -28\nvt 0 0\nvt 4 0\nvt 4 8\nvt 0 8\n\
         vn 0 1 0\nusemtl c\nf 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n",
    )
    .unwrap();
    // k_a, k_d, k_s and alpha each from a map (k_s's clamped: a second wrap mode in one
    // material).
    std::fs::write(
        dir.join("floor.mtl"),
        "newmtl c\nKa 0.3 0.3 0.3\nKd 0.9 0.9 0.9\nKs 0.6 0.6 0.6\nNs 20\nmap_Ka checker.png\n\
         map_Kd checker.png\nmap_Ks -clamp on checker.png\nmap_Ns checker.png\n",
    )
    .unwrap();
    let mut gpu = Gpu::new();
    for (filter, rmse, beyond) in [("nearest", 1e-6, 0.0), ("bilinear", 2e-3, 0.002)] {
        let text = format!(
            "[output]\nwidth = 96\nheight = 72\n[camera]\neye = [0.0, 1.0, 4.0]\n\
             target = [0.0, 0.0, -4.0]\nup = [0.0, 1.0, 0.0]\nfov_y = 50.0\n[shading]\n\
             texture_filter = \"{filter}\"\n[[light]]\ntype = \"ambient\"\ncolor = [0.4, 0.4, 0.4]\n\
             [[light]]\ntype = \"point\"\nposition = [1.0, 2.0, 1.0]\ndiffuse = [0.8, 0.8, 0.8]\n\
             specular = [1.0, 1.0, 1.0]\nattenuation = [1.0, 0.1, 0.0]\n[[object]]\nmesh = \"floor.obj\"\n"
        );
        let scene = Scene::from_toml(&text, &dir.join("scene.toml")).unwrap();
        let settings = RenderSettings::new(&scene, ColorFormat::Float32);
        assert_eq!(settings.shading.texture_filter.name(), filter);
        let truth =
            vkshade::cpu::reference::render(&scene, &settings, &Default::default()).unwrap();
        let mut uploaded = gpu.renderer.upload(&scene, &[ShadingModel::Phong]).unwrap();
        let image = gpu.renderer.render(&mut uploaded, &settings).unwrap();
        let (vkshade::Pixels::Float32(a), vkshade::Pixels::Float32(b)) =
            (&image.pixels, &truth.pixels)
        else {
            panic!("float images expected")
        };
        let (mut sum, mut far, mut count) = (0.0f64, 0usize, 0usize);
        for (p, q) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
            for k in 0..3 {
                let d = f64::from(p[k] - q[k]);
                sum += d * d;
                far += usize::from(d.abs() > 1.0 / 255.0);
                count += 1;
            }
        }
        let error = (sum / count as f64).sqrt();
        assert!(error <= rmse, "{filter}: RMSE {error} against the reference");
        assert!(far as f64 <= beyond * count as f64, "{filter}: {far} of {count} beyond 1/255");
        // The floor is textured: the checker's two colours are both there, lit.
        let blue = a.chunks_exact(4).filter(|p| p[2] > 1.5 * p[0] && p[2] > 0.1).count();
        assert!(blue > 500, "{filter}: {blue} blue pixels");
    }
    gpu.finish();
}

#[test]
fn a_map_d_cuts_out_where_its_alpha_is_below_a_half_in_every_variant() {
    let dir = quad_folder("cut-out", "map_Kd tex.png\nmap_d holes.png");
    // Every other texel (a checker) transparent.
    let holes = image::RgbaImage::from_fn(8, 8, |x, y| {
        image::Rgba([255, 255, 255, if (x + y) % 2 == 0 { 0 } else { 255 }])
    });
    holes.save(dir.join("holes.png")).unwrap();
    let texels = image::open(dir.join("tex.png")).unwrap().to_rgba8();
    let scene = quad_scene(&dir, 64, "nearest");
    // The budget charges the MTL's two images from their headers.
    let settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
    let estimate = vkshade::gpu::budget::MemoryEstimate::of(
        &scene,
        &settings,
        vkshade::Readback::Auto,
        &[ShadingModel::Phong],
    )
    .unwrap();
    let part = estimate.parts.iter().find(|p| p.name.starts_with("the texture maps"));
    assert_eq!(
        part.map(|p| (p.name.as_str(), p.bytes)),
        Some((
            "the texture maps (2 images, 128 texels)",
            128 * vkshade::gpu::budget::TEXTURE_BYTES_PER_TEXEL
        ))
    );
    let mut gpu = Gpu::new();
    let mut uploaded = gpu.renderer.upload(&scene, &ShadingModel::ALL).unwrap();
    for model in ShadingModel::ALL {
        let mut settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
        settings.shading.model = model;
        let got = pixels(&gpu.renderer.render(&mut uploaded, &settings).unwrap());
        for y in 0..64 {
            for x in 0..64 {
                let (tx, ty) = (x / 8, y / 8);
                let want = match (tx + ty) % 2 {
                    0 => [0, 0, 0],
                    _ => {
                        let t = texels.get_pixel(tx, ty).0;
                        [t[0], t[1], t[2]]
                    }
                };
                let at = 4 * (y * 64 + x) as usize;
                assert_eq!(got[at..at + 3], want, "{model:?}: pixel ({x}, {y})");
            }
        }
    }
    gpu.finish();
}

#[test]
fn a_jpeg_texture_is_read_as_a_png_is() {
    let dir = quad_folder("jpeg", "map_Kd tex.jpg");
    // Two flat halves (JPEG is lossy; flat colours survive it within a step or two).
    let texture = image::RgbImage::from_fn(16, 16, |x, _| match x < 8 {
        true => image::Rgb([200, 40, 30]),
        false => image::Rgb([20, 90, 210]),
    });
    texture.save(dir.join("tex.jpg")).unwrap();
    let scene = quad_scene(&dir, 32, "nearest");
    let mut gpu = Gpu::new();
    let mut uploaded = gpu.renderer.upload(&scene, &[ShadingModel::Phong]).unwrap();
    let settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
    let got = pixels(&gpu.renderer.render(&mut uploaded, &settings).unwrap());
    let decoded = image::open(dir.join("tex.jpg")).unwrap().to_rgb8();
    for (x, y) in [(4, 16), (27, 16)] {
        let at = 4 * (y * 32 + x) as usize;
        let want = decoded.get_pixel(x / 2, y / 2).0;
        assert_eq!(got[at..at + 3], want, "pixel ({x}, {y})");
    }
    gpu.finish();
}

#[test]
fn bad_textures_are_one_line_errors_naming_the_mtl_line() {
    let missing = quad_folder("missing", "map_Kd nowhere.png");
    let scene = quad_scene(&missing, 8, "nearest");
    let error = vkshade::model::mesh::scene_meshes(&scene).unwrap_err().to_string();
    assert!(error.contains("quad.mtl:5: map_Kd nowhere.png:"), "{error}");
    assert!(!error.contains('\n'), "{error}");
    // Not an image; a PNG header that claims 100000 x 100000 texels (refused before any
    // decoding); a FIFO (refused before any read could block).
    let truncated = quad_folder("truncated", "map_Kd tex.png");
    std::fs::write(truncated.join("tex.png"), b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR").unwrap();
    let scene = quad_scene(&truncated, 8, "nearest");
    let error = vkshade::model::mesh::scene_meshes(&scene).unwrap_err().to_string();
    assert!(
        error.contains("quad.mtl:5: map_Kd tex.png:") && error.contains("unexpected end of file"),
        "{error}"
    );
    let huge = quad_folder("huge", "map_Kd tex.png");
    let mut header = b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR".to_vec();
    let ihdr =
        [&100_000u32.to_be_bytes()[..], &100_000u32.to_be_bytes(), &[8, 6, 0, 0, 0]].concat();
    let crc = crc32(&[b"IHDR".as_slice(), &ihdr].concat());
    header.extend_from_slice(&ihdr);
    header.extend_from_slice(&crc.to_be_bytes());
    // An empty first IDAT: the header is whole, the image data is not there.
    header.extend_from_slice(&[0, 0, 0, 0]);
    header.extend_from_slice(b"IDAT");
    header.extend_from_slice(&crc32(b"IDAT").to_be_bytes());
    std::fs::write(huge.join("tex.png"), header).unwrap();
    let scene = quad_scene(&huge, 8, "nearest");
    let error = vkshade::model::mesh::scene_meshes(&scene).unwrap_err().to_string();
    assert!(error.contains("1 to 16384 texels a side, this one 100000 x 100000"), "{error}");
    let fifo = quad_folder("fifo", "map_Kd pipe.png");
    let pipe = std::ffi::CString::new(fifo.join("pipe.png").to_str().unwrap()).unwrap();
    let _ = std::fs::remove_file(fifo.join("pipe.png"));
    // SAFETY: a path this test owns.
    assert_eq!(unsafe { libc::mkfifo(pipe.as_ptr(), 0o600) }, 0);
    let scene = quad_scene(&fifo, 8, "nearest");
    let error = vkshade::model::mesh::scene_meshes(&scene).unwrap_err().to_string();
    assert!(
        error.contains("quad.mtl:5: map_Kd pipe.png:") && error.contains("not a regular file"),
        "{error}"
    );
}

fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= u32::from(b);
        for _ in 0..8 {
            crc = if crc & 1 == 1 { (crc >> 1) ^ 0xEDB8_8320 } else { crc >> 1 };
        }
    }
    !crc
}

#[test]
fn a_scene_material_takes_its_maps_and_a_filter_name_is_checked() {
    let dir = quad_folder("scene-map", "");
    let text = "[output]\nwidth = 8\nheight = 8\n[camera]\neye = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\n\
                fov_y = 36.86989764584402\n[shading]\ntexture_filter = \"nearest\"\n[[light]]\n\
                type = \"directional\"\ndirection = [0.0, 0.0, -1.0]\ndiffuse = [1.0, 1.0, 1.0]\n\
                [[object]]\nmesh = \"quad.obj\"\n\
                material = { ambient = [0.0, 0.0, 0.0], diffuse = [1.0, 1.0, 1.0], specular = [0.0, 0.0, 0.0], diffuse_map = { file = \"tex.png\", wrap = \"clamp\" } }\n";
    let scene = Scene::from_toml(text, &dir.join("scene.toml")).unwrap();
    let maps = scene.objects[0].maps.as_ref().expect("the object's maps");
    assert_eq!(maps.diffuse.as_ref().map(|m| m.wrap), Some(vkshade::Wrap::Clamp));
    let mut gpu = Gpu::new();
    let mut uploaded = gpu.renderer.upload(&scene, &[ShadingModel::Phong]).unwrap();
    let settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
    let image = pixels(&gpu.renderer.render(&mut uploaded, &settings).unwrap());
    let texels = image::open(dir.join("tex.png")).unwrap().to_rgba8().into_raw();
    assert_eq!(image, texels);
    gpu.finish();
    let bad = text.replace("\"nearest\"", "\"cubic\"");
    let error = Scene::from_toml(&bad, &dir.join("scene.toml")).unwrap_err().to_string();
    assert!(
        error.contains("scene.toml:9:") && error.contains("unknown variant `cubic`"),
        "{error}"
    );
    let missing = text.replace("tex.png", "gone.png");
    let error = Scene::from_toml(&missing, &dir.join("scene.toml")).unwrap_err().to_string();
    assert!(
        error.contains("object[0].material.diffuse_map") && error.contains("gone.png"),
        "{error}"
    );
    assert_eq!(TextureFilter::default(), TextureFilter::Bilinear);
}

/// Anisotropic filtering: on a floor seen at a grazing angle, the far checker keeps more of
/// its contrast than trilinear leaves it (the device's image and the reference's alike), and
/// the reference's probes (the specification's example) are nearer the device's anisotropic
/// image than its trilinear sampling is: a reference that probed across the footprint, or
/// read one trilinear sample, fails it.
#[test]
fn anisotropic_filtering_keeps_the_far_contrast_and_the_reference_follows_it() {
    let dir = crate::common::output_dir("textures-anisotropic");
    checker(&dir, 256, 8, [[40, 50, 70], [235, 230, 215]]);
    let (width, height) = (128usize, 128usize);
    let mut gpu = Gpu::new();
    let mut images: Vec<(Vec<f64>, Vec<f64>)> = Vec::new();
    for filter in ["trilinear", "anisotropic-16"] {
        let text = format!(
            "[output]\nwidth = {width}\nheight = {height}\nbackground = [0, 0, 0]\n[camera]\n\
             eye = [0.0, 1.0, 4.0]\ntarget = [0.0, 0.0, -6.0]\nfov_y = 55\n[shading]\n\
             texture_filter = \"{filter}\"\n[[light]]\ntype = \"ambient\"\ncolor = [1, 1, 1]\n\
             [[object]]\nshape = \"plane\"\nsize = 40\nmaterial = {{ ambient = [1, 1, 1], \
             diffuse = [0, 0, 0], specular = [0, 0, 0], ambient_map = \"checker.png\" }}\n"
        );
        let scene = Scene::from_toml(&text, &dir.join("scene.toml")).unwrap();
        let settings = RenderSettings::new(&scene, ColorFormat::Float32);
        let options =
            vkshade::cpu::reference::ReferenceOptions { samples_per_axis: 1, exact_shapes: false };
        let truth = vkshade::cpu::reference::render(&scene, &settings, &options).unwrap();
        let mut uploaded = gpu.renderer.upload(&scene, &[ShadingModel::Phong]).unwrap();
        let image = gpu.renderer.render(&mut uploaded, &settings).unwrap();
        let floats = |i: &vkshade::RenderedImage| match &i.pixels {
            vkshade::Pixels::Float32(p) => p.chunks_exact(4).map(|c| f64::from(c[0])).collect(),
            other => panic!("not float: {other:?}"),
        };
        images.push((floats(&image), floats(&truth)));
    }
    // The far floor: the rows below the horizon where a pixel spans several squares' length.
    let horizon = (0..height)
        .find(|&y| images[0].0[y * width + width / 2] > 0.0)
        .expect("the floor is drawn");
    let band = horizon + 1..horizon + 12;
    let contrast = |red: &[f64]| {
        let mut sum = 0.0;
        for y in band.clone() {
            for x in 0..width - 1 {
                sum += (red[y * width + x + 1] - red[y * width + x]).abs();
            }
        }
        sum
    };
    let ((tri_gpu, tri_ref), (aniso_gpu, aniso_ref)) = (&images[0], &images[1]);
    let (t, a) = (contrast(tri_gpu), contrast(aniso_gpu));
    let (tr, ar) = (contrast(tri_ref), contrast(aniso_ref));
    eprintln!("contrast: device trilinear {t:.2}, anisotropic {a:.2}; reference {tr:.2}, {ar:.2}");
    assert!(a > 1.2 * t, "the device's anisotropic far floor: {a} against trilinear's {t}");
    assert!(ar > 1.2 * tr, "the reference's anisotropic far floor: {ar} against {tr}");
    let rmse = |p: &[f64], q: &[f64]| {
        (p.iter().zip(q).map(|(a, b)| (a - b) * (a - b)).sum::<f64>() / p.len() as f64).sqrt()
    };
    let (probes, one) = (rmse(aniso_gpu, aniso_ref), rmse(aniso_gpu, tri_ref));
    eprintln!(
        "device anisotropic against the reference's: {probes:.4}; against trilinear {one:.4}"
    );
    assert!(probes < one, "the reference's probes {probes} against its trilinear {one}");
    gpu.finish();
}

/// `[shading] mip_levels`: trilinear filtering that reads one level is bilinear's image, and
/// at each count the device's image is nearest the reference's at the same count (a sampler
/// or a reference that ignored the count, or clamped to another level, fails it); 0 and 16
/// are errors naming the key, from the file, the renderer and the reference alike.
#[test]
fn mip_levels_clamp_the_device_and_the_reference_alike() {
    let dir = crate::common::output_dir("textures-mip-levels");
    checker(&dir, 256, 4, [[40, 50, 70], [235, 230, 215]]);
    let text = |filter: &str, levels: &str| {
        format!(
            "[output]\nwidth = 96\nheight = 96\nbackground = [0, 0, 0]\n[camera]\n\
             eye = [0.0, 1.0, 4.0]\ntarget = [0.0, 0.0, -6.0]\nfov_y = 55\n[shading]\n\
             texture_filter = \"{filter}\"\n{levels}\n[[light]]\ntype = \"ambient\"\n\
             color = [1, 1, 1]\n[[object]]\nshape = \"plane\"\nsize = 40\n\
             material = {{ ambient = [1, 1, 1], diffuse = [0, 0, 0], specular = [0, 0, 0], \
             ambient_map = \"checker.png\" }}\n"
        )
    };
    let floats = |i: &vkshade::RenderedImage| match &i.pixels {
        vkshade::Pixels::Float32(p) => p.clone(),
        other => panic!("not float: {other:?}"),
    };
    let scene = Scene::from_toml(&text("bilinear", ""), &dir.join("scene.toml")).unwrap();
    let options =
        vkshade::cpu::reference::ReferenceOptions { samples_per_axis: 1, exact_shapes: false };
    let mut gpu = Gpu::new();
    let mut uploaded = gpu.renderer.upload(&scene, &[ShadingModel::Phong]).unwrap();
    let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
    let bilinear = floats(&gpu.renderer.render(&mut uploaded, &settings).unwrap());
    settings.shading.texture_filter = TextureFilter::Trilinear;
    let counts = [Some(1), Some(3), None];
    let mut device = Vec::new();
    let mut truth = Vec::new();
    for levels in counts {
        settings.shading.mip_levels = levels;
        device.push(floats(&gpu.renderer.render(&mut uploaded, &settings).unwrap()));
        let reference = vkshade::cpu::reference::render(&scene, &settings, &options).unwrap();
        truth.push(floats(&reference));
    }
    let largest = device[0].iter().zip(&bilinear).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max);
    assert!(largest < 1e-6, "trilinear in one level against bilinear: {largest}");
    let rmse = |p: &[f32], q: &[f32]| {
        let sum: f64 = p.iter().zip(q).map(|(a, b)| f64::from(a - b).powi(2)).sum();
        (sum / p.len() as f64).sqrt()
    };
    for (i, image) in device.iter().enumerate() {
        let errors: Vec<f64> = truth.iter().map(|t| rmse(image, t)).collect();
        eprintln!(
            "device at {:?} levels against the reference at each count: {errors:.4?}",
            counts[i]
        );
        for (j, e) in errors.iter().enumerate().filter(|&(j, _)| j != i) {
            assert!(
                errors[i] * 2.0 < *e,
                "at {:?}: {} against {e} at {:?}",
                counts[i],
                errors[i],
                counts[j]
            );
        }
    }
    for bad in ["mip_levels = 0", "mip_levels = 16"] {
        let error = Scene::from_toml(&text("trilinear", bad), &dir.join("scene.toml"))
            .unwrap_err()
            .to_string();
        assert!(
            error.contains("scene.toml:11: shading.mip_levels: expected a whole number in 1..=15"),
            "{error}"
        );
    }
    settings.shading.mip_levels = Some(0);
    let error = gpu.renderer.render(&mut uploaded, &settings).unwrap_err().to_string();
    assert!(error.contains("shading.mip_levels"), "{error}");
    let error = vkshade::cpu::reference::render(&scene, &settings, &options).unwrap_err();
    assert!(error.to_string().contains("shading.mip_levels"), "{error}");
    gpu.finish();
}
