#include "samples/viewer/pixel_probe.h"

#include "engine/io/half.h"
#include "engine/metrics/colour.h"
#include "engine/nodes/node.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace viewer {

std::vector<ProbeTap> probe_taps(const ag::config::GraphConfig& c) {
    std::vector<ProbeTap> taps;
    for (const ag::config::NodeDesc& n : c.nodes) {
        const ag::nodes::NodeType* type = ag::nodes::builtin_nodes().find(n.type);
        // A bypassed node's "color" is its input's: the row above shows it.
        if (!n.enabled || !type) continue;
        if (std::none_of(type->outputs.begin(), type->outputs.end(),
                         [](const ag::nodes::SlotSpec& s) { return s.name == "color"; }))
            continue;
        const std::string ref = n.id + ".color";
        ProbeTap t{n.id, n.type, "probe_" + n.id};
        // A resource bound to two host images would need a copy: reuse the graph's output.
        for (const auto& [name, r] : c.outputs)
            if (r == ref) t.output = name;
        taps.push_back(t);
    }
    return taps;
}

ag::config::GraphConfig with_probe_outputs(const ag::config::GraphConfig& c,
                                           const std::vector<ProbeTap>& taps) {
    ag::config::GraphConfig out = c;
    for (const ProbeTap& t : taps)
        if (std::none_of(c.outputs.begin(), c.outputs.end(),
                         [&](const auto& o) { return o.first == t.output; }))
            out.outputs.emplace_back(t.output, t.node + ".color");
    return out;
}

uint32_t probe_texel_bytes(VkFormat format) {
    switch (format) {
    case VK_FORMAT_R32G32B32A32_SFLOAT:
        return 16;
    case VK_FORMAT_R16G16B16A16_SFLOAT:
        return 8;
    case VK_FORMAT_R8G8B8A8_UNORM:
    case VK_FORMAT_R8G8B8A8_SRGB:
    case VK_FORMAT_B8G8R8A8_UNORM:
    case VK_FORMAT_B8G8R8A8_SRGB:
        return 4;
    default:
        return 0;
    }
}

std::array<float, 4> decode_texel(VkFormat format, const uint8_t* b) {
    std::array<float, 4> v = {0, 0, 0, 1};
    switch (format) {
    case VK_FORMAT_R32G32B32A32_SFLOAT:
        std::memcpy(v.data(), b, 16);
        break;
    case VK_FORMAT_R16G16B16A16_SFLOAT:
        for (int c = 0; c < 4; ++c) {
            uint16_t h;
            std::memcpy(&h, b + 2 * c, 2);
            v[size_t(c)] = ag::half_to_float(h);
        }
        break;
    case VK_FORMAT_R8G8B8A8_UNORM:
    case VK_FORMAT_R8G8B8A8_SRGB:
    case VK_FORMAT_B8G8R8A8_UNORM:
    case VK_FORMAT_B8G8R8A8_SRGB: {
        const bool bgra = format == VK_FORMAT_B8G8R8A8_UNORM || format == VK_FORMAT_B8G8R8A8_SRGB;
        for (int c = 0; c < 4; ++c)
            v[size_t(c)] = float(b[bgra && c != 3 ? 2 - c : c]) / 255.0f;
        break;
    }
    default:
        break;
    }
    return v;
}

std::array<float, 3> ProbeSample::linear() const {
    std::array<float, 3> l;
    for (size_t c = 0; c < 3; ++c)
        l[c] = display_encoded() ? float(ag::metrics::srgb_to_linear(rgba[c])) : rgba[c];
    return l;
}

double ProbeSample::luminance() const {
    const std::array<float, 3> l = linear();
    return 0.2126 * l[0] + 0.7152 * l[1] + 0.0722 * l[2];
}

double ProbeSample::ev() const {
    const double y = luminance();
    return y > 0 ? std::log2(y / 0.18) : -INFINITY;
}

std::array<int, 3> ProbeSample::display_code() const {
    std::array<int, 3> code;
    for (size_t c = 0; c < 3; ++c) {
        // As `afterglow run` writes a PNG: round(clamp(v, 0, 1) * 255).
        const double d = display_encoded()
                             ? std::clamp(double(rgba[c]), 0.0, 1.0)
                             : ag::metrics::linear_to_srgb(std::clamp(double(rgba[c]), 0.0, 1.0));
        code[c] = int(std::lround(d * 255.0));
    }
    return code;
}

std::string ProbeSample::text() const {
    const std::array<float, 3> l = linear();
    const std::array<int, 3> code = display_code();
    char s[256];
    std::snprintf(
        s, sizeof s, "linear %.6g %.6g %.6g, luminance %.6g, EV %+.2f, display code %d %d %d",
        double(l[0]), double(l[1]), double(l[2]), luminance(), ev(), code[0], code[1], code[2]);
    return tap.node + " (" + tap.type + "): " + s +
           (display_encoded() ? " (display-encoded: linear is its sRGB decoding)" : "");
}

} // namespace viewer
