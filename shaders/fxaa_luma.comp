#version 460
// FXAA's first pass: the perceptual luma FXAA detects edges on, into its own R16F image so
// the main pass can sample it bilinearly (FXAA 3.11 keeps it in alpha; here alpha stays the
// image's). ENCODED 0: the input is display-referred linear (after tonemap): luma =
// sqrt(Y), the gamma-2 approximation Lottes recommends. ENCODED 1: the input is already
// display encoded (after gamma): luma = Rec.709 weights on the encoded values.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#ifndef ENCODED
#define ENCODED 0
#endif
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_src) uniform readonly image2D src;
layout(binding = 1, AG_FMT_dst) uniform writeonly image2D dst;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(p, imageSize(dst))) return;
    vec3 c = min(max(ag_sanitize(imageLoad(src, p).rgb), vec3(0.0)), vec3(1.0));
#if ENCODED
    float l = ag_luminance(c);
#else
    float l = sqrt(ag_luminance(c));
#endif
    imageStore(dst, p, vec4(l, 0.0, 0.0, 0.0));
}
