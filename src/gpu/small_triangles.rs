//! Small-triangle culling: the triangles of a dense mesh whose triangles are a fraction of a
//! pixel that cover no pixel centre are left out of the frame's draw, on the host, before
//! the device sees them.
//!
//! A triangle that covers no sample point writes nothing (no fragment, no depth, no
//! derivative of another triangle's), so leaving it out keeps the image to the bit, as long
//! as the test never leaves out one that the device would rasterise: a triangle is kept
//! wherever some pixel centre lies within a margin of it as computed here (its corners in f32
//! like the vertex stage's, the test in f64), the margin being more than the f32 vertex stage
//! and the rasteriser's snapping to its sub-pixel grid can move a corner (`SNAP_PIXELS`,
//! `ROUNDING`). The kept triangles are drawn in their order (only exact depth ties could see
//! an order, and theirs is kept).
//!
//! Why: on lavapipe the draw module shades, assembles and sets up every triangle on one
//! thread, so a frame of the 1M-triangle sphere costs at 64 x 64 what it costs at 512 x 512
//! (38 ms, docs/results.md), though nearly all of its triangles cover no pixel centre there.
//! The test costs the host about a fifth of what a drawn triangle costs lavapipe, so a draw is
//! tested only where most of a sample of its runs have triangles of a tenth of a pixel or so
//! (`SMALL_BOX_PIXELS`), and a frame that would keep more than a quarter of what it tested
//! draws as uploaded.
//!
//! Each frame slot has its own buffer of the kept indices (`CulledIndices`), written once the
//! slot's last frame is done and read by its next; with MSAA (sample points off the centre)
//! nothing is culled. Only triangles the host holds anyway are read (a mesh's arrays that the
//! device reads in place): a mesh copied to device memory is drawn as uploaded.

use std::sync::Arc;

use glam::{DMat4, DVec3};

use super::clusters::Cluster;
use super::kept::CulledDraw;
use super::mesh_block::MeshBlock;
use super::options::FrameSettings;
use crate::error::Result;
use crate::vulkan::buffer::{Buffer, BufferDesc};
use crate::vulkan::device::Device;
use crate::vulkan::pod::slice_bytes;

/// A run is small where its first triangle's box on screen is at most this many square
/// pixels: a triangle of a tenth of a pixel or so, which rarely covers a centre. The test
/// costs the host about a fifth of what a triangle drawn costs lavapipe (docs/results.md), so
/// it pays only where it leaves out most of what it tests.
const SMALL_BOX_PIXELS: f64 = 0.25;
/// A draw's triangles are tested where at least half of a sample of its runs (every
/// `SAMPLE_EVERY`th) is small; else it is drawn as uploaded, with no copy of its triangles.
const SAMPLE_EVERY: usize = 8;
/// How far a corner may lie from where the device puts it, in pixels, beyond the f32
/// rounding `ROUNDING` bounds: the rasteriser's snapping to its sub-pixel grid (at most half a
/// step; Vulkan's coarsest grid, 4 bits, is 1/16 pixel).
const SNAP_PIXELS: f64 = 1.0 / 16.0;
/// A bound on the relative rounding of the vertex stage's f32 transforms (the model matrix,
/// then the view and projection, each a few roundings of 2^-24), with room to spare.
const ROUNDING: f64 = 1e-6;
const ROUNDING_F32: f32 = ROUNDING as f32;
const SNAP_F32: f32 = SNAP_PIXELS as f32;
/// Candidate pixel centres a triangle is tested against at most; one with more is kept.
const MAX_CENTRES: i64 = 4;
/// Clusters a thread tests at least.
const CLUSTERS_A_THREAD: usize = 512;

