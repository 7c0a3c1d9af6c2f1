//! The memory budget: what a render will take, estimated before anything large is allocated,
//! so that a scene that does not fit is refused with a line naming its biggest part instead
//! of running the machine out of memory.
//!
//! The estimate is the sum of
//! - the Vulkan instance, device and driver: `BASE_BYTES`;
//! - each distinct mesh (objects of one mesh key share theirs, and an OBJ is read once): its
//!   triangles (counted from the shape's parameters, or from the OBJ's face lines without
//!   building anything) times `BYTES_PER_TRIANGLE` (CPU topology, corner normals, the indexed
//!   mesh, its staging copy and the device buffers, at their peak), and for an OBJ
//!   `OBJ_BYTES_PER_TRIANGLE` more and twice its file's size (its text and the checked copy
//!   the reader parses);
//! - where some mesh has vertex colours (an OBJ whose first `v` line has six numbers, or a
//!   mesh built in code with colours), every mesh's colour streams: `COLOR_BYTES_PER_TRIANGLE`
//!   a triangle of each distinct mesh (the upload gives every mesh of it the streams);
//! - each distinct texture image (an object's scene maps, and the maps its OBJ's MTL files
//!   name, sized from the image files' headers): `TEXTURE_BYTES_PER_TEXEL` a texel;
//! - texture coordinates where a mesh has sampled maps, `UV_BYTES_PER_TRIANGLE`, and the
//!   tangent frame of a normal map, `TANGENT_BYTES_PER_TRIANGLE`;
//! - each object beyond its mesh: `BYTES_PER_OBJECT`;
//! - the targets: per pixel, `samples` x (colour + 4 bytes of depth), a resolve target with
//!   MSAA, the readback buffer (none where the host reads the target in place), the host
//!   image and its encoding (PNG: one more copy, EXR: two),
//!   and 24 bytes more for a depth readback;
//! - the shadow maps: 4 bytes a texel, one layer for a directional or spot light, six for a
//!   point light.
//!
//! The constants were measured on lavapipe (peak resident set size against triangles and
//! pixels); `tests/budget.rs` checks them against the measured RSS of real renders.

use super::options::Readback;
use crate::error::{Error, Result};
use crate::model::scene::{shape_triangle_count, Geometry, LightKind, Scene, ShadingModel};
use crate::model::settings::{ColorFormat, RenderSettings};

/// What the instance, device and driver take before the scene's own memory (measured: 86 MB).
pub const BASE_BYTES: u64 = 96 << 20;
/// Peak bytes per triangle of a shape with vertex normals (Gouraud, Phong; measured: 106 to
/// 109 for spheres of 0.6M and 1M triangles, the meshes written into the device buffers in
/// place).
pub const BYTES_PER_TRIANGLE: u64 = 136;
/// Peak bytes per triangle of a shape for flat shading alone, which builds no vertex normals
/// but its own layout (`gpu::provoking`) and, for dense meshes, the corners of per-fragment
/// evaluation (measured: 145 to 160).
pub const BYTES_PER_FLAT_TRIANGLE: u64 = 192;
/// What an OBJ's triangle takes beyond a shape's: the reader's arrays and the corner topology
/// welded from them (measured with the text's copies: 195 to 223 bytes a triangle in all).
pub const OBJ_BYTES_PER_TRIANGLE: u64 = 96;
/// What vertex colours add to a triangle at the peak beyond the file's larger text (counted by
/// its size): measured 8 to 15 bytes for a grid of 401k triangles coloured a vertex line each
/// (the colours gathered a position). Where every corner is a seam (each triangle its own three
/// vertex lines and colour: the corners' path) it was about 60, but such a file's text is three
/// times as long, and the estimate of it then 1.7 times the measured peak.
pub const COLOR_BYTES_PER_TRIANGLE: u64 = 16;
/// Peak bytes per texel of a texture map's image (level 0): the decoded image, its mip chain
/// (a third more) kept on the host, the staging copy and the device image with their levels
/// (measured: 14.8 for a 4096 x 4096 PNG on lavapipe, 249 MB beside the same scene without).
pub const TEXTURE_BYTES_PER_TEXEL: u64 = 24;
/// What texture coordinates add to a triangle of a mesh with sampled maps: the host's and the
/// upload's coordinate streams (measured on lavapipe, a sphere with a diffuse map against the
/// same without: 38 to 58 bytes for 0.26M to 1M triangles, 97 at 2.1M where the sphere without
/// took less than its share; with `BYTES_PER_TRIANGLE`, 1.3 times the whole at 2.1M).
pub const UV_BYTES_PER_TRIANGLE: u64 = 64;
/// What a normal map adds to a triangle beyond its coordinates, where some variant has vertex
/// normals: MikkTSpace's working arrays (a frame, a group and a neighbour list a corner: the
/// peak) and the tangent stream (measured on lavapipe, a sphere with a normal map against the
/// same with a diffuse map: 259 to 279 bytes for 0.26M to 2.1M triangles).
pub const TANGENT_BYTES_PER_TRIANGLE: u64 = 320;
/// How many copies of an OBJ's text are alive while it is read: the file's bytes and the
/// checked text handed to the reader.
pub const OBJ_TEXT_COPIES: u64 = 2;
/// Peak bytes per object beyond its mesh (which objects of one mesh key share): the scene
/// file's text and parse, the object, its draw, matrices, box and light list on the host and
/// in each frame's buffers (measured: 3.1 to 3.5 KB a cube for 40k cubes of one mesh alone, up
/// to 4.0 KB beside the test suite's other renders on 2 cores).
pub const BYTES_PER_OBJECT: u64 = 4096;

