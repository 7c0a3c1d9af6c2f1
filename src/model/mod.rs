//! The model layer: what is to be rendered and what comes out, as plain data with no device
//! behind it. Scenes (validated, from TOML or built in code), meshes (procedural shapes and OBJ
//! files, normals), the camera's matrices, the settings of one render and the image it gives.
//! Everything above builds on these types; this layer imports only `crate::error`.

pub mod animation;
pub mod camera;
pub mod image;
pub mod mesh;
pub mod scene;
pub mod settings;
pub mod texture;

pub use image::{Pixels, RenderedImage};
pub use scene::{
    Alpha, Camera, CullMode, Geometry, Interpolation, Light, LightKind, Material, NormalMode,
    Object, Output, Scene, Shading, ShadingModel, Shape, SharedMesh, SpecularModel, Transform,
};
pub use settings::{ColorFormat, RenderSettings};
pub use texture::{MaterialMaps, Texture, TextureFilter, TextureMap, Wrap};
