#include "engine/vk/embedded_spirv.h"

#include <algorithm>

namespace ag::vk::embedded {

const Module* find(uint64_t key) {
    const std::span<const Module> table = modules();
    const auto it = std::lower_bound(table.begin(), table.end(), key,
                                     [](const Module& m, uint64_t k) { return m.key < k; });
    return it != table.end() && it->key == key ? &*it : nullptr;
}

} // namespace ag::vk::embedded
