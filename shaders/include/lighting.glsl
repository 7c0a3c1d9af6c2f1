// The contract's lighting equation (docs/scene-format.md), the only copy on the GPU.
// Its CPU twin is src/cpu/lighting.rs; both make the same choices where the equation is undefined
// (docs/numerics.md):
//   - a zero-length vector normalises to zero (a zero normal gets ambient and emission only);
//   - x^0 = 1 for every x, including 0^0; the base is clamped to [0, 1] first, so an ulp over 1
//     at the mirror direction cannot overshoot with a large exponent;
//   - the attenuation denominator is clamped below by ATTENUATION_DENOM_MIN;
//   - a point within CONE_EPSILON (in cosine) of a spot's cone is inside it;
//   - the sum is clamped to the largest finite float.
#ifndef VKSHADE_LIGHTING_GLSL
#define VKSHADE_LIGHTING_GLSL

#include "interface.glsl"
#include "terms.glsl"

const float ATTENUATION_DENOM_MIN = 1e-30;
// A point within this of the spot cone's surface (in cosine) is inside it, so that a point
// exactly on the cone is lit, as the contract says, however the cosine rounds.
const float CONE_EPSILON = 1e-6;
const float FLOAT_MAX = 3.4028235e38;

// Where the squared length is safely inside f32's range, the plain formula; otherwise
// scaled by the largest component first, so that huge vectors do not overflow the dot
// product and tiny ones do not underflow it (NaN and infinite vectors give zero).
vec3 safe_normalize(vec3 v) {
    // The common case first: a squared length far from underflow and overflow.
    float d = dot(v, v);
    if (d > 1e-30 && d < 1e30) {
        return v * inversesqrt(d);
    }
    float m = max(max(abs(v.x), abs(v.y)), abs(v.z));
    if (!(m > 0.0) || isinf(m)) {
        return vec3(0.0);
    }
    vec3 s = v / m;
    return s * inversesqrt(dot(s, s));
}

// safe_normalize of a vector known to be inside its plain case (`plain`, a constant): the
// same bits, without the guarded path's code, which llvmpipe runs masked for every fragment
// whether or not a lane takes it.
vec3 normalize_plain_if(vec3 v, bool plain) {
    if (plain) {
        return v * inversesqrt(dot(v, v));
    }
    return safe_normalize(v);
}

float safe_pow(float x, float e) {
    if (e == 0.0) {
        return 1.0;
    }
    x = clamp(x, 0.0, 1.0);
    return x == 0.0 ? 0.0 : pow(x, e);
}

#if SHADOWS
#include "shadows.glsl"

layout(set = SET_SHADOWS, binding = BINDING_SHADOW_MAPS) uniform sampler2DArrayShadow shadow_maps;

// How far (in texels) the looked-up point is moved along the normal: enough that a surface
// never shadows itself through the map's texel steps and the 3 x 3 filter's footprint.
const float SHADOW_NORMAL_OFFSET = 1.5;

// The fraction of light i that reaches p (normal n, unit l towards the light): 1 without a
// shadow map, else a 3 x 3 percentage-closer filter of the map (each tap bilinear where the
// device filters depth). Outside the map, and behind a spot, the point is lit. A point light
// (`cube`) has six layers from its first, +x, -x, +y, -y, +z, -z: the one facing p is read.
float visibility(uint i, vec3 p, vec3 n, vec3 l, bool cube) {
    int layer = LIGHT(i, shadow_layer);
    float n_dot_l = dot(n, l);
    if (layer < 0 || !(n_dot_l > 0.0)) {
        return 1.0;
    }
    if (cube) {
        vec3 d = p - LIGHT(i, position);
        vec3 a = abs(d);
        if (a.x >= a.y && a.x >= a.z) {
            layer += d.x >= 0.0 ? 0 : 1;
        } else if (a.y >= a.z) {
            layer += d.y >= 0.0 ? 2 : 3;
        } else {
            layer += d.z >= 0.0 ? 4 : 5;
        }
    }
    ShadowView view = shadow_views.items[layer];
    float texel = view.params.y;
    if (view.params.x > 0.5) {
        texel *= max(dot(p - LIGHT(i, position), view.axis.xyz), 0.0);
    }
    // Grows to 1 + 1 texels as the light grazes the surface.
    float slope = sqrt(max(1.0 - n_dot_l * n_dot_l, 0.0));
    vec3 q = p + n * (texel * SHADOW_NORMAL_OFFSET * (1.0 + slope));
    vec4 c = view.view_proj * vec4(q, 1.0);
    if (!(c.w > 0.0)) {
        return 1.0;
    }
    vec3 s = c.xyz / c.w;
    vec2 uv = s.xy * 0.5 + 0.5;
    float depth = min(s.z, 1.0);
    float sum = 0.0;
    for (int y = -1; y <= 1; ++y) {
        for (int x = -1; x <= 1; ++x) {
            vec4 at = vec4(uv + vec2(x, y) * view.params.z, float(layer), depth);
            // Explicit zero gradients: the same lookup in the vertex and the fragment stage.
            sum += textureGrad(shadow_maps, at, vec2(0.0), vec2(0.0));
        }
    }
    return sum / 9.0;
}
#else
float visibility(uint i, vec3 p, vec3 n, vec3 l, bool cube) {
    return 1.0;
}
#endif

