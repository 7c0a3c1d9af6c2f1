//! What one render asks for: the size, samples, camera and shading of a render (the scene's
//! own, overridable one by one), the colour format of its target, and where flat shading
//! evaluates. Plain data, shared by the GPU renderer and the CPU reference.

use glam::DVec3;

use super::scene::{Camera, Scene, Shading};

/// The colour target's format follows the output: 8-bit UNORM for PNG, 32-bit float for EXR.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ColorFormat {
    /// 8-bit UNORM RGBA (PNG).
    Unorm8,
    /// 32-bit float RGBA (EXR).
    Float32,
}

impl ColorFormat {
    /// Bytes of one RGBA pixel.
    pub fn bytes_per_pixel(self) -> u64 {
        match self {
            ColorFormat::Unorm8 => 4,
            ColorFormat::Float32 => 16,
        }
    }
}

/// What one render call draws: the scene's own settings, overridable one by one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// MSAA samples per pixel.
    pub samples: u32,
    /// The colour where nothing covers a pixel.
    pub background: DVec3,
    /// The view.
    pub camera: Camera,
    /// The variant, specular model, interpolation, culling and two-sidedness.
    pub shading: Shading,
    /// The colour target's format.
    pub format: ColorFormat,
    /// Use the general pipeline that handles every effect from uniforms, instead of one
    /// specialized to the scene's feature key (for comparison).
    pub uber: bool,
    /// Where flat shading evaluates its one colour per triangle (the same value either way).
    pub flat_evaluation: FlatEvaluation,
    /// Alpha 0 where no object covers the pixel (with MSAA, the covered share of its
    /// samples), 1 where one does; false: alpha 1 everywhere. From `output.transparent_background`.
    pub transparent_background: bool,
    /// Also read back each pixel's depth (`RenderedImage::depth`): the view-space distance
    /// along the camera's axis to the nearest surface, `camera.far` where none covers it.
    pub depth: bool,
    /// Record the GPU's timestamps and shader invocations for `FrameStats::gpu_ms`,
    /// `fragments` and `vertices` (None without). Off by default: the queries cost a frame time (on lavapipe
    /// about a tenth of a 1024 x 1024 frame that only clears, draws and reads back).
    pub statistics: bool,
    /// How the host gets the pixels: copied from the target into a readback buffer, or read
    /// in place from a linear, host-visible target (the same bytes either way).
    pub readback: Readback,
    /// Whether the main pass tests depth (the same image either way).
    pub depth_test: DepthTest,
    /// With back faces culled, leave out the runs of 64 consecutive triangles of a dense
    /// mesh (16k triangles or more) whose every triangle faces away from the eye by a margin,
    /// instead of having the device shade and set them up only to cull them (the same image
    /// either way; `FrameStats::triangles` says how many were drawn). Default on.
    pub cluster_culling: bool,
    /// Where every point and spot light, or the eye, lies well apart from every visible
    /// object's box (and within 1e12 of it), a specialized pipeline with one
    /// sample a pixel normalises the vector to it with the plain formula alone, without the
    /// guarded path for tiny and huge vectors (the same image either way; `--explain` says
    /// which). Default on.
    pub plain_normalisation: bool,
    /// Each object drawn by a specialized pipeline with one sample a pixel loops only over the
    /// lights that can reach its box (`gpu::light_lists`): a spot whose cone misses it is left
    /// out (the same image to the bit), and lights too far to add more than 1e-7 together
    /// (the image within that). `--explain` says how many lights each object kept. Not with
    /// MSAA (a pixel centre may lie off its triangle, outside the box), nor for a scene of more
    /// than 4M pairs of an object and a light (the lists are made again at every update).
    /// Default on.
    pub light_culling: bool,
    /// Where a Phong pipeline's fragment stage reads the equation's per-draw terms (the same
    /// floats either way, so the same image to the bit).
    pub term_source: TermSource,
}

/// Whether the main pass has a depth buffer.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum DepthTest {
    /// None where no two drawn triangles can cover the same sample: one visible object, a
    /// convex shape (sphere, cube, cylinder, or the flat plane), with back faces culled and no
    /// depth read back. A ray from the eye meets a convex surface at most twice, once going
    /// in (facing the eye) and once going out (facing away, culled), so which triangle covers
    /// a sample does not depend on depth, and clearing and testing it is work the image does
    /// not need (on lavapipe a sixth of a 1024 x 1024 Gouraud frame of a 4k-triangle sphere).
    #[default]
    Auto,
    /// Always: a depth buffer cleared and tested in every frame.
    Always,
}

/// How the finished image reaches the host.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Readback {
    /// In place on a CPU device whose linear images can be rendered to (there the render
    /// target already lies in host memory, and the copy is a memcpy of the whole image: on
    /// lavapipe about a sixth of a frame that only clears, draws and reads back); by copy
    /// everywhere else (a GPU renders to linear images slowly, if at all).
    #[default]
    Auto,
    /// The target is copied into a host-visible buffer, which the host reads.
    Copy,
    /// The single-sample target (or MSAA's resolve target) is a linear image in host-visible
    /// memory, read in place; refused where the device cannot render to one.
    InPlace,
}

