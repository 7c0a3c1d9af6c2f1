#version 450
#include "interface.glsl"

layout(location = 0) in vec3 front_color;
layout(location = 1) in vec3 back_color;
#if SCREEN_SPACE
layout(location = 2) in float screen_w;
#endif

layout(location = 0) out vec4 out_color;

void main() {
#if SCREEN_SPACE
    float k = 1.0 / screen_w;
#else
    float k = 1.0;
#endif
    // One-sided, both colours are the same: the back colour is read only where it differs, so
    // that a one-sided pipeline interpolates one colour, not two.
    out_color = vec4(k * (TWO_SIDED && !gl_FrontFacing ? back_color : front_color), 1.0);
}
