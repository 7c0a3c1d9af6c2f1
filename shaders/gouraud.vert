#version 450
// Gouraud shading: the equation at each vertex with its vertex normal; the colours are
// interpolated (perspective-correctly, or in screen space: see interface.glsl).
#include "lighting.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
#if VERTEX_COLORS
layout(location = 2) in vec3 in_color;
#endif

layout(location = 0) out vec3 front_color;
layout(location = 1) out vec3 back_color;
#if SCREEN_SPACE
layout(location = 2) out float screen_w;
#endif

void main() {
    Object o = objects.items[draw.object_index];
    vec3 p = (o.model * vec4(in_position, 1.0)).xyz;
    vec3 n = normalize_plain_if(mat3(o.normal_matrix) * in_normal, PLAIN_NORMALS);
    vec3 v = normalize_plain_if(term_eye() - p, PLAIN_EYE);
    gl_Position = frame.view_proj * vec4(p, 1.0);
#if SCREEN_SPACE
    float k = gl_Position.w;
    screen_w = k;
#else
    float k = 1.0;
#endif
    // The colours travel scaled by 2^-64 (exact: a power of two, for every colour above
    // 2^-62), so that the interpolation of colours up to the largest float cannot overflow
    // and make an infinity or a NaN; the fragment stage scales them back and clamps.
#if VERTEX_COLORS
    vertex_tint = in_color;
#endif
    vec3 front = shade(p, n, v);
    front_color = (k * GOURAUD_SCALE) * front;
    back_color = (k * GOURAUD_SCALE) * (TWO_SIDED ? shade(p, -n, v) : front);
}
