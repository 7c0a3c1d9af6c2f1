//! One mesh on the device: its vertex streams and triangles (and flat shading's) in buffers of
//! its own, with what a frame and an update read of it on the host (each draw's clusters, its
//! box, whether its normals agree, its positions for fitting the shadow maps).
//!
//! An upload holds one block per distinct mesh, and each object names its block: objects
//! whose meshes are built from equal keys (instances) share one, and an update that changes
//! the objects builds and uploads only the meshes it has no block for (removing an object
//! uploads nothing). A frame in flight holds the blocks it draws, so a block an update lets go
//! lives until the GPU is done with it.

use glam::DVec3;
use std::borrow::Cow;
use std::sync::Arc;

use super::clusters::Cluster;
use super::prepared::{draw_groups, with_normals, Analysis, FlatArrays};
use crate::error::{Error, Result, Setting};
use crate::model::mesh::{FaceGroup, Mesh};
use crate::vulkan::buffer::{Buffer, BufferDesc};
use crate::vulkan::device::Device;
use crate::vulkan::pod::slice_bytes;
use crate::vulkan::staging::Uploads;

/// A stream of at least this many bytes is read in place where it can be (below it, a copy
/// takes under a tenth of a millisecond).
const IMPORT_BYTES: usize = 1 << 20;

/// The bytes a vertex of Gouraud's and Phong's texture stream takes: its coordinate (two
/// floats) and its tangent (four). Flat's stream has the coordinate alone (8).
pub(crate) const UV_STREAM_STRIDE: u64 = 24;

pub(crate) struct FlatBuffers {
    pub indices: Buffer,
    pub corners: Buffer,
    /// In an upload with vertex colours: each triangle's colour at its provoking vertex.
    pub tints: Option<Buffer>,
    /// In a textured upload: each vertex's texture coordinate, own and copied.
    pub uvs: Option<Buffer>,
}

/// One mesh's buffers and facts (see the module). The buffers are declared first: they are
/// dropped before the arrays they may read in place.
pub(crate) struct MeshBlock {
    /// Its vertices, then (for flat) the copies its provoking-vertex layout adds.
    pub positions: Buffer,
    /// None where the mesh has no vertex normals (a flat-only upload).
    pub normals: Option<Buffer>,
    /// In an upload with vertex colours (`GpuScene::vertex_colors`), a colour per vertex for
    /// Gouraud and Phong (white where this mesh has none); else None.
    pub colors: Option<Buffer>,
    /// In a textured upload (`GpuScene::textured`), a texture coordinate and a tangent per
    /// vertex for Gouraud and Phong (`UV_STREAM_STRIDE`; zero where this mesh has none: its
    /// draws sample no map); else None.
    pub uvs: Option<Buffer>,
    /// Whether the mesh has texture coordinates of its own (its draws' maps are sampled).
    pub has_uvs: bool,
    /// The triangles as built, for Gouraud and Phong (None without normals).
    pub indices: Option<Buffer>,
    /// Flat shading's triangles, each starting with a vertex of its own (`gpu::provoking`),
    /// and for each vertex the other two corners of the triangle it starts. None where flat
    /// was not asked for.
    pub flat: Option<FlatBuffers>,
    /// Its draws: one per material group, or one for the whole mesh.
    pub groups: Vec<FaceGroup>,
    /// Each group's clusters (`gpu::clusters`); empty for a small group.
    pub clusters: Vec<Vec<Cluster>>,
    /// Its corner normals agree (`features::normals_agree`).
    pub normals_agree: bool,
    /// Its box in its own space; None for no vertex.
    pub local_box: Option<(DVec3, DVec3)>,
    /// `Mesh::convex`.
    pub convex: bool,
    pub triangles: u64,
    /// Its own vertices and flat's copies.
    pub vertices: u64,
    /// Whether its vertex normals were uploaded (or it has no vertex to need one).
    pub has_normals: bool,
    /// The bytes of the mesh's own arrays that the device reads where they are.
    pub imported_bytes: u64,
    /// The bytes of flat's arrays, made here, that the device reads where they are.
    pub made_bytes_in_place: u64,
    /// The bytes of its buffers.
    pub bytes: u64,
    /// Its vertices as built, for fitting the shadow maps; `positions` may read them in place.
    pub local_positions: Vec<[f32; 3]>,
    _held_normals: Vec<[f32; 3]>,
    /// Its triangles where `indices` reads them in place (which small-triangle culling reads
    /// too, `gpu::small_triangles`); else empty.
    pub(crate) host_indices: Vec<u32>,
    /// Flat's triangles, where its buffer reads them in place.
    pub(crate) host_flat_indices: Vec<u32>,
    /// With clusters and flat's triangles read in place: the vertex each of flat's copies
    /// copies (`ProvokingLayout::copies`), for small-triangle culling.
    pub(crate) copy_sources: Vec<u32>,
    _held_corners: Vec<[[f32; 3]; 2]>,
}

