// The graph compiler: order, culling, barriers, layouts, aliasing and its errors.
#include "engine/config/config.h"
#include "engine/base/error.h"
#include "engine/graph/compiler.h"
#include "engine/graph/verifier.h"
#include "engine/pipeline.h"
#include "engine/scene/demo_scene.h"
#include "support/graphs.h"

#include <fstream>
#include <gtest/gtest.h>
#include <sstream>

using namespace ag;
using namespace ag::graph;
using ag::test::GraphBuilder;
using ag::test::R;
using ag::test::RW;
using ag::test::S;
using ag::test::W;

namespace {

const Step& step_named(const Plan& p, const std::string& name) {
    for (const Step& s : p.steps)
        if (p.graph.passes()[s.pass].name == name) return s;
    throw std::runtime_error("no step " + name);
}

const Barrier* barrier_on(const Plan& p, const Step& s, const std::string& resource) {
    for (const Barrier& b : s.barriers)
        if (p.graph.resource(b.resource).name == resource) return &b;
    return nullptr;
}

std::string compile_error(const Graph& g) {
    try {
        compile(g);
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Config);
        return e.what();
    }
    return "";
}

} // namespace

TEST(Compiler, RawGetsAStorageBarrier) {
    GraphBuilder b;
    auto in = b.input();
    auto a = b.image("a"), c = b.image("c");
    b.pass("A", {R(in), W(a)});
    b.pass("B", {R(a), W(c)});
    b.g.mark_output(c);
    Plan p = compile(b.g);
    const Barrier* x = barrier_on(p, step_named(p, "B"), "a");
    ASSERT_NE(x, nullptr);
    EXPECT_EQ(x->src_stage, VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT);
    EXPECT_EQ(x->src_access, VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);
    EXPECT_EQ(x->dst_access, VK_ACCESS_2_SHADER_STORAGE_READ_BIT);
    EXPECT_EQ(x->old_layout, VK_IMAGE_LAYOUT_GENERAL);
    EXPECT_EQ(x->new_layout, VK_IMAGE_LAYOUT_GENERAL);
    EXPECT_TRUE(verify(p).empty());
}

TEST(Compiler, ReadAfterReadInASyncedStageCostsNoBarrier) {
    GraphBuilder b;
    auto in = b.input();
    auto a = b.image("a"), c = b.image("c"), d = b.image("d");
    b.pass("A", {R(in), W(a)});
    b.pass("B", {R(a), W(c)});
    b.pass("C", {R(a), W(d)});
    b.g.mark_output(c);
    b.g.mark_output(d);
    Plan p = compile(b.g);
    EXPECT_NE(barrier_on(p, step_named(p, "B"), "a"), nullptr);
    EXPECT_EQ(barrier_on(p, step_named(p, "C"), "a"), nullptr);
    EXPECT_TRUE(verify(p).empty());
}

