// The per-draw terms of the lighting equation, and where the stage that lights reads them.
//
// By default (and in every stage but TERMS_IN's) each term is read from the frame uniform,
// the lights and the draw's push constants where it is used: k_d I_d and k_s I_s are formed
// there, as shade() always formed them.
//
// TERMS_BY_VERTEX (a compile-time permutation of Phong, specialized pipelines only, set by
// build.rs): the vertex stage forms the same terms from the same values with the same
// expressions (TERMS_OUT, write_terms) and passes them as flat outputs, which the fragment
// stage reads (TERMS_IN). llvmpipe makes every uniform and push-constant load of a fragment
// shader a bounds-checked gather of eight lanes, while a flat input is one load a block: on
// lavapipe a third of a Phong frame of small triangles went to those gathers. The terms are
// the same floats either way, so the image is the same to the bit.
//
// The slots, in order (the lights in the kind-sorted order of the list, each kind's slots as
// its specialization says; src/gpu/features.rs `term_slots` counts them the same way):
//   0: the eye's position, alpha;   1: k_e + k_a I_a (the ambient term), beta;
//   a directional light: its direction; k_d I_d; k_s I_s where directional lights have specular;
//   a point light: its position, a; k_d I_d, b; k_s I_s (or 0), c where points have specular or
//     the scene attenuation (a, b, c: the attenuation's coefficients);
//   a spot light: its position, cos_cutoff; its direction, exponent; k_d I_d; k_s I_s where
//     spots have specular; (a, b, c) where the scene has attenuation.
// With TEXTURED (MATERIAL_TERMS) the texels multiply the coefficients before the lights do,
// (t_d k_d) I_d, so the products cannot be formed ahead: slot 1 holds I_a (and beta), each
// light's diffuse and specular slots its I_d and I_s alone, and three more slots after the
// lights the draw's coefficients, (k_a, k_e.r), (k_d, k_e.g), (k_s, k_e.b); the fragment stage
// forms each product with the uniforms' expressions from the same floats: the same bits.
#ifndef VKSHADE_TERMS_GLSL
#define VKSHADE_TERMS_GLSL

#include "interface.glsl"
#include "maps.glsl"

#ifndef TERMS_BY_VERTEX
#define TERMS_BY_VERTEX 0
#endif
// VERTEX_COLORS (a compile-time permutation, never beside TERMS_BY_VERTEX): the stage that
// lights multiplies k_a and k_d by the vertex colour it was given (its main sets vertex_tint
// before shade()), as the contract says: k_e + (c k_a) I_a + sum (c k_d) I_d ... . Without it
// the terms are the same expressions as ever, and so the same bits.
#ifndef VERTEX_COLORS
#define VERTEX_COLORS 0
#endif
#if VERTEX_COLORS
vec3 vertex_tint;
#define TINTED(k) ((k) * vertex_tint)
#else
#define TINTED(k) (k)
#endif
// TEXTURED: k_a, k_d and k_s times their maps' texels (maps.glsl), where this stage has them;
// SPLIT_TERMS: the coefficients left out (1), the light alone (Gouraud's and flat's vertex
// stage, whose fragment stage weighs each sum).
#if SPLIT_TERMS
#define MAPPED(k, m) vec3(1.0)
#elif TEXTURED
#define MAPPED(k, m) ((k) * (m))
#else
#define MAPPED(k, m) (k)
#endif
// The loops over the lights, unrolled where the terms come from the vertex stage: a slot is
// read as one load where its index is a constant (the counts are specialization constants),
// and as an indexed load from the whole array where it is not; llvmpipe's heuristic leaves a
// long loop body rolled. (The stages that include this declare GL_EXT_control_flow_attributes.)
#if TERMS_BY_VERTEX
#define TERMS_UNROLL [[unroll]]
#else
#define TERMS_UNROLL
#endif
// The slots declared, one flat input array (8, 16 or 28, set by build.rs: the smallest that
// holds the scene's, since llvmpipe sets an input array up whole in every triangle, read or
// not; one input per slot would compile more slowly for the same frame), from location 3 to
// at most location 30: lavapipe has 32 (128 components), and the validation layer counts the
// built-in outputs against them too. (The Vulkan minimum is 16 locations: the renderer uses
// this permutation only where the device has 32.)
#ifndef TERM_SLOTS
#define TERM_SLOTS 28
#endif
// The textured permutations' texture coordinate and tangent take locations 4 and 5.
#if TEXTURED
#define TERM_LOCATION 6
#else
#define TERM_LOCATION 3
#endif
#if TERMS_BY_VERTEX && TEXTURED
#define MATERIAL_TERMS 1
#else
#define MATERIAL_TERMS 0
#endif

