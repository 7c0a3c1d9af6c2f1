//! Normal maps (MTL `norm` / `bump` with `-bm`, the scene's `material.normal_map`): a map of
//! one texel tilts a quad's shading normal, and Phong lights it as a quad whose normal is that
//! tilt does, the tilt worked out here in f64 from the texel and the frame the texture
//! coordinates give (u along x, along y, mirrored, and the object mirrored); `-bm` scales the
//! tilt; Gouraud and flat light the mesh's normals; a map of studs matches `vkshade reference`.

use crate::common::Gpu;
use glam::DVec3;
use std::path::{Path, PathBuf};
use vkshade::{ColorFormat, RenderSettings, Scene, ShadingModel};

/// The texel of the one-texel map: (2 x 200 / 255 - 1, ...) leans right, down and out.
const TILT: [u8; 3] = [200, 90, 220];

/// A folder with an OBJ quad from (-1, -1) to (1, 1) facing +z whose corners take `uvs`, its
/// MTL (`statement` naming its map, or none), and a 4 x 4 map of the one texel TILT.
fn quad(name: &str, uvs: [[f64; 2]; 4], statement: &str) -> PathBuf {
    let dir = crate::common::output_dir(&format!("normal-maps-{name}"));
    image::RgbaImage::from_pixel(4, 4, image::Rgba([TILT[0], TILT[1], TILT[2], 255]))
        .save(dir.join("tilt.png"))
        .unwrap();
    let vt: String = uvs.iter().map(|[u, v]| format!("vt {u} {v}\n")).collect();
    std::fs::write(
        dir.join("quad.obj"),
        format!(
            "mtllib quad.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n{vt}vn 0 0 1\nusemtl m\n\
             f 1/1/1 2/2/1 3/3/1\nf 1/1/1 3/3/1 4/4/1\n"
        ),
    )
    .unwrap();
    std::fs::write(
        dir.join("quad.mtl"),
        format!("newmtl m\nKa 0 0 0\nKd 0.8 0.8 0.8\nKs 0 0 0\n{statement}\n"),
    )
    .unwrap();
    dir
}

/// The light's direction of travel: oblique, so that every component of the normal counts.
const LIGHT: [f64; 3] = [-0.5, -0.3, -0.8];

/// The quad head-on, filling the image, under the directional light LIGHT; `transform` is the
/// object's extra keys.
fn scene(dir: &Path, transform: &str) -> Scene {
    let text = format!(
        "[output]\nwidth = 8\nheight = 8\n[camera]\neye = [0.0, 0.0, 3.0]\n\
         target = [0.0, 0.0, 0.0]\nfov_y = 36.86989764584402\n[[light]]\n\
         type = \"directional\"\ndirection = {LIGHT:?}\ndiffuse = [1.0, 1.0, 1.0]\n\
         [[object]]\nmesh = \"quad.obj\"\n{transform}"
    );
    Scene::from_toml(&text, &dir.join("scene.toml")).unwrap()
}

fn render(gpu: &mut Gpu, scene: &Scene, model: ShadingModel) -> Vec<f32> {
    let mut uploaded = gpu.renderer.upload(scene, &[model]).unwrap();
    let mut settings = RenderSettings::new(scene, ColorFormat::Float32);
    settings.shading.model = model;
    match gpu.renderer.render(&mut uploaded, &settings).unwrap().pixels {
        vkshade::Pixels::Float32(p) => p,
        other => panic!("not float: {other:?}"),
    }
}

