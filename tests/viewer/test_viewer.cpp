// afterglow-view under Xvfb (xvfb-run -a): presents with zero validation messages, its
// screenshot equals `afterglow run` of the same graph and scene, hot reload swaps a good
// edit in and keeps the last good graph on a broken one, and a resize mid-run is clean.
// These tests do not skip: without xvfb-run they fail (CI installs xvfb, see
// scripts/install-deps.sh).
#include "engine/config/config.h"
#include "engine/io/exr.h"
#include "engine/io/png.h"
#include "screen_space_graph.h"
#include "support/run_command.h"
#include "support/scratch_dir.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string>

namespace {

using ag::test::run_cli;
using ag::test::run_command;
using ag::test::shell_quote;

// The tone-mapping graph with a chosen operator: no temporal node, so every frame is the
// same and a screenshot after any number of frames can be compared with one CLI frame.
std::string tonemap_graph(const std::string& op, bool tonemap_enabled = true) {
    return R"({ "version": "1.0", "passes": [
      { "id": "tm", "type": "tonemap", "inputs": { "color": "scene.color" },
        "enabled": )" +
           std::string(tonemap_enabled ? "true" : "false") + R"(, "params": { "operator": ")" + op +
           R"(" } },
      { "id": "out", "type": "gamma", "inputs": { "color": "tm.color" } } ],
      "outputs": { "final": "out.color" } })";
}

// Largest difference of any channel, in 8-bit codes (sizes must match).
int max_code_difference(const ag::Image& a, const ag::Image& b) {
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    if (a.width != b.width || a.height != b.height) return 255;
    int worst = 0;
    for (size_t i = 0; i < a.pixel_count(); ++i)
        for (int c = 0; c < 3; ++c)
            worst = std::max(worst, int(std::lround(std::fabs(a.data[i * 4 + size_t(c)] -
                                                              b.data[i * 4 + size_t(c)]) *
                                                    255.0f)));
    return worst;
}

// What the split view at its default divider must show: `left`'s columns [0, width/2),
// `right`'s after.
ag::Image split_at_half(const ag::Image& left, const ag::Image& right) {
    ag::Image out = right;
    for (uint32_t y = 0; y < out.height; ++y)
        for (uint32_t x = 0; x < out.width / 2; ++x)
            std::copy_n(left.at(x, y), out.channels, out.at(x, y));
    return out;
}

class Viewer : public ag::test::ScratchDir {
  protected:
    void SetUp() override {
        ScratchDir::SetUp();
        ::setenv("VK_ICD_FILENAMES", "/usr/share/vulkan/icd.d/lvp_icd.x86_64.json", 0);
        ::setenv("LP_NUM_THREADS", "2", 0);
        ASSERT_TRUE(std::string(AG_XVFB_RUN).size() > 0 && std::filesystem::exists(AG_XVFB_RUN))
            << "xvfb-run is required for the viewer tests (apt-get install xvfb xauth)";
    }
    // -f: an auth file in the scratch directory; without it xvfb-run makes a temporary
    // directory whose clean-up races with the exiting server now and then ("problem while
    // cleaning up temporary directory", exit 5 instead of the viewer's code).
    std::string viewer_command(const std::vector<std::string>& args) const {
        // -n: where -a starts looking for a free display, apart per process, so tests that
        // run in parallel do not race for the same one. --validation: on whatever the
        // environment says (it turns on synchronisation validation on both instances).
        std::string cmd =
            shell_quote(AG_XVFB_RUN) + " -a -n " + std::to_string(100 + ::getpid() % 800) + " -f " +
            shell_quote(file("Xauthority")) + " " + shell_quote(AG_VIEWER_PATH) + " --validation";
        for (const std::string& a : args)
            cmd += " " + shell_quote(a);
        return cmd;
    }
    // The frames came from the recorded GPU path (Pipeline::record into the viewer's own
    // command buffers), not the CPU-image path: `graphs` graphs were recorded, and the
    // pipeline holds no host-visible memory (a CPU-path pipeline's staging is > 0).
    static void expect_record_path(const std::string& out, int graphs) {
        EXPECT_NE(out.find("frame source: record path, " + std::to_string(graphs) +
                           " graphs recorded, pipeline host-visible bytes 0\n"),
                  std::string::npos)
            << out;
    }
    // The viewer's --split screenshot of `graph` is the CLI's image of `left_graph` left of
    // the middle and of `graph` right of it (and the two differ, so the check can fail).
    void expect_split(const std::string& graph, const std::string& left_graph,
                      std::vector<std::string> extra) {
        const std::string shot = file("view.png");
        std::vector<std::string> args = {"--graph",      graph, "--size",  "96x64",
                                         "--frames",     "2",   "--split", "--no-overlay",
                                         "--screenshot", shot};
        args.insert(args.end(), extra.begin(), extra.end());
        const auto v = run_command(viewer_command(args));
        ASSERT_EQ(v.status, 0) << v.out;
        EXPECT_NE(v.out.find("validation: 0 messages"), std::string::npos) << v.out;
        expect_record_path(v.out, 4); // 2 frames, each the graph and its B side
        for (const auto& [g, out] : {std::pair{graph, "g.png"}, std::pair{left_graph, "l.png"}})
            ASSERT_EQ(
                run_cli({"run", "--graph", g, "--size", "96x64", "--output", file(out)}).status, 0);
        const ag::Image right = ag::read_png(file("g.png")), left = ag::read_png(file("l.png"));
        EXPECT_LE(max_code_difference(ag::read_png(shot), split_at_half(left, right)), 1);
        EXPECT_GT(max_code_difference(left, right), 8);
    }
    // Runs the viewer at 96x64 with `args`; each time its output shows the next step's
    // text, does that step's edit; after the last, SIGTERM (the viewer finishes the frame,
    // writes --screenshot and exits 0). Returns everything it printed.
    struct Step {
        std::string wait_for;
        std::function<void()> then;
    };
    std::string run_with_edits(std::vector<std::string> args, const std::vector<Step>& steps) {
        // --frames: a cap, so a viewer that never reloads ends the test instead of hanging it.
        args.insert(args.end(),
                    {"--size", "96x64", "--no-overlay", "--verbose", "--frames", "3000"});
        FILE* p = ::popen((viewer_command(args) + " 2>&1").c_str(), "r");
        EXPECT_NE(p, nullptr);
        if (!p) return "";
        std::string log;
        long pid = 0;
        size_t next = 0;
        char buf[4096];
        while (std::fgets(buf, sizeof buf, p)) {
            const std::string line = buf;
            log += line;
            if (!pid && std::sscanf(line.c_str(), "afterglow-view: pid %ld", &pid) == 1) continue;
            if (next < steps.size() && line.find(steps[next].wait_for) != std::string::npos) {
                steps[next++].then();
                if (next == steps.size() && pid > 0) ::kill(pid_t(pid), SIGTERM);
            }
        }
        const int status = ::pclose(p);
        EXPECT_EQ(next, steps.size()) << "stopped before step " << next << ":\n" << log;
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << log;
        EXPECT_NE(log.find("validation: 0 messages"), std::string::npos) << log;
        return log;
    }
    // Atomically, as an editor that saves by rename does (a half-written file is a
    // different test: the viewer would just report it and try again).
    void replace(const std::string& name, const std::string& text) {
        write(name + ".tmp", text);
        std::filesystem::rename(file(name + ".tmp"), file(name));
    }
};

