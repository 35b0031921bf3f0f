#version 460
// depth_of_field (gather): per TILE x TILE block of the depth image, r: the largest
// near-field CoC radius (full-resolution pixels), g: the largest |CoC| diameter. The gather
// takes the 3x3 tiles' largest r around a pixel (dof_tile_dilate.comp), and TILE >= the
// largest radius, so every near pixel whose disc reaches a pixel is found (the tile-max
// dilation of Jimenez 2014); g tells the composite which tiles are wholly in focus.
#extension GL_GOOGLE_include_directive : require
#include "dof.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_depth_img) uniform readonly image2D depth_img;
layout(binding = 1, AG_FMT_tile_img) uniform writeonly image2D tile_img;
layout(push_constant) uniform Push {
    float scale, inv_focus, max_coc;
    int tile;
} pc;

void main() {
    ivec2 t = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(t, imageSize(tile_img))) return;
    ivec2 size = imageSize(depth_img);
    ivec2 lo = t * pc.tile, hi = min(lo + pc.tile, size);
    float r = 0.0, widest = 0.0;
    for (int y = lo.y; y < hi.y; ++y)
        for (int x = lo.x; x < hi.x; ++x) {
            float c = ag_dof_coc(imageLoad(depth_img, ivec2(x, y)).r, pc.scale, pc.inv_focus,
                                 pc.max_coc);
            r = max(r, -0.5 * c);
            widest = max(widest, abs(c));
        }
    imageStore(tile_img, t, vec4(r, widest, 0.0, 0.0));
}
