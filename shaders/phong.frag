#version 450
#extension GL_EXT_control_flow_attributes : enable
// The terms of the equation from the vertex stage in the TERMS_BY_VERTEX permutation (terms.glsl).
#define TERMS_IN
#include "lighting.glsl"

layout(location = 0) in vec3 world_position;
layout(location = 1) in vec3 world_normal;
#if SCREEN_SPACE
layout(location = 2) in float screen_w;
#endif
#if VERTEX_COLORS
layout(location = 3) in vec3 color_in;
#endif
#if TEXTURED
layout(location = 4) in vec2 uv_in;
layout(location = 5) in vec4 tangent_in;
#endif

layout(location = 0) out vec4 out_color;

void main() {
#if SCREEN_SPACE
    float k = 1.0 / screen_w;
#else
    float k = 1.0;
#endif
    vec3 p = k * world_position;
    vec3 n = normalize_plain_if(world_normal, PLAIN_NORMALS);
#if TEXTURED
    read_maps(k * uv_in);
    n = mapped_normal(n, k * tangent_in, k * uv_in);
#endif
    if (TWO_SIDED && !gl_FrontFacing) {
        n = -n;
    }
    vec3 v = normalize_plain_if(term_eye() - p, PLAIN_EYE);
#if VERTEX_COLORS
    vertex_tint = k * color_in;
#endif
    out_color = vec4(shade(p, n, v), 1.0);
}
