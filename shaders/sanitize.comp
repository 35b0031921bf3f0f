#version 460
// Graph input: NaN -> 0, Inf and values beyond half range clamped, negative light -> 0,
// alpha kept in [0, 1]. Everything downstream may assume finite, non-negative colour.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_src) uniform readonly image2D src;
layout(binding = 1, AG_FMT_dst) uniform writeonly image2D dst;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(p, imageSize(dst))) return;
    vec4 c = imageLoad(src, p);
    vec3 rgb = max(ag_sanitize(c.rgb), vec3(0.0));
    float a = isnan(c.a) ? 1.0 : min(max(c.a, 0.0), 1.0);
    imageStore(dst, p, vec4(rgb, a));
}
