//! A frame slot's kept small triangles (`gpu::small_triangles` culls them): its index buffer
//! and where each draw's lie in it, as a frame's draws read them.

use glam::DVec3;

use super::clusters::Cluster;
use crate::vulkan::buffer::Buffer;

/// One draw's kept triangles in its slot's buffer: cluster k's are its indices
/// `offsets[k]..offsets[k + 1]` (none for a run that faces away), for the eye the draw's runs
/// were chosen with.
pub(crate) struct CulledDraw {
    pub eye: Option<(DVec3, f64)>,
    pub offsets: Vec<u32>,
}

/// A frame slot's kept triangles (see the module): its buffer, and per draw (by its index in
/// `GpuScene::draws`) where its kept triangles lie, None for a draw drawn as uploaded.
#[derive(Default)]
pub(crate) struct CulledIndices {
    pub buffer: Option<Buffer>,
    pub draws: Vec<Option<CulledDraw>>,
}

impl CulledIndices {
    /// The buffer and the ranges of draw `index`'s kept triangles, where this frame drew it
    /// culled with the same runs (`eye`).
    pub(crate) fn of(&self, index: usize, eye: Option<(DVec3, f64)>) -> Option<(&Buffer, &[u32])> {
        let draw = self.draws.get(index)?.as_ref()?;
        let buffer = self.buffer.as_ref()?;
        (draw.eye == eye).then_some((buffer, &draw.offsets[..]))
    }
}

/// The ranges of `offsets` (a `CulledDraw`'s) that the index ranges `ranges` of a draw
/// (first index counted from the draw's first, index count; each a whole number of its
/// `clusters`) keep: one per range, empty ones left out. None where a range does not start
/// and end at clusters' bounds (it is then drawn as uploaded).
pub(crate) fn kept_ranges(
    clusters: &[Cluster],
    offsets: &[u32],
    ranges: &[(u32, u32)],
) -> Option<Vec<(u32, u32)>> {
    let mut kept = Vec::with_capacity(ranges.len());
    let cluster_at = |first_triangle: u32| -> Option<usize> {
        let k = clusters.partition_point(|c| c.first < first_triangle);
        match clusters.get(k) {
            Some(c) if c.first == first_triangle => Some(k),
            None if clusters.last().is_some_and(|c| c.first + c.count == first_triangle) => {
                Some(clusters.len())
            }
            _ => None,
        }
    };
    for &(first, count) in ranges {
        if first % 3 != 0 || count % 3 != 0 {
            return None;
        }
        let start = cluster_at(first / 3)?;
        let end = cluster_at((first + count) / 3)?;
        let (a, b) = (*offsets.get(start)?, *offsets.get(end)?);
        if b > a {
            kept.push((a, b - a));
        }
    }
    Some(kept)
}
