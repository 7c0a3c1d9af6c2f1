//! The command line's arguments, as clap derives them. The enums are the library's own,
//! parsed by their `FromStr` (one conversion each, the names listed once in the library).

use clap::builder::{PossibleValuesParser, TypedValueParser};
use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::str::FromStr;

use vkshade::{FlatEvaluation, ShadingModel, SpecularModel, TermSource};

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

/// A finite number of at least 0, or a fraction A/B of two.
pub fn parse_fraction(text: &str) -> Result<f64, String> {
    let value = match text.split_once('/') {
        Some((a, b)) => {
            let (a, b): (f64, f64) = (
                a.trim().parse().map_err(|_| format!("`{a}` is not a number"))?,
                b.trim().parse().map_err(|_| format!("`{b}` is not a number"))?,
            );
            a / b
        }
        None => text.trim().parse().map_err(|_| format!("`{text}` is not a number"))?,
    };
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(format!("`{text}` is not a finite number of at least 0"))
    }
}

/// The metrics `diff --fail-above` knows.
pub const LIMIT_METRICS: [&str; 5] = ["rmse", "worst", "beyond", "coverage", "highlight"];

/// METRIC=VALUE for `diff --fail-above`.
pub fn parse_limit(text: &str) -> Result<(String, f64), String> {
    let (metric, value) = text.split_once('=').ok_or("expected METRIC=VALUE, e.g. rmse=0.002")?;
    let metric = metric.trim().to_ascii_lowercase();
    if !LIMIT_METRICS.contains(&metric.as_str()) {
        return Err(format!("unknown metric `{metric}`; one of {}", LIMIT_METRICS.join(", ")));
    }
    Ok((metric, parse_fraction(value)?))
}

