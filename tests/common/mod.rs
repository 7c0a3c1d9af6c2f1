//! Shared by the integration tests: a renderer under the validation layer (`Gpu`), the
//! independent f64 reference with the image comparison (`reference.rs`), the render tests'
//! scenes and check (`render.rs`), and the binary run as a user runs it (`cli.rs`).

pub mod batch;
pub mod cli;
pub mod reference;
pub mod render;

use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Arc;
use vkshade::{Renderer, RendererDesc};

/// A renderer with the Khronos validation layer on. Call `finish` at the end of a test: it
/// drops the renderer (the layer reports leaked objects then) and fails on any message.
pub struct Gpu {
    pub renderer: Renderer,
    counter: Arc<AtomicU32>,
}

impl Gpu {
    pub fn new() -> Gpu {
        let renderer = Renderer::new(&RendererDesc {
            device: None,
            validation: true,
            pipeline_cache: None,
            ..RendererDesc::default()
        })
        .unwrap_or_else(|e| {
            panic!(
                "no Vulkan device for the tests: {e}\n\
                 install the Debian packages mesa-vulkan-drivers (lavapipe), libvulkan1 and \
                 vulkan-validationlayers"
            )
        });
        let counter = renderer.validation_counter();
        Gpu { renderer, counter }
    }

    pub fn finish(self) {
        let counter = self.counter.clone();
        drop(self);
        let messages = counter.load(Ordering::SeqCst);
        assert_eq!(messages, 0, "the validation layer reported {messages} message(s); see stderr");
    }
}

/// The repository's top folder: the tests belong to `cli/` (vkshade-cli, beside the binary),
/// and the scenes, sources and scripts they read are one level up.
pub fn root() -> &'static std::path::Path {
    let cli = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    cli.parent().unwrap_or(cli)
}

/// Changes some of a renderer's options (`RenderOptions`), keeping the rest.
pub fn set_options(renderer: &mut Renderer, change: impl FnOnce(&mut vkshade::RenderOptions)) {
    let mut options = *renderer.options();
    change(&mut options);
    renderer.set_options(options);
}

pub fn output_dir(name: &str) -> std::path::PathBuf {
    let dir = crate::common::root().join("tests/output").join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
