// lens_flare: the lecture's "sprites along a line through the centre of the screen, with
// translucency relative to the brightness of the light source", done as John Chapman's
// screen-space pseudo lens flare (2013): threshold the frame at 1/4 resolution, build a
// short mip chain, gather ghosts (scaled copies of the bright parts mirrored through the
// centre) and a halo at 1/4 resolution, then add the result at full resolution.
#include "engine/base/error.h"
#include "engine/nodes/node.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace ag::nodes {

namespace {

constexpr int kMaxGhosts = 8;
constexpr uint32_t kMaxMips = 4; // a ghost shrunk up to 10x (|s| >= 0.1) reads mip <= 3

struct GhostPush {
    float t[kMaxGhosts];
    float lod[kMaxGhosts];
    int32_t count;
    float halo_radius, halo_width, halo_intensity, intensity, chroma;
};
// GLSL packs t and lod as vec4[2] each: 8 floats from the same offset, which the reflection
// counts as 8 scalars like the C++ float[8].
std::vector<graph::PushMember> ghost_push_members() {
    return {AG_PUSH_MEMBER(GhostPush, t),          AG_PUSH_MEMBER(GhostPush, lod),
            AG_PUSH_MEMBER(GhostPush, count),      AG_PUSH_MEMBER(GhostPush, halo_radius),
            AG_PUSH_MEMBER(GhostPush, halo_width), AG_PUSH_MEMBER(GhostPush, halo_intensity),
            AG_PUSH_MEMBER(GhostPush, intensity),  AG_PUSH_MEMBER(GhostPush, chroma)};
}

// Ghost scales s_k = 1 - k * spacing: 1 is the light mirrored through the centre, 0 < s < 1
// ghosts sit between the mirror point and the centre (shrunk), s < 0 on the light's side.
// |s| < 0.1 would be a speck shrunk over 10x at the centre: left out.
std::vector<double> lens_flare_ghost_scales(int ghosts, double spacing) {
    std::vector<double> s;
    for (int k = 0; k < ghosts; ++k) {
        const double v = 1.0 - k * spacing;
        if (std::abs(v) >= 0.1) s.push_back(v);
    }
    return s;
}

} // namespace

