#version 460
// Vignette. MODE 0, artistic: the parameters of Unity's post-processing stack (v2) classic
// vignette - intensity, smoothness, roundness, rounded, centre, colour - written from their
// documented meaning. MODE 1, physical: natural vignetting of a rectilinear lens, cos^4 of
// the field angle, 1 / (1 + (x tan(fov_x/2))^2 + (y tan(fov_y/2))^2)^2 with x, y in [-1, 1]
// across the image (measured from the centre, so the centre may be shifted like a lens).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#ifndef MODE
#define MODE 0
#endif
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_0) uniform readonly image2D src;
layout(binding = 1, AG_FMT_1) uniform writeonly image2D dst;
layout(push_constant) uniform Params {
    vec4 color;        // rgb: the tint where the vignette is complete
    vec2 center;       // uv
    float scale;       // 3 * intensity
    float smooth_exp;  // 5 * smoothness
    float round_exp;   // 6 - 5 * roundness: 1 is a circle (ellipse), larger is squarer
    float rounded;     // 1: circular in pixels (x scaled by the aspect); 0: fits the frame
    float tan_half_fov_y;
}
pc;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(dst);
    if (ag_outside(p, size)) return;
    vec4 c = imageLoad(src, p);
    vec2 uv = (vec2(p) + 0.5) / vec2(size);
    float aspect = float(size.x) / float(size.y);
#if MODE == 0
    vec2 d = abs(uv - pc.center) * pc.scale;
    d.x *= mix(1.0, aspect, pc.rounded);
    d = pow(min(d, vec2(1.0)), vec2(pc.round_exp));
    float f = pow(max(1.0 - dot(d, d), 0.0), pc.smooth_exp);
    vec3 k = mix(pc.color.rgb, vec3(1.0), f);
#else
    vec2 t = 2.0 * (uv - pc.center) * vec2(pc.tan_half_fov_y * aspect, pc.tan_half_fov_y);
    float q = 1.0 + dot(t, t);
    vec3 k = vec3(1.0 / (q * q));
#endif
    // Finite, non-negative in; k in [0, 1]: the product cannot overflow or make NaN, but an
    // unsanitised upstream NaN is zeroed explicitly rather than multiplied through.
    imageStore(dst, p, vec4(ag_sanitize(c.rgb) * k, c.a));
}
