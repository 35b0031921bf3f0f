// glTF material textures for the G-buffer (gbuffer.frag, built with MATERIAL_TEXTURES):
// base colour, metallic-roughness, emissive, normal and occlusion, each through its glTF
// sampler and KHR_texture_transform, on TEXCOORD_0 or _1. Alpha MASK discards.
//
// The textures are not Vulkan images: every level of every texture lies in one storage
// buffer of RGBA fp16 texels (passes/gbuffer_textures.cpp), sampled here by the Vulkan
// rules (spec chapter "Texel Filtering", "Level-of-Detail Operation"), so each texture keeps
// its own wrap and filter modes with one descriptor set, and the CPU ray tracer
// (tests/support/raytracer.cpp) can follow the same rule to the texel:
//   lambda = log2(max(|duv/dx * size|, |duv/dy * size|)) from the screen derivatives;
//   lambda <= 0: the magnification filter on level 0; otherwise the minification filter on
//   level 0 (no mipmaps), level ceil(lambda + 0.5) - 1 (MIPMAP_NEAREST), or between floor
//   and floor + 1 (MIPMAP_LINEAR), clamped to the last level;
//   linear: the four texels around uv * size - 0.5, nearest: the one at floor(uv * size);
//   texel indices wrapped per axis (repeat, clamp to edge, mirrored repeat).

struct TexSlot {
    vec4 row0; // uv' = (dot(row0.xy, uv) + row0.z, dot(row1.xy, uv) + row1.z)
    vec4 row1; // row0.w: the TEXCOORD set (0, 1); row1.w: the texture (-1: none)
};
struct MaterialTextures {
    TexSlot slot[5];  // base colour, metallic-roughness, emissive, normal, occlusion
    vec4 params;      // normal scale, occlusion strength, alpha cutoff, alpha mode (1: MASK)
};
layout(std430, binding = 7) readonly buffer MaterialTextureTable {
    MaterialTextures material_textures[];
};
struct TextureInfo {
    uvec4 info;           // width, height, levels, sampler bits (below)
    uvec4 mip_offset[4];  // first texel of level l in `texels`, l < 16
};
layout(std430, binding = 8) readonly buffer TextureTable { TextureInfo textures[]; };
layout(std430, binding = 9) readonly buffer Texels { uvec2 texels[]; }; // RGBA fp16

// Sampler bits: wrap s (0-1) and t (2-3): 0 repeat, 1 clamp, 2 mirrored repeat; 4: linear
// magnification, 5: linear minification, 6: mipmaps, 7: linear between levels.
int ag_wrap(int i, int n, uint mode) {
    if (mode == 1u) return clamp(i, 0, n - 1);
    if (mode == 2u) {
        int m = int(mod(float(i), float(2 * n))); // exact: both well below 2^24
        return m < n ? m : 2 * n - 1 - m;
    }
    return int(mod(float(i), float(n)));
}

vec4 ag_texel(TextureInfo t, uint level, ivec2 size, ivec2 p) {
    p = ivec2(ag_wrap(p.x, size.x, t.info.w & 3u), ag_wrap(p.y, size.y, (t.info.w >> 2) & 3u));
    uvec2 h = texels[t.mip_offset[level >> 2][level & 3u] + uint(p.y * size.x + p.x)];
    return vec4(unpackHalf2x16(h.x), unpackHalf2x16(h.y));
}

vec4 ag_sample_level(TextureInfo t, uint level, vec2 uv, bool linear) {
    ivec2 size = max(ivec2(t.info.xy) >> int(level), ivec2(1));
    vec2 x = uv * vec2(size);
    if (!linear) return ag_texel(t, level, size, ivec2(floor(x)));
    x -= 0.5;
    ivec2 i = ivec2(floor(x));
    vec2 f = x - floor(x);
    return mix(mix(ag_texel(t, level, size, i), ag_texel(t, level, size, i + ivec2(1, 0)), f.x),
               mix(ag_texel(t, level, size, i + ivec2(0, 1)), ag_texel(t, level, size, i + 1), f.x),
               f.y);
}

