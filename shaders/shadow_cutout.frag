#version 450
// The shadow pass of a draw with a cut-out: what the cut-out removes (its map's red below a
// half, as the lit pass) casts no shadow. Read at level 0 (the light's view has no footprint
// the eye's mip choice would match; the reference reads level 0 too), OBJ's v up.
layout(set = 2, binding = 4) uniform sampler2D map_dissolve;

layout(location = 0) in vec2 v_uv;

void main() {
    if (textureLod(map_dissolve, vec2(v_uv.x, 1.0 - v_uv.y), 0.0).r < 0.5) {
        discard;
    }
}
