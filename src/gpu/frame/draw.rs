//! Drawing a pass's objects: each mesh's vertex streams bound where the mesh changes, each
//! draw's light list and texture maps where they change, its push constants, and the runs of
//! its triangles that face the eye (`gpu::clusters`).

use super::super::clusters;
use super::super::clusters::{draw_eye, draw_eye_position};
use super::super::interface::SHADER_STAGES;
use super::super::kept::{kept_ranges, CulledIndices};
use super::super::mesh_block::MeshBlock;
use super::super::options::FrameSettings;
use super::super::pipelines::Layouts;
use super::super::plan::runs_have_lists;
use super::super::textures::NO_MAPS;
use super::super::types::DrawPush;
use super::super::uploaded::{Draw, GpuScene};
use super::bind_sets;
use crate::error::{Error, Result};
use crate::model::ShadingModel;
use crate::vulkan::buffer::Buffer;
use crate::vulkan::pipeline::{Pipeline, PipelineLayout};
use crate::vulkan::recorder::Recorder;

/// The variant's vertex streams and triangles, and every object drawn with its material; with
/// list pipelines (light culling), each with its list's pipeline and lights.
pub(super) fn draw_scene<'a>(
    recorder: &mut Recorder<'a>,
    layouts: &'a Layouts,
    (pipeline, list_pipelines): (&'a Pipeline, Option<&[&'a Pipeline]>),
    scene: &'a GpuScene,
    slot: usize,
    model: ShadingModel,
    settings: &FrameSettings,
) -> Result<u64> {
    // The variant's vertex streams and triangles, per mesh (the renderer checked that the
    // upload has them).
    let variant = super::super::variant_of(model);
    let flat = variant.needs_flat_buffers();
    // With vertex colours every block has their stream (`GpuScene::vertex_colors`), and the
    // pipeline reads it: a block without one is not drawn (it cannot be, by construction).
    let (colors, textured) = (scene.vertex_colors, scene.textured);
    let streams = move |block: &'a MeshBlock| {
        let (second, third, fourth, indices) = match (flat, &block.flat) {
            (true, f) => {
                f.as_ref().map(|f| (&f.corners, f.tints.as_ref(), f.uvs.as_ref(), &f.indices))?
            }
            _ => (
                block.normals.as_ref()?,
                block.colors.as_ref(),
                block.uvs.as_ref(),
                block.indices.as_ref()?,
            ),
        };
        let third = if colors { Some(third?) } else { None };
        let fourth = if textured { Some(fourth?) } else { None };
        Some(Streams { first: &block.positions, second: Some(second), third, fourth, indices })
    };
    let shadowed = scene.slots.get(slot).is_some_and(|s| s.shadows.is_some());
    let layout = layouts.get(shadowed, textured);
    recorder.bind_pipeline(pipeline);
    bind_sets(recorder, layout, scene, slot, 0)?;
    let eye = draw_eye_position(settings);
    // The list bound now: a draw of another list binds its pipeline and its lights.
    let mut bound = 0;
    let mut bound_pipeline = pipeline;
    // The maps bound now (textured: each draw's own, white for a draw without).
    let mut bound_maps = None;
    let (filter, mip_levels) = (settings.shading.texture_filter, settings.shading.mip_levels);
    // Gouraud and Phong draw a dense draw's runs with their own lists (where the plan has
    // their pipelines), where its shading normals are the vertices' (no normal map).
    let lists_drawn = list_pipelines.map_or(0, |p| p.len());
    let with_runs = lists_drawn > scene.light_lists.draw_lists
        && runs_have_lists(settings, scene.triangle_count);
    let of_runs = |index: usize| {
        let mapped = textured
            && scene.draws.get(index).is_some_and(|d| scene.textures.normal_scale(d.maps) != 0.0);
        let lists = scene.light_lists.of_cluster.get(index).filter(|_| with_runs && !mapped);
        lists.filter(|l| !l.is_empty()).map(|l| &l[..])
    };
    let lists = |recorder: &mut Recorder<'a>, index: usize, run_list: Option<u32>| {
        if let Some(pipelines) = list_pipelines {
            let list = match run_list {
                Some(list) => list as usize,
                None => scene.light_lists.of_draw.get(index).copied().unwrap_or(0),
            };
            if list != bound {
                let pipeline = *pipelines
                    .get(list)
                    .ok_or(Error::internal("a light list without its pipeline"))?;
                // Lists padded to the same counts share a pipeline: only their lights move.
                if !std::ptr::eq(pipeline, bound_pipeline) {
                    recorder.bind_pipeline(pipeline);
                    bound_pipeline = pipeline;
                }
                bind_sets(recorder, layout, scene, slot, list)?;
                bound = list;
            }
        }
        if textured {
            let maps = scene.draws.get(index).map_or(NO_MAPS, |d| d.maps);
            // A draw without maps reads the white ones (index 0).
            let at = if maps == NO_MAPS { 0 } else { maps };
            if bound_maps != Some(at) {
                let maps = scene.textures.maps.get(at as usize);
                let maps = maps.ok_or(Error::internal("a draw's texture maps are not uploaded"))?;
                let set = maps.1.set(filter, mip_levels)?;
                recorder.bind_set_at(layout, if shadowed { 2 } else { 1 }, set);
                bound_maps = Some(at);
            }
        }
        Ok(())
    };
    let push = |draw: &Draw| DrawPush {
        object_index: draw.object_index,
        material: draw.material,
        normal_scale: scene.textures.normal_scale(draw.maps),
        ..DrawPush::default()
    };
    // The small triangles left out (`gpu::small_triangles`), where the frame culls them.
    let culled = scene.slots.get(slot).map(|s| &s.culled);
    let parts = Parts { keep: |_: &Draw| true, of_runs, before: lists, push, culled };
    draw_objects(recorder, layout, streams, scene, eye, parts)
}

