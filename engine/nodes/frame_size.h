#pragma once
// A node whose history is the frame's size (BuildContext::history_image) needs its image at
// that size: otherwise one config error naming the pass, its type and both sizes.
#include "engine/base/error.h"
#include "engine/nodes/node.h"

#include <string>

namespace ag::nodes {

// `why` closes the message, e.g. "the history is the frame's size".
inline void require_frame_size(const BuildContext& ctx, graph::ResourceId image,
                               const std::string& why) {
    const graph::Extent e = ctx.extent(image);
    if (e.width == ctx.width && e.height == ctx.height) return;
    const auto size = [](uint32_t w, uint32_t h) {
        return std::to_string(w) + "x" + std::to_string(h);
    };
    fail_config("pass '" + ctx.id + "' (" + (ctx.type ? ctx.type->name : "?") +
                "): the colour is " + size(e.width, e.height) + ", the frame " +
                size(ctx.width, ctx.height) + " (" + why + ")");
}

} // namespace ag::nodes
