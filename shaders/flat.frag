#version 450
#include "interface.glsl"

layout(set = 0, binding = BINDING_FACE_COLORS, std430) readonly buffer FaceColors {
    vec4 values[];
} face_colors;

layout(location = 0) out vec4 out_color;

void main() {
    uint slot = 2u * (draw.first_triangle + uint(gl_PrimitiveID)) + (gl_FrontFacing ? 0u : 1u);
    out_color = vec4(face_colors.values[slot].rgb, 1.0);
}
