// `afterglow run` on sequences as a user meets it: patterns and directories in, history
// carried across frames, every output written, bad input refused with the right exit code,
// --resume, --keep-going, and shards (--shard, Slurm array variables) that equal one run.
// Tiny frames (32x32 .. 64x64), so each CLI run costs about a second on lavapipe.
#include "engine/io/exr.h"
#include "engine/io/exr_layers.h"
#include "engine/io/png.h"
#include "support/camera_reference.h"
#include "support/cli_checks.h"
#include "support/run_command.h"
#include "support/scratch_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using ag::test::code_difference;
using ag::test::run_cli;
using Result = ag::test::CommandResult;

namespace {

void make_parent(const std::string& path) {
    fs::create_directories(fs::path(path).parent_path());
}

// A frame of constant colour v (R = v, G = v / 2, B = v / 4).
void write_flat(const std::string& path, uint32_t w, uint32_t h, float v) {
    make_parent(path);
    std::map<std::string, std::vector<float>> ch;
    ch["R"] = std::vector<float>(size_t(w) * h, v);
    ch["G"] = std::vector<float>(size_t(w) * h, v / 2);
    ch["B"] = std::vector<float>(size_t(w) * h, v / 4);
    ag::write_exr_channels(path, w, h, ch, false);
}

// Frame k of a moving shot: a gradient whose brightness swings over 3 EV and a bright
// square moving 3 px a frame, so exposure adapts and the trail leaves a wake.
void write_shot_frame(const std::string& path, uint32_t size, int k) {
    make_parent(path);
    std::map<std::string, std::vector<float>> ch;
    for (const char* c : {"R", "G", "B"})
        ch[c].resize(size_t(size) * size);
    const float level = 0.18f * std::exp2(1.5f * std::sin(float(k) * 0.7f));
    for (uint32_t y = 0; y < size; ++y)
        for (uint32_t x = 0; x < size; ++x) {
            const size_t i = size_t(y) * size + x;
            const bool square = int(x) >= (3 * k) % int(size) && int(x) < (3 * k) % int(size) + 8 &&
                                y >= size / 3 && y < size / 3 + 8;
            const float v = square ? 20.0f : level * (0.25f + float(x + y) / float(2 * size));
            ch["R"][i] = v;
            ch["G"][i] = v * 0.8f;
            ch["B"][i] = v * 0.6f;
        }
    ag::write_exr_channels(path, size, size, ch, false);
}

const char* kTrailGraph = R"({"version": "1.0", "passes": [
    {"id": "trail", "type": "trail", "inputs": {"color": "scene.color"},
     "params": {"alpha": 0.25}}],
  "outputs": {"final": "trail.color"}})";

const char* kTwoOutputs = R"({"version": "1.0", "passes": [
    {"id": "tm", "type": "tonemap", "inputs": {"color": "scene.color"}},
    {"id": "out", "type": "gamma", "inputs": {"color": "tm.color"}}],
  "outputs": {"final": "out.color", "linear": "tm.color"}})";

// Exposure with eye adaptation, a trail and film grain: the temporal graph of the shard test.
const char* kTemporalGraph = R"({"version": "1.0", "passes": [
    {"id": "expose", "type": "exposure", "inputs": {"color": "scene.color"},
     "params": {"mode": "auto_average", "speed_up": 24, "speed_down": 24}},
    {"id": "trail", "type": "trail", "inputs": {"color": "expose.color"},
     "params": {"alpha": 0.5}},
    {"id": "tm", "type": "tonemap", "inputs": {"color": "trail.color"}},
    {"id": "grain", "type": "film_grain", "inputs": {"color": "tm.color"},
     "params": {"intensity": 0.1, "seed": 3}},
    {"id": "out", "type": "gamma", "inputs": {"color": "grain.color"}}],
  "outputs": {"final": "out.color"}})";

class Sequence : public ag::test::ScratchDir {
  protected:
    std::string frame(const std::string& stem, int n, const std::string& ext) const {
        char b[16];
        std::snprintf(b, sizeof b, ".%04d", n);
        return file(stem + b + ext);
    }
};

} // namespace