TEST(Compiler, SampledReadsTransitionToShaderReadOnlyAndBack) {
    GraphBuilder b;
    auto in = b.input();
    auto a = b.image("a"), c = b.image("c"), d = b.image("d");
    b.pass("A", {R(in), W(a)});
    b.pass("B", {S(a), W(c)});
    b.pass("C", {R(a), R(c), W(d)});
    b.g.mark_output(d);
    Plan p = compile(b.g);
    const Barrier* to_read = barrier_on(p, step_named(p, "B"), "a");
    ASSERT_NE(to_read, nullptr);
    EXPECT_EQ(to_read->old_layout, VK_IMAGE_LAYOUT_GENERAL);
    EXPECT_EQ(to_read->new_layout, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
    EXPECT_EQ(to_read->dst_access, VK_ACCESS_2_SHADER_SAMPLED_READ_BIT);
    const Barrier* back = barrier_on(p, step_named(p, "C"), "a");
    ASSERT_NE(back, nullptr);
    EXPECT_EQ(back->new_layout, VK_IMAGE_LAYOUT_GENERAL);
    // The transition rewrites the image: it must wait for B's sampled read (WAR).
    EXPECT_TRUE(back->src_stage & VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT);
    EXPECT_TRUE(verify(p).empty());
}

TEST(Compiler, AliasingReusesMemoryWithWarAndWawBarriers) {
    GraphBuilder b;
    auto in = b.input();
    auto t1 = b.image("t1"), t2 = b.image("t2"), t3 = b.image("t3"), out = b.image("out");
    b.pass("A", {R(in), W(t1)});
    b.pass("B", {R(t1), W(t2)});
    b.pass("C", {R(t2), W(t3)});
    b.pass("D", {R(t3), W(out)});
    b.g.mark_output(out);
    Plan p = compile(b.g);
    EXPECT_EQ(p.resources[t1].physical, p.resources[t3].physical);
    const Barrier* x = barrier_on(p, step_named(p, "C"), "t3");
    ASSERT_NE(x, nullptr);
    EXPECT_EQ(x->old_layout, VK_IMAGE_LAYOUT_UNDEFINED); // earlier contents discarded
    EXPECT_TRUE(x->src_stage & VK_PIPELINE_STAGE_2_COMPUTE_SHADER_BIT); // B's read: WAR
    EXPECT_TRUE(x->src_access & VK_ACCESS_2_SHADER_STORAGE_WRITE_BIT);  // A's write: WAW
    EXPECT_LT(p.transient_bytes(), p.unaliased_bytes());
    EXPECT_TRUE(verify(p).empty());

    Plan off = compile(b.g, {.aliasing = false});
    EXPECT_NE(off.resources[t1].physical, off.resources[t3].physical);
    EXPECT_EQ(off.transient_bytes(), off.unaliased_bytes());
    EXPECT_TRUE(verify(off).empty());
}

TEST(Compiler, CullsWhatNoOutputNeedsUnlessNeverCull) {
    GraphBuilder b;
    auto in = b.input();
    auto a = b.image("a"), unused = b.image("unused"), kept = b.image("kept");
    b.pass("A", {R(in), W(a)});
    b.pass("Dead", {R(in), W(unused)});
    b.pass("Kept", {R(in), W(kept)}, /*never_cull=*/true);
    b.g.mark_output(a);
    Plan p = compile(b.g);
    ASSERT_EQ(p.culled.size(), 1u);
    EXPECT_EQ(p.graph.passes()[p.culled[0]].name, "Dead");
    EXPECT_FALSE(p.resources[unused].used);
    EXPECT_EQ(p.steps.size(), 2u);
    EXPECT_TRUE(verify(p).empty());
}

TEST(Compiler, ReadWriteVersionsOrderReadersFirst) {
    GraphBuilder b;
    auto in = b.input();
    auto a = b.image("a"), c = b.image("c");
    b.pass("Make", {R(in), W(a)});
    b.pass("Read", {R(a), W(c)});
    b.pass("Update", {RW(a)});
    b.g.mark_output(a);
    b.g.mark_output(c);
    Plan p = compile(b.g);
    ASSERT_EQ(p.steps.size(), 3u);
    EXPECT_EQ(p.graph.passes()[p.steps[2].pass].name, "Update"); // after the reader (WAR)
    EXPECT_TRUE(verify(p).empty());
}

TEST(Compiler, ErrorsNameThePasses) {
    {
        GraphBuilder b;
        auto in = b.input();
        auto a = b.image("a"), c = b.image("c");
        b.pass("First", {R(c), W(a)});
        b.pass("Second", {R(a), R(in), W(c)});
        b.g.mark_output(c);
        const std::string e = compile_error(b.g);
        EXPECT_NE(e.find("cycle"), std::string::npos) << e;
        EXPECT_NE(e.find("'First'"), std::string::npos) << e;
        EXPECT_NE(e.find("'Second'"), std::string::npos) << e;
    }
    {
        GraphBuilder b;
        auto a = b.image("ghost"), c = b.image("c");
        b.pass("Reader", {R(a), W(c)});
        b.g.mark_output(c);
        const std::string e = compile_error(b.g);
        EXPECT_NE(e.find("missing producer"), std::string::npos) << e;
        EXPECT_NE(e.find("'Reader'"), std::string::npos) << e;
        EXPECT_NE(e.find("'ghost'"), std::string::npos) << e;
    }
    {
        GraphBuilder b;
        auto in = b.input();
        auto a = b.image("a");
        b.pass("One", {R(in), W(a)});
        b.pass("Two", {R(in), W(a)});
        b.g.mark_output(a);
        const std::string e = compile_error(b.g);
        EXPECT_NE(e.find("two writers"), std::string::npos) << e;
        EXPECT_NE(e.find("'One'"), std::string::npos) << e;
        EXPECT_NE(e.find("'Two'"), std::string::npos) << e;
    }
    {
        GraphBuilder b;
        auto in = b.input();
        auto a = b.image("a");
        b.pass("Bad", {{in, Usage::Uniform}, W(a)});
        b.g.mark_output(a);
        const std::string e = compile_error(b.g);
        EXPECT_NE(e.find("'Bad'"), std::string::npos) << e;
        EXPECT_NE(e.find("uniform"), std::string::npos) << e;
    }
    {
        GraphBuilder b;
        auto in = b.input();
        b.pass("Clobber", {W(in)});
        b.g.mark_output(in);
        EXPECT_NE(compile_error(b.g).find("imported"), std::string::npos);
    }
    {
        GraphBuilder b;
        auto in = b.input();
        auto a = b.image("a");
        b.pass("Twice", {R(in), S(in), W(a)});
        b.g.mark_output(a);
        EXPECT_NE(compile_error(b.g).find("twice"), std::string::npos);
    }
    {
        GraphBuilder b;
        auto in = b.input();
        ImageDesc huge = b.desc(20000, 4);
        auto a = b.g.create_image("huge", huge);
        b.pass("Big", {R(in), W(a)});
        b.g.mark_output(a);
        EXPECT_NE(compile_error(b.g).find("20000x4"), std::string::npos);
    }
}

TEST(Compiler, AliasedResidentsNeverOverlapInRandomGraphs) {
    for (unsigned seed = 1; seed <= 60; ++seed) {
        Graph g = ag::test::random_graph(seed, 4 + seed % 14);
        Plan p = compile(g);
        // Independently of the verifier: residents of one physical image have disjoint
        // lifetimes, and inputs/outputs live alone.
        for (const Physical& ph : p.physicals)
            for (size_t i = 0; i < ph.residents.size(); ++i) {
                const PlannedResource& a = p.resources[ph.residents[i]];
                if (ph.residents.size() > 1) {
                    EXPECT_FALSE(g.resource(ph.residents[i]).imported);
                    EXPECT_FALSE(g.resource(ph.residents[i]).exported);
                }
                for (size_t j = i + 1; j < ph.residents.size(); ++j) {
                    const PlannedResource& c = p.resources[ph.residents[j]];
                    EXPECT_TRUE(a.last_step < c.first_step || c.last_step < a.first_step)
                        << "seed " << seed;
                }
            }
        const auto problems = verify(p);
        EXPECT_TRUE(problems.empty()) << "seed " << seed << ": " << problems.front();
    }
}

TEST(Compiler, MipChainsGetPerMipBarriers) {
    GraphBuilder b;
    auto in = b.input();
    ImageDesc d = b.desc(16, 16);
    d.mips = 3;
    auto pyr = b.g.create_image("pyr", d);
    auto out = b.image("out");
    b.pass("Down0", {R(in), {pyr, Usage::StorageWrite, 0, 1}});
    b.pass("Down1", {{pyr, Usage::Sampled, 0, 1}, {pyr, Usage::StorageWrite, 1, 1}});
    b.pass("Down2", {{pyr, Usage::Sampled, 1, 1}, {pyr, Usage::StorageWrite, 2, 1}});
    b.pass("Up", {{pyr, Usage::Sampled, 0, 3}, W(out)});
    b.g.mark_output(out);
    Plan p = compile(b.g);
    EXPECT_TRUE(verify(p).empty());
    // Up samples all three mips; mip 2 was just written, mips 0-1 were already sampled
    // (read-only layout) so only mip 2 needs a barrier.
    const Step& up = step_named(p, "Up");
    ASSERT_EQ(up.barriers.size(), 2u); // mip 2 of pyr, and out's first write
    const Barrier* x = barrier_on(p, up, "pyr");
    ASSERT_NE(x, nullptr);
    EXPECT_EQ(x->base_mip, 2u);
    EXPECT_EQ(x->mip_count, 1u);
}

TEST(Compiler, GoldenPlan) {
    config::GraphConfig c =
        config::load_file(std::string(AG_TEST_DATA_DIR) + "/golden/plan_graph.json");
    config::SceneInfo scene;
    scene.width = 64;
    scene.height = 32;
    // Unfused (as before fusion existed) and fused: the whole tail is one kernel.
    for (const bool fusion : {false, true}) {
        const std::string text = dump_text(plan_for(c, scene, {.fusion = fusion}));
        const std::string path = std::string(AG_TEST_DATA_DIR) + "/golden/plan_64x32" +
                                 (fusion ? "_fused" : "") + ".txt";
        if (std::getenv("AG_UPDATE_GOLDEN")) std::ofstream(path) << text;
        std::ifstream in(path);
        ASSERT_TRUE(in) << "missing " << path << " (run with AG_UPDATE_GOLDEN=1 to create it)";
        std::stringstream golden;
        golden << in.rdbuf();
        EXPECT_EQ(text, golden.str())
            << "plan changed; if on purpose, rerun with AG_UPDATE_GOLDEN=1";
    }
}

TEST(Compiler, PlanDumpsAreDeterministicAndParse) {
    Graph g = ag::test::random_graph(7);
    Plan a = compile(g), b = compile(g);
    EXPECT_EQ(dump_text(a), dump_text(b));
    EXPECT_EQ(dump_json(a), dump_json(b));
    auto j = nlohmann::json::parse(dump_json(a));
    EXPECT_EQ(j["steps"].size(), a.steps.size());
    const std::string dot = dump_dot(a);
    EXPECT_EQ(dot.rfind("digraph plan {", 0), 0u);
}

namespace ag {

// Visibility is tracked barrier by barrier (stages x accesses each), not as two masks: on a
// rendered scene the G-buffer reads the frame constants as storage in its vertex and
// fragment stages, film grain's body then as a uniform in compute, and automatic exposure
// as storage in compute. Two masks (vertex|fragment|compute, storage|uniform) claimed the
// last was visible already and left it without a barrier; the verifier objected.
TEST(Compiler, AComputeStorageReadAfterAGraphicsStorageAndAComputeUniformReadGetsItsBarrier) {
    const scene::Scene demo = scene::demo_scene();
    config::SceneInfo scene;
    scene.width = 64;
    scene.height = 32;
    scene.scene = &demo;
    scene.camera = demo.camera;
    const config::GraphConfig c = config::parse(R"({"version": "1.0", "passes": [
        {"id": "grain", "type": "film_grain", "inputs": {"color": "scene.color"}},
        {"id": "expose", "type": "exposure", "inputs": {"color": "grain.color"},
         "params": {"mode": "auto_histogram"}}],
        "outputs": {"final": "expose.color"}})",
                                                "grain-then-expose.json");
    for (bool fusion : {false, true}) {
        const graph::Plan plan = plan_for(c, scene, {.fusion = fusion});
        const std::vector<std::string> problems = graph::verify(plan);
        EXPECT_TRUE(problems.empty()) << (fusion ? "fused: " : "unfused: ") << problems.front();
    }
}

} // namespace ag
