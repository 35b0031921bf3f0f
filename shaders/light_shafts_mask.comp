#version 460
// Light shafts, step 1: the occlusion mask at the gather's resolution (Mitchell, GPU Gems 3
// ch. 13: occluders black, the sky bright). r: the fraction of the block's pixels that see
// the sky (so a reduced mask keeps partial coverage); a: the planar depth of the block's
// centre pixel, clamped to the fp16 range (the sky: 65504), the upsample's guide.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "view.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0) uniform sampler2D depth;
layout(binding = 1, AG_FMT_mask) uniform writeonly image2D mask;
layout(push_constant) uniform Push { int scale; } pc;

float guide_depth(float d) { return ag_is_sky(d) ? AG_HALF_MAX : min(d, AG_HALF_MAX); }

void main() {
    ivec2 q = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(mask);
    if (ag_outside(q, size)) return;
    ivec2 full = textureSize(depth, 0);
    ivec2 lo = q * pc.scale;
    ivec2 hi = min(lo + pc.scale, full);
    float sky = 0.0;
    for (int y = lo.y; y < hi.y; ++y)
        for (int x = lo.x; x < hi.x; ++x)
            sky += ag_is_sky(texelFetch(depth, ivec2(x, y), 0).r) ? 1.0 : 0.0;
    sky /= float((hi.x - lo.x) * (hi.y - lo.y));
    ivec2 centre = min(lo + pc.scale / 2, full - 1);
    imageStore(mask, q, vec4(sky, 0.0, 0.0, guide_depth(texelFetch(depth, centre, 0).r)));
}
