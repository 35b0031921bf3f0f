// The TAA section of afterglow-bench (--taa [--taa-image out.png]: speed at --size, errors
// at --scene-size, whose truth renders every frame 64 times): the taa node's cost per frame in
// copies beside FXAA's and the motion it reads, and its error against the supersampled truth
// (tests/support/taa_measures.h) on the demo scene: a still camera after 1, 4, 8 and 16
// frames, the orbit of 24 frames (edges, disoccluded pixels), and the thin lines'
// frame-to-frame change. docs/performance.md quotes its output.
#include "rows.h"
#include "support/taa_measures.h"

#include "engine/io/png.h"
#include "engine/metrics/colour.h"
#include "engine/scene/demo_scene.h"

#include <algorithm>
#include <cstdio>

namespace ag::bench {

namespace {

// One timed graph on the demo scene; each row of it sums the passes named `prefix` or
// `prefix.*`.
struct Timed {
    std::unique_ptr<Pipeline> pipeline;
    std::vector<std::pair<std::string, std::string>> rows; // label, prefix
    std::vector<std::vector<double>> ms;                   // per row, per run
};

// The still camera's images side by side (no AA, FXAA, TAA after 16 frames, the truth), a
// crop of `crop` pixels around the image centre, each pixel `zoom` x zoom, sRGB-encoded.
void write_strip(const std::string& path, const test::taa::Still& st, uint32_t crop, int zoom) {
    const Image* parts[4] = {&st.none_img, &st.fxaa_img, &st.taa_img, &st.truth_img};
    const uint32_t cw = std::min(crop, st.none_img.width), ch = std::min(crop, st.none_img.height);
    const uint32_t x0 = (st.none_img.width - cw) / 2, y0 = (st.none_img.height - ch) / 2;
    const uint32_t gap = 2, z = uint32_t(zoom);
    Image out(4 * cw * z + 3 * gap, ch * z, 3, 1.0f);
    for (int k = 0; k < 4; ++k)
        for (uint32_t y = 0; y < ch * z; ++y)
            for (uint32_t x = 0; x < cw * z; ++x) {
                const float* v = parts[k]->at(x0 + x / z, y0 + y / z);
                float* o = out.at(uint32_t(k) * (cw * z + gap) + x, y);
                for (int c = 0; c < 3; ++c)
                    o[c] = float(metrics::linear_to_srgb(std::clamp(double(v[c]), 0.0, 1.0)));
            }
    write_png(path, out);
}

double median_of(std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}

std::string graph(const std::string& passes, const std::string& out) {
    return R"({"version": "1.0", "passes": [)" + passes + R"(], "outputs": {"final": ")" + out +
           R"("}})";
}

} // namespace

void taa_section(vk::Context& ctx, vk::ShaderCompiler& shaders, uint32_t w, uint32_t h,
                 uint32_t measure_w, uint32_t measure_h, int runs, const std::string& image) {
    const scene::Scene s = scene::demo_scene();
    const config::SceneInfo info = test::taa::scene_info(s, w, h);
    std::vector<Timed> timed;
    auto add = [&](const std::string& text, std::vector<std::pair<std::string, std::string>> rows) {
        auto p = std::make_unique<Pipeline>(ctx, shaders, config::parse(text, "bench:taa"), info);
        const size_t n = rows.size();
        timed.push_back({std::move(p), std::move(rows), std::vector<std::vector<double>>(n)});
    };
    add(graph(R"({"id": "copy", "type": "exposure", "inputs": {"color": "scene.color"},
              "params": {"mode": "fixed", "compensation_ev": 0}})",
              "copy.color"),
        {{"copy", "copy"}});
    add(graph(R"({"id": "aa", "type": "taa", "inputs": {"color": "scene.color",
              "motion": "scene.motion", "depth": "scene.depth"}})",
              "aa.color"),
        {{"taa (defaults)", "aa"}, {"motion from depth (taa's input)", "scene.motion_from_depth"}});
    add(graph(R"({"id": "tm", "type": "tonemap", "inputs": {"color": "scene.color"}},
              {"id": "fx", "type": "fxaa", "inputs": {"color": "tm.color"},
               "params": {"input": "linear"}})",
              "fx.color"),
        {{"fxaa (fxaa.json)", "fx"}});
    for (Timed& t : timed)
        t.pipeline->run({}); // first dispatches, caches
    // Round-robin, so a drift of the machine's speed affects every row alike.
    for (int r = 0; r < runs; ++r)
        for (Timed& t : timed) {
            t.pipeline->run({});
            for (size_t i = 0; i < t.rows.size(); ++i) {
                const std::string& prefix = t.rows[i].second;
                double sum = 0;
                for (const graph::PassTiming& p : t.pipeline->timings())
                    if (p.name == prefix || p.name.rfind(prefix + ".", 0) == 0) sum += p.ms;
                t.ms[i].push_back(sum);
            }
        }
    const double copy_ms = median_of(timed[0].ms[0]);
    std::printf("\n## taa (demo scene, %ux%u, %d runs; device: %s)\n\n", w, h, runs,
                ctx.device_description().c_str());
    std::printf("| pass | ms (median) | copies |\n|---|---|---|\n");
    for (const Timed& t : timed)
        for (size_t i = 0; i < t.rows.size(); ++i)
            std::printf("| %s | %.3f | %.2f |\n", t.rows[i].first.c_str(), median_of(t.ms[i]),
                        median_of(t.ms[i]) / copy_ms);
    timed.clear();

    // The errors at their own size: the truth is 64 renders of every frame.
    w = measure_w, h = measure_h;
    const test::taa::Still st = test::taa::still_camera(ctx, shaders, s, w, h);
    std::printf("\nStill camera, %ux%u, edge RMSE (display-referred linear, %zu edge pixels):\n\n",
                w, h, st.edge_px);
    std::printf("| method | edge RMSE |\n|---|---|\n| no AA | %.4f |\n| FXAA | %.4f |\n", st.none,
                st.fxaa);
    for (int i = 0; i < 4; ++i)
        std::printf("| TAA, %d frames | %.4f |\n", test::taa::kStillFrames[i], st.taa[i]);
    if (!image.empty()) {
        write_strip(image, st, 96, 3);
        std::printf("\nwrote %s (no AA | FXAA | TAA, 16 frames | truth)\n", image.c_str());
    }
    const test::taa::Path p = test::taa::orbit(ctx, shaders, s, {0.0f, 0.5f, -4.0f}, 0.5, w, h);
    std::printf("\nOrbit, 24 frames at 0.5 deg/frame, mean over frames %d-23:\n\n"
                "| method | edge RMSE | RMSE in pixels disoccluded in the last %d frames |\n"
                "|---|---|---|\n| no AA | %.4f | %.4f |\n| TAA | %.4f | %.4f |\n",
                test::taa::kPathSettle, test::taa::kFreshFrames, p.edge_none, p.ghost_none,
                p.edge_taa, p.ghost_taa);
    const test::taa::Stability sb =
        test::taa::stability(ctx, shaders, test::taa::thin_lines(h), w, h);
    std::printf("\nThin lines (0.3 px), still camera, RMS frame-to-frame change, frames 16-31: "
                "jittered input %.4f, TAA %.4f (%.2fx)\n",
                sb.input, sb.taa, sb.taa / sb.input);
}

} // namespace ag::bench
