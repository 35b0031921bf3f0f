// The `afterglow` CLI as a user meets it: exit codes (0 done, 2 bad config or arguments,
// 3 bad input data, 4 device/runtime), one clear message, and no output file left behind
// on failure. Each test runs the real binary on tiny sizes.
#include "engine/config/config.h"
#include "engine/config/generators.h"
#include "engine/io/exr.h"
#include "engine/nodes/node.h"
#include "support/run_command.h"
#include "support/scratch_dir.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;
using ag::ExrFrame;
using ag::read_exr;
using ag::write_exr_channels;

namespace {

using Result = ag::test::CommandResult;
using ag::test::run_cli;

std::string configs(const std::string& name) {
    return std::string(AG_SOURCE_CONFIG_DIR) + "/" + name;
}

#define EXPECT_HAS(haystack, needle)                                                               \
    EXPECT_NE(std::string(haystack).find(needle), std::string::npos)                               \
        << "expected to find: " << (needle) << "\nin: " << (haystack)

class Cli : public ag::test::ScratchDir {};

} // namespace

TEST_F(Cli, ValidateOk) {
    const Result r = run_cli({"validate", configs("default.json"), configs("minimal.json")});
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_HAS(r.out, configs("default.json") + ": ok (");
    EXPECT_HAS(r.out, configs("minimal.json") + ": ok (1 pass, 1 output)");
}

// Every shipped config validates, those of the screen-space nodes (which need a camera and
// depth) included.
TEST_F(Cli, ValidateEveryShippedConfig) {
    std::vector<std::string> args = {"validate"};
    for (const auto& e : fs::directory_iterator(AG_SOURCE_CONFIG_DIR))
        if (e.path().extension() == ".json") args.push_back(e.path().string());
    ASSERT_GT(args.size(), 10u);
    const Result r = run_cli(args);
    EXPECT_EQ(r.status, 0) << r.out;
}

TEST_F(Cli, ValidateMalformedJsonGivesLineAndColumn) {
    write("bad.json", "{\n  \"version\": \"1.0\",\n  \"passes\": [,\n  ]\n}\n");
    const Result r = run_cli({"validate", file("bad.json")});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "afterglow: error: " + file("bad.json") + ":3:14: JSON syntax error");
}

TEST_F(Cli, ValidateReportsEveryFileAndFailsIfAnyFails) {
    write("bad.json", R"({"version": "1.0", "passes": [], "outputs": {"final": "x.color"}})");
    const Result r = run_cli({"validate", configs("minimal.json"), file("bad.json")});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, configs("minimal.json") + ": ok");
    EXPECT_HAS(r.out, file("bad.json") + ": /outputs/final: dangling reference 'x.color'");
}

TEST_F(Cli, UnknownCommandAndOption) {
    Result r = run_cli({"rnu"});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "unknown command 'rnu'; did you mean 'run'?");
    EXPECT_HAS(r.out, "usage:");
    r = run_cli({"plan", "--sise", "32x16"});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "unknown option --sise; did you mean '--size'?");
    r = run_cli({});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "no command given");
    r = run_cli({"run", "--size", "32x16"});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "--output");
    r = run_cli({"plan", "--size", "0x16"});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "--size 0x16: expected WxH");
}

TEST_F(Cli, RunWithMissingInputIsBadInputData) {
    const Result r = run_cli({"run", "--graph", configs("minimal.json"), "--input",
                              file("absent.exr"), "--output", file("out.png")});
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_HAS(r.out, file("absent.exr") + ": file not found");
    EXPECT_FALSE(fs::exists(file("out.png")));
}

TEST_F(Cli, RunWithCorruptExrLeavesNoOutput) {
    std::mt19937 rng(7);
    std::string junk = "v/1\x01"; // the EXR magic, then noise: the reader must get past it
    for (int i = 0; i < 4096; ++i)
        junk += char(rng() & 0xff);
    write("corrupt.exr", junk);
    for (const char* out : {"out.png", "out.exr"}) {
        const Result r = run_cli({"run", "--graph", configs("minimal.json"), "--input",
                                  file("corrupt.exr"), "--output", file(out)});
        EXPECT_EQ(r.status, 3) << r.out;
        EXPECT_HAS(r.out, "afterglow: error: " + file("corrupt.exr"));
    }
    EXPECT_EQ(listing(), std::vector<std::string>{"corrupt.exr"}) << "no output, no temp file";
}

