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
            for cluster in facing.clusters {
                subset.clear();
                subset.extend(placed.iter().filter(|(_, at)| !cluster.unlit_by(*at)).map(|p| p.0));
                let at = match subset.len() < own.len() {
                    true => made.intern(lights, counts, &subset),
                    false => own_at,
                };
                lists.push(at as u32);
            }
            if lists.iter().any(|&l| l as usize != own_at) {
                of_cluster[d] = lists;
            }
        }
    }
    // The runs' lists in the order of their counts, so that a draw's runs sorted by list
    // bind each pipeline once.
    let mut lists = made.lists;
    let mut order: Vec<usize> = (draw_lists..lists.len()).collect();
    let counts_of = |l: &LightList| (l.counts.directional, l.counts.point, l.counts.spot);
    order.sort_by_key(|&i| lists.get(i).map(counts_of));
    let mut renumbered: Vec<u32> = (0..lists.len() as u32).collect();
    for (k, &i) in order.iter().enumerate() {
        renumbered[i] = (draw_lists + k) as u32;
    }
    for runs in &mut of_cluster {
        for list in runs.iter_mut() {
            *list = renumbered.get(*list as usize).copied().unwrap_or(0);
        }
    }
    let mut moved: Vec<Option<LightList>> = lists.drain(draw_lists..).map(Some).collect();
    lists
        .extend(order.iter().filter_map(|&i| moved.get_mut(i - draw_lists).and_then(Option::take)));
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
mod tests {
    use super::*;
    use crate::gpu::types::sorted_lights;
    use crate::model::{Light, Material};

    fn material() -> GpuMaterial {
        GpuMaterial::new(&Material::default())
    }

