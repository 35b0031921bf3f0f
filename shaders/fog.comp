#version 460
// Height fog: single scattering along each view ray from the planar depth and the camera
// pose (the closed-form optical depth of an exponential-height medium, as in Unreal's
// exponential height fog and Quilez's "better fog"; derivation in pw_fog.glsl), an ambient
// in-scattering colour and a Henyey-Greenstein sun term. The body is
// shaders/include/pw_fog.glsl, so the compiler fuses it with the pointwise nodes after it.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#define AG_PW_FN ag_fog
#define AG_PW_PARAMS AgFogParams
#define AG_PW_ID(x) x
#define AG_PW_B2 2
#define AG_PW_B3 3
#include "pw_fog.glsl"
#include "pw_main.glsl"