// The swapchain is B8G8R8A8_UNORM (or R8G8B8A8_UNORM): the graph's display-encoded output
// image is blitted into it (NEAREST, same size: the channel order swapped, a float output
// rounded to nearest UNORM as write_png does), and the screenshot reads it back swizzled to
// RGB, so it must equal the CLI's PNG; 1 code is allowed for the driver's float->UNORM
// rounding (the spec leaves ties to the implementation).
TEST_F(Viewer, DemoSceneFewFramesValidationCleanAndMatchesCli) {
    const std::string shot = file("view.png"), ref = file("ref.png");
    const auto v = run_command(viewer_command(
        {"--size", "128x72", "--frames", "3", "--no-overlay", "--screenshot", shot}));
    ASSERT_EQ(v.status, 0) << v.out;
    EXPECT_NE(v.out.find("validation: 0 messages"), std::string::npos) << v.out;
    expect_record_path(v.out, 3);
    const auto c = run_cli({"run", "--size", "128x72", "--validation", "--output", ref});
    ASSERT_EQ(c.status, 0) << c.out;
    EXPECT_LE(max_code_difference(ag::read_png(shot), ag::read_png(ref)), 1);
}

// The overlay (Dear ImGui through its Vulkan backend) also draws with zero messages, and
// it really is drawn: the screenshot differs from the bare frame.
TEST_F(Viewer, OverlayDrawsWithoutValidationMessages) {
    const std::string shot = file("view.png"), bare = file("bare.png");
    const auto v = run_command(viewer_command(
        {"--size", "320x200", "--frames", "3", "--screenshot", shot, "--screenshot-ui"}));
    ASSERT_EQ(v.status, 0) << v.out;
    EXPECT_NE(v.out.find("validation: 0 messages"), std::string::npos) << v.out;
    const auto b = run_command(viewer_command(
        {"--size", "320x200", "--frames", "1", "--no-overlay", "--screenshot", bare}));
    ASSERT_EQ(b.status, 0) << b.out;
    EXPECT_GT(max_code_difference(ag::read_png(shot), ag::read_png(bare)), 32);
}

// The UI (menu bar and docked panel) is left out of --screenshot unless --screenshot-ui
// asks for it (the frame is read before the overlay draws), and H (--hide-ui-at, its
// scripted twin) hides it from the screen: the screenshot with the UI is then the bare
// frame. A graph without temporal nodes, so frames 1 and 3 are the same image.
TEST_F(Viewer, UiHidesAndIsLeftOutOfScreenshots) {
    const std::string graph = write("g.json", tonemap_graph("aces"));
    auto shot = [&](const std::string& name, std::vector<std::string> extra) {
        std::vector<std::string> args = {"--graph",  graph, "--size",       "320x200",
                                         "--frames", "3",   "--screenshot", file(name)};
        args.insert(args.end(), extra.begin(), extra.end());
        const auto v = run_command(viewer_command(args));
        EXPECT_EQ(v.status, 0) << v.out;
        EXPECT_NE(v.out.find("validation: 0 messages"), std::string::npos) << v.out;
        return ag::read_png(file(name));
    };
    const ag::Image bare = shot("bare.png", {"--no-overlay"});
    EXPECT_LE(max_code_difference(shot("no_ui.png", {}), bare), 1);
    EXPECT_GT(max_code_difference(shot("ui.png", {"--screenshot-ui"}), bare), 32);
    EXPECT_LE(
        max_code_difference(shot("hidden.png", {"--screenshot-ui", "--hide-ui-at", "1"}), bare), 1);
}

