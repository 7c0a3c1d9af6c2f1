//! A scene uploaded once: vertex streams, indices, objects, lights and the flat pre-pass's
//! face colours in device-local buffers, a host-visible frame uniform, and one descriptor set.
//! Dropping it frees them (the set's pool first); it holds the device alive.

use glam::DVec3;
use std::sync::Arc;

use crate::error::{Error, Result};
use crate::gpu_types::{slice_bytes, GpuObject, GpuShadowView};
use crate::mesh::Mesh;
use crate::scene::Scene;
use crate::vulkan::buffer::{Buffer, BufferDesc};
use crate::vulkan::descriptor::{DescriptorSet, SceneBindings};
use crate::vulkan::device::Device;
use crate::vulkan::pipeline::PipelineLayout;
use crate::vulkan::shadow::ShadowMaps;

/// One object's draw: its ranges in the shared buffers.
#[derive(Clone, Copy, Debug)]
pub struct Draw {
    pub object_index: u32,
    pub first_index: u32,
    pub index_count: u32,
    pub vertex_offset: i32,
    pub first_triangle: u32,
}

pub struct GpuScene {
    pub(crate) positions: Buffer,
    /// None for a flat-only upload: no normal buffer is made.
    pub(crate) normals: Option<Buffer>,
    pub(crate) indices: Buffer,
    pub(crate) frame: Buffer,
    pub(crate) descriptors: DescriptorSet,
    pub(crate) draws: Vec<Draw>,
    pub(crate) ambient: DVec3,
    pub(crate) light_counts: crate::gpu_types::LightCounts,
    pub triangle_count: u64,
    pub vertex_count: u64,
    /// Whether vertex normals were uploaded (not for a flat-only upload).
    pub has_normals: bool,
    /// What the scene calls for: what its pipelines are specialized to.
    pub features: crate::features::SceneFeatures,
    /// Why flat shading cannot render this scene on this device, if it cannot.
    pub flat_unsupported: Option<String>,
    /// The shadow maps, only where some light casts shadows.
    pub(crate) shadows: Option<ShadowMaps>,
    // Bound through the descriptor set only; kept alive with it.
    _lights: Buffer,
    _objects: Buffer,
    _face_colors: Buffer,
    _placeholder: Option<Buffer>,
}

fn too_large(what: &str) -> Error {
    Error::setting("scene", format!("too many {what} for 32-bit indices"))
}

impl GpuScene {
    /// How many lights cast shadows (one shadow pass each per frame).
    pub fn shadow_map_count(&self) -> u32 {
        self.shadows.as_ref().map_or(0, |s| s.layers)
    }

    /// Device memory taken by shadow maps, in bytes (0 without shadowed lights).
    pub fn shadow_map_bytes(&self) -> u64 {
        self.shadows.as_ref().map_or(0, ShadowMaps::bytes)
    }

