#version 460
// Display encoding: the body is shaders/include/pw_gamma.glsl (fusable).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#define AG_PW_FN ag_gamma
#define AG_PW_PARAMS AgGammaParams
#define AG_PW_ID(x) x
#include "pw_gamma.glsl"
#include "pw_main.glsl"
