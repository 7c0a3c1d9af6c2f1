//! vkshade: classic local illumination (the Phong reflection model with Phong or Blinn
//! specular; flat, Gouraud and Phong shading) rendered headless with explicit Vulkan.
//!
//! The library is what the command line uses; an engine can hold a [`Renderer`] for a device,
//! upload a scene once and render it as often as it likes:
//!
//! ```no_run
//! use vkshade::{ColorFormat, RenderSettings, Renderer, RendererDesc, Scene};
//!
//! # fn main() -> vkshade::Result<()> {
//! let scene = Scene::load("assets/sphere_phong.toml")?;
//! let mut renderer = Renderer::new(&RendererDesc::default())?;
//! let mut uploaded = renderer.upload(&scene)?;
//! let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
//! for model in [vkshade::ShadingModel::Flat, vkshade::ShadingModel::Gouraud, vkshade::ShadingModel::Phong] {
//!     settings.shading.model = model;
//!     let image = renderer.render(&mut uploaded, &settings)?;
//!     println!("{model:?}: centre pixel {:?}", image.pixel(image.width / 2, image.height / 2));
//! }
//! # Ok(())
//! # }
//! ```
//!
//! The scene file, the command line and the colour of a pixel are specified in
//! `docs/scene-format.md`; what is done where the equation is undefined, in `docs/numerics.md`.

pub mod bench;
pub mod camera;
pub mod error;
pub mod features;
pub mod fuzzing;
pub mod gallery;
pub mod gpu_scene;
pub mod gpu_types;
pub mod lighting;
pub mod mesh;
pub mod metrics;
pub mod output;
pub mod reference;
pub mod renderer;
pub mod scene;
pub mod shadow;
pub mod vulkan;

pub use error::{Error, Result};
pub use gpu_scene::GpuScene;
pub use renderer::{
    ColorFormat, FlatEvaluation, FrameStats, Pixels, RenderSettings, RenderedImage, Renderer,
    RendererDesc,
};
pub use scene::{
    Camera, CullMode, Geometry, Interpolation, Light, LightKind, Material, NormalMode, Object,
    Scene, Shading, ShadingModel, Shape, SpecularModel, Transform,
};
