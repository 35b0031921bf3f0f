// motion_blur on a moving camera through the whole pipeline: the demo scene rendered by the
// G-buffer raster, the camera moved per frame by FrameInputs::camera_pose, scene.motion
// derived from depth and the two frames' cameras. The truth is what a shutter records: the
// average of 32 sub-frame renders at poses spread evenly over the shutter interval (centred
// on the frame), with no blur; the single blurred frame must come closer to it than the sharp
// frame does, by a stated factor.
#include "engine/config/config.h"
#include "engine/io/png.h"
#include "engine/metrics/colour.h"
#include "engine/pipeline.h"
#include "engine/scene/demo_scene.h"
#include "support/motion_blur_reference.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

using namespace ag;

namespace {

// The node on the scene's colour, motion and depth: a rendered scene's, or given images.
const char* kGraph = R"({"version": "1.0", "passes": [{"id": "mb", "type": "motion_blur",
  "inputs": {"color": "scene.color", "motion": "scene.motion", "depth": "scene.depth"}}],
  "outputs": {"color": "mb.color", "sharp": "scene.color"}})";

constexpr uint32_t kW = 192, kH = 108;
constexpr int kSubFrames = 32;
constexpr double kShutter = 0.5; // the node's default

// docs/images/motion_blur.png: rows of (sharp | blurred | truth) tiles, Reinhard-mapped
// x / (1 + x) and sRGB-encoded for display.
void write_strip(const std::string& path, const std::vector<std::vector<Image>>& rows) {
    const uint32_t tw = rows[0][0].width, th = rows[0][0].height;
    Image out(tw * uint32_t(rows[0].size()), th * uint32_t(rows.size()), 3, 0.0f);
    for (size_t r = 0; r < rows.size(); ++r)
        for (size_t c = 0; c < rows[r].size(); ++c)
            for (uint32_t y = 0; y < th; ++y)
                for (uint32_t x = 0; x < tw; ++x)
                    for (int k = 0; k < 3; ++k) {
                        const double v = std::max(0.0, double(rows[r][c].at(x, y)[k]));
                        out.at(uint32_t(c) * tw + x, uint32_t(r) * th + y)[k] =
                            float(metrics::linear_to_srgb(v / (1 + v)));
                    }
    write_png(path, out);
}

} // namespace

class MotionBlurCamera : public test::VulkanTest {};

// Measured: the blurred frame's RMSE against the shutter average is 0.75 of the sharp
// frame's (0.128 against 0.171). The bound, 0.9, leaves room for what one frame cannot know
// (the background the near objects uncover within the shutter, which the sub-frames see;
// the raster's aliased edges, which the sub-frames average out along the motion) and for
// the filter's bias at silhouettes (test_motion_blur.cpp), and fails a filter that does
// not blur (ratio 1).
TEST_F(MotionBlurCamera, OneBlurredFrameComesCloseToTheSubFrameAverage) {
    const scene::Scene demo = scene::demo_scene();
    config::SceneInfo info;
    info.width = kW;
    info.height = kH;
    info.scene = &demo;
    info.camera = demo.camera;
    Pipeline p(*ctx, *shaders, config::parse(kGraph, "motion_blur_camera.json"), info);
    const scene::Mat4 base = demo.camera.world_from_camera;
    FrameInputs in;
    in.color = Image(kW, kH, 4, 0.0f);
    // The truth: the shutter's sub-frames (midpoints of 32 equal parts of [-s/2, s/2]).
    Image truth(kW, kH, 4, 0.0f);
    for (int i = 0; i < kSubFrames; ++i) {
        in.camera_pose = mbref::moving_camera(base, kShutter * ((i + 0.5) / kSubFrames - 0.5));
        p.run(in);
        const Image sub = p.output("sharp");
        for (size_t k = 0; k < truth.data.size(); ++k)
            truth.data[k] += sub.data[k] / kSubFrames;
    }
    // The frame: its previous one a frame interval earlier, then the frame itself.
    in.camera_pose = mbref::moving_camera(base, -1.0);
    p.run(in);
    in.camera_pose = mbref::moving_camera(base, 0.0);
    p.run(in);
    const Image blurred = p.output("color"), sharp = p.output("sharp");
    const double e_sharp = mbref::rmse_rgb(sharp, truth), e_blur = mbref::rmse_rgb(blurred, truth);
    std::printf("moving camera: RMSE sharp %.4f, blurred %.4f (ratio %.3f)\n", e_sharp, e_blur,
                e_blur / e_sharp);
    EXPECT_GT(e_sharp, 0.01) << "the camera must move enough for the comparison to mean anything";
    EXPECT_LT(e_blur, 0.9 * e_sharp) << "sharp " << e_sharp << ", blurred " << e_blur;

    // With AG_MOTION_BLUR_IMAGE=path, the docs image: this camera, and the moving square of
    // test_motion_blur.cpp at the same size, each sharp | blurred | shutter average.
    if (const char* path = std::getenv("AG_MOTION_BLUR_IMAGE")) {
        mbref::MovingSquare sq;
        sq.width = kW;
        sq.height = kH;
        sq.cx = 70;
        sq.cy = 50;
        sq.side = 28;
        sq.vx = 56; // a longer streak than the unit test's, to see at this size
        sq.vy = 16;
        const mbref::Frame f = mbref::frame(sq);
        config::SceneInfo si;
        si.width = kW;
        si.height = kH;
        si.slots = {"color", "depth", "motion"};
        Pipeline q(*ctx, *shaders, config::parse(kGraph, "motion_blur_square.json"), si);
        FrameInputs fin;
        fin.color = f.color;
        fin.depth = f.depth;
        fin.slots["motion"] = f.motion;
        q.run(fin);
        write_strip(path, {{q.output("sharp"), q.output("color"), mbref::truth(sq, kShutter)},
                           {sharp, blurred, truth}});
    }
}
