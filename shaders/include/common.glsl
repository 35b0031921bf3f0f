// Shared helpers for afterglow's compute shaders.
#ifndef AG_COMMON_GLSL
#define AG_COMMON_GLSL

// Largest finite half: intermediates are RGBA16F, so anything above becomes Inf there.
const float AG_HALF_MAX = 65504.0;

// NaN -> 0, +-Inf and huge values -> +-AG_HALF_MAX. Written with explicit tests because
// clamp(NaN, a, b) is undefined in SPIR-V (lavapipe happens to return a).
vec3 ag_sanitize(vec3 c) {
    bvec3 nan = isnan(c);
    c = vec3(nan.x ? 0.0 : c.x, nan.y ? 0.0 : c.y, nan.z ? 0.0 : c.z);
    return min(max(c, vec3(-AG_HALF_MAX)), vec3(AG_HALF_MAX));
}
float ag_sanitize(float v) { return isnan(v) ? 0.0 : min(max(v, -AG_HALF_MAX), AG_HALF_MAX); }

// Rec. 709 / sRGB primaries luminance.
float ag_luminance(vec3 c) { return dot(c, vec3(0.2126, 0.7152, 0.0722)); }

bool ag_outside(ivec2 p, ivec2 size) { return any(greaterThanEqual(p, size)); }

#endif
