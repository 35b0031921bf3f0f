#version 460
// Screen-space reflections: one mirror ray per pixel, traced against the depth buffer.
//   MARCHER=0 (linear): the lecture's march - origin from depth, direction from the normal,
//             equal steps along the view-space ray (one pixel's footprint at the origin times
//             the stride) until the depth buffer is closer than the ray.
//   MARCHER=1 (dda):    the perspective-correct DDA of McGuire & Mara 2014 ("Efficient GPU
//             Screen-Space Ray Tracing", JCGT 3(4)): the ray's end points are projected and
//             the line between them is walked stride pixels at a time along its major axis,
//             with 1/depth interpolated linearly in screen space (exact under perspective).
//   MARCHER=2 (hiz):    the same screen line and 1/depth, walked cell by cell through the
//             min-depth pyramid of shaders/ssr_hiz.comp (Uludag 2014, GPU Pro 5): a cell the
//             ray crosses wholly in front of its nearest depth is skipped and the next is one
//             level coarser; otherwise the ray advances to that depth and goes one level
//             finer. At the finest level (the depth buffer) each pixel the ray crosses is
//             tested exactly, so no stride can step over a thin object; max_steps bounds the
//             cells visited. (A min/max pyramid, skipping cells a ray passes wholly behind,
//             found the same hits at the same cost on llvmpipe: docs/performance.md.)
// A hit needs the ray's depth span over a step to overlap [scene depth, scene depth +
// thickness_m] at a non-sky pixel whose surface faces the ray. With stride > 1 the step
// that hit is refined by bisection. The hit pixel's colour is the reflected radiance; its
// confidence is faded near the screen edge, near max_distance_m and with roughness.
// HALF_RES=1: one ray per 2x2 block, from its top-left pixel (a real pixel: its depth and
// normal are exact), written to a half-resolution image whose alpha is the confidence without
// the roughness fade, or -1 where no ray was traced (sky, no normal, too rough, backward);
// shaders/ssr_upsample.comp brings it back to full resolution, depth/normal aware.
// TEMPORAL: the pixel of each block rotates over frames and shaders/ssr_temporal.comp
// accumulates the rays in a history (passes/ssr.cpp).
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "view.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
// The pass binds these by name (Use::binding); the numbers are this file's own.
layout(binding = 0, AG_FMT_color_img) uniform readonly image2D color_img;
layout(binding = 1, AG_FMT_depth_img) uniform readonly image2D depth_img;
layout(binding = 2, AG_FMT_normal_img) uniform readonly image2D normal_img;
#if HALF_RES
layout(binding = 3, AG_FMT_out_trace) uniform writeonly image2D out_trace;
// Each ray's source pixel: its depth and normal (xyz) as loaded, for the upsample, which
// reads them here rather than at the source in the full-resolution images (one load a ray,
// not two).
layout(binding = 9, AG_FMT_out_src) uniform writeonly image2D out_src;
#else
layout(binding = 3, AG_FMT_out_color) uniform writeonly image2D out_color;
layout(binding = 4, AG_FMT_out_reflection) uniform writeonly image2D out_reflection;
#endif
#if HAS_MATERIAL
layout(binding = 5, AG_FMT_material_img) uniform readonly image2D material_img;
#endif
#if MARCHER == 2
layout(binding = 6) uniform sampler2D hiz_img; // mips: 2, 4, 8 ... px cells
#ifndef HIZ_LEVELS
#define HIZ_LEVELS 12
#endif
#endif
// TEMPORAL (resolution half only; passes/ssr.cpp): 1 = auto, the temporal path once the
// history is valid; 2 = on, always. The temporal path traces from the frame's pixel of each
// 2x2 block (ssr_temporal.glsl), with its own step budget and a per-ray offset, and also
// writes each ray's hit distance for the reprojection (shaders/ssr_temporal.comp).
#ifndef TEMPORAL
#define TEMPORAL 0
#endif
#if TEMPORAL && HALF_RES
#define AG_SSR_FRAME_BINDING 7
#include "ssr_temporal.glsl"
layout(binding = 8, AG_FMT_out_dist) uniform writeonly image2D out_dist;
#endif
layout(push_constant) uniform Push {
    vec2 tan_half;
    vec2 size;
    float stride_px;
    int max_steps;
    float thickness_m;
    float max_distance_m;
    float near_m;
    float edge_fade;
    float roughness;
    float fade_start;
    float cutoff;
    float intensity;
    int refine_steps;
    int hiz_levels;
    int t_max_steps; // the temporal path's max_steps, stride_px and refine_steps
    float t_stride_px;
    int t_refine_steps;
} pc;

