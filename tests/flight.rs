//! Frames in flight: with 2 and 3 frames in flight, a loop that moves the camera and a light
//! every frame and collects each image into its own buffer gets, in order, the images the
//! synchronous loop gets; tickets expire when their slot is reused; a wrong-sized buffer is
//! an error; everything stays validation-clean.

use std::path::Path;
use std::sync::atomic::Ordering;

use glam::DVec3;
use vkshade::{ColorFormat, RenderSettings, Renderer, RendererDesc, Scene, ShadingModel};

const SCENE: &str = r#"[output]
width = 40
height = 30
[camera]
eye = [0.0, 1.0, 4.0]
[[light]]
type = "ambient"
color = [0.1, 0.1, 0.1]
[[light]]
type = "point"
position = [2.0, 3.0, 2.0]
diffuse = [0.8, 0.7, 0.6]
specular = [1.0, 1.0, 1.0]
[[light]]
type = "directional"
direction = [-0.3, -1.0, -0.2]
diffuse = [0.3, 0.3, 0.4]
shadows = true
[[object]]
shape = "sphere"
segments = 24
rings = 12
[[object]]
shape = "plane"
size = 6.0
translate = [0.0, -1.0, 0.0]
"#;

fn renderer(frames_in_flight: u32) -> Renderer {
    Renderer::new(&RendererDesc { validation: true, frames_in_flight, ..RendererDesc::default() })
        .unwrap()
}

/// Frame k of the loop: the camera circles, the point light moves, and (with shadows) the
/// shadowed light turns every fourth frame.
fn frame(base: &Scene, k: usize, shadows: bool) -> (Scene, RenderSettings) {
    let mut scene = base.clone();
    let t = k as f64 * 0.3;
    scene.lights[1].position = DVec3::new(2.0 * t.cos(), 3.0, 2.0 * t.sin());
    scene.lights[2].shadows = shadows;
    if k % 4 == 3 {
        scene.lights[2].direction = DVec3::new(-0.3 + 0.05 * k as f64, -1.0, -0.2).normalize();
    }
    scene.objects[0].material.diffuse = DVec3::new(0.7, 0.2 + 0.03 * k as f64, 0.2);
    let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
    settings.camera.eye = DVec3::new(4.0 * (0.2 * t).sin(), 1.0, 4.0 * (0.2 * t).cos());
    settings.shading.model = ShadingModel::ALL[k % 3];
    (scene, settings)
}

fn synchronous(base: &Scene, frames: usize, shadows: bool) -> Vec<Vec<u8>> {
    let mut renderer = renderer(1);
    let mut uploaded = renderer.upload(base, &ShadingModel::ALL).unwrap();
    let mut images = Vec::new();
    for k in 0..frames {
        let (scene, settings) = frame(base, k, shadows);
        renderer.update(&mut uploaded, &scene).unwrap();
        let ticket = renderer.submit(&mut uploaded, &settings).unwrap();
        let mut pixels = vec![0u8; 40 * 30 * 16];
        renderer.wait_into(ticket, &mut pixels).unwrap();
        images.push(pixels);
    }
    images
}

