// Issue 29, run-time robustness: a damaged shader cache, farm warm-up on HDR input, frame
// tokens, huge ranges and sizes, and the CLI's small cases. Each runs the CLI as a user
// would, on tiny frames (16x16 .. 32x32).
#include "engine/config/builder.h"
#include "engine/config/config.h"
#include "engine/graph/compiler.h"
#include "engine/graph/executor.h"
#include "engine/graph/fusion.h"
#include "engine/io/exr.h"
#include "engine/io/png.h"
#include "support/cli_checks.h"
#include "support/run_command.h"
#include "support/scratch_dir.h"
#include "support/vulkan_test.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <spawn.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>

extern char** environ;

namespace fs = std::filesystem;
using ag::test::code_difference;
using ag::test::run_cli;
using ag::test::shell_quote;
using Result = ag::test::CommandResult;

namespace {

std::string read_bytes(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
}

void write_bytes(const fs::path& p, const std::string& bytes) {
    std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

// A shell command's exit code, its output, and its peak resident memory (wait4's rusage
// covers the shell and what it waited for).
struct Measured {
    Result result;
    long max_rss_kb = 0;
};
Measured run_measured(const std::string& command, const fs::path& out_file) {
    const std::string line = command + " >" + shell_quote(out_file.string()) + " 2>&1";
    const char* argv[] = {"/bin/sh", "-c", line.c_str(), nullptr};
    Measured m;
    pid_t pid = 0;
    if (::posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ) != 0)
        return m;
    int status = 0;
    struct rusage ru {};
    ::wait4(pid, &status, 0, &ru);
    m.result.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    m.result.out = read_bytes(out_file);
    m.max_rss_kb = ru.ru_maxrss;
    return m;
}

std::string cli_command(const std::vector<std::string>& args, const std::string& env = "") {
    std::string cmd = env + (env.empty() ? "" : " ") + shell_quote(AG_CLI_PATH);
    for (const std::string& a : args)
        cmd += " " + shell_quote(a);
    return cmd;
}

class HostileRuns : public ag::test::ScratchDir {};

// ---- item 1: the shader cache ---------------------------------------------------------

// Every file in the cache complete: its header's word count matches its size (the layout
// of engine/vk/shader_compiler.cpp: 8 bytes of magic, key, hash, word count).
bool cache_files_complete(const fs::path& cache, std::string& why) {
    for (const auto& e : fs::directory_iterator(cache)) {
        const std::string name = e.path().filename().string();
        if (!name.ends_with(".spv")) {
            why = "a stray file " + name;
            return false;
        }
        const std::string b = read_bytes(e.path());
        uint64_t words = 0;
        if (b.size() < 32) {
            why = name + " is " + std::to_string(b.size()) + " bytes";
            return false;
        }
        std::memcpy(&words, b.data() + 24, 8);
        if (32 + words * 4 != b.size()) {
            why = name + " is cut short";
            return false;
        }
    }
    return true;
}

// A cache damaged in each of the issue's ways (every cached shader at once): the next run
// exits 0 and writes the fresh-cache run's image byte for byte, and leaves the cache good.
// Before: half-cut files crashed lavapipe (SIGSEGV in vkCreateComputePipelines), the
// others gave exit 4 on every run. Checked live: with the header check of read_cached
// removed, the first damaged run crashes.
TEST_F(HostileRuns, ADamagedShaderCacheIsCompiledAgain) {
    const fs::path cache = dir_ / "cache";
    // glslang and the disk cache: the SPIR-V built into the library would never reach it.
    const std::string env =
        "AFTERGLOW_SPIRV=runtime AFTERGLOW_SHADER_CACHE=" + shell_quote(cache.string());
    auto run = [&](const std::string& out, const std::string& prefix = "") {
        return ag::test::run_command(
            prefix + cli_command({"run", "--test-frame", "--size", "24x16", "--output", out}, env));
    };
    Result r = run(file("fresh.png"));
    ASSERT_EQ(r.status, 0) << r.out;
    const std::string reference = read_bytes(file("fresh.png"));
    std::map<fs::path, std::string> good;
    for (const auto& e : fs::directory_iterator(cache))
        good[e.path()] = read_bytes(e.path());
    ASSERT_GE(good.size(), 5u);
    const std::string foreign = good.begin()->second;

    const std::vector<std::pair<std::string, std::function<std::string(const std::string&)>>>
        damage = {
            {"cut to half", [](const std::string& b) { return b.substr(0, b.size() / 2); }},
            {"bytes flipped",
             [](const std::string& b) {
                 std::string d = b;
                 for (size_t i = 40; i < d.size(); i += 97)
                     d[i] = char(d[i] ^ 0x21);
                 return d;
             }},
            {"body zeroed",
             [](const std::string& b) {
                 std::string d = b;
                 std::fill(d.begin() + 32, d.end(), '\0');
                 return d;
             }},
            {"another shader's file", [&](const std::string&) { return foreign; }},
            {"a full disk's 4 KiB", [](const std::string& b) { return b.substr(0, 4096); }},
        };
    for (const auto& [what, damaged] : damage) {
        SCOPED_TRACE(what);
        for (const auto& [path, bytes] : good)
            write_bytes(path, damaged(bytes));
        r = run(file("after.png"));
        ASSERT_EQ(r.status, 0) << r.out;
        EXPECT_EQ(read_bytes(file("after.png")), reference);
        for (const auto& [path, bytes] : good)
            EXPECT_EQ(read_bytes(path), bytes) << path << " was not rewritten whole";
    }

    // A real short write: files over 2 KiB cannot be written (dash's ulimit -f counts 512-byte
    // blocks; SIGXFSZ ignored,
    // so write() fails with EFBIG as on a full disk). The run still renders; the cache
    // holds only complete files and no temporary one; the next run is correct.
    fs::remove_all(cache);
    r = run(file("limited.png"), "trap '' XFSZ; ulimit -f 4; ");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(read_bytes(file("limited.png")), reference);
    std::string why;
    EXPECT_TRUE(cache_files_complete(cache, why)) << why;
    size_t cached = 0;
    for (const auto& e : fs::directory_iterator(cache))
        cached += e.file_size() > 0;
    EXPECT_LT(cached, good.size()) << "the limit did not bite: no short write was tried";
    r = run(file("after.png"));
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(read_bytes(file("after.png")), reference);
}

// ---- item 6: farm warm-up on HDR input -----------------------------------------------

// Frame k of a shot: a dim gradient and a 4x4 highlight of 5000 (linear, as a sun's
// glint) moving 2 px a frame; graph-configs/trail.json smears it over the frames.
void write_highlight_frame(const std::string& path, uint32_t size, int k) {
    std::map<std::string, std::vector<float>> ch;
    for (const char* c : {"R", "G", "B"})
        ch[c].resize(size_t(size) * size);
    for (uint32_t y = 0; y < size; ++y)
        for (uint32_t x = 0; x < size; ++x) {
            const size_t i = size_t(y) * size + x;
            const int hx = (2 * k) % int(size);
            const bool glint = int(x) >= hx && int(x) < hx + 4 && y >= 10 && y < 14;
            const float v = glint ? 5000.0f : 0.05f + 0.2f * float(x + y) / float(2 * size);
            ch["R"][i] = v;
            ch["G"][i] = v * 0.9f;
            ch["B"][i] = v * 0.7f;
        }
    ag::write_exr_channels(path, size, size, ch, false);
}

// The issue's case on a short sequence: 24 frames at --fps 6 (the trail decays by 0.056 a
// frame; warm-up 10 frames, from a 65504 gap to half a code over 2^16, warmup.h), so
// shard 2/4 (frames 13-18) warms up from frame 3, not the range start. Its frames equal the
// single run's to 0 codes, and so do those of a --resume after a run stopped at frame 12
// (the outputs a kill leaves: whole files, written atomically, for frames 1-12).
// Checked live: with the old bound (a gap of 1, no tail gain: 3 warm-up frames) shard 2/4
// differs by up to 66 codes on frame 13.
TEST_F(HostileRuns, ShardsOfAnHdrTrailEqualOneRun) {
    const int n = 24;
    fs::create_directories(dir_ / "in");
    for (int k = 1; k <= n; ++k)
        write_highlight_frame(file("in/s." + std::to_string(1000 + k).substr(1) + ".exr"), 32, k);
    const std::string graph = std::string(AG_SOURCE_CONFIG_DIR) + "/trail.json";
    auto run = [&](const std::string& out, std::vector<std::string> extra) {
        std::vector<std::string> args = {
            "run",   "--graph", graph,      "--input", file("in/s.###.exr"),
            "--fps", "6",       "--output", file(out)};
        args.insert(args.end(), extra.begin(), extra.end());
        return run_cli(args);
    };
    Result r = run("one/s.###.png", {});
    ASSERT_EQ(r.status, 0) << r.out;
    r = run("shard/s.###.png", {"--shard", "2/4"});
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_HAS(r.out, "10 warm-up frames first");
    r = run("resumed/s.###.png", {"--frames", "1-12"});
    ASSERT_EQ(r.status, 0) << r.out;
    r = run("resumed/s.###.png", {"--resume"});
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_HAS(r.out, "12 frames already complete; 10 warm-up frames first");
    auto png = [&](const std::string& d, int k) {
        return file(d + "/s." + std::to_string(1000 + k).substr(1) + ".png");
    };
    for (int k = 13; k <= 18; ++k)
        EXPECT_EQ(code_difference(png("one", k), png("shard", k)), 0) << "frame " << k;
    for (int k = 13; k <= n; ++k)
        EXPECT_EQ(code_difference(png("one", k), png("resumed", k)), 0) << "frame " << k;
}

// ---- items 9, 10, 11: the CLI's ranges, sizes and small cases -------------------------

class HostileCli : public HostileRuns {
  protected:
    void SetUp() override {
        HostileRuns::SetUp();
        fs::create_directories(dir_ / "in");
        for (int k = 1; k <= 2; ++k)
            write_highlight_frame(file("in/f.000" + std::to_string(k) + ".exr"), 16, k);
    }
    std::vector<std::string> sequence(const std::string& output) const {
        return {"run", "--input", file("in/f.####.exr"), "--output", file(output)};
    }
    std::vector<std::string> listing_of(const std::string& sub) const {
        std::vector<std::string> names;
        std::error_code ec;
        for (const auto& e : fs::directory_iterator(dir_ / sub, ec))
            names.push_back(e.path().filename().string());
        return names;
    }
};

// 40 '#' wrote every frame to one file (snprintf into 32 bytes); now the cap of %Nd.
TEST_F(HostileCli, AFrameTokenOverTwelveDigitsIsRefused) {
    const Result r = run_cli(sequence("o/f." + std::string(40, '#') + ".png"));
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "40 # in a frame token; the padding is at most 12");
    EXPECT_TRUE(listing_of("o").empty());
    EXPECT_EQ(run_cli(sequence("o/f.%013d.png")).status, 2);
    EXPECT_EQ(run_cli(sequence("o/f.%999999999999d.png")).status, 2);
    EXPECT_EQ(run_cli(sequence("o/f.############.png")).status, 0); // 12: the cap itself
}

