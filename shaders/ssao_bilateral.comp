#version 460
// ssao's bilateral filter: one axis of a separable Gaussian over the AO image, each tap
// weighted by how well it lies on the centre's surface (the lecture's "view space distance
// of two points, or the dot between normals"), so occlusion does not blur across depth
// edges or creases:
//   w = gauss(k) * exp(-(plane / (depth_sigma * depth))^2) * exp(-((1 - n_c.n_t) / normal_sigma)^2)
// where `plane` is the tap's view-space distance from the centre's tangent plane (a slanted
// floor keeps its full weight; a step to another surface loses it). Sky taps have weight 0;
// sky pixels stay exactly 1. AO texel p sits on frame pixel p * scale (half resolution:
// scale 2), where the guides are read.
// COMPOSITE (the last pass at full resolution): also writes colour x AO.
// Depth and normals come as the node's guide (passes/ssao.h): one load per tap.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "ssao.glsl"
#ifndef AXIS
#define AXIS 0
#endif
#ifndef COMPOSITE
#define COMPOSITE 0
#endif
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_ao_in) uniform readonly image2D ao_in;
layout(binding = 1, AG_FMT_guide_img) uniform readonly image2D guide_img;
layout(binding = 2, AG_FMT_ao_out) uniform writeonly image2D ao_out;
#if COMPOSITE
layout(binding = 3, AG_FMT_color_in) uniform readonly image2D color_in;
layout(binding = 4, AG_FMT_color_out) uniform writeonly image2D color_out;
#endif
layout(push_constant) uniform Push {
    vec2 tan_half;
    vec2 size; // the frame, pixels
    float inv_two_sigma2; // spatial: 1 / (2 sigma^2), sigma in AO texels
    float inv_depth_sigma;
    float inv_normal_sigma;
    int radius; // taps each side
    int scale;
} pc;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    ivec2 n_ao = imageSize(ao_out);
    if (ag_outside(p, n_ao)) return;
    ivec2 q = min(p * pc.scale, ivec2(pc.size) - 1);
    vec4 g = imageLoad(guide_img, q);
    float d = g.w;
    float ao = 1.0;
    if (!ag_is_sky(d)) {
        vec3 P = ag_view_position(vec2(q) + 0.5, d, pc.tan_half, pc.size);
        vec3 N = g.xyz;
        float c = imageLoad(ao_in, p).r;
        float sum = isnan(c) ? 0.0 : c, wsum = isnan(c) ? 0.0 : 1.0;
        float inv_plane = pc.inv_depth_sigma / d;
        for (int k = -pc.radius; k <= pc.radius; ++k) {
            if (k == 0) continue;
#if AXIS == 0
            ivec2 t = ivec2(p.x + k, p.y);
#else
            ivec2 t = ivec2(p.x, p.y + k);
#endif
            if (any(lessThan(t, ivec2(0))) || any(greaterThanEqual(t, n_ao))) continue;
            ivec2 tq = min(t * pc.scale, ivec2(pc.size) - 1);
            vec4 gt = imageLoad(guide_img, tq);
            float dt = gt.w;
            if (ag_is_sky(dt)) continue;
            vec3 Pt = ag_view_position(vec2(tq) + 0.5, dt, pc.tan_half, pc.size);
            vec3 Nt = gt.xyz;
            float a = imageLoad(ao_in, t).r;
            float plane = dot(N, Pt - P) * inv_plane;
            float bend = (1.0 - dot(N, Nt)) * pc.inv_normal_sigma;
            float w = exp(-float(k * k) * pc.inv_two_sigma2 - plane * plane - bend * bend);
            if (isnan(a) || !(w > 0.0)) continue;
            sum += w * a;
            wsum += w;
        }
        ao = wsum > 0.0 ? clamp(sum / wsum, 0.0, 1.0) : 1.0;
    }
    imageStore(ao_out, p, vec4(ao, 0.0, 0.0, 0.0));
#if COMPOSITE
    vec4 col = imageLoad(color_in, p);
    imageStore(color_out, p, vec4(col.rgb * ao, col.a));
#endif
}