// History is carried from frame to frame with dt = 1 / fps: the trail's fp64 recurrence
// x += a (t - x), a = 1 - (1 - alpha)^(60 dt), first frame x = t.
TEST_F(Sequence, TrailCarriesHistoryAcrossFrames) {
    write("g.json", kTrailGraph);
    const std::vector<float> v = {1.0f, 0.0f, 0.0f, 2.0f, 2.0f};
    for (size_t k = 0; k < v.size(); ++k)
        write_flat(frame("in/beauty", 1001 + int(k), ".exr"), 32, 32, v[k]);
    const Result r =
        run_cli({"run", "--graph", file("g.json"), "--input", file("in/beauty.####.exr"),
                 "--output", file("out/trail.%04d.exr"), "--fps", "30"});
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_HAS(r.out, "wrote 5 frames");
    EXPECT_HAS(r.out, "frame 1003 (3/5)"); // not a terminal: one line per frame
    const double a = 1.0 - std::pow(1.0 - 0.25, 60.0 / 30.0);
    double x = v[0];
    for (size_t k = 0; k < v.size(); ++k) {
        if (k > 0) x += a * (v[k] - x);
        const ag::ExrFrame out = ag::read_exr(frame("out/trail", 1001 + int(k), ".exr"));
        // fp16 output: relative error <= 2^-11.
        EXPECT_NEAR(out.channels.at("R")[100], x, 1e-3 * std::max(1.0, x)) << "frame " << k;
        EXPECT_NEAR(out.channels.at("G")[100], x / 2, 1e-3 * std::max(1.0, x)) << "frame " << k;
    }
    // --fps is the time step: at 60 fps the second frame moves by alpha itself.
    const Result r60 = run_cli({"run", "--graph", file("g.json"), "--input",
                                file("in/beauty.####.exr"), "--frames", "1001-1002", "--output",
                                file("o60/t.####.exr"), "--fps", "60", "--quiet"});
    ASSERT_EQ(r60.status, 0) << r60.out;
    EXPECT_EQ(r60.out.find("frame 1001 ("), std::string::npos) << "--quiet: no progress";
    EXPECT_NEAR(ag::read_exr(frame("o60/t", 1002, ".exr")).channels.at("R")[0], 0.75, 1e-3);
}

// A directory takes its sorted EXRs; --frames A-BxS steps (dt = S / fps).
TEST_F(Sequence, DirectoryInputAndSteppedRange) {
    write("g.json", kTrailGraph);
    for (int k = 1; k <= 5; ++k)
        write_flat(frame("shot/f", k, ".exr"), 16, 16, float(k));
    const Result r = run_cli({"run", "--graph", file("g.json"), "--input", file("shot"), "--frames",
                              "1-5x2", "--output", file("o/f.####.exr"), "--timings"});
    ASSERT_EQ(r.status, 0) << r.out;
    // --timings: the slowest passes on each line (their order is the machine's: trail and
    // the sanitiser take about the same time here).
    const size_t slowest = r.out.find("; slowest: ");
    ASSERT_NE(slowest, std::string::npos) << r.out;
    EXPECT_NE(r.out.substr(slowest, r.out.find('\n', slowest) - slowest).find("trail "),
              std::string::npos)
        << r.out;
    EXPECT_TRUE(fs::exists(frame("o/f", 1, ".exr")));
    EXPECT_TRUE(fs::exists(frame("o/f", 3, ".exr")));
    EXPECT_TRUE(fs::exists(frame("o/f", 5, ".exr")));
    EXPECT_FALSE(fs::exists(frame("o/f", 2, ".exr")));
    // Frame 3 follows frame 1 after 2/24 s.
    const double a = 1.0 - std::pow(0.75, 60.0 * 2 / 24);
    EXPECT_NEAR(ag::read_exr(frame("o/f", 3, ".exr")).channels.at("R")[0], 1 + a * 2, 2e-3);
}

