#version 460
#extension GL_GOOGLE_include_directive : require
// G-buffer shading, in view space: direct light from punctual lights (Cook-Torrance GGX
// specular with Smith-Schlick visibility and Schlick Fresnel, Lambert diffuse; Karis 2013,
// "Real Shading in Unreal Engine 4"), no shadows, plus ambient·albedo and emissive.
// Lights are stored in world space and moved into view space here, with the frame's
// view matrix (frame constants), so the camera can move without a rebuild.
#define AG_FRAME_BINDING 4
#include "frame.glsl"
#ifndef LIGHT_COUNT
#define LIGHT_COUNT 1
#endif

layout(location = 0) in vec3 view_position;
layout(location = 1) in vec3 view_normal;
layout(location = 2) in vec2 uv;
layout(location = 3) flat in uint material;
layout(location = 4) flat in vec4 base_color; // the material (gbuffer.vert)
layout(location = 5) flat in vec4 emissive;
layout(location = 6) flat in vec2 metal_rough;
layout(location = 7) in vec4 clip_now; // unjittered (gbuffer.vert)
layout(location = 8) in vec4 clip_before;
#ifdef MATERIAL_TEXTURES
layout(location = 9) in vec4 view_tangent; // xyz view space, w the bitangent's sign
layout(location = 10) in vec2 uv1;
#include "material_textures.glsl"
#endif

struct Light {
    vec4 position_type;
    vec4 direction;
    vec4 color;
    vec4 cone;
};
layout(std430, binding = 3) readonly buffer Lights { Light lights[]; };

#ifdef OUT_COLOR
layout(location = OUT_COLOR) out vec4 out_color;
#endif
#ifdef OUT_DEPTH
layout(location = OUT_DEPTH) out float out_depth;
#endif
#ifdef OUT_NORMAL
layout(location = OUT_NORMAL) out vec4 out_normal;
#endif
#ifdef OUT_MATERIAL
layout(location = OUT_MATERIAL) out vec4 out_material;
#endif
#ifdef OUT_MOTION
layout(location = OUT_MOTION) out vec4 out_motion;
layout(push_constant) uniform Push {
    mat4 clip;
    vec2 size;
} pc;
#endif

const float PI = 3.14159265358979;

void main() {
    vec3 n = normalize(view_normal);
    vec3 v = normalize(-view_position);
    bool flipped = dot(n, v) < 0.0;
    if (flipped) n = -n; // two-sided: face the camera
    vec4 base = base_color;
    vec2 mr = metal_rough;
    vec3 emit = emissive.rgb;
    float occlusion = 1.0; // the material's, on the ambient term only
#ifdef MATERIAL_TEXTURES
    ag_apply_textures(material, uv, uv1, view_tangent, flipped, base, mr, emit, occlusion, n);
#endif
    vec3 albedo = base.rgb;
    float metallic = clamp(mr.x, 0.0, 1.0);
    float rough = clamp(mr.y, 0.045, 1.0);
    float a2 = rough * rough * rough * rough;
    vec3 f0 = mix(vec3(0.04), albedo, metallic);

    vec3 color = emit;
    for (int i = 0; i < LIGHT_COUNT; ++i) {
        Light l = lights[i];
        float type = l.position_type.w;
        l.position_type.xyz = (ag_frame.view_from_world * vec4(l.position_type.xyz, 1.0)).xyz;
        l.direction.xyz = mat3(ag_frame.view_from_world) * l.direction.xyz;
        if (type > 2.5) { // ambient
            color += l.color.rgb * albedo * (1.0 - 0.5 * metallic) * occlusion;
            continue;
        }
        vec3 to_light;
        float attenuation = 1.0;
        if (type < 0.5) {
            to_light = -l.direction.xyz;
        } else {
            vec3 d = l.position_type.xyz - view_position;
            float dist2 = max(dot(d, d), 1e-4);
            to_light = d * inversesqrt(dist2);
            attenuation = 1.0 / dist2; // candela → irradiance at distance
            if (l.direction.w > 0.0) {
                float x = dist2 / (l.direction.w * l.direction.w);
                attenuation *= clamp(1.0 - x * x, 0.0, 1.0);
            }
            if (type > 1.5) {
                float cd = dot(-to_light, l.direction.xyz);
                attenuation *= clamp((cd - l.cone.y) / max(l.cone.x - l.cone.y, 1e-4), 0.0, 1.0);
            }
        }
        float ndl = dot(n, to_light);
        if (ndl <= 0.0) continue;
        vec3 h = normalize(to_light + v);
        float ndh = max(dot(n, h), 0.0), ndv = max(dot(n, v), 1e-4), vdh = max(dot(v, h), 0.0);
        // Small integer powers as products: pow() is exp2(log2()) per lane on lavapipe.
        float q = ndh * ndh * (a2 - 1.0) + 1.0;
        float d = a2 / (PI * q * q);
        float k = (rough + 1.0) * (rough + 1.0) / 8.0;
        float vis = 1.0 / ((ndl * (1.0 - k) + k) * (ndv * (1.0 - k) + k) * 4.0);
        float s = 1.0 - vdh, s2 = s * s;
        vec3 f = f0 + (1.0 - f0) * (s2 * s2 * s);
        vec3 diffuse = (1.0 - f) * (1.0 - metallic) * albedo / PI;
        color += (diffuse + d * vis * f) * l.color.rgb * attenuation * ndl;
    }
#ifdef OUT_COLOR
    out_color = vec4(min(color, vec3(65504.0)), 1.0);
#endif
#ifdef OUT_DEPTH
    out_depth = -view_position.z;
#endif
#ifdef OUT_NORMAL
    out_normal = vec4(n, 1.0);
#endif
#ifdef OUT_MATERIAL
    out_material = vec4(rough, metallic, 0.0, 1.0);
#endif
#ifdef OUT_MOTION
    // docs/scene-input.md: this pixel + motion = where the surface was the frame before, in
    // pixels; none (w = 0) where it lay behind the previous camera. Both ends come from the
    // interpolated clip positions, not gl_FragCoord, so jitter does not enter.
    out_motion = vec4(0);
    if (clip_before.w > 0.0) {
        vec2 ndc_offset = clip_before.xy / clip_before.w - clip_now.xy / clip_now.w;
        out_motion = vec4(ndc_offset * 0.5 * pc.size, 0.0, 1.0);
    }
#endif
}
