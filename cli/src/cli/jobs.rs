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
    /// The folder a relative `output` is joined to after it is filled in (a job file's).
    pub output_base: Option<PathBuf>,
    pub shading: Option<ShadingModel>,
    pub specular: Option<SpecularModel>,
    pub width: Option<u32>,
    pub height: Option<u32>,
    pub samples: Option<u32>,
    pub frames: Option<Frames>,
    /// Where a job list gave it: `FILE:12: job[3]` (TOML), `FILE:5` (JSON Lines); None for scenes on
    /// the command line. Its errors start with it.
    pub origin: Option<String>,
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

/// A TOML job list as tables, each with where it starts: a job is read from its own table,
/// so that one bad job is its own error, at its line, and the others still render.
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RawJobFile {
    job: Vec<toml::Spanned<toml::Table>>,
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
            output_base: (self.output != "-" && Path::new(&self.output).is_relative())
                .then(|| folder.to_path_buf()),
            output: self.output,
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
            origin: None,
        })
    }
}

/// A job table's first value of the wrong type: the line of its key within `region` (the
/// table's text, which starts at line `first`) and `` `key`: expected ..., found ...``; the
/// TOML reader's own words name neither the key nor its line.
fn mistyped_key(table: &toml::Table, region: &str, first: usize) -> Option<(usize, String)> {
    for (key, value) in table {
        let expected = match key.as_str() {
            "width" | "height" | "samples" => match value.as_integer() {
                Some(n) if u32::try_from(n).is_ok() => continue,
                _ => "a whole number from 0 to 4294967295",
            },
            "scene" | "output" | "shading" | "specular" | "frames" if value.is_str() => continue,
            "scene" | "output" | "shading" | "specular" | "frames" => "a string",
            _ => "no such key: a job has scene, output, shading, specular, width, height, samples and frames",
        };
        let at = region
            .lines()
            .position(|l| {
                let l = l.trim_start();
                l.strip_prefix(key.as_str()).is_some_and(|r| r.trim_start().starts_with('='))
            })
            .map_or(first, |k| first + k);
        let found = match value {
            toml::Value::String(s) => format!("the string {s:?}"),
            other => format!("{} {other}", other.type_str()),
        };
        if expected.starts_with("no such key") {
            return Some((at, format!("`{key}`: {expected}")));
        }
        return Some((at, format!("`{key}`: expected {expected}, found {found}")));
    }
    None
}

/// A job list: JSON Lines (`.jsonl`, `.ndjson`, `.json`: one object per line, blank lines
/// skipped) or TOML (`[[job]]` tables). Each entry is a job or the one-line error that names
/// where it is; a file that cannot be read at all is an error.
pub fn load_jobs(path: &Path) -> anyhow::Result<Vec<Result<Job, JobError>>> {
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
            // Lines counted once, forward: each job's line is found from the previous one's.
            let (mut line, mut counted) = (1usize, 0usize);
            // A job's text runs to the next job's start (its table's span is its header).
            let starts: Vec<usize> =
                file.job.iter().map(|j| j.span().start.min(text.len())).collect();
            Ok(file
                .job
                .into_iter()
                .enumerate()
                .map(|(i, spanned)| {
                    let start = spanned.span().start.min(text.len());
                    if start >= counted {
                        line +=
                            text.as_bytes()[counted..start].iter().filter(|&&b| b == b'\n').count();
                        counted = start;
                    }
                    let origin = format!("{}:{line}: job[{i}]", path.display());
                    let end = starts.get(i + 1).map_or(text.len(), |&e| e.max(start));
                    if let Some((at, e)) = mistyped_key(spanned.get_ref(), &text[start..end], line)
                    {
                        let origin = format!("{}:{at}: job[{i}]", path.display());
                        return Err(JobError { origin, message: e });
                    }
                    let failed = |message: String| JobError { origin: origin.clone(), message };
                    let raw: RawJob = toml::Value::Table(spanned.into_inner()).try_into().map_err(
                        |e: toml::de::Error| {
                            failed(e.message().split_whitespace().collect::<Vec<_>>().join(" "))
                        },
                    )?;
                    let job = raw.job(folder).map_err(failed)?;
                    Ok(Job { origin: Some(origin), ..job })
                })
                .collect())
        }
        "jsonl" | "ndjson" | "json" => Ok(text
            .lines()
            .enumerate()
            .filter(|(_, line)| !line.trim().is_empty())
            .map(|(n, line)| {
                let at = format!("{}:{}", path.display(), n + 1);
                let failed = |message: String| JobError { origin: at.clone(), message };
                let raw: RawJob = serde_json::from_str(line).map_err(|e| {
                    let message = e.to_string();
                    let message = message.split(" at line").next().unwrap_or(&message);
                    failed(match e.classify() {
                        serde_json::error::Category::Data => message.to_string(),
                        _ => format!("not a JSON object ({message})"),
                    })
                })?;
                let job = raw.job(folder).map_err(failed)?;
                Ok(Job { origin: Some(at), ..job })
            })
            .collect()),
        _ => Err(anyhow!("{}: a job list is JSON Lines (.jsonl) or TOML (.toml)", path.display())),
    }
}

