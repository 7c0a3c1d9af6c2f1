//! The render plan: every decision a frame needs, made from plain facts and nothing else. The
//! device's capabilities (`DeviceCaps`, read once when a renderer starts), the upload's state
//! (`SceneFacts`) and the settings go in; the pipeline key, the light lists' keys, the feature
//! key and the shadow passes come out. `Renderer::prepare`, `prepare_ahead`, `submit` (and so
//! the frame's recording) and `--explain` read one plan; none of them decides again. No device
//! is needed, so each decision has a unit test of its own below.

use super::features::{self, FeatureKey, PlainVectors, SceneFeatures};
use super::interface;
use super::light_lists::{LightLists, NoCulling};
use super::options::{terms_pay, DepthTest, FlatEvaluation, RenderOptions, TermSource};
use super::pipelines::PipelineKey;
use crate::error::{Error, Result, Setting};
use crate::model::{
    ColorFormat, CullMode, Geometry, Interpolation, RenderSettings, Scene, Shading, ShadingModel,
};

/// `FlatEvaluation::Auto` goes per fragment when triangles x this exceed the pixels.
pub const FLAT_PER_FRAGMENT_RATIO: u64 = 2;

/// What the plan needs to know of a device, read once when the renderer starts.
#[derive(Clone, Debug, PartialEq)]
pub struct DeviceCaps {
    /// A CPU device (lavapipe): flat may evaluate per fragment and Phong's terms may come
    /// from the vertex stage where that pays, since llvmpipe's costs differ from a GPU's.
    pub cpu: bool,
    /// The vertex stage's outputs and the fragment stage's inputs hold Phong's term slots.
    pub term_inputs_fit: bool,
    /// The largest target width and height.
    pub max_size: (u32, u32),
    /// The sample counts a colour target of each format can have (colour and depth together).
    pub sample_counts: Vec<(ColorFormat, Vec<u32>)>,
}

impl DeviceCaps {
    /// The capabilities of a device whose limits and per-format sample counts are these.
    pub fn new(
        cpu: bool,
        limits: &ash::vk::PhysicalDeviceLimits,
        sample_counts: Vec<(ColorFormat, Vec<u32>)>,
    ) -> DeviceCaps {
        let components =
            limits.max_vertex_output_components.min(limits.max_fragment_input_components);
        DeviceCaps {
            cpu,
            // One location more for the built-in outputs.
            term_inputs_fit: components / 4 > interface::TERM_LOCATION + interface::TERM_SLOTS,
            max_size: (
                limits.max_image_dimension2_d.min(limits.max_framebuffer_width),
                limits.max_image_dimension2_d.min(limits.max_framebuffer_height),
            ),
            sample_counts,
        }
    }

    /// The sample counts the device can render `format` with.
    pub fn sample_counts(&self, format: ColorFormat) -> &[u32] {
        self.sample_counts
            .iter()
            .find(|(f, _)| *f == format)
            .map(|(_, counts)| counts.as_slice())
            .unwrap_or(&[])
    }

    /// Whether the device can honour the settings; the error's key is `width`, `height` or
    /// `samples`.
    pub fn check(&self, settings: &RenderSettings) -> Result<()> {
        let (max_width, max_height) = self.max_size;
        for (key, value, max) in [
            (Setting::Width, settings.width, max_width),
            (Setting::Height, settings.height, max_height),
        ] {
            if value == 0 || value > max {
                return Err(Error::unsupported(
                    key,
                    format!("{value} is outside 1..={max}, the device's limit"),
                ));
            }
        }
        settings.shading.check()?;
        if settings.depth && settings.samples > 1 {
            return Err(Error::unsupported(
                Setting::Samples,
                format!("depth is read back from single-sample targets only; this render has {} samples (render depth with 1)", settings.samples),
            ));
        }
        let counts = self.sample_counts(settings.format);
        if !counts.contains(&settings.samples) {
            let list: Vec<String> = counts.iter().map(u32::to_string).collect();
            return Err(Error::unsupported(
                Setting::Samples,
                format!(
                    "{} samples are not supported by this device; it has {}",
                    settings.samples,
                    list.join(", ")
                ),
            ));
        }
        Ok(())
    }