/// One part of the estimate.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MemoryPart {
    /// What it is: `object[2] (sphere, 4190208 triangles)`, `the targets and the image (2048 x 2048, 4 samples)`.
    pub name: String,
    /// Its bytes.
    pub bytes: u64,
    /// Each frame in flight has its own (the targets and the image, the shadow maps).
    pub per_frame_slot: bool,
}

/// What a render of a scene takes, part by part.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct MemoryEstimate {
    /// The parts, in the scene's order (base, each distinct mesh, the objects, targets, shadow
    /// maps).
    pub parts: Vec<MemoryPart>,
    /// The scene's triangles, its mesh files' counted from their face lines.
    pub triangles: u64,
    /// Some mesh has vertex colours (a file's first `v` line has six numbers, or a mesh built
    /// in code has colours).
    pub vertex_colors: bool,
    /// Some mesh will carry texture coordinates that maps read (a shape or a built mesh with
    /// maps, a file with `vt` lines and maps of its own or the object's): the upload is
    /// textured, and so its pipelines (`Renderer::prepare_ahead_estimated`).
    pub textured: bool,
    /// The kinds of map (`MaterialMaps::bits`) the visible objects of mesh files with texture
    /// coordinates read, their own and their MTL files' (the textured pipelines specialize to
    /// them).
    pub file_maps: u32,
}

/// `bytes` in the largest binary unit that keeps it at least 1 ("1.5 GiB").
pub fn format_bytes(bytes: u64) -> String {
    const UNITS: [&str; 5] = ["bytes", "KiB", "MiB", "GiB", "TiB"];
    let mut value = bytes as f64;
    let mut unit = 0;
    while value >= 1024.0 && unit + 1 < UNITS.len() {
        value /= 1024.0;
        unit += 1;
    }
    if unit == 0 {
        format!("{bytes} bytes")
    } else {
        format!("{value:.1} {}", UNITS[unit])
    }
}

/// Parses a memory size as the command line writes it: bytes, or a number with K, M, G or T
/// (binary units; "1.5G", "512M", "800MiB").
pub fn parse_bytes(text: &str) -> std::result::Result<u64, String> {
    let trimmed = text.trim();
    let split = trimmed.find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(trimmed.len());
    let (number, unit) = trimmed.split_at(split);
    let scale: u64 = match unit.trim().to_ascii_uppercase().as_str() {
        "" | "B" => 1,
        "K" | "KB" | "KIB" => 1 << 10,
        "M" | "MB" | "MIB" => 1 << 20,
        "G" | "GB" | "GIB" => 1 << 30,
        "T" | "TB" | "TIB" => 1 << 40,
        other => return Err(format!("unknown unit `{other}` (use K, M, G or T)")),
    };
    let value: f64 =
        number.parse().map_err(|_| format!("`{text}` is not a size like 512M or 8G"))?;
    let bytes = value * scale as f64;
    if !(bytes.is_finite() && bytes >= 1.0 && bytes < u64::MAX as f64) {
        return Err(format!("`{text}` is not a size of at least one byte"));
    }
    Ok(bytes as u64)
}

