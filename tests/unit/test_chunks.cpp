// `afterglow run --frames A-B --chunk C-D` (issue 24): a Deadline/OpenCue chunk renders its
// frames after warm-up frames taken from the whole range, so every chunk of a split equals
// the single run. The graphs carry history in eye adaptation, a trail and taa (feedback 0.5:
// 25 warm-up frames, samples/cli/warmup.h), which reaches back to the range's first frame
// for the EXR shot's short range: each chunk then renders exactly the single run's frames,
// so the comparison is byte for byte. The scene sequence's late chunk warms up from inside
// the range and is within 1 code, the warm-up's construction (as a shard's,
// test_sequence_cli.cpp).
// The chunk started cold, `--frames C-D` alone as the issue measured, must differ: the
// history matters here, so equality is not the trivial kind.
#include "engine/base/error.h"
#include "engine/io/exr.h"
#include "samples/cli/frame_range.h"
#include "support/cli_checks.h"
#include "support/run_command.h"
#include "support/scratch_dir.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace {

using ag::test::code_difference;
using ag::test::run_cli;

// Exposure adaptation (12 frames of warm-up), trail (17) and taa (25) in series.
const char* kHistoryGraph = R"({"version": "1.0", "passes": [
    {"id": "expose", "type": "exposure", "inputs": {"color": "scene.color"},
     "params": {"mode": "auto_average", "speed_up": 24, "speed_down": 24}},
    {"id": "trail", "type": "trail", "inputs": {"color": "expose.color"},
     "params": {"alpha": 0.5}},
    {"id": "aa", "type": "taa", "inputs": {"color": "trail.color"},
     "params": {"feedback": 0.5}},
    {"id": "tm", "type": "tonemap", "inputs": {"color": "aa.color"}},
    {"id": "out", "type": "gamma", "inputs": {"color": "tm.color"}}],
  "outputs": {"final": "out.color"}})";

// The demo scene: taa reprojects by depth and motion and jitters the G-buffer. Fast
// histories (exposure 96 halvings/s: 3 frames; trail alpha 0.9: 5; taa feedback 0.9: 8)
// keep the warm-up (8 frames) shorter than the range, so a late chunk starts warming up
// past the range's first frame.
const char* kSceneGraph = R"({"version": "1.0", "passes": [
    {"id": "expose", "type": "exposure", "inputs": {"color": "scene.color"},
     "params": {"mode": "auto_average", "speed_up": 96, "speed_down": 96}},
    {"id": "aa", "type": "taa",
     "inputs": {"color": "expose.color", "depth": "scene.depth", "motion": "scene.motion"},
     "params": {"feedback": 0.9}},
    {"id": "trail", "type": "trail", "inputs": {"color": "aa.color"}, "params": {"alpha": 0.9}},
    {"id": "tm", "type": "tonemap", "inputs": {"color": "trail.color"}},
    {"id": "out", "type": "gamma", "inputs": {"color": "tm.color"}}],
  "outputs": {"final": "out.color"}})";

// Frame k: a bright disc (up to 30x) circling over a dim ramp whose level swings over 2 EV,
// so adaptation, trail and taa all have history to carry.
void write_orbit_frame(const std::string& path, uint32_t size, int k) {
    std::map<std::string, std::vector<float>> ch;
    for (const char* c : {"R", "G", "B"})
        ch[c].resize(size_t(size) * size);
    const double cx = size * (0.5 + 0.3 * std::cos(0.5 * k)),
                 cy = size * (0.5 + 0.3 * std::sin(0.5 * k));
    const float level = float(0.2 * std::exp2(std::cos(0.9 * k)));
    for (uint32_t y = 0; y < size; ++y)
        for (uint32_t x = 0; x < size; ++x) {
            const bool disc = std::hypot(x + 0.5 - cx, y + 0.5 - cy) < size / 8.0;
            const float v = disc ? 30.0f : level * float(x + 1) / float(size);
            const size_t i = size_t(y) * size + x;
            ch["R"][i] = v;
            ch["G"][i] = v * 0.6f;
            ch["B"][i] = v * 0.3f;
        }
    ag::write_exr_channels(path, size, size, ch, false);
}

