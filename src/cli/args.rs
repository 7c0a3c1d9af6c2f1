//! The command line's arguments, as clap derives them. The enums are the library's own,
//! parsed by their `FromStr` (one conversion each, the names listed once in the library).

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::str::FromStr;

use vkshade::{FlatEvaluation, ShadingModel, SpecularModel};

/// A parser for one of the library's named enums: clap lists the names in help and errors.
fn named<T>(names: &'static [&'static str]) -> impl TypedValueParser<Value = T>
where
    T: FromStr + Clone + Send + Sync + 'static,
    T::Err: std::error::Error + Send + Sync + 'static,
{
    PossibleValuesParser::new(names).try_map(|name| T::from_str(&name))
}

pub fn parse_rgb(text: &str) -> Result<glam::DVec3, String> {
    let values: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| e.to_string())?;
    match values.as_slice() {
        [r, g, b] if values.iter().all(|v| v.is_finite()) => Ok(glam::DVec3::new(*r, *g, *b)),
        _ => Err("expected three finite numbers R,G,B".into()),
    }
}

pub fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text.split_once('x').ok_or("expected WIDTHxHEIGHT, e.g. 512x512")?;
    let parse = |v: &str| {
        v.trim()
            .parse::<u32>()
            .ok()
            .filter(|&v| v > 0)
            .ok_or(format!("`{v}` is not a size of at least 1"))
    };
    Ok((parse(w)?, parse(h)?))
}

