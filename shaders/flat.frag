#version 450
// Flat shading's fragments: the triangle's colour from its provoking vertex, or (with
// FLAT_PER_FRAGMENT) the equation evaluated here at the triangle's centroid with its face
// normal, the same value for every fragment of the triangle. See flat.vert.
#include "lighting.glsl"

#ifndef FLAT_PER_FRAGMENT
#define FLAT_PER_FRAGMENT 0
#endif

#if FLAT_PER_FRAGMENT
layout(location = 0) flat in vec3 triangle_centroid;
layout(location = 1) flat in vec3 normal;
#if VERTEX_COLORS
layout(location = 2) flat in vec3 tint_in;
#endif
#else
layout(location = 0) flat in vec3 front_color;
layout(location = 1) flat in vec3 back_color;
#endif

layout(location = 0) out vec4 out_color;

void main() {
#if FLAT_PER_FRAGMENT
    vec3 v = normalize_plain_if(term_eye() - triangle_centroid, PLAIN_EYE);
    vec3 n = (TWO_SIDED && !gl_FrontFacing) ? -normal : normal;
#if VERTEX_COLORS
    vertex_tint = tint_in;
#endif
    out_color = vec4(shade(triangle_centroid, n, v), 1.0);
#else
    // One-sided, both colours are the same: the back colour is read only where it differs.
    out_color = vec4(TWO_SIDED && !gl_FrontFacing ? back_color : front_color, 1.0);
#endif
}