TEST_F(Sequence, BadSequencesAreRefused) {
    write("g.json", kTrailGraph);
    for (int k : {1, 2, 4})
        write_flat(frame("in/f", k, ".exr"), 16, 16, 1.0f);
    // A pattern that matches nothing: exit 3.
    Result r = run_cli({"run", "--graph", file("g.json"), "--input", file("none.####.exr"),
                        "--output", file("o.####.png")});
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_HAS(r.out, "the pattern matches no file");
    // Holes: exit 3 naming the first missing frame; nothing written.
    r = run_cli({"run", "--graph", file("g.json"), "--input", file("in/f.####.exr"), "--output",
                 file("o/f.####.png")});
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_HAS(r.out, "frame 3 is missing");
    EXPECT_FALSE(fs::exists(file("o")));
    // An output without a frame token for several frames: exit 2.
    r = run_cli({"run", "--graph", file("g.json"), "--input", file("in/f.####.exr"), "--frames",
                 "1-2", "--output", file("o.png")});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "needs a frame token in the output path");
    // Mixed sizes: exit 3 naming the first odd frame; the frames before it are written whole.
    write_flat(frame("in/f", 3, ".exr"), 16, 8, 1.0f);
    write_flat(frame("in/f", 5, ".exr"), 8, 8, 1.0f);
    r = run_cli({"run", "--graph", file("g.json"), "--input", file("in/f.####.exr"), "--output",
                 file("o/f.####.png")});
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_HAS(r.out, "frame 3: " + frame("in/f", 3, ".exr") +
                          " is 16x8, the sequence's first "
                          "frame (1, ");
    EXPECT_TRUE(fs::exists(frame("o/f", 1, ".png")));
    EXPECT_TRUE(fs::exists(frame("o/f", 2, ".png")));
    EXPECT_FALSE(fs::exists(frame("o/f", 3, ".png")));
    // A missing frame inside an explicit range: exit 3 naming it, before any work.
    fs::remove(frame("in/f", 3, ".exr"));
    r = run_cli({"run", "--graph", file("g.json"), "--input", file("in/f.####.exr"), "--frames",
                 "1-4", "--output", file("p/f.####.png")});
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_HAS(r.out, "frame 3: " + frame("in/f", 3, ".exr") + ": file not found");
}

TEST_F(Sequence, EveryOutputIsWritten) {
    write("g.json", kTwoOutputs);
    write_flat(file("in.exr"), 8, 8, 0.5f);
    // One PNG cannot hold two outputs: exit 2, nothing written.
    Result r = run_cli(
        {"run", "--graph", file("g.json"), "--input", file("in.exr"), "--output", file("a.png")});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "the graph has 2 outputs (final, linear)");
    // An output left out: exit 2.
    r = run_cli({"run", "--graph", file("g.json"), "--input", file("in.exr"), "--output",
                 "final=" + file("a.png")});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "graph output 'linear' would not be written");
    r = run_cli({"run", "--graph", file("g.json"), "--input", file("in.exr"), "--output",
                 "fnial=" + file("a.png")});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "did you mean 'final'?");
    EXPECT_EQ(listing(), (std::vector<std::string>{"g.json", "in.exr"}));

    r = run_cli({"run", "--graph", file("g.json"), "--input", file("in.exr"), "--output",
                 "final=" + file("a.png"), "--output", "linear=" + file("b.exr")});
    ASSERT_EQ(r.status, 0) << r.out;
    const ag::Image png = ag::read_png(file("a.png"));
    const ag::ExrFrame lin = ag::read_exr(file("b.exr"));
    // The PNG is the sRGB encoding of the linear output.
    const double l = lin.channels.at("R")[0];
    const double srgb = l <= 0.0031308 ? 12.92 * l : 1.055 * std::pow(l, 1 / 2.4) - 0.055;
    EXPECT_NEAR(png.data[0], srgb, 0.6 / 255 + 1e-3);

    // One EXR with a layer per output.
    r = run_cli(
        {"run", "--graph", file("g.json"), "--input", file("in.exr"), "--output", file("all.exr")});
    ASSERT_EQ(r.status, 0) << r.out;
    const ag::ExrFrame all = ag::read_exr(file("all.exr"));
    EXPECT_EQ(all.channel_names,
              (std::vector<std::string>{"final.A", "final.B", "final.G", "final.R", "linear.A",
                                        "linear.B", "linear.G", "linear.R"}));
    const auto layers = ag::exr_layers(all);
    ASSERT_EQ(layers.count("linear"), 1u);
    EXPECT_EQ(layers.at("linear").data[0], lin.channels.at("R")[0]);
    EXPECT_NEAR(layers.at("final").data[0], srgb, 0.6 / 255 + 1e-3);
}

