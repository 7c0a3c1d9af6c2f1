//! A validated scene, as docs/scene-format.md defines it.
//!
//! `Scene::load` and `Scene::from_toml` are the only ways in from a file; every value here has
//! passed the checks in `parse/` (`parse/checks.rs`) (finite numbers, ranges, required keys, no unknown keys),
//! so the renderer and the CPU reference can trust it.

mod check;
mod frames;
pub(crate) mod material;
pub(crate) mod mesh_key;
mod parse;
pub(crate) mod rules;
mod transform;

pub use material::Material;
pub use mesh_key::{MeshKey, SharedMesh};

use glam::DVec3;

use std::path::{Path, PathBuf};
pub use transform::Transform;

use crate::error::Result;

/// The width and height of each shadow-map layer, in texels, unless the scene's
/// `output.shadow_map_size` says otherwise.
pub const SHADOW_MAP_SIZE: u32 = 2048;

/// The most triangles one procedural shape may have: beyond this the CPU-side mesh alone
/// would take gigabytes. Checked when the scene is read.
pub const MAX_SHAPE_TRIANGLES: u64 = 1 << 25;

/// How many triangles `shape_topology` makes, without making them.
pub fn shape_triangle_count(shape: &Shape) -> u64 {
    match *shape {
        Shape::Sphere { segments, rings, .. } => 2 * segments as u64 * (rings as u64 - 1),
        Shape::Plane { subdivisions, .. } => 2 * subdivisions as u64 * subdivisions as u64,
        Shape::Cube { .. } => 12,
        Shape::Torus { segments, rings, .. } => 2 * segments as u64 * rings as u64,
        Shape::Cylinder { segments, caps, .. } => segments as u64 * if caps { 4 } else { 2 },
    }
}

/// A scene: output, camera, shading, lights and objects, as `docs/scene-format.md` defines
/// them. Read from TOML (`Scene::load`, `from_toml`, `from_toml_str`) or built in code
/// (`Scene::new`); either way `check` applies the same rules.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Image size, background, samples, shadow-map size, transparency.
    pub output: Output,
    /// The view.
    pub camera: Camera,
    /// The shading variant and its options.
    pub shading: Shading,
    /// Every light, in file order.
    pub lights: Vec<Light>,
    /// Every object, in file order.
    pub objects: Vec<Object>,
    /// Keyframed parameters (`[[keyframe]]`); empty: a still scene. `at_frame` applies them.
    pub animation: crate::model::animation::Animation,
    /// The file it came from, for messages; empty for scenes built in code.
    pub source: PathBuf,
}

/// The `[output]` section.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Output {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// The colour where nothing covers a pixel.
    pub background: DVec3,
    /// MSAA samples per pixel: 1, 2, 4 or 8.
    pub samples: u32,
    /// Width and height of each shadow-map layer, in texels (used only by shadowed lights).
    pub shadow_map_size: u32,
    /// Alpha 0 where no object covers a pixel (1 where one does); false: alpha 1 everywhere.
    pub transparent_background: bool,
    /// With a transparent background, what a pixel's colour is where alpha is fractional
    /// (MSAA edges): `output.alpha`.
    pub alpha: Alpha,
}

/// What the colour of a partly covered pixel is, with a transparent background (alpha a, the
/// covered share of its samples; c the mean colour of its covered samples, b the background).
/// Without a transparent background alpha is 1 everywhere and the three are the same image.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Alpha {
    /// a c + (1 - a) b: the edges blended into the background colour, as an opaque render's
    /// are (premultiplied alpha where the background is black). The default.
    #[default]
    Blended,
    /// a c, with uncovered pixels (0, 0, 0, 0): premultiplied alpha whatever the background
    /// (OpenEXR's convention; composite with `out = colour + (1 - a) under`).
    Premultiplied,
    /// c, with uncovered pixels (0, 0, 0, 0): straight alpha (PNG's convention; composite
    /// with `out = a colour + (1 - a) under`). Divided out on the host after the readback, so
    /// not for an engine's image; in 8 bits, within 0.5 / a of a step (2 steps at a = 1/4).
    Straight,
}