/// What a draw's test reads: its block's indices and positions (flat's copies by their
/// sources), its group's clusters and first index, object space to clip space, and a bound
/// on the magnitude of its world coordinates and the eye's (what the f32 transforms round).
struct Source<'a> {
    indices: &'a [u32],
    positions: &'a [[f32; 3]],
    copy_sources: &'a [u32],
    clusters: &'a [Cluster],
    first_index: usize,
    to_clip_f32: glam::Mat4,
    /// Below it a corner's w is too near 0 to place on screen (1e-6 of `magnitude`).
    least_w: f32,
    /// ROUNDING x the magnitude x the screen's scale: the slack at w = 1.
    rounding_at_unit_w: f32,
}

impl Source<'_> {
    /// Vertex `index` on screen (pixels, as the viewport maps it) and how far the device may
    /// put it from there; None where its w is not safely positive or a value is not finite.
    /// In f32 (glam's SIMD): this transform's own rounding is as small as the vertex stage's,
    /// and `ROUNDING` bounds both.
    fn on_screen(&self, screen: Screen, index: u32) -> Option<[f32; 3]> {
        let i = index as usize;
        let p = match self.positions.get(i) {
            Some(p) => p,
            None => {
                let source = *self.copy_sources.get(i.checked_sub(self.positions.len())?)?;
                self.positions.get(source as usize)?
            }
        };
        let c = self.to_clip_f32 * glam::Vec4::new(p[0], p[1], p[2], 1.0);
        if c.w <= self.least_w || !c.is_finite() {
            return None;
        }
        let x = (c.x / c.w + 1.0) * screen.half_width;
        let y = (c.y / c.w + 1.0) * screen.half_height;
        // The f32 transforms round each coordinate by about ROUNDING of the magnitudes they
        // sum; on screen that is ROUNDING x the magnitude x the scale over w (and the
        // viewport's own rounding of x and y).
        let slack = self.rounding_at_unit_w / c.w + ROUNDING_F32 * (x.abs() + y.abs()) + SNAP_F32;
        (x.is_finite() && y.is_finite() && slack.is_finite()).then_some([x, y, slack])
    }
}

/// The screen: its size and the pixel scale of a unit at unit depth.
#[derive(Clone, Copy)]
struct Screen {
    half_width: f32,
    half_height: f32,
    /// Half the height over tan(fov / 2): pixels a unit across at depth 1.
    scale: f64,
}

/// Vertices on screen, looked up by index in a table of `CACHE` entries, one table for a
/// thread's runs of one draw (neighbouring triangles share most of their corners: about half
/// a vertex a triangle is transformed, not three).
const CACHE: usize = 4096;

struct Corners {
    tags: Vec<u32>,
    /// x, y and the slack; NaN x: not on screen.
    values: Vec<[f32; 3]>,
}

impl Corners {
    fn new() -> Corners {
        Corners { tags: vec![u32::MAX; CACHE], values: vec![[0.0; 3]; CACHE] }
    }

    fn get(&mut self, source: &Source, screen: Screen, index: u32) -> Option<(f64, f64, f64)> {
        let slot = index as usize % CACHE;
        let (Some(tag), Some(value)) = (self.tags.get_mut(slot), self.values.get_mut(slot)) else {
            return None;
        };
        if *tag != index {
            *tag = index;
            *value = source.on_screen(screen, index).unwrap_or([f32::NAN; 3]);
        }
        let [x, y, slack] = *value;
        (!x.is_nan()).then_some((f64::from(x), f64::from(y), f64::from(slack)))
    }
}

