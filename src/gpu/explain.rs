//! Which pipeline a render used and why (`vkshade render --explain`): the feature key, the
//! pipeline, where flat evaluated, what became of the pipeline cache, and the shadow passes.

use super::features::FeatureKey;
pub use super::light_lists::NoCulling;
use super::pipelines::PipelineKey;
use super::stats::FrameStats;
use crate::vulkan::pipeline_cache::CacheStatus;

/// Which pipeline the last render used and why.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Explanation {
    /// What the scene and the settings call for.
    pub feature_key: FeatureKey,
    /// The pipeline that rendered it.
    pub pipeline: PipelineKey,
    /// False: found among the pipelines this renderer had already built.
    pub built_now: bool,
    /// When built now: whether the pipeline cache supplied it (None: the driver gave no
    /// creation feedback).
    pub from_cache: Option<bool>,
    /// What light culling left each draw, or why every draw loops over every light.
    pub light_culling: Result<LightCulling, NoCulling>,
}

/// How many lights reach the draws of a render (`RenderOptions::light_culling`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LightCulling {
    /// The scene's direct lights.
    pub lights: u32,
    /// The fewest that reach a visible draw.
    pub fewest: u32,
    /// The most that reach a visible draw.
    pub most: u32,
    /// The distinct lists of lights, the full one included.
    pub lists: u32,
    /// The distinct pipelines they are drawn with (lists padded to the same counts share one).
    pub pipelines: u32,
    /// The runs of dense draws (`gpu::clusters`, 64 triangles each) drawn with fewer lights
    /// than their draw's list: the lights their every vertex normal faces away from.
    pub runs: u32,
}

impl LightCulling {
    /// The culling of `scene`'s visible draws, drawn with the pipelines `keys` (one per list).
    pub(crate) fn of(scene: &crate::gpu::uploaded::GpuScene, keys: &[PipelineKey]) -> Self {
        let lists = &scene.light_lists;
        let reaching = scene
            .draws
            .iter()
            .zip(&lists.of_draw)
            .filter(|(d, _)| d.visible && d.index_count > 0)
            .filter_map(|(_, &l)| lists.lists.get(l).map(|list| list.reaching));
        let (fewest, most) = reaching.fold((u32::MAX, 0), |(lo, hi), k| (lo.min(k), hi.max(k)));
        let distinct: std::collections::HashSet<&PipelineKey> = keys.iter().collect();
        // The runs' lists come after the draws'; their pipelines are asked for where the
        // render draws with them.
        let runs = match keys.len() > lists.draw_lists {
            true => (scene.draws.iter().zip(&lists.of_draw).zip(&lists.of_cluster))
                .filter(|((d, _), _)| d.visible && d.index_count > 0)
                .map(|((_, &own), runs)| runs.iter().filter(|&&l| l as usize != own).count() as u32)
                .sum(),
            false => 0,
        };
        LightCulling {
            lights: lists.lists.first().map_or(0, |l| l.reaching),
            fewest: fewest.min(most),
            most,
            lists: lists.lists.len() as u32,
            pipelines: distinct.len() as u32,
            runs,
        }
    }
}

/// What a render's explanation says beyond the explanation itself.
#[derive(Clone, Copy, Debug)]
pub struct FrameFacts<'a> {
    /// What became of the pipeline cache file.
    pub cache: &'a CacheStatus,
    /// What the frame cost (its shadow passes).
    pub stats: &'a FrameStats,
    /// Width and height of a shadow-map layer.
    pub shadow_map_size: u32,
    /// Device memory of the shadow maps.
    pub shadow_map_bytes: u64,
}