/// Classic shading, exactly: the Phong reflection model with flat, Gouraud and Phong shading,
/// rendered headless with Vulkan (lavapipe on the CPU where there is no GPU).
#[derive(Parser)]
#[command(
    name = "vkshade",
    version,
    after_help = "Example: vkshade render assets/goblet.toml -o goblet.png --shading gouraud\n\nScene format: docs/scene-format.md. Set VKSHADE_VALIDATION=1 to run under the Vulkan validation layer (any message is then an error)."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Render a scene file to a PNG (8-bit, clamped) or OpenEXR (32-bit float) image.
    Render {
        /// The scene, a TOML file (see docs/scene-format.md).
        scene: PathBuf,
        /// Output image; the extension picks the format: .png or .exr.
        #[arg(short, long, value_name = "OUT.png|OUT.exr")]
        output: PathBuf,
        /// Shading variant [overrides shading.model].
        #[arg(long, value_parser = named::<ShadingModel>(ShadingModel::NAMES))]
        shading: Option<ShadingModel>,
        /// Specular term [overrides shading.specular].
        #[arg(long, value_parser = named::<SpecularModel>(SpecularModel::NAMES))]
        specular: Option<SpecularModel>,
        /// Image width in pixels [overrides output.width].
        #[arg(long, value_name = "W")]
        width: Option<u32>,
        /// Image height in pixels [overrides output.height].
        #[arg(long, value_name = "H")]
        height: Option<u32>,
        /// MSAA samples per pixel: 1, 2, 4 or 8 [overrides output.samples].
        #[arg(long, value_name = "N")]
        samples: Option<u32>,
        /// The Vulkan device: an index or part of the name from `vkshade info`.
        #[arg(long, value_name = "NAME-OR-INDEX")]
        device: Option<String>,
        /// Pick the cheapest variant, tessellation and sample count whose RMSE against the
        /// exact reference is at most E, by measuring this scene first; say why, then render.
        #[arg(long, value_name = "E")]
        max_error: Option<f64>,
        /// Use the general pipeline that handles every effect from uniforms, instead of one
        /// specialized to what the scene calls for.
        #[arg(long)]
        uber: bool,
        /// Print the scene's feature key and which pipeline variant rendered it.
        #[arg(long)]
        explain: bool,
        /// Also write each pixel's view-space depth (the distance along the camera's axis;
        /// camera.far where nothing covers it) as the EXR's Z channel (.exr, 1 sample).
        #[arg(long)]
        depth: bool,
        /// Where flat shading evaluates its colour per triangle: once in the triangle's
        /// provoking vertex, or in each fragment (the same value); auto picks per fragment
        /// only on CPU devices for meshes of more than one triangle per two pixels.
        #[arg(long, default_value = "auto", value_parser = named::<FlatEvaluation>(FlatEvaluation::NAMES))]
        flat_evaluation: FlatEvaluation,
        /// Folder of the pipeline cache [default: $VKSHADE_CACHE_DIR, else
        /// $XDG_CACHE_HOME/vkshade, else ~/.cache/vkshade].
        #[arg(long, value_name = "DIR", conflicts_with = "no_pipeline_cache")]
        pipeline_cache: Option<PathBuf>,
        /// Keep no pipeline cache file.
        #[arg(long)]
        no_pipeline_cache: bool,
        /// Refuse a render whose estimated memory (geometry, targets, image, shadow maps) is
        /// over SIZE, e.g. 512M or 8G [default: the memory available now].
        #[arg(long, value_name = "SIZE", value_parser = vkshade::model::budget::parse_bytes)]
        max_memory: Option<u64>,
    },
    /// Measure what accuracy costs in time: a sweep of variant x specular x tessellation x
    /// samples x size, timed against the physical floor and scored against the exact truth.
    /// Writes bench.csv, bench.md and bench.png.
    Bench {
        /// Scenes to sweep [default: the shipped sphere and shapes scenes].
        scenes: Vec<PathBuf>,
        /// Folder for the results.
        #[arg(long, default_value = "bench-results")]
        out: PathBuf,
        #[arg(long, value_delimiter = ',', value_name = "LIST", value_parser = named::<ShadingModel>(ShadingModel::NAMES))]
        shading: Vec<ShadingModel>,
        #[arg(long, value_delimiter = ',', value_name = "LIST", value_parser = named::<SpecularModel>(SpecularModel::NAMES))]
        specular: Vec<SpecularModel>,
        /// Segments of spheres, tori and cylinders, e.g. 8,16,32.
        #[arg(long, value_delimiter = ',', value_name = "LIST")]
        tessellation: Vec<u32>,
        /// MSAA sample counts, e.g. 1,4.
        #[arg(long, value_delimiter = ',', value_name = "LIST")]
        samples: Vec<u32>,
        /// Image sizes, e.g. 512x512,1024x1024.
        #[arg(long, value_delimiter = ',', value_name = "LIST", value_parser = parse_size)]
        sizes: Vec<(u32, u32)>,
        /// Timed frames per point.
        #[arg(long, default_value_t = 10)]
        frames: usize,
        #[arg(long, default_value_t = 2)]
        warmup: usize,
        /// The truth averages N x N samples per pixel.
        #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u32).range(1..=8))]
        reference_samples: u32,
        /// Colour target: png (8-bit) or exr (float).
        #[arg(long, default_value = "png", value_parser = ["png", "exr"])]
        format: String,
        /// Instead of the sweep: what each effect costs (specialized against uber pipelines
        /// for 1-16 lights of each kind, pipeline creation with and without a cache), at the
        /// first --sizes entry (default 512x512). Writes effects.csv and effects.md.
        #[arg(long)]
        effects: bool,
        /// Instead of the sweep: what an engine's frame costs (camera only against lights and
        /// transforms changing, 1-3 frames in flight, at 4k and 261k triangles). Writes
        /// engine.csv and engine.md.
        #[arg(long, conflicts_with = "effects")]
        engine: bool,
        #[arg(long, value_name = "NAME-OR-INDEX")]
        device: Option<String>,
    },
    /// Render the ground truth on the CPU in f64: procedural shapes exactly (ray cast with
    /// their true normals), meshes as their triangles with per-pixel Phong shading.
    Reference {
        scene: PathBuf,
        /// Output image: .exr (float, unclamped) or .png.
        #[arg(short, long, value_name = "OUT.exr|OUT.png")]
        output: PathBuf,
        /// Average N x N samples per pixel (an anti-aliased truth); 1: the pixel centre.
        #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=16))]
        samples_per_axis: u32,
        /// Rasterise procedural shapes as tessellated instead of ray casting them exactly.
        #[arg(long)]
        tessellated: bool,
        #[arg(long, value_name = "W")]
        width: Option<u32>,
        #[arg(long, value_name = "H")]
        height: Option<u32>,
    },
    /// Compare an image with a reference: RMSE, PSNR, worst pixel, pixels beyond a threshold,
    /// coverage mismatch and the brightest highlight's error.
    Diff {
        /// The image under test (PNG or EXR).
        test: PathBuf,
        /// The reference (PNG or EXR), e.g. from `vkshade reference`.
        reference: PathBuf,
        /// Count pixels with a channel off by more than this.
        #[arg(long, default_value_t = vkshade::cpu::metrics::DEFAULT_THRESHOLD)]
        threshold: f64,
        /// The background colour "R,G,B" that counts as uncovered [default: the reference's top-left pixel].
        #[arg(long, value_name = "R,G,B", value_parser = parse_rgb)]
        background: Option<glam::DVec3>,
        /// Also write |test - reference| x 10 as a PNG.
        #[arg(long, value_name = "OUT.png")]
        difference: Option<PathBuf>,
    },
    /// Render the shading gallery: labelled contact sheets of every phenomenon of classic
    /// shading, with their numbers, index.html, gallery.md and numbers.csv.
    Gallery {
        /// Output folder (created if needed).
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
        /// Width and height of each render in the sheets, in pixels (32 to 1024).
        #[arg(long, value_name = "N", default_value_t = 192)]
        tile: u32,
        /// The Vulkan device: an index or part of the name from `vkshade info`.
        #[arg(long, value_name = "NAME-OR-INDEX")]
        device: Option<String>,
    },
    /// List the Vulkan devices seen, the one chosen and why, and its limits.
    Info {
        /// The Vulkan device to choose: an index or part of its name.
        #[arg(long, value_name = "NAME-OR-INDEX")]
        device: Option<String>,
    },
}
