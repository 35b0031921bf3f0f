#include "engine/io/exr_layers.h"

#include "engine/base/error.h"

#include <algorithm>
#include <set>

namespace ag {

namespace {

const std::vector<std::string>& channel_names(uint32_t channels) {
    static const std::vector<std::string> y = {"Y"}, rgb = {"R", "G", "B"},
                                          rgba = {"R", "G", "B", "A"};
    return channels == 1 ? y : channels == 3 ? rgb : rgba;
}

} // namespace

void write_exr_layers(const std::string& path, const std::vector<ExrLayer>& layers, bool half) {
    if (layers.empty()) fail_config(path + ": no layers to write");
    std::map<std::string, std::vector<float>> channels;
    std::set<std::string> names;
    const uint32_t w = layers.front().image.width, h = layers.front().image.height;
    for (const ExrLayer& l : layers) {
        const Image& img = l.image;
        if (l.name.empty() || l.name.find('.') != std::string::npos || !names.insert(l.name).second)
            fail_config(path + ": layer name '" + l.name + "' is empty, holds '.' or repeats");
        if (img.width != w || img.height != h)
            fail_config(path + ": layer '" + l.name + "' is " + std::to_string(img.width) + "x" +
                        std::to_string(img.height) + ", layer '" + layers.front().name + "' is " +
                        std::to_string(w) + "x" + std::to_string(h) +
                        ": one EXR holds layers of one size (write them to separate files)");
        if (img.channels != 1 && img.channels != 3 && img.channels != 4)
            fail_config(path + ": layer '" + l.name + "' has " + std::to_string(img.channels) +
                        " channels (1, 3 or 4 can be written)");
        const auto& cn = channel_names(img.channels);
        for (uint32_t c = 0; c < img.channels; ++c) {
            std::vector<float>& dst = channels[l.name + "." + cn[c]];
            dst.resize(img.pixel_count());
            for (size_t i = 0; i < img.pixel_count(); ++i)
                dst[i] = img.data[i * img.channels + c];
        }
    }
    write_exr_channels(path, w, h, channels, half);
}

std::map<std::string, Image> exr_layers(const ExrFrame& frame) {
    std::map<std::string, std::vector<std::string>> by_layer; // layer → channel suffixes
    for (const std::string& n : frame.channel_names) {
        const size_t dot = n.rfind('.');
        if (dot == std::string::npos || dot == 0) continue;
        by_layer[n.substr(0, dot)].push_back(n.substr(dot + 1));
    }
    std::map<std::string, Image> out;
    for (auto& [layer, suffixes] : by_layer) {
        std::vector<std::string> order;
        for (const char* c : {"R", "G", "B", "A", "Y"})
            if (std::find(suffixes.begin(), suffixes.end(), c) != suffixes.end())
                order.push_back(c);
        if (order.empty()) continue;
        Image img(frame.width, frame.height, uint32_t(order.size()));
        for (uint32_t c = 0; c < img.channels; ++c) {
            const std::vector<float>& src = frame.channels.at(layer + "." + order[c]);
            for (size_t i = 0; i < img.pixel_count(); ++i)
                img.data[i * img.channels + c] = src[i];
        }
        out.emplace(layer, std::move(img));
    }
    return out;
}

} // namespace ag
