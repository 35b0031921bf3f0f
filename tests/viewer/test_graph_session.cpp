// The viewer's graph session in process (no window): what the overlay's widgets and the S
// key do to the graph. An edit is applied through the config loader and rebuilt, an invalid
// edit is refused with the last good pipeline kept, a node toggle bypasses it, and a save
// writes a graph file that loads back to the edited graph. Every frame is checked against
// `afterglow run` of the equivalent graph file (the oracle: the CLI's own pipeline).
#include "engine/config/config.h"
#include "engine/io/png.h"
#include "engine/scene/camera_math.h"
#include "engine/scene/demo_scene.h"
#include "samples/viewer/frame_source.h"
#include "samples/viewer/graph_session.h"
#include "screen_space_graph.h"
#include "support/run_command.h"
#include "support/vulkan_test.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace {

namespace fs = std::filesystem;

std::string graph_text(const std::string& op, bool enabled) {
    return std::string(R"({ "version": "1.0", "passes": [
      { "id": "tm", "type": "tonemap", "inputs": { "color": "scene.color" }, "enabled": )") +
           (enabled ? "true" : "false") + R"(, "params": { "operator": ")" + op + R"(" } },
      { "id": "out", "type": "gamma", "inputs": { "color": "tm.color" } } ],
      "outputs": { "final": "out.color" } })";
}

class GraphSessionTest : public ag::test::VulkanTest {
  protected:
    void SetUp() override {
        VulkanTest::SetUp();
        dir_ = fs::temp_directory_path() / ("afterglow-session-" + std::to_string(::getpid()));
        fs::create_directories(dir_);
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(dir_, ec);
        VulkanTest::TearDown();
    }
    std::string write(const std::string& name, const std::string& text) {
        std::ofstream(dir_ / name) << text;
        return (dir_ / name).string();
    }
    // The CLI's image of a graph text at the session's size, as 8-bit codes.
    viewer::Pixels cli(const std::string& text) {
        const std::string g = write("cli.json", text), out = (dir_ / "cli.png").string();
        const auto r = ag::test::run_cli({"run", "--graph", g, "--size", "64x40", "--output", out});
        EXPECT_EQ(r.status, 0) << r.out;
        const ag::Image img = ag::read_png(out);
        ag::Image rgb(img.width, img.height, 3);
        for (size_t i = 0; i < img.pixel_count(); ++i)
            for (int c = 0; c < 3; ++c)
                rgb.data[i * 3 + size_t(c)] = img.data[i * 4 + size_t(c)];
        return viewer::to_pixels(rgb);
    }
    static int max_diff(const viewer::Pixels& a, const viewer::Pixels& b) {
        if (a.rgba.size() != b.rgba.size()) return 255;
        int d = 0;
        for (size_t i = 0; i < a.rgba.size(); ++i)
            d = std::max(d, std::abs(int(a.rgba[i]) - int(b.rgba[i])));
        return d;
    }
    fs::path dir_;
};