/// A job that could not be read: where it is in its job file (`FILE:LINE`, with `job[I]`
/// in TOML), and what is wrong.
#[derive(Clone, Debug)]
pub struct JobError {
    pub origin: String,
    pub message: String,
}

impl std::fmt::Display for JobError {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{}: {}", self.origin, self.message)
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

/// What `{name}` stands for: the scene's file stem, made safe to be a file name in the output's
/// folder: never empty, `.` or `..` (each dot of a name of dots as `%2E`), and distinct for
/// distinct stems, bytes that are not UTF-8 kept as `%XX` (and `%` itself as `%25`).
pub fn safe_name(scene: &Path) -> String {
    use std::os::unix::ffi::OsStrExt;
    let stem = scene.file_stem().map(|s| s.as_bytes()).unwrap_or_default();
    let mut name = String::new();
    for chunk in stem.utf8_chunks() {
        for c in chunk.valid().chars() {
            match c {
                '%' => name.push_str("%25"),
                c => name.push(c),
            }
        }
        for byte in chunk.invalid() {
            name.push_str(&format!("%{byte:02X}"));
        }
    }
    if name.is_empty() || name.chars().all(|c| c == '.') {
        name = name.replace('.', "%2E");
        if name.is_empty() {
            name.push_str("%00");
        }
    }
    name
}

/// The job's output pattern filled in for a frame: `#` runs and `{name}` in the pattern the
/// user wrote, never in the folder a job file's relative pattern is joined to.
fn expand_output(job: &Job, frame: Option<u32>) -> Result<Option<PathBuf>, String> {
    let pattern = job.output.as_str();
    if pattern == "-" {
        return Ok(None);
    }
    let name = safe_name(&job.scene);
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
    let path = PathBuf::from(out.replace("{name}", &name));
    Ok(Some(match &job.output_base {
        Some(base) => base.join(path),
        None => path,
    }))
}

/// Every job's images in order, each job's frames in order, counted without listing them: a
/// frame range of four billion frames takes no more memory than one frame. A job that cannot
/// be expanded is one item carrying its error.
pub struct Items<'a> {
    jobs: &'a [Result<Job, JobError>],
    frames: Option<Frames>,
    /// Each job's items end at this index of the run (the running sum of their counts).
    ends: Vec<u64>,
}

impl<'a> Items<'a> {
    pub fn new(jobs: &'a [Result<Job, JobError>], frames: Option<Frames>) -> Items<'a> {
        let mut end = 0u64;
        let ends = jobs
            .iter()
            .map(|job| {
                end += match job {
                    Ok(job) => job.frames.or(frames).map_or(1, |r| u64::from(r.end - r.start)),
                    Err(_) => 1,
                };
                end
            })
            .collect();
        Items { jobs, frames, ends }
    }

    /// How many images the run has.
    pub fn len(&self) -> u64 {
        self.ends.last().copied().unwrap_or(0)
    }

    /// The jobs with an image in `range` (each once, in order).
    pub fn jobs_in(&self, range: std::ops::Range<u64>) -> impl Iterator<Item = &'a Job> {
        let first = self.ends.partition_point(|&end| end <= range.start);
        let past = match range.is_empty() {
            true => first,
            false => self.ends.partition_point(|&end| end < range.end) + 1,
        };
        let jobs = self.jobs;
        (first..past).filter_map(move |j| jobs.get(j)?.as_ref().ok())
    }

