// Graph configs: every error class names the file and the JSON pointer (line:column for
// syntax), overrides are checked like the file, the round trip is lossless, optional and
// disabled passes are bypassed, reload keeps the old graph on error, and the generated
// schema and pass reference are current and agree with the loader.
#include "engine/config/builder.h"
#include "engine/config/config.h"
#include "engine/config/generators.h"
#include "engine/base/echo.h"
#include "engine/base/json_messages.h"
#include "engine/base/error.h"
#include "engine/graph/compiler.h"
#include "engine/graph/verifier.h"
#include "engine/pipeline.h"
#include "engine/scene/test_frame.h"
#include "fuzz/fuzz_config_body.h"
#include "engine/nodes/node.h"
#include "support/run_command.h"
#include "support/scratch_dir.h"
#include "support/vulkan_test.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace fs = std::filesystem;
using namespace ag;
using nlohmann::json;

namespace {

// A distinctive path, so "the message names the file" cannot pass by accident.
const std::string kPath = "configs/my-graph.json";

fs::path source_root() {
    return fs::path(AG_SOURCE_CONFIG_DIR).parent_path();
}

std::string read_text(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

void write_text(const fs::path& p, const std::string& text) {
    std::ofstream out(p, std::ios::binary);
    out << text;
}

// expose (exposure) → tm (tonemap) → out (gamma): the shipped default's shape.
json base_config() {
    return json::parse(R"({
      "version": "1.0",
      "passes": [
        { "id": "expose", "type": "exposure", "inputs": { "color": "scene.color" } },
        { "id": "tm", "type": "tonemap", "inputs": { "color": "expose.color" },
          "params": { "operator": "aces" } },
        { "id": "out", "type": "gamma", "inputs": { "color": "tm.color" } }
      ],
      "outputs": { "final": "out.color" }
    })");
}

std::string error_of_text(const std::string& text) {
    try {
        config::parse(text, kPath);
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config) << e.what();
        return e.what();
    }
    ADD_FAILURE() << "no error for:\n" << text;
    return "";
}

std::string error_of(const json& j) {
    return error_of_text(j.dump(2));
}

std::string override_error(const std::string& assignment) {
    config::GraphConfig g = config::parse(base_config().dump(), kPath);
    try {
        config::apply_override(g, assignment);
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config);
        return e.what();
    }
    ADD_FAILURE() << "no error for --set " << assignment;
    return "";
}

bool starts_with(const std::string& s, const std::string& prefix) {
    return s.rfind(prefix, 0) == 0;
}

#define EXPECT_HAS(haystack, needle)                                                               \
    EXPECT_NE(std::string(haystack).find(needle), std::string::npos)                               \
        << "expected to find: " << (needle) << "\nin: " << (haystack)

// A scene with every input the format knows.
config::SceneInfo full_scene(uint32_t w = 32, uint32_t h = 16) {
    config::SceneInfo s;
    s.width = w;
    s.height = h;
    s.slots = {config::scene_slots().begin(), config::scene_slots().end()};
    s.camera = scene::Camera{}; // depth comes with a camera: the screen-space nodes need one
    return s;
}

config::SceneInfo color_scene(uint32_t w = 32, uint32_t h = 16) {
    config::SceneInfo s;
    s.width = w;
    s.height = h;
    return s;
}

const graph::Pass* pass_named(const graph::Graph& g, const std::string& name) {
    for (const graph::Pass& p : g.passes())
        if (p.name == name) return &p;
    return nullptr;
}

// A pass runs on its own or as a member of a fused kernel (engine/graph/fusion.h).
bool plan_runs(const graph::Plan& plan, const std::string& pass) {
    for (const graph::Step& s : plan.steps)
        if (plan.graph.passes()[s.pass].name == pass) return true;
    for (const graph::FusedGroup& f : plan.fused)
        for (graph::PassId m : f.members)
            if (plan.graph.passes()[m].name == pass) return true;
    return false;
}

// A config with one pass of `type`, every input wired to scene.color (parse only checks
// that references exist), and the given params.
json single_pass(const nodes::NodeType& t, const json& params = json::object()) {
    json inputs = json::object();
    for (const nodes::SlotSpec& s : t.inputs)
        if (s.required) inputs[s.name] = "scene.color";
    json pass = {{"id", "p"}, {"type", t.name}, {"inputs", inputs}};
    if (!params.empty()) pass["params"] = params;
    return {{"version", "1.0"},
            {"passes", json::array({pass})},
            {"outputs", {{"final", "p." + t.outputs.front().name}}}};
}

std::string registry_number(double v) {
    std::ostringstream o;
    o.precision(10);
    o << v;
    return o.str();
}

class ConfigFiles : public test::ScratchDir {};

} // namespace

// ---- syntax -----------------------------------------------------------------------------

TEST(ConfigErrors, SyntaxErrorNamesFileLineAndColumn) {
    // Line 3, column 14 is the stray ','.
    const std::string text = "{\n  \"version\": \"1.0\",\n  \"passes\": [,\n  ]\n}\n";
    const std::string e = error_of_text(text);
    EXPECT_TRUE(starts_with(e, kPath + ":3:14: JSON syntax error: ")) << e;
    EXPECT_HAS(e, "unexpected ','");
}

TEST(ConfigErrors, SyntaxErrorAtEndOfInput) {
    const std::string text = "{\n  \"version\": \"1.0\",\n  \"passes\": [\n";
    const std::string e = error_of_text(text);
    EXPECT_TRUE(starts_with(e, kPath + ":4:1: JSON syntax error: ")) << e;
    EXPECT_HAS(e, "end of input");
}

TEST(ConfigErrors, CommentsAreAllowed) {
    const std::string text =
        "// a line comment\n{ /* a block comment */\n" + base_config().dump(2).substr(1);
    EXPECT_NO_THROW(config::parse(text, kPath));
}

TEST(ConfigErrors, NumberOverflowIsAConfigErrorWithPosition) {
    json j = base_config();
    j["passes"][1]["params"]["white"] = 1; // placeholder, replaced in the text
    std::string text = j.dump(2);
    const size_t at = text.find("\"white\": 1");
    text.replace(at, 10, "\"white\": 1e999");
    const std::string e = error_of_text(text);
    EXPECT_TRUE(starts_with(e, kPath + ":")) << e;
    EXPECT_HAS(e, "number overflow parsing '1e999'");
}

TEST(ConfigErrors, DeepNestingIsRejectedNotACrash) {
    // 200000 levels overflowed the stack (recursive JSON copies) before the depth limit.
    const std::string deep = std::string(200000, '[') + std::string(200000, ']');
    json j = base_config();
    std::string text = j.dump();
    text.replace(text.find("\"aces\""), 6, deep);
    const std::string e = error_of_text(text);
    EXPECT_TRUE(starts_with(e, kPath + ":1:")) << e.substr(0, 200);
    EXPECT_HAS(e, "nested deeper than 64 levels");
    // Brackets inside strings and comments do not count.
    json ok = base_config();
    ok["description"] = std::string(100, '[');
    EXPECT_NO_THROW(config::parse("/* " + std::string(100, '{') + " */" + ok.dump(), kPath));
}

