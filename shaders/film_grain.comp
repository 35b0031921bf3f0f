#version 460
// Film grain: multiplicative, zero-mean, per-frame noise from an integer hash, so a given
// (seed, frame) gives the same grain on every run and every device.
//   noise: the PCG hash of Jarzynski & Olano, "Hash Functions for GPU Rendering" (JCGT 2020),
//          nested over (seed, frame, lattice y, lattice x); two hashes give four 16-bit
//          uniforms, their Irwin-Hall sum, centred and scaled, is zero-mean, unit-variance
//          and bounded by 2 sqrt(3).
//   size:  lattice values grain_size_px apart, smoothstep-blended and divided by the 2-norm
//          of the weights, so every pixel's noise keeps unit variance.
//   response (the idea of Unity's post-processing stack v2): 1 - response sqrt(min(L, 1)),
//          less grain in highlights, as on film.
//   out = c (1 + intensity response(L) n): E[out] = c.
//   frame: the shot's absolute frame number (FrameInputs::shot_frame, in the frame constants
//          at binding 2) plus the `frame` parameter, so a sequence's grain moves and a
//          shard's frame n has one run's grain for frame n.
// The body is shaders/include/pw_film_grain.glsl, so the compiler can fuse it.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#define AG_PW_FN ag_film_grain
#define AG_PW_PARAMS AgFilmGrainParams
#define AG_PW_ID(x) x
#define AG_PW_B2 2
#include "pw_film_grain.glsl"
#include "pw_main.glsl"
