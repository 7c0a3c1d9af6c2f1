// Texture maps (the TEXTURED permutation, set by build.rs): k_a, k_d, k_s and alpha multiplied
// by their maps' texels, and the cut-out (docs/scene-format.md). TEXTURE_MAPS (a
// specialization constant) says which maps some material has: a map no material has is not
// sampled (a material without one of the others reads a white texel). The fragment stage
// samples with the implicit level of detail of its derivatives; the vertex stage of Gouraud
// and flat reads alpha's map at its vertex, level 0 (`read_shininess_at`). Phong's fragment
// stage reads the normal map in the interpolated tangent frame (`mapped_normal`).
#ifndef VKSHADE_MAPS_GLSL
#define VKSHADE_MAPS_GLSL
#include "interface.glsl"

#if TEXTURED
// Bit 0: k_a's map, 1: k_d's, 2: k_s's, 3: alpha's, 4: the cut-out's, 5: the normal map.
layout(constant_id = 14) const uint TEXTURE_MAPS = 63u;

// The factors the lighting stage multiplies k_a, k_d and k_s by (terms.glsl): white unless
// the fragment stage read the maps (`read_maps`).
vec3 map_ka = vec3(1.0);
vec3 map_kd = vec3(1.0);
vec3 map_ks = vec3(1.0);
float map_ns = 1.0;

#ifdef TEXTURE_SET
layout(set = TEXTURE_SET, binding = 0) uniform sampler2D map_ambient;
layout(set = TEXTURE_SET, binding = 1) uniform sampler2D map_diffuse;
layout(set = TEXTURE_SET, binding = 2) uniform sampler2D map_specular;
layout(set = TEXTURE_SET, binding = 3) uniform sampler2D map_shininess;
layout(set = TEXTURE_SET, binding = 4) uniform sampler2D map_dissolve;
layout(set = TEXTURE_SET, binding = 5) uniform sampler2D map_normal;

// OBJ's v is 0 at the bottom of the image; an image's row 0 is its top.
vec2 map_st(vec2 uv) {
    return vec2(uv.x, 1.0 - uv.y);
}

#if defined(GL_FRAGMENT_SHADER)
vec3 map_texel(sampler2D map, uint bit, vec2 uv) {
    if ((TEXTURE_MAPS & bit) == 0u) {
        return vec3(1.0);
    }
    return texture(map, map_st(uv)).rgb;
}

// The maps at `uv`, into map_ka, map_kd, map_ks, map_ns; a fragment the cut-out removes is
// discarded.
void read_maps(vec2 uv) {
    if ((TEXTURE_MAPS & 16u) != 0u && texture(map_dissolve, map_st(uv)).r < 0.5) {
        discard;
    }
    map_ka = map_texel(map_ambient, 1u, uv);
    map_kd = map_texel(map_diffuse, 2u, uv);
    map_ks = map_texel(map_specular, 4u, uv);
    map_ns = map_texel(map_shininess, 8u, uv).r;
}

// The shading normal the normal map gives at `uv` in the frame of the unit normal `n` and the
// interpolated tangent `t` (xyz; w: the bitangent's handedness, b = w n x t): the texel's
// 2 x value - 1, x and y scaled by the draw's factor, on t, b and n, normalized
// (MaterialMaps::shading_normal is the same in f64). `n` itself for a draw without a normal
// map (a factor of 0), or where the sum has no direction.
vec3 mapped_normal(vec3 n, vec4 t, vec2 uv) {
    float s = draw.normal_scale;
    if ((TEXTURE_MAPS & 32u) == 0u || s == 0.0) {
        return n;
    }
    vec3 m = texture(map_normal, map_st(uv)).rgb * 2.0 - 1.0;
    vec3 b = (t.w < 0.0 ? -1.0 : 1.0) * cross(n, t.xyz);
    vec3 sum = t.xyz * (s * m.x) + b * (s * m.y) + n * m.z;
    float length2 = dot(sum, sum);
    return length2 > 1e-20 ? sum * inversesqrt(length2) : n;
}
#else
// Alpha's map at `uv`, level 0, into map_ns (the vertex stage that lights).
void read_shininess_at(vec2 uv) {
    if ((TEXTURE_MAPS & 8u) != 0u) {
        map_ns = textureLod(map_shininess, map_st(uv), 0.0).r;
    }
}
#endif
#endif
#endif

#endif