TEST_F(GraphSessionTest, WidgetEditsToggleAndSaveAsTheOverlayDoes) {
    viewer::SceneSource src;
    src.rendered = std::make_unique<ag::scene::Scene>(ag::scene::demo_scene());
    src.camera = src.rendered->camera;
    viewer::GraphSession s(*ctx, write("g.json", graph_text("reinhard", true)), std::move(src));
    s.start(64, 40);
    auto frame = [&] { return viewer::produce_frame(s.pipeline(), s.source().frame); };
    auto tm = [&]() -> ag::config::NodeDesc& { return s.config().nodes.at(0); };
    const viewer::Pixels reinhard = frame();
    EXPECT_LE(max_diff(reinhard, cli(graph_text("reinhard", true))), 1);

    // The operator combo box: written into params and written_params, then rebuilt.
    tm().params["operator"] = tm().written_params["operator"] = "aces";
    ASSERT_TRUE(s.rebuild()) << s.last_error();
    const viewer::Pixels aces = frame();
    EXPECT_LE(max_diff(aces, cli(graph_text("aces", true))), 1);
    EXPECT_GT(max_diff(aces, reinhard), 8);

    // A value outside the table's range (a widget never makes one, a bug could): refused
    // with the parameter named, and the last good pipeline keeps running.
    tm().params["white"] = tm().written_params["white"] = -5.0;
    EXPECT_FALSE(s.rebuild());
    EXPECT_NE(s.last_error().find("white"), std::string::npos) << s.last_error();
    EXPECT_LE(max_diff(frame(), aces), 0);
    tm().params.erase("white");
    tm().written_params.erase("white");

    // The node's enable toggle.
    tm().enabled = false;
    ASSERT_TRUE(s.rebuild()) << s.last_error();
    EXPECT_LE(max_diff(frame(), cli(graph_text("aces", false))), 1);

    // S: the saved file loads back to the edited graph.
    const std::string saved = (dir_ / "saved.json").string();
    s.save(saved);
    const ag::config::GraphConfig back = ag::config::load_file(saved);
    ASSERT_EQ(back.nodes.size(), 2u);
    EXPECT_EQ(back.nodes[0].params.at("operator"), "aces");
    EXPECT_FALSE(back.nodes[0].enabled);
}

// The camera's pose as per-frame data: a move between frames changes the next frame
// without a rebuild (the build count stays), and that frame equals a fresh build at the
// new camera (the oracle: a pipeline that baked nothing but the new camera). The graph
// reads every G-buffer slot through the screen-space nodes (ssao, ssr, depth_of_field), so
// a node that had baked the pose would show here.
TEST_F(GraphSessionTest, CameraMoveIsPerFrameDataNotARebuild) {
    const std::string text = viewer_test::kScreenSpaceGraph;
    const std::string g = write("cam.json", text);
    const ag::scene::Scene demo = ag::scene::demo_scene();
    auto session = [&](const ag::scene::Camera& cam) {
        viewer::SceneSource src;
        src.rendered = std::make_unique<ag::scene::Scene>(demo);
        src.camera = cam;
        auto s = std::make_unique<viewer::GraphSession>(*ctx, g, std::move(src));
        s->start(96, 64);
        return s;
    };
    auto frame = [](viewer::GraphSession& s) {
        return viewer::produce_frame(s.pipeline(), s.source().frame);
    };
    // Orbit 20 degrees about +Y around the point at the focus distance in front.
    ag::scene::Camera moved = demo.camera;
    {
        const ag::scene::Mat4& m = demo.camera.world_from_camera;
        const float d = demo.camera.focus_distance_m.value_or(5.0f);
        const float t[3] = {m[12] - m[8] * d, m[13] - m[9] * d, m[14] - m[10] * d};
        const float c = std::cos(0.35f), sn = std::sin(0.35f);
        const ag::scene::Mat4 to = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, t[0], t[1], t[2], 1};
        const ag::scene::Mat4 rot = {c, 0, -sn, 0, 0, 1, 0, 0, sn, 0, c, 0, 0, 0, 0, 1};
        const ag::scene::Mat4 back = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -t[0], -t[1], -t[2], 1};
        moved.world_from_camera = ag::scene::mul(to, ag::scene::mul(rot, ag::scene::mul(back, m)));
    }

    auto s = session(demo.camera);
    const viewer::Pixels before = frame(*s);
    const uint32_t builds = s->generation();
    s->set_camera_pose(moved.world_from_camera);
    EXPECT_EQ(s->generation(), builds) << "a camera move rebuilt the graph";
    const viewer::Pixels after = frame(*s);
    EXPECT_EQ(s->generation(), builds);

    const viewer::Pixels fresh = frame(*session(moved));
    EXPECT_LE(max_diff(after, fresh), 1);
    EXPECT_GT(max_diff(after, before), 32) << "the move does not show";
    // A rebuild for another reason (an edit, a reload) keeps the moved camera.
    ASSERT_TRUE(s->rebuild()) << s->last_error();
    EXPECT_LE(max_diff(frame(*s), fresh), 1);
}

} // namespace
