// ssao's temporal path (`temporal` auto/on, shaders/ssao_temporal.comp) against the ray-traced
// AO (render_ao: cosine-weighted rays capped at radius_m, 1 m): on a still camera after 1, 4,
// 8 and 16 frames, along a moving camera path with the disoccluded pixels apart, and with
// NaN / Inf in depth, normals and motion, which must never reach the history.
#include "engine/config/config.h"
#include "engine/pipeline.h"
#include "engine/scene/demo_scene.h"
#include "support/camera_path.h"
#include "support/raytracer.h"
#include "support/screen_space.h"
#include "support/ssao_scenes.h"
#include "support/test_scenes.h"
#include "support/vulkan_test.h"

#include <cmath>
#include <cstdio>
#include <limits>

using namespace ag;

namespace {

// The node with motion wired (auto's temporal path needs it), then its AO.
std::string graph_json(const std::string& params) {
    return R"({"version": "1.0", "passes": [{"id": "ao", "type": "ssao", "inputs": {)"
           R"("color": "scene.color", "depth": "scene.depth", "normal": "scene.normal", )"
           R"("motion": "scene.motion"}, "params": {)" +
           params + R"(}}], "outputs": {"ao": "ao.ao"}})";
}

test::PrimaryInput with_motion(const rt::PrimaryImages& p, const scene::Camera& camera,
                               const Image& motion) {
    test::PrimaryInput in = test::primary_input(p, camera);
    in.info.slots.insert("motion");
    in.frame.slots["motion"] = motion;
    return in;
}

using test::ao_agreement;
using Agreement = test::AoAgreement;

class SsaoTemporal : public test::VulkanTest {};

} // namespace

// A still camera, the three scenes of Ssao.DefaultsCorrelateWithRayTracedAo at 240x135 (the
// truth's 256 rays: its own noise, measured against 1024 rays, is MAE 0.003 and lowers the
// correlation by under 0.001). temporal auto (1 slice a frame walked 10 steps along one side,
// history 16): frame 1 is the single-frame path bit for bit; after 8 and 16 frames the MAE
// is below the single-frame default's in the same run. Measured (single | 8 frames | 16),
// correlation / MAE: demo 0.897 / 0.0328 | 0.900 / 0.0319 | 0.900 / 0.0318; corner 0.962 /
// 0.0219 | 0.968 / 0.0187 | 0.969 / 0.0178; occluded sphere 0.959 / 0.0300 | 0.961 / 0.0262
// | 0.963 / 0.0252 (both sides of 1 slice x 8 steps, before: demo 0.0324, corner 0.0194,
// occluded 0.0273 after 8). Issue 25's goal (correlation >= 0.95, MAE <= 0.025) is met after
// 8 frames on the corner; on the occluded sphere the correlation is, the MAE not; on the demo
// neither: its error is structural (occluders below the image border, the heightfield's
// thickness behind the spheres), a dense 8 x 32 full-resolution estimate without the
// filter reaches only 0.915 / 0.0300 there.
constexpr double kGoalCorrelation = 0.95, kGoalMae = 0.025;
// Where the goal is not met, a regression guard ~0.005 below / 10 % above the measure.
constexpr double kCorrelationFloor[] = {0.895, kGoalCorrelation, kGoalCorrelation};
constexpr double kMaeCeiling[] = {0.035, kGoalMae, 0.029};
TEST_F(SsaoTemporal, StillFramesConvergeTowardsTheRayTracedAo) {
    const scene::Scene scenes[] = {scene::demo_scene(), test::corner_scene(),
                                   test::occluded_sphere_scene()};
    for (int sc = 0; sc < 3; ++sc) {
        const scene::Scene& s = scenes[sc];
        SCOPED_TRACE(s.name);
        const rt::Tracer tracer(s);
        rt::RenderOptions o;
        o.width = 240;
        o.height = 135;
        const rt::PrimaryImages prim = rt::render_primary(tracer, s.camera, o);
        const Image truth = rt::render_ao(tracer, s.camera, o, {1.0, 256});
        const test::PrimaryInput in = with_motion(prim, s.camera, Image(240, 135, 4, 0.0f));
        Pipeline single(*ctx, *shaders, config::parse(graph_json(R"("temporal": "off")"), "t"),
                        in.info);
        single.run(in.frame);
        const Image today = single.output("ao");
        const Agreement base = ao_agreement(today, truth, prim.depth);
        std::printf("[ssao temporal] %s single frame: correlation %.4f, MAE %.4f, bias %+.4f\n",
                    s.name.c_str(), base.correlation, base.mae, base.bias);
        Pipeline p(*ctx, *shaders, config::parse(graph_json(""), "t"), in.info);
        Agreement after[17];
        for (int frame = 1; frame <= 16; ++frame) {
            p.run(in.frame);
            const Image ao = p.output("ao");
            if (frame == 1) {
                // auto's first frame (no history yet) is the single-frame path, bit for bit.
                double worst = 0;
                for (size_t i = 0; i < ao.pixel_count(); ++i)
                    worst = std::max(worst, double(std::fabs(ao.data[i] - today.data[i])));
                EXPECT_EQ(worst, 0.0);
            }
            after[frame] = ao_agreement(ao, truth, prim.depth);
            if (frame == 1 || frame == 4 || frame == 8 || frame == 16)
                std::printf("[ssao temporal] %s after %2d frames: correlation %.4f, MAE %.4f, "
                            "bias %+.4f\n",
                            s.name.c_str(), frame, after[frame].correlation, after[frame].mae,
                            after[frame].bias);
        }
        EXPECT_LT(after[8].mae, base.mae);
        EXPECT_LT(after[16].mae, base.mae);
        EXPECT_GE(after[8].correlation, kCorrelationFloor[sc]);
        EXPECT_LE(after[8].mae, kMaeCeiling[sc]);
    }
}

