#include "engine/io/exr_layers.h"

#include "engine/base/echo.h"
#include "engine/base/error.h"

#include <algorithm>
#include <cmath>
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

namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() &&
           s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The convention of a pair of channel names, by their suffixes (Blender's and Nuke's).
MotionChannels convention_of(const std::string& x, const std::string& y) {
    if (ends_with(x, ".Vector.X") && ends_with(y, ".Vector.Y"))
        return {x, y, 1, -1, x + "," + y + " (Blender Vector pass: y flipped)"};
    if (x == "backward.u" && y == "backward.v")
        return {x, y, 1, -1, "backward.u,backward.v (Nuke: y flipped)"};
    if (x == "forward.u" && y == "forward.v")
        return {x, y, -1, 1,
                "forward.u,forward.v (Nuke, towards the next frame: negated and y flipped, "
                "a constant-velocity guess)"};
    return {x, y, 1, 1, x + "," + y + " (as given: pixels to the previous frame, y down)"};
}

} // namespace

std::optional<MotionChannels> find_motion_channels(const std::vector<std::string>& names,
                                                   const std::vector<std::string>& chosen) {
    if (!chosen.empty()) {
        if (chosen.size() != 2)
            fail_config("--channels: motion takes 2 channel names (x, y), got " +
                        std::to_string(chosen.size()));
        return convention_of(chosen[0], chosen[1]);
    }
    const std::set<std::string> have(names.begin(), names.end());
    for (const std::string& n : have) // in name order: the first layer's pass
        if (ends_with(n, ".Vector.X")) {
            const std::string y = n.substr(0, n.size() - 1) + "Y";
            if (have.count(y)) return convention_of(n, y);
        }
    for (const char* side : {"backward", "forward"}) {
        const std::string u = std::string(side) + ".u", v = std::string(side) + ".v";
        if (have.count(u) && have.count(v)) return convention_of(u, v);
    }
    return std::nullopt;
}

Image motion_image(const ExrFrame& frame, const std::string& path, const MotionChannels& m) {
    Image out(frame.width, frame.height, 4, 0.0f);
    const size_t n = out.pixel_count();
    for (int c = 0; c < 2; ++c) {
        const std::string& name = c == 0 ? m.x : m.y;
        const float scale = c == 0 ? m.sx : m.sy;
        auto it = frame.channels.find(name);
        if (it == frame.channels.end() || it->second.size() != n)
            fail_input(path + ": motion channel '" + config::echo(name) + "' is not in the file");
        for (size_t i = 0; i < n; ++i) {
            const float v = it->second[i];
            if (!std::isfinite(v))
                fail_input(path + ": motion channel '" + config::echo(name) + "' holds " +
                           (std::isnan(v) ? "NaN" : "Inf") + " at pixel (" +
                           std::to_string(i % frame.width) + ", " +
                           std::to_string(i / frame.width) +
                           "); motion must be finite (it moves history)");
            out.data[i * 4 + size_t(c)] = scale * v;
        }
    }
    for (size_t i = 0; i < n; ++i)
        out.data[i * 4 + 3] = 1.0f;
    return out;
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
