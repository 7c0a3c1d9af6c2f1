//! `vkshade gallery` at a reduced size: it writes every figure and the index, the index links
//! only files that exist, and each figure's claim holds on its numbers.

use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::OnceLock;

use crate::common::cli::{scratch, vkshade};

const FIGURES: [&str; 24] = [
    "components",
    "lambert",
    "variants",
    "averaged_sphere",
    "mach_bands",
    "lost_highlight",
    "vectors",
    "shininess",
    "shininess_curve",
    "lights",
    "soften",
    "winding",
    "normals",
    "perspective",
    "orientation",
    "t_junction",
    "silhouette",
    "viewer",
    "coloured_light",
    "ambient_distance",
    "weighting",
    "corrugated",
    "filters",
    "normal_map",
];

/// (figure, number) -> value, from numbers.csv.
type Numbers = HashMap<(String, String), f64>;

/// The gallery rendered once for these tests (tiles of 48 pixels), and its numbers.
fn gallery() -> &'static (PathBuf, Numbers) {
    static ONCE: OnceLock<(PathBuf, Numbers)> = OnceLock::new();
    ONCE.get_or_init(|| {
        let dir = scratch("gallery");
        let run = vkshade(&["gallery", "--out", dir.to_str().unwrap(), "--tile", "48"]);
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        let stdout = String::from_utf8_lossy(&run.stdout);
        assert!(stdout.contains("24 figures"), "{stdout}");
        // Every claim of every figure holds (each is a measured, quantitative statement).
        let (held, total) = stdout
            .split(", ")
            .nth(1)
            .and_then(|t| t.split_once(" of "))
            .and_then(|(h, rest)| {
                Some((h.parse::<u32>().ok()?, rest.split(' ').next()?.parse::<u32>().ok()?))
            })
            .unwrap_or_else(|| panic!("no claim count in {stdout}"));
        assert_eq!(held, total, "claims that do not hold:\n{stdout}");
        assert!(total >= 58, "{stdout}");
        let csv = std::fs::read_to_string(dir.join("numbers.csv")).unwrap();
        let mut numbers = HashMap::new();
        for fields in vkshade_cli::bench::table::parse(&csv).into_iter().skip(1) {
            assert_eq!(fields.len(), 3, "{fields:?}");
            let value: f64 = fields[2].parse().unwrap();
            assert!(value.is_finite(), "{fields:?}");
            numbers.insert((fields[0].to_string(), fields[1].to_string()), value);
        }
        (dir, numbers)
    })
}

fn number(figure: &str, name: &str) -> f64 {
    let (_, numbers) = gallery();
    *numbers
        .get(&(figure.to_string(), name.to_string()))
        .unwrap_or_else(|| panic!("no number {figure}: {name}"))
}

/// Every `attribute="..."` value in `text`.
fn attribute_values<'a>(text: &'a str, attribute: &str) -> Vec<&'a str> {
    let key = format!("{attribute}=\"");
    text.match_indices(&key)
        .filter_map(|(i, _)| {
            let rest = &text[i + key.len()..];
            rest.find('"').map(|end| &rest[..end])
        })
        .collect()
}

#[test]
fn the_gallery_writes_every_figure_and_its_index_links_only_existing_files() {
    let (dir, _) = gallery();
    for figure in FIGURES {
        let sheet = image::open(dir.join(format!("{figure}.png")))
            .unwrap_or_else(|e| panic!("{figure}.png: {e}"));
        // A title, one row of 48-pixel tiles with labels at least.
        assert!(sheet.width() >= 48 && sheet.height() > 48 + 30, "{figure}");
    }
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    let sources = attribute_values(&html, "src");
    assert!(sources.len() >= FIGURES.len() + 2, "{sources:?}");
    for figure in FIGURES {
        assert!(sources.contains(&format!("{figure}.png").as_str()), "{figure} not in the index");
        assert!(html.contains(&format!("id=\"{figure}\"")));
    }
    let md = std::fs::read_to_string(dir.join("gallery.md")).unwrap();
    let md_links: Vec<&str> = md
        .match_indices("](")
        .filter_map(|(i, _)| md[i + 2..].find(')').map(|end| &md[i + 2..i + 2 + end]))
        .collect();
    assert_eq!(md_links.len(), sources.len());
    for link in sources.iter().chain(&md_links).chain(&attribute_values(&html, "href")) {
        assert!(!link.contains('/') && !link.contains(".."), "{link} leaves the folder");
        assert!(dir.join(link).is_file(), "the index links {link}, which does not exist");
    }
    // Every claim shown is marked, and all of them hold at this size too.
    assert!(!html.contains("does NOT hold"), "a claim does not hold:\n{html}");
    assert!(html.matches("(holds)").count() >= 20);
}

