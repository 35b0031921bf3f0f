// The vocabulary a node is written in (engine/nodes/node.h): parameter helpers, choices bound to
// shader defines, and the one size rule (graph::extent_of) nodes and the compiler share.
#include "engine/base/error.h"
#include "engine/graph/compiler.h"
#include "engine/nodes/registry.h"
#include "engine/shipped/shipped.h"

#include <gtest/gtest.h>

using namespace ag;

namespace {

nodes::BuildContext context_for(graph::Graph& g, const nodes::NodeType& t, nlohmann::json set) {
    nlohmann::json full = nlohmann::json::object();
    for (const nodes::ParamSpec& p : t.params)
        if (!p.default_value.is_null()) full[p.name] = p.default_value;
    for (auto& [k, v] : set.items())
        full[k] = v;
    nodes::BuildContext ctx{g, "n", {}, nodes::Params(full), "", {}};
    ctx.type = &t;
    return ctx;
}

// Every shipped shader's text, to look a define's name up in.
std::string all_shader_text() {
    std::string s;
    for (const shipped::File& f : shipped::shaders())
        s += std::string(f.text) + "\n";
    return s;
}

} // namespace

TEST(NodeParams, HelpersFillTheSpecAsTheTablesDid) {
    const nodes::ParamSpec n = nodes::number("radius_m", 1.0, {0.001, 1000}, "m", "how far");
    EXPECT_EQ(n.type, nodes::ParamType::Number);
    EXPECT_EQ(n.default_value, 1.0);
    EXPECT_EQ(n.min, 0.001);
    EXPECT_EQ(n.max, 1000);
    EXPECT_EQ(n.unit, "m");
    EXPECT_EQ(n.doc, "how far");
    const nodes::ParamSpec open = nodes::number("ev100", nullptr, {}, "EV", "optional");
    EXPECT_TRUE(open.default_value.is_null());
    EXPECT_TRUE(std::isinf(open.min) && open.min < 0 && std::isinf(open.max));
    EXPECT_EQ(nodes::integer("taps", 7, {3, 32}, "", "d").type, nodes::ParamType::Integer);
    EXPECT_EQ(nodes::flag("karis", true, "d").default_value, true);
    EXPECT_EQ(nodes::path("lut", "d").type, nodes::ParamType::Path);
    const nodes::ParamSpec c =
        nodes::choice("curve", "power", {{"srgb", "CURVE=0"}, {"power", ""}}, "d");
    EXPECT_EQ(c.choices, (std::vector<std::string>{"srgb", "power"}));
    EXPECT_EQ(c.defines, (std::vector<std::string>{"CURVE=0", ""}));
    EXPECT_EQ(c.default_value, "power");
    EXPECT_EQ(nodes::numbered("K", {"a", "b"})[1].define, "K=1");
}

TEST(NodeParams, AChoiceWhoseDefaultIsNotAValueIsATableError) {
    EXPECT_THROW(nodes::choice("mode", "bogus", {{"a", ""}, {"b", ""}}, "d"), Error);
}

// Each choice carries one define per value; a named define is one its shaders test, so an
// enum cannot name a shader variant that does not exist.
TEST(NodeParams, EveryChoiceIsBoundToDefinesTheShadersKnow) {
    const std::string shaders = all_shader_text();
    int bound = 0;
    for (const nodes::NodeType& t : nodes::builtin_nodes().types())
        for (const nodes::ParamSpec& p : t.params) {
            if (p.type != nodes::ParamType::Enum) continue;
            ASSERT_EQ(p.defines.size(), p.choices.size()) << t.name << "." << p.name;
            std::set<std::string> seen;
            for (const std::string& d : p.defines) {
                if (d.empty()) continue;
                EXPECT_TRUE(seen.insert(d).second)
                    << t.name << "." << p.name << ": two values select " << d;
                const std::string key = d.substr(0, d.find('='));
                EXPECT_NE(shaders.find(key), std::string::npos)
                    << t.name << "." << p.name << ": no shader tests " << key;
                ++bound;
            }
        }
    EXPECT_GE(bound, 20); // tonemap's 7 operators, gamma, vignette, bloom, ssr, fxaa, ...
}