/// The `[camera]` section: a perspective camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Where the camera is.
    pub eye: DVec3,
    /// The point it looks at.
    pub target: DVec3,
    /// Which way is up (not parallel to the view).
    pub up: DVec3,
    /// Vertical field of view in degrees.
    pub fov_y: f64,
    /// The near plane's distance (greater than 0).
    pub near: f64,
    /// The far plane's distance (beyond `near`).
    pub far: f64,
}

/// The shading variant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ShadingModel {
    /// One colour per triangle, evaluated at its centroid with its face normal.
    Flat,
    /// The equation at the vertices, colours interpolated.
    Gouraud,
    /// Positions and normals interpolated, the equation per pixel.
    Phong,
}

impl ShadingModel {
    /// Every variant, in table order (`gpu::variant::VARIANTS`).
    pub const ALL: [ShadingModel; 3] =
        [ShadingModel::Flat, ShadingModel::Gouraud, ShadingModel::Phong];

    /// Whether the variant reads vertex normals: Gouraud and Phong interpolate them (a
    /// memory estimate or an upload for flat alone makes none). The GPU's variant table
    /// agrees (`gpu::variant`; a unit test there compares the two).
    pub fn needs_normals(self) -> bool {
        self != ShadingModel::Flat
    }

    /// Whether any of `variants` reads vertex normals.
    pub fn any_needs_normals(variants: &[ShadingModel]) -> bool {
        variants.iter().any(|model| model.needs_normals())
    }
}

/// A name that is not one of an enum's, with the names it could have been.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownName {
    /// The name given.
    pub found: String,
    /// The names it could have been.
    pub expected: &'static [&'static str],
}

impl std::fmt::Display for UnknownName {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "`{}` is not one of {}", self.found, self.expected.join(", "))
    }
}

impl std::error::Error for UnknownName {}

/// Enums named in scene files and on the command line: each name once, in `NAMES`, in the
/// order of `ALL`.
macro_rules! named_enum {
    ($type:ty, [$($variant:expr => $name:literal),+ $(,)?]) => {
        impl $type {
            /// The names, as the scene file and the command line spell them.
            pub const NAMES: &'static [&'static str] = &[$($name),+];

            /// The name, as the scene file and the command line spell it.
            pub fn name(self) -> &'static str {
                match self {
                    $(v if v == $variant => $name,)+
                    _ => "",
                }
            }
        }

        impl std::str::FromStr for $type {
            type Err = UnknownName;

            fn from_str(text: &str) -> std::result::Result<Self, UnknownName> {
                match text {
                    $($name => Ok($variant),)+
                    _ => Err(UnknownName { found: text.to_string(), expected: Self::NAMES }),
                }
            }
        }
    };
}

named_enum!(ShadingModel, [ShadingModel::Flat => "flat", ShadingModel::Gouraud => "gouraud", ShadingModel::Phong => "phong"]);
named_enum!(SpecularModel, [SpecularModel::Phong => "phong", SpecularModel::Blinn => "blinn"]);
named_enum!(Interpolation, [Interpolation::Perspective => "perspective", Interpolation::Screen => "screen"]);

/// The specular term.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SpecularModel {
    /// `(v . r)^alpha`
    Phong,
    /// `(n . h)^beta`
    Blinn,
}

/// How vertex outputs are interpolated across a triangle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Interpolation {
    /// Perspective-correct.
    Perspective,
    /// Linear in screen space (the classic artefact).
    Screen,
}

/// Which faces are culled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CullMode {
    /// Back faces (counter-clockwise is front).
    Back,
    /// None: both faces drawn.
    None,
}

