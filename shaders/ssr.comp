#version 460
// Screen-space reflections: one mirror ray per pixel, traced against the depth buffer.
//   MARCHER=0 (linear): the lecture's march - origin from depth, direction from the normal,
//             equal steps along the view-space ray (one pixel's footprint at the origin times
//             the stride) until the depth buffer is closer than the ray.
//   MARCHER=1 (dda):    the perspective-correct DDA of McGuire & Mara 2014 ("Efficient GPU
//             Screen-Space Ray Tracing", JCGT 3(4)): the ray's end points are projected and
//             the line between them is walked stride pixels at a time along its major axis,
//             with 1/depth interpolated linearly in screen space (exact under perspective).
// A hit needs the ray's depth span over a step to overlap [scene depth, scene depth +
// thickness_m] at a non-sky pixel whose surface faces the ray. With stride > 1 the step
// that hit is refined by bisection. The hit pixel's colour is the reflected radiance; its
// confidence is faded near the screen edge, near max_distance_m and with roughness.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "view.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_0) uniform readonly image2D color_img;
layout(binding = 1, AG_FMT_1) uniform readonly image2D depth_img;
layout(binding = 2, AG_FMT_2) uniform readonly image2D normal_img;
layout(binding = 3, AG_FMT_3) uniform writeonly image2D out_color;
layout(binding = 4, AG_FMT_4) uniform writeonly image2D out_reflection;
#if HAS_MATERIAL
layout(binding = 5, AG_FMT_5) uniform readonly image2D material_img;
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
} pc;

ivec2 g_size;
vec3 g_dir; // the reflected ray, view space, unit

// Does the ray, whose depth spans [a, b] while it crosses pixel q, hit the surface there?
// Sky never is hit; a surface facing away from the ray (seen from behind) is passed by.
bool hit_at(ivec2 q, float a, float b) {
    float d = imageLoad(depth_img, q).r;
    if (ag_is_sky(d)) return false;
    if (b < d || a > d + pc.thickness_m) return false;
    vec3 n = imageLoad(normal_img, q).xyz;
    return dot(n, g_dir) < 0.0;
}

