// Pointwise body of fog (see fog.comp and passes/fog.cpp): single scattering in an
// exponential-height medium along each view ray, in closed form. Its own reads: the planar
// depth (a sampler at AG_PW_B2, texelFetch'd) and the frame constants (AG_PW_B3, a uniform
// buffer), whose view_from_world gives the camera's height and each ray's world direction
// every frame.
#include "view.glsl"

struct AG_PW_PARAMS {
    vec4 inscatter; // rgb: ambient in-scattered radiance (isotropic)
    vec4 sun;       // rgb: the sun's illuminance (colour x intensity); w: HG asymmetry g
    vec4 sun_dir;   // xyz: unit world direction towards the sun; w: the maximum opacity
    vec2 tan_half;  // tan(half the field of view), x and y
    float density;  // extinction coefficient at fog_height, 1/m
    float falloff;  // height falloff k, 1/m (0: homogeneous)
    float fog_height;
    float start_m;  // no fog nearer than this along the ray
    float sky_m;    // the length of a sky pixel's ray
    float pad;
};
// A uniform block, as film grain's: on lavapipe a storage buffer's loads are made per lane,
// about a tenth of a copy per scalar in a full-resolution kernel, and this reads a matrix.
// Named per stage so two fog stages fuse.
#include "frame_members.glsl"
layout(std140, binding = AG_PW_B3) uniform AG_PW_ID(FogFrame) {
    AG_FRAME_MEMBERS
}
AG_PW_ID(frame);
layout(binding = AG_PW_B2) uniform sampler2D AG_PW_ID(depth);

// (1 - e^-x) / x for x >= 0, without the cancellation of 1 - exp(-x) near 0: below 0.1 its
// Taylor series to x^4 (truncation x^5/720 < 2e-8), above it the plain form (rounding of
// exp over x: under 1e-6 relative).
float AG_PW_ID(one_minus_exp_over)(float x) {
    if (x < 0.1) return 1.0 - x * (0.5 - x * (1.0 / 6.0 - x * (1.0 / 24.0 - x / 120.0)));
    return (1.0 - exp(-x)) / x;
}

vec4 AG_PW_FN(vec4 c, ivec2 p, ivec2 size, AG_PW_PARAMS prm) {
    const float depth = texelFetch(AG_PW_ID(depth), p, 0).r;
    const vec2 ndc = (vec2(p) + 0.5) / vec2(size) * 2.0 - 1.0;
    const vec3 v = vec3(ndc.x * prm.tan_half.x, -ndc.y * prm.tan_half.y, -1.0);
    const float t1 = ag_is_sky(depth) ? prm.sky_m : depth * length(v); // distance along the ray
    // World from view: the pose is a rotation times a uniform scale 1/s (glTF cameras may
    // be scaled), whose inverse is its transpose times s^2 = 1 / |column|^2: no general 3x3
    // inverse per pixel. The direction is normalised, so it needs no s at all.
    const mat4 m = AG_PW_ID(frame).view_from_world;
    const mat3 rt = transpose(mat3(m));
    const vec3 eye = -(rt * m[3].xyz) / dot(m[0].xyz, m[0].xyz);
    const vec3 d = normalize(rt * v);
    // Optical depth of sigma(h) = density e^(-k (h - fog_height)) over [t0, t1] along
    // h(s) = eye.y + s d.y: tau = sigma(lower end) * L * (1 - e^-x) / x with x = k L |d.y|,
    // the closed form written from the denser end, so no exponential grows (a ray going down
    // has only decaying terms too) and the horizontal ray (x -> 0) has no cancellation. The
    // exponent is capped at 60: tau is then already far past opaque and still finite.
    const float t0 = min(prm.start_m, t1);
    const float len = t1 - t0;
    const float h_low = eye.y + (d.y < 0.0 ? t1 : t0) * d.y;
    const float sigma_low = prm.density * exp(min(-prm.falloff * (h_low - prm.fog_height), 60.0));
    const float tau = sigma_low * len * AG_PW_ID(one_minus_exp_over)(prm.falloff * len * abs(d.y));
    // Opacity 1 - e^-tau and transmittance e^-tau, each without cancellation: the series
    // for small tau, e^-tau itself for large (1 - opacity there would keep only fp32's ulp of
    // 1, 6e-8, which times a 65504 colour is a visible 0.004); then capped at the maximum.
    const bool thin = tau < 0.1;
    float opacity = thin ? tau * AG_PW_ID(one_minus_exp_over)(tau) : 1.0 - exp(-tau);
    float keep = thin ? 1.0 - opacity : exp(-tau);
    if (opacity > prm.sun_dir.w) {
        opacity = prm.sun_dir.w;
        keep = 1.0 - opacity;
    }
    // Henyey-Greenstein (1941) phase of the angle between the sun's light and the ray back to
    // the eye: cos = dot(d, towards the sun). 1 + g^2 - 2 g cos >= (1 - |g|)^2 > 0.
    const float g = prm.sun.w;
    const float q = 1.0 + g * g - 2.0 * g * dot(d, prm.sun_dir.xyz);
    const float phase = (1.0 - g * g) / (4.0 * 3.14159265 * q * sqrt(q));
    // A constant in-scattered radiance J gives L = T c + (1 - T) J exactly (sigma_s = sigma_t).
    const vec3 j = prm.inscatter.rgb + prm.sun.rgb * phase;
    const vec3 rgb = ag_sanitize(c.rgb) * keep + j * opacity;
    return vec4(min(rgb, vec3(AG_HALF_MAX)), c.a);
}
