#version 460
// ssao at half resolution: back to the frame's resolution by a joint bilateral upsample
// (Kopf et al. 2007, "Joint Bilateral Upsampling"): the four AO texels around each frame
// pixel, bilinear weights times how well each texel's guide pixel lies on this pixel's
// surface (the same plane and normal terms as ssao_bilateral.comp). Where none fits (a
// thin feature the half-resolution texels missed), the texel nearest in depth is used.
// Writes the full-resolution AO and colour x AO; sky pixels are exactly 1.
// One invocation per AO texel t writes the 2x2 frame pixels 2t + (0..1, 0..1): all four
// lie between the same four texels t + (0..1, 0..1) (pixel 2t + a sits at t + a/2 in texel
// units), so those texels' guides and AO are loaded once for four outputs, and texel t's
// guide pixel is output 2t itself (on lavapipe this pass is bound by its imageLoads; the
// same blocking as bloom's composite, shaders/bloom_up.comp). Each output is the same sum,
// in the same order, as one invocation per pixel gave.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "ssao.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_ao_in) uniform readonly image2D ao_in; // half resolution
layout(binding = 1, AG_FMT_guide_img) uniform readonly image2D guide_img; // passes/ssao.h
layout(binding = 2, AG_FMT_ao_out) uniform writeonly image2D ao_out;
layout(binding = 3, AG_FMT_color_in) uniform readonly image2D color_in;
layout(binding = 4, AG_FMT_color_out) uniform writeonly image2D color_out;
layout(push_constant) uniform Push {
    vec2 tan_half;
    vec2 size;
    float inv_depth_sigma;
    float inv_normal_sigma;
} pc;

void main() {
    ivec2 t0 = ivec2(gl_GlobalInvocationID.xy);
    ivec2 n_ao = imageSize(ao_in);
    if (ag_outside(t0, n_ao)) return;
    ivec2 size = ivec2(pc.size);
    // The four texels every output of the block weighs: guide, position, AO, usable.
    vec4 tg[4];
    vec3 tp[4];
    float ta[4];
    bool tok[4];
    for (int k = 0; k < 4; ++k) {
        ivec2 t = min(t0 + ivec2(k & 1, k >> 1), n_ao - 1);
        ivec2 tq = min(t * 2, size - 1);
        tg[k] = imageLoad(guide_img, tq);
        tok[k] = !ag_is_sky(tg[k].w);
        ta[k] = tok[k] ? imageLoad(ao_in, t).r : 0.0;
        tok[k] = tok[k] && !isnan(ta[k]);
        tp[k] = ag_view_position(vec2(tq) + 0.5, tg[k].w, pc.tan_half, pc.size);
    }
    for (int b = 0; b < 2; ++b)
        for (int a = 0; a < 2; ++a) {
            ivec2 q = t0 * 2 + ivec2(a, b);
            if (ag_outside(q, size)) continue;
            // Texel t0's guide pixel is this block's first output (2 t0 < size).
            vec4 g = a + b == 0 ? tg[0] : imageLoad(guide_img, q);
            float d = g.w;
            float ao = 1.0;
            if (!ag_is_sky(d)) {
                vec3 P = ag_view_position(vec2(q) + 0.5, d, pc.tan_half, pc.size);
                vec3 N = g.xyz;
                // AO texel i is centred on frame pixel 2i: q sits at t0 + (a, b) / 2.
                vec2 fr = 0.5 * vec2(a, b);
                float inv_plane = pc.inv_depth_sigma / d;
                float sum = 0.0, wsum = 0.0, best = 1.0, best_dist = 1e30;
                for (int k = 0; k < 4; ++k) {
                    if (!tok[k]) continue;
                    ivec2 o = ivec2(k & 1, k >> 1);
                    float plane = dot(N, tp[k] - P) * inv_plane;
                    float bend = (1.0 - dot(N, tg[k].xyz)) * pc.inv_normal_sigma;
                    vec2 bw = mix(vec2(1.0) - fr, fr, vec2(o));
                    // A zero bilinear weight (the texel's row or column is beyond this
                    // output's) adds exactly nothing: skip its exp. Uniform per (a, b).
                    if (bw.x * bw.y > 0.0) {
                        float w = bw.x * bw.y * exp(-plane * plane - bend * bend);
                        sum += w * ta[k];
                        wsum += w;
                    }
                    float dist = abs(tg[k].w - d);
                    if (dist < best_dist) best_dist = dist, best = ta[k];
                }
                // A pixel none of whose texels lies on its surface takes the nearest in
                // depth.
                ao = wsum > 1e-4 ? sum / wsum : best;
                ao = clamp(ao, 0.0, 1.0);
            }
            imageStore(ao_out, q, vec4(ao, 0.0, 0.0, 0.0));
            vec4 c = imageLoad(color_in, q);
            imageStore(color_out, q, vec4(c.rgb * ao, c.a));
        }
}
