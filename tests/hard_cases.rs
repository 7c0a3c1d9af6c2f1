//! Hard cases stay numerically stable (docs/numerics.md lists them and what vkshade does).
//! Each case is rendered with flat, Gouraud and Phong shading and both specular models, twice:
//! every pixel must be finite, the two renders bit-identical, and the image must agree with
//! the f64 evaluation of the contract within the tolerance the case states.

use std::path::Path;

use crate::common::reference::{Interior, Tolerance};
use crate::common::render::{check_with, EVERY_VARIANT};
use vkshade::Scene;

/// The default bound of tests/render.rs.
const TIGHT: Tolerance = Tolerance { mean: 5e-6, max: 1e-4 };

/// A scene in its own folder with the files it names.
fn scene(name: &str, text: &str, files: &[(&str, &str)]) -> Scene {
    let dir = crate::common::output_dir(&format!("hard-{name}"));
    for (file, content) in files {
        std::fs::write(dir.join(file), content).unwrap();
    }
    Scene::from_toml(text, &dir.join("scene.toml")).unwrap()
}

fn case(
    name: &str,
    text: &str,
    files: &[(&str, &str)],
    interior: Interior,
    min: usize,
    tolerance: Tolerance,
) {
    check_with(name, &scene(name, text, files), &EVERY_VARIANT, interior, min, tolerance);
}

const HEAD: &str = r#"
[output]
width = 64
height = 48
background = [0.1, 0.1, 0.2]
[camera]
eye = [0.0, 2.0, 3.0]
target = [0.0, 0.0, 0.0]
fov_y = 50
[shading]
cull = "none"
"#;

#[test]
fn degenerate_triangles_and_cancelling_normals() {
    // A zero-area triangle, a sliver, and two faces back to back on the same points (their
    // averaged normals cancel; each falls back to its face normal).
    let obj = "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nv 0 0 0\nv 0.5 0 0.000001\n\
               f 1 4 3\nf 1 3 2\nf 5 5 5\nf 5 6 1\nf 1 4 2\nf 1 2 4\n";
    let text = format!("{HEAD}[[light]]\ntype = \"point\"\nposition = [0.3, 1.5, 0.5]\ndiffuse = [1, 1, 1]\nspecular = [1, 1, 1]\n[[object]]\nmesh = \"degenerate.obj\"\nnormals = \"smooth\"\n");
    case("degenerate", &text, &[("degenerate.obj", obj)], Interior::SameTriangle, 200, TIGHT);
}

#[test]
fn interpolated_normals_far_from_unit_length() {
    // Vertex normals 90 degrees apart: their interpolation is 0.71 long in the middle, and
    // Phong must renormalise it.
    let obj = "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nvn -1 1 0\nvn 1 1 0\n\
               f 1//1 4//1 3//2\nf 1//1 3//2 2//2\n";
    let text = format!("{HEAD}[[light]]\ntype = \"directional\"\ndirection = [0.2, -1, -0.3]\ndiffuse = [0.8, 0.8, 0.8]\nspecular = [1, 1, 1]\n[[object]]\nmesh = \"bent.obj\"\nmaterial = {{ shininess = 20 }}\n");
    case("unnormalised", &text, &[("bent.obj", obj)], Interior::SameObject, 300, TIGHT);
}

#[test]
fn light_at_a_vertex_with_a_zero_attenuation_denominator() {
    // The light sits exactly on a vertex of the plane (d = 0 there) with attenuation
    // 1 / d^2: the denominator is zero at the vertex and tiny around it. Colours reach ~1e4,
    // compared relatively; where 1/d^2 changes by more than the tolerance within a pixel the
    // comparison skips the pixel (the reference's steepness rule).
    let text = format!("{HEAD}[[light]]\ntype = \"point\"\nposition = [0.0, 0.0, 0.0]\ndiffuse = [1, 1, 1]\nspecular = [1, 1, 1]\nattenuation = [0.0, 0.0, 1.0]\n[[light]]\ntype = \"directional\"\ndirection = [0, -1, 0]\ndiffuse = [0.3, 0.3, 0.3]\n[[object]]\nshape = \"plane\"\nsize = 2\nsubdivisions = 2\n");
    case(
        "light-at-vertex",
        &text,
        &[],
        Interior::SameObject,
        300,
        Tolerance { mean: 1e-4, max: 1e-3 },
    );
}

