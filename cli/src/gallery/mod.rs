//! `vkshade gallery`: every phenomenon of classic shading, rendered, measured and explained.
//!
//! Each figure is a labelled contact sheet (PNG) of small renders, with the numbers that go
//! with it and the claims those numbers support (each checked here, and shown as holding or
//! not). `write` puts the sheets, `index.html`, `gallery.md` and `numbers.csv` in a folder.
//! Scenes are built in code or from TOML text, so the gallery needs no file of its own.

mod figures;
mod sheet;

use std::fmt::Write as _;
use std::path::Path;

use vkshade::error::{Error, Result};
use vkshade::gpu::renderer::Renderer;

pub use sheet::{Sheet, Tile};

/// The number every figure carries: the pixels its sheets clip (a channel above 1), which
/// must be none unless the figure says clipping is its point.
pub const CLIPPED: &str = "clipped pixels in its sheets";

/// One number of a figure, by name (the tests and `numbers.csv` use the names).
#[derive(Clone, Debug, PartialEq)]
pub struct Number {
    pub name: String,
    pub value: f64,
}

/// A statement the figure's numbers support, and whether they did this time.
#[derive(Clone, Debug, PartialEq)]
pub struct Claim {
    pub text: String,
    pub holds: bool,
}

#[derive(Clone, Debug)]
pub struct Figure {
    /// The file name stem: `NAME.png` (and `NAME_profile.png` where there is a plot).
    pub name: &'static str,
    pub title: &'static str,
    /// A few lines of explanation.
    pub text: &'static str,
    /// Every image this figure wrote, file names in the output folder.
    pub files: Vec<String>,
    pub numbers: Vec<Number>,
    pub claims: Vec<Claim>,
}

impl Figure {
    pub fn number(&self, name: &str) -> Option<f64> {
        self.numbers.iter().find(|n| n.name == name).map(|n| n.value)
    }
}

#[derive(Clone, Debug)]
pub struct Gallery {
    pub figures: Vec<Figure>,
    /// The device and machine it was rendered on.
    pub machine: String,
    pub tile: u32,
    /// The claims' own test: what each sabotage broke (empty for a sabotaged run).
    pub matrix: Vec<Broken>,
}

/// A deliberately wrong renderer, for checking that the claims can fail: each changes what
/// the gallery asks for before it is rendered (or, for the normals the figures compute
/// themselves, how they are computed). `vkshade gallery --sabotage NAME`; every run of the
/// gallery tries them all for its matrix (`Gallery::matrix`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sabotage {
    /// Render as asked.
    None,
    /// A swapped sign: every light comes from the opposite side (point and spot positions
    /// mirrored through the origin, directions reversed).
    SwappedSign,
    /// A missing term: no specular.
    NoSpecular,
    /// Another missing term: no distance attenuation (every light's a, b, c = 1, 0, 0).
    NoAttenuation,
    /// The ambient term put inside the attenuation: each point and spot light's ambient part
    /// divided by a + b d + c d^2, d its distance to the object's origin (once an object: the
    /// scene cannot say more, and it is enough to move an ambient that must not move).
    AttenuatedAmbient,
    /// Screen-space interpolation where perspective-correct is asked.
    ScreenSpace,
    /// Gouraud shading where Phong is asked.
    GouraudForPhong,
    /// Every vertex normal pointing the other way (inwards).
    ReversedNormals,
    /// Vertex normals as the plain sum of the face normals, whatever weighting is asked.
    UniformWeighting,
    /// Phong's (v.r)^alpha where Blinn's (n.h)^beta is asked.
    PhongForBlinn,
    /// No spot exponent: every spot light's cone lit evenly (exponent 0).
    NoSpotExponent,
    /// Blinn's beta taken as alpha, not 4 alpha (every material's blinn_shininess = shininess).
    BetaEqualsAlpha,
    /// No crease splitting: normals averaged across every edge, whatever crease angle is asked.
    NoCrease,
    /// Pixels sampled at their corners, not their centres: the image half a pixel off (the
    /// camera turned by half a pixel right and down).
    CornerSampling,
    /// The sample count ignored: MSAA asked, one sample a pixel drawn.
    NoMsaa,
    /// The winding read the other way: every object's `front_face` reversed.
    ReversedWinding,
    /// The texture filter ignored: the nearest texel, whatever filter is asked.
    NearestTexels,
    /// A normal map's green channel read the other way (g = 255 - g: v down the image, the
    /// DirectX convention, where OpenGL's and MikkTSpace's v is up).
    FlippedGreen,
}