TEST(ConfigErrors, LongIdIsCheckedWithoutRecursion) {
    // std::regex overflowed the stack on a 200000-character id.
    json j = base_config();
    j["passes"][2]["id"] = std::string(200000, 'a') + "!";
    j["outputs"]["final"] = "tm.color";
    const std::string e = error_of(j);
    EXPECT_HAS(e, kPath + ": /passes/2/id: ");
    EXPECT_HAS(e, "is not a valid id");
    EXPECT_LT(e.size(), 400u) << "the message quotes a shortened id";
}

TEST(ConfigErrors, RootMustBeAnObject) {
    EXPECT_EQ(error_of_text("[1, 2]"), kPath + ": /: expected an object, got an array");
}

// ---- keys, types, values ------------------------------------------------------------------

TEST(ConfigErrors, UnknownTopLevelKeySuggestsTheNearest) {
    json j = base_config();
    j["outputz"] = j["outputs"];
    const std::string e = error_of(j);
    EXPECT_TRUE(
        starts_with(e, kPath + ": /outputz: unknown key 'outputz'; did you mean 'outputs'?"))
        << e;
    EXPECT_HAS(e, "(valid: $schema, version, description, passes, outputs)");
}

TEST(ConfigErrors, UnknownPassKeySuggestsTheNearest) {
    json j = base_config();
    j["passes"][1]["param"] = j["passes"][1]["params"];
    j["passes"][1].erase("params");
    const std::string e = error_of(j);
    EXPECT_TRUE(
        starts_with(e, kPath + ": /passes/1/param: unknown key 'param'; did you mean 'params'?"))
        << e;
}

TEST(ConfigErrors, UnknownNodeTypeListsTheNearestNames) {
    json j = base_config();
    j["passes"][1]["type"] = "tonemapper";
    const std::string e = error_of(j);
    EXPECT_TRUE(starts_with(
        e, kPath + ": /passes/1/type: unknown node type 'tonemapper'; did you mean 'tonemap'?"))
        << e;
    for (const nodes::NodeType& t : nodes::builtin_nodes().types())
        EXPECT_HAS(e, t.name);
}

TEST(ConfigErrors, WrongTypes) {
    json j = base_config();
    j["passes"][1]["params"]["white"] = "4";
    EXPECT_EQ(error_of(j), kPath + ": /passes/1/params/white: expected a number, got a string");

    j = base_config();
    j["passes"] = json::object();
    EXPECT_EQ(error_of(j), kPath + ": /passes: expected an array, got an object");

    j = base_config();
    j["passes"][0]["enabled"] = "no";
    EXPECT_EQ(error_of(j), kPath + ": /passes/0/enabled: expected a boolean, got a string");

    j = base_config();
    j["passes"][2]["inputs"]["color"] = 3;
    EXPECT_EQ(error_of(j),
              kPath + ": /passes/2/inputs/color: expected a reference string, got an integer");

    j = base_config();
    j["passes"][2]["type"] = json::array();
    EXPECT_EQ(error_of(j), kPath + ": /passes/2/type: expected a string, got an array");

    j = base_config();
    j["passes"][2].erase("id");
    EXPECT_EQ(error_of(j), kPath + ": /passes/2/id: missing (expected a string)");

    j = base_config();
    j["passes"][1]["params"] = json::array();
    EXPECT_EQ(error_of(j), kPath + ": /passes/1/params: expected an object, got an array");
}

TEST(ConfigErrors, UnknownParameterSuggestsTheNearest) {
    json j = base_config();
    j["passes"][1]["params"]["whit"] = 4;
    const std::string e = error_of(j);
    EXPECT_TRUE(starts_with(
        e,
        kPath + ": /passes/1/params/whit: tonemap has no parameter 'whit'; did you mean 'white'?"))
        << e;
}

TEST(ConfigErrors, OutOfRangeNamesTheRange) {
    const nodes::ParamSpec* spec = nodes::builtin_nodes().find("tonemap")->param("white");
    ASSERT_TRUE(spec && std::isfinite(spec->min) && std::isfinite(spec->max));
    json j = base_config();
    j["passes"][1]["params"]["white"] = -1;
    EXPECT_EQ(error_of(j), kPath + ": /passes/1/params/white: value -1 is out of range [" +
                               registry_number(spec->min) + ", " + registry_number(spec->max) +
                               "]");
}

TEST(ConfigErrors, BadEnumValueSuggestsTheNearest) {
    json j = base_config();
    j["passes"][1]["params"]["operator"] = "acse";
    const std::string e = error_of(j);
    EXPECT_TRUE(starts_with(e, kPath + ": /passes/1/params/operator: 'acse' is not a valid "
                                       "operator; did you mean 'aces'? (valid: "))
        << e;
    for (const std::string& c : nodes::builtin_nodes().find("tonemap")->param("operator")->choices)
        EXPECT_HAS(e, c);
}

// Every parameter of every registered node type is checked, so a new node's table is
// covered the moment it is registered.
TEST(ConfigErrors, EveryRegisteredParameterIsChecked) {
    int checked = 0;
    for (const nodes::NodeType& t : nodes::builtin_nodes().types()) {
        EXPECT_NO_THROW(config::parse(single_pass(t).dump(), kPath)) << t.name;
        for (const nodes::ParamSpec& p : t.params) {
            const std::string ptr = kPath + ": /passes/0/params/" + p.name + ": ";
            switch (p.type) {
            case nodes::ParamType::Number:
            case nodes::ParamType::Integer:
                EXPECT_HAS(error_of(single_pass(t, {{p.name, "x"}})), ptr + "expected a");
                if (std::isfinite(p.max)) {
                    EXPECT_HAS(error_of(single_pass(t, {{p.name, p.max + 1}})),
                               ptr + "value " + registry_number(p.max + 1) + " is out of range");
                }
                if (std::isfinite(p.min)) {
                    EXPECT_HAS(error_of(single_pass(t, {{p.name, p.min - 1}})),
                               ptr + "value " + registry_number(p.min - 1) + " is out of range");
                }
                if (p.type == nodes::ParamType::Integer) {
                    // Integral floats are integers (as in JSON Schema); 2.5 is not.
                    EXPECT_HAS(
                        error_of(single_pass(
                            t, {{p.name, std::floor(std::isfinite(p.min) ? p.min : 0.0) + 0.5}})),
                        ptr + "expected an integer");
                    const double mid = std::isfinite(p.min) ? p.min : 0.0;
                    const config::GraphConfig g =
                        config::parse(single_pass(t, {{p.name, double(mid)}}).dump(), kPath);
                    EXPECT_TRUE(g.nodes[0].params[p.name].is_number_integer());
                }
                break;
            case nodes::ParamType::Boolean:
                EXPECT_EQ(error_of(single_pass(t, {{p.name, 1}})),
                          ptr + "expected a boolean, got an integer");
                break;
            case nodes::ParamType::Enum:
                EXPECT_HAS(error_of(single_pass(t, {{p.name, "no_such_choice"}})),
                           ptr + "'no_such_choice' is not a valid " + p.name);
                for (const std::string& c : p.choices)
                    EXPECT_NO_THROW(config::parse(single_pass(t, {{p.name, c}}).dump(), kPath))
                        << t.name << "." << p.name << "=" << c;
                break;
            case nodes::ParamType::String:
            case nodes::ParamType::Path:
                EXPECT_EQ(error_of(single_pass(t, {{p.name, 1.5}})),
                          ptr + "expected a string, got a number");
                break;
            }
            if (!p.default_value.is_null()) {
                EXPECT_NO_THROW(
                    config::parse(single_pass(t, {{p.name, p.default_value}}).dump(), kPath))
                    << t.name << "." << p.name << ": the default must pass the check";
            }
            ++checked;
        }
    }
    EXPECT_GT(checked, 0);
}

