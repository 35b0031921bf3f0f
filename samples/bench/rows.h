#pragma once
// A row of the speed-against-error report: one node at one setting, the graph that runs it,
// and how its output is measured. Each family of effects supplies its rows from its own
// file (rows_<family>.cpp); bench.cpp runs them all.
#include "engine/io/image.h"
#include "engine/pipeline.h"
#include "engine/scene/scene.h"

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace ag::bench {

using Reference = std::function<void(const double in[3], double out[3])>;

// One measured error of an output: `label` is appended to the row's setting ("" for the
// whole image; "silhouettes", "interiors" for a split).
struct Measure {
    std::string label;
    double rmse = 0, max = 0;
    std::string unit = {}; // empty: the row's ("linear" or "8-bit codes")
    // Error as seen, for display-referred rows (engine/metrics; NaN: not measured): mean
    // LDR-FLIP at 67 PPD and the 99th percentile of CIEDE2000, on the display encoding.
    double flip_mean = NAN, de2000_p99 = NAN;
};

struct Row {
    std::string node, setting;
    // One or more passes, comma-separated; the node under test has id "fx", and the timed
    // passes are "fx" and "fx.*". Inputs come from scene.* (the test frame, or `scene`).
    std::string pass_json;
    Reference reference; // per pixel, on the sanitised input
    bool display_encoded = false;
    bool is_default = false;
    int max_runs = 0; // > 0: at most this many timed runs (for the slow baselines)
    // Rows of one group approximate the same ground truth, so the Pareto check compares
    // them; empty: the node. A Measure's label is appended ("<group> [<label>]").
    std::string group = {};
    // Why a default that is off its group's front is the default anyway (for the report).
    std::string note = {};
    // Optional, for effects that are not per-pixel maps (they depend on the position or the
    // neighbourhood): the whole expected image from the sanitised input; `reference` is
    // then unused.
    std::function<Image(const Image&)> image_reference = {};
    // Optional: the row's own input (width, height) instead of the test frame.
    std::function<Image(uint32_t, uint32_t)> input = {};
    // Scene rows, either of:
    //  - `scene`: the graph renders this scene with its camera (the G-buffer pass "scene",
    //    not timed) at the scene size instead of reading an image;
    //  - `scene_input`: given images (e.g. the ray tracer's own primary colour, depth and
    //    normals, so the error is the screen-space method's alone) with their camera.
    // `measure` judges the output.
    const scene::Scene* scene = nullptr;
    struct SceneInput {
        FrameInputs frame; // colour, and depth / normals where given; at the scene size
        scene::Camera camera;
    };
    std::function<const SceneInput&()> scene_input = {};
    std::string output = "fx.color"; // the reference the graph outputs
    // Optional: measures the output itself (scene rows must set it); overrides
    // reference/image_reference. Each Measure becomes a line of the report, same timing.
    std::function<std::vector<Measure>(const Image& out)> measure = {};
    // Linear output meant for display as it is (after a tone map, in [0,1]): its perceptual
    // columns are measured on its sRGB encoding. Rows with display_encoded get them as is.
    bool display_referred = false;
};

// What the row families may depend on.
struct Settings {
    uint32_t width = 1920, height = 1080;           // image rows
    uint32_t scene_width = 960, scene_height = 540; // scene rows (their ground truth is ray traced)
    std::string cache_dir = "build/bench-cache";    // ray-traced ground truths, reused
};

void hdr_rows(std::vector<Row>& r, const Settings& s);
void hdr_output_rows(std::vector<Row>& r, const Settings& s);
void bloom_rows(std::vector<Row>& r, const Settings& s);
void camera_rows(std::vector<Row>& r, const Settings& s);
void grade_rows(std::vector<Row>& r, const Settings& s);
void ssao_rows(std::vector<Row>& r, const Settings& s);
void ssr_rows(std::vector<Row>& r, const Settings& s);
void dof_rows(std::vector<Row>& r, const Settings& s);
void fog_rows(std::vector<Row>& r, const Settings& s);
void motion_blur_rows(std::vector<Row>& r, const Settings& s);
void ocio_rows(std::vector<Row>& r, const Settings& s);

// A ground truth image computed once and kept as an EXR under settings.cache_dir/<key>.exr
// (the key must name everything it depends on: scene, size, samples, settings).
Image cached_truth(const Settings& s, const std::string& key, const std::function<Image()>& make);

// RMSE and max over the first `channels` channels of the pixels where mask (if given, 1
// channel) is > 0.5; `scale` multiplies the differences (255 for 8-bit codes).
Measure compare(const std::string& label, const Image& got, const Image& want, int channels,
                const Image* mask = nullptr, double scale = 1.0);

} // namespace ag::bench
