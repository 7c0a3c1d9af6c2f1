//! The render session the command line uses, as a library user calls it: images of one
//! geometry share an upload (updated, not uploaded again), and every image equals a fresh
//! renderer's render of its scene to the bit; a scene over the memory budget is refused at
//! the budget step, before anything is built, and drops the shared upload.

use crate::common::{root, Gpu};
use vkshade::session::{Note, Request, Session, SessionDesc, Step};
use vkshade::{ColorFormat, RenderSettings, RendererDesc, Scene};

/// The image a renderer of its own gives `scene` with `settings`.
fn fresh(scene: &Scene, settings: &RenderSettings) -> vkshade::RenderedImage {
    let mut gpu = Gpu::new();
    let mut uploaded = gpu.renderer.upload(scene, &[settings.shading.model]).unwrap();
    let image = gpu.renderer.render(&mut uploaded, settings).unwrap();
    drop(uploaded);
    gpu.finish();
    image
}

#[test]
fn a_session_shares_an_upload_within_a_geometry_and_each_image_is_a_fresh_renderers() {
    let renderer = RendererDesc { validation: true, ..RendererDesc::default() };
    let mut session = Session::new(SessionDesc { renderer, ..SessionDesc::default() });
    let path = root().join("assets/shapes.toml");
    let base = Scene::load(&path).unwrap();
    let mut moved = base.clone();
    moved.lights[1].position.x = -3.0;
    moved.objects[0].transform.translate.y += 0.3;
    let sphere_path = root().join("assets/sphere_phong.toml");
    let sphere = Scene::load(&sphere_path).unwrap();
    let mut notes = Vec::new();
    let mut say = |note: Note| {
        if let Note::Mesh(w) | Note::Upload(w) = note {
            notes.push(w.to_string())
        }
    };
    let mut images = Vec::new();
    for (scene, source, updated) in
        [(&base, &path, false), (&moved, &path, true), (&sphere, &sphere_path, false)]
    {
        let settings = RenderSettings::new(scene, ColorFormat::Float32);
        let request = Request { scene, source, settings, fixed_shading: None, fixed_samples: None };
        let frame = session.render(request, &mut say).unwrap();
        assert_eq!(frame.updated, updated, "{}", source.display());
        assert_eq!(frame.setup.is_some(), images.is_empty(), "the set-up, with the first image");
        assert!(frame.image == fresh(scene, &settings), "{} as a fresh renderer", source.display());
        images.push(frame.image);
    }
    assert!(images[0] != images[1], "the update changed the image");
    assert!(notes.is_empty(), "{notes:?}");
    assert_eq!(session.started().unwrap().validation_messages(), 0);
}

#[test]
fn a_scene_over_the_budget_is_refused_before_anything_is_built_and_drops_the_shared_upload() {
    let renderer = RendererDesc { validation: true, ..RendererDesc::default() };
    let path = root().join("assets/sphere_phong.toml");
    let scene = Scene::load(&path).unwrap();
    let settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
    let request = || Request {
        scene: &scene,
        source: &path,
        settings,
        fixed_shading: None,
        fixed_samples: None,
    };
    // A budget of 1 kB: refused at the budget step, and no renderer started.
    let mut tight = Session::new(SessionDesc {
        renderer: renderer.clone(),
        max_memory: Some(1024),
        ..SessionDesc::default()
    });
    let error = tight.render(request(), &mut |_| {}).err().unwrap();
    assert_eq!(error.step, Step::Budget, "{error}");
    assert!(error.to_string().starts_with("max_memory"), "{error}");
    assert!(tight.started().is_none(), "a renderer started for a scene over the budget");
    // Within a budget: the second image shares the first's upload; a failure between them
    // leaves the next image to upload again.
    let mut session = Session::new(SessionDesc { renderer, ..SessionDesc::default() });
    assert!(!session.render(request(), &mut |_| {}).unwrap().updated);
    assert!(session.render(request(), &mut |_| {}).unwrap().updated);
    let too_wide = Request { settings: RenderSettings { width: 1 << 20, ..settings }, ..request() };
    let error = session.render(too_wide, &mut |_| {}).err().unwrap();
    assert!(matches!(error.step, Step::Check | Step::Budget), "{error:?}");
    assert!(!session.render(request(), &mut |_| {}).unwrap().updated, "the upload was dropped");
}
