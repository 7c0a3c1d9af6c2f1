//! OBJ materials: `mtllib` and `usemtl` groups render each in its own MTL material (checked
//! against the independent f64 evaluation of that material), a scene material overrides them
//! all, and each malformed MTL case is a one-line error naming the file and line.

use crate::common::reference::Reference;
use crate::common::Gpu;
use vkshade::model::mesh::scene_meshes;
use vkshade::{ColorFormat, RenderSettings, Scene, ShadingModel};

fn roof() -> Scene {
    Scene::load(crate::common::root().join("assets/roof_mtl.toml")).unwrap()
}

#[test]
fn each_usemtl_group_renders_in_its_own_material() {
    let scene = roof();
    let meshes = scene_meshes(&scene).unwrap();
    let groups = &meshes[0].groups;
    assert_eq!(groups.len(), 3, "{groups:?}");
    let materials: Vec<_> = groups.iter().map(|g| g.material.unwrap()).collect();
    // roof.mtl: tiles (Kd 0.7 0.25 0.18), plaster (illum 1: no specular), stone.
    assert_eq!(materials[0].diffuse.x, 0.7);
    assert_eq!(materials[1].specular, glam::DVec3::ZERO);
    assert_eq!(materials[2].shininess, 8.0);
    let mut gpu = Gpu::new();
    let mut uploaded = gpu.renderer.upload(&scene, &[ShadingModel::Phong]).unwrap();
    let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
    (settings.width, settings.height) = (160, 120);
    let image = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    // For each group: the reference of the scene with that group's material on the object,
    // at the interior pixels of that group's triangles.
    let mut checked = [0usize; 3];
    for (g, group) in groups.iter().enumerate() {
        let mut alone = scene.clone();
        alone.objects[0].material = materials[g];
        let mut plain = meshes.clone();
        plain[0].groups.clear();
        let reference = Reference::new(&alone, &plain, &settings);
        let range =
            group.first_triangle as usize..(group.first_triangle + group.triangle_count) as usize;
        for j in 0..settings.height {
            for i in 0..settings.width {
                let (Some(centre), corners) = reference.pixel(i, j) else { continue };
                let interior =
                    corners.iter().all(|c| c.is_some_and(|c| range.contains(&c.triangle)));
                if !range.contains(&centre.triangle) || !interior {
                    continue;
                }
                let p = image.pixel(i, j);
                let worst =
                    (0..3).map(|c| (p[c] as f64 - centre.color[c]).abs()).fold(0.0, f64::max);
                assert!(worst < 2e-3, "group {g} at ({i}, {j}): {p:?} against {}", centre.color);
                checked[g] += 1;
            }
        }
    }
    // The tiles and the plaster are in view (the stone floor faces down, away from the eye).
    assert!(checked[0] > 50 && checked[1] > 50, "interior pixels per group: {checked:?}");
    // A scene material on the object overrides every group: one draw, the scene's colour.
    let mut overridden = scene.clone();
    overridden.objects[0].use_file_materials = false;
    assert!(scene_meshes(&overridden).unwrap()[0].groups.is_empty());
    let from_file = Scene::load(crate::common::root().join("assets/roof_smooth.toml")).unwrap();
    assert!(!from_file.objects[0].use_file_materials, "roof_smooth.toml gives a material");
    drop(uploaded);
    gpu.finish();
}

#[test]
fn malformed_materials_are_one_line_errors_with_file_and_line() {
    let dir = crate::common::output_dir("materials");
    let triangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let cases = [
        (
            "short.obj",
            format!("mtllib short.mtl\n{triangle}usemtl m\nf 1 2 3\n"),
            Some(("short.mtl", "newmtl m\nKd 1 2\n")),
            "short.mtl:2: `Kd` needs 3 numbers, found 2",
        ),
        (
            "missing.obj",
            format!("mtllib nowhere.mtl\n{triangle}usemtl m\nf 1 2 3\n"),
            None,
            "missing.obj:1: mtllib nowhere.mtl: ",
        ),
        (
            "unknown.obj",
            format!("mtllib ok.mtl\n{triangle}usemtl other\nf 1 2 3\n"),
            Some(("ok.mtl", "newmtl m\nKd 1 1 1\n")),
            "unknown.obj:5: usemtl other: no such material in ok.mtl",
        ),
        (
            "nolib.obj",
            format!("{triangle}usemtl m\nf 1 2 3\n"),
            None,
            "nolib.obj:4: usemtl m: no `mtllib`",
        ),
    ];
    for (obj, text, mtl, expected) in cases {
        std::fs::write(dir.join(obj), text).unwrap();
        if let Some((name, body)) = mtl {
            std::fs::write(dir.join(name), body).unwrap();
        }
        let scene_text = format!("[[light]]\ntype = \"ambient\"\n[[object]]\nmesh = \"{obj}\"\n");
        let scene = Scene::from_toml_str(&scene_text, &dir).unwrap();
        let error = scene_meshes(&scene).unwrap_err().to_string();
        assert!(error.contains(expected), "{obj}: {error}");
        assert_eq!(error.lines().count(), 1);
        // With a scene material the file's materials are not read: it renders.
        let with_material = format!("{scene_text}material = {{ diffuse = [0.5, 0.5, 0.5] }}\n");
        let scene = Scene::from_toml_str(&with_material, &dir).unwrap();
        let mesh = &scene_meshes(&scene).unwrap()[0];
        assert!(mesh.groups.is_empty(), "{obj}");
    }
    // illum beyond 2 renders as 2, with a warning the mesh carries.
    std::fs::write(dir.join("glass.mtl"), "newmtl g\nKd 0.5 0.5 0.5\nillum 4\n").unwrap();
    std::fs::write(
        dir.join("glass.obj"),
        format!("mtllib glass.mtl\n{triangle}usemtl g\nf 1 2 3\n"),
    )
    .unwrap();
    let scene = Scene::from_toml_str("[[object]]\nmesh = \"glass.obj\"\n", &dir).unwrap();
    let mesh = &scene_meshes(&scene).unwrap()[0];
    assert!(
        mesh.warnings.iter().any(|w| w.contains("glass.mtl:3: illum 4")),
        "{:?}",
        mesh.warnings
    );
}