// A corrupt frame stops the run with exit 3 naming it; --keep-going renders the rest and
// lists it at the end; --resume then renders only what is missing, and equals a full run.
TEST_F(Sequence, KeepGoingAndResume) {
    write("g.json", kTemporalGraph);
    for (int k = 1; k <= 8; ++k)
        write_shot_frame(frame("in/s", k, ".exr"), 32, k);
    Result r = run_cli({"run", "--graph", file("g.json"), "--input", file("in/s.####.exr"),
                        "--output", file("full/s.####.png")});
    ASSERT_EQ(r.status, 0) << r.out;

    const std::string good = frame("in/s", 5, ".exr");
    fs::rename(good, file("good5.exr"));
    write(fs::path(good).lexically_relative(dir_).string(), "v/1\x01 not really an EXR");
    r = run_cli({"run", "--graph", file("g.json"), "--input", file("in/s.####.exr"), "--output",
                 file("o/s.####.png")});
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_HAS(r.out, "afterglow: error: frame 5: " + good);
    EXPECT_TRUE(fs::exists(frame("o/s", 4, ".png")));
    EXPECT_FALSE(fs::exists(frame("o/s", 5, ".png")));
    EXPECT_FALSE(fs::exists(frame("o/s", 6, ".png")));

    r = run_cli({"run", "--graph", file("g.json"), "--input", file("in/s.####.exr"), "--output",
                 file("o/s.####.png"), "--keep-going"});
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_HAS(r.out, "1 of 8 frames failed:\n  frame 5: " + good);
    EXPECT_TRUE(fs::exists(frame("o/s", 8, ".png")));
    EXPECT_FALSE(fs::exists(frame("o/s", 5, ".png")));

    // The frame repaired, --resume renders frame 5 alone (after warm-up frames), and the
    // result equals the uninterrupted run (bit-identical: its warm-up reaches frame 1).
    fs::rename(file("good5.exr"), good);
    for (int k : {6, 7, 8})
        fs::remove(frame("o/s", k, ".png"));
    r = run_cli({"run", "--graph", file("g.json"), "--input", file("in/s.####.exr"), "--output",
                 file("o/s.####.png"), "--resume"});
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_HAS(r.out, "wrote 4 frames");
    EXPECT_HAS(r.out,
               "4 frames already complete; 4 warm-up frames first (the temporal nodes need 17)");
    for (int k = 1; k <= 8; ++k)
        EXPECT_EQ(code_difference(frame("o/s", k, ".png"), frame("full/s", k, ".png")), 0)
            << "frame " << k;

    // A corrupt first frame: --keep-going builds the graph from the next one that reads.
    write("in/s.0001.exr", "not an EXR");
    r = run_cli({"run", "--graph", file("g.json"), "--input", file("in/s.####.exr"), "--frames",
                 "1-3", "--output", file("k/s.####.png"), "--keep-going"});
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_HAS(r.out, "1 of 3 frames failed:\n  frame 1: " + frame("in/s", 1, ".exr"));
    EXPECT_TRUE(fs::exists(frame("k/s", 2, ".png")));
    EXPECT_TRUE(fs::exists(frame("k/s", 3, ".png")));
}

