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
// A normal facing away is either a shading normal just past a silhouette (interpolated
// normals of a tessellated surface turn up to a facet's angle beyond edge-on) or the back
// of a two-sided surface. Within kSsaoGrazing of edge-on it is the first: mirrored in the
// plane across the view ray, so it keeps its direction on the image (negated, a sphere's
// rim normal pointed into the sphere, which then occluded the pixel: AO 0.001 where the
// truth is 1, issue 25); farther, the second: negated.
const float kSsaoGrazing = 0.3; // |n.v| = sin 17.5 deg: a facet of a 10-segment circle
vec3 ag_ssao_normal(vec3 n, vec3 pos) {
    float l = dot(n, n);
    if (!(l > 1e-6)) return normalize(-pos);
    n *= inversesqrt(l);
    vec3 v = normalize(-pos);
    float c = dot(n, v);
    if (c >= 0.0) return n;
    return c > -kSsaoGrazing ? n - 2.0 * c * v : -n;
}

#endif
