#version 450
// Flat shading: one colour per triangle, the equation evaluated once at its centroid with its
// face normal. Each triangle starts with a vertex no other triangle starts with (its
// provoking vertex, src/mesh/provoking.rs), which carries the triangle's other two corners;
// that vertex's invocation lights the triangle, and the `flat` outputs take its colour across
// the whole triangle. Other invocations' colours are never used.
#include "lighting.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_second;
layout(location = 2) in vec3 in_third;

layout(location = 0) flat out vec3 front_color;
layout(location = 1) flat out vec3 back_color;

void main() {
    Object o = objects.items[draw.object_index];
    vec3 p0 = (o.model * vec4(in_position, 1.0)).xyz;
    vec3 p1 = (o.model * vec4(in_second, 1.0)).xyz;
    vec3 p2 = (o.model * vec4(in_third, 1.0)).xyz;
    gl_Position = frame.view_proj * vec4(p0, 1.0);
    vec3 n = safe_normalize(cross(p1 - p0, p2 - p0));
    vec3 center = (p0 + p1 + p2) / 3.0;
    vec3 v = safe_normalize(frame.eye.xyz - center);
    front_color = shade(center, n, v);
    back_color = TWO_SIDED ? shade(center, -n, v) : front_color;
}
