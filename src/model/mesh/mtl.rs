//! Wavefront MTL, read here (tobj 4.0.5 panics on a short colour line such as `Kd 1 2`): the
//! Phong coefficients an OBJ's `usemtl` groups take. `Ka`, `Kd`, `Ks`, `Ke` (three numbers
//! each, at least 0), `Ns` (the Phong exponent, at least 0) and `illum` as the MTL format
//! defines it: 0 the colour Kd unlit, 1 ambient and diffuse without specular, 2 the full
//! Phong model; other values take the nearest of these (3 to 10 are full models with ray
//! traced extras: 2), with a warning. A key the material leaves out takes the scene's default.
//! `map_Ka`, `map_Kd`, `map_Ks` and `map_Ns` are read (their files relative to the MTL's
//! folder, each once) and multiply k_a, k_d, k_s and alpha texel by texel, `map_d` cuts out,
//! `norm` (and `bump` / `map_bump`, which exporters write tangent-space normal maps to) is the
//! normal map, `-bm` scaling its x and y; `-clamp on` clamps; `-colorspace sRGB` (tinyobjloader's
//! extension; `linear`, the default, reads texels as stored) decodes a colour map's texels with
//! the sRGB transfer function; other options are read over with a warning. A `bump` whose image is grey (a height map, which vkshade does not render) is
//! left out with a warning. Every other statement (other maps, `d`, `Ni`, `Tf`...) is skipped.
//! Every error names the file and line.

use glam::DVec3;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::error::{Error, Result};
use crate::model::scene::Material;

use crate::model::texture::{MaterialMaps, Texture, TextureMap, Wrap};

/// The statements of texture maps that are read over (with one warning a file).
const MAPS: [&str; 3] = ["disp", "decal", "refl"];

/// The map statements that are sampled.
const SAMPLED: [&str; 8] =
    ["map_Ka", "map_Kd", "map_Ks", "map_Ns", "map_d", "norm", "bump", "map_bump"];

/// The options of a map statement and how many values each takes (the MTL format's list).
const MAP_OPTIONS: [(&str, usize); 13] = [
    ("-blendu", 1),
    ("-blendv", 1),
    ("-bm", 1),
    ("-boost", 1),
    ("-cc", 1),
    ("-clamp", 1),
    ("-colorspace", 1),
    ("-imfchan", 1),
    ("-mm", 2),
    ("-o", 3),
    ("-s", 3),
    ("-t", 3),
    ("-texres", 1),
];

/// One `newmtl` with its line, and what `illum` asked for.
#[derive(Clone, Debug, PartialEq)]
pub struct MtlMaterial {
    /// The name `usemtl` refers to.
    pub name: String,
    /// The Phong material it becomes (illum applied).
    pub material: Material,
    /// Its `map_Ka`, `map_Kd` and `map_Ks`; None without any.
    pub maps: Option<Arc<MaterialMaps>>,
}