TEST(NodeParams, DefinesOfFollowsTheChosenValue) {
    graph::Graph g;
    const nodes::NodeType& tm = *nodes::builtin_nodes().find("tonemap");
    EXPECT_EQ(context_for(g, tm, {{"operator", "agx"}}).defines_of({"operator"}),
              (std::vector<std::string>{"OPERATOR=6"}));
    EXPECT_EQ(context_for(g, tm, {{"operator", "clamp"}}).defines_of({"operator"}),
              (std::vector<std::string>{"OPERATOR=0"}));
    const nodes::NodeType& gm = *nodes::builtin_nodes().find("gamma");
    EXPECT_EQ(context_for(g, gm, {{"direction", "encode"}}).defines_of({"curve", "direction"}),
              (std::vector<std::string>{"CURVE=0"}));
    EXPECT_EQ(context_for(g, gm, {{"curve", "power"}, {"direction", "decode"}})
                  .defines_of({"curve", "direction"}),
              (std::vector<std::string>{"CURVE=1", "DECODE"}));
    // Asking for a parameter that is not a choice is a programming error, said clearly.
    EXPECT_THROW(context_for(g, tm, {}).defines_of({"white"}), Error);
}

// The one size rule: ceil(base * num / den), at least 1 per side.
TEST(SizeRule, ExtentOfFollowsTheChainAsTheCompilerDoes) {
    EXPECT_EQ(graph::scaled({1920, 1080}, 1, 4).width, 480u);
    EXPECT_EQ(graph::scaled({7, 3}, 1, 4).width, 2u);
    EXPECT_EQ(graph::scaled({7, 3}, 1, 4).height, 1u);
    EXPECT_EQ(graph::scaled({1, 1}, 1, 16).width, 1u);
    EXPECT_EQ(graph::full_mip_count({1, 1}), 1u);
    EXPECT_EQ(graph::full_mip_count({1920, 1080}), 11u);

    graph::Graph g;
    graph::ImageDesc d;
    d.size = graph::SizeSpec::absolute(1001, 17);
    const auto in = g.import_image("in", d);
    d.size = graph::SizeSpec::like(in, 1, 2);
    const auto half = g.create_image("half", d);
    d.size = graph::SizeSpec::like(half, 3, 5);
    const auto odd = g.create_image("odd", d);
    const graph::Extent e = graph::extent_of(g, odd);
    EXPECT_EQ(e.width, (((1001 + 1) / 2) * 3 + 4) / 5); // ceil(ceil(1001/2) * 3/5)
    EXPECT_EQ(e.height, ((17 + 1) / 2 * 3 + 4) / 5);
    // The compiler gives the image the same size.
    graph::Pass p;
    p.name = "w";
    p.uses = {{in, graph::Usage::StorageRead}, {odd, graph::Usage::StorageWrite}};
    p.work = graph::ComputeWork{.shader = "x.comp", .dispatch = {.cover = odd}};
    g.add_pass(p);
    g.mark_output(odd);
    const graph::Plan plan = graph::compile(g);
    EXPECT_EQ(plan.resources[odd].extent.width, e.width);
    EXPECT_EQ(plan.resources[odd].extent.height, e.height);
}

// den = 0 (or num = 0) was 1x1 to bloom, 1 per side to lens_flare and an error to the
// compiler: now it is the compiler's error wherever the size is asked for.
TEST(SizeRule, AZeroRatioIsAnErrorNamingTheImage) {
    for (auto [num, den] : {std::pair{1u, 0u}, std::pair{0u, 1u}}) {
        graph::Graph g;
        graph::ImageDesc d;
        d.size = graph::SizeSpec::absolute(64, 64);
        const auto in = g.import_image("in", d);
        d.size = graph::SizeSpec::like(in, num, den);
        const auto bad = g.create_image("bad", d);
        try {
            graph::extent_of(g, bad);
            ADD_FAILURE() << "no error for " << num << "/" << den;
        } catch (const Error& e) {
            EXPECT_EQ(e.kind(), ErrorKind::Config);
            EXPECT_NE(std::string(e.what()).find("'bad' has a zero size ratio"), std::string::npos)
                << e.what();
        }
        // A node asking for it (lens_flare caps its mips by it) says the same.
        const nodes::NodeType& lf = *nodes::builtin_nodes().find("lens_flare");
        nodes::BuildContext ctx = context_for(g, lf, {});
        ctx.inputs["color"] = bad;
        EXPECT_THROW(lf.build(ctx), Error);
    }
}