/// Whether some pixel centre (i + 0.5, j + 0.5) lies within `m` of the triangle (a, b, c),
/// either winding: inside each of its edges' lines moved out by `m` (a region around the
/// triangle that holds every point within `m` of it; a degenerate triangle's is a band `m`
/// either side of its line). Conservatively: a triangle with more centres near it than
/// `MAX_CENTRES`, or far off any screen, is kept; so is one with a NaN.
fn may_cover_a_centre(a: (f64, f64), b: (f64, f64), c: (f64, f64), m: f64) -> bool {
    // (`min` and `max` pass over a NaN.)
    if [a.0, a.1, b.0, b.1, c.0, c.1, m].iter().any(|v| v.is_nan()) {
        return true;
    }
    let (x0, x1) = (a.0.min(b.0).min(c.0) - m, a.0.max(b.0).max(c.0) + m);
    let (y0, y1) = (a.1.min(b.1).min(c.1) - m, a.1.max(b.1).max(c.1) + m);
    // Within 2^30 pixels the centres' numbers fit an i64 and `floor` is a conversion.
    const FAR: f64 = (1u64 << 30) as f64;
    if !(x0 > -FAR && y0 > -FAR && x1 < FAR && y1 < FAR) {
        return true;
    }
    let floor = |v: f64| {
        let t = v as i64;
        if (t as f64) > v {
            t - 1
        } else {
            t
        }
    };
    // The centres i + 0.5 in [x0, x1]: i from ceil(x0 - 0.5) to floor(x1 - 0.5).
    let (i0, i1) = (-floor(0.5 - x0), floor(x1 - 0.5));
    let (j0, j1) = (-floor(0.5 - y0), floor(y1 - 0.5));
    if i1 < i0 || j1 < j0 {
        return false;
    }
    if (i1 - i0 + 1) * (j1 - j0 + 1) > MAX_CENTRES {
        return true;
    }
    let cross = |u: (f64, f64), v: (f64, f64), w: (f64, f64)| {
        (v.0 - u.0) * (w.1 - u.1) - (v.1 - u.1) * (w.0 - u.0)
    };
    let sign = if cross(a, b, c) < 0.0 { -1.0 } else { 1.0 };
    let reach =
        |u: (f64, f64), v: (f64, f64)| -m * ((v.0 - u.0).powi(2) + (v.1 - u.1).powi(2)).sqrt();
    let edges = [(a, b, reach(a, b)), (b, c, reach(b, c)), (c, a, reach(c, a))];
    (j0..=j1).any(|j| {
        (i0..=i1).any(|i| {
            let p = (i as f64 + 0.5, j as f64 + 0.5);
            // A NaN keeps the triangle.
            edges.iter().all(|&(u, v, reach)| {
                let d = sign * cross(u, v, p);
                d >= reach || d.is_nan() || reach.is_nan()
            })
        })
    })
}

/// Whether a run's triangles are small: its first one's box on screen within
/// `SMALL_BOX_PIXELS` (a run's triangles are about one size).
fn small(corners: [Option<(f64, f64, f64)>; 3]) -> bool {
    let [Some(a), Some(b), Some(c)] = corners else { return false };
    let width = a.0.max(b.0).max(c.0) - a.0.min(b.0).min(c.0);
    let height = a.1.max(b.1).max(c.1) - a.1.min(b.1).min(c.1);
    width * height <= SMALL_BOX_PIXELS
}

/// The first triangle's corners of cluster `k` on screen, for `small` (placed one by one:
/// a sample of the runs shares few corners).
fn first_corners(source: &Source, screen: Screen, k: usize) -> [Option<(f64, f64, f64)>; 3] {
    let Some(cluster) = source.clusters.get(k) else { return [None; 3] };
    let start = source.first_index + 3 * cluster.first as usize;
    let corner =
        |i: u32| source.on_screen(screen, i).map(|[x, y, s]| (x.into(), y.into(), s.into()));
    match source.indices.get(start..start + 3) {
        Some(&[a, b, c]) => [a, b, c].map(corner),
        _ => [None; 3],
    }
}