    /// Whether flat shading evaluates per fragment for a scene of `triangles` triangles:
    /// llvmpipe's vertex stage evaluates the equation several times more slowly than its
    /// fragment stage, so a CPU device does where triangles outnumber pixels.
    pub fn flat_per_fragment(
        &self,
        triangles: u64,
        settings: &RenderSettings,
        options: &RenderOptions,
    ) -> bool {
        match options.flat_evaluation {
            FlatEvaluation::PerVertex => false,
            FlatEvaluation::PerFragment => true,
            FlatEvaluation::Auto => {
                let pixels = u64::from(settings.width) * u64::from(settings.height);
                self.cpu && triangles.saturating_mul(FLAT_PER_FRAGMENT_RATIO) > pixels
            }
        }
    }

    /// Where a Phong pipeline for a scene of `triangles` triangles takes the equation's terms
    /// from the vertex stage (`RenderOptions::term_source`; `pipeline_key` decides with the
    /// scene's slots).
    fn terms_wanted(
        &self,
        triangles: u64,
        settings: &RenderSettings,
        options: &RenderOptions,
    ) -> TermsWanted {
        if !self.term_inputs_fit {
            return TermsWanted::No;
        }
        match options.term_source {
            TermSource::Uniforms => TermsWanted::No,
            TermSource::Vertex => TermsWanted::Yes,
            TermSource::Auto if self.cpu => TermsWanted::WherePaid {
                pixels: u64::from(settings.width) * u64::from(settings.height),
                triangles,
            },
            TermSource::Auto => TermsWanted::No,
        }
    }
}

/// What the plan reads of an upload: plain facts, no device objects (`GpuScene::facts`).
#[derive(Clone, Copy, Debug)]
pub struct SceneFacts<'a> {
    /// What the scene calls for.
    pub features: SceneFeatures,
    /// Triangles uploaded.
    pub triangles: u64,
    /// Exactly one object is visible and its mesh is convex.
    pub one_convex_object: bool,
    /// The vectors to the lights, to the eye and the interpolated normals that may be
    /// normalised without the guarded path (`features::PlainVectors`), before the settings decide.
    pub plain_vectors: PlainVectors,
    /// Whether vertex normals were uploaded.
    pub has_normals: bool,
    /// Whether the meshes were uploaded with a colour per vertex (`GpuScene::vertex_colors`).
    pub vertex_colors: bool,
    /// Whether the meshes were uploaded with texture coordinates (`GpuScene::textured`).
    pub textured: bool,
    /// Why flat shading cannot render this upload on this device, if it cannot.
    pub flat_unsupported: Option<&'a str>,
    /// Each draw's lights, as last applied.
    pub light_lists: &'a LightLists,
    /// The shadow maps the next frame draws (0 where none changed or none are cast).
    pub shadow_passes: u32,
}

/// What a guess of the pipeline is told of a scene's mesh files, which only their reading
/// tells (`RenderPlan::ahead`).
#[derive(Clone, Copy, Debug, Default)]
pub struct Known {
    /// The scene's triangles, its mesh files' included.
    pub triangles: Option<u64>,
    /// Some mesh file has vertex colours.
    pub file_colors: bool,
    /// Some mesh's texture coordinates will be read by maps (`MemoryEstimate::textured`).
    pub file_uvs: bool,
    /// The kinds of map the visible mesh files' objects read (`MemoryEstimate::file_maps`).
    pub file_maps: u32,
}

