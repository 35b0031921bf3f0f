#version 460
// depth_of_field (gather): the tile classification the gather (and with tile_skip the
// composite) reads, one load per pixel instead of a neighbourhood of tiles each:
//   r: the largest near radius of the 3x3 tiles around (the gather's near-field reach);
//   g: the same over 5x5 tiles: a composite pixel's bilinear near-field texels have their
//      centres within [-1, +2] px of it, so within one tile (TILE >= 8 px), and each texel's
//      near field took in the 3x3 around its own tile; g <= wide / 2 means all of them
//      stored exactly zero and the composite skips the fetch;
//   b: the tile's own largest |CoC|: b <= sharp (and no near field) means every pixel of
//      the tile is its sharp input, which the composite then stores without its depth.
// The in-focus and far-only tiles of Jimenez 2014's tile classification.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_tile_img) uniform readonly image2D tile_img;
layout(binding = 1, AG_FMT_class_img) uniform writeonly image2D class_img;

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(tile_img);
    if (ag_outside(t, size)) return;
    float r3 = 0.0, r5 = 0.0;
    for (int j = -2; j <= 2; ++j)
        for (int i = -2; i <= 2; ++i) {
            float r = imageLoad(tile_img, clamp(t + ivec2(i, j), ivec2(0), size - 1)).r;
            r5 = max(r5, r);
            if (abs(i) <= 1 && abs(j) <= 1) r3 = max(r3, r);
        }
    imageStore(class_img, t, vec4(r3, r5, imageLoad(tile_img, t).g, 0.0));
}