/// `all` (None) or a count of mip levels in `shading.mip_levels`' range.
pub fn parse_mip_levels(text: &str) -> Result<Option<u32>, String> {
    let (min, max) = vkshade::MIP_LEVELS;
    match text.trim() {
        "all" => Ok(None),
        t => t
            .parse::<u32>()
            .ok()
            .filter(|v| (min..=max).contains(v))
            .map(Some)
            .ok_or(format!("`{t}` is not `all` or a count of mip levels in {min}..={max}")),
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
    /// CPU threads for the process: vkshade's own work (the reference, the clusters'
    /// analysis) and lavapipe's (LP_NUM_THREADS, where not set already) [default: the
    /// process's allowance: its CPU affinity and its cgroup's CPU quota, e.g. Slurm's
    /// --cpus-per-task or a Kubernetes CPU limit].
    #[arg(long, global = true, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
}

#[derive(Subcommand)]
pub enum Command {
    /// Render scenes to PNG (8-bit, clamped) or OpenEXR (32-bit float) images: one scene, many,
    /// a job list, or a keyframed scene's frame range, in one process with one device; a
    /// line on stderr per image and a summary for several.
    #[command(
        after_help = "Examples:\n  vkshade render assets/goblet.toml -o goblet.png\n  vkshade render assets/*.toml -o 'out/{name}.png' --width 256 --height 256\n  vkshade render orbit.toml -o 'frames/img_####.png' --frames 0..240\n  vkshade render --jobs jobs.jsonl --shard 2/8\n\nJob lists: one JSON object per line, {\"scene\": \"a.toml\", \"output\": \"a.png\"} and any of width, height, samples, shading, specular, frames; or TOML [[job]] tables with the same keys. Paths are relative to the job file's folder. With --shard (or --skip-existing) an output that exists is skipped unless --force: outputs are written whole or not at all, so an interrupted shard resumes by running it again."
    )]
    Render(RenderArgs),
    /// Measure what accuracy costs in time: a sweep of variant x specular x tessellation x
    /// samples x size, timed against the physical floor and scored against the exact truth.
    /// Writes bench.csv, bench.md and bench.png.
    Bench {
        /// Scenes to sweep [default: the shipped sphere and shapes scenes].
        scenes: Vec<PathBuf>,
        /// Folder for the results (created if needed).
        #[arg(
            short = 'o',
            long = "output",
            visible_alias = "out",
            value_name = "DIR",
            default_value = "bench-results"
        )]
        out: PathBuf,
        /// No progress lines (warnings and errors are still printed).
        #[arg(short, long)]
        quiet: bool,
        /// Shading variants to sweep, e.g. flat,phong [default: all three].
        #[arg(long, value_delimiter = ',', value_name = "LIST", value_parser = named::<ShadingModel>(ShadingModel::NAMES))]
        shading: Vec<ShadingModel>,
        /// Specular terms to sweep, e.g. phong,blinn [default: both].
        #[arg(long, value_delimiter = ',', value_name = "LIST", value_parser = named::<SpecularModel>(SpecularModel::NAMES))]
        specular: Vec<SpecularModel>,
        /// Segments of spheres, tori and cylinders, e.g. 8,16,32.
        #[arg(long, value_delimiter = ',', value_name = "LIST")]
        tessellation: Vec<u32>,
        /// MSAA sample counts, e.g. 1,4.
        #[arg(long, value_delimiter = ',', value_name = "LIST")]
        samples: Vec<u32>,
        /// Texture filters for scenes with texture maps, e.g. nearest,trilinear,anisotropic-4
        /// [default: nearest, bilinear, trilinear, anisotropic-16].
        #[arg(long, value_delimiter = ',', value_name = "LIST", value_parser = ["nearest", "bilinear", "trilinear", "anisotropic", "anisotropic-2", "anisotropic-4", "anisotropic-8", "anisotropic-16"])]
        filters: Vec<String>,
        /// Mip levels trilinear and anisotropic filters read, e.g. 1,2,4,all (each swept
        /// with each of those filters; `all`: the whole chain) [default: all].
        #[arg(long, value_delimiter = ',', value_name = "LIST", value_parser = parse_mip_levels)]
        mip_levels: Vec<Option<u32>>,
        /// Image sizes, e.g. 512x512,1024x1024.
        #[arg(long, value_delimiter = ',', value_name = "LIST", value_parser = parse_size)]
        sizes: Vec<(u32, u32)>,
        /// Timed frames each point has at least (fewer than 5 earn a warning: the median is
        /// then unreliable); past them a point goes on until its median's 95 % interval is
        /// within 5 % of it, or --max-seconds runs out.
        #[arg(long, visible_alias = "min-frames", default_value_t = 10)]
        frames: usize,
        /// How long each group of points (a scene at one tessellation, size and sample count)
        /// may go on past --frames for its medians to settle; a point still unsettled then is
        /// flagged `capped`. 0: exactly --frames frames.
        #[arg(long, default_value_t = 5.0, value_name = "SECONDS", value_parser = parse_seconds)]
        max_seconds: f64,
        /// Untimed frames before each point's timed ones (0 earns a warning: the first frame
        /// pays for cold caches).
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
        /// Compare with a saved bench.csv of the same device and driver, point by point, by
        /// each point's multiple of the floor measured in its own run; exit with status 1 if
        /// even the interval's lower bound of a point's slowdown is over --max-slowdown. Given
        /// again (several saved runs), the runs' highest bound is the baseline's: a run made in
        /// a quiet moment then does not make the next ones look slower.
        #[arg(long, value_name = "OLD.csv", conflicts_with_all = ["effects", "engine"])]
        baseline: Vec<PathBuf>,
        /// An A/B gate: run the sweep with this binary and OTHER (another vkshade) in turn,
        /// --rounds times each, in fresh processes; exit with status 1 where a point's ratio
        /// (this over OTHER) has a 95% bootstrap interval wholly above --max-slowdown. Writes
        /// against.csv.
        #[arg(long, value_name = "OTHER", conflicts_with_all = ["effects", "engine", "baseline"])]
        against: Option<PathBuf>,
        /// Processes of each binary for --against (fewer leave an outlying process a say in
        /// the interval).
        #[arg(long, default_value_t = 10, requires = "against")]
        rounds: usize,
        /// Rounds at most for --against: where a point's interval still holds --max-slowdown
        /// after --rounds, two more at a time up to this (3 x --rounds by default).
        #[arg(long, value_name = "N", requires = "against")]
        max_rounds: Option<usize>,
        /// The slowdown --baseline and --against tolerate, as a ratio.
        #[arg(long, value_name = "RATIO", default_value_t = 1.10)]
        max_slowdown: f64,
        /// One JSON object per point on stdout (the CSV's columns), then the targets.
        #[arg(long)]
        json: bool,
        /// The Vulkan device: an index or part of the name from `vkshade info`.
        #[arg(long, value_name = "NAME-OR-INDEX")]
        device: Option<String>,
    },
    /// Render the ground truth on the CPU in f64: procedural shapes exactly (ray cast with
    /// their true normals), meshes as their triangles with per-pixel Phong shading.
    Reference {
        /// The scene, a TOML file (see docs/scene-format.md).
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
        /// Image width in pixels [overrides output.width].
        #[arg(long, value_name = "W")]
        width: Option<u32>,
        /// Image height in pixels [overrides output.height].
        #[arg(long, value_name = "H")]
        height: Option<u32>,
        /// No progress lines (errors are still printed).
        #[arg(short, long)]
        quiet: bool,
        /// One JSON object on stdout: what was written, and the run.
        #[arg(long)]
        json: bool,
    },
    /// Compare an image with a reference: RMSE, PSNR, worst pixel, pixels beyond a threshold,
    /// coverage mismatch and the brightest highlight's error.
    Diff {
        /// The image under test (PNG or EXR).
        test: PathBuf,
        /// The reference (PNG or EXR), e.g. from `vkshade reference`.
        reference: PathBuf,
        /// Count pixels with a channel off by more than this: a number or a fraction (1/255,
        /// one step of an 8-bit channel).
        #[arg(long, value_name = "T", default_value = "1/255", value_parser = parse_fraction)]
        threshold: f64,
        /// Exit with status 1 when a metric exceeds a value, e.g. rmse=0.002 (repeatable):
        /// rmse, worst, beyond (share of pixels beyond --threshold), coverage (share of pixels
        /// covered in one image only), highlight (relative error of the brightest highlight).
        #[arg(long, value_name = "METRIC=VALUE", value_parser = parse_limit)]
        fail_above: Vec<(String, f64)>,
        /// The metrics as one JSON object on stdout.
        #[arg(long)]
        json: bool,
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
        #[arg(short = 'o', long = "output", visible_alias = "out", value_name = "DIR")]
        out: PathBuf,
        /// No progress lines (errors are still printed).
        #[arg(short, long)]
        quiet: bool,
        /// One JSON object on stdout: the figures and claims written, and the run.
        #[arg(long)]
        json: bool,
        /// Width and height of each render in the sheets, in pixels (32 to 1024).
        #[arg(long, value_name = "N", default_value_t = 192)]
        tile: u32,
        /// The Vulkan device: an index or part of the name from `vkshade info`.
        #[arg(long, value_name = "NAME-OR-INDEX")]
        device: Option<String>,
        /// Render with a deliberately wrong renderer (the claims' own test) and exit 1 naming
        /// the claims that no longer hold; no matrix is made.
        #[arg(long, value_name = "NAME", value_parser = clap::builder::PossibleValuesParser::new(
            vkshade_cli::gallery::Sabotage::ALL.map(vkshade_cli::gallery::Sabotage::name),
        ))]
        sabotage: Option<String>,
    },
    /// List the Vulkan devices seen, the one chosen and why, and its limits.
    Info {
        /// The Vulkan device to choose: an index or part of its name.
        #[arg(long, value_name = "NAME-OR-INDEX")]
        device: Option<String>,
        /// The same as one JSON object on stdout.
        #[arg(long)]
        json: bool,
    },
    /// Print a shell completion script for bash, zsh, fish, elvish or PowerShell, e.g.
    /// `vkshade completions bash > /etc/bash_completion.d/vkshade`.
    Completions {
        /// The shell.
        #[arg(value_parser = clap::value_parser!(clap_complete::Shell))]
        shell: clap_complete::Shell,
    },
    /// Print a man page (roff): the top page, or a subcommand's (vkshade-render(1)...), e.g.
    /// `vkshade man render > vkshade-render.1 && man ./vkshade-render.1`.
    Man {
        /// The subcommand whose page to print [default: the top page].
        #[arg(value_parser = ["render", "bench", "reference", "diff", "gallery", "info", "completions", "man"])]
        subcommand: Option<String>,
    },
}