/// A triangle's three 32-bit indices.
const INDEX_BYTES_PER_TRIANGLE: u64 = 12;

impl MemoryEstimate {
    /// The estimate for rendering `scene` with `settings`, its image read back as `readback`
    /// says (`RenderOptions::readback`; `Auto` is counted as a copy, the larger), for the
    /// shading variants `variants` (vertex normals are counted unless flat is the only one).
    /// Reads each OBJ the scene names to count its triangles (never more than
    /// `files::MAX_MESH_BYTES`).
    pub fn of(
        scene: &Scene,
        settings: &RenderSettings,
        readback: Readback,
        variants: &[ShadingModel],
    ) -> Result<MemoryEstimate> {
        let per_triangle = if !ShadingModel::any_needs_normals(variants) {
            BYTES_PER_FLAT_TRIANGLE
        } else {
            BYTES_PER_TRIANGLE
        };
        let mut parts = vec![MemoryPart {
            name: "the Vulkan device and driver".into(),
            bytes: BASE_BYTES,
            per_frame_slot: false,
        }];
        let mut all_triangles = 0u64;
        // The triangles of dense meshes (clustered: their small triangles are culled on the
        // host, `gpu::small_triangles`), distinct and drawn (instances each).
        let (mut dense, mut dense_drawn) = (0u64, 0u64);
        // One part per distinct mesh (objects of one mesh key share it), named by its first
        // object: (its part, its triangles, how many objects use it), by the key's index.
        let mut keys = crate::model::scene::mesh_key::KeyIndex::default();
        let mut meshes: Vec<(usize, u64, u64)> = Vec::new();
        let (mut colored, mut distinct_triangles, mut uv_upload) = (false, 0u64, false);
        let mut file_maps = 0;
        // The distinct meshes' triangles that carry texture coordinates, and tangents.
        let (mut textured, mut tangented) = (0u64, 0u64);
        // Each distinct texture: by its image's address (scene maps) or its file (an MTL's).
        let mut images = std::collections::HashSet::new();
        let mut files = std::collections::HashSet::new();
        let mut texels = 0u64;
        for object in &scene.objects {
            for map in object.maps.iter().flat_map(|m| m.each()).flatten() {
                if images.insert(std::sync::Arc::as_ptr(&map.texture) as usize) {
                    let (w, h) = map.texture.size();
                    texels = texels.saturating_add(u64::from(w) * u64::from(h));
                }
            }
        }
        for (index, object) in scene.objects.iter().enumerate() {
            let key = object.mesh_key();
            if let Some(entry) = keys.find(&key).and_then(|m| meshes.get_mut(m as usize)) {
                entry.2 += 1;
                all_triangles = all_triangles.saturating_add(entry.1);
                if entry.1 >= super::clusters::MIN_CLUSTERED_TRIANGLES as u64 {
                    dense_drawn = dense_drawn.saturating_add(entry.1);
                }
                continue;
            }
            let own = object.maps.as_deref();
            let (mut sampled, mut normal_mapped) =
                (own.is_some_and(|m| !m.is_empty()), own.is_some_and(|m| m.normal.is_some()));
            uv_upload |= crate::model::mesh::scene_shows_uvs(object);
            let (what, triangles, reading) = match &object.geometry {
                Geometry::Shape(shape) => {
                    (shape.name().to_string(), shape_triangle_count(shape), 0)
                }
                Geometry::Built(mesh) => {
                    let mesh = mesh.mesh();
                    colored |= mesh.has_colors();
                    for maps in mesh.groups.iter().filter_map(|g| g.maps.as_deref()) {
                        sampled |= !maps.is_empty();
                        normal_mapped |= maps.normal.is_some();
                    }
                    // Coordinates and tangents it brings are its own; only what is made here
                    // is counted (no coordinates, no maps sampled).
                    sampled &= mesh.has_uvs();
                    normal_mapped &= sampled && !mesh.has_tangents();
                    ("a built mesh".to_string(), mesh.triangle_count() as u64, 0)
                }
                Geometry::Mesh(path) => {
                    let summary = crate::model::mesh::obj_summary(path)?;
                    let triangles = summary.triangles;
                    colored |= summary.colors;
                    uv_upload |= summary.uvs && object.maps.is_some();
                    if summary.uvs && object.visible {
                        file_maps |= object.maps.as_deref().map_or(0, |m| m.bits());
                    }
                    if object.use_file_materials {
                        let maps = summary.map_files();
                        sampled |= !maps.files.is_empty();
                        uv_upload |= summary.uvs && !maps.files.is_empty();
                        if summary.uvs && object.visible {
                            file_maps |= maps.slots;
                        }
                        normal_mapped |= maps.normal_mapped;
                        for file in maps.files {
                            if !files.insert(file.clone()) {
                                continue;
                            }
                            if let Some((w, h)) = crate::model::Texture::header_size(&file.path) {
                                texels = texels.saturating_add(u64::from(w) * u64::from(h));
                            }
                        }
                    }
                    let reading = summary
                        .bytes
                        .saturating_mul(OBJ_TEXT_COPIES)
                        .saturating_add(triangles.saturating_mul(OBJ_BYTES_PER_TRIANGLE));
                    (path.display().to_string(), triangles, reading)
                }
            };
            all_triangles = all_triangles.saturating_add(triangles);
            distinct_triangles = distinct_triangles.saturating_add(triangles);
            if triangles >= super::clusters::MIN_CLUSTERED_TRIANGLES as u64 {
                dense = dense.saturating_add(triangles);
            }
            if sampled {
                textured = textured.saturating_add(triangles);
            }
            if normal_mapped {
                tangented = tangented.saturating_add(triangles);
            }
            keys.push(key);
            meshes.push((parts.len(), triangles, 1));
            parts.push(MemoryPart {
                name: format!("object[{index}] ({what}, {triangles} triangles)"),
                bytes: triangles.saturating_mul(per_triangle).saturating_add(reading),
                per_frame_slot: false,
            });
        }
        for &(part, _, users) in &meshes {
            if let (true, Some(part)) = (users > 1, parts.get_mut(part)) {
                part.name = format!("{}, shared by {users} objects", part.name);
            }
        }
        if colored {
            parts.push(MemoryPart {
                name: format!("the vertex colours ({distinct_triangles} triangles' streams)"),
                bytes: distinct_triangles.saturating_mul(COLOR_BYTES_PER_TRIANGLE),
                per_frame_slot: false,
            });
        }
        if textured > 0 {
            parts.push(MemoryPart {
                name: format!("the texture coordinates ({textured} triangles' streams)"),
                bytes: textured.saturating_mul(UV_BYTES_PER_TRIANGLE),
                per_frame_slot: false,
            });
        }
        // Flat shading alone builds no vertex normals, and so no tangent frame.
        if tangented > 0 && ShadingModel::any_needs_normals(variants) {
            parts.push(MemoryPart {
                name: format!("the normal maps' tangents ({tangented} triangles, MikkTSpace)"),
                bytes: tangented.saturating_mul(TANGENT_BYTES_PER_TRIANGLE),
                per_frame_slot: false,
            });
        }
        let textures = images.len() + files.len();
        if texels > 0 {
            parts.push(MemoryPart {
                name: format!("the texture maps ({textures} images, {texels} texels)"),
                bytes: texels.saturating_mul(TEXTURE_BYTES_PER_TEXEL),
                per_frame_slot: false,
            });
        }
        if dense > 0 {
            // Each frame's kept small triangles, at most a quarter of the dense draws'
            // (`gpu::small_triangles`); with flat, the sources of its copied vertices.
            parts.push(MemoryPart {
                name: format!(
                    "the kept small triangles ({} dense triangles drawn)",
                    dense.saturating_add(dense_drawn)
                ),
                bytes: dense
                    .saturating_add(dense_drawn)
                    .saturating_mul(INDEX_BYTES_PER_TRIANGLE / 4),
                per_frame_slot: true,
            });
            if variants.contains(&ShadingModel::Flat) {
                parts.push(MemoryPart {
                    name: format!("flat's copied vertices' sources ({dense} dense triangles)"),
                    bytes: dense.saturating_mul(4),
                    per_frame_slot: false,
                });
            }
        }
        let objects = scene.objects.len() as u64;
        if objects > 0 {
            parts.push(MemoryPart {
                name: format!("the objects ({objects}): their draws, matrices and light lists"),
                bytes: objects.saturating_mul(BYTES_PER_OBJECT),
                per_frame_slot: false,
            });
        }
        parts.push(MemoryPart {
            name: format!(
                "the targets and the image ({} x {}, {} sample{})",
                settings.width,
                settings.height,
                settings.samples,
                if settings.samples == 1 { "" } else { "s" }
            ),
            bytes: (settings.width as u64 * settings.height as u64)
                .saturating_mul(bytes_per_pixel(settings, readback)),
            per_frame_slot: true,
        });
        let size = scene.output.shadow_map_size as u64;
        let layers: u64 = scene
            .lights
            .iter()
            .filter(|l| l.shadows && l.kind != LightKind::Ambient)
            .map(|l| if l.kind == LightKind::Point { 6 } else { 1 })
            .sum();
        if layers > 0 {
            parts.push(MemoryPart {
                name: format!("the shadow maps ({layers} layers of {size} x {size})"),
                bytes: layers * size * size * 4,
                per_frame_slot: true,
            });
        }
        Ok(MemoryEstimate {
            parts,
            triangles: all_triangles,
            vertex_colors: colored,
            textured: uv_upload,
            file_maps,
        })
    }