#[test]
fn each_figure_claim_holds_on_its_numbers() {
    // The lost highlight: Gouraud misses it, Phong finds the exact peak.
    let (g, p, t) = (
        number("lost_highlight", "peak gouraud"),
        number("lost_highlight", "peak phong"),
        number("lost_highlight", "peak exact"),
    );
    assert!(g < p - 0.2, "Gouraud peak {g}, Phong {p}");
    assert!((p - t).abs() < 0.02, "Phong peak {p}, exact {t}");
    // The roof's ridge normals differ with and without crease splitting; parametric and
    // implicit sphere normals agree.
    assert!(number("normals", "ridge normal angle degrees") > 10.0);
    assert!(number("normals", "rmse roof averaged vs creased") > 0.01);
    assert!(number("normals", "largest angle parametric vs implicit degrees") < 1e-3);
    assert!(
        number("normals", "mean luminance cube inward")
            < number("normals", "mean luminance cube outward")
    );
    // Screen-space and perspective-correct Gouraud differ on the receding plane.
    assert!(number("perspective", "rmse screen vs perspective") > 0.005);
    // The two diagonals differ under Gouraud and agree under Phong.
    assert!(number("orientation", "rmse gouraud diagonals") > 0.01);
    assert!(number("orientation", "rmse phong diagonals") < 1e-4);
    assert!(number("orientation", "centre spread rotating") > 0.01);
    // Mach bands: flat steps, Gouraud does not.
    assert!(
        number("mach_bands", "largest step flat")
            > 3.0 * number("mach_bands", "largest step gouraud")
    );
    // T-junctions: a seam, and a crack once the vertex is off the edge.
    assert!(
        number("t_junction", "seam jump t-junction")
            > number("t_junction", "seam jump fixed") + 0.02
    );
    assert!(number("t_junction", "crack pixels off the edge") > 0.0);
    assert_eq!(number("t_junction", "crack pixels fixed"), 0.0);
    // Shininess: Blinn with beta = 4 alpha is the closer match to Phong.
    assert!(
        number("shininess", "mean rmse blinn beta=4alpha vs phong")
            < number("shininess", "mean rmse blinn beta=alpha vs phong")
    );
    assert!(
        number("shininess", "highlight area phong alpha 200")
            < number("shininess", "highlight area phong alpha 1")
    );
    // Variants: Phong converges with tessellation and beats flat.
    assert!(number("variants", "rmse phong 24") < number("variants", "rmse phong 6"));
    assert!(number("variants", "rmse flat 24") > number("variants", "rmse phong 24"));
    // Attenuation: constant < linear < quadratic fall-off.
    let falloff = |k: &str| number("lights", &format!("near over far {k}"));
    assert!(falloff("constant [1, 0, 0]") < falloff("linear [0, 1, 0]"));
    assert!(falloff("linear [0, 1, 0]") < falloff("quadratic [0, 0, 1]"));
    // The silhouette: the coarse outline is not the exact one.
    assert!(number("silhouette", "coverage mismatch 10 segments") > 0.0);
    // Filtering a receding checker: each filter nearer the truth than the one before.
    assert!(number("filters", "trilinear RMSE") < number("filters", "nearest RMSE"));
    assert!(number("filters", "anisotropic-16 RMSE") < number("filters", "trilinear RMSE"));
    // The normal map: the GPU's studs are the reference's, and they are lit on one side.
    assert!(number("normal_map", "normal-mapped RMSE") < 0.01);
    assert!(number("normal_map", "flat twin RMSE") > 0.05);
    assert!(number("normal_map", "least stud rim difference") > 0.1);
}

/// Exposure: no figure's sheets clip a pixel (a channel above 1 shows as 1 and hides what it
/// should show); a figure would have to say so where clipping were its point, and none is.
#[test]
fn no_sheet_clips() {
    for figure in FIGURES {
        assert_eq!(number(figure, "clipped pixels in its sheets"), 0.0, "{figure} clips");
    }
}