/// Where a render's Phong terms are wanted from the vertex stage (`DeviceCaps::terms_wanted`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum TermsWanted {
    /// From the uniforms.
    No,
    /// From the vertex stage wherever the pipeline can take them so (`TermSource::Vertex`).
    Yes,
    /// Where they pay for a draw of this many triangles into this many pixels (`terms_pay`).
    WherePaid { pixels: u64, triangles: u64 },
}

/// Every decision of one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderPlan {
    /// The main pass's pipeline.
    pub key: PipelineKey,
    /// With light culling, each light list's pipeline; else why every draw reads the full list.
    pub list_keys: std::result::Result<Vec<PipelineKey>, NoCulling>,
    /// What the scene and the settings call for (`--explain`).
    pub feature_key: FeatureKey,
    /// The shadow maps this frame draws before the main pass.
    pub shadow_passes: u32,
}

impl RenderPlan {
    /// The plan of a frame of an upload with these facts, rendered with `settings` as
    /// `options` say: an error where the device cannot honour the settings or the upload was
    /// not made for the variant asked for.
    pub fn new(
        caps: &DeviceCaps,
        scene: &SceneFacts,
        settings: &RenderSettings,
        options: &RenderOptions,
    ) -> Result<RenderPlan> {
        caps.check(settings)?;
        let model = settings.shading.model;
        let variant = super::variant_of(model);
        if let (true, Some(why)) = (variant.needs_flat_buffers(), scene.flat_unsupported) {
            return Err(Error::invalid(Setting::Shading, why.to_string()));
        }
        if variant.needs_normals() && !scene.has_normals {
            return Err(Error::invalid(
                Setting::Shading,
                format!("{model:?} shading needs vertex normals; this scene was uploaded for flat shading only"),
            ));
        }
        let flat_per_fragment = variant.per_fragment_option
            && caps.flat_per_fragment(scene.triangles, settings, options);
        let key = pipeline_key(
            settings,
            options,
            scene.features,
            flat_per_fragment,
            needs_depth_test(scene.one_convex_object, settings, options),
            plain_vectors(settings, options, scene.plain_vectors),
            (caps.terms_wanted(scene.triangles, settings, options), scene.vertex_colors),
            scene.textured,
        );
        Ok(RenderPlan {
            list_keys: list_keys(scene.light_lists, (settings, scene.triangles), options, &key),
            key,
            feature_key: FeatureKey {
                vertex_colors: scene.vertex_colors,
                ..FeatureKey::new(scene.features, settings)
            },
            shadow_passes: scene.shadow_passes,
        })
    }

