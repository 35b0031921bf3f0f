#version 460
// depth_of_field (blend): the lecture's fast method. Three blurred copies of the frame (half
// resolution, Gaussians standing in for CoC discs of diameter max_coc / 4, / 2 and 1) and
// the sharp input are blended by the pixel's own |CoC|, between the two neighbouring
// images with the weights that give the blend the disc's variance (a mixture's variance is
// the weighted sum of its parts'). Every copy holds the whole frame, so sharp foreground
// does bleed into blurred background: the gather method's job.
#extension GL_GOOGLE_include_directive : require
#include "dof.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_color_img) uniform readonly image2D color_img;
layout(binding = 1, AG_FMT_depth_img) uniform readonly image2D depth_img;
layout(binding = 2, AG_FMT_blur1_img) uniform readonly image2D blur1_img;
layout(binding = 3, AG_FMT_blur2_img) uniform readonly image2D blur2_img;
layout(binding = 4, AG_FMT_blur3_img) uniform readonly image2D blur3_img;
layout(binding = 5, AG_FMT_out_img) uniform writeonly image2D out_img;
layout(push_constant) uniform Push {
    float scale, inv_focus, max_coc;
} pc;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(p, imageSize(out_img))) return;
    vec4 sharp = imageLoad(color_img, p);
    float c = abs(ag_dof_coc(imageLoad(depth_img, p).r, pc.scale, pc.inv_focus, pc.max_coc));
    if (!(c > 0.0)) {
        imageStore(out_img, p, sharp);
        return;
    }
    ivec2 hsize = imageSize(blur1_img);
    vec2 h = (vec2(p) + 0.5) * 0.5 - 0.5;
    ivec2 i0 = ivec2(floor(h));
    vec2 f = h - vec2(i0);
    vec3 b[4];
    b[0] = sharp.rgb;
    b[1] = b[2] = b[3] = vec3(0.0);
    for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 2; ++i) {
            ivec2 q = clamp(i0 + ivec2(i, j), ivec2(0), hsize - 1);
            float w = (i == 0 ? 1.0 - f.x : f.x) * (j == 0 ? 1.0 - f.y : f.y);
            b[1] += w * imageLoad(blur1_img, q).rgb;
            b[2] += w * imageLoad(blur2_img, q).rgb;
            b[3] += w * imageLoad(blur3_img, q).rgb;
        }
    // Per-axis variances: the disc's c^2 / 16; copy k's (max_coc / 2^(3-k))^2 / 16, but at
    // least 0.75 px^2 (their 2x2 box and the bilinear upsample).
    float v = c * c / 16.0;
    float var[4];
    var[0] = 0.0;
    for (int k = 1; k <= 3; ++k) {
        float d = pc.max_coc / float(1 << (3 - k));
        var[k] = max(max(d * d / 16.0, 0.75), var[k - 1] + 1e-6);
    }
    vec3 rgb = b[3];
    for (int k = 1; k <= 3; ++k)
        if (v <= var[k]) {
            rgb = mix(b[k - 1], b[k], (v - var[k - 1]) / (var[k] - var[k - 1]));
            break;
        }
    imageStore(out_img, p, vec4(rgb, sharp.a));
}