/// `vkshade render`'s arguments.
#[derive(clap::Args)]
pub struct RenderArgs {
    /// Scene files (TOML, see docs/scene-format.md).
    #[arg(value_name = "SCENE", required_unless_present = "jobs", conflicts_with = "jobs")]
    pub scenes: Vec<PathBuf>,
    /// Output image; .png or .exr picks the format. `{name}` is the scene's file name
    /// without extension, a run of `#` the frame number zero-padded to its length, `-`
    /// stdout (one image; the format from --format). Missing folders are created (not where
    /// a part of the path is a file).
    #[arg(short, long, value_name = "OUT.png|OUT.exr|PATTERN|-", required_unless_present = "jobs")]
    pub output: Option<String>,
    /// A job list: JSON Lines (.jsonl) or TOML (.toml) of scene, output and overrides.
    #[arg(long, value_name = "FILE")]
    pub jobs: Option<PathBuf>,
    /// Render frames of the scene's keyframes: START..END (END excluded), START..=END or N.
    #[arg(long, value_name = "RANGE", value_parser = super::jobs::parse_frames)]
    pub frames: Option<super::jobs::Frames>,
    /// Render only the I-th (from 0) of N equal, contiguous parts of the images.
    #[arg(long, value_name = "I/N", value_parser = super::jobs::parse_shard)]
    pub shard: Option<(usize, usize)>,
    /// Skip images whose output already exists and is complete (the default with
    /// --shard, so that an interrupted shard resumes).
    #[arg(long)]
    pub skip_existing: bool,
    /// Render every image, even with --shard or --skip-existing.
    #[arg(long)]
    pub force: bool,
    /// No line per image, no summary, no warnings and no --max-error reasons (errors are
    /// still printed).
    #[arg(short, long)]
    pub quiet: bool,
    /// One JSON object per image on stdout, then a summary object.
    #[arg(long)]
    pub json: bool,
    /// The format written to stdout with `-o -`.
    #[arg(long, default_value = "png", value_parser = ["png", "exr"])]
    pub format: String,
    /// Shading variant [overrides shading.model].
    #[arg(long, value_parser = named::<ShadingModel>(ShadingModel::NAMES))]
    pub shading: Option<ShadingModel>,
    /// Specular term [overrides shading.specular].
    #[arg(long, value_parser = named::<SpecularModel>(SpecularModel::NAMES))]
    pub specular: Option<SpecularModel>,
    /// Image width in pixels [overrides output.width].
    #[arg(long, value_name = "W")]
    pub width: Option<u32>,
    /// Image height in pixels [overrides output.height].
    #[arg(long, value_name = "H")]
    pub height: Option<u32>,
    /// MSAA samples per pixel: 1, 2, 4 or 8 [overrides output.samples].
    #[arg(long, value_name = "N")]
    pub samples: Option<u32>,
    /// The Vulkan device: an index or part of the name from `vkshade info`.
    #[arg(long, value_name = "NAME-OR-INDEX")]
    pub device: Option<String>,
    /// Pick the cheapest variant, tessellation and sample count whose RMSE against the
    /// exact reference is at most E, by measuring this scene first; say why, then render.
    #[arg(long, value_name = "E")]
    pub max_error: Option<f64>,
    /// Use the general pipeline that handles every effect from uniforms, instead of one
    /// specialized to what the scene calls for.
    #[arg(long)]
    pub uber: bool,
    /// Loop over every light in every object, instead of only over the lights that reach
    /// the object's box (the same image; for comparison).
    #[arg(long)]
    pub no_light_culling: bool,
    /// Print the scene's feature key and which pipeline variant rendered it.
    #[arg(long)]
    pub explain: bool,
    /// Also write each pixel's view-space depth (the distance along the camera's axis;
    /// camera.far where nothing covers it) as the EXR's Z channel (.exr, 1 sample).
    #[arg(long)]
    pub depth: bool,
    /// Where flat shading evaluates its colour per triangle: once in the triangle's
    /// provoking vertex, or in each fragment (the same value); auto picks per fragment
    /// only on CPU devices for meshes of more than one triangle per two pixels.
    #[arg(long, default_value = "auto", value_parser = named::<FlatEvaluation>(FlatEvaluation::NAMES))]
    pub flat_evaluation: FlatEvaluation,
    /// Where Phong's fragment stage reads the equation's per-draw terms (the eye, the ambient
    /// term, each light's k_d I_d, k_s I_s, position and direction): from the uniforms, or as
    /// flat inputs from the vertex stage (the same image to the bit); auto picks the vertex
    /// stage only on CPU devices for scenes of enough pixels a triangle (`vkshade::terms_pay`).
    #[arg(long, default_value = "auto", value_parser = named::<TermSource>(TermSource::NAMES))]
    pub term_source: TermSource,
    /// Folder of the pipeline cache [default: $VKSHADE_CACHE_DIR, else
    /// $XDG_CACHE_HOME/vkshade, else ~/.cache/vkshade].
    #[arg(long, value_name = "DIR", conflicts_with = "no_pipeline_cache")]
    pub pipeline_cache: Option<PathBuf>,
    /// Keep no pipeline cache file.
    #[arg(long)]
    pub no_pipeline_cache: bool,
    /// Refuse a render whose estimated memory (geometry, targets, image, shadow maps) is
    /// over SIZE, e.g. 512M or 8G [default: the memory available now, or the cgroup's limit where
    /// that is less].
    #[arg(long, value_name = "SIZE", value_parser = vkshade::gpu::budget::parse_bytes)]
    pub max_memory: Option<u64>,
}

/// A time in seconds: finite and not negative.
fn parse_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s.is_finite() && s >= 0.0 => Ok(s),
        _ => Err(format!("`{text}` is not a number of seconds (0 or more)")),
    }
}
