#version 450
#include "interface.glsl"

layout(location = 0) flat in vec3 front_color;
layout(location = 1) flat in vec3 back_color;

layout(location = 0) out vec4 out_color;

void main() {
    out_color = vec4(gl_FrontFacing ? front_color : back_color, 1.0);
}