    /// The pipeline that rendering `scene`'s upload with `settings` most likely needs, from
    /// the scene alone (before its meshes exist): its feature key, every vector apart from the
    /// surfaces and, for a single convex shape, no depth buffer. `triangles`, where known (a
    /// mesh file's from its face lines), sets flat's evaluation and Phong's terms; without
    /// them a scene with a mesh file gets no guess for flat (None) and a dense mesh's for
    /// Phong. `file_colors`: some mesh file has vertex colours (`ObjSummary::colors`, known to a
    /// caller that read the files for the budget); a mesh built in code says its own.
    pub fn ahead(
        caps: &DeviceCaps,
        scene: &Scene,
        settings: &RenderSettings,
        options: &RenderOptions,
        known: Known,
    ) -> Result<Option<PipelineKey>> {
        let Known { triangles, file_colors, file_uvs, file_maps } = known;
        caps.check(settings)?;
        // The shapes' triangles; None with a mesh file, whose count only its reading tells.
        let triangles = triangles.or_else(|| {
            scene.objects.iter().try_fold(0u64, |sum, object| match &object.geometry {
                Geometry::Shape(shape) => {
                    sum.checked_add(crate::model::scene::shape_triangle_count(shape))
                }
                Geometry::Built(mesh) => sum.checked_add(mesh.mesh().triangle_count() as u64),
                Geometry::Mesh(_) => None,
            })
        });
        let per_fragment_option = super::variant_of(settings.shading.model).per_fragment_option;
        let flat_per_fragment = match (per_fragment_option, triangles) {
            (true, Some(triangles)) => caps.flat_per_fragment(triangles, settings, options),
            (true, None) => return Ok(None),
            (false, _) => false,
        };
        let seen = scene.visible_objects();
        let mut visible = seen.objects.iter();
        let one_convex_shape = match (visible.next(), visible.next()) {
            (Some(object), None) => matches!(
                object.geometry,
                Geometry::Shape(ref shape) if crate::model::mesh::shape_is_convex(shape)
            ),
            _ => false,
        };
        // The kinds of map the visible draws read: the shapes' objects' and the built meshes'
        // groups' (or their objects' where a group has none), and the files' as told.
        let mut texture_maps = file_maps;
        for object in &seen.objects {
            let own = object.maps.as_deref().map_or(0, |m| m.bits());
            texture_maps |= match &object.geometry {
                Geometry::Shape(_) => own,
                Geometry::Built(mesh) if mesh.mesh().has_uvs() => {
                    let groups = &mesh.mesh().groups;
                    let each = groups.iter().map(|g| g.maps.as_deref().map_or(own, |m| m.bits()));
                    each.fold(if groups.is_empty() { own } else { 0 }, |a, b| a | b)
                }
                _ => 0,
            };
        }
        Ok(Some(pipeline_key(
            settings,
            options,
            SceneFeatures { texture_maps, ..SceneFeatures::of(&seen) },
            flat_per_fragment,
            needs_depth_test(one_convex_shape, settings, options),
            plain_vectors(
                settings,
                options,
                PlainVectors { lights: true, eye: true, normals: true },
            ),
            (
                caps.terms_wanted(triangles.unwrap_or(u64::MAX), settings, options),
                // Known from the meshes built in code; a mesh file's from its caller, who read
                // it (a miss: the pipeline is compiled at the first frame).
                file_colors
                    || scene.objects.iter().any(|o| match &o.geometry {
                        Geometry::Built(mesh) => mesh.mesh().has_colors(),
                        _ => false,
                    }),
            ),
            // A file's coordinates as its caller read them.
            file_uvs || scene.objects.iter().any(crate::model::mesh::scene_shows_uvs),
        )))
    }
}

/// Which of the vectors apart in the scene (`facts`) a pipeline may normalise without the
/// guarded path: only specialized, with one sample a pixel, where every shaded point lies in
/// its triangle.
fn plain_vectors(
    settings: &RenderSettings,
    options: &RenderOptions,
    facts: PlainVectors,
) -> PlainVectors {
    let specialized = !options.uber && settings.samples == 1 && options.plain_normalisation;
    PlainVectors {
        lights: specialized && facts.lights,
        eye: specialized && facts.eye,
        // Interpolated in screen space, the normal is scaled by the fragment's clip w, which
        // lies between the near and the far plane.
        normals: specialized
            && facts.normals
            && (settings.shading.interpolation == Interpolation::Perspective
                || (settings.camera.near >= 1e-6 && settings.camera.far <= 1e12)),
    }
}

/// With light culling (`RenderOptions::light_culling`), each light list's pipeline key: the
/// render's `key` with the list's counts; else why every draw reads the full list (culling
/// off, the uber pipeline, MSAA, whose pixel centres may lie outside a triangle and so
/// outside its object's box, or no list shorter than the full one).
fn list_keys(
    lists: &LightLists,
    (settings, triangles): (&RenderSettings, u64),
    options: &RenderOptions,
    key: &PipelineKey,
) -> std::result::Result<Vec<PipelineKey>, NoCulling> {
    if !options.light_culling {
        return Err(NoCulling::Off);
    }
    let features = key.features.ok_or(NoCulling::Uber)?;
    if settings.samples != 1 {
        return Err(NoCulling::Msaa);
    }
    if !lists.culls() {
        return Err(lists.not_made.unwrap_or(NoCulling::NothingToLeaveOut));
    }
    // Flat shading, and two-sided lighting, draw every run with its draw's list.
    let drawn = match runs_have_lists(settings, triangles) {
        true => &lists.lists[..],
        false => lists.lists.get(..lists.draw_lists).unwrap_or(&lists.lists[..]),
    };
    Ok(drawn
        .iter()
        .map(|list| PipelineKey {
            features: Some(SceneFeatures {
                directional: list.counts.directional,
                point: list.counts.point,
                spot: list.counts.spot,
                ..features
            }),
            ..*key
        })
        .collect())
}

