//! One validation for every scene: a scene built in code (or a parsed scene changed in code)
//! with a bad value gets the error the scene file with that value gets, with the same key and
//! words; nothing given to the public API panics or reaches the GPU to give NaN; defaults agree
//! between code and TOML.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use crate::common::Gpu;
use glam::DVec3;
use vkshade::model::mesh::Mesh;
use vkshade::{
    ErrorKind, Geometry, Light, LightKind, Material, Object, Scene, ShadingModel, Shape,
};

const GOOD: &str = r#"[output]
width = 32
height = 24
[camera]
eye = [0.0, 1.0, 4.0]
[[light]]
type = "point"
position = [2.0, 3.0, 2.0]
diffuse = [0.8, 0.8, 0.8]
specular = [1.0, 1.0, 1.0]
[[light]]
type = "spot"
position = [0.0, 4.0, 0.0]
direction = [0.0, -1.0, 0.0]
cutoff = 30.0
exponent = 2.0
diffuse = [0.5, 0.5, 0.5]
[[object]]
shape = "sphere"
material = { diffuse = [0.7, 0.2, 0.2], shininess = 20.0 }
[[object]]
shape = "torus"
translate = [1.5, 0.0, 0.0]
"#;

/// What follows the location (`file:line[:col]: ` or `scene: `) in an error.
fn message(error: &vkshade::Error) -> String {
    let text = error.to_string();
    let after_location = text.find(": ").map_or(text.as_str(), |at| &text[at + 2..]);
    // A TOML error's location may carry a column: `file:3:12: `.
    after_location.to_string()
}

fn good() -> Scene {
    Scene::from_toml(GOOD, Path::new("good.toml")).unwrap()
}

/// (text substituted into GOOD, the same change made in code)
type Case = (&'static str, &'static str, fn(&mut Scene));

fn cases() -> Vec<Case> {
    vec![
        ("width = 32", "width = 0", |s| s.output.width = 0),
        ("[output]\n", "[output]\nsamples = 3\n", |s| s.output.samples = 3),
        ("[output]\n", "[output]\nbackground = [0, -1, 0]\n", |s| {
            s.output.background = DVec3::new(0.0, -1.0, 0.0)
        }),
        ("[output]\n", "[output]\nshadow_map_size = 8\n", |s| s.output.shadow_map_size = 8),
        ("[camera]\n", "[camera]\nfov_y = 200.0\n", |s| s.camera.fov_y = 200.0),
        ("[camera]\n", "[camera]\nnear = 0.0\n", |s| s.camera.near = 0.0),
        ("[camera]\n", "[camera]\nfar = 0.01\n", |s| s.camera.far = 0.01),
        ("[camera]\n", "[camera]\nup = [0.0, 0.0, 0.0]\n", |s| s.camera.up = DVec3::ZERO),
        ("eye = [0.0, 1.0, 4.0]", "eye = [0.0, 0.0, 0.0]", |s| s.camera.eye = DVec3::ZERO),
        ("eye = [0.0, 1.0, 4.0]", "eye = [0.0, 4.0, 0.0]", |s| {
            s.camera.eye = DVec3::new(0.0, 4.0, 0.0)
        }),
        ("cutoff = 30.0", "cutoff = 200.0", |s| s.lights[1].cutoff = 200.0),
        ("exponent = 2.0", "exponent = -1.0", |s| s.lights[1].exponent = -1.0),
        ("cutoff = 30.0", "cutoff = 85.0\nshadows = true", |s| {
            s.lights[1].cutoff = 85.0;
            s.lights[1].shadows = true;
        }),
        ("diffuse = [0.8, 0.8, 0.8]", "diffuse = [0.8, -0.8, 0.8]", |s| {
            s.lights[0].diffuse = DVec3::new(0.8, -0.8, 0.8)
        }),
        ("diffuse = [0.8, 0.8, 0.8]", "diffuse = [0.8, 0.8, 0.8]\nattenuation = [0, 0, 0]", |s| {
            s.lights[0].attenuation = DVec3::ZERO
        }),
        ("direction = [0.0, -1.0, 0.0]", "direction = [0.0, 0.0, 0.0]", |s| {
            s.lights[1].direction = DVec3::ZERO
        }),
        ("shape = \"sphere\"", "shape = \"sphere\"\nsegments = 2", |s| {
            s.objects[0].geometry =
                Geometry::Shape(Shape::Sphere { radius: 1.0, segments: 2, rings: 16 })
        }),
        ("shape = \"sphere\"", "shape = \"sphere\"\nradius = -1.0", |s| {
            s.objects[0].geometry =
                Geometry::Shape(Shape::Sphere { radius: -1.0, segments: 32, rings: 16 })
        }),
        ("shape = \"torus\"", "shape = \"torus\"\nminor_radius = 2.0", |s| {
            s.objects[1].geometry = Geometry::Shape(Shape::Torus {
                major_radius: 1.0,
                minor_radius: 2.0,
                segments: 32,
                rings: 16,
            })
        }),
        ("translate = [1.5, 0.0, 0.0]", "translate = [1.5, 0.0, 0.0]\nscale = [1, 0, 1]", |s| {
            s.objects[1].transform.scale = DVec3::new(1.0, 0.0, 1.0)
        }),
        ("shininess = 20.0", "shininess = -1.0", |s| s.objects[0].material.shininess = -1.0),
        ("shininess = 20.0", "shininess = 20.0, blinn_shininess = -2.0", |s| {
            s.objects[0].material.blinn_shininess = Some(-2.0)
        }),
        ("translate = [1.5, 0.0, 0.0]", "translate = [1.5, 0.0, 0.0]\ncrease_angle = 190.0", |s| {
            s.objects[1].crease_angle = 190.0
        }),
        ("shape = \"sphere\"", "shape = \"sphere\"\nsegments = 8192\nrings = 8192", |s| {
            s.objects[0].geometry =
                Geometry::Shape(Shape::Sphere { radius: 1.0, segments: 8192, rings: 8192 })
        }),
    ]
}