/// A mesh to make a block of: by value (its arrays may be read in place and are kept) or
/// borrowed (copied), with its analysis where it was made ahead (and the mesh checked then).
pub(crate) struct BlockInput<'m> {
    pub mesh: Cow<'m, Mesh>,
    pub analysis: Option<Analysis>,
}

fn too_large(what: &str) -> Error {
    Error::invalid(Setting::Scene, format!("too many {what} for 32-bit indices"))
}

/// A block's buffers (`B`: their indices in the upload's `Uploads` until its copies are done,
/// then the buffers), and the bytes of each stream read in place.
struct Filled<B> {
    positions: B,
    normals: Option<B>,
    colors: Option<B>,
    uvs: Option<B>,
    flat_uvs: Option<B>,
    indices: Option<B>,
    /// Flat's indices and corners.
    flat: Option<[B; 2]>,
    flat_tints: Option<B>,
    imported: [u64; 3],
    made_in_place: [u64; 2],
    bytes: u64,
}

impl Filled<usize> {
    /// The buffers themselves, taken from `buffers` (`Uploads::finish`'s, each taken once).
    fn resolve(self, buffers: &mut [Option<Buffer>]) -> Result<Filled<Buffer>> {
        let mut take = |i: usize| {
            buffers
                .get_mut(i)
                .and_then(Option::take)
                .ok_or(Error::internal("a mesh block's buffer missing from its upload"))
        };
        Ok(Filled {
            positions: take(self.positions)?,
            normals: self.normals.map(&mut take).transpose()?,
            colors: self.colors.map(&mut take).transpose()?,
            uvs: self.uvs.map(&mut take).transpose()?,
            flat_uvs: self.flat_uvs.map(&mut take).transpose()?,
            indices: self.indices.map(&mut take).transpose()?,
            flat: match self.flat {
                Some([a, b]) => Some([take(a)?, take(b)?]),
                None => None,
            },
            flat_tints: self.flat_tints.map(&mut take).transpose()?,
            imported: self.imported,
            made_in_place: self.made_in_place,
            bytes: self.bytes,
        })
    }
}

