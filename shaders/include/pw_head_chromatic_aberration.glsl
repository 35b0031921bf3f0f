// Head body of chromatic_aberration (see chromatic_aberration.comp for the method): a
// gather, so it reads the source `ag_pw_src` itself (a sampler2D with BILINEAR, else a
// storage image, declared by the kernel) and can only begin a fused chain.
#ifndef TAPS
#define TAPS 0
#endif
#ifndef BILINEAR
#define BILINEAR 0
#endif
struct AG_PW_PARAMS {
    vec2 center;    // uv
    float strength; // relative change of the sampling distance, a fraction of the image
};

#if BILINEAR
vec4 AG_PW_ID(texel)(ivec2 q, ivec2 size) { return texelFetch(ag_pw_src, q, 0); }
vec4 AG_PW_ID(tap)(vec2 pos, ivec2 size) { return textureLod(ag_pw_src, pos * (1.0 / vec2(size)), 0.0); }
#else
vec4 AG_PW_ID(texel)(ivec2 q, ivec2 size) { return imageLoad(ag_pw_src, clamp(q, ivec2(0), size - 1)); }
vec4 AG_PW_ID(tap)(vec2 pos, ivec2 size) {
    vec2 s = pos - 0.5, i0 = floor(s), f = s - i0;
    ivec2 q = ivec2(i0);
    return mix(mix(AG_PW_ID(texel)(q, size), AG_PW_ID(texel)(q + ivec2(1, 0), size), f.x),
               mix(AG_PW_ID(texel)(q + ivec2(0, 1), size), AG_PW_ID(texel)(q + ivec2(1, 1), size),
                   f.x),
               f.y);
}
#endif

vec4 AG_PW_FN(ivec2 p, ivec2 size, AG_PW_PARAMS prm) {
    vec2 o = prm.center * vec2(size);
    vec2 d = vec2(p) + 0.5 - o;
    vec4 m = AG_PW_ID(texel)(p, size);
#if TAPS == 0
    float r = AG_PW_ID(tap)(o + d * (1.0 + prm.strength), size).r;
    float b = AG_PW_ID(tap)(o + d * (1.0 - prm.strength), size).b;
    vec3 rgb = vec3(r, m.g, b);
#else
    vec3 acc = vec3(0.0), wsum = vec3(0.0);
    for (int i = 0; i < TAPS; ++i) {
        float s = float(i) / float(TAPS - 1);
        vec3 w = max(vec3(0.0), 1.0 - 2.0 * abs(vec3(s) - vec3(1.0, 0.5, 0.0)));
        float t = 2.0 * s - 1.0;
        acc += w * AG_PW_ID(tap)(o + d * (1.0 + t * prm.strength), size).rgb;
        wsum += w;
    }
    vec3 rgb = acc / wsum;
#endif
    return vec4(ag_sanitize(rgb), m.a);
}
#undef TAPS
#undef BILINEAR