/// The `[shading]` section.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shading {
    /// Flat, Gouraud or Phong.
    pub model: ShadingModel,
    /// Phong or Blinn specular.
    pub specular: SpecularModel,
    /// Perspective-correct or screen-space interpolation.
    pub interpolation: Interpolation,
    /// Which faces are culled.
    pub cull: CullMode,
    /// Back faces lit with the normal flipped.
    pub two_sided: bool,
    /// How texture maps are filtered (`texture_filter`).
    pub texture_filter: crate::model::texture::TextureFilter,
    /// The most mip levels trilinear and anisotropic filtering read, level 0 first
    /// (`mip_levels`, 1 to 15; None: the whole chain): the level of detail is clamped to one
    /// less, as a sampler's `maxLod` clamps it. Nearest and bilinear read level 0 in any case.
    pub mip_levels: Option<u32>,
}

impl Shading {
    /// Whether `mip_levels` is within `rules::MIP_LEVELS` (the error names the key).
    pub fn check(&self) -> Result<()> {
        let (min, max) = rules::MIP_LEVELS;
        match self.mip_levels {
            Some(m) if !(min..=max).contains(&m) => Err(crate::error::Error::invalid(
                crate::error::Setting::MipLevels,
                format!("expected {}, found {m}", rules::count_expected(min, max)),
            )),
            _ => Ok(()),
        }
    }
}

/// The kind of a light.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightKind {
    /// Light from everywhere, never attenuated (`color`).
    Ambient,
    /// From a point, in every direction.
    Point,
    /// From one direction, infinitely far.
    Directional,
    /// From a point, in a cone.
    Spot,
}

/// One light. Fields a kind does not use are zero; colours left out are black.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Which kind of light.
    pub kind: LightKind,
    /// Where it is (point and spot lights).
    pub position: DVec3,
    /// Unit vector, the way the light travels (directional and spot).
    pub direction: DVec3,
    /// Half-angle of a spot's cone, degrees.
    pub cutoff: f64,
    /// The spot's falloff exponent towards the cone's edge.
    pub exponent: f64,
    /// This light's I_a; for an ambient light also its `color`.
    pub ambient: DVec3,
    /// I_d, its diffuse colour.
    pub diffuse: DVec3,
    /// I_s, its specular colour.
    pub specular: DVec3,
    /// a, b, c of 1 / (a + b d + c d^2).
    pub attenuation: DVec3,
    /// The light casts shadows (point, directional and spot lights): its direct term is scaled by
    /// the visibility of the light from the shaded point.
    pub shadows: bool,
}

impl Light {
    /// An ambient light of `color`.
    pub fn ambient(color: DVec3) -> Self {
        Light { kind: LightKind::Ambient, ambient: color, ..Self::black(LightKind::Ambient) }
    }

    /// A point light at `position` with diffuse and specular colours, unattenuated.
    pub fn point(position: DVec3, diffuse: DVec3, specular: DVec3) -> Self {
        Light { position, diffuse, specular, ..Self::black(LightKind::Point) }
    }

    /// A directional light travelling along `direction` (normalized here).
    pub fn directional(direction: DVec3, diffuse: DVec3, specular: DVec3) -> Self {
        Light {
            direction: direction.normalize_or_zero(),
            diffuse,
            specular,
            ..Self::black(LightKind::Directional)
        }
    }

    /// A white spot light at `position` pointing along `direction`, with a half-angle of
    /// `cutoff` degrees and falloff `exponent`.
    pub fn spot(position: DVec3, direction: DVec3, cutoff: f64, exponent: f64) -> Self {
        Light {
            position,
            direction: direction.normalize_or_zero(),
            cutoff,
            exponent,
            diffuse: DVec3::ONE,
            specular: DVec3::ONE,
            ..Self::black(LightKind::Spot)
        }
    }

    fn black(kind: LightKind) -> Self {
        Light {
            kind,
            position: DVec3::ZERO,
            direction: DVec3::ZERO,
            cutoff: 0.0,
            exponent: 0.0,
            ambient: DVec3::ZERO,
            diffuse: DVec3::ZERO,
            specular: DVec3::ZERO,
            attenuation: DVec3::X,
            shadows: false,
        }
    }
}