// Along a moving camera (the corner scene at 160x90, the eye sliding 5 cm sideways and 2 cm
// down a frame while it looks at the box, so the box and the sphere uncover the walls and
// floor behind them): the temporal path against the truth at frames 4, 8 and 12, on all
// surface pixels and apart on those disoccluded in that frame (not visible in the previous
// one, test::path_frame), against the single-frame path on the same frames. Measured, MAE
// temporal | single (all surface pixels): frame 4 0.0223 | 0.0227, 8 0.0209 | 0.0226, 12
// 0.0209 | 0.0214; disoccluded 0.0153 | 0.0144, 0.0126 | 0.0173, 0.0189 | 0.0165 (9 steps on
// one side failed this at frame 12: 0.0215 | 0.0214).
TEST_F(SsaoTemporal, AlongAMovingPathNoWorseThanTheSingleFrame) {
    const scene::Scene s = test::corner_scene();
    const rt::Tracer tracer(s);
    const uint32_t w = 160, h = 90;
    std::vector<test::PathFrame> frames;
    for (int i = 0; i < 12; ++i) {
        const scene::Camera c =
            test::look_at({2.0 + 0.05 * i, 1.6 - 0.02 * i, 2.5}, {-0.8, 0.4, -1.8});
        frames.push_back(
            test::path_frame(tracer, c, frames.empty() ? nullptr : &frames.back(), w, h));
    }
    const test::PrimaryInput first = with_motion(frames[0].primary, s.camera, frames[0].motion);
    Pipeline temporal(*ctx, *shaders, config::parse(graph_json(""), "t"), first.info);
    Pipeline single(*ctx, *shaders, config::parse(graph_json(R"("temporal": "off")"), "t"),
                    first.info);
    rt::RenderOptions o;
    o.width = w;
    o.height = h;
    for (int i = 0; i < 12; ++i) {
        const test::PrimaryInput in =
            with_motion(frames[i].primary, frames[i].camera, frames[i].motion);
        temporal.run(in.frame);
        single.run(in.frame);
        if ((i + 1) % 4 != 0) continue;
        const Image truth = rt::render_ao(tracer, frames[i].camera, o, {1.0, 256});
        const Image& depth = frames[i].primary.depth;
        const Image& dis = frames[i].disoccluded;
        const Image a = temporal.output("ao"), b = single.output("ao");
        const Agreement ta = ao_agreement(a, truth, depth), sa = ao_agreement(b, truth, depth);
        const Agreement td = ao_agreement(a, truth, depth, &dis),
                        sd = ao_agreement(b, truth, depth, &dis);
        const Agreement tk = ao_agreement(a, truth, depth, &dis, 0.0f),
                        sk = ao_agreement(b, truth, depth, &dis, 0.0f);
        std::printf(
            "[ssao temporal] path frame %2d: temporal corr %.4f MAE %.4f | single corr %.4f "
            "MAE %.4f; disoccluded (%zu px) MAE %.4f | %.4f; kept MAE %.4f | %.4f\n",
            i + 1, ta.correlation, ta.mae, sa.correlation, sa.mae, td.pixels, td.mae, sd.mae,
            tk.mae, sk.mae);
        EXPECT_GT(td.pixels, 20u) << "the path must disocclude something";
        EXPECT_LE(ta.mae, sa.mae);
        EXPECT_GE(ta.correlation, sa.correlation);
        // Disoccluded pixels restart from one frame's slice (the filter's neighbours help):
        // measured 0.97 to 1.16 x the single frame's error there; guard at 1.5 x.
        EXPECT_LE(td.mae, 1.5 * sd.mae);
    }
}

