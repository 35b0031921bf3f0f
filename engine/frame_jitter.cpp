#include "engine/frame_jitter.h"

#include "engine/nodes/jitter.h"

namespace ag {

bool wants_jitter(const config::GraphConfig& config) {
    for (const config::NodeDesc& n : config.nodes) {
        const auto j = n.params.find("jitter");
        if (n.enabled && j != n.params.end() && j->is_boolean() && j->get<bool>()) return true;
    }
    return false;
}

std::array<float, 2> frame_jitter(const config::GraphConfig& config, const config::SceneInfo& scene,
                                  std::array<float, 2> host, uint64_t frame_count) {
    if (host[0] != 0.0f || host[1] != 0.0f) return host;
    if (scene.scene && wants_jitter(config)) return nodes::jitter_for_frame(frame_count);
    return host;
}

} // namespace ag