// Which kinds of light compute specular at all (the uber pipeline: every kind).
bool directional_specular() {
    return !SPECIALIZED || (SPECULAR_KINDS & 1u) != 0u;
}
bool point_specular() {
    return !SPECIALIZED || (SPECULAR_KINDS & 2u) != 0u;
}
bool spot_specular() {
    return !SPECIALIZED || (SPECULAR_KINDS & 4u) != 0u;
}

#if TERMS_BY_VERTEX
// The slots of one light of each kind, and the first slot of light i.
uint directional_slots() {
    return directional_specular() ? 3u : 2u;
}
uint point_slots() {
    return (point_specular() || HAS_ATTENUATION) ? 3u : 2u;
}
uint spot_slots() {
    return 3u + (spot_specular() ? 1u : 0u) + (HAS_ATTENUATION ? 1u : 0u);
}
uint light_slot(uint i) {
    uint points = DIRECTIONAL_COUNT;
    uint spots = points + POINT_COUNT;
    uint point_base = 2u + DIRECTIONAL_COUNT * directional_slots();
    uint spot_base = point_base + POINT_COUNT * point_slots();
    if (i < points) {
        return 2u + i * directional_slots();
    }
    if (i < spots) {
        return point_base + (i - points) * point_slots();
    }
    return spot_base + (i - spots) * spot_slots();
}
bool is_point(uint i) {
    return i >= DIRECTIONAL_COUNT && i < DIRECTIONAL_COUNT + POINT_COUNT;
}
bool is_spot(uint i) {
    return i >= DIRECTIONAL_COUNT + POINT_COUNT;
}
// The first of the draw's coefficients' slots (MATERIAL_TERMS): after the lights'.
uint material_slot() {
    return light_slot(DIRECTIONAL_COUNT + POINT_COUNT + SPOT_COUNT);
}
#endif

#if TERMS_BY_VERTEX && defined(TERMS_IN)
layout(location = TERM_LOCATION) flat in vec4 terms[TERM_SLOTS];

// Slot k (a constant once specialized).
vec4 term(uint k) {
    return terms[k];
}

vec3 term_eye() {
    return term(0u).xyz;
}
#if MATERIAL_TERMS
// The uniforms' expressions below, the draw's and the lights' values read from the slots.
float term_alpha() {
    return term(0u).w * map_ns;
}
vec3 term_ambient() {
    vec4 a = term(material_slot());
    vec3 k_e = vec3(a.w, term(material_slot() + 1u).w, term(material_slot() + 2u).w);
    vec3 k_a = MAPPED(a.xyz, map_ka);
    return (!SPECIALIZED || HAS_EMISSION) ? k_e + k_a * term(1u).xyz : k_a * term(1u).xyz;
}
float term_beta() {
    return term(1u).w * map_ns;
}
#else
float term_alpha() {
    return term(0u).w;
}
vec3 term_ambient() {
    return term(1u).xyz;
}
float term_beta() {
    return term(1u).w;
}
#endif
vec3 term_position(uint i) {
    return term(light_slot(i)).xyz;
}
vec3 term_direction(uint i) {
    return term(light_slot(i) + (is_spot(i) ? 1u : 0u)).xyz;
}
float term_cos_cutoff(uint i) {
    return term(light_slot(i)).w;
}
float term_spot_exponent(uint i) {
    return term(light_slot(i) + 1u).w;
}
#if MATERIAL_TERMS
vec3 term_diffuse(uint i) {
    vec3 k_d = MAPPED(term(material_slot() + 1u).xyz, map_kd);
    return k_d * term(light_slot(i) + (is_spot(i) ? 2u : 1u)).xyz;
}
vec3 term_specular(uint i) {
    vec3 k_s = MAPPED(term(material_slot() + 2u).xyz, map_ks);
    return k_s * term(light_slot(i) + (is_spot(i) ? 3u : 2u)).xyz;
}
#else
vec3 term_diffuse(uint i) {
    return term(light_slot(i) + (is_spot(i) ? 2u : 1u)).xyz;
}
vec3 term_specular(uint i) {
    return term(light_slot(i) + (is_spot(i) ? 3u : 2u)).xyz;
}
#endif
vec3 term_attenuation(uint i) {
    uint at = light_slot(i);
    if (is_point(i)) {
        return vec3(term(at).w, term(at + 1u).w, term(at + 2u).w);
    }
    return term(at + (spot_specular() ? 4u : 3u)).xyz;
}
#else
vec3 term_eye() {
    return frame.eye.xyz;
}
float term_alpha() {
#if TEXTURED
    return draw.specular.w * map_ns;
#else
    return draw.specular.w;
#endif
}
// Without emission k_e is 0 and 0 + x is x: the same bits either way.
vec3 term_ambient() {
#if SPLIT_TERMS
    // The ambient sum goes apart (`split_ambient`): the direct light alone here.
    return vec3(0.0);
#else
    vec3 k_a = MAPPED(TINTED(draw.ambient.rgb), map_ka);
    return (!SPECIALIZED || HAS_EMISSION) ? draw.emission.rgb + k_a * frame.ambient.rgb
                                          : k_a * frame.ambient.rgb;
#endif
}
#if SPLIT_TERMS
// The ambient light the fragment stage weighs with k_a and its map: I_a, tinted.
vec3 split_ambient() {
    return TINTED(frame.ambient.rgb);
}
#endif
float term_beta() {
#if TEXTURED
    return draw.emission.w * map_ns;
#else
    return draw.emission.w;
#endif
}
vec3 term_position(uint i) {
    return LIGHT(i, position);
}
vec3 term_direction(uint i) {
    return LIGHT(i, direction);
}
float term_cos_cutoff(uint i) {
    return LIGHT(i, cos_cutoff);
}
float term_spot_exponent(uint i) {
    return LIGHT(i, exponent);
}
vec3 term_diffuse(uint i) {
    return TINTED(MAPPED(draw.diffuse.rgb, map_kd)) * LIGHT(i, diffuse);
}
vec3 term_specular(uint i) {
    return MAPPED(draw.specular.rgb, map_ks) * LIGHT(i, specular);
}
vec3 term_attenuation(uint i) {
    return LIGHT(i, attenuation);
}
#endif

