//! Property tests: random valid scenes (random lights of every kind, materials, transforms
//! with mirrors, procedural shapes and small random meshes, random shading settings) render
//! without a non-finite pixel and agree with the f64 evaluation of the contract.

use std::cell::RefCell;
use std::fmt::Write as _;

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed, TestRunner};

use crate::common::reference::{compare, Interior, Reference};
use crate::common::Gpu;
use vkshade::model::mesh::scene_meshes;
use vkshade::{ColorFormat, RenderSettings, Scene};

fn v3(range: std::ops::Range<f64>) -> impl Strategy<Value = [f64; 3]> + Clone {
    [range.clone(), range.clone(), range]
}

fn vector(v: [f64; 3]) -> String {
    format!("[{:.4}, {:.4}, {:.4}]", v[0], v[1], v[2])
}

fn light() -> impl Strategy<Value = String> {
    let colors = (v3(0.0..1.0), v3(0.0..1.0), v3(0.0..0.2));
    prop_oneof![
        v3(0.0..0.3).prop_map(|c| format!("type = \"ambient\"\ncolor = {}\n", vector(c))),
        (v3(-4.0..4.0), colors.clone(), v3(0.0..0.4)).prop_map(|(p, (d, s, a), att)| format!(
            "type = \"point\"\nposition = {}\ndiffuse = {}\nspecular = {}\nambient = {}\nattenuation = [{:.3}, {:.3}, {:.3}]\n",
            vector(p), vector(d), vector(s), vector(a), 0.5 + att[0], att[1], att[2]
        )),
        (v3(-1.0..1.0), colors.clone()).prop_filter("a direction", |(d, _)| d.iter().map(|x| x * x).sum::<f64>() > 0.01).prop_map(
            |(dir, (d, s, _))| format!("type = \"directional\"\ndirection = {}\ndiffuse = {}\nspecular = {}\n", vector(dir), vector(d), vector(s))
        ),
        (v3(-4.0..4.0), v3(-1.0..1.0), 5.0..120.0f64, 0.0..16.0f64, colors)
            .prop_filter("a direction", |(_, d, ..)| d.iter().map(|x| x * x).sum::<f64>() > 0.01)
            .prop_map(|(p, dir, cutoff, exponent, (d, s, _))| format!(
                "type = \"spot\"\nposition = {}\ndirection = {}\ncutoff = {cutoff:.2}\nexponent = {exponent:.2}\ndiffuse = {}\nspecular = {}\n",
                vector(p), vector(dir), vector(d), vector(s)
            )),
    ]
}

/// (object table, an OBJ file if it needs one)
fn object(index: usize) -> impl Strategy<Value = (String, Option<String>)> {
    let shape = prop_oneof![
        (6u32..24).prop_map(|s| (
            format!("shape = \"sphere\"\nsegments = {s}\nrings = {}\n", s / 2 + 1),
            None
        )),
        Just(("shape = \"cube\"\nnormals = \"flat\"\n".to_string(), None)),
        (6u32..16).prop_map(|s| (
            format!("shape = \"torus\"\nminor_radius = 0.3\nsegments = {s}\nrings = {s}\n"),
            None
        )),
        Just(("shape = \"plane\"\nsize = 3\nsubdivisions = 3\n".to_string(), None)),
        (prop::collection::vec(v3(-1.0..1.0), 3..12), prop::bool::ANY).prop_map(
            move |(points, flat)| {
                let mut obj = String::new();
                for p in &points {
                    let _ = writeln!(obj, "v {:.4} {:.4} {:.4}", p[0], p[1], p[2]);
                }
                for t in 0..points.len() / 3 {
                    let _ = writeln!(obj, "f {} {} {}", 3 * t + 1, 3 * t + 2, 3 * t + 3);
                }
                let normals = if flat { "flat" } else { "smooth" };
                (format!("mesh = \"mesh{index}.obj\"\nnormals = \"{normals}\"\n"), Some(obj))
            }
        ),
    ];
    let transform = (v3(-1.0..1.0), v3(-180.0..180.0), v3(0.5..1.5), prop::bool::weighted(0.2));
    let material = (v3(0.0..1.0), v3(0.0..1.0), v3(0.0..1.0), 0.0..200.0f64, v3(0.0..0.1));
    (shape, transform, material).prop_map(|((geometry, obj), (t, r, mut s, mirror), (a, d, sp, shininess, e))| {
        if mirror {
            s[0] = -s[0];
        }
        let table = format!(
            "[[object]]\n{geometry}translate = {}\nrotate = {}\nscale = {}\nmaterial = {{ ambient = {}, diffuse = {}, specular = {}, shininess = {shininess:.2}, emission = {} }}\n",
            vector(t), vector(r), vector(s), vector(a), vector(d), vector(sp), vector(e)
        );
        (table, obj)
    })
}