// --frames 1-10000000 --keep-going took 60 s, 3.3 GB and 648 MB of stderr. Now a range over
// a million frames is refused at once (exit 2), and a range of 100,000 frames of which two
// exist costs one directory listing, a bounded report (20 frames listed) and exit 3, in
// well under 1 GB (asserted: 512 MB, peak resident; the 1,000,000-entry vectors of the old
// code were 1.25 GB). Under AddressSanitizer (make test-sanitize) the CLI also holds up to
// 256 MB of freed blocks in ASan's quarantine (quarantine_size_mb's default), so the bound
// there is 512 + 256 MB (measured 546 MB there).
#if defined(__SANITIZE_ADDRESS__)
constexpr long kHugeRangeRssKb = (512 + 256) * 1024;
#else
constexpr long kHugeRangeRssKb = 512 * 1024;
#endif
TEST_F(HostileCli, HugeRangesFailAfterABoundedLook) {
    Measured m = run_measured(cli_command([&] {
                                  auto a = sequence("o/f.####.png");
                                  a.insert(a.end(), {"--frames", "1-10000000", "--keep-going"});
                                  return a;
                              }()),
                              dir_ / "log1");
    EXPECT_EQ(m.result.status, 2) << m.result.out;
    EXPECT_HAS(m.result.out, "at most 1000000 frames");
    auto args = sequence("o/f.####.png");
    args.insert(args.end(), {"--frames", "1-100000", "--keep-going", "--quiet"});
    m = run_measured(cli_command(args), dir_ / "log2");
    EXPECT_EQ(m.result.status, 3) << m.result.out.substr(0, 2000);
    EXPECT_HAS(m.result.out, "99998 of 100000 frames failed");
    EXPECT_HAS(m.result.out, "... and 99978 more");
    EXPECT_LT(m.result.out.size(), 8000u);
    EXPECT_LT(m.max_rss_kb, kHugeRangeRssKb);
    EXPECT_EQ(listing_of("o").size(), 2u);
    args.erase(args.end() - 2); // without --keep-going: the first missing frame, exit 3
    const Result r = run_cli(args);
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_HAS(r.out, "frame 3: ");
    EXPECT_HAS(r.out, "file not found");
}

