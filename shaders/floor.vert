#version 450
// The physical floor of a frame: two triangles covering the target, no inputs.
const vec2 CORNERS[6] = vec2[](vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(1.0, 1.0),
                               vec2(-1.0, -1.0), vec2(1.0, 1.0), vec2(-1.0, 1.0));

void main() {
    gl_Position = vec4(CORNERS[gl_VertexIndex], 0.5, 1.0);
}
