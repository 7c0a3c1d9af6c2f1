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
#if TEXTURED
layout(location = 5) flat in vec3 front_specular;
layout(location = 6) flat in vec3 back_specular;
layout(location = 7) flat in vec3 ambient_in;
// The draw's coefficients from the vertex stage (flat.vert).
layout(location = 8) flat in vec4 coefficients[3];
#endif
#endif
#if TEXTURED
layout(location = 4) in vec2 uv_in;
#endif

layout(location = 0) out vec4 out_color;

void main() {
#if FLAT_PER_FRAGMENT
    vec3 v = normalize_plain_if(term_eye() - triangle_centroid, PLAIN_EYE);
    vec3 n = (TWO_SIDED && !gl_FrontFacing) ? -normal : normal;
#if VERTEX_COLORS
    vertex_tint = tint_in;
#endif
#if TEXTURED
    read_maps(uv_in);
#endif
    out_color = vec4(shade(triangle_centroid, n, v), 1.0);
#elif TEXTURED
    // The triangle's sums of light, weighed here with the coefficients and their texels.
    bool back = TWO_SIDED && !gl_FrontFacing;
    read_maps(uv_in);
    vec3 k_e = vec3(coefficients[0].w, coefficients[1].w, coefficients[2].w);
    vec3 emission = (!SPECIALIZED || HAS_EMISSION) ? k_e : vec3(0.0);
    vec3 color = emission + (coefficients[0].xyz * map_ka) * ambient_in
               + (coefficients[1].xyz * map_kd) * (back ? back_color : front_color)
               + (coefficients[2].xyz * map_ks) * (back ? back_specular : front_specular);
    out_color = vec4(min(color, vec3(FLOAT_MAX)), 1.0);
#else
    // One-sided, both colours are the same: the back colour is read only where it differs.
    out_color = vec4(TWO_SIDED && !gl_FrontFacing ? back_color : front_color, 1.0);
#endif
}
