//! Uploads and updates: the scene's meshes built (one per distinct mesh key: instances share
//! one) and written into blocks of their own (`gpu::mesh_block`), and updates that take any
//! scene, building and uploading only the meshes no block holds yet.

use std::borrow::Cow;
use std::sync::Arc;

use super::{Renderer, Result};
use crate::error::{Error, Setting};
use crate::gpu::mesh_block::{BlockInput, MeshBlock};
use crate::gpu::prepared::{Analysis, PreparedMeshes};
use crate::gpu::update::UpdateReport;
use crate::gpu::uploaded::GpuScene;
use crate::model::mesh::Mesh;
use crate::model::scene::mesh_key::KeyIndex;
use crate::model::scene::MeshKey;
use crate::model::{ColorFormat, RenderSettings, Scene, ShadingModel};

impl Renderer {
    /// Builds every object's mesh on the CPU and uploads the scene for the shading variants
    /// `variants` (`&ShadingModel::ALL`: every one): only what they read is built and uploaded
    /// (flat alone needs no vertex normals; without flat, none of flat's provoking-vertex
    /// buffers). Objects whose meshes are built from equal keys (`Object::mesh_key`: instances
    /// of one shape or file) share one mesh, built and uploaded once. Rendering a variant the
    /// upload was not made for is an error.
    pub fn upload(&self, scene: &Scene, variants: &[ShadingModel]) -> Result<GpuScene> {
        // Before the meshes are built: nothing of them could reach the device.
        self.device.alive()?;
        self.check_budget(scene, variants)?;
        scene.check()?;
        let normals = ShadingModel::any_needs_normals(variants);
        let (meshes, objects, keys) = crate::model::mesh::distinct_meshes(scene, normals)?;
        self.upload_shared(scene, meshes, None, (objects, keys), variants)
    }

    /// The upload of meshes shared by objects (each object's mesh and each mesh's key), with
    /// their analysis where it was made ahead.
    fn upload_shared(
        &self,
        scene: &Scene,
        meshes: Vec<Mesh>,
        analysis: Option<Vec<Analysis>>,
        (objects, keys): (Vec<u32>, Vec<MeshKey>),
        variants: &[ShadingModel],
    ) -> Result<GpuScene> {
        let fits = objects.len() == scene.objects.len()
            && meshes.len() == keys.len()
            && objects
                .iter()
                .zip(&scene.objects)
                .all(|(&m, o)| keys.get(m as usize).is_some_and(|key| *key == o.mesh_key()));
        if !fits {
            return Err(Error::invalid(
                Setting::Meshes,
                "the prepared meshes were made for another scene's objects (PreparedMeshes::of_scene)",
            ));
        }
        let mut checked = vec![false; meshes.len()];
        for (object_index, &mesh) in objects.iter().enumerate() {
            if let (Some(seen), Some(m)) =
                (checked.get_mut(mesh as usize), meshes.get(mesh as usize))
            {
                if !*seen {
                    self.check_mesh(m, object_index, variants)?;
                    *seen = true;
                }
            }
        }
        let mut analyses = analysis.unwrap_or_default().into_iter();
        let inputs = meshes
            .into_iter()
            .map(|m| BlockInput { mesh: Cow::Owned(m), analysis: analyses.next() })
            .collect();
        self.upload_blocks(scene, inputs, objects, Some(keys), variants)
    }