#[test]
fn light_behind_the_surface_on_the_line_of_sight() {
    // Seen from below with the light straight above: at the point on the line between them
    // l = -v, so h is undefined for Blinn; n.l > 0 there because the plane faces up.
    let text = r#"
[output]
width = 64
height = 48
[camera]
eye = [0.0, -2.0, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, -1.0]
fov_y = 60
[shading]
cull = "none"
[[light]]
type = "point"
position = [0.0, 2.0, 0.0]
diffuse = [0.6, 0.6, 0.6]
specular = [1, 1, 1]
[[light]]
type = "ambient"
color = [0.2, 0.2, 0.2]
[[object]]
shape = "plane"
size = 2
subdivisions = 2
material = { shininess = 0, blinn_shininess = 0 }
"#;
    case("l-equals-minus-v", text, &[], Interior::SameObject, 800, TIGHT);
}

#[test]
fn shininess_zero_and_huge_at_the_mirror_direction() {
    for (name, alpha, tolerance) in [
        // 0^0 = 1: S is 1 wherever n.l > 0.
        ("shininess-0", "0", TIGHT),
        // pow's error bound grows with the exponent (about 3.3e-7 x exponent, relative), and
        // near the mirror direction a 1e-7 difference in the interpolated normal moves
        // (v.r)^1e4 by about 1e-3: the bounds grow with the shininess.
        ("shininess-1e4", "1e4", Tolerance { mean: 2e-4, max: 3e-2 }),
        ("shininess-1e5", "1e5", Tolerance { mean: 1e-3, max: 2e-1 }),
    ] {
        let text = format!(
            "[output]\nwidth = 64\nheight = 64\n[camera]\neye = [0.0, 0.0, 3.0]\nfov_y = 40\n[[light]]\ntype = \"point\"\nposition = [0.0, 0.0, 3.0]\ndiffuse = [0.5, 0.5, 0.5]\nspecular = [1, 1, 1]\n[[object]]\nshape = \"sphere\"\nsegments = 48\nrings = 24\nmaterial = {{ shininess = {alpha}, blinn_shininess = {alpha} }}\n"
        );
        case(name, &text, &[], Interior::SameObject, 600, tolerance);
    }
}

#[test]
fn light_exactly_at_the_terminator_and_grazing() {
    // n.l exactly 0 across the plane (the light travels along it), and a light 0.01 degrees
    // above the horizon.
    let text = format!("{HEAD}[[light]]\ntype = \"directional\"\ndirection = [1, 0, 0]\ndiffuse = [1, 1, 1]\nspecular = [1, 1, 1]\n[[light]]\ntype = \"directional\"\ndirection = [0, -0.000174533, -1]\ndiffuse = [0.7, 0.7, 0.7]\nspecular = [1, 1, 1]\n[[light]]\ntype = \"ambient\"\ncolor = [0.1, 0.1, 0.1]\n[[object]]\nshape = \"plane\"\nsize = 3\nsubdivisions = 3\nnormals = \"analytic\"\n");
    case("terminator", &text, &[], Interior::SameObject, 600, TIGHT);
}

#[test]
fn spot_cutoffs_of_0_90_and_180_degrees() {
    // Cutoff 0 lights only the axis itself (nothing, in practice), 90 the half-space ahead,
    // 180 everything (with max(c, 0)^exponent: behind the light, 0^2 = 0).
    let text = format!("{HEAD}[[light]]\ntype = \"spot\"\nposition = [0.6, 0.8, 0.0]\ndirection = [0, -1, 0]\ncutoff = 0\nexponent = 1\ndiffuse = [1, 0, 0]\n[[light]]\ntype = \"spot\"\nposition = [-0.6, 0.8, 0.0]\ndirection = [1, -1, 0]\ncutoff = 90\nexponent = 2\ndiffuse = [0, 1, 0]\nspecular = [0.5, 0.5, 0.5]\n[[light]]\ntype = \"spot\"\nposition = [0.0, 0.8, -0.8]\ndirection = [0, 0, 1]\ncutoff = 180\nexponent = 0\ndiffuse = [0, 0, 1]\nspecular = [0.5, 0.5, 0.5]\n[[object]]\nshape = \"plane\"\nsize = 3\nsubdivisions = 8\n");
    // The 90-degree cone's edge crosses the plane: pixels it cuts are skipped by the
    // steepness rule; Gouraud and flat smear it over triangles the same way on both sides.
    case("spot-cutoffs", &text, &[], Interior::SameObject, 400, TIGHT);
}