// The issue's test: 4 shards of a 24-frame shot through exposure adaptation, a trail and
// film grain give the files of one run. The plan states 17 warm-up frames (the trail's, from
// an HDR gap of 65504, warmup.h; exposure needs 12); shards 1 and 2 warm up from frame 1 and
// must be bit-identical; shard 3 warms up from frame 2 and is allowed 1 code (its exposure and
// trail history differ by under half a code each, by construction of the warm-up count).
// Without warm-up shard 3 differs by tens of codes (checked by setting it to 0). The grain
// is seeded by each frame's absolute number, so it moves from frame to frame and the
// shards (which start with warm-up frames) must still agree: seeded by the pipeline's own
// frame count instead, shard 3 (warm-up from frame 7) differs by 14-20 codes (checked).
TEST_F(Sequence, ShardsEqualOneRun) {
    write("g.json", kTemporalGraph);
    const int n = 24;
    for (int k = 1; k <= n; ++k)
        write_shot_frame(frame("in/s", k, ".exr"), 64, k);
    Result r = run_cli({"plan", "--graph", file("g.json"), "--input", frame("in/s", 1, ".exr")});
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_HAS(r.out, "warm-up: 17 frames before a shard's first frame at 24 fps");

    r = run_cli({"run", "--graph", file("g.json"), "--input", file("in/s.####.exr"), "--output",
                 file("one/s.####.png")});
    ASSERT_EQ(r.status, 0) << r.out;
    for (int i = 0; i < 4; ++i) {
        r = run_cli({"run", "--graph", file("g.json"), "--input", file("in/s.####.exr"), "--output",
                     file("shards/s.####.png"), "--shard", std::to_string(i) + "/4"});
        ASSERT_EQ(r.status, 0) << r.out;
        EXPECT_HAS(r.out, "wrote 6 frames");
    }
    int differing = 0;
    for (int k = 1; k <= n; ++k) {
        const int d = code_difference(frame("one/s", k, ".png"), frame("shards/s", k, ".png"));
        if (k <= 18)
            EXPECT_EQ(d, 0) << "frame " << k;
        else
            EXPECT_LE(d, 1) << "frame " << k;
        differing += d != 0;
    }
    std::printf("shards vs one run: %d of %d frames differ, by at most 1 code\n", differing, n);
}

// Film grain in a sequence is seeded by each frame's absolute number: frames 1001 and 1002
// get independent grain (the correlation of their grain residuals is within 4 standard
// errors, 1 / sqrt(N), N = 128^2, of 0), a run starting at 1002 renders 1002 bit for bit as
// the whole run does, and that frame is the fp64 CPU replica's (tests/support/
// camera_reference.h) for noise frame 1002, within one fp16 ulp plus fp32 evaluation (the
// grain replica test's tolerance).
TEST_F(Sequence, FilmGrainIsSeededByTheAbsoluteFrame) {
    write("g.json", R"({"version": "1.0", "passes": [
        {"id": "grain", "type": "film_grain", "inputs": {"color": "scene.color"},
         "params": {"intensity": 0.2, "grain_size_px": 1, "response": 0, "seed": 3}}],
      "outputs": {"final": "grain.color"}})");
    const uint32_t n = 128;
    for (int k = 1001; k <= 1003; ++k)
        write_flat(frame("in/g", k, ".exr"), n, n, 0.6f); // G = 0.3
    Result r = run_cli({"run", "--graph", file("g.json"), "--input", file("in/g.####.exr"),
                        "--output", file("all/g.####.exr")});
    ASSERT_EQ(r.status, 0) << r.out;
    r = run_cli({"run", "--graph", file("g.json"), "--input", file("in/g.####.exr"), "--output",
                 file("late/g.####.exr"), "--frames", "1002-1003"});
    ASSERT_EQ(r.status, 0) << r.out;
    auto green = [](const std::string& path) { return ag::read_exr(path).channels.at("G"); };
    const std::vector<float> a = green(frame("all/g", 1001, ".exr")),
                             b = green(frame("all/g", 1002, ".exr")),
                             late = green(frame("late/g", 1002, ".exr"));
    EXPECT_EQ(b, late) << "frame 1002 depends on where the run began";
    // What the node reads: the input as the sanitiser stored it (the device's own rounding
    // to RGBA16F), which the same graph without grain (intensity 0) writes out unchanged.
    write("flat.json", R"({"version": "1.0", "passes": [
        {"id": "grain", "type": "film_grain", "inputs": {"color": "scene.color"},
         "params": {"intensity": 0}}], "outputs": {"final": "grain.color"}})");
    r = run_cli({"run", "--graph", file("flat.json"), "--input", frame("in/g", 1001, ".exr"),
                 "--output", file("flat.exr")});
    ASSERT_EQ(r.status, 0) << r.out;
    const double c = green(file("flat.exr"))[0];
    double sab = 0, saa = 0, sbb = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        sab += (a[i] - c) * (b[i] - c);
        saa += (a[i] - c) * (a[i] - c);
        sbb += (b[i] - c) * (b[i] - c);
    }
    const double rho = sab / std::sqrt(saa * sbb);
    EXPECT_LT(std::abs(rho), 4.0 / n) << "frames 1001 and 1002 share their grain";
    for (uint32_t y = 0; y < n; ++y)
        for (uint32_t x = 0; x < n; ++x) {
            const double want = c * (1.0 + 0.2 * ag::camref::grain_noise(x, y, 1.0, 1002, 3));
            ASSERT_LE(std::abs(b[size_t(y) * n + x] - want), ag::camtest::half_ulp(want) + 2e-6 * c)
                << "frame 1002 pixel " << x << "," << y;
        }
    std::printf("grain in a sequence: correlation of frames 1001/1002 %+.4f (allowed %.4f)\n", rho,
                4.0 / n);
}