    /// The `index`-th image of the run: its job's index, and the item or why there is none
    /// (the job could not be read, or its output pattern does not fit its frames).
    pub fn get(&self, index: u64) -> Option<(usize, Option<u32>, Result<Item, String>)> {
        let job_index = self.ends.partition_point(|&end| end <= index);
        let start = job_index.checked_sub(1).map_or(0, |j| self.ends[j]);
        let job = match self.jobs.get(job_index)? {
            Ok(job) => job,
            Err(e) => return Some((job_index, None, Err(e.to_string()))),
        };
        let frame = match job.frames.or(self.frames) {
            None => None,
            Some(range) => Some(range.start + u32::try_from(index - start).ok()?),
        };
        let item = expand_output(job, frame).map(|output| Item { job: job_index, frame, output });
        Some((job_index, frame, item))
    }
}

/// Where a job's output pattern does not fit its frames (`#` without frames, frames without
/// `#`): the words, found once for the job rather than at each of its frames.
pub fn pattern_error(job: &Job, frames: Option<Frames>) -> Option<String> {
    expand_output(job, job.frames.or(frames).map(|r| r.start)).err()
}

impl Items<'_> {}

/// Where two jobs would write one file, the words that say so: jobs whose outputs, filled in
/// with `#` runs standing for their frames, are the same path (lexically: `./` and `a/../`
/// alike), and whose frames overlap (or which have none). Every job of the list, whatever the
/// shard, so that every shard refuses the same list. Linear in the jobs (a map of their
/// outputs), never in their frames.
pub fn collision(jobs: &[Result<Job, JobError>], frames: Option<Frames>) -> Option<String> {
    let mut seen: std::collections::HashMap<PathBuf, (usize, Option<Frames>)> =
        std::collections::HashMap::new();
    for (index, job) in jobs.iter().enumerate() {
        let Ok(job) = job else { continue };
        if job.output == "-" {
            continue;
        }
        let range = job.frames.or(frames);
        // `#` runs kept as they are: the same template and overlapping frames, the same files.
        let template = job.output.replace("{name}", &safe_name(&job.scene));
        let joined = match &job.output_base {
            Some(base) => base.join(template),
            None => PathBuf::from(template),
        };
        let path = normal(&joined);
        let overlap = |a: Option<Frames>, b: Option<Frames>| match (a, b) {
            (Some(a), Some(b)) => a.start < b.end && b.start < a.end,
            _ => true,
        };
        if let Some(&(other, other_range)) = seen.get(&path) {
            if overlap(range, other_range) {
                let name = |i: usize| match &jobs[i] {
                    Ok(j) => format!("job[{i}] ({})", j.scene.display()),
                    Err(_) => format!("job[{i}]"),
                };
                return Some(format!(
                    "{} and {} both write {}: each image needs its own output (`{{name}}` is the scene's file stem, `#` the frame)",
                    name(other),
                    name(index),
                    joined.display()
                ));
            }
        }
        seen.insert(path, (index, range));
    }
    None
}

/// `path` with `.` dropped and `a/..` folded, as written (no file system look-up).
fn normal(path: &Path) -> PathBuf {
    use std::path::Component;
    let mut parts: Vec<Component> = Vec::new();
    for part in path.components() {
        match part {
            Component::CurDir => {}
            Component::ParentDir if matches!(parts.last(), Some(Component::Normal(_))) => {
                parts.pop();
            }
            other => parts.push(other),
        }
    }
    parts.iter().collect()
}

/// The `i`-th of `n` contiguous parts of `len` items (sizes differ by at most one), in 128-bit
/// arithmetic: any `i < n` of any size gives its own part, never an overflow.
pub fn shard_range(len: u64, i: u64, n: u64) -> std::ops::Range<u64> {
    let at = |k: u64| (u128::from(k) * u128::from(len) / u128::from(n.max(1))) as u64;
    at(i)..at(i + 1)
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
