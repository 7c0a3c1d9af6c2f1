//! Shared by the integration tests: a renderer under the validation layer, and the
//! independent f64 reference (`reference.rs`) with the image comparison.

pub mod reference;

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

pub fn output_dir(name: &str) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/output").join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