// Bisection's test: is the ray (deepest at b over the pixel) behind the surface at q? Unlike
// hit_at it ignores the thickness, so it changes once along the step that hit and the
// bisection converges on the crossing.
bool behind(ivec2 q, float b) {
    float d = imageLoad(depth_img, q).r;
    return !ag_is_sky(d) && b >= d;
}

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
    float step_m = max(pc.stride_px * 2.0 * pc.tan_half.y * -origin.z / pc.size.y, 1e-6);
    int n = min(pc.max_steps, int(ceil(len / step_m)));
    float t_prev = 0.0;
    for (int i = 1; i <= n; ++i) {
        float t = min(float(i) * step_m, len);
        vec3 p = origin + g_dir * t;
        vec2 s = ag_project(p, pc.tan_half, pc.size);
        if (!on_screen(s)) return false;
        float d = -p.z, d_prev = -(origin.z + g_dir.z * t_prev);
        if (hit_at(ivec2(s), min(d, d_prev), max(d, d_prev))) {
            // Bisect between the last miss and this hit.
            float lo = t_prev, hi = t;
            for (int k = 0; k < pc.refine_steps; ++k) {
                // The ray's depth over a stride-1 step's footprint before the sample.
                float mid = 0.5 * (lo + hi);
                vec3 pm = origin + g_dir * mid;
                float da = -(pm.z - g_dir.z * step_m / pc.stride_px), db = -pm.z;
                if (behind(ivec2(ag_project(pm, pc.tan_half, pc.size)), max(da, db)))
                    hi = mid;
                else
                    lo = mid;
            }
            // The bisection ignores the thickness: if it ended behind something the ray
            // passes (not within thickness_m of it), the coarse sample's hit stands.
            vec3 ph = origin + g_dir * hi;
            float ha = -(ph.z - g_dir.z * step_m / pc.stride_px), hb = -ph.z;
            if (!hit_at(ivec2(ag_project(ph, pc.tan_half, pc.size)), min(ha, hb), max(ha, hb)))
                hi = t;
            hit = ag_project(origin + g_dir * hi, pc.tan_half, pc.size);
            frac = hi / pc.max_distance_m;
            return true;
        }
        t_prev = t;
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
    vec2 dp = vec2(step_dir, delta.y * inv_dx) * pc.stride_px;
    float dk = (k1 - k0) * inv_dx * pc.stride_px;
    float dt = inv_dx * pc.stride_px; // segment parameter per step
    float end_x = s1.x * step_dir;
    vec2 p = s0;
    float k = k0, t = 0.0;
    // The ray's depth where the previous step's span ended (half a step ahead, as in the
    // paper: each sample stands for the stretch of ray around it).
    float d_prev = -origin.z;
    for (int i = 0; i < pc.max_steps; ++i) {
        p += dp;
        k += dk;
        t += dt;
        if (p.x * step_dir > end_x) return false;
        float d_next = 1.0 / max(k + 0.5 * dk, 1e-30);
        vec2 s = permute ? p.yx : p;
        if (!on_screen(s)) return false;
        if (hit_at(ivec2(s), min(d_prev, d_next), max(d_prev, d_next))) {
            // The span this sample tested reaches half a step either side of it.
            float lo = -0.5, hi = 0.5; // in steps, relative to this sample
            for (int r = 0; r < pc.refine_steps; ++r) {
                // The ray's depth over the half pixel either side of the sample, as a
                // stride-1 step sees it.
                float mid = 0.5 * (lo + hi), h_px = 0.5 / pc.stride_px;
                vec2 sm = p + dp * mid;
                float da = 1.0 / (k + dk * (mid - h_px)), db = 1.0 / (k + dk * (mid + h_px));
                if (behind(ivec2(permute ? sm.yx : sm), max(da, db)))
                    hi = mid;
                else
                    lo = mid;
            }
            // The bisection ignores the thickness: if it ended behind something the ray
            // passes (not within thickness_m of it), the coarse sample's hit stands; so
            // does it without bisection (stride 1).
            float half_px = 0.5 / pc.stride_px;
            vec2 sh = p + dp * hi;
            float ha = 1.0 / (k + dk * (hi - half_px)), hb = 1.0 / (k + dk * (hi + half_px));
            if (pc.refine_steps == 0 ||
                !hit_at(ivec2(permute ? sh.yx : sh), min(ha, hb), max(ha, hb))) {
                hi = 0.0;
                sh = p;
            }
            hit = permute ? sh.yx : sh;
            // The distance travelled: from the hit's depth, or along the screen for a ray
            // parallel to it (its depth is constant, so screen and view space are linear).
            float th = (t + dt * hi) * t1;
            float dist = abs(g_dir.z) > 1e-3 ? (-1.0 / (k + dk * hi) - origin.z) / g_dir.z
                                             : th * len;
            frac = dist / pc.max_distance_m;
            return true;
        }
        d_prev = d_next;
    }
    return false;
#endif
}

void main() {
    ivec2 q = ivec2(gl_GlobalInvocationID.xy);
    g_size = imageSize(out_color);
    if (ag_outside(q, g_size)) return;
    vec4 c = imageLoad(color_img, q);
    vec4 refl = vec4(0.0);
    float depth = imageLoad(depth_img, q).r;
    vec3 n = imageLoad(normal_img, q).xyz;
    float nl = length(n);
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
                refl = vec4(imageLoad(color_img, h).rgb, fade_e * fade_d * fade_r);
            }
        }
    }
    refl = vec4(ag_sanitize(refl.rgb), isnan(refl.a) ? 0.0 : refl.a);
    // The composite is artistic: no Fresnel, no metallic tint, just intensity x confidence.
    vec3 outc = ag_sanitize(c.rgb + pc.intensity * refl.a * refl.rgb);
    imageStore(out_color, q, vec4(outc, c.a));
    imageStore(out_reflection, q, refl);
}