impl Sabotage {
    /// Every sabotage (not `None`), in the matrix's order.
    pub const ALL: [Sabotage; 17] = [
        Sabotage::SwappedSign,
        Sabotage::NoSpecular,
        Sabotage::NoAttenuation,
        Sabotage::AttenuatedAmbient,
        Sabotage::ScreenSpace,
        Sabotage::GouraudForPhong,
        Sabotage::ReversedNormals,
        Sabotage::UniformWeighting,
        Sabotage::PhongForBlinn,
        Sabotage::NoSpotExponent,
        Sabotage::BetaEqualsAlpha,
        Sabotage::NoCrease,
        Sabotage::CornerSampling,
        Sabotage::NoMsaa,
        Sabotage::ReversedWinding,
        Sabotage::NearestTexels,
        Sabotage::FlippedGreen,
    ];

    /// The name `--sabotage` takes.
    pub fn name(self) -> &'static str {
        match self {
            Sabotage::None => "none",
            Sabotage::SwappedSign => "swapped-sign",
            Sabotage::NoSpecular => "no-specular",
            Sabotage::NoAttenuation => "no-attenuation",
            Sabotage::AttenuatedAmbient => "attenuated-ambient",
            Sabotage::ScreenSpace => "screen-space",
            Sabotage::GouraudForPhong => "gouraud-for-phong",
            Sabotage::ReversedNormals => "reversed-normals",
            Sabotage::UniformWeighting => "uniform-weighting",
            Sabotage::PhongForBlinn => "phong-for-blinn",
            Sabotage::NoSpotExponent => "no-spot-exponent",
            Sabotage::BetaEqualsAlpha => "beta-equals-alpha",
            Sabotage::NoCrease => "no-crease",
            Sabotage::CornerSampling => "corner-sampling",
            Sabotage::NoMsaa => "no-msaa",
            Sabotage::ReversedWinding => "reversed-winding",
            Sabotage::NearestTexels => "nearest-texels",
            Sabotage::FlippedGreen => "flipped-green",
        }
    }

    /// The sabotage of that name.
    pub fn from_name(name: &str) -> Option<Sabotage> {
        Sabotage::ALL.into_iter().find(|s| s.name() == name)
    }
}

