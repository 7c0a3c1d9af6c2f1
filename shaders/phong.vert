#version 450
// Phong shading: world positions and unit vertex normals go to the rasteriser; the
// equation runs per fragment. INTERP as in gouraud.vert.
#include "lighting.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

layout(location = 0) INTERP out vec3 world_position;
layout(location = 1) INTERP out vec3 world_normal;

void main() {
    Object o = objects.items[draw.object_index];
    vec3 p = (o.model * vec4(in_position, 1.0)).xyz;
    world_position = p;
    world_normal = safe_normalize(mat3(o.normal_matrix) * in_normal);
    gl_Position = frame.view_proj * vec4(p, 1.0);
}
