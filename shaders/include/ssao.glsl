// Shared by the ssao passes: the guide images (planar depth, view-space normals) at full
// resolution, and the noise that rotates each pixel's sample pattern.
#ifndef AG_SSAO_GLSL
#define AG_SSAO_GLSL
#include "view.glsl"

// Interleaved gradient noise (Jimenez 2014, "Next Generation Post Processing in Call of
// Duty: Advanced Warfare"): a deterministic per-pixel value in [0, 1) whose 3x3
// neighbourhoods are well spread, so a small bilateral filter averages the rotations out.
float ag_ign(vec2 pixel) {
    return fract(52.9829189 * fract(dot(pixel, vec2(0.06711056, 0.00583715))));
}

// A unit normal facing the camera at view position `pos`; a zero or NaN normal (none
// stored) becomes the direction towards the camera, so the pass still has a hemisphere.
vec3 ag_ssao_normal(vec3 n, vec3 pos) {
    float l = dot(n, n);
    if (!(l > 1e-6)) return normalize(-pos);
    n *= inversesqrt(l);
    return dot(n, pos) > 0.0 ? -n : n;
}

#endif