NodeType lens_flare_node() {
    NodeType t;
    t.name = "lens_flare";
    t.doc = "Screen-space lens flare (Chapman 2013): ghosts of the bright parts along the line "
            "through the image centre, a halo, per-channel (chromatic) offsets; computed at 1/4 "
            "resolution and added to the frame.";
    t.inputs = {{"color", "linear HDR colour"}};
    t.outputs = {{"color", "the colour with the flare added"},
                 {"flare", "the flare alone, at 1/4 resolution (what is added)"}};
    t.params = {
        number("threshold", 2.0, {0, 65504}, "",
               "luminance above which a pixel makes ghosts; only the excess is used, so a ghost is "
               "as bright as its source is above the threshold"),
        number("intensity", 0.1, {0, 100}, "", "scale of the whole flare"),
        integer("ghosts", 5, {0, kMaxGhosts}, "",
                "number of ghosts: ghost k (k = 0..n-1) of a light at L sits at c + (c - L) * "
                "(1 - k * ghost_spacing), c the image centre"),
        number(
            "ghost_spacing", 0.4, {0.01, 2}, "",
            "step of the ghost scale along the line; ghosts whose scale falls within 0.1 of 0 are "
            "left out"),
        number("halo_radius", 0.35, {0, 2}, "",
               "radius of the halo ring around the centre, as a fraction of the image height"),
        number(
            "halo_width", 0.15, {1e-3, 2}, "",
            "half-width of the halo ring (fraction of the image height); lights farther than this "
            "from the centre make no halo"),
        number("halo_intensity", 0.5, {0, 100}, "",
               "halo brightness relative to the ghosts; 0 = no halo"),
        number("chromatic_offset_px", 4.0, {0, 256}, "px",
               "red is read this many (full-resolution) pixels nearer the centre and blue as many "
               "farther out, along the radius: coloured fringes on ghosts and halo; 0 = none"),
    };
    t.build = [](BuildContext& ctx) {
        const Params& p = ctx.params;
        const graph::ResourceId src = ctx.input("color");

        // The 1/4-resolution bright image and its mips (as many as its size allows).
        graph::ImageDesc bright_desc;
        bright_desc.size = graph::SizeSpec::like(src, 1, 4);
        bright_desc.mips =
            std::min(kMaxMips, graph::full_mip_count(graph::scaled(ctx.extent(src), 1, 4)));
        const graph::ResourceId bright = ctx.graph.create_image(ctx.id + ".bright", bright_desc);

        ctx.compute("threshold", {.shader = "lens_flare_threshold.comp",
                                  .uses = {{"src", src, graph::Usage::Sampled},
                                           {"bright", bright, graph::Usage::StorageWrite, 0, 1}},
                                  .push = graph::push_bytes(float(p.number("threshold"))),
                                  .push_members = {{"threshold", 0, vk::Scalar::Float, 1}},
                                  .cover = bright});
        for (uint32_t m = 1; m < bright_desc.mips; ++m) {
            ctx.compute("down" + std::to_string(m),
                        {.shader = "lens_flare_down.comp",
                         .uses = {{"src", bright, graph::Usage::Sampled, m - 1, 1},
                                  {"dst", bright, graph::Usage::StorageWrite, m, 1}},
                         .cover = bright,
                         .mip = m});
        }

        GhostPush push{};
        const std::vector<double> scales =
            lens_flare_ghost_scales(p.integer("ghosts"), p.number("ghost_spacing"));
        push.count = int32_t(scales.size());
        for (size_t k = 0; k < scales.size(); ++k) {
            push.t[k] = float(1.0 / scales[k]); // |s| >= 0.1: no division by (nearly) zero
            push.lod[k] = float(std::clamp(std::log2(std::abs(1.0 / scales[k])), 0.0,
                                           double(bright_desc.mips - 1)));
        }
        push.halo_radius = float(p.number("halo_radius"));
        push.halo_width = float(p.number("halo_width"));
        push.halo_intensity = float(p.number("halo_intensity"));
        push.intensity = float(p.number("intensity"));
        push.chroma = float(p.number("chromatic_offset_px") / 4.0); // in 1/4-res texels

        const graph::ResourceId flare = ctx.image_like("flare", src, graph::Format::RGBA16F, 1, 4);
        std::vector<std::string> ghost_defines;
        if (push.chroma > 0) ghost_defines = {"CHROMA"};
        ctx.compute("ghosts",
                    {.shader = "lens_flare_ghosts.comp",
                     .defines = std::move(ghost_defines),
                     .uses = {{"bright", bright, graph::Usage::Sampled, 0, bright_desc.mips},
                              {"flare", flare, graph::Usage::StorageWrite}},
                     .push = graph::push_bytes(push),
                     .push_members = ghost_push_members(),
                     .cover = flare});

        const graph::ResourceId out = ctx.image_like("color", src);
        const float max_value = 65504.0f; // RGBA16F's largest finite value
        // A pointwise body (colour in, colour out, then the flare it samples): it fuses with
        // the pointwise nodes after it.
        ctx.compute("", {.shader = "lens_flare_composite.comp",
                         .uses = {{graph::kPointwiseIn, src, graph::Usage::StorageRead},
                                  {graph::kPointwiseOut, out, graph::Usage::StorageWrite},
                                  {"flare", flare, graph::Usage::Sampled}},
                         .push = graph::push_bytes(max_value),
                         .cover = out,
                         .pointwise = "lens_flare_composite"});
        ctx.outputs["color"] = out;
        ctx.outputs["flare"] = flare;
    };
    return t;
}

} // namespace ag::nodes