fn scene() -> impl Strategy<Value = (String, Vec<(String, String)>)> {
    let camera = (0.0..360.0f64, -50.0..50.0f64, 3.5..6.0f64, 30.0..70.0f64);
    let shading = (0usize..3, prop::bool::ANY, prop::bool::ANY, prop::bool::ANY, prop::bool::ANY);
    (camera, shading, prop::collection::vec(light(), 1..5), (object(0), object(1), 0usize..2)).prop_map(
        |((azimuth, elevation, distance, fov), (model, blinn, screen, cull, two_sided), lights, (first, second, extra))| {
            let (a, e) = (azimuth.to_radians(), elevation.to_radians());
            let eye = [distance * e.cos() * a.sin(), distance * e.sin(), distance * e.cos() * a.cos()];
            let mut text = format!(
                "[output]\nwidth = 96\nheight = 72\nbackground = [0.05, 0.05, 0.1]\n[camera]\neye = {}\nfov_y = {fov:.2}\n[shading]\nmodel = \"{}\"\nspecular = \"{}\"\ninterpolation = \"{}\"\ncull = \"{}\"\ntwo_sided = {two_sided}\n",
                vector(eye),
                ["flat", "gouraud", "phong"][model],
                if blinn { "blinn" } else { "phong" },
                if screen { "screen" } else { "perspective" },
                if cull { "back" } else { "none" },
            );
            for l in lights {
                let _ = write!(text, "[[light]]\n{l}");
            }
            let mut files = Vec::new();
            for (i, (table, obj)) in [Some(first), if extra == 1 { Some(second) } else { None }].into_iter().flatten().enumerate() {
                text.push_str(&table);
                if let Some(obj) = obj {
                    files.push((format!("mesh{i}.obj"), obj));
                }
            }
            (text, files)
        },
    )
}

/// One case: render, compare with the reference, and return the number of pixels compared.
fn check(
    gpu: &mut Gpu,
    dir: &std::path::Path,
    text: &str,
    files: &[(String, String)],
) -> Result<usize, TestCaseError> {
    for (name, content) in files {
        std::fs::write(dir.join(name), content).unwrap();
    }
    let scene = Scene::from_toml(text, &dir.join("scene.toml"))
        .map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
    let meshes = scene_meshes(&scene).unwrap();
    let mut uploaded =
        gpu.renderer.upload_meshes(&scene, &meshes, &vkshade::ShadingModel::ALL).unwrap();
    let settings = RenderSettings::new(&scene, ColorFormat::Float32);
    let image = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    let reference = Reference::new(&scene, &meshes, &settings);
    // `compare` asserts every pixel finite. Random triangles may cut through each other
    // and spot cones cross surfaces anywhere, so only pixels wholly inside one triangle
    // are compared; the bound stays below half an 8-bit step.
    let c = compare(&reference, &image, Interior::SameTriangle);
    prop_assert!(
        c.coverage_errors == 0,
        "{} coverage errors, first at {:?}\n{text}",
        c.coverage_errors,
        c.coverage_error_at
    );
    prop_assert!(
        c.max < 2e-3 && c.mean < 2e-5,
        "mean {:.2e}, worst {:.2e} at {:?}\n{text}",
        c.mean,
        c.max,
        c.worst
    );
    Ok(c.compared)
}