// A Slurm array's variables pick the shard when --shard is absent.
TEST_F(Sequence, SlurmArrayVariablesPickTheShard) {
    write("g.json", kTrailGraph);
    for (int k = 1; k <= 6; ++k)
        write_flat(frame("in/f", k, ".exr"), 8, 8, float(k));
    std::string cmd = "SLURM_ARRAY_TASK_ID=7 SLURM_ARRAY_TASK_COUNT=3 SLURM_ARRAY_TASK_MIN=6 " +
                      ag::test::shell_quote(AG_CLI_PATH);
    for (const std::string& s :
         {std::string("run"), std::string("--graph"), file("g.json"), std::string("--input"),
          file("in/f.####.exr"), std::string("--output"), file("o/f.####.exr")})
        cmd += " " + ag::test::shell_quote(s);
    const Result r = ag::test::run_command(cmd);
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_HAS(r.out, "shard 1/3: frames 3-4");
    std::vector<std::string> want = {"f.0003.exr", "f.0004.exr"};
    std::vector<std::string> got;
    for (const auto& e : fs::directory_iterator(file("o")))
        got.push_back(e.path().filename());
    std::sort(got.begin(), got.end());
    EXPECT_EQ(got, want);
}

TEST_F(Sequence, EachCommandHasItsOwnHelp) {
    Result r = run_cli({"run", "--help"});
    EXPECT_EQ(r.status, 0);
    EXPECT_HAS(r.out, "--frames A-B[xS]");
    EXPECT_HAS(r.out, "--shard I/N");
    EXPECT_EQ(r.out.find("afterglow validate"), std::string::npos) << r.out;
    r = run_cli({"plan", "--help"});
    EXPECT_EQ(r.status, 0);
    EXPECT_HAS(r.out, "--format F");
    EXPECT_EQ(r.out.find("--resume"), std::string::npos) << r.out;
    r = run_cli({"validate", "--help"});
    EXPECT_HAS(r.out, "afterglow validate G.json");
    r = run_cli({"lut", "embed", "--help"});
    EXPECT_EQ(r.status, 0);
    EXPECT_HAS(r.out, "afterglow lut extract");
    r = run_cli({"plan", "--frames", "1-3"});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "unknown option --frames");
}
