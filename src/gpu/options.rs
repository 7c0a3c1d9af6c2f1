//! How the GPU renders, apart from what it renders (`model::RenderSettings`): the pipeline
//! (specialized or uber), where flat shading evaluates and where Phong reads its terms, how
//! the image reaches the host, what a frame may leave out (depth test, clusters that face
//! away, lights that cannot reach an object, the guarded normalisation), and whether it
//! records statistics. Every choice gives the same image (to the bit, or within the stated
//! bound for light culling); they exist for speed and for comparison. A renderer holds one
//! `RenderOptions` (`RendererDesc::options`, `Renderer::set_options`).

use crate::model::scene::UnknownName;

/// How the GPU renders; `RenderOptions::default()` is what vkshade chooses by itself.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct RenderOptions {
    /// Use the general pipeline that handles every effect from uniforms, instead of one
    /// specialized to the scene's feature key (for comparison).
    pub uber: bool,
    /// Where flat shading evaluates its one colour per triangle (the same value either way).
    pub flat_evaluation: FlatEvaluation,
    /// Record the GPU's timestamps and shader invocations for `FrameStats::gpu_ms`,
    /// `fragments` and `vertices` (None without). Off by default: the queries cost frame
    /// time.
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
    /// With one sample a pixel, leave out the triangles of a dense mesh whose triangles are a
    /// fraction of a pixel (16k triangles or more, read in place) that no pixel centre lies
    /// near, tested on the host before each frame (`gpu::small_triangles`): the device would
    /// shade, assemble and set them up only to find no pixel in them (the same image either
    /// way; `FrameStats::triangles` says how many were drawn). Default on.
    pub small_triangle_culling: bool,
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
    /// And in Phong shading (and Gouraud, above one triangle to two pixels), each run of 64
    /// triangles of a dense mesh loops only over its object's lights that some normal of it
    /// faces (n . l > 0 somewhere; the same image to the bit), from a scene's second frame on,
    /// whose pipelines are built then (or in the background with `background_compiles`).
    /// Default on.
    pub light_culling: bool,
    /// Where a Phong pipeline's fragment stage reads the equation's per-draw terms (the same
    /// floats either way, so the same image to the bit).
    pub term_source: TermSource,
    /// Hide pipeline compiles from the frames (for an engine's loop): a frame whose
    /// specialized pipelines are not built yet is drawn with the uber pipeline (the same image
    /// to the bit, `tests/same_image.rs`) while they compile on worker threads, and the first
    /// frame after they are ready uses them; the uber pipeline itself is compiled on a worker
    /// after the first frame. `Explanation::pipeline` says which drew a frame. Off by default:
    /// a one-shot render would compile the uber pipeline for nothing.
    pub background_compiles: bool,
    /// Where the device can (a CPU device such as lavapipe), a mesh given by value is read
    /// where it lies, with no copy and no fresh memory, for each of its streams of 1 MiB or
    /// more that is one of its arrays as it is (and so are flat shading's arrays, made by the
    /// upload); off: every stream is copied into device memory (the same images either way).
    /// Default on.
    pub meshes_in_place: bool,
    /// Upload every mesh buffer through staging buffers and copies, as on a GPU whose memory
    /// the host cannot write, even where it could write them in place (a CPU device): for
    /// testing that path where no such GPU is at hand (the same images either way). Off by
    /// default. Either way an upload's copies are submitted together, one wait for every
    /// 16 MiB of staging (`Renderer::blocking_submissions` counts them).
    pub staged_uploads: bool,
}

impl RenderOptions {
    /// What vkshade chooses by itself (`Default`), usable in constants.
    pub const DEFAULT: RenderOptions = RenderOptions {
        uber: false,
        flat_evaluation: FlatEvaluation::Auto,
        statistics: false,
        readback: Readback::Auto,
        depth_test: DepthTest::Auto,
        cluster_culling: true,
        small_triangle_culling: true,
        plain_normalisation: true,
        light_culling: true,
        term_source: TermSource::Auto,
        background_compiles: false,
        meshes_in_place: true,
        staged_uploads: false,
    };
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions::DEFAULT
    }
}

/// Whether the main pass has a depth buffer.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum DepthTest {
    /// None where no two drawn triangles can cover the same sample: one visible object, a
    /// convex shape (sphere, cube, cylinder, or the flat plane), with back faces culled and no
    /// depth read back. A ray from the eye meets a convex surface at most twice, once going
    /// in (facing the eye) and once going out (facing away, culled), so which triangle covers
    /// a sample does not depend on depth, and clearing and testing it is work the image does
    /// not need.
    #[default]
    Auto,
    /// Always: a depth buffer cleared and tested in every frame.
    Always,
}

/// How the finished image reaches the host.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Readback {
    /// In place on a CPU device whose linear images can be rendered to (there the render
    /// target already lies in host memory, and the copy would be a memcpy of the whole
    /// image); by copy everywhere else (a GPU renders to linear images slowly, if at all).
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
    /// mesh of more than one triangle per two pixels; per vertex everywhere else.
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
/// pixels a triangle, times the slots declared over the slots read (`terms_pay`). Set so that
/// the scenes measured on lavapipe at 2 to 4 pixels a triangle, where the two sources were level
/// or the vertex stage slower, read the uniforms (docs/results.md, "Phong's terms").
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
    type Err = UnknownName;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text {
            "auto" => Ok(TermSource::Auto),
            "uniforms" => Ok(TermSource::Uniforms),
            "vertex" => Ok(TermSource::Vertex),
            _ => Err(UnknownName { found: text.into(), expected: Self::NAMES }),
        }
    }
}

impl FlatEvaluation {
    /// The names, as the command line spells them.
    pub const NAMES: &'static [&'static str] = &["auto", "vertex", "fragment"];
}

impl std::str::FromStr for FlatEvaluation {
    type Err = UnknownName;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text {
            "auto" => Ok(FlatEvaluation::Auto),
            "vertex" => Ok(FlatEvaluation::PerVertex),
            "fragment" => Ok(FlatEvaluation::PerFragment),
            _ => Err(UnknownName { found: text.into(), expected: Self::NAMES }),
        }
    }
}

/// One frame's settings and options together, as the frame's recording and its slot keep
/// them; it reads as the settings (`Deref`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FrameSettings {
    pub settings: crate::model::RenderSettings,
    pub options: RenderOptions,
}

impl std::ops::Deref for FrameSettings {
    type Target = crate::model::RenderSettings;

    fn deref(&self) -> &Self::Target {
        &self.settings
    }
}
