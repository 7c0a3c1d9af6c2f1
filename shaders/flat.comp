#version 450
// Flat shading, pass 1: one evaluation of the lighting equation per triangle, at its center
// with its face normal, into the face-colour buffer (front colour, back colour).
#include "lighting.glsl"

layout(local_size_x = 64) in;

layout(set = 0, binding = BINDING_POSITIONS, std430) readonly buffer Positions {
    float values[];
} positions;

layout(set = 0, binding = BINDING_INDICES, std430) readonly buffer Indices {
    uint values[];
} indices;

layout(set = 0, binding = BINDING_FACE_COLORS, std430) writeonly buffer FaceColors {
    vec4 values[];
} face_colors;

vec3 world_position(mat4 model, uint corner) {
    uint vertex = uint(int(indices.values[corner]) + draw.vertex_offset);
    vec3 p = vec3(positions.values[3u * vertex], positions.values[3u * vertex + 1u],
                  positions.values[3u * vertex + 2u]);
    return (model * vec4(p, 1.0)).xyz;
}

void main() {
    uint triangle = gl_GlobalInvocationID.x;
    if (triangle >= draw.triangle_count) {
        return;
    }
    mat4 model = objects.items[draw.object_index].model;
    uint corner = draw.first_index + 3u * triangle;
    vec3 p0 = world_position(model, corner);
    vec3 p1 = world_position(model, corner + 1u);
    vec3 p2 = world_position(model, corner + 2u);
    vec3 n = safe_normalize(cross(p1 - p0, p2 - p0));
    vec3 center = (p0 + p1 + p2) / 3.0;
    vec3 v = safe_normalize(frame.eye.xyz - center);
    vec3 front = shade(center, n, v, draw.object_index);
    vec3 back = TWO_SIDED ? shade(center, -n, v, draw.object_index) : front;
    uint slot = 2u * (draw.first_triangle + triangle);
    face_colors.values[slot] = vec4(front, 1.0);
    face_colors.values[slot + 1u] = vec4(back, 1.0);
}
