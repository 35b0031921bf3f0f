#version 460
// depth_of_field: the signed circle of confusion (debug output `coc`), full resolution.
#extension GL_GOOGLE_include_directive : require
#include "dof.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0, AG_FMT_depth_img) uniform readonly image2D depth_img;
layout(binding = 1, AG_FMT_coc_img) uniform writeonly image2D coc_img;
layout(push_constant) uniform Push {
    float scale, inv_focus, max_coc;
} pc;

void main() {
    ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    if (ag_outside(p, imageSize(coc_img))) return;
    float c = ag_dof_coc(imageLoad(depth_img, p).r, pc.scale, pc.inv_focus, pc.max_coc);
    imageStore(coc_img, p, vec4(c, 0.0, 0.0, 0.0));
}
