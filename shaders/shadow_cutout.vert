#version 450
// The shadow pass of a draw whose material has a cut-out (`map_d`): as shadow.vert, with the
// texture coordinate passed on for the fragment stage to read the cut-out at.
#include "shadows.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 4) in vec2 in_uv;

layout(location = 0) out vec2 v_uv;

void main() {
    Object o = objects.items[draw.object_index];
    gl_Position = shadow_views.items[draw.shadow_layer].view_proj * (o.model * vec4(in_position, 1.0));
    v_uv = in_uv;
}
