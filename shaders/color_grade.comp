#version 460
// Colour grading: the analytic grade (ASC CDL slope/offset/power and saturation, then
// contrast), then an optional LUT. The analytic grade comes first, as in Unity's
// post-processing, where the built-in grading feeds the user's LUT.
//   HAS_GRADE 0/1   the analytic grade is not the identity; then HAS_POWER, HAS_CONTRAST
//                   0/1: those steps are not the identity (pow is dear on lavapipe)
//   LUT_DIM   0/1/3 no LUT, a 1D LUT, a 3D LUT
//   INTERP    0/1   3D: trilinear / tetrahedral
//   SHAPER    0/1/2 the LUT's input space: domain-normalised value / sRGB-encoded (and the
//                   LUT's output decoded again) / log2 stops around 0.18
//   LUT_HALF  0/1   the table is stored as fp16 (LUTs over the 128 MiB buffer range)
// The body is shaders/include/pw_color_grade.glsl, so the compiler can fuse it.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#define AG_PW_FN ag_color_grade
#define AG_PW_PARAMS AgColorGradeParams
#define AG_PW_ID(x) x
#define AG_PW_B2 2
#include "pw_color_grade.glsl"
#include "pw_main.glsl"
