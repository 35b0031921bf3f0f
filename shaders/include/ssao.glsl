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

// The temporal path's per-frame turn of every pixel's noise (added to ag_ign, mod 1): frame
// n's point of the R2 sequence (Roberts 2018, "The Unreasonable Effectiveness of
// Quasirandom Sequences": n * (1/g, 1/g^2) mod 1, g the plastic number 1.3247...), as XeGTAO
// turns its spatio-temporal noise. Its points stay evenly spread in both coordinates (slice
// angle, step offset) over any run of frames, so each pixel's average over a few frames
// covers directions and distances evenly. In 0.32 fixed point, so the product wraps exactly
// and does not lose precision as the frame index grows.
vec2 ag_ssao_frame_shift(uint n) {
    uvec2 x = uvec2(n * 3242174889u, n * 2447445414u); // round(2^32 / g), round(2^32 / g^2)
    return vec2(x >> 8u) * (1.0 / 16777216.0);
}

// The depth as the guide (RGBA16F, passes/ssao.h) stores it. Vulkan lets a conversion to
// fp16 round toward zero, and lavapipe does: the sky's 1e10 would become 65504, a surface. So
// the sky, and any depth beyond fp16's range, is written as +Inf, which both roundings keep.
float ag_ssao_guide_depth(float d) {
    return ag_is_sky(d) || d >= 65504.0 ? uintBitsToFloat(0x7f800000u) : d;
}

// A unit normal facing the camera at view position `pos`; a zero, NaN or infinite normal
// (none stored) becomes the direction towards the camera, so the pass still has a hemisphere.
// A normal facing away is either a shading normal just past a silhouette (interpolated
// normals of a tessellated surface turn up to a facet's angle beyond edge-on) or the back
// of a two-sided surface. Within kSsaoGrazing of edge-on it is the first: mirrored in the
// plane across the view ray, so it keeps its direction on the image (negated, a sphere's
// rim normal pointed into the sphere, which then occluded the pixel: AO 0.001 where the
// truth is 1, issue 25); farther, the second: negated.
const float kSsaoGrazing = 0.3; // |n.v| = sin 17.5 deg: a facet of a 10-segment circle
vec3 ag_ssao_normal(vec3 n, vec3 pos) {
    float l = dot(n, n);
    if (!(l > 1e-6 && l < 1e30)) return normalize(-pos); // zero, NaN or infinite: none
    n *= inversesqrt(l);
    vec3 v = normalize(-pos);
    float c = dot(n, v);
    if (c >= 0.0) return n;
    return c > -kSsaoGrazing ? n - 2.0 * c * v : -n;
}

#endif
