//! The pure part of applying a scene to an upload (`GpuScene::apply`): from the scene, the
//! facts the upload keeps of its geometry and two device limits, everything a frame reads
//! that is not geometry: the feature key, the objects' and the lights' bytes, each draw's
//! material and visibility and light list, the objects' world boxes, and which vectors may be
//! normalised plainly. No device and no allocation on it: `apply` compares the result with
//! what the upload holds and allocates (light buffers, shadow maps) only where it changed.

use glam::DVec3;

use super::clusters::Cluster;
use super::features::{self, SceneFeatures};
use super::interface::LIGHT_BYTES;
use super::light_lists::{self, LightLists};
use super::types::{sorted_lights, GpuMaterial, GpuObject, LightCounts};
use super::uploaded::Draw;
use crate::error::{Error, Result, Setting};
use crate::model::{Light, LightKind, Scene, Transform};
use crate::vulkan::pod::slice_bytes;

/// What an upload keeps of its geometry that the derivation reads, per object unless said.
pub(crate) struct Geometry<'a> {
    /// How many objects were uploaded.
    pub objects: usize,
    /// Every draw (an object has one per material group).
    pub draws: &'a [Draw],
    /// The mesh's box in its own space; None: no vertex.
    pub local_boxes: &'a [Option<(DVec3, DVec3)>],
    /// Its corner normals agree within a right angle (`features::normals_agree`).
    pub normals_agree: &'a [bool],
    /// The mesh is one convex shape.
    pub convex: &'a [bool],
    /// Each draw's runs (`gpu::clusters`; none for a draw of few triangles), in `draws`' order.
    pub clusters: Vec<&'a [Cluster]>,
}

/// The device limits the light lists are laid out by.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Limits {
    /// `maxUniformBufferRange`: the most the light block may view.
    pub max_uniform_range: u64,
    /// `minUniformBufferOffsetAlignment`: where each draw's list may start.
    pub uniform_alignment: u64,
}

/// Everything of a scene a frame reads that is not geometry (see the module).
#[derive(Debug)]
pub(crate) struct SceneState {
    pub features: SceneFeatures,
    pub object_bytes: Vec<u8>,
    /// Each draw's material and visibility, in the upload's draw order.
    pub draws: Vec<(GpuMaterial, bool)>,
    /// Each object's transform and visibility.
    pub placements: Vec<(Transform, bool)>,
    /// The visible objects' world boxes.
    pub world_boxes: Vec<(DVec3, DVec3)>,
    /// Bytes the light block views from each draw's offset (`block_range`).
    pub block_range: u64,
    pub light_lists: LightLists,
    /// The light buffer's contents: every list, with room for the block after the last.
    pub light_bytes: Vec<u8>,
    pub light_counts: LightCounts,
    /// Every point and spot light lies apart from every visible object's box.
    pub lights_apart: bool,
    /// Every visible object's normals agree and its transform keeps angles.
    pub normals_plain: bool,
    /// Exactly one object is visible, and it is convex.
    pub one_convex_object: bool,
    pub ambient: DVec3,
}

/// A dense draw's runs for the light lists, where its transform keeps the f32 arithmetic of
/// normals near the exact one: scales within 100x of each other (the inverse transpose of a
/// worse-conditioned one can turn a normal by more than the runs' margin).
fn facing<'a>(clusters: &'a [Cluster], transform: &Transform) -> Option<light_lists::Facing<'a>> {
    let s = transform.scale.abs();
    let (least, most) = (s.min_element(), s.max_element());
    let conditioned = least > 0.0 && most.is_finite() && most <= 100.0 * least;
    let to_object = transform.matrix().inverse();
    (conditioned && to_object.is_finite()).then_some(light_lists::Facing { clusters, to_object })
}

/// Bytes the light block views from each draw's offset: the scene's every direct light, at
/// least one light's worth (the block is declared with at least one), at most what a uniform
/// binding may view (pipelines read the block only when all their lights fit).
pub(crate) fn block_range(max_uniform_range: u64, lights: &[Light]) -> u64 {
    let direct = lights.iter().filter(|l| l.kind != LightKind::Ambient).count();
    (direct as u64 * LIGHT_BYTES).max(LIGHT_BYTES).min(max_uniform_range)
}