/// What an object is made of.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// A Wavefront OBJ, the path already resolved against the scene's folder.
    Mesh(PathBuf),
    /// A procedural shape, tessellated (and ray cast exactly by the reference).
    Shape(Shape),
    /// A mesh built in code, used as it is: its vertex normals (checked, and needed by
    /// Gouraud and Phong), its triangles (counter-clockwise seen from outside; `front_face`
    /// and a mirroring transform reverse them) and its groups. The normal mode, crease angle
    /// and weighting do not apply (`normals = Analytic` is refused). Objects holding clones of
    /// one `SharedMesh` share its upload.
    Built(SharedMesh),
}

/// The procedural shapes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// Centred at the origin, poles on the y axis.
    Sphere {
        /// Its radius.
        radius: f64,
        /// Divisions around the y axis.
        segments: u32,
        /// Divisions from pole to pole.
        rings: u32,
    },
    /// In the xz plane facing +y, `size` along x and z, `subdivisions` quads per side.
    Plane {
        /// Its extent along x and z.
        size: [f64; 2],
        /// Quads per side.
        subdivisions: u32,
    },
    /// Axis-aligned, edge length `size`, centred.
    Cube {
        /// Its edge length.
        size: f64,
    },
    /// Around the y axis.
    Torus {
        /// From the y axis to the tube's centre.
        major_radius: f64,
        /// The tube's radius.
        minor_radius: f64,
        /// Divisions around the y axis.
        segments: u32,
        /// Divisions around the tube.
        rings: u32,
    },
    /// Around the y axis, centred, with or without caps.
    Cylinder {
        /// Its radius.
        radius: f64,
        /// Its height along y.
        height: f64,
        /// Divisions around the y axis.
        segments: u32,
        /// Whether its ends are closed.
        caps: bool,
    },
}

impl Shape {
    /// The shape's name, as the scene file spells it.
    pub fn name(&self) -> &'static str {
        match self {
            Shape::Sphere { .. } => "sphere",
            Shape::Plane { .. } => "plane",
            Shape::Cube { .. } => "cube",
            Shape::Torus { .. } => "torus",
            Shape::Cylinder { .. } => "cylinder",
        }
    }
}

/// How vertex normals are made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalMode {
    /// The file's normals where it has them for every corner, else smooth; for a procedural
    /// shape, its analytic normals.
    Auto,
    /// Each triangle's plane normal.
    Flat,
    /// Face normals averaged at shared vertices (split at the crease angle).
    Smooth,
    /// The shape's exact normals (procedural shapes only).
    Analytic,
}

/// How `smooth` normals weight the face normals summed at a vertex.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum NormalWeighting {
    /// By the face's interior angle at the vertex: the default, since the normal then does not
    /// depend on how a face is cut into triangles (a quad split into two triangles counts as
    /// the quad).
    #[default]
    Angle,
    /// By the face's area (the unnormalised cross product's length): large faces dominate.
    Area,
    /// The plain sum of the face normals, as the lecture writes it.
    Uniform,
}

/// Which winding faces outward.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum FrontFace {
    /// Counter-clockwise seen from outside (OBJ's convention; the default).
    #[default]
    Ccw,
    /// Clockwise seen from outside: the lecture's plane normal (p2 - p0) x (p1 - p0) points
    /// outward. The triangles are reversed as they are read.
    Cw,
}

impl NormalWeighting {
    /// The names, as a scene file spells them.
    pub const NAMES: &'static [&'static str] = &["angle", "area", "uniform"];
}

impl FrontFace {
    /// The names, as a scene file spells them.
    pub const NAMES: &'static [&'static str] = &["ccw", "cw"];
}

