#version 450
// Gouraud shading: the equation at each vertex with its vertex normal; the colours are
// interpolated (perspective-correctly, or in screen space: see interface.glsl).
#if TEXTURED
#define SPLIT_TERMS 1
#endif
#include "lighting.glsl"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
#if VERTEX_COLORS
layout(location = 2) in vec3 in_color;
#endif
#if TEXTURED
layout(location = 4) in vec2 in_uv;
#endif

layout(location = 0) out vec3 front_color;
layout(location = 1) out vec3 back_color;
#if SCREEN_SPACE
layout(location = 2) out float screen_w;
#endif
#if TEXTURED
// With texture maps: the colours above are the diffuse light's sums, and these the specular
// light's and the ambient light, each without its coefficient (gouraud.frag weighs them).
layout(location = 4) out vec2 uv_out;
layout(location = 5) out vec3 front_specular;
layout(location = 6) out vec3 back_specular;
layout(location = 7) out vec3 ambient_out;
// The draw's coefficients, (k_a, k_e.r), (k_d, k_e.g), (k_s, k_e.b): the same floats the
// fragment stage would read from the push constants, which llvmpipe's fragment shaders load as
// a gather of eight lanes a component, where a flat input is one load a block.
layout(location = 8) flat out vec4 coefficients_out[3];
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
#if TEXTURED
    read_shininess_at(in_uv);
    coefficients_out[0] = vec4(draw.ambient.rgb, draw.emission.r);
    coefficients_out[1] = vec4(draw.diffuse.rgb, draw.emission.g);
    coefficients_out[2] = vec4(draw.specular.rgb, draw.emission.b);
    uv_out = k * in_uv;
    ambient_out = (k * GOURAUD_SCALE) * split_ambient();
    split_specular = vec3(0.0);
#endif
    vec3 front = shade(p, n, v);
    front_color = (k * GOURAUD_SCALE) * front;
#if TEXTURED
    vec3 specular_sum = min(split_specular, vec3(FLOAT_MAX));
    front_specular = (k * GOURAUD_SCALE) * specular_sum;
    split_specular = vec3(0.0);
    vec3 back = TWO_SIDED ? shade(p, -n, v) : front;
    back_color = (k * GOURAUD_SCALE) * back;
    back_specular = (k * GOURAUD_SCALE) * (TWO_SIDED ? min(split_specular, vec3(FLOAT_MAX)) : specular_sum);
#else
    back_color = (k * GOURAUD_SCALE) * (TWO_SIDED ? shade(p, -n, v) : front);
#endif
}
