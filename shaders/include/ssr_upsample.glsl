// ssr, resolution half: the (up to) four half-resolution rays around a full-resolution pixel,
// blended into its estimate (shaders/ssr_upsample.comp, shaders/ssr_temporal.comp). Each ray
// counts with bilinear weights times a geometric weight: the ray's source pixel must lie on
// this pixel's surface (its distance from the plane through this pixel, along this pixel's
// normal, within plane_tol of the depth) and face the same way (normal agreement to the 4th
// power). A ray from another surface never leaks across an edge; a pixel no ray of its
// surface reaches gets none. Where hits and misses meet, the weightier side wins (see below).
// The ray of block j was traced from pixel 2j + rot (rot: 0 for the single-frame path, the
// frame's rotation for the temporal one), so that pixel gets exactly its own ray.
// The idea is the usual half-resolution resolve (e.g. Stachowiak, "Stochastic Screen-Space
// Reflections", SIGGRAPH 2015), written for this node's single mirror ray.
// The including shader declares trace_img, src_img (each ray's source depth and normal, from
// the trace), with SSR_DIST dist_img (each ray's hit distance), and the push block pc
// (tan_half, size, plane_tol).
#ifndef AG_SSR_UPSAMPLE_GLSL
#define AG_SSR_UPSAMPLE_GLSL

struct SsrEstimate {
    vec4 refl;  // rgb radiance, a confidence (without the roughness fade); 0 where none
    float dist; // the hit distance (m) of the weightiest hitting ray (SSR_DIST); 0 without a hit
    vec4 lo, hi; // the range of the rays that count (rgba; misses as 0), for a history clamp
    bool any;    // some ray counts
};

// The 4 rays around the pixels of one block (j = base + (k & 1, k >> 1), clamped into the
// half-resolution image): what each traced and its source pixel's depth and normal.
struct SsrRays {
    ivec2 j[4];
    vec4 trace[4];
    vec4 geo[4]; // the source's depth and normal, as the trace read them
};

SsrRays ssr_rays(ivec2 base) {
    SsrRays r;
    ivec2 half_size = imageSize(trace_img);
    for (int k = 0; k < 4; ++k) {
        r.j[k] = clamp(base + ivec2(k & 1, k >> 1), ivec2(0), half_size - 1);
        r.trace[k] = imageLoad(trace_img, r.j[k]);
        r.geo[k] = imageLoad(src_img, r.j[k]);
    }
    return r;
}

// The estimate at pixel q from the rays of its block base = (q - rot) >> 1.
SsrEstimate ssr_blend(ivec2 q, ivec2 size, vec3 p, vec3 n, float depth, ivec2 rot,
                      SsrRays r) {
    SsrEstimate e;
    e.refl = vec4(0.0);
    e.dist = 0.0;
    e.lo = vec4(1e30);
    e.hi = vec4(-1e30);
    // & on a negative int (two's complement) still gives the parity.
    vec2 f = vec2((q - rot) & 1) * 0.5; // this pixel between its rays' sources 2j and 2j + 2
    vec4 sum = vec4(0.0); // over the rays that hit
    float wsum = 0.0, whit = 0.0, wbest = 0.0;
    ivec2 jbest = ivec2(0);
    for (int k = 0; k < 4; ++k) {
        ivec2 o = ivec2(k & 1, k >> 1);
        float wb = (o.x == 1 ? f.x : 1.0 - f.x) * (o.y == 1 ? f.y : 1.0 - f.y);
        ivec2 j = r.j[k];
        ivec2 src = min(2 * j + rot, size - 1);
        vec4 t = r.trace[k];
        float ds = r.geo[k].x;
        vec3 ns = r.geo[k].yzw;
        vec3 ps = ag_view_position(vec2(src) + 0.5, ds, pc.tan_half, pc.size);
        float plane = abs(dot(ps - p, n)) / (pc.plane_tol * depth);
        float wg = max(1.0 - plane, 0.0) * pow(max(dot(ns, n), 0.0), 4.0);
        // No ray from there (alpha -1), or no weight: the sample does not count.
        float w = (t.a >= 0.0 && !ag_is_sky(ds)) ? wb * wg : 0.0;
        wsum += w;
        if (w > 0.0) {
            e.lo = min(e.lo, t);
            e.hi = max(e.hi, t);
        }
        if (t.a > 0.0) {
            sum += w * t;
            whit += w;
            if (w > wbest) {
                wbest = w;
                jbest = j;
            }
        }
    }
    // At a reflected silhouette the rays around disagree: the pixel takes the side with the
    // larger weight (blending a hit with misses would dim the radiance and report a faint
    // hit where the mirror ray misses), and a hit only the hitting rays' radiance.
    if (wsum > 1e-4 && whit >= 0.5 * wsum) {
        e.refl = sum / whit;
#ifdef SSR_DIST
        // One ray's distance, not a blend: one load, and the reprojection follows one point.
        e.dist = imageLoad(dist_img, jbest).r;
#endif
    }
    e.any = wsum > 1e-4;
    return e;
}

// The estimate at pixel q, its rays loaded here (the temporal resolve: one pixel a lane).
SsrEstimate ssr_upsample(ivec2 q, ivec2 size, vec3 p, vec3 n, float depth, ivec2 rot) {
    return ssr_blend(q, size, p, n, depth, rot, ssr_rays((q - rot) >> 1));
}

#endif
