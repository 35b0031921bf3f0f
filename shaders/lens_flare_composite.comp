#version 460
// Lens flare, step 4: the flare, upsampled bilinearly from 1/4 resolution, added to the frame.
// The body is shaders/include/pw_lens_flare_composite.glsl, so the compiler can fuse it with
// the pointwise nodes that follow (tonemap, vignette, ...).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#define AG_PW_FN ag_flare_composite
#define AG_PW_PARAMS AgFlareCompositeParams
#define AG_PW_ID(x) x
#define AG_PW_B2 2
#include "pw_lens_flare_composite.glsl"
#include "pw_main.glsl"