// ---- references, ids, cycles --------------------------------------------------------------

TEST(ConfigErrors, DanglingReferenceListsTheSlotsThatExist) {
    json j = base_config();
    j["passes"][2]["inputs"]["color"] = "tm.colour";
    EXPECT_EQ(error_of(j), kPath + ": /passes/2/inputs/color: dangling reference 'tm.colour': "
                                   "pass 'tm' (tonemap) has no output 'colour'; did you mean "
                                   "'color'? (valid: color)");

    j = base_config();
    j["passes"][2]["inputs"]["color"] = "tmm.color";
    EXPECT_EQ(error_of(j), kPath + ": /passes/2/inputs/color: dangling reference 'tmm.color': no "
                                   "pass has id 'tmm'; did you mean 'tm'? (valid: scene, expose, "
                                   "tm, out)");

    j = base_config();
    j["passes"][0]["inputs"]["color"] = "scene.dpth";
    const std::string e = error_of(j);
    EXPECT_TRUE(starts_with(e, kPath + ": /passes/0/inputs/color: the scene has no slot 'dpth'; "
                                       "did you mean 'depth'?"))
        << e;

    j = base_config();
    j["outputs"]["final"] = "out.colr";
    EXPECT_HAS(error_of(j), kPath + ": /outputs/final: dangling reference 'out.colr'");

    j = base_config();
    j["outputs"]["final"] = "out";
    EXPECT_EQ(error_of(j), kPath + ": /outputs/final: 'out' is not a reference of the form "
                                   "'pass.slot' or 'scene.slot'");
}

TEST(ConfigErrors, ForwardReferencesAreFine) {
    json j = base_config();
    std::swap(j["passes"][0], j["passes"][2]); // out, tm, expose: file order is free
    const config::GraphConfig g = config::parse(j.dump(), kPath);
    const auto order = config::dependency_order(g);
    ASSERT_EQ(order.size(), 3u);
    EXPECT_EQ(order[0]->id, "expose");
    EXPECT_EQ(order[1]->id, "tm");
    EXPECT_EQ(order[2]->id, "out");
}

TEST(ConfigErrors, DuplicateIds) {
    json j = base_config();
    j["passes"][2]["id"] = "tm";
    j["passes"][2]["inputs"]["color"] = "expose.color";
    j["outputs"]["final"] = "tm.color";
    EXPECT_EQ(error_of(j), kPath + ": /passes/2/id: duplicate id 'tm' (first used at /passes/1)");
}

TEST(ConfigErrors, ReservedAndInvalidIds) {
    json j = base_config();
    j["passes"][2]["id"] = "scene";
    j["outputs"]["final"] = "tm.color";
    EXPECT_EQ(error_of(j), kPath + ": /passes/2/id: 'scene' is reserved for the graph's inputs");
    j["passes"][2]["id"] = "a.b";
    EXPECT_HAS(error_of(j), kPath + ": /passes/2/id: 'a.b' is not a valid id");
}

TEST(ConfigErrors, CycleNamesThePassesOnIt) {
    json j = base_config();
    // expose reads out: expose → tm → out → expose; "late" only hangs off the cycle.
    j["passes"][0]["inputs"]["color"] = "out.color";
    j["passes"].push_back(
        {{"id", "late"}, {"type", "gamma"}, {"inputs", {{"color", "out.color"}}}});
    j["outputs"]["final"] = "late.color";
    const std::string e = error_of(j);
    EXPECT_TRUE(starts_with(e, kPath + ": /passes: cycle among passes 'expose' → 'tm' → 'out' → "
                                       "'expose' (at /passes/0, /passes/1, /passes/2)"))
        << e;
    EXPECT_EQ(e.find("late"), std::string::npos) << "downstream of the cycle, not on it: " << e;
}

TEST(ConfigErrors, SelfLoopIsACycle) {
    json j = base_config();
    j["passes"][1]["inputs"]["color"] = "tm.color";
    EXPECT_HAS(error_of(j), kPath + ": /passes: cycle among passes 'tm' → 'tm'");
}

TEST(ConfigErrors, MissingRequiredInputAndUnknownSlot) {
    json j = base_config();
    j["passes"][1].erase("inputs");
    EXPECT_EQ(error_of(j), kPath + ": /passes/1/inputs: pass 'tm' (tonemap) needs input 'color'");

    j = base_config();
    j["passes"][1]["inputs"] = {{"colour", "expose.color"}};
    EXPECT_EQ(error_of(j), kPath + ": /passes/1/inputs/colour: tonemap has no input slot 'colour'; "
                                   "did you mean 'color'? (valid: color)");
}

TEST(ConfigErrors, VersionAndRequiredSections) {
    json j = base_config();
    j["version"] = "2.0";
    EXPECT_EQ(error_of(j),
              kPath + ": /version: unsupported version \"2.0\" (supported: the string \"1.0\")");
    j["version"] = 1.0;
    EXPECT_EQ(error_of(j),
              kPath + ": /version: unsupported version 1.0 (supported: the string \"1.0\")");
    j.erase("version");
    EXPECT_EQ(error_of(j), kPath + ": /version: missing; this format is version \"1.0\"");

    j = base_config();
    j.erase("outputs");
    EXPECT_HAS(error_of(j), kPath + ": /outputs: missing");
    j["outputs"] = json::object();
    EXPECT_EQ(error_of(j), kPath + ": /outputs: expected a non-empty object of name → reference, "
                                   "got an empty object");
    j = base_config();
    j.erase("passes");
    EXPECT_EQ(error_of(j), kPath + ": /passes: missing: a graph needs a list of passes");
}

TEST(ConfigErrors, PointerEscapesKeys) {
    json j = base_config();
    j["passes"][1]["params"]["a/b~c"] = 1;
    EXPECT_HAS(error_of(j), kPath + ": /passes/1/params/a~1b~0c: tonemap has no parameter");
}

TEST(ConfigErrors, LoadFileNamesTheFile) {
    try {
        config::load_file("/nonexistent/graph.json");
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config);
        EXPECT_EQ(
            std::string(e.what()),
            "/nonexistent/graph.json: cannot open the graph config: No such file or directory");
    }
    try {
        config::load_file(fs::temp_directory_path().string());
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_HAS(e.what(), "is a directory");
    }
}

TEST(ConfigErrors, NearestSuggestsOnlyCloseNames) {
    EXPECT_EQ(config::nearest("bloon", {"bloom", "glow"}),
              "; did you mean 'bloom'? (valid: bloom, glow)");
    EXPECT_EQ(config::nearest("xyzzy", {"bloom", "glow"}), " (valid: bloom, glow)");
    EXPECT_EQ(config::nearest("aloom", {"bloom", "gloom", "glow"}),
              "; did you mean 'bloom', 'gloom'? (valid: bloom, gloom, glow)");
    EXPECT_EQ(config::nearest("a", {}), "");
}

