#version 460
// ssr, resolution half: the half-resolution rays (shaders/ssr.comp with HALF_RES, one per
// 2x2 block, traced from the block's top-left pixel) back at full resolution, then the
// composite (an invocation a 2x2 block): shaders/include/ssr_upsample.glsl blends the rays
// around each pixel (depth and normal aware); a pixel on an even row and column is its own
// ray's source and gets exactly that ray.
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
layout(binding = 7, AG_FMT_src_img) uniform readonly image2D src_img;
layout(push_constant) uniform Push {
    vec2 tan_half;
    vec2 size;
    float roughness;
    float fade_start;
    float cutoff;
    float intensity;
    float plane_tol;
} pc;

#include "ssr_upsample.glsl"

// One invocation a 2x2 block of full-resolution pixels: all four blend the same 4 rays
// (those of blocks j .. j + (1, 1)), so they are loaded once, not once a pixel.
void main() {
    ivec2 j = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(j, imageSize(trace_img))) return;
    ivec2 size = imageSize(out_color);
    SsrRays rays = ssr_rays(j);
    for (int b = 0; b < 4; ++b) {
        ivec2 q = 2 * j + ivec2(b & 1, b >> 1);
        if (ag_outside(q, size)) continue; // the last block of an odd size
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
        float fade_r =
            1.0 - clamp((rough - pc.fade_start) / (pc.cutoff - pc.fade_start), 0.0, 1.0);
        vec4 refl = vec4(0.0);
        // The same pixels the full-resolution trace skips get nothing.
        if (!ag_is_sky(depth) && nl > 0.5 && !isnan(nl) && nl < 2.0 && fade_r > 0.0) {
            n /= nl;
            vec3 p = ag_view_position(vec2(q) + 0.5, depth, pc.tan_half, pc.size);
            refl = ssr_blend(q, size, p, n, depth, ivec2(0), rays).refl;
            refl.a *= fade_r;
        }
        refl = vec4(ag_sanitize(refl.rgb), isnan(refl.a) ? 0.0 : clamp(refl.a, 0.0, 1.0));
        // The composite is artistic: no Fresnel, no metallic tint, just intensity x
        // confidence.
        vec3 outc = ag_sanitize(c.rgb + pc.intensity * refl.a * refl.rgb);
        imageStore(out_color, q, vec4(outc, c.a));
        imageStore(out_reflection, q, refl);
    }
}
