#version 460
// Vignette. MODE 0, artistic: the parameters of Unity's post-processing stack (v2) classic
// vignette - intensity, smoothness, roundness, rounded, centre, colour - written from their
// documented meaning. MODE 1, physical: natural vignetting of a rectilinear lens, cos^4 of
// the field angle, 1 / (1 + (x tan(fov_x/2))^2 + (y tan(fov_y/2))^2)^2 with x, y in [-1, 1]
// across the image (measured from the centre, so the centre may be shifted like a lens).
// The body is shaders/include/pw_vignette.glsl, so the compiler can fuse it.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#define AG_PW_FN ag_vignette
#define AG_PW_PARAMS AgVignetteParams
#define AG_PW_ID(x) x
#include "pw_vignette.glsl"
#include "pw_main.glsl"
