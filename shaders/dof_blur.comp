#version 460
// depth_of_field (blend): one axis (AXIS 0: x, 1: y) of a normalised Gaussian of sigma
// texels, truncated at 3 sigma, clamped at the borders (so a flat field stays flat).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#ifndef AXIS
#define AXIS 0
#endif
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_src_img) uniform readonly image2D src_img;
layout(binding = 1, AG_FMT_dst_img) uniform writeonly image2D dst_img;
layout(push_constant) uniform Push {
    float sigma;
    int radius;
} pc;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(dst_img);
    if (ag_outside(p, size)) return;
    ivec2 axis = AXIS == 0 ? ivec2(1, 0) : ivec2(0, 1);
    float k = pc.radius > 0 ? -0.5 / (pc.sigma * pc.sigma) : 0.0;
    vec4 sum = vec4(0.0);
    float wsum = 0.0;
    for (int i = -pc.radius; i <= pc.radius; ++i) {
        ivec2 q = clamp(p + i * axis, ivec2(0), size - 1);
        float w = exp(k * float(i * i));
        sum += w * imageLoad(src_img, q);
        wsum += w;
    }
    imageStore(dst_img, p, sum / wsum);
}