/// Cluster `k`'s kept indices appended to `out`.
fn cull_cluster(
    source: &Source,
    screen: Screen,
    corners: &mut Corners,
    k: usize,
    out: &mut Vec<u32>,
) {
    let Some(cluster) = source.clusters.get(k) else { return };
    let start = source.first_index + 3 * cluster.first as usize;
    let end = start + 3 * cluster.count as usize;
    let Some(indices) = source.indices.get(start..end) else { return };
    let mut corner = |i: u32| corners.get(source, screen, i);
    for t in indices.chunks_exact(3) {
        let kept = match (corner(t[0]), corner(t[1]), corner(t[2])) {
            (Some(a), Some(b), Some(c)) => {
                let m = a.2.max(b.2).max(c.2);
                may_cover_a_centre((a.0, a.1), (b.0, b.1), (c.0, c.1), m)
            }
            _ => true,
        };
        if kept {
            out.extend_from_slice(t);
        }
    }
}

/// The kept indices of clusters `ks` of one draw, in order, with each one's count.
fn cull_clusters(source: &Source, screen: Screen, ks: &[usize]) -> (Vec<u32>, Vec<u32>) {
    let mut out = Vec::new();
    let mut counts = Vec::with_capacity(ks.len());
    let mut corners = Corners::new();
    for &k in ks {
        let before = out.len();
        cull_cluster(source, screen, &mut corners, k, &mut out);
        counts.push((out.len() - before) as u32);
    }
    (out, counts)
}

/// Whether a frame culls small triangles at all: the option on and one sample a pixel.
pub(crate) fn applies(settings: &FrameSettings) -> bool {
    settings.options.small_triangle_culling && settings.samples == 1
}

