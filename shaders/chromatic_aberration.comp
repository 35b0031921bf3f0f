#version 460
// Chromatic aberration (the lecture: "use a slightly different distance from the center of
// the screen when reading red, green and blue"). Positions are in pixels, so the radial
// scaling is isotropic on any aspect; the centre maps to itself in every channel.
//   TAPS 0: per channel, uv_c = centre + (uv - centre)(1 + k_c strength), k = (+1, 0, -1);
//           green is read unfiltered at the pixel itself.
//   TAPS n: the spectral line: n taps at t_i = -1 + 2i/(n-1) along the radial line, tap i
//           weighted by three unit hats (blue at s = 0, green 1/2, red 1, s = (t+1)/2),
//           normalised per channel so that each channel's weights sum to 1 (white stays
//           white). n = 3 is exactly the per-channel mode.
// BILINEAR 1 reads the taps through a linear sampler (cheap on GPUs); BILINEAR 0 filters by
// hand from four texel loads with fp32 weights. On lavapipe at 1080p (a filtered tap costs
// ~7 loads, but four loads and the blend are not free either) the loads win for the 3-tap
// radial mode (26 vs 31 ms) and 7 spectral taps (57 vs 72 ms) and lose at 15 (220 vs 125 ms).
// Clamp to edge either way.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#ifndef TAPS
#define TAPS 0
#endif
#ifndef BILINEAR
#define BILINEAR 0
#endif
layout(local_size_x = 8, local_size_y = 8) in;
#if BILINEAR
layout(binding = 0) uniform sampler2D src; // linear, clamp to edge
#else
layout(binding = 0, AG_FMT_0) uniform readonly image2D src;
#endif
layout(binding = 1, AG_FMT_1) uniform writeonly image2D dst;
layout(push_constant) uniform Params {
    vec2 center;    // uv
    float strength; // relative change of the sampling distance, a fraction of the image
}
pc;

ivec2 g_size;
vec2 g_inv;
#if BILINEAR
vec4 texel(ivec2 q) { return texelFetch(src, q, 0); }
// The filtered colour at a position in pixels (texel centres at k + 0.5).
vec4 tap(vec2 pos) { return textureLod(src, pos * g_inv, 0.0); }
#else
vec4 texel(ivec2 q) { return imageLoad(src, clamp(q, ivec2(0), g_size - 1)); }
vec4 tap(vec2 pos) {
    vec2 s = pos - 0.5, i0 = floor(s), f = s - i0;
    ivec2 q = ivec2(i0);
    return mix(mix(texel(q), texel(q + ivec2(1, 0)), f.x),
               mix(texel(q + ivec2(0, 1)), texel(q + ivec2(1, 1)), f.x), f.y);
}
#endif

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    g_size = imageSize(dst);
    if (ag_outside(p, g_size)) return;
    g_inv = 1.0 / vec2(g_size);
    vec2 o = pc.center * vec2(g_size);
    vec2 d = vec2(p) + 0.5 - o;
    vec4 m = texel(p);
#if TAPS == 0
    float r = tap(o + d * (1.0 + pc.strength)).r;
    float b = tap(o + d * (1.0 - pc.strength)).b;
    vec3 rgb = vec3(r, m.g, b);
#else
    vec3 acc = vec3(0.0), wsum = vec3(0.0);
    for (int i = 0; i < TAPS; ++i) {
        float s = float(i) / float(TAPS - 1);
        vec3 w = max(vec3(0.0), 1.0 - 2.0 * abs(vec3(s) - vec3(1.0, 0.5, 0.0)));
        float t = 2.0 * s - 1.0;
        acc += w * tap(o + d * (1.0 + t * pc.strength)).rgb;
        wsum += w;
    }
    vec3 rgb = acc / wsum;
#endif
    imageStore(dst, p, vec4(ag_sanitize(rgb), m.a));
}