/// What `draw_objects` asks of its pass: which draws it draws (`keep`), each draw's runs'
/// light lists (`of_runs`, given its index in `scene.draws`: one per cluster, or None), what
/// to bind before a draw's triangles of one list (`before`: given the draw's index and the
/// runs' list, None for the draw's own), the push constants of a draw (`push`), and the
/// frame's kept small triangles (`culled`: None for a pass that draws every triangle).
pub(super) struct Parts<'a, K, L, B, P> {
    pub keep: K,
    pub of_runs: L,
    pub before: B,
    pub push: P,
    pub culled: Option<&'a CulledIndices>,
}

/// A pass that binds nothing per draw and draws every run with its draw's list.
pub(super) fn plain_parts<'a, K, B, P>(
    keep: K,
    before: B,
    push: P,
) -> Parts<'a, K, impl Fn(usize) -> Option<&'a [u32]>, B, P> {
    Parts { keep, of_runs: |_| None, before, push, culled: None }
}

/// One mesh's vertex streams and triangles as a pass binds them.
pub(super) struct Streams<'a> {
    pub first: &'a Buffer,
    pub second: Option<&'a Buffer>,
    /// The vertex colours (binding 2), where the pipeline reads them.
    pub third: Option<&'a Buffer>,
    /// The texture coordinates (the binding after the others), where the pipeline reads them.
    pub fourth: Option<&'a Buffer>,
    pub indices: &'a Buffer,
}

