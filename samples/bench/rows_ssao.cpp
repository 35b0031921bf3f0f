// Rows of the ssao node: both estimators at several sample counts, full and half
// resolution, with and without the bilateral filter, on the demo scene, the corner scene
// and the occluded sphere (tests/support/ssao_scenes.h). On the occluded sphere two more
// measures (issue 15): [blotch], the rmse of the error blurred by sigma 2 px, and [edge],
// the rmse on the pixels beside a depth discontinuity (where half resolution steps); the
// max column of those rows is the same measure for the estimate made blocky at half
// resolution (2x2 blocks), so a row whose edge equals its max is as stepped as blocks. Inputs are
// the ray tracer's own primary images, so the error (AO units, over the pixels that hit geometry)
// is the screen-space method's alone; the truth is render_ao at the same radius (1 m), 256 rays per
// pixel.
// The temporal rows (`temporal` auto with the motion wired, still camera): the bench's warm-up
// and its runs make 8 frames (at the default --runs 7), so their error is after 8 still
// frames, and their time is the temporal path's steady per-frame cost (frames 2 onwards).
#include "rows.h"
#include "support/raytracer.h"
#include "support/ssao_scenes.h"

#include "engine/scene/demo_scene.h"

#include <map>
#include <memory>

namespace ag::bench {

namespace {

struct SceneData {
    scene::Scene scene;
    Row::SceneInput input;
    Image truth, mask, depth;
};

// Built on first use (the primary images are cheap; the AO truth is cached on disk).
const SceneData& scene_data(const Settings& s, const std::string& name) {
    static std::map<std::string, std::unique_ptr<SceneData>> cache;
    auto& slot = cache[name];
    if (slot) return *slot;
    slot = std::make_unique<SceneData>();
    SceneData& d = *slot;
    d.scene = name == "demo"     ? scene::demo_scene()
              : name == "corner" ? test::corner_scene()
                                 : test::occluded_sphere_scene();
    const rt::Tracer tracer(d.scene);
    rt::RenderOptions o;
    o.width = s.scene_width;
    o.height = s.scene_height;
    o.threads = 0;
    const rt::PrimaryImages p = rt::render_primary(tracer, d.scene.camera, o);
    d.input.frame.color = p.color;
    d.input.frame.depth = p.depth;
    d.input.frame.normal = p.normal;
    d.input.frame.slots["motion"] = Image(o.width, o.height, 4, 0.0f); // a still camera
    d.input.camera = d.scene.camera;
    const std::string key = "ssao_" + name + "_" + std::to_string(o.width) + "x" +
                            std::to_string(o.height) + "_r1m_256spp";
    d.depth = p.depth;
    d.truth = cached_truth(s, key, [&] {
        return rt::render_ao(tracer, d.scene.camera, o, {1.0, 256});
    });
    d.mask = Image(o.width, o.height, 1, 0.0f);
    for (size_t i = 0; i < d.mask.pixel_count(); ++i)
        d.mask.data[i] = p.depth.data[i] < 1e9f ? 1.0f : 0.0f;
    return d;
}

} // namespace

void ssao_rows(std::vector<Row>& r, const Settings& s) {
    struct Config {
        std::string setting, params;
        bool is_default = false;
        bool motion = false; // wire scene.motion (the temporal rows)
    };
    std::vector<Config> configs;
    for (const std::string res : {"full", "half"})
        for (bool filter : {true, false}) {
            const std::string tail = std::string(", ") + res + (filter ? ", filtered" : ", raw");
            const std::string common =
                R"(,"resolution":")" + res + R"(","filter":)" + (filter ? "true" : "false");
            for (auto [slices, steps] : {std::pair{2, 4}, {3, 6}, {4, 8}, {8, 12}})
                configs.push_back(
                    {"horizon " + std::to_string(slices) + "x" + std::to_string(steps) + tail,
                     R"({"method":"horizon","samples":)" + std::to_string(slices) + R"(,"steps":)" +
                         std::to_string(steps) + common + "}",
                     slices == 3 && steps == 6 && res == "half" && filter});
            for (int n : {8, 16, 32})
                configs.push_back(
                    {"hemisphere " + std::to_string(n) + tail,
                     R"({"method":"hemisphere","samples":)" + std::to_string(n) + common + "}"});
        }
    // The temporal path walks one side of each slice a frame (10 steps: its default).
    for (auto [slices, steps] : {std::pair{1, 6}, {1, 8}, {1, 10}, {1, 12}})
        configs.push_back({"horizon temporal " + std::to_string(slices) + "x" +
                               std::to_string(steps) +
                               " one side (3x6 first), half, filtered, 8 frames",
                           R"({"temporal":"auto","temporal_samples":)" + std::to_string(slices) +
                               R"(,"temporal_steps":)" + std::to_string(steps) + "}",
                           false, true});
    for (const std::string name : {"demo", "corner", "occluded"})
        for (const Config& c : configs) {
            Row row;
            row.node = "ssao";
            row.setting = name + ": " + c.setting;
            row.group = std::string("ssao, ") + name;
            row.pass_json =
                std::string(R"({"id":"fx","type":"ssao","inputs":{"color":"scene.color",)"
                            R"("depth":"scene.depth","normal":"scene.normal")") +
                (c.motion ? R"(,"motion":"scene.motion")" : "") + R"(},"params":)" + c.params + "}";
            row.is_default = c.is_default;
            row.output = "fx.ao";
            row.scene_input = [s, name]() -> const Row::SceneInput& {
                return scene_data(s, name).input;
            };
            row.measure = [s, name](const Image& out) {
                const SceneData& d = scene_data(s, name);
                std::vector<Measure> m{compare("", out, d.truth, 1, &d.mask)};
                if (name == "occluded") {
                    const test::AoStructure a = test::ao_structure(out, d.truth, d.depth);
                    const test::AoStructure b =
                        test::ao_structure(test::blocky(out), d.truth, d.depth);
                    m.push_back({"blotch", a.blotch, b.blotch});
                    m.push_back({"edge", a.edge, b.edge});
                }
                return m;
            };
            r.push_back(std::move(row));
        }
}

} // namespace ag::bench