// ---- scene inputs, optional and disabled passes -------------------------------------------

// "dv" reads the scene's depth; the scene in these tests has colour only. (No registered
// node needs depth yet, so a tonemap pass stands in: the builder only looks at references.)
json depth_config(bool optional) {
    json j = base_config();
    json dv = {{"id", "dv"}, {"type", "tonemap"}, {"inputs", {{"color", "scene.depth"}}}};
    if (optional) dv["optional"] = true;
    j["passes"].push_back(dv);
    return j;
}

TEST(ConfigScene, MissingSceneInputNamesThePass) {
    const config::GraphConfig g = config::parse(depth_config(false).dump(), kPath);
    try {
        config::build_graph(g, color_scene());
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config);
        EXPECT_EQ(std::string(e.what()),
                  kPath + ": /passes/3/inputs/color: pass 'dv' cannot run: input 'color' "
                          "(scene.depth): the scene provides no depth (mark the pass "
                          "\"optional\": true to bypass it when the input is absent)");
    }
    // With depth in the scene it runs.
    const graph::Plan plan = graph::compile(config::build_graph(g, full_scene()).graph);
    EXPECT_TRUE(graph::verify(plan).empty());
}

// An optional *slot* (ssr's material) whose source the scene lacks is left unwired, with a
// note; the pass still runs. A required slot's absence is still an error.
TEST(ConfigScene, AbsentSourceOfAnOptionalSlotIsLeftOut) {
    const config::GraphConfig g = config::parse(R"({"version": "1.0", "passes": [
        {"id": "r", "type": "ssr", "inputs": {"color": "scene.color", "depth": "scene.depth",
                                              "normal": "scene.normal",
                                              "material": "scene.material"}}],
      "outputs": {"out": "r.color"}})",
                                                kPath);
    config::SceneInfo s = full_scene();
    s.slots = {"color", "depth", "normal"};
    config::BuiltGraph built = config::build_graph(g, s);
    ASSERT_EQ(built.notes.size(), 1u);
    EXPECT_EQ(built.notes[0], "pass 'r': optional input 'material' (scene.material) left out: "
                              "the scene provides no material");
    EXPECT_NE(pass_named(built.graph, "r"), nullptr);
    s.slots = {"color", "normal"};
    EXPECT_THROW(config::build_graph(g, s), Error);
}

TEST(ConfigScene, OptionalPassIsBypassedAndNoted) {
    const config::GraphConfig g = config::parse(depth_config(true).dump(), kPath);
    config::BuiltGraph built = config::build_graph(g, color_scene());
    ASSERT_EQ(built.notes.size(), 1u);
    EXPECT_EQ(built.notes[0], "pass 'dv' bypassed: input 'color' (scene.depth): the scene "
                              "provides no depth");
    EXPECT_EQ(pass_named(built.graph, "dv"), nullptr);
    const graph::Plan plan = graph::compile(built.graph);
    EXPECT_TRUE(graph::verify(plan).empty());
    EXPECT_TRUE(plan_runs(plan, "out"));

    // plan_for reports the note too (what `afterglow plan` prints).
    std::vector<std::string> notes;
    plan_for(g, color_scene(), {}, &notes);
    EXPECT_EQ(notes, built.notes);

    // A scene with depth runs it (nothing is bypassed); an output that needs the
    // bypassed pass is an error naming it.
    EXPECT_TRUE(config::build_graph(g, full_scene()).notes.empty());
    json j = depth_config(true);
    j["outputs"]["depth"] = "dv.color";
    const config::GraphConfig g2 = config::parse(j.dump(), kPath);
    try {
        config::build_graph(g2, color_scene());
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(std::string(e.what()),
                  kPath + ": /outputs/depth: 'dv.color' is unavailable: 'dv' is bypassed");
    }
}

TEST(ConfigScene, DisabledPassPassesItsMainInputOn) {
    json j = base_config();
    j["passes"][1]["enabled"] = false;
    const config::GraphConfig g = config::parse(j.dump(), kPath);
    config::BuiltGraph built = config::build_graph(g, color_scene());
    EXPECT_EQ(pass_named(built.graph, "tm"), nullptr);
    const graph::Pass* out = pass_named(built.graph, "out");
    ASSERT_NE(out, nullptr);
    // gamma reads what exposure wrote, as if tm were not there.
    ASSERT_FALSE(out->uses.empty());
    EXPECT_EQ(built.graph.resource(out->uses[0].resource).name, "expose.color");
    ASSERT_EQ(built.notes.size(), 1u);
    EXPECT_EQ(built.notes[0], "pass 'tm' bypassed: disabled");
    const graph::Plan plan = graph::compile(built.graph);
    EXPECT_TRUE(graph::verify(plan).empty());

    // A disabled pass needs nothing from the scene, even when not optional.
    json d = depth_config(false);
    d["passes"][3]["enabled"] = false;
    EXPECT_NO_THROW(config::build_graph(config::parse(d.dump(), kPath), color_scene()));
}

TEST(ConfigScene, DisablingTheFirstPassFeedsTheSceneOn) {
    json j = base_config();
    j["passes"][0]["enabled"] = false;
    config::BuiltGraph built = config::build_graph(config::parse(j.dump(), kPath), color_scene());
    const graph::Pass* tm = pass_named(built.graph, "tm");
    ASSERT_NE(tm, nullptr);
    EXPECT_EQ(built.graph.resource(tm->uses[0].resource).name, "scene.color.sanitized");
}

// ---- round trip ---------------------------------------------------------------------------

void expect_round_trip(const std::string& text, const std::string& what) {
    const config::GraphConfig a = config::parse(text, kPath);
    const nlohmann::ordered_json dumped = config::to_json(a);
    const config::GraphConfig b = config::parse(dumped.dump(2), kPath);
    EXPECT_EQ(config::to_json(b), dumped) << what;
    // The same graph, field by field (to_json could hide a loss it makes twice).
    ASSERT_EQ(a.nodes.size(), b.nodes.size()) << what;
    for (size_t i = 0; i < a.nodes.size(); ++i) {
        EXPECT_EQ(a.nodes[i].id, b.nodes[i].id) << what;
        EXPECT_EQ(a.nodes[i].type, b.nodes[i].type) << what;
        EXPECT_EQ(a.nodes[i].inputs, b.nodes[i].inputs) << what;
        EXPECT_EQ(a.nodes[i].params, b.nodes[i].params) << what;
        EXPECT_EQ(a.nodes[i].written_params, b.nodes[i].written_params) << what;
        EXPECT_EQ(a.nodes[i].enabled, b.nodes[i].enabled) << what;
        EXPECT_EQ(a.nodes[i].optional, b.nodes[i].optional) << what;
        EXPECT_EQ(a.nodes[i].comment, b.nodes[i].comment) << what;
    }
    EXPECT_EQ(a.outputs, b.outputs) << what;
    EXPECT_EQ(a.schema, b.schema) << what;
    EXPECT_EQ(a.description, b.description) << what;
}

