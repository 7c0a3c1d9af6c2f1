//! The lecture's choices made explicit: how vertex normals are weighted (computed here by
//! hand), vertices as points of space (-0.0 is 0.0), and which winding faces outward.

use glam::DVec3;
use std::path::Path;

use crate::common::Gpu;
use vkshade::model::mesh::{mesh_with_normals_weighted, parse_obj, smooth_corner_normals_weighted};
use vkshade::model::scene::{NormalMode, NormalWeighting};
use vkshade::{ColorFormat, RenderSettings, Scene, ShadingModel};

/// Two faces at the origin: one of area 1/2 facing +z with a right angle there, one of
/// area 1 facing +y with 45 degrees there.
const TWO_FACES: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 2\nv 1 0 1\nf 1 2 3\nf 1 4 5\n";

#[test]
fn uniform_area_and_angle_weighting_give_the_normals_computed_by_hand() {
    let topology = parse_obj(TWO_FACES.as_bytes(), Path::new("two.obj")).unwrap();
    let at_origin = |weighting| smooth_corner_normals_weighted(&topology, 180.0, weighting)[0][0];
    let close = |a: DVec3, b: DVec3| (a - b).length() < 1e-12;
    let s5 = 5f64.sqrt();
    // The lecture's plain sum: (0, 0, 1) + (0, 1, 0).
    let uniform = at_origin(NormalWeighting::Uniform);
    assert!(close(uniform, DVec3::new(0.0, 1.0, 1.0) / 2f64.sqrt()), "{uniform}");
    // By area: 1/2 (0, 0, 1) + 1 (0, 1, 0).
    let area = at_origin(NormalWeighting::Area);
    assert!(close(area, DVec3::new(0.0, 2.0, 1.0) / s5), "{area}");
    // By angle: pi/2 (0, 0, 1) + pi/4 (0, 1, 0).
    let angle = at_origin(NormalWeighting::Angle);
    assert!(close(angle, DVec3::new(0.0, 1.0, 2.0) / s5), "{angle}");
    // The default is angle.
    let scene = Scene::from_toml_str(
        "[[light]]\ntype = \"ambient\"\n[[object]]\nmesh = \"two.obj\"\nnormals = \"smooth\"\n",
        Path::new("."),
    )
    .unwrap();
    assert_eq!(scene.objects[0].normal_weighting, NormalWeighting::Angle);
    let bad = Scene::from_toml_str(
        "[[object]]\nmesh = \"two.obj\"\nnormal_weighting = \"mean\"\n",
        Path::new("."),
    )
    .unwrap_err()
    .to_string();
    assert!(bad.contains("normal_weighting") || bad.contains("angle"), "{bad}");
}

#[test]
fn positions_that_differ_only_in_the_sign_of_zero_are_one_vertex() {
    // A square of two triangles written with its shared corners once as 0 and once as -0.
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv -0.000000 -0.000000 0\nv 1 1 -0.0\nv 0 1 0\n\
               f 1 2 3\nf 4 5 6\n";
    let topology = parse_obj(obj.as_bytes(), Path::new("seam.obj")).unwrap();
    assert_eq!(topology.positions.len(), 4, "{:?}", topology.positions);
    // Welded, the smooth normals of the bent square are averaged across the diagonal.
    let bent = "v 0 0 0\nv 1 0 0\nv 1 1 0.5\nv -0.0 -0.0 0\nv 1 1 0.5\nv 0 1 0\nf 1 2 3\nf 4 5 6\n";
    let topology = parse_obj(bent.as_bytes(), Path::new("bent.obj")).unwrap();
    let mesh =
        mesh_with_normals_weighted(&topology, NormalMode::Smooth, 180.0, NormalWeighting::Angle);
    assert_eq!(mesh.positions.len(), 4);
}

/// A unit cube as an OBJ, its triangles counter-clockwise seen from outside, or clockwise.
fn cube_obj(clockwise: bool) -> String {
    let mut text = String::new();
    for z in [0, 1] {
        for y in [0, 1] {
            for x in [0, 1] {
                text += &format!("v {} {} {}\n", x as f64 - 0.5, y as f64 - 0.5, z as f64 - 0.5);
            }
        }
    }
    // Counter-clockwise seen from outside.
    let faces =
        [[1, 3, 4, 2], [5, 6, 8, 7], [1, 2, 6, 5], [3, 7, 8, 4], [1, 5, 7, 3], [2, 4, 8, 6]];
    // Each quad as two triangles (so that both windings cut it along the same diagonal).
    for [a, b, c, d] in faces {
        for mut triangle in [[a, b, c], [a, c, d]] {
            if clockwise {
                triangle.reverse();
            }
            text += &format!("f {} {} {}\n", triangle[0], triangle[1], triangle[2]);
        }
    }
    text
}

#[test]
fn a_clockwise_mesh_with_front_face_cw_renders_as_the_counter_clockwise_one() {
    let dir = crate::common::output_dir("front-face");
    std::fs::write(dir.join("ccw.obj"), cube_obj(false)).unwrap();
    std::fs::write(dir.join("cw.obj"), cube_obj(true)).unwrap();
    let scene = |mesh: &str, front: &str| {
        Scene::from_toml_str(
            &format!(
                "[output]\nwidth = 64\nheight = 48\n[camera]\neye = [1.6, 1.2, 2.2]\ntarget = [0.0, 0.0, 0.0]\n\
                 [[light]]\ntype = \"point\"\nposition = [2.0, 3.0, 2.5]\ndiffuse = [1.0, 1.0, 1.0]\nspecular = [1.0, 1.0, 1.0]\n\
                 [[object]]\nmesh = \"{mesh}\"\nnormals = \"flat\"\nrotate = [10.0, 20.0, 0.0]\n{front}"
            ),
            &dir,
        )
        .unwrap()
    };
    let mut gpu = Gpu::new();
    let mut render = |scene: &Scene, model| {
        let mut uploaded = gpu.renderer.upload(scene, &[model]).unwrap();
        let mut settings = RenderSettings::new(scene, ColorFormat::Float32);
        settings.shading.model = model;
        gpu.renderer.render(&mut uploaded, &settings).unwrap()
    };
    for model in [ShadingModel::Flat, ShadingModel::Phong] {
        let ccw = render(&scene("ccw.obj", ""), model);
        let cw = render(&scene("cw.obj", "front_face = \"cw\"\n"), model);
        let lit = (0..48)
            .flat_map(|y| (0..64).map(move |x| (x, y)))
            .filter(|&(x, y)| ccw.pixel(x, y)[0] > 0.05)
            .count();
        assert!(lit > 300, "{model:?}: only {lit} lit pixels: the test scene shows nothing");
        // The same triangles, each starting at another corner: the same image to float
        // rounding (a flat colour's centroid sums its corners in another order).
        let worst = (0..48)
            .flat_map(|y| (0..64).map(move |x| (x, y)))
            .map(|(x, y)| {
                let (a, b) = (ccw.pixel(x, y), cw.pixel(x, y));
                (0..4).map(|c| (a[c] - b[c]).abs()).fold(0.0f32, f32::max)
            })
            .fold(0.0f32, f32::max);
        assert!(worst <= 1e-6, "{model:?}: front_face = cw differs from the ccw mesh by {worst}");
        // Without the key, the clockwise cube shows its inside (back faces culled: other
        // faces, other normals): a different image.
        let wrong = render(&scene("cw.obj", ""), model);
        assert!(ccw.pixels != wrong.pixels, "{model:?}: the winding made no difference");
    }
    gpu.finish();
}
