// The CPU side of the executor: images and buffers into staging (converted to the resource's
// format), staging back into images, and the per-pass timestamps of the last frame.
#include "engine/base/error.h"
#include "engine/graph/executor_impl.h"
#include "engine/io/half.h"
#include "engine/vk/check.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace ag::graph {

void Executor::upload(const std::string& name, const Image& image) {
    const Graph& g = plan_.graph;
    const ResourceId r = g.find_resource(name);
    if (r == kNoResource || !g.resource(r).imported || g.resource(r).kind != ResourceKind::Image)
        fail_runtime("upload: '" + name + "' is not an imported image of the graph");
    if (impl_->sealed) fail_runtime("upload: the executor is sealed for recording");
    auto it = impl_->staging_in.find(r);
    if (it == impl_->staging_in.end()) return; // culled or a host image
    const Extent e = plan_.resources[r].extent;
    if (image.width != e.width || image.height != e.height)
        fail_runtime("upload: '" + name + "' is " + std::to_string(e.width) + "x" +
                     std::to_string(e.height) + " but the image is " + std::to_string(image.width) +
                     "x" + std::to_string(image.height));
    const Format f = g.resource(r).image.format;
    const uint32_t channels = format_channels(f);
    const size_t n = image.pixel_count();
    auto value = [&](size_t px, uint32_t c) -> float {
        if (c < image.channels) return image.data[px * image.channels + c];
        return c == 3 ? 1.0f : 0.0f; // missing alpha is opaque
    };
    auto* dst = static_cast<uint8_t*>(it->second.mem.mapped);
    for (size_t px = 0; px < n; ++px)
        for (uint32_t c = 0; c < channels; ++c) {
            const float v = value(px, c);
            switch (f) {
            case Format::RGBA32F:
            case Format::R32F:
            case Format::D32F:
                std::memcpy(dst + (px * channels + c) * 4, &v, 4);
                break;
            case Format::RGBA16F:
            case Format::R16F:
            case Format::RG16F: {
                const uint16_t h = float_to_half(v);
                std::memcpy(dst + (px * channels + c) * 2, &h, 2);
                break;
            }
            case Format::RGBA8:
                dst[px * 4 + c] = uint8_t(std::lround(std::min(1.0f, std::max(0.0f, v)) * 255.0f));
                break;
            case Format::RGB10A2: {
                // A2B10G10R10_UNORM_PACK32: R in bits 0-9, G 10-19, B 20-29, A 30-31.
                const uint32_t top = c == 3 ? 3u : 1023u;
                const uint32_t q = uint32_t(std::lround(std::min(1.0f, std::max(0.0f, v)) * top));
                uint32_t word;
                std::memcpy(&word, dst + px * 4, 4);
                word = (c == 0 ? 0u : word) | q << (10 * c);
                std::memcpy(dst + px * 4, &word, 4);
                break;
            }
            }
        }
}

void Executor::upload_buffer(const std::string& name, const void* data, size_t bytes) {
    const ResourceId r = plan_.graph.find_resource(name);
    if (r == kNoResource || !plan_.graph.resource(r).imported ||
        plan_.graph.resource(r).kind != ResourceKind::Buffer)
        fail_runtime("upload: '" + name + "' is not an imported buffer of the graph");
    if (impl_->sealed) fail_runtime("upload: the executor is sealed for recording");
    auto it = impl_->staging_in.find(r);
    if (it == impl_->staging_in.end()) return;
    if (bytes > it->second.bytes) fail_runtime("upload: too many bytes for '" + name + "'");
    std::memcpy(it->second.mem.mapped, data, bytes);
}

void Executor::read_timings() {
    // The CPU path has waited for the frame: its queries are available.
    timings_.clear();
    frame_ms_ = 0;
    read_slot_timings(0, timings_, &frame_ms_);
}

bool Executor::read_slot_timings(uint32_t slot, std::vector<PassTiming>& out,
                                 double* frame_ms) const {
    const Impl& m = *impl_;
    const Graph& g = plan_.graph;
    if (!m.timestamps) return false;
    std::vector<uint64_t> ticks(plan_.steps.size() * 2);
    const VkResult r = vkGetQueryPoolResults(m.device, m.queries[slot], 0, uint32_t(ticks.size()),
                                             ticks.size() * sizeof(uint64_t), ticks.data(),
                                             sizeof(uint64_t), VK_QUERY_RESULT_64_BIT);
    if (r == VK_NOT_READY) return false;
    vk::check(r, "vkGetQueryPoolResults");
    const double period = ctx_.properties().limits.timestampPeriod;
    for (size_t i = 0; i < plan_.steps.size(); ++i)
        out.push_back({g.passes()[plan_.steps[i].pass].name,
                       double(ticks[2 * i + 1] - ticks[2 * i]) * period * 1e-6});
    if (frame_ms) *frame_ms = double(ticks.back() - ticks.front()) * period * 1e-6;
    return true;
}

std::vector<PassTiming> Executor::frame_timings(uint64_t frame) const {
    const Impl& m = *impl_;
    const uint32_t slot = uint32_t(frame % m.slots);
    std::vector<PassTiming> out;
    if (m.slot_frame[slot] != frame || !read_slot_timings(slot, out, nullptr)) return {};
    return out;
}

Image Executor::download(const std::string& name) const {
    const Graph& g = plan_.graph;
    const ResourceId r = g.find_resource(name);
    if (r == kNoResource || !impl_->staging_out.count(r) ||
        g.resource(r).kind != ResourceKind::Image)
        fail_runtime("download: '" + name + "' is not an exported image of the graph");
    const Format f = g.resource(r).image.format;
    const Extent e = plan_.resources[r].extent;
    const uint32_t channels = format_channels(f);
    Image out(e.width, e.height, channels);
    const auto* src = static_cast<const uint8_t*>(impl_->staging_out.at(r).mem.mapped);
    for (size_t i = 0; i < out.data.size(); ++i) {
        switch (f) {
        case Format::RGBA32F:
        case Format::R32F:
        case Format::D32F:
            std::memcpy(&out.data[i], src + i * 4, 4);
            break;
        case Format::RGBA16F:
        case Format::R16F:
        case Format::RG16F: {
            uint16_t h;
            std::memcpy(&h, src + i * 2, 2);
            out.data[i] = half_to_float(h);
            break;
        }
        case Format::RGBA8:
            out.data[i] = src[i] / 255.0f;
            break;
        case Format::RGB10A2: {
            uint32_t word;
            std::memcpy(&word, src + i / 4 * 4, 4);
            const uint32_t c = uint32_t(i % 4);
            out.data[i] =
                c == 3 ? float(word >> 30) / 3.0f : float(word >> (10 * c) & 1023u) / 1023.0f;
            break;
        }
        }
    }
    return out;
}

std::vector<uint8_t> Executor::download_buffer(const std::string& name) const {
    const ResourceId r = plan_.graph.find_resource(name);
    if (r == kNoResource || !impl_->staging_out.count(r) ||
        plan_.graph.resource(r).kind != ResourceKind::Buffer)
        fail_runtime("download: '" + name + "' is not an exported buffer of the graph");
    const auto& s = impl_->staging_out.at(r);
    const auto* p = static_cast<const uint8_t*>(s.mem.mapped);
    return std::vector<uint8_t>(p, p + s.bytes);
}

} // namespace ag::graph