/// Culls the small triangles of every dense draw of `scene` for frame slot `slot`'s next
/// frame (its last one finished), writing the kept ones into the slot's buffer (grown where
/// they do not fit); `flat`: the frame draws flat shading's triangles. A draw whose runs are
/// mostly not small is drawn as uploaded.
pub(crate) fn prepare(
    scene: &mut super::uploaded::GpuScene,
    device: &Arc<Device>,
    slot: usize,
    settings: &FrameSettings,
    view_proj: DMat4,
    flat: bool,
) -> Result<()> {
    let applies = applies(settings);
    let Some(state) = scene.slots.get_mut(slot) else { return Ok(()) };
    state.culled.draws.clear();
    if !applies {
        return Ok(());
    }
    let fov = settings.camera.fov_y.to_radians() / 2.0;
    let screen = Screen {
        half_width: settings.width as f32 * 0.5,
        half_height: settings.height as f32 * 0.5,
        scale: f64::from(settings.height) * 0.5 / fov.tan(),
    };
    let eye_magnitude = settings.camera.eye.abs().max_element();
    if !(screen.scale.is_finite() && screen.scale > 0.0 && eye_magnitude.is_finite()) {
        return Ok(());
    }
    let eye = super::clusters::draw_eye_position(settings);
    let mut draws: Vec<Option<CulledDraw>> = Vec::with_capacity(scene.draws.len());
    let mut kept: Vec<u32> = Vec::new();
    for draw in &scene.draws {
        let block = scene.blocks.get(draw.block as usize);
        let placement = scene.placements.get(draw.object_index as usize);
        let (Some(block), Some((transform, _)), true) = (block, placement, draw.visible) else {
            draws.push(None);
            continue;
        };
        let clusters = block.clusters.get(draw.group as usize).map_or(&[][..], |c| &c[..]);
        let (indices, copy_sources) = block.host_indices(flat);
        if clusters.is_empty() || indices.is_empty() {
            draws.push(None);
            continue;
        }
        let model = transform.matrix();
        // The largest world coordinate of the draw's box, over its corners.
        let extent = block.local_box.map_or(f64::INFINITY, |(lo, hi)| {
            let corners = (0..8).map(|k| {
                let pick = |bit: usize, l: f64, h: f64| if k & bit == 0 { l } else { h };
                DVec3::new(pick(1, lo.x, hi.x), pick(2, lo.y, hi.y), pick(4, lo.z, hi.z))
            });
            corners.map(|p| model.transform_point3(p).abs().max_element()).fold(0.0, f64::max)
        });
        let magnitude = extent + eye_magnitude + 1.0;
        let to_clip = view_proj * model;
        let source = Source {
            indices,
            positions: &block.local_positions,
            copy_sources,
            clusters,
            first_index: draw.first_index as usize,
            to_clip_f32: to_clip.as_mat4(),
            least_w: (1e-6 * magnitude) as f32,
            rounding_at_unit_w: (ROUNDING * magnitude * screen.scale) as f32,
        };
        let finite = to_clip.is_finite() && source.to_clip_f32.is_finite();
        if !(finite && source.least_w.is_finite() && source.rounding_at_unit_w.is_finite()) {
            draws.push(None);
            continue;
        }
        let draw_eye = super::clusters::draw_eye(eye, Some(transform), clusters);
        // The runs the frame draws (the others face away).
        let drawn: Vec<usize> = (0..clusters.len())
            .filter(|&k| !draw_eye.is_some_and(|(e, o)| clusters[k].faces_away(e, o)))
            .collect();
        let sampled: Vec<bool> = drawn
            .iter()
            .step_by(SAMPLE_EVERY)
            .map(|&k| small(first_corners(&source, screen, k)))
            .collect();
        if 2 * sampled.iter().filter(|&&s| s).count() < sampled.len() || sampled.is_empty() {
            draws.push(None);
            continue;
        }
        let threads = crate::threads::cpu_threads().min(drawn.len() / CLUSTERS_A_THREAD).max(1);
        let chunk = drawn.len().div_ceil(threads).max(1);
        let parts: Vec<(Vec<u32>, Vec<u32>)> = if threads == 1 {
            vec![cull_clusters(&source, screen, &drawn)]
        } else {
            let source = &source;
            std::thread::scope(|scope| {
                let handles: Vec<_> = drawn
                    .chunks(chunk)
                    .map(|ks| scope.spawn(move || cull_clusters(source, screen, ks)))
                    .collect();
                handles.into_iter().map(|h| h.join().unwrap_or_default()).collect()
            })
        };
        if parts.iter().map(|p| p.1.len()).sum::<usize>() != drawn.len() {
            // A thread that failed (it cannot): the draw as uploaded.
            draws.push(None);
            continue;
        }
        let mut offsets = vec![0u32; clusters.len() + 1];
        let mut at = u32::try_from(kept.len()).unwrap_or(u32::MAX);
        let mut counts = parts.iter().flat_map(|p| p.1.iter().copied());
        let mut next = drawn.iter().copied().peekable();
        for (k, offset) in offsets.iter_mut().enumerate() {
            *offset = at;
            if next.peek() == Some(&k) {
                next.next();
                at = at.saturating_add(counts.next().unwrap_or(0));
            }
        }
        for (out, _) in &parts {
            kept.extend_from_slice(out);
        }
        draws.push(Some(CulledDraw { eye: draw_eye, offsets }));
    }
    if draws.iter().all(Option::is_none) {
        return Ok(());
    }
    let bytes = (4 * kept.len().max(3)) as u64;
    // At most a quarter of the culled draws' triangles (what the memory estimate counts): a
    // frame that keeps more draws them as uploaded, the test having left out too few to pay.
    let most = scene
        .draws
        .iter()
        .zip(&draws)
        .filter(|(_, culled)| culled.is_some())
        .map(|(d, _)| u64::from(d.index_count))
        .sum::<u64>();
    if bytes > most {
        return Ok(());
    }
    let Some(state) = scene.slots.get_mut(slot) else { return Ok(()) };
    if state.culled.buffer.as_ref().is_none_or(|b| b.size < bytes) {
        // Grown to a power of two, so that a moving camera does not make one every frame.
        let size = bytes.next_power_of_two().max(1 << 16).min(most.max(bytes));
        // The old one goes first: the two are never held together.
        state.culled.buffer = None;
        state.culled.buffer =
            Some(Buffer::new(device, &BufferDesc::dynamic_index("kept small triangles", size))?);
    }
    if let Some(buffer) = state.culled.buffer.as_mut() {
        buffer.write(0, slice_bytes(&kept))?;
    }
    state.culled.draws = draws;
    Ok(())
}