#[test]
fn frames_in_flight_give_the_synchronous_images_in_order() {
    let base = Scene::from_toml(SCENE, Path::new("flight.toml")).unwrap();
    const FRAMES: usize = 12;
    for shadows in [false, true] {
        let expected = synchronous(&base, FRAMES, shadows);
        // Each frame differs from the one before: the comparison sees the order.
        assert!(expected.windows(2).all(|w| w[0] != w[1]));
        for in_flight in [2u32, 3] {
            let mut renderer = renderer(in_flight);
            assert_eq!(renderer.frames_in_flight(), in_flight as usize);
            let counter = renderer.validation_counter();
            let mut uploaded = renderer.upload(&base, &ShadingModel::ALL).unwrap();
            let mut buffers = vec![vec![0u8; 40 * 30 * 16]; FRAMES];
            let mut tickets = std::collections::VecDeque::new();
            let mut collected = 0;
            for k in 0..FRAMES {
                let (scene, settings) = frame(&base, k, shadows);
                renderer.update(&mut uploaded, &scene).unwrap();
                tickets.push_back(renderer.submit(&mut uploaded, &settings).unwrap());
                if tickets.len() == in_flight as usize {
                    let ticket = tickets.pop_front().unwrap();
                    renderer.wait_into(ticket, &mut buffers[collected]).unwrap();
                    collected += 1;
                }
            }
            while let Some(ticket) = tickets.pop_front() {
                renderer.wait_into(ticket, &mut buffers[collected]).unwrap();
                collected += 1;
            }
            for (k, (got, want)) in buffers.iter().zip(&expected).enumerate() {
                assert!(got == want, "{in_flight} in flight, shadows {shadows}: frame {k} differs");
            }
            drop(uploaded);
            drop(renderer);
            assert_eq!(counter.load(Ordering::SeqCst), 0, "validation messages");
        }
    }
}

#[test]
fn tickets_expire_and_buffers_must_fit() {
    let base = Scene::from_toml(SCENE, Path::new("flight.toml")).unwrap();
    let mut renderer = renderer(2);
    let counter = renderer.validation_counter();
    let mut uploaded = renderer.upload(&base, &ShadingModel::ALL).unwrap();
    let settings = RenderSettings::new(&base, ColorFormat::Unorm8);
    let first = renderer.submit(&mut uploaded, &settings).unwrap();
    let second = renderer.submit(&mut uploaded, &settings).unwrap();
    // A third submission reuses the first's slot: the first ticket expires.
    let third = renderer.submit(&mut uploaded, &settings).unwrap();
    assert!(renderer.wait(first).is_err());
    assert!(renderer.is_done(first).is_err());
    let mut small = vec![0u8; 10];
    let error = renderer.wait_into(second, &mut small).unwrap_err();
    assert!(error.to_string().contains("holds 10 bytes; this frame has 4800"), "{error}");
    let mut pixels = vec![0u8; 40 * 30 * 4];
    renderer.wait_into(second, &mut pixels).unwrap();
    let (image, _) = renderer.wait(third).unwrap();
    let vkshade::Pixels::Unorm8(bytes) = image.pixels else { unreachable!() };
    assert_eq!(bytes, pixels, "the same frame twice");
    // Collected tickets are spent; a later one is done once waited for.
    assert!(renderer.wait(second).is_err());
    let fourth = renderer.submit(&mut uploaded, &settings).unwrap();
    renderer.wait_all().unwrap();
    assert!(renderer.is_done(fourth).unwrap());
    let _ = renderer.wait(fourth).unwrap();
    // Dropping an upload or the renderer with frames in flight waits for them.
    let _pending = renderer.submit(&mut uploaded, &settings).unwrap();
    drop(uploaded);
    drop(renderer);
    assert_eq!(counter.load(Ordering::SeqCst), 0, "validation messages");
    // More than the maximum is refused.
    let too_many = Renderer::new(&RendererDesc { frames_in_flight: 99, ..RendererDesc::default() });
    assert!(too_many.is_err());
}

