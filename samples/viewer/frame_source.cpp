#include "samples/viewer/frame_source.h"

#include <algorithm>
#include <cmath>

namespace viewer {

Pixels to_pixels(const ag::Image& image) {
    Pixels p;
    p.width = image.width;
    p.height = image.height;
    p.rgba.assign(size_t(image.width) * image.height * 4, 255);
    auto code = [](float v) {
        if (!(v == v)) return uint8_t(0); // NaN
        return uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
    };
    const uint32_t c = image.channels;
    for (size_t i = 0; i < image.pixel_count(); ++i) {
        const float* s = &image.data[i * c];
        uint8_t* d = &p.rgba[i * 4];
        for (uint32_t k = 0; k < 3; ++k)
            d[k] = code(s[c == 1 ? 0 : k]);
        if (c == 4) d[3] = code(s[3]);
    }
    return p;
}

Pixels produce_frame(ag::Pipeline& pipeline, const ag::FrameInputs& inputs) {
    pipeline.run(inputs);
    return to_pixels(pipeline.output(pipeline.outputs().front().first));
}

} // namespace viewer