/// A quad's case: its name, its corners' uvs, its map statement, its object's keys, and the
/// world normal expected.
type Case = (&'static str, [[f64; 2]; 4], &'static str, &'static str, DVec3);

#[test]
fn a_uniform_normal_map_lights_the_quad_as_its_tilted_normal_would() {
    let m = DVec3::from(TILT.map(|c| 2.0 * f64::from(c) / 255.0 - 1.0));
    let (x, y, z) = (DVec3::X, DVec3::Y, DVec3::Z);
    let plain = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    // (name, corners' uvs, statement, object keys, the world normal: the texel on the frame
    // (t, b, n) the uvs give, t along u, b along v).
    let cases: [Case; 5] = [
        ("plain", plain, "norm tilt.png", "", m.x * x + m.y * y + m.z * z),
        // u up the quad, v to the left.
        (
            "turned",
            [[0.0, 1.0], [0.0, 0.0], [1.0, 0.0], [1.0, 1.0]],
            "bump tilt.png",
            "",
            m.x * y - m.y * x + m.z * z,
        ),
        // u to the left, v up: the texture mirrored, a left-handed frame.
        (
            "mirrored",
            [[1.0, 0.0], [0.0, 0.0], [0.0, 1.0], [1.0, 1.0]],
            "map_bump tilt.png",
            "",
            -m.x * x + m.y * y + m.z * z,
        ),
        // The object mirrored in x: its normal is the mirror image of the plain one.
        ("object mirrored", plain, "norm tilt.png", "scale = [-1.0, 1.0, 1.0]\n", {
            let n = m.x * x + m.y * y + m.z * z;
            DVec3::new(-n.x, n.y, n.z)
        }),
        // -bm 0.5: half the tilt.
        ("scaled", plain, "norm -bm 0.5 tilt.png", "", 0.5 * m.x * x + 0.5 * m.y * y + m.z * z),
    ];
    let l = -DVec3::from(LIGHT).normalize();
    let mut gpu = Gpu::new();
    for (name, uvs, statement, keys, normal) in cases {
        let dir = quad(&name.replace(' ', "-"), uvs, statement);
        let want = 0.8 * normal.normalize().dot(l).max(0.0);
        let flat_want = 0.8 * z.dot(l);
        let image = render(&mut gpu, &scene(&dir, keys), ShadingModel::Phong);
        for (p, pixel) in image.chunks_exact(4).enumerate() {
            for &c in &pixel[..3] {
                assert!(
                    (f64::from(c) - want).abs() < 1e-4,
                    "{name}: pixel {p} is {c}, the tilted normal {normal} gives {want} (untilted {flat_want})"
                );
            }
        }
        // Gouraud and flat light the mesh's normals: the map changes nothing.
        let bare = quad(&format!("{}-bare", name.replace(' ', "-")), uvs, "");
        for model in [ShadingModel::Gouraud, ShadingModel::Flat] {
            let mapped = render(&mut gpu, &scene(&dir, keys), model);
            let unmapped = render(&mut gpu, &scene(&bare, keys), model);
            assert_eq!(mapped, unmapped, "{name} {model:?}");
            assert!((f64::from(mapped[0]) - flat_want).abs() < 1e-4, "{name} {model:?}");
        }
    }
    gpu.finish();
}

#[test]
fn a_map_of_studs_matches_the_reference_and_its_twin_without_is_plain() {
    let dir = crate::common::output_dir("normal-maps-studs");
    std::fs::copy(crate::common::root().join("assets/bumps.png"), dir.join("bumps.png")).unwrap();
    let text = |map: &str| {
        format!(
            "[output]\nwidth = 96\nheight = 96\n[camera]\neye = [0.0, 0.0, 3.2]\n\
             target = [0.0, 0.0, 0.0]\nfov_y = 40.0\n[shading]\nspecular = \"blinn\"\n\
             [[light]]\ntype = \"ambient\"\ncolor = [0.1, 0.1, 0.1]\n[[light]]\ntype = \"point\"\n\
             position = [-2.0, 2.0, 2.0]\ndiffuse = [0.9, 0.9, 0.9]\nspecular = [0.6, 0.6, 0.6]\n\
             [[object]]\nshape = \"plane\"\nsize = 2.0\nrotate = [90.0, 0.0, 20.0]\n\
             material = {{ diffuse = [0.7, 0.5, 0.3], specular = [0.5, 0.5, 0.5], shininess = 30.0{map} }}\n"
        )
    };
    let mapped =
        Scene::from_toml(&text(", normal_map = \"bumps.png\""), &dir.join("s.toml")).unwrap();
    let plain = Scene::from_toml(&text(""), &dir.join("s.toml")).unwrap();
    let mut gpu = Gpu::new();
    let image = render(&mut gpu, &mapped, ShadingModel::Phong);
    let twin = render(&mut gpu, &plain, ShadingModel::Phong);
    gpu.finish();
    let settings = RenderSettings::new(&mapped, ColorFormat::Float32);
    let truth = vkshade::cpu::reference::render(&mapped, &settings, &Default::default()).unwrap();
    let vkshade::Pixels::Float32(truth) = truth.pixels else { panic!("float expected") };
    let rmse = |a: &[f32], b: &[f32]| {
        let sum: f64 = a.iter().zip(b).map(|(p, q)| f64::from(p - q).powi(2)).sum();
        (sum / a.len() as f64).sqrt()
    };
    let (error, difference) = (rmse(&image, &truth), rmse(&image, &twin));
    assert!(error < 2e-3, "RMSE {error} against the reference");
    // The studs are there: the twin is far from the mapped image, and from the truth.
    assert!(difference > 20.0 * error, "the map changed the image by {difference} only");
}

#[test]
fn normal_map_statements_and_keys_are_checked_in_words() {
    let dir = quad("words", [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], "");
    image::GrayImage::from_pixel(4, 4, image::Luma([128])).save(dir.join("height.png")).unwrap();
    let mesh = |statement: &str| {
        std::fs::write(
            dir.join("quad.mtl"),
            format!("newmtl m\nKa 0 0 0\nKd 0.8 0.8 0.8\nKs 0 0 0\n{statement}\n"),
        )
        .unwrap();
        let path = dir.join("quad.obj");
        vkshade::model::mesh::parse_obj(&std::fs::read(&path).unwrap(), &path)
    };
    // A grey bump map is a height map: left out, said.
    let topology = mesh("bump height.png").unwrap();
    assert!(topology.material_maps.iter().all(Option::is_none));
    assert!(
        topology.warnings.iter().any(|w| w.contains("quad.mtl:5: `bump height.png` is grey")),
        "{:?}",
        topology.warnings
    );
    let error = mesh("norm -bm nan tilt.png").unwrap_err().to_string();
    assert!(error.contains("quad.mtl:5") && error.contains("-bm nan"), "{error}");
    let scene = |map: &str| {
        let text = format!(
            "[[light]]\ntype = \"ambient\"\ncolor = [1.0, 1.0, 1.0]\n[[object]]\nmesh = \"quad.obj\"\n\
             material = {{ diffuse = [1.0, 1.0, 1.0], {map} }}\n"
        );
        Scene::from_toml(&text, &dir.join("scene.toml"))
    };
    let scaled = scene("normal_map = { file = \"tilt.png\", scale = 0.25 }").unwrap();
    let maps = scaled.objects[0].maps.as_ref().unwrap();
    assert!(maps.normal.is_some() && maps.normal_scale == 0.25);
    for (map, expected) in [
        ("normal_map = { file = \"tilt.png\", srgb = true }", "normal_map: srgb = true"),
        ("normal_map = { file = \"tilt.png\", scale = nan }", "normal_map: scale"),
        ("diffuse_map = { file = \"tilt.png\", scale = 2.0 }", "scale is a normal map's key"),
    ] {
        let error = scene(map).unwrap_err().to_string();
        assert!(
            error.contains("scene.toml:6: object[0].material.") && error.contains(expected),
            "{error}"
        );
    }
}