// One frame of a still sequence (the corner scene, 96x54) carries NaN and Inf in depth,
// normals and motion, and motion of 1e30 px, in patches; the frames before and after are
// clean. By the node's contract each bad value means something legitimate: a NaN or
// infinite depth is the sky, a normal that is not a finite non-zero vector is none (the
// direction to the camera), motion that is not finite is no history. So the run must be
// bit for bit the run of a frame with those legitimate values instead (sky depth, zero
// normals, motion off the image), on every frame: any NaN that reached the history would
// show as a difference in the frames after (at full resolution without the filter the
// output is the history itself; the filter and the upsample drop NaN taps).
TEST_F(SsaoTemporal, NonFiniteInputsNeverPoisonTheHistory) {
    const scene::Scene s = test::corner_scene();
    const rt::Tracer tracer(s);
    rt::RenderOptions o;
    o.width = 96;
    o.height = 54;
    const rt::PrimaryImages prim = rt::render_primary(tracer, s.camera, o);
    const test::PrimaryInput clean = with_motion(prim, s.camera, Image(96, 54, 4, 0.0f));
    test::PrimaryInput bad = clean, legit = clean;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const float inf = std::numeric_limits<float>::infinity();
    // Six 12x12 patches, one per kind of bad value, on the floor, the box and the walls.
    auto patch = [](int k, auto&& set) {
        for (uint32_t y = 30; y < 42; ++y)
            for (uint32_t x = 4 + 15 * uint32_t(k); x < 16 + 15 * uint32_t(k); ++x)
                set(x, y);
    };
    for (test::PrimaryInput* in : {&bad, &legit}) {
        const bool b = in == &bad;
        Image& depth = *in->frame.depth;
        Image& normal = *in->frame.normal;
        Image& motion = in->frame.slots["motion"];
        patch(0, [&](uint32_t x, uint32_t y) { depth.at(x, y)[0] = b ? nan : 1e10f; });
        patch(1, [&](uint32_t x, uint32_t y) { depth.at(x, y)[0] = b ? inf : 1e10f; });
        patch(2, [&](uint32_t x, uint32_t y) {
            float* n = normal.at(x, y);
            n[0] = b ? nan : 0.0f, n[1] = n[2] = 0.0f;
            if (b) n[1] = 0.5f;
        });
        patch(3, [&](uint32_t x, uint32_t y) {
            float* n = normal.at(x, y);
            n[0] = n[2] = 0.0f, n[1] = b ? -inf : 0.0f;
        });
        patch(4, [&](uint32_t x, uint32_t y) {
            motion.at(x, y)[0] = b ? nan : 1e7f;
            motion.at(x, y)[1] = b ? 0.0f : 1e7f;
        });
        patch(5, [&](uint32_t x, uint32_t y) {
            motion.at(x, y)[0] = b ? inf : 1e7f;
            motion.at(x, y)[1] = b ? ((x & 1) ? 1e30f : -inf) : 1e7f;
        });
    }
    for (const char* mode : {R"("temporal": "auto")", R"("temporal": "on")",
                             R"("temporal": "auto", "resolution": "full", "filter": false)"}) {
        SCOPED_TRACE(mode);
        Pipeline p(*ctx, *shaders, config::parse(graph_json(mode), "t"), clean.info);
        Pipeline ref(*ctx, *shaders, config::parse(graph_json(mode), "t"), clean.info);
        for (int frame = 1; frame <= 8; ++frame) {
            p.run(frame == 5 ? bad.frame : clean.frame);
            ref.run(frame == 5 ? legit.frame : clean.frame);
            const Image a = p.output("ao"), b = ref.output("ao");
            size_t differ = 0;
            for (size_t i = 0; i < a.pixel_count(); ++i) {
                ASSERT_TRUE(a.data[i] >= 0.0f && a.data[i] <= 1.0f)
                    << "frame " << frame << " pixel " << i << ": " << a.data[i];
                differ += a.data[i] != b.data[i];
            }
            EXPECT_EQ(differ, 0u) << "frame " << frame;
        }
    }
}

