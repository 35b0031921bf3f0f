// graph-configs/lecture.json with its temporal nodes wired (issue 23 item 3): a still single
// frame is exactly the single-frame paths' image, and in a sequence ssao's `temporal` auto
// takes its temporal path (its history follows scene.motion, which the graph wires).
#include "engine/config/config.h"
#include "engine/pipeline.h"
#include "engine/scene/demo_scene.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <string>

using namespace ag;

namespace {

class LectureGraph : public test::VulkanTest {
  protected:
    // The demo scene drawn by the G-buffer pass, small: the graph's cost, not its size.
    config::SceneInfo info() const {
        config::SceneInfo i;
        i.width = 128;
        i.height = 72;
        i.scene = &scene_;
        i.camera = scene_.camera;
        return i;
    }
    static config::GraphConfig lecture(const std::vector<std::string>& overrides = {}) {
        config::GraphConfig g =
            config::load_file(std::string(AG_SOURCE_CONFIG_DIR) + "/lecture.json");
        for (const std::string& o : overrides)
            config::apply_override(g, o);
        return g;
    }
    static bool ran(const Pipeline& p, const std::string& pass) {
        for (const auto& t : p.timings())
            if (t.name == pass) return true;
        return false;
    }
    scene::Scene scene_ = scene::demo_scene();
};

// The first frame of the shipped graph (what a still `afterglow run` renders) equals, value
// for value, the graph with ssao's and ssr's temporal paths off: the temporal nodes cost the
// single frame its motion pass and history writes, never quality.
TEST_F(LectureGraph, StillFrameIsTheSingleFrameImage) {
    Pipeline shipped(*ctx, *shaders, lecture(), info());
    Pipeline single(*ctx, *shaders, lecture({"ao.temporal=off", "ssr.temporal=off"}), info());
    shipped.run({});
    single.run({});
    EXPECT_TRUE(ran(shipped, "ao.temporal")); // the temporal resolve is in the graph
    EXPECT_FALSE(ran(single, "ao.temporal"));
    const Image a = shipped.output("final"), b = single.output("final");
    ASSERT_EQ(a.data.size(), b.data.size());
    for (size_t i = 0; i < a.data.size(); ++i)
        ASSERT_EQ(a.data[i], b.data[i]) << "value " << i;
}

// From the second frame of a sequence on, ssao accumulates: the shipped graph's frame differs
// from the one with only ssao's temporal path off (ssr as shipped in both), and stays close to
// it (the same scene, a still camera: only the AO's per-frame samples differ).
TEST_F(LectureGraph, SequenceTakesTheTemporalAoPath) {
    Pipeline shipped(*ctx, *shaders, lecture(), info());
    Pipeline ao_off(*ctx, *shaders, lecture({"ao.temporal=off"}), info());
    for (int frame = 0; frame < 2; ++frame) {
        shipped.run({});
        ao_off.run({});
    }
    const Image a = shipped.output("final"), b = ao_off.output("final");
    double sum = 0;
    size_t differ = 0;
    for (size_t i = 0; i < a.data.size(); ++i) {
        ASSERT_TRUE(std::isfinite(a.data[i])) << "value " << i;
        sum += std::fabs(a.data[i] - b.data[i]);
        differ += a.data[i] != b.data[i];
    }
    const double mean = sum / double(a.data.size());
    std::printf("[lecture] frame 2, ao temporal vs off: %zu of %zu values differ, mean %.5f\n",
                differ, a.data.size(), mean);
    EXPECT_GT(differ, a.data.size() / 100);
    // Display-encoded output in [0, 1]: the AO's per-frame noise moves it by under a code on
    // average (0.005 = 1.3 codes; 0.00025 when written).
    EXPECT_LT(mean, 0.005);
}

} // namespace
