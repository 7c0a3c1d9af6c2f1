// Texture maps (the TEXTURED permutation, set by build.rs): k_a, k_d and k_s multiplied by
// their maps' texels (docs/scene-format.md). TEXTURE_MAPS (a specialization constant) says
// which maps some material has: a map no material has is not sampled (a material without one
// of the others reads a white texel). Only the fragment stage samples (TEXTURE_SET is given
// to it alone), with the implicit level of detail of its derivatives.
#ifndef VKSHADE_MAPS_GLSL
#define VKSHADE_MAPS_GLSL
#include "interface.glsl"

#if TEXTURED
// Bit 0: k_a's map, 1: k_d's, 2: k_s's.
layout(constant_id = 14) const uint TEXTURE_MAPS = 7u;

// The factors the lighting stage multiplies k_a, k_d and k_s by (terms.glsl): white unless
// the fragment stage read the maps (`read_maps`).
vec3 map_ka = vec3(1.0);
vec3 map_kd = vec3(1.0);
vec3 map_ks = vec3(1.0);

#ifdef TEXTURE_SET
layout(set = TEXTURE_SET, binding = 0) uniform sampler2D map_ambient;
layout(set = TEXTURE_SET, binding = 1) uniform sampler2D map_diffuse;
layout(set = TEXTURE_SET, binding = 2) uniform sampler2D map_specular;

// OBJ's v is 0 at the bottom of the image; an image's row 0 is its top.
vec3 map_texel(sampler2D map, uint bit, vec2 uv) {
    if ((TEXTURE_MAPS & bit) == 0u) {
        return vec3(1.0);
    }
    return texture(map, vec2(uv.x, 1.0 - uv.y)).rgb;
}

// The maps at `uv`, into map_ka, map_kd, map_ks.
void read_maps(vec2 uv) {
    map_ka = map_texel(map_ambient, 1u, uv);
    map_kd = map_texel(map_diffuse, 2u, uv);
    map_ks = map_texel(map_specular, 4u, uv);
}
#endif
#endif

#endif