/// What one sabotage broke: the claims, as (figure name, index of the claim in its figure),
/// that hold as asked and not under the sabotage.
#[derive(Clone, Debug, PartialEq)]
pub struct Broken {
    pub sabotage: Sabotage,
    pub claims: Vec<(&'static str, usize)>,
}

/// Renders every figure with tiles of `tile` x `tile` pixels into `dir` (created if needed),
/// then every figure again under each sabotage (their sheets in a scratch folder, removed) for
/// the matrix, then writes the index pages and the numbers.
pub fn run(
    renderer: &mut Renderer,
    dir: &Path,
    tile: u32,
    progress: &mut dyn FnMut(usize, usize, &str),
) -> Result<Gallery> {
    let total = 1 + Sabotage::ALL.len();
    let mut gallery = figures_of(renderer, dir, tile, Sabotage::None, &mut |_, _, name| {
        progress(0, total, name)
    })?;
    let scratch = dir.join(".sabotaged");
    let mut matrix = Vec::with_capacity(Sabotage::ALL.len());
    for (k, sabotage) in Sabotage::ALL.into_iter().enumerate() {
        progress(k + 1, total, sabotage.name());
        let sabotaged = figures_of(renderer, &scratch, tile, sabotage, &mut |_, _, _| {});
        let sabotaged = match sabotaged {
            Ok(s) => s,
            Err(e) => {
                let _ = std::fs::remove_dir_all(&scratch);
                return Err(e);
            }
        };
        let mut claims = Vec::new();
        for (asked, changed) in gallery.figures.iter().zip(&sabotaged.figures) {
            for (i, (a, c)) in asked.claims.iter().zip(&changed.claims).enumerate() {
                if a.holds && !c.holds {
                    claims.push((asked.name, i));
                }
            }
        }
        matrix.push(Broken { sabotage, claims });
    }
    let _ = std::fs::remove_dir_all(&scratch);
    progress(total, total, "index");
    gallery.matrix = matrix;
    write_pages(&gallery, dir)?;
    Ok(gallery)
}

/// `run` with the renders changed by `sabotage` (`vkshade gallery --sabotage`): the figures and
/// pages, no matrix.
pub fn run_with(
    renderer: &mut Renderer,
    dir: &Path,
    tile: u32,
    sabotage: Sabotage,
    progress: &mut dyn FnMut(usize, usize, &str),
) -> Result<Gallery> {
    let gallery = figures_of(renderer, dir, tile, sabotage, progress)?;
    write_pages(&gallery, dir)?;
    Ok(gallery)
}

/// Every figure, rendered under `sabotage`, its sheets written into `dir`.
fn figures_of(
    renderer: &mut Renderer,
    dir: &Path,
    tile: u32,
    sabotage: Sabotage,
    progress: &mut dyn FnMut(usize, usize, &str),
) -> Result<Gallery> {
    if !(32..=1024).contains(&tile) {
        return Err(Error::input("--tile", format!("{tile} is outside 32..=1024")));
    }
    crate::bench::draw::load_font()?;
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let list = figures::all();
    let mut done = Vec::with_capacity(list.len());
    let mut ctx = figures::Ctx { renderer, tile, dir, sabotage, clipped: 0 };
    for (i, (name, make)) in list.iter().enumerate() {
        progress(i, list.len(), name);
        ctx.clipped = 0;
        let mut figure = make(&mut ctx)?;
        figure.numbers.push(Number { name: CLIPPED.into(), value: ctx.clipped as f64 });
        done.push(figure);
    }
    progress(list.len(), list.len(), "index");
    let m = vkshade::tools::bench::Machine::of(ctx.renderer);
    Ok(Gallery {
        figures: done,
        machine: format!("{} ({}), {}; {} ({} cores)", m.device, m.driver, m.api, m.cpu, m.cores),
        tile,
        matrix: Vec::new(),
    })
}

/// gallery.md's matrix: a row per claim, a column per sabotage, x where it broke the claim.
fn matrix_markdown(gallery: &Gallery) -> String {
    let mut md = String::from(
        "## The claims' own test: which sabotage breaks which claim

Each column is a deliberately wrong renderer (`vkshade gallery --sabotage NAME`); x: the claim holds as asked and not under it. A claim no column breaks could hold on a wrong renderer too.

| figure | claim |",
    );
    for b in &gallery.matrix {
        let _ = write!(md, " {} |", b.sabotage.name());
    }
    md.push_str(
        "
|---|---|",
    );
    md.push_str(&"---|".repeat(gallery.matrix.len()));
    md.push('\n');
    let mut unbroken = 0;
    for f in &gallery.figures {
        for (i, c) in f.claims.iter().enumerate() {
            let text: String = c.text.chars().take(70).collect();
            let ellipsis = if c.text.chars().count() > 70 { "..." } else { "" };
            let _ = write!(md, "| {} | {}{ellipsis} |", f.name, text.replace('|', "/"));
            let mut any = false;
            for b in &gallery.matrix {
                let hit = b.claims.contains(&(f.name, i));
                any |= hit;
                md.push_str(if hit { " x |" } else { " |" });
            }
            unbroken += usize::from(!any);
            md.push('\n');
        }
    }
    let _ = writeln!(md, "\n{unbroken} claims are broken by no sabotage.\n");
    md
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}

fn format_value(v: f64) -> String {
    if v == 0.0 || (1e-3..1e5).contains(&v.abs()) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{v:.3e}")
    }
}