// tm (tonemap) → out (gamma); the shipped configs change as nodes are added.
const char* kSmallGraph = R"({"version": "1.0", "passes": [
    {"id": "tm", "type": "tonemap", "inputs": {"color": "scene.color"}},
    {"id": "out", "type": "gamma", "inputs": {"color": "tm.color"}}],
  "outputs": {"final": "out.color"}})";

TEST_F(Cli, BadSetIsABadConfig) {
    write("g.json", kSmallGraph);
    Result r = run_cli(
        {"plan", "--graph", file("g.json"), "--size", "32x16", "--set", "tm.operator=acse"});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "--set tm.operator=acse: " + file("g.json") +
                          ": /passes/0/params/operator: 'acse' is not a valid operator; did you "
                          "mean 'aces'?");
    r = run_cli({"validate", file("g.json"), "--set", "tmm.white=2"});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "no pass with id 'tmm'; did you mean 'tm'?");
    r = run_cli({"run", "--graph", file("g.json"), "--size", "32x16", "--output", file("out.png"),
                 "--set", "tm.white=0"});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "/passes/0/params/white: value 0 is out of range [");
    EXPECT_EQ(listing(), std::vector<std::string>{"g.json"});
}

TEST_F(Cli, RunWritesTheOutput) {
    write("g.json", kSmallGraph);
    const Result r = run_cli({"run", "--graph", file("g.json"), "--size", "32x16", "--output",
                              file("out.png"), "--set", "tm.operator=hable"});
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_HAS(r.out, "wrote " + file("out.png") + " (32x16)");
    EXPECT_EQ(listing(), (std::vector<std::string>{"g.json", "out.png"}));
}

TEST_F(Cli, PlanPrintsBarriersAndTheVerifierVerdict) {
    const Result r = run_cli({"plan", "--graph", configs("default.json"), "--size", "32x16"});
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_HAS(r.out, "graph: " + configs("default.json"));
    EXPECT_HAS(r.out, "      barrier ");
    EXPECT_HAS(r.out, "verifier: every hazard covered");
}

TEST_F(Cli, PlanReportsBypassedPasses) {
    write("g.json", R"({"version": "1.0", "passes": [
        {"id": "tm", "type": "tonemap", "inputs": {"color": "scene.color"}, "enabled": false},
        {"id": "out", "type": "gamma", "inputs": {"color": "tm.color"}}],
      "outputs": {"final": "out.color"}})");
    const Result r = run_cli({"plan", "--graph", file("g.json"), "--size", "32x16"});
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_HAS(r.out, "note: pass 'tm' bypassed: disabled");
}

TEST_F(Cli, PassesListsEveryRegisteredType) {
    const Result r = run_cli({"passes"});
    EXPECT_EQ(r.status, 0) << r.out;
    for (const ag::nodes::NodeType& t : ag::nodes::builtin_nodes().types()) {
        EXPECT_TRUE(r.out.rfind(t.name + ": ", 0) == 0 ||
                    r.out.find("\n" + t.name + ": ") != std::string::npos)
            << t.name << " missing from:\n"
            << r.out;
        for (const ag::nodes::ParamSpec& p : t.params)
            EXPECT_HAS(r.out, "  " + p.name + " (");
    }
    if (!ag::nodes::builtin_nodes().types().empty()) {
        EXPECT_EQ(r.out.rfind(ag::nodes::builtin_nodes().types().front().name + ": ", 0), 0u);
    }
}

TEST_F(Cli, GeneratedReferencesMatchTheLibrary) {
    Result r = run_cli({"passes", "--format", "markdown"});
    EXPECT_EQ(r.status, 0);
    EXPECT_EQ(r.out, ag::config::passes_markdown());
    r = run_cli({"schema"});
    EXPECT_EQ(r.status, 0);
    EXPECT_EQ(r.out, ag::config::json_schema_text());
    r = run_cli({"passes", "--format", "html"});
    EXPECT_EQ(r.status, 2) << r.out;
}

TEST_F(Cli, HelpExitsZero) {
    const Result r = run_cli({"--help"});
    EXPECT_EQ(r.status, 0);
    EXPECT_HAS(r.out, "afterglow validate");
}

