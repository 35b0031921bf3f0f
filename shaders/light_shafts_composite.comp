#version 460
// Light shafts, step 3: the depth-guided upsample and the sum, as a pointwise body
// (shaders/include/pw_light_shafts.glsl) so the compiler fuses it with what follows.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#define AG_PW_FN ag_light_shafts
#define AG_PW_PARAMS AgLightShaftsParams
#define AG_PW_ID(x) x
#define AG_PW_B2 2
#define AG_PW_B3 3
#include "pw_light_shafts.glsl"
#include "pw_main.glsl"
