#version 460
// ssao at half resolution: back to the frame's resolution by a joint bilateral upsample
// (Kopf et al. 2007, "Joint Bilateral Upsampling"): the four AO texels around each frame
// pixel, bilinear weights times how well each texel's guide pixel lies on this pixel's
// surface (the same plane and normal terms as ssao_bilateral.comp). Where none fits (a
// thin feature the half-resolution texels missed), the texel nearest in depth is used.
// Writes the full-resolution AO and colour x AO; sky pixels are exactly 1.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "ssao.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_0) uniform readonly image2D ao_in; // half resolution
layout(binding = 1, AG_FMT_1) uniform readonly image2D depth_img;
layout(binding = 2, AG_FMT_2) uniform readonly image2D normal_img;
layout(binding = 3, AG_FMT_3) uniform writeonly image2D ao_out;
layout(binding = 4, AG_FMT_4) uniform readonly image2D color_in;
layout(binding = 5, AG_FMT_5) uniform writeonly image2D color_out;
layout(push_constant) uniform Push {
    vec2 tan_half;
    vec2 size;
    float inv_depth_sigma;
    float inv_normal_sigma;
} pc;

void main() {
    ivec2 q = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(q, ivec2(pc.size))) return;
    float d = imageLoad(depth_img, q).r;
    float ao = 1.0;
    if (!ag_is_sky(d)) {
        vec3 P = ag_view_position(vec2(q) + 0.5, d, pc.tan_half, pc.size);
        vec3 N = ag_ssao_normal(imageLoad(normal_img, q).xyz, P);
        ivec2 n_ao = imageSize(ao_in);
        // AO texel i is centred on frame pixel 2i: this pixel's position in texel units.
        vec2 f = vec2(q) * 0.5;
        ivec2 i0 = ivec2(floor(f));
        vec2 fr = f - vec2(i0);
        float inv_plane = pc.inv_depth_sigma / d;
        float sum = 0.0, wsum = 0.0, best = 1.0, best_dist = 1e30;
        for (int k = 0; k < 4; ++k) {
            ivec2 o = ivec2(k & 1, k >> 1);
            ivec2 t = min(i0 + o, n_ao - 1);
            ivec2 tq = min(t * 2, ivec2(pc.size) - 1);
            float dt = imageLoad(depth_img, tq).r;
            if (ag_is_sky(dt)) continue;
            float a = imageLoad(ao_in, t).r;
            if (isnan(a)) continue;
            vec3 Pt = ag_view_position(vec2(tq) + 0.5, dt, pc.tan_half, pc.size);
            vec3 Nt = ag_ssao_normal(imageLoad(normal_img, tq).xyz, Pt);
            float plane = dot(N, Pt - P) * inv_plane;
            float bend = (1.0 - dot(N, Nt)) * pc.inv_normal_sigma;
            vec2 bw = mix(vec2(1.0) - fr, fr, vec2(o));
            float w = bw.x * bw.y * exp(-plane * plane - bend * bend);
            sum += w * a;
            wsum += w;
            float dist = abs(dt - d);
            if (dist < best_dist) best_dist = dist, best = a;
        }
        // A pixel none of whose texels lies on its surface takes the nearest in depth.
        ao = wsum > 1e-4 ? sum / wsum : best;
        ao = clamp(ao, 0.0, 1.0);
    }
    imageStore(ao_out, q, vec4(ao, 0.0, 0.0, 0.0));
    vec4 c = imageLoad(color_in, q);
    imageStore(color_out, q, vec4(c.rgb * ao, c.a));
}
