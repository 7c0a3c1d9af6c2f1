//! Light culling per draw: for each object drawn, the lights that can reach it, as a list of
//! its own in the light buffer, so that its pipeline loops over those lights only (each kind's
//! count is a specialization constant: the loops stay unrolled).
//!
//! A light is left out of a draw's list only where its whole contribution to every point of
//! the object's world box is either exactly zero or, summed over every light so left out, at
//! most `RANGE_TOLERANCE`:
//!
//! - a spot light whose cone (widened by the shaders' `CONE_EPSILON` and a margin for f32
//!   arithmetic) misses the sphere around the box, or with a non-zero exponent lies behind
//!   it: its cone factor is exactly 0 there, and so is what it adds (the image is the same to
//!   the bit: the remaining lights are added in the same order);
//! - a point or spot light whose attenuation over the distance to the box bounds its
//!   contribution, `att · (k_d I_d + k_s I_s)` in every channel, by so little that the sum
//!   of such bounds stays within `RANGE_TOLERANCE` (a light without colour, or an object
//!   without k_d and k_s, bounds it by exactly 0);
//! - directional lights reach everything and are always kept.
//!
//! A list's count of each kind is rounded up to one of a few sizes (`padded`) with lights
//! that add exactly zero (no colour; a spot's cone that nothing is in), so that a scene of many
//! objects needs a few pipelines, not one for every count. Lists that are the same are stored
//! once; the full list is the scene's, at the buffer's start.
//!
//! Then each run of 64 triangles of a dense draw (`gpu::clusters`) gets its draw's list less
//! the lights that every normal of the run faces away from at every point of it
//! (`Cluster::unlit_by`): where n . l <= 0 the equation adds exactly 0, so Gouraud and Phong
//! draw the run with that list and the image is the same to the bit. A sphere lit from all
//! round faces about a third of its lights at any point. Pure: unit-tested here.

use glam::DVec3;
use std::collections::HashMap;

use super::clusters::{Cluster, LightAt};
use super::types::{GpuLight, GpuMaterial, LightCounts, LIGHT_POINT, LIGHT_SPOT};

/// The most a draw's left-out lights may add together, in every channel, before the image is
/// clamped: the culled image is within this of the full one (plus the rounding of a sum of
/// fewer terms), far inside the 1e-6 the renderer promises.
pub const RANGE_TOLERANCE: f64 = 1e-7;

/// The shaders' `CONE_EPSILON` (shaders/include/lighting.glsl): a point within this of the
/// cone's surface, in cosine, is inside it.
const CONE_EPSILON: f64 = 1e-6;
/// Room in cosine for the f32 arithmetic of the shaders' cone test (a normalisation and a dot
/// product: a few ulps of 1).
const COS_MARGIN: f64 = 1e-5;
/// Room for where the shaders place a surface point, relative to the magnitudes involved (as
/// in `features::apart_from`).
const POSITION_MARGIN: f64 = 1e-3;
/// Room for the f32 arithmetic of the attenuation and the colour products.
const BOUND_MARGIN: f64 = 1.001;
/// A light whose colour on a material reaches this may overflow f32 in the shaders' sum.
const COLOUR_MAX: f64 = 1e38;
/// The most pairs of a draw and a point or spot light the lists are made for, which bounds the
/// time every update spends making them; a scene with more gets the full list for every draw.
pub const PAIRS_MAX: usize = 1 << 22;
/// The most bytes all lists but the full one may take in the light buffer (per frame slot);
/// a draw whose list would not fit gets the full list.
pub const LIST_BYTES_MAX: u64 = 1 << 20;

/// One draw's lights: the scene's sorted lights it keeps, then the zero lights that pad each
/// kind's count, with where the list lies in the light buffer.
#[derive(Clone, Debug, PartialEq)]
pub struct LightList {
    /// Bytes from the light buffer's start.
    pub offset: u64,
    /// Each kind's count, padding included: what its pipeline is specialized to.
    pub counts: LightCounts,
    /// The lights as the shaders read them, sorted by kind (padding last in each kind).
    pub lights: Vec<GpuLight>,
    /// How many of them are the scene's (the rest add exactly zero).
    pub reaching: u32,
}

impl LightList {
    /// The scene's every light, at the buffer's start.
    fn full(lights: &[GpuLight], counts: LightCounts) -> LightList {
        LightList { offset: 0, counts, lights: lights.to_vec(), reaching: lights.len() as u32 }
    }
}

