#version 460
// Tone mapping: HDR linear in, display-referred linear [0, 1] out. OPERATOR selects the
// curve at pipeline-build time (0 clamp, 1 reinhard, 2 reinhard_extended, 3 aces,
// 4 hable, 5 pbr_neutral, 6 agx, 7 bt2390). Everything is evaluated in fp32: the rational fits
// overflow fp16 long before the 65504 an RGBA16F input can hold.
// The body is shaders/include/pw_tonemap.glsl, so the compiler can fuse it.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#define AG_PW_FN ag_tonemap
#define AG_PW_PARAMS AgTonemapParams
#define AG_PW_ID(x) x
#include "pw_tonemap.glsl"
#include "pw_main.glsl"
