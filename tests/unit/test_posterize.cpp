// posterize against its fp64 reference (tests/support/posterize_reference.h), in both spaces
// and at the extremes of `levels`, unfused and fused into a chain.
#include "support/graph_run.h"
#include "support/posterize_reference.h"
#include "support/vulkan_test.h"

#include <gtest/gtest.h>

namespace ag {
namespace {

class Posterize : public test::VulkanTest {};

std::string posterize_graph(int levels, const std::string& space, bool after_tonemap = false) {
    const std::string params =
        R"("params": {"levels": )" + std::to_string(levels) + R"(, "space": ")" + space + "\"}";
    if (!after_tonemap)
        return R"({"version": "1.0", "passes": [{"id": "post", "type": "posterize", )" + params +
               R"(, "inputs": {"color": "scene.color"}}], "outputs": {"final": "post.color"}})";
    return R"({"version": "1.0", "passes": [
        {"id": "tm", "type": "tonemap", "params": {"operator": "clamp"},
         "inputs": {"color": "scene.color"}},
        {"id": "post", "type": "posterize", )" +
           params + R"(, "inputs": {"color": "tm.color"}}], "outputs": {"final": "post.color"}})";
}

// A ramp from 0 to 1.25 (values above 1 clamp) over an odd size, with black and white.
Image ramp() {
    Image im(37, 9, 4);
    const size_t n = size_t(im.width) * im.height;
    for (size_t i = 0; i < n; ++i)
        for (size_t c = 0; c < 3; ++c)
            im.data[i * 4 + c] = float(1.25 * double((i * 3 + c * 101) % n) / double(n - 1));
    im.data[0] = 0.0f;
    im.data[4] = 1.0f;
    return im;
}

// Every channel of every pixel is the reference's value of the stored input, to within one
// fp16 ulp of the output (RGBA16F, rounded either way); at a rounding boundary (within 1e-4
// of a half step, where fp32 and fp64 may differ) either neighbouring level passes.
void expect_posterized(const Image& out, const Image& stored_in, int levels, bool encoded) {
    int checked = 0;
    for (size_t i = 0; i < out.data.size(); ++i) {
        if (i % 4 == 3) continue;
        bool tie = false;
        const double want = ref::posterize(stored_in.data[i], levels, encoded, &tie);
        const double got = out.data[i];
        if (tie) continue;
        ASSERT_NEAR(got, want, test::half_ulp(want))
            << "value " << i << " of input " << stored_in.data[i];
        ++checked;
    }
    EXPECT_GT(checked, int(out.data.size() / 2)) << "few values near a rounding boundary";
}

} // namespace

TEST_F(Posterize, MatchesTheReferenceInBothSpacesAndAtTheExtremesOfLevels) {
    for (const int levels : {2, 5, 256})
        for (const bool encoded : {false, true}) {
            SCOPED_TRACE("levels " + std::to_string(levels) + (encoded ? " encoded" : " linear"));
            const test::GraphRun r = test::run_graph(
                *ctx, *shaders, posterize_graph(levels, encoded ? "encoded" : "linear"), ramp(),
                {"scene.color.sanitized"});
            expect_posterized(r.output(), r.image("scene.color.sanitized"), levels, encoded);
        }
}

// After the tone map the two fuse into one kernel (the generated one's body is fusable),
// with the same values.
TEST_F(Posterize, FusesWithThePointwiseNodeBeforeIt) {
    const test::GraphRun r =
        test::run_graph(*ctx, *shaders, posterize_graph(4, "encoded", true), ramp(), {"tm.color"});
    // tm.color is exported in this run, so nothing is fused there: the unfused values.
    const test::GraphRun fused_run =
        test::run_graph(*ctx, *shaders, posterize_graph(4, "encoded", true), ramp());
    bool in_chain = false;
    for (const graph::FusedGroup& f : fused_run.exec->plan().fused)
        for (graph::PassId m : f.members)
            in_chain = in_chain || fused_run.exec->plan().graph.passes()[m].name == "post";
    EXPECT_TRUE(in_chain) << "tonemap and posterize run as one kernel";
    const Image a = r.output(), b = fused_run.output();
    ASSERT_EQ(a.data.size(), b.data.size());
    for (size_t i = 0; i < a.data.size(); ++i)
        ASSERT_EQ(a.data[i], b.data[i]) << "value " << i;
    expect_posterized(b, r.image("tm.color"), 4, true);
}

} // namespace ag
