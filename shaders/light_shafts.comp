#version 460
// Light shafts, step 2: the screen-space radial gather of Mitchell ("Volumetric Light
// Scattering as a Post-Process", GPU Gems 3 ch. 13): from each pixel, `samples` taps of the
// occlusion mask along the line towards the sun's projected position, covering `density`
// of the way, the tap i of n weighted decay^(i/n). Normalised by the weights, the sum is
// the share of the line that sees the sky: an estimate of how much of the view ray's
// medium the sun lights (a shadow ray from a point on the view ray projects onto that
// line). The result: sun illuminance x weight x Henyey-Greenstein phase of the pixel's ray
// x that share, faded to 0 as the sun leaves the frame (gone half a frame outside) or
// nears 90 degrees off the view axis, and 0 when it is behind the camera. a: the mask's
// guide depth, passed on to the upsample.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "view.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0) uniform sampler2D mask;
#define AG_FRAME_BINDING 1
#define AG_FRAME_UNIFORM
#include "frame.glsl"
layout(binding = 2, AG_FMT_shafts) uniform writeonly image2D shafts;
layout(push_constant) uniform Push {
    vec4 sun;     // rgb: illuminance x weight; w: HG asymmetry g
    vec4 sun_dir; // xyz: towards the sun, world; w: density
    vec2 tan_half;
    float decay;
    int samples;
} pc;

void main() {
    ivec2 q = ivec2(gl_GlobalInvocationID.xy);
    ivec2 size = imageSize(shafts);
    if (ag_outside(q, size)) return;
    float guide = texelFetch(mask, q, 0).a;
    // The sun in view space (the pose's rotation; normalised, so a scaled pose works).
    vec3 s = normalize(mat3(ag_frame.view_from_world) * pc.sun_dir.xyz);
    // Behind the camera or beside it: no projected position (-s.z is the cosine to the axis).
    float facing = smoothstep(0.0, 0.1, -s.z);
    vec3 result = vec3(0.0);
    if (facing > 0.0) {
        vec2 light = ag_project(s, pc.tan_half, vec2(1.0)); // uv, row 0 at the top
        vec2 outside = max(max(-light, light - 1.0), vec2(0.0));
        float fade = facing * clamp(1.0 - 2.0 * max(outside.x, outside.y), 0.0, 1.0);
        if (fade > 0.0) {
            vec2 uv = (vec2(q) + 0.5) / vec2(size);
            vec2 step_uv = (light - uv) * pc.sun_dir.w / float(pc.samples);
            float n = float(pc.samples), lit = 0.0, total = 0.0;
            for (int i = 1; i <= pc.samples; ++i) {
                float w = pow(pc.decay, float(i) / n);
                lit += w * texture(mask, uv + step_uv * float(i)).r;
                total += w;
            }
            vec2 ndc = uv * 2.0 - 1.0;
            vec3 v = normalize(vec3(ndc.x * pc.tan_half.x, -ndc.y * pc.tan_half.y, -1.0));
            float g = pc.sun.w;
            float k = 1.0 + g * g - 2.0 * g * dot(v, s);
            float phase = (1.0 - g * g) / (4.0 * 3.14159265 * k * sqrt(k));
            result = min(pc.sun.rgb * (phase * fade * lit / total), vec3(AG_HALF_MAX));
        }
    }
    imageStore(shafts, q, vec4(result, guide));
}
