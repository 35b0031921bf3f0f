// depth_of_field: the thin lens's circle of confusion (CoC), and two ways to blur by it.
//   blend:  the lecture's fast method: blurred copies of the frame blended by the pixel's CoC.
//   gather: near and far fields at half resolution, scatter as gather, premultiplied near
//           field over the background (Jimenez 2014, "Next Generation Post Processing in Call
//           of Duty: Advanced Warfare"; Sousa 2013, "CryENGINE 3 Graphics Gems"); a sharp
//           foreground does not bleed into the blurred background behind it.
// The CoC is the ray tracer's thin-lens model (tests/support/raytracer.h, coc_diameter_px):
// the field of view stays the camera's yfov, and a point at planar depth z has the CoC
// diameter aperture_m * |1/focus_m - 1/z| * pixels_per_tangent pixels, aperture = focal /
// f_stop. The signed CoC (negative in front of the focus) is the debug output `coc`.
#include "engine/base/error.h"
#include "engine/nodes/node.h"
#include "engine/nodes/view.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace ag::nodes {

namespace {

using graph::ResourceId;

// Full frame (36 mm): what a focal length is derived from when neither the pass nor the
// camera gives one.
constexpr double kDefaultSensorWidthMm = 36.0;

// Gather: CoC diameters (px) below kSharpPx keep the input; up to kWidePx the input is
// blended into the half-resolution field, whose 2x2 box and bilinear upsample alone blur
// by about a 3.5 px disc's variance (16 x 0.75 px^2); near pixels wider than that form the
// near field laid over everything behind.
constexpr float kSharpPx = 0.5f;
constexpr float kWidePx = 3.5f;

struct CocPush {
    float scale, inv_focus, max_coc;
};
struct TilePush {
    float scale, inv_focus, max_coc;
    int32_t tile;
};
struct GatherPush {
    float sharp, wide;
    int32_t tile;
};
struct CompositePush {
    float scale, inv_focus, max_coc, sharp, wide;
    int32_t tile;
};
struct BlurPush {
    float sigma;
    int32_t radius;
};

// The structs' member tables (AG_PUSH_MEMBER), checked against the shaders' push blocks.
std::vector<graph::PushMember> coc_push_members() {
    return {AG_PUSH_MEMBER(CocPush, scale), AG_PUSH_MEMBER(CocPush, inv_focus),
            AG_PUSH_MEMBER(CocPush, max_coc)};
}
std::vector<graph::PushMember> tile_push_members() {
    return {AG_PUSH_MEMBER(TilePush, scale), AG_PUSH_MEMBER(TilePush, inv_focus),
            AG_PUSH_MEMBER(TilePush, max_coc), AG_PUSH_MEMBER(TilePush, tile)};
}
std::vector<graph::PushMember> gather_push_members() {
    return {AG_PUSH_MEMBER(GatherPush, sharp), AG_PUSH_MEMBER(GatherPush, wide),
            AG_PUSH_MEMBER(GatherPush, tile)};
}
std::vector<graph::PushMember> composite_push_members() {
    return {AG_PUSH_MEMBER(CompositePush, scale),   AG_PUSH_MEMBER(CompositePush, inv_focus),
            AG_PUSH_MEMBER(CompositePush, max_coc), AG_PUSH_MEMBER(CompositePush, sharp),
            AG_PUSH_MEMBER(CompositePush, wide),    AG_PUSH_MEMBER(CompositePush, tile)};
}
std::vector<graph::PushMember> blur_push_members() {
    return {AG_PUSH_MEMBER(BlurPush, sigma), AG_PUSH_MEMBER(BlurPush, radius)};
}

// The lens: the pass's parameters first, then the scene camera's lens values, then the
// documented default (a focal length from the sensor width and the camera's horizontal
// field of view); no default for f-stop and focus: those are an error naming the pass.
CocPush lens_push(const BuildContext& ctx) {
    const ViewProjection v = view_projection(ctx, "depth_of_field");
    const Params& p = ctx.params;
    const scene::Camera& cam = *ctx.camera;
    auto pick = [&](const char* name, const std::optional<float>& from_camera) -> double {
        if (p.has(name)) return p.number(name);
        if (from_camera) {
            const double c = double(*from_camera);
            if (!(std::isfinite(c) && c > 0))
                fail_config("pass '" + ctx.id + "' (depth_of_field): the camera's " + name +
                            " must be positive, got " + std::to_string(c));
            return c;
        }
        return 0.0;
    };
    const double f_stop = pick("f_stop", cam.f_stop);
    const double focus_m = pick("focus_distance_m", cam.focus_distance_m);
    if (f_stop <= 0 || focus_m <= 0)
        fail_config("pass '" + ctx.id +
                    "' (depth_of_field): " + (f_stop <= 0 ? "f_stop" : "focus_distance_m") +
                    " is set neither in the pass's params nor on the scene camera");
    double focal_mm = pick("focal_length_mm", cam.focal_length_mm);
    if (focal_mm <= 0) {
        double sensor_mm = pick("sensor_width_mm", cam.sensor_width_mm);
        if (sensor_mm <= 0) sensor_mm = kDefaultSensorWidthMm;
        focal_mm = 0.5 * sensor_mm / double(v.tan_half[0]);
    }
    const double aperture_m = focal_mm * 1e-3 / f_stop;
    const double pixels_per_tangent = 0.5 * double(v.size[1]) / double(v.tan_half[1]);
    CocPush c;
    c.scale = float(aperture_m * pixels_per_tangent);
    c.inv_focus = float(1.0 / focus_m);
    c.max_coc = float(p.number("max_coc_px"));
    return c;
}

ResourceId add_coc(BuildContext& ctx, ResourceId depth, const CocPush& lens) {
    const ResourceId coc = ctx.image_like("coc", depth, graph::Format::R32F);
    ctx.compute("coc", {.shader = "dof_coc.comp",
                        .uses = {{"depth_img", depth, graph::Usage::StorageRead},
                                 {"coc_img", coc, graph::Usage::StorageWrite}},
                        .push = graph::push_bytes(lens),
                        .push_members = coc_push_members(),
                        .cover = coc});
    return coc;
}

ResourceId add_prefilter(BuildContext& ctx, ResourceId color, ResourceId depth,
                         const CocPush& lens) {
    const ResourceId half = ctx.image_like("half", color, graph::Format::RGBA16F, 1, 2);
    ctx.compute("prefilter", {.shader = "dof_prefilter.comp",
                              .uses = {{"color_img", color, graph::Usage::StorageRead},
                                       {"depth_img", depth, graph::Usage::StorageRead},
                                       {"half_img", half, graph::Usage::StorageWrite}},
                              .push = graph::push_bytes(lens),
                              .push_members = coc_push_members(),
                              .cover = half});
    return half;
}

ResourceId add_blur(BuildContext& ctx, ResourceId src, double sigma, const std::string& name) {
    ResourceId cur = src;
    for (int axis = 0; axis < 2; ++axis) {
        const std::string n = name + (axis == 0 ? "_h" : "_v");
        const ResourceId dst = ctx.image_like(n, src);
        BlurPush b;
        b.sigma = float(sigma);
        b.radius = sigma > 0 ? int32_t(std::ceil(3.0 * sigma)) : 0;
        ctx.compute(n, {.shader = "dof_blur.comp",
                        .defines = {"AXIS=" + std::to_string(axis)},
                        .uses = {{"src_img", cur, graph::Usage::StorageRead},
                                 {"dst_img", dst, graph::Usage::StorageWrite}},
                        .push = graph::push_bytes(b),
                        .push_members = blur_push_members(),
                        .cover = dst});
        cur = dst;
    }
    return cur;
}

// A CoC disc of diameter D has the per-axis variance D^2 / 16; the 2x2 box of the half-
// resolution copy and the bilinear upsample already blur by about 0.75 px^2 of it.
double half_res_sigma(double diameter_px) {
    return std::sqrt(std::max(0.0, diameter_px * diameter_px / 16.0 - 0.75)) / 2.0;
}

ResourceId build_blend(BuildContext& ctx, ResourceId color, ResourceId depth, const CocPush& lens) {
    const ResourceId half = add_prefilter(ctx, color, depth, lens);
    // Copies for discs of max_coc / 4, / 2 and 1; each blurs the one before further
    // (Gaussians add their variances).
    ResourceId copies[3];
    double done = 0;
    ResourceId src = half;
    for (int k = 0; k < 3; ++k) {
        const double s = half_res_sigma(lens.max_coc / double(4 >> k));
        copies[k] = add_blur(ctx, src, std::sqrt(std::max(0.0, s * s - done * done)),
                             "blur" + std::to_string(k + 1));
        done = std::max(done, s);
        src = copies[k];
    }
    const ResourceId out = ctx.image_like("color", color);
    ctx.compute("blend", {.shader = "dof_blend.comp",
                          .uses = {{"color_img", color, graph::Usage::StorageRead},
                                   {"depth_img", depth, graph::Usage::StorageRead},
                                   {"blur1_img", copies[0], graph::Usage::StorageRead},
                                   {"blur2_img", copies[1], graph::Usage::StorageRead},
                                   {"blur3_img", copies[2], graph::Usage::StorageRead},
                                   {"out_img", out, graph::Usage::StorageWrite}},
                          .push = graph::push_bytes(lens),
                          .push_members = coc_push_members(),
                          .cover = out});
    return out;
}

// The composite's bilinear upsample of a field: one linear-filtered fetch instead of four
// loads.
graph::Use linear_read(const char* binding, ResourceId r) {
    graph::Use u{binding, r, graph::Usage::Sampled};
    u.filter = graph::Filter::Linear;
    return u;
}

ResourceId build_gather(BuildContext& ctx, ResourceId color, ResourceId depth,
                        const CocPush& lens) {
    // Tiles at least as wide as the largest near radius: their 3x3 neighbourhood then holds
    // every near pixel whose disc can reach a pixel.
    const int tile = std::max(8, int(std::ceil(0.5 * lens.max_coc)));
    const ResourceId half = add_prefilter(ctx, color, depth, lens);
    // RGBA32F: the classification compares radii exactly as the gather computes them.
    const ResourceId tiles =
        ctx.image_like("tiles", depth, graph::Format::RGBA32F, 1, uint32_t(tile));
    {
        TilePush t{lens.scale, lens.inv_focus, lens.max_coc, tile};
        ctx.compute("tiles", {.shader = "dof_tiles.comp",
                              .uses = {{"depth_img", depth, graph::Usage::StorageRead},
                                       {"tile_img", tiles, graph::Usage::StorageWrite}},
                              .push = graph::push_bytes(t),
                              .push_members = tile_push_members(),
                              .cover = tiles});
    }
    // The tiles' neighbourhoods dilated once, so the gather reads one texel of it per texel;
    // with tile_skip the composite too, skipping what the tile says is empty.
    const ResourceId classes = ctx.image_like("classes", tiles, graph::Format::RGBA32F);
    ctx.compute("classify", {.shader = "dof_tile_dilate.comp",
                             .uses = {{"tile_img", tiles, graph::Usage::StorageRead},
                                      {"class_img", classes, graph::Usage::StorageWrite}},
                             .cover = classes});
    const bool skip = ctx.params.boolean("tile_skip");
    const ResourceId near = ctx.image_like("near", half), far = ctx.image_like("far", half);
    {
        GatherPush g{kSharpPx, kWidePx, tile};
        ctx.compute("gather", {.shader = "dof_gather.comp",
                               .defines = {"RINGS=" + std::to_string(ctx.params.integer("rings"))},
                               .uses = {{"half_img", half, graph::Usage::StorageRead},
                                        {"tile_img", classes, graph::Usage::StorageRead},
                                        {"near_img", near, graph::Usage::StorageWrite},
                                        {"far_img", far, graph::Usage::StorageWrite}},
                               .push = graph::push_bytes(g),
                               .push_members = gather_push_members(),
                               .cover = half});
    }
    const ResourceId out = ctx.image_like("color", color);
    CompositePush c{lens.scale, lens.inv_focus, lens.max_coc, kSharpPx, kWidePx, tile};
    std::vector<graph::Use> uses = {{"color_img", color, graph::Usage::StorageRead},
                                    {"depth_img", depth, graph::Usage::StorageRead},
                                    linear_read("near_img", near),
                                    {"far_img", far, graph::Usage::StorageRead},
                                    {"out_img", out, graph::Usage::StorageWrite}};
    if (skip) uses.push_back({"class_img", classes, graph::Usage::StorageRead});
    ctx.compute("composite", {.shader = "dof_composite.comp",
                              .defines = {std::string("TILE_SKIP=") + (skip ? "1" : "0")},
                              .uses = std::move(uses),
                              .push = graph::push_bytes(c),
                              .push_members = composite_push_members(),
                              .cover = out});
    return out;
}

} // namespace