// --test-frame --size 16384x16384 made a 4 GiB frame before the device refused the plan;
// now the device's check comes first (exit 4 naming the image), under 1 GB resident.
// lut embed --size 16384x16384 took 34 s and 6.1 GB; its stated limit is 8192 a side.
TEST_F(HostileCli, HugeSizesFailBeforeTheyCost) {
    Measured m = run_measured(
        cli_command({"run", "--test-frame", "--size", "16384x16384", "--output", file("big.png")}),
        dir_ / "log");
    EXPECT_EQ(m.result.status, 4) << m.result.out;
    EXPECT_HAS(m.result.out, "image '");
    EXPECT_LT(m.max_rss_kb, 1024 * 1024);
    EXPECT_FALSE(fs::exists(file("big.png")));
    const Result r =
        run_cli({"lut", "embed", "--size", "16384x16384", "--output", file("strip.png")});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "each side 1..8192");
    EXPECT_FALSE(fs::exists(file("strip.png")));
}

// The small list: each is exit 2 with a message naming the value.
TEST_F(HostileCli, SmallCasesAreConfigErrors) {
    auto args = sequence("o/f.####.png");
    args.insert(args.end(), {"--fps", "1e-300"});
    Result r = run_cli(args);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "--fps 1e-300: expected a number of frames per second from 0.001");

    const std::string tonemap = std::string(AG_SOURCE_CONFIG_DIR) + "/tonemap.json";
    r = run_cli({"run", "--graph", tonemap, "--test-frame", "--size", "16x16", "--set",
                 "tm.white=1e999", "--output", file("t.png")});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "the number '1e999' is out of range");

    r = run_cli({"run", "--input", file("in/f.0001.exr"), "--output", file("in/f.0001.exr")});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "which would be overwritten");
    r = run_cli({"run", "--input", file("in/f.####.exr"), "--output", file("in/../in/f.####.exr")});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_EQ(ag::read_exr(file("in/f.0001.exr")).width, 16u); // untouched

    for (const char* env :
         {"SLURM_ARRAY_TASK_ID=abc SLURM_ARRAY_TASK_COUNT=4 SLURM_ARRAY_TASK_MIN=0",
          "SLURM_ARRAY_TASK_ID=abc"}) {
        r = ag::test::run_command(cli_command(sequence("o/f.####.png"), env));
        EXPECT_EQ(r.status, 2) << env << "\n" << r.out;
        EXPECT_HAS(r.out, "SLURM_ARRAY_TASK_ID");
    }
    EXPECT_TRUE(listing_of("o").empty());
}

