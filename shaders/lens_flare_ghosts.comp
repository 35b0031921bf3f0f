#version 460
// Lens flare, step 3 (John Chapman's "pseudo lens flare", 2013, as a gather): ghost k of a
// light at uv L sits at c + (c - L) * s_k on the line through the centre c, i.e. the
// output at p reads the bright image at q = c - (p - c) / s_k (t_k = 1 / s_k from the
// node, which leaves out |s_k| < 0.1). Ghosts shrunk by |t_k| > 1 read mip log2|t_k|.
// Each ghost fades with its source's distance from the centre. The halo is Chapman's too:
// p reads q = c - (p - c) + h * (p - c) / |p - c| (aspect-correct), weighted by
// 1 - ||p - c| - h| / width: a ring of radius h for lights near the centre, arcs otherwise.
// At the exact centre |p - c| = 0 and the direction is taken as 0 (no division).
// Red and blue are read `chroma` low-res texels inward and outward along the radius.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
layout(local_size_x = 8, local_size_y = 8) in;
layout(binding = 0) uniform sampler2D bright; // all mips
layout(binding = 1, AG_FMT_flare) uniform writeonly image2D flare;
layout(push_constant) uniform Params {
    vec4 t[2];   // 1 / s_k for k < count
    vec4 lod[2]; // max(0, log2 |t_k|), clamped to the mips there are
    int count;
    float halo_radius, halo_width; // fractions of the image height
    float halo_intensity, intensity;
    float chroma; // low-res texels
} pc;

bool inside(vec2 q) { return all(greaterThanEqual(q, vec2(0.0))) && all(lessThanEqual(q, vec2(1.0))); }

vec3 fetch(vec2 q, float lod, vec2 dir) {
#ifdef CHROMA
    vec3 c;
    c.r = inside(q - dir) ? textureLod(bright, q - dir, lod).r : 0.0;
    c.g = inside(q) ? textureLod(bright, q, lod).g : 0.0;
    c.b = inside(q + dir) ? textureLod(bright, q + dir, lod).b : 0.0;
    return c;
#else
    return inside(q) ? textureLod(bright, q, lod).rgb : vec3(0.0);
#endif
}

// The chromatic offset in uv: `chroma` texels along the radius through q (0 at the centre).
vec2 radial(vec2 q, vec2 size) {
    const vec2 v = (q - 0.5) * size;
    const float n = length(v);
    return n > 1e-4 ? v / n * pc.chroma / size : vec2(0.0);
}

void main() {
    const ivec2 p = ivec2(gl_GlobalInvocationID.xy);
    const ivec2 isize = imageSize(flare);
    if (ag_outside(p, isize)) return;
    const vec2 size = vec2(isize);
    const vec2 uv = (vec2(p) + 0.5) / size;
    const vec2 d = uv - 0.5;
    vec3 sum = vec3(0.0);
    for (int k = 0; k < pc.count; ++k) {
        const float t = pc.t[k / 4][k % 4];
        const vec2 q = 0.5 - d * t;
        // Sources near the centre make the strongest ghosts (1 there, 0 at the corners).
        const float w = max(0.0, 1.0 - length(q - 0.5) * 1.41421356);
        if (w > 0.0) sum += w * fetch(q, pc.lod[k / 4][k % 4], radial(q, size));
    }
    // Halo, in units of the image height so the ring is round.
    const vec2 da = d * vec2(size.x / size.y, 1.0);
    const float r = length(da);
    const vec2 dir = r > 1e-6 ? da / r : vec2(0.0);
    const float hw = max(0.0, 1.0 - abs(r - pc.halo_radius) / pc.halo_width);
    if (hw > 0.0 && pc.halo_intensity > 0.0) {
        const vec2 q = 0.5 + (dir * pc.halo_radius - da) * vec2(size.y / size.x, 1.0);
        sum += pc.halo_intensity * hw * hw * fetch(q, 0.0, radial(q, size));
    }
    imageStore(flare, p, vec4(min(sum * pc.intensity, vec3(AG_HALF_MAX)), 1.0));
}
