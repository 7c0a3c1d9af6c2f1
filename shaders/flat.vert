#version 450
// Flat shading: one colour per triangle, the equation evaluated once at its centroid with its
// face normal. Each triangle starts with a vertex no other triangle starts with (its
// provoking vertex, src/gpu/provoking.rs), which carries the triangle's other two corners;
// `flat` outputs take that vertex's values across the whole triangle, and other vertices'
// values are never used.
//
// FLAT_PER_FRAGMENT 0: this invocation evaluates the triangle's colour. 1 (for meshes much
// denser than the pixels, on devices whose vertex stage evaluates the equation more slowly
// than their fragment stage): it passes the centroid and face normal, and the fragment shader
// evaluates the same equation with them.
#ifndef FLAT_PER_FRAGMENT
#define FLAT_PER_FRAGMENT 0
#endif
#if TEXTURED && !FLAT_PER_FRAGMENT
#define SPLIT_TERMS 1
#endif
#include "lighting.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_second;
layout(location = 2) in vec3 in_third;
#if VERTEX_COLORS
// The mean of the triangle's three vertex colours (its colour at the centroid).
layout(location = 3) in vec3 in_tint;
#endif
#if TEXTURED
// Interpolated across the triangle, as every variant's texture coordinates are.
layout(location = 4) in vec2 in_uv;
layout(location = 4) out vec2 uv_out;
#endif

#if FLAT_PER_FRAGMENT
layout(location = 0) flat out vec3 triangle_centroid;
layout(location = 1) flat out vec3 normal_out;
#if VERTEX_COLORS
layout(location = 2) flat out vec3 tint_out;
#endif
#else
layout(location = 0) flat out vec3 front_color;
layout(location = 1) flat out vec3 back_color;
#if TEXTURED
// With texture maps: the colours above are the diffuse light, these the specular light and
// the ambient light, each without its coefficient (flat.frag weighs them).
layout(location = 5) flat out vec3 front_specular;
layout(location = 6) flat out vec3 back_specular;
layout(location = 7) flat out vec3 ambient_out;
// The draw's coefficients, as gouraud.vert passes them (the push constants are a gather a
// component in llvmpipe's fragment shaders).
layout(location = 8) flat out vec4 coefficients_out[3];
#endif
#endif

void main() {
    Object o = objects.items[draw.object_index];
    vec3 p0 = (o.model * vec4(in_position, 1.0)).xyz;
    vec3 p1 = (o.model * vec4(in_second, 1.0)).xyz;
    vec3 p2 = (o.model * vec4(in_third, 1.0)).xyz;
    gl_Position = frame.view_proj * vec4(p0, 1.0);
    vec3 n = safe_normalize(cross(p1 - p0, p2 - p0));
    vec3 center = (p0 + p1 + p2) / 3.0;
#if TEXTURED
    uv_out = in_uv;
#endif
#if FLAT_PER_FRAGMENT
    triangle_centroid = center;
    normal_out = n;
#if VERTEX_COLORS
    tint_out = in_tint;
#endif
#else
#if VERTEX_COLORS
    vertex_tint = in_tint;
#endif
    vec3 v = normalize_plain_if(term_eye() - center, PLAIN_EYE);
#if TEXTURED
    // The triangle's alpha from its provoking vertex's texture coordinate.
    read_shininess_at(in_uv);
    coefficients_out[0] = vec4(draw.ambient.rgb, draw.emission.r);
    coefficients_out[1] = vec4(draw.diffuse.rgb, draw.emission.g);
    coefficients_out[2] = vec4(draw.specular.rgb, draw.emission.b);
    ambient_out = split_ambient();
    split_specular = vec3(0.0);
    front_color = shade(center, n, v);
    front_specular = min(split_specular, vec3(FLOAT_MAX));
    split_specular = vec3(0.0);
    back_color = TWO_SIDED ? shade(center, -n, v) : front_color;
    back_specular = TWO_SIDED ? min(split_specular, vec3(FLOAT_MAX)) : front_specular;
#else
    front_color = shade(center, n, v);
    back_color = TWO_SIDED ? shade(center, -n, v) : front_color;
#endif
#endif
}