class Chunks : public ag::test::ScratchDir {
  protected:
    std::string frame(const std::string& stem, int k, const char* ext) const {
        char b[16];
        std::snprintf(b, sizeof b, ".%04d", k);
        return file(stem + b + ext);
    }
    // The largest difference over frames [first, last] of two output folders, in codes.
    int worst(const std::string& a, const std::string& b, int first, int last) const {
        int w = 0;
        for (int k = first; k <= last; ++k)
            w = std::max(w,
                         code_difference(frame(a + "/f", k, ".png"), frame(b + "/f", k, ".png")));
        return w;
    }
};

ag::ErrorKind kind_of(const std::string& chunk, const std::vector<int64_t>& frames,
                      std::string& message) {
    try {
        ag::cli::parse_chunk(chunk, frames);
    } catch (const ag::Error& e) {
        message = e.what();
        return e.kind();
    }
    return ag::ErrorKind::Runtime; // not thrown: no kind of error the test expects
}

} // namespace

// Frames 1-16 of a 64x64 shot as chunks 1-5, 6-11, 12-16 (a Deadline split with a chunk size
// of 5 or 6): each equals the single run byte for byte; chunk 12-16 started cold differs.
TEST_F(Chunks, EveryChunkOfAnExrSequenceEqualsOneRun) {
    write("g.json", kHistoryGraph);
    std::filesystem::create_directories(file("in"));
    for (int k = 1; k <= 16; ++k)
        write_orbit_frame(frame("in/f", k, ".exr"), 64, k);
    const std::vector<std::string> common = {
        "run", "--graph", file("g.json"), "--input", file("in/f.####.exr"), "--quiet"};
    auto run = [&](const std::string& out, std::vector<std::string> extra) {
        std::vector<std::string> args = common;
        args.insert(args.end(), {"--output", file(out + "/f.####.png")});
        args.insert(args.end(), extra.begin(), extra.end());
        return run_cli(args);
    };
    ag::test::CommandResult r = run("one", {"--frames", "1-16"});
    ASSERT_EQ(r.status, 0) << r.out;
    for (const char* chunk : {"1-5", "6-11", "12-16"}) {
        r = run("chunks", {"--frames", "1-16", "--chunk", chunk});
        ASSERT_EQ(r.status, 0) << r.out;
        EXPECT_HAS(r.out, std::string("chunk ") + chunk);
    }
    EXPECT_HAS(r.out, "11 warm-up frames first (the temporal nodes need 25)");
    // Only the chunks' frames were written: 16 files, no warm-up frame twice or extra.
    size_t files = 0;
    for (const auto& e : std::filesystem::directory_iterator(file("chunks")))
        files += e.path().extension() == ".png";
    EXPECT_EQ(files, 16u);
    const int chunks = worst("one", "chunks", 1, 16);
    EXPECT_EQ(chunks, 0);
    r = run("cold", {"--frames", "12-16"});
    ASSERT_EQ(r.status, 0) << r.out;
    const int cold = worst("one", "cold", 12, 16);
    EXPECT_GT(cold, 1) << "a cold start should differ: the test would not see a missing warm-up";
    std::printf("chunks of 1-16 vs one run: %d codes; chunk 12-16 started cold: %d codes\n", chunks,
                cold);
}

// The demo scene over --frames 0-13 as chunks 0-4, 5-9, 10-13. The first two warm up from
// frame 0 and must equal the single run byte for byte; 10-13 warms up from frame 2 and is
// allowed 1 code (each temporal node within half a code, warmup.h). taa's jitter phase is
// the frame's place in the range: by the frames the process ran instead, chunk 10-13 would
// be jittered two phases off. Started cold, `--frames 10-13` must differ.
TEST_F(Chunks, EveryChunkOfASceneSequenceEqualsOneRun) {
    write("g.json", kSceneGraph);
    auto run = [&](const std::string& out, const std::string& frames, const std::string& chunk) {
        std::vector<std::string> args = {"run",    "--graph",  file("g.json"),
                                         "--size", "64x48",    "--frames",
                                         frames,   "--output", file(out + "/f.####.png"),
                                         "--quiet"};
        if (!chunk.empty()) args.insert(args.end(), {"--chunk", chunk});
        return run_cli(args);
    };
    ag::test::CommandResult r = run("one", "0-13", "");
    ASSERT_EQ(r.status, 0) << r.out;
    for (const char* chunk : {"0-4", "5-9", "10-13"}) {
        r = run("chunks", "0-13", chunk);
        ASSERT_EQ(r.status, 0) << r.out;
        EXPECT_HAS(r.out, std::string("wrote ") + (chunk[0] == '1' ? "4" : "5") + " frames");
    }
    EXPECT_HAS(r.out, "chunk 10-13; 8 warm-up frames first (the temporal nodes need 8)");
    const int early = worst("one", "chunks", 0, 9);
    EXPECT_EQ(early, 0);
    const int late = worst("one", "chunks", 10, 13);
    EXPECT_LE(late, 1);
    r = run("cold", "10-13", "");
    ASSERT_EQ(r.status, 0) << r.out;
    const int cold = worst("one", "cold", 10, 13);
    EXPECT_GT(cold, 1) << "a cold start should differ";
    std::printf("scene chunks of 0-13 vs one run: %d codes (0-9), %d (10-13, warm-up from 2); "
                "10-13 started cold: %d codes\n",
                early, late, cold);
}