/// Cases that random runs once found, kept so that they are run every time.
const FOUND: &[(&str, &[(&str, &str)])] = &[
    (
        "[output]\nwidth = 96\nheight = 72\nbackground = [0.05, 0.05, 0.1]\n[camera]\neye = [0.2544, -3.6153, -3.7977]\nfov_y = 38.78\n[shading]\nmodel = \"flat\"\nspecular = \"phong\"\ninterpolation = \"perspective\"\ncull = \"none\"\ntwo_sided = false\n[[light]]\ntype = \"ambient\"\ncolor = [0.0000, 0.0000, 0.0000]\n[[object]]\nmesh = \"mesh0.obj\"\nnormals = \"smooth\"\ntranslate = [0.0000, 0.0000, 0.0000]\nrotate = [0.0000, 0.0000, 0.0000]\nscale = [0.5000, 0.5000, 0.5000]\nmaterial = { ambient = [0.0000, 0.0000, 0.0000], diffuse = [0.0000, 0.0000, 0.0000], specular = [0.0000, 0.0000, 0.0000], shininess = 0.00, emission = [0.0000, 0.0000, 0.0000] }\n[[object]]\nmesh = \"mesh1.obj\"\nnormals = \"smooth\"\ntranslate = [0.3764, 0.0957, 0.7334]\nrotate = [41.8408, 50.4735, -170.9605]\nscale = [1.0532, 0.5025, 0.9136]\nmaterial = { ambient = [0.0000, 0.0000, 0.0000], diffuse = [0.0000, 0.0000, 0.0000], specular = [0.0000, 0.0000, 0.0000], shininess = 0.00, emission = [0.0000, 0.0000, 0.0000] }\n",
        &[("mesh0.obj", "v 0.0000 0.0000 0.0000\nv 0.0000 0.0000 0.0000\nv 0.0000 0.0000 0.0000\nf 1 2 3\n"), ("mesh1.obj", "v 0.5119 0.4183 -0.3787\nv 0.0896 -0.6398 0.9037\nv -0.2979 0.4790 0.1916\nf 1 2 3\n"), ],
    ),
(
    "[output]\nwidth = 96\nheight = 72\nbackground = [0.05, 0.05, 0.1]\n[camera]\neye = [-1.7983, -0.2975, 4.2339]\nfov_y = 67.90\n[shading]\nmodel = \"flat\"\nspecular = \"phong\"\ninterpolation = \"perspective\"\ncull = \"none\"\ntwo_sided = false\n[[light]]\ntype = \"ambient\"\ncolor = [0.0000, 0.0000, 0.0000]\n[[object]]\nmesh = \"mesh0.obj\"\nnormals = \"smooth\"\ntranslate = [-0.0657, 0.9250, -0.6569]\nrotate = [-152.2839, 75.9967, -142.0858]\nscale = [1.1612, 1.0086, 1.2043]\nmaterial = { ambient = [0.0000, 0.0000, 0.0000], diffuse = [0.0000, 0.0000, 0.0000], specular = [0.0000, 0.0000, 0.0000], shininess = 0.00, emission = [0.0000, 0.0000, 0.0000] }\n",
    &[(
        "mesh0.obj",
        "v 0.0000 0.0000 0.0000\nv 0.0000 0.0000 0.0000\nv 0.0000 0.0000 0.0000\nv -0.7622 -0.2544 -0.9215\nv 0.0000 -0.0870 0.0000\nv -0.9482 -0.5606 0.5270\nf 1 2 3\nf 4 5 6\n",
    )],
)];

#[test]
fn cases_found_by_earlier_random_runs_still_pass() {
    let mut gpu = Gpu::new();
    let dir = crate::common::output_dir("properties_found");
    for (text, files) in FOUND {
        let files: Vec<_> = files.iter().map(|(n, c)| (n.to_string(), c.to_string())).collect();
        if let Err(e) = check(&mut gpu, &dir, text, &files) {
            panic!("{e}");
        }
    }
    gpu.finish();
}

#[test]
fn random_scenes_render_finite_and_agree_with_the_f64_evaluation() {
    let gpu = RefCell::new(Gpu::new());
    let compared = std::cell::Cell::new(0usize);
    let dir = crate::common::output_dir("properties");
    // The test command runs the same 32 scenes every time, so that CI never turns red by
    // chance; PROPTEST_RNG_SEED and PROPTEST_CASES explore others (what they find goes into
    // FOUND).
    let defaults = Config::default();
    let cases = if std::env::var_os("PROPTEST_CASES").is_some() { defaults.cases } else { 32 };
    let rng_seed = match defaults.rng_seed {
        RngSeed::Random => RngSeed::Fixed(0x5eed_0005),
        seed => seed,
    };
    let mut runner =
        TestRunner::new(Config { cases, rng_seed, failure_persistence: None, ..defaults });
    let result = runner.run(&scene(), |(text, files)| {
        let n = check(&mut gpu.borrow_mut(), &dir, &text, &files)?;
        compared.set(compared.get() + n);
        Ok(())
    });
    if let Err(e) = result {
        panic!("{e}");
    }
    // The property says something only if pixels were compared: hundreds of each case's
    // 6912, on average.
    eprintln!("properties: {} pixels compared over {cases} scenes", compared.get());
    assert!(compared.get() > cases as usize * 200, "only {} pixels compared", compared.get());
    gpu.into_inner().finish();
}