ivec2 g_size;
vec3 g_dir; // the reflected ray, view space, unit
// This frame's step budget (the single-frame or the temporal path's) and the dda's offset.
int g_max_steps;
float g_stride;
int g_refine;
float g_jitter = 0.0;

// Does the ray, whose depth spans [a, b] while it crosses pixel q, meet the depth there
// (within thickness_m behind it)? Sky never is met.
bool meets_depth(ivec2 q, float a, float b) {
    float d = imageLoad(depth_img, q).r;
    return !ag_is_sky(d) && !(b < d || a > d + pc.thickness_m);
}
// Does the surface at q face the ray? One seen from behind is passed by.
bool faces_ray(ivec2 q) { return dot(imageLoad(normal_img, q).xyz, g_dir) < 0.0; }
// Does the ray hit the surface at q: meet its depth, and face it?
bool hit_at(ivec2 q, float a, float b) { return meets_depth(q, a, b) && faces_ray(q); }

// Bisection's test: is the ray (deepest at b over the pixel) behind the surface at q? Unlike
// hit_at it ignores the thickness, so it changes once along the step that hit and the
// bisection converges on the crossing.
bool behind(ivec2 q, float b) {
    float d = imageLoad(depth_img, q).r;
    return !ag_is_sky(d) && b >= d;
}

#if MARCHER == 2
// The pyramid's cell c at `level`, clamped into the level (its last texel covers the rest).
// Each level is a branch with a constant lod: lavapipe takes a texel fetch's lod from one
// lane of each group of four (measured: per-lane lods read wrong mips), so the lod must be
// uniform where the fetch runs.
// The nearest depth of the cell.
float hiz_fetch(ivec2 c, const int l) {
    return texelFetch(hiz_img, clamp(c, ivec2(0), max(textureSize(hiz_img, l) - 1, 0)), l).r;
}
// Only the levels the pyramid has (HIZ_LEVELS, passes/ssr.cpp): on llvmpipe every level's
// fetch runs for all lanes, whichever level a lane is at.
float hiz_load(ivec2 c, int level) {
    float z = hiz_fetch(c, 0);
#define AG_HIZ_LEVEL(l) if (HIZ_LEVELS > l && level == l) z = hiz_fetch(c, l);
    AG_HIZ_LEVEL(1) AG_HIZ_LEVEL(2) AG_HIZ_LEVEL(3) AG_HIZ_LEVEL(4) AG_HIZ_LEVEL(5)
    AG_HIZ_LEVEL(6) AG_HIZ_LEVEL(7) AG_HIZ_LEVEL(8) AG_HIZ_LEVEL(9) AG_HIZ_LEVEL(10)
    AG_HIZ_LEVEL(11)
#undef AG_HIZ_LEVEL
    return z;
}
#endif

bool on_screen(vec2 s) {
    return all(greaterThanEqual(s, vec2(0.0))) && all(lessThan(s, vec2(g_size)));
}