#[test]
fn a_code_built_scene_gets_the_scene_files_error() {
    assert!(good().check().is_ok());
    for (from, to, change) in cases() {
        assert!(GOOD.contains(from), "{from}");
        let text = GOOD.replacen(from, to, 1);
        let from_file = Scene::from_toml(&text, Path::new("bad.toml"))
            .expect_err(&format!("the file with `{to}` is refused"));
        let mut scene = good();
        scene.source = std::path::PathBuf::new();
        change(&mut scene);
        let from_code = scene.check().expect_err(&format!("the code-built `{to}` is refused"));
        assert_eq!(message(&from_code), message(&from_file), "`{to}`");
        assert!(from_code.to_string().starts_with("scene: "), "{from_code}");
        assert_eq!(from_code.kind(), ErrorKind::Input);
    }
}

#[test]
fn a_non_finite_value_in_code_gets_the_files_words() {
    let from_file = Scene::from_toml(
        &GOOD.replacen("[2.0, 3.0, 2.0]", "[nan, 3.0, 2.0]", 1),
        Path::new("bad.toml"),
    )
    .unwrap_err();
    let mut scene = good();
    scene.lights[0].position.x = f64::NAN;
    let from_code = scene.check().unwrap_err();
    // The file's error comes from the number itself (before any key is known); the code's
    // names the key, with the same words.
    assert!(from_file.to_string().ends_with("expected a finite number, found NaN"), "{from_file}");
    assert_eq!(
        from_code.to_string(),
        "good.toml: light[0] (point).position: expected a finite number, found NaN"
    );
    let from_file = Scene::from_toml(
        &GOOD.replacen("[2.0, 3.0, 2.0]", "[2.0, 3.0, 2e19]", 1),
        Path::new("bad.toml"),
    )
    .unwrap_err();
    let mut scene = good();
    scene.lights[0].position.z = 2e19;
    let from_code = scene.check().unwrap_err();
    assert!(from_file.to_string().ends_with("expected a number within +-1e18, found 2e19"));
    assert!(from_code
        .to_string()
        .ends_with("position: expected a number within +-1e18, found 2e19"));
}