/// A handle belongs to the renderer that gave it: another renderer refuses a `GpuScene` it did
/// not upload (render, submit, prepare, update) and a `Ticket` it did not give (wait,
/// wait_into, is_done) with `ErrorKind::Misuse`, before touching either; the owner then
/// renders and collects them as if nothing had happened, and the validation layer says
/// nothing. Two renderers of one process, each on its own device.
#[test]
fn another_renderers_scene_and_ticket_are_refused() {
    let base = Scene::from_toml(SCENE, Path::new("flight.toml")).unwrap();
    let mut owner = renderer(2);
    let mut other = renderer(2);
    let counters = [owner.validation_counter(), other.validation_counter()];
    let mut uploaded = owner.upload(&base, &ShadingModel::ALL).unwrap();
    let mut theirs = other.upload(&base, &ShadingModel::ALL).unwrap();
    let settings = RenderSettings::new(&base, ColorFormat::Unorm8);
    let misuse = |result: vkshade::Result<()>, what: &str| {
        let error = result.unwrap_err();
        assert_eq!(error.kind(), vkshade::ErrorKind::Misuse, "{what}: {error}");
        assert!(error.to_string().contains("another renderer"), "{what}: {error}");
    };
    misuse(other.render(&mut uploaded, &settings).map(drop), "render");
    misuse(other.submit(&mut uploaded, &settings).map(drop), "submit");
    misuse(other.prepare(&uploaded, &settings).map(drop), "prepare");
    misuse(other.update(&mut uploaded, &base).map(drop), "update");
    let ticket = owner.submit(&mut uploaded, &settings).unwrap();
    let their_ticket = other.submit(&mut theirs, &settings).unwrap();
    misuse(other.wait(ticket).map(drop), "wait");
    misuse(other.wait_into(ticket, &mut vec![0u8; 40 * 30 * 4]).map(drop), "wait_into");
    misuse(other.is_done(ticket).map(drop), "is_done");
    misuse(owner.wait(their_ticket).map(drop), "wait, the other way");
    // Both still collect their own frames, the same image from the same scene.
    let (mine, _) = owner.wait(ticket).unwrap();
    let (yours, _) = other.wait(their_ticket).unwrap();
    assert!(mine == yours, "the same scene on two renderers");
    assert!(mine == owner.render(&mut uploaded, &settings).unwrap());
    drop((uploaded, theirs, owner, other));
    for counter in counters {
        assert_eq!(counter.load(Ordering::SeqCst), 0, "validation messages");
    }
}

/// After a lost device (simulated: lavapipe cannot lose its own), every call that would use
/// the device says `ErrorKind::DeviceLost` at once, with the recovery in its words: the
/// ticket in flight, a new frame, an update, an upload, waiting for all. The recovery
/// docs/library.md writes down then works: the scenes and the renderer dropped (no hang, no
/// validation message), a new renderer, the scene uploaded again, the image of before.
#[test]
fn after_a_lost_device_every_call_says_so_and_a_new_renderer_recovers() {
    let scene = Scene::from_toml(SCENE, Path::new("lost.toml")).unwrap();
    let settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
    let mut gpu = crate::common::Gpu::new();
    let mut uploaded = gpu.renderer.upload(&scene, &[ShadingModel::Phong]).unwrap();
    let before = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    let ticket = gpu.renderer.submit(&mut uploaded, &settings).unwrap();
    gpu.renderer.simulate_device_loss();
    let lost = |what: &str, error: vkshade::Error| {
        assert_eq!(error.kind(), vkshade::ErrorKind::DeviceLost, "{what}: {error}");
        assert!(error.to_string().contains("make a new renderer"), "{what}: {error}");
    };
    lost("wait", gpu.renderer.wait(ticket).unwrap_err());
    lost("is_done", gpu.renderer.is_done(ticket).unwrap_err());
    lost("submit", gpu.renderer.submit(&mut uploaded, &settings).unwrap_err());
    lost("render", gpu.renderer.render(&mut uploaded, &settings).unwrap_err());
    lost("update", gpu.renderer.update(&mut uploaded, &scene).unwrap_err());
    lost("upload", gpu.renderer.upload(&scene, &[ShadingModel::Phong]).unwrap_err());
    lost("wait_all", gpu.renderer.wait_all().unwrap_err());
    drop(uploaded);
    gpu.finish();
    let mut fresh = crate::common::Gpu::new();
    let mut again = fresh.renderer.upload(&scene, &[ShadingModel::Phong]).unwrap();
    assert!(fresh.renderer.render(&mut again, &settings).unwrap() == before, "the image of before");
    drop(again);
    fresh.finish();
}
