// The temporal ssr section of afterglow-bench (--ssr-temporal: speed at --size, errors at
// --scene-size): the ssr node's cost per steady frame in copies (its trace and its
// upsample/resolve apart) on the demo scene's G-buffer, single-frame against temporal and
// against the Hi-Z walk; and its errors against the ray-traced mirror
// reflection (tests/support/ssr_temporal_measures.h, what tests/unit/test_ssr_temporal.cpp
// asserts on) after 1 and 4 frames of a still camera and along a moving camera, with the
// disoccluded pixels apart. docs/performance.md quotes its output.
#include "rows.h"
#include "support/ssr_temporal_measures.h"

#include "engine/scene/demo_scene.h"

#include <algorithm>
#include <cstdio>
#include <memory>

namespace ag::bench {

namespace {

struct Setting {
    const char* label;
    const char* params;
};

// The settings compared, the shipped default (the single-frame path) first.
const Setting kSettings[] = {
    {"dda, temporal off (default: the single-frame path)", "{}"},
    {"dda, temporal auto (32 steps)", R"({"temporal": "auto"})"},
    {"dda, temporal auto, 16 steps", R"({"temporal": "auto", "temporal_max_steps": 16})"},
    {"dda, temporal auto, 24 steps", R"({"temporal": "auto", "temporal_max_steps": 24})"},
    {"dda, temporal auto, 64 steps", R"({"temporal": "auto", "temporal_max_steps": 64})"},
    {"dda, resolution full (where temporal converges on a still camera)",
     R"({"resolution": "full"})"},
    {"hiz, temporal off", R"({"method": "hiz"})"},
    {"hiz, temporal auto", R"({"method": "hiz", "temporal": "auto"})"},
};

double median_of(std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}

// The demo scene's G-buffer (colour, depth, normals; no material, so every surface reflects,
// as on a frame read from a file) into ssr with `params`, or the copy pass.
std::string graph(const char* params) {
    if (!params)
        return R"({"version": "1.0", "passes": [{"id": "copy", "type": "exposure", "inputs":)"
               R"( {"color": "scene.color"}, "params": {"mode": "fixed", "compensation_ev": 0}}],)"
               R"( "outputs": {"final": "copy.color"}})";
    return std::string(R"({"version": "1.0", "passes": [{"id": "fx", "type": "ssr", "inputs":)"
                       R"( {"color": "scene.color", "depth": "scene.depth", "normal":)"
                       R"( "scene.normal"}, "params": )") +
           params + R"(}], "outputs": {"final": "fx.color"}})";
}

void print_scores(const test::SsrScore& s) {
    std::printf(" %.4f | %.4f | %.4f |", s.rmse, test::ssr_temporal::misses(s),
                test::ssr_temporal::false_share(s));
}

} // namespace

void ssr_temporal_section(vk::Context& ctx, vk::ShaderCompiler& shaders, uint32_t w, uint32_t h,
                          uint32_t measure_w, uint32_t measure_h, int runs) {
    namespace st = test::ssr_temporal;
    const scene::Scene s = scene::demo_scene();
    config::SceneInfo info;
    info.width = w;
    info.height = h;
    info.scene = &s;
    info.camera = s.camera;
    struct Timed {
        std::string label;
        std::unique_ptr<Pipeline> pipeline;
        bool moving = false;             // the camera dollies sideways 4 cm a frame
        std::vector<double> trace, rest; // fx.trace (+ fx.hiz*), the other fx passes
    };
    std::vector<Timed> timed;
    auto add = [&](const std::string& label, const char* params, bool moving) {
        timed.push_back(
            {label,
             std::make_unique<Pipeline>(ctx, shaders, config::parse(graph(params), "bench"), info),
             moving,
             {},
             {}});
    };
    add("copy", nullptr, false);
    for (const Setting& set : kSettings)
        add(set.label, set.params, false);
    // A moving camera costs the temporal resolve its upsample everywhere (the reprojection
    // needs each pixel's hit distance): its cost beside the still camera's.
    add("dda, temporal off, camera moving", kSettings[0].params, true);
    add("dda, temporal auto, camera moving", kSettings[1].params, true);
    const std::vector<scene::Mat4> poses = st::strafe(s, size_t(runs) + 1, 0.04f);
    auto frame = [&](const Timed& t, int r) {
        FrameInputs fi;
        if (t.moving) fi.camera_pose = poses[size_t(r) + 1];
        return fi;
    };
    for (Timed& t : timed) // the first frame (the single-frame path under auto), caches
        t.pipeline->run({});
    // Round-robin, so a drift of the machine's speed affects every row alike; every run after
    // the first has a valid history.
    for (int r = 0; r < runs; ++r)
        for (Timed& t : timed) {
            t.pipeline->run(frame(t, r));
            double trace = 0, rest = 0;
            for (const graph::PassTiming& p : t.pipeline->timings()) {
                if (p.name == "copy") rest += p.ms;
                if (p.name.rfind("fx.trace", 0) == 0 || p.name.rfind("fx.hiz", 0) == 0)
                    trace += p.ms;
                else if (p.name == "fx" || p.name.rfind("fx.", 0) == 0)
                    rest += p.ms;
            }
            t.trace.push_back(trace);
            t.rest.push_back(rest);
        }
    const double copy_ms = median_of(timed[0].rest);
    std::printf("\n## ssr, temporal (demo scene G-buffer without material, %ux%u, %d steady runs; "
                "device: %s; copy %.2f ms)\n\n",
                w, h, runs, ctx.device_description().c_str(), copy_ms);
    std::printf("| setting | trace (+ hiz) copies | upsample/resolve copies | ssr copies |\n"
                "|---|---|---|---|\n");
    for (size_t i = 1; i < timed.size(); ++i) {
        const double tr = median_of(timed[i].trace), re = median_of(timed[i].rest);
        std::printf("| %s | %.2f | %.2f | %.2f |\n", timed[i].label.c_str(), tr / copy_ms,
                    re / copy_ms, (tr + re) / copy_ms);
    }
    timed.clear();

    // The errors at their own size, on the mirror-floor scene and the demo scene.
    for (const auto& [name, scn] : {std::pair{"mirror_floor", test::mirror_floor_scene()},
                                    std::pair{"demo", scene::demo_scene()}}) {
        const std::vector<st::Frame> still =
            st::trace_path(scn, st::still(scn, 4), measure_w, measure_h, 0);
        const std::vector<st::Frame> path =
            st::trace_path(scn, st::strafe(scn, 8, 0.04f), measure_w, measure_h, 0);
        std::printf("\nErrors, %s, %ux%u (rmse: radiance where both hit; misses: true hits not "
                    "found; false: false hits / true hits):\n\n",
                    name, measure_w, measure_h);
        std::printf("| setting | still 1: rmse | misses | false | still 4: rmse | misses | false "
                    "| moving, frames 4-8: rmse | misses | false | disoccluded, frames 2-8: rmse "
                    "| misses | false |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
        for (const Setting& set : kSettings) {
            const auto a = st::run(ctx, shaders, still, set.params);
            const auto m = st::run(ctx, shaders, path, set.params);
            // The moving frames: the mean of each measure over the frames from `first` on.
            auto mean = [&](size_t first, bool disoccluded) {
                double rmse = 0, miss = 0, fals = 0;
                size_t n = 0;
                for (size_t i = first; i < m.size(); ++i) {
                    const test::SsrScore& x = disoccluded ? m[i].disoccluded : m[i].all;
                    if (x.truth_hits == 0) continue;
                    rmse += x.rmse, miss += st::misses(x), fals += st::false_share(x), ++n;
                }
                std::printf(" %.4f | %.4f | %.4f |", n ? rmse / n : 0, n ? miss / n : 0,
                            n ? fals / n : 0);
            };
            std::printf("| %s |", set.label);
            print_scores(a[0].all);
            print_scores(a[3].all);
            mean(3, false);
            mean(1, true);
            std::printf("\n");
            std::fflush(stdout);
        }
    }
}

} // namespace ag::bench
