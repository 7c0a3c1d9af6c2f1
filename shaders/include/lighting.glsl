// The contract's lighting equation (docs/scene-format.md), the only copy on the GPU.
// Its CPU twin is src/lighting.rs; both make the same choices where the equation is undefined
// (docs/numerics.md):
//   - a zero-length vector normalises to zero (a zero normal gets ambient and emission only);
//   - x^0 = 1 for every x, including 0^0; the base is clamped to [0, 1] first, so an ulp over 1
//     at the mirror direction cannot overshoot with a large exponent;
//   - the attenuation denominator is clamped below by ATTENUATION_DENOM_MIN;
//   - the sum is clamped to the largest finite float.
#ifndef VKSHADE_LIGHTING_GLSL
#define VKSHADE_LIGHTING_GLSL

#include "interface.glsl"

const float ATTENUATION_DENOM_MIN = 1e-30;
const float FLOAT_MAX = 3.4028235e38;

// Scaled first so that huge vectors do not overflow the dot product and tiny ones do not
// underflow it.
vec3 safe_normalize(vec3 v) {
    float m = max(max(abs(v.x), abs(v.y)), abs(v.z));
    if (!(m > 0.0) || isinf(m)) {
        return vec3(0.0);
    }
    vec3 s = v / m;
    return s * inversesqrt(dot(s, s));
}

float safe_pow(float x, float e) {
    if (e == 0.0) {
        return 1.0;
    }
    x = clamp(x, 0.0, 1.0);
    return x == 0.0 ? 0.0 : pow(x, e);
}

// p: world position, n: unit normal (or zero), v: unit vector to the eye.
vec3 shade(vec3 p, vec3 n, vec3 v, uint object_index) {
    Object o = objects.items[object_index];
    vec3 color = o.emission.rgb + o.ambient.rgb * frame.ambient.rgb;
    for (uint i = 0u; i < frame.light_count; ++i) {
        Light light = lights.items[i];
        vec3 l;
        float factor = 1.0;
        if (light.kind == LIGHT_DIRECTIONAL) {
            l = -light.direction;
        } else {
            vec3 to_light = light.position - p;
            float d = length(to_light);
            l = safe_normalize(to_light);
            float denom = light.attenuation.x + light.attenuation.y * d + light.attenuation.z * d * d;
            factor = 1.0 / max(denom, ATTENUATION_DENOM_MIN);
            if (light.kind == LIGHT_SPOT) {
                float c = -dot(l, light.direction);
                factor *= c >= light.cos_cutoff ? safe_pow(c, light.exponent) : 0.0;
            }
        }
        float n_dot_l = dot(n, l);
        if (!(n_dot_l > 0.0)) {
            continue;
        }
        float s;
        if (SPECULAR_MODEL == 0u) {
            vec3 r = 2.0 * n_dot_l * n - l;
            s = safe_pow(dot(v, r), o.specular.w);
        } else {
            vec3 h = safe_normalize(l + v);
            s = safe_pow(dot(n, h), o.emission.w);
        }
        color += factor * (o.diffuse.rgb * light.diffuse * n_dot_l + o.specular.rgb * light.specular * s);
    }
    return min(color, vec3(FLOAT_MAX));
}

#endif
