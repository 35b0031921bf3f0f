// ssao: screen-space ambient occlusion, applied to the whole colour (the scene has no
// separate ambient term), with the occlusion itself as a second output.
//   hemisphere: the lecture's method (points around the view-space position, projected
//               back and compared with the depth buffer, with a range check);
//   horizon:    GTAO (Jimenez et al. 2016, "Practical Realtime Strategies for Accurate
//               Indirect Occlusion"): horizon search per slice, closed-form cosine integral.
// Both estimate what tests/support/raytracer.h render_ao computes (cosine-weighted, rays
// limited to radius_m), so the bench can put a number on the difference. Then an optional
// depth- and normal-aware bilateral filter; at half resolution, a joint bilateral
// upsample. See shaders/ssao*.comp.
// Temporal (`temporal` auto/on): fewer slices per frame, turned per frame, averaged with a
// history reprojected by motion (ssao_temporal_resolve below, shaders/ssao_temporal.comp).
#include "passes/ssao.h"

#include "engine/base/error.h"

#include <algorithm>

namespace ag::nodes {

namespace {

using graph::Format;
using graph::ResourceId;
using graph::Usage;

struct AoPush {
    float tan_half[2], size[2];
    float radius_m, bias_m, power, max_radius_px;
    int32_t count, steps, scale;
    int32_t temporal_count, temporal_steps, temporal_always; // shaders/ssao.comp TEMPORAL
};
struct TemporalPush {
    float size[2];
    float depth_tolerance, normal_cos, max_weight;
    int32_t count, temporal_count, temporal_always, scale;
};
struct FilterPush {
    float tan_half[2], size[2];
    float inv_two_sigma2, inv_depth_sigma, inv_normal_sigma;
    int32_t radius, scale;
};
struct UpsamplePush {
    float tan_half[2], size[2];
    float inv_depth_sigma, inv_normal_sigma;
};

std::vector<graph::PushMember> ao_push_members() {
    return {AG_PUSH_MEMBER(AoPush, tan_half),       AG_PUSH_MEMBER(AoPush, size),
            AG_PUSH_MEMBER(AoPush, radius_m),       AG_PUSH_MEMBER(AoPush, bias_m),
            AG_PUSH_MEMBER(AoPush, power),          AG_PUSH_MEMBER(AoPush, max_radius_px),
            AG_PUSH_MEMBER(AoPush, count),          AG_PUSH_MEMBER(AoPush, steps),
            AG_PUSH_MEMBER(AoPush, scale),          AG_PUSH_MEMBER(AoPush, temporal_count),
            AG_PUSH_MEMBER(AoPush, temporal_steps), AG_PUSH_MEMBER(AoPush, temporal_always)};
}
std::vector<graph::PushMember> temporal_push_members() {
    return {AG_PUSH_MEMBER(TemporalPush, size),
            AG_PUSH_MEMBER(TemporalPush, depth_tolerance),
            AG_PUSH_MEMBER(TemporalPush, normal_cos),
            AG_PUSH_MEMBER(TemporalPush, max_weight),
            AG_PUSH_MEMBER(TemporalPush, count),
            AG_PUSH_MEMBER(TemporalPush, temporal_count),
            AG_PUSH_MEMBER(TemporalPush, temporal_always),
            AG_PUSH_MEMBER(TemporalPush, scale)};
}
std::vector<graph::PushMember> filter_push_members() {
    return {AG_PUSH_MEMBER(FilterPush, tan_half),
            AG_PUSH_MEMBER(FilterPush, size),
            AG_PUSH_MEMBER(FilterPush, inv_two_sigma2),
            AG_PUSH_MEMBER(FilterPush, inv_depth_sigma),
            AG_PUSH_MEMBER(FilterPush, inv_normal_sigma),
            AG_PUSH_MEMBER(FilterPush, radius),
            AG_PUSH_MEMBER(FilterPush, scale)};
}
std::vector<graph::PushMember> upsample_push_members() {
    return {AG_PUSH_MEMBER(UpsamplePush, tan_half), AG_PUSH_MEMBER(UpsamplePush, size),
            AG_PUSH_MEMBER(UpsamplePush, inv_depth_sigma),
            AG_PUSH_MEMBER(UpsamplePush, inv_normal_sigma)};
}

} // namespace

ResourceId ssao_guide(BuildContext& ctx, const ViewProjection& v, ResourceId depth,
                      ResourceId normal) {
    // RGBA16F: the horizon steps' guide loads are about half of the `ao` pass, and at half
    // the bytes of RGBA32F the pass costs about a sixth less (docs/performance.md, round 3);
    // fp16 depth (11 significant bits) moved the error against the ray-traced AO by at most
    // 0.0001.
    const ResourceId guide = ctx.image_like("guide", depth, Format::RGBA16F);
    if (normal == graph::kNoResource)
        ctx.compute("normals_from_depth", {.shader = "normals_from_depth.comp",
                                           .defines = {"GUIDE=1"},
                                           .uses = {{"depth_img", depth, Usage::StorageRead},
                                                    {"normal_img", guide, Usage::StorageWrite}},
                                           .push = graph::push_bytes(v),
                                           .push_members = view_projection_push_members(),
                                           .cover = guide});
    else
        ctx.compute("guide", {.shader = "ssao_guide.comp",
                              .uses = {{"depth_img", depth, Usage::StorageRead},
                                       {"normal_img", normal, Usage::StorageRead},
                                       {"guide_img", guide, Usage::StorageWrite}},
                              .push = graph::push_bytes(v),
                              .push_members = view_projection_push_members(),
                              .cover = guide});
    return guide;
}

ResourceId ssao_bilateral(BuildContext& ctx, const ViewProjection& v, ResourceId ao,
                          ResourceId guide, int scale, const SsaoFilter& f, ResourceId color,
                          ResourceId* color_out) {
    FilterPush push{};
    std::copy(v.tan_half, v.tan_half + 2, push.tan_half);
    std::copy(v.size, v.size + 2, push.size);
    // sigma = radius / 2: the outermost taps keep e^-2 of the centre's weight.
    const double sigma = std::max(0.5, 0.5 * f.radius_px);
    push.inv_two_sigma2 = float(1.0 / (2.0 * sigma * sigma));
    push.inv_depth_sigma = float(1.0 / f.depth_sigma);
    push.inv_normal_sigma = float(1.0 / f.normal_sigma);
    push.radius = f.radius_px;
    push.scale = scale;
    const bool composite = color != graph::kNoResource && scale == 1;
    ResourceId src = ao;
    ResourceId out = graph::kNoResource;
    for (int axis = 0; axis < 2; ++axis) {
        const bool last = axis == 1;
        out = ctx.image_like(last ? (composite ? "ao" : "ao.filtered") : "ao.filter_h", ao,
                             Format::R16F);
        PassSpec p{.shader = "ssao_bilateral.comp",
                   .defines = {"AXIS=" + std::to_string(axis)},
                   .uses = {{"ao_in", src, Usage::StorageRead},
                            {"guide_img", guide, Usage::StorageRead},
                            {"ao_out", out, Usage::StorageWrite}},
                   .cover = out};
        if (last && composite) {
            p.defines.push_back("COMPOSITE=1");
            *color_out = ctx.image_like("color", color);
            p.uses.push_back({"color_in", color, Usage::StorageRead});
            p.uses.push_back({"color_out", *color_out, Usage::StorageWrite});
        }
        p.push = graph::push_bytes(push);
        p.push_members = filter_push_members();
        ctx.compute(axis == 0 ? "filter_h" : "filter_v", std::move(p));
        src = out;
    }
    return out;
}

ResourceId ssao_upsample(BuildContext& ctx, const ViewProjection& v, ResourceId ao,
                         ResourceId guide, const SsaoFilter& f, ResourceId color,
                         ResourceId* color_out) {
    UpsamplePush up{};
    std::copy(v.tan_half, v.tan_half + 2, up.tan_half);
    std::copy(v.size, v.size + 2, up.size);
    up.inv_depth_sigma = float(1.0 / f.depth_sigma);
    up.inv_normal_sigma = float(1.0 / f.normal_sigma);
    const ResourceId full = ctx.image_like("ao", guide, Format::R16F);
    *color_out = ctx.image_like("color", color);
    // One invocation per AO texel, writing its 2x2 frame pixels: they share the same four
    // texels (see the shader), so those are loaded once for four outputs.
    ctx.compute("upsample", {.shader = "ssao_upsample.comp",
                             .uses = {{"ao_in", ao, Usage::StorageRead},
                                      {"guide_img", guide, Usage::StorageRead},
                                      {"ao_out", full, Usage::StorageWrite},
                                      {"color_in", color, Usage::StorageRead},
                                      {"color_out", *color_out, Usage::StorageWrite}},
                             .push = graph::push_bytes(up),
                             .push_members = upsample_push_members(),
                             .cover = ao});
    return full;
}

namespace {

// "<id>.temporal": this frame's raw AO averaged with the history (shaders/ssao_temporal.comp),
// at the raw AO's resolution; the history pair "<id>.history.prev/.next" is that size too.
// Returns the accumulated AO (and, with `color` given, colour x AO in *color_out).
ResourceId ssao_temporal_resolve(BuildContext& ctx, const AoPush& ap, ResourceId raw,
                                 ResourceId guide, const Params& p, ResourceId color,
                                 ResourceId* color_out) {
    const graph::Extent e = ctx.extent(raw);
    graph::ImageDesc d;
    d.format = Format::RGBA32F; // fp16 would stall the average once 1 / weight < half an ulp
    d.size = graph::SizeSpec::absolute(e.width, e.height);
    const ResourceId prev = ctx.graph.import_image(ctx.id + ".history.prev", d);
    const ResourceId next = ctx.graph.create_image(ctx.id + ".history.next", d);
    ctx.graph.add_history(prev, next);
    TemporalPush tp{};
    std::copy(ap.size, ap.size + 2, tp.size);
    tp.depth_tolerance = float(p.number("history_depth_tolerance"));
    tp.normal_cos = float(p.number("history_normal_cos"));
    // history_frames frames of the temporal path's nominal weight: a sample of the hemisphere
    // weighs 1, a slice about 1, and the one side a temporal slice walks about 0.5.
    const double per_frame = ap.temporal_count * (p.text("method") == "hemisphere" ? 1.0 : 0.5);
    tp.max_weight = float(p.integer("history_frames") * per_frame);
    tp.count = ap.count;
    tp.temporal_count = ap.temporal_count;
    tp.temporal_always = ap.temporal_always;
    tp.scale = ap.scale;
    const ResourceId out =
        ctx.image_like(color != graph::kNoResource ? "ao" : "ao.accumulated", raw, Format::R16F);
    PassSpec spec{.shader = "ssao_temporal.comp",
                  .uses = {{"ao_in", raw, Usage::StorageRead},
                           {"guide_img", guide, Usage::StorageRead},
                           {"history_prev", prev, Usage::StorageRead},
                           {"history_next", next, Usage::StorageWrite},
                           {"ao_out", out, Usage::StorageWrite},
                           {"ag_frame", ctx.frame_constants(), Usage::BufferRead}},
                  .push = graph::push_bytes(tp),
                  .push_members = temporal_push_members(),
                  .cover = out};
    if (ctx.inputs.count("motion")) {
        spec.defines.push_back("HAS_MOTION=1");
        spec.uses.push_back({"motion_img", ctx.input("motion"), Usage::StorageRead});
    }
    if (color != graph::kNoResource) {
        *color_out = ctx.image_like("color", color);
        spec.defines.push_back("COMPOSITE=1");
        spec.uses.push_back({"color_in", color, Usage::StorageRead});
        spec.uses.push_back({"color_out", *color_out, Usage::StorageWrite});
    }
    ctx.compute("temporal", std::move(spec));
    return out;
}

} // namespace

namespace {

// Defaults from afterglow-bench (480x270, lavapipe): horizon 3 slices x 6 steps at half
// resolution with the filter is the knee of the speed/error front (demo 11.0 ms, RMSE
// 0.078; 2x4: 8.8 ms, 0.083; 4x8: 13.9 ms, 0.074); every full-resolution row is beaten
// by a half-resolution one, and the hemisphere's error does not fall below 0.13 with
// more points (it is bias-limited).
std::vector<ParamSpec> ssao_params() {
    return {
        choice("method", "horizon", {{"horizon", ""}, {"hemisphere", ""}},
               "horizon: GTAO's horizon search with the closed-form cosine integral (more accurate "
               "per sample); hemisphere: the lecture's points in the normal's hemisphere compared "
               "with the depth buffer"),
        integer(
            "samples", nullptr, {1, 64}, "",
            "hemisphere: points per pixel (default 16); horizon: slices, directions through the "
            "view vector, per pixel (default 3)"),
        integer("steps", 6, {1, 32}, "",
                "horizon only: depth samples per side of each slice (hemisphere ignores it)"),
        number("radius_m", 1.0, {0.001, 1000}, "m",
               "occlusion radius in metres: surfaces farther than this from a point do not occlude "
               "it (render_ao's ray length)"),
        number("max_radius_px", 256, {4, 4096}, "px",
               "the radius on screen is capped at this many frame pixels (near the camera): bounds "
               "the cost of the horizon steps"),
        number("bias_m", 0.01, {0, 10}, "m",
               "the sample origin is lifted this far along the normal, and hemisphere points must "
               "lie this far behind the depth buffer: keeps tessellated surfaces from occluding "
               "themselves"),
        number("power", 1.0, {0.1, 8}, "",
               "AO is raised to this power before it is applied (1: the physical estimate, > 1 "
               "darker)"),
        choice("resolution", "half", {{"full", ""}, {"half", ""}},
               "full: one AO estimate per pixel; half: one per 2x2 pixels, brought back by a joint "
               "bilateral upsample (about 4x fewer samples)"),
        flag("filter", true,
             "a separable depth- and normal-aware bilateral filter over the AO (removes the "
             "per-pixel rotation noise without blurring across edges)"),
        integer(
            "filter_radius_px", 2, {1, 16}, "px",
            "bilateral filter taps on each side, in AO texels (frame pixels at full resolution, "
            "2 pixels at half); Gaussian sigma = radius / 2"),
        number("depth_sigma", 0.02, {0.0001, 10}, "",
               "bilateral filter: a tap's distance from the centre's tangent plane, as a fraction "
               "of the centre's depth, that lowers its weight by e^-1 (unitless)"),
        number(
            "normal_sigma", 0.25, {0.001, 2}, "",
            "bilateral filter: the difference 1 - cos(angle between normals) that lowers a tap's "
            "weight by e^-1 (unitless)"),
        choice("temporal", "auto", {{"auto", ""}, {"on", ""}, {"off", ""}},
               "auto (the default): the full single-frame path whenever the history is not "
               "valid (a still `afterglow run`, the first frame, the frame after a cut or a "
               "resize), the cheaper temporal path once it is; on: the temporal path on every "
               "frame (noisier on a first frame); off: the single-frame path on every frame, no "
               "history. The temporal path (GTAO, Jimenez et al. 2016; XeGTAO, Intel 2021): "
               "temporal_samples slices a frame, each walked temporal_steps steps along one "
               "side (alternating over pixels and frames), turned per frame by the R2 sequence "
               "over the frame index, averaged with a history reprojected by "
               "`motion` and dropped where depth or normal disagree. The node knows a sequence "
               "by the frame constants' history_valid. auto without `motion` wired is off (a "
               "moving camera would smear the history)"),
        integer("temporal_samples", 1, {1, 64}, "",
                "slices per pixel per frame on the temporal path (horizon; hemisphere: points)"),
        integer("temporal_steps", 10, {1, 32}, "",
                "horizon steps on the temporal path, along the one side of each slice it walks "
                "(the side alternates over pixels and frames)"),
        integer("history_frames", 16, {1, 256}, "",
                "the history averages uniformly up to this many temporal frames, then "
                "exponentially (each new frame weighs about 1 / (history_frames + 1))"),
        number("history_depth_tolerance", 0.05, {0.001, 1}, "",
               "relative depth difference at the reprojected point beyond which the history "
               "there is another surface (dropped)"),
        number("history_normal_cos", 0.9, {-1, 1}, "",
               "least cosine between this frame's normal and the history's at the reprojected "
               "point (below: dropped)"),
    };
}

// The node's passes: the guide, the estimate ("<id>"), then the temporal resolve, the
// filter and the upsample as the parameters ask.
void build_ssao(BuildContext& ctx) {
    const Params& p = ctx.params;
    const ViewProjection v = view_projection(ctx, "ssao");
    const ResourceId color = ctx.input("color");
    const ResourceId depth = ctx.input("depth");
    const ResourceId guide = ssao_guide(
        ctx, v, depth, ctx.inputs.count("normal") ? ctx.input("normal") : graph::kNoResource);
    const bool hemisphere = p.text("method") == "hemisphere";
    const bool half = p.text("resolution") == "half";
    const bool filter = p.boolean("filter");
    const int scale = half ? 2 : 1;

    AoPush ap{};
    std::copy(v.tan_half, v.tan_half + 2, ap.tan_half);
    std::copy(v.size, v.size + 2, ap.size);
    ap.radius_m = float(p.number("radius_m"));
    ap.bias_m = float(p.number("bias_m"));
    ap.power = float(p.number("power"));
    ap.max_radius_px = float(p.number("max_radius_px"));
    ap.count = p.has("samples") ? p.integer("samples") : hemisphere ? 16 : 3;
    ap.steps = p.integer("steps");
    ap.scale = scale;
    // auto needs the motion wired: without it a moving camera would smear the history.
    const bool temporal =
        p.text("temporal") == "on" || (p.text("temporal") == "auto" && ctx.inputs.count("motion"));
    ap.temporal_count = p.integer("temporal_samples");
    ap.temporal_steps = p.integer("temporal_steps");
    ap.temporal_always = p.text("temporal") == "on" ? 1 : 0;

    // Full resolution without the filter: one pass writes the AO and the colour (or,
    // temporal, the resolve does).
    const bool fused = !half && !filter && !temporal;
    // Temporal: RG16F, the AO and its weight (shaders/ssao.comp).
    const ResourceId raw =
        ctx.image_like(fused ? "ao" : "ao.raw", depth, temporal ? Format::RG16F : Format::R16F, 1,
                       uint32_t(scale));
    PassSpec ao{
        .shader = "ssao.comp",
        .defines = {hemisphere ? "METHOD=0" : "METHOD=1"},
        .uses = {{"guide_img", guide, Usage::StorageRead}, {"ao_img", raw, Usage::StorageWrite}},
        .cover = raw};
    if (temporal) {
        ao.defines.push_back("TEMPORAL=1");
        ao.uses.push_back({"ag_frame", ctx.frame_constants(), Usage::BufferRead});
    }
    ResourceId color_out = graph::kNoResource, ao_out = raw;
    if (fused) {
        color_out = ctx.image_like("color", color);
        ao.defines.push_back("FUSED=1");
        ao.uses.push_back({"color_in", color, Usage::StorageRead});
        ao.uses.push_back({"color_out", color_out, Usage::StorageWrite});
    }
    ao.push = graph::push_bytes(ap);
    ao.push_members = ao_push_members();
    ctx.compute("", std::move(ao));

    SsaoFilter f;
    f.radius_px = p.integer("filter_radius_px");
    f.depth_sigma = p.number("depth_sigma");
    f.normal_sigma = p.number("normal_sigma");
    if (temporal)
        ao_out = ssao_temporal_resolve(ctx, ap, raw, guide, p,
                                       !half && !filter ? color : graph::kNoResource, &color_out);
    if (filter)
        ao_out = ssao_bilateral(ctx, v, ao_out, guide, scale, f, half ? graph::kNoResource : color,
                                &color_out);
    if (half) ao_out = ssao_upsample(ctx, v, ao_out, guide, f, color, &color_out);
    ctx.outputs["color"] = color_out;
    ctx.outputs["ao"] = ao_out;
}

} // namespace

NodeType ssao_node() {
    NodeType t;
    t.name = "ssao";
    t.doc = "Screen-space ambient occlusion from planar depth and view-space normals: the "
            "lecture's hemisphere sampling or GTAO's horizon search (Jimenez et al. 2016), "
            "both estimating the cosine-weighted fraction of the hemisphere open within "
            "radius_m; then an optional depth- and normal-aware bilateral filter. The colour "
            "is multiplied by the AO (the scene has no separate ambient term). Needs the "
            "frame's camera. In a sequence with `motion` wired, `temporal` auto spreads fewer "
            "slices a frame over frames and averages them (a single frame is unchanged).";
    t.inputs = {
        {"color", "linear HDR colour"},
        {"depth", "planar view depth in metres (sky: >= 1e9, Inf, NaN or <= 0)"},
        {"normal", "view-space unit normals; when not wired, reconstructed from depth", false},
        {"motion",
         "screen-space motion in pixels (scene.motion), for the temporal path's reprojection; "
         "none: a still image",
         false}};
    t.outputs = {{"color", "colour x AO"},
                 {"ao", "the ambient occlusion term (r16f, 1 channel): 1 = open, exactly 1 on "
                        "the sky"}};
    t.params = ssao_params();
    t.build = build_ssao;
    return t;
}

} // namespace ag::nodes