#if SPLIT_TERMS
// The specular sum, apart from the diffuse one shade() returns (terms.glsl); cleared before
// each shade().
vec3 split_specular = vec3(0.0);
#endif

// One light's direct contribution, given l (unit or zero) and the attenuation and cone
// factor; `diffuse` is k_d I_d and `specular_term` k_s I_s (terms.glsl), `exponent` the
// material's alpha (Phong) or beta (Blinn). S = 0 and no diffuse where n.l <= 0 (or NaN).
// `specular` false (a constant per kind of light): k_s I_s S is exactly 0 for every light of
// this kind, so it is not computed.
vec3 direct(vec3 n, vec3 v, vec3 l, float factor, vec3 diffuse, vec3 specular_term,
            float exponent, bool specular) {
    float n_dot_l = dot(n, l);
    if (!(n_dot_l > 0.0)) {
        return vec3(0.0);
    }
    if (!specular) {
        return factor * (diffuse * n_dot_l);
    }
    float s;
    if (SPECULAR_MODEL == 0u) {
        vec3 r = 2.0 * n_dot_l * n - l;
        s = safe_pow(dot(v, r), exponent);
    } else {
        vec3 h = safe_normalize(l + v);
        s = safe_pow(dot(n, h), exponent);
    }
#if SPLIT_TERMS
    split_specular += factor * (specular_term * s);
    return factor * (diffuse * n_dot_l);
#else
    return factor * (diffuse * n_dot_l + specular_term * s);
#endif
}

// 1 / (a + b d + c d^2) for light i at distance d, the denominator clamped; exactly 1 for
// every light of a scene without attenuation, so specialized it is not computed.
float attenuation(uint i, float d) {
    if (SPECIALIZED && !HAS_ATTENUATION) {
        return 1.0;
    }
    vec3 a = term_attenuation(i);
    return 1.0 / max(a.x + a.y * d + a.z * d * d, ATTENUATION_DENOM_MIN);
}

// p: world position, n: unit normal (or zero), v: unit vector to the eye; the material is
// the draw's.
//
// One loop per kind of light over the kind-sorted list: the GPU, and llvmpipe above all,
// cannot know that a light's kind is the same in every lane, so a single loop that branches
// on the kind runs every kind's code, spot cone and all, for every light.
vec3 shade(vec3 p, vec3 n, vec3 v) {
    vec3 color = term_ambient();
    uint directional_count = SPECIALIZED ? DIRECTIONAL_COUNT : frame.directional_count;
    uint point_count = SPECIALIZED ? POINT_COUNT : frame.point_count;
    uint spot_count = SPECIALIZED ? SPOT_COUNT : frame.spot_count;
    float alpha = term_alpha();
    float beta = term_beta();
    float exponent = SPECULAR_MODEL == 0u ? alpha : beta;
    uint i = 0u;
    TERMS_UNROLL for (uint end = directional_count; i < end; ++i) {
        vec3 l = -term_direction(i);
        color += direct(n, v, l, visibility(i, p, n, l, false), term_diffuse(i),
                        term_specular(i), exponent, directional_specular());
    }
    TERMS_UNROLL for (uint end = i + point_count; i < end; ++i) {
        vec3 to_light = term_position(i) - p;
        vec3 l = normalize_plain_if(to_light, PLAIN_LIGHTS);
        float factor = attenuation(i, length(to_light)) * visibility(i, p, n, l, true);
        color += direct(n, v, l, factor, term_diffuse(i), term_specular(i), exponent,
                        point_specular());
    }
    TERMS_UNROLL for (uint end = i + spot_count; i < end; ++i) {
        vec3 to_light = term_position(i) - p;
        vec3 l = normalize_plain_if(to_light, PLAIN_LIGHTS);
        float c = -dot(l, term_direction(i));
        float cone = c >= term_cos_cutoff(i) - CONE_EPSILON ? safe_pow(c, term_spot_exponent(i)) : 0.0;
        float factor = attenuation(i, length(to_light)) * cone;
        if (factor > 0.0) {
            factor *= visibility(i, p, n, l, false);
        }
        color += direct(n, v, l, factor, term_diffuse(i), term_specular(i), exponent,
                        spot_specular());
    }
    return min(color, vec3(FLOAT_MAX));
}

#endif