// A replaced output lost its mode (0600 became 0644): the new file takes the old one's.
TEST_F(HostileCli, AReplacedOutputKeepsItsMode) {
    const std::string out = file("t.png");
    const std::vector<std::string> args = {"run",   "--test-frame", "--size",
                                           "16x16", "--output",     out};
    ASSERT_EQ(run_cli(args).status, 0);
    ASSERT_EQ(::chmod(out.c_str(), 0600), 0);
    const Result r = run_cli(args);
    ASSERT_EQ(r.status, 0) << r.out;
    struct stat st {};
    ASSERT_EQ(::stat(out.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 07777, 0600u);
}

// ---- item 3: long chains -------------------------------------------------------------

// A chain of 400 gamma nodes: the compiler's work is counted, not timed. Fusion splits it
// into kernels of at most kMaxFusedStages, all of one text; the executor creates one
// pipeline per shape and glslang compiles each (text, defines) once. Before, it was one 400-stage
// kernel that lavapipe took minutes over, and 400 unfused pipelines. Checked live: the tree
// before this change planned the chain as one 400-member group; with the sharing switched
// off, 26 pipelines are created.
class LongChains : public ag::test::VulkanTest {};

TEST_F(LongChains, BecomeKernelsOfOneTextAndOnePipeline) {
    const int n = 400;
    std::string passes, prev = "scene.color";
    for (int i = 0; i < n; ++i) {
        const std::string id = "g" + std::to_string(i);
        passes += (i ? "," : "") + std::string(R"({"id": ")") + id +
                  R"(", "type": "gamma", "inputs": {"color": ")" + prev + R"("}})";
        prev = id + ".color";
    }
    const ag::config::GraphConfig cfg =
        ag::config::parse(R"({"version": "1.0", "passes": [)" + passes +
                              R"(], "outputs": {"final": ")" + prev + R"("}})",
                          "chain.json");
    ag::config::SceneInfo scene;
    scene.width = 16;
    scene.height = 16;
    const ag::config::BuiltGraph built = ag::config::build_graph(cfg, scene);
    ag::graph::Plan plan = ag::graph::compile(built.graph);
    ASSERT_EQ(plan.fused.size(), size_t(n) / ag::graph::kMaxFusedStages);
    std::set<std::string> sources;
    for (const ag::graph::FusedGroup& f : plan.fused) {
        EXPECT_EQ(f.members.size(), ag::graph::kMaxFusedStages);
        sources.insert(plan.graph.passes()[f.pass].compute()->source);
    }
    EXPECT_EQ(sources.size(), 1u);
    EXPECT_EQ(plan.steps.size(), plan.fused.size() + 1); // and the input sanitiser

    // glslang for each (not the table built into the library, which may hold the sanitiser).
    ag::vk::ShaderCompiler cold("", "", {.embedded = false});
    const ag::graph::Executor ex(*ctx, cold, std::move(plan));
    // The sanitiser, the first kernel (it reads the sanitised rgba16f input) and the other
    // 24 (they read the gamma nodes' rgba32f): three shapes, three compiles.
    EXPECT_EQ(ex.setup_times().pipelines, 3u);
    EXPECT_EQ(cold.compiles(), 3u);
}

} // namespace
