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
layout(binding = 0, AG_FMT_src) uniform readonly image2D src;
layout(binding = 1, AG_FMT_dst) uniform writeonly image2D dst;
layout(push_constant) uniform Params {
    float peak; // -1 / lerp(8, 5, sharpness)
}
pc;

// Each invocation sharpens a BX x BY block of pixels (passes/sharpen.cpp dispatches 8*BX x 8*BY
// pixels per 8x8 group): neighbouring outputs share most of their 3x3 footprints, and on
// lavapipe this kernel is bound by its imageLoads and the per-texel encode, so the block loads
// and encodes each of its (BX+2) x (BY+2) texels once (the node's 4x2: 24 for 8 pixels, instead
// of 80 loads and 72 encodes).
// Every output is computed by the same expressions as the one-pixel kernel: bit-identical.
#ifndef BX
#define BX 2
#endif
#ifndef BY
#define BY 2
#endif
ivec2 g_size;
vec3 encode(vec3 c) {
    c = max(ag_sanitize(c), vec3(0.0));
#if PERCEPTUAL
    c = sqrt(c);
#endif
    return c;
}
vec4 raw(ivec2 q) { return imageLoad(src, clamp(q, ivec2(0), g_size - 1)); }

vec3 cas(vec3 a, vec3 b, vec3 c, vec3 d, vec3 e, vec3 f, vec3 g, vec3 h, vec3 i) {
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
    return y;
}

void main() {
    g_size = imageSize(dst);
    ivec2 p0 = ivec2(gl_GlobalInvocationID.xy) * ivec2(BX, BY);
    if (ag_outside(p0, g_size)) return;
    // t[j][i] is the encoded texel at p0 + (i - 1, j - 1), edge-clamped; alpha of the inner
    // texels only (the outputs keep their centre's alpha).
    vec3 t[BY + 2][BX + 2];
    float alpha[BY][BX];
    for (int j = 0; j < BY + 2; ++j)
        for (int i = 0; i < BX + 2; ++i) {
            vec4 v = raw(p0 + ivec2(i - 1, j - 1));
            t[j][i] = encode(v.rgb);
            if (j >= 1 && j <= BY && i >= 1 && i <= BX) alpha[j - 1][i - 1] = v.a;
        }
    for (int j = 0; j < BY; ++j)
        for (int i = 0; i < BX; ++i) {
            ivec2 p = p0 + ivec2(i, j);
            if (ag_outside(p, g_size)) continue;
            vec3 y = cas(t[j][i], t[j][i + 1], t[j][i + 2], t[j + 1][i], t[j + 1][i + 1],
                         t[j + 1][i + 2], t[j + 2][i], t[j + 2][i + 1], t[j + 2][i + 2]);
            imageStore(dst, p, vec4(min(y, vec3(AG_HALF_MAX)), alpha[j][i]));
        }
}
