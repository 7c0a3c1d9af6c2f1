#version 450
#extension GL_EXT_control_flow_attributes : enable
// Phong shading: world positions and unit vertex normals go to the rasteriser; the
// equation runs per fragment. Screen-space interpolation: see interface.glsl.
// In the TERMS_BY_VERTEX permutation it also passes the equation's terms (terms.glsl).
#define TERMS_OUT
#include "lighting.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
#if VERTEX_COLORS
layout(location = 2) in vec3 in_color;
#endif
#if TEXTURED
layout(location = 4) in vec2 in_uv;
layout(location = 5) in vec4 in_tangent;
#endif

layout(location = 0) out vec3 world_position;
layout(location = 1) out vec3 world_normal;
#if SCREEN_SPACE
layout(location = 2) out float screen_w;
#endif
#if VERTEX_COLORS
// Interpolated as the position is (perspective-correctly, or in screen space).
layout(location = 3) out vec3 color_out;
#endif
#if TEXTURED
layout(location = 4) out vec2 uv_out;
// World space: the model matrix carries a tangent (it lies along the surface); w the
// handedness, turned by a mirroring transform (normal_matrix[3][3], GpuObject::new).
layout(location = 5) out vec4 tangent_out;
#endif

void main() {
    Object o = objects.items[draw.object_index];
    vec3 p = (o.model * vec4(in_position, 1.0)).xyz;
    gl_Position = frame.view_proj * vec4(p, 1.0);
#if SCREEN_SPACE
    float k = gl_Position.w;
    screen_w = k;
#else
    float k = 1.0;
#endif
    world_position = k * p;
    world_normal = k * normalize_plain_if(mat3(o.normal_matrix) * in_normal, PLAIN_NORMALS);
#if VERTEX_COLORS
    color_out = k * in_color;
#endif
#if TEXTURED
    uv_out = k * in_uv;
    tangent_out = k * vec4(mat3(o.model) * in_tangent.xyz, in_tangent.w * o.normal_matrix[3][3]);
#endif
#if TERMS_BY_VERTEX
    write_terms();
#endif
}
