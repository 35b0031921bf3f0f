#include "samples/viewer/error_view.h"

#include "engine/base/echo.h"
#include "engine/base/error.h"
#include "engine/config/cli_values.h"
#include "engine/io/exr.h"
#include "engine/io/png.h"
#include "engine/metrics/colour.h"
#include "engine/metrics/flip.h"

#include <algorithm>
#include <cmath>

namespace viewer {

namespace {
// FLIP's working set is ~120 bytes a pixel: the limit `afterglow compare` has.
constexpr size_t kMaxPixels = size_t(1) << 24;

// A heat ramp (black, red, yellow, white over [0, 1]): three linear segments, enough to
// read the size of an error at a glance.
std::array<uint8_t, 3> heat(float t) {
    t = std::clamp(t, 0.0f, 1.0f) * 3.0f;
    const float r = std::min(t, 1.0f), g = std::clamp(t - 1.0f, 0.0f, 1.0f),
                b = std::clamp(t - 2.0f, 0.0f, 1.0f);
    return {uint8_t(std::lround(r * 255)), uint8_t(std::lround(g * 255)),
            uint8_t(std::lround(b * 255))};
}
} // namespace

Reference load_reference(const std::string& path) {
    Reference r;
    r.path = path;
    const std::string ext = ag::config::lower_extension(path);
    if (ext == ".png") {
        r.image = ag::read_png(path);
    } else if (ext == ".exr") {
        r.image = ag::map_exr_channels(ag::read_exr(path, {}), path).color;
        r.encoding = ag::metrics::Encoding::Linear;
        for (size_t i = 0; i < r.image.data.size(); ++i)
            if (!std::isfinite(r.image.data[i]))
                ag::fail_input("--reference " + ag::config::echo(path) + ": pixel (" +
                               std::to_string(i / r.image.channels % r.image.width) + ", " +
                               std::to_string(i / r.image.channels / r.image.width) +
                               ") holds NaN or infinity");
    } else {
        ag::fail_config("--reference " + ag::config::echo(path) + ": expected a .png or .exr file");
    }
    if (r.image.pixel_count() > kMaxPixels)
        ag::fail_input("--reference " + ag::config::echo(path) + ": over 2^24 pixels");
    return r;
}

ErrorMeasure measure_error(const Reference& ref, const ag::Image& frame) {
    ErrorMeasure m;
    m.width = frame.width;
    m.height = frame.height;
    // The 8-bit codes `afterglow run` writes: round(clamp(v, 0, 1) * 255).
    ag::Image codes(frame.width, frame.height, 3);
    for (size_t i = 0; i < frame.pixel_count(); ++i)
        for (size_t c = 0; c < 3; ++c) {
            const float v = frame.data[i * frame.channels + c];
            codes.data[i * 3 + c] =
                float(std::lround(std::clamp(std::isnan(v) ? 0.0f : v, 0.0f, 1.0f) * 255)) / 255;
        }
    const ag::metrics::Comparison c = ag::metrics::compare(
        ref.image, ref.encoding, codes, ag::metrics::Encoding::Display, ag::metrics::default_ppd());
    m.linear = c.linear;
    m.flip_mean = c.flip.mean;
    m.rmse = c.rmse;
    m.heat_rgba.resize(frame.pixel_count() * 4, 255);
    m.difference_rgba.resize(frame.pixel_count() * 4, 255);
    const bool linear_ref = ref.encoding == ag::metrics::Encoding::Linear;
    for (size_t i = 0; i < frame.pixel_count(); ++i) {
        const std::array<uint8_t, 3> h = heat(c.flip_map[i]);
        std::copy(h.begin(), h.end(), &m.heat_rgba[i * 4]);
        // |frame - reference| in display values, x4 so that a few codes show.
        for (size_t k = 0; k < 3; ++k) {
            const double r = ref.image.data[i * ref.image.channels + k];
            const double d =
                std::fabs(codes.data[i * 3 + k] -
                          (linear_ref ? ag::metrics::linear_to_srgb(std::clamp(r, 0.0, 1.0)) : r));
            m.difference_rgba[i * 4 + k] = uint8_t(std::lround(std::min(1.0, 4 * d) * 255));
        }
    }
    return m;
}

} // namespace viewer