/// Draws every visible object that `parts.keep` keeps with the push constants `parts.push`
/// gives it, binding its mesh's `streams` where the mesh changes (a mesh without them is not
/// drawn), after `parts.before` has bound what else it needs; with `eye` (back faces culled),
/// without the clusters that face away from it (`gpu::clusters`); a draw whose runs have light
/// lists (`parts.of_runs`) in a part for each list, each part's triangles in their order.
/// Returns the triangles drawn.
pub(super) fn draw_objects<'a, K, L, B, P>(
    recorder: &mut Recorder<'a>,
    layout: &'a PipelineLayout,
    streams: impl Fn(&'a MeshBlock) -> Option<Streams<'a>>,
    scene: &'a GpuScene,
    eye: Option<glam::DVec3>,
    mut parts: Parts<'a, K, L, B, P>,
) -> Result<u64>
where
    K: Fn(&Draw) -> bool,
    L: Fn(usize) -> Option<&'a [u32]>,
    B: FnMut(&mut Recorder<'a>, usize, Option<u32>) -> Result<()>,
    P: Fn(&Draw) -> DrawPush,
{
    let mut triangles = 0u64;
    let mut bound: Option<u32> = None;
    // The index buffer bound: a block's own (by its number) or the kept small triangles'.
    let mut bound_indices: Option<Option<u32>> = None;
    let keep = &parts.keep;
    let drawn =
        scene.draws.iter().enumerate().filter(|(_, d)| d.index_count > 0 && d.visible && keep(d));
    for (index, draw) in drawn {
        let Some(block) = scene.blocks.get(draw.block as usize) else { continue };
        let Some(mesh) = streams(block) else { continue };
        if bound != Some(draw.block) {
            let buffers: Vec<&'a Buffer> = [Some(mesh.first), mesh.second, mesh.third, mesh.fourth]
                .into_iter()
                .flatten()
                .collect();
            recorder.bind_vertex_buffers(&buffers);
            bound = Some(draw.block);
        }
        let placement = scene.placements.get(draw.object_index as usize);
        let clusters = block.clusters.get(draw.group as usize).map_or(&[][..], |c| &c[..]);
        let run_lists = (parts.of_runs)(index).filter(|l| l.len() == clusters.len());
        let eye = draw_eye(eye, placement.map(|p| &p.0), clusters);
        let culled = parts.culled.and_then(|c| c.of(index, eye));
        let source = culled.map_or(Some(draw.block), |_| None);
        if bound_indices != Some(source) {
            recorder.bind_index_buffer(culled.map_or(mesh.indices, |c| c.0));
            bound_indices = Some(source);
        }
        // Each run: its first index, its indices and its list (None: the draw's).
        let mut runs = match clusters.is_empty() || (eye.is_none() && run_lists.is_none()) {
            true => vec![(draw.first_index, draw.index_count, None)],
            false => clusters::runs(clusters, eye, run_lists)
                .into_iter()
                .map(|(first, count, list)| (draw.first_index + 3 * first, 3 * count, list))
                .collect(),
        };
        // The runs of one list together, each list's in their order: a part for each list,
        // not one wherever the list changes (on lavapipe each draw with another pipeline
        // costs tens of microseconds). Only exact depth ties between a draw's own triangles
        // could see the order, and the triangles of one list are still drawn in theirs.
        if run_lists.is_some() {
            runs.sort_by_key(|r| r.2);
        }
        // Each part: the runs that follow each other with one list.
        let mut rest = &runs[..];
        while let Some(&(_, _, list)) = rest.first() {
            let length = rest.iter().take_while(|r| r.2 == list).count();
            let (part, next) = rest.split_at(length);
            rest = next;
            (parts.before)(recorder, index, list)?;
            recorder.push_constants(layout, SHADER_STAGES, &(parts.push)(draw));
            let mut ranges: Vec<(u32, u32)> =
                part.iter().map(|&(first, count, _)| (first, count)).collect();
            if let Some((_, offsets)) = culled {
                // The same runs, each its kept triangles in the frame's buffer.
                let from_draw: Vec<(u32, u32)> = ranges
                    .iter()
                    .map(|&(first, count)| (first.saturating_sub(draw.first_index), count))
                    .collect();
                ranges = kept_ranges(clusters, offsets, &from_draw)
                    .ok_or(Error::internal("a run's kept small triangles are missing"))?;
            }
            recorder.draw_indexed_runs(&ranges, 0)?;
            triangles += ranges.iter().map(|&(_, count)| u64::from(count) / 3).sum::<u64>();
        }
    }
    Ok(triangles)
}
