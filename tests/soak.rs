//! Long runs lose nothing: many frames in one process, with the targets re-created (size,
//! format, samples change) and the scene re-uploaded along the way, keep the resident memory
//! flat and leave no Vulkan object alive at the end (the validation layer reports leaks when
//! the device is destroyed; `Gpu::finish` fails on any message).
//!
//! `VKSHADE_SOAK_FRAMES` sets the count (CI runs the default; `soak_thousands` is ignored
//! and runs 5000 with `cargo test -- --ignored`).

use crate::common::render::{scene, ALL_LIGHTS};
use crate::common::Gpu;
use vkshade::{ColorFormat, RenderSettings, ShadingModel};

fn resident_bytes() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").unwrap_or_default();
    statm.split_whitespace().nth(1).and_then(|p| p.parse::<u64>().ok()).unwrap_or(0) * 4096
}

fn soak(frames: usize) {
    let scene = scene(ALL_LIGHTS);
    let mut gpu = Gpu::new();
    let counts = gpu.renderer.sample_counts(ColorFormat::Unorm8);
    let mut uploaded = gpu.renderer.upload(&scene, &vkshade::ShadingModel::ALL).unwrap();
    let frame = |gpu: &mut Gpu, i: usize, uploaded: &mut vkshade::GpuScene| {
        let mut settings = RenderSettings::new(
            &scene,
            if i % 5 == 0 { ColorFormat::Float32 } else { ColorFormat::Unorm8 },
        );
        settings.shading.model =
            [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong][i % 3];
        settings.width = 48 + 16 * (i % 4) as u32;
        settings.height = 40;
        settings.samples = counts[i % counts.len()];
        let image = gpu.renderer.render(uploaded, &settings).unwrap();
        assert_eq!(image.width, settings.width);
    };
    // Warm up: every pipeline this loop uses, and the allocator's first blocks.
    for i in 0..60 {
        frame(&mut gpu, i, &mut uploaded);
    }
    let before = resident_bytes();
    for i in 0..frames {
        frame(&mut gpu, i, &mut uploaded);
        if i % 97 == 96 {
            uploaded = gpu.renderer.upload(&scene, &vkshade::ShadingModel::ALL).unwrap();
        }
    }
    let after = resident_bytes();
    let growth = after.saturating_sub(before);
    eprintln!("soak: {frames} frames, resident {} -> {} MiB", before >> 20, after >> 20);
    assert!(growth < 24 << 20, "resident memory grew by {} MiB over {frames} frames", growth >> 20);
    drop(uploaded);
    gpu.finish();
}

#[test]
fn many_frames_keep_memory_flat_and_leave_nothing_alive() {
    let frames =
        std::env::var("VKSHADE_SOAK_FRAMES").ok().and_then(|v| v.parse().ok()).unwrap_or(400);
    in_a_process_of_its_own("soak::many_frames_keep_memory_flat_and_leave_nothing_alive", || {
        soak(frames)
    });
}

/// Runs `body` in a fresh process of this test binary running only the test `name`: the
/// resident memory is the process's, and the other tests, which run beside this one on other
/// threads, would count theirs (a full run once read 388 -> 432 MiB where the soak alone
/// stays at 148).
fn in_a_process_of_its_own(name: &str, body: impl FnOnce()) {
    const CHILD: &str = "VKSHADE_SOAK_CHILD";
    if std::env::var_os(CHILD).is_some() {
        return body();
    }
    let run = std::process::Command::new(std::env::current_exe().unwrap())
        .args([name, "--exact", "--nocapture", "--test-threads=1"])
        .env(CHILD, "1")
        .output()
        .unwrap();
    let (out, err) = (String::from_utf8_lossy(&run.stdout), String::from_utf8_lossy(&run.stderr));
    eprint!("{err}");
    assert!(run.status.success(), "{name} in its own process failed:\n{out}\n{err}");
    // The child ran the test, not nothing (a name that matched no test passes too).
    assert!(out.contains("1 passed"), "{name} did not run in its own process:\n{out}");
}

#[test]
#[ignore = "thousands of frames: cargo test -- --ignored"]
fn soak_thousands() {
    soak(5000);
}
