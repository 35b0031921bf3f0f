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
#include "samples/viewer/graph_edits.h"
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
    // The demo scene with its own camera, as the viewer runs it without --scene.
    static viewer::SceneSource demo_source() {
        viewer::SceneSource src;
        src.rendered = std::make_unique<ag::scene::Scene>(ag::scene::demo_scene());
        src.camera = src.rendered->camera;
        return src;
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
    viewer::SceneSource src = demo_source();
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

// Every edit is an undo step: after an operator change, a toggle, a parameter reset, a
// node reset and a loaded preset, undoing them all saves the first graph byte for byte
// (and renders it), and redo steps forward again. A failed edit is undone first.
TEST_F(GraphSessionTest, UndoRestoresTheFirstGraphByteForByte) {
    viewer::SceneSource src = demo_source();
    const std::string g = write("g.json", R"({ "version": "1.0", "passes": [
      { "id": "tm", "type": "tonemap", "inputs": { "color": "scene.color" },
        "params": { "operator": "reinhard", "white": 3.0 } },
      { "id": "out", "type": "gamma", "inputs": { "color": "tm.color" } } ],
      "outputs": { "final": "out.color" } })");
    viewer::GraphSession s(*ctx, g, std::move(src));
    s.start(64, 40);
    auto frame = [&] { return viewer::produce_frame(s.pipeline(), s.source().frame); };
    auto tm = [&]() -> ag::config::NodeDesc& { return s.config().nodes.at(0); };
    const std::string first = s.config_text();
    const viewer::Pixels first_frame = frame();
    EXPECT_FALSE(s.undo()) << "nothing to undo yet";

    tm().params["operator"] = tm().written_params["operator"] = "aces";
    ASSERT_TRUE(s.rebuild()) << s.last_error();
    const std::string aces = s.config_text();
    tm().enabled = false;
    ASSERT_TRUE(s.rebuild()) << s.last_error();
    ASSERT_TRUE(s.reset_param("tm", "white"));
    EXPECT_EQ(s.config().nodes.at(0).written_params.count("white"), 0u);
    ASSERT_TRUE(s.reset_node("tm"));
    EXPECT_TRUE(s.config().nodes.at(0).written_params.empty());
    const std::string preset = write("preset.json", graph_text("hable", true));
    ASSERT_TRUE(s.load_preset(preset)) << s.last_error();
    EXPECT_EQ(s.history().size(), 6u);
    // A widget's edit that does not build: the first undo takes it back.
    tm().params["white"] = tm().written_params["white"] = -1.0;
    EXPECT_FALSE(s.rebuild());
    ASSERT_TRUE(s.undo());
    EXPECT_EQ(s.config_text(), ag::config::to_json(ag::config::load_file(preset)).dump(2) + "\n");

    int undos = 0;
    while (s.undo())
        ++undos;
    EXPECT_EQ(undos, 5);
    const std::string back = (dir_ / "back.json").string();
    s.save(back);
    std::ifstream in(back, std::ios::binary);
    const std::string saved((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_EQ(saved, first);
    EXPECT_NE(saved.find("reinhard"), std::string::npos);
    EXPECT_LE(max_diff(frame(), first_frame), 0);
    ASSERT_TRUE(s.redo());
    EXPECT_EQ(s.config_text(), aces);
    // A new edit after an undo drops the redo steps.
    tm().params["operator"] = tm().written_params["operator"] = "hable";
    ASSERT_TRUE(s.rebuild());
    EXPECT_FALSE(s.redo());
}

// Presets are plain graph files: each saved tuning passes `afterglow validate`, loads back
// to the same graph (text and image), and renders in the CLI as in the session.
TEST_F(GraphSessionTest, PresetsRoundTripThroughValidate) {
    viewer::SceneSource src = demo_source();
    viewer::GraphSession s(*ctx, write("g.json", graph_text("reinhard", true)), std::move(src));
    s.start(64, 40);
    auto frame = [&] { return viewer::produce_frame(s.pipeline(), s.source().frame); };
    auto tm = [&]() -> ag::config::NodeDesc& { return s.config().nodes.at(0); };
    const std::string a = (dir_ / "a.json").string(), b = (dir_ / "b.json").string();
    tm().params["operator"] = tm().written_params["operator"] = "aces";
    ASSERT_TRUE(s.rebuild());
    s.save_as(a);
    const std::string a_text = s.config_text();
    const viewer::Pixels a_frame = frame();
    tm().params["operator"] = tm().written_params["operator"] = "hable";
    tm().enabled = false;
    ASSERT_TRUE(s.rebuild());
    s.save_as(b);
    EXPECT_EQ(s.presets(), (std::vector<std::string>{a, b}));
    for (const std::string& p : {a, b}) {
        const auto v = ag::test::run_cli({"validate", p});
        EXPECT_EQ(v.status, 0) << p << ": " << v.out;
    }
    ASSERT_TRUE(s.load_preset(a)) << s.last_error();
    EXPECT_EQ(s.config_text(), a_text);
    EXPECT_LE(max_diff(frame(), a_frame), 0);
    EXPECT_LE(max_diff(a_frame, cli(graph_text("aces", true))), 1);
    // A file that is not a graph is refused and the tuning stays.
    EXPECT_FALSE(s.load_preset(write("bad.json", "{ \"version\": \"1.0\" }")));
    EXPECT_NE(s.last_error().find("bad.json"), std::string::npos) << s.last_error();
    EXPECT_EQ(s.config_text(), a_text);
}

// Editing the graph as the overlay does (graph_edits.h through GraphSession::edit): insert
// nodes before and after others, move one up its chain, rewire an input, remove a node.
// Each step is checked on the config's wiring; the saved result renders in the CLI as in
// the session; a bad rewire is refused with the name in the message and nothing changed.
TEST_F(GraphSessionTest, EditSequenceSavedRendersAsTheCli) {
    viewer::SceneSource src = demo_source();
    viewer::GraphSession s(*ctx, write("g.json", graph_text("aces", true)), std::move(src));
    s.start(64, 40);
    namespace ed = viewer::edits;
    auto reads = [&](const std::string& id) {
        for (const ag::config::NodeDesc& n : s.config().nodes)
            if (n.id == id)
                for (const auto& [slot, ref] : n.inputs)
                    if (slot == "color") return ref;
        return std::string("(no node ") + id + ")";
    };
    auto order = [&] {
        std::string o;
        for (const ag::config::NodeDesc& n : s.config().nodes)
            o += n.id + " ";
        return o;
    };
    ASSERT_TRUE(s.edit([](auto& c) { ed::insert_node(c, "vignette", "tm"); })) << s.last_error();
    EXPECT_EQ(reads("vignette"), "tm.color");
    EXPECT_EQ(reads("out"), "vignette.color");
    ASSERT_TRUE(s.edit([](auto& c) { ed::insert_node(c, "exposure", ""); })) << s.last_error();
    EXPECT_EQ(reads("exposure"), "scene.color");
    EXPECT_EQ(reads("tm"), "exposure.color");
    // Its widgets: a fixed exposure, so one CLI frame is the session's frame.
    ag::config::NodeDesc& ex = s.config().nodes.at(0);
    ex.params["mode"] = ex.written_params["mode"] = "fixed";
    ex.params["compensation_ev"] = ex.written_params["compensation_ev"] = 1.0;
    ASSERT_TRUE(s.rebuild()) << s.last_error();
    ASSERT_TRUE(s.edit([](auto& c) { ed::move_up(c, "vignette"); })) << s.last_error();
    EXPECT_EQ(order(), "exposure vignette tm out ");
    EXPECT_EQ(reads("vignette"), "exposure.color");
    EXPECT_EQ(reads("tm"), "vignette.color");
    EXPECT_EQ(reads("out"), "tm.color");
    ASSERT_TRUE(s.edit([](auto& c) { ed::insert_node(c, "vignette", "tm"); })) << s.last_error();
    EXPECT_EQ(reads("vignette2"), "tm.color");
    ASSERT_TRUE(s.edit([](auto& c) { ed::remove_node(c, "exposure"); })) << s.last_error();
    EXPECT_EQ(reads("vignette"), "scene.color");
    ASSERT_TRUE(s.edit([](auto& c) { ed::rewire(c, "out", "color", "vignette.color"); }));
    EXPECT_EQ(reads("out"), "vignette.color"); // tm and vignette2 are culled now

    const std::string before = s.config_text();
    EXPECT_FALSE(s.edit([](auto& c) { ed::rewire(c, "tm", "color", "nope.color"); }));
    EXPECT_NE(s.last_error().find("nope"), std::string::npos) << s.last_error();
    EXPECT_EQ(s.config_text(), before);
    EXPECT_FALSE(s.edit([](auto& c) { ed::move_up(c, "vignette"); }));
    EXPECT_NE(s.last_error().find("first in its chain"), std::string::npos) << s.last_error();

    const std::string saved = (dir_ / "edited.json").string(), out = (dir_ / "edited.png").string();
    s.save(saved);
    const auto r = ag::test::run_cli({"run", "--graph", saved, "--size", "64x40", "--output", out});
    ASSERT_EQ(r.status, 0) << r.out;
    const viewer::Pixels view = viewer::produce_frame(s.pipeline(), s.source().frame);
    std::ifstream text(saved);
    const std::string json((std::istreambuf_iterator<char>(text)),
                           std::istreambuf_iterator<char>());
    EXPECT_LE(max_diff(view, cli(json)), 1);
    // The vignette shows: the edited frame is not the first graph's.
    EXPECT_GT(max_diff(view, cli(graph_text("aces", true))), 8);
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
