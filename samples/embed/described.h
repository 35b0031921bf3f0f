#pragma once
// A host image (samples/embed/host.h) as afterglow's record() is told of it: every field
// that Vulkan cannot be asked afterwards, as the host created the image.
#include "engine/graph/executor.h"
#include "host.h"

namespace host {

inline ag::graph::HostImage described(const Image& i) {
    return {i.image, i.view, i.format, {i.width, i.height}, i.usage};
}

} // namespace host
