// The viewer's graph session in process (no window): what the overlay's widgets and the S
// key do to the graph. An edit is applied through the config loader and rebuilt, an invalid
// edit is refused with the last good pipeline kept, a node toggle bypasses it, and a save
// writes a graph file that loads back to the edited graph. Every frame is checked against
// `afterglow run` of the equivalent graph file (the oracle: the CLI's own pipeline).
#include "engine/config/config.h"
#include "engine/io/png.h"
#include "engine/scene/demo_scene.h"
#include "samples/viewer/frame_source.h"
#include "samples/viewer/graph_session.h"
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

} // namespace