// The pixel probe (--probe X,Y: as a click picks it) prints the pixel's value after each
// node, read back as one texel per node output. The oracle: `afterglow run` of the same
// graph with each node's colour declared as an output, written as EXR (half floats: the
// nodes' rgba16f values exactly; gamma's fp32 output rounded, so 2^-10 relative is allowed)
// and the final PNG (gamma's display code: equal). The pixel matters: another pixel's CLI
// value differs.
TEST_F(Viewer, PixelProbeShowsEachNodesValueAsTheCliWritesIt) {
    const std::string nodes = R"({ "version": "1.0", "passes": [
      { "id": "ex", "type": "exposure", "inputs": { "color": "scene.color" },
        "params": { "mode": "fixed", "compensation_ev": 1.0 } },
      { "id": "tm", "type": "tonemap", "inputs": { "color": "ex.color" } },
      { "id": "out", "type": "gamma", "inputs": { "color": "tm.color" } } ],
      "outputs": { "final": "out.color")";
    const std::string graph = write("g.json", nodes + " } }");
    const std::string taps =
        write("taps.json", nodes + R"(, "ex": "ex.color", "tm": "tm.color" } })");
    ASSERT_EQ(
        run_cli({"run", "--graph", taps, "--size", "96x64", "--output", "final=" + file("f.png"),
                 "--output", "ex=" + file("ex.exr"), "--output", "tm=" + file("tm.exr")})
            .status,
        0);
    const uint32_t x = 40, y = 30;
    const auto v = run_command(viewer_command({"--graph", graph, "--size", "96x64", "--frames", "3",
                                               "--no-overlay", "--probe", "40,30"}));
    ASSERT_EQ(v.status, 0) << v.out;
    EXPECT_NE(v.out.find("validation: 0 messages"), std::string::npos) << v.out;
    // "probe 40,30 after ex (exposure): linear r g b, ..., display code a b c"
    auto probed = [&](const std::string& node, const char* field, int n) {
        const std::string head = "probe 40,30 after " + node + " (";
        const size_t at = v.out.find(head);
        EXPECT_NE(at, std::string::npos) << v.out;
        std::array<double, 3> got = {NAN, NAN, NAN};
        if (at == std::string::npos) return got;
        const size_t f = v.out.find(field, at);
        const std::string fmt = std::string(field) + (n == 3 ? " %lf %lf %lf" : "");
        EXPECT_EQ(std::sscanf(v.out.c_str() + f, fmt.c_str(), &got[0], &got[1], &got[2]), 3)
            << v.out.substr(at, 200);
        return got;
    };
    for (const std::string node : {"ex", "tm"}) {
        const ag::ExrFrame exr = ag::read_exr(file(node + ".exr"));
        const size_t i = size_t(y) * exr.width + x, other = 5 * exr.width + 10;
        const std::array<double, 3> got = probed(node, "linear", 3);
        int c = 0;
        for (const char* ch : {"R", "G", "B"}) {
            const double want = exr.channels.at(ch)[i];
            EXPECT_NEAR(got[size_t(c)], want, std::ldexp(std::max(1.0, std::fabs(want)), -10))
                << node << "." << ch;
            ++c;
        }
        EXPECT_GT(std::fabs(exr.channels.at("G")[other] - exr.channels.at("G")[i]), 1e-3);
    }
    const ag::Image png = ag::read_png(file("f.png"));
    const std::array<double, 3> code = probed("out", "display code", 3);
    for (int c = 0; c < 3; ++c)
        EXPECT_EQ(int(code[size_t(c)]), int(std::lround(png.at(x, y)[c] * 255.0f))) << c;
    // A pixel outside the frame, or not a pixel: exit 2 before any window, named.
    for (const char* bad : {"96,10", "1,x", "-1,2"}) {
        const auto r = run_command("env -u DISPLAY " + shell_quote(AG_VIEWER_PATH) +
                                   " --size 96x64 --frames 1 --probe " + shell_quote(bad));
        EXPECT_EQ(r.status, 2) << r.out;
        EXPECT_NE(r.out.find(std::string("--probe ") + bad), std::string::npos) << r.out;
    }
    // The exposure node's output is not the tone-mapped one (the taps are apart).
    EXPECT_GT(std::fabs(probed("ex", "linear", 3)[1] - probed("tm", "linear", 3)[1]), 1e-3);
}

