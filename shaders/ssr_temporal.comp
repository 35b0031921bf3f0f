#version 460
// ssr, temporal auto/on (resolution half): the half-resolution rays of this frame, traced
// from the pixel of each 2x2 block the frame's rotation names (ssr_temporal.glsl), blended
// into a full-resolution history, then the composite.
//
// The history holds, per pixel, the mean of its own rays (hist: rgb radiance, a confidence
// without the roughness fade) and meta = (its planar depth, how many own rays the mean holds,
// 0..HISTORY_FRAMES). Each frame a pixel
//   - finds its history where its reflected point was: the point seen through this pixel at
//     the surface's distance plus the ray's hit distance (the mirror image of the hit, which
//     stays put in the world while the camera moves, unlike the surface point), taken to the
//     previous frame's view by the frame constants' cameras and projected (nearest texel);
//   - keeps that history only if the history texel's surface lies on this pixel's plane
//     (disocclusion: a surface hidden in the previous frame finds another surface there), it
//     holds an own ray, the previous frame was not a cut (history_valid) and it is finite;
//   - if it traced its own ray this frame, adds it to the mean (1 / (n + 1), at most
//     HISTORY_FRAMES rays), restarting from it where hit and miss disagree or the radiance
//     changed by more than half (the hit changed: something moved in the reflection);
//   - else shows the history, clamped into the range of the rays around it once the camera
//     moves (their reflection may have changed: Karis 2014's clamp), or, without history,
//     the upsampled estimate of this frame's rays (shaders/include/ssr_upsample.glsl).
// On a still camera every pixel has its own ray after 4 frames: the full-resolution trace.
// The history is fp16: the mean of at most 4 rays, not a long exponential tail, so its
// rounding (2^-11 relative) never stalls a blend.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "view.glsl"
#define AG_SSR_FRAME_BINDING 9
#include "ssr_temporal.glsl"
#ifndef TEMPORAL
#define TEMPORAL 1
#endif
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
layout(binding = 7, AG_FMT_dist_img) uniform readonly image2D dist_img;
layout(binding = 8, AG_FMT_hist_prev) uniform readonly image2D hist_prev;
layout(binding = 10, AG_FMT_hist_next) uniform writeonly image2D hist_next;
layout(binding = 11, AG_FMT_meta_prev) uniform readonly image2D meta_prev;
layout(binding = 12, AG_FMT_meta_next) uniform writeonly image2D meta_next;
layout(binding = 13, AG_FMT_src_img) uniform readonly image2D src_img;
layout(push_constant) uniform Push {
    vec2 tan_half;
    vec2 size;
    float roughness;
    float fade_start;
    float cutoff;
    float intensity;
    float plane_tol;
    float history_frames; // most own rays a pixel's mean holds
} pc;

#define SSR_DIST 1
#include "ssr_upsample.glsl"

// A view-space point of this frame in the previous frame's view: the cameras are rigid, so
// this frame's world-from-view is the transpose of its rotation and the rotated translation.
vec3 to_prev_view(vec3 p) {
    mat3 r = mat3(ag_frame.view_from_world);
    vec3 world = transpose(r) * (p - ag_frame.view_from_world[3].xyz);
    return (ag_frame.prev_view_from_world * vec4(world, 1.0)).xyz;
}
// And back: a point of the previous frame's view in this frame's.
vec3 from_prev_view(vec3 p) {
    mat3 r = mat3(ag_frame.prev_view_from_world);
    vec3 world = transpose(r) * (p - ag_frame.prev_view_from_world[3].xyz);
    return (ag_frame.view_from_world * vec4(world, 1.0)).xyz;
}

bool finite4(vec4 v) { return !any(isnan(v)) && !any(isinf(v)); }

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
    bool now = ssr_temporal_now(TEMPORAL);
    ivec2 rot = now ? ssr_rotation(ag_frame.frame_index) : ivec2(0);
    vec4 result = vec4(0.0);
    float count = 0.0;
    // The same pixels the full-resolution trace skips get nothing (and keep no history).
    bool surface = !ag_is_sky(depth) && nl > 0.5 && !isnan(nl) && nl < 2.0 && fade_r > 0.0;
    if (surface) {
        n /= nl;
        vec3 p = ag_view_position(vec2(q) + 0.5, depth, pc.tan_half, pc.size);
        SsrEstimate e = ssr_upsample(q, size, p, n, depth, rot);
        bool own = all(equal((q - rot) & 1, ivec2(0)));
        result = e.refl;
        count = own ? 1.0 : 0.0;
        if (now && ag_frame.history_valid != 0u) {
            // Where the reflected point was in the previous frame.
            vec3 seen = p + normalize(p) * e.dist;
            vec3 prev = to_prev_view(seen);
            vec2 qp = prev.z < 0.0 ? ag_project(prev, pc.tan_half, pc.size) : vec2(-1.0);
            bool ok = all(greaterThanEqual(qp, vec2(0.0))) && all(lessThan(qp, pc.size));
            ivec2 hp = ok ? ivec2(qp) : ivec2(0);
            vec4 hist = imageLoad(hist_prev, hp);
            vec2 meta = imageLoad(meta_prev, hp).xy;
            // The history texel's surface, in this frame's view, on this pixel's plane?
            vec3 ph = from_prev_view(
                ag_view_position(vec2(hp) + 0.5, meta.x, pc.tan_half, pc.size));
            ok = ok && !ag_is_sky(meta.x) && meta.y >= 1.0 && finite4(hist) &&
                 abs(dot(ph - p, n)) <= pc.plane_tol * depth;
            if (ok) {
                float m = min(meta.y, pc.history_frames);
                if (own) {
                    // The hit changed: start again from this ray.
                    float lh = ag_luminance(hist.rgb), lc = ag_luminance(e.refl.rgb);
                    if ((hist.a > 0.0) != (e.refl.a > 0.0) ||
                        abs(lh - lc) > 0.5 * max(lh, lc) + 1e-3)
                        m = 0.0;
                    m = min(m, pc.history_frames - 1.0);
                    result = mix(hist, e.refl, 1.0 / (m + 1.0));
                    count = m + 1.0;
                } else {
                    // The camera moved (the point is not where it was by a tenth of a pixel):
                    // the rays around bound what the reflection can be now.
                    bool moved = distance(qp, vec2(q) + 0.5) > 0.1;
                    result = moved && e.any ? clamp(hist, e.lo, e.hi) : hist;
                    count = m;
                }
            }
        }
    }
    result = vec4(ag_sanitize(result.rgb), isnan(result.a) ? 0.0 : clamp(result.a, 0.0, 1.0));
    imageStore(hist_next, q, result);
    imageStore(meta_next, q, vec4(surface ? depth : 0.0, count, 0.0, 0.0));
    vec4 refl = vec4(result.rgb, result.a * fade_r);
    // The composite is artistic: no Fresnel, no metallic tint, just intensity x confidence.
    vec3 outc = ag_sanitize(c.rgb + pc.intensity * refl.a * refl.rgb);
    imageStore(out_color, q, vec4(outc, c.a));
    imageStore(out_reflection, q, refl);
}
