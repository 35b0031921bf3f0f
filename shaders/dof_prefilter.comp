#version 460
// depth_of_field: half resolution colour and CoC. rgb: the mean of the 2x2 block (clipped
// at the image's edge at odd sizes); a: the signed CoC of the block's foremost pixel, so a
// block a sharp foreground object reaches counts as that object: the far-field gather then
// leaves it out, and no foreground colour leaks into the blurred background behind it.
#extension GL_GOOGLE_include_directive : require
#include "dof.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_color_img) uniform readonly image2D color_img;
layout(binding = 1, AG_FMT_depth_img) uniform readonly image2D depth_img;
layout(binding = 2, AG_FMT_half_img) uniform writeonly image2D half_img;
layout(push_constant) uniform Push {
    float scale, inv_focus, max_coc;
} pc;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(p, imageSize(half_img))) return;
    ivec2 size = imageSize(color_img);
    vec3 sum = vec3(0.0);
    float n = 0.0, nearest = 0.0;
    bool first = true;
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
            ivec2 q = 2 * p + ivec2(i, j);
            if (ag_outside(q, size)) continue;
            sum += imageLoad(color_img, q).rgb;
            n += 1.0;
            float d = imageLoad(depth_img, q).r;
            // The sky sorts behind everything (NaN included).
            float key = ag_is_sky(d) ? 3.0e38 : d;
            if (first || key < nearest) {
                nearest = key;
                first = false;
            }
        }
    float coc = ag_dof_coc(nearest >= 3.0e38 ? 1e10 : nearest, pc.scale, pc.inv_focus,
                           pc.max_coc);
    imageStore(half_img, p, vec4(sum / n, coc));
}