impl MeshBlock {
    /// The triangles a frame of `flat` (or not) shading draws, as the host keeps them for
    /// small-triangle culling, and flat's copied vertices' sources; empty where not kept (a
    /// block without clusters).
    pub(crate) fn host_indices(&self, flat: bool) -> (&[u32], &[u32]) {
        match flat {
            true => (&self.host_flat_indices, &self.copy_sources),
            false => (&self.host_indices, &[]),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A triangle well inside one pixel's square, away from its centre, covers none; one over
    /// a centre, or within the margin of one, may; a sliver along a row of centres may.
    #[test]
    fn a_triangle_between_centres_covers_none() {
        let m = 0.05;
        assert!(!may_cover_a_centre((0.6, 0.6), (0.9, 0.6), (0.6, 0.9), m));
        assert!(may_cover_a_centre((0.4, 0.4), (0.9, 0.4), (0.4, 0.9), m));
        // 0.03 from the centre (0.5, 0.5), outside the triangle: within the margin.
        assert!(may_cover_a_centre((0.53, 0.3), (0.9, 0.3), (0.53, 0.9), m));
        assert!(!may_cover_a_centre((0.6, 0.3), (0.9, 0.3), (0.6, 0.9), m));
        // Either winding.
        assert!(may_cover_a_centre((0.4, 0.4), (0.4, 0.9), (0.9, 0.4), m));
        // A degenerate sliver through centres.
        assert!(may_cover_a_centre((0.0, 1.5), (3.0, 1.5), (1.5, 1.5), m));
        // A big triangle is kept without testing its centres.
        assert!(may_cover_a_centre((0.0, 0.0), (30.0, 0.0), (0.0, 30.0), m));
        // NaN keeps it.
        assert!(may_cover_a_centre((f64::NAN, 0.6), (0.9, 0.6), (0.6, 0.9), m));
    }

    /// Against a brute-force count of the centres inside random small triangles (by their
    /// barycentric weights): a triangle said to cover none has none inside it, or on its
    /// edges.
    #[test]
    fn no_triangle_with_a_centre_inside_is_left_out() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut random = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut left_out = 0;
        for _ in 0..200_000 {
            let base = (random() * 8.0, random() * 8.0);
            let size = 0.05 + 2.0 * random();
            let corner = |r: &mut dyn FnMut() -> f64| (base.0 + size * r(), base.1 + size * r());
            let (a, b, c) = (corner(&mut random), corner(&mut random), corner(&mut random));
            // By barycentric weights (not the edge signs `within` uses), the edges included.
            let inside = (0..12).any(|j| {
                (0..12).any(|i| barycentric_inside(a, b, c, (i as f64 + 0.5, j as f64 + 0.5)))
            });
            if !may_cover_a_centre(a, b, c, 0.0) {
                left_out += 1;
                assert!(!inside, "{a:?} {b:?} {c:?} covers a centre");
            }
        }
        assert!(left_out > 20_000, "only {left_out} left out");
    }

    fn barycentric_inside(a: (f64, f64), b: (f64, f64), c: (f64, f64), p: (f64, f64)) -> bool {
        let det = (b.1 - c.1) * (a.0 - c.0) + (c.0 - b.0) * (a.1 - c.1);
        if det == 0.0 {
            return false;
        }
        let l0 = ((b.1 - c.1) * (p.0 - c.0) + (c.0 - b.0) * (p.1 - c.1)) / det;
        let l1 = ((c.1 - a.1) * (p.0 - c.0) + (a.0 - c.0) * (p.1 - c.1)) / det;
        let l2 = 1.0 - l0 - l1;
        l0 >= -1e-12 && l1 >= -1e-12 && l2 >= -1e-12
    }
}
