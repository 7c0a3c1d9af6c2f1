//! An engine's loop on vkshade, with no file I/O: one renderer with two frames in flight, a
//! scene built in code, 300 frames in which the camera circles and a light moves (written
//! into the upload with `Renderer::update`, not uploaded again), the mesh swapped at frame
//! 150 (a new upload), the shading variant changed every 100 frames, and each image read
//! back into a buffer the loop owns.
//!
//! `cargo run --release --example engine_loop [FRAMES]`

use std::collections::VecDeque;

use vkshade::glam::DVec3;
use vkshade::{
    ColorFormat, Light, Material, Object, RenderOptions, RenderSettings, Renderer, RendererDesc,
    Scene, ShadingModel, Shape,
};

fn scene(shape: Shape) -> Scene {
    let mut floor = Object::shape(
        Shape::Plane { size: [8.0, 8.0], subdivisions: 1 },
        Material { diffuse: DVec3::splat(0.6), specular: DVec3::ZERO, ..Material::default() },
    );
    floor.transform.translate = DVec3::new(0.0, -1.2, 0.0);
    let mut scene = Scene::new(
        vec![
            Light::ambient(DVec3::splat(0.1)),
            Light::point(DVec3::new(2.0, 3.0, 2.0), DVec3::splat(0.8), DVec3::ONE),
            Light::directional(DVec3::new(-0.3, -1.0, -0.4), DVec3::splat(0.3), DVec3::ZERO),
        ],
        vec![Object::shape(shape, Material::default()), floor],
    );
    (scene.output.width, scene.output.height) = (512, 512);
    scene
}

fn main() -> vkshade::Result<()> {
    let frames: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(300);
    // Two frames in flight, and pipeline compiles kept out of the frames (a new feature key is
    // drawn with the uber pipeline, the same image, until its own is built).
    let options = RenderOptions { background_compiles: true, ..RenderOptions::default() };
    let desc = RendererDesc { frames_in_flight: 2, options, ..RendererDesc::default() };
    let mut renderer = Renderer::new(&desc)?;
    let sphere = scene(Shape::Sphere { radius: 1.0, segments: 64, rings: 32 });
    let torus =
        scene(Shape::Torus { major_radius: 1.0, minor_radius: 0.35, segments: 64, rings: 24 });
    let mut current = sphere.clone();
    let mut uploaded = renderer.upload(&current, &ShadingModel::ALL)?;
    let mut settings = RenderSettings::new(&current, ColorFormat::Unorm8);
    let bytes = (settings.width * settings.height * 4) as usize;
    // One buffer per frame in flight, reused: no allocation per frame.
    let mut buffers = vec![vec![0u8; bytes]; renderer.frames_in_flight()];
    let mut in_flight = VecDeque::new();
    let mut checksum = 0u64;
    let start = std::time::Instant::now();
    for frame in 0..frames {
        if frame == frames / 2 {
            // A new mesh is a new upload (the frames in flight keep the old one alive).
            renderer.wait_all()?;
            current = torus.clone();
            uploaded = renderer.upload(&current, &ShadingModel::ALL)?;
        }
        let t = frame as f64 / 30.0;
        current.lights[1].position = DVec3::new(3.0 * t.cos(), 3.0, 3.0 * t.sin());
        renderer.update(&mut uploaded, &current)?;
        settings.camera.eye = DVec3::new(5.0 * (0.3 * t).sin(), 1.5, 5.0 * (0.3 * t).cos());
        settings.shading.model = ShadingModel::ALL[(frame / 100) % 3];
        in_flight.push_back((frame, renderer.submit(&mut uploaded, &settings)?));
        if in_flight.len() == renderer.frames_in_flight() {
            if let Some((done, ticket)) = in_flight.pop_front() {
                let slots = buffers.len();
                let buffer = &mut buffers[done % slots];
                renderer.wait_into(ticket, buffer)?;
                checksum = checksum.wrapping_add(buffer.iter().map(|&b| b as u64).sum::<u64>());
            }
        }
    }
    while let Some((done, ticket)) = in_flight.pop_front() {
        let slots = buffers.len();
        let buffer = &mut buffers[done % slots];
        renderer.wait_into(ticket, buffer)?;
        checksum = checksum.wrapping_add(buffer.iter().map(|&b| b as u64).sum::<u64>());
    }
    let elapsed = start.elapsed().as_secs_f64();
    println!(
        "{frames} frames at {}x{} in {elapsed:.2} s ({:.1} frames/s, {} in flight); checksum {checksum}",
        settings.width,
        settings.height,
        frames as f64 / elapsed,
        renderer.frames_in_flight()
    );
    Ok(())
}