NodeType depth_of_field_node() {
    NodeType t;
    t.name = "depth_of_field";
    t.doc = "Thin-lens depth of field: the circle of confusion from the lens (pass params, "
            "else the scene camera's lens values), then blend (the lecture's blurred copies "
            "blended by CoC) or gather (half-resolution near/far fields, Jimenez 2014).";
    t.inputs = {{"color", "linear HDR colour"},
                {"depth", "planar view depth in metres (sky: >= 1e9, Inf, NaN or <= 0)"}};
    t.outputs = {{"color", "the colour as seen through the thin lens"},
                 {"coc",
                  "R32F: the signed circle-of-confusion diameter in pixels (negative in front "
                  "of the focus plane, positive behind; capped at max_coc_px), for debugging"}};
    t.params = {
        choice("method", "gather", {{"blend", ""}, {"gather", ""}},
               "blend: blurred half-resolution copies blended by the pixel's CoC (the lecture's "
               "fast method; sharp foreground bleeds into the background); gather: near and far "
               "fields at half resolution, premultiplied near field over the background (Jimenez "
               "2014)"),
        number("focus_distance_m", nullptr, {1e-3, 1e9}, "m",
               "planar depth of the plane in focus; absent: the scene camera's focus_distance_m "
               "(an error when neither gives it)"),
        number("f_stop", nullptr, {0.1, 1000}, "",
               "f-number N: the aperture diameter is focal_length / N; absent: the scene camera's "
               "f_stop (an error when neither gives it)"),
        number("focal_length_mm", nullptr, {0.1, 10000}, "mm",
               "focal length; absent: the scene camera's, else sensor_width_mm / (2 tan(xfov/2)) "
               "from the camera's horizontal field of view (which stays the camera's either way)"),
        number("sensor_width_mm", nullptr, {0.1, 1000}, "mm",
               "sensor width, used only to derive a focal length neither the pass nor the camera "
               "gives; absent: the camera's, else 36 (full frame)"),
        number("max_coc_px", 24.0, {0, 256}, "px",
               "cap on the CoC diameter in full-resolution pixels (the widest blur); 0 = no blur"),
        integer("rings", 3, {1, 8}, "",
                "gather: sample rings per disc (ring k has 8k samples: 3 rings = 49 samples); more "
                "is smoother and slower"),
        flag("tile_skip", false,
             "gather: the composite reads the tile classification (Jimenez 2014) and skips the "
             "near field's fetch where no near field reaches its tile, and stores the input as "
             "it is in tiles wholly in focus (CoC under half a pixel). The same image either "
             "way; off by default: on lavapipe the classification's load costs the composite "
             "more than the skips save (docs/performance.md, depth_of_field)"),
    };
    t.build = [](BuildContext& ctx) {
        const ResourceId color = ctx.input("color"), depth = ctx.input("depth");
        const CocPush lens = lens_push(ctx);
        ctx.outputs["coc"] = add_coc(ctx, depth, lens);
        ctx.outputs["color"] = ctx.params.text("method") == "blend"
                                   ? build_blend(ctx, color, depth, lens)
                                   : build_gather(ctx, color, depth, lens);
    };
    return t;
}

} // namespace ag::nodes