/// Every draw's list. List 0 is the scene's full list (offset 0, not padded).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LightLists {
    pub lists: Vec<LightList>,
    /// For each draw, in the upload's order, the index of its list.
    pub of_draw: Vec<usize>,
    /// For each draw, each of its runs' lists (`gpu::clusters`, in the runs' order), where
    /// some run faces away from a light its draw's list has; empty: every run has the draw's.
    /// Only Gouraud and Phong draw with them (flat's normal is its face's).
    pub of_cluster: Vec<Vec<u32>>,
    /// The lists the draws have come first, the runs' after them.
    pub draw_lists: usize,
    /// Why every draw has the full list, where no list was made for the scene.
    pub not_made: Option<NoCulling>,
}

/// Why a render loops over every light in every object.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NoCulling {
    /// `RenderOptions::light_culling` is off.
    Off,
    /// The uber pipeline reads its counts from uniforms.
    Uber,
    /// With MSAA a pixel centre may lie off its triangle, outside the object's box.
    Msaa,
    /// The scene has no point or spot light.
    NoLights,
    /// The lights do not fit one uniform block (the pipelines read the storage buffer).
    TooManyLights,
    /// More than `PAIRS_MAX` pairs of a draw and a light.
    TooManyPairs,
    /// Every light reaches every object.
    NothingToLeaveOut,
}

impl std::fmt::Display for NoCulling {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(match self {
            NoCulling::Off => "off (RenderOptions::light_culling, --no-light-culling)",
            NoCulling::Uber => "none with the uber pipeline",
            NoCulling::Msaa => "none with MSAA (a pixel centre may lie off its triangle)",
            NoCulling::NoLights => "none (no point or spot light)",
            NoCulling::TooManyLights => "none (more lights than one uniform block holds)",
            NoCulling::TooManyPairs => "none (more than 4M pairs of an object and a light)",
            NoCulling::NothingToLeaveOut => "none (every light reaches every object)",
        })
    }
}

/// What the culling needs of one draw: its object's world box (None: no vertex, or hidden:
/// it keeps the full list), its material, and for a dense draw its runs.
#[derive(Clone, Copy, Debug)]
pub struct DrawSpace<'a> {
    pub world_box: Option<(DVec3, DVec3)>,
    pub material: GpuMaterial,
    pub facing: Option<Facing<'a>>,
}

/// A dense draw's runs (`gpu::clusters`) and the map from the world to its object's space.
#[derive(Clone, Copy, Debug)]
pub struct Facing<'a> {
    pub clusters: &'a [Cluster],
    pub to_object: glam::DMat4,
}

/// The count a list of `n` lights of one kind is padded to: 0 to 4, then 6, 8, 12, 16, 24,
/// 32, 48, 64... (at most half again), never more than the scene's `all`.
pub fn padded(n: u32, all: u32) -> u32 {
    let mut size = 4u32;
    while size < n {
        // 4, 6, 8, 12, 16, 24...: 1.5x, then 1.33x, alternately.
        size = if size.is_power_of_two() { size + size / 2 } else { (size / 3) * 4 };
    }
    let size = if n <= 4 { n } else { size };
    size.min(all).max(n)
}

fn vec(v: [f32; 3]) -> DVec3 {
    DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)
}

/// What the culling tests of a point or spot light need, computed once per light.
struct Reach {
    apex: DVec3,
    /// |apex|, for the position margin.
    apex_length: f64,
    /// A spot whose cone can be tested: its unit axis and the cosine and sine of the widest
    /// angle from it at which its cone factor is still not exactly 0.
    cone: Option<(DVec3, f64, f64)>,
}

impl Reach {
    fn new(light: &GpuLight) -> Reach {
        let apex = vec(light.position);
        let axis = vec(light.direction);
        let axis_length = axis.length();
        let cone = (light.kind == LIGHT_SPOT && axis_length > 0.0 && axis_length.is_finite())
            .then(|| {
                // The shaders' c = -l.direction, with `direction` as stored (of length
                // `axis_length`); the factor is 0 where c < cos_cutoff - CONE_EPSILON, and with
                // a non-zero exponent also where c <= 0 (max(c, 0)^e).
                let mut threshold = light.cos_cutoff as f64 - CONE_EPSILON;
                if light.exponent != 0.0 {
                    threshold = threshold.max(0.0);
                }
                let cos = ((threshold - COS_MARGIN) / axis_length).clamp(-1.0, 1.0);
                (axis / axis_length, cos, (1.0 - cos * cos).max(0.0).sqrt())
            })
            .filter(|(_, cos, _)| cos.is_finite());
        Reach { apex, apex_length: apex.length(), cone }
    }

