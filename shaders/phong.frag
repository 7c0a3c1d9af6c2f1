#version 450
#include "lighting.glsl"

layout(location = 0) INTERP in vec3 world_position;
layout(location = 1) INTERP in vec3 world_normal;

layout(location = 0) out vec4 out_color;

void main() {
    vec3 n = safe_normalize(world_normal);
    if (TWO_SIDED && !gl_FrontFacing) {
        n = -n;
    }
    vec3 v = safe_normalize(frame.eye.xyz - world_position);
    out_color = vec4(shade(world_position, n, v, draw.object_index), 1.0);
}