// A chunk must lie on the range's frames; every bad value is one Config error (exit 2)
// naming --chunk, its value (escaped) and the range.
TEST(ChunkValues, BadChunksNameTheFlagTheValueAndTheRange) {
    const std::vector<int64_t> range = {1, 2, 3, 4, 5, 6, 7, 8};
    const std::vector<int64_t> stepped = {1, 3, 5, 7, 9};
    EXPECT_EQ(ag::cli::parse_chunk("3-5", range), (std::pair<size_t, size_t>{2, 5}));
    EXPECT_EQ(ag::cli::parse_chunk("8", range), (std::pair<size_t, size_t>{7, 8}));
    EXPECT_EQ(ag::cli::parse_chunk("3-7", stepped), (std::pair<size_t, size_t>{1, 4}));
    struct Case {
        std::string chunk, want;
        const std::vector<int64_t>& frames;
    };
    const std::vector<Case> cases = {
        {"5-30", "--chunk 5-30: frame 30 is not a frame of the range 1-8", range},
        {"0-3", "--chunk 0-3: frame 0 is not a frame of the range 1-8", range},
        {"6-4", "--chunk 6-4: expected A-B with 0 <= A <= B", range},
        {"", "--chunk : expected A-B", range},
        {"2-", "--chunk 2-: expected A-B", range},
        {"-2", "--chunk -2: expected A-B", range},
        {"1-4x2", "--chunk 1-4x2: expected A-B", range},
        {"9999999999999-99999999999999", "expected A-B", range},
        {"2-5", "--chunk 2-5: frame 2 is not a frame of the range 1-9x2", stepped},
        {"a\x1b[2Jb", "--chunk a\\x1b[2Jb: expected A-B", range},
    };
    for (const Case& c : cases) {
        std::string message;
        EXPECT_EQ(kind_of(c.chunk, c.frames, message), ag::ErrorKind::Config) << c.chunk;
        EXPECT_HAS(message, c.want);
    }
}

// The CLI's exits for misplaced chunks: 2, naming the flag, and nothing written.
TEST_F(Chunks, MisplacedChunksExit2) {
    write("g.json", kHistoryGraph);
    std::filesystem::create_directories(file("in"));
    for (int k = 1; k <= 3; ++k)
        write_orbit_frame(frame("in/f", k, ".exr"), 16, k);
    const std::vector<std::vector<std::string>> bad = {
        {"--input", file("in/f.####.exr"), "--chunk", "2-9"},
        {"--input", file("in/f.####.exr"), "--chunk", "2-3", "--shard", "0/2"},
        {"--input", frame("in/f", 1, ".exr"), "--chunk", "1-2"},
        {"--test-frame", "--chunk", "1-2"},
        {"--size", "16x16", "--frames", "0-3", "--chunk", "4"},
    };
    const std::vector<std::string> want = {"--chunk 2-9: frame 9 is not a frame of the range 1-3",
                                           "--chunk and --shard: give one of them",
                                           "--chunk 1-2: frame 1 is not a frame of the range 0",
                                           "--chunk needs a sequence",
                                           "--chunk 4: frame 4 is not a frame of the range 0-3"};
    for (size_t i = 0; i < bad.size(); ++i) {
        std::vector<std::string> args = {"run", "--graph", file("g.json"), "--output",
                                         file("out/f.####.png")};
        args.insert(args.end(), bad[i].begin(), bad[i].end());
        const ag::test::CommandResult r = run_cli(args);
        EXPECT_EQ(r.status, 2) << r.out;
        EXPECT_HAS(r.out, want[i]);
        EXPECT_FALSE(std::filesystem::exists(file("out"))) << r.out;
    }
}