// The march, both ways. Returns the hit pixel's image point and the distance travelled
// (as a fraction of max_distance_m) through `frac`.
bool trace(vec3 origin, out vec2 hit, out float frac) {
    hit = vec2(0.0);
    frac = 0.0;
    // Clip the ray at the near plane: a ray toward the camera ends before it passes it.
    float len = pc.max_distance_m;
    if (g_dir.z > 0.0) len = min(len, (-pc.near_m - origin.z) / g_dir.z);
    if (!(len > 0.0)) return false;
#if MARCHER == 0
    // One pixel's footprint at the origin's depth, times the stride.
    float step_m = max(g_stride * 2.0 * pc.tan_half.y * -origin.z / pc.size.y, 1e-6);
    int n = min(g_max_steps, int(ceil(len / step_m)));
    float t_prev = 0.0, t = 0.0;
    bool found = false; // the refinement after the loop, as the dda's (below)
    for (int i = 1; i <= n; ++i) {
        t = min(float(i) * step_m, len);
        vec3 p = origin + g_dir * t;
        vec2 s = ag_project(p, pc.tan_half, pc.size);
        if (!on_screen(s)) break;
        float d = -p.z, d_prev = -(origin.z + g_dir.z * t_prev);
        if (hit_at(ivec2(s), min(d, d_prev), max(d, d_prev))) {
            found = true;
            break;
        }
        t_prev = t;
    }
    if (!found) return false;
    // Bisect between the last miss and this hit.
    float lo = t_prev, hi = t;
    for (int k = 0; k < g_refine; ++k) {
        // The ray's depth over a stride-1 step's footprint before the sample.
        float mid = 0.5 * (lo + hi);
        vec3 pm = origin + g_dir * mid;
        float da = -(pm.z - g_dir.z * step_m / g_stride), db = -pm.z;
        if (behind(ivec2(ag_project(pm, pc.tan_half, pc.size)), max(da, db)))
            hi = mid;
        else
            lo = mid;
    }
    // The bisection ignores the thickness: if it ended behind something the ray passes (not
    // within thickness_m of it), the coarse sample's hit stands.
    vec3 ph = origin + g_dir * hi;
    float ha = -(ph.z - g_dir.z * step_m / g_stride), hb = -ph.z;
    if (!hit_at(ivec2(ag_project(ph, pc.tan_half, pc.size)), min(ha, hb), max(ha, hb))) hi = t;
    hit = ag_project(origin + g_dir * hi, pc.tan_half, pc.size);
    frac = hi / pc.max_distance_m;
    return true;
#elif MARCHER == 2
    vec3 end = origin + g_dir * len;
    float k0 = 1.0 / -origin.z, k1 = 1.0 / -end.z;
    vec2 s0 = ag_project(origin, pc.tan_half, pc.size);
    vec2 s1 = ag_project(end, pc.tan_half, pc.size);
    vec2 delta = s1 - s0;
    float t1 = 1.0;
    for (int a = 0; a < 2; ++a) {
        if (delta[a] > 0.0) t1 = min(t1, (pc.size[a] - s0[a]) / delta[a]);
        else if (delta[a] < 0.0) t1 = min(t1, -s0[a] / delta[a]);
    }
    t1 = max(t1, 0.0);
    k1 = mix(k0, k1, t1);
    delta *= t1;
    if (dot(delta, delta) < 1.0) return false;
    float dk = k1 - k0;
    // t in [0, 1] along the clipped segment; a cell's exit is where t meets its far edges.
    // eps (a thousandth of a pixel along the major axis) steps just into the next cell.
    // An axis the ray (nearly) does not move along never ends a cell: a tiny positive delta.
    vec2 dsafe = mix(delta, vec2(1e-6), lessThan(abs(delta), vec2(1e-6)));
    vec2 inv = 1.0 / dsafe;
    vec2 toward = step(vec2(0.0), dsafe); // 1 where the ray moves to larger coordinates
    float eps = 1e-3 / max(abs(delta.x), abs(delta.y));
    ivec2 cell0 = ivec2(s0);
    // Start where the ray leaves its own pixel.
    vec2 edge0 = (vec2(cell0) + toward - s0) * inv;
    float t = min(edge0.x, edge0.y) + eps;
    int level = -1; // -1: the depth buffer; m >= 0: hiz mip m, cells of 2^(m+1) px
    for (int i = 0; i < g_max_steps; ++i) {
        if (t >= 1.0) return false;
        vec2 s = s0 + delta * t;
        float cs = exp2(float(level + 1));
        vec2 cell = floor(s / cs);
        vec2 edge = ((cell + toward) * cs - s0) * inv;
        float t_exit = min(min(edge.x, edge.y), 1.0);
        float k_in = k0 + dk * t, k_out = k0 + dk * t_exit;
        float d_in = 1.0 / k_in, d_out = 1.0 / k_out;
        float zmin;
        ivec2 pix = clamp(ivec2(cell), ivec2(0), g_size - 1);
        if (level < 0) {
            float d = imageLoad(depth_img, pix).r;
            zmin = ag_is_sky(d) ? 1e30 : d;
        } else {
            zmin = hiz_load(ivec2(cell), level);
        }
        if (max(d_in, d_out) < zmin) {
            // Wholly in front of the cell's nearest surface: skip it, look coarser.
            t = t_exit + eps;
            level = min(level + 1, pc.hiz_levels - 1);
        } else if (level < 0) {
            // hit_at's test on the depth already loaded (the ray is not wholly in front).
            if (min(d_in, d_out) <= zmin + pc.thickness_m && faces_ray(pix)) {
                float th = 0.5 * (t + t_exit);
                hit = s0 + delta * th;
                float dist = abs(g_dir.z) > 1e-3 ? (-1.0 / (k0 + dk * th) - origin.z) / g_dir.z
                                                 : th * t1 * len;
                frac = dist / pc.max_distance_m;
                return true;
            }
            // Behind the surface by more than the thickness (or it faces away): pass on.
            t = t_exit + eps;
        } else {
            // The ray may meet the cell's nearest surface in it: move to that depth (a ray
            // going deeper is in front of everything in the cell until then), look finer.
            if (dk < 0.0 && d_in < zmin) t = max(t, (1.0 / zmin - k0) / dk);
            level -= 1;
        }
    }
    return false;
#else
    vec3 end = origin + g_dir * len;
    // Homogeneous end points: k = 1/depth is linear in screen space.
    float k0 = 1.0 / -origin.z, k1 = 1.0 / -end.z;
    vec2 s0 = ag_project(origin, pc.tan_half, pc.size);
    vec2 s1 = ag_project(end, pc.tan_half, pc.size);
    // Clip the screen segment to the image (Liang-Barsky on the parameter): no steps are
    // spent outside, and k follows the clip because it is linear in screen space.
    vec2 delta = s1 - s0;
    float t1 = 1.0;
    for (int a = 0; a < 2; ++a) {
        if (delta[a] > 0.0) t1 = min(t1, (pc.size[a] - s0[a]) / delta[a]);
        else if (delta[a] < 0.0) t1 = min(t1, -s0[a] / delta[a]);
    }
    t1 = max(t1, 0.0);
    s1 = s0 + delta * t1;
    k1 = mix(k0, k1, t1);
    delta = s1 - s0;
    // A ray that moves less than a pixel on screen cannot be resolved.
    if (dot(delta, delta) < 1.0) return false;
    bool permute = abs(delta.x) < abs(delta.y);
    if (permute) {
        delta = delta.yx;
        s0 = s0.yx;
        s1 = s1.yx;
    }
    float step_dir = sign(delta.x);
    float inv_dx = step_dir / delta.x;
    vec2 dp = vec2(step_dir, delta.y * inv_dx) * g_stride;
    float dk = (k1 - k0) * inv_dx * g_stride;
    float dt = inv_dx * g_stride; // segment parameter per step
    float end_x = s1.x * step_dir;
    // The temporal path's per-ray offset (g_jitter steps back, in [0, 1)): the samples of
    // successive frames fall between each other's, so what one stride steps over another finds.
    vec2 p = s0 - dp * g_jitter;
    float k = k0 - dk * g_jitter, t = -dt * g_jitter;
    // The ray's depth where the previous step's span ended (half a step ahead, as in the
    // paper: each sample stands for the stretch of ray around it).
    float d_prev = -origin.z;
    // The steps only look for the hit; its refinement runs once, after the loop: llvmpipe
    // runs both sides of every branch in every step (masked), so a refinement inside the loop
    // would cost its loads at each step of every ray. For the same reason the steps test the
    // depth alone (one load); where a step meets it, the surface's facing is checked, and a
    // ray passing by a surface seen from behind goes on from that step: the hits of hit_at
    // at every step, at half the loads.
    bool found = false, left = false;
    int i = 0;
    float d_next = 0.0;
    while (!found && !left && i < g_max_steps) {
        for (; i < g_max_steps; ++i) {
            p += dp;
            k += dk;
            t += dt;
            d_next = 1.0 / max(k + 0.5 * dk, 1e-30);
            vec2 s = permute ? p.yx : p;
            left = p.x * step_dir > end_x || !on_screen(s);
            if (left || meets_depth(ivec2(s), min(d_prev, d_next), max(d_prev, d_next))) break;
            d_prev = d_next;
        }
        if (left || i >= g_max_steps) break;
        found = faces_ray(ivec2(permute ? p.yx : p));
        d_prev = d_next;
        ++i;
    }
    if (!found) return false;
    // The span the hitting sample tested reaches half a step either side of it.
    float lo = -0.5, hi = 0.5; // in steps, relative to this sample
    for (int r = 0; r < g_refine; ++r) {
        // The ray's depth over the half pixel either side of the sample, as a stride-1 step
        // sees it.
        float mid = 0.5 * (lo + hi), h_px = 0.5 / g_stride;
        vec2 sm = p + dp * mid;
        float da = 1.0 / (k + dk * (mid - h_px)), db = 1.0 / (k + dk * (mid + h_px));
        if (behind(ivec2(permute ? sm.yx : sm), max(da, db)))
            hi = mid;
        else
            lo = mid;
    }
    // The bisection ignores the thickness: if it ended behind something the ray passes (not
    // within thickness_m of it), the coarse sample's hit stands; so does it without bisection
    // (stride 1).
    float half_px = 0.5 / g_stride;
    vec2 sh = p + dp * hi;
    float ha = 1.0 / (k + dk * (hi - half_px)), hb = 1.0 / (k + dk * (hi + half_px));
    if (g_refine == 0 || !hit_at(ivec2(permute ? sh.yx : sh), min(ha, hb), max(ha, hb))) {
        hi = 0.0;
        sh = p;
    }
    hit = permute ? sh.yx : sh;
    // The distance travelled: from the hit's depth, or along the screen for a ray parallel to
    // it (its depth is constant, so screen and view space are linear).
    float th = (t + dt * hi) * t1;
    float dist = abs(g_dir.z) > 1e-3 ? (-1.0 / (k + dk * hi) - origin.z) / g_dir.z : th * len;
    frac = dist / pc.max_distance_m;
    return true;
#endif
}