/// The materials of an MTL file's bytes, and its warnings; `path` names it in messages.
pub fn parse(bytes: &[u8], path: &Path) -> Result<(Vec<MtlMaterial>, Vec<String>)> {
    let text = std::str::from_utf8(bytes)
        .map_err(|_| Error::input(path.display().to_string(), "not UTF-8 text"))?;
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut materials: Vec<(MtlMaterial, u8)> = Vec::new();
    let mut warnings = Vec::new();
    // Each image once, by what `map_files` keys it with (the budget counts the same images).
    let mut textures: Vec<(MapFile, Arc<Texture>)> = Vec::new();
    let folder = path.parent().unwrap_or(Path::new("."));
    // The first texture map's line and keyword, and how many there are.
    let mut maps: Option<(usize, String, usize)> = None;
    for (number, _, keyword, rest) in super::statements::statements(text) {
        let words: Vec<&str> = rest.split_whitespace().collect();
        let at =
            |message: String| Error::input(format!("{}:{}", path.display(), number + 1), message);
        if keyword == "newmtl" {
            let name = words.join(" ");
            if name.is_empty() {
                return Err(at("`newmtl` needs a name".into()));
            }
            if materials.iter().any(|(m, _)| m.name == name) {
                return Err(at(format!("material `{name}` is defined twice")));
            }
            materials.push((MtlMaterial { name, material: Material::default(), maps: None }, 2));
            continue;
        }
        if SAMPLED.contains(&keyword) {
            let Some((current, _)) = materials.last_mut() else {
                return Err(at(format!("`{keyword}` before any `newmtl`")));
            };
            let MapStatement { file, wrap, scale, srgb, ignored } =
                map_statement(&words).map_err(&at)?;
            let normal = matches!(keyword, "norm" | "bump" | "map_bump");
            if normal && srgb {
                return Err(at(format!(
                    "`{keyword}` `-colorspace sRGB`: a normal map's texels are directions, read as stored"
                )));
            }
            if let Some(option) = ignored {
                warnings.push(format!(
                    "{}:{}: `{keyword}` option `{option}` is not applied",
                    path.display(),
                    number + 1
                ));
            }
            let cut_out = keyword == "map_d";
            let key = MapFile::new(folder.join(file.replace('\\', "/")), srgb, cut_out);
            let texture = match textures.iter().find(|(k, _)| *k == key) {
                Some((_, texture)) => texture.clone(),
                None => {
                    let read = Texture::read(&key.path, key.srgb);
                    let texture = match cut_out {
                        true => read.and_then(|t| t.cut_out()),
                        false => read,
                    }
                    .map_err(|e| at(format!("{keyword} {file}: {e}")))?;
                    let texture = Arc::new(texture);
                    textures.push((key, texture.clone()));
                    texture
                }
            };
            if normal && texture.is_grey() {
                warnings.push(format!(
                    "{}:{}: `{keyword} {file}` is grey, a height map: not rendered (vkshade reads tangent-space normal maps)",
                    path.display(),
                    number + 1
                ));
                continue;
            }
            let maps = Arc::make_mut(current.maps.get_or_insert_with(Default::default));
            let slot = match keyword {
                "map_Ka" => &mut maps.ambient,
                "map_Kd" => &mut maps.diffuse,
                "map_Ks" => &mut maps.specular,
                "map_Ns" => &mut maps.shininess,
                "map_d" => &mut maps.dissolve,
                _ => {
                    maps.normal_scale = scale;
                    &mut maps.normal
                }
            };
            *slot = Some(TextureMap { texture, wrap });
            continue;
        }
        let known = ["Ka", "Kd", "Ks", "Ke", "Ns", "illum"];
        if MAPS.contains(&keyword) {
            maps.get_or_insert((number, keyword.to_string(), 0)).2 += 1;
            continue;
        }
        if !known.contains(&keyword) {
            continue;
        }
        let Some((current, illum)) = materials.last_mut() else {
            return Err(at(format!("`{keyword}` before any `newmtl`")));
        };
        let numbers = |count: usize| -> Result<Vec<f64>> {
            if words.len() != count {
                return Err(at(format!(
                    "`{keyword}` needs {count} number{}, found {}",
                    if count == 1 { "" } else { "s" },
                    words.len()
                )));
            }
            words
                .iter()
                .map(|w| {
                    w.parse::<f64>()
                        .ok()
                        .filter(|v| v.is_finite() && *v >= 0.0 && *v <= 1e18)
                        .ok_or_else(|| {
                            at(format!("`{keyword}`: `{w}` is not a finite number of at least 0"))
                        })
                })
                .collect()
        };
        let m = &mut current.material;
        match keyword {
            "Ka" | "Kd" | "Ks" | "Ke" => {
                let v = numbers(3)?;
                let colour = DVec3::new(v[0], v[1], v[2]);
                match keyword {
                    "Ka" => m.ambient = colour,
                    "Kd" => m.diffuse = colour,
                    "Ks" => m.specular = colour,
                    _ => m.emission = colour,
                }
            }
            "Ns" => {
                let alpha = numbers(1)?[0];
                // Blinn's exponent is 4 alpha (no MTL keyword gives it), which must stay
                // within the bound every scene number keeps.
                if 4.0 * alpha > 1e18 {
                    return Err(at(format!(
                        "`Ns` is the Phong exponent: at most 2.5e17 (Blinn's exponent is 4 x Ns, which must stay within 1e18), found {alpha:e}"
                    )));
                }
                m.shininess = alpha;
            }
            _ => {
                let v = numbers(1)?[0];
                if v.fract() != 0.0 || v > 10.0 {
                    return Err(at(format!("`illum` is an integer from 0 to 10, found {v}")));
                }
                *illum = match v as u8 {
                    n @ 0..=2 => n,
                    n => {
                        warnings.push(format!(
                            "{}:{}: illum {n} is rendered as illum 2 (the full Phong model)",
                            path.display(),
                            number + 1
                        ));
                        2
                    }
                };
            }
        }
    }
    if let Some((number, keyword, count)) = maps {
        warnings.push(format!(
            "{}:{}: {count} texture map{} (the first `{keyword}`) not rendered: vkshade samples map_Ka, map_Kd, map_Ks, map_Ns, map_d and norm (bump) only",
            path.display(),
            number + 1,
            if count == 1 { "" } else { "s" }
        ));
    }
    Ok((
        materials
            .into_iter()
            .map(|(mut m, illum)| {
                let mat = &mut m.material;
                match illum {
                    // The colour Kd, whatever the lights: emitted, nothing reflected.
                    0 => {
                        *mat = Material {
                            ambient: DVec3::ZERO,
                            diffuse: DVec3::ZERO,
                            specular: DVec3::ZERO,
                            shininess: mat.shininess,
                            blinn_shininess: None,
                            emission: mat.diffuse,
                        };
                        // Nothing reflected: no map multiplies anything.
                        m.maps = None;
                    }
                    1 => mat.specular = DVec3::ZERO,
                    _ => {}
                }
                m
            })
            .collect(),
        warnings,
    ))
}

