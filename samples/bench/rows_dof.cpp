// Rows of depth_of_field: both methods at several settings against the ray-traced thin-lens
// render (tests/support/raytracer.h render_thin_lens) of the same camera and lens, with the
// ray tracer's own primary colour and depth as the input, so the error is the method's. The
// error is split into silhouettes and interiors (tests/support/dof_reference.h: pixels within
// the CoC radius + 1 px of a depth edge of more than 5 %, and the rest).
#include "engine/scene/demo_scene.h"
#include "rows.h"
#include "support/dof_reference.h"
#include "support/raytracer.h"

#include <cstdio>
#include <memory>

namespace ag::bench {

namespace {

// Lens samples of the ground truth: a 16x16 stratified disc; its own noise is well below
// the methods' errors (0.003 RMSE on silhouettes at 144 samples in the unit test).
constexpr uint32_t kTruthSamples = 256;

struct DofScene {
    std::string name;
    scene::Scene scene;
    rt::ThinLensSettings lens; // focal length given: the ray tracer needs it
    // Computed on first use, at the scene size.
    bool ready = false;
    Row::SceneInput input;
    Image truth;
    dofref::Split split;
};

const Row::SceneInput& prepare(DofScene& d, const Settings& s) {
    if (d.ready) return d.input;
    const uint32_t w = s.scene_width, h = s.scene_height;
    rt::Tracer tracer(d.scene);
    rt::RenderOptions o;
    o.width = w;
    o.height = h;
    o.threads = 2; // the machine the bench shares
    const rt::PrimaryImages prim = rt::render_primary(tracer, d.scene.camera, o);
    d.input.frame.color = prim.color;
    d.input.frame.depth = prim.depth;
    d.input.camera = d.scene.camera;
    char key[160];
    std::snprintf(key, sizeof key, "dof_%s_%ux%u_f%.3g_N%.3g_focus%.4g_s%u", d.name.c_str(), w, h,
                  *d.lens.focal_length_mm, *d.lens.f_stop, *d.lens.focus_distance_m, kTruthSamples);
    d.truth = cached_truth(s, key, [&] {
        rt::ThinLensSettings l = d.lens;
        l.samples = kTruthSamples;
        return rt::render_thin_lens(tracer, d.scene.camera, o, l);
    });
    d.split = dofref::split(prim.depth, rt::resolve_lens(d.scene.camera, d.lens),
                            rt::CameraModel(d.scene.camera, w, h));
    d.ready = true;
    return d.input;
}

} // namespace

void dof_rows(std::vector<Row>& r, const Settings& s) {
    // The demo scene with its own focus (the white sphere) and the default focal length at
    // f/0.5: its own f/2.8 gives CoCs of ~1 px at 960x540; this gives ~6 px for the sky and
    // ~16 px for the near ball. The corner scene: 50 mm f/1 focused at 3.2 m.
    auto demo = std::make_shared<DofScene>();
    demo->name = "demo";
    demo->scene = scene::demo_scene();
    demo->lens.focal_length_mm =
        dofref::derived_focal_mm(demo->scene.camera, s.scene_width, s.scene_height);
    demo->lens.f_stop = 0.5;
    demo->lens.focus_distance_m = *demo->scene.camera.focus_distance_m;
    auto corner = std::make_shared<DofScene>();
    corner->name = "corner";
    corner->scene = dofref::corner_scene();
    corner->lens.focal_length_mm = 50.0;
    corner->lens.f_stop = 1.0;
    corner->lens.focus_distance_m = 3.2;

    struct Setting {
        std::string text, params;
        bool is_default;
    };
    // The error on silhouettes and on interiors, separately (the issue's split).
    auto split_measure = [](auto d) {
        return [d](const Image& out) {
            return std::vector<Measure>{
                compare("silhouettes", out, d->truth, 3, &d->split.silhouettes),
                compare("interiors", out, d->truth, 3, &d->split.interiors)};
        };
    };
    const Setting settings[] = {
        {"blend, max_coc 16", R"("method":"blend","max_coc_px":16)", false},
        {"blend, max_coc 24", R"("method":"blend","max_coc_px":24)", false},
        {"blend, max_coc 32", R"("method":"blend","max_coc_px":32)", false},
        {"gather, 2 rings (25 samples), max_coc 24", R"("method":"gather","rings":2)", false},
        {"gather, 3 rings (49 samples), max_coc 24 (defaults)", R"("method":"gather")", true},
        {"gather, defaults with the composite's tile skip", R"("method":"gather","tile_skip":true)",
         false},
        {"gather, 4 rings (81 samples), max_coc 24", R"("method":"gather","rings":4)", false},
        {"gather, 3 rings, max_coc 32", R"("method":"gather","max_coc_px":32)", false},
    };
    for (const auto& d : {demo, corner})
        for (const Setting& set : settings) {
            char lens[160];
            std::snprintf(lens, sizeof lens,
                          R"("focal_length_mm":%.6g,"f_stop":%.6g,"focus_distance_m":%.6g)",
                          *d->lens.focal_length_mm, *d->lens.f_stop, *d->lens.focus_distance_m);
            Row row;
            row.node = "depth_of_field";
            row.setting = d->name + ": " + set.text;
            row.group = "depth_of_field, " + d->name;
            row.pass_json = R"({"id":"fx","type":"depth_of_field","inputs":{"color":"scene.color",)"
                            R"("depth":"scene.depth"},"params":{)" +
                            set.params + "," + lens + "}}";
            row.is_default = set.is_default;
            if (set.is_default)
                row.note = "the gather's rings adapt to each pixel's blur, so 3 and 4 rings "
                           "cost about the same here and differ in error by under 1 %; a third "
                           "ring pays on the demo's silhouettes (0.0595 -> 0.0566 with two), "
                           "while on the corner scene, whose blurs two rings cover, it adds "
                           "time and no accuracy";
            row.scene_input = [d, s]() -> const Row::SceneInput& { return prepare(*d, s); };
            row.measure = split_measure(d);
            r.push_back(std::move(row));
        }
    // The input itself (no depth of field) as the baseline each method must beat.
    for (const auto& d : {demo, corner}) {
        Row row;
        row.node = "depth_of_field";
        row.setting = d->name + ": off (the pinhole input's own error)";
        row.group = "depth_of_field, " + d->name;
        row.pass_json = R"({"id":"fx","type":"depth_of_field","enabled":false,)"
                        R"("inputs":{"color":"scene.color","depth":"scene.depth"}})";
        row.scene_input = [d, s]() -> const Row::SceneInput& { return prepare(*d, s); };
        row.measure = split_measure(d);
        r.push_back(std::move(row));
    }
}

} // namespace ag::bench