    /// Uploads a scene whose meshes are already built (one per object, in order) for the
    /// shading variants `variants`; vertex normals are uploaded where the meshes have them.
    ///
    /// Meshes given by value (a `Vec<Mesh>`) are kept in part (the positions the shadow maps
    /// are fitted to); borrowed ones (`&meshes`) are copied that far.
    pub fn upload_meshes<'m>(
        &self,
        scene: &Scene,
        meshes: impl Into<Cow<'m, [Mesh]>>,
        variants: &[ShadingModel],
    ) -> Result<GpuScene> {
        self.upload_from(scene, meshes.into(), None, variants)
    }

    /// Uploads meshes checked and analysed beforehand (`PreparedMeshes`, made without a
    /// device: on a thread that loads assets, or while the device starts), as `upload_meshes`
    /// uploads the same meshes by value (as `upload` uploads the scene, for
    /// `PreparedMeshes::of_scene`): the same images, with less to do here.
    pub fn upload_prepared(
        &self,
        scene: &Scene,
        prepared: PreparedMeshes,
        variants: &[ShadingModel],
    ) -> Result<GpuScene> {
        let PreparedMeshes { meshes, analysis, shared } = prepared;
        match shared {
            Some(shared) => {
                scene.check()?;
                self.upload_shared(scene, meshes, Some(analysis), shared, variants)
            }
            None => self.upload_from(scene, Cow::Owned(meshes), Some(analysis), variants),
        }
    }

    /// The upload of meshes given in code, with their analysis where it was made ahead (and
    /// they were checked then): one block per object.
    fn upload_from(
        &self,
        scene: &Scene,
        meshes: Cow<'_, [Mesh]>,
        analysis: Option<Vec<Analysis>>,
        variants: &[ShadingModel],
    ) -> Result<GpuScene> {
        if meshes.len() != scene.objects.len() {
            return Err(Error::invalid(
                Setting::Meshes,
                format!("{} meshes for {} objects", meshes.len(), scene.objects.len()),
            ));
        }
        scene.check()?;
        let ahead = analysis.is_some();
        for (index, mesh) in meshes.iter().enumerate() {
            if !ahead {
                mesh.check(index)?;
            }
            self.check_mesh(mesh, index, variants)?;
        }
        let mut analyses = analysis.unwrap_or_default().into_iter();
        let inputs: Vec<BlockInput<'_>> = match meshes {
            Cow::Owned(meshes) => meshes
                .into_iter()
                .map(|m| BlockInput { mesh: Cow::Owned(m), analysis: analyses.next() })
                .collect(),
            Cow::Borrowed(meshes) => meshes
                .iter()
                .map(|m| BlockInput { mesh: Cow::Borrowed(m), analysis: analyses.next() })
                .collect(),
        };
        let object_blocks = (0..inputs.len() as u32).collect();
        self.upload_blocks(scene, inputs, object_blocks, None, variants)
    }

    fn upload_blocks(
        &self,
        scene: &Scene,
        inputs: Vec<BlockInput<'_>>,
        object_blocks: Vec<u32>,
        keys: Option<Vec<MeshKey>>,
        variants: &[ShadingModel],
    ) -> Result<GpuScene> {
        self.device.alive()?;
        let uploaded = self.upload_blocks_now(scene, inputs, object_blocks, keys, variants);
        self.device.note(uploaded)
    }

    /// `upload_blocks` on a device not known lost.
    fn upload_blocks_now(
        &self,
        scene: &Scene,
        inputs: Vec<BlockInput<'_>>,
        object_blocks: Vec<u32>,
        keys: Option<Vec<MeshKey>>,
        variants: &[ShadingModel],
    ) -> Result<GpuScene> {
        let flat = crate::gpu::any_needs_flat_buffers(variants);
        let import = self.options.meshes_in_place;
        let staged = self.options.staged_uploads;
        // One mesh with vertex colours: every block has their streams (one pipeline a pass).
        let colors = inputs.iter().any(|i| i.mesh.has_colors());
        // And one with texture coordinates: every block has their stream.
        let uvs = inputs.iter().any(|i| i.mesh.has_uvs());
        let blocks = MeshBlock::build(&self.device, inputs, flat, (import, staged, colors, uvs))?;
        let blocks = blocks.into_iter().map(Arc::new).collect();
        let geometry = (blocks, object_blocks);
        let mut uploaded = GpuScene::new(&self.device, &self.layouts, scene, geometry, keys, flat)?;
        uploaded.vertex_colors = colors;
        uploaded.renderer = self.id;
        uploaded.variants = variants.to_vec();
        Ok(uploaded)
    }

    /// Checks a scene's memory against the renderer's budget (`RendererDesc::max_memory`).
    fn check_budget(&self, scene: &Scene, variants: &[ShadingModel]) -> Result<()> {
        if let Some(limit) = self.max_memory {
            let settings = RenderSettings::new(scene, ColorFormat::Unorm8);
            let readback = self.options.readback;
            crate::gpu::budget::MemoryEstimate::check_files(scene, limit)?;
            crate::gpu::budget::MemoryEstimate::of(scene, &settings, readback, variants)?
                .in_flight(self.slots.len())
                .check(limit)?;
        }
        Ok(())
    }

    /// An error where a variant needs vertex normals that object `index`'s mesh lacks.
    fn check_mesh(&self, mesh: &Mesh, index: usize, variants: &[ShadingModel]) -> Result<()> {
        if let Some(&model) = variants.iter().find(|m| m.needs_normals()) {
            if !mesh.has_normals() {
                return Err(Error::invalid(
                    Setting::Meshes,
                    format!("object[{index}]'s mesh has no vertex normals, which {model:?} shading needs (upload it for flat only, or give it normals)"),
                ));
            }
        }
        Ok(())
    }

    /// Brings an upload up to date with `scene`: every light's parameters (and lights added
    /// or removed), each object's transform, material and visibility, without uploading
    /// again. An upload of the scene's own meshes (`upload`) takes any scene: objects added,
    /// removed or reordered, another geometry, normal mode, winding or mirror; only the meshes
    /// it holds no block for are built and uploaded, those no object uses any more are let go
    /// (after the frames in flight that draw them), and the tickets of frames in flight stay
    /// valid (`UpdateReport::meshes_uploaded`, `meshes_released`). An upload of meshes given
    /// in code (`upload_meshes`, `upload_prepared`) keeps its objects: another count is an
    /// error, and a changed geometry is the caller's to upload again. The next render gives
    /// what uploading `scene` from scratch would; the report says what had to be rebuilt.
    pub fn update(&mut self, uploaded: &mut GpuScene, scene: &Scene) -> Result<UpdateReport> {
        let updated = self.update_now(uploaded, scene);
        self.device.note(updated)
    }

    /// `update`, its errors not yet looked at for a lost device.
    fn update_now(&mut self, uploaded: &mut GpuScene, scene: &Scene) -> Result<UpdateReport> {
        self.owns(uploaded)?;
        scene.check()?;
        let mut reshaped = None;
        if let Some(keys) = &uploaded.block_keys {
            let same =
                uploaded.object_blocks.len() == scene.objects.len()
                    && uploaded.object_blocks.iter().zip(&scene.objects).all(|(&b, o)| {
                        keys.get(b as usize).is_some_and(|key| *key == o.mesh_key())
                    });
            if !same {
                reshaped = Some(self.reshape(uploaded, scene, false)?);
            }
        }
        // Every frame in flight has its own lights, objects and shadow maps: nothing to wait
        // for.
        let mut report = uploaded.apply(&self.device, scene)?;
        if let Some((uploaded_meshes, released, bytes)) = reshaped {
            report.objects_changed = true;
            (report.meshes_uploaded, report.meshes_released) = (uploaded_meshes, released);
            report.bytes_uploaded = bytes;
        }
        Ok(report)
    }

    /// Gives `uploaded` the objects of `scene`: blocks kept where an object's key has one,
    /// built for the keys that have none (with `anew`, for every key); returns the meshes
    /// uploaded and let go and the bytes written.
    fn reshape(
        &self,
        uploaded: &mut GpuScene,
        scene: &Scene,
        anew: bool,
    ) -> Result<(usize, usize, u64)> {
        self.check_budget(scene, &uploaded.variants)?;
        let old_keys = uploaded.block_keys.take().unwrap_or_default();
        let reused_len = old_keys.len();
        let old = KeyIndex::of(old_keys);
        let none = KeyIndex::default();
        let reusable = if anew { &none } else { &old };
        let variants = uploaded.variants.clone();
        let normals = ShadingModel::any_needs_normals(&variants);
        // The new blocks: the old ones still used, in order of first use, then the new.
        let (mut blocks, mut reused) = (Vec::new(), vec![None; reused_len]);
        let mut index = KeyIndex::default();
        let (mut object_blocks, mut inputs, mut built) = (Vec::new(), Vec::new(), Vec::new());
        let result = scene.objects.iter().enumerate().try_for_each(|(object_index, object)| {
            let key = object.mesh_key();
            if let Some(block) = index.find(&key) {
                object_blocks.push(block);
                return Ok(());
            }
            let block = blocks.len() as u32;
            match reusable.find(&key) {
                Some(was) => {
                    let kept = uploaded.blocks.get(was as usize).cloned();
                    let kept = kept.ok_or(Error::internal("a mesh key without its block"))?;
                    blocks.push(Some(kept));
                    if let Some(r) = reused.get_mut(was as usize) {
                        *r = Some(block);
                    }
                }
                None => {
                    let mesh = crate::model::mesh::object_mesh_with(object, normals)?;
                    mesh.check(object_index)?;
                    self.check_mesh(&mesh, object_index, &variants)?;
                    inputs.push(BlockInput { mesh: Cow::Owned(mesh), analysis: None });
                    built.push(block);
                    blocks.push(None);
                }
            }
            index.push(key);
            object_blocks.push(block);
            Ok::<(), Error>(())
        });
        if let Err(e) = result {
            // The upload is as it was.
            uploaded.block_keys = Some(old.into_keys());
            return Err(e);
        }
        let colors = uploaded.vertex_colors || inputs.iter().any(|i| i.mesh.has_colors());
        let uvs = uploaded.textured || inputs.iter().any(|i| i.mesh.has_uvs());
        let first = (colors && !uploaded.vertex_colors) || (uvs && !uploaded.textured);
        if first && blocks.iter().any(Option::is_some) {
            // The upload's first mesh with vertex colours (or texture coordinates): the blocks
            // kept have no such streams, so every mesh is built again with them (once; the
            // upload has them from now on).
            uploaded.block_keys = Some(old.into_keys());
            let reshaped = self.reshape(uploaded, scene, true)?;
            return Ok(reshaped);
        }
        let flat = uploaded.with_flat;
        let how = (self.options.meshes_in_place, self.options.staged_uploads, colors, uvs);
        let made = match MeshBlock::build(&self.device, inputs, flat, how) {
            Ok(made) => made,
            Err(e) => {
                uploaded.block_keys = Some(old.into_keys());
                return Err(e);
            }
        };
        let (count, bytes) = (made.len(), made.iter().map(|b| b.bytes).sum());
        for (slot, block) in built.into_iter().zip(made) {
            if let Some(place) = blocks.get_mut(slot as usize) {
                *place = Some(Arc::new(block));
            }
        }
        let blocks: Option<Vec<Arc<MeshBlock>>> = blocks.into_iter().collect();
        let blocks = blocks.ok_or(Error::internal("a block neither kept nor built"))?;
        let released = reused.iter().filter(|r| r.is_none()).count();
        uploaded.set_geometry(scene, blocks, object_blocks)?;
        uploaded.block_keys = Some(index.into_keys());
        uploaded.vertex_colors = colors;
        Ok((count, released, bytes))
    }
}
