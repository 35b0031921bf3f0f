// exposure: scales linear HDR colour before bloom and tone mapping (the lecture's order:
// "exposure control happens before the calculation of HDR bloom").
//
// fixed: one pointwise pass with the scale as a push constant.
// auto_histogram: clear → 256-bin log2-luminance histogram (atomics) → percentile-window
//   mean → EV100 → scale (a 16-byte buffer) → apply. All on the GPU, in the same frame.
// auto_average: partial sums of ln(delta + L) → log-average → EV100 → scale → apply.
#include "passes/exposure.h"
#include "engine/base/error.h"
#include "engine/nodes/node.h"

#include <cmath>
#include <sstream>

namespace ag::nodes {

// Temporal adaptation (see ag_adapt_ev in shaders/exposure_reduce.comp, which mirrors it):
// one frame of length dt_s moves `current_ev` towards `target_ev` by 1 - 2^(-dt_s * speed),
// speed_up when the target is above the current value, speed_down otherwise (halvings of
// the gap per second). Applying it over dt/2 twice equals once over dt: frame-rate
// independent. The adapted value is a history buffer; the first frame starts converged.
double exposure_adapt_ev(double current_ev, double target_ev, double dt_s, double speed_up,
                         double speed_down) {
    const double speed = target_ev > current_ev ? speed_up : speed_down;
    return current_ev + (target_ev - current_ev) * (1.0 - std::exp2(-dt_s * speed));
}

namespace {

// Workgroups of 256 that stride over the image for metering: enough to fill a large GPU,
// few enough that the per-group flush (256 atomics or one partial) costs nothing.
constexpr uint32_t kMeterGroups = 256;
constexpr uint32_t kBins = 256;

struct HistogramPush {
    float min_log2, bins_per_stop, centre_weight;
};
struct AveragePush {
    float delta, centre_weight;
};
struct ReducePush {
    float min_log2, bin_width, low, high, log2_key, min_ev, max_ev;
    uint32_t partial_count;
    float speed_up, speed_down; // adaptation: halvings of the gap per second
};
// The shaders' push blocks, member by member (checked against their SPIR-V).
std::vector<graph::PushMember> histogram_push_members() {
    return {AG_PUSH_MEMBER(HistogramPush, min_log2), AG_PUSH_MEMBER(HistogramPush, bins_per_stop),
            AG_PUSH_MEMBER(HistogramPush, centre_weight)};
}
std::vector<graph::PushMember> average_push_members() {
    return {AG_PUSH_MEMBER(AveragePush, delta), AG_PUSH_MEMBER(AveragePush, centre_weight)};
}
std::vector<graph::PushMember> reduce_push_members() {
    return {AG_PUSH_MEMBER(ReducePush, min_log2), AG_PUSH_MEMBER(ReducePush, bin_width),
            AG_PUSH_MEMBER(ReducePush, low),      AG_PUSH_MEMBER(ReducePush, high),
            AG_PUSH_MEMBER(ReducePush, log2_key), AG_PUSH_MEMBER(ReducePush, min_ev),
            AG_PUSH_MEMBER(ReducePush, max_ev),   AG_PUSH_MEMBER(ReducePush, partial_count),
            AG_PUSH_MEMBER(ReducePush, speed_up), AG_PUSH_MEMBER(ReducePush, speed_down)};
}

std::string num(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

// The automatic modes' meter: the passes that measure `src` (a histogram, or per-group
// log sums) and reduce them into the 16-byte result the apply step reads.
graph::ResourceId add_meter(BuildContext& ctx, graph::ResourceId src) {
    const Params& p = ctx.params;
    const std::string mode = p.text("mode");
    auto fail = [&](const std::string& what) {
        fail_config("pass '" + ctx.id + "' (exposure): " + what);
    };
    const double lo_ev = p.number("histogram_min_ev"), hi_ev = p.number("histogram_max_ev");
    const double low = p.number("low_percent"), high = p.number("high_percent");
    if (mode == "auto_histogram" && !(lo_ev < hi_ev))
        fail("histogram_min_ev (" + num(lo_ev) + ") must be below histogram_max_ev (" + num(hi_ev) +
             ")");
    if (mode == "auto_histogram" && !(low < high))
        fail("low_percent (" + num(low) + ") must be below high_percent (" + num(high) + ")");
    if (!(p.number("min_ev") <= p.number("max_ev")))
        fail("min_ev (" + num(p.number("min_ev")) + ") must not exceed max_ev (" +
             num(p.number("max_ev")) + ")");
    const float centre = float(p.number("centre_weight"));

    ReducePush reduce{};
    reduce.min_log2 = float(lo_ev);
    reduce.bin_width = float((hi_ev - lo_ev) / kBins);
    reduce.low = float(low / 100.0);
    reduce.high = float(high / 100.0);
    reduce.log2_key = float(std::log2(p.number("key")) + p.number("compensation_ev"));
    reduce.min_ev = float(p.number("min_ev"));
    reduce.max_ev = float(p.number("max_ev"));
    reduce.partial_count = kMeterGroups;

    PassSpec meter{.shader = "exposure_reduce.comp"};
    const graph::ResourceId result = ctx.graph.create_buffer(ctx.id + ".exposure", 16);
    if (mode == "auto_histogram") {
        const graph::ResourceId hist = ctx.graph.create_buffer(ctx.id + ".histogram", kBins * 4);
        ctx.compute("clear", {.shader = "exposure_clear.comp",
                              .uses = {{"histogram", hist, graph::Usage::BufferWrite}}});
        ctx.compute("histogram", {.shader = "exposure_histogram.comp",
                                  .uses = {{"src", src, graph::Usage::StorageRead},
                                           {"histogram", hist, graph::Usage::BufferReadWrite}},
                                  .push = graph::push_bytes(HistogramPush{
                                      float(lo_ev), float(kBins / (hi_ev - lo_ev)), centre}),
                                  .push_members = histogram_push_members(),
                                  .groups = {kMeterGroups, 1, 1}});
        meter.defines = {"HISTOGRAM"};
        meter.uses = {{"histogram", hist, graph::Usage::BufferRead},
                      {"result", result, graph::Usage::BufferWrite}};
    } else {
        const graph::ResourceId partials =
            ctx.graph.create_buffer(ctx.id + ".partials", kMeterGroups * 8);
        ctx.compute("average",
                    {.shader = "exposure_average.comp",
                     .uses = {{"src", src, graph::Usage::StorageRead},
                              {"partials", partials, graph::Usage::BufferWrite}},
                     .push = graph::push_bytes(AveragePush{float(p.number("delta")), centre}),
                     .push_members = average_push_members(),
                     .groups = {kMeterGroups, 1, 1}});
        meter.uses = {{"partials", partials, graph::Usage::BufferRead},
                      {"result", result, graph::Usage::BufferWrite}};
    }
    if (p.text("adaptation") == "progressive") {
        // The adapted EV100 is the node's state: read last frame's, write this frame's.
        reduce.speed_up = float(p.number("speed_up"));
        reduce.speed_down = float(p.number("speed_down"));
        auto [prev, next] = ctx.history_buffer("adapted_ev", 16);
        meter.defines.push_back("ADAPT");
        meter.uses.push_back({"prev", prev, graph::Usage::BufferRead});
        meter.uses.push_back({"next", next, graph::Usage::BufferWrite});
        meter.uses.push_back({kFrameVariable, ctx.frame_constants(), graph::Usage::BufferRead});
    }
    meter.push_members = reduce_push_members();
    meter.push = graph::push_bytes(reduce);
    ctx.compute("meter", std::move(meter));
    return result;
}

void build_exposure(BuildContext& ctx) {
    const Params& p = ctx.params;
    const graph::ResourceId src = ctx.input("color");
    if (p.text("mode") == "fixed") {
        double scale = std::exp2(p.number("compensation_ev"));
        if (p.has("ev100")) scale /= 1.2 * std::exp2(p.number("ev100"));
        const float s = float(scale);
        ctx.outputs["color"] = ctx.pointwise("exposure_apply.comp", src, {}, graph::push_bytes(s),
                                             graph::Format::RGBA16F, "exposure");
        return;
    }
    const graph::ResourceId result = add_meter(ctx, src);
    const graph::ResourceId out = ctx.image_like("color", src);
    ctx.compute("", {.shader = "exposure_apply.comp",
                     .defines = {"AUTO"},
                     .uses = {{graph::kPointwiseIn, src, graph::Usage::StorageRead},
                              {graph::kPointwiseOut, out, graph::Usage::StorageWrite},
                              {"result", result, graph::Usage::Uniform}},
                     .push = graph::push_bytes(1.0f), // unused: the scale is in `result`
                     .cover = out,
                     .pointwise = "exposure"}); // the apply step fuses with what follows
    ctx.outputs["color"] = out;
}

} // namespace

NodeType exposure_node() {
    NodeType t;
    t.name = "exposure";
    t.doc = "Exposure control: a fixed camera exposure (EV100) plus compensation in stops, or "
            "automatic metering from a log2-luminance histogram (percentile window) or the "
            "log-average luminance, computed on the GPU in the same frame.";
    t.inputs = {{"color", "linear HDR colour"}};
    t.outputs = {{"color", "exposed linear HDR colour"}};
    t.params = {
        choice("mode", "fixed", {{"fixed", ""}, {"auto_histogram", ""}, {"auto_average", ""}},
               "fixed: ev100 and compensation_ev; auto_histogram: meter the mean of a percentile "
               "window of the log2-luminance histogram; auto_average: meter the log-average "
               "exp(mean(ln(delta + L)))"),
        number("compensation_ev", 0.0, {-20, 20}, "EV",
               "stops added to the exposure in every mode; 0 = no change in fixed mode"),
        number("ev100", nullptr, {-10, 30}, "EV",
               "fixed: camera exposure value at ISO 100; scale 1/(1.2*2^ev100) (Lagarde & de "
               "Rousiers 2014); absent = scale 1"),
        number("key", 0.18, {1e-3, 10}, "",
               "auto: the linear value the metered luminance is mapped to (0.18 = middle grey)"),
        number(
            "low_percent", 50.0, {0, 100}, "%",
            "auto_histogram: the darkest part of the (weighted) pixel count left out of the mean"),
        number("high_percent", 95.0, {0, 100}, "%",
               "auto_histogram: the percentile above which pixels are left out (highlights)"),
        number("histogram_min_ev", -10.0, {-30, 30}, "EV",
               "auto_histogram: log2 luminance of the histogram's lowest bin edge; darker pixels "
               "(and black) count in the lowest bin"),
        number(
            "histogram_max_ev", 10.0, {-30, 30}, "EV",
            "auto_histogram: log2 luminance of the highest bin edge; brighter pixels count in the "
            "highest bin (256 bins in between)"),
        number("centre_weight", 0.0, {0, 1}, "",
               "auto: centre-weighted metering, weight 1 - centre_weight * r^2 with r = 0 at the "
               "centre and 1 at the corners; 0 = every pixel alike"),
        number("min_ev", -6.0, {-20, 30}, "EV",
               "auto: lowest EV100 the meter may choose (how far a dark frame is brightened)"),
        number("max_ev", 18.0, {-20, 30}, "EV", "auto: highest EV100 the meter may choose"),
        number("delta", 1e-4, {1e-8, 1}, "",
               "auto_average: added to the luminance before the logarithm, so black pixels give "
               "ln(delta), not ln(0) (Reinhard et al. 2002)"),
        choice("adaptation", "progressive", {{"progressive", ""}, {"fixed", ""}},
               "auto modes: progressive moves the exposure towards the metered one over frames "
               "(eye adaptation, frame-rate independent; the first frame starts converged); fixed "
               "uses each frame's metered value at once"),
        number("speed_up", 2.0, {0, 1000}, "1/s",
               "progressive: how fast the exposure follows a brighter scene, in halvings of the "
               "remaining gap per second (a frame of dt s moves 1 - 2^(-dt speed) of the way)"),
        number("speed_down", 1.0, {0, 1000}, "1/s", "progressive: the same for a darker scene"),
    };
    t.build = build_exposure;
    return t;
}

} // namespace ag::nodes