    pub(crate) fn new(
        device: &Arc<Device>,
        layout: &PipelineLayout,
        scene: &Scene,
        meshes: &[Mesh],
    ) -> Result<GpuScene> {
        let mut positions: Vec<[f32; 3]> = Vec::new();
        let mut normals: Vec<[f32; 3]> = Vec::new();
        let mut indices: Vec<u32> = Vec::new();
        let mut draws = Vec::with_capacity(meshes.len());
        let mut triangles: u64 = 0;
        for (object_index, mesh) in meshes.iter().enumerate() {
            let first_index = u32::try_from(indices.len()).map_err(|_| too_large("indices"))?;
            let vertex_offset =
                i32::try_from(positions.len()).map_err(|_| too_large("vertices"))?;
            let index_count =
                u32::try_from(mesh.indices.len()).map_err(|_| too_large("indices"))?;
            draws.push(Draw {
                object_index: object_index as u32,
                first_index,
                index_count,
                vertex_offset,
                first_triangle: u32::try_from(triangles).map_err(|_| too_large("triangles"))?,
            });
            positions.extend_from_slice(&mesh.positions);
            normals.extend_from_slice(&mesh.normals);
            indices.extend_from_slice(&mesh.indices);
            triangles += mesh.triangle_count() as u64;
        }
        let objects: Vec<GpuObject> =
            scene.objects.iter().map(|o| GpuObject::new(&o.transform, &o.material)).collect();
        let (lights, light_counts) = crate::gpu_types::sorted_lights(&scene.lights);

        // Only the flat pre-pass reads positions, indices and face colours as storage buffers,
        // whose bindings the device caps at maxStorageBufferRange. A scene beyond it still
        // renders with Gouraud and Phong shading; flat says why it cannot.
        let max_range = device.info.limits.max_storage_buffer_range as u64;
        let face_bytes = triangles * 32;
        let flat_unsupported = [
            ("face colours", face_bytes),
            ("positions", positions.len() as u64 * 12),
            ("indices", indices.len() as u64 * 4),
        ]
        .into_iter()
        .find(|&(_, bytes)| bytes > max_range)
        .map(|(what, bytes)| {
            format!(
                "flat shading of this scene needs {bytes} bytes of {what} in one storage buffer; \
                 the device allows {max_range} (maxStorageBufferRange); use gouraud or phong"
            )
        });
        let position_buffer = Buffer::with_data(
            device,
            &BufferDesc::vertex("positions", positions.len() as u64 * 12),
            slice_bytes(&positions),
        )?;
        let normal_buffer = if normals.is_empty() {
            None
        } else {
            Some(Buffer::with_data(
                device,
                &BufferDesc::vertex("normals", normals.len() as u64 * 12),
                slice_bytes(&normals),
            )?)
        };
        let index_buffer = Buffer::with_data(
            device,
            &BufferDesc::index("indices", indices.len() as u64 * 4),
            slice_bytes(&indices),
        )?;
        let objects_buffer = Buffer::with_data(
            device,
            &BufferDesc::storage("objects", std::mem::size_of_val(objects.as_slice()) as u64),
            slice_bytes(&objects),
        )?;
        let lights_buffer = Buffer::with_data(
            device,
            &BufferDesc::storage("lights", std::mem::size_of_val(lights.as_slice()) as u64),
            slice_bytes(&lights),
        )?;
        let placeholder = match flat_unsupported {
            Some(_) => Some(Buffer::new(device, &BufferDesc::storage("unused flat bindings", 16))?),
            None => None,
        };
        let face_colors = Buffer::new(
            device,
            &BufferDesc::storage(
                "face colours",
                if placeholder.is_some() { 16 } else { face_bytes },
            ),
        )?;
        let frame = Buffer::new(
            device,
            &BufferDesc::uniform("frame", std::mem::size_of::<crate::gpu_types::GpuFrame>() as u64),
        )?;
        let descriptors = DescriptorSet::new(
            device,
            &layout.set_layout,
            &SceneBindings {
                frame: &frame,
                lights: &lights_buffer,
                objects: &objects_buffer,
                face_colors: &face_colors,
                positions: placeholder.as_ref().unwrap_or(&position_buffer),
                indices: placeholder.as_ref().unwrap_or(&index_buffer),
            },
        )?;
        let shadowed = crate::shadow::shadowed(&scene.lights);
        let shadows = if shadowed.is_empty() {
            None
        } else {
            let (centre, radius) = crate::shadow::bounds(scene, meshes);
            let size = crate::shadow::SHADOW_MAP_SIZE;
            let views: Vec<GpuShadowView> = shadowed
                .iter()
                .filter_map(|l| crate::shadow::view(l, centre, radius, size))
                .map(|v| GpuShadowView::new(&v, size))
                .collect();
            Some(ShadowMaps::new(device, &layout.shadow_set_layout, size, &views)?)
        };
        Ok(GpuScene {
            shadows,
            positions: position_buffer,
            normals: normal_buffer,
            indices: index_buffer,
            frame,
            descriptors,
            draws,
            ambient: scene.ambient_sum(),
            light_counts,
            triangle_count: triangles,
            vertex_count: positions.len() as u64,
            _lights: lights_buffer,
            _objects: objects_buffer,
            has_normals: !normals.is_empty() || positions.is_empty(),
            features: crate::features::SceneFeatures::of(scene),
            flat_unsupported,
            _face_colors: face_colors,
            _placeholder: placeholder,
        })
    }
}
