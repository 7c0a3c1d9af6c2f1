//! The parser's unit tests: defaults, a full scene, and every kind of bad value.
use super::*;

fn parse_str(text: &str) -> Result<Scene> {
    parse(text, Path::new("dir/scene.toml"), Path::new("dir"))
}

const MINIMAL: &str = "[[object]]\nshape = \"sphere\"\n";

fn message(text: &str) -> String {
    match parse_str(text) {
        Ok(_) => panic!("expected an error for:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn defaults_are_the_contracts() {
    let scene = parse_str(MINIMAL).unwrap();
    assert_eq!(scene.output, Output::default());
    assert_eq!((scene.output.width, scene.output.height, scene.output.samples), (640, 480, 1));
    assert_eq!(scene.camera.eye, DVec3::new(0.0, 1.0, 4.0));
    assert_eq!(scene.camera.fov_y, 45.0);
    assert_eq!(scene.shading, Shading::default());
    let object = &scene.objects[0];
    assert_eq!(
        object.geometry,
        Geometry::Shape(Shape::Sphere { radius: 1.0, segments: 32, rings: 16 })
    );
    assert_eq!(object.material.blinn_exponent(), 200.0);
    assert_eq!(object.crease_angle, 180.0);
}

#[test]
fn full_scene_parses() {
    let text = r#"
[output]
width = 320
height = 200
background = [0.1, 0.2, 0.3]
samples = 4
[camera]
eye = [0, 0, 5]
fov_y = 30
[shading]
model = "gouraud"
specular = "blinn"
interpolation = "screen"
cull = "none"
two_sided = true
[[light]]
type = "ambient"
color = [0.1, 0.1, 0.1]
[[light]]
type = "point"
position = [2.0, 3.0, 2.0]
diffuse = [0.8, 0.8, 0.8]
attenuation = [1.0, 0.5, 0.25]
ambient = [0.05, 0.0, 0.0]
[[light]]
type = "directional"
direction = [0, -2, 0]
specular = [1, 1, 1]
[[light]]
type = "spot"
position = [0, 4, 0]
direction = [0, -1, 0]
cutoff = 30
exponent = 8
[[object]]
mesh = "meshes/roof.obj"
normals = "smooth"
crease_angle = 60
scale = 2
rotate = [0, 90, 0]
material = { diffuse = [1, 0, 0], shininess = 10 }
"#;
    let scene = parse_str(text).unwrap();
    assert_eq!(scene.output.samples, 4);
    assert_eq!(scene.shading.model, ShadingModel::Gouraud);
    assert_eq!(scene.shading.specular, SpecularModel::Blinn);
    assert_eq!(scene.shading.interpolation, Interpolation::Screen);
    assert!(scene.shading.two_sided);
    assert_eq!(scene.lights.len(), 4);
    assert_eq!(scene.lights[2].direction, DVec3::new(0.0, -1.0, 0.0));
    assert_eq!(scene.lights[1].attenuation, DVec3::new(1.0, 0.5, 0.25));
    assert!((scene.ambient_sum() - DVec3::new(0.15, 0.1, 0.1)).length() < 1e-15);
    let object = &scene.objects[0];
    assert_eq!(object.geometry, Geometry::Mesh(Path::new("dir/meshes/roof.obj").to_path_buf()));
    assert_eq!(object.transform.scale, DVec3::splat(2.0));
    assert_eq!(object.material.diffuse, DVec3::X);
    assert_eq!(object.material.blinn_exponent(), 40.0);
    assert_eq!(object.material.ambient, DVec3::splat(0.1));
}

#[test]
fn errors_name_file_line_and_key() {
    let m = message("[output]\nwidht = 3\n[[object]]\nshape = \"cube\"\n");
    assert!(m.starts_with("dir/scene.toml:2:1: "), "{m}");
    assert!(m.contains("unknown field `widht`"), "{m}");
    assert!(!m.contains('\n'), "{m}");

    let m = message("[output]\nwidth = 0\n[[object]]\nshape = \"cube\"\n");
    assert!(m.starts_with("dir/scene.toml:2: output.width:"), "{m}");

    let m =
        message("[[light]]\ntype = \"point\"\ndiffuse = [1, 1, 1]\n[[object]]\nshape = \"cube\"\n");
    assert!(m.contains("light[0] (point).position: is required"), "{m}");

    let m = message("[[light]]\ntype = \"point\"\nposition = [0, 0, 0]\ncutoff = 3\n[[object]]\nshape = \"cube\"\n");
    assert!(
        m.starts_with("dir/scene.toml:4: light[0] (point).cutoff: applies only to spot"),
        "{m}"
    );
}

#[test]
fn shadows_are_for_direct_lights_and_spots_a_map_can_cover() {
    let m = message("[[light]]\ntype = \"ambient\"\ncolor = [1, 1, 1]\nshadows = true\n[[object]]\nshape = \"cube\"\n");
    assert!(
        m.starts_with(
            "dir/scene.toml:4: light[0] (ambient).shadows: applies only to point, directional and spot"
        ),
        "{m}"
    );
    let point = "[[light]]\ntype = \"point\"\nposition = [0, 1, 0]\nshadows = true\n[[object]]\nshape = \"cube\"\n";
    assert!(Scene::from_toml(point, Path::new("dir/scene.toml")).unwrap().lights[0].shadows);
    let m = message("[[light]]\ntype = \"spot\"\nposition = [0, 1, 0]\ndirection = [0, -1, 0]\ncutoff = 85\nshadows = true\n[[object]]\nshape = \"cube\"\n");
    assert!(m.starts_with("dir/scene.toml:6: light[0] (spot).shadows: a spot's shadow map covers cutoffs up to 80"), "{m}");
    let text = "[[light]]\ntype = \"directional\"\ndirection = [0, -1, 0]\nshadows = true\n[[light]]\ntype = \"spot\"\nposition = [0, 1, 0]\ndirection = [0, -1, 0]\ncutoff = 80\nshadows = false\n[[object]]\nshape = \"cube\"\n";
    let scene = Scene::from_toml(text, Path::new("dir/scene.toml")).unwrap();
    assert!(scene.lights[0].shadows && !scene.lights[1].shadows);
    let m = message("[[light]]\ntype = \"directional\"\ndirection = [0, -1, 0]\nshadows = 1\n[[object]]\nshape = \"cube\"\n");
    assert!(m.starts_with("dir/scene.toml:4"), "{m}");
    let m = message("[output]\nshadow_map_size = 8\n[[object]]\nshape = \"cube\"\n");
    assert!(
        m.starts_with("dir/scene.toml:2: output.shadow_map_size: expected a whole number in 16.."),
        "{m}"
    );
    let sized = "[output]\nshadow_map_size = 512\n[[object]]\nshape = \"cube\"\n";
    assert_eq!(
        Scene::from_toml(sized, Path::new("dir/scene.toml")).unwrap().output.shadow_map_size,
        512
    );
}

#[test]
fn rejects_bad_values() {
    let cases = [
        ("[camera]\nfov_y = nan\n", "finite"),
        ("[camera]\nnear = inf\n", "finite"),
        (
            "[[light]]\ntype = \"point\"\nposition = [0, 0, 0]\ndiffuse = [1e39, 1, 1]\n",
            "within +-1e18",
        ),
        ("[camera]\neye = [0, 0, -2e20]\n", "within +-1e18"),
        ("[output]\nbackground = [1, 2]\n", "3 numbers"),
        ("[output]\nsamples = 3\n", "expected 1, 2, 4 or 8"),
        ("[output]\nheight = -4\n", "u32"),
        ("[camera]\nup = [0, 0, 0]\n", "camera.up"),
        ("[camera]\neye = [0, 0, 0]\n", "must differ"),
        ("[camera]\nup = [0, 0, 1]\neye = [0, 0, 5]\n", "parallel"),
        ("[camera]\nnear = 2.0\nfar = 1.0\n", "camera.far"),
        ("[shading]\nmodel = \"toon\"\n", "unknown variant `toon`"),
        ("[[light]]\ntype = \"directional\"\ndirection = [0, 0, 0]\n", "non-zero"),
        (
            "[[light]]\ntype = \"spot\"\nposition = [0, 0, 0]\ndirection = [0, 1, 0]\n",
            "cutoff: is required",
        ),
        ("[[light]]\ntype = \"sun\"\n", "unknown variant `sun`"),
        (
            "[[light]]\ntype = \"point\"\nposition = [0,0,0]\nattenuation = [0, 0, 0]\n",
            "not all zero",
        ),
        (
            "[[light]]\ntype = \"point\"\nposition = [0,0,0]\ndiffuse = [-1, 0, 0]\n",
            "none negative",
        ),
    ];
    for (text, expected) in cases {
        let m = message(&format!("{text}[[object]]\nshape = \"sphere\"\n"));
        assert!(m.contains(expected), "{text:?} gave {m:?}, wanted {expected:?}");
        assert!(m.starts_with("dir/scene.toml:"), "{m}");
        assert!(!m.contains('\n'), "{m}");
    }
}

#[test]
fn rejects_bad_objects() {
    let cases = [
        ("", "at least one"),
        ("[[object]]\nscale = 1\n", "needs `mesh"),
        ("[[object]]\nshape = \"sphere\"\nmesh = \"a.obj\"\n", "not both"),
        ("[[object]]\nshape = \"sphere\"\nmaterial = { shininess = -1 }\n", "shininess"),
        ("[[object]]\nshape = \"sphere\"\nsegments = 2\n", "object[0].segments"),
        ("[[object]]\nshape = \"cube\"\nsegments = 8\n", "does not apply to a cube"),
        ("[[object]]\nmesh = \"a.obj\"\nradius = 8\n", "does not apply to a mesh"),
        ("[[object]]\nmesh = \"a.obj\"\nnormals = \"analytic\"\n", "analytic"),
        ("[[object]]\nshape = \"sphere\"\nscale = [1, 0, 1]\n", "may be 0"),
        ("[[object]]\nshape = \"sphere\"\nscale = [1, 1]\n", "one number or 3"),
        ("[[object]]\nshape = \"torus\"\nminor_radius = 2\n", "less than major_radius"),
        (
            "[[object]]\nshape = \"sphere\"\nmaterial = { colour = [1, 1, 1] }\n",
            "unknown field `colour`",
        ),
        ("[[object]]\nshape = \"sphere\"\ncrease_angle = 200\n", "crease_angle"),
        ("[[object]]\nshape = \"sphere\"\nradius = \"big\"\n", "invalid type"),
        ("[[object]\n", "dir/scene.toml:1"),
        ("[[object]]\nshape = \"sphere\"\nsegments = 16384\nrings = 16384\n", "at most 33554432"),
    ];
    for (text, expected) in cases {
        let m = message(text);
        assert!(m.contains(expected), "{text:?} gave {m:?}, wanted {expected:?}");
        assert!(!m.contains('\n'), "{m}");
    }
}

#[test]
fn a_keyframe_sets_only_what_its_light_has() {
    let head = "[[light]]\ntype = \"point\"\nposition = [0, 2, 0]\ndiffuse = [1, 1, 1]\n\
                [[light]]\ntype = \"directional\"\ndirection = [0, -1, 0]\n\
                [[object]]\nshape = \"cube\"\n[[keyframe]]\nframe = 0\n";
    for (key, which) in [
        ("\"light[0].cutoff\" = 30", "light[0].cutoff: applies only to spot lights"),
        ("\"light[0].exponent\" = 2", "light[0].exponent: applies only to spot lights"),
        ("\"light[1].position\" = [0, 1, 0]", "light[1].position: applies only to point and spot"),
        ("\"light[1].attenuation\" = [1, 0, 0]", "light[1].attenuation: applies only to point"),
        ("\"light[0].direction\" = [0, -1, 0]", "light[0].direction: applies only to directional"),
    ] {
        let m = message(&format!("{head}{key}\n"));
        assert!(m.contains(&format!("keyframe[0].{which}")), "{key}: {m}");
        assert!(m.starts_with("dir/scene.toml:"), "{key}: {m}");
    }
    // What the lights have is keyed as before.
    let text = format!("{head}\"light[0].position\" = [1, 2, 0]\n\"light[1].direction\" = [0, -1, 1]\n\"light[0].ambient\" = [0.1, 0.1, 0.1]\n");
    assert!(Scene::from_toml(&text, Path::new("dir/scene.toml")).is_ok());
}

/// The scene at a frame holds the interpolated values and no keys (copying every key into
/// every frame's scene made the check of each key quadratic in their count).
#[test]
fn a_frames_scene_is_still() {
    let text = "[[light]]\ntype = \"point\"\nposition = [0, 2, 0]\n[[object]]\nshape = \"cube\"\n\
                [[keyframe]]\nframe = 0\n\"camera.eye\" = [0, 1, 4]\n\
                [[keyframe]]\nframe = 10\n\"camera.eye\" = [2, 1, 4]\n";
    let scene = Scene::from_toml(text, Path::new("dir/scene.toml")).unwrap();
    assert_eq!(scene.animation.tracks.len(), 1);
    let still = scene.at_frame(5.0);
    assert!(still.animation.tracks.is_empty());
    assert!((still.camera.eye.x - 1.0).abs() < 1e-12, "{:?}", still.camera.eye);
    assert_eq!(still.at_frame(9.0).camera.eye, still.camera.eye, "still at every frame");
}
