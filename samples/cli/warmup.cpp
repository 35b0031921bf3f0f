#include "samples/cli/warmup.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace ag::cli {

namespace {

constexpr double kHalfCode = 0.5 / 255.0;

int64_t frames_to_decay(double per_frame_factor, double from, double to) {
    if (from <= to || per_frame_factor <= 0) return 0;
    if (per_frame_factor >= 1) return -1; // never: speed 0 freezes the history
    return int64_t(std::ceil(std::log(to / from) / std::log(per_frame_factor) - 1e-9));
}

} // namespace

WarmUp warm_up_frames(const config::GraphConfig& config, double dt_s) {
    WarmUp w;
    auto add = [&](int64_t k, const std::string& why) {
        std::ostringstream o;
        o.precision(4);
        if (k < 0) {
            o << why << ": never settles (adaptation speed 0), warm-up from the range start";
            k = int64_t(1) << 40;
        } else {
            o << why << ": " << k << (k == 1 ? " frame" : " frames");
        }
        w.frames = std::max(w.frames, k);
        w.reasons.push_back(o.str());
    };
    for (const config::NodeDesc& n : config.nodes) {
        if (!n.enabled) continue;
        std::ostringstream why;
        why.precision(4);
        if (n.type == "trail") {
            const double alpha = n.params.value("alpha", 0.25);
            const double a = 1.0 - std::pow(1.0 - alpha, 60.0 * dt_s);
            why << "trail '" << n.id << "' (alpha " << alpha << ", " << a
                << " per frame) decays from an HDR gap of " << int64_t(kTrailGap)
                << " below half a code after the graph's tail";
            add(frames_to_decay(1.0 - a, kTrailGap, kHalfCode / kTailGain), why.str());
        } else if (n.type == "taa") {
            const double feedback = n.params.value("feedback", 0.12);
            why << "taa '" << n.id << "' (feedback " << feedback
                << " per frame) converges from a history gap of 1 in its weighted space below "
                   "half a code after the graph's tail";
            add(frames_to_decay(1.0 - feedback, 1.0, kHalfCode / kTailGain), why.str());
        } else if (n.type == "exposure") {
            const std::string mode = n.params.value("mode", std::string("fixed"));
            const std::string adaptation = n.params.value("adaptation", std::string("progressive"));
            if (mode == "fixed" || adaptation != "progressive") continue;
            const double speed =
                std::min(n.params.value("speed_up", 2.0), n.params.value("speed_down", 1.0));
            why << "exposure '" << n.id << "' (adaptation " << speed << " halvings/s) closes a "
                << kExposureGapEv << " EV gap to half a code";
            add(frames_to_decay(std::exp2(-dt_s * speed), kExposureGapEv,
                                std::log2(1.0 + kHalfCode)),
                why.str());
        }
    }
    return w;
}

} // namespace ag::cli