    /// Refuses a scene whose OBJ files alone, by their sizes, take more than `limit` to read,
    /// before any is read (a 1 GB OBJ under a 100 MB budget is not read whole first). What it
    /// counts (the device's base and each distinct file's text, `OBJ_TEXT_COPIES` times) is
    /// part of what `of` counts, so it refuses no scene that `of` would let through.
    pub fn check_files(scene: &Scene, limit: u64) -> Result<()> {
        let mut total = BASE_BYTES;
        let mut biggest: Option<(usize, &std::path::Path, u64)> = None;
        let mut seen = std::collections::HashSet::new();
        for (index, object) in scene.objects.iter().enumerate() {
            let Geometry::Mesh(path) = &object.geometry else { continue };
            // A file that cannot be looked at is said by `of`, which reads it.
            let Ok(metadata) = std::fs::metadata(path) else { continue };
            if !metadata.is_file() || !seen.insert(path.as_path()) {
                continue;
            }
            let reading = metadata.len().saturating_mul(OBJ_TEXT_COPIES);
            total = total.saturating_add(reading);
            if biggest.is_none_or(|(_, _, b)| reading > b) {
                biggest = Some((index, path, reading));
            }
        }
        match biggest {
            Some((index, path, reading)) if total > limit => Err(Error::invalid(
                crate::error::Setting::MaxMemory,
                format!(
                    "the render needs at least {} to read its meshes, over the limit of {}; the biggest is object[{index}] ({}): {} of OBJ text, refused before it is read",
                    format_bytes(total),
                    format_bytes(limit),
                    path.display(),
                    format_bytes(reading)
                ),
            )),
            _ => Ok(()),
        }
    }