/// Fills one mesh's buffers. `owned`: the mesh is the block's to keep, so a stream that is one
/// of its arrays may be read where it is (`import`: where the device can: a CPU device such as
/// lavapipe; no copy, no fresh memory). Flat's arrays are always the block's.
/// The buffers are added to `uploads`, whose copies (where memory is not host-visible) are
/// submitted together for every mesh of the upload. `colors`: the upload has vertex colours,
/// so every mesh has their streams (white where it has none; always copied, a coloured mesh
/// being rare enough not to need reading in place).
fn fill(
    uploads: &mut Uploads,
    device: &Arc<Device>,
    mesh: &Mesh,
    flat: Option<&FlatArrays>,
    (owned, import, colors, uvs): (bool, bool, bool, bool),
) -> Result<Filled<usize>> {
    let mut stream = |desc: BufferDesc, parts: &[&[u8]], hold: bool| -> Result<(usize, u64)> {
        if let ([bytes], true, true) = (parts, hold, import) {
            if bytes.len() >= IMPORT_BYTES {
                // SAFETY: `bytes` are one array of a mesh given by value or of flat's arrays
                // made for the block: the block keeps it, unwritten, in a field dropped after
                // the buffers (`MeshBlock`'s order).
                if let Some(buffer) = unsafe { Buffer::import_host(device, &desc, bytes) }? {
                    return Ok((uploads.ready(buffer), bytes.len() as u64));
                }
            }
        }
        Ok((uploads.add(&desc, parts)?, 0))
    };
    let copies = flat.map_or(0, |f| f.layout.copies.len());
    let vertices = mesh.positions.len() + copies;
    let normals = with_normals(mesh);
    let mut positions: Vec<&[u8]> = vec![slice_bytes(&mesh.positions)];
    let mut normal_parts: Vec<&[u8]> = vec![slice_bytes(&mesh.normals)];
    if let Some(f) = flat {
        positions.push(slice_bytes(&f.part.copy_positions));
        normal_parts.push(slice_bytes(&f.part.copy_normals));
    }
    // One array as it is: no empty second part in the way.
    positions.retain(|p| !p.is_empty());
    normal_parts.retain(|p| !p.is_empty());
    let mut bytes = 12 * vertices as u64;
    let (positions, positions_imported) =
        stream(BufferDesc::vertex("positions", 12 * vertices as u64), &positions, owned)?;
    let (normal_buffer, normals_imported) = match normals && vertices > 0 {
        true => {
            bytes += 12 * vertices as u64;
            let desc = BufferDesc::vertex("normals", 12 * vertices as u64);
            let (buffer, imported) = stream(desc, &normal_parts, owned)?;
            (Some(buffer), imported)
        }
        false => (None, 0),
    };
    let white = |count: usize| vec![[1.0f32; 3]; count];
    let color_buffer = match (colors && normals, mesh.has_colors()) {
        (false, _) => None,
        (true, has) => {
            let own = mesh.positions.len();
            let made = if has { Vec::new() } else { white(own) };
            let values = if has { &mesh.colors } else { &made };
            bytes += 12 * own as u64;
            let desc = BufferDesc::vertex("colors", 12 * own.max(1) as u64);
            Some(stream(desc, &[slice_bytes(values)], false)?.0)
        }
    };
    // Gouraud's and Phong's: each vertex's texture coordinate and tangent, interleaved (zeros
    // where the mesh has none: its draws sample no map, or no normal map).
    let uv_buffer = match uvs && normals {
        false => None,
        true => {
            let own = mesh.positions.len();
            let values: Vec<[f32; 6]> = (0..own)
                .map(|v| {
                    let [a, b] = mesh.uvs.get(v).copied().unwrap_or_default();
                    let [x, y, z, w] = mesh.tangents.get(v).copied().unwrap_or_default();
                    [a, b, x, y, z, w]
                })
                .collect();
            bytes += UV_STREAM_STRIDE * own as u64;
            let desc = BufferDesc::vertex(
                "texture coordinates and tangents",
                UV_STREAM_STRIDE * own.max(1) as u64,
            );
            Some(stream(desc, &[slice_bytes(&values)], false)?.0)
        }
    };
    let index_bytes = 4 * mesh.indices.len() as u64;
    let (index_buffer, indices_imported) = match normals {
        true => {
            bytes += index_bytes;
            let desc = BufferDesc::index("indices", index_bytes);
            let (buffer, imported) = stream(desc, &[slice_bytes(&mesh.indices)], owned)?;
            (Some(buffer), imported)
        }
        false => (None, 0),
    };
    let mut made_in_place = [0, 0];
    let flat_buffers = match flat {
        Some(f) => {
            bytes += index_bytes + 24 * vertices as u64;
            let desc = BufferDesc::index("flat indices", index_bytes);
            let (indices, a) = stream(desc, &[slice_bytes(&f.layout.indices)], true)?;
            let desc = BufferDesc::vertex("flat corners", 24 * vertices as u64);
            let (corners, b) = stream(desc, &[slice_bytes(&f.part.corners)], true)?;
            made_in_place = [a, b];
            Some([indices, corners])
        }
        None => None,
    };
    let flat_tints = match (colors, flat) {
        (true, Some(f)) => {
            let made = if f.part.tints.is_empty() { white(vertices) } else { Vec::new() };
            let values = if f.part.tints.is_empty() { &made } else { &f.part.tints };
            bytes += 12 * vertices as u64;
            let desc = BufferDesc::vertex("flat tints", 12 * vertices.max(1) as u64);
            Some(stream(desc, &[slice_bytes(values)], false)?.0)
        }
        _ => None,
    };
    let flat_uvs = match (uvs, flat) {
        (true, Some(f)) => {
            let mut values = match mesh.has_uvs() {
                true => mesh.uvs.clone(),
                false => vec![[0.0f32; 2]; mesh.positions.len()],
            };
            values.extend_from_slice(&f.part.copy_uvs);
            values.resize(vertices, [0.0; 2]);
            bytes += 8 * vertices as u64;
            let desc = BufferDesc::vertex("flat texture coordinates", 8 * vertices.max(1) as u64);
            Some(stream(desc, &[slice_bytes(&values)], false)?.0)
        }
        _ => None,
    };
    Ok(Filled {
        positions,
        normals: normal_buffer,
        colors: color_buffer,
        uvs: uv_buffer,
        flat_uvs,
        indices: index_buffer,
        flat: flat_buffers,
        flat_tints,
        imported: [positions_imported, normals_imported, indices_imported],
        made_in_place,
        bytes,
    })
}

