// ssr: screen-space reflections. One mirror ray per pixel (resolution full) or per 2x2 block
// (half: shaders/ssr_upsample.comp brings the rays back, depth/normal aware) from the depth
// and normal buffers, traced in screen space against the depth buffer by the lecture's march
// (equal view-space steps), the perspective-correct DDA of McGuire & Mara 2014 ("Efficient
// GPU Screen-Space Ray Tracing", JCGT 3(4)) or a walk through a min-depth pyramid (Uludag,
// "Hi-Z Screen-Space Cone-Traced Reflections", GPU Pro 5, 2014: shaders/ssr_hiz.comp builds
// it). See shaders/ssr.comp.
//
// temporal (resolution half): the pixel of each 2x2 block that traces rotates over frames
// (shaders/include/ssr_temporal.glsl) on a smaller step budget, and shaders/ssr_temporal.comp
// accumulates each pixel's own rays in a full-resolution history reprojected by the
// reflected point (the hit's mirror image, from the surface's distance plus the ray's hit
// distance and the frame constants' cameras), with disocclusion and hit-change rejection and
// a reset on a cut (history_valid == 0). After 4 still frames every pixel holds its own ray.
// It is off by default: on llvmpipe its steady frame costs about what resolution full costs,
// whose errors are lower (docs/performance.md, "ssr, the frame budget").
#include "engine/base/error.h"
#include "engine/nodes/frame_size.h"
#include "engine/nodes/node.h"
#include "engine/nodes/view.h"

#include <algorithm>
#include <cmath>