// An EXR G-buffer with depth and no normals: with --camera the normals are reconstructed
// (and the log says so); without a camera a graph that needs them is a clear config error.
TEST_F(Cli, ExrDepthWithACameraGetsReconstructedNormals) {
    const uint32_t w = 16, h = 8;
    std::map<std::string, std::vector<float>> ch;
    for (const char* c : {"R", "G", "B"})
        ch[c] = std::vector<float>(w * h, 0.5f);
    ch["Z"] = std::vector<float>(w * h, 4.0f); // a wall facing the camera at 4 m
    write_exr_channels(file("frame.exr"), w, h, ch, false);
    write("cam.json", R"({"yfov": 0.8, "znear": 0.1})");
    write("g.json", R"({"version": "1.0", "passes": [], "outputs": {"n": "scene.normal"}})");
    Result r = run_cli({"run", "--graph", file("g.json"), "--input", file("frame.exr"), "--camera",
                        file("cam.json"), "--output", file("n.exr")});
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_HAS(r.out, "note: scene.normal reconstructed from scene.depth");
    EXPECT_HAS(r.out, "Z");
    const ExrFrame n = read_exr(file("n.exr"));
    // A plane facing the camera: the normal is +Z in view space everywhere (fp16 output).
    EXPECT_NEAR(n.channels.at("B")[w * h / 2 + w / 2], 1.0f, 1e-3f);
    EXPECT_NEAR(n.channels.at("R")[w * h / 2 + w / 2], 0.0f, 1e-3f);

    r = run_cli({"run", "--graph", file("g.json"), "--input", file("frame.exr"), "--output",
                 file("n2.exr")});
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_HAS(r.out, "without a camera (--camera)");
    EXPECT_FALSE(fs::exists(file("n2.exr")));

    write("bad-cam.json", R"({"yfov": 4})");
    r = run_cli({"run", "--graph", file("g.json"), "--input", file("frame.exr"), "--camera",
                 file("bad-cam.json"), "--output", file("n3.exr")});
    EXPECT_EQ(r.status, 3) << r.out;
    EXPECT_HAS(r.out, file("bad-cam.json"));
}

// Blender's Normal pass is in world space: with the camera's pose it is turned into view
// space. The camera here is turned 90 degrees left (looking down world -X), so the world
// normal +X (facing it) is view +Z.
TEST_F(Cli, BlenderWorldNormalsAreTurnedIntoViewSpace) {
    const uint32_t w = 8, h = 8;
    std::map<std::string, std::vector<float>> ch;
    for (const char* c : {"R", "G", "B"})
        ch[std::string("ViewLayer.Combined.") + c] = std::vector<float>(w * h, 0.5f);
    ch["ViewLayer.Depth.Z"] = std::vector<float>(w * h, 3.0f);
    ch["ViewLayer.Normal.X"] = std::vector<float>(w * h, 1.0f);
    ch["ViewLayer.Normal.Y"] = std::vector<float>(w * h, 0.0f);
    ch["ViewLayer.Normal.Z"] = std::vector<float>(w * h, 0.0f);
    write_exr_channels(file("blender.exr"), w, h, ch, false);
    // Columns: camera +X is world -Z, camera +Y is world +Y, camera +Z (backwards) is world
    // +X: the camera looks down world -X.
    write("cam.json", R"({"yfov": 0.8, "znear": 0.1,
        "matrix": [0, 0, -1, 0,  0, 1, 0, 0,  1, 0, 0, 0,  5, 1, 0, 1]})");
    write("g.json", R"({"version": "1.0", "passes": [], "outputs": {"n": "scene.normal"}})");
    Result r = run_cli({"run", "--graph", file("g.json"), "--input", file("blender.exr"),
                        "--camera", file("cam.json"), "--output", file("n.exr")});
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_HAS(r.out, "world-space normals turned into view space");
    const ExrFrame n = read_exr(file("n.exr"));
    EXPECT_NEAR(n.channels.at("R")[0], 0.0f, 1e-3f);
    EXPECT_NEAR(n.channels.at("G")[0], 0.0f, 1e-3f);
    EXPECT_NEAR(n.channels.at("B")[0], 1.0f, 1e-3f);

    // Without a camera they cannot be turned: they are left out, and the log says so.
    write("c.json", R"({"version": "1.0", "passes": [], "outputs": {"c": "scene.color"}})");
    r = run_cli({"run", "--graph", file("c.json"), "--input", file("blender.exr"), "--output",
                 file("c.exr")});
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_HAS(r.out, "world-space normals ignored");
}
