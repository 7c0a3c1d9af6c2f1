//! An upload's texture maps on the device: each texture image once (shared by every map that
//! names it), and for each material's maps a descriptor set per filter, made when a frame
//! first binds it (set `TEXTURE_SET` of the textured permutations: k_a's, k_d's, k_s's,
//! alpha's, the cut-out's and the normal map, white where a material has none).
//! Each draw names its maps by index (`Draw::maps`); a frame in flight holds the maps it
//! binds, so an update may let them go.

use std::collections::HashMap;
use std::sync::{Arc, OnceLock};

use ash::vk;

use super::interface::map_bindings;
use crate::error::{Error, Result};
use crate::model::texture::{MaterialMaps, Texture, TextureFilter, Wrap, MAP_SLOTS};
use crate::vulkan::descriptor::{DescriptorSet, DescriptorSetLayout, Resource};
use crate::vulkan::device::Device;
use crate::vulkan::sampled::{SampledImage, SamplerFilter, Samplers};

/// A draw without maps (`Draw::maps`).
pub(crate) const NO_MAPS: u32 = u32::MAX;

/// One material's maps on the device.
pub(crate) struct GpuMaps {
    /// One set per `TextureFilter::ALL`, made the first time a frame binds it (a render uses
    /// one filter; seven sets, each with its pool, for every material would be made for none).
    sets: [OnceLock<DescriptorSet>; TextureFilter::ALL.len()],
    /// The sets of renders that read fewer mip levels (`Shading::mip_levels`), by filter and
    /// levels, the table made only when a render first asks for one (a benchmark's sweep).
    clamped: OnceLock<Box<[OnceLock<DescriptorSet>]>>,
    /// What the sets read, each with its wrap mode (an index into `ADDRESS_MODES`), held while
    /// they may be bound.
    reads: Vec<(Arc<SampledImage>, usize)>,
    layout: Arc<DescriptorSetLayout>,
    samplers: Arc<Samplers>,
    device: Arc<Device>,
}

impl GpuMaps {
    /// The set for `filter` reading at most `mip_levels` levels (None: all), made now where no
    /// frame has bound it yet.
    pub fn set(&self, filter: TextureFilter, mip_levels: Option<u32>) -> Result<&DescriptorSet> {
        let at = TextureFilter::ALL.iter().position(|&f| f == filter).unwrap_or(0);
        let sampler = match (filter, filter.anisotropy()) {
            (_, Some(most)) => SamplerFilter::Anisotropic(most),
            (TextureFilter::Nearest, _) => SamplerFilter::Nearest,
            (TextureFilter::Bilinear, _) => SamplerFilter::Linear,
            _ => SamplerFilter::LinearMipmaps,
        };
        // Nearest and bilinear read level 0 whatever the count.
        let (_, most) = crate::model::scene::rules::MIP_LEVELS;
        let levels = mip_levels.filter(|_| filter.reads_mips()).map(|l| l.clamp(1, most));
        let slot = match levels {
            None => self.sets.get(at),
            Some(l) => {
                let table = self.clamped.get_or_init(|| {
                    (0..TextureFilter::ALL.len() * most as usize).map(|_| OnceLock::new()).collect()
                });
                table.get(at * most as usize + (l - 1) as usize)
            }
        };
        let slot = slot.ok_or(Error::internal("a texture filter without a set"))?;
        if let Some(set) = slot.get() {
            return Ok(set);
        }
        let mut resources: Vec<(u32, Resource)> = Vec::with_capacity(self.reads.len());
        for (binding, (image, mode)) in self.reads.iter().enumerate() {
            resources.push((
                binding as u32,
                Resource::SampledImage {
                    view: image.image.view,
                    sampler: self.samplers.get(sampler, *mode, levels)?,
                    layout: vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
                },
            ));
        }
        let set = DescriptorSet::new(&self.device, &self.layout, &resources)?;
        // (Made twice at once, the second is dropped unused.)
        Ok(slot.get_or_init(|| set))
    }
}

/// The texture images and material maps of an upload.
pub(crate) struct TextureStore {
    device: Arc<Device>,
    layout: Option<Arc<DescriptorSetLayout>>,
    samplers: Option<Arc<Samplers>>,
    /// Each texture's image, by the texture's address (the Arc held beside it keeps that
    /// address the texture's).
    images: HashMap<usize, (Arc<Texture>, Arc<SampledImage>)>,
    /// The maps draws name, by index; the maps of draws without any (white) first.
    pub maps: Vec<(Option<Arc<MaterialMaps>>, Arc<GpuMaps>)>,
}

impl TextureStore {
    pub fn new(device: &Arc<Device>) -> TextureStore {
        TextureStore {
            device: device.clone(),
            layout: None,
            samplers: None,
            images: HashMap::new(),
            maps: Vec::new(),
        }
    }