TEST(ConfigRoundTrip, ShippedConfigs) {
    int n = 0;
    for (const auto& e : fs::directory_iterator(AG_SOURCE_CONFIG_DIR))
        if (e.path().extension() == ".json") {
            expect_round_trip(read_text(e.path()), e.path().string());
            ++n;
        }
    EXPECT_GE(n, 2);
}

// `afterglow run` writes the first output: the first the file lists, not the first by name.
TEST(ConfigRoundTrip, OutputsAndInputsKeepTheFileOrder) {
    const std::string text = R"({"version": "1.0", "passes": [
        {"id": "tm", "type": "tonemap", "inputs": {"color": "scene.color"}}],
      "outputs": {"zeta": "tm.color", "alpha": "scene.color"}})";
    const config::GraphConfig g = config::parse(text, kPath);
    ASSERT_EQ(g.outputs.size(), 2u);
    EXPECT_EQ(g.outputs[0].first, "zeta");
    EXPECT_EQ(g.outputs[1].first, "alpha");
    EXPECT_EQ(config::to_json(g)["outputs"].begin().key(), "zeta");
    const config::BuiltGraph built = config::build_graph(g, color_scene());
    EXPECT_EQ(built.outputs.front().first, "zeta");
}

TEST(ConfigRoundTrip, EveryFeature) {
    json j = depth_config(true);
    j["$schema"] = "schema/graph.schema.json";
    j["description"] = "round trip";
    j["passes"][0]["enabled"] = false;
    j["passes"][0]["comment"] = "off for now";
    j["passes"][1]["params"]["white"] = 8.5;
    j["outputs"]["preview"] = "tm.color";
    expect_round_trip("// comment\n" + j.dump(2), "every feature");
    // Defaults are filled in but not written back: the dump says what the file said.
    const config::GraphConfig g = config::parse(j.dump(), kPath);
    EXPECT_TRUE(g.nodes[2].params.contains("curve"));
    EXPECT_FALSE(config::to_json(g)["passes"][2].contains("params"));
}

// ---- --set --------------------------------------------------------------------------------

TEST(ConfigOverride, SetsAndChecksLikeTheFile) {
    config::GraphConfig g = config::parse(base_config().dump(), kPath);
    config::apply_override(g, "tm.operator=hable");
    config::apply_override(g, "tm.white=8");
    config::apply_override(g, "out.curve=\"power\"");
    config::apply_override(g, "expose.enabled=false");
    EXPECT_EQ(g.nodes[1].params["operator"], "hable");
    EXPECT_EQ(g.nodes[1].params["white"], 8);
    EXPECT_EQ(g.nodes[2].params["curve"], "power");
    EXPECT_FALSE(g.nodes[0].enabled);
    // Overrides survive the round trip.
    EXPECT_EQ(config::to_json(g)["passes"][1]["params"]["operator"], "hable");
}

TEST(ConfigOverride, Errors) {
    const std::string at = ": " + kPath + ": /passes/1/params/";
    EXPECT_EQ(
        override_error("tm.whit=3"),
        "--set tm.whit=3" + at +
            "whit: tonemap has no parameter 'whit'; did you "
            "mean 'white'? (valid: " +
            [] {
                std::string s;
                for (const auto& p : nodes::builtin_nodes().find("tonemap")->params)
                    s += (s.empty() ? "" : ", ") + p.name;
                return s;
            }() +
            ")");
    EXPECT_EQ(override_error("tm.white=abc"),
              "--set tm.white=abc" + at + "white: expected a number, got a string");
    EXPECT_HAS(override_error("tm.white=-1"),
               "--set tm.white=-1" + at + "white: value -1 is out of range [");
    EXPECT_HAS(override_error("tm.operator=acse"),
               "--set tm.operator=acse" + at +
                   "operator: 'acse' is not a valid operator; did "
                   "you mean 'aces'?");
    EXPECT_EQ(override_error("tmm.white=3"), "--set tmm.white=3: " + kPath +
                                                 " has no pass with id 'tmm'; did you mean 'tm'? "
                                                 "(valid: expose, tm, out)");
    EXPECT_EQ(override_error("tm=3"), "--set tm=3: expected pass.param=value, e.g. "
                                      "tm.operator=aces");
    EXPECT_EQ(override_error("tm.enabled=maybe"),
              "--set tm.enabled=maybe: " + kPath +
                  ": /passes/1/enabled: expected true or false, got 'maybe'");
    EXPECT_HAS(override_error("tm.white=1e999"), "the number '1e999' is out of range");
    EXPECT_HAS(override_error("tm.white=" + std::string(100, '[')), "nested deeper");
}

// ---- reload (needs the device) ------------------------------------------------------------

class ConfigReload : public test::VulkanTest {
  protected:
    void SetUp() override {
        VulkanTest::SetUp();
        dir_ = fs::temp_directory_path() / ("afterglow-test-reload-" + std::to_string(::getpid()));
        fs::remove_all(dir_);
        fs::create_directories(dir_);
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(dir_, ec);
        VulkanTest::TearDown();
    }
    fs::path dir_;
};

TEST_F(ConfigReload, KeepsTheOldGraphOnErrorAndSwitchesOnSuccess) {
    const std::string first = (dir_ / "first.json").string();
    const std::string broken = (dir_ / "broken.json").string();
    const std::string needs_depth = (dir_ / "needs-depth.json").string();
    const std::string second = (dir_ / "second.json").string();
    write_text(first, base_config().dump(2));
    write_text(broken, "{\n  \"version\": \"1.0\",\n  \"passes\": [,\n");
    write_text(needs_depth, depth_config(false).dump(2));
    json j = base_config();
    j["passes"][2]["params"] = {{"curve", "power"}, {"gamma", 1.0}}; // no encoding at all
    write_text(second, j.dump(2));

    const config::SceneInfo scene = color_scene(32, 16);
    const Image frame = make_test_frame(32, 16);
    Pipeline p(*ctx, *shaders, config::load_file(first), scene);
    p.run({frame, {}, {}});
    const Image before = p.output("final");

    std::string e = p.reload(broken);
    EXPECT_TRUE(starts_with(e, broken + ":3:14: JSON syntax error")) << e;
    EXPECT_EQ(p.config().path, first);
    e = p.reload(needs_depth);
    EXPECT_HAS(e, needs_depth + ": /passes/3/inputs/color: pass 'dv' cannot run");
    EXPECT_EQ(p.config().path, first);
    e = p.reload((dir_ / "absent.json").string());
    EXPECT_HAS(e, "cannot open");

    p.run({frame, {}, {}});
    const Image kept = p.output("final");
    EXPECT_EQ(kept.data, before.data) << "the old graph still runs, unchanged";

    EXPECT_EQ(p.reload(second), "");
    EXPECT_EQ(p.config().path, second);
    p.run({frame, {}, {}});
    const Image after = p.output("final");
    ASSERT_EQ(after.data.size(), before.data.size());
    // sRGB encoding lifts mid-tones (0.2 → 0.48); gamma 1 leaves them: the new graph runs.
    double diff = 0;
    for (size_t i = 0; i < after.data.size(); ++i)
        diff = std::max(diff, double(std::fabs(after.data[i] - before.data[i])));
    EXPECT_GT(diff, 0.1);
}

// ---- generated files: schema and pass reference -------------------------------------------