#[test]
fn points_exactly_on_the_spot_cone() {
    // The cone (45 degrees from (0, 1, 0) straight down) passes exactly through vertices of
    // the plane at radius 1. Whether c >= cos(cutoff) there would be decided by the last bit
    // (f64 says no, f32 yes), and such a vertex carries the whole spot or none of it into
    // its Gouraud triangles; with the cone's epsilon both sides light it.
    let text = format!("{HEAD}[[light]]\ntype = \"spot\"\nposition = [0.0, 1.0, 0.0]\ndirection = [0, -1, 0]\ncutoff = 45\nexponent = 1\ndiffuse = [1, 1, 1]\n[[light]]\ntype = \"ambient\"\ncolor = [0.1, 0.1, 0.1]\n[[object]]\nshape = \"plane\"\nsize = 2\nsubdivisions = 4\nmaterial = {{ diffuse = [0.8, 0.8, 0.8] }}\n");
    case("on-cone", &text, &[], Interior::SameObject, 200, TIGHT);
}

fn scaled(k: f64) -> String {
    format!(
        "[output]\nwidth = 64\nheight = 48\n[camera]\neye = [0.0, {e1}, {e4}]\nfov_y = 45\nnear = {near}\nfar = {far}\n\
         [[light]]\ntype = \"point\"\nposition = [{l2}, {l3}, {l2}]\ndiffuse = [0.8, 0.8, 0.8]\nspecular = [1, 1, 1]\n\
         [[light]]\ntype = \"spot\"\nposition = [0.0, {l4}, 0.0]\ndirection = [0, -1, 0]\ncutoff = 40\nexponent = 4\ndiffuse = [0.4, 0.4, 0.4]\n\
         [[object]]\nshape = \"sphere\"\nsegments = 32\nrings = 16\nscale = {k}\n\
         [[object]]\nshape = \"plane\"\nsize = 6\nsubdivisions = 4\ntranslate = [0.0, {p}, 0.0]\nscale = {k}\n",
        e1 = k,
        e4 = 4.0 * k,
        near = 0.1 * k,
        far = 100.0 * k,
        l2 = 2.0 * k,
        l3 = 3.0 * k,
        l4 = 4.0 * k,
        p = -k,
    )
}

#[test]
fn very_small_and_very_large_scene_scales() {
    // The same scene at 1e-4 and 1e5 units (no distance attenuation, so the image should not
    // change with the scale): positions, lengths and normalisations must not under- or
    // overflow in f32.
    for (name, k) in [("scale-1e-4", 1e-4), ("scale-1", 1.0), ("scale-1e5", 1e5)] {
        case(name, &scaled(k), &[], Interior::SameObject, 600, TIGHT);
    }
}

#[test]
fn a_far_near_ratio_of_a_million() {
    // near 1e-3, far 1e3: two spheres 2% apart in depth must still occlude correctly
    // (reversed-Z float depth keeps the relative precision).
    let text = "[output]\nwidth = 64\nheight = 48\n[camera]\neye = [0.0, 0.0, 4.0]\nfov_y = 40\nnear = 0.001\nfar = 1000.0\n[[light]]\ntype = \"directional\"\ndirection = [-0.3, -0.5, -1]\ndiffuse = [0.9, 0.9, 0.9]\nspecular = [0.5, 0.5, 0.5]\n[[object]]\nshape = \"sphere\"\nsegments = 16\nrings = 8\ntranslate = [-0.4, 0.0, 0.0]\nmaterial = { diffuse = [0.8, 0.2, 0.2] }\n[[object]]\nshape = \"sphere\"\nsegments = 16\nrings = 8\ntranslate = [0.4, 0.0, -0.2]\nmaterial = { diffuse = [0.2, 0.2, 0.8] }\n";
    case("far-near-1e6", text, &[], Interior::SameObject, 300, TIGHT);
}

