#pragma once
// The pixel probe: one pixel's value after each node of the graph. The probed pipeline is
// the graph with each enabled node's "color" output declared as an extra graph output
// (bound to a host image of the viewer's); after the frame, one texel of each is copied
// into a small host-visible buffer (a 1x1 vkCmdCopyImageToBuffer per node, never a frame
// readback) and read once that frame's fence has been waited on.
#include "engine/config/config.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>
#include <vulkan/vulkan.h>

namespace viewer {

// A probed node: its id and type, and the graph output its "color" is bound to (an extra
// "probe_<id>" output, or the graph's own output where the node already is one).
struct ProbeTap {
    std::string node, type, output;
};

// The taps of `c` (enabled nodes with a "color" output, in file order), and `c` with the
// extra outputs added (the saved config never has them).
std::vector<ProbeTap> probe_taps(const ag::config::GraphConfig& c);
ag::config::GraphConfig with_probe_outputs(const ag::config::GraphConfig& c,
                                           const std::vector<ProbeTap>& taps);

// Bytes one texel of `format` takes in the readback buffer (0: a format the probe does not
// read), and its value as RGBA floats (missing channels: 0, alpha 1).
uint32_t probe_texel_bytes(VkFormat format);
std::array<float, 4> decode_texel(VkFormat format, const uint8_t* bytes);

// What the overlay and --probe print for one tap.
struct ProbeSample {
    ProbeTap tap;
    VkFormat format = VK_FORMAT_UNDEFINED;
    std::array<float, 4> rgba = {0, 0, 0, 1};
    // gamma's output is display-encoded (its values are the PNG's codes / 255); every other
    // node's is linear light.
    bool display_encoded() const { return tap.type == "gamma"; }
    std::array<float, 3> linear() const;     // decoded from sRGB if display-encoded
    double luminance() const;                // Rec. 709 / sRGB Y of linear()
    double ev() const;                       // log2(Y / 0.18): stops from middle grey
    std::array<int, 3> display_code() const; // the 8-bit code: as is, or sRGB-encoded
    std::string text() const;                // one line: all of the above
};

} // namespace viewer
