#version 450
// Gouraud shading: the equation at each vertex with its vertex normal. INTERP is `smooth`
// (perspective-correct) or `noperspective` (screen space), set by build.rs.
#include "lighting.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

layout(location = 0) INTERP out vec3 front_color;
layout(location = 1) INTERP out vec3 back_color;

void main() {
    Object o = objects.items[draw.object_index];
    vec3 p = (o.model * vec4(in_position, 1.0)).xyz;
    vec3 n = safe_normalize(mat3(o.normal_matrix) * in_normal);
    vec3 v = safe_normalize(frame.eye.xyz - p);
    front_color = shade(p, n, v, draw.object_index);
    back_color = TWO_SIDED ? shade(p, -n, v, draw.object_index) : front_color;
    gl_Position = frame.view_proj * vec4(p, 1.0);
}