// The error view (--reference): the numbers are `afterglow compare`'s on the same images
// (the reference against the CLI's PNG of the graph, whose codes the viewer's frame has),
// for a PNG reference (LDR-FLIP) and an EXR one (linear, HDR-FLIP). The FLIP heat map
// replaces the frame (the ramp black-red-yellow-white has R >= G >= B everywhere);
// --error-view image shows the frame itself. Bad references: exit 2 or 3, named.
TEST_F(Viewer, ErrorViewMatchesAfterglowCompare) {
    const std::string graph = write("g.json", tonemap_graph("aces"));
    const std::string ref_graph = write("r.json", tonemap_graph("reinhard"));
    const std::string run = file("run.png");
    ASSERT_EQ(run_cli({"run", "--graph", graph, "--size", "96x64", "--output", run}).status, 0);
    for (const std::string& ref : {file("ref.png"), file("ref.exr")}) {
        ASSERT_EQ(run_cli({"run", "--graph", ref_graph, "--size", "96x64", "--output", ref}).status,
                  0);
        const auto c = run_cli({"compare", ref, run});
        ASSERT_EQ(c.status, 0) << c.out;
        double rmse = NAN, flip = NAN;
        ASSERT_EQ(std::sscanf(c.out.c_str() + c.out.find("rmse "), "rmse %lf", &rmse), 1);
        ASSERT_EQ(std::sscanf(c.out.c_str() + c.out.find("flip_mean "), "flip_mean %lf", &flip), 1);
        const std::string shot = file("heat.png");
        const auto v =
            run_command(viewer_command({"--graph", graph, "--size", "96x64", "--frames", "6",
                                        "--no-overlay", "--reference", ref, "--screenshot", shot}));
        ASSERT_EQ(v.status, 0) << v.out;
        EXPECT_NE(v.out.find("validation: 0 messages"), std::string::npos) << v.out;
        const size_t at = v.out.find("error against ");
        ASSERT_NE(at, std::string::npos) << v.out;
        double vr = NAN, vf = NAN;
        ASSERT_EQ(std::sscanf(v.out.c_str() + v.out.find("rmse ", at), "rmse %lf, flip_mean %lf",
                              &vr, &vf),
                  2)
            << v.out;
        // Both print 6 significant digits of the same computation on the same codes.
        EXPECT_NEAR(vr, rmse, 1e-5 * rmse) << ref;
        EXPECT_NEAR(vf, flip, 1e-5 * flip) << ref;
        EXPECT_GT(flip, 0.05) << "the two graphs should differ";
        const ag::Image heat = ag::read_png(shot);
        EXPECT_GT(max_code_difference(heat, ag::read_png(run)), 32);
        for (size_t i = 0; i < heat.pixel_count(); ++i) {
            const float* p = &heat.data[i * heat.channels];
            ASSERT_TRUE(p[0] >= p[1] && p[1] >= p[2]) << "pixel " << i << " is not on the ramp";
        }
    }
    const auto img = run_command(viewer_command(
        {"--graph", graph, "--size", "96x64", "--frames", "3", "--no-overlay", "--reference",
         file("ref.png"), "--error-view", "image", "--screenshot", file("img.png")}));
    ASSERT_EQ(img.status, 0) << img.out;
    EXPECT_LE(max_code_difference(ag::read_png(file("img.png")), ag::read_png(run)), 1);

    auto bad = [&](const std::vector<std::string>& extra, int code, const std::string& named) {
        std::string cmd = "env -u DISPLAY " + shell_quote(AG_VIEWER_PATH) + " --frames 1";
        for (const std::string& a : extra)
            cmd += " " + shell_quote(a);
        const auto r = run_command(cmd);
        EXPECT_EQ(r.status, code) << r.out;
        EXPECT_NE(r.out.find(named), std::string::npos) << r.out;
    };
    bad({"--size", "80x48", "--reference", file("ref.png")}, 2, "ref.png is 96x64");
    bad({"--reference", file("missing.png")}, 3, "missing.png");
    bad({"--reference", write("ref.txt", "x")}, 2, "ref.txt");
    bad({"--reference", file("ref.png"), "--error-view", "heat"}, 2, "--error-view heat");
}

// The scopes are computed on the GPU (--scopes: their counts at exit); the oracle is a CPU
// count in double precision of a known image: an EXR of random colours in [0, 1], shown
// through a gamma-only graph (the frame is its sRGB encoding, which the histogram decodes
// back). Every value is drawn at least 15 % of a bin away from a bin edge in each scope, so
// the float error of the GPU path cannot move a pixel to another bin and the counts must
// be equal, bin for bin (lavapipe's pow, in gamma's encoding and the histogram's decoding,
// is not IEEE-exact: with a 2 % margin a few pixels moved by one bin).
TEST_F(Viewer, ScopesCountAsTheCpuOnAKnownImage) {
    const uint32_t w = 64, h = 32;
    ag::Image img(w, h, 4);
    std::map<size_t, uint32_t> lin, ev, wave, vec;
    uint32_t seed = 12345;
    auto next = [&] {
        seed = seed * 1664525u + 1013904223u;
        return double(seed >> 8) / double(1u << 24);
    };
    auto off_edge = [](double bins) { return std::fabs(bins - std::floor(bins) - 0.5) < 0.35; };
    auto encode = [](double v) {
        return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
    };
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x)
            for (;;) {
                const double r = next(), g = next(), b = next();
                const double d[3] = {encode(r), encode(g), encode(b)};
                const double Y = 0.2126 * r + 0.7152 * g + 0.0722 * b;
                const double e = (std::log2(Y / 0.18) + 12.0) * 16.0;
                const double yd = 0.2126 * d[0] + 0.7152 * d[1] + 0.0722 * d[2];
                const double cb = ((d[2] - yd) / 1.8556 + 0.5) * 128.0;
                const double cr = ((d[0] - yd) / 1.5748 + 0.5) * 128.0;
                if (!off_edge(Y * 256) || !off_edge(e) || !off_edge(d[0] * 128) ||
                    !off_edge(d[1] * 128) || !off_edge(d[2] * 128) || !off_edge(cb) ||
                    !off_edge(cr) || e < 0 || e > 256)
                    continue;
                float* p = img.at(x, y);
                p[0] = float(r), p[1] = float(g), p[2] = float(b), p[3] = 1.0f;
                ++lin[size_t(Y * 256)];
                ++ev[size_t(e)];
                const size_t column = size_t(x) * 256 / w;
                for (size_t c = 0; c < 3; ++c)
                    ++wave[(c * 256 + column) * 128 + size_t(d[c] * 128)];
                ++vec[(127 - size_t(cr)) * 128 + size_t(cb)];
                break;
            }
    ag::write_exr(file("known.exr"), img, false);
    const std::string graph = write("g.json", R"({ "version": "1.0", "passes": [
      { "id": "out", "type": "gamma", "inputs": { "color": "scene.color" } } ],
      "outputs": { "final": "out.color" } })");
    const auto v =
        run_command(viewer_command({"--graph", graph, "--input", file("known.exr"), "--frames", "3",
                                    "--no-overlay", "--scopes", "histogram,waveform,vectorscope"}));
    ASSERT_EQ(v.status, 0) << v.out;
    EXPECT_NE(v.out.find("validation: 0 messages"), std::string::npos) << v.out;
    auto printed = [&](const std::string& name) {
        std::map<size_t, uint32_t> counts;
        const size_t at = v.out.find("scope " + name + " ");
        EXPECT_NE(at, std::string::npos) << name << "\n" << v.out.substr(0, 2000);
        if (at == std::string::npos) return counts;
        std::istringstream line(v.out.substr(at + 7 + name.size(), v.out.find('\n', at) - at));
        size_t i = 0;
        uint32_t n = 0;
        char colon = 0;
        while (line >> i >> colon >> n)
            counts[i] = n;
        return counts;
    };
    EXPECT_EQ(printed("histogram_linear"), lin);
    EXPECT_EQ(printed("histogram_ev"), ev);
    EXPECT_EQ(printed("waveform"), wave);
    EXPECT_EQ(printed("vectorscope"), vec);
    EXPECT_GT(lin.size(), 50u) << "the image should spread over the bins";
}