    /// The estimate for `frames` frames in flight (`RendererDesc::frames_in_flight`): each
    /// has its own targets, image and shadow maps.
    pub fn in_flight(mut self, frames: usize) -> MemoryEstimate {
        for part in self.parts.iter_mut().filter(|p| p.per_frame_slot) {
            part.bytes = part.bytes.saturating_mul(frames.max(1) as u64);
            if frames > 1 {
                part.name = format!("{}, {frames} frames in flight", part.name);
            }
        }
        self
    }

    /// The sum of the parts.
    pub fn total(&self) -> u64 {
        self.parts.iter().fold(0u64, |sum, p| sum.saturating_add(p.bytes))
    }

    /// The biggest part (the first of equals).
    pub fn largest(&self) -> Option<&MemoryPart> {
        self.parts.iter().fold(None, |best: Option<&MemoryPart>, p| match best {
            Some(b) if b.bytes >= p.bytes => Some(b),
            _ => Some(p),
        })
    }

    /// An error (`Setting::MaxMemory`) naming the biggest part if the total is over `limit`.
    pub fn check(&self, limit: u64) -> Result<()> {
        let total = self.total();
        if total <= limit {
            return Ok(());
        }
        let biggest = self.largest().map_or(String::new(), |p| {
            format!("; the biggest part is {}: {}", p.name, format_bytes(p.bytes))
        });
        Err(Error::invalid(
            crate::error::Setting::MaxMemory,
            format!(
                "the render needs about {}, over the limit of {}{biggest}",
                format_bytes(total),
                format_bytes(limit)
            ),
        ))
    }
}

