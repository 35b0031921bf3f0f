// One trilinear look-up of a baked colour LUT (engine/graph/lut_bake.h), included once per
// bake with AG_LUT (its image, AG_LUT_N² x AG_LUT_N, entry (r, g, b) at texel
// (r + N b, g)) and AG_LUT_FN (the function's name) defined; not include-guarded for that.
// Lattice points sit on u = i / (N - 1), so u = 0 and 1 hit the first and last entry.
#include "lut_bake.glsl"

vec3 AG_LUT_FN(vec3 x) {
    const int n = AG_LUT_N;
    vec3 c = ag_lut_shaper(x) * float(n - 1);
    ivec3 i = min(ivec3(c), ivec3(n - 2)); // c >= 0, so the conversion is floor
    vec3 f = c - vec3(i);
    ivec2 p = ivec2(i.r + n * i.b, i.g);
    const ivec2 dr = ivec2(1, 0), dg = ivec2(0, 1), db = ivec2(n, 0);
    vec3 c000 = imageLoad(AG_LUT, p).rgb, c100 = imageLoad(AG_LUT, p + dr).rgb;
    vec3 c010 = imageLoad(AG_LUT, p + dg).rgb, c110 = imageLoad(AG_LUT, p + dg + dr).rgb;
    vec3 c001 = imageLoad(AG_LUT, p + db).rgb, c101 = imageLoad(AG_LUT, p + db + dr).rgb;
    vec3 c011 = imageLoad(AG_LUT, p + db + dg).rgb, c111 = imageLoad(AG_LUT, p + db + dg + dr).rgb;
    vec3 c00 = mix(c000, c100, f.r), c10 = mix(c010, c110, f.r);
    vec3 c01 = mix(c001, c101, f.r), c11 = mix(c011, c111, f.r);
    return mix(mix(c00, c10, f.g), mix(c01, c11, f.g), f.b);
}