void main() {
    g_size = imageSize(depth_img);
    g_max_steps = pc.max_steps;
    g_stride = pc.stride_px;
    g_refine = pc.refine_steps;
#if HALF_RES
    ivec2 qh = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(qh, imageSize(out_trace))) return;
    ivec2 rot = ivec2(0);
#if TEMPORAL
    if (ssr_temporal_now(TEMPORAL)) {
        rot = ssr_rotation(ag_frame.frame_index);
        g_max_steps = pc.t_max_steps;
        g_stride = pc.t_stride_px;
        g_refine = pc.t_refine_steps;
        g_jitter = ssr_jitter(qh, ag_frame.frame_index);
    }
    float dist = 0.0; // the hit distance, m (0: no hit)
#endif
    ivec2 q = min(2 * qh + rot, g_size - 1);
    vec4 refl = vec4(0.0, 0.0, 0.0, -1.0); // -1: no ray from here
#else
    ivec2 q = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(q, g_size)) return;
    vec4 c = imageLoad(color_img, q);
    vec4 refl = vec4(0.0);
#endif
    float depth = imageLoad(depth_img, q).r;
    vec3 n = imageLoad(normal_img, q).xyz;
    float nl = length(n);
#if HALF_RES
    vec4 src_geo = vec4(depth, n); // as loaded (n is normalized below)
