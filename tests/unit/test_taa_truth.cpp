// TAA against the supersampled truth of the same frame (tests/support/taa_measures.h: 64
// jittered renders averaged), beside FXAA and no anti-aliasing: a still camera after N
// frames, an orbit of 24 frames with its disocclusions, and the temporal stability of
// sub-pixel-thin lines. The figures are printed; the goals of issue 22 are asserted.
#include "engine/scene/demo_scene.h"
#include "support/taa_measures.h"
#include "support/vulkan_test.h"

#include <cstdio>

using namespace ag;
using namespace ag::test::taa;

namespace {

class TaaTruth : public test::VulkanTest {};

// The demo scene's orbit: about the point the camera looks at, half a degree per frame
// (a slow pan at 60 frames/s, 12 degrees over the path).
constexpr scene::Vec3 kTarget = {0.0f, 0.5f, -4.0f};
constexpr double kDegPerFrame = 0.5;

} // namespace

// Still camera at two sizes. Goal (issue 22): TAA's edge error at most half FXAA's, asserted
// after 8 frames (a fresh history holds the mean of the 8 phases) and after 16, when the
// feedback blend has taken over. Without the history's own variance in the still box, a
// phase that misses a sub-pixel feature snapped the history to itself: 0.0343 at 16 frames
// (1.96x) at 128x96, 1.61x at 256x192; with it 0.0243 (2.76x) and 2.27x (docs/performance.md).
// Frame 1 is one jittered sample, as aliased as no AA.
TEST_F(TaaTruth, StillCameraEdgesConvergeWellBelowFxaa) {
    for (auto [w, h] : {std::pair{128u, 96u}, std::pair{256u, 192u}}) {
        const Still r = still_camera(*ctx, *shaders, scene::demo_scene(), w, h);
        std::printf("still %ux%u, %zu edge px: no AA %.4f, FXAA %.4f, TAA after 1/4/8/16 frames "
                    "%.4f %.4f %.4f %.4f\n",
                    w, h, r.edge_px, r.none, r.fxaa, r.taa[0], r.taa[1], r.taa[2], r.taa[3]);
        ASSERT_GT(r.edge_px, size_t(w * h / 50)) << "the demo scene has silhouettes";
        EXPECT_LT(r.fxaa, r.none) << "FXAA helps at all";
        EXPECT_LT(r.taa[2], r.taa[0]) << "the history converges";
        EXPECT_LE(r.taa[2], 0.5 * r.fxaa) << w << "x" << h << ": half FXAA's error, 8 frames";
        EXPECT_LE(r.taa[3], 0.5 * r.fxaa) << w << "x" << h << ": and 16";
    }
}

// The orbit, 96x64, 24 frames, measured from frame 4. Goal: TAA's edge error below no AA's
// along the path. Ghosting: in pixels disoccluded during the last 4 frames a rejected
// history leaves the raw sample, no AA's error; a history kept there (a ghost of the
// surface before) would exceed it, so TAA may exceed no AA by 25% at most there.
TEST_F(TaaTruth, AnOrbitKeepsEdgesBelowNoAaWithoutGhosting) {
    const Path r = orbit(*ctx, *shaders, scene::demo_scene(), kTarget, kDegPerFrame, 96, 64);
    std::printf("orbit 96x64, frames 4-23: edges no AA %.4f, TAA %.4f; disoccluded (%zu px) "
                "no AA %.4f, TAA %.4f\n",
                r.edge_none, r.edge_taa, r.fresh_px, r.ghost_none, r.ghost_taa);
    ASSERT_GT(r.fresh_px, size_t(kPathFrames)) << "the orbit disoccludes something";
    EXPECT_LT(r.edge_taa, r.edge_none) << "goal: below no AA along the path";
    EXPECT_LE(r.ghost_taa, 1.25 * r.ghost_none) << "no ghosting in disoccluded pixels";
}

// Bright 0.3 px lines, still camera, 64x64: the jittered input flickers from frame to frame;
// TAA's output must change by a quarter of that or less.
TEST_F(TaaTruth, SubPixelLinesDoNotFlicker) {
    const Stability r = stability(*ctx, *shaders, thin_lines(64), 64, 64);
    std::printf("thin lines 64x64, frames 16-31, RMS change per frame: input %.4f, TAA %.4f\n",
                r.input, r.taa);
    ASSERT_GT(r.input, 0.0) << "the jitter does move the lines";
    EXPECT_LE(r.taa, 0.25 * r.input);
}
