//! What `vkshade render` makes: frame ranges, shards, job lists (JSON Lines or TOML) and the
//! list of images they expand to, with their output names.

use anyhow::anyhow;
use std::path::{Path, PathBuf};

use vkshade::{ShadingModel, SpecularModel};

/// A frame range: `start..end` (end excluded), `start..=end`, or one frame `N`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Frames {
    pub start: u32,
    pub end: u32,
}

pub fn parse_frames(text: &str) -> Result<Frames, String> {
    let number = |v: &str| {
        v.trim().parse::<u32>().map_err(|_| format!("`{v}` is not a frame number (0 or more)"))
    };
    let (start, end) = if let Some((a, b)) = text.split_once("..=") {
        (number(a)?, number(b)?.checked_add(1).ok_or("the last frame is too large")?)
    } else if let Some((a, b)) = text.split_once("..") {
        (number(a)?, number(b)?)
    } else {
        let n = number(text)?;
        (n, n.checked_add(1).ok_or("the frame is too large")?)
    };
    if start >= end {
        return Err(format!(
            "`{text}` holds no frame (write START..END, END excluded, or START..=END)"
        ));
    }
    Ok(Frames { start, end })
}

/// `I/N`: the I-th (0-based) of N parts.
pub fn parse_shard(text: &str) -> Result<(usize, usize), String> {
    let (i, n) = text.split_once('/').ok_or("expected I/N, e.g. 0/4 (I from 0 to N - 1)")?;
    let i: usize = i.trim().parse().map_err(|_| format!("`{i}` is not a shard index"))?;
    let n: usize = n.trim().parse().map_err(|_| format!("`{n}` is not a shard count"))?;
    if n == 0 || i >= n {
        return Err(format!("shard {i} of {n}: I must be at least 0 and below N"));
    }
    Ok((i, n))
}

