#version 460
// ssr, resolution half: the half-resolution rays (shaders/ssr.comp with HALF_RES, one per
// 2x2 block, traced from the block's top-left pixel) back at full resolution, then the
// composite. Each pixel blends the (up to) four rays around it with bilinear weights times
// a geometric weight: the ray's source pixel must lie on this pixel's surface (its distance
// from the plane through this pixel, along this pixel's normal, within plane_tol of the
// depth) and face the same way (normal agreement to the 4th power). A ray from another
// surface never leaks across an edge; a pixel no ray of its surface reaches gets none.
// Where hits and misses meet, the weightier side wins (see below).
// A pixel on an even row and column is its own ray's source and gets exactly that ray.
// The idea is the usual half-resolution resolve (e.g. Stachowiak, "Stochastic Screen-Space
// Reflections", SIGGRAPH 2015), written for this node's single mirror ray.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "view.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_color_img) uniform readonly image2D color_img;
layout(binding = 1, AG_FMT_depth_img) uniform readonly image2D depth_img;
layout(binding = 2, AG_FMT_normal_img) uniform readonly image2D normal_img;
layout(binding = 3, AG_FMT_trace_img) uniform readonly image2D trace_img;
layout(binding = 4, AG_FMT_out_color) uniform writeonly image2D out_color;
layout(binding = 5, AG_FMT_out_reflection) uniform writeonly image2D out_reflection;
#if HAS_MATERIAL
layout(binding = 6, AG_FMT_material_img) uniform readonly image2D material_img;
#endif
layout(push_constant) uniform Push {
    vec2 tan_half;
    vec2 size;
    float roughness;
    float fade_start;
    float cutoff;
    float intensity;
    float plane_tol;
} pc;

void main() {
    ivec2 q = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(out_color);
    if (ag_outside(q, size)) return;
    vec4 c = imageLoad(color_img, q);
    float depth = imageLoad(depth_img, q).r;
    vec3 n = imageLoad(normal_img, q).xyz;
    float nl = length(n);
#if HAS_MATERIAL
    float rough = imageLoad(material_img, q).r;
#else
    float rough = pc.roughness;
#endif
    rough = isnan(rough) ? 1.0 : rough;
    float fade_r = 1.0 - clamp((rough - pc.fade_start) / (pc.cutoff - pc.fade_start), 0.0, 1.0);
    vec4 refl = vec4(0.0);
    // The same pixels the full-resolution trace skips get nothing.
    if (!ag_is_sky(depth) && nl > 0.5 && !isnan(nl) && nl < 2.0 && fade_r > 0.0) {
        n /= nl;
        vec3 p = ag_view_position(vec2(q) + 0.5, depth, pc.tan_half, pc.size);
        ivec2 half_size = imageSize(trace_img);
        ivec2 base = q >> 1;
        vec2 f = vec2(q & 1) * 0.5; // this pixel between its rays' sources 2j and 2j + 2
        vec4 sum = vec4(0.0); // over the rays that hit
        float wsum = 0.0, whit = 0.0;
        for (int k = 0; k < 4; ++k) {
            ivec2 o = ivec2(k & 1, k >> 1);
            float wb = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
            ivec2 j = min(base + o, half_size - 1);
            ivec2 src = min(2 * j, size - 1);
            vec4 t = imageLoad(trace_img, j);
            float ds = imageLoad(depth_img, src).r;
            vec3 ns = imageLoad(normal_img, src).xyz;
            vec3 ps = ag_view_position(vec2(src) + 0.5, ds, pc.tan_half, pc.size);
            float plane = abs(dot(ps - p, n)) / (pc.plane_tol * depth);
            float wg = max(1.0 - plane, 0.0) * pow(max(dot(ns, n), 0.0), 4.0);
            // No ray from there (alpha -1), or no weight: the sample does not count.
            float w = (t.a >= 0.0 && !ag_is_sky(ds)) ? wb * wg : 0.0;
            wsum += w;
            if (t.a > 0.0) {
                sum += w * t;
                whit += w;
            }
        }
        // At a reflected silhouette the rays around disagree: the pixel takes the side with
        // the larger weight (blending a hit with misses would dim the radiance and report a
        // faint hit where the mirror ray misses), and a hit only the hitting rays' radiance.
        if (wsum > 1e-4 && whit >= 0.5 * wsum) refl = sum / whit;
        refl.a *= fade_r;
    }
    refl = vec4(ag_sanitize(refl.rgb), isnan(refl.a) ? 0.0 : clamp(refl.a, 0.0, 1.0));
    // The composite is artistic: no Fresnel, no metallic tint, just intensity x confidence.
    vec3 outc = ag_sanitize(c.rgb + pc.intensity * refl.a * refl.rgb);
    imageStore(out_color, q, vec4(outc, c.a));
    imageStore(out_reflection, q, refl);
}