/// One object of a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    /// A mesh file or a procedural shape.
    pub geometry: Geometry,
    /// How its vertex normals are made.
    pub normals: NormalMode,
    /// Degrees; with smooth normals, edges sharper than this keep separate normals.
    pub crease_angle: f64,
    /// How smooth normals weight the faces around a vertex.
    pub normal_weighting: NormalWeighting,
    /// Which winding of its triangles faces outward.
    pub front_face: FrontFace,
    /// Where it is.
    pub transform: Transform,
    /// What it is made of.
    pub material: Material,
    /// Whether an OBJ's own materials (`usemtl` groups) apply: true for a scene file's object
    /// without a `material` key; false: `material` applies to every triangle.
    pub use_file_materials: bool,
    /// Texture maps on `material` (a scene file's `material.diffuse_map`...), for every
    /// triangle without maps of its own group's; None: none.
    pub maps: Option<std::sync::Arc<crate::model::texture::MaterialMaps>>,
    /// Drawn (true) or hidden: a hidden object is not drawn, casts no shadow and counts for
    /// nothing, as if it were not in the scene (an engine hides and shows objects through
    /// `Renderer::update` without uploading again). Scene files have every object visible.
    pub visible: bool,
}

impl Object {
    /// What its mesh is built from: the geometry, how normals are made, the winding and
    /// whether the transform mirrors it (which reverses the winding), the file's materials.
    pub fn mesh_key(&self) -> MeshKey {
        MeshKey {
            geometry: self.geometry.clone(),
            normals: self.normals,
            crease_angle: self.crease_angle.to_bits(),
            normal_weighting: self.normal_weighting,
            front_face: self.front_face,
            mirrors: self.transform.mirrors(),
            use_file_materials: self.use_file_materials,
            textured: self.maps.is_some(),
            tangents: self.maps.as_ref().is_some_and(|m| m.normal.is_some()),
        }
    }

    /// A visible procedural shape at the origin with `material`, auto normals.
    pub fn shape(shape: Shape, material: Material) -> Self {
        Object {
            geometry: Geometry::Shape(shape),
            normals: NormalMode::Auto,
            crease_angle: 180.0,
            normal_weighting: NormalWeighting::Angle,
            front_face: FrontFace::Ccw,
            transform: Transform::default(),
            material,
            use_file_materials: false,
            maps: None,
            visible: true,
        }
    }

    /// A visible mesh built in code (`Geometry::Built`) at the origin with `material`.
    pub fn built(mesh: SharedMesh, material: Material) -> Self {
        Object {
            geometry: Geometry::Built(mesh),
            ..Object::shape(Shape::Cube { size: 1.0 }, material)
        }
    }

    /// An OBJ mesh (the path as given, not resolved against any folder).
    pub fn mesh(path: impl Into<PathBuf>, material: Material) -> Self {
        Object {
            geometry: Geometry::Mesh(path.into()),
            ..Object::shape(Shape::Cube { size: 1.0 }, material)
        }
    }
}

impl Default for Output {
    fn default() -> Self {
        Output {
            width: 640,
            height: 480,
            background: DVec3::ZERO,
            samples: 1,
            shadow_map_size: SHADOW_MAP_SIZE,
            transparent_background: false,
            alpha: Alpha::Blended,
        }
    }
}

impl Default for Camera {
    fn default() -> Self {
        Camera {
            eye: DVec3::new(0.0, 1.0, 4.0),
            target: DVec3::ZERO,
            up: DVec3::Y,
            fov_y: 45.0,
            near: 0.1,
            far: 100.0,
        }
    }
}

impl Default for Shading {
    fn default() -> Self {
        Shading {
            model: ShadingModel::Phong,
            specular: SpecularModel::Phong,
            interpolation: Interpolation::Perspective,
            cull: CullMode::Back,
            two_sided: false,
            texture_filter: crate::model::texture::TextureFilter::Bilinear,
            mip_levels: None,
        }
    }
}

impl Scene {
    /// Reads and validates a scene file. Every error names the file and the key or line.
    pub fn load(path: impl AsRef<Path>) -> Result<Scene> {
        let path = path.as_ref();
        let bytes = crate::files::read_regular(path, crate::files::MAX_SCENE_BYTES, "scene")?;
        Self::from_bytes(&bytes, path)
    }

