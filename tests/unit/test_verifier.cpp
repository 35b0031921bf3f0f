// The hazard verifier, tested by mutation: a compiled plan passes; drop or weaken any one
// barrier and it must object. lavapipe and validation 1.3.239 cannot be relied on for this.
#include "engine/config/config.h"
#include "engine/graph/compiler.h"
#include "engine/graph/verifier.h"
#include "engine/pipeline.h"
#include "support/graphs.h"

#include <gtest/gtest.h>

using namespace ag;
using namespace ag::graph;
using ag::test::GraphBuilder;
using ag::test::R;
using ag::test::RW;
using ag::test::S;
using ag::test::W;

namespace {

// Mips, sampled and storage reads, read-write updates of an image and a buffer, and a
// uniform: every descriptor usage.
Graph every_usage_graph() {
    GraphBuilder b;
    auto in = b.input();
    ImageDesc d = b.desc(16, 16);
    d.mips = 3;
    auto pyr = b.g.create_image("pyr", d);
    auto out = b.image("out");
    auto buf = b.g.create_buffer("hist", 256);
    auto acc = b.g.create_buffer("acc", 256);
    b.pass("Down0", {R(in), {pyr, Usage::StorageWrite, 0, 1}});
    b.pass("Down1", {{pyr, Usage::Sampled, 0, 1}, {pyr, Usage::StorageWrite, 1, 1}});
    b.pass("Down2", {{pyr, Usage::StorageRead, 1, 1}, {pyr, Usage::StorageWrite, 2, 1}});
    b.pass("Hist", {{pyr, Usage::Sampled, 2, 1}, {buf, Usage::BufferWrite}});
    b.pass("Sum", {{buf, Usage::BufferRead}, {acc, Usage::BufferWrite}});
    b.pass("Acc", {{buf, Usage::BufferRead}, {acc, Usage::BufferReadWrite}});
    b.pass("Up", {{pyr, Usage::Sampled, 0, 3}, {acc, Usage::BufferRead}, W(out)});
    b.pass("Touch", {RW(out), {acc, Usage::Uniform}});
    b.g.mark_output(out);
    return std::move(b.g);
}

std::vector<Plan> sample_plans() {
    std::vector<Plan> plans;
    config::SceneInfo scene;
    scene.width = 33;
    scene.height = 17;
    plans.push_back(
        plan_for(config::load_file(std::string(AG_SOURCE_CONFIG_DIR) + "/default.json"), scene));
    for (unsigned seed : {3u, 11u, 19u, 42u}) {
        plans.push_back(compile(ag::test::random_graph(seed)));
        plans.push_back(compile(ag::test::random_graph(seed), {.aliasing = false}));
    }
    plans.push_back(compile(every_usage_graph()));
    return plans;
}

std::vector<Barrier*> all_barriers(Plan& p) {
    std::vector<Barrier*> list;
    for (Step& s : p.steps)
        for (Barrier& b : s.barriers)
            list.push_back(&b);
    for (Barrier& b : p.final_barriers)
        list.push_back(&b);
    return list;
}

} // namespace

TEST(Verifier, AcceptsEveryCompiledPlan) {
    for (const Plan& p : sample_plans()) {
        const auto problems = verify(p);
        EXPECT_TRUE(problems.empty()) << problems.front() << "\n" << dump_text(p);
    }
}

TEST(Verifier, ObjectsToEveryDroppedBarrier) {
    size_t mutations = 0;
    for (const Plan& original : sample_plans()) {
        Plan count = original;
        const size_t n = all_barriers(count).size();
        ASSERT_GT(n, 0u);
        for (size_t i = 0; i < n; ++i) {
            Plan p = original;
            // Remove barrier i.
            size_t k = 0;
            bool done = false;
            for (Step& s : p.steps)
                for (size_t j = 0; j < s.barriers.size() && !done; ++j, ++k)
                    if (k == i) s.barriers.erase(s.barriers.begin() + long(j)), done = true;
            for (size_t j = 0; j < p.final_barriers.size() && !done; ++j, ++k)
                if (k == i) p.final_barriers.erase(p.final_barriers.begin() + long(j)), done = true;
            ASSERT_TRUE(done);
            EXPECT_FALSE(verify(p).empty()) << "dropping barrier " << i << " went unnoticed in\n"
                                            << dump_text(original);
            ++mutations;
        }
    }
    EXPECT_GT(mutations, 50u);
}

TEST(Verifier, ObjectsToWeakenedBarriers) {
    for (const Plan& original : sample_plans()) {
        Plan count = original;
        const size_t n = all_barriers(count).size();
        for (size_t i = 0; i < n; ++i) {
            {
                Plan p = original;
                Barrier* b = all_barriers(p)[i];
                b->dst_stage = VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT; // wrong stage
                EXPECT_FALSE(verify(p).empty()) << "wrong dst stage on barrier " << i << "\n"
                                                << dump_text(original);
            }
            {
                Plan p = original;
                Barrier* b = all_barriers(p)[i];
                b->dst_access = 0; // nothing made visible
                EXPECT_FALSE(verify(p).empty()) << "no dst access on barrier " << i;
            }
            Plan p = original;
            Barrier* b = all_barriers(p)[i];
            if (b->src_stage == VK_PIPELINE_STAGE_2_NONE) continue; // nothing to wait for
            b->src_stage = VK_PIPELINE_STAGE_2_NONE;
            EXPECT_FALSE(verify(p).empty()) << "no src stage on barrier " << i;
        }
    }
}

