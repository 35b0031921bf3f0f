#version 460
// afterglow-view's luminance histogram (samples/viewer/scopes.h): of the shown image, its
// display-encoded values decoded with the sRGB curve (IEC 61966-2-1) back to linear light,
// luminance with the Rec. 709 weights. Two 256-bin counts: linear Y over [0, 1] (clamped),
// and log2(Y / 0.18) over [-12, +4] EV (16 bins a stop; black and darker go in bin 0,
// brighter than +4 in bin 255).
layout(local_size_x = 16, local_size_y = 16) in;
layout(binding = 0) uniform sampler2D src;
layout(std430, binding = 1) buffer Scopes { uint counts[]; } scopes;

float srgb_to_linear(float v) {
    return v <= 0.04045 ? v / 12.92 : pow((v + 0.055) / 1.055, 2.4);
}

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    const ivec2 size = textureSize(src, 0);
    if (any(greaterThanEqual(p, size))) return;
    const vec3 d = clamp(texelFetch(src, p, 0).rgb, 0.0, 1.0);
    const vec3 l = vec3(srgb_to_linear(d.r), srgb_to_linear(d.g), srgb_to_linear(d.b));
    const float y = dot(l, vec3(0.2126, 0.7152, 0.0722));
    atomicAdd(scopes.counts[min(uint(y * 256.0), 255u)], 1u);
    const float ev = y > 0.0 ? log2(y / 0.18) : -1e9;
    atomicAdd(scopes.counts[256u + uint(clamp((ev + 12.0) * 16.0, 0.0, 255.0))], 1u);
}