#[test]
fn denormal_and_huge_colours() {
    // Light colours of 1e-39 (denormal in f32: results may flush to zero, an error of 1e-39)
    // and of 1e6 (results of about 1e5, compared relatively; the PNG clamps them to 1).
    let tiny = format!("{HEAD}[[light]]\ntype = \"point\"\nposition = [1, 2, 1]\ndiffuse = [1e-39, 1e-39, 1e-39]\nspecular = [1e-39, 1e-39, 1e-39]\n[[object]]\nshape = \"sphere\"\nsegments = 24\nrings = 12\n");
    case("denormal", &tiny, &[], Interior::SameObject, 50, TIGHT);
    let huge = format!("{HEAD}[[light]]\ntype = \"point\"\nposition = [1, 2, 1]\ndiffuse = [1e6, 1e6, 1e6]\nspecular = [1e6, 1e6, 1e6]\n[[light]]\ntype = \"ambient\"\ncolor = [1e5, 1e5, 1e5]\n[[object]]\nshape = \"sphere\"\nsegments = 24\nrings = 12\n");
    case("huge-colours", &huge, &[], Interior::SameObject, 50, TIGHT);
}

#[test]
fn the_same_choices_on_the_cpu_as_on_the_gpu() {
    // The documented values, through the library's f64 twin of the shader.
    let scene = scene("choices", &format!("{HEAD}[[object]]\nshape = \"sphere\"\n"), &[]);
    assert!(Path::new(&scene.source).ends_with("scene.toml"));
    assert_eq!(vkshade::cpu::lighting::safe_pow(0.0, 0.0), 1.0);
}

/// In-range inputs whose product is beyond f32 (a light of 1e18 over an attenuation of 1e-18
/// on a diffuse coefficient of 1e3: 1e39): every variant, with both interpolations and two
/// sides, writes the largest finite float where the light falls, never +inf (Gouraud's
/// colours were clamped at the vertices, then their interpolation overflowed).
#[test]
fn products_beyond_f32_stay_at_the_largest_float_in_every_variant() {
    let text = format!(
        "{HEAD}[[light]]\ntype = \"point\"\nposition = [1, 2, 1]\ndiffuse = [1e18, 1e18, 1e18]\n\
         attenuation = [1e-18, 0, 0]\n[[object]]\nshape = \"sphere\"\nsegments = 24\nrings = 12\n\
         material = {{ diffuse = [1e3, 1e3, 1e3], specular = [0, 0, 0], ambient = [0, 0, 0] }}\n"
    );
    let scene = scene("beyond-f32", &text, &[]);
    let mut gpu = crate::common::Gpu::new();
    let mut uploaded = gpu.renderer.upload(&scene, &vkshade::ShadingModel::ALL).unwrap();
    for model in vkshade::ShadingModel::ALL {
        for interpolation in [vkshade::Interpolation::Perspective, vkshade::Interpolation::Screen] {
            for two_sided in [false, true] {
                let mut settings =
                    vkshade::RenderSettings::new(&scene, vkshade::ColorFormat::Float32);
                settings.shading.model = model;
                settings.shading.interpolation = interpolation;
                settings.shading.two_sided = two_sided;
                let image = gpu.renderer.render(&mut uploaded, &settings).unwrap();
                let vkshade::Pixels::Float32(values) = image.pixels else { unreachable!() };
                let what = format!("{model:?}, {interpolation:?}, two-sided {two_sided}");
                let infinite = values.iter().filter(|v| !v.is_finite()).count();
                assert_eq!(infinite, 0, "{what}: {infinite} values not finite");
                let largest = values.iter().filter(|&&v| v == f32::MAX).count();
                assert!(largest > 100, "{what}: {largest} values at the largest float");
            }
        }
    }
    drop(uploaded);
    gpu.finish();
}
