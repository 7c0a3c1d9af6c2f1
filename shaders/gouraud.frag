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
    vec3 color = (k / GOURAUD_SCALE) * (TWO_SIDED && !gl_FrontFacing ? back_color : front_color);
    // Scaled back (gouraud.vert), a colour beyond the largest float is clamped to it.
    out_color = vec4(min(color, vec3(3.4028235e38)), 1.0);
}
