#version 460
// Display encoding. CURVE 0: exact piecewise sRGB (IEC 61966-2-1); 1: pure power 1/gamma.
// DECODE inverts it (for sRGB-encoded inputs).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#ifndef CURVE
#define CURVE 0
#endif
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_0) uniform readonly image2D src;
layout(binding = 1, AG_FMT_1) uniform writeonly image2D dst;
layout(push_constant) uniform Params { float gamma; } pc;

float encode(float v) {
    v = isnan(v) ? 0.0 : min(max(v, 0.0), 1.0);
#if CURVE == 0
    return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
#else
    return pow(v, 1.0 / pc.gamma);
#endif
}

float decode(float v) {
    v = isnan(v) ? 0.0 : min(max(v, 0.0), 1.0);
#if CURVE == 0
    return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4);
#else
    return pow(v, pc.gamma);
#endif
}

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(p, imageSize(dst))) return;
    vec4 c = imageLoad(src, p);
#ifdef DECODE
    imageStore(dst, p, vec4(decode(c.r), decode(c.g), decode(c.b), c.a));
#else
    imageStore(dst, p, vec4(encode(c.r), encode(c.g), encode(c.b), c.a));
#endif
}
