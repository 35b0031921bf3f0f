// The texture look-ups of OpenColorIO's generated GLSL (passes/ocio_shader.cpp), on one
// storage buffer instead of sampler1D/sampler3D objects: the graph has 2D images only, and
// a buffer read at an exact address is cheaper on lavapipe than a filtered tap. Every
// texture's texels lie in `ocio_luts` one after another (fp32; 1 float a texel for a red
// texture, 3 for RGB), and each look-up does what an OpenGL sampler with CLAMP_TO_EDGE does
// (OCIO's own GL helper sets it): texel i covers [i, i + 1) / n, linear filtering weighs the
// two (eight) texels around u n - 1/2, nearest takes the one u lies in, and a texel reads
// as vec4(r, 0, 0, 1) or vec4(rgb, 1).
#ifndef AG_OCIO_TEXTURES_GLSL
#define AG_OCIO_TEXTURES_GLSL

layout(std430, binding = 2) readonly buffer OcioLuts { float ocio_luts[]; };

vec4 ag_ocio_texel(int base, int channels, int i) {
    if (channels == 1) return vec4(ocio_luts[base + i], 0.0, 0.0, 1.0);
    int k = base + 3 * i;
    return vec4(ocio_luts[k], ocio_luts[k + 1], ocio_luts[k + 2], 1.0);
}

// The texel index u falls in, clamped to the edge. The clamp is on integers: a NaN or huge
// u converts to some integer, and the clamp keeps every read inside the texture.
int ag_ocio_nearest(float u, int n) { return clamp(int(floor(u * float(n))), 0, n - 1); }

vec4 ag_ocio_tex1d(float u, int base, int width, int channels, bool linear) {
    if (!linear) return ag_ocio_texel(base, channels, ag_ocio_nearest(u, width));
    float x = u * float(width) - 0.5, x0 = floor(x);
    int i0 = int(x0);
    vec4 a = ag_ocio_texel(base, channels, clamp(i0, 0, width - 1));
    vec4 b = ag_ocio_texel(base, channels, clamp(i0 + 1, 0, width - 1));
    return mix(a, b, x - x0);
}

int ag_ocio_index3d(ivec3 i, int n) {
    i = clamp(i, ivec3(0), ivec3(n - 1));
    return i.x + n * (i.y + n * i.z); // x fastest, as glTexImage3D lays texels out
}

vec4 ag_ocio_tex3d(vec3 u, int base, int n, bool linear) {
    if (!linear) {
        ivec3 i = ivec3(ag_ocio_nearest(u.x, n), ag_ocio_nearest(u.y, n), ag_ocio_nearest(u.z, n));
        return ag_ocio_texel(base, 3, ag_ocio_index3d(i, n));
    }
    vec3 x = u * float(n) - 0.5, x0 = floor(x), f = x - x0;
    ivec3 i = ivec3(x0);
    vec4 c000 = ag_ocio_texel(base, 3, ag_ocio_index3d(i, n));
    vec4 c100 = ag_ocio_texel(base, 3, ag_ocio_index3d(i + ivec3(1, 0, 0), n));
    vec4 c010 = ag_ocio_texel(base, 3, ag_ocio_index3d(i + ivec3(0, 1, 0), n));
    vec4 c110 = ag_ocio_texel(base, 3, ag_ocio_index3d(i + ivec3(1, 1, 0), n));
    vec4 c001 = ag_ocio_texel(base, 3, ag_ocio_index3d(i + ivec3(0, 0, 1), n));
    vec4 c101 = ag_ocio_texel(base, 3, ag_ocio_index3d(i + ivec3(1, 0, 1), n));
    vec4 c011 = ag_ocio_texel(base, 3, ag_ocio_index3d(i + ivec3(0, 1, 1), n));
    vec4 c111 = ag_ocio_texel(base, 3, ag_ocio_index3d(i + ivec3(1, 1, 1), n));
    vec4 c00 = mix(c000, c100, f.x), c10 = mix(c010, c110, f.x);
    vec4 c01 = mix(c001, c101, f.x), c11 = mix(c011, c111, f.x);
    return mix(mix(c00, c10, f.y), mix(c01, c11, f.y), f.z);
}

#endif