vec4 ag_sample(uint index, vec2 uv, vec2 dx, vec2 dy) {
    TextureInfo t = textures[index];
    vec2 size = vec2(t.info.xy);
    float rho = max(length(dx * size), length(dy * size));
    float lambda = log2(rho); // -inf for rho = 0: magnification
    uint bits = t.info.w;
    if (!(lambda > 0.0)) return ag_sample_level(t, 0u, uv, (bits & 16u) != 0u);
    bool lin = (bits & 32u) != 0u;
    if ((bits & 64u) == 0u) return ag_sample_level(t, 0u, uv, lin);
    float last = float(t.info.z - 1u);
    if ((bits & 128u) == 0u)
        return ag_sample_level(t, uint(min(ceil(lambda + 0.5) - 1.0, last)), uv, lin);
    float lo = min(floor(lambda), last);
    float hi = min(lo + 1.0, last);
    return mix(ag_sample_level(t, uint(lo), uv, lin), ag_sample_level(t, uint(hi), uv, lin),
               lambda >= last ? 0.0 : fract(lambda));
}

// Slot s of the material at this fragment, or `none` where it has no texture. The
// derivatives come in from main(), taken in uniform control flow.
vec4 ag_slot(TexSlot s, vec2 uv0, vec2 uv1, vec4 d0, vec4 d1, vec4 none) {
    if (s.row1.w < 0.0) return none;
    bool second = s.row0.w > 0.5;
    vec2 uv = second ? uv1 : uv0;
    vec4 d = second ? d1 : d0; // (dx, dy)
    mat2 m = mat2(s.row0.x, s.row1.x, s.row0.y, s.row1.y); // columns
    return ag_sample(uint(s.row1.w), m * uv + vec2(s.row0.z, s.row1.z), m * d.xy, m * d.zw);
}

// Multiplies the material's factors by its textures and bends `n` by its normal map;
// discards a MASK fragment below the cutoff. `n` faces the camera: `flipped` says it was
// turned (a back face), which turns the tangent frame with it.
void ag_apply_textures(uint material, vec2 uv0, vec2 uv1, vec4 tangent, bool flipped,
                       inout vec4 base, inout vec2 metal_rough, inout vec3 emit,
                       inout float occlusion, inout vec3 n) {
    vec4 d0 = vec4(dFdx(uv0), dFdy(uv0)), d1 = vec4(dFdx(uv1), dFdy(uv1));
    MaterialTextures m = material_textures[material];
    base *= ag_slot(m.slot[0], uv0, uv1, d0, d1, vec4(1.0));
    if (m.params.w > 0.5 && m.params.w < 1.5 && base.a < m.params.z) discard;
    vec4 mr = ag_slot(m.slot[1], uv0, uv1, d0, d1, vec4(1.0));
    metal_rough *= mr.bg; // glTF: metallic in blue, roughness in green
    emit *= ag_slot(m.slot[2], uv0, uv1, d0, d1, vec4(1.0)).rgb;
    occlusion = 1.0 + m.params.y * (ag_slot(m.slot[4], uv0, uv1, d0, d1, vec4(1.0)).r - 1.0);
    if (m.slot[3].row1.w >= 0.0) {
        // glTF 2.0 3.7.2.1: bitangent = w * cross(normal, tangent), the interpolated frame
        // made orthonormal per pixel; the map's (2c - 1) scaled by (scale, scale, 1).
        vec3 n0 = flipped ? -n : n;
        vec3 t = normalize(tangent.xyz - n0 * dot(n0, tangent.xyz));
        vec3 b = (tangent.w < 0.0 ? -1.0 : 1.0) * cross(n0, t);
        vec3 c = ag_slot(m.slot[3], uv0, uv1, d0, d1, vec4(0.5, 0.5, 1.0, 1.0)).xyz * 2.0 - 1.0;
        c.xy *= m.params.x;
        vec3 mapped = normalize(t * c.x + b * c.y + n0 * c.z);
        n = flipped ? -mapped : mapped;
    }
}