/// `index.html`, `gallery.md` and `numbers.csv`.
pub fn write_pages(gallery: &Gallery, dir: &Path) -> Result<()> {
    let mut html = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>vkshade: the shading gallery</title>\n<style>body{font-family:sans-serif;max-width:70em;margin:auto;padding:1em;background:#fafafa}img{max-width:100%;border:1px solid #ccc}table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 8px;text-align:left}.no{color:#b00}.yes{color:#070}</style>\n</head>\n<body>\n<h1>The shading gallery</h1>\n",
    );
    let _ = writeln!(
        html,
        "<p>Rendered by <code>vkshade gallery</code> on {}, tiles of {t}x{t} pixels. Each number is measured on the images shown or, for the angles of normals and vectors (the roof, the weighting, the averaged sphere, the corrugated surface, the vectors' diagram), on the meshes and scenes they are rendered from; most claims compare an image with the equation's own prediction in f64, and each claim below a figure is checked against its numbers, and the matrix at the end shows which deliberately wrong renderer breaks which claim.</p>",
        html_escape(&gallery.machine),
        t = gallery.tile
    );
    let mut md = format!(
        "# The shading gallery\n\nRendered by `vkshade gallery` on {}, tiles of {t}x{t} pixels. Each number is measured on the images shown or, for the angles of normals and vectors (the roof, the weighting, the averaged sphere, the corrugated surface, the vectors' diagram), on the meshes and scenes they are rendered from; most claims compare an image with the equation's own prediction in f64, and each claim below a figure is checked against its numbers, and the matrix at the end shows which deliberately wrong renderer breaks which claim.\n\n",
        gallery.machine,
        t = gallery.tile
    );
    let mut numbers = vec![["figure", "number", "value"].map(String::from)];
    for f in &gallery.figures {
        let _ = writeln!(html, "<h2 id=\"{}\">{}</h2>", f.name, html_escape(f.title));
        let _ = writeln!(md, "## {}\n", f.title);
        for file in &f.files {
            let _ = writeln!(html, "<p><img src=\"{file}\" alt=\"{}\"></p>", html_escape(f.title));
            let _ = writeln!(md, "![{}]({file})\n", f.title);
        }
        let _ = writeln!(html, "<p>{}</p>", html_escape(f.text));
        let _ = writeln!(md, "{}\n", f.text);
        html.push_str("<ul>\n");
        for c in &f.claims {
            let (class, mark) = if c.holds { ("yes", "holds") } else { ("no", "does NOT hold") };
            let _ = writeln!(
                html,
                "<li class=\"{class}\">{} <b>({mark})</b></li>",
                html_escape(&c.text)
            );
            let _ = writeln!(md, "- {} **({mark})**", c.text);
        }
        html.push_str("</ul>\n<table><tr><th>number</th><th>value</th></tr>\n");
        md.push_str("\n| number | value |\n|---|---|\n");
        for n in &f.numbers {
            let v = format_value(n.value);
            let _ = writeln!(html, "<tr><td>{}</td><td>{v}</td></tr>", html_escape(&n.name));
            let _ = writeln!(md, "| {} | {v} |", n.name);
            numbers.push([f.name.to_string(), n.name.clone(), format!("{:e}", n.value)]);
        }
        html.push_str("</table>\n");
        md.push('\n');
    }
    if !gallery.matrix.is_empty() {
        md.push_str(&matrix_markdown(gallery));
    }
    html.push_str("</body>\n</html>\n");
    let csv = crate::bench::table::records(numbers);
    for (name, text) in [("index.html", html), ("gallery.md", md), ("numbers.csv", csv)] {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|e| Error::io(&path, e))?;
    }
    Ok(())
}