// Edits the graph file while the viewer runs: a new tone-mapping operator shows in the
// next frames; a broken edit is reported (file and place) and the last good graph keeps
// running. The final screenshot must be the CLI's image of the good edit, which differs
// from the first graph's.
TEST_F(Viewer, HotReloadSwapsGoodEditsAndKeepsLastGoodGraph) {
    const std::string graph = write("g.json", tonemap_graph("reinhard"));
    const std::string shot = file("view.png");
    const std::string log = run_with_edits(
        {"--graph", graph, "--screenshot", shot},
        {{"frame 2 presented", [&] { replace("g.json", tonemap_graph("aces")); }},
         {"reloaded", [&] { replace("g.json", "{ \"version\": \"1.0\", \"passes\": [ oops ] }"); }},
         {"keeping the last good graph", [] {}}});
    if (HasFatalFailure()) return;
    EXPECT_NE(log.find("g.json"), std::string::npos);
    // The broken file's message names the file and the place (line:column).
    EXPECT_NE(log.find("g.json:1:"), std::string::npos) << log;

    const std::string aces = write("aces.json", tonemap_graph("aces"));
    const std::string reinhard = write("reinhard.json", tonemap_graph("reinhard"));
    ASSERT_EQ(
        run_cli({"run", "--graph", aces, "--size", "96x64", "--output", file("a.png")}).status, 0);
    ASSERT_EQ(
        run_cli({"run", "--graph", reinhard, "--size", "96x64", "--output", file("r.png")}).status,
        0);
    const ag::Image view = ag::read_png(shot);
    EXPECT_LE(max_code_difference(view, ag::read_png(file("a.png"))), 1);
    EXPECT_GT(max_code_difference(view, ag::read_png(file("r.png"))), 8);
}

// A LUT the graph uses changes on disk: the graph is rebuilt with the new LUT.
TEST_F(Viewer, HotReloadFollowsTheLutFile) {
    std::filesystem::copy_file(
        std::string(AG_SOURCE_DIR) + "/graph-configs/luts/warm_contrast.cube", file("lut.cube"));
    const std::string graph = write("g.json", R"({ "version": "1.0", "passes": [
      { "id": "tm", "type": "tonemap", "inputs": { "color": "scene.color" } },
      { "id": "grade", "type": "color_grade", "inputs": { "color": "tm.color" },
        "params": { "lut": "lut.cube" } },
      { "id": "out", "type": "gamma", "inputs": { "color": "grade.color" } } ],
      "outputs": { "final": "out.color" } })");
    const std::string warm = file("warm.png");
    ASSERT_EQ(run_cli({"run", "--graph", graph, "--size", "96x64", "--output", warm}).status, 0);
    // The identity as a 2^3 .cube (red fastest).
    const std::string identity = "LUT_3D_SIZE 2\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n"
                                 "0 0 1\n1 0 1\n0 1 1\n1 1 1\n";
    const std::string shot = file("view.png");
    const std::string log = run_with_edits(
        {"--graph", graph, "--screenshot", shot},
        {{"frame 2 presented", [&] { replace("lut.cube", identity); }}, {"reloaded", [] {}}});
    if (HasFatalFailure()) return;
    const std::string ident = file("ident.png");
    ASSERT_EQ(run_cli({"run", "--graph", graph, "--size", "96x64", "--output", ident}).status, 0);
    const ag::Image view = ag::read_png(shot);
    EXPECT_LE(max_code_difference(view, ag::read_png(ident)), 1);
    EXPECT_GT(max_code_difference(view, ag::read_png(warm)), 8) << log;
}

// A resize before frame 3: the swapchain and the graph are rebuilt, no validation
// message, and the last frame is the CLI's image at the new size.
TEST_F(Viewer, ResizeMidRunIsClean) {
    const std::string graph = write("g.json", tonemap_graph("hable"));
    const std::string shot = file("view.png"), ref = file("ref.png");
    const auto v = run_command(
        viewer_command({"--graph", graph, "--size", "128x72", "--frames", "8", "--resize-at",
                        "3:80x48", "--no-overlay", "--screenshot", shot}));
    ASSERT_EQ(v.status, 0) << v.out;
    EXPECT_NE(v.out.find("validation: 0 messages"), std::string::npos) << v.out;
    const auto c = run_cli({"run", "--graph", graph, "--size", "80x48", "--output", ref});
    ASSERT_EQ(c.status, 0) << c.out;
    EXPECT_LE(max_code_difference(ag::read_png(shot), ag::read_png(ref)), 1);
}