/// One job: a scene, an output pattern and its own overrides.
#[derive(Clone, Debug, Default)]
pub struct Job {
    pub scene: PathBuf,
    /// `{name}`: the scene's file stem; a run of `#`: the frame, zero-padded to its length;
    /// `-`: stdout.
    pub output: String,
    pub shading: Option<ShadingModel>,
    pub specular: Option<SpecularModel>,
    pub width: Option<u32>,
    pub height: Option<u32>,
    pub samples: Option<u32>,
    pub frames: Option<Frames>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RawJob {
    scene: String,
    output: String,
    shading: Option<String>,
    specular: Option<String>,
    width: Option<u32>,
    height: Option<u32>,
    samples: Option<u32>,
    frames: Option<String>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RawJobFile {
    job: Vec<RawJob>,
}

impl RawJob {
    /// Paths relative to the job file's folder.
    fn job(self, folder: &Path) -> Result<Job, String> {
        let resolve = |p: &str| {
            if p == "-" || Path::new(p).is_absolute() {
                p.to_string()
            } else {
                folder.join(p).display().to_string()
            }
        };
        Ok(Job {
            scene: PathBuf::from(resolve(&self.scene)),
            output: resolve(&self.output),
            shading: self
                .shading
                .map(|s| s.parse().map_err(|e| format!("shading: {e}")))
                .transpose()?,
            specular: self
                .specular
                .map(|s| s.parse().map_err(|e| format!("specular: {e}")))
                .transpose()?,
            width: self.width,
            height: self.height,
            samples: self.samples,
            frames: self
                .frames
                .map(|f| parse_frames(&f).map_err(|e| format!("frames: {e}")))
                .transpose()?,
        })
    }
}

/// A job list: JSON Lines (`.jsonl`, `.ndjson`, `.json`: one object per line, blank lines
/// skipped) or TOML (`[[job]]` tables). Each entry is a job or the one-line error that names
/// where it is; a file that cannot be read at all is an error.
pub fn load_jobs(path: &Path) -> anyhow::Result<Vec<Result<Job, String>>> {
    let bytes = vkshade::files::read_regular(path, vkshade::files::MAX_SCENE_BYTES, "job list")?;
    let text =
        std::str::from_utf8(&bytes).map_err(|_| anyhow!("{}: not UTF-8 text", path.display()))?;
    let folder = path.parent().unwrap_or(Path::new("."));
    let extension = path.extension().and_then(|e| e.to_str()).unwrap_or_default();
    match extension {
        "toml" => {
            let file: RawJobFile = toml::from_str(text).map_err(|e| {
                let message = e.message().split_whitespace().collect::<Vec<_>>().join(" ");
                anyhow!("{}: {message}", path.display())
            })?;
            Ok(file
                .job
                .into_iter()
                .enumerate()
                .map(|(i, raw)| {
                    raw.job(folder).map_err(|e| format!("{}: job[{i}]: {e}", path.display()))
                })
                .collect())
        }
        "jsonl" | "ndjson" | "json" => Ok(text
            .lines()
            .enumerate()
            .filter(|(_, line)| !line.trim().is_empty())
            .map(|(n, line)| {
                let at = format!("{}:{}", path.display(), n + 1);
                let raw: RawJob = serde_json::from_str(line).map_err(|e| {
                    let message = e.to_string();
                    let message = message.split(" at line").next().unwrap_or(&message);
                    match e.classify() {
                        serde_json::error::Category::Data => format!("{at}: {message}"),
                        _ => format!("{at}: not a JSON object ({message})"),
                    }
                })?;
                raw.job(folder).map_err(|e| format!("{at}: {e}"))
            })
            .collect()),
        _ => Err(anyhow!("{}: a job list is JSON Lines (.jsonl) or TOML (.toml)", path.display())),
    }
}

/// One image to make.
#[derive(Clone, Debug)]
pub struct Item {
    pub job: usize,
    pub frame: Option<u32>,
    /// None: stdout.
    pub output: Option<PathBuf>,
}

/// The output pattern filled in for a scene and a frame.
fn expand_output(
    pattern: &str,
    scene: &Path,
    frame: Option<u32>,
) -> Result<Option<PathBuf>, String> {
    if pattern == "-" {
        return Ok(None);
    }
    let name = scene.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let mut out = String::new();
    let mut chars = pattern.chars().peekable();
    let mut hashes = false;
    while let Some(c) = chars.next() {
        if c == '#' {
            let mut width = 1;
            while chars.peek() == Some(&'#') {
                chars.next();
                width += 1;
            }
            let Some(frame) = frame else {
                return Err(format!(
                    "-o {pattern}: `#` stands for the frame number; give --frames"
                ));
            };
            out += &format!("{frame:0width$}");
            hashes = true;
        } else {
            out.push(c);
        }
    }
    if frame.is_some() && !hashes {
        return Err(format!(
            "-o {pattern}: a frame range needs `#` in the output name (img_####.png)"
        ));
    }
    Ok(Some(PathBuf::from(out.replace("{name}", &name))))
}

/// Every job's images in order, each job's frames in order; a job that cannot be expanded is
/// one item carrying its error.
pub fn expand(jobs: &[Result<Job, String>], frames: Option<Frames>) -> Vec<Result<Item, String>> {
    let mut items = Vec::new();
    for (index, job) in jobs.iter().enumerate() {
        let job = match job {
            Ok(job) => job,
            Err(e) => {
                items.push(Err(e.clone()));
                continue;
            }
        };
        match job.frames.or(frames) {
            None => items.push(expand_output(&job.output, &job.scene, None).map(|output| Item {
                job: index,
                frame: None,
                output,
            })),
            Some(range) => {
                for frame in range.start..range.end {
                    items.push(
                        expand_output(&job.output, &job.scene, Some(frame)).map(|output| Item {
                            job: index,
                            frame: Some(frame),
                            output,
                        }),
                    );
                }
            }
        }
    }
    items
}

/// The `i`-th of `n` contiguous parts of `len` items (sizes differ by at most one).
pub fn shard_range(len: usize, i: usize, n: usize) -> std::ops::Range<usize> {
    (i * len / n)..((i + 1) * len / n)
}

/// An existing output counts as complete only when it decodes whole (every chunk and its
/// checksum, every pixel), in the format its extension names (a PNG of 8-bit RGBA, an EXR of
/// float RGBA), at the size the job asks for.
/// Anything else, a file cut short, a corrupted byte, another size, an image another tool
/// wrote, is rendered again: a header that reads proves nothing of the rest.
pub fn complete(path: &Path, size: (u32, u32)) -> bool {
    use vkshade::cpu::image_file::OutputKind;
    if !std::fs::metadata(path).is_ok_and(|m| m.is_file() && m.len() > 0) {
        return false;
    }
    let Ok(kind) = OutputKind::from_path(path) else { return false };
    let Ok(reader) = image::ImageReader::open(path).and_then(|r| r.with_guessed_format()) else {
        return false;
    };
    let expected = match kind {
        OutputKind::Png => image::ImageFormat::Png,
        OutputKind::Exr => image::ImageFormat::OpenExr,
    };
    if reader.format() != Some(expected) {
        return false;
    }
    let Ok(decoded) = reader.decode() else { return false };
    let layout = match kind {
        OutputKind::Png => matches!(decoded, image::DynamicImage::ImageRgba8(_)),
        OutputKind::Exr => matches!(decoded, image::DynamicImage::ImageRgba32F(_)),
    };
    layout && size == (decoded.width(), decoded.height())
}
