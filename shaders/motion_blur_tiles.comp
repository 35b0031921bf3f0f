#version 460
// motion_blur: the longest blur vector (McGuire et al. 2012's TileMax) in each TILE x TILE
// block of the frame; TILE is the maximum blur radius, so the 3x3 tiles around a pixel
// (motion_blur_neighbors.comp) hold every pixel whose blur can reach it.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "motion_blur.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_motion_img) uniform readonly image2D motion_img;
layout(binding = 1, AG_FMT_tile_img) uniform writeonly image2D tile_img;
layout(push_constant) uniform Push {
    float half_shutter;
    float max_radius;
    float soft_depth;
    int tile;
} pc;

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(t, imageSize(tile_img))) return;
    ivec2 lo = t * pc.tile, hi = min(lo + pc.tile, imageSize(motion_img));
    vec2 best = vec2(0.0);
    float best_len2 = 0.0;
    for (int y = lo.y; y < hi.y; ++y)
        for (int x = lo.x; x < hi.x; ++x) {
            vec2 v = ag_mb_velocity(imageLoad(motion_img, ivec2(x, y)), pc.half_shutter,
                                    pc.max_radius);
            float l2 = dot(v, v);
            if (l2 > best_len2) {
                best = v;
                best_len2 = l2;
            }
        }
    imageStore(tile_img, t, vec4(best, 0.0, 0.0));
}
