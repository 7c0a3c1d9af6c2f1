//! Drawing a pass's objects: each mesh's vertex streams bound where the mesh changes, each
//! draw's light list and texture maps where they change, its push constants, and the runs of
//! its triangles that face the eye (`gpu::clusters`).

use super::super::clusters;
use super::super::interface::SHADER_STAGES;
use super::super::mesh_block::MeshBlock;
use super::super::options::FrameSettings;
use super::super::pipelines::Layouts;
use super::super::textures::NO_MAPS;
use super::super::types::DrawPush;
use super::super::uploaded::{Draw, GpuScene};
use super::bind_sets;
use crate::error::{Error, Result};
use crate::model::{CullMode, ShadingModel};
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
    // Back faces are culled: the runs of a dense mesh that face away are not even drawn.
    let culled = settings.shading.cull == CullMode::Back && settings.options.cluster_culling;
    let eye = culled.then_some(settings.camera.eye);
    // The list bound now: a draw of another list binds its pipeline and its lights.
    let mut bound = 0;
    // The maps bound now (textured: each draw's own, white for a draw without).
    let mut bound_maps = None;
    let (filter, mip_levels) = (settings.shading.texture_filter, settings.shading.mip_levels);
    let lists = |recorder: &mut Recorder<'a>, index: usize| {
        if let Some(pipelines) = list_pipelines {
            let list = scene.light_lists.of_draw.get(index).copied().unwrap_or(0);
            if list != bound {
                let pipeline = *pipelines
                    .get(list)
                    .ok_or(Error::internal("a light list without its pipeline"))?;
                recorder.bind_pipeline(pipeline);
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
    draw_objects(recorder, layout, streams, scene, eye, |_| true, lists, push)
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

/// Draws every visible object that `keep` keeps with the push constants `push` gives it,
/// binding its mesh's `streams` where the mesh changes (a mesh without them is not drawn),
/// after `before` (given its index in `scene.draws`) has bound what else it needs; with `eye`
/// (back faces culled), without the clusters that face away from it (`gpu::clusters`).
/// Returns the triangles drawn.
#[allow(clippy::too_many_arguments, reason = "a pass's parts, each needed once")]
pub(super) fn draw_objects<'a>(
    recorder: &mut Recorder<'a>,
    layout: &'a PipelineLayout,
    streams: impl Fn(&'a MeshBlock) -> Option<Streams<'a>>,
    scene: &'a GpuScene,
    eye: Option<glam::DVec3>,
    keep: impl Fn(&Draw) -> bool,
    mut before: impl FnMut(&mut Recorder<'a>, usize) -> Result<()>,
    push: impl Fn(&Draw) -> DrawPush,
) -> Result<u64> {
    let mut triangles = 0u64;
    let mut bound: Option<u32> = None;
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
            recorder.bind_index_buffer(mesh.indices);
            bound = Some(draw.block);
        }
        before(recorder, index)?;
        recorder.push_constants(layout, SHADER_STAGES, &push(draw));
        let placement = scene.placements.get(draw.object_index as usize);
        let clusters = block.clusters.get(draw.group as usize).map_or(&[][..], |c| &c[..]);
        let runs = match (eye, placement) {
            (Some(eye), Some((transform, _))) if !clusters.is_empty() => {
                let m = transform.matrix();
                let local = m.inverse().transform_point3(eye);
                clusters::visible_runs(clusters, local, m.determinant().signum())
                    .into_iter()
                    .map(|(first, count)| (draw.first_index + 3 * first, 3 * count))
                    .collect()
            }
            _ => vec![(draw.first_index, draw.index_count)],
        };
        recorder.draw_indexed_runs(&runs, 0)?;
        triangles += runs.iter().map(|&(_, count)| u64::from(count) / 3).sum::<u64>();
    }
    Ok(triangles)
}