std::string first_difference(const std::string& a, const std::string& b) {
    std::istringstream sa(a), sb(b);
    std::string la, lb;
    for (int line = 1;; ++line) {
        const bool ha = bool(std::getline(sa, la)), hb = bool(std::getline(sb, lb));
        if (!ha && !hb) return "";
        if (!ha || !hb || la != lb)
            return "first difference at line " + std::to_string(line) +
                   ":\n  committed: " + (ha ? la : "<end>") +
                   "\n  generated: " + (hb ? lb : "<end>");
    }
}

TEST(ConfigGenerated, SchemaIsCurrent) {
    const fs::path committed = source_root() / "graph-configs/schema/graph.schema.json";
    const std::string generated = config::json_schema_text();
    EXPECT_TRUE(read_text(committed) == generated)
        << committed.string()
        << " is stale (the node registry changed). Regenerate it with\n"
           "    scripts/gen-docs.sh <build-dir>\n"
           "or <build-dir>/bin/afterglow schema > graph-configs/schema/graph.schema.json\n"
        << first_difference(read_text(committed), generated);
}

TEST(ConfigGenerated, PassesDocIsCurrent) {
    const fs::path committed = source_root() / "docs/passes.md";
    const std::string generated = config::passes_markdown();
    EXPECT_TRUE(read_text(committed) == generated)
        << committed.string()
        << " is stale (the node registry changed). Regenerate it with\n"
           "    scripts/gen-docs.sh <build-dir>\n"
           "or <build-dir>/bin/afterglow passes --format markdown > docs/passes.md\n"
        << first_difference(read_text(committed), generated);
}

TEST(ConfigGenerated, PassesDocCoversTheRegistry) {
    const std::string md = config::passes_markdown();
    for (const nodes::NodeType& t : nodes::builtin_nodes().types()) {
        EXPECT_HAS(md, "\n## " + t.name + "\n");
        for (const nodes::ParamSpec& p : t.params)
            EXPECT_HAS(md, "| `" + p.name + "` | " + nodes::param_type_name(p.type) + " |");
        for (const nodes::SlotSpec& s : t.inputs)
            EXPECT_HAS(md, "| `" + s.name + "` | " + (s.required ? "yes" : "no") + " |");
    }
}

// The examples the pass reference shows parse as configs.
TEST(ConfigGenerated, PassesDocExamplesParse) {
    const std::string md = config::passes_markdown();
    int n = 0;
    for (size_t at = md.find("```json\n"); at != std::string::npos;
         at = md.find("```json\n", at + 1)) {
        const size_t end = md.find("\n```", at + 8);
        json pass = json::parse(md.substr(at + 8, end - at - 8));
        // Wire inputs that name no scene slot to scene.color; parse checks references only.
        for (auto& [slot, ref] : pass["inputs"].items())
            if (ref.get<std::string>().rfind("PASS.", 0) == 0) ref = "scene.color";
        const nodes::NodeType* t = nodes::builtin_nodes().find(pass["type"]);
        ASSERT_NE(t, nullptr);
        json cfg = {{"version", "1.0"},
                    {"passes", json::array({pass})},
                    {"outputs",
                     {{"final", pass["id"].get<std::string>() + "." + t->outputs.front().name}}}};
        EXPECT_NO_THROW(config::parse(cfg.dump(), kPath)) << pass.dump();
        ++n;
    }
    EXPECT_EQ(n, int(nodes::builtin_nodes().types().size()));
}

// ---- docs/graph-format.md: its examples are tested ----------------------------------------

struct DocBlock {
    std::string lang; // json or jsonc
    std::string text;
    int line = 0;         // of the opening fence
    bool invalid = false; // preceded by <!-- invalid -->
    std::string needs;    // <!-- needs: a, b --> : skipped until the registry has them
    std::string expected; // for invalid blocks: the ```text block after it
};

std::vector<DocBlock> doc_blocks(const std::string& md) {
    std::vector<std::string> lines;
    std::istringstream in(md);
    for (std::string l; std::getline(in, l);)
        lines.push_back(l);
    std::vector<DocBlock> blocks;
    for (size_t i = 0; i < lines.size(); ++i) {
        if (lines[i] != "```json" && lines[i] != "```jsonc") continue;
        DocBlock b;
        b.lang = lines[i].substr(3);
        b.line = int(i) + 1;
        for (size_t k = i; k-- > 0 && !lines[k].empty();) {
            if (lines[k] == "<!-- invalid -->") b.invalid = true;
            if (starts_with(lines[k], "<!-- needs: "))
                b.needs = lines[k].substr(12, lines[k].size() - 12 - 4);
        }
        size_t j = i + 1;
        for (; j < lines.size() && lines[j] != "```"; ++j)
            b.text += lines[j] + "\n";
        if (b.invalid) {
            size_t k = j + 1;
            while (k < lines.size() && lines[k] != "```text")
                ++k;
            for (++k; k < lines.size() && lines[k] != "```"; ++k)
                b.expected += (b.expected.empty() ? "" : "\n") + lines[k];
        }
        blocks.push_back(b);
        i = j;
    }
    return blocks;
}

// A `<!-- needs: ... -->` item: "type", "type.param" or "type.param=value"; examples of
// node types and values still being written are checked from the day they exist.
bool registry_has(std::string need) {
    need.erase(0, need.find_first_not_of(' '));
    need.erase(need.find_last_not_of(' ') + 1);
    const size_t dot = need.find('.'), eq = need.find('=');
    const nodes::NodeType* t = nodes::builtin_nodes().find(need.substr(0, dot));
    if (!t || dot == std::string::npos) return t != nullptr;
    const nodes::ParamSpec* p = t->param(need.substr(dot + 1, eq - dot - 1));
    if (!p || eq == std::string::npos) return p != nullptr;
    const std::string value = need.substr(eq + 1);
    return std::find(p->choices.begin(), p->choices.end(), value) != p->choices.end();
}

bool needs_met(const std::string& needs) {
    std::istringstream in(needs);
    for (std::string item; std::getline(in, item, ',');)
        if (!registry_has(item)) return false;
    return true;
}

// "…" in the doc stands for text the doc leaves out (the list of valid names grows).
bool matches_elided(const std::string& actual, const std::string& expected) {
    size_t pos = 0, from = 0;
    const std::string ellipsis = "…";
    for (;;) {
        const size_t cut = expected.find(ellipsis, from);
        const std::string piece = expected.substr(from, cut - from);
        const size_t found = actual.find(piece, pos);
        if (found == std::string::npos || (from == 0 && found != 0)) return false;
        pos = found + piece.size();
        if (cut == std::string::npos) return pos == actual.size();
        from = cut + ellipsis.size();
    }
}

