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
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#ifndef TAPS
#define TAPS 0
#endif
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0) uniform sampler2D src; // linear, clamp to edge
layout(binding = 1, AG_FMT_1) uniform writeonly image2D dst;
layout(push_constant) uniform Params {
    vec2 center;    // uv
    float strength; // relative change of the sampling distance, a fraction of the image
}
pc;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(dst);
    if (ag_outside(p, size)) return;
    vec2 inv = 1.0 / vec2(size);
    vec2 o = pc.center * vec2(size);
    vec2 d = vec2(p) + 0.5 - o;
    vec4 m = texelFetch(src, p, 0);
#if TAPS == 0
    float r = textureLod(src, (o + d * (1.0 + pc.strength)) * inv, 0.0).r;
    float b = textureLod(src, (o + d * (1.0 - pc.strength)) * inv, 0.0).b;
    vec3 rgb = vec3(r, m.g, b);
#else
    vec3 acc = vec3(0.0), wsum = vec3(0.0);
    for (int i = 0; i < TAPS; ++i) {
        float s = float(i) / float(TAPS - 1);
        vec3 w = max(vec3(0.0), 1.0 - 2.0 * abs(vec3(s) - vec3(1.0, 0.5, 0.0)));
        float t = 2.0 * s - 1.0;
        acc += w * textureLod(src, (o + d * (1.0 + t * pc.strength)) * inv, 0.0).rgb;
        wsum += w;
    }
    vec3 rgb = acc / wsum;
#endif
    imageStore(dst, p, vec4(ag_sanitize(rgb), m.a));
}