/// The image files of an OBJ's or MTL's sampled maps, each once, and whether one of them is a
/// normal map: what the memory budget sizes (the images from their headers, the tangents of a
/// normal-mapped mesh) without reading the images.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MapFiles {
    /// The images, in the order they are first named: each file with how it is decoded, a
    /// file named both as sRGB and as stored (or also as a cut-out, `map_d`, an image of its
    /// own) once for each.
    pub files: Vec<MapFile>,
    /// Some map is a normal map (`norm`, `bump`, `map_bump`).
    pub normal_mapped: bool,
    /// The kinds of map named, a bit each as `MaterialMaps::bits` has them (1 `map_Ka`, 2
    /// `map_Kd`, 4 `map_Ks`, 8 `map_Ns`, 16 `map_d`, 32 a normal map).
    pub slots: u32,
}

/// One image a map statement makes of a file.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct MapFile {
    /// The image file.
    pub path: PathBuf,
    /// `-colorspace sRGB`.
    pub srgb: bool,
    /// A cut-out (`map_d`): its alpha (or red) as every channel.
    pub cut_out: bool,
}

impl MapFile {
    /// The image `path` makes read as sRGB or as stored, or as a cut-out (which reads the
    /// values as stored whatever `srgb` says).
    pub fn new(path: PathBuf, srgb: bool, cut_out: bool) -> MapFile {
        MapFile { path, srgb: srgb && !cut_out, cut_out }
    }
}

impl MapFiles {
    /// Adds `file` where it is not there yet (`seen` holds the images there).
    pub(crate) fn add(&mut self, file: MapFile, seen: &mut std::collections::HashSet<MapFile>) {
        if !seen.contains(&file) {
            seen.insert(file.clone());
            self.files.push(file);
        }
    }
}

/// The image files an MTL's sampled maps name (relative to its folder), without reading them:
/// what the memory budget sizes from their headers. Lines it cannot read are left to `parse`.
pub fn map_files(bytes: &[u8], path: &Path) -> MapFiles {
    let mut found = MapFiles::default();
    let Ok(text) = std::str::from_utf8(bytes) else { return found };
    let folder = path.parent().unwrap_or(Path::new("."));
    let mut seen = std::collections::HashSet::new();
    for (_, _, keyword, rest) in super::statements::statements(text) {
        if !SAMPLED.contains(&keyword) {
            continue;
        }
        let words: Vec<&str> = rest.split_whitespace().collect();
        if let Ok(m) = map_statement(&words) {
            found.normal_mapped |= matches!(keyword, "norm" | "bump" | "map_bump");
            found.slots |= match keyword {
                "map_Ka" => 1,
                "map_Kd" => 2,
                "map_Ks" => 4,
                "map_Ns" => 8,
                "map_d" => 16,
                _ => 32,
            };
            let path = folder.join(m.file.replace('\\', "/"));
            found.add(MapFile::new(path, m.srgb, keyword == "map_d"), &mut seen);
        }
    }
    found
}

