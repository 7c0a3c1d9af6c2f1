#version 450
// A constant colour: the cheapest fragment there is.
layout(location = 0) out vec4 out_color;

void main() {
    out_color = vec4(0.5, 0.5, 0.5, 1.0);
}