// A cut inside a sequence (the pipeline's history stays valid): four frames of the corner
// scene, then the occluded-sphere scene, no motion (96x54, full resolution without the
// filter, so the output is the history's own texel). Where the depth changed by more than
// the history's depth tolerance (5 %), the corner's history must be dropped: the first
// frame of the new scene is then bit for bit what a run whose history held nothing (four
// sky frames before it) gives.
TEST_F(SsaoTemporal, ACutInsideASequenceDropsTheOldSurfacesHistory) {
    const scene::Scene a = test::corner_scene(), b = test::occluded_sphere_scene();
    rt::RenderOptions o;
    o.width = 96;
    o.height = 54;
    const rt::PrimaryImages pa = rt::render_primary(rt::Tracer(a), a.camera, o);
    const rt::PrimaryImages pb = rt::render_primary(rt::Tracer(b), b.camera, o);
    const Image still(96, 54, 4, 0.0f);
    const test::PrimaryInput before = with_motion(pa, a.camera, still);
    const test::PrimaryInput after = with_motion(pb, b.camera, still);
    test::PrimaryInput sky = before;
    *sky.frame.depth = Image(96, 54, 1, 1e10f);
    const std::string params = R"("temporal": "on", "resolution": "full", "filter": false)";
    Pipeline cut(*ctx, *shaders, config::parse(graph_json(params), "t"), before.info);
    Pipeline fresh(*ctx, *shaders, config::parse(graph_json(params), "t"), before.info);
    for (int frame = 0; frame < 4; ++frame) {
        cut.run(before.frame);
        fresh.run(sky.frame);
    }
    cut.run(after.frame);
    fresh.run(after.frame);
    const Image x = cut.output("ao"), y = fresh.output("ao");
    size_t changed = 0, differ = 0;
    for (size_t i = 0; i < x.pixel_count(); ++i) {
        const float da = pa.depth.data[i], db = pb.depth.data[i];
        if (!(db < 1e9f) || std::fabs(da - db) <= 0.05f * db) continue;
        ++changed;
        differ += x.data[i] != y.data[i];
    }
    EXPECT_GT(changed, 1000u) << "the two scenes must differ in most pixels";
    EXPECT_EQ(differ, 0u) << "of " << changed << " pixels whose surface changed";
}