/// What a map statement says.
struct MapStatement<'a> {
    file: String,
    /// `-clamp on`: clamped; else repeated.
    wrap: Wrap,
    /// `-bm` (1 without).
    scale: f64,
    /// `-colorspace sRGB`: the texels are sRGB-encoded.
    srgb: bool,
    /// The first option read over that changes what is sampled (`-o`, `-s`..., said as a
    /// warning), if any.
    ignored: Option<&'a str>,
}

fn map_statement<'a>(words: &[&'a str]) -> std::result::Result<MapStatement<'a>, String> {
    let (mut at, mut wrap, mut scale, mut ignored) = (0, Wrap::Repeat, 1.0, None);
    let mut srgb = false;
    while let Some(&word) = words.get(at) {
        let Some(&(option, count)) = MAP_OPTIONS.iter().find(|(o, _)| *o == word) else { break };
        // `-o`, `-s` and `-t` take one to three numbers.
        let mut values = 0;
        while values < count
            && words.get(at + 1 + values).is_some_and(|w| {
                w.parse::<f64>().is_ok()
                    || matches!(*w, "on" | "off")
                    || matches!(option, "-imfchan" | "-colorspace")
            })
        {
            values += 1;
        }
        if values == 0 {
            return Err(format!("map option `{option}` needs a value"));
        }
        let taken = &words[at + 1..at + 1 + values];
        match option {
            "-clamp" => wrap = if taken[0] == "on" { Wrap::Clamp } else { Wrap::Repeat },
            "-o" if taken.iter().all(|w| w.parse::<f64>() == Ok(0.0)) => {}
            "-s" if taken.iter().all(|w| w.parse::<f64>() == Ok(1.0)) => {}
            "-bm" => {
                scale = taken[0]
                    .parse::<f64>()
                    .ok()
                    .filter(|s| s.is_finite() && s.abs() <= 1e6)
                    .ok_or_else(|| format!("`-bm {}`: expected a finite number", taken[0]))?;
            }
            "-colorspace" => {
                srgb = match taken[0] {
                    w if w.eq_ignore_ascii_case("srgb") => true,
                    w if w.eq_ignore_ascii_case("linear") => false,
                    w => return Err(format!("`-colorspace {w}`: expected sRGB or linear")),
                };
            }
            "-blendu" | "-blendv" | "-texres" => {}
            _ => ignored = ignored.or(Some(option)),
        }
        at += 1 + values;
    }
    let file = words[at.min(words.len())..].join(" ");
    if file.is_empty() {
        return Err("a map needs a file name".to_string());
    }
    Ok(MapStatement { file, wrap, scale, srgb, ignored })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn materials_read_with_illum_applied() {
        let text = "# two\nnewmtl red\nKa 0.1 0 0\nKd 0.8 0.1 0.1\nKs 0.5 0.5 0.5\nNs 32\nillum 2\n\
                    newmtl matte\nKd 0 0.5 0\nKs 1 1 1\nillum 1\nnewmtl glow\nKd 0.2 0.3 0.4\nillum 0\n\
                    newmtl glass\nKd 1 1 1\nillum 7\ndisp tex.png\nd 0.5\n";
        let (materials, warnings) = parse(text.as_bytes(), Path::new("a.mtl")).unwrap();
        assert_eq!(materials.len(), 4);
        let red = &materials[0].material;
        assert_eq!(red.ambient, DVec3::new(0.1, 0.0, 0.0));
        assert_eq!(red.diffuse, DVec3::new(0.8, 0.1, 0.1));
        assert_eq!(red.shininess, 32.0);
        assert_eq!(materials[1].material.specular, DVec3::ZERO);
        let glow = &materials[2].material;
        assert_eq!(glow.emission, DVec3::new(0.2, 0.3, 0.4));
        assert_eq!(glow.diffuse + glow.ambient + glow.specular, DVec3::ZERO);
        assert_eq!(warnings.len(), 2);
        assert!(warnings[0].contains("a.mtl:17: illum 7"), "{warnings:?}");
        assert!(
            warnings[1].contains("a.mtl:18: 1 texture map (the first `disp`) not rendered"),
            "{warnings:?}"
        );
    }

    #[test]
    fn colorspace_decodes_a_map_and_each_image_is_made_once() {
        let dir =
            std::env::temp_dir().join(format!("vkshade-mtl-colorspace-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        image::RgbaImage::from_pixel(2, 1, image::Rgba([128, 64, 32, 200]))
            .save(dir.join("t.png"))
            .unwrap();
        let text = "newmtl a\nmap_Kd -colorspace sRGB t.png\nmap_Ka t.png\n\
                    map_Ks -colorspace linear t.png\nmap_d -colorspace SRGB t.png\n\
                    newmtl b\nmap_d t.png\nmap_Kd -colorspace srgb t.png\n";
        let path = dir.join("a.mtl");
        let (materials, warnings) = parse(text.as_bytes(), &path).unwrap();
        assert!(warnings.is_empty(), "{warnings:?}");
        let maps = |i: usize| materials[i].maps.clone().unwrap();
        let (a, b) = (maps(0), maps(1));
        let texture = |m: &Option<TextureMap>| m.as_ref().unwrap().texture.clone();
        assert!(texture(&a.diffuse).srgb && !texture(&a.ambient).srgb);
        assert!(!texture(&a.specular).srgb && !texture(&a.dissolve).srgb);
        // One image for each way the file is read: as stored, sRGB, the cut-out.
        assert!(Arc::ptr_eq(&texture(&a.ambient), &texture(&a.specular)));
        assert!(Arc::ptr_eq(&texture(&a.diffuse), &texture(&b.diffuse)));
        assert!(Arc::ptr_eq(&texture(&a.dissolve), &texture(&b.dissolve)));
        assert!(!Arc::ptr_eq(&texture(&a.diffuse), &texture(&a.ambient)));
        let t = dir.join("t.png");
        let files = map_files(text.as_bytes(), &path).files;
        assert_eq!(
            files,
            [
                MapFile::new(t.clone(), true, false),
                MapFile::new(t.clone(), false, false),
                MapFile::new(t.clone(), false, true)
            ]
        );
        for (text, expected) in [
            (
                "newmtl a\nmap_Kd -colorspace rgb t.png\n",
                "a.mtl:2: `-colorspace rgb`: expected sRGB or linear",
            ),
            (
                "newmtl a\nnorm -colorspace sRGB t.png\n",
                "a.mtl:2: `norm` `-colorspace sRGB`: a normal map's texels are directions",
            ),
            ("newmtl a\nmap_Kd -colorspace\n", "a.mtl:2: map option `-colorspace` needs a value"),
        ] {
            let error = parse(text.as_bytes(), &path).unwrap_err().to_string();
            assert!(error.contains(expected), "{text:?}: {error}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn malformed_lines_name_the_file_and_line() {
        for (text, expected) in [
            ("newmtl a\nKd 1 2\n", "a.mtl:2: `Kd` needs 3 numbers, found 2"),
            ("Kd 1 1 1\n", "a.mtl:1: `Kd` before any `newmtl`"),
            ("newmtl a\nNs nan\n", "a.mtl:2: `Ns`: `nan` is not a finite number"),
            ("newmtl a\nKs -1 0 0\n", "a.mtl:2: `Ks`: `-1`"),
            ("newmtl a\nNs 3e17\n", "a.mtl:2: `Ns` is the Phong exponent: at most 2.5e17"),
            ("newmtl a\nillum 2.5\n", "a.mtl:2: `illum` is an integer"),
            ("newmtl a\nnewmtl a\n", "a.mtl:2: material `a` is defined twice"),
            ("newmtl\n", "a.mtl:1: `newmtl` needs a name"),
        ] {
            let error = parse(text.as_bytes(), Path::new("a.mtl")).unwrap_err().to_string();
            assert!(error.contains(expected), "{text:?}: {error}");
        }
    }
}
