#version 450
#include "interface.glsl"
#include "maps.glsl"

layout(location = 0) in vec3 front_color;
layout(location = 1) in vec3 back_color;
#if SCREEN_SPACE
layout(location = 2) in float screen_w;
#endif
#if TEXTURED
layout(location = 4) in vec2 uv_in;
layout(location = 5) in vec3 front_specular;
layout(location = 6) in vec3 back_specular;
layout(location = 7) in vec3 ambient_in;
// The draw's coefficients from the vertex stage (gouraud.vert).
layout(location = 8) flat in vec4 coefficients[3];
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
    bool back = TWO_SIDED && !gl_FrontFacing;
    vec3 color = (k / GOURAUD_SCALE) * (back ? back_color : front_color);
#if TEXTURED
    // The vertex stage's sums of light, weighed here with the coefficients and their texels:
    // k_e + (k_a t_a) I_a + (k_d t_d) D + (k_s t_s) S.
    read_maps(k * uv_in);
    vec3 specular = (k / GOURAUD_SCALE) * (back ? back_specular : front_specular);
    vec3 ambient = (k / GOURAUD_SCALE) * ambient_in;
    vec3 k_e = vec3(coefficients[0].w, coefficients[1].w, coefficients[2].w);
    vec3 emission = (!SPECIALIZED || HAS_EMISSION) ? k_e : vec3(0.0);
    color = emission + (coefficients[0].xyz * map_ka) * ambient
          + (coefficients[1].xyz * map_kd) * color + (coefficients[2].xyz * map_ks) * specular;
#endif
    // Scaled back (gouraud.vert), a colour beyond the largest float is clamped to it.
    out_color = vec4(min(color, vec3(3.4028235e38)), 1.0);
}