/// A shininess whose derived Blinn exponent (4 alpha) is out of range is refused with the
/// number the user wrote, from a file and from code; with its own blinn_shininess it is fine.
#[test]
fn a_shininess_out_of_blinns_range_is_refused_with_the_number_written() {
    let text = |material: &str| {
        format!("[[light]]\ntype = \"point\"\nposition = [0, 2, 2]\n[[object]]\nshape = \"sphere\"\nmaterial = {{ {material} }}\n")
    };
    let error = Scene::from_toml_str(&text("shininess = 3e17"), Path::new("big.toml"))
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("object[0].material.shininess") && error.contains("found 3e17"),
        "{error}"
    );
    assert!(!error.contains("1.2e18"), "the derived number: {error}");
    let own = text("shininess = 3e17, blinn_shininess = 100.0");
    assert!(Scene::from_toml_str(&own, Path::new("big.toml")).is_ok());
    let mut coded = Scene::from_toml_str(&text("shininess = 10.0"), Path::new(".")).unwrap();
    coded.objects[0].material.shininess = 3e17;
    assert!(coded.check().unwrap_err().to_string().contains("found 3e17"));
}

#[test]
fn defaults_agree_between_code_and_toml() {
    let text = "[[light]]\ntype = \"point\"\nposition = [0, 2, 2]\ndiffuse = [1, 1, 1]\n[[object]]\nshape = \"sphere\"\nmaterial = { shininess = 10.0 }\n";
    let parsed = Scene::from_toml_str(text, Path::new(".")).unwrap();
    let coded = Material { shininess: 10.0, ..Material::default() };
    assert_eq!(parsed.objects[0].material, coded);
    assert_eq!(coded.blinn_exponent(), 40.0, "beta defaults to 4 alpha in code too");
    let built = Scene::new(
        vec![Light::point(DVec3::new(0.0, 2.0, 2.0), DVec3::ONE, DVec3::ZERO)],
        vec![Object::shape(Shape::Sphere { radius: 1.0, segments: 32, rings: 16 }, coded)],
    );
    assert_eq!(parsed.output, built.output);
    assert_eq!(parsed.camera, built.camera);
    assert_eq!(parsed.shading, built.shading);
    assert_eq!(parsed.lights, built.lights);
    // from_toml_str names the text `scene` and resolves meshes against the folder given.
    let error = Scene::from_toml_str("[output]\nwidth = 0\n", Path::new(".")).unwrap_err();
    assert_eq!(
        error.to_string(),
        "scene:2: output.width: expected a whole number in 1..=4294967295, found 0"
    );
    let mesh =
        Scene::from_toml_str("[[object]]\nmesh = \"m.obj\"\n", Path::new("/models")).unwrap();
    assert_eq!(mesh.objects[0].geometry, Geometry::Mesh("/models/m.obj".into()));
}

fn sphere_mesh() -> Mesh {
    vkshade::model::mesh::scene_meshes(&good()).unwrap().remove(0)
}

#[test]
fn bad_code_built_scenes_and_meshes_are_errors_at_upload_not_panics() {
    let gpu = Gpu::new();
    let scene = good();
    let mut meshes = vkshade::model::mesh::scene_meshes(&scene).unwrap();
    // A NaN light position, a zero scale and an 85-degree shadowed spot: refused at upload.
    for change in [
        (|s: &mut Scene| s.lights[0].position.x = f64::NAN) as fn(&mut Scene),
        |s| s.objects[0].transform.scale = DVec3::new(1.0, 0.0, 1.0),
        |s| {
            s.lights[1].cutoff = 85.0;
            s.lights[1].shadows = true;
        },
    ] {
        let mut bad = scene.clone();
        change(&mut bad);
        let error = gpu.renderer.upload(&bad, &ShadingModel::ALL).unwrap_err();
        assert_eq!(error.kind(), ErrorKind::Input, "{error}");
        assert!(gpu.renderer.upload_meshes(&bad, &meshes, &ShadingModel::ALL).is_err());
    }
    // An index out of range, a partial triangle, a NaN vertex, a normal count that does not
    // match: errors naming the object.
    let good_mesh = meshes[0].clone();
    let broken: [fn(&mut Mesh); 4] = [
        |m| m.indices[5] = m.positions.len() as u32 + 7,
        |m| {
            m.indices.pop();
        },
        |m| m.positions[3][1] = f32::NAN,
        |m| {
            m.normals.pop();
        },
    ];
    for breaking in broken {
        meshes[0] = good_mesh.clone();
        breaking(&mut meshes[0]);
        let error = gpu.renderer.upload_meshes(&scene, &meshes, &ShadingModel::ALL).unwrap_err();
        assert!(error.to_string().starts_with("scene: object[0] mesh: "), "{error}");
    }
    // One mesh without normals beside one with them: Phong is refused with a reason, flat
    // alone is fine and renders.
    meshes[0] = good_mesh.clone();
    meshes[1].normals.clear();
    let error = gpu.renderer.upload_meshes(&scene, &meshes, &[ShadingModel::Phong]).unwrap_err();
    assert!(error.to_string().contains("object[1]'s mesh has no vertex normals"), "{error}");
    assert!(gpu.renderer.upload_meshes(&scene, &meshes, &[ShadingModel::Flat]).is_ok());
    gpu.finish();
}