impl MeshBlock {
    /// The blocks of `inputs`, in order; `flat`: with flat shading's buffers; `import`: a
    /// mesh given by value may be read in place (see `fill`). The analysis of the meshes
    /// without one is made on a second thread while this one fills the buffers.
    /// `staged`: every buffer through staging (`RenderOptions::staged_uploads`); `colors`:
    /// every block with vertex colour streams (see `fill`); `uvs`: with texture coordinate
    /// streams (zero for a mesh without).
    pub(crate) fn build(
        device: &Arc<Device>,
        inputs: Vec<BlockInput<'_>>,
        flat: bool,
        (import, staged, colors, uvs): (bool, bool, bool, bool),
    ) -> Result<Vec<MeshBlock>> {
        let mut inputs = inputs;
        let mut flats = Vec::with_capacity(inputs.len());
        for input in &mut inputs {
            let mesh = &input.mesh;
            u32::try_from(mesh.indices.len()).map_err(|_| too_large("indices"))?;
            let ahead = input.analysis.as_mut().and_then(|a| a.flat.take());
            let arrays = flat.then(|| ahead.unwrap_or_else(|| FlatArrays::of(mesh)));
            let copies = arrays.as_ref().map_or(0, |a| a.layout.copies.len());
            u32::try_from(mesh.positions.len() + copies).map_err(|_| too_large("vertices"))?;
            flats.push(arrays);
        }
        // What is read from the meshes and not written to the device (`Analysis`: 10-15 ms for
        // a 1M-triangle mesh), beside the filling where there is enough of it.
        let lacking: usize =
            inputs.iter().filter(|i| i.analysis.is_none()).map(|i| i.mesh.indices.len() / 3).sum();
        let analyse = || -> Vec<Option<Analysis>> {
            inputs.iter().map(|i| i.analysis.is_none().then(|| Analysis::of(&i.mesh))).collect()
        };
        let (made, filled) = std::thread::scope(|scope| {
            let beside = lacking >= super::clusters::MIN_CLUSTERED_TRIANGLES;
            let helper = beside.then(|| std::thread::Builder::new().spawn_scoped(scope, analyse));
            let mut uploads = Uploads::new(device, staged);
            let filled = inputs
                .iter()
                .zip(&flats)
                .map(|(i, f)| {
                    let owned = matches!(i.mesh, Cow::Owned(_));
                    let how = (owned, import && !staged, colors, uvs);
                    fill(&mut uploads, device, &i.mesh, f.as_ref(), how)
                })
                .collect::<Result<Vec<Filled<usize>>>>()
                .and_then(|filled| {
                    let mut buffers: Vec<Option<Buffer>> =
                        uploads.finish()?.into_iter().map(Some).collect();
                    filled.into_iter().map(|f| f.resolve(&mut buffers)).collect()
                });
            let filled: Result<Vec<Filled<Buffer>>> = filled;
            let made = helper.and_then(|h| h.ok()).and_then(|h| h.join().ok());
            (made, filled)
        });
        let filled = filled?;
        // Where no thread was made (or it failed, which it cannot), here.
        let made = match made {
            Some(made) => made,
            None => analyse(),
        };
        let blocks = inputs
            .into_iter()
            .zip(flats)
            .zip(filled)
            .zip(made)
            .map(|(((input, flat), filled), made)| {
                let analysis = match (input.analysis, made) {
                    (Some(a), _) | (None, Some(a)) => a,
                    (None, None) => Analysis::of(&input.mesh),
                };
                MeshBlock::of(input.mesh, flat, filled, analysis)
            })
            .collect();
        Ok(blocks)
    }

