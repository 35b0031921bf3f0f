// Shared by the bloom and glow shaders: border addressing, the threshold prefilter and the
// blend modes. All arithmetic is fp32; images are RGBA16F, so every store is clamped to the
// half range (a 65504 pixel plus its bloom must not become Inf).
#ifndef AG_BLOOM_GLSL
#define AG_BLOOM_GLSL
#include "common.glsl"

// Half-sample symmetric reflection of index i into [0, n): -1 -> 0, n -> n-1, any distance
// (period 2n). A symmetric kernel gathered through this addressing is a symmetric operator,
// so it keeps both a flat field and the energy of an impulse at the border exactly.
// No integer modulo: x86 has no vector integer division (LLVM makes it eight scalar ones)
// and llvmpipe runs both sides of a branch, so an early return for the inside spares
// nothing. The quotient is floored in fp32 instead; it is off by at most one for
// |i| < 2^23 (the kernels' indices lie within the image plus their reach), which the two
// corrections undo, so the result is the exact i mod 2n.
int bloom_reflect(int i, int n) {
    int period = 2 * n;
    int r = i - period * int(floor(float(i) * (1.0 / float(period))));
    r += r < 0 ? period : 0;
    r -= r >= period ? period : 0;
    return r < n ? r : period - 1 - r;
}

// Colour as the node may receive it: NaN -> 0, Inf -> 65504, negative light -> 0.
vec3 bloom_clean(vec3 c) { return max(ag_sanitize(c), vec3(0.0)); }

// Soft threshold of one value: 0 below t-k, x-t above t+k, and between them the quadratic
// (x-t+k)^2/(4k) that joins both with matching value and slope (the soft knee of Karis'
// UE4 / Unity bloom prefilter). k = 0 is the lecture's max(x - t, 0); the quadratic branch
// is only reached with k > 0, so it never divides by zero.
float bloom_soft_threshold(float x, float t, float k) {
    if (x >= t + k) return x - t;
    if (x <= t - k) return 0.0;
    float d = x - t + k;
    return d * d / (4.0 * k);
}

// THRESHOLD_MODE 0: per channel (the lecture: subtract the threshold, clamp at 0).
// THRESHOLD_MODE 1: on the brightest channel, scaling the colour (keeps the hue).
#ifndef THRESHOLD_MODE
#define THRESHOLD_MODE 0
#endif
vec3 bloom_prefilter(vec3 c, float t, float k) {
#if THRESHOLD_MODE == 0
    return vec3(bloom_soft_threshold(c.r, t, k), bloom_soft_threshold(c.g, t, k),
                bloom_soft_threshold(c.b, t, k));
#else
    float b = max(c.r, max(c.g, c.b));
    return b > 0.0 ? c * (bloom_soft_threshold(b, t, k) / b) : vec3(0.0);
#endif
}

// BLEND 0: additive. BLEND 1: screen, a + g - a*g, applied to the part of the base below 1
// (a + g*max(1 - a, 0)): the classic screen for a in [0, 1], and an HDR highlight above 1
// is left as it is instead of being darkened.
#ifndef BLEND
#define BLEND 0
#endif
vec3 bloom_blend(vec3 base, vec3 light) {
#if BLEND == 0
    vec3 r = base + light;
#else
    vec3 r = base + light * max(vec3(1.0) - base, vec3(0.0));
#endif
    return min(r, vec3(AG_HALF_MAX));
}

vec4 bloom_store_value(vec3 c, float a) { return vec4(min(c, vec3(AG_HALF_MAX)), a); }

// Alpha of a colour the node may receive unsanitised: NaN -> opaque, clamped to [0, 1].
float bloom_clean_alpha(float a) { return isnan(a) ? 1.0 : min(max(a, 0.0), 1.0); }

#endif