#if TERMS_BY_VERTEX && defined(TERMS_OUT)
layout(location = TERM_LOCATION) flat out vec4 terms_out[TERM_SLOTS];

// Sets slot k (a constant once specialized).
void set_term(uint k, vec4 value) {
    terms_out[k] = value;
}

// The diffuse and specular slots of light i: k_d I_d and k_s I_s, or with MATERIAL_TERMS the
// light's own I_d and I_s (the fragment stage multiplies by its mapped coefficients).
vec3 slot_diffuse(uint i) {
    return MATERIAL_TERMS != 0 ? LIGHT(i, diffuse) : term_diffuse(i);
}
vec3 slot_specular(uint i) {
    return MATERIAL_TERMS != 0 ? LIGHT(i, specular) : term_specular(i);
}

// Every slot the fragment stage reads, from the uniform accessors above.
void write_terms() {
#if MATERIAL_TERMS
    set_term(0u, vec4(term_eye(), draw.specular.w));
    set_term(1u, vec4(frame.ambient.rgb, draw.emission.w));
    uint m = material_slot();
    set_term(m, vec4(draw.ambient.rgb, draw.emission.r));
    set_term(m + 1u, vec4(draw.diffuse.rgb, draw.emission.g));
    set_term(m + 2u, vec4(draw.specular.rgb, draw.emission.b));
#else
    set_term(0u, vec4(term_eye(), term_alpha()));
    set_term(1u, vec4(term_ambient(), term_beta()));
#endif
    uint i = 0u;
    TERMS_UNROLL for (uint end = DIRECTIONAL_COUNT; i < end; ++i) {
        uint at = light_slot(i);
        set_term(at, vec4(term_direction(i), 0.0));
        set_term(at + 1u, vec4(slot_diffuse(i), 0.0));
        if (directional_specular()) {
            set_term(at + 2u, vec4(slot_specular(i), 0.0));
        }
    }
    TERMS_UNROLL for (uint end = i + POINT_COUNT; i < end; ++i) {
        uint at = light_slot(i);
        vec3 a = HAS_ATTENUATION ? term_attenuation(i) : vec3(1.0, 0.0, 0.0);
        set_term(at, vec4(term_position(i), a.x));
        set_term(at + 1u, vec4(slot_diffuse(i), a.y));
        if (point_specular() || HAS_ATTENUATION) {
            set_term(at + 2u, vec4(point_specular() ? slot_specular(i) : vec3(0.0), a.z));
        }
    }
    TERMS_UNROLL for (uint end = i + SPOT_COUNT; i < end; ++i) {
        uint at = light_slot(i);
        set_term(at, vec4(term_position(i), term_cos_cutoff(i)));
        set_term(at + 1u, vec4(term_direction(i), term_spot_exponent(i)));
        set_term(at + 2u, vec4(slot_diffuse(i), 0.0));
        if (spot_specular()) {
            set_term(at + 3u, vec4(slot_specular(i), 0.0));
        }
        if (HAS_ATTENUATION) {
            set_term(at + (spot_specular() ? 4u : 3u), vec4(term_attenuation(i), 0.0));
        }
    }
}
#endif

#endif