namespace ag::nodes {

namespace {

// std430 push block of shaders/ssr.comp.
struct Push {
    float tan_half[2], size[2];
    float stride_px;
    int32_t max_steps;
    float thickness_m, max_distance_m, near_m, edge_fade;
    float roughness, fade_start, cutoff, intensity;
    int32_t refine_steps;
    int32_t hiz_levels;
    int32_t t_max_steps; // the temporal path's budget
    float t_stride_px;
    int32_t t_refine_steps;
};
static_assert(sizeof(Push) <= 128);

// std430 push block of shaders/ssr_upsample.comp.
struct UpsamplePush {
    float tan_half[2], size[2];
    float roughness, fade_start, cutoff, intensity;
    float plane_tol;
};

// std430 push block of shaders/ssr_temporal.comp: the upsample's, and the history's length.
struct TemporalPush {
    UpsamplePush up;
    float history_frames;
};

// The most own rays a pixel's history averages: the temporal path's rays differ only by the
// dda's offset, so a short mean keeps what a longer one would and follows changes sooner.
constexpr float kHistoryFrames = 4.0f;

// How far (a fraction of the pixel's depth) a half-resolution ray's source pixel may lie off
// this pixel's plane and still count as the same surface: 2 % keeps rays on one surface on
// a floor seen at grazing angles, where neighbouring pixels are metres apart in depth, and
// keeps a wall 10 cm in front of another from lending its rays at 5 m.
constexpr float kPlaneTolerance = 0.02f;

} // namespace

namespace {

// The member tables of the push structs, checked against the shaders' blocks.
std::vector<graph::PushMember> push_members() {
    return {AG_PUSH_MEMBER(Push, tan_half),      AG_PUSH_MEMBER(Push, size),
            AG_PUSH_MEMBER(Push, stride_px),     AG_PUSH_MEMBER(Push, max_steps),
            AG_PUSH_MEMBER(Push, thickness_m),   AG_PUSH_MEMBER(Push, max_distance_m),
            AG_PUSH_MEMBER(Push, near_m),        AG_PUSH_MEMBER(Push, edge_fade),
            AG_PUSH_MEMBER(Push, roughness),     AG_PUSH_MEMBER(Push, fade_start),
            AG_PUSH_MEMBER(Push, cutoff),        AG_PUSH_MEMBER(Push, intensity),
            AG_PUSH_MEMBER(Push, refine_steps),  AG_PUSH_MEMBER(Push, hiz_levels),
            AG_PUSH_MEMBER(Push, t_max_steps),   AG_PUSH_MEMBER(Push, t_stride_px),
            AG_PUSH_MEMBER(Push, t_refine_steps)};
}
std::vector<graph::PushMember> upsample_push_members() {
    return {AG_PUSH_MEMBER(UpsamplePush, tan_half),  AG_PUSH_MEMBER(UpsamplePush, size),
            AG_PUSH_MEMBER(UpsamplePush, roughness), AG_PUSH_MEMBER(UpsamplePush, fade_start),
            AG_PUSH_MEMBER(UpsamplePush, cutoff),    AG_PUSH_MEMBER(UpsamplePush, intensity),
            AG_PUSH_MEMBER(UpsamplePush, plane_tol)};
}
std::vector<graph::PushMember> temporal_push_members() {
    std::vector<graph::PushMember> m = upsample_push_members();
    m.push_back(AG_PUSH_MEMBER(TemporalPush, history_frames));
    return m;
}

// The trace's push constants from the parameters (hiz_levels is set with the pyramid).
Push trace_push(const BuildContext& ctx) {
    const ViewProjection v = view_projection(ctx, "ssr");
    Push push{};
    std::copy(v.tan_half, v.tan_half + 2, push.tan_half);
    std::copy(v.size, v.size + 2, push.size);
    const Params& pr = ctx.params;
    push.max_steps = pr.integer("max_steps");
    const double stride = pr.number("stride_px");
    if (stride > 0 && stride < 1)
        fail_config("pass '" + ctx.id + "' (ssr): stride_px " + std::to_string(stride) +
                    " is below one pixel; use 0 (automatic) or at least 1");
    push.stride_px = stride > 0
                         ? float(stride)
                         : float(std::max(1.0, std::round(double(ctx.height) / push.max_steps)));
    push.thickness_m = float(pr.number("thickness_m"));
    push.max_distance_m = float(pr.number("max_distance_m"));
    push.near_m = std::max(ctx.camera->znear, 1e-4f);
    push.edge_fade = float(pr.number("edge_fade"));
    push.roughness = float(pr.number("roughness"));
    push.fade_start = float(pr.number("roughness_fade_start"));
    push.cutoff = float(pr.number("roughness_cutoff"));
    push.intensity = float(pr.number("intensity"));
    if (!(push.fade_start < push.cutoff))
        fail_config("pass '" + ctx.id + "' (ssr): roughness_fade_start (" +
                    std::to_string(push.fade_start) + ") must be below roughness_cutoff (" +
                    std::to_string(push.cutoff) + ")");
    // Bisection down to about a pixel: log2(stride) halvings.
    push.refine_steps = int32_t(std::ceil(std::log2(double(push.stride_px))));
    // The temporal path: the same reach in temporal_max_steps steps (0: max_steps).
    const int t_steps = pr.integer("temporal_max_steps");
    push.t_max_steps = t_steps > 0 ? int32_t(t_steps) : push.max_steps;
    push.t_stride_px = std::max(1.0f, push.stride_px * float(push.max_steps) / push.t_max_steps);
    push.t_refine_steps = int32_t(std::ceil(std::log2(double(push.t_stride_px))));
    return push;
}

// hiz: the min-depth pyramid, one compiler-scheduled pass per level (no barriers here); mip
// m holds the nearest depth over 2^(m+1) px cells. Sets push.hiz_levels.
graph::ResourceId hiz_pyramid(BuildContext& ctx, graph::ResourceId depth, Push& push) {
    graph::ImageDesc desc;
    desc.format = graph::Format::R32F;
    desc.size = graph::SizeSpec::like(depth, 1, 2);
    const uint32_t levels = std::min(uint32_t(ctx.params.integer("hiz_levels")),
                                     graph::full_mip_count(graph::scaled(ctx.extent(depth), 1, 2)));
    desc.mips = std::max(levels, 1u); // the shader binds the image even without levels
    const graph::ResourceId hiz = ctx.graph.create_image(ctx.id + ".hiz", desc);
    push.hiz_levels = int32_t(levels);
    ctx.compute("hiz0", {.shader = "ssr_hiz.comp",
                         .defines = {"LEVEL0=1"},
                         .uses = {{"src", depth, graph::Usage::StorageRead},
                                  {"dst", hiz, graph::Usage::StorageWrite, 0, 1}},
                         .cover = hiz});
    for (uint32_t m = 1; m < desc.mips; ++m) {
        ctx.compute("hiz" + std::to_string(m),
                    {.shader = "ssr_hiz.comp",
                     .defines = {"LEVEL0=0"},
                     .uses = {{"src", hiz, graph::Usage::StorageRead, m - 1, 1},
                              {"dst", hiz, graph::Usage::StorageWrite, m, 1}},
                     .cover = hiz,
                     .mip = m});
    }
    return hiz;
}

// The upsample's push constants: the trace's view and roughness fade.
UpsamplePush upsample_push(const Push& push) {
    UpsamplePush up{};
    std::copy(push.tan_half, push.tan_half + 2, up.tan_half);
    std::copy(push.size, push.size + 2, up.size);
    up.roughness = push.roughness;
    up.fade_start = push.fade_start;
    up.cutoff = push.cutoff;
    up.intensity = push.intensity;
    up.plane_tol = kPlaneTolerance;
    return up;
}

// The node's images and what every pass of it reads, in the order plans show.
struct Io {
    graph::ResourceId color, depth, normal, out, refl;
    graph::ResourceId material = graph::kNoResource; // the optional input
    graph::ResourceId hiz = graph::kNoResource;      // method hiz's pyramid
    uint32_t hiz_levels = 0;

