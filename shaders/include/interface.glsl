// Every binding number, interface block and push constant of vkshade, once.
// Must match src/gpu/types.rs (src/gpu/spirv_check.rs asserts the sizes) and src/vulkan/descriptor.rs.
#ifndef VKSHADE_INTERFACE_GLSL
#define VKSHADE_INTERFACE_GLSL

#define BINDING_FRAME 0
#define BINDING_LIGHTS 1
#define BINDING_OBJECTS 2
#define BINDING_LIGHT_BLOCK 3

#define LIGHT_POINT 0u
#define LIGHT_DIRECTIONAL 1u
#define LIGHT_SPOT 2u

// Gouraud's colours between its stages are scaled by 2^-64 (gouraud.vert): exactly
// representable, and exact on every colour above 2^-62.
const float GOURAUD_SCALE = 5.421010862427522e-20;

// 0: Phong specular (v.r)^alpha, 1: Blinn specular (n.h)^beta.
layout(constant_id = 0) const uint SPECULAR_MODEL = 0u;
// A back face is lit with its normal flipped.
layout(constant_id = 1) const bool TWO_SIDED = false;
// The scene's feature key (src/gpu/features.rs). SPECIALIZED = false is the uber pipeline: light
// counts come from the frame uniform and every effect's code is present. Specialized, the
// counts are constants (the loops unroll) and absent effects' code is compiled out.
layout(constant_id = 2) const bool SPECIALIZED = false;
layout(constant_id = 3) const uint DIRECTIONAL_COUNT = 0u;
layout(constant_id = 4) const uint POINT_COUNT = 0u;
layout(constant_id = 5) const uint SPOT_COUNT = 0u;
layout(constant_id = 6) const bool HAS_ATTENUATION = true;
// Bit k set: some light of kind k (0 directional, 1 point, 2 spot) has a non-zero I_s and
// some object a non-zero k_s.
layout(constant_id = 7) const uint SPECULAR_KINDS = 7u;
layout(constant_id = 8) const bool HAS_EMISSION = true;
// Specialized pipelines whose lights fit read them from a uniform block of exactly their count
// (on llvmpipe a storage-buffer load per light per fragment costs far more than a uniform
// read); the uber pipeline, and scenes with more lights than a uniform block holds, from the storage
// buffer. Both bindings view the same buffer.
layout(constant_id = 9) const bool LIGHTS_IN_BLOCK = false;
layout(constant_id = 10) const uint LIGHT_BLOCK_COUNT = 1u;
// Every point and spot light (PLAIN_LIGHTS), or the eye (PLAIN_EYE), lies well apart from
// every surface the frame draws and within range of it (`PlainVectors`, src/gpu/features.rs): the
// vector from a surface to it is normalised with the plain formula alone (normalize_plain_if).
layout(constant_id = 11) const bool PLAIN_LIGHTS = false;
layout(constant_id = 12) const bool PLAIN_EYE = false;
// Every vertex normal, transformed, and every interpolated normal has a squared length well
// in range (corner normals of unit length that agree within a right angle, a transform that
// keeps angles and scales by 1e-6..1e6): normalised with the plain formula alone.
layout(constant_id = 13) const bool PLAIN_NORMALS = false;


struct Light {
    vec3 position;      // point, spot
    uint kind;          // LIGHT_*
    vec3 direction;     // unit, the way the light travels (directional, spot)
    float cos_cutoff;   // spot
    vec3 diffuse;
    float exponent;     // spot
    vec3 specular;
    int shadow_layer;   // the light's shadow-map layer, -1 without shadows
    vec3 attenuation;   // a, b, c of 1 / (a + b d + c d^2)
    float pad1;
};

struct Object {
    mat4 model;
    mat4 normal_matrix; // inverse transpose of the model's linear part
};

layout(set = 0, binding = BINDING_FRAME, std140) uniform Frame {
    mat4 view_proj;
    vec4 eye;           // xyz
    vec4 ambient;       // rgb: global ambient plus every light's own ambient
    // The lights are sorted by kind: directional, then point, then spot.
    uint directional_count;
    uint point_count;
    uint spot_count;
    uint pad0;
} frame;

layout(set = 0, binding = BINDING_LIGHTS, std430) readonly buffer Lights {
    Light items[];
} lights;

layout(set = 0, binding = BINDING_LIGHT_BLOCK, std140) uniform LightBlock {
    Light items[LIGHT_BLOCK_COUNT];
} light_block;

// Field f of light i, from whichever binding the pipeline reads.
#define LIGHT(i, f) ((SPECIALIZED && LIGHTS_IN_BLOCK) ? light_block.items[i].f : lights.items[i].f)

layout(set = 0, binding = BINDING_OBJECTS, std430) readonly buffer Objects {
    Object items[];
} objects;

// The object drawn, and its material: a constant for the whole draw, not a storage-buffer load
// per fragment.
layout(push_constant, std430) uniform Draw {
    uint object_index;
    uint shadow_layer;   // shadow pass only
    float normal_scale;  // the normal map's x and y factor; 0 for a draw without one
    uint pad1;
    vec4 ambient;        // rgb: k_a
    vec4 diffuse;        // rgb: k_d
    vec4 specular;       // rgb: k_s, w: alpha
    vec4 emission;       // rgb: k_e, w: beta
} draw;

// Screen-space ("screen") interpolation. `noperspective` is not used: on lavapipe it yields
// NaN when the rasteriser clips a triangle at the near plane. Instead a vertex attribute is
// multiplied by its clip w and interpolated perspective-correctly together with w; their
// quotient is linear in screen space, and it is defined wherever a fragment is visible
// (w >= near > 0 there). SCREEN_SPACE (0 or 1) is set by build.rs.
#ifndef SCREEN_SPACE
#define SCREEN_SPACE 0
#endif

// Shadow maps (set 1, shaders/include/shadows.glsl): a compile-time permutation (SHADOWS 0 or
// 1, set by build.rs), so that a pipeline for a scene without shadows has no shadow code and
// no shadow bindings at all.
#ifndef SHADOWS
#define SHADOWS 0
#endif

// Texture maps (shaders/include/maps.glsl): a compile-time permutation (TEXTURED 0 or 1).
#ifndef TEXTURED
#define TEXTURED 0
#endif
// The vertex stage of a variant that lights there (Gouraud, flat) with texture maps passes
// the sums of ambient, diffuse and specular light apart (terms.glsl), for the fragment stage
// to weigh with the texels.
#ifndef SPLIT_TERMS
#define SPLIT_TERMS 0
#endif

#endif
