#version 450
// Flat shading, pass 2: positions only; the colour comes from the pre-pass.
#include "interface.glsl"

layout(location = 0) in vec3 in_position;

void main() {
    gl_Position = frame.view_proj * (objects.items[draw.object_index].model * vec4(in_position, 1.0));
}
