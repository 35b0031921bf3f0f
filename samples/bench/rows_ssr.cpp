// Rows of the ssr node: both marchers at several step counts and strides, on the demo scene
// and the mirror-floor scene, fed the ray tracer's own primary images (colour, depth,
// normals) and measured against its mirror reflection (render_reflection).
#include "engine/scene/demo_scene.h"
#include "rows.h"
#include "support/raytracer.h"
#include "support/ssr_reference.h"

#include <cstdio>
#include <map>
#include <memory>

namespace ag::bench {

namespace {

struct SsrScene {
    std::string key;
    scene::Scene scene;
    Row::SceneInput input;
    Image truth;   // render_reflection radiance: rgb, a = hit mask
    Image visible; // the true hits whose hit point is visible (test::visible_hits)
};

// The scene's primary images and ground truth, traced once per run (cached on disk).
const SsrScene& ssr_scene(const Settings& s, const std::string& name) {
    static std::map<std::string, std::unique_ptr<SsrScene>> scenes;
    auto& slot = scenes[name];
    if (slot) return *slot;
    slot = std::make_unique<SsrScene>();
    SsrScene& sc = *slot;
    sc.scene = name == "demo" ? scene::demo_scene() : test::mirror_floor_scene();
    const std::string key =
        "ssr_" + name + "_" + std::to_string(s.scene_width) + "x" + std::to_string(s.scene_height);
    rt::RenderOptions o;
    o.width = s.scene_width;
    o.height = s.scene_height;
    o.threads = 0;
    std::unique_ptr<rt::Tracer> tracer;
    std::unique_ptr<rt::PrimaryImages> primary;
    std::unique_ptr<rt::ReflectionImages> reflection;
    auto traced = [&]() -> const rt::PrimaryImages& {
        if (!primary) {
            tracer = std::make_unique<rt::Tracer>(sc.scene);
            primary = std::make_unique<rt::PrimaryImages>(
                rt::render_primary(*tracer, sc.scene.camera, o));
        }
        return *primary;
    };
    sc.input.camera = sc.scene.camera;
    sc.input.frame.color = cached_truth(s, key + "_color", [&] { return traced().color; });
    sc.input.frame.depth = cached_truth(s, key + "_depth", [&] { return traced().depth; });
    sc.input.frame.normal = cached_truth(s, key + "_normal", [&] { return traced().normal; });
    auto mirror = [&]() -> const rt::ReflectionImages& {
        if (!reflection) {
            if (!tracer) tracer = std::make_unique<rt::Tracer>(sc.scene);
            reflection = std::make_unique<rt::ReflectionImages>(
                rt::render_reflection(*tracer, sc.scene.camera, o, {}));
        }
        return *reflection;
    };
    sc.truth = cached_truth(s, key + "_mirror", [&] { return mirror().radiance; });
    sc.visible = cached_truth(s, key + "_mirror_visible", [&] {
        return test::visible_hits(traced(), mirror().distance, sc.scene.camera);
    });
    return sc;
}

} // namespace

void ssr_rows(std::vector<Row>& r, const Settings& s) {
    struct Setting {
        const char* method;
        int steps;
        double stride;
        bool is_default;
        double thickness_m = 0.5;
        const char* resolution = "full";
    };
    // stride 0: automatic (the image height / steps).
    const Setting settings[] = {
        {"dda", 16, 1, false},
        {"dda", 32, 1, false},
        {"dda", 64, 1, false},
        {"dda", 128, 1, false},
        {"dda", 32, 2, false},
        {"dda", 64, 2, false},
        {"dda", 128, 2, false},
        {"dda", 32, 4, false},
        {"dda", 64, 4, false},
        {"linear", 64, 1, false},
        {"linear", 128, 1, false},
        {"linear", 256, 1, false},
        {"linear", 64, 2, false},
        {"linear", 128, 2, false},
        {"dda", 64, 2, false, 0.1},
        {"dda", 64, 2, false, 2.0},
        {"dda", 64, 4, false, 0.25},
        {"dda", 128, 2, false, 0.25},
        {"dda", 32, 8, false, 0.25},
        {"dda", 64, 4, false, 0.1},
        {"dda", 32, 0, false, 0.25},
        {"dda", 64, 0, false, 0.25},
        {"dda", 128, 0, false, 0.25},
        {"linear", 64, 0, false, 0.25},
        {"linear", 128, 0, false, 0.25},
        // hiz: the min-depth pyramid walk (max_steps counts cells; the stride is unused);
        // half: one ray per 2x2 block and the depth/normal-aware upsample.
        {"hiz", 64, 0, false, 0.25},
        {"hiz", 128, 0, false, 0.25},
        {"hiz", 64, 0, false, 0.25, "half"},
        {"dda", 64, 0, true, 0.25, "half"},
        {"dda", 32, 0, false, 0.25, "half"},
    };
    for (const char* name : {"demo", "mirror_floor"})
        for (const Setting& st : settings) {
            char setting[160], params[192];
            char stride[32];
            std::snprintf(stride, sizeof stride, st.stride > 0 ? "%g px" : "auto", st.stride);
            const bool half = std::string(st.resolution) == "half";
            std::snprintf(setting, sizeof setting, "%s, %d steps, stride %s, thickness %g m%s, %s",
                          st.method, st.steps, stride, st.thickness_m, half ? ", half res" : "",
                          name);
            std::snprintf(
                params, sizeof params,
                R"({"method":"%s","max_steps":%d,"stride_px":%g,"thickness_m":%g,"resolution":"%s"})",
                st.method, st.steps, st.stride, st.thickness_m, st.resolution);
            Row row;
            row.node = "ssr";
            row.setting = setting;
            row.group = std::string("ssr, ") + name;
            row.pass_json = std::string(R"({"id":"fx","type":"ssr","inputs":{"color":)"
                                        R"("scene.color","depth":"scene.depth","normal":)"
                                        R"("scene.normal"},"params":)") +
                            params + "}";
            row.is_default = st.is_default;
            row.output = "fx.reflection";
            const std::string scene_name = name;
            row.scene_input = [s, scene_name]() -> const Row::SceneInput& {
                return ssr_scene(s, scene_name).input;
            };
            row.measure = [s, scene_name](const Image& out) {
                const SsrScene& scn = ssr_scene(s, scene_name);
                const test::SsrScore sc = test::score_reflection(out, scn.truth, &scn.visible);
                // The miss line: rmse = share of the true hits not found, max = share of
                // the SSR's hits where the truth has none.
                const double found = double(sc.found + sc.false_hits);
                // The visible line: rmse = share of the true hits whose hit point is on
                // screen (what a screen-space method can find) not found.
                return std::vector<Measure>{
                    {"radiance where both hit", sc.rmse, sc.max},
                    {"misses (rmse: true hits not found; max: false hits)", 1.0 - sc.hit_rate(),
                     found > 0 ? double(sc.false_hits) / found : 0.0, "fraction"},
                    {"on-screen misses (rmse: visible true hits not found)",
                     1.0 - sc.visible_hit_rate(), 0.0, "fraction"}};
            };
            r.push_back(std::move(row));
        }
}

} // namespace ag::bench
