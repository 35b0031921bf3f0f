#pragma once
// The error view (--reference ref.png|ref.exr): the graph's frame against a reference
// image with the metrics of `afterglow compare` (engine/metrics: FLIP, RMSE), shown as a
// number in the overlay and, in place of the frame, as a FLIP heat map or a difference
// image. The frame is the graph's display-encoded output taken as 8-bit codes exactly as
// `afterglow run` writes its PNG, so the numbers are `afterglow compare ref.png run.png`'s.
#include "engine/io/image.h"
#include "engine/metrics/compare.h"

#include <cstdint>
#include <string>
#include <vector>

namespace viewer {

enum class ErrorView { Image, Difference, Flip };

struct Reference {
    std::string path;
    ag::Image image; // 3 or 4 channels
    ag::metrics::Encoding encoding = ag::metrics::Encoding::Display;
};
// A PNG (display-encoded) or EXR (linear) reference, as `afterglow compare` reads one.
// Throws ag::Error (InputData: unreadable, not finite, over 2^24 pixels; Config: another
// extension) naming the file.
Reference load_reference(const std::string& path);

struct ErrorMeasure {
    uint32_t width = 0, height = 0;
    bool linear = false; // HDR-FLIP and linear RMSE (an EXR reference), else LDR
    double flip_mean = 0, rmse = 0;
    std::vector<uint8_t> heat_rgba, difference_rgba; // width x height, top row first
};
// `frame`: display-encoded RGBA floats of the reference's size (the graph's output).
ErrorMeasure measure_error(const Reference& ref, const ag::Image& frame);

} // namespace viewer
