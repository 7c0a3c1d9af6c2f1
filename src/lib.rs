//! vkshade: classic local illumination (the Phong reflection model with Phong or Blinn
//! specular; flat, Gouraud and Phong shading) rendered headless with explicit Vulkan.
//!
//! The library is what the command line (the `vkshade-cli` crate, which also holds the
//! benchmark's reports and the gallery) uses; an engine can hold a [`Renderer`] for a device,
//! upload a scene once and render it as often as it likes:
//!
//! ```
//! use vkshade::{ColorFormat, RenderSettings, Renderer, RendererDesc, Scene, ShadingModel};
//!
//! # fn main() -> vkshade::Result<()> {
//! let scene = Scene::load("assets/sphere_phong.toml")?;
//! let mut renderer = Renderer::new(&RendererDesc::default())?;
//! let mut uploaded = renderer.upload(&scene, &ShadingModel::ALL)?;
//! let mut settings = RenderSettings::new(&scene, ColorFormat::Float32);
//! for model in ShadingModel::ALL {
//!     settings.shading.model = model;
//!     let image = renderer.render(&mut uploaded, &settings)?;
//!     println!("{model:?}: centre pixel {:?}", image.pixel(image.width / 2, image.height / 2));
//! }
//! # Ok(())
//! # }
//! ```
//!
//! # Layers
//!
//! The crate is a house of five layers, each a folder; a module imports only from the layers
//! below it, never sideways into `cpu` from `gpu` or upwards (`tests/layers.rs` checks every
//! `use` and path in `src/`; `ARCHITECTURE.md` draws it):
//!
//! - [`tools`] (the benchmark's measuring, `--max-error`, fuzzing) → [`gpu`] (renderer,
//!   render plan, uploads, pipelines, shading-variant table, feature key)
//!   and [`cpu`] (the f64 lighting equation, the reference renderer, metrics, image files)
//! - [`gpu`] → [`vulkan`] (ash wrappers: plain descriptions in, handles out) and [`model`]
//! - [`cpu`] → [`model`] (scenes, meshes, camera, render settings, images)
//! - every layer → [`error`]; [`vulkan`] → [`error`] only.
//!
//! The scene file, the command line and the colour of a pixel are specified in
//! `docs/scene-format.md`; what is done where the equation is undefined, in `docs/numerics.md`.

#![warn(missing_docs)]

pub mod cpu;
pub mod error;
pub mod files;
pub mod gpu;
pub mod model;
pub mod threads;
#[doc(hidden)]
pub mod tools;
pub mod vulkan;

/// The Vulkan bindings of `Renderer::from_external` and `TargetImage`, re-exported so that an
/// engine's ash and vkshade's are the same.
pub use ash;
/// The vector and matrix types of the public API (`DVec3`, `DMat4`...), re-exported so that a
/// user's glam and vkshade's are the same.
pub use glam;

/// The render session of `vkshade render`: one renderer, the budget checked first, an upload
/// shared by consecutive images of one geometry, `max_error`'s pick.
pub use tools::session;

pub use error::{Error, ErrorKind, Result, Setting};
pub use gpu::features::SceneFeatures;
pub use gpu::flight::Ticket;
pub use gpu::options::{
    terms_pay, DepthTest, FlatEvaluation, Readback, RenderOptions, TermSource,
    TERMS_PIXELS_PER_TRIANGLE,
};
pub use gpu::prepared::PreparedMeshes;
pub use gpu::renderer::{
    ExternalVulkan, FrameStats, Renderer, RendererDesc, TargetImage, TargetWrite,
};
pub use gpu::update::UpdateReport;
pub use gpu::uploaded::GpuScene;
pub use model::scene::rules::MIP_LEVELS;
pub use model::texture::{MaterialMaps, Texture, TextureFilter, TextureMap, Wrap};
pub use model::{
    Alpha, Camera, ColorFormat, CullMode, Geometry, Interpolation, Light, LightKind, Material,
    NormalMode, Object, Pixels, RenderSettings, RenderedImage, Scene, Shading, ShadingModel, Shape,
    SharedMesh, SpecularModel, Transform,
};
