#version 460
// Multiplies colour by the exposure scale: in fixed mode a push constant (2^compensation_ev,
// and the EV100 camera factor 1 / (1.2 * 2^ev100) when an EV100 is given: Lagarde & de
// Rousiers 2014); with AUTO, the scale the metering passes left in a buffer this frame.
// The body is shaders/include/pw_exposure.glsl, so the compiler can fuse it.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#define AG_PW_FN ag_exposure
#define AG_PW_PARAMS AgExposureParams
#define AG_PW_ID(x) x
#define AG_PW_B2 2
#include "pw_exposure.glsl"
#include "pw_main.glsl"