    /// The maps of each draw (`wanted`, None: none) as indices into `maps`, every texture
    /// uploaded that was not yet; what no draw names any more is let go (frames in flight hold
    /// what they bind). Index 0 is white, for the draws without maps.
    pub fn assign(&mut self, wanted: &[Option<Arc<MaterialMaps>>]) -> Result<Vec<u32>> {
        // By the maps' address (0: none): an update of many draws finds each in one lookup,
        // and the store holds every Arc it keys, so no address is reused while it is a key.
        let key = |m: &Option<Arc<MaterialMaps>>| m.as_ref().map_or(0, |m| Arc::as_ptr(m) as usize);
        let old: HashMap<usize, Arc<GpuMaps>> =
            self.maps.iter().map(|(m, g)| (key(m), g.clone())).collect();
        let mut next: Vec<(Option<Arc<MaterialMaps>>, Arc<GpuMaps>)> = Vec::new();
        let mut at: HashMap<usize, u32> = HashMap::new();
        let mut indices = Vec::with_capacity(wanted.len() + 1);
        for maps in std::iter::once(&None).chain(wanted) {
            let k = key(maps);
            let index = match at.get(&k) {
                Some(&i) => i,
                None => {
                    let gpu = match old.get(&k) {
                        Some(gpu) => gpu.clone(),
                        None => Arc::new(self.build(maps.as_deref())?),
                    };
                    next.push((maps.clone(), gpu));
                    let i = (next.len() - 1) as u32;
                    at.insert(k, i);
                    i
                }
            };
            indices.push(index);
        }
        indices.remove(0);
        self.maps = next;
        // Images no map reads any more are let go.
        let mut used: std::collections::HashSet<usize> = std::collections::HashSet::from([0]);
        for (maps, _) in &self.maps {
            for map in maps.iter().flat_map(|m| m.each()).flatten() {
                used.insert(Arc::as_ptr(&map.texture) as usize);
            }
        }
        self.images.retain(|key, _| used.contains(key));
        Ok(indices)
    }

    /// The image of `texture`, uploaded now where it was not.
    fn image(&mut self, texture: &Arc<Texture>) -> Result<Arc<SampledImage>> {
        let key = Arc::as_ptr(texture) as usize;
        if let Some((_, image)) = self.images.get(&key) {
            return Ok(image.clone());
        }
        let levels: Vec<(u32, u32, &[u8])> =
            texture.levels.iter().map(|l| (l.width, l.height, l.texels.as_flattened())).collect();
        let image = Arc::new(SampledImage::new(&self.device, &levels, texture.srgb)?);
        self.images.insert(key, (texture.clone(), image.clone()));
        Ok(image)
    }

    /// The sets of `maps` (white for every map it lacks, and for None).
    fn build(&mut self, maps: Option<&MaterialMaps>) -> Result<GpuMaps> {
        if self.layout.is_none() {
            self.layout = Some(Arc::new(DescriptorSetLayout::new(&self.device, &map_bindings())?));
        }
        let samplers = match &self.samplers {
            Some(s) => s.clone(),
            None => {
                let s = Arc::new(Samplers::new(&self.device)?);
                self.samplers = Some(s.clone());
                s
            }
        };
        let white = self.white()?;
        let mut reads: Vec<(Arc<SampledImage>, usize)> = Vec::new();
        for map in maps.map_or([None; MAP_SLOTS], |m| m.each()) {
            let read = match map {
                Some(map) => {
                    let mode = Wrap::ALL.iter().position(|&w| w == map.wrap).unwrap_or(0);
                    (self.image(&map.texture)?, mode)
                }
                None => (white.clone(), 0),
            };
            reads.push(read);
        }
        let Some(layout) = &self.layout else {
            return Err(Error::internal("the maps' set layout is missing"));
        };
        Ok(GpuMaps {
            sets: Default::default(),
            clamped: OnceLock::new(),
            reads,
            layout: layout.clone(),
            samplers,
            device: self.device.clone(),
        })
    }

    /// The normal map's x and y factor of the draws of maps `index` (0 without a normal map:
    /// its white texel read with x and y at 0 is the normal itself).
    pub fn normal_scale(&self, index: u32) -> f32 {
        let maps = self.maps.get(index as usize).and_then(|(m, _)| m.as_deref());
        maps.filter(|m| m.normal.is_some()).map_or(0.0, |m| m.normal_scale as f32)
    }

    /// Whether the draws of maps `index` have a cut-out (`map_d`): the shadow pass draws them
    /// with its cut-out pipeline.
    pub fn cut_out(&self, index: u32) -> bool {
        let maps = self.maps.get(index as usize).and_then(|(m, _)| m.as_deref());
        maps.is_some_and(|m| m.dissolve.is_some())
    }

    /// Whether some maps have a cut-out.
    pub fn any_cut_out(&self) -> bool {
        self.maps.iter().any(|(m, _)| m.as_deref().is_some_and(|m| m.dissolve.is_some()))
    }

    /// A 1 x 1 white image (what a missing map reads: k as it is).
    fn white(&mut self) -> Result<Arc<SampledImage>> {
        // Kept among the images under a key no texture has (0).
        if let Some((_, image)) = self.images.get(&0) {
            return Ok(image.clone());
        }
        let image = Arc::new(SampledImage::new(&self.device, &[(1, 1, &[255u8; 4][..])], false)?);
        let texture = Arc::new(Texture::new("white", 1, 1, vec![[255; 4]], false)?);
        self.images.insert(0, (texture, image.clone()));
        Ok(image)
    }
}