    fn unit_box(at: DVec3) -> DrawSpace<'static> {
        DrawSpace { world_box: Some((at - 0.5, at + 0.5)), material: material(), facing: None }
    }

    #[test]
    fn counts_are_padded_to_a_few_sizes_within_the_scene_s() {
        let sizes: Vec<u32> = (0..=20).map(|n| padded(n, 64)).collect();
        assert_eq!(
            sizes,
            [0, 1, 2, 3, 4, 6, 6, 8, 8, 12, 12, 12, 12, 16, 16, 16, 16, 24, 24, 24, 24]
        );
        assert_eq!(padded(9, 10), 10);
        assert_eq!(padded(33, 40), 40);
        assert!((0..300).all(|n| padded(n, 300) >= n && padded(n, 300) * 2 <= 3 * n.max(2)));
    }

    #[test]
    fn a_spot_is_left_out_only_where_its_cone_misses_the_box() {
        // A spot 3 above the origin, straight down, 20 degrees: its cone meets the ground
        // within 3 tan 20 = 1.09 of the origin.
        let spot = Light::spot(DVec3::new(0.0, 3.0, 0.0), -DVec3::Y, 20.0, 2.0);
        let (lights, counts) = sorted_lights(&[spot]);
        let draws = [
            unit_box(DVec3::ZERO),               // under it
            unit_box(DVec3::new(1.5, 0.0, 0.0)), // its edge 1.0 from the axis: reached
            unit_box(DVec3::new(4.0, 0.0, 0.0)), // far beside it
            unit_box(DVec3::new(0.0, 5.0, 0.0)), // behind it
            DrawSpace { world_box: None, material: material(), facing: None },
        ];
        let lists = build(&lights, counts, &draws, 16);
        let lengths: Vec<u32> = lists.of_draw.iter().map(|&l| lists.lists[l].reaching).collect();
        assert_eq!(lengths, [1, 1, 0, 0, 1]);
        // A wider cone reaches the third box; a box just outside the cone by less than the
        // margins keeps it.
        let wide = Light::spot(DVec3::new(0.0, 3.0, 0.0), -DVec3::Y, 55.0, 2.0);
        let (lights, counts) = sorted_lights(&[wide]);
        assert_eq!(build(&lights, counts, &draws[2..3], 16).of_draw, [0]);
        // A box whose surrounding sphere the cone just reaches.
        let edge = DVec3::new(3.0 * 20f64.to_radians().tan() + 0.75f64.sqrt(), 0.0, 0.0);
        let (lights, counts) = sorted_lights(&[spot]);
        assert_eq!(build(&lights, counts, &[unit_box(edge)], 16).of_draw, [0]);
    }

    /// A moved sphere's runs, lit from opposite sides and from above: each run's list is its
    /// draw's lights less exactly those it is unlit by (in the object's space), the lists are
    /// shared, and they come after the draws' lists.
    #[test]
    fn runs_get_their_draws_lights_less_those_they_face_away_from() {
        use crate::model::mesh::{mesh_with_normals, shape_topology};
        use crate::model::scene::{NormalMode, Shape};
        let shape = Shape::Sphere { radius: 1.0, segments: 256, rings: 128 };
        let mesh = mesh_with_normals(&shape_topology(&shape), NormalMode::Analytic, 180.0);
        let clusters = super::super::clusters::build(&mesh.positions, &mesh.normals, &mesh.indices);
        let shift = DVec3::new(10.0, 0.0, 0.0);
        let placed = [(3.0, 0.0, 0.0), (-3.0, 0.0, 0.0)].map(|(x, y, z)| DVec3::new(x, y, z));
        let mut scene_lights: Vec<Light> =
            placed.iter().map(|&p| Light::point(p + shift, DVec3::ONE, DVec3::ONE)).collect();
        scene_lights.push(Light::directional(-DVec3::Y, DVec3::ONE, DVec3::ONE));
        let (lights, counts) = sorted_lights(&scene_lights);
        let facing =
            Facing { clusters: &clusters, to_object: glam::DMat4::from_translation(-shift) };
        let sphere = DrawSpace {
            world_box: Some((shift - 1.0, shift + 1.0)),
            material: material(),
            facing: Some(facing),
        };
        let lists = build(&lights, counts, &[unit_box(DVec3::ZERO), sphere], 16);
        assert_eq!((lists.of_draw.clone(), lists.draw_lists), (vec![0, 0], 1));
        assert!(lists.of_cluster[0].is_empty());
        let runs = &lists.of_cluster[1];
        assert_eq!(runs.len(), clusters.len());
        let local = |l: &GpuLight| match l.kind {
            super::super::types::LIGHT_DIRECTIONAL => LightAt::Toward(-vec(l.direction)),
            _ => LightAt::Point(vec(l.position) - shift),
        };
        for (cluster, &at) in clusters.iter().zip(runs) {
            let list = &lists.lists[at as usize];
            let expected: Vec<GpuLight> =
                lights.iter().filter(|&l| !cluster.unlit_by(local(l))).copied().collect();
            assert_eq!(&list.lights[..list.reaching as usize], &expected[..]);
        }
        // Every run faces away from one of the side lights or both; from above, half.
        assert!(runs.iter().all(|&at| lists.lists[at as usize].reaching < 3));
        assert!(lists.lists.len() > 3 && lists.lists.len() <= 8, "{}", lists.lists.len());
        // Without the runs, the draws' lists alone.
        let plain = DrawSpace { facing: None, ..sphere };
        let lists = build(&lights, counts, &[plain], 16);
        assert_eq!((lists.lists.len(), lists.of_cluster, lists.draw_lists), (1, vec![vec![]], 1));
    }

    #[test]
    fn faint_lights_are_left_out_while_their_sum_stays_within_the_tolerance() {
        let mut faint = Light::point(DVec3::new(100.0, 0.0, 0.0), DVec3::ONE, DVec3::ZERO);
        // 1 / (c d^2) at d about 99: 1e-9 with c = 1e5.
        faint.attenuation = DVec3::new(0.0, 0.0, 1e5);
        let bright = Light::point(DVec3::new(0.0, 3.0, 0.0), DVec3::ONE, DVec3::ONE);
        let dark = Light::point(DVec3::new(0.0, 3.0, 0.0), DVec3::ZERO, DVec3::ZERO);
        let (lights, counts) = sorted_lights(&[bright, faint, dark]);
        let lists = build(&lights, counts, &[unit_box(DVec3::ZERO)], 16);
        let list = &lists.lists[lists.of_draw[0]];
        assert_eq!(list.reaching, 1, "the faint and the dark light are left out");
        assert_eq!(list.lights[0], lights[0]);
        // A thousand faint lights: only as many as the tolerance allows go.
        let many: Vec<Light> = std::iter::repeat_n(faint, 1000).collect();
        let (lights, counts) = sorted_lights(&many);
        let lists = build(&lights, counts, &[unit_box(DVec3::ZERO)], 16);
        let list = &lists.lists[lists.of_draw[0]];
        let left_out = 1000 - list.reaching;
        let (centre, radius) =
            (DVec3::ZERO, 0.75f64.sqrt() + POSITION_MARGIN * (100.0 + 0.75f64.sqrt()) + 1e-12);
        let each =
            contribution_bound(&lights[0], &Reach::new(&lights[0]), centre, radius, &material())
                .unwrap();
        assert!(each > 1e-10 && each < 1e-8, "{each}");
        assert!(left_out > 10 && left_out < 1000, "{left_out}");
        assert!(f64::from(left_out) * each <= RANGE_TOLERANCE, "{left_out}");
        assert!(f64::from(left_out + 1) * each > RANGE_TOLERANCE, "as many as fit");
        // A negative coefficient bounds nothing.
        faint.attenuation = DVec3::new(1.0, -0.1, 1e5);
        let (lights, counts) = sorted_lights(&[faint]);
        assert_eq!(build(&lights, counts, &[unit_box(DVec3::ZERO)], 16).of_draw, [0]);
    }

    #[test]
    fn lists_are_shared_padded_aligned_and_their_padding_adds_nothing() {
        let spots: Vec<Light> = (0..10)
            .map(|i| Light::spot(DVec3::new(10.0 * i as f64, 3.0, 0.0), -DVec3::Y, 10.0, 1.0))
            .collect();
        let mut all = spots.clone();
        all.push(Light::directional(-DVec3::Y, DVec3::ONE, DVec3::ONE));
        let (lights, counts) = sorted_lights(&all);
        // Boxes under spots 0, 1 and 0 again, and one between spots 4 to 8 (all of them).
        let mut wide = unit_box(DVec3::new(60.0, 0.0, 0.0));
        wide.world_box = Some((DVec3::new(38.0, -0.5, -0.5), DVec3::new(82.0, 0.5, 0.5)));
        let draws = [
            unit_box(DVec3::ZERO),
            unit_box(DVec3::new(10.0, 0.0, 0.0)),
            unit_box(DVec3::ZERO),
            wide,
        ];
        let lists = build(&lights, counts, &draws, 256);
        assert_eq!(lists.of_draw[0], lists.of_draw[2]);
        assert_ne!(lists.of_draw[0], lists.of_draw[1]);
        let under = &lists.lists[lists.of_draw[0]];
        assert_eq!(under.counts, LightCounts { directional: 1, point: 0, spot: 1 });
        assert_eq!(under.lights[1], lights[1], "the directional light, then spot 0");
        let between = &lists.lists[lists.of_draw[3]];
        assert_eq!((between.reaching, between.counts.spot), (6, 6));
        assert!(lists.lists.iter().all(|l| l.offset % 256 == 0));
        assert!(lists.culls());
        // Beyond the most pairs, nothing is culled.
        let capped = build_within(&lights, counts, &draws, 256, lights.len() * draws.len() - 1);
        assert!(!capped.culls() && capped.of_draw == [0; 4]);
        assert_eq!(capped.not_made, Some(NoCulling::TooManyPairs));
        assert_eq!(lists.not_made, None);
        let bytes = lists.bytes();
        for list in &lists.lists {
            let at = list.offset as usize;
            let data = crate::vulkan::pod::slice_bytes(&list.lights);
            assert_eq!(&bytes[at..at + data.len()], data);
        }
        // Four spots kept of ten pad to four; five to six, with zero lights.
        let five: Vec<u32> = vec![0, 1, 2, 3, 4, 5];
        let made = padded_list(&lights, counts, &five);
        assert_eq!(made.len(), 7);
        let zero = made[6];
        assert!(zero.cos_cutoff > 1.5 && zero.diffuse == [0.0; 3] && zero.specular == [0.0; 3]);
        assert_eq!(zero.shadow_layer, -1);
    }

    #[test]
    fn a_cone_said_to_miss_a_sphere_misses_every_point_of_it() {
        // Random cones and spheres (a fixed LCG); wherever the test says the cone misses, no
        // sampled point of the sphere (surface and inside) has the shaders' c at or above
        // the threshold; and it does say so for a good share of them.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut r3 = move || DVec3::new(next(), next(), next()) * 2.0 - 1.0;
        let mut missed = 0;
        for _ in 0..2000 {
            let (apex, axis, centre) = (r3() * 3.0, r3(), r3() * 3.0);
            if axis.length() < 0.1 {
                continue;
            }
            let cutoff = 1.0 + 85.0 * (r3().x + 1.0);
            let exponent = if r3().x < 0.0 { 0.0 } else { 3.0 };
            let light = Light::spot(apex, axis, cutoff, exponent);
            let gpu = GpuLight::new(&light).unwrap();
            let radius = 0.05 + (r3().x + 1.0) * 0.5;
            let reach = Reach::new(&gpu);
            if !reach.cone_misses(centre, radius) {
                continue;
            }
            missed += 1;
            let threshold = gpu.cos_cutoff as f64 - CONE_EPSILON;
            let dir = vec(gpu.direction);
            for k in 0..400 {
                let mut d = r3();
                d = if k % 2 == 0 { d.normalize() } else { d * 0.7 };
                let p = centre + d * radius;
                let c = -(vec(gpu.position) - p).normalize().dot(dir);
                let lit = c >= threshold && (exponent == 0.0 || c > 0.0);
                assert!(
                    !lit,
                    "cone {cutoff} {exponent} at {apex} {axis}, sphere {centre} {radius}"
                );
            }
        }
        assert!(missed > 300, "{missed}");
    }
}