#[test]
fn a_tile_size_out_of_range_is_refused_on_one_line() {
    let dir = scratch("gallery-bad");
    let run = vkshade(&["gallery", "--out", dir.to_str().unwrap(), "--tile", "8"]);
    assert!(!run.status.success());
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("--tile"), "{stderr}");
    assert!(!dir.join("index.html").exists());
}

/// The claims' own test, the whole matrix gallery.md carries (a gallery per sabotage): every
/// sabotage breaks a claim of each figure it aims at, and every claim is broken by one at
/// least (none could hold on a wrong renderer as well; docs/accuracy.md).
#[test]
fn every_sabotage_breaks_the_figures_it_aims_at() {
    let (dir, _) = gallery();
    let md = std::fs::read_to_string(dir.join("gallery.md")).unwrap();
    let table = md.split("| figure | claim |").nth(1).expect("gallery.md has the matrix");
    let mut lines = table.lines();
    let columns: Vec<String> = lines
        .next()
        .unwrap()
        .split('|')
        .map(|c| c.trim().to_string())
        .filter(|c| !c.is_empty())
        .collect();
    assert_eq!(columns.len(), 17, "{columns:?}");
    lines.next(); // |---|
                  // (figure, claim index in its figure) -> the sabotages that broke it.
    let mut rows: Vec<(String, usize, Vec<String>)> = Vec::new();
    for line in lines.take_while(|l| l.starts_with('|')) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let figure = cells[1].to_string();
        let index = rows.iter().filter(|r| r.0 == figure).count();
        let broken_by = columns
            .iter()
            .zip(&cells[3..])
            .filter(|(_, c)| **c == "x")
            .map(|(n, _)| n.clone())
            .collect();
        rows.push((figure, index, broken_by));
    }
    assert!(rows.len() >= 40, "{} claims in the matrix", rows.len());
    let aims: [(&str, &[&str]); 17] = [
        ("swapped-sign", &["components", "viewer", "ambient_distance", "vectors", "winding"]),
        ("no-specular", &["viewer", "shininess", "lost_highlight", "shininess_curve"]),
        ("no-attenuation", &["ambient_distance", "lights", "soften"]),
        ("attenuated-ambient", &["ambient_distance"]),
        ("screen-space", &["perspective", "mach_bands"]),
        ("gouraud-for-phong", &["variants", "lost_highlight", "shininess_curve", "normal_map"]),
        ("reversed-normals", &["variants", "ambient_distance"]),
        ("uniform-weighting", &["weighting", "averaged_sphere"]),
        ("phong-for-blinn", &["shininess", "vectors"]),
        ("no-spot-exponent", &["lights"]),
        ("beta-equals-alpha", &["shininess", "vectors"]),
        ("no-crease", &["normals"]),
        ("corner-sampling", &["silhouette", "t_junction", "winding"]),
        ("no-msaa", &["silhouette"]),
        ("reversed-winding", &["winding"]),
        ("nearest-texels", &["filters"]),
        ("flipped-green", &["normal_map"]),
    ];
    for (sabotage, figures) in aims {
        for figure in figures {
            assert!(
                rows.iter().any(|(f, _, by)| f == figure && by.iter().any(|b| b == sabotage)),
                "{sabotage} breaks no claim of {figure}"
            );
        }
    }
    let unbroken: Vec<String> =
        rows.iter().filter(|r| r.2.is_empty()).map(|(f, i, _)| format!("{f} {i}")).collect();
    let expected: [&str; 0] = [];
    assert_eq!(unbroken, expected, "the claims no sabotage breaks");
    assert!(md.contains(&format!("{} claims are broken by no sabotage.", expected.len())));
}

/// `vkshade gallery --sabotage NAME`: the gallery rendered wrong on purpose exits 1, naming
/// the claims that no longer hold (here the creased roof's).
#[test]
fn a_sabotaged_gallery_exits_one_naming_its_broken_claims() {
    let dir = scratch("gallery-no-crease");
    let run = vkshade(&[
        "gallery",
        "--out",
        dir.to_str().unwrap(),
        "--tile",
        "48",
        "--sabotage",
        "no-crease",
        "-q",
    ]);
    assert_eq!(run.status.code(), Some(1));
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(stdout.contains("does not hold: normals: crease splitting"), "{stdout}");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    assert!(stderr.contains("--sabotage no-crease"), "{stderr}");
}