// An EXR input goes in as a host image (scene.color, uploaded once) of the recorded graph:
// the default graph on it equals `afterglow run --input` on the same file.
TEST_F(Viewer, ExrInputIsAHostImageAndMatchesCli) {
    const std::string exr = file("in.exr"), shot = file("view.png"), ref = file("ref.png");
    ASSERT_EQ(run_cli({"run", "--size", "96x64", "--output", exr}).status, 0);
    const auto v = run_command(
        viewer_command({"--input", exr, "--frames", "3", "--no-overlay", "--screenshot", shot}));
    ASSERT_EQ(v.status, 0) << v.out;
    EXPECT_NE(v.out.find("validation: 0 messages"), std::string::npos) << v.out;
    expect_record_path(v.out, 3);
    ASSERT_EQ(run_cli({"run", "--input", exr, "--output", ref}).status, 0);
    EXPECT_LE(max_code_difference(ag::read_png(shot), ag::read_png(ref)), 1);
}

// The A/B split: left of the divider the raw scene colour (every node bypassed but
// gamma), right of it the graph; each half equals the CLI's image of that graph.
TEST_F(Viewer, SplitViewShowsRawLeftAndGraphRight) {
    const std::string graph = write("g.json", tonemap_graph("aces"));
    const std::string raw = write("raw.json", tonemap_graph("aces", false));
    expect_split(graph, raw, {});
}

// --compare NODE: the left side is that node's input (it and everything after it bypassed
// but gamma): here the exposed, not yet tone-mapped colour.
TEST_F(Viewer, SplitViewComparesAChosenNodesInput) {
    const std::string exposure = R"({ "version": "1.0", "passes": [
      { "id": "expose", "type": "exposure", "inputs": { "color": "scene.color" },
        "params": { "mode": "fixed", "compensation_ev": 1.0 } },
      { "id": "tm", "type": "tonemap", "inputs": { "color": "expose.color" }ENABLED },
      { "id": "out", "type": "gamma", "inputs": { "color": "tm.color" } } ],
      "outputs": { "final": "out.color" } })";
    auto with = [&](const std::string& enabled) {
        std::string t = exposure;
        t.replace(t.find("ENABLED"), 7, enabled);
        return t;
    };
    const std::string graph = write("g.json", with(""));
    const std::string b = write("b.json", with(R"(, "enabled": false)"));
    expect_split(graph, b, {"--compare", "tm"});
    // An id the graph lacks is a config error.
    const auto bad = run_command("env -u DISPLAY " + shell_quote(AG_VIEWER_PATH) + " --graph " +
                                 shell_quote(graph) + " --compare nope --split --frames 1");
    EXPECT_EQ(bad.status, 2) << bad.out;
}

// --compare-preset: the left side is a saved tuning (a preset file), the right the graph:
// A/B between two tunings, each half the CLI's image of its file.
TEST_F(Viewer, SplitViewComparesTwoPresets) {
    const std::string graph = write("g.json", tonemap_graph("aces"));
    const std::string b = write("b.json", tonemap_graph("reinhard"));
    expect_split(graph, b, {"--compare-preset", b});
}

// Graph edits in the window (--edit: the overlay's node menu, scripted): insert, move and
// remove nodes, then the edited graph is saved (--save) and `afterglow run` renders the
// saved file equal to the viewer's screenshot, which differs from the unedited graph's.
// A bad edit is exit 2, naming it.
TEST_F(Viewer, EditSequenceSavedRendersInTheCliAsOnScreen) {
    const std::string graph = write("g.json", tonemap_graph("aces"));
    const std::string shot = file("view.png"), saved = file("edited.json");
    const auto v = run_command(viewer_command(
        {"--graph", graph, "--size", "96x64", "--frames", "3", "--no-overlay", "--screenshot", shot,
         "--save", saved, "--edit", "insert vignette after tm", "--edit",
         "insert sharpen before tm", "--edit", "up vignette", "--edit", "remove sharpen"}));
    ASSERT_EQ(v.status, 0) << v.out;
    EXPECT_NE(v.out.find("validation: 0 messages"), std::string::npos) << v.out;
    const ag::config::GraphConfig edited = ag::config::load_file(saved);
    std::string order;
    for (const ag::config::NodeDesc& n : edited.nodes)
        order += n.id + " ";
    EXPECT_EQ(order, "vignette tm out ");
    ASSERT_EQ(
        run_cli({"run", "--graph", saved, "--size", "96x64", "--output", file("e.png")}).status, 0);
    ASSERT_EQ(
        run_cli({"run", "--graph", graph, "--size", "96x64", "--output", file("g.png")}).status, 0);
    const ag::Image view = ag::read_png(shot);
    EXPECT_LE(max_code_difference(view, ag::read_png(file("e.png"))), 1);
    EXPECT_GT(max_code_difference(view, ag::read_png(file("g.png"))), 8);
    const auto bad = run_command("env -u DISPLAY " + shell_quote(AG_VIEWER_PATH) + " --graph " +
                                 shell_quote(graph) + " --edit 'shuffle tm' --frames 1");
    EXPECT_EQ(bad.status, 2) << bad.out;
    EXPECT_NE(bad.out.find("shuffle tm"), std::string::npos) << bad.out;
}