    /// Whether the cone factor is exactly 0 at every point within `radius` of `centre`: the
    /// sphere lies outside the cone, farther from it than its radius. In the plane of the axis
    /// and the centre, the nearest point of the cone to an outside centre is on the surface's
    /// ray there (the perpendicular distance to it) or, where the perpendicular's foot would lie
    /// behind the apex, the apex (a sphere holding the apex is never outside).
    fn cone_misses(&self, centre: DVec3, radius: f64) -> bool {
        let Some((axis, cos, sin)) = self.cone else { return false };
        let v = centre - self.apex;
        let along = v.dot(axis);
        let across = (v.length_squared() - along * along).max(0.0).sqrt();
        // Positive outside the cone: the signed distance to the surface's line.
        let beyond = cos * across - along * sin;
        let foot = along * cos + across * sin;
        let distance = if foot < 0.0 { v.length() } else { beyond };
        beyond > 0.0 && distance.is_finite() && distance > radius
    }
}

/// A bound on what a point or spot light adds at any point within `radius` of `centre`, in
/// any channel, for `material`; None where the attenuation is not monotone (a negative
/// coefficient) or anything is not finite.
fn contribution_bound(
    light: &GpuLight,
    reach: &Reach,
    centre: DVec3,
    radius: f64,
    material: &GpuMaterial,
) -> Option<f64> {
    let [a, b, c] = light.attenuation.map(f64::from);
    if a < 0.0 || b < 0.0 || c < 0.0 {
        return None;
    }
    let nearest = ((centre - reach.apex).length() - radius).max(0.0);
    let attenuation = 1.0 / (a + b * nearest + c * nearest * nearest).max(1e-30);
    let bound = attenuation * colour(light, material) * BOUND_MARGIN;
    bound.is_finite().then_some(bound)
}

/// The most `k_d I_d + k_s I_s` of `light` on `material`, in any channel: what it adds
/// before attenuation and cone, at most.
fn colour(light: &GpuLight, material: &GpuMaterial) -> f64 {
    (0..3)
        .map(|k| {
            (material.diffuse[k] as f64 * light.diffuse[k] as f64).abs()
                + (material.specular[k] as f64 * light.specular[k] as f64).abs()
        })
        .fold(0.0, f64::max)
}

/// The indices (into `lights`) that a draw in `space` keeps, in order (`reach`: each light's
/// `Reach`, None for a directional light).
fn reaching(lights: &[GpuLight], reach: &[Option<Reach>], space: &DrawSpace) -> Option<Vec<u32>> {
    let (lo, hi) = space.world_box?;
    let centre = (lo + hi) * 0.5;
    let half = (hi - lo).length() * 0.5;
    let centre_length = centre.length();
    let mut keep = vec![true; lights.len()];
    let mut candidates: Vec<(f64, usize)> = Vec::new();
    for (i, (light, reach)) in lights.iter().zip(reach).enumerate() {
        let Some(reach) = reach else { continue };
        let scale = centre_length + half + reach.apex_length;
        let radius = half + POSITION_MARGIN * scale + 1e-12;
        // Left out, a light adds +0 exactly where its cone factor 0 times the rest is 0: not
        // where that rest could overflow f32 (0 times infinity is NaN).
        let finite = colour(light, &space.material) < COLOUR_MAX;
        if finite && reach.cone_misses(centre, radius) {
            keep[i] = false;
        } else if let Some(bound) =
            contribution_bound(light, reach, centre, radius, &space.material)
        {
            candidates.push((bound, i));
        }
    }
    // The faintest first, while their sum stays within the tolerance.
    candidates.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut sum = 0.0;
    for (bound, i) in candidates {
        sum += bound;
        if sum > RANGE_TOLERANCE {
            break;
        }
        keep[i] = false;
    }
    Some((0..lights.len() as u32).filter(|&i| keep[i as usize]).collect())
}

/// A light of `kind` that adds exactly zero wherever it is evaluated: no colour, attenuation
/// 1, no shadow, and (a spot) a cone no cosine reaches; at `position` (a real light's, so that
/// the vector to it is as apart from the surfaces as theirs).
fn zero_light(kind: u32, position: [f32; 3], direction: [f32; 3]) -> GpuLight {
    GpuLight {
        position,
        kind,
        direction,
        cos_cutoff: 2.0,
        attenuation: [1.0, 0.0, 0.0],
        shadow_layer: -1,
        ..GpuLight::default()
    }
}

