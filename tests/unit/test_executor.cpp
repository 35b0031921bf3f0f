// The executor against validation: a clean plan runs without a single validation message
// (the fixture checks), and a plan with its RAW barrier removed trips synchronisation
// validation — which proves the validation gate the other tests rely on is live.
#include "engine/base/error.h"
#include "engine/graph/compiler.h"
#include "engine/graph/executor.h"
#include "engine/graph/verifier.h"
#include "support/graphs.h"
#include "support/vulkan_test.h"

#include <cmath>

using namespace ag;
using namespace ag::graph;
using ag::test::R;
using ag::test::W;

namespace {

// in → A (copy) → a → B (copy) → b, exported. sanitize.comp is a storage-image copy.
Graph copy_chain(uint32_t w, uint32_t h) {
    ag::test::GraphBuilder gb;
    ImageDesc d = gb.desc(w, h, Format::RGBA32F);
    auto in = gb.g.import_image("in", d);
    auto a = gb.g.create_image("a", gb.desc(w, h));
    auto b = gb.g.create_image("b", gb.desc(w, h));
    gb.pass("A", {R(in), W(a)});
    gb.pass("B", {R(a), W(b)});
    gb.g.mark_output(b);
    return gb.g;
}

Image ramp(uint32_t w, uint32_t h) {
    Image img(w, h, 4);
    for (size_t i = 0; i < img.data.size(); ++i)
        img.data[i] = float(i % 97) / 8.0f;
    return img;
}

class ExecutorTest : public test::VulkanTest {};

} // namespace

TEST_F(ExecutorTest, CopiesThroughTheGraphWithoutValidationMessages) {
    Plan plan = compile(copy_chain(19, 5));
    graph::Executor ex(*ctx, *shaders, plan);
    const Image in = ramp(19, 5);
    ex.upload("in", in);
    ex.run();
    const Image out = ex.download("b");
    ASSERT_EQ(out.data.size(), in.data.size());
    for (size_t i = 0; i < in.data.size(); ++i) {
        // sanitize.comp clamps alpha to [0, 1]; colour goes through fp16 exactly (k/8 < 2048).
        const float want = i % 4 == 3 ? std::min(in.data[i], 1.0f) : in.data[i];
        ASSERT_EQ(out.data[i], want) << i;
    }
}

// The pipelines made on a pool of threads (the default on GPUs; lavapipe's default is one)
// give the same pixels, without validation messages; run repeatedly to shake out races.
TEST_F(ExecutorTest, PipelinesMadeOnSeveralThreadsRunTheSameGraph) {
    const Image in = ramp(19, 5);
    std::vector<float> serial;
    for (unsigned threads : {1u, 3u, 3u, 3u}) {
        graph::Executor ex(*ctx, *shaders, compile(copy_chain(19, 5)),
                           {.pipeline_threads = threads});
        EXPECT_EQ(ex.setup_times().threads, std::min(threads, 2u)) << "two steps, at most two";
        ex.upload("in", in);
        ex.run();
        const Image out = ex.download("b");
        if (serial.empty()) serial = out.data;
        ASSERT_EQ(out.data, serial) << threads << " threads";
    }
}

TEST_F(ExecutorTest, MissingRawBarrierTripsSynchronisationValidation) {
    Plan plan = compile(copy_chain(32, 32));
    // Step B's barriers: the RAW on 'a' (A wrote it) and the first write of 'b'.
    Step& b = plan.steps[1];
    const auto before = b.barriers.size();
    std::erase_if(b.barriers,
                  [&](const Barrier& x) { return plan.graph.resource(x.resource).name == "a"; });
    ASSERT_EQ(b.barriers.size(), before - 1);
    ASSERT_FALSE(verify(plan).empty()); // our verifier sees it without running anything

    expect_validation_messages = true;
    graph::Executor ex(*ctx, *shaders, plan, {.verify = false});
    ex.upload("in", ramp(32, 32));
    ex.run();
    bool hazard = false;
    for (const std::string& m : ctx->validation_messages())
        hazard |= m.find("SYNC-HAZARD-READ-AFTER-WRITE") != std::string::npos ||
                  m.find("SYNC-HAZARD-READ_AFTER_WRITE") != std::string::npos;
    EXPECT_TRUE(hazard) << "sync validation did not report the missing barrier ("
                        << ctx->validation_messages().size() << " messages)";
}

TEST_F(ExecutorTest, RefusesAPlanTheVerifierRejects) {
    Plan plan = compile(copy_chain(8, 8));
    plan.steps[1].barriers.clear();
    try {
        graph::Executor ex(*ctx, *shaders, plan);
        FAIL() << "accepted a plan with a missing barrier";
    } catch (const Error& e) {
        EXPECT_EQ(e.kind(), ErrorKind::Runtime);
        EXPECT_NE(std::string(e.what()).find("hazard"), std::string::npos);
    }
}