/// Whether the runs of dense draws are drawn with their own light lists
/// (`LightLists::of_cluster`) in a render with `settings` of `triangles` triangles: in Gouraud
/// and Phong shading, whose normals are the vertices' that the runs' cones hold, lit on one
/// side (two-sided lighting turns a back face's round). Gouraud evaluates the lights at the
/// vertices, so only where there are more than one triangle to two pixels does that stage
/// weigh more than a part of the draw a list costs (measured on lavapipe: a 1M-triangle
/// sphere at 512 x 512 0.90x, a 65k one 1.02-1.09x).
pub(crate) fn runs_have_lists(settings: &RenderSettings, triangles: u64) -> bool {
    let pixels = u64::from(settings.width) * u64::from(settings.height);
    let shading: &Shading = &settings.shading;
    let model = match shading.model {
        ShadingModel::Flat => false,
        ShadingModel::Gouraud => triangles.saturating_mul(2) > pixels,
        ShadingModel::Phong => true,
    };
    model && !shading.two_sided
}

/// Whether the main pass with `settings` of a scene (of one visible convex object, or not)
/// tests depth (`DepthTest`).
fn needs_depth_test(
    one_convex_object: bool,
    settings: &RenderSettings,
    options: &RenderOptions,
) -> bool {
    match options.depth_test {
        DepthTest::Always => true,
        DepthTest::Auto => {
            settings.depth || settings.shading.cull != CullMode::Back || !one_convex_object
        }
    }
}

/// The pipeline of a render with `settings` of a scene with these features, flat evaluation,
/// depth test and vectors apart; `terms`: where the terms are wanted from the vertex stage;
/// `vertex_colors`: the upload has a colour stream to read; `textured`: texture coordinates.
#[allow(clippy::too_many_arguments, reason = "each a decision the key records")]
fn pipeline_key(
    settings: &RenderSettings,
    options: &RenderOptions,
    features: SceneFeatures,
    flat_per_fragment: bool,
    depth_test: bool,
    plain_vectors: PlainVectors,
    (terms, vertex_colors): (TermsWanted, bool),
    textured: bool,
) -> PipelineKey {
    let shading = settings.shading;
    let possible = super::variant_of(shading.model).terms_option
        && !options.uber
        && !features.shadows
        && !vertex_colors;
    let read = features::term_slots_of(&features, textured);
    let tiers: &[u32] = match textured {
        true => &super::variant::TEXTURED_TERM_TIERS,
        false => &super::variant::TERM_TIERS,
    };
    let tier = tiers.iter().copied().find(|&tier| read <= u64::from(tier));
    let term_slots = tier.filter(|&tier| {
        possible
            && match terms {
                TermsWanted::No => false,
                TermsWanted::Yes => true,
                TermsWanted::WherePaid { pixels, triangles } => {
                    terms_pay(pixels, triangles, read, u64::from(tier))
                }
            }
    });
    PipelineKey {
        model: shading.model,
        specular: shading.specular,
        interpolation: shading.interpolation,
        cull: shading.cull,
        two_sided: shading.two_sided,
        format: settings.format,
        samples: settings.samples,
        features: (!options.uber).then_some(features),
        shadows: features.shadows,
        flat_per_fragment,
        depth_test,
        plain_vectors,
        term_slots: term_slots.unwrap_or(0),
        vertex_colors,
        textured,
    }
}

#[cfg(test)]
mod tests;