/// Every draw's list for the scene's `lights` (sorted by kind, counted by `counts`), each
/// list's offset a multiple of `alignment` (the device's minUniformBufferOffsetAlignment).
/// With more than `PAIRS_MAX` pairs of a draw and a light, every draw gets the full list.
pub fn build(
    lights: &[GpuLight],
    counts: LightCounts,
    draws: &[DrawSpace],
    alignment: u64,
) -> LightLists {
    build_within(lights, counts, draws, alignment, PAIRS_MAX)
}

fn build_within(
    lights: &[GpuLight],
    counts: LightCounts,
    draws: &[DrawSpace],
    alignment: u64,
    pairs_max: usize,
) -> LightLists {
    if lights.len().saturating_mul(draws.len()) > pairs_max {
        return LightLists::full(lights, counts, draws.len(), NoCulling::TooManyPairs);
    }
    let mut made = Made {
        lists: vec![LightList::full(lights, counts)],
        index: HashMap::new(),
        end: lights.len() as u64 * super::interface::LIGHT_BYTES,
        extra: 0,
        alignment: alignment.max(1),
    };
    let reach: Vec<Option<Reach>> = lights
        .iter()
        .map(|l| matches!(l.kind, LIGHT_POINT | LIGHT_SPOT).then(|| Reach::new(l)))
        .collect();
    let all: Vec<u32> = (0..lights.len() as u32).collect();
    let mut kept = Vec::with_capacity(draws.len());
    let mut of_draw = Vec::with_capacity(draws.len());
    for space in draws {
        let list = match reaching(lights, &reach, space) {
            Some(k) if k.len() < lights.len() => k,
            _ => {
                of_draw.push(0);
                kept.push(None);
                continue;
            }
        };
        let at = made.intern(lights, counts, &list);
        of_draw.push(at);
        kept.push((at != 0).then_some(list));
    }
    let draw_lists = made.lists.len();
    // Then each run of a dense draw: its draw's lights less those it faces away from.
    let pairs: usize = draws
        .iter()
        .filter_map(|d| d.facing.map(|f| f.clusters.len()))
        .fold(0, usize::saturating_add);
    let mut of_cluster = vec![Vec::new(); draws.len()];
    if pairs.saturating_mul(lights.len()) <= CLUSTER_PAIRS_MAX {
        for (d, space) in draws.iter().enumerate() {
            let Some(facing) = space.facing else { continue };
            let own = kept.get(d).and_then(|k| k.as_deref()).unwrap_or(&all);
            let own_at = of_draw.get(d).copied().unwrap_or(0);
            let placed: Vec<(u32, LightAt)> = own
                .iter()
                .filter_map(|&i| Some((i, light_at(lights.get(i as usize)?, &facing.to_object))))
                .collect();
            let mut lists = Vec::with_capacity(facing.clusters.len());
            let mut subset = Vec::with_capacity(own.len());
            // Neighbouring runs mostly face the same lights: the last list is looked up first.
            let mut last: (Vec<u32>, usize) = (own.to_vec(), own_at);
            for cluster in facing.clusters {
                subset.clear();
                subset.extend(placed.iter().filter(|(_, at)| !cluster.unlit_by(*at)).map(|p| p.0));
                if subset != last.0 {
                    let at = match subset.len() < own.len() {
                        true => made.intern(lights, counts, &subset),
                        false => own_at,
                    };
                    last = (subset.clone(), at);
                }
                lists.push(last.1 as u32);
            }
            if lists.iter().any(|&l| l as usize != own_at) {
                of_cluster[d] = lists;
            }
        }
    }
    // The runs' lists in the order of their counts, so that a draw's runs sorted by list
    // bind each pipeline once.
    let mut lists = made.lists;
    let mut runs: Vec<(usize, LightList)> = lists.drain(draw_lists..).enumerate().collect();
    runs.sort_by_key(|(_, l)| (l.counts.directional, l.counts.point, l.counts.spot));
    // Where each run's list was made: its index now.
    let mut renumbered = vec![0u32; runs.len()];
    for (k, (made_at, _)) in runs.iter().enumerate() {
        if let Some(slot) = renumbered.get_mut(*made_at) {
            *slot = (draw_lists + k) as u32;
        }
    }
    for list in of_cluster.iter_mut().flatten() {
        if let Some(at) = (*list as usize).checked_sub(draw_lists) {
            *list = renumbered.get(at).copied().unwrap_or(0);
        }
    }
    lists.extend(runs.into_iter().map(|(_, l)| l));
    let not_made = (lists.len() == 1).then_some(NoCulling::NothingToLeaveOut);
    LightLists { lists, of_draw, of_cluster, draw_lists, not_made }
}

