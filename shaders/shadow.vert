#version 450
// The shadow pass: depth only, one layer (light) per pass, no fragment shader.
#include "shadows.glsl"

layout(location = 0) in vec3 in_position;

void main() {
    Object o = objects.items[draw.object_index];
    gl_Position = shadow_views.items[draw.shadow_layer].view_proj * (o.model * vec4(in_position, 1.0));
}