impl SceneState {
    /// The state of `scene` for an upload of `geometry`; an error where the scene has not the
    /// upload's objects.
    pub fn derive(scene: &Scene, geometry: &Geometry, limits: Limits) -> Result<SceneState> {
        let count = geometry.objects;
        if scene.objects.len() != count {
            return Err(Error::invalid(
                Setting::Meshes,
                format!(
                    "{} objects for an upload of {count} meshes given in code: its update keeps the objects (upload the meshes again to change them)",
                    scene.objects.len(),
                ),
            ));
        }
        let object_of = |draw: &Draw| scene.objects.get(draw.object_index as usize);
        // The materials of visible objects' own groups call for effects too.
        let groups: Vec<crate::model::Material> = geometry
            .draws
            .iter()
            .filter(|d| object_of(d).is_some_and(|o| o.visible))
            .filter_map(|d| d.group_material)
            .collect();
        let features = SceneFeatures::of_with(&scene.visible_objects(), &groups);

        let (lights, light_counts) = sorted_lights(&scene.lights);
        let objects: Vec<GpuObject> =
            scene.objects.iter().map(|o| GpuObject::new(&o.transform)).collect();
        let draws: Vec<(GpuMaterial, bool)> = geometry
            .draws
            .iter()
            .map(|d| match object_of(d) {
                Some(o) => {
                    (GpuMaterial::new(d.group_material.as_ref().unwrap_or(&o.material)), o.visible)
                }
                None => (d.material, false),
            })
            .collect();
        let placements = scene.objects.iter().map(|o| (o.transform, o.visible)).collect();
        // Each visible object's box in the world (None: hidden, or no vertex).
        let object_boxes: Vec<Option<(DVec3, DVec3)>> = scene
            .objects
            .iter()
            .zip(geometry.local_boxes)
            .map(|(o, b)| {
                b.filter(|_| o.visible).map(|b| features::world_box(&o.transform.matrix(), b))
            })
            .collect();
        let world_boxes: Vec<(DVec3, DVec3)> = object_boxes.iter().flatten().copied().collect();

        // Each draw's own list of the lights that reach its box, where the block holds every
        // light (pipelines that read the storage buffer, or the uber pipeline, read the full
        // list at its start).
        let block_range = block_range(limits.max_uniform_range, &scene.lights);
        let fits = lights.len() as u64 * LIGHT_BYTES <= block_range;
        let spaces: Vec<light_lists::DrawSpace> = geometry
            .draws
            .iter()
            .zip(&draws)
            .enumerate()
            .map(|(k, (d, &(material, visible)))| light_lists::DrawSpace {
                world_box: object_boxes.get(d.object_index as usize).copied().flatten(),
                material,
                facing: geometry
                    .clusters
                    .get(k)
                    .filter(|c| visible && !c.is_empty())
                    .zip(object_of(d))
                    .and_then(|(clusters, o)| facing(clusters, &o.transform)),
            })
            .collect();
        let reach = light_counts.point + light_counts.spot > 0;
        let light_lists = if fits && reach {
            light_lists::build(&lights, light_counts, &spaces, limits.uniform_alignment)
        } else {
            let why = match reach {
                true => light_lists::NoCulling::TooManyLights,
                false => light_lists::NoCulling::NoLights,
            };
            LightLists::full(&lights, light_counts, spaces.len(), why)
        };
        // Every list's offset, with the block's range after it, lies inside the buffer.
        let mut light_bytes = light_lists.bytes();
        let last = light_lists.lists.iter().map(|l| l.offset).max().unwrap_or(0);
        light_bytes.resize(light_bytes.len().max((last + block_range) as usize), 0);

        let lights_apart = scene
            .lights
            .iter()
            .filter(|l| matches!(l.kind, LightKind::Point | LightKind::Spot))
            .all(|l| features::apart_from(l.position, &world_boxes));
        // Rotations, uniform scales and mirrors keep the angles between normals; a scale
        // within 1e-6..1e6 keeps a transformed unit normal's squared length (1 / scale^2)
        // in range too.
        let keeps_angles = |s: DVec3| {
            s.x.abs() == s.y.abs() && s.y.abs() == s.z.abs() && (1e-6..=1e6).contains(&s.x.abs())
        };
        let normals_plain = scene
            .objects
            .iter()
            .zip(geometry.normals_agree)
            .filter(|(o, _)| o.visible)
            .all(|(o, &agree)| agree && keeps_angles(o.transform.scale));
        let mut visible = scene.objects.iter().zip(geometry.convex).filter(|(o, _)| o.visible);
        let one_convex_object = matches!((visible.next(), visible.next()), (Some((_, true)), None));

        Ok(SceneState {
            features,
            object_bytes: slice_bytes(&objects).to_vec(),
            draws,
            placements,
            world_boxes,
            block_range,
            light_lists,
            light_bytes,
            light_counts,
            lights_apart,
            normals_plain,
            one_convex_object,
            ambient: scene.ambient_sum(),
        })
    }
}

#[cfg(test)]
mod tests;