/// xorshift64*: a fixed sequence, so that the property below is the same on every run.
struct Random(u64);

impl Random {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    fn pick<T: Copy>(&mut self, values: &[T]) -> T {
        values[(self.next() % values.len() as u64) as usize]
    }
}

#[test]
fn no_code_built_scene_or_mesh_panics_the_api() {
    let specials =
        [f64::NAN, f64::INFINITY, -f64::INFINITY, 0.0, -0.0, -1.0, 1e19, 1e-300, 85.0, 3.0];
    let mut random = Random(0x5eed_1234_abcd_0001);
    let mut gpu = Gpu::new();
    let base = good();
    let base_meshes = vkshade::model::mesh::scene_meshes(&base).unwrap();
    let mut refused = 0;
    for _ in 0..120 {
        let mut scene = base.clone();
        let value = random.pick(&specials);
        match random.next() % 12 {
            0 => scene.camera.fov_y = value,
            1 => scene.camera.near = value,
            2 => scene.camera.eye.y = value,
            3 => scene.lights[0].position.z = value,
            4 => scene.lights[1].cutoff = value,
            5 => scene.lights[0].attenuation.x = value,
            6 => scene.objects[0].transform.scale.x = value,
            7 => scene.objects[1].transform.rotate.y = value,
            8 => scene.objects[0].material.shininess = value,
            9 => scene.objects[0].material.emission.z = value,
            10 => {
                scene.lights[1].shadows = true;
                scene.lights[1].cutoff = value;
            }
            _ => scene.lights.push(Light {
                kind: LightKind::Spot,
                ..Light::spot(DVec3::Y, -DVec3::Y, value, value)
            }),
        }
        let mut meshes = base_meshes.clone();
        match random.next() % 4 {
            0 => {
                let at = (random.next() % meshes[0].indices.len() as u64) as usize;
                meshes[0].indices[at] =
                    (random.next() % (2 * meshes[0].positions.len() as u64)) as u32;
            }
            1 => meshes[1].positions[0][0] = value as f32,
            2 => meshes[0].normals.truncate((random.next() % 5) as usize),
            _ => {}
        }
        let variants = [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong];
        let model = random.pick(&variants);
        let mut settings = vkshade::RenderSettings::new(&scene, vkshade::ColorFormat::Float32);
        (settings.width, settings.height, settings.shading.model) = (16, 12, model);
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            let uploaded = gpu.renderer.upload_meshes(&scene, &meshes, &[model]);
            uploaded.map(|mut uploaded| gpu.renderer.render(&mut uploaded, &settings))
        }));
        let Ok(result) = outcome else { panic!("the API panicked on {scene:?}") };
        match result {
            Err(_) => refused += 1,
            Ok(Err(e)) => panic!("an accepted upload failed to render: {e}"),
            Ok(Ok(image)) => {
                let vkshade::Pixels::Float32(values) = image.pixels else { unreachable!() };
                assert!(
                    values.iter().all(|v| v.is_finite()),
                    "an accepted scene rendered non-finite pixels"
                );
            }
        }
    }
    assert!(refused > 20 && refused < 120, "{refused} of 120 refused: the property saw both kinds");
    gpu.finish();
}

#[test]
fn a_sphere_mesh_built_in_code_is_valid() {
    assert!(sphere_mesh().check(0).is_ok());
}
