// Shadow maps: set 1 exists only in the SHADOWS permutation (src/vulkan/shadow_maps.rs, src/gpu/shadow_views.rs).
#ifndef VKSHADE_SHADOWS_GLSL
#define VKSHADE_SHADOWS_GLSL

#include "interface.glsl"

#define SET_SHADOWS 1
#define BINDING_SHADOW_MAPS 0
#define BINDING_SHADOW_VIEWS 1

struct ShadowView {
    mat4 view_proj;     // world to the light's clip space, depth 0 (near) to 1 (far)
    vec4 params;        // x: 1 perspective, y: world texel (per unit distance along the axis
                        // if perspective), z: one texel in texture coordinates
    vec4 axis;          // xyz: the view's direction
};

layout(set = SET_SHADOWS, binding = BINDING_SHADOW_VIEWS, std430) readonly buffer ShadowViews {
    ShadowView items[];
} shadow_views;

#endif