TEST(ConfigDoc, EveryExampleParsesAndEveryBrokenOneFailsAsShown) {
    const fs::path doc = source_root() / "docs/graph-format.md";
    const std::vector<DocBlock> blocks = doc_blocks(read_text(doc));
    int valid = 0, invalid = 0;
    for (const DocBlock& b : blocks) {
        const std::string where = doc.string() + ":" + std::to_string(b.line);
        if (!needs_met(b.needs)) {
            std::printf("skipping %s: needs %s, not registered yet\n", where.c_str(),
                        b.needs.c_str());
            continue;
        }
        if (b.invalid) {
            ++invalid;
            EXPECT_FALSE(b.expected.empty()) << where << ": an invalid example shows its error";
            try {
                const config::GraphConfig g = config::parse(b.text, "graph.json");
                config::build_graph(g, color_scene()); // some errors only show at build time
                ADD_FAILURE() << where << ": expected an error";
            } catch (const Error& e) {
                EXPECT_TRUE(matches_elided(e.what(), b.expected))
                    << where << ": the doc shows\n  " << b.expected << "\nbut the loader says\n  "
                    << e.what();
            }
            continue;
        }
        ++valid;
        try {
            const config::GraphConfig g = config::parse(b.text, "graph.json");
            const graph::Plan plan = graph::compile(config::build_graph(g, full_scene()).graph);
            EXPECT_TRUE(graph::verify(plan).empty()) << where;
        } catch (const Error& e) {
            ADD_FAILURE() << where << ": " << e.what();
        }
    }
    EXPECT_GE(valid, 3);
    EXPECT_GE(invalid, 3);
}

TEST(ConfigDoc, ElidedMatching) {
    EXPECT_TRUE(matches_elided("a: b (valid: x, y)", "a: b (valid: …)"));
    EXPECT_TRUE(matches_elided("abc", "abc"));
    EXPECT_FALSE(matches_elided("abcd", "abc"));
    EXPECT_FALSE(matches_elided("xabc", "abc"));
    EXPECT_FALSE(matches_elided("a: c (valid: x)", "a: b (valid: …)"));
}

// ---- the schema, checked by an independent validator (python3-jsonschema) ------------------

const char* kValidatorScript = R"PY(
import json, sys
import jsonschema
schema = json.load(open(sys.argv[1], encoding="utf-8"))
jsonschema.Draft7Validator.check_schema(schema)
validator = jsonschema.Draft7Validator(schema)
status = 0
expect = None
for arg in sys.argv[2:]:
    if arg in ("--valid", "--invalid"):
        expect = arg
        continue
    doc = json.load(open(arg, encoding="utf-8"))
    errors = sorted(validator.iter_errors(doc), key=lambda e: list(e.absolute_path))
    if expect == "--valid" and errors:
        status = 1
        print("UNEXPECTED-INVALID %s: /%s: %s" % (arg, "/".join(map(str, errors[0].absolute_path)), errors[0].message))
    elif expect == "--invalid" and not errors:
        status = 1
        print("UNEXPECTED-VALID %s" % arg)
    else:
        print("ok %s" % arg)
sys.exit(status)
)PY";

std::string python_with_jsonschema() {
    for (const char* py : {"/usr/bin/python3", "python3"})
        if (test::run_command(std::string(py) + " -c 'import jsonschema'").status == 0) return py;
    return "";
}

TEST_F(ConfigFiles, SchemaAcceptsShippedConfigsAndRejectsBrokenOnes) {
    const std::string python = python_with_jsonschema();
    if (python.empty()) GTEST_SKIP() << "python3 with jsonschema (python3-jsonschema) not found";
    // The generator's output (equal to the committed file when SchemaIsCurrent passes), so
    // a stale committed schema fails one test, not two.
    const std::string schema = file("graph.schema.json");
    write_text(schema, config::json_schema_text());
    write_text(file("validate.py"), kValidatorScript);

    std::string valid, invalid;
    int n_valid = 0, n_invalid = 0;
    for (const auto& e : fs::directory_iterator(AG_SOURCE_CONFIG_DIR))
        if (e.path().extension() == ".json") valid += " '" + e.path().string() + "'", ++n_valid;
    // The doc's plain-JSON examples (jsonc ones carry comments, which JSON Schema tools
    // do not read).
    for (const DocBlock& b : doc_blocks(read_text(source_root() / "docs/graph-format.md"))) {
        if (b.lang != "json" || b.invalid) continue;
        if (!needs_met(b.needs)) continue;
        const std::string f = file("doc-" + std::to_string(b.line) + ".json");
        write_text(f, b.text);
        valid += " '" + f + "'";
        ++n_valid;
    }

    // Broken configs the schema must reject: each of them is also rejected by the loader,
    // so the two agree on these classes.
    std::vector<std::pair<std::string, json>> broken;
    auto add = [&](const std::string& name, json j) { broken.emplace_back(name, std::move(j)); };
    json j = base_config();
    j["outputz"] = j["outputs"];
    add("unknown-top-key", j);
    j = base_config();
    j["passes"][1]["param"] = json::object();
    add("unknown-pass-key", j);
    j = base_config();
    j["passes"][1]["type"] = "tonemapper";
    add("unknown-type", j);
    j = base_config();
    j["version"] = "2.0";
    add("bad-version", j);
    j = base_config();
    j["passes"][1]["inputs"] = {{"colour", "expose.color"}};
    add("unknown-slot", j);
    j = base_config();
    j["passes"][1].erase("inputs");
    add("missing-input", j);
    j = base_config();
    j["passes"][1]["inputs"]["color"] = "scene.dpth";
    add("bad-scene-slot", j);
    j = base_config();
    j["passes"][1]["id"] = "scene";
    add("reserved-id", j);
    j = base_config();
    j["outputs"] = json::object();
    add("no-outputs", j);
    // Per node type and parameter, from the registry: the if/then branch of every type
    // is live.
    for (const nodes::NodeType& t : nodes::builtin_nodes().types()) {
        add(t.name + "-unknown-param", single_pass(t, {{"no_such_param", 1}}));
        for (const nodes::ParamSpec& p : t.params) {
            if (p.type == nodes::ParamType::Enum)
                add(t.name + "-" + p.name + "-enum", single_pass(t, {{p.name, "no_such_choice"}}));
            else if (p.type == nodes::ParamType::Boolean)
                add(t.name + "-" + p.name + "-type", single_pass(t, {{p.name, 1}}));
            else if (p.type == nodes::ParamType::String || p.type == nodes::ParamType::Path)
                add(t.name + "-" + p.name + "-type", single_pass(t, {{p.name, 1}}));
            else if (std::isfinite(p.max))
                add(t.name + "-" + p.name + "-range", single_pass(t, {{p.name, p.max + 1}}));
            else
                add(t.name + "-" + p.name + "-type", single_pass(t, {{p.name, "x"}}));
            if (p.type == nodes::ParamType::Integer)
                add(t.name + "-" + p.name + "-fraction",
                    single_pass(t, {{p.name, std::floor(std::isfinite(p.min) ? p.min : 0) + 0.5}}));
        }
    }
    for (auto& [name, cfg] : broken) {
        const std::string f = file("broken-" + name + ".json");
        write_text(f, cfg.dump(2));
        invalid += " '" + f + "'";
        ++n_invalid;
        EXPECT_THROW(config::parse(cfg.dump(), f), Error) << name << ": the loader accepts it";
    }

    const test::CommandResult r =
        test::run_command(python + " '" + file("validate.py") + "' '" + schema + "' --valid" +
                          valid + " --invalid" + invalid);
    EXPECT_EQ(r.status, 0) << r.out;
    size_t oks = 0;
    for (size_t at = r.out.find("ok "); at != std::string::npos; at = r.out.find("ok ", at + 1))
        if (at == 0 || r.out[at - 1] == '\n') ++oks;
    EXPECT_EQ(oks, size_t(n_valid + n_invalid)) << r.out;
}

