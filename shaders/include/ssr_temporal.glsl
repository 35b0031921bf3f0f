// ssr's temporal path (passes/ssr.cpp, temporal auto/on): which pixel of each 2x2 block
// traces this frame, and the dda's per-ray offset. Shared by the trace (shaders/ssr.comp)
// and the resolve (shaders/ssr_temporal.comp), which must agree on both. The includer
// defines AG_SSR_FRAME_BINDING, the binding of its Uniform use of the frame constants: a
// uniform block, since on lavapipe a storage buffer's loads cost about a tenth of a copy per
// scalar in a full-resolution kernel (engine/graph/fusion.cpp) and the resolve reads two
// matrices.
#ifndef AG_SSR_TEMPORAL_GLSL
#define AG_SSR_TEMPORAL_GLSL
#include "frame_members.glsl"
layout(std140, binding = AG_SSR_FRAME_BINDING) uniform SsrFrameConstants {
    AG_FRAME_MEMBERS
}
ag_frame;

// mode 1 (auto): only once the history is valid, so a single frame or the frame after a cut
// takes the full single-frame path; mode 2 (on): always.
bool ssr_temporal_now(int mode) { return mode == 2 || ag_frame.history_valid != 0u; }

// The pixel of each 2x2 block traced in frame f: (0,0), (1,1), (1,0), (0,1), the 2x2 ordered
// dither (Bayer) order, so successive frames take opposite corners and every pixel of a
// block has traced its own ray after any 4 frames in a row.
ivec2 ssr_rotation(uint f) {
    uint k = f & 3u;
    return ivec2(k == 1u || k == 2u ? 1 : 0, k == 1u || k == 3u ? 1 : 0);
}

// The dda's start offset in steps, in [0, 1): interleaved gradient noise over the blocks
// (Jimenez 2014, "Next Generation Post Processing in Call of Duty: Advanced Warfare"), so
// neighbouring rays sample between each other's steps, advanced by the golden ratio each
// time the block's pixel comes round again (every 4 frames), so one pixel's rays do too.
float ssr_jitter(ivec2 block, uint f) {
    vec2 b = vec2(block);
    float ign = fract(52.9829189 * fract(0.06711056 * b.x + 0.00583715 * b.y));
    return fract(ign + 0.61803399 * float(f >> 2));
}

#endif
