#version 460
// afterglow-view's vectorscope (samples/viewer/scopes.h): the display-encoded colour's
// chroma, Cb = (B' - Y') / 1.8556 and Cr = (R' - Y') / 1.5748 with Rec. 709 luma
// (ITU-R BT.709-6), each in [-0.5, 0.5], counted on a 128 x 128 grid (Cb across, Cr up) at
// 512 + 3 * 256 * 128 + row * 128 + column.
layout(local_size_x = 16, local_size_y = 16) in;
layout(binding = 0) uniform sampler2D src;
layout(std430, binding = 1) buffer Scopes { uint counts[]; } scopes;

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    const ivec2 size = textureSize(src, 0);
    if (any(greaterThanEqual(p, size))) return;
    const vec3 d = clamp(texelFetch(src, p, 0).rgb, 0.0, 1.0);
    const float y = dot(d, vec3(0.2126, 0.7152, 0.0722));
    const vec2 c = vec2((d.b - y) / 1.8556, (d.r - y) / 1.5748);
    const uvec2 cell = uvec2(clamp((c + 0.5) * 128.0, 0.0, 127.0));
    atomicAdd(scopes.counts[512u + 3u * 256u * 128u + (127u - cell.y) * 128u + cell.x], 1u);
}
