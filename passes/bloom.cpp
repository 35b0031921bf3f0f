// bloom: light above a threshold spreads into its surroundings (HDR bloom / glare).
//   gaussian: the lecture's method - threshold (subtract, clamp at 0, optional soft knee),
//             an exact separable Gaussian, add intensity x blur to the input.
//   pyramid:  Jimenez 2014 ("Next Generation Post Processing in Call of Duty: Advanced
//             Warfare"): 13-tap downsamples (Karis average on the first) and 3x3 tent
//             upsamples with progressive accumulation; the PSF is the mean of the levels'.
// Both keep the energy of every pixel and a flat field, also at borders and odd sizes: the
// Gaussian reflects at the borders; the pyramid stretches the frame (box resample) onto a
// domain of top * 2^n texels per axis so every level is exactly half the one above, reflects
// at every level's borders, and resamples back at the end. See shaders/bloom_*.comp for why
// each step conserves energy.
#include "engine/base/error.h"
#include "engine/nodes/node.h"

#include <algorithm>
#include <cmath>

namespace ag::nodes {

namespace {

using graph::ResourceId;

struct Size2 {
    uint32_t w = 1, h = 1;
};

// Halvings until a side of n texels is 1 texel: ceil(log2 n).
int halvings(uint32_t n) {
    int k = 0;
    while ((uint64_t(1) << k) < n)
        ++k;
    return k;
}

// One axis of the pyramid: how often it is halved, and the domain (texels of level 0) the
// frame is stretched onto so that every level is exactly half the one above. The stretch
// s = domain / side stays within [2/3, sqrt 2] (0.7 % at 1080 rows and 6 levels); it makes the
// PSF that much narrower or wider along the axis.
struct Axis {
    int halvings = 0;
    uint32_t domain = 1;
};

Axis plan_axis(uint32_t side, int levels) {
    const int full = halvings(side);
    const int h = std::min(levels, full);
    if (h == 0) return {0, side};
    if (h == full) {
        // The side ends at one texel: stretch onto 2^h or squeeze onto 2^(h-1), whichever
        // is the smaller change of scale (side < 2^h / sqrt 2 squeezes).
        if (2 * uint64_t(side) * side < (uint64_t(1) << (2 * h))) return {h - 1, 1u << (h - 1)};
        return {h, 1u << h};
    }
    const uint32_t top = std::max<uint32_t>(1, uint32_t(std::lround(double(side) / (1u << h))));
    return {h, top << h};
}

// Destination texels per axis one invocation of the first downsample computes: neighbours
// share most of their 6x6 footprints, so a 4x4 block loads and thresholds each frame pixel
// ~2.4 times instead of ~4.5 (2x2) or 9 (one texel). The coarser downsamples use it too.
constexpr int kDownBlock = 4;

struct GaussPush {
    float g0, r0, c;
    int32_t radius;
    float threshold, knee, intensity;
};
struct DownPush {
    int32_t size[2], domain[2];
    float threshold, knee;
};
struct UpPush {
    int32_t low_size[2], size[2], domain[2];
    float a, b;
};

// The structs' member tables (AG_PUSH_MEMBER), checked against the shaders' push blocks.
std::vector<graph::PushMember> gauss_push_members() {
    return {AG_PUSH_MEMBER(GaussPush, g0),        AG_PUSH_MEMBER(GaussPush, r0),
            AG_PUSH_MEMBER(GaussPush, c),         AG_PUSH_MEMBER(GaussPush, radius),
            AG_PUSH_MEMBER(GaussPush, threshold), AG_PUSH_MEMBER(GaussPush, knee),
            AG_PUSH_MEMBER(GaussPush, intensity)};
}
std::vector<graph::PushMember> down_push_members() {
    return {AG_PUSH_MEMBER(DownPush, size), AG_PUSH_MEMBER(DownPush, domain),
            AG_PUSH_MEMBER(DownPush, threshold), AG_PUSH_MEMBER(DownPush, knee)};
}
std::vector<graph::PushMember> up_push_members() {
    return {AG_PUSH_MEMBER(UpPush, low_size), AG_PUSH_MEMBER(UpPush, size),
            AG_PUSH_MEMBER(UpPush, domain), AG_PUSH_MEMBER(UpPush, a), AG_PUSH_MEMBER(UpPush, b)};
}

graph::ImageDesc level_desc(Size2 s) {
    graph::ImageDesc d;
    d.format = graph::Format::RGBA16F;
    d.size = graph::SizeSpec::absolute(s.w, s.h);
    return d;
}

std::string threshold_define(const BuildContext& ctx) {
    return ctx.defines_of({"threshold_mode"}).at(0);
}

bool linear_kernel(const Params& p) {
    return p.text("kernel") == "linear";
}

graph::Use read_use(const char* binding, ResourceId r, bool sampled) {
    graph::Use u{binding, r, sampled ? graph::Usage::Sampled : graph::Usage::StorageRead};
    u.filter = graph::Filter::Linear;
    return u;
}

} // namespace

// The exact separable Gaussian of sigma_px (0: no blur), composited as
// blend(input, intensity * blur(threshold(input))). Blend: 0 additive, 1 screen. naive_2d:
// the same as one 2D gather instead of two 1D passes.
ResourceId bloom_build_gaussian(BuildContext& ctx, double sigma_px, double intensity, int blend,
                                bool naive_2d) {
    const ResourceId in = ctx.input("color");
    const bool linear = linear_kernel(ctx.params);
    const float threshold = float(ctx.params.number("threshold"));
    const float knee = float(ctx.params.number("knee"));
    // Truncated at 4 sigma: the tail beyond holds 6e-5 of the weight per axis, well below
    // the rounding of the fp16 images (2^-11 to nearest, 2^-10 toward zero).
    const int radius = sigma_px > 0 ? int(std::ceil(4.0 * sigma_px)) : 0;
    double sum = 1.0;
    for (int k = 1; k <= radius; ++k)
        sum += 2.0 * std::exp(-double(k) * k / (2.0 * sigma_px * sigma_px));
    GaussPush push{};
    push.g0 = float(1.0 / sum);
    push.r0 = radius > 0 ? float(std::exp(-1.0 / (2.0 * sigma_px * sigma_px))) : 0.0f;
    push.c = radius > 0 ? float(std::exp(-1.0 / (sigma_px * sigma_px))) : 0.0f;
    push.radius = radius;
    push.threshold = threshold;
    push.knee = knee;
    push.intensity = float(intensity);
    const std::string mode = threshold_define(ctx);
    if (naive_2d) {
        if (radius > 64)
            fail_config("pass '" + ctx.id +
                        "' (bloom): method naive_2d gathers (2r+1)^2 taps; it allows radius_px "
                        "up to 16 (use gaussian, the same blur, for more)");
        const ResourceId out = ctx.image_like("color", in);
        ctx.compute("", {.shader = "bloom_naive.comp",
                         .defines = {"BLEND=" + std::to_string(blend), mode},
                         .uses = {{"src", in, graph::Usage::StorageRead},
                                  {"dst", out, graph::Usage::StorageWrite}},
                         .push = graph::push_bytes(push),
                         .push_members = gauss_push_members(),
                         .cover = out});
        return out;
    }

    ResourceId src = in;
    bool src_is_input = true;
    if (linear && radius > 0) {
        // Bilinear pairs average two texels, so the (non-linear) threshold comes first.
        const ResourceId t = ctx.image_like("prefiltered", in);
        GaussPush pre = push;
        pre.g0 = 1.0f;
        pre.radius = 0;
        ctx.compute("prefilter", {.shader = "bloom_gauss.comp",
                                  .defines = {"AXIS=0", "PREFILTER=1", mode},
                                  .uses = {{"src", in, graph::Usage::StorageRead},
                                           {"dst", t, graph::Usage::StorageWrite}},
                                  .push = graph::push_bytes(pre),
                                  .push_members = gauss_push_members(),
                                  .cover = t});
        src = t;
        src_is_input = false;
    }
    const bool sampled = linear && radius > 0;
    const ResourceId h = ctx.image_like("blur_h", in);
    std::vector<std::string> h_defines = {"AXIS=0", mode};
    if (src_is_input) h_defines.push_back("PREFILTER=1");
    if (sampled) h_defines.push_back("KERNEL_LINEAR=1");
    ctx.compute("blur_h",
                {.shader = "bloom_gauss.comp",
                 .defines = std::move(h_defines),
                 .uses = {read_use("src", src, sampled), {"dst", h, graph::Usage::StorageWrite}},
                 .push = graph::push_bytes(push),
                 .push_members = gauss_push_members(),
                 .cover = h});
    const ResourceId out = ctx.image_like("color", in);
    std::vector<std::string> v_defines = {"AXIS=1", "COMPOSITE=1", "BLEND=" + std::to_string(blend),
                                          mode};
    if (sampled) v_defines.push_back("KERNEL_LINEAR=1");
    ctx.compute("blur_v", {.shader = "bloom_gauss.comp",
                           .defines = std::move(v_defines),
                           .uses = {read_use("src", h, sampled),
                                    {"dst", out, graph::Usage::StorageWrite},
                                    {"base", in, graph::Usage::StorageRead}},
                           .push = graph::push_bytes(push),
                           .push_members = gauss_push_members(),
                           .cover = out});
    return out;
}

namespace {

// The pyramid's shape: its levels, each axis's stretch, every level's size (0: the frame)
// and the levels' weights.
struct Pyramid {
    int levels = 0;
    Axis ax, ay;
    std::vector<Size2> size;
    std::vector<double> weights;
};

// The downsamples: level k (1..levels) from level k - 1, the first from the frame stretched
// onto the domain and thresholded. Element 0 is the input.
std::vector<ResourceId> add_downsamples(BuildContext& ctx, const Pyramid& py) {
    const ResourceId in = ctx.input("color");
    const int levels = py.levels;
    const Axis ax = py.ax, ay = py.ay;
    const std::vector<Size2>& size = py.size;
    const Size2 full = size[0];
    const bool linear = linear_kernel(ctx.params);
    const bool karis = ctx.params.boolean("karis");
    const float threshold = float(ctx.params.number("threshold"));
    const float knee = float(ctx.params.number("knee"));
    const std::string mode = threshold_define(ctx);

    std::vector<ResourceId> down(size_t(levels) + 1);
    down[0] = in;
    for (int k = 1; k <= levels; ++k) {
        const Size2 s = size[size_t(k)], src = size[size_t(k - 1)];
        down[size_t(k)] =
            ctx.graph.create_image(ctx.id + ".down" + std::to_string(k), level_desc(s));
        const bool first = k == 1, sampled = linear && !first;
        DownPush push{};
        push.size[0] = int32_t(src.w);
        push.size[1] = int32_t(src.h);
        push.domain[0] = int32_t(first ? ax.domain : src.w);
        push.domain[1] = int32_t(first ? ay.domain : src.h);
        push.threshold = threshold;
        push.knee = knee;
        PassSpec p{.shader = "bloom_down.comp", .defines = {mode}};
        if (first) {
            // Frame pixels the 2 kDownBlock + 4 domain texels of a block's footprint can
            // touch, per axis.
            auto span = [](uint32_t frame, uint32_t domain) {
                const int texels = 2 * kDownBlock + 4;
                return frame == domain ? texels
                                       : int(std::ceil(double(texels) * frame / domain)) + 1;
            };
            p.defines.push_back("FIRST=1");
            p.defines.push_back("SPAN_X=" + std::to_string(span(full.w, ax.domain)));
            p.defines.push_back("SPAN_Y=" + std::to_string(span(full.h, ay.domain)));
        }
        if (first && karis) p.defines.push_back("KARIS=1");
        if (sampled)
            p.defines.push_back("KERNEL_LINEAR=1");
        else
            p.defines.push_back("BLOCK=" + std::to_string(kDownBlock));
        p.uses = {read_use("src", down[size_t(k - 1)], sampled),
                  {"dst", down[size_t(k)], graph::Usage::StorageWrite}};
        p.push = graph::push_bytes(push);
        p.push_members = down_push_members();
        p.cover = down[size_t(k)];
        // The loads kernel: a block of texels per invocation (bloom_down.comp's down_block).
        if (!sampled) p.tile_x = p.tile_y = 8 * kDownBlock;
        ctx.compute("down" + std::to_string(k), std::move(p));
    }

    return down;
}

// The upsamples from the coarsest level up to level 1, each adding its own level's share;
// returns level 1's accumulation (or the coarsest level, with one level).
ResourceId add_upsamples(BuildContext& ctx, const Pyramid& py, const std::vector<ResourceId>& down,
                         const std::vector<double>& suffix) {
    const int levels = py.levels;
    const std::vector<Size2>& size = py.size;
    const std::vector<double>& weights = py.weights;
    const bool linear = linear_kernel(ctx.params);
    ResourceId acc = down[size_t(levels)];
    for (int k = levels - 1; k >= 1; --k) {
        const Size2 s = size[size_t(k)], lo = size[size_t(k + 1)];
        const ResourceId next =
            ctx.graph.create_image(ctx.id + ".up" + std::to_string(k), level_desc(s));
        UpPush push{};
        push.low_size[0] = int32_t(lo.w);
        push.low_size[1] = int32_t(lo.h);
        push.size[0] = push.domain[0] = int32_t(s.w);
        push.size[1] = push.domain[1] = int32_t(s.h);
        push.a = float(weights[size_t(k - 1)] / suffix[size_t(k)]);
        push.b = float(suffix[size_t(k + 1)] / suffix[size_t(k)]);
        PassSpec p{.shader = "bloom_up.comp",
                   .uses = {read_use("low", acc, linear),
                            {"other", down[size_t(k)], graph::Usage::StorageRead},
                            {"dst", next, graph::Usage::StorageWrite}},
                   .push = graph::push_bytes(push),
                   .push_members = up_push_members(),
                   .cover = next};
        if (linear) p.defines.push_back("KERNEL_LINEAR=1");
        if (k == 1) {
            // Level 1 stores itself with the composite's tent blur applied, 2x2 texels per
            // invocation (bloom_up.comp's up_tent_block): the full-resolution composite is
            // then a bilinear step.
            p.defines.push_back("PRE_TENT=1");
            p.tile_x = p.tile_y = 16;
        } else if (!linear) {
            p.defines.push_back("BLOCK=1"); // 2x2 texels per invocation (up_block)
            p.tile_x = p.tile_y = 16;
        }
        ctx.compute("up" + std::to_string(k), std::move(p));
        acc = next;
    }

    return acc;
}

} // namespace

// The pyramid: output = blend(input, intensity * sum_k w_k * up^k(down^k(threshold(input)))),
// level_weights[k-1] = w_k for k = 1, 2, ... Levels the image is too small for add their
// weight to the coarsest level it allows (with none, that is the thresholded input itself),
// so the added energy is always intensity * sum(w) * the thresholded energy.
ResourceId bloom_build_pyramid(BuildContext& ctx, std::vector<double> weights, double intensity,
                               int blend) {
    const ResourceId in = ctx.input("color");
    const graph::Extent e = ctx.extent(in);
    const Size2 full{e.width, e.height};
    const int max_levels = std::max(halvings(full.w), halvings(full.h));
    const int requested = int(weights.size());
    const int allowed = std::min(requested, max_levels);
    double total = 0, folded = 0;
    for (int k = 0; k < requested; ++k) {
        total += weights[size_t(k)];
        if (k >= allowed) folded += weights[size_t(k)];
    }
    weights.resize(size_t(allowed));
    if (allowed > 0) weights.back() += folded;
    if (total <= 0 || intensity <= 0) return in; // nothing to add
    if (allowed == 0) return bloom_build_gaussian(ctx, 0.0, intensity * total, blend, false);
    int levels = allowed; // the finest level from which every coarser weight is zero
    while (weights[size_t(levels - 1)] <= 0)
        --levels;

    const Axis ax = plan_axis(full.w, levels), ay = plan_axis(full.h, levels);
    std::vector<Size2> size(size_t(levels) + 1);
    size[0] = full;
    for (int k = 1; k <= levels; ++k)
        size[size_t(k)] = {ax.domain >> std::min(k, ax.halvings),
                           ay.domain >> std::min(k, ay.halvings)};

    const Pyramid py{levels, ax, ay, size, weights};
    const std::vector<ResourceId> down = add_downsamples(ctx, py);
    // suffix[k] = S_k = sum of w_j for j >= k; the level-k image holds the S_k-weighted mean.
    std::vector<double> suffix(size_t(levels) + 2, 0.0);
    for (int k = levels; k >= 1; --k)
        suffix[size_t(k)] = suffix[size_t(k + 1)] + weights[size_t(k - 1)];
    const ResourceId acc = add_upsamples(ctx, py, down, suffix);
    const bool linear = linear_kernel(ctx.params);

    const ResourceId out = ctx.image_like("color", in);
    UpPush push{};
    push.low_size[0] = int32_t(size[1].w);
    push.low_size[1] = int32_t(size[1].h);
    push.size[0] = int32_t(full.w);
    push.size[1] = int32_t(full.h);
    push.domain[0] = int32_t(ax.domain);
    push.domain[1] = int32_t(ay.domain);
    push.b = float(intensity * suffix[1]);
    // Low texels one frame pixel reaches per axis: the tent's 4, or 5 through the stretch;
    // from a pre-blurred level 1 (an up pass ran) the bilinear step's 2, or 3.
    const bool pre_tent = levels >= 2;
    const int reach = pre_tent ? 2 : 4;
    std::vector<std::string> defines = {
        "COMPOSITE=1", "BLEND=" + std::to_string(blend),
        "SPAN_X=" + std::to_string(full.w == ax.domain ? reach : reach + 1),
        "SPAN_Y=" + std::to_string(full.h == ay.domain ? reach : reach + 1)};
    if (pre_tent) defines.push_back("PRE_TENT=1");
    if (linear) defines.push_back("KERNEL_LINEAR=1");
    ctx.compute("composite", {.shader = "bloom_up.comp",
                              .defines = std::move(defines),
                              .uses = {read_use("low", acc, linear),
                                       {"other", in, graph::Usage::StorageRead},
                                       {"dst", out, graph::Usage::StorageWrite}},
                              .push = graph::push_bytes(push),
                              .push_members = up_push_members(),
                              .cover = out,
                              // Each invocation composites 2x2 pixels (bloom_up.comp's
                              // light_block).
                              .tile_x = 16,
                              .tile_y = 16});
    return out;
}

// The prefilter and kernel parameters bloom and glow share.
std::vector<ParamSpec> bloom_common_params(double threshold_default, double intensity_default) {
    return {
        number("threshold", threshold_default, {0, 65504}, "",
               "light above this (linear, after exposure) blooms; the lecture subtracts 1"),
        number("knee", 0.0, {0, 65504}, "",
               "soft knee width around the threshold (quadratic blend from threshold-knee to "
               "threshold+knee); 0 = hard: max(x - threshold, 0)"),
        choice("threshold_mode", "channel",
               {{"channel", "THRESHOLD_MODE=0"}, {"brightness", "THRESHOLD_MODE=1"}},
               "channel: per colour channel (the lecture); brightness: on the brightest channel, "
               "scaling the colour (keeps the hue)"),
        number("intensity", intensity_default, {0, 1000}, "",
               "scale of the added light: the added energy is intensity x the energy above the "
               "threshold (glow: x the sum of the level weights)"),
        flag("karis", true,
             "pyramid: Karis average (1/(1+luma) weights) on the first downsample, against "
             "fireflies (changes the energy of isolated bright pixels by design)"),
        choice(
            "kernel", "load", {{"load", ""}, {"linear", ""}},
            "load: one imageLoad per texel weight (fastest on lavapipe, exact); linear: bilinear "
            "texture() taps (the published pyramid taps, paired Gaussian taps; cheaper on GPUs)"),
    };
}

NodeType bloom_node() {
    NodeType t;
    t.name = "bloom";
    t.doc = "HDR bloom: threshold, blur, add. gaussian: the lecture's exact separable "
            "Gaussian; pyramid: Jimenez 2014 13-tap / tent pyramid.";
    t.inputs = {{"color", "linear HDR colour (after exposure)"}};
    t.outputs = {{"color", "the input plus its bloom"}};
    t.params = {
        choice("method", "pyramid", {{"gaussian", ""}, {"pyramid", ""}, {"naive_2d", ""}},
               "gaussian: threshold + exact separable Gaussian + add (the lecture); pyramid: "
               "13-tap downsample (Karis average first) / 3x3 tent upsample (Jimenez 2014); "
               "naive_2d: the same Gaussian as one (2r+1)^2-tap 2D gather (radius_px <= 16), the "
               "benchmark's baseline"),
        number("radius_px", 8.0, {0, 128}, "px",
               "gaussian, naive_2d: the standard deviation sigma in pixels at full resolution "
               "(truncated at 4 sigma); 0 = no blur"),
        integer(
            "levels", 6, {1, 16}, "",
            "pyramid: depth (level k is 1/2^k resolution; clamped to what the image allows); "
            "level k's PSF has sigma^2 ~ 1.5 (4^k - 1) px^2, the bloom is the mean of the levels"),
    };
    for (ParamSpec& p : bloom_common_params(1.0, 1.0))
        t.params.push_back(std::move(p));
    t.build = [](BuildContext& ctx) {
        const double intensity = ctx.params.number("intensity");
        if (ctx.params.text("method") != "pyramid") {
            ctx.outputs["color"] =
                bloom_build_gaussian(ctx, ctx.params.number("radius_px"), intensity, 0,
                                     ctx.params.text("method") == "naive_2d");
            return;
        }
        // Equal weights over the levels the image allows.
        const graph::Extent e = ctx.extent(ctx.input("color"));
        const Size2 full{e.width, e.height};
        const int levels = std::max(1, std::min(ctx.params.integer("levels"),
                                                std::max(halvings(full.w), halvings(full.h))));
        ctx.outputs["color"] = bloom_build_pyramid(
            ctx, std::vector<double>(size_t(levels), 1.0 / levels), intensity, 0);
    };
    return t;
}

} // namespace ag::nodes