    // The inputs, then the pass's own uses, the material and (with_hiz) the pyramid.
    std::vector<graph::Use> uses(std::vector<graph::Use> own, bool with_hiz) const {
        std::vector<graph::Use> u = {{"color_img", color, graph::Usage::StorageRead},
                                     {"depth_img", depth, graph::Usage::StorageRead},
                                     {"normal_img", normal, graph::Usage::StorageRead}};
        u.insert(u.end(), own.begin(), own.end());
        if (material != graph::kNoResource)
            u.push_back({"material_img", material, graph::Usage::StorageRead});
        if (with_hiz && hiz != graph::kNoResource)
            u.push_back({"hiz_img", hiz, graph::Usage::Sampled, 0, std::max(hiz_levels, 1u),
                         graph::Filter::Nearest});
        return u;
    }
    graph::Use out_color() const { return {"out_color", out, graph::Usage::StorageWrite}; }
    graph::Use out_reflection() const {
        return {"out_reflection", refl, graph::Usage::StorageWrite};
    }
    std::string material_define() const {
        return material != graph::kNoResource ? "HAS_MATERIAL=1" : "HAS_MATERIAL=0";
    }
};

// resolution half: the rays (rgb radiance, confidence) and their source pixels' depth and
// normal.
struct Rays {
    graph::ResourceId trace, src;
};

// resolution full: one pass, a ray per pixel and the composite.
void build_full(BuildContext& ctx, const Io& io, const Push& push,
                std::vector<std::string> defines) {
    defines.push_back("HALF_RES=0");
    ctx.compute("", {.shader = "ssr.comp",
                     .defines = defines,
                     .uses = io.uses({io.out_color(), io.out_reflection()}, true),
                     .push = graph::push_bytes(push),
                     .push_members = push_members(),
                     .cover = io.out});
}

// resolution half, temporal off: the rays of the blocks' top-left pixels, then the
// depth/normal-aware upsample and the composite.
void build_upsampled(BuildContext& ctx, const Io& io, const Push& push,
                     const std::vector<std::string>& defines, const Rays& rays) {
    ctx.compute("trace", {.shader = "ssr.comp",
                          .defines = defines,
                          .uses = io.uses({{"out_trace", rays.trace, graph::Usage::StorageWrite},
                                           {"out_src", rays.src, graph::Usage::StorageWrite}},
                                          true),
                          .push = graph::push_bytes(push),
                          .push_members = push_members(),
                          .cover = rays.trace});
    ctx.compute("", {.shader = "ssr_upsample.comp",
                     .defines = {io.material_define()},
                     .uses = io.uses({{"trace_img", rays.trace, graph::Usage::StorageRead},
                                      {"src_img", rays.src, graph::Usage::StorageRead},
                                      io.out_color(),
                                      io.out_reflection()},
                                     false),
                     .push = graph::push_bytes(upsample_push(push)),
                     .push_members = upsample_push_members(),
                     .cover = rays.trace}); // a 2x2 block an invocation
}

// resolution half, temporal auto/on: the rotating trace (with each ray's hit distance), then
// the resolve into the history and the composite.
void build_temporal(BuildContext& ctx, const Io& io, const Push& push,
                    std::vector<std::string> defines, const Rays& rays) {
    require_frame_size(ctx, io.color, "the temporal history is the frame's size; use temporal off");
    const std::vector<std::string> mode = ctx.defines_of({"temporal"});
    const graph::ResourceId dist = ctx.image_like("ray_dist", io.color, graph::Format::R16F, 1, 2);
    const graph::Use frame{"ag_frame", ctx.frame_constants(), graph::Usage::Uniform};
    defines.insert(defines.end(), mode.begin(), mode.end());
    ctx.compute("trace", {.shader = "ssr.comp",
                          .defines = defines,
                          .uses = io.uses({{"out_trace", rays.trace, graph::Usage::StorageWrite},
                                           {"out_src", rays.src, graph::Usage::StorageWrite},
                                           {"out_dist", dist, graph::Usage::StorageWrite},
                                           frame},
                                          true),
                          .push = graph::push_bytes(push),
                          .push_members = push_members(),
                          .cover = rays.trace});
    auto [hist_prev, hist_next] = ctx.history_image("history", graph::Format::RGBA16F);
    auto [meta_prev, meta_next] = ctx.history_image("meta", graph::Format::RG16F);
    std::vector<std::string> resolve_defines = mode;
    resolve_defines.push_back(io.material_define());
    ctx.compute("", {.shader = "ssr_temporal.comp",
                     .defines = resolve_defines,
                     .uses = io.uses({{"trace_img", rays.trace, graph::Usage::StorageRead},
                                      {"src_img", rays.src, graph::Usage::StorageRead},
                                      {"dist_img", dist, graph::Usage::StorageRead},
                                      {"hist_prev", hist_prev, graph::Usage::StorageRead},
                                      {"meta_prev", meta_prev, graph::Usage::StorageRead},
                                      io.out_color(),
                                      io.out_reflection(),
                                      {"hist_next", hist_next, graph::Usage::StorageWrite},
                                      {"meta_next", meta_next, graph::Usage::StorageWrite},
                                      frame},
                                     false),
                     .push = graph::push_bytes(TemporalPush{upsample_push(push), kHistoryFrames}),
                     .push_members = temporal_push_members(),
                     .cover = io.out});
}

void build(BuildContext& ctx) {
    const Params& pr = ctx.params;
    Push push = trace_push(ctx);
    Io io;
    io.color = ctx.input("color");
    io.depth = ctx.input("depth");
    io.normal = ctx.input("normal");
    io.out = ctx.image_like("color", io.color);
    io.refl = ctx.image_like("reflection", io.color);
    if (const auto m = ctx.inputs.find("material"); m != ctx.inputs.end()) io.material = m->second;
    const bool half = pr.text("resolution") == "half";
    const std::string temporal = pr.text("temporal");
    if (!half && temporal == "on")
        fail_config("pass '" + ctx.id +
                    "' (ssr): temporal on needs resolution half (at full resolution every pixel "
                    "traces its own ray each frame); use temporal auto or off, or resolution half");
    std::vector<std::string> defines = ctx.defines_of({"method"});
    defines.push_back(io.material_define());
    if (pr.text("method") == "hiz") {
        io.hiz = hiz_pyramid(ctx, io.depth, push);
        io.hiz_levels = uint32_t(push.hiz_levels);
        defines.push_back("HIZ_LEVELS=" + std::to_string(push.hiz_levels));
    }
    if (!half)
        build_full(ctx, io, push, defines);
    else {
        // ray_src RGBA32F: the sources' depth and normal exactly as the full-resolution
        // images hold them, so the upsample weighs the rays as it did reading those.
        const Rays rays{ctx.image_like("rays", io.color, graph::Format::RGBA16F, 1, 2),
                        ctx.image_like("ray_src", io.color, graph::Format::RGBA32F, 1, 2)};
        defines.push_back("HALF_RES=1");
        if (temporal != "off")
            build_temporal(ctx, io, push, defines, rays);
        else
            build_upsampled(ctx, io, push, defines, rays);
    }
    ctx.outputs["color"] = io.out;
    ctx.outputs["reflection"] = io.refl;
}

} // namespace

NodeType ssr_node() {
    NodeType t;
    t.name = "ssr";
    t.doc =
        "Screen-space reflections: a mirror ray per pixel (or per 2x2 block at resolution half, "
        "upsampled depth/normal aware), reflected about the normal and traced against the depth "
        "buffer; the colour where it meets the depth buffer is the reflected radiance. linear: "
        "the lecture's march in equal view-space steps; dda: McGuire & Mara 2014, a "
        "perspective-correct DDA in screen space; hiz: Uludag 2014, a walk through a depth "
        "pyramid. With temporal auto/on (resolution half) the traced pixel "
        "of each 2x2 block rotates over frames and each pixel's rays accumulate in a history "
        "reprojected by the reflected point. Hits fade near the image border, "
        "near max_distance_m and with roughness. The colour output is an artistic composite: "
        "input + intensity x confidence x reflection (no Fresnel, no metallic tint).";
    t.inputs = {
        {"color", "linear HDR colour (also the source of the reflected radiance)"},
        {"depth", "planar view depth in metres"},
        {"normal", "view-space unit normal (xyz)"},
        {"material", "roughness in .r (optional: without it, the roughness parameter)", false}};
    t.outputs = {{"color", "input + intensity x reflection.a x reflection.rgb"},
                 {"reflection", "rgb: radiance from the input colour at the hit (0: none); "
                                "a: confidence, the hit mask times the fades"}};
    t.params = {
        choice(
            "method", "dda", {{"linear", "MARCHER=0"}, {"dda", "MARCHER=1"}, {"hiz", "MARCHER=2"}},
            "linear: the lecture's march, equal view-space steps of stride_px pixels' footprint "
            "at the origin; dda: McGuire & Mara 2014, stride_px pixels along the ray's screen "
            "line with perspective-correct depth; hiz: the same line walked cell by cell through a "
            "min-depth pyramid (Uludag 2014), skipping empty space in large steps and testing "
            "every pixel near a surface (stride_px unused; max_steps counts cells)"),
        integer("max_steps", 64, {1, 4096}, "", "steps per ray before it gives up"),
        number("stride_px", 0.0, {0, 256}, "px",
               "pixels per step (a hit is then refined by bisection to one pixel); 0: the image "
               "height / max_steps, rounded, at least 1, so the steps can cross the image at any "
               "resolution (4 px at 270 rows and 64 steps)"),
        number("thickness_m", 0.25, {0, 1e6}, "m",
               "how far behind the depth buffer's surface a ray still counts as hitting it"),
        number("max_distance_m", 30.0, {1e-3, 1e6}, "m",
               "longest reflected ray, view space; hits fade over its last fifth"),
        number("edge_fade", 0.1, {0, 1}, "",
               "hits fade out within this fraction of the half image from its border (0: no fade)"),
        number("roughness", 0.0, {0, 1}, "",
               "the surfaces' roughness when there is no material input"),
        number("roughness_fade_start", 0.2, {0, 1}, "",
               "roughness from which reflections fade (linearly)"),
        number("roughness_cutoff", 0.5, {0, 1}, "",
               "roughness from which there is no reflection (no ray is traced); above "
               "roughness_fade_start"),
        number("intensity", 1.0, {0, 1e3}, "",
               "weight of the reflection added to the colour output"),
        integer("hiz_levels", 7, {0, 12}, "",
                "method hiz: pyramid levels (cells of 2, 4, ... 2^hiz_levels px; at most what "
                "the image size allows); 0: no pyramid, every pixel along the ray is tested"),
        choice("resolution", "half", {{"full", ""}, {"half", ""}},
               "full: one ray per pixel; half: one ray per 2x2 block (from its top-left pixel), "
               "brought back to full resolution by a depth/normal-aware upsample that never "
               "blends rays from another surface (about a quarter of the rays' cost)"),
        choice("temporal", "off", {{"auto", "TEMPORAL=1"}, {"on", "TEMPORAL=2"}, {"off", ""}},
               "resolution half: off (default): the single-frame path every frame; auto: the "
               "single-frame path whenever the history is not valid (a still `afterglow run`, "
               "the first frame, the frame after a cut or resize), the temporal path once it "
               "is: each frame traces from another pixel of each 2x2 block ((0,0), (1,1), (1,0), "
               "(0,1)) with temporal_max_steps steps, and each pixel's own rays accumulate in a "
               "history reprojected by the reflected point, so a still camera has a ray per "
               "pixel after 4 frames; on: the temporal path always (noisy on a first frame). "
               "off is the default because on llvmpipe the temporal path costs as much as "
               "resolution full, whose errors are lower (docs/performance.md). resolution "
               "full: auto and off trace every pixel, on is an error"),
        integer("temporal_max_steps", 32, {0, 4096}, "",
                "the temporal path's max_steps (its stride stretched to the same reach, each "
                "ray's steps offset by a per-frame amount); 0: max_steps"),
    };
    t.build = build;
    return t;
}

} // namespace ag::nodes
