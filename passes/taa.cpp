// taa: temporal anti-aliasing after Karis 2014 ("High Quality Temporal Supersampling",
// SIGGRAPH Advances in Real-Time Rendering): the scene is rendered with a sub-pixel jitter
// per frame (engine/nodes/jitter.h; its `jitter` flag asks for it, engine/frame_jitter.h), and each
// frame's samples are blended into a history reprojected by the scene's motion (Catmull-Rom
// resample), clipped to the current 3x3 neighbourhood's variance box in YCoCg (Salvi 2016),
// rejected where depth and motion say the surface was not visible (disocclusion), weighted by 1 /
// (1 + luma) against flicker; where nothing moves the box is wider (still_clip_gamma).
// shaders/taa.comp has the details.
//
// State: the history (RGBA32F, working space; fp16 would stall once feedback · gap falls
// under half an ulp, as in trail.cpp) and the previous frame's depth (R32F). A cut resets
// both: history_valid == 0 (the pipeline's first frame, a reload, a resize); within a
// sequence a cut shows as a disocclusion at every pixel whose depth changed by more than
// depth_tolerance or whose motion leaves the image, which drops that pixel's history.
#include "engine/base/error.h"
#include "engine/nodes/frame_size.h"
#include "engine/nodes/node.h"

namespace ag::nodes {

namespace {

struct Push {
    float feedback;
    float clip_gamma;
    float depth_tolerance;
    float still_clip_gamma;
    float temporal_gamma;
};

} // namespace

NodeType taa_node() {
    NodeType t;
    t.name = "taa";
    t.doc = "Temporal anti-aliasing (Karis 2014): jittered frames accumulated in a history "
            "reprojected by motion (Catmull-Rom), clipped to the neighbourhood's YCoCg variance "
            "box (Salvi 2016), reset on disocclusion and on a cut.";
    t.inputs = {
        {"color", "linear HDR colour, rendered with the frame's jitter"},
        {"motion", "screen-space motion in pixels (scene.motion; none: a still image)", false},
        {"depth", "planar view depth (scene.depth), for the disocclusion test", false}};
    t.outputs = {{"color", "the anti-aliased colour"}};
    t.params = {
        flag("jitter", true,
             "ask the pipeline to jitter the scene it renders (Halton 2,3, 8 phases, "
             "engine/frame_jitter.h); off, the node only stabilises over time"),
        number("feedback", 0.12, {0.01, 1}, "",
               "the current frame's weight in the blend (Filament's default; 1 = no history); "
               "the history averages about (2 - feedback) / feedback frames"),
        number("clip_gamma", 1.0, {0.25, 4}, "",
               "half-width of the variance clip box in standard deviations of the 3x3 "
               "neighbourhood (Salvi 2016: 1; larger ghosts more, smaller flickers more)"),
        number("still_clip_gamma", 4.0, {0.25, 16}, "",
               "the clip box's half-width where nothing moves (motion under a pixel blends "
               "the two): the jitter alone changes a still pixel's samples, so its box is "
               "wider (docs/performance.md measures it)"),
        number("temporal_gamma", 2.0, {0, 8}, "",
               "where nothing moves (under a quarter pixel), a sample within this many of the "
               "history's own standard deviations (its spread over the jitter phases) keeps "
               "the history unclipped: one phase's 3x3 cannot show a sub-pixel feature the "
               "others did (0: the variance box alone)"),
        number("depth_tolerance", 0.05, {0.001, 1}, "",
               "relative change of depth at the reprojected point that counts as a "
               "disocclusion (the history there is dropped)"),
    };
    t.build = [](BuildContext& ctx) {
        const graph::ResourceId src = ctx.input("color");
        require_frame_size(ctx, src, "the history is the frame's size");
        auto [prev, next] = ctx.history_image("history", graph::Format::RGBA32F);
        auto [vprev, vnext] = ctx.history_image("variance", graph::Format::RGBA16F);
        const graph::ResourceId out = ctx.image_like("color", src);
        PassSpec p{.shader = "taa.comp",
                   .uses = {{"src_img", src, graph::Usage::StorageRead},
                            {"history_prev", prev, graph::Usage::StorageRead},
                            {"history_next", next, graph::Usage::StorageWrite},
                            {"dst_img", out, graph::Usage::StorageWrite},
                            {"variance_prev", vprev, graph::Usage::StorageRead},
                            {"variance_next", vnext, graph::Usage::StorageWrite},
                            {"ag_frame", ctx.frame_constants(), graph::Usage::BufferRead}},
                   .push = graph::push_bytes(Push{float(ctx.params.number("feedback")),
                                                  float(ctx.params.number("clip_gamma")),
                                                  float(ctx.params.number("depth_tolerance")),
                                                  float(ctx.params.number("still_clip_gamma")),
                                                  float(ctx.params.number("temporal_gamma"))}),
                   .push_members = {AG_PUSH_MEMBER(Push, feedback),
                                    AG_PUSH_MEMBER(Push, clip_gamma),
                                    AG_PUSH_MEMBER(Push, depth_tolerance),
                                    AG_PUSH_MEMBER(Push, still_clip_gamma),
                                    AG_PUSH_MEMBER(Push, temporal_gamma)},
                   .cover = out};
        if (ctx.inputs.count("motion")) {
            p.defines.push_back("HAS_MOTION=1");
            p.uses.push_back({"motion_img", ctx.input("motion"), graph::Usage::StorageRead});
        }
        if (ctx.inputs.count("depth")) {
            auto [dprev, dnext] = ctx.history_image("depth", graph::Format::R32F);
            p.defines.push_back("HAS_DEPTH=1");
            p.uses.push_back({"depth_img", ctx.input("depth"), graph::Usage::StorageRead});
            p.uses.push_back({"depth_prev", dprev, graph::Usage::StorageRead});
            p.uses.push_back({"depth_next", dnext, graph::Usage::StorageWrite});
        }
        ctx.compute("", std::move(p));
        ctx.outputs["color"] = out;
    };
    return t;
}

} // namespace ag::nodes
