#version 460
// motion_blur: the longest tile vector among the 3x3 tiles around each tile (McGuire et
// al. 2012's NeighborMax): the dominant blur that may reach any pixel of the tile.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_tile_img) uniform readonly image2D tile_img;
layout(binding = 1, AG_FMT_neighbor_img) uniform writeonly image2D neighbor_img;

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(tile_img);
    if (ag_outside(t, size)) return;
    vec2 best = vec2(0.0);
    float best_len2 = 0.0;
    for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
            ivec2 q = t + ivec2(dx, dy);
            if (any(lessThan(q, ivec2(0))) || ag_outside(q, size)) continue;
            vec2 v = imageLoad(tile_img, q).xy;
            float l2 = dot(v, v);
            if (l2 > best_len2) {
                best = v;
                best_len2 = l2;
            }
        }
    imageStore(neighbor_img, t, vec4(best, 0.0, 0.0));
}