// ---- fuzz regressions ----------------------------------------------------------------------

// Inputs the fuzzer (tests/fuzz/run.sh) found, plus the seed corpus, replayed on every build.
TEST(ConfigFuzz, RegressionsAndSeedsReplay) {
    int n = 0;
    for (const fs::path& dir :
         {fs::path(AG_TEST_DATA_DIR) / "fuzz-regressions", fs::path(AG_SOURCE_CONFIG_DIR)}) {
        if (!fs::exists(dir)) continue;
        for (const auto& e : fs::directory_iterator(dir)) {
            if (!e.is_regular_file()) continue;
            const std::string bytes = read_text(e.path());
            try {
                fuzz::check_config_bytes(reinterpret_cast<const uint8_t*>(bytes.data()),
                                         bytes.size());
            } catch (const std::exception& ex) {
                ADD_FAILURE() << e.path().string() << ": " << ex.what();
            }
            ++n;
        }
    }
    EXPECT_GE(n, 3);
}

// ---- hostile input (issue 15) -----------------------------------------------------------

namespace {

// nlohmann keeps the last of two equal keys silently: the first "operator" was lost.
TEST(ConfigHostile, DuplicateKeyNamesBothPlaces) {
    const std::string text =
        "{\n  \"version\": \"1.0\",\n  \"passes\": [\n"
        "    { \"id\": \"tm\", \"type\": \"tonemap\",\n"
        "      \"inputs\": { \"color\": \"scene.color\" },\n"
        "      \"params\": { \"operator\": \"aces\", \"operator\": \"reinhard\" } }\n"
        "  ],\n  \"outputs\": { \"final\": \"tm.color\" }\n}\n";
    const std::string e = error_of_text(text);
    EXPECT_HAS(e, kPath + ":6:39: duplicate key 'operator' (first at 6:19)");
    // Escapes name the same key; equal keys in different objects are fine.
    EXPECT_HAS(error_of_text(R"({"version": "1.0", "vers\u0069on": "1.0"})"),
               "duplicate key 'version' (first at 1:2)");
    EXPECT_NO_THROW(config::parse(base_config().dump(), kPath));
}

// "1000.0000001 is out of range [0, 1000]" read as nonsense: the value is shown in full.
TEST(ConfigHostile, RangeMessagesShowEnoughDigits) {
    json j = base_config();
    j["passes"].push_back(
        {{"id", "bloom"}, {"type", "bloom"}, {"inputs", {{"color", "tm.color"}}}});
    config::GraphConfig g = config::parse(j.dump(), kPath);
    try {
        config::apply_override(g, "bloom.intensity=1000.0000001");
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_HAS(e.what(), "value 1000.0000001 is out of range [0, 1000]");
    }
    EXPECT_EQ(config::number_text(0.1), "0.1");
    EXPECT_EQ(config::number_text(2.5), "2.5");
    EXPECT_EQ(config::number_text(0.0001), "0.0001"); // as docs/passes.md writes it
}

// Ids, keys and paths are echoed escaped and capped: an escape sequence in an id reached
// the terminal, a NUL cut the message, a long word made a long message.
TEST(ConfigHostile, EchoedTextIsEscapedAndCapped) {
    json j = base_config();
    j["passes"][0]["id"] = "ev\x1b[31mil\nx";
    const std::string e = error_of(j);
    EXPECT_HAS(e, "'ev\\x1b[31mil\\nx'");
    EXPECT_EQ(e.find('\x1b'), std::string::npos) << e;
    j["passes"][0]["id"] = std::string("a\0b", 3);
    EXPECT_HAS(error_of(j), "'a\\0b'");
    j["passes"][0]["id"] = std::string(100000, 'x') + "!";
    const std::string longer = error_of(j);
    EXPECT_LT(longer.size(), 1000u) << longer.size();
    EXPECT_HAS(longer, "(100001 bytes)");
    EXPECT_EQ(config::echo("caf\xc3\xa9 \xe2\x80\xa6"), "caf\xc3\xa9 \xe2\x80\xa6"); // UTF-8 kept
    EXPECT_EQ(config::echo("\xc2\x9b"
                           "2J"),
              "\\xc2\\x9b2J"); // C1 CSI
    EXPECT_EQ(config::echo("\xff"), "\\xff");
}

// `afterglow validate /dev/zero` grew to 2 GB and ended in "internal error: std::bad_alloc"
// (exit 4); a graph config is capped at 64 MiB and refused as a config error.
TEST(ConfigHostile, EndlessConfigIsCapped) {
    try {
        config::load_file("/dev/zero");
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config);
        EXPECT_HAS(e.what(), "/dev/zero: larger than the 64 MiB a graph config may have");
    }
}

// GraphConfig::find and Graph::find_resource scanned linearly: a 40k-pass chain took
// 8-15 s. Here 20k passes load, build and compile; the time is in the benchmark notes,
// this only checks the chain is handled (ids found by the index, in order).
TEST(ConfigHostile, LongChainsLoadThroughTheIndex) {
    json j = {{"version", "1.0"}, {"passes", json::array()}};
    std::string prev = "scene.color";
    for (int i = 0; i < 20000; ++i) {
        const std::string id = "p" + std::to_string(i);
        j["passes"].push_back({{"id", id}, {"type", "gamma"}, {"inputs", {{"color", prev}}}});
        prev = id + ".color";
    }
    j["outputs"] = {{"final", prev}};
    const config::GraphConfig g = config::parse(j.dump(), kPath);
    ASSERT_EQ(g.nodes.size(), 20000u);
    EXPECT_EQ(g.find("p12345"), &g.nodes[12345]);
    EXPECT_EQ(g.find("p20000"), nullptr);
    graph::CompileOptions unfused; // one step per pass (fused, the chain is 1/8 as many)
    unfused.fusion = false;
    const graph::Plan plan = plan_for(g, full_scene(8, 8), unfused, nullptr);
    EXPECT_EQ(plan.steps.size(), 20001u); // and the input sanitiser
}

// A LUT named by a config from elsewhere could be /etc/passwd or ../../secret, and its
// first token was echoed in the parse error: paths stay inside the config's directory.
TEST(ConfigHostile, PathsStayInsideTheConfigDirectory) {
    json j = base_config();
    j["passes"].push_back(
        {{"id", "g"}, {"type", "color_grade"}, {"inputs", {{"color", "tm.color"}}}});
    for (const char* bad : {"/etc/passwd", "../x.cube", "luts/../../x.cube"}) {
        j["passes"][3]["params"] = {{"lut", bad}};
        const std::string e = error_of(j);
        EXPECT_HAS(e, kPath + ": /passes/3/params/lut: '" + bad + "'");
        EXPECT_HAS(e, "stay inside its directory");
    }
    j["passes"][3]["params"] = {{"lut", "luts/./a/../x.cube"}};
    EXPECT_NO_THROW(config::parse(j.dump(), kPath));
    config::GraphConfig g = config::parse(j.dump(), kPath);
    try {
        config::apply_override(g, "g.lut=/etc/passwd");
        ADD_FAILURE() << "no error";
    } catch (const Error& e) {
        EXPECT_HAS(e.what(), "is an absolute path");
    }
}

} // namespace
