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
// The body is shaders/include/pw_head_chromatic_aberration.glsl: a gather that reads the
// source itself, so it can head a fused chain (engine/graph/fusion.h).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#ifndef BILINEAR
#define BILINEAR 0
#endif
layout(local_size_x = 8, local_size_y = 8) in;
#if BILINEAR
layout(binding = 0) uniform sampler2D ag_pw_src; // linear, clamp to edge
#else
layout(binding = 0, AG_FMT_ag_pw_src) uniform readonly image2D ag_pw_src;
#endif
layout(binding = 1, AG_FMT_ag_pw_dst) uniform writeonly image2D ag_pw_dst;
#define AG_PW_FN ag_chromatic_aberration
#define AG_PW_PARAMS AgChromaticAberrationParams
#define AG_PW_ID(x) x
#include "pw_head_chromatic_aberration.glsl"
layout(push_constant) uniform AgPwPush { AG_PW_PARAMS prm; } ag_pw_pc;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(ag_pw_dst);
    if (ag_outside(p, size)) return;
    imageStore(ag_pw_dst, p, AG_PW_FN(p, size, ag_pw_pc.prm));
}
