//! What accuracy the variants reach: Phong shading converges to the exact truth as the
//! tessellation grows, beats Gouraud at equal tessellation on a tight highlight, and flat is
//! worst. The truth is `vkshade::cpu::reference` (ray cast against the exact sphere).

use crate::common::render::scene;
use crate::common::Gpu;
use vkshade::cpu::metrics::compare;
use vkshade::cpu::reference::{self, ReferenceOptions};
use vkshade::{ColorFormat, RenderSettings, ShadingModel};

/// A sphere with a tight highlight (shininess 200) from a light near the eye.
const TIGHT_HIGHLIGHT: &str = r#"
[output]
width = 128
height = 128
[camera]
eye = [0.0, 0.0, 3.2]
fov_y = 45
[[light]]
type = "ambient"
color = [0.2, 0.2, 0.2]
[[light]]
type = "point"
position = [1.5, 1.5, 4.0]
diffuse = [0.8, 0.8, 0.8]
specular = [1.0, 1.0, 1.0]
[[object]]
shape = "sphere"
material = { ambient = [0.3, 0.1, 0.1], diffuse = [0.6, 0.2, 0.2], specular = [0.8, 0.8, 0.8], shininess = 200 }
"#;

#[test]
fn phong_converges_beats_gouraud_and_flat_is_worst() {
    let base = scene(TIGHT_HIGHLIGHT);
    let settings = RenderSettings::new(&base, ColorFormat::Float32);
    // The pixel-centre truth, so that without MSAA the error can fall all the way.
    let truth = reference::render(&base, &settings, &ReferenceOptions::default()).unwrap();
    let mut gpu = Gpu::new();
    let mut previous_phong = f64::INFINITY;
    for segments in [8, 16, 32, 64, 128, 256] {
        let scene = vkshade::tools::bench::tessellate(&base, segments);
        let mut uploaded = gpu.renderer.upload(&scene, &vkshade::ShadingModel::ALL).unwrap();
        let mut errors = Vec::new();
        let mut highlight = Vec::new();
        for model in [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong] {
            let mut s = settings;
            s.shading.model = model;
            let image = gpu.renderer.render(&mut uploaded, &s).unwrap();
            let m = compare(&image, &truth, Some(base.output.background)).unwrap();
            errors.push(m.rmse);
            highlight.push(m.highlight.error);
        }
        let [flat, gouraud, phong] = [errors[0], errors[1], errors[2]];
        eprintln!("{segments:4} segments: flat {flat:.5} gouraud {gouraud:.5} phong {phong:.5}; highlight {highlight:?}");
        assert!(
            phong < previous_phong,
            "{segments}: Phong error {phong} did not fall below {previous_phong}"
        );
        assert!(phong < gouraud, "{segments}: Phong {phong} not below Gouraud {gouraud}");
        assert!(gouraud < flat, "{segments}: Gouraud {gouraud} not below flat {flat}");
        // The highlight is a few pixels across (its peak luminance is about 1): Phong keeps
        // the peak within 5% at every tessellation (interpolated normals of coarse triangles
        // are not exact); coarse Gouraud loses at least ten times as much.
        assert!(
            highlight[2].abs() < 0.05,
            "{segments}: Phong's highlight is off by {}",
            highlight[2]
        );
        if segments <= 16 {
            assert!(
                highlight[1] < -10.0 * highlight[2].abs(),
                "{segments}: Gouraud kept the highlight ({})",
                highlight[1]
            );
        }
        previous_phong = phong;
        drop(uploaded);
    }
    assert!(
        previous_phong < 0.01,
        "Phong at 256 segments is still {previous_phong} from the truth"
    );
    gpu.finish();
}
