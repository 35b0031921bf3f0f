// Pointwise body of light shafts' last step (see light_shafts_composite.comp): the shafts,
// upsampled from the gather's resolution guided by depth, added to the colour. Its reads:
// the full-resolution depth (AG_PW_B2) and the shafts with their guide depth in alpha
// (AG_PW_B3), both texelFetch'd.
#include "view.glsl"

struct AG_PW_PARAMS {
    float scale;           // full-resolution pixels per gather texel
    float inv_depth_sigma; // 1 / the relative depth difference at which a tap's weight is 1/e
};
layout(binding = AG_PW_B2) uniform sampler2D AG_PW_ID(depth);
layout(binding = AG_PW_B3) uniform sampler2D AG_PW_ID(shafts);

vec4 AG_PW_FN(vec4 c, ivec2 p, ivec2 size, AG_PW_PARAMS prm) {
    const float dz = texelFetch(AG_PW_ID(depth), p, 0).r;
    const float z = ag_is_sky(dz) ? AG_HALF_MAX : min(dz, AG_HALF_MAX);
    const ivec2 lo_size = textureSize(AG_PW_ID(shafts), 0);
    // Joint bilateral upsample (Kopf et al. 2007): the four nearest gather texels, bilinear
    // weights times a falloff in their guide depth's relative difference from this pixel's.
    const vec2 t = (vec2(p) + 0.5) / prm.scale - 0.5;
    const ivec2 base = ivec2(floor(t));
    const vec2 f = t - vec2(base);
    vec3 sum = vec3(0.0), plain = vec3(0.0);
    float wsum = 0.0;
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
            const ivec2 q = clamp(base + ivec2(i, j), ivec2(0), lo_size - 1);
            const vec4 s = texelFetch(AG_PW_ID(shafts), q, 0);
            const float b = (i == 0 ? 1.0 - f.x : f.x) * (j == 0 ? 1.0 - f.y : f.y);
            const float w = b * exp(-abs(s.a - z) / max(z, 1e-3) * prm.inv_depth_sigma);
            sum += w * s.rgb;
            plain += b * s.rgb;
            wsum += w;
        }
    // No tap at a similar depth (a thin object finer than a gather texel): plain bilinear.
    const vec3 shafts = wsum > 1e-4 ? sum / wsum : plain;
    return vec4(min(ag_sanitize(c.rgb) + shafts, vec3(AG_HALF_MAX)), c.a);
}