#endif
#if HAS_MATERIAL
    float rough = imageLoad(material_img, q).r;
#else
    float rough = pc.roughness;
#endif
    rough = isnan(rough) ? 1.0 : rough;
    // The roughness fade: full reflection up to fade_start, none from cutoff on.
    float fade_r = 1.0 - clamp((rough - pc.fade_start) / (pc.cutoff - pc.fade_start), 0.0, 1.0);
    // Sky, a missing or broken normal and rough surfaces trace nothing.
    if (!ag_is_sky(depth) && nl > 0.5 && !isnan(nl) && nl < 2.0 && fade_r > 0.0) {
        vec3 origin = ag_view_position(vec2(q) + 0.5, depth, pc.tan_half, pc.size);
        vec3 v = normalize(origin);
        n /= nl;
        // A normal facing away from the camera (backward) reflects nothing visible.
        if (dot(n, v) < 0.0) {
            refl = vec4(0.0);
            g_dir = reflect(v, n);
            vec2 hit;
            float frac;
            if (trace(origin, hit, frac)) {
                // Edge fade: the distance of the hit to the nearest image border, as a
                // fraction of the image's half size (edge_fade 0: none).
                vec2 e = min(hit, pc.size - hit) / (0.5 * pc.size);
                float fade_e =
                    pc.edge_fade > 0.0 ? clamp(min(e.x, e.y) / pc.edge_fade, 0.0, 1.0) : 1.0;
                // Distance fade over the last fifth of max_distance_m.
                float fade_d = clamp((1.0 - frac) * 5.0, 0.0, 1.0);
                ivec2 h = clamp(ivec2(hit), ivec2(0), g_size - 1);
#if HALF_RES
                // The roughness fade is the full-resolution pixel's (the upsample's).
                refl = vec4(imageLoad(color_img, h).rgb, fade_e * fade_d);
#if TEMPORAL
                dist = frac * pc.max_distance_m;
#endif
#else
                refl = vec4(imageLoad(color_img, h).rgb, fade_e * fade_d * fade_r);
#endif
            }
        }
    }
#if HALF_RES
    refl = vec4(ag_sanitize(refl.rgb), isnan(refl.a) ? 0.0 : refl.a);
    imageStore(out_trace, qh, refl);
    imageStore(out_src, qh, src_geo);
#if TEMPORAL
    imageStore(out_dist, qh, vec4(isnan(dist) ? 0.0 : clamp(dist, 0.0, AG_HALF_MAX)));
#endif
#else
    refl = vec4(ag_sanitize(refl.rgb), isnan(refl.a) ? 0.0 : refl.a);
    // The composite is artistic: no Fresnel, no metallic tint, just intensity x confidence.
    vec3 outc = ag_sanitize(c.rgb + pc.intensity * refl.a * refl.rgb);
    imageStore(out_color, q, vec4(outc, c.a));
    imageStore(out_reflection, q, refl);
#endif
}