/// The most pairs of a run of a dense draw and a light that the runs' lists are made for
/// (about 10 ns each, every update): past it, a draw's runs have its own list.
pub const CLUSTER_PAIRS_MAX: usize = 1 << 20;

/// A light as `Cluster::unlit_by` reads it, in the object space `to_object` maps the world to.
fn light_at(light: &GpuLight, to_object: &glam::DMat4) -> LightAt {
    match light.kind {
        // The shaders' l = -direction, whose normal's world dot product is the object's with
        // the inverse of the transform's linear part.
        super::types::LIGHT_DIRECTIONAL => {
            LightAt::Toward(to_object.transform_vector3(-vec(light.direction)))
        }
        _ => LightAt::Point(to_object.transform_point3(vec(light.position))),
    }
}

/// The lists made so far, each once, and where the next one goes in the light buffer.
struct Made {
    lists: Vec<LightList>,
    index: HashMap<Vec<u32>, usize>,
    end: u64,
    extra: u64,
    alignment: u64,
}

impl Made {
    /// The index of the list of the scene's lights `list` names (padded): one made before, or
    /// a new one; 0 (the full list) where it would not fit `LIST_BYTES_MAX`.
    fn intern(&mut self, lights: &[GpuLight], counts: LightCounts, list: &[u32]) -> usize {
        if let Some(&at) = self.index.get(list) {
            return at;
        }
        let made = padded_list(lights, counts, list);
        let bytes = made.len() as u64 * super::interface::LIGHT_BYTES;
        let offset = self.end.div_ceil(self.alignment) * self.alignment;
        if self.extra + (offset - self.end) + bytes > LIST_BYTES_MAX {
            return 0;
        }
        self.extra += offset - self.end + bytes;
        self.end = offset + bytes;
        let kind_count = |kind| made.iter().filter(|l| l.kind == kind).count() as u32;
        self.lists.push(LightList {
            offset,
            counts: LightCounts {
                directional: kind_count(super::types::LIGHT_DIRECTIONAL),
                point: kind_count(LIGHT_POINT),
                spot: kind_count(LIGHT_SPOT),
            },
            lights: made,
            reaching: list.len() as u32,
        });
        self.index.insert(list.to_vec(), self.lists.len() - 1);
        self.lists.len() - 1
    }
}

/// The lights `list` names, each kind padded (`padded`) with zero lights after its own.
fn padded_list(lights: &[GpuLight], counts: LightCounts, list: &[u32]) -> Vec<GpuLight> {
    let mut out = Vec::new();
    for (kind, all) in [
        (super::types::LIGHT_DIRECTIONAL, counts.directional),
        (LIGHT_POINT, counts.point),
        (LIGHT_SPOT, counts.spot),
    ] {
        let own: Vec<GpuLight> = list
            .iter()
            .filter_map(|&i| lights.get(i as usize))
            .filter(|l| l.kind == kind)
            .copied()
            .collect();
        let Some(last) = own.last().copied() else { continue };
        let size = padded(own.len() as u32, all) as usize;
        let end = out.len() + size;
        out.extend_from_slice(&own);
        out.resize(end, zero_light(kind, last.position, last.direction));
    }
    out
}

impl LightLists {
    /// The full list alone, for each of `draws` draws, and why.
    pub fn full(
        lights: &[GpuLight],
        counts: LightCounts,
        draws: usize,
        why: NoCulling,
    ) -> LightLists {
        let full = LightList::full(lights, counts);
        let (of_draw, of_cluster) = (vec![0; draws], vec![Vec::new(); draws]);
        LightLists { lists: vec![full], of_draw, of_cluster, draw_lists: 1, not_made: Some(why) }
    }

    /// The bytes of every list, each at its offset, zeros between (the full list first).
    pub fn bytes(&self) -> Vec<u8> {
        let end = self
            .lists
            .iter()
            .map(|l| l.offset + l.lights.len() as u64 * super::interface::LIGHT_BYTES)
            .max()
            .unwrap_or(0);
        let mut bytes = vec![0u8; end as usize];
        for list in &self.lists {
            let data = crate::vulkan::pod::slice_bytes(&list.lights);
            let at = list.offset as usize;
            if let Some(slot) = bytes.get_mut(at..at + data.len()) {
                slot.copy_from_slice(data);
            }
        }
        bytes
    }

    /// Whether some draw gets fewer lights than the scene's.
    pub fn culls(&self) -> bool {
        self.lists.len() > 1
    }
}

#[cfg(test)]
mod tests;