// A camera moving between frames is per-frame data of the recorded path (the pose in the
// frame constants): --orbit moves it before every frame after the first, and the graph is
// built once, with no device wait in the frame loop (a rebuild waits for the device). The
// last frame equals `afterglow run` at the camera the viewer ended at (--save-camera writes
// it as a camera file), and differs from the scene's own camera. The graph reads every
// G-buffer slot through ssao, ssr and depth_of_field and has no temporal node (the CLI
// renders one frame).
TEST_F(Viewer, CameraMovesWithoutARebuildAndMatchesCliAtTheNewCamera) {
    const std::string graph = write("g.json", viewer_test::kScreenSpaceGraph);
    const std::string shot = file("view.png"), cam = file("cam.json");
    const auto v = run_command(
        viewer_command({"--graph", graph, "--size", "96x64", "--frames", "4", "--orbit", "6",
                        "--save-camera", cam, "--no-overlay", "--verbose", "--screenshot", shot}));
    ASSERT_EQ(v.status, 0) << v.out;
    EXPECT_NE(v.out.find("validation: 0 messages"), std::string::npos) << v.out;
    EXPECT_NE(v.out.find("frame 3 presented, graph 1\n"), std::string::npos) << v.out;
    EXPECT_NE(v.out.find("graph builds 1, device waits in the frame loop 0\n"), std::string::npos)
        << v.out;
    expect_record_path(v.out, 4);
    ASSERT_EQ(run_cli({"run", "--graph", graph, "--size", "96x64", "--camera", cam, "--output",
                       file("moved.png")})
                  .status,
              0);
    ASSERT_EQ(
        run_cli({"run", "--graph", graph, "--size", "96x64", "--output", file("start.png")}).status,
        0);
    const ag::Image view = ag::read_png(shot);
    EXPECT_LE(max_code_difference(view, ag::read_png(file("moved.png"))), 1);
    EXPECT_GT(max_code_difference(view, ag::read_png(file("start.png"))), 32);
}

// Film grain's noise frame advances with every presented frame (FrameInputs::shot_frame =
// the frame's number), as in a played shot: the third frame (number 2) is the CLI's image
// with the grain's frame offset by 2, not its frame 0.
TEST_F(Viewer, FilmGrainAdvancesWithThePresentedFrame) {
    const std::string graph = std::string(AG_SOURCE_DIR) + "/graph-configs/film_grain.json";
    const std::string shot = file("view.png");
    const auto v = run_command(viewer_command({"--graph", graph, "--size", "96x64", "--frames", "3",
                                               "--no-overlay", "--screenshot", shot}));
    ASSERT_EQ(v.status, 0) << v.out;
    EXPECT_NE(v.out.find("validation: 0 messages"), std::string::npos) << v.out;
    for (const auto& [frame, out] : {std::pair{"0", "f0.png"}, std::pair{"2", "f2.png"}})
        ASSERT_EQ(run_cli({"run", "--graph", graph, "--size", "96x64", "--set",
                           std::string("grain.frame=") + frame, "--output", file(out)})
                      .status,
                  0);
    const ag::Image view = ag::read_png(shot);
    EXPECT_LE(max_code_difference(view, ag::read_png(file("f2.png"))), 1);
    EXPECT_GT(max_code_difference(view, ag::read_png(file("f0.png"))), 8);
}

// An EXR sequence (the CLI's pattern and --frames range) plays in a loop at --fps: a
// scripted run's clock moves 1/60 s a frame, so at 30 fps each sequence frame shows twice
// (1 1 2 2 3 3 1: the loop). New frames are copied in inside the frame's own command
// buffer: one build, no device wait in the loop, no validation message. --pause-at (the
// space key's toggle) holds the frame shown. Each screenshot equals `afterglow run` on the
// file shown.
TEST_F(Viewer, ExrSequencePlaysInALoopAtItsFpsAndPauses) {
    std::filesystem::create_directories(file("seq"));
    for (int k = 1; k <= 3; ++k) {
        ag::Image img(48, 32, 4);
        for (uint32_t y = 0; y < img.height; ++y)
            for (uint32_t x = 0; x < img.width; ++x) {
                float* p = img.at(x, y);
                p[0] = 2.0f * float(k) * float(x) / float(img.width);
                p[1] = float(y) / float(img.height);
                p[2] = 0.4f * float(k);
                p[3] = 1.0f;
            }
        ag::write_exr(file("seq/s.000" + std::to_string(k) + ".exr"), img, false);
    }
    const std::string graph = write("g.json", tonemap_graph("aces"));
    for (int k = 1; k <= 3; ++k)
        ASSERT_EQ(run_cli({"run", "--graph", graph, "--input",
                           file("seq/s.000" + std::to_string(k) + ".exr"), "--output",
                           file("f" + std::to_string(k) + ".png")})
                      .status,
                  0);
    auto frame_lines = [](const std::string& out) {
        std::string shown;
        for (size_t at = out.find(", sequence frame "); at != std::string::npos;
             at = out.find(", sequence frame ", at + 1))
            shown += out.substr(at + 17, out.find('\n', at) - at - 17) + " ";
        return shown;
    };
    const std::string pattern = file("seq/s.####.exr");
    const auto loop = run_command(viewer_command(
        {"--graph", graph, "--input", pattern, "--frames", "1-3", "--frames", "7", "--fps", "30",
         "--verbose", "--no-overlay", "--screenshot", file("a.png")}));
    ASSERT_EQ(loop.status, 0) << loop.out;
    EXPECT_NE(loop.out.find("validation: 0 messages"), std::string::npos) << loop.out;
    EXPECT_EQ(frame_lines(loop.out), "1 1 2 2 3 3 1 ") << loop.out;
    EXPECT_NE(loop.out.find("graph builds 1, device waits in the frame loop 0\n"),
              std::string::npos)
        << loop.out;
    EXPECT_LE(max_code_difference(ag::read_png(file("a.png")), ag::read_png(file("f1.png"))), 1);

    const auto paused = run_command(viewer_command(
        {"--graph", graph, "--input", pattern, "--frames", "1-3", "--frames", "5", "--fps", "60",
         "--pause-at", "2", "--verbose", "--no-overlay", "--screenshot", file("p.png")}));
    ASSERT_EQ(paused.status, 0) << paused.out;
    EXPECT_NE(paused.out.find("validation: 0 messages"), std::string::npos) << paused.out;
    EXPECT_EQ(frame_lines(paused.out), "1 2 2 2 2 ") << paused.out;
    const ag::Image shot = ag::read_png(file("p.png"));
    EXPECT_LE(max_code_difference(shot, ag::read_png(file("f2.png"))), 1);
    EXPECT_GT(max_code_difference(shot, ag::read_png(file("f1.png"))), 8);
    EXPECT_GT(max_code_difference(shot, ag::read_png(file("f3.png"))), 8);
}