    /// A scene file's bytes; `path` names it in messages and anchors relative mesh paths.
    pub fn from_bytes(bytes: &[u8], path: &Path) -> Result<Scene> {
        let text = std::str::from_utf8(bytes).map_err(|e| {
            let line = bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count() + 1;
            crate::error::Error::input(format!("{}:{line}", path.display()), "not UTF-8 text")
        })?;
        Self::from_toml(text, path)
    }

    /// Parses scene text; `path` names it in messages and anchors relative mesh paths.
    pub fn from_toml(text: &str, path: &Path) -> Result<Scene> {
        parse::parse(text, path, path.parent().unwrap_or(Path::new("")))
    }

    /// Parses scene text held in memory: messages name it `scene` (`scene:7: ...`) and
    /// relative mesh paths resolve against `base_dir`.
    pub fn from_toml_str(text: &str, base_dir: &Path) -> Result<Scene> {
        let mut scene = parse::parse(text, Path::new("scene"), base_dir)?;
        scene.source = PathBuf::new();
        Ok(scene)
    }

    /// A scene built in code: default output, camera and shading.
    pub fn new(lights: Vec<Light>, objects: Vec<Object>) -> Scene {
        Scene {
            output: Output::default(),
            camera: Camera::default(),
            shading: Shading::default(),
            lights,
            objects,
            animation: Default::default(),
            source: PathBuf::new(),
        }
    }

    /// The global ambient plus every light's own ambient: the I_a sum of the equation.
    /// The scene as the renderer sees it: hidden objects removed (and the keyframes, whose
    /// indices name the objects as written: apply them first, with `at_frame`).
    pub fn visible_objects(&self) -> Scene {
        let mut scene = self.clone();
        scene.objects.retain(|o| o.visible);
        scene.animation = Default::default();
        scene
    }

    /// The sum of every light's ambient colour: the ambient term's light.
    pub fn ambient_sum(&self) -> DVec3 {
        self.lights.iter().map(|light| light.ambient).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DVec3, b: DVec3) {
        assert!((a - b).length() < 1e-12, "{a} != {b}");
    }

    #[test]
    fn rotations_apply_x_then_y_then_z() {
        let rotate = |r: DVec3, v: DVec3| {
            Transform { rotate: r, ..Transform::default() }.matrix().transform_vector3(v)
        };
        close(rotate(DVec3::new(90.0, 0.0, 0.0), DVec3::Y), DVec3::Z);
        close(rotate(DVec3::new(0.0, 90.0, 0.0), DVec3::Z), DVec3::X);
        close(rotate(DVec3::new(0.0, 0.0, 90.0), DVec3::X), DVec3::Y);
        // X first: Y -> Z, then Y: Z -> X. (Y first would give Z.)
        close(rotate(DVec3::new(90.0, 90.0, 0.0), DVec3::Y), DVec3::X);
    }

    #[test]
    fn scale_then_rotate_then_translate() {
        let t = Transform {
            translate: DVec3::X,
            rotate: DVec3::new(0.0, 0.0, 90.0),
            scale: DVec3::splat(2.0),
        };
        close(t.matrix().transform_point3(DVec3::X), DVec3::new(1.0, 2.0, 0.0));
    }

    #[test]
    fn normals_use_the_inverse_transpose() {
        // Stretching x by 2 tilts a 45-degree surface towards the x axis: its normal tilts away.
        let t = Transform { scale: DVec3::new(2.0, 1.0, 1.0), ..Transform::default() };
        let n = (t.normal_matrix() * DVec3::new(1.0, 1.0, 0.0)).normalize();
        close(n, DVec3::new(0.5, 1.0, 0.0).normalize());
        // The transformed normal stays perpendicular to a transformed tangent.
        let tangent = t.matrix().transform_vector3(DVec3::new(1.0, -1.0, 0.0));
        assert!(n.dot(tangent).abs() < 1e-12);
        assert!(Transform { scale: DVec3::new(-1.0, 1.0, 1.0), ..Transform::default() }.mirrors());
        assert!(!Transform { scale: DVec3::new(-1.0, -1.0, 1.0), ..Transform::default() }.mirrors());
    }
}
