// Rows of fog and light_shafts against the ray-marched truth with shadow rays to the sun
// (tests/support/fog_truth.h), on the ray tracer's own primary images at half the scene
// rows' size (480x270 by default: the truth marches a shadow ray per step and pixel).
//   fog, demo scene: the node at its defaults, and its homogeneous profile, against the truth
//     of the same medium, 256 steps (the march's worst relative error 2.0e-3 there, measured
//     by FogTruth.MarchMatchesTheClosedFormWithoutShadows): the node's error is the missing
//     shadows. Fog is closed form: no setting trades speed for error.
//   light_shafts, colonnade: the shafts (samples x resolution) on fog's ambient part; the
//     truth's sun in-scattering is the shadowed one, 128 steps (a homogeneous medium: the
//     midpoint rule is exact for it, only the shadows are sampled, every 0.1 m or so).
#include "rows.h"
#include "support/fog_truth.h"
#include "support/raytracer.h"

#include "engine/scene/demo_scene.h"

#include <map>
#include <memory>

namespace ag::bench {

namespace {

struct FogScene {
    scene::Scene scene;
    Row::SceneInput input;
    Image truth;
};

fogref::Medium medium(const std::string& name) {
    fogref::Medium m;
    if (name == "colonnade") {
        m.density_per_m = 0.04;
        m.falloff_per_m = 0.0;
        m.ambient = {0, 0, 0};
        m.sun_dir = fogref::sun_direction(0.0, fogtruth::kColonnadeSunElevationDeg);
    } else if (name == "demo, homogeneous") {
        m.falloff_per_m = 0.0;
        m.sun_dir = fogref::sun_direction(132.0, 53.0);
    } else {
        m.sun_dir = fogref::sun_direction(132.0, 53.0);
    }
    return m;
}

const FogScene& fog_scene(const Settings& s, const std::string& name) {
    static std::map<std::string, std::unique_ptr<FogScene>> cache;
    auto& slot = cache[name];
    if (slot) return *slot;
    slot = std::make_unique<FogScene>();
    FogScene& d = *slot;
    d.scene = name == "colonnade" ? fogtruth::colonnade().s : scene::demo_scene();
    const rt::Tracer tracer(d.scene);
    rt::RenderOptions o;
    o.width = s.scene_width / 2;
    o.height = s.scene_height / 2;
    o.threads = 0;
    const rt::PrimaryImages p = rt::render_primary(tracer, d.scene.camera, o);
    d.input.frame.color = p.color;
    d.input.frame.depth = p.depth;
    d.input.camera = d.scene.camera;
    const fogref::Medium m = medium(name);
    const uint32_t steps = name == "colonnade" ? 128 : 256;
    std::string key = "fog_" + name + "_" + std::to_string(o.width) + "x" +
                      std::to_string(o.height) + "_" + std::to_string(steps) + "steps";
    for (char& c : key)
        if (c == ' ' || c == ',') c = '_';
    d.truth = cached_truth(s, key, [&] {
        return fogtruth::render(tracer, d.scene.camera, o, m, {steps, true}).color;
    });
    return d;
}

Row scene_row(const Settings& s, const std::string& node, const std::string& scene_name,
              const std::string& setting, const std::string& passes, bool is_default) {
    Row row;
    row.node = node;
    row.setting = scene_name + ": " + setting;
    row.group = node + ", " + scene_name;
    row.pass_json = passes;
    row.is_default = is_default;
    row.scene_input = [s, scene_name]() -> const Row::SceneInput& {
        return fog_scene(s, scene_name).input;
    };
    row.measure = [s, scene_name](const Image& out) {
        return std::vector<Measure>{compare("", out, fog_scene(s, scene_name).truth, 3)};
    };
    return row;
}

} // namespace

void fog_rows(std::vector<Row>& r, const Settings& s) {
    const std::string in = R"("inputs":{"color":"scene.color","depth":"scene.depth"})";
    r.push_back(scene_row(s, "fog", "demo", "defaults (height)",
                          R"({"id":"fx","type":"fog",)" + in + "}", true));
    r.push_back(scene_row(s, "fog", "demo, homogeneous", "homogeneous",
                          R"({"id":"fx","type":"fog",)" + in +
                              R"(,"params":{"density_profile":"homogeneous"}})",
                          false));
    // The colonnade's haze without its sun (the shafts bring it), then the shafts.
    const std::string haze =
        R"({"id":"haze","type":"fog",)" + in +
        R"(,"params":{"density_profile":"homogeneous","density_per_m":0.04,"color_r":0,)"
        R"("color_g":0,"color_b":0,"sun_intensity":0}},)";
    const std::string sun = R"("sun_azimuth_deg":0,"sun_elevation_deg":8)";
    for (const std::string res : {"full", "half", "quarter"})
        for (int n : {8, 16, 32, 48, 96}) {
            r.push_back(
                scene_row(s, "light_shafts", "colonnade", std::to_string(n) + " samples, " + res,
                          haze +
                              R"({"id":"fx","type":"light_shafts","inputs":{"color":"haze.color",)"
                              R"("depth":"scene.depth"},"params":{"samples":)" +
                              std::to_string(n) + R"(,"resolution":")" + res + R"(",)" + sun + "}}",
                          n == 48 && res == "quarter"));
        }
}

} // namespace ag::bench