/// Host and device bytes per pixel of the targets, the readback, the image and its encoding.
fn bytes_per_pixel(settings: &RenderSettings, readback: Readback) -> u64 {
    let colour = settings.format.bytes_per_pixel();
    let samples = settings.samples.max(1) as u64;
    let resolve = if samples > 1 { colour } else { 0 };
    // Readback (none where the host reads the target in place: `Readback::InPlace`; `Auto`
    // is counted as a copy, the larger) + host image + encoding: PNG keeps one more copy, EXR
    // two.
    let readback = if readback == Readback::InPlace { 0 } else { colour };
    let host = readback
        + match settings.format {
            ColorFormat::Unorm8 => 2 * colour,
            ColorFormat::Float32 => 3 * colour,
        };
    let depth = if settings.depth { 24 } else { 0 };
    samples * (colour + 4) + resolve + host + depth
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_print() {
        assert_eq!(parse_bytes("512M"), Ok(512 << 20));
        assert_eq!(parse_bytes("1.5G"), Ok(3 << 29));
        assert_eq!(parse_bytes("800MiB"), Ok(800 << 20));
        assert_eq!(parse_bytes("4096"), Ok(4096));
        for bad in ["", "0", "-1G", "nan", "1X", "G"] {
            assert!(parse_bytes(bad).is_err(), "{bad}");
        }
        assert_eq!(format_bytes(3 << 29), "1.5 GiB");
        assert_eq!(format_bytes(10), "10 bytes");
    }

    #[test]
    fn the_biggest_part_is_named() {
        let mut scene = Scene::new(Vec::new(), Vec::new());
        scene.objects.push(crate::model::scene::Object::shape(
            crate::model::scene::Shape::Sphere { radius: 1.0, segments: 8192, rings: 4096 },
            Default::default(),
        ));
        let settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
        let estimate =
            MemoryEstimate::of(&scene, &settings, Readback::Auto, &[ShadingModel::Phong]).unwrap();
        let triangles = 2 * 8192 * 4095u64;
        assert_eq!(estimate.parts[1].bytes, triangles * BYTES_PER_TRIANGLE);
        let error = estimate.check(1 << 30).unwrap_err().to_string();
        assert!(error.contains("object[0] (sphere, 67092480 triangles)"), "{error}");
        assert!(estimate.check(estimate.total()).is_ok());
        let flat =
            MemoryEstimate::of(&scene, &settings, Readback::Auto, &[ShadingModel::Flat]).unwrap();
        assert_eq!(flat.parts[1].bytes, triangles * BYTES_PER_FLAT_TRIANGLE);
    }

    #[test]
    fn frames_in_flight_multiply_the_targets_and_shadow_maps_only() {
        let mut sun = crate::model::scene::Light::directional(
            glam::DVec3::NEG_Y,
            glam::DVec3::ONE,
            glam::DVec3::ONE,
        );
        sun.shadows = true;
        let cube = crate::model::scene::Shape::Cube { size: 1.0 };
        let scene = Scene::new(
            vec![sun],
            vec![crate::model::scene::Object::shape(cube, Default::default())],
        );
        let settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
        let one =
            MemoryEstimate::of(&scene, &settings, Readback::Auto, &[ShadingModel::Phong]).unwrap();
        let three = one.clone().in_flight(3);
        for (a, b) in one.parts.iter().zip(&three.parts) {
            let factor = if a.per_frame_slot { 3 } else { 1 };
            assert_eq!(b.bytes, factor * a.bytes, "{}", b.name);
        }
        let per_slot = one.parts.iter().filter(|p| p.per_frame_slot).count();
        assert_eq!(per_slot, 2, "the targets and the shadow maps");
        assert!(three.parts.last().is_some_and(|p| p.name.ends_with("3 frames in flight")));
    }

    #[test]
    fn objects_of_one_mesh_count_it_once_and_each_object_its_own_part() {
        let sphere = crate::model::scene::Shape::Sphere { radius: 1.0, segments: 64, rings: 32 };
        let object = crate::model::scene::Object::shape(sphere, Default::default());
        let mut other = object.clone();
        other.transform.translate.x = 3.0;
        let mut mirrored = object.clone();
        mirrored.transform.scale.x = -1.0;
        let mut objects = vec![object; 999];
        objects.push(other);
        objects.push(mirrored);
        let scene = Scene::new(Vec::new(), objects);
        let settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
        let estimate =
            MemoryEstimate::of(&scene, &settings, Readback::Auto, &[ShadingModel::Phong]).unwrap();
        let triangles = shape_triangle_count(&sphere);
        assert_eq!(estimate.triangles, 1001 * triangles, "every object is drawn");
        let names: Vec<&str> = estimate.parts.iter().map(|p| p.name.as_str()).collect();
        let shared = format!("object[0] (sphere, {triangles} triangles), shared by 1000 objects");
        assert!(names.contains(&shared.as_str()), "{names:?}");
        // A mirror reverses the winding: a mesh of its own.
        let mirrored = format!("object[1000] (sphere, {triangles} triangles)");
        assert!(names.contains(&mirrored.as_str()), "{names:?}");
        let objects = estimate.parts.iter().find(|p| p.name.starts_with("the objects (1001)"));
        assert_eq!(objects.map(|p| p.bytes), Some(1001 * BYTES_PER_OBJECT));
        assert_eq!(estimate.parts.len(), 5, "base, two meshes, the objects, targets: {names:?}");
    }

    #[test]
    fn maps_add_coordinates_and_a_normal_map_tangents_where_normals_are_built() {
        use crate::model::texture::{MaterialMaps, Texture, TextureMap, Wrap};
        let sphere = crate::model::scene::Shape::Sphere { radius: 1.0, segments: 64, rings: 32 };
        let texture =
            std::sync::Arc::new(Texture::new("t", 2, 2, vec![[128; 4]; 4], false).unwrap());
        let map = TextureMap { texture, wrap: Wrap::Repeat };
        let triangles = shape_triangle_count(&sphere);
        let part = |maps: MaterialMaps, model: ShadingModel, what: &str| {
            let mut object = crate::model::scene::Object::shape(sphere, Default::default());
            object.maps = Some(std::sync::Arc::new(maps));
            let scene = Scene::new(Vec::new(), vec![object]);
            let settings = RenderSettings::new(&scene, ColorFormat::Unorm8);
            let estimate = MemoryEstimate::of(&scene, &settings, Readback::Auto, &[model]).unwrap();
            estimate.parts.iter().find(|p| p.name.starts_with(what)).map(|p| p.bytes)
        };
        let diffuse = || MaterialMaps { diffuse: Some(map.clone()), ..MaterialMaps::default() };
        let normal = || MaterialMaps { normal: Some(map.clone()), ..MaterialMaps::default() };
        let (uv, tangents) = ("the texture coordinates", "the normal maps' tangents");
        assert_eq!(
            part(diffuse(), ShadingModel::Phong, uv),
            Some(triangles * UV_BYTES_PER_TRIANGLE)
        );
        assert_eq!(part(diffuse(), ShadingModel::Phong, tangents), None);
        let expected = Some(triangles * TANGENT_BYTES_PER_TRIANGLE);
        assert_eq!(part(normal(), ShadingModel::Phong, tangents), expected);
        assert_eq!(part(normal(), ShadingModel::Gouraud, tangents), expected);
        assert_eq!(part(normal(), ShadingModel::Flat, tangents), None, "no normals, no frame");
        assert!(part(normal(), ShadingModel::Flat, uv).is_some());
        assert_eq!(part(MaterialMaps::default(), ShadingModel::Phong, uv), None);
    }
}