TEST_F(Viewer, ExitCodesAsTheCli) {
    // No display: a clear message, exit 4 (not under xvfb-run, DISPLAY removed).
    const auto nd = run_command("env -u DISPLAY -u WAYLAND_DISPLAY " + shell_quote(AG_VIEWER_PATH) +
                                " --frames 1");
    EXPECT_EQ(nd.status, 4) << nd.out;
    EXPECT_NE(nd.out.find("no display"), std::string::npos) << nd.out;
    // Bad arguments and bad config: 2, naming the problem, before any window opens.
    const auto bad = run_command(shell_quote(AG_VIEWER_PATH) + " --frames many");
    EXPECT_EQ(bad.status, 2) << bad.out;
    const std::string broken = write("broken.json", "{ \"passes\": [ }");
    // Config and input errors come before any window: no display needed.
    const auto cfg = run_command("env -u DISPLAY " + shell_quote(AG_VIEWER_PATH) + " --graph " +
                                 shell_quote(broken) + " --frames 1");
    EXPECT_EQ(cfg.status, 2) << cfg.out;
    EXPECT_NE(cfg.out.find("broken.json"), std::string::npos) << cfg.out;
    // Bad input data: 3.
    const std::string exr = write("bad.exr", "not an exr");
    const auto in = run_command("env -u DISPLAY " + shell_quote(AG_VIEWER_PATH) + " --input " +
                                shell_quote(exr) + " --frames 1");
    EXPECT_EQ(in.status, 3) << in.out;
    // A sequence pattern that matches nothing: 3; a frame range without a sequence: 2.
    const auto none = run_command("env -u DISPLAY " + shell_quote(AG_VIEWER_PATH) + " --input " +
                                  shell_quote(file("none.####.exr")) + " --frames 1");
    EXPECT_EQ(none.status, 3) << none.out;
    EXPECT_NE(none.out.find("none.####.exr"), std::string::npos) << none.out;
    const auto range = run_command(shell_quote(AG_VIEWER_PATH) + " --frames 1-3");
    EXPECT_EQ(range.status, 2) << range.out;
}

} // namespace

// The temporal nodes on a moving camera (issue 22, item 6): motion_blur blurs what the
// orbit moves (scene.motion comes from the raster and this and the last frame's pose), so
// the last frame differs from the CLI's sharp single frame at the same camera, and with
// the camera still it equals that frame (zero motion: the node copies). taa runs on the
// same orbit with its jitter picked by the pipeline. Each is built once, under validation.
TEST_F(Viewer, MotionBlurAndTaaRunOnAMovingCamera) {
    const std::string blur = std::string(AG_SOURCE_DIR) + "/graph-configs/motion_blur.json";
    const std::string taa = std::string(AG_SOURCE_DIR) + "/graph-configs/taa.json";
    auto view = [&](const std::string& graph, const char* orbit, const std::string& shot,
                    const std::string& cam) {
        const auto v = run_command(
            viewer_command({"--graph", graph, "--size", "96x64", "--frames", "4", "--orbit", orbit,
                            "--save-camera", cam, "--no-overlay", "--screenshot", shot}));
        EXPECT_EQ(v.status, 0) << v.out;
        EXPECT_NE(v.out.find("validation: 0 messages"), std::string::npos) << v.out;
        EXPECT_NE(v.out.find("graph builds 1, device waits in the frame loop 0\n"),
                  std::string::npos)
            << v.out;
    };
    auto cli_at = [&](const std::string& graph, const std::string& cam, const std::string& out) {
        ASSERT_EQ(run_cli({"run", "--graph", graph, "--size", "96x64", "--camera", cam, "--output",
                           file(out)})
                      .status,
                  0);
    };
    view(blur, "6", file("moving.png"), file("moving.json"));
    cli_at(blur, file("moving.json"), "sharp.png");
    EXPECT_GT(
        max_code_difference(ag::read_png(file("moving.png")), ag::read_png(file("sharp.png"))), 8)
        << "the orbit left no blur";
    view(blur, "0", file("still.png"), file("still.json"));
    cli_at(blur, file("still.json"), "still_cli.png");
    EXPECT_LE(
        max_code_difference(ag::read_png(file("still.png")), ag::read_png(file("still_cli.png"))),
        1);
    view(taa, "6", file("taa.png"), file("taa.json"));
}