    fn of(
        mesh: Cow<'_, Mesh>,
        flat: Option<FlatArrays>,
        filled: Filled<Buffer>,
        a: Analysis,
    ) -> MeshBlock {
        let groups = draw_groups(&mesh).into_owned();
        let has_uvs = mesh.has_uvs();
        let (triangles, convex) = (mesh.triangle_count() as u64, mesh.convex);
        let vertices =
            (mesh.positions.len() + flat.as_ref().map_or(0, |f| f.layout.copies.len())) as u64;
        let has_normals = filled.normals.is_some() || vertices == 0;
        let [positions_in, normals_in, indices_in] = filled.imported;
        // Small-triangle culling reads a clustered block's triangles where they stay on the
        // host anyway (read in place), never a copy of them.
        let clustered = a.clusters.iter().any(|c| !c.is_empty());
        let (held_flat_indices, held_corners, copy_sources) = match flat {
            Some(f) => {
                let held = filled.made_in_place[0] > 0;
                (
                    if held { f.layout.indices } else { Vec::new() },
                    if filled.made_in_place[1] > 0 { f.part.corners } else { Vec::new() },
                    if held && clustered { f.layout.copies } else { Vec::new() },
                )
            }
            None => (Vec::new(), Vec::new(), Vec::new()),
        };
        let (local_positions, held_normals, held_indices) = match mesh {
            Cow::Owned(m) => (
                m.positions,
                if normals_in > 0 { m.normals } else { Vec::new() },
                if indices_in > 0 { m.indices } else { Vec::new() },
            ),
            Cow::Borrowed(m) => (m.positions.clone(), Vec::new(), Vec::new()),
        };
        MeshBlock {
            positions: filled.positions,
            normals: filled.normals,
            indices: filled.indices,
            colors: filled.colors,
            uvs: filled.uvs,
            has_uvs,
            flat: filled.flat.map(|[indices, corners]| FlatBuffers {
                indices,
                corners,
                tints: filled.flat_tints,
                uvs: filled.flat_uvs,
            }),
            groups,
            clusters: a.clusters,
            normals_agree: a.normals_agree,
            local_box: a.local_box,
            convex,
            triangles,
            vertices,
            has_normals,
            imported_bytes: positions_in + normals_in + indices_in,
            made_bytes_in_place: filled.made_in_place.iter().sum(),
            bytes: filled.bytes,
            local_positions,
            _held_normals: held_normals,
            host_indices: held_indices,
            host_flat_indices: held_flat_indices,
            copy_sources,
            _held_corners: held_corners,
        }
    }

    /// The index buffer for passes that only need the geometry (the shadow pass).
    pub(crate) fn any_indices(&self) -> Option<&Buffer> {
        self.indices.as_ref().or(self.flat.as_ref().map(|f| &f.indices))
    }
}