/// Where flat shading evaluates the equation for a triangle: in its provoking vertex (once),
/// or in each of its fragments with the triangle's centroid and face normal as flat inputs
/// (the same value, evaluated as often as the triangle has fragments).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum FlatEvaluation {
    /// Per fragment only where that is cheaper: on a CPU device (llvmpipe's vertex stage
    /// evaluates the equation several times more slowly than its fragment stage) and for a
    /// mesh of more than one triangle per two pixels; per vertex everywhere else. (Measured on
    /// lavapipe at 1024 x 1024: per vertex is faster at 262k triangles, per fragment at 1M.)
    #[default]
    Auto,
    /// Once per triangle, in its provoking vertex.
    PerVertex,
    /// In every fragment, from the triangle's flat centroid and face normal.
    PerFragment,
}

/// Where a Phong pipeline's fragment stage reads the equation's per-draw terms: the eye, the
/// ambient term k_e + k_a I_a, the exponents, and each light's k_d I_d, k_s I_s, position,
/// direction, cone and attenuation. From the frame uniform, the lights and the draw's push
/// constants, or as flat inputs that the vertex stage formed from those same values with the
/// same expressions (`shaders/include/terms.glsl`). `--explain` says which.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum TermSource {
    /// From the vertex stage where that is cheaper: on a CPU device, where `terms_pay` says so
    /// (llvmpipe makes each uniform load of a fragment shader a bounds-checked gather of eight
    /// lanes, a flat input one load a 4 x 4 block, but every drawn triangle sets up each flat
    /// input declared); from the uniforms elsewhere.
    #[default]
    Auto,
    /// From the uniforms and push constants, where they are used.
    Uniforms,
    /// From the vertex stage wherever the pipeline can take them so: Phong, specialized to
    /// the scene, without shadows, on a device with 32 interface locations, and with the
    /// lights' terms in the 26 slots left (as many as 8 point lights with attenuation and
    /// specular, or 13 directional lights without specular); from the uniforms elsewhere.
    Vertex,
}

/// `TermSource::Auto` takes the terms from the vertex stage for a scene of at least this many
/// pixels a triangle, times the slots declared over the slots read (`terms_pay`). Measured on
/// lavapipe (`vkshade bench` and `render --jobs`, alternating with the uniforms): a sphere of
/// 65k triangles, 5 slots read of 8, level or slower at 2 and 4 pixels a triangle (a third
/// slower in `render --jobs`, each PNG written beside the next frame), level at 8, faster at
/// 16 (products of 1.25, 2.5, 5 and 10 against this 3); the `shapes` scene at 132k triangles
/// (9 slots read of 16; a torus and a sphere of 256 segments over a floor, the dense objects
/// with fewer pixels a triangle than the scene) a fifth to a half slower at 4 pixels a
/// triangle (2.2) and level or faster at 8 (4.5); 8 point lights, 26 slots read of 28, faster
/// at 4 and at 16 (3.7, 15).
pub const TERMS_PIXELS_PER_TRIANGLE: u64 = 3;

/// Whether Phong's terms from the vertex stage pay on a CPU device (`TermSource::Auto`): a
/// draw of `triangles` into `pixels` pixels, with `read` of the `declared` slots read by the
/// fragment stage. The fragment stage saves the uniform loads of the slots read, in every
/// fragment; each triangle sets up every slot declared.
pub fn terms_pay(pixels: u64, triangles: u64, read: u64, declared: u64) -> bool {
    u128::from(pixels) * u128::from(read)
        >= u128::from(TERMS_PIXELS_PER_TRIANGLE) * u128::from(triangles) * u128::from(declared)
}

impl TermSource {
    /// The names, as the command line spells them.
    pub const NAMES: &'static [&'static str] = &["auto", "uniforms", "vertex"];
}

impl std::str::FromStr for TermSource {
    type Err = super::scene::UnknownName;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text {
            "auto" => Ok(TermSource::Auto),
            "uniforms" => Ok(TermSource::Uniforms),
            "vertex" => Ok(TermSource::Vertex),
            _ => Err(super::scene::UnknownName { found: text.into(), expected: Self::NAMES }),
        }
    }
}

impl RenderSettings {
    /// The scene's own settings, with the colour target `format`.
    pub fn new(scene: &Scene, format: ColorFormat) -> Self {
        RenderSettings {
            width: scene.output.width,
            height: scene.output.height,
            samples: scene.output.samples,
            background: scene.output.background,
            camera: scene.camera,
            shading: scene.shading,
            format,
            uber: false,
            flat_evaluation: FlatEvaluation::Auto,
            transparent_background: scene.output.transparent_background,
            depth: false,
            statistics: false,
            readback: Readback::Auto,
            depth_test: DepthTest::Auto,
            cluster_culling: true,
            plain_normalisation: true,
            light_culling: true,
            term_source: TermSource::Auto,
        }
    }
}

impl FlatEvaluation {
    /// The names, as the command line spells them.
    pub const NAMES: &'static [&'static str] = &["auto", "vertex", "fragment"];
}

impl std::str::FromStr for FlatEvaluation {
    type Err = super::scene::UnknownName;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text {
            "auto" => Ok(FlatEvaluation::Auto),
            "vertex" => Ok(FlatEvaluation::PerVertex),
            "fragment" => Ok(FlatEvaluation::PerFragment),
            _ => Err(super::scene::UnknownName { found: text.into(), expected: Self::NAMES }),
        }
    }
}