impl Explanation {
    /// The explanation as lines of text, as `--explain` prints them.
    pub fn lines(&self, facts: &FrameFacts) -> Vec<String> {
        let p = self.pipeline;
        let mut lines = vec![
            format!("feature key: {}", self.feature_key),
            format!(
                "pipeline: {:?} shading, {:?} specular, {:?} interpolation, {} sample(s), {}",
                p.model,
                p.specular,
                p.interpolation,
                p.samples,
                if p.features.is_some() {
                    "specialized to the feature key"
                } else {
                    "uber (every effect from uniforms)"
                }
            ),
        ];
        let variant = crate::gpu::variant_of(p.model);
        if variant.per_fragment_option {
            lines.push(format!(
                "{}: one colour per triangle, evaluated {}",
                variant.name,
                if p.flat_per_fragment {
                    "in each fragment from the triangle's centroid and face normal"
                } else {
                    "once, in the triangle's provoking vertex"
                }
            ));
        }
        if variant.terms_option {
            let name = variant.name;
            lines.push(match p.term_slots {
                0 => format!("{name}: the equation's per-draw terms read from the uniforms where they are used"),
                slots => format!(
                    "{name}: the equation's per-draw terms formed in the vertex stage, read as {slots} flat input slots"
                ),
            });
        }
        let file = match facts.cache {
            CacheStatus::Disabled => "no cache file".to_string(),
            CacheStatus::New => "no cache file yet (written now)".to_string(),
            CacheStatus::Loaded { bytes } => format!("cache file loaded ({bytes} bytes)"),
            CacheStatus::Ignored { .. } => "cache file ignored (rewritten now)".to_string(),
        };
        let this = match (self.built_now, self.from_cache) {
            (false, _) => "reused within this process",
            (true, Some(true)) => "built from the pipeline cache",
            (true, Some(false)) => "compiled (not in the pipeline cache)",
            (true, None) => "built (the driver does not say whether from the cache)",
        };
        lines.push(format!("pipeline cache: {file}; this pipeline: {this}"));
        if facts.stats.shadow_passes == 0 {
            lines.push("shadows: none (no shadow pass, no shadow map, no shadow code)".into());
        } else {
            let size = facts.shadow_map_size;
            lines.push(format!(
                "shadows: {} shadow pass(es) of {size}x{size} (depth bias, 3x3 PCF); {:.1} MiB of shadow maps",
                facts.stats.shadow_passes,
                facts.shadow_map_bytes as f64 / (1u64 << 20) as f64
            ));
        }
        lines.push(if p.depth_test {
            "hidden surfaces: depth buffer, cleared and tested".into()
        } else {
            "hidden surfaces: no depth buffer (one convex object, back faces culled: no two of its triangles cover each other)".into()
        });
        lines.push(format!(
            "triangles drawn: {} (runs of a dense mesh that face away are left out)",
            facts.stats.triangles
        ));
        let plain_vectors = |yes: bool, what: &str| match yes {
            true => format!("{what} apart from every surface (plain normalisation)"),
            false => format!("{what} not known apart (guarded normalisation)"),
        };
        lines.push(format!(
            "vectors to lights and eye: {}; {}; interpolated normals {}",
            plain_vectors(p.plain_vectors.lights, "point and spot lights"),
            plain_vectors(p.plain_vectors.eye, "eye"),
            match p.plain_vectors.normals {
                true => "agree within a right angle (plain normalisation)",
                false => "not known to agree (guarded normalisation)",
            }
        ));
        lines.push(match self.light_culling {
            Ok(c) => format!(
                "light culling: each object loops over the lights that reach its box: {} to {} of {} ({} lists, {} pipelines); {} runs of 64 triangles without the lights they face away from",
                c.fewest, c.most, c.lights, c.lists, c.pipelines, c.runs
            ),
            Err(why) => format!("light culling: {why}; every object loops over every light"),
        });
        lines
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpu::features::SceneFeatures;
    use crate::model::{ColorFormat, CullMode, Interpolation, ShadingModel, SpecularModel};

    fn explanation(model: ShadingModel, specialized: bool) -> Explanation {
        let scene = SceneFeatures { point: 2, ..SceneFeatures::default() };
        Explanation {
            feature_key: FeatureKey {
                scene,
                two_sided: false,
                screen_space: false,
                msaa: false,
                shadows: false,
                vertex_colors: false,
            },
            pipeline: PipelineKey {
                model,
                specular: SpecularModel::Blinn,
                interpolation: Interpolation::Perspective,
                cull: CullMode::Back,
                two_sided: false,
                format: ColorFormat::Unorm8,
                samples: 4,
                features: specialized.then_some(scene),
                shadows: false,
                flat_per_fragment: true,
                depth_test: model != ShadingModel::Phong,
                plain_vectors: crate::gpu::features::PlainVectors {
                    lights: true,
                    eye: false,
                    normals: true,
                },
                term_slots: 0,
                vertex_colors: false,
                textured: false,
            },
            built_now: true,
            from_cache: Some(false),
            light_culling: match specialized {
                true => Ok(LightCulling {
                    lights: 2,
                    fewest: 0,
                    most: 1,
                    lists: 3,
                    pipelines: 2,
                    runs: 5,
                }),
                false => Err(NoCulling::Uber),
            },
        }
    }

    #[test]
    fn the_explanation_says_what_was_chosen() {
        let stats = FrameStats { shadow_passes: 6, triangles: 1234, ..FrameStats::default() };
        let facts = FrameFacts {
            cache: &CacheStatus::Loaded { bytes: 32 },
            stats: &stats,
            shadow_map_size: 1024,
            shadow_map_bytes: 6 << 22,
        };
        let lines = explanation(ShadingModel::Flat, true).lines(&facts);
        assert!(lines[0].starts_with("feature key: 0 directional, 2 point, 0 spot lights"));
        assert_eq!(
            lines[1],
            "pipeline: Flat shading, Blinn specular, Perspective interpolation, 4 sample(s), specialized to the feature key"
        );
        assert!(lines[2].contains("in each fragment"));
        assert_eq!(
            lines[3],
            "pipeline cache: cache file loaded (32 bytes); this pipeline: compiled (not in the pipeline cache)"
        );
        assert_eq!(
            lines[4],
            "shadows: 6 shadow pass(es) of 1024x1024 (depth bias, 3x3 PCF); 24.0 MiB of shadow maps"
        );
        assert_eq!(lines[5], "hidden surfaces: depth buffer, cleared and tested");
        assert!(lines[6].starts_with("triangles drawn: 1234 "), "{}", lines[6]);
        assert_eq!(
            lines[7],
            "vectors to lights and eye: point and spot lights apart from every surface (plain normalisation); eye not known apart (guarded normalisation); interpolated normals agree within a right angle (plain normalisation)"
        );
        assert_eq!(
            lines[8],
            "light culling: each object loops over the lights that reach its box: 0 to 1 of 2 (3 lists, 2 pipelines); 5 runs of 64 triangles without the lights they face away from"
        );
        let stats = FrameStats::default();
        let facts = FrameFacts { stats: &stats, cache: &CacheStatus::Disabled, ..facts };
        let lines = explanation(ShadingModel::Phong, false).lines(&facts);
        assert!(lines[1].ends_with("uber (every effect from uniforms)"));
        assert_eq!(lines.len(), 9, "a Phong line, no flat line");
        assert_eq!(
            lines[2],
            "phong: the equation's per-draw terms read from the uniforms where they are used"
        );
        assert_eq!(
            lines[8],
            "light culling: none with the uber pipeline; every object loops over every light"
        );
        assert!(lines[3].starts_with("pipeline cache: no cache file;"));
        assert!(lines[4].starts_with("shadows: none"));
        assert!(lines[5].starts_with("hidden surfaces: no depth buffer"));
        let mut terms = explanation(ShadingModel::Phong, true);
        terms.pipeline.term_slots = 8;
        assert_eq!(
            terms.lines(&facts)[2],
            "phong: the equation's per-draw terms formed in the vertex stage, read as 8 flat input slots"
        );
    }
}
