#version 460
// Contrast-adaptive sharpening, after the idea of AMD FidelityFX CAS (Lottes, 2019), per
// channel on the 3x3 neighbourhood
//     a b c
//     d e f
//     g h i
// soft minimum mn = min(cross) + min(box) and maximum mx likewise (each in [0, 2] for
// inputs in [0, 1]); the amplitude sqrt(clamp(min(mn, 2 - mx) / mx, 0, 1)) falls to 0 where
// the neighbourhood nears black or white, so sharpening never rings into clipping; the
// kernel is the cross with negative lobes w = -amp / lerp(8, 5, sharpness), normalised by
// 1 + 4w (>= 1/5). Values above 1 (HDR) give amp = 0: left unsharpened. mx = 0 (black)
// gives amp = 0 without dividing.
// PERCEPTUAL 1 (display-referred linear input, after tonemap): the kernel runs on sqrt(c), a
// gamma-2 perceptual encoding, and the result is squared back, as CAS is meant for perceptual
// values: in linear light a dark pixel beside a bright one would be driven to 0 (a black
// halo). PERCEPTUAL 0: the input is display encoded already (after gamma).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#ifndef PERCEPTUAL
#define PERCEPTUAL 1
#endif
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_0) uniform readonly image2D src;
layout(binding = 1, AG_FMT_1) uniform writeonly image2D dst;
layout(push_constant) uniform Params {
    float peak; // -1 / lerp(8, 5, sharpness)
}
pc;

ivec2 g_size;
vec3 encode(vec3 c) {
    c = max(ag_sanitize(c), vec3(0.0));
#if PERCEPTUAL
    c = sqrt(c);
#endif
    return c;
}
vec3 at(ivec2 q) { return encode(imageLoad(src, clamp(q, ivec2(0), g_size - 1)).rgb); }

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    g_size = imageSize(dst);
    if (ag_outside(p, g_size)) return;
    vec3 a = at(p + ivec2(-1, -1)), b = at(p + ivec2(0, -1)), c = at(p + ivec2(1, -1));
    vec3 d = at(p + ivec2(-1, 0)), f = at(p + ivec2(1, 0));
    vec3 g = at(p + ivec2(-1, 1)), h = at(p + ivec2(0, 1)), i = at(p + ivec2(1, 1));
    vec4 center = imageLoad(src, p);
    vec3 e = encode(center.rgb);

    vec3 mn_cross = min(min(min(b, d), min(f, h)), e);
    vec3 mx_cross = max(max(max(b, d), max(f, h)), e);
    vec3 mn = mn_cross + min(min(min(a, c), min(g, i)), mn_cross);
    vec3 mx = mx_cross + max(max(max(a, c), max(g, i)), mx_cross);
    vec3 amp = vec3(0.0);
    for (int k = 0; k < 3; ++k)
        if (mx[k] > 0.0) amp[k] = sqrt(min(max(min(mn[k], 2.0 - mx[k]) / mx[k], 0.0), 1.0));
    vec3 w = amp * pc.peak;
    vec3 y = max((w * (b + d + f + h) + e) / (1.0 + 4.0 * w), vec3(0.0));
#if PERCEPTUAL
    y *= y;
#endif
    imageStore(dst, p, vec4(min(y, vec3(AG_HALF_MAX)), center.a));
}