TEST(Verifier, ObjectsToSwappedSteps) {
    Plan p = compile(ag::test::random_graph(5));
    ASSERT_TRUE(verify(p).empty());
    std::swap(p.steps[0], p.steps[1]);
    // Either the reader now runs before its writer, or the barriers no longer line up.
    EXPECT_FALSE(verify(p).empty());
}

TEST(Verifier, ObjectsToOverlappingAliases) {
    GraphBuilder b;
    auto in = b.input();
    auto t1 = b.image("t1"), t2 = b.image("t2"), out = b.image("out");
    b.pass("A", {R(in), W(t1)});
    b.pass("B", {R(t1), W(t2)});
    b.pass("C", {R(t1), R(t2), W(out)});
    b.g.mark_output(out);
    Plan p = compile(b.g);
    ASSERT_NE(p.resources[t1].physical, p.resources[t2].physical);
    ASSERT_TRUE(verify(p).empty());
    // Force t2 into t1's memory while t1 is still live.
    p.physicals[p.resources[t1].physical].residents.push_back(t2);
    p.resources[t2].physical = p.resources[t1].physical;
    EXPECT_FALSE(verify(p).empty());
}

// The verifier keeps its own statement of what each usage requires: a plan whose barriers
// were placed from a compiler table with any one entry wrong must be objected to. (Reading
// the compiler's access_for() itself, as it once did, it would accept every one of these.)
TEST(Verifier, ObjectsToAMutatedCompilerAccessTable) {
    const Graph g = every_usage_graph();
    ASSERT_TRUE(verify(compile(g)).empty());

    struct Mutation {
        Usage usage;
        const char* what;
        std::function<void(Access&)> change;
    };
    auto other_layout = [](Access& a) {
        a.layout = a.layout == VK_IMAGE_LAYOUT_GENERAL ? VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL
                                                       : VK_IMAGE_LAYOUT_GENERAL;
    };
    auto fragment = [](Access& a) { a.stage = VK_PIPELINE_STAGE_2_FRAGMENT_SHADER_BIT; };
    auto as_read = [](Access& a) {
        a.write = false;
        a.access = VK_ACCESS_2_SHADER_STORAGE_READ_BIT;
    };
    const std::vector<Mutation> mutations = {
        {Usage::Sampled, "layout", other_layout},
        {Usage::Sampled, "stage", fragment},
        {Usage::Sampled, "access",
         [](Access& a) { a.access = VK_ACCESS_2_SHADER_STORAGE_READ_BIT; }},
        {Usage::StorageRead, "layout", other_layout},
        {Usage::StorageRead, "stage", fragment},
        {Usage::StorageRead, "access",
         [](Access& a) { a.access = VK_ACCESS_2_SHADER_SAMPLED_READ_BIT; }},
        {Usage::StorageWrite, "layout", other_layout},
        {Usage::StorageWrite, "stage", fragment},
        {Usage::StorageWrite, "a read", as_read},
        {Usage::ReadWrite, "layout", other_layout},
        {Usage::ReadWrite, "a read", as_read},
        {Usage::BufferRead, "stage", fragment},
        {Usage::BufferRead, "access", [](Access& a) { a.access = VK_ACCESS_2_UNIFORM_READ_BIT; }},
        {Usage::BufferWrite, "stage", fragment},
        {Usage::BufferWrite, "a read", as_read},
        {Usage::BufferReadWrite, "a read", as_read},
        {Usage::Uniform, "access",
         [](Access& a) { a.access = VK_ACCESS_2_SHADER_STORAGE_READ_BIT; }},
        {Usage::Uniform, "stage", fragment},
    };
    for (const Mutation& m : mutations) {
        CompileOptions mutated;
        mutated.access_table = [&](Usage u, PassKind kind) {
            Access a = access_for(u, kind);
            if (u == m.usage) m.change(a);
            return a;
        };
        EXPECT_FALSE(verify(compile(g, mutated)).empty())
            << usage_name(m.usage) << " with the wrong " << m.what << " went unnoticed";
    }
}

// The replay is linear in the plan: a chain whose ping-ponged aliased images carry a barrier
// per step (20k steps here) verifies in well under a second, not the ~20 s of a scan from
// the first barrier for every access.
TEST(Verifier, LongAliasedChainVerifies) {
    GraphBuilder b;
    ResourceId prev = b.input();
    for (int i = 0; i < 20000; ++i) {
        const ResourceId next = b.image("t" + std::to_string(i));
        b.pass("P" + std::to_string(i), {R(prev), W(next)});
        prev = next;
    }
    b.g.mark_output(prev);
    const Plan p = compile(b.g, {.fusion = false});
    EXPECT_LE(p.physicals.size(), 4u); // the chain ping-pongs between few images
    EXPECT_TRUE(verify(p).empty());
}
