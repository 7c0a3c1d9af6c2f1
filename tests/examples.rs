//! The examples build with the tests (cargo builds `examples/` for `cargo test`) and run here:
//! `headless` writes its PNG, `engine_loop` runs its loop to the end, `window` presents under
//! Xvfb what a headless render gives.

use std::path::PathBuf;
use std::process::Command;

/// target/<profile>/examples/NAME, beside this test binary's deps folder.
fn example(name: &str) -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let profile = exe.parent().and_then(|deps| deps.parent()).unwrap();
    profile.join("examples").join(name)
}

#[test]
fn the_headless_example_writes_its_image() {
    let out = std::env::temp_dir().join(format!("vkshade-headless-{}.png", std::process::id()));
    let run = Command::new(example("headless"))
        .arg(crate::common::root().to_path_buf().join("assets/sphere_gouraud.toml"))
        .arg(&out)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let image = image::open(&out).unwrap();
    let scene = vkshade::Scene::load(
        crate::common::root().to_path_buf().join("assets/sphere_gouraud.toml"),
    )
    .unwrap();
    assert_eq!((image.width(), image.height()), (scene.output.width, scene.output.height));
    let _ = std::fs::remove_file(&out);
}

#[test]
fn the_engine_loop_example_runs_its_frames() {
    let run = Command::new(example("engine_loop")).arg("40").output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(text.starts_with("40 frames at 512x512"), "{text}");
    assert!(text.contains("2 in flight"), "{text}");
}

#[test]
fn the_textured_example_turns_its_globe_and_writes_its_image() {
    let out = std::env::temp_dir().join(format!("vkshade-textured-{}.png", std::process::id()));
    let run = Command::new(example("textured")).arg("4").arg(&out).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(text.starts_with("4 textured frames at 384x288"), "{text}");
    // The globe's blue oceans and the floor's two checker colours are in the image.
    let image = image::open(&out).unwrap().to_rgb8();
    let count = |f: &dyn Fn(&image::Rgb<u8>) -> bool| image.pixels().filter(|p| f(p)).count();
    assert!(count(&|p| u16::from(p[2]) > 2 * u16::from(p[0]) && p[2] > 80) > 1000, "no ocean");
    assert!(count(&|p| p[0] > 110 && p[1] > 110 && p[2] > 100) > 1000, "no light squares");
    let _ = std::fs::remove_file(&out);
}

/// Xvfb's screen as its `-fbdir` file holds it (XWD: a big-endian header, a colour map, then
/// the pixels, 32 bits each in the byte order the header gives): the RGB of the `width` x
/// `height` pixels at the top left.
fn screen_rgb(file: &std::path::Path, width: u32, height: u32) -> Option<Vec<u8>> {
    let bytes = std::fs::read(file).ok()?;
    let field = |i: usize| -> Option<u32> {
        Some(u32::from_be_bytes(bytes.get(4 * i..4 * i + 4)?.try_into().ok()?))
    };
    let (header, lsb_first, bits, per_line) = (field(0)?, field(7)? == 0, field(11)?, field(12)?);
    let (screen_width, screen_height, colours) = (field(4)?, field(5)?, field(19)?);
    assert!(
        bits == 32 && width <= screen_width && height <= screen_height,
        "an XWD of {bits} bits"
    );
    let masks = (field(14)?, field(15)?, field(16)?);
    let start = (header + colours * 12) as usize;
    let mut rgb = Vec::with_capacity((width * height * 3) as usize);
    for y in 0..height {
        for x in 0..width {
            let at = start + (y * per_line + x * 4) as usize;
            let word: [u8; 4] = bytes.get(at..at + 4)?.try_into().ok()?;
            let pixel = if lsb_first { u32::from_le_bytes(word) } else { u32::from_be_bytes(word) };
            let channel = |mask: u32| ((pixel & mask) >> mask.trailing_zeros()) as u8;
            rgb.extend([channel(masks.0), channel(masks.1), channel(masks.2)]);
        }
    }
    Some(rgb)
}

/// `window` under Xvfb on lavapipe: a window and a swapchain on its own device, frames in
/// flight rendered into the acquired images, a resize halfway (the swapchain made again);
/// what the X server shows of the last frame equals, pixel for pixel, the headless render of
/// the same scene at the resized size; the validation layer (on in the example's own
/// instance) says nothing. Skipped, saying why, where Xvfb is not installed (scripts/test.sh
/// installs it).
#[test]
fn the_window_example_presents_the_headless_image() {
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    let found = Command::new("sh").args(["-c", "command -v Xvfb"]).output();
    if !found.is_ok_and(|o| o.status.success()) {
        eprintln!("SKIPPED the_window_example_presents_the_headless_image: no Xvfb (apt-get install xvfb)");
        return;
    }
    let dir = std::env::temp_dir().join(format!("vkshade-window-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // -displayfd: Xvfb picks a free display and writes its number once it is ready.
    let mut server = Command::new("Xvfb")
        .args(["-displayfd", "1", "-nolisten", "tcp", "-screen", "0", "320x240x24", "-fbdir"])
        .arg(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut display = String::new();
    BufReader::new(server.stdout.take().unwrap()).read_line(&mut display).unwrap();
    let display = format!(":{}", display.trim());
    let scene_file = crate::common::root().join("assets/sphere_phong.toml");
    let (width, height) = (160u32, 120u32);
    let mut window = Command::new(example("window"))
        .arg(&scene_file)
        .args(["--frames", "24", "--size", "200", "150", "--resize", "160", "120"])
        .args(["--hold", "--validate"])
        .env("DISPLAY", &display)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut said = String::new();
    BufReader::new(window.stdout.take().unwrap()).read_line(&mut said).unwrap();

    let mut scene = vkshade::Scene::load(&scene_file).unwrap();
    (scene.output.width, scene.output.height) = (width, height);
    let mut gpu = crate::common::Gpu::new();
    let settings = vkshade::RenderSettings::new(&scene, vkshade::ColorFormat::Unorm8);
    let mut uploaded = gpu.renderer.upload(&scene, &[settings.shading.model]).unwrap();
    let headless = gpu.renderer.render(&mut uploaded, &settings).unwrap();
    drop(uploaded);
    gpu.finish();
    let vkshade::Pixels::Unorm8(rgba) = &headless.pixels else { panic!("8-bit pixels") };
    let expected: Vec<u8> = rgba.chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    // The presentation engine may put the image on the screen a little after the frame's
    // queue is idle: the screen is read until it shows the frame, for a few seconds.
    let screen = dir.join("Xvfb_screen0");
    let mut shown = Vec::new();
    for _ in 0..50 {
        shown = screen_rgb(&screen, width, height).unwrap_or_default();
        if shown == expected {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
    }
    // Closing its stdin lets the example go.
    drop(window.stdin.take());
    let finished = window.wait_with_output().unwrap();
    let _ = server.kill();
    let _ = server.wait();
    let _ = std::fs::remove_dir_all(&dir);
    let stderr = String::from_utf8_lossy(&finished.stderr);
    assert!(finished.status.success(), "the window example failed: {stderr}");
    assert_eq!(said.trim(), "presented 160x120 after 24 frames", "{stderr}");
    let differing =
        shown.chunks_exact(3).zip(expected.chunks_exact(3)).filter(|(a, b)| a != b).count();
    assert!(
        shown == expected,
        "{differing} of {} pixels on the screen differ from the headless render",
        width * height
    );
    // The comparison can fail: the frame is not the background alone.
    let lit = expected.chunks_exact(3).filter(|p| p[0] > 120).count();
    assert!(lit > 500, "{lit} pixels of the red sphere lit");
}
